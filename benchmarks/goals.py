"""Every goal of issue 11 in one run, each against its baseline measured in the same run.

    python benchmarks/goals.py [--only shooting,overhead,...] [--quick] [--repeat N] [--json PATH]

Goals (``--list`` names them; benchmarks/goals_kernels.py and any other benchmarks/goals_*.py register
more with ``@goal`` from benchmarks/_goals.py and are imported when present):

* ``shooting`` (item 6): periods and run time to the steady state on every preset run as a tapping
  scene (its own experiment block, or the default tapping block at z_c 80 nm), examples/sls_tapping.yaml
  and the issue's Wiechert sample, with the current shooting and with the previous one (springnet/afm/
  shooting.py as of commit BASELINE_COMMIT, loaded from git, with the setpoint search's unconditional
  continuation), and against brute force (A_1, E_ts within 1e-6). Medians of ``--repeat`` runs.
* ``overhead`` (item 3): process wall time minus summary.json's ``wall_time_s`` of ``springnet
  simulate`` on a cached scene, and the wall time of ``springnet presets`` and ``springnet --help``;
  baseline: the same commands after the imports ``import springnet`` made before (the API, pint's
  registry, scipy.optimize, the fitting package).
* ``sweep_8x20`` (item 7): the 8 x 20 frequency x setpoint SLS sweep of benchmarks/sweep.py on 2 local
  workers, current against the baseline shooting and continuation.
* ``sweep_dask`` (item 7): a 1000-point sweep (z_c) on a local dask cluster of 1 and of 2 workers.
* ``solve_ivp`` (item 5): per preset scene, the compiled path's time per period against solve_ivp
  DOP853 at E_ts error 1e-6 (benchmarks/work_precision.py with DOP853 alone at rtol 1e-4..1e-10;
  every solve_ivp method with ``--full``).

Prints a table per goal and the summary, writes benchmarks/results/goals.json. Timings belong here,
never in the tests; on a shared machine compare the ratios within one run (CPU times are given too).
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
import traceback
import types
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import _common as C  # noqa: E402  (no numpy import at module level)
from _goals import REGISTRY, Outcome, goal, median  # noqa: E402

REPO = HERE.parent
RESULTS = HERE / "results"
BASELINE_COMMIT = "73d4a6b"      # the last commit before issue 11: Newton shooting with FD Jacobians
PERIOD_GOAL = 60
ACCURACY_GOAL = 1e-6
PRESETS = ("sls", "kelvin_voigt", "maxwell", "wiechert", "nafion", "snls", "dmt_garcia", "dmt_gotsmann")
DEFAULT_TAPPING = {"type": "tapping", "z_c": "80 nm"}
# the Wiechert sample: k_e 5 N/m; arms k 10 N/m, tau 1e-7 s and k 5 N/m, tau 20 us (c = k tau)
WIECHERT = {"name": "wiechert_issue11", "parameters": {"k_e": "5 N/m", "k1": "10 N/m", "c1": 1e-6, "k2": "5 N/m",
                                                        "c2": 1e-4},
            "elements": [{"type": "spring", "between": ["surface", "ground"], "k": "k_e"},
                         {"type": "spring", "between": ["surface", "n1"], "k": "k1"},
                         {"type": "dashpot", "between": ["n1", "ground"], "c": "c1"},
                         {"type": "spring", "between": ["surface", "n2"], "k": "k2"},
                         {"type": "dashpot", "between": ["n2", "ground"], "c": "c2"}]}
EXTRA_SCENES = ("examples/figures/fig4a_dmt_garcia_tapping.yaml", "examples/figures/fig4b_dmt_gotsmann_tapping.yaml")


# ---------------------------------------------------------------------------- the baseline shooting
_BASELINE = {}


def baseline_shoot():
    """springnet/afm/shooting.py as of BASELINE_COMMIT (from git), as a shoot() with today's signature."""
    if "shoot" not in _BASELINE:
        src = subprocess.run(["git", "show", f"{BASELINE_COMMIT}:springnet/afm/shooting.py"], cwd=REPO,
                             capture_output=True, text=True, timeout=30)
        if src.returncode != 0:
            raise RuntimeError(f"git show {BASELINE_COMMIT}:springnet/afm/shooting.py failed: {src.stderr.strip()}")
        mod = types.ModuleType("springnet.afm._shooting_baseline")
        mod.__package__ = "springnet.afm"
        exec(compile(src.stdout, f"<springnet/afm/shooting.py at {BASELINE_COMMIT}>", "exec"), mod.__dict__)
        _BASELINE["shoot"] = lambda run, machine, stepper, name, t, Y, accelerate=True, prior=None: \
            mod.shoot(run, machine, stepper, name, t, Y)
    return _BASELINE["shoot"]


