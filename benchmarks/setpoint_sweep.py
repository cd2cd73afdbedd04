"""Issue 22's goals 2 and 3 against a baseline checkout, in one run: setpoint targeting and z_c sweeps.

    python benchmarks/setpoint_sweep.py --baseline GIT_DIR [--repeat N] [--workers 2] [--json PATH]
        (default JSON: benchmarks/results/setpoint_sweep.json)

* **goal 2** (setpoint targeting in about one run per point): the 8 x 20 frequency x setpoint sls sweep of
  benchmarks/sweep.py (f0 on an even grid over 25-200 kHz, setpoints 0.1-0.95, default 3-mode cantilever,
  base z_c 80 nm) on ``--workers`` local processes: wall time (goal: <= 0.5x the baseline's), tapping runs
  per point (``setpoint_runs``), periods integrated per point (every run of the search), and the setpoint
  error max |setpoint - target| (both trees: <= 100 x the search's ftol 1e-7 where reached).
* **goal 3** (z_c sweeps as continuations): a 200-point z_c sweep of sls (z_c 20-85 nm, curves off) on
  ``--workers`` local processes: wall time (goal: >= 2x faster than the baseline), and every point's A_1
  against the baseline's (each of its points a cold start): max relative difference (goal: <= 1e-7).

Each sweep runs in a fresh process of each tree (PYTHONPATH the tree, its own SPRINGNET_CACHE), after a small
warm-up sweep in that process so that the kernels are in the disk cache (the workers load them from there:
their start and load are part of the time). Rounds alternate between the trees; medians of ``--repeat``.
The machine may be shared: compare the ratios within one run. Timings belong here, never in the tests.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))
import _common as C  # noqa: E402

GOAL_SETPOINT_RATIO = 0.5      # goal 2: the 8 x 20 sweep's wall time against the baseline's
GOAL_ZC_SPEEDUP = 2.0          # goal 3: the z_c sweep's speed-up over the baseline
GOAL_ZC_AGREEMENT = 1e-7       # goal 3: relative A_1 difference from the baseline's cold starts
CHILD = r"""
import json, sys, time, resource
import springnet
kind, workers, n1, n2 = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
if kind == "setpoint":
    freqs = [25e3 + (200e3 - 25e3) * i / max(n1 - 1, 1) for i in range(n1)]
    sps = [round(0.1 + (0.95 - 0.1) * i / max(n2 - 1, 1), 6) for i in range(n2)]
    exp = {"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"},
           "vary": {"f0": [f"{f / 1e3:g} kHz" for f in freqs], "setpoint": sps}}
    warm = {"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"},
            "vary": {"f0": ["75 kHz"], "setpoint": [0.8, 0.7]}}
else:
    zs = [20e-9 + (85e-9 - 20e-9) * i / max(n1 - 1, 1) for i in range(n1)]
    exp = {"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"}, "vary": {"z_c": zs}, "curves": False}
    warm = {"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"}, "vary": {"z_c": zs[:2]}, "curves": False}
springnet.load("sls").run(warm, workers=1, store=None, progress=False)      # kernels in the disk cache
m = springnet.load("sls")            # a fresh model: the scene's derivation is part of the sweep
r0s, r0c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
t0 = time.perf_counter()
res = m.run(exp, workers=workers, store=None, progress=False)
wall = time.perf_counter() - t0
r1s, r1c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
cpu = sum(getattr(r1, f) - getattr(r0, f) for r0, r1 in ((r0s, r1s), (r0c, r1c)) for f in ("ru_utime", "ru_stime"))
runs = res.summary["runs"]
keep = ("f0", "z_c", "setpoint", "setpoint_target", "setpoint_runs", "amplitude", "periods", "steady_state")
print(json.dumps({"wall_s": wall, "cpu_s": cpu, "parallel": res.summary["parallel"],
                  "runs": [{k: r.get(k) for k in keep} for r in runs]}))
