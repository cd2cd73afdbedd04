"""The first-run compile cost of every kernel kind, each measured in a fresh process with an empty kernel
cache of its own (a private SPRINGNET_CACHE), and of `springnet warmup`:

    python benchmarks/compile_cost.py [--repeat N]

Prints the table that springnet/solver/compiled.py's COMPILE_SECONDS holds (the compile notice is computed
from it; README.md and docs/format.md quote it) and writes benchmarks/results/compile_cost.json. Only the
kernel's compilation is timed (CompiledStepper's construction: the module written, numba compiling its
integrator); the sympy derivation of the scene before it is not.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _common import load_average, machine_info, write_json  # noqa: E402

CHILD = """
import json, sys, time
from springnet.solver.compiled import CompiledStepper
from springnet.solver.warmup import machine
kind, method = sys.argv[1], sys.argv[2]
m = machine(bimodal=kind == "bimodal", model="snls" if kind == "generated" else "sls")
w0, c0 = time.perf_counter(), time.process_time()
CompiledStepper(m, method=method, atol=1e-12)
print(json.dumps({"wall_s": time.perf_counter() - w0, "cpu_s": time.process_time() - c0}))
"""


def kinds():
    from springnet.solver.compiled import COMPILE_SECONDS
    return list(COMPILE_SECONDS)


def one(kind, method, tmp):
    env = dict(os.environ, SPRINGNET_CACHE=str(tmp))
    env.pop("NUMBA_CACHE_DIR", None)
    proc = subprocess.run([sys.executable, "-c", CHILD, kind, method], env=env, capture_output=True, text=True,
                          timeout=1800)
    if proc.returncode:
        raise SystemExit(f"{kind} {method}: exit {proc.returncode}\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def warmup(tmp):
    env = dict(os.environ, SPRINGNET_CACHE=str(tmp))
    env.pop("NUMBA_CACHE_DIR", None)
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "springnet", "warmup"], env=env, capture_output=True, text=True,
                          timeout=3600)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode:
        raise SystemExit(f"warmup: exit {proc.returncode}\n{proc.stderr[-2000:]}")
    return {"wall_s": time.perf_counter() - t0, "cpu_s": (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1, help="runs per kernel kind (the median is kept)")
    args = ap.parse_args(argv)
    rows = {}
    with tempfile.TemporaryDirectory(prefix="springnet-compile-cost-") as root:
        for i, (kind, method) in enumerate(kinds()):
            runs = [one(kind, method, Path(root) / f"{kind}-{method}-{r}") for r in range(args.repeat)]
            runs.sort(key=lambda r: r["wall_s"])
            rows[f"{kind} {method}"] = runs[len(runs) // 2]
            print(f"{kind:<10} {method:<10} {rows[f'{kind} {method}']['wall_s']:6.1f} s wall "
                  f"{rows[f'{kind} {method}']['cpu_s']:6.1f} s CPU", flush=True)
        w = warmup(Path(root) / "warmup")
        print(f"{'warmup':<21} {w['wall_s']:6.1f} s wall {w['cpu_s']:6.1f} s CPU", flush=True)
    write_json(HERE / "results" / "compile_cost.json",
               {"machine": machine_info(), "load_average": load_average(), "kernels": rows, "warmup": w})


if __name__ == "__main__":
    main()
