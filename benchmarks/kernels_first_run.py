"""Issue 21's goals in one run: what a first tapping run costs against the same run cached.

    python benchmarks/kernels_first_run.py [--repeat N] [--baseline GIT_DIR] [--json PATH]
        (default JSON: benchmarks/results/kernels_first_run.json)

Every scene is a ``springnet simulate`` of a small scene file in a fresh process, on the installed (or
checked-out) package as ``pip install .`` leaves it (its integrators and generic sample compiled by the
build step; run ``python -m springnet.solver.kernels`` first in a checkout), with

* **first**: an empty kernel cache of its own (a fresh SPRINGNET_CACHE): the model derived, the scene
  built, a nonlinear network's equations compiled, the integrators loaded from the package;
* **cached**: the same command again with that cache (what every later run costs).

Scenes: a linear network (sls), a custom force law (a cubic spring in a Kelvin-Voigt arrangement), a
bimodal drive (sls, mode 2 driven), a new topology (a two-arm network no preset has) and a nonlinear
network (snls). Reported per scene: process CPU and wall seconds of both (medians of ``--repeat``), their
ratio (goal 1: <= 4; goal 2: <= 1.5 for a model never seen), the kernels' load time (``compile_time_s`` of
summary.json, goal 3: <= 0.1 s) and the time outside the computation against ``python -c "import numpy"``
(goal 3: <= 3x). ``springnet warmup`` after the build (goal 5) is timed too. With ``--baseline GIT_DIR``
(a checkout of the previous design, e.g. a git worktree of 5a4cc87), each scene's per-period cost
(``time_per_period_s``, cached) is measured on both in interleaved rounds (goal 4: <= 1.05x).
Timings belong here, never in the tests; compare the ratios within one run.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
CANT = "cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}"
TIP = "tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}"
SCENES = {
    "linear network (sls)": f"model: sls\nexperiment: {{type: tapping, z_c: 80 nm, {CANT}, {TIP}}}\n",
    "custom force law": (
        "name: cubic_kv\nparameters: {k: 5 N/m, k3: 2e17 N/m^3, c: 1e-5 N*s/m}\nelements:\n"
        "  - {type: custom, between: [surface, ground], force: \"k*e + k3*e**3\"}\n"
        "  - {type: dashpot, between: [surface, ground], c: c}\n"
        f"experiment: {{type: tapping, z_c: 80 nm, {CANT}, {TIP}}}\n"),
    "bimodal drive (sls)": (
        "model: sls\nexperiment: {type: tapping, z_c: 80 nm, cantilever: {k: 4 N/m, f0: 75 kHz, "
        f"Q: [220, 450, 750], free_amplitude: [100 nm, 2 nm]}}, {TIP}}}\n"),
    "new topology (a ladder)": (
        "name: ladder\nparameters: {ke: 5 N/m, c1: 2e-6 N*s/m, k1: 3 N/m, k2: 7 N/m, c2: 9e-5 N*s/m}\nelements:\n"
        "  - {type: spring, between: [surface, ground], k: ke}\n"
        "  - {type: dashpot, between: [surface, a1], c: c1}\n  - {type: spring, between: [a1, ground], k: k1}\n"
        "  - {type: spring, between: [a1, a2], k: k2}\n  - {type: dashpot, between: [a2, ground], c: c2}\n"
        f"experiment: {{type: tapping, z_c: 80 nm, {CANT}, {TIP}}}\n"),
    "nonlinear network (snls)": f"model: snls\nexperiment: {{type: tapping, z_c: 80 nm, {CANT}, {TIP}}}\n",
}


def run(cmd, env, cwd=None):
    """(wall s, CPU s of the child, stdout, stderr, exit status) of one command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True, timeout=1800)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, p.stdout, p.stderr, p.returncode


def simulate(package_root: Path, scene_text: str, cache: Path, work: Path, name: str):
    """One ``springnet simulate`` of the scene with kernel cache ``cache``; (wall, cpu, summary)."""
    work.mkdir(parents=True, exist_ok=True)
    f = work / f"{name}.yaml"
    f.write_text(scene_text)
    env = dict(os.environ, SPRINGNET_CACHE=str(cache), PYTHONPATH=str(package_root), SPRINGNET_PROGRESS="0")
    out = work / f"{name}-out"
    wall, cpu, so, se, rc = run([sys.executable, "-m", "springnet", "simulate", str(f), "--out", str(out),
                                 "--force"], env, cwd=str(package_root))
    if rc != 0:
        raise RuntimeError(f"{name}: exit {rc}: {se[-2000:]}")
    return wall, cpu, json.loads((out / "summary.json").read_text())


def _point(repo):
    """A dask task: the first tapping point of the sls sweep scene, in the worker (its own empty cache),
    with this checkout's springnet (the worker's environment is set after its interpreter started, so
    PYTHONPATH does not reach its sys.path)."""
    import sys as _s
    import time as _t
    w0 = _t.perf_counter()
    _s.path.insert(0, repo)
    import springnet
    assert springnet.__file__.startswith(repo), springnet.__file__
    r = springnet.load("sls").tapping(z_c="80 nm", cantilever={"k": "4 N/m", "f0": "75 kHz", "Q": [220, 450, 750],
                                                              "free_amplitude": "100 nm"},
                                      tip={"R": "10 nm", "hamaker": "2e-19 J", "a0": "0.2 nm"})
    return _t.perf_counter() - w0, r.summary["A1"] if "A1" in r.summary else r.summary.get("phase_deg")


