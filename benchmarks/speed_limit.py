"""Where a tapping period's integration steps go, and what that leaves for a faster method (issue 22's goals 1, 4):

    python benchmarks/speed_limit.py --baseline GIT_DIR [--scenes sls,wiechert,snls,dmt_garcia] [--repeat N]
        [--json PATH]   (default JSON: benchmarks/results/speed_limit.json)

1. Step distribution (per scene, the default tapping scene of benchmarks/per_period.py): the run is repeated with
   ``NUMBA_DISABLE_JIT=1`` (the kernels as plain Python: the same steps, tests/solver/test_kernels_python.py) and
   every attempted step of the integrator is logged with its phase and the gap at its start. The steps are
   counted per drive period in four zones: contact, the gap below 2 nm (the attraction's steep part), 2-10 nm,
   10-40 nm and beyond 40 nm (the free flight, where the cantilever is a linear driven oscillator). The share
   of contact and < 2 nm is the floor of any method that still integrates those parts step by step: a method
   that crossed all the rest for free would be at most 1 / that share faster.
2. Per-period cost of the default tapping run, kernels cached, thread CPU, in this tree and the baseline tree
   in the same run (benchmarks/per_period.py's child; rounds alternate; medians of --repeat).
3. Stiffness (goal 4): a Wiechert arm at tau = 1e-7, 1e-9 and 1e-10 s (k1 10 N/m), per-period cost of each
   relative to the tau = 1e-7 s case, in both trees, and E_ts against the same run at rtol 1e-11.
Timings are ratios within one run (the machine may be shared); the step counts do not depend on the load.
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
from per_period import CHILD as PER_PERIOD_CHILD  # noqa: E402

ZONES = (("contact", None, None), ("gap < 2 nm", -1.0, 2e-9), ("2-10 nm", 2e-9, 10e-9), ("10-40 nm", 10e-9, 40e-9),
         ("> 40 nm", 40e-9, 1.0))

TRACE = r"""
import json, sys
import numpy as np
name = sys.argv[1]
from springnet.solver import dop853, expdop853, radau
from springnet.solver.kernel_api import incontact_, obs_
LOG = []
def note(L, ph, t, y, P, Z):
    o = np.empty(8)
    obs_(L, ph, t, y, P, Z, o)                         # Z: the phase's row of ZG, as the drivers pass it
    LOG.append((int(incontact_(L, ph)), float(o[4])))
def hook(mod, name, iy, iP, iZ):
    orig = getattr(mod, name)
    def traced(*a):
        note(a[0], a[1], a[2], a[iy], a[iP], a[iZ])
        return orig(*a)
    setattr(mod, name, traced)
hook(dop853, "step", 3, 6, 7)            # step(L, ph, t, y, f, h, P, ZG, ...)
hook(expdop853, "step", 3, 6, 7)
hook(radau, "newton", 4, 14, 15)          # newton(L, ph, t, t_new, y, h, ..., P, Z, ...): a Radau step's Newton solve
import springnet
cant = {"k": "4 N/m", "f0": "75 kHz", "Q": [220, 450, 750], "free_amplitude": "100 nm"}
kw = dict(z_c="80 nm", cantilever=cant, tip={"R": "10 nm", "hamaker": "2e-19 J", "a0": "0.2 nm"})
if name.startswith("dmt"):
    kw.update(z_c="25 nm", cantilever=dict(cant, free_amplitude="30 nm"))
m = springnet.load(name)
r = m.tapping(**kw)
s = r.summary
print(json.dumps({"log": LOG, "periods": s["periods"], "steps": s["solver_stats"]["steps"],
                  "method": s["solver_stats"]["method"], "period": 1 / 75e3}))
"""

STIFF = r"""
import json, sys, time
import springnet
tau, rtol = float(sys.argv[1]), (float(sys.argv[2]) if len(sys.argv) > 2 else None)
cant = {"k": "4 N/m", "f0": "75 kHz", "Q": [220, 450, 750], "free_amplitude": "100 nm"}
kw = dict(z_c="80 nm", cantilever=cant, tip={"R": "10 nm", "hamaker": "2e-19 J", "a0": "0.2 nm"})
if rtol:
    kw["solver"] = {"rtol": rtol}
m = springnet.load("wiechert", set={"c1": f"{10 * tau!r} N*s/m", "k1": "10 N/m"})
m.tapping(**kw)
cpu = []
for _ in range(3):
    t0 = time.thread_time()
    r = m.tapping(**kw)
    cpu.append(time.thread_time() - t0)
s = r.summary
print(json.dumps({"cpu_per_period_s": min(cpu) / max(s["periods"], 1), "periods": s["periods"],
                  "method": s["solver_stats"]["method"], "E_ts": s["dissipated_energy"]}))
