"""Benchmark: derivation + compilation time of springnet networks, and bench-run time of the presets.

    python benchmarks/derive.py [--repeat N] [--quick] [--json PATH] [--blas-threads K]

Cases
  * generalized Maxwell models with N = 1, 2, 5, 10, 20, 50 arms (``--quick``: N <= 10):
    equilibrium spring k_e = 10 N/m, arms k_i = 5 N/m with relaxation times spread
    log-uniformly over 0.1 us .. 10 us (as in the generalized_maxwell preset);
  * a random 20-node network (surface, ground, n1..n18): a random spanning tree plus
    ~15 extra edges, each a spring (0.1 .. 100 N/m) or a dashpot (1e-8 .. 1e-4 N s/m),
    log-uniform values, seeded numpy RNG; networks that springnet rejects (when built or
    derived) are regenerated with the next seed and reported;
  * every preset with a network: one relaxation (-5 nm at 20 us, 200 us) and one creep
    (-35 nN, 50 us) at tight tolerance (Radau, rtol 1e-10; ignored for linear phases, which
    are solved exactly), each on a fresh Model (first call, derivation included) and again
    on the same, warm Model.

Per derivation case and repetition: ``from_dict`` (build + validate), ``phase("held")`` and
``phase("free")`` (sympy derivation + lambdify, split into the two by timing wrappers around
``springnet.api.derive`` / ``compile_phase`` installed in this process only), their total,
and one warm relaxation run. sympy's global cache is cleared before every repetition, so each
one is a cold derivation as in a fresh process (one tiny warm-up derivation first absorbs
one-off import costs). Medians are quoted; one repetition that takes longer than
``--max-case-seconds`` ends the repetitions of that case (the slow ones get fewer).

Timings belong here, never in the tests. The machine may be noisy: compare ratios within one
run rather than absolute numbers across runs.
"""
from __future__ import annotations

import argparse
import sys
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402  (no numpy import at module level)

ARMS = (1, 2, 5, 10, 20, 50)
QUICK_MAX_ARMS = 10
RANDOM_NODES = 20
RANDOM_EXTRA_EDGES = 15
GOAL_ARMS = 50
GOAL_DERIVE_S = 10.0
GOAL_RELAX_S = 0.5
TIGHT = {"method": "Radau", "rtol": 1e-10}
RELAX = dict(displacement=-5e-9, t_step=20e-6, duration=200e-6)
CREEP = dict(force=-35e-9, duration=50e-6)
DEFAULT_JSON = Path(__file__).resolve().parent / "results" / "derive.json"


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3, help="repetitions per measurement (median quoted; default 3)")
    ap.add_argument("--quick", action="store_true", help=f"smoke run: N <= {QUICK_MAX_ARMS} arms only")
    ap.add_argument("--json", default=str(DEFAULT_JSON), help="where to write the results (default %(default)s)")
    ap.add_argument("--max-case-seconds", type=float, default=30.0,
                    help="stop repeating a case after one repetition slower than this (0: always --repeat; default 30)")
    ap.add_argument("--seed", type=int, default=0, help="first seed of the random network (default 0)")
    ap.add_argument("--blas-threads", type=int, default=None,
                    help="set OPENBLAS/OMP/MKL_NUM_THREADS before numpy loads (default: leave the environment alone)")
    ap.add_argument("--no-presets", action="store_true", help="skip the preset relaxation/creep runs")
    a = ap.parse_args(argv)
    if a.repeat < 1:
        ap.error("--repeat must be >= 1")
    return a


# -- instrumentation ---------------------------------------------------------
class Split:
    """Timing wrappers around springnet.api.derive / compile_phase (Model.phase calls exactly these)."""

    def __init__(self, api):
        self.last = {}
        self.ok = hasattr(api, "derive") and hasattr(api, "compile_phase")
        if not self.ok:
            return
        orig_derive, orig_compile = api.derive, api.compile_phase

        def derive(net, phase="held", *a, **kw):
            t0 = time.perf_counter()
            try:
                return orig_derive(net, phase, *a, **kw)
            finally:
                self.last[(phase, "derive")] = time.perf_counter() - t0

        def compile_phase(system):
            t0 = time.perf_counter()
            try:
                return orig_compile(system)
            finally:
                self.last[(getattr(system, "phase", "?"), "compile")] = time.perf_counter() - t0

        api.derive, api.compile_phase = derive, compile_phase

    def take(self, phase, what):
        return self.last.pop((phase, what), None)