@contextlib.contextmanager
def method(which):
    """``current`` or ``baseline`` shooting (and the setpoint search's continuation rule) in this process
    and the worker processes it forks."""
    import springnet.afm.setpoint as setpoint
    import springnet.afm.tiprun as tiprun
    saved = tiprun.shoot, setpoint.CONTINUE_WITHIN, setpoint._predicted
    if which == "baseline":       # every run from the previous orbit as it was: no distance rule, no predictor
        tiprun.shoot, setpoint.CONTINUE_WITHIN = baseline_shoot(), math.inf
        setpoint._predicted = lambda run, start, zc, last, cache: start
    try:
        yield
    finally:
        tiprun.shoot, setpoint.CONTINUE_WITHIN, setpoint._predicted = saved


# ---------------------------------------------------------------------------- item 6: shooting
def shooting_scenes():
    import springnet
    out = []
    for name in PRESETS:
        m = springnet.load(name)
        own = m.spec.experiment if isinstance(m.spec.experiment, dict) and m.spec.experiment.get("type") == "tapping" \
            else None
        out.append((f"{name} ({'its block' if own else 'default block'})", m, None if own else DEFAULT_TAPPING, True))
    out.append(("examples/sls_tapping.yaml", springnet.load(str(REPO / "examples" / "sls_tapping.yaml")), None, True))
    out.append(("issue Wiechert, z_c 75 nm", springnet.from_dict(WIECHERT), dict(DEFAULT_TAPPING, z_c="75 nm"), True))
    for path in EXTRA_SCENES:
        if (REPO / path).exists():
            out.append((Path(path).stem + " (extra)", springnet.load(str(REPO / path)), None, False))
    return out


def _tap(model, exp, **steady):
    block = dict(exp if exp is not None else model.spec.experiment)
    if steady:
        block["steady"] = dict(block.get("steady") or {}, **steady)
    return model.run(block).summary


def _rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


