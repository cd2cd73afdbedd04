"""Sweeps: a grid of tapping runs over setpoint, cantilever keys (f0, k, Q, free_amplitude), z_c and
any model parameter (paper Figs. 6-10)."""
from __future__ import annotations

import hashlib
import itertools
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from ..errors import SpringnetError, did_you_mean
from ..io.loader import LineDict
from ..io.units import quantity
from ..results import Result, _jsonable
from .base import Experiment, Field, register
from .tapping import Tapping, TipRun

CANTILEVER_KEYS = {"f0": "Hz", "k": "N/m", "free_amplitude": "m"}
TIP_KEYS = {"R": "m", "hamaker": "J", "a0": "m"}
SUMMARY_COLUMNS = ["amplitude", "phase_deg", "setpoint", "dissipated_energy", "dashpot_dissipation", "vdw_work",
                   "cleveland_dissipation", "virial", "virial_estimate", "max_force", "max_reaction",
                   "max_indentation", "contact_fraction", "z_c", "steady_state", "periods"]


@register
class Sweep(Experiment):
    name = "sweep"
    fields = {
        "base": Field(None, None, kind="mapping", required=True, doc="a tapping experiment block"),
        "vary": Field(None, None, kind="mapping", required=True, doc="e.g. {f0: [25 kHz, 75 kHz], setpoint: [0.4, 0.8]}"),
        "curves": Field(None, True, kind="bool", doc="keep each run's force-distance curve for plots"),
    }
    needs_network = False

    def parse(self, raw, file=None):
        p = super().parse(raw, file)
        base = p["base"]
        if not isinstance(base, dict):
            raise SpringnetError("sweep base: must be a tapping experiment block", file=file)
        btype = base.get("type", "tapping")
        if btype != "tapping":
            raise SpringnetError(f"sweep base: type must be tapping, not '{btype}'", file=file)
        base = LineDict({k: v for k, v in base.items() if k != "type"}) if not isinstance(base, LineDict) else base
        p["base_raw"] = base
        vary = p["vary"]
        if not isinstance(vary, dict) or not vary:
            raise SpringnetError("sweep vary: must map names to lists of values", file=file)
        p["vary_raw"] = vary
        return p

    def run(self, model, p, workers=None, scheduler=None, store=None, progress=None, _interrupt_after=None):
        file = model.spec.experiment_file
        vary = p["vary_raw"]
        axes = {}
        for key, values in vary.items():
            line = vary.line_of(key) if isinstance(vary, LineDict) else None
            vals = values if isinstance(values, list) else [values]
            axes[key] = [self._value(model, key, v, file, line) for v in vals]
        names = list(axes)
        grid = [dict(zip(names, point)) for point in itertools.product(*[axes[k] for k in names])]
        base_raw = _plain(p["base_raw"])
        t0 = time.perf_counter()
        tasks = [(i, given, _point_key(model.spec, base_raw, given)) for i, given in enumerate(grid)]
        results = {}
        store_dir = Path(store) if store else None
        if store_dir is not None:
            store_dir.mkdir(parents=True, exist_ok=True)
            for i, given, key in tasks:
                f = store_dir / f"point-{i:05d}-{key}.json"
                if f.exists():
                    try:
                        results[i] = json.loads(f.read_text())
                    except (OSError, ValueError):
                        pass       # a point being written when interrupted: recompute it
        resumed = len(results)
        payload = (model.spec, base_raw, file, bool(p["curves"]), str(store_dir) if store_dir else None)
        # a chain keeps its finished points: they seed the continuation exactly as in an uninterrupted run
        chains = [c for c in _chains([(i, g, k, results.get(i)) for i, g, k in tasks])
                  if any(item[3] is None for item in c)]
        bar = _progress(len(tasks), resumed, progress)

        def finished(i, key, res):
            results[i] = res
            bar.update(1)
            if _interrupt_after is not None and len(results) - resumed >= _interrupt_after:
                raise KeyboardInterrupt("sweep interrupted (test hook)")

        mode = "sequential"
        try:
            if scheduler:
                mode = f"dask.distributed ({scheduler if isinstance(scheduler, str) else 'client'})"
                _run_dask(scheduler, payload, chains, finished)
            elif (workers or 1) > 1 and len(chains) > 1:
                mode = f"{workers} local processes"
                _run_processes(workers, payload, chains, finished)
            else:
                cache = {}
                for chain in chains:
                    run_chain(payload, chain, cache, on_point=finished)
        finally:
            bar.close()
        runs = [results[i]["row"] for i in range(len(grid))]
        curves = [dict(results[i]["curve"], given=grid[i]) for i in range(len(grid)) if results[i].get("curve")]
        columns = []
        for r in runs:
            for c in r:
                if c not in columns:
                    columns.append(c)
        table = {c: np.array([_num(r.get(c)) for r in runs]) for c in columns}
        summary = {"runs": runs, "vary": {k: list(v) for k, v in axes.items()}, "points": len(runs),
                   "resumed_points": resumed, "computed_points": len(runs) - resumed,
                   "sweep_time_s": time.perf_counter() - t0, "parallel": mode,
                   "all_steady": all(r.get("steady_state") for r in runs)}
        res = Result("sweep", model.name, {}, summary, extra_csv={"sweep.csv": table})
        res.curves = curves
        return res, {"method": f"tapping runs ({mode})", "states": []}

    def _value(self, model, key, v, file, line):
        if key == "setpoint":
            return quantity(v, "", what="setpoint")
        if key == "z_c":
            return quantity(v, "m", what="z_c")
        if key in CANTILEVER_KEYS:
            return quantity(v, CANTILEVER_KEYS[key], what=key)
        if key in TIP_KEYS:
            return quantity(v, TIP_KEYS[key], what=key)
        if key == "Q1":
            return quantity(v, "", what=key)
        if key in model.spec.parameters:
            return v
        allowed = ["setpoint", "z_c", "Q1"] + list(CANTILEVER_KEYS) + list(TIP_KEYS) + list(model.spec.parameters)
        raise SpringnetError(f"sweep vary: unknown name '{key}'" + did_you_mean(key, allowed)
                             + f" (vary setpoint, z_c, a cantilever key {', '.join(CANTILEVER_KEYS)}, Q1, a tip key "
                             f"or a model parameter: {', '.join(model.spec.parameters) or 'none'})",
                             file=file, line=line)

    def _experiment_for(self, base, given):
        exp = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
        cant = dict(exp.get("cantilever") or {})
        tip = dict(exp.get("tip") or {})
        for key, v in given.items():
            if key in CANTILEVER_KEYS:
                cant[key] = v
            elif key == "Q1":
                Q = list(cant.get("Q") or [220, 450, 750])
                Q[0] = v
                cant["Q"] = Q
            elif key in TIP_KEYS:
                tip[key] = v
            elif key == "z_c":
                exp["z_c"] = v
        exp["cantilever"] = cant
        exp["tip"] = tip
        if "setpoint" in given:
            exp["setpoint"] = given["setpoint"]     # z_c (if any) is then only the first guess
        return exp

    def _model_for(self, model, given, cache):
        params = {k: v for k, v in given.items() if k in model.spec.parameters}
        if not params:
            return model
        key = tuple(sorted((k, str(v)) for k, v in params.items()))
        if key not in cache:
            from ..api import Model, apply_overrides
            cache[key] = Model(apply_overrides(model.spec.copy(), params))
        return cache[key]