# -- model generators --------------------------------------------------------
def maxwell_dict(n_arms: int) -> dict:
    """N-arm generalized Maxwell model (Prony series), tau_i log-spaced 0.1 us .. 10 us."""
    params = {"k_e": 10.0}
    elements = [{"type": "spring", "between": ["surface", "ground"], "k": "k_e"}]
    for i in range(1, n_arms + 1):
        tau = 10 ** (-7 + 2 * (i - 1) / (n_arms - 1)) if n_arms > 1 else 1e-6
        params[f"k{i}"] = 5.0
        params[f"c{i}"] = 5.0 * tau
        elements += [{"type": "spring", "between": ["surface", f"n{i}"], "k": f"k{i}"},
                     {"type": "dashpot", "between": [f"n{i}", "ground"], "c": f"c{i}"}]
    return {"name": f"gm{n_arms}", "parameters": params, "elements": elements}


def random_dict(seed: int, n_nodes: int = RANDOM_NODES, extra: int = RANDOM_EXTRA_EDGES) -> dict:
    """Random spanning tree over surface, ground, n1..n(n_nodes-2), plus ``extra`` random edges."""
    import numpy as np
    rng = np.random.default_rng(seed)
    nodes = ["surface", "ground"] + [f"n{i}" for i in range(1, n_nodes - 1)]
    order = [nodes[i] for i in rng.permutation(len(nodes))]
    edges = [(order[i], order[int(rng.integers(0, i))]) for i in range(1, len(order))]   # random recursive tree
    used = {frozenset(e) for e in edges}
    tries = 0
    while len(edges) < n_nodes - 1 + extra and tries < 10000:
        tries += 1
        a, b = (nodes[i] for i in rng.choice(len(nodes), size=2, replace=False))
        if frozenset((a, b)) in used:
            continue
        used.add(frozenset((a, b)))
        edges.append((a, b))
    elements = []
    for a, b in edges:
        if rng.random() < 0.5:
            elements.append({"type": "spring", "between": [a, b], "k": float(10 ** rng.uniform(-1, 2))})
        else:
            elements.append({"type": "dashpot", "between": [a, b], "c": float(10 ** rng.uniform(-8, -4))})
    return {"name": f"random{n_nodes}_s{seed}", "elements": elements}


# -- measurements ------------------------------------------------------------
def clear_sympy_cache():
    from sympy.core.cache import clear_cache
    clear_cache()