@goal("shooting", 6, "shooting: periods to the steady state (current vs baseline vs brute force)")
def goal_shooting(ctx):
    scenes = shooting_scenes()
    rows, data, worst, ok_acc, all_steady = [], [], 0, True, True
    for label, model, exp, counted in scenes:
        res = {}
        for which in ("current", "baseline"):
            with method(which):
                _tap(model, exp)                                  # kernel load, untimed
                runs = [_tap(model, exp) for _ in range(ctx.repeat)]
            s = runs[-1]
            res[which] = {"periods": median([r["periods"] for r in runs]),
                          "time_s": median([r["solver_stats"]["run_time_s"] for r in runs]),
                          "steady": s["steady_state"], "converged": s["shooting"].get("converged"),
                          "jacobians": s["shooting"].get("jacobians"), "target": s["shooting"].get("target"),
                          "residual": s["shooting"].get("residual"), "amplitude": s["amplitude"],
                          "dissipated_energy": s["dissipated_energy"], "note": s.get("steady_state_note")}
        b = _tap(model, exp, method="brute")
        res["brute"] = {"periods": b["periods"], "time_s": b["solver_stats"]["run_time_s"], "steady": b["steady_state"],
                        "amplitude": b["amplitude"], "dissipated_energy": b["dissipated_energy"]}
        orbit = b["steady_state"] or res["current"]["steady"]
        for which in ("current", "baseline"):
            r = res[which]
            r["vs_brute"] = max(_rel(r["amplitude"], b["amplitude"]), _rel(r["dissipated_energy"], b["dissipated_energy"]))
        c, o = res["current"], res["baseline"]
        if counted and orbit:
            worst = max(worst, c["periods"])
            ok_acc &= c["vs_brute"] <= ACCURACY_GOAL
            all_steady &= bool(c["steady"])
        rows.append([label, f"{o['periods']:.0f}", f"{c['periods']:.0f}", f"{b['periods']}",
                     f"{o['time_s'] * 1e3:.0f}", f"{c['time_s'] * 1e3:.0f}", f"{res['brute']['time_s'] * 1e3:.0f}",
                     f"{o['vs_brute']:.1e}", f"{c['vs_brute']:.1e}", str(c["jacobians"] or 0),
                     ("steady" if c["steady"] else "NOT steady") + ("" if orbit else " (no orbit: no recovery)")
                     + ("" if counted else " (not in the goal)")])
        data.append({"scene": label, "counted": counted, "periodic_orbit": bool(orbit), **res})
        ctx.log(f"  {label}: periods {o['periods']:.0f} -> {c['periods']:.0f} (brute {b['periods']})")
    counted_rows = [d for d in data if d["counted"] and d["periodic_orbit"]]
    base_worst = max(d["baseline"]["periods"] for d in counted_rows)
    return Outcome(
        figure=f"max {worst:.0f} periods; vs brute <= {max(d['current']['vs_brute'] for d in counted_rows):.1e}",
        target=f"<= {PERIOD_GOAL} periods on every scene, A_1 and E_ts within {ACCURACY_GOAL:g} of brute force",
        baseline=f"max {base_worst:.0f} periods", met=worst <= PERIOD_GOAL and ok_acc and all_steady,
        headers=["scene", "periods before", "periods now", "brute", "ms before", "ms now", "ms brute",
                 "before vs brute", "now vs brute", "Jacobians now", "verdict"],
        rows=rows, data={"scenes": data, "baseline_commit": BASELINE_COMMIT, "repeat": ctx.repeat},
        notes=[f"before: springnet/afm/shooting.py at {BASELINE_COMMIT} (Newton, finite-difference Jacobians, the "
               "integrator's step carried between period maps, two confirmation windows); now: Anderson "
               "acceleration then Newton from one Jacobian, a deterministic period map, the confirmation window "
               "against the orbit's own period (docs/numerics.md); every period counted; ms: run_time_s, medians"])


# ---------------------------------------------------------------------------- item 3: process overhead
EAGER = ("import springnet.api, springnet.results, springnet.io.columns, springnet.fitting.api, scipy.optimize\n"
         "from springnet.io.units import ureg\nureg()\n")


def _cli(argv, eager=False, cpu=None):
    """Wall seconds of one ``springnet ARGV`` process (optionally after the former eager imports); its
    CPU seconds (user + system) are appended to ``cpu``."""
    # as the console script runs it: main() reads sys.argv (springnet = "springnet.cli:main")
    code = (EAGER if eager else "") + (f"import sys\nfrom springnet.cli import main\nsys.argv = ['springnet'] + {list(argv)!r}\n"
                                       "sys.exit(main())\n")
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, cwd=REPO)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"springnet {' '.join(argv)} exited {proc.returncode}: {proc.stderr.strip()[-500:]}")
    if cpu is not None:
        cpu.append(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)
    return wall