"""


def _child(tree: Path, cache: Path, code: str, *args, jit=True, timeout=3600) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), SPRINGNET_CACHE=str(cache), SPRINGNET_PROGRESS="0")
    if not jit:
        env["NUMBA_DISABLE_JIT"] = "1"
        env["SPRINGNET_CC"] = "0"          # a generated sample as Python too (not its C library)
    p = subprocess.run([sys.executable, "-c", code, *map(str, args)], env=env, cwd=str(tree), capture_output=True,
                       text=True, timeout=timeout)
    if p.returncode != 0:
        raise RuntimeError(f"{args} in {tree}: {p.stderr[-1500:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def distribution(name: str, cache: Path) -> dict:
    """Attempted steps per drive period in each zone (ZONES) of this tree's default tapping run of ``name``."""
    out = _child(REPO, cache, TRACE, name, jit=False)
    periods = out["periods"]
    rows = {}
    for label, lo, hi in ZONES:
        if lo is None:
            rows[label] = sum(1 for contact, gap in out["log"] if contact)
        else:
            rows[label] = sum(1 for contact, gap in out["log"] if not contact and lo <= gap < hi)
    total = len(out["log"])
    floor = (rows["contact"] + rows["gap < 2 nm"]) / max(total, 1)
    return {"method": out["method"], "periods": periods, "attempted_steps": total,
            "per_period": {k: v / periods for k, v in rows.items()}, "floor_share": floor,
            "max_speedup_at_floor": 1.0 / floor if floor > 0 else None}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path, required=True, help="a checkout of the baseline commit (e.g. a git worktree)")
    ap.add_argument("--scenes", default="sls,wiechert,snls,dmt_garcia,dmt_gotsmann")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", type=Path, default=HERE / "results" / "speed_limit.json")
    args = ap.parse_args(argv)
    names = [s for s in args.scenes.split(",") if s]
    root = Path(tempfile.mkdtemp(prefix="springnet-speed-limit-"))
    result = {"baseline": str(args.baseline), "distribution": {}, "per_period": {}, "stiff": {}}

    print("1. attempted integration steps per drive period, by zone (the kernels as Python: the same steps)")
    head = f"{'scene':14s} {'method':10s} " + " ".join(f"{z[0]:>11s}" for z in ZONES) + "  floor share  max speed-up"
    print(head)
    for name in names:
        d = distribution(name, root / "ours")
        result["distribution"][name] = d
        print(f"{name:14s} {d['method']:10s} " + " ".join(f"{d['per_period'][z[0]]:11.1f}" for z in ZONES)
              + f"  {d['floor_share']:11.3f}  {d['max_speedup_at_floor']:10.2f}x", flush=True)

    print("\n2. per-period cost of the default tapping run (thread CPU, kernels cached), this tree vs the baseline")
    for name in names:
        ours, base = [], []
        for _ in range(args.repeat):
            ours.append(_child(REPO, root / "ours", PER_PERIOD_CHILD, name)["cpu_per_period_s"])
            base.append(_child(args.baseline, root / "baseline", PER_PERIOD_CHILD, name)["cpu_per_period_s"])
        o, b = statistics.median(ours), statistics.median(base)
        result["per_period"][name] = {"ours_ms": 1e3 * o, "baseline_ms": 1e3 * b, "speedup": b / o}
        print(f"{name:14s} {1e3 * o:7.3f} ms vs {1e3 * b:7.3f} ms: {b / o:5.2f}x less per period (goal >= 3x)", flush=True)

    print("\n3. stiffness: a Wiechert arm at tau (k1 10 N/m), cost per period relative to tau = 1e-7 s (goal <= 1.3x)")
    for tree, label in ((REPO, "ours"), (args.baseline, "baseline")):
        rows = {}
        for tau in (1e-7, 1e-9, 1e-10):
            cpu = [_child(tree, root / label, STIFF, tau)["cpu_per_period_s"] for _ in range(args.repeat)]
            one = _child(tree, root / label, STIFF, tau)
            tight = _child(tree, root / label, STIFF, tau, 1e-11)
            rows[tau] = {"cpu_per_period_s": statistics.median(cpu), "method": one["method"],
                         "E_ts_relative_error": abs(one["E_ts"] - tight["E_ts"]) / abs(tight["E_ts"])}
        for tau in rows:
            rows[tau]["ratio_to_1e-7"] = rows[tau]["cpu_per_period_s"] / rows[1e-7]["cpu_per_period_s"]
            print(f"{label:9s} tau {tau:7.0e} s: {1e3 * rows[tau]['cpu_per_period_s']:7.3f} ms per period "
                  f"({rows[tau]['method']}), {rows[tau]['ratio_to_1e-7']:5.2f}x the 1e-7 s case, "
                  f"E_ts {rows[tau]['E_ts_relative_error']:.1e} from rtol 1e-11", flush=True)
        result["stiff"][label] = {f"{k:g}": v for k, v in rows.items()}
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2))
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