# ---------------------------------------------------------------------------- one point
def _plain(obj):
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj


def _num(v):
    if v is None:
        return np.nan
    if isinstance(v, bool):
        return float(v)
    try:
        return float(v)
    except (TypeError, ValueError):
        return np.nan


def _point_key(spec, base, given):
    text = json.dumps({"model": spec.name, "parameters": _plain(spec.parameters),
                       "elements": [(e.type, e.a, e.b, _plain(e.raw)) for e in spec.elements],
                       "tip_force": spec.tip_force, "base": base, "given": given}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


_WORKER_CACHE: dict = {}


def _chains(tasks):
    """Points that differ only in setpoint form a chain, run in order of decreasing setpoint so that
    each point starts from its neighbour's z_c and orbit (continuation)."""
    groups = {}
    for item in tasks:
        given = item[1]
        rest = json.dumps({k: v for k, v in given.items() if k != "setpoint"}, sort_keys=True, default=str)
        groups.setdefault(rest, []).append(item)
    chains = []
    for items in groups.values():
        items.sort(key=lambda it: -it[1].get("setpoint", 0.0))
        chains.append(items)
    return chains


def store_point(store, i, key, res):
    if store is None:
        return
    f = Path(store) / f"point-{i:05d}-{key}.json"
    tmp = f.with_suffix(f".{os.getpid()}.tmp")
    tmp.write_text(json.dumps(_jsonable(res)))
    tmp.replace(f)                      # atomic: a point is stored whole or not at all


def run_chain(payload, chain, cache=None, on_point=None):
    """Run the points of one chain in order; store each as soon as it is done. Top level: it pickles."""
    from ..api import Model, apply_overrides
    spec, base_raw, file, keep_curve, store = payload
    cache = _WORKER_CACHE if cache is None else cache
    sweep = Sweep()
    out = []
    tr = None
    prev = []           # (setpoint, z_c) of the points done in this chain
    seed = None         # the orbit a finished point left (resume)
    for i, given, key, done in chain:
        if done is not None:
            if "setpoint" in given:
                prev.append((done["row"]["setpoint"], done["row"]["z_c"]))
            seed = done.get("state")
            continue
        params = {k: v for k, v in given.items() if k in spec.parameters}
        mkey = (spec.name, json.dumps(_plain(spec.parameters), sort_keys=True, default=str),
                tuple(sorted((k, str(v)) for k, v in params.items())))
        if mkey not in cache:
            cache[mkey] = Model(apply_overrides(spec.copy(), params)) if params else Model(spec)
        model = cache[mkey]
        exp_raw = sweep._experiment_for(base_raw, given)
        tp = Tapping().parse(dict(exp_raw, type="tapping"), file)
        if tr is None:
            tr = TipRun(model, tp["cantilever"], tp["tip"], tp["solver"], tp["steady"], tp["samples_per_period"])
        if seed is not None:
            tr.last_state = (seed[0], np.array(seed[1], dtype=float))
            seed = None
        extra = {}
        z_c = tp["z_c"]
        if "setpoint" in given:
            target = given["setpoint"]
            guess = None
            if prev:
                slope = ((prev[-1][1] - prev[-2][1]) / (prev[-1][0] - prev[-2][0])
                         if len(prev) > 1 and prev[-1][0] != prev[-2][0] else tr.cant.free_amplitude)
                guess = prev[-1][1] + slope * (target - prev[-1][0])
            found = {}
            z_c, evals = tr.z_c_for_setpoint(target, z_guess=guess if guess is not None else z_c,
                                             z_second=None if guess is None else guess + 1e-3 * tr.cant.free_amplitude,
                                             warm=bool(prev), results=found)
            extra = {"setpoint_runs": evals}
            summary, ts, _ = found[z_c]
            prev.append((summary["setpoint"], z_c))
        else:
            summary, ts = tr.tapping(z_c, record_samples=True)
        row = {k: v for k, v in given.items()}
        if "setpoint" in given:
            row["setpoint_target"] = row.pop("setpoint")
        row.update({k: summary[k] for k in SUMMARY_COLUMNS if k in summary})
        row.update(extra)
        res = {"row": _jsonable(row), "time_s": summary["solver_stats"]["run_time_s"],
               "state": [tr.last_state[0], tr.last_state[1].tolist()]}
        if keep_curve and ts:
            T = 1.0 / tp["cantilever"].f0
            last = ts["t"] >= ts["t"][-1] - T
            res["curve"] = {"tip": ts["tip"][last].tolist(), "force": ts["force"][last].tolist()}
        store_point(store, i, key, res)
        out.append((i, key, res))
        if on_point is not None:
            on_point(i, key, res)
    return out


def _worker_init():
    os.environ.setdefault("MPLBACKEND", "Agg")


def _run_processes(workers, payload, chains, finished):
    import multiprocessing as mp
    ctx = mp.get_context("fork" if sys.platform.startswith("linux") else "spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init) as ex:
        futs = [ex.submit(run_chain, payload, chain) for chain in chains]
        try:
            for fut in as_completed(futs):
                for i, key, res in fut.result():
                    finished(i, key, res)
        except BaseException:
            for f in futs:
                f.cancel()
            raise


def _run_dask(scheduler, payload, chains, finished):
    try:
        from distributed import Client, as_completed as das_completed
    except ImportError:
        raise SpringnetError("--scheduler needs dask.distributed (pip install 'springnet[distributed]')") from None
    own = isinstance(scheduler, str)
    client = Client(scheduler) if own else scheduler
    try:
        futs = [client.submit(run_chain, payload, chain, pure=False) for chain in chains]
        for fut in das_completed(futs):
            for i, key, res in fut.result():
                finished(i, key, res)
    finally:
        if own:
            client.close()


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


def _progress(total, done, progress):
    show = progress if progress is not None else sys.stderr.isatty()
    if not show:
        return _NoBar()
    from tqdm import tqdm
    return tqdm(total=total, initial=done, desc="sweep", unit="point", file=sys.stderr)