@goal("overhead", 3, "process overhead: springnet simulate (cached), presets, --help")
def goal_overhead(ctx):
    out = Path(tempfile.mkdtemp(prefix="springnet-goals-"))
    scene = str(REPO / "examples" / "sls_tapping.yaml")
    sim = ["simulate", scene, "--out", str(out / "run"), "--force", "-q"]
    _cli(sim)                                               # the kernel in the cache
    res = {}
    for eager in (False, True):
        outside, walls, inside, cpu, cpu_p, cpu_h = [], [], [], [], [], []
        for _ in range(ctx.repeat):
            w = _cli(sim, eager, cpu)
            s = json.loads((out / "run" / "summary.json").read_text())
            walls.append(w)
            inside.append(s["wall_time_s"])
            outside.append(w - s["wall_time_s"])
        res["eager" if eager else "now"] = {
            "simulate_outside_s": median(outside), "simulate_wall_s": median(walls),
            "simulate_wall_time_s": median(inside), "outside_samples_s": outside,
            # the run's CPU is at most its wall time: CPU - wall_time_s bounds the CPU outside it from below
            "simulate_cpu_s": median(cpu), "simulate_cpu_outside_min_s": median([c - i for c, i in zip(cpu, inside)]),
            "presets_s": median([_cli(["presets"], eager, cpu_p) for _ in range(ctx.repeat)]),
            "help_s": median([_cli(["--help"], eager, cpu_h) for _ in range(ctx.repeat)]),
            "presets_cpu_s": median(cpu_p), "help_cpu_s": median(cpu_h)}
    n, e = res["now"], res["eager"]
    rows = [["simulate: process wall - wall_time_s", f"{e['simulate_outside_s']:.2f}", f"{n['simulate_outside_s']:.2f}", "0.5"],
            ["simulate: process wall", f"{e['simulate_wall_s']:.2f}", f"{n['simulate_wall_s']:.2f}", "-"],
            ["simulate: wall_time_s (the run)", f"{e['simulate_wall_time_s']:.2f}", f"{n['simulate_wall_time_s']:.2f}", "-"],
            ["simulate: process CPU", f"{e['simulate_cpu_s']:.2f}", f"{n['simulate_cpu_s']:.2f}", "-"],
            ["simulate: process CPU - wall_time_s (>=)", f"{e['simulate_cpu_outside_min_s']:.2f}",
             f"{n['simulate_cpu_outside_min_s']:.2f}", "-"],
            ["presets", f"{e['presets_s']:.2f}", f"{n['presets_s']:.2f}", "0.4"],
            ["presets: CPU", f"{e['presets_cpu_s']:.2f}", f"{n['presets_cpu_s']:.2f}", "-"],
            ["--help", f"{e['help_s']:.2f}", f"{n['help_s']:.2f}", "0.4"],
            ["--help: CPU", f"{e['help_cpu_s']:.2f}", f"{n['help_cpu_s']:.2f}", "-"]]
    met = n["simulate_outside_s"] <= 0.5 and n["presets_s"] <= 0.4 and n["help_s"] <= 0.4
    return Outcome(figure=f"simulate {n['simulate_outside_s']:.2f} s outside, presets {n['presets_s']:.2f} s, "
                          f"--help {n['help_s']:.2f} s",
                   target="<= 0.5 s outside; presets, --help <= 0.4 s",
                   baseline=f"simulate {e['simulate_outside_s']:.2f} s, presets {e['presets_s']:.2f} s, "
                            f"--help {e['help_s']:.2f} s", met=met,
                   headers=["seconds (median)", "eager imports (before)", "now", "goal"], rows=rows, data=res,
                   notes=[f"scene {Path(scene).name}, kernel cached; medians of {ctx.repeat} processes; load "
                          f"{C.load_average()}"])