def measure_derive(springnet, split, label, data, repeat, max_case_s, extra=None):
    """Repeated cold build + derive/compile of both phases, then one warm relaxation."""
    keys = ("build", "held", "held_derive", "held_compile", "free", "free_derive", "free_compile", "total", "relax_warm")
    samples = {k: [] for k in keys}
    info = {}
    for rep in range(repeat):
        clear_sympy_cache()
        t0 = time.perf_counter()
        m = springnet.from_dict(data)
        t1 = time.perf_counter()
        ph = m.phase("held")
        t2 = time.perf_counter()
        pf = m.phase("free")
        t3 = time.perf_counter()
        for k, v in (("build", t1 - t0), ("held", t2 - t1), ("free", t3 - t2), ("total", t3 - t0),
                     ("held_derive", split.take("held", "derive")), ("held_compile", split.take("held", "compile")),
                     ("free_derive", split.take("free", "derive")), ("free_compile", split.take("free", "compile"))):
            samples[k].append(v)
        t4 = time.perf_counter()
        r = m.relaxation(**RELAX, solver=TIGHT)
        samples["relax_warm"].append(time.perf_counter() - t4)
        if rep == 0:
            info = {"elements": len(m.network.elements), "nodes": len(m.network.nodes) + 1,
                    "states_held": ph.n, "states_free": pf.n,
                    "state_names_held": list(ph.state_names), "state_names_free": list(pf.state_names),
                    "linear_held": ph.linear is not None, "linear_free": pf.linear is not None,
                    "implicit_held": bool(ph.implicit), "implicit_free": bool(pf.implicit),
                    "relax_solver": r.summary.get("solver", {}).get("method")}
        print(f"    {label}: repetition {rep + 1}/{repeat}: total {C.fmt_s(t3 - t0)} s "
              f"(held {C.fmt_s(t2 - t1)}, free {C.fmt_s(t3 - t2)}), warm relaxation {C.fmt_s(samples['relax_warm'][-1])} s",
              flush=True)
        if max_case_s and (t3 - t0) > max_case_s and rep + 1 < repeat:
            print(f"    {label}: {C.fmt_s(t3 - t0)} s > --max-case-seconds {max_case_s:g}: no more repetitions", flush=True)
            break
        del m, ph, pf, r
    out = {"case": label, **(extra or {}), **info, "timings_s": {k: C.stats(v) for k, v in samples.items()}}
    out["repetitions"] = out["timings_s"]["total"]["n"]
    return out


def random_network(springnet, seed0, max_attempts=50):
    """First seed >= seed0 whose random network springnet accepts (built and both phases derived)."""
    rejected = []
    for seed in range(seed0, seed0 + max_attempts):
        data = random_dict(seed)
        stage = "build"
        try:
            clear_sympy_cache()
            m = springnet.from_dict(data)
            stage = "phase held"
            m.phase("held")
            stage = "phase free"
            m.phase("free")
        except springnet.SpringnetError as err:
            reason = f"{stage}: {err}"
            rejected.append({"seed": seed, "stage": stage, "kind": "rejected (SpringnetError)", "reason": reason})
            print(f"    random network seed {seed} rejected ({reason})", flush=True)
            continue
        except Exception as err:  # noqa: BLE001 - not a clean rejection: a package bug, reported as such
            reason = f"{stage}: {type(err).__name__}: {err}"
            where = traceback.extract_tb(err.__traceback__)[-1]
            rejected.append({"seed": seed, "stage": stage, "kind": f"crash ({type(err).__name__})", "reason": reason,
                             "raised_at": f"{Path(where.filename).name}:{where.lineno} in {where.name}",
                             "floating_dashpot_clusters": floating_clusters(data, stage)})
            print(f"    random network seed {seed} CRASHED ({reason}, at {rejected[-1]['raised_at']})", flush=True)
            continue
        return seed, data, rejected
    raise RuntimeError(f"no acceptable random network in seeds {seed0}..{seed0 + max_attempts - 1}: {rejected}")


def floating_clusters(data, stage):
    """Dashpot-connected node groups joined to no fixed node by dashpots (diagnostic for crashes)."""
    from springnet.network.graph import Graph
    fixed = {"ground"} | ({"surface"} if stage == "phase held" else set())
    g = Graph()
    for e in data["elements"]:
        if e["type"] == "dashpot":
            g.add_edge(*e["between"])
    return [sorted(c) for c in g.components() if not c & fixed and len(c) > 1]


