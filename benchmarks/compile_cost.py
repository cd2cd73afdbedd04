"""The compile cost of every compiled part, each in a fresh process on a fresh copy of the package:

    python benchmarks/compile_cost.py [--repeat N] [--json PATH]
        (default JSON: benchmarks/results/compile_cost.json)

Prints the table that springnet/solver/compiled.py's COMPILE_SECONDS holds (the compile notice and
`springnet warmup` are computed from it; README.md and docs/format.md quote it): CPU seconds of one core
(the wait on an idle core) of

* each part pip install's build step compiles (``python -m springnet.solver.kernels PART`` on a copy of
  the package with no compiled code: the generic sample, DOP853, ExpDOP853, Radau IIA) and the whole
  build step (``python -m springnet.solver.kernels``);
* a nonlinear network's own equations (snls) on its first run: as C (the machine's C compiler) and with
  numba (``SPRINGNET_CC=0``): the run's ``compile_time_s`` on an empty kernel cache less the same on the
  cached run.
Medians of ``--repeat`` runs.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
PARTS = ("generic", "DOP853", "ExpDOP853", "Radau")


def cpu(cmd, env, cwd=None):
    """(CPU seconds, completed process) of a command (``cwd``: where it runs: ``python -m`` imports from there
    first)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True, timeout=1800)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise RuntimeError(f"{cmd}: exit {p.returncode}: {p.stderr[-1500:]}")
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), p


def fresh_package(root: Path) -> Path:
    """A copy of the springnet package without any compiled code (no __pycache__)."""
    dst = root / "pkg"
    shutil.copytree(REPO / "springnet", dst / "springnet", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(REPO / "models", dst / "springnet" / "models", dirs_exist_ok=True)
    return dst


SCENE = ("model: snls\nexperiment: {type: tapping, z_c: 80 nm, cantilever: {k: 4 N/m, f0: 75 kHz, "
         "Q: [220, 450, 750], free_amplitude: 100 nm}, tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}}\n")


def generated(root: Path, cc: bool) -> float:
    """Seconds of CPU the snls sample's compilation adds to a first run (C or numba)."""
    cache = Path(tempfile.mkdtemp(dir=root))
    scene = cache / "snls.yaml"
    scene.write_text(SCENE)
    env = dict(os.environ, PYTHONPATH=str(REPO), SPRINGNET_CACHE=str(cache), SPRINGNET_PROGRESS="0")
    if not cc:
        env["SPRINGNET_CC"] = "0"
    cmd = [sys.executable, "-m", "springnet", "simulate", str(scene), "--out", str(cache / "out"), "--force"]
    first, _ = cpu(cmd, env, cwd=str(REPO))
    again, _ = cpu(cmd, env, cwd=str(REPO))
    return first - again


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--json", type=Path, default=HERE / "results" / "compile_cost.json")
    args = ap.parse_args(argv)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        for part in PARTS + ("build step",):
            runs = []
            for r in range(args.repeat):
                pkg = fresh_package(root / f"{part}-{r}".replace(" ", "_"))
                env = dict(os.environ, PYTHONPATH=str(pkg), NUMBA_CACHE_DIR="")
                cmd = [sys.executable, "-m", "springnet.solver.kernels"] + ([] if part == "build step" else [part])
                runs.append(cpu(cmd, env, cwd=str(pkg))[0])
            out[part] = statistics.median(runs)
            print(f"{part:12s} {out[part]:6.1f} s CPU", flush=True)
        for label, cc in (("generated (C)", True), ("generated (numba)", False)):
            out[label] = statistics.median(generated(root, cc) for _ in range(args.repeat))
            print(f"{label:12s} {out[label]:6.1f} s CPU", flush=True)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"cpu_s": out, "load_average": os.getloadavg()}, indent=2))
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