# ---------------------------------------------------------------------------- item 7: sweeps
def _sweep(model, exp, **kw):
    r0s, r0c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    res = model.run(exp, store=None, progress=False, **kw)
    wall = time.perf_counter() - t0
    r1s, r1c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = sum(getattr(r1, f) - getattr(r0, f) for r0, r1 in ((r0s, r1s), (r0c, r1c)) for f in ("ru_utime", "ru_stime"))
    runs = res.summary["runs"]
    return {"wall_s": wall, "cpu_s": cpu, "points": len(runs), "steady": sum(1 for r in runs if r.get("steady_state")),
            "periods": sum(r.get("periods") or 0 for r in runs),
            "setpoint_runs": sum(r.get("setpoint_runs") or 0 for r in runs)}


@goal("sweep_8x20", 7, "8 x 20 frequency x setpoint SLS sweep on 2 local workers", slow=True)
def goal_sweep(ctx):
    import springnet
    freqs = [25e3 + 25e3 * i for i in range(8)]
    sps = [round(0.1 + (0.95 - 0.1) * i / 19, 6) for i in range(20)]
    exp = {"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"},
           "vary": {"f0": [f"{f / 1e3:g} kHz" for f in freqs], "setpoint": sps}}
    m = springnet.load("sls")
    _sweep(m, {"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"},
               "vary": {"f0": ["75 kHz"], "setpoint": [0.8, 0.7]}}, workers=1)          # kernel in the cache
    res = {}
    for which in ("baseline", "current"):
        with method(which):
            res[which] = [_sweep(springnet.load("sls"), exp, workers=2) for _ in range(max(1, ctx.repeat_slow))]
    med = {w: {k: median([r[k] for r in rs]) for k in rs[0]} for w, rs in res.items()}
    c, b = med["current"], med["baseline"]
    rows = [[w, f"{v['wall_s']:.1f}", f"{v['cpu_s']:.1f}", f"{v['cpu_s'] / 2:.1f}", f"{v['steady']:.0f}/{v['points']:.0f}",
             f"{v['setpoint_runs']:.0f}", f"{v['periods']:.0f}"] for w, v in (("before", b), ("now", c))]
    return Outcome(figure=f"{c['wall_s']:.1f} s wall ({c['cpu_s']:.1f} s CPU; {b['cpu_s'] / c['cpu_s']:.2f}x less CPU than before)",
                   target="<= 8 s wall on 2 workers", baseline=f"{b['wall_s']:.1f} s wall ({b['cpu_s']:.1f} s CPU)",
                   met=c["wall_s"] <= 8.0 and c["steady"] == c["points"],
                   headers=["shooting", "wall s", "CPU s", "CPU/2 s", "steady", "tapping runs (targeting)", "periods (final runs)"],
                   rows=rows, data={"runs": res, "median": med},
                   notes=[f"load average {C.load_average()} (2 cores shared): wall is what the machine gave, "
                          "CPU/2 what an idle machine would take"])