def measure_preset(springnet, name, repeat):
    """Relaxation and creep, first call on a fresh Model and second call on the same Model."""
    runs = {"relaxation": lambda m: m.relaxation(**RELAX, solver=TIGHT),
            "creep": lambda m: m.creep(**CREEP, solver=TIGHT)}
    out = {"preset": name, "experiments": {}}
    probe = springnet.load(name)
    try:
        ph, pf = probe.phase("held"), probe.phase("free")
    except springnet.SpringnetError as err:
        out["skipped"] = str(getattr(err, "problem", err))
        return out
    out.update(states_held=ph.n, states_free=pf.n, linear_held=ph.linear is not None,
               linear_free=pf.linear is not None, implicit_free=bool(pf.implicit))
    del probe, ph, pf
    for exp, fn in runs.items():
        s = {"load": [], "first": [], "warm": [], "first_wall_time_s": [], "warm_wall_time_s": [],
             "integration_first": [], "integration_warm": []}
        solver, error = None, None
        for _ in range(repeat):
            clear_sympy_cache()
            try:
                t0 = time.perf_counter()
                m = springnet.load(name)
                t1 = time.perf_counter()
                r1 = fn(m)
                t2 = time.perf_counter()
                r2 = fn(m)
                t3 = time.perf_counter()
            except Exception as err:  # noqa: BLE001 - a crashing run is a result of the benchmark too
                error = f"{type(err).__name__}: {err}"
                out.setdefault("tracebacks", {})[exp] = traceback.format_exc(limit=4)
                break
            s["load"].append(t1 - t0)
            s["first"].append(t2 - t1)
            s["warm"].append(t3 - t2)
            s["first_wall_time_s"].append(r1.summary.get("wall_time_s"))
            s["warm_wall_time_s"].append(r2.summary.get("wall_time_s"))
            s["integration_first"].append(r1.summary.get("solver", {}).get("integration_time_s"))
            s["integration_warm"].append(r2.summary.get("solver", {}).get("integration_time_s"))
            solver = r2.summary.get("solver")
        out["experiments"][exp] = {"timings_s": {k: C.stats(v) for k, v in s.items()}, "solver": solver,
                                   "error": error}
        status = error or f"first {C.fmt_s(C.median(s['first']))} s, warm {C.fmt_s(C.median(s['warm']))} s"
        print(f"    {name} {exp}: {status}", flush=True)
    return out


# -- report --------------------------------------------------------------------
def med(case, key):
    return case["timings_s"][key]["median"]


def derive_table(cases):
    rows = []
    for c in cases:
        rows.append([c["case"], c["elements"], f"{c['states_held']}/{c['states_free']}", c["repetitions"],
                     C.fmt_s(med(c, "build")),
                     C.fmt_s(med(c, "held")), C.fmt_s(med(c, "held_derive")), C.fmt_s(med(c, "held_compile")),
                     C.fmt_s(med(c, "free")), C.fmt_s(med(c, "free_derive")), C.fmt_s(med(c, "free_compile")),
                     C.fmt_s(med(c, "total")), C.fmt_s(med(c, "relax_warm"))])
    return C.table(["case", "elems", "states h/f", "n", "build", "held", "h:derive", "h:lambdify",
                    "free", "f:derive", "f:lambdify", "TOTAL", "relax warm"], rows,
                   title="Derive + compile, seconds (median of n cold repetitions; held/free = Model.phase(), "
                         "split into sympy derivation and lambdify)")


def scaling_table(cases):
    gm = [c for c in cases if c.get("arms")]
    rows, prev = [], None
    for c in gm:
        row = [c["arms"], C.fmt_s(med(c, "total")), C.fmt_s(med(c, "held")), C.fmt_s(med(c, "free"))]
        if prev is None:
            row += ["-", "-", "-"]
        else:
            ratio = med(c, "total") / med(prev, "total")
            ph = C.exponent(med(c, "held"), med(prev, "held"), c["arms"], prev["arms"])
            pf = C.exponent(med(c, "free"), med(prev, "free"), c["arms"], prev["arms"])
            row += [f"{ratio:.1f}x", "-" if ph is None else f"{ph:.2f}", "-" if pf is None else f"{pf:.2f}"]
        c["scaling_vs_previous"] = None if prev is None else {"previous_arms": prev["arms"], "total_ratio": ratio,
                                                              "held_exponent": ph, "free_exponent": pf}
        rows.append(row)
        prev = c
    return C.table(["arms N", "total", "held", "free", "total / prev", "held exp p", "free exp p"], rows,
                   title="Scaling of the generalized Maxwell cases (t ~ N^p between consecutive N, same run)")


