"""Per-period cost of the compiled tapping path on every preset, against a baseline checkout, in one run:

    python benchmarks/per_period.py --baseline GIT_DIR [--repeat N] [--json PATH]
        (default JSON: benchmarks/results/per_period.json)

Each preset (and a stiff Wiechert arm: tau = 1e-9 s, ExpDOP853) is run as the reference tapping scene
(default 3-mode cantilever, k 4 N/m, f0 75 kHz, A01 100 nm, z_c 80 nm; the DMT laws at A01 30 nm) in a
fresh process of each tree with its kernels cached: one run to warm up, then the same run timed by the
thread's CPU time (robust to other load on the machine; the fastest of three), divided by the periods it
integrated. Both
trees take the same steps (the redesign kept the numerics step for step; the function evaluations are
printed to show it), so the ratio is the implementation's alone. Rounds alternate between the trees;
medians of ``--repeat``.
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
PRESETS = ("maxwell", "kelvin_voigt", "sls", "wiechert", "generalized_maxwell", "burgers", "nafion", "snls",
           "dmt_garcia", "dmt_gotsmann", "stiff wiechert")
CHILD = r"""
import json, sys, time
import springnet
name = sys.argv[1]
cant = {"k": "4 N/m", "f0": "75 kHz", "Q": [220, 450, 750], "free_amplitude": "100 nm"}
kw = dict(z_c="80 nm", cantilever=cant, tip={"R": "10 nm", "hamaker": "2e-19 J", "a0": "0.2 nm"})
if name.startswith("dmt"):
    kw.update(z_c="25 nm", cantilever=dict(cant, free_amplitude="30 nm"))
if name == "stiff wiechert":
    m = springnet.load("wiechert", set={"c1": "1e-8 N*s/m", "k1": "10 N/m"})
else:
    m = springnet.load(name)
m.tapping(**kw)                                  # kernels loaded, scene derived
cpu = []
for _ in range(3):                               # the fastest of three: the least disturbed by other load
    t0 = time.thread_time()
    r = m.tapping(**kw)
    cpu.append(time.thread_time() - t0)
cpu = min(cpu)
s = r.summary
print(json.dumps({"cpu_per_period_s": cpu / max(s["periods"], 1), "periods": s["periods"],
                  "nfev": s["solver_stats"]["nfev"], "method": s["solver_stats"]["method"]}))
"""


def once(tree: Path, name: str, cache: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), SPRINGNET_CACHE=str(cache), SPRINGNET_PROGRESS="0")
    p = subprocess.run([sys.executable, "-c", CHILD, name], env=env, cwd=str(tree), capture_output=True, text=True,
                       timeout=1800)
    if p.returncode != 0:
        raise RuntimeError(f"{name} in {tree}: {p.stderr[-1500:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path, required=True)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only", default=None)
    ap.add_argument("--json", type=Path, default=HERE / "results" / "per_period.json")
    args = ap.parse_args(argv)
    names = [n for n in PRESETS if not args.only or n in args.only.split(",")]
    root = Path(tempfile.mkdtemp(prefix="springnet-per-period-"))
    rows = {}
    for name in names:
        ours, base = [], []
        for _ in range(args.repeat):
            ours.append(once(REPO, name, root / "ours"))
            base.append(once(args.baseline, name, root / "baseline"))
        o = statistics.median(r["cpu_per_period_s"] for r in ours)
        b = statistics.median(r["cpu_per_period_s"] for r in base)
        rows[name] = {"ours_ms": o * 1e3, "baseline_ms": b * 1e3, "ratio": o / b, "nfev": [ours[0]["nfev"], base[0]["nfev"]],
                      "method": ours[0]["method"]}
        print(f"{name:20s} {o * 1e3:8.3f} ms vs {b * 1e3:8.3f} ms per period: {o / b:5.3f}x   "
              f"(nfev {ours[0]['nfev']} / {base[0]['nfev']}, {ours[0]['method']})", flush=True)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"rows": rows, "baseline": str(args.baseline), "load_average": os.getloadavg()},
                                    indent=2))
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