@goal("sweep_dask", 7, "1000-point sweep on a local dask cluster: 2 workers against 1", slow=True)
def goal_dask(ctx):
    import springnet
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        return Outcome(figure="-", target=">= 1.8x", met=None, notes=["dask.distributed is not installed"])
    n = ctx.args.dask_points
    zs = [20e-9 + (85e-9 - 20e-9) * i / max(n - 1, 1) for i in range(n)]
    exp = {"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"}, "vary": {"z_c": zs}, "curves": False}
    warm = {"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"}, "vary": {"z_c": zs[:8]}, "curves": False}
    res = {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
                Client(cluster) as client:
            m = springnet.load("sls")
            m.run(warm, scheduler=client, store=None, progress=False)       # every worker loads its kernel
            t0, c0 = time.perf_counter(), time.process_time()
            r = m.run(exp, scheduler=client, store=None, progress=False)
            res[workers] = {"wall_s": time.perf_counter() - t0, "points": len(r.summary["runs"]),
                            "steady": sum(1 for x in r.summary["runs"] if x.get("steady_state"))}
    # the same sweep sequentially in this process (no dask, no worker processes): the plain cost of the points
    m = springnet.load("sls")
    t0 = time.perf_counter()
    r = m.run(exp, workers=1, store=None, progress=False)
    res["in-process"] = {"wall_s": time.perf_counter() - t0, "points": len(r.summary["runs"]),
                         "steady": sum(1 for x in r.summary["runs"] if x.get("steady_state"))}
    ratio = res[1]["wall_s"] / res[2]["wall_s"]
    seq = res["in-process"]["wall_s"] / res[2]["wall_s"]
    names = {1: "dask, 1 worker", 2: "dask, 2 workers", "in-process": "sequential, in-process"}
    rows = [[names[w], f"{v['wall_s']:.1f}", f"{v['points'] / v['wall_s']:.1f}",
             f"{v['steady']}/{v['points']}"] for w, v in res.items()]
    return Outcome(figure=f"{ratio:.2f}x ({seq:.2f}x over the sequential in-process run)",
                   target=">= 1.8x over 1 worker",
                   baseline=f"1 worker {res[1]['wall_s']:.1f} s, in-process {res['in-process']['wall_s']:.1f} s",
                   met=ratio >= 1.8, headers=["cluster", "wall s", "points/s", "steady"], rows=rows,
                   data={"points": n, "results": res, "ratio": ratio},
                   notes=[f"{n} points (z_c 20..85 nm, sls, in tasks of up to 25 points (sweep.CHUNK_POINTS); the sequential in-process run is the other baseline); load average {C.load_average()}"])


# ---------------------------------------------------------------------------- item 5: solve_ivp
@goal("solve_ivp", 5, "compiled path vs solve_ivp DOP853 at E_ts error 1e-6, per preset scene", slow=True)
def goal_solve_ivp(ctx):
    path = RESULTS / "goals_work_precision.json"
    cmd = [sys.executable, str(HERE / "work_precision.py"), "--scenes", ",".join(PRESETS), "--json", str(path),
           "--no-cold-compile"] + ([] if ctx.args.full else ["--scipy-methods", "DOP853", "--repeat", "3"])
    ctx.log("  " + " ".join(Path(c).name if os.sep in c else c for c in cmd))
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=7200, cwd=REPO)
    if proc.returncode != 0 or not path.exists():
        raise RuntimeError(f"work_precision.py failed: {proc.stderr.strip()[-800:]}")
    wp = json.loads(path.read_text())
    rows, ratios = [], {}
    for sc in wp["scenes"]:
        g = sc.get("goals", {})
        w, c = g.get("wall", {}), g.get("cpu", {})
        ratios[sc["scene"]] = w.get("speedup_vs_dop853")
        rows.append([sc["scene"], C.fmt_s(w.get("compiled_time_at_target_s")), C.fmt_s(w.get("dop853_time_at_target_s")),
                     "-" if w.get("speedup_vs_dop853") is None else f"{w['speedup_vs_dop853']:.0f}x",
                     "-" if c.get("speedup_vs_dop853") is None else f"{c['speedup_vs_dop853']:.0f}x",
                     sc.get("error") or w.get("speedup_note") or ""])
    known = [v for v in ratios.values() if v]
    return Outcome(figure=f"min {min(known):.0f}x" if known else "-", target=">= 100x on every preset scene",
                   met=bool(known) and len(known) == len(ratios) and min(known) >= 100,
                   headers=["scene", "compiled s/period", "DOP853 s/period", "ratio (wall)", "ratio (CPU)", "note"],
                   rows=rows, data={"ratios": ratios, "work_precision_json": str(path.relative_to(REPO))},
                   notes=["benchmarks/work_precision.py " + ("(full)" if ctx.args.full else "--scipy-methods DOP853")
                          + ": same orbit, same periods, log-log interpolation on each method's Pareto front"])


# ---------------------------------------------------------------------------- the run
class Context:
    def __init__(self, args):
        self.args = args
        self.repeat = args.repeat
        self.repeat_slow = 1
        self.lines = []

    def log(self, text=""):
        print(text, flush=True)
        self.lines.append(text)


