"""Benchmark: cost of stiff samples (Maxwell arms far faster than the drive period).

    python benchmarks/stiff.py [--taus 1e-7,1e-9,1e-10,1e-12] [--repeat 3] [--json PATH]

The sample: a Wiechert model, k_e 20 N/m, a fast arm k1 10 N/m with c1 = k1 * tau, a slow arm
k2 5 N/m, c2 1e-4 N s/m (tau2 = 20 us), tapped with the default 3-mode cantilever (f0 75 kHz,
T = 13.3 us) at z_c 80 nm. For each tau of the fast arm:

  * the default run (`m.tapping(z_c="80 nm")`, fast_modes auto): a linear network's modes faster
    than 3e6/T follow their input quasi-statically (to second order, with their relaxation at
    release accounted for; no arm is dropped) and DOP853 runs the rest; otherwise DOP853, or Radau
    IIA when the fastest rate times the period exceeds 1e3; summary.json's solver says which;
  * `solver: {fast_modes: integrate}`: every mode integrated (Radau IIA when stiff);
  * each against the same configuration at a 10x tighter rtol (and steady tol), to show that the
    stiff treatment is converged, and the default against every mode integrated.

Per configuration: wall time of the whole steady-state run (median of --repeat, after one warm-up
call that loads the kernels), periods integrated, ms per period, and relative differences of A_1,
E_ts, E_dash, W_vdw. The goal of the performance issue: tau = 1e-12 s costs no more than 2x the
tau = 1e-7 s case (ratios of time per run and per period, from this one run).
Writes benchmarks/results/stiff.json.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402  (no numpy import at module level)

RESULTS = Path(__file__).resolve().parent / "results"
OBS = ("amplitude", "dissipated_energy", "dashpot_dissipation", "vdw_work")
GOAL = 2.0


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--taus", default="1e-7,1e-9,1e-10,1e-12", help="fast-arm times in s (default %(default)s)")
    ap.add_argument("--repeat", type=int, default=3, help="timed repetitions (median; default 3)")
    ap.add_argument("--json", default=str(RESULTS / "stiff.json"), help="output JSON (default %(default)s)")
    ap.add_argument("--blas-threads", type=int, default=1, help="pin BLAS threads before numpy loads (default 1; 0: leave)")
    return ap.parse_args(argv)


def model(springnet, tau):
    return springnet.from_dict({"name": f"wiechert_tau{tau:g}", "elements": [
        {"type": "spring", "between": ["surface", "ground"], "k": 20},
        {"type": "spring", "between": ["surface", "n1"], "k": 10},
        {"type": "dashpot", "between": ["n1", "ground"], "c": 10 * tau},
        {"type": "spring", "between": ["surface", "n2"], "k": 5},
        {"type": "dashpot", "between": ["n2", "ground"], "c": 1e-4}]})


def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def timed(m, solver, steady, repeat):
    m.tapping(z_c="80 nm", solver=solver, steady=steady)          # kernel load / compile, not timed
    walls, s = [], None
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        s = m.tapping(z_c="80 nm", solver=solver, steady=steady).summary
        walls.append(time.perf_counter() - t0)
    return C.median(walls), s


def main(argv=None):
    args = parse_args(argv)
    if args.blas_threads:
        C.set_blas_threads(args.blas_threads)
    import springnet

    taus = [float(x) for x in args.taus.split(",")]
    print(f"springnet stiffness benchmark, {C.now_iso()}, load {C.load_average()}", flush=True)
    rows, out = [], []
    for tau in taus:
        m = model(springnet, tau)
        for label, solver in (("default", {}), ("integrate", {"fast_modes": "integrate"})):
            wall, s = timed(m, dict(solver), {}, args.repeat)
            rtol = float(s["solver"].get("rtol") or 1e-9)
            _, tight = timed(m, {**solver, "rtol": rtol / 10}, {"tol": 1e-7}, 1)
            r = {"tau_s": tau, "config": label, "method": s["solver"]["method"],
                 "stiffness_rate_x_period": s["solver"].get("stiffness_rate_x_period"),
                 "wall_s": wall, "periods": s["periods"], "ms_per_period": 1e3 * wall / s["periods"],
                 "steady_state": s["steady_state"], "fast_modes": s["solver"].get("fast_modes", ""),
                 **{k: s[k] for k in OBS},
                 **{f"rel_vs_tighter_{k}": rel(s[k], tight[k]) for k in OBS}}
            out.append(r)
            print(f"  tau {tau:g} {label}: {s['solver']['method']}, {wall * 1e3:.1f} ms, {s['periods']} periods",
                  flush=True)
    by = {(r["tau_s"], r["config"]): r for r in out}
    base = by.get((taus[0], "default"))
    for r in out:
        d = by.get((r["tau_s"], "integrate"))
        if r["config"] == "default" and d is not None:
            for k in OBS:
                r[f"rel_vs_integrate_{k}"] = rel(r[k], d[k])
        r["time_ratio_vs_first_tau"] = r["wall_s"] / base["wall_s"] if base else None
        r["per_period_ratio_vs_first_tau"] = r["ms_per_period"] / base["ms_per_period"] if base else None
        rows.append([f"{r['tau_s']:g}", r["config"], r["method"].split(" ")[0],
                     f"{r['stiffness_rate_x_period']:.1e}" if r["stiffness_rate_x_period"] is not None else "-",
                     f"{r['wall_s'] * 1e3:.1f}", r["periods"], f"{r['ms_per_period']:.3f}",
                     f"{r['time_ratio_vs_first_tau']:.2f}x", f"{r['per_period_ratio_vs_first_tau']:.2f}x",
                     f"{max(r[f'rel_vs_tighter_{k}'] for k in OBS):.1e}",
                     f"{max(r[f'rel_vs_integrate_{k}'] for k in OBS):.1e}" if "rel_vs_integrate_amplitude" in r else "-",
                     r.get("fast_modes", "")[:40]])
    print()
    print(C.table(["tau s", "config", "method", "rate*T", "run ms", "periods", "ms/period", "run ratio",
                   "per-period ratio", "max rel vs 10x tighter", "max rel vs every mode", "fast modes"], rows,
                  title=f"-- ratios against the default run at tau = {taus[0]:g} s"))
    goals = []
    stiff = [t for t in taus if t <= 1e-12]
    for t in stiff:
        for label in ("default", "integrate"):
            r = by.get((t, label))
            if r is None or base is None:
                continue
            ok = r["time_ratio_vs_first_tau"] <= GOAL
            goals.append({"tau_s": t, "config": label, "ratio": r["time_ratio_vs_first_tau"], "met": ok})
            print(f"  goal tau {t:g} s ({label}, {r['method'].split(' ')[0]}) <= {GOAL:g}x the tau {taus[0]:g} s run: "
                  f"{'MET' if ok else 'NOT MET'} ({r['time_ratio_vs_first_tau']:.2f}x per run, "
                  f"{r['per_period_ratio_vs_first_tau']:.2f}x per period)")
    path = C.write_json(args.json, {"benchmark": "stiff", "date": C.now_iso(), "machine": C.machine_info(),
                                    "args": vars(args), "rows": out, "goals": goals})
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