def dask_first_point(root: Path):
    """(wall s of a never-used dask worker's first point, its value) or None without dask.distributed."""
    try:
        import distributed
    except ImportError:
        return None
    env = {"SPRINGNET_CACHE": str(root / "dask-cache"), "PYTHONPATH": str(REPO), "SPRINGNET_PROGRESS": "0"}
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                                  env=env) as cluster, distributed.Client(cluster) as client:
        return client.submit(_point, str(REPO), pure=False).result()


def bare_numpy():
    return min(run([sys.executable, "-c", "import numpy"], dict(os.environ))[:2] for _ in range(3))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--baseline", type=Path, default=None, help="a checkout of the previous design")
    ap.add_argument("--only", default=None, help="comma-separated scene names (substrings)")
    ap.add_argument("--dask-only", action="store_true", help="only the new dask worker's first point")
    ap.add_argument("--json", type=Path, default=HERE / "results" / "kernels_first_run.json")
    args = ap.parse_args(argv)
    scenes = {k: v for k, v in SCENES.items() if not args.only or any(o in k for o in args.only.split(","))}
    if args.dask_only:
        point = dask_first_point(Path(tempfile.mkdtemp(prefix="springnet-dask-")))
        print(f"a new dask worker's first sls point: {point[0]:.2f} s wall" if point else "no dask.distributed")
        return 0
    root = tempfile.mkdtemp(prefix="springnet-first-run-")
    numpy_wall, numpy_cpu = bare_numpy()
    rows = {}
    for name, text in scenes.items():
        firsts, cacheds, loads, outside = [], [], [], []
        for r in range(args.repeat):
            cache = Path(root) / f"cache-{len(rows)}-{r}"
            w1, c1, s1 = simulate(REPO, text, cache, Path(root) / "work", f"s{len(rows)}")
            w2, c2, s2 = simulate(REPO, text, cache, Path(root) / "work", f"s{len(rows)}")
            firsts.append((w1, c1))
            cacheds.append((w2, c2))
            loads.append(s2.get("compile_time_s", float("nan")))
            compute = s2["solver_stats"].get("run_time_s", 0.0) if isinstance(s2.get("solver_stats"), dict) else 0.0
            outside.append(w2 - compute)
        med = lambda xs, i: statistics.median(x[i] for x in xs)
        rows[name] = {"first_wall_s": med(firsts, 0), "first_cpu_s": med(firsts, 1),
                      "cached_wall_s": med(cacheds, 0), "cached_cpu_s": med(cacheds, 1),
                      "ratio_cpu": med(firsts, 1) / med(cacheds, 1), "ratio_wall": med(firsts, 0) / med(cacheds, 0),
                      "kernel_load_s": statistics.median(loads), "outside_computation_s": statistics.median(outside),
                      "outside_over_import_numpy": statistics.median(outside) / numpy_wall}
        r_ = rows[name]
        print(f"{name:28s} first {r_['first_wall_s']:6.2f} s wall {r_['first_cpu_s']:6.2f} s CPU | cached "
              f"{r_['cached_wall_s']:5.2f} s wall {r_['cached_cpu_s']:5.2f} s CPU | ratio {r_['ratio_cpu']:4.2f} (CPU) "
              f"{r_['ratio_wall']:4.2f} (wall) | load {r_['kernel_load_s']:.3f} s | outside {r_['outside_computation_s']:.2f} s "
              f"= {r_['outside_over_import_numpy']:.1f}x import numpy", flush=True)
    dask_point = dask_first_point(Path(root))
    if dask_point is not None:
        ref = rows.get("linear network (sls)", {}).get("cached_wall_s")
        print(f"a new dask worker's first sls point: {dask_point[0]:.2f} s wall"
              + (f" = {dask_point[0] / ref:.2f}x the cached run" if ref else ""), flush=True)
    env = dict(os.environ, PYTHONPATH=str(REPO))
    w, c, so, se, rc = run([sys.executable, "-m", "springnet", "warmup"], env)
    warm = {"wall_s": w, "cpu_s": c, "said": (so + se).strip().splitlines()[-1:] or [""], "exit": rc}
    print(f"springnet warmup after the build: {w:.2f} s wall, {c:.2f} s CPU: {warm['said'][0]}")
    per_period = {}
    if args.baseline is not None:
        for name, text in scenes.items():
            ours, base = [], []
            for r in range(max(args.repeat, 3)):
                for tree, acc in ((REPO, ours), (args.baseline, base)):
                    cache = Path(root) / f"pp-{tree.name}"
                    simulate(tree, text, cache, Path(root) / "pp", "p")          # (cached after the first)
                    acc.append(simulate(tree, text, cache, Path(root) / "pp", "p")[2]["solver_stats"]["time_per_period_s"])
            per_period[name] = {"ours_s": statistics.median(ours), "baseline_s": statistics.median(base),
                                "ratio": statistics.median(ours) / statistics.median(base)}
            p_ = per_period[name]
            print(f"per period {name:28s} {p_['ours_s'] * 1e3:7.3f} ms vs baseline {p_['baseline_s'] * 1e3:7.3f} ms: "
                  f"{p_['ratio']:.3f}x", flush=True)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"import_numpy_wall_s": numpy_wall, "import_numpy_cpu_s": numpy_cpu,
                                     "scenes": rows, "warmup": warm, "dask_first_point_wall_s":
                                     dask_point[0] if dask_point else None, "per_period": per_period,
                                     "load_average": os.getloadavg()}, indent=2))
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