def load_goal_modules():
    """benchmarks/goals_kernels.py and every other benchmarks/goals_*.py: their @goal functions."""
    for path in sorted(HERE.glob("goals_*.py")):
        importlib.import_module(path.stem)


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", default=None, help="comma-separated goal names (default: all; --list shows them)")
    ap.add_argument("--list", action="store_true", help="list the goals and exit")
    ap.add_argument("--quick", action="store_true", help="skip the slow goals (sweeps, work-precision), 1 repeat")
    ap.add_argument("--full", action="store_true", help="work_precision.py with every solve_ivp method")
    ap.add_argument("--repeat", type=int, default=3, help="repeats of the cheap measurements (median; default 3)")
    ap.add_argument("--dask-points", type=int, default=1000, help="points of the dask sweep (default 1000)")
    ap.add_argument("--json", default=str(RESULTS / "goals.json"), help="output JSON (default %(default)s)")
    ap.add_argument("--blas-threads", type=int, default=1, help="pin BLAS threads before numpy loads (default 1)")
    a = ap.parse_args(argv)
    if a.quick:
        a.repeat = 1
    return a


def main(argv=None):
    args = parse_args(argv)
    if args.blas_threads:
        C.set_blas_threads(args.blas_threads)
    os.environ.setdefault("MPLBACKEND", "Agg")
    load_goal_modules()
    if args.list:
        for g in REGISTRY.values():
            print(f"{g.name:14s} item {g.item:3s} {g.title}{' (slow)' if g.slow else ''}")
        return 0
    names = [n.strip() for n in args.only.split(",")] if args.only else \
        [n for n, g in REGISTRY.items() if not (args.quick and g.slow)]
    unknown = [n for n in names if n not in REGISTRY]
    if unknown:
        print(f"unknown goal(s): {', '.join(unknown)} (known: {', '.join(REGISTRY)})", file=sys.stderr)
        return 2
    ctx = Context(args)
    ctx.log(f"springnet issue 11 goals, {C.now_iso()}, load {C.load_average()}, goals: {', '.join(names)}")
    out = {"benchmark": "goals", "date": C.now_iso(), "machine": C.machine_info(), "args": vars(args), "goals": {}}
    t_all = time.perf_counter()
    for name in names:
        g = REGISTRY[name]
        ctx.log(f"\n== {name} (issue 11 item {g.item}): {g.title}")
        t0 = time.perf_counter()
        try:
            res = g.func(ctx)
        except Exception as err:  # noqa: BLE001 - reported, the other goals still run
            ctx.log(traceback.format_exc())
            res = Outcome(figure=f"FAILED: {type(err).__name__}: {err}", target="-", met=None)
        took = time.perf_counter() - t0
        if res.rows:
            ctx.log(C.table(res.headers, res.rows))
        for note in res.notes:
            ctx.log(f"  note: {note}")
        ctx.log(f"  {name}: {res.figure} (target {res.target}; baseline {res.baseline}) -> "
                f"{'MET' if res.met else 'NOT MET' if res.met is not None else 'not decided'} [{took:.0f} s]")
        out["goals"][name] = {"item": g.item, "title": g.title, "figure": res.figure, "target": res.target,
                              "baseline": res.baseline, "met": res.met, "seconds": took, "table":
                              {"headers": res.headers, "rows": res.rows}, "notes": res.notes, "data": res.data}
    ctx.log("\n== summary")
    ctx.log(C.table(["goal", "item", "measured", "baseline (same run)", "target", "met"],
                    [[n, v["item"], v["figure"], v["baseline"], v["target"],
                      "yes" if v["met"] else "no" if v["met"] is not None else "-"] for n, v in out["goals"].items()]))
    out["total_s"] = time.perf_counter() - t_all
    out["load_average_end"] = C.load_average()
    out["printed"] = ctx.lines
    path = C.write_json(args.json, out)
    print(f"\ntotal {out['total_s']:.0f} s; wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