def preset_table(presets):
    rows = []
    for p in presets:
        if "skipped" in p:
            rows.append([p["preset"], "-", "-", "-", "-", "-", "skipped: static sample law (no network)"])
            continue
        cells = [p["preset"], f"{p['states_held']}/{p['states_free']}"]
        notes = []
        for exp in ("relaxation", "creep"):
            e = p["experiments"][exp]
            if e["error"]:
                cells += ["ERROR", "ERROR"]
                notes.append(f"{exp}: {e['error']}")
                continue
            cells += [C.fmt_s(e["timings_s"]["first"]["median"]), C.fmt_s(e["timings_s"]["warm"]["median"])]
            method = (e["solver"] or {}).get("method", "?")
            notes.append(f"{exp[:5]}: " + ("exact" if method.startswith("exact") else method))
        rows.append(cells[:2] + cells[2:4] + cells[4:6] + ["; ".join(notes)])
    return C.table(["preset", "states h/f", "relax first", "relax warm", "creep first", "creep warm", "solver / notes"],
                   rows, align="lrrrrrl",
                   title="Preset runs, seconds (median; first = fresh Model incl. derivation, warm = second call; "
                         "relaxation -5 nm @ 20 us for 200 us, creep -35 nN for 50 us, Radau rtol 1e-10)")


def goals(cases, presets, quick):
    out = []
    gm = next((c for c in cases if c.get("arms") == GOAL_ARMS), None)
    g = {"goal": f"{GOAL_ARMS}-arm generalized Maxwell: build + derive/compile held + free under {GOAL_DERIVE_S:g} s",
         "limit_s": GOAL_DERIVE_S, "measured_s": med(gm, "total") if gm else None,
         "statistic": "median total" + (f" of {gm['repetitions']} repetitions" if gm else "")}
    g["status"] = ("not measured" + (" (--quick)" if quick else "")) if gm is None else \
        ("pass" if g["measured_s"] < GOAL_DERIVE_S else "fail")
    out.append(g)
    for which, label in (("warm", "warm Model (run only)"), ("first", "fresh Model (incl. derivation)")):
        timed, errors = [], []
        for p in presets:
            if "skipped" in p:
                continue
            e = p["experiments"]["relaxation"]
            if e["error"]:
                errors.append(p["preset"])
            else:
                timed.append((e["timings_s"][which]["median"], p["preset"]))
        worst = max(timed) if timed else (None, None)
        g = {"goal": f"every preset's relaxation (200 us, tight tolerance) under {GOAL_RELAX_S:g} s, {label}",
             "limit_s": GOAL_RELAX_S, "measured_s": worst[0], "worst_preset": worst[1],
             "statistic": f"max over presets of the median {which}-call time",
             "over_limit": sorted(n for t, n in timed if t >= GOAL_RELAX_S), "errored": errors}
        if not timed and not errors:
            g["status"] = "not measured"
        elif g["over_limit"]:
            g["status"] = "fail"
        elif errors:
            g["status"] = "error"
        else:
            g["status"] = "pass"
        out.append(g)
    for g in out:
        g["passed"] = g["status"] == "pass"
    return out


def goals_table(gs):
    rows = []
    for g in gs:
        extra = ""
        if g.get("worst_preset"):
            extra = f"worst: {g['worst_preset']}"
        if g.get("over_limit"):
            extra += f"; over: {', '.join(g['over_limit'])}"
        if g.get("errored"):
            extra += f"; errored: {', '.join(g['errored'])}"
        rows.append([g["goal"], C.fmt_s(g["measured_s"]), f"{g['limit_s']:g}", g["status"].upper(), extra])
    return C.table(["goal", "measured", "limit", "status", "notes"], rows, align="lrrll", title="Goals")


