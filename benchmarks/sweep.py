"""Benchmark: wall time of an sls tapping sweep, 8 drive frequencies x 20 setpoints (setpoint targeting included).

    python benchmarks/sweep.py [--workers 2] [--freqs 8] [--setpoints 20] [--quick] [--json PATH]

The scene: springnet.load("sls").run({"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"},
"vary": {"f0": [...], "setpoint": [...]}}, workers=W, store=None, progress=False), i.e. the default
3-mode cantilever (k 4 N/m, Q 220/450/750, A01 100 nm) with f0 on an even grid over 25-200 kHz and the
setpoint A_1/A_01 on an even grid over 0.1-0.95; every point finds z_c for its setpoint (Newton steps on z_c with
warm starts along each frequency's chain of setpoints) and then runs to steady state with the default
solver (compiled DOP853, rtol 1e-9) and steady-state criterion.

A small warm-up sweep (1 frequency x 2 setpoints, sequential) runs first so the compiled kernel is in
the disk cache (~/.cache/springnet) and its compile time is not counted; it is reported separately.
The timed sweep itself includes everything else: the worker processes' start, their kernel load from
the disk cache, the z_c targeting runs and the final runs.

Reports wall time, points/s, how many points reached steady state, the setpoint errors
max |setpoint - setpoint_target|, the per-point run times and tapping runs per point, and the goal
(<= 10 s wall on 2 cores). Timings belong here, never in the tests; the machine may be noisy.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402  (no numpy import at module level)

GOAL_S = 10.0
RESULTS = Path(__file__).resolve().parent / "results"


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    ap.add_argument("--freqs", type=int, default=8, help="number of f0 values over 25-200 kHz (default 8)")
    ap.add_argument("--setpoints", type=int, default=20, help="number of setpoints over 0.1-0.95 (default 20)")
    ap.add_argument("--quick", action="store_true", help="smoke run: 2 frequencies x 5 setpoints")
    ap.add_argument("--repeat", type=int, default=1, help="repeat the timed sweep (median quoted; default 1)")
    ap.add_argument("--json", default=str(RESULTS / "sweep.json"), help="output JSON (default %(default)s)")
    ap.add_argument("--blas-threads", type=int, default=1, help="pin BLAS threads before numpy loads (default 1; 0: leave)")
    a = ap.parse_args(argv)
    if a.quick:
        a.freqs, a.setpoints = 2, 5
    return a


def grid(n, lo, hi):
    if n == 1:
        return [lo]
    return [lo + (hi - lo) * i / (n - 1) for i in range(n)]


def main(argv=None):
    args = parse_args(argv)
    if args.blas_threads:
        C.set_blas_threads(args.blas_threads)
    import numpy as np
    import springnet

    freqs = grid(args.freqs, 25e3, 200e3)
    setpoints = [round(x, 6) for x in grid(args.setpoints, 0.1, 0.95)]
    exp = {"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"},
           "vary": {"f0": [f"{f / 1e3:g} kHz" for f in freqs], "setpoint": setpoints}}
    print(f"springnet sls sweep benchmark: {len(freqs)} f0 x {len(setpoints)} setpoints = "
          f"{len(freqs) * len(setpoints)} points, {args.workers} workers; {C.now_iso()}, load {C.load_average()}",
          flush=True)
    print(f"  f0 (kHz): {', '.join(f'{f / 1e3:g}' for f in freqs)}")
    print(f"  setpoints: {', '.join(f'{s:g}' for s in setpoints)}", flush=True)

    m = springnet.load("sls")
    t0 = time.perf_counter()
    warm = m.run({"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"},
                  "vary": {"f0": ["75 kHz"], "setpoint": [0.8, 0.7]}}, workers=1, store=None, progress=False)
    warm_s = time.perf_counter() - t0
    print(f"  warm-up (sequential, 2 points; scene derivation + kernel load/compile): {warm_s:.2f} s", flush=True)
    del warm

    import resource
    walls, cpus = [], []
    res = None
    load0 = C.load_average()
    for _ in range(max(1, args.repeat)):
        m = springnet.load("sls")          # a fresh model each time: scene derivation is part of the sweep
        r0s, r0c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        res = m.run(exp, workers=args.workers, store=None, progress=False)
        walls.append(time.perf_counter() - t0)
        r1s, r1c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
        # CPU of this process and of the (reaped) worker processes
        cpus.append((r1s.ru_utime + r1s.ru_stime - r0s.ru_utime - r0s.ru_stime)
                    + (r1c.ru_utime + r1c.ru_stime - r0c.ru_utime - r0c.ru_stime))
    wall = C.median(walls)
    cpu = C.median(cpus)
    s = res.summary
    runs = s["runs"]
    n = len(runs)
    steady = sum(1 for r in runs if r.get("steady_state"))
    sp_err = [abs(r["setpoint"] - r["setpoint_target"]) for r in runs
              if r.get("setpoint") is not None and r.get("setpoint_target") is not None]
    worst = max(runs, key=lambda r: abs(r["setpoint"] - r["setpoint_target"])) if sp_err else None
    times = [r.get("time_s") for r in runs if r.get("time_s") is not None]
    targ = [r.get("setpoint_runs") for r in runs if r.get("setpoint_runs") is not None]
    periods = [r.get("periods") for r in runs if r.get("periods") is not None]

    # per-frequency table
    rows = []
    for f in freqs:
        rr = [r for r in runs if abs(r["f0"] - f) < 1e-6 * f]
        e = [abs(r["setpoint"] - r["setpoint_target"]) for r in rr]
        rows.append([f"{f / 1e3:g}", len(rr), sum(1 for r in rr if r.get("steady_state")),
                     f"{max(e):.1e}" if e else "-",
                     f"{sum(r.get('setpoint_runs', 0) for r in rr) / max(len(rr), 1):.1f}",
                     f"{np.mean([r['periods'] for r in rr]):.0f}" if rr else "-",
                     (f"{sum(r['time_s'] for r in rr):.2f}" if rr and all(r.get("time_s") is not None for r in rr)
                      else "-"),
                     f"{min(r['z_c'] for r in rr) * 1e9:.2f}..{max(r['z_c'] for r in rr) * 1e9:.2f}"])
    print()
    print(C.table(["f0 kHz", "points", "steady", "max |sp err|", "runs/point", "periods (final)", "final runs s",
                   "z_c nm"], rows,
                  title="-- per frequency (runs/point: tapping runs of the z_c targeting; periods: of the final run; "
                        "'final runs s': sum of the final runs' own run times, '-' when the sweep rows do not carry them)"))
    print()
    summary_rows = [
        ["points", n],
        ["workers / parallel mode", f"{args.workers} / {s.get('parallel')}"],
        ["wall time (s)" + (f", median of {len(walls)}" if len(walls) > 1 else ""), f"{wall:.2f}"],
        ["sweep_time_s (inside the sweep)", f"{s.get('sweep_time_s', float('nan')):.2f}"],
        ["points / s", f"{n / wall:.1f}"],
        ["CPU time, parent + workers (s)", f"{cpu:.2f}"],
        [f"CPU / {args.workers} workers (s; wall on an idle machine ~)", f"{cpu / max(args.workers, 1):.2f}"],
        ["CPU utilisation (CPU / (wall x workers))", f"{cpu / (wall * max(args.workers, 1)):.0%}"],
        ["steady state reached", f"{steady} / {n}"],
        ["max |setpoint - target|", f"{max(sp_err):.2e}" if sp_err else "-"],
        ["median |setpoint - target|", f"{C.median(sp_err):.2e}" if sp_err else "-"],
        ["worst point", (f"f0 {worst['f0'] / 1e3:g} kHz, target {worst['setpoint_target']:g}, got "
                         f"{worst['setpoint']:.9f}") if worst else "-"],
        ["tapping runs per point (targeting)", f"mean {np.mean(targ):.1f}, max {max(targ)}" if targ else "-"],
        ["periods per final run", f"mean {np.mean(periods):.0f}, max {max(periods)}" if periods else "-"],
        ["sum of final-run times (s)", f"{sum(times):.2f}" if times else "- (not in the sweep rows)"],
        ["warm-up (excluded, s)", f"{warm_s:.2f}"],
        ["goal: <= 10 s wall on 2 cores", "MET" if wall <= GOAL_S and steady == n else
         ("NOT MET" + (f" ({wall:.1f} s)" if wall > GOAL_S else "") + (f" ({n - steady} not steady)" if steady < n else ""))],
    ]
    print(C.table(["sls sweep", "value"], summary_rows, align="lr"))
    notes = []
    if args.workers > (os.cpu_count() or 1):
        notes.append(f"more workers ({args.workers}) than CPUs ({os.cpu_count()})")
    not_steady = [r for r in runs if not r.get("steady_state")]
    for r in not_steady:
        notes.append(f"not steady: f0 {r['f0'] / 1e3:g} kHz, setpoint target {r['setpoint_target']:g}")
    for x in notes:
        print("  note:", x)
    print(f"  load average: start {load0}, end {C.load_average()}")
    out = {"benchmark": "sweep", "date": C.now_iso(), "machine": C.machine_info(), "args": vars(args),
           "experiment": exp, "f0_Hz": freqs, "setpoints": setpoints, "points": n, "workers": args.workers,
           "parallel": s.get("parallel"), "wall_s": wall, "wall_samples_s": walls,
           "sweep_time_s": s.get("sweep_time_s"), "points_per_s": n / wall, "steady_points": steady,
           "cpu_s": cpu, "cpu_samples_s": cpus,
           "all_steady": s.get("all_steady"), "setpoint_error_max": max(sp_err) if sp_err else None,
           "setpoint_error_median": C.median(sp_err) if sp_err else None,
           "setpoint_runs_mean": float(np.mean(targ)) if targ else None,
           "point_time_sum_s": sum(times) if times else None, "warmup_s": warm_s, "goal_s": GOAL_S,
           "goal_met": wall <= GOAL_S and steady == n, "load_average_start": load0,
           "load_average_end": C.load_average(), "notes": notes,
           "runs": runs}
    path = C.write_json(args.json, out)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