"""


def once(tree: Path, cache: Path, kind: str, workers: int, n1: int, n2: int = 0) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), SPRINGNET_CACHE=str(cache), SPRINGNET_PROGRESS="0",
               OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    p = subprocess.run([sys.executable, "-c", CHILD, kind, str(workers), str(n1), str(n2)], env=env, cwd=str(tree),
                       capture_output=True, text=True, timeout=3600)
    if p.returncode != 0:
        raise RuntimeError(f"{kind} sweep in {tree}: {p.stderr[-1500:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def setpoint_figures(r: dict) -> dict:
    runs = r["runs"]
    err = [abs(x["setpoint"] - x["setpoint_target"]) for x in runs]
    return {"wall_s": r["wall_s"], "cpu_s": r["cpu_s"], "points": len(runs),
            "steady": sum(1 for x in runs if x["steady_state"]),
            "runs_per_point": statistics.mean(x["setpoint_runs"] for x in runs),
            "runs_per_point_max": max(x["setpoint_runs"] for x in runs),
            "setpoint_error_max": max(err), "setpoint_error_median": statistics.median(err)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path, required=True, help="a checkout of the baseline (e.g. a worktree of 5a4cc87)")
    ap.add_argument("--baseline-cache", type=Path, default=None,
                    help="the baseline's SPRINGNET_CACHE (default: a fresh folder; its kernels compile once)")
    ap.add_argument("--cache", type=Path, default=None, help="this tree's SPRINGNET_CACHE (default: $SPRINGNET_CACHE "
                    "or a fresh folder)")
    ap.add_argument("--repeat", type=int, default=3, help="rounds per tree and sweep (median quoted; default 3)")
    ap.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    ap.add_argument("--freqs", type=int, default=8)
    ap.add_argument("--setpoints", type=int, default=20)
    ap.add_argument("--zc-points", type=int, default=200)
    ap.add_argument("--only", choices=("setpoint", "z_c"), default=None, help="run one goal's sweep only")
    ap.add_argument("--json", type=Path, default=HERE / "results" / "setpoint_sweep.json")
    args = ap.parse_args(argv)
    root = Path(tempfile.mkdtemp(prefix="springnet-setpoint-sweep-"))
    trees = {"ours": (REPO, args.cache or Path(os.environ.get("SPRINGNET_CACHE") or root / "ours")),
             "baseline": (args.baseline, args.baseline_cache or root / "baseline")}
    print(f"springnet setpoint and z_c sweeps against {args.baseline}; {args.workers} workers, {args.repeat} rounds; "
          f"{C.now_iso()}, load {C.load_average()}", flush=True)
    out = {"benchmark": "setpoint_sweep", "date": C.now_iso(), "machine": C.machine_info(), "args": vars(args),
           "load_average_start": C.load_average()}
    if args.only in (None, "setpoint"):
        raw = {"ours": [], "baseline": []}
        for k in range(args.repeat):
            for who, (tree, cache) in trees.items():
                r = once(tree, cache, "setpoint", args.workers, args.freqs, args.setpoints)
                raw[who].append(setpoint_figures(r))
                print(f"  setpoint sweep round {k + 1}, {who}: {r['wall_s']:.2f} s wall, {r['cpu_s']:.2f} s CPU, "
                      f"{raw[who][-1]['runs_per_point']:.2f} runs per point", flush=True)
        med = {who: {key: statistics.median(x[key] for x in v) for key in v[0]} for who, v in raw.items()}
        ratio = med["ours"]["wall_s"] / med["baseline"]["wall_s"]
        rows = [[who, f"{m['wall_s']:.2f}", f"{m['cpu_s']:.2f}", f"{m['runs_per_point']:.2f}",
                 f"{m['runs_per_point_max']:.0f}", f"{m['setpoint_error_max']:.1e}", f"{m['steady']:.0f}/{m['points']:.0f}"]
                for who, m in med.items()]
        print()
        print(C.table(["8 x 20 setpoint sweep", "wall s", "CPU s", "runs/point", "max runs", "max |sp err|", "steady"],
                      rows, title=f"-- goal 2: setpoint targeting (medians of {args.repeat})"))
        met = ratio <= GOAL_SETPOINT_RATIO and med["ours"]["steady"] == med["ours"]["points"]
        print(f"goal 2: wall {ratio:.2f}x the baseline's (target <= {GOAL_SETPOINT_RATIO:g}x): "
              f"{'MET' if met else 'NOT MET'}", flush=True)
        out["setpoint"] = {"rounds": raw, "median": med, "wall_ratio": ratio, "goal": GOAL_SETPOINT_RATIO, "met": met}
    if args.only in (None, "z_c"):
        raw = {"ours": [], "baseline": []}
        amplitudes = {}
        for k in range(args.repeat):
            for who, (tree, cache) in trees.items():
                r = once(tree, cache, "z_c", args.workers, args.zc_points)
                raw[who].append({"wall_s": r["wall_s"], "cpu_s": r["cpu_s"],
                                 "periods": sum(x["periods"] for x in r["runs"]),
                                 "steady": sum(1 for x in r["runs"] if x["steady_state"])})
                amplitudes[who] = [(x["z_c"], x["amplitude"]) for x in r["runs"]]
                print(f"  z_c sweep round {k + 1}, {who}: {r['wall_s']:.2f} s wall, {r['cpu_s']:.2f} s CPU, "
                      f"{raw[who][-1]['periods']} periods", flush=True)
        med = {who: {key: statistics.median(x[key] for x in v) for key in v[0]} for who, v in raw.items()}
        speedup = med["baseline"]["wall_s"] / med["ours"]["wall_s"]
        same_grid = [a[0] for a in amplitudes["ours"]] == [b[0] for b in amplitudes["baseline"]]
        diff = [abs(a[1] - b[1]) / abs(b[1]) for a, b in zip(amplitudes["ours"], amplitudes["baseline"])]
        rows = [[who, f"{m['wall_s']:.2f}", f"{m['cpu_s']:.2f}", f"{m['periods']:.0f}", f"{m['steady']:.0f}"]
                for who, m in med.items()]
        print()
        print(C.table([f"{args.zc_points}-point z_c sweep", "wall s", "CPU s", "periods", "steady"], rows,
                      title=f"-- goal 3: z_c sweeps as continuations (medians of {args.repeat})"))
        met = speedup >= GOAL_ZC_SPEEDUP and same_grid and max(diff) <= GOAL_ZC_AGREEMENT
        print(f"goal 3: {speedup:.2f}x faster (target >= {GOAL_ZC_SPEEDUP:g}x); A_1 against the baseline's cold starts: "
              f"max relative difference {max(diff):.1e}, median {statistics.median(diff):.1e} (target <= "
              f"{GOAL_ZC_AGREEMENT:g}); same z_c grid and order: {same_grid}: {'MET' if met else 'NOT MET'}", flush=True)
        out["z_c"] = {"rounds": raw, "median": med, "speedup": speedup, "goal": GOAL_ZC_SPEEDUP,
                      "amplitude_rel_diff_max": max(diff), "amplitude_rel_diff_median": statistics.median(diff),
                      "same_grid": same_grid, "met": met}
    out["load_average_end"] = C.load_average()
    path = C.write_json(args.json, out)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