# -- main ----------------------------------------------------------------------
def main(argv=None):
    args = parse_args(argv)
    C.set_blas_threads(args.blas_threads)
    import springnet
    import springnet.api as api
    split = Split(api)

    started = time.perf_counter()
    load0 = C.load_average()
    machine = C.machine_info()
    print(f"springnet derive benchmark: python {machine['python']}, numpy {machine['numpy']}, "
          f"scipy {machine['scipy']}, sympy {machine['sympy']}, nproc {machine['nproc']}, "
          f"BLAS env {machine['blas_env'] or '(unset)'}, load avg {load0}", flush=True)

    # warm-up: one-off import and printer set-up costs stay out of the first case
    springnet.from_dict(maxwell_dict(1)).phase("free")

    arms = [n for n in ARMS if not args.quick or n <= QUICK_MAX_ARMS]
    cases = []
    print("\n-- generalized Maxwell", flush=True)
    for n in arms:
        cases.append(measure_derive(springnet, split, f"maxwell N={n}", maxwell_dict(n), args.repeat,
                                    args.max_case_seconds, extra={"kind": "generalized_maxwell", "arms": n}))

    print("\n-- random network", flush=True)
    seed, data, rejected = random_network(springnet, args.seed)
    rcase = measure_derive(springnet, split, f"random {RANDOM_NODES} nodes", data, args.repeat, args.max_case_seconds,
                           extra={"kind": "random", "seed": seed, "rejected": rejected,
                                  "spec": data})
    cases.append(rcase)

    presets = []
    if not args.no_presets:
        print("\n-- presets", flush=True)
        for p in springnet.presets():
            presets.append(measure_preset(springnet, p["name"], args.repeat))

    gs = goals(cases, presets, args.quick)

    def safe(fn, *a):
        try:
            return fn(*a)
        except Exception:  # noqa: BLE001 - a formatting bug must not lose the measurements
            return f"({fn.__name__} failed)\n" + traceback.format_exc()

    tables = [safe(derive_table, cases), safe(scaling_table, cases)]
    rej = "; ".join(f"seed {r['seed']}: {r['kind']}: {r['reason']}"
                    + (f" [{r['raised_at']}]" if r.get("raised_at") else "") for r in rejected) or "none"
    note = (f"random network: seed {seed}, {rcase['nodes']} nodes, {rcase['elements']} elements "
            f"({sum(e['type'] == 'spring' for e in data['elements'])} springs, "
            f"{sum(e['type'] == 'dashpot' for e in data['elements'])} dashpots); "
            f"rejected/crashed before it: {len(rejected)} ({rej})")
    if presets:
        tables.append(safe(preset_table, presets))
    tables.append(safe(goals_table, gs))

    print()
    for i, t in enumerate(tables):
        print(t)
        if i == 0:
            print(note)
        print()
    if not split.ok:
        print("note: springnet.api.derive/compile_phase not found; derive/lambdify split unavailable")

    elapsed = time.perf_counter() - started
    commit_end = C._git("rev-parse", "HEAD")
    if commit_end != machine.get("git_commit"):
        print(f"warning: the repository moved from {machine.get('git_commit')} to {commit_end} during the run "
              "(modules were imported at the start)")
    result = {
        "benchmark": "derive",
        "created": C.now_iso(),
        "argv": sys.argv[1:] if argv is None else list(argv),
        "config": {"repeat": args.repeat, "quick": args.quick, "max_case_seconds": args.max_case_seconds,
                   "seed": args.seed, "blas_threads": args.blas_threads, "arms": arms,
                   "random_nodes": RANDOM_NODES, "random_extra_edges": RANDOM_EXTRA_EDGES,
                   "relaxation": RELAX, "creep": CREEP, "solver": TIGHT,
                   "sympy_cache_cleared_before_each_repetition": True, "clock": "time.perf_counter",
                   "statistic": "median"},
        "machine": machine,
        "load_average_start": load0,
        "load_average_end": C.load_average(),
        "git_commit_end": commit_end,
        "elapsed_s": elapsed,
        "derive_cases": cases,
        "random_network": {"seed": seed, "rejected": rejected, "n_rejected": len(rejected)},
        "presets": presets,
        "goals": gs,
        "tables": tables,
    }
    path = C.write_json(args.json, result)
    print(f"wrote {path} ({elapsed:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
