"""Sweeps: a grid of tapping runs over setpoint, z_c, cantilever keys (f0, k, Q1, free_amplitude), tip
keys (R, hamaker, a0) and any model parameter (paper Figs. 6-10).

A vary name is plain where unambiguous, or spelled out: ``cantilever.k``, ``tip.R``, ``parameters.k``;
values are converted to SI with the unit of what they set. Each finished point is stored in the store
folder as it completes (an interrupted sweep resumes; a point's key covers the model, the base block
and the whole grid). A point whose run fails (SpringnetError) is marked failed in its row, not stored,
and the sweep goes on."""
from __future__ import annotations

import copy
import itertools
import json
import math
import re
import sys
import time
from pathlib import Path

import numpy as np

from ..afm.cantilever import DEFAULT_Q
from ..afm.setpoint import secant_slope
from ..errors import SpringnetError, did_you_mean, location
from ..io.loader import LineDict, kind_of, shorten, where
from ..io.loader import plain as _plain
from ..io.model import apply_overrides, spec_digest
from ..io.units import implausible, quantity
from ..network.graph import build_network
from ..results import Result, _jsonable, atomic_write, make_folder, os_cause, with_warnings
from ..solver.budget import Budget, whole_budget
from .base import REGISTRY, Experiment, Field, note_bare, parse_value, register
from .tapping import CANTILEVER_FIELDS, TIP_FIELDS, Tapping, TipRun

CANTILEVER_KEYS = {"f0": "Hz", "k": "N/m", "free_amplitude": "m", "Q1": "", "drive_frequency": "Hz",
                   "free_amplitude_2": "m"}
TIP_KEYS = {"R": "m", "hamaker": "J", "a0": "m"}
EXPERIMENT_KEYS = {"setpoint": "", "z_c": "m", "velocity": "m/s", "dwell": "s"}    # tapping; ramp
BASE_TYPES = ("tapping", "ramp")
VARY_NAME = re.compile(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)?")     # setpoint, f0, cantilever.k, parameters.k_e
SUMMARY_COLUMNS = ["amplitude", "phase_deg", "setpoint", "dissipated_energy", "dashpot_dissipation", "vdw_work",
                   "cleveland_dissipation", "virial", "virial_estimate", "max_force", "max_reaction",
                   "max_indentation", "contact_fraction", "z_c", "steady_state", "periods"]
# a bimodal drive's (in sweep.csv when the runs have them)
BIMODAL_COLUMNS = ["amplitude_2", "phase_2_deg", "setpoint_2", "virial_2", "cleveland_dissipation_2", "mode2_tip_work"]
# a sweep of force ramps (base type: ramp): the columns of sweep.csv
RAMP_COLUMNS = ["max_force", "adhesion_force", "hysteresis_energy", "dashpot_dissipation", "vdw_work", "jump_losses",
                "cantilever_damping", "stored_energy_change", "energy_balance_residual", "max_indentation",
                "contact_time_s", "snap_in_base", "pull_off_base", "pull_off_force",
                "hertz_modulus", "dwell_force_start", "dwell_force_end"]          # (over a material)


@register
class Sweep(Experiment):
    """A grid of tapping runs (or force ramps): the base block with every combination of the vary values."""
    name = "sweep"
    fields = {
        "base": Field(None, None, kind="mapping", required=True, fields=Tapping.fields,
                      doc="a tapping experiment block (type: tapping may be left out), or a ramp block (type: ramp)"),
        "vary": Field(None, None, kind="mapping", required=True, doc="e.g. {f0: [25 kHz, 75 kHz], setpoint: [0.4, 0.8]}"),
        "curves": Field(None, True, kind="bool", doc="keep each run's force-distance curve (for --plot)"),
    }
    needs_network = False

    def parse(self, raw, file=None):
        p = super().parse(raw, file)
        base = p["base"]

        def refuse(problem, block, key=None):
            loc = where(block, key, file)
            if loc["line"] is None and loc["file"] == file:
                loc = where(raw, "base", file)
            raise SpringnetError(problem, context="experiment sweep", **loc)

        if not isinstance(base, dict):
            refuse(f"base: must be a tapping experiment block (a mapping), not {kind_of(base)}", raw, "base")
        btype = base.get("type", "tapping")
        if btype not in BASE_TYPES:
            refuse(f"base: type must be tapping or ramp, not {kind_of(btype)}", base, "type")
        p["base_type"] = btype
        for key in ("cantilever", "tip"):          # the blocks a point's values go into
            if base.get(key) is not None and not isinstance(base[key], dict):
                refuse(f"base: {key}: must be a mapping, not {kind_of(base[key])}", base, key)
        base = LineDict({k: v for k, v in base.items() if k != "type" or btype != "tapping"}) \
            if not isinstance(base, LineDict) else base
        p["base_raw"] = base
        _note_base(base, btype, file)
        vary = p["vary"]
        if not isinstance(vary, dict) or not vary:
            refuse("vary: must map names to lists of values", raw, "vary")
        for key, values in vary.items():
            if not (isinstance(key, str) and VARY_NAME.fullmatch(key)):
                refuse(f"vary: '{shorten(key)}' is not a name such as setpoint, z_c, f0, cantilever.k, tip.R or "
                       "parameters.NAME", vary, key)
            if isinstance(values, list) and not values:
                refuse(f"vary: {key}: the list is empty, a grid of no points: give one value or more", vary, key)
        p["vary_raw"] = vary
        p["file_raw"] = file          # where the block was read (not in summary.json: a _raw key)
        return p

    def run(self, model, p, workers=None, scheduler=None, scheduler_timeout=10.0, store=None, progress=None):
        file = p.get("file_raw") or model.spec.experiment_file      # <api>: a block given in Python
        vary = p["vary_raw"]
        axes, labels, targets = {}, {}, {}
        for key, values in vary.items():
            loc = where(vary, key, file)
            vals = values if isinstance(values, list) else [values]
            targets[key] = self._target(model, key, loc["file"], loc["line"])
            axes[key] = [self._value(model, targets[key], key, v, loc["file"], loc["line"]) for v in vals]
            labels[key] = [v if isinstance(v, str) else f"{v:g}" for v in vals]     # as written, for messages
        names = list(axes)
        index = list(itertools.product(*[range(len(axes[k])) for k in names]))
        grid = [{k: axes[k][j] for k, j in zip(names, idx)} for idx in index]
        points = [", ".join(f"{k} = {labels[k][j]}" for k, j in zip(names, idx)) for idx in index]
        base = p["base_raw"]
        for given, label in zip(grid, points):      # bad input is an error before anything runs
            try:
                exp = self._experiment_for(base, given, targets)
                parsed = REGISTRY[exp["type"]].parse(exp, file)
            except SpringnetError as err:
                raise SpringnetError(f"sweep point {label}: {err.problem}", file=err.file, line=err.line,
                                     context=err.context) from None
        warned = self._implausible(vary, axes, targets, parsed, file)
        from ..parallel import workers as checked
        workers = checked(workers, option="workers", default=1)     # (the command line has checked --workers)
        t0 = time.perf_counter()
        budget = whole_budget(parsed["solver"], len(grid), "sweep")
        tasks = [(i, given, _point_key(model.spec, _plain(base), given, axes)) for i, given in enumerate(grid)]
        store_dir = Path(store) if store else None
        results = {}
        if store_dir is not None:
            make_folder(store_dir)
            results = _stored_points(store_dir, tasks)
        resumed = len(results)
        # the model's class builds a point's model (the sweep is handed it: it does not import the API)
        payload = (model.spec, base, file, bool(p["curves"]), str(store_dir) if store_dir else None, targets,
                   type(model))
        # a chain keeps its finished points: they seed the continuation exactly as in an uninterrupted run
        chains = [c for c in _chains([(i, g, k, points[i], results.get(i)) for i, g, k in tasks])
                  if any(item[4] is None for item in c)]
        bar = _progress(len(tasks), resumed, progress)

        def finished(i, key, res):
            results[i] = res
            bar.update(1)

        mode = "sequential"
        try:
            if scheduler:
                mode = f"dask.distributed ({scheduler if isinstance(scheduler, str) else 'client'})"
                _run_dask(scheduler, scheduler_timeout, payload, chains, finished, budget)
            elif workers > 1 and len(chains) > 1:
                mode = f"{min(workers, len(_chunks(chains, workers)))} local processes"
                _run_processes(workers, payload, chains, finished, budget)
            else:
                cache = {}
                for chain in chains:
                    run_chain(payload, chain, cache, on_point=finished, budget=budget)
        except KeyboardInterrupt as err:
            # SIGINT/SIGTERM (cli.main): what is finished is in the store; hand back what a rerun keeps
            if store_dir is not None:       # (the workers are stopped by now)
                results.update(_stored_points(store_dir, tasks))
            err.partial = self._result(model, grid, points, axes, results, resumed, t0, mode, complete=False,
                                       units=_vary_units(model, targets), budget=budget, warnings=warned)
            raise
        finally:
            bar.close()
        res = self._result(model, grid, points, axes, results, resumed, t0, mode, units=_vary_units(model, targets),
                           budget=budget, warnings=warned)
        return res, {"method": f"tapping runs ({mode})", "states": []}

    def _result(self, model, grid, points, axes, results, resumed, t0, mode, complete=True, units=None, budget=None,
                warnings=()):
        """The sweep's Result from the finished points; ``units``: the SI unit of each vary name; ``budget``: the
        sweep's whole budget (its ``hit`` set here when points were not run for it); ``warnings``: on its input
        (implausible vary values)."""
        done = [i for i in range(len(grid)) if i in results]
        not_run = sum(1 for i in done if results[i].get("not_run"))
        if budget is not None and not_run:
            budget.hit = (f"{budget.describe()} was reached: {not_run} of {len(grid)} points not run (failed_points; "
                          "the same command again runs them)")
        runs = [results[i]["row"] for i in done]
        curves = [dict(results[i]["curve"], given=grid[i]) for i in done if results[i].get("curve")]
        failed = [dict(grid[i], point=points[i], error=results[i]["row"]["error"])
                  for i in done if results[i]["row"].get("failed")]
        non_steady = sum(1 for r in runs if not r.get("failed") and "steady_state" in r   # (a ramp has none)
                         and r.get("steady_state") is not True)
        columns = []
        for r in runs:
            for c in r:
                if c not in columns and not isinstance(r[c], (list, dict)):
                    columns.append(c)
        summary = {"runs": runs, "vary": {k: list(v) for k, v in axes.items()}, "points": len(grid),
                   "points_total": len(grid), "points_done": len(runs), "complete": complete,
                   "resumed_points": resumed, "computed_points": len(runs) - resumed,
                   "sweep_time_s": time.perf_counter() - t0, "parallel": mode,
                   "failed_points": failed, "non_steady_points": non_steady,
                   "all_steady": complete and not failed and non_steady == 0}
        summary["warnings"] = list(warnings)
        if budget is not None:
            summary["budget"] = budget.as_dict()
            if budget.hit:
                summary["warnings"].append(budget.hit)
        if not complete:        # (a finished sweep's summary is completed by Model._run)
            summary = with_warnings({"model": model.name, "experiment": self.name, **summary})
        units = units or {}
        res = Result("sweep", model.name, {}, summary,
                     extra_csv={"sweep.csv": {c: _column(runs, c) for c in columns}}, column_units=units,
                     summary_hints={f"{where}.{k}": u for where in ("vary", "runs", "failed_points")
                                    for k, u in units.items()})
        res.curves = curves
        return res

    def _implausible(self, vary, axes, targets, parsed, file) -> list:
        """The warnings on the vary values that are bare numbers io.units.PLAUSIBLE finds implausible (a
        ``z_c: [80, 90]`` is 80 m and 90 m), at the vary's line."""
        a01 = getattr(parsed.get("cantilever"), "free_amplitude", None)
        out = []
        for key, values in vary.items():
            _, name, unit = targets[key]
            for v, si in zip(values if isinstance(values, list) else [values], axes[key]):
                text = implausible(name, v, unit, si, a01)
                if text:
                    out.append(": ".join(x for x in (location(**where(vary, key, file)), "experiment sweep: vary", text)
                                         if x))
        return out

    def _target(self, model, key, file, line):
        """What a vary name sets: (where, name, SI unit) with where experiment, cantilever, tip or parameters.
        ``cantilever.k``, ``tip.R``, ``parameters.k`` spell it out; a plain name only where unambiguous."""
        params = model.spec.parameters
        tables = {"cantilever": CANTILEVER_KEYS, "tip": TIP_KEYS}
        head, dot, rest = str(key).partition(".")
        if dot:
            if head == "parameters" and rest in params:
                return ("parameters", rest, _parameter_unit(model, rest))
            if head in tables and rest in tables[head]:
                return (head, rest, tables[head][rest])
        elif key in EXPERIMENT_KEYS:
            return ("experiment", key, EXPERIMENT_KEYS[key])
        else:
            own = [w for w, t in tables.items() if key in t]
            if own and key in params:
                raise SpringnetError(f"sweep vary: '{key}' is ambiguous: the {own[0]}'s {key} or the model parameter "
                                     f"{key}; write {own[0]}.{key} or parameters.{key}", file=file, line=line)
            if own:
                return (own[0], key, tables[own[0]][key])
            if key in params:
                return ("parameters", key, _parameter_unit(model, key))
        allowed = (list(EXPERIMENT_KEYS) + [f"cantilever.{k}" for k in CANTILEVER_KEYS]
                   + [f"tip.{k}" for k in TIP_KEYS] + [f"parameters.{k}" for k in params])
        raise SpringnetError(f"sweep vary: unknown name '{key}'" + did_you_mean(key, allowed + list(params))
                             + f" (vary setpoint, z_c, a cantilever key ({', '.join(CANTILEVER_KEYS)}), a tip key "
                             f"({', '.join(TIP_KEYS)}) or a model parameter: {', '.join(params) or 'none'}; "
                             "cantilever.KEY, tip.KEY and parameters.NAME spell it out)", file=file, line=line)

    def _value(self, model, target, key, v, file, line):
        """A vary value in SI, checked against the unit of what it sets (a model parameter: also against the
        elements that use it, e.g. a dashpot's c must be positive)."""
        where, name, unit = target
        what = f"sweep vary {key}"
        try:
            value = quantity(v, unit, what=what)
        except SpringnetError as err:
            raise err.located(file=file, line=line) from None
        if where == "parameters" and model.network is not None:
            try:
                build_network(apply_overrides(model.spec.copy(), {name: value}, source="sweep vary"))
            except SpringnetError as err:
                raise SpringnetError(f"{what} = {v!r}: " + ": ".join(x for x in (err.context, err.problem) if x),
                                     file=file, line=line) from None
        return value

    def _experiment_for(self, base, given, targets):
        """The tapping (or ramp) block of one point: ``base`` (a copy, keeping its line numbers) with the point's
        values."""
        exp = copy.copy(base)
        cant = copy.copy(exp.get("cantilever") or {})
        tip = copy.copy(exp.get("tip") or {})
        for key, v in given.items():
            where, name, _ = targets[key]
            if where == "cantilever" and name == "Q1":
                Q = list(cant.get("Q") or DEFAULT_Q)
                Q[0] = v
                cant["Q"] = Q
            elif where == "cantilever" and name in ("free_amplitude", "free_amplitude_2") \
                    and isinstance(cant.get("free_amplitude"), list):
                pair = list(cant["free_amplitude"])       # a bimodal [A_01, A_02]: the entry varied
                pair[0 if name == "free_amplitude" else 1] = v
                cant["free_amplitude"] = pair
            elif where == "cantilever":
                cant[name] = v
            elif where == "tip":
                tip[name] = v
            elif where == "experiment":
                exp[name] = v       # setpoint: z_c (if any) is then only the first guess
        exp["cantilever"] = cant
        exp["tip"] = tip
        exp["type"] = base.get("type", "tapping")
        return exp


def _vary_units(model, targets):
    """The SI unit of each vary name ('1': dimensionless; None: a model parameter nothing fixes)."""
    known = None
    out = {}
    for key, (section, name, unit) in targets.items():
        if unit is None and section == "parameters":
            known = known if known is not None else model.parameter_units()
            unit = known.get(name)
        out[key] = None if unit is None else (unit or "1")
    return out


def _parameter_unit(model, name):
    """The unit of a model parameter: that of the element parameters that use it (None: any)."""
    if model.network is None:
        from ..network.static import UNITS
        return UNITS.get(name)
    units = {el.kind.params.get(p) for el in model.network.elements for p, ref in el.refs.items() if ref == name}
    units.discard(None)
    return units.pop() if len(units) == 1 else None


# ---------------------------------------------------------------------------- one point
def _num(v):
    if v is None:
        return np.nan
    if isinstance(v, bool):
        return float(v)
    try:
        return float(v)
    except (TypeError, ValueError):
        return np.nan


def _column(runs, c):
    """One sweep.csv column: text where a value is text (error), 0/1 for failed, else numbers (NaN if missing)."""
    vals = [r.get(c) for r in runs]
    if any(isinstance(v, str) for v in vals):
        return ["" if v is None else str(v) for v in vals]
    if c == "failed":
        return np.array([float(bool(v)) for v in vals])
    return np.array([_num(v) for v in vals])


def _note_base(base, btype, file):
    """A sweep's base block: its bare numbers noted for the plausibility warnings (experiments.base.note_bare),
    as a block of its own type would be (its keys, its cantilever and tip); a value that does not parse is
    refused when the points are parsed, at its line."""
    blocks = [(base, REGISTRY[btype].fields, "experiment sweep: base")]
    for key, fields in (("cantilever", CANTILEVER_FIELDS), ("tip", TIP_FIELDS)):
        if isinstance(base.get(key), dict):
            blocks.append((base[key], fields, f"experiment sweep: base: {key}"))
    for block, fields, context in blocks:
        for key, value in block.items():
            f = fields.get(key)
            if f is None or f.kind != "quantity":
                continue
            try:
                si = parse_value(value, f, key)
            except SpringnetError:
                continue
            note_bare(key, value, f, si, where(block, key, file), context)


def _point_key(spec, base, given, axes):
    """A point's store key: the model, the base block, the point's values and the whole grid (a point of
    another sweep is never mixed in)."""
    return spec_digest(spec, base=base, given=given, vary=axes)[:12]


POINT_FILES = "point-*"       # the store's files (points and their temporaries): what --force removes there


def _point_file(store, i, key):
    return Path(store) / f"point-{i:05d}-{key}.json"


def _stored_points(store, tasks):
    """The valid stored points of ``tasks`` (index -> point); anything else is recomputed. Removes the
    temporaries of points that were being written when a run was stopped."""
    for f in Path(store).glob(f".{POINT_FILES}.tmp"):       # (results.atomic_write's temporaries)
        f.unlink(missing_ok=True)
    out = {}
    for i, given, key in tasks:
        f = _point_file(store, i, key)
        try:
            res = json.loads(f.read_text())
        except FileNotFoundError:
            continue
        except (OSError, ValueError):
            res = None
        if _valid_point(res, key, given):
            out[i] = res
    return out


def _valid_point(res, key, given):
    if not isinstance(res, dict) or res.get("key") != key or not isinstance(res.get("row"), dict):
        return False
    row = res["row"]
    if "setpoint" in given and not all(isinstance(row.get(k), (int, float)) for k in ("setpoint", "z_c")):
        return False
    state = res.get("state")
    return state is None or (isinstance(state, list) and len(state) == 2 and isinstance(state[0], str)
                             and isinstance(state[1], list))


_WORKER_CACHE: dict = {}


def _chains(tasks):
    """Points that differ only in setpoint form a chain, run in order of decreasing setpoint so that
    each point starts from its neighbour's z_c and orbit (continuation). Points that differ only in z_c
    (no setpoint) form a chain too, in order of decreasing z_c, each point started from its neighbour's
    orbit where that reaches a cold start's orbit (TipRun.continues); such a chain is cut into contiguous
    runs of at most CHUNK_POINTS points (each starting cold), so that the workers share it."""
    groups = {}
    for item in tasks:
        given = item[1]
        along = "setpoint" if "setpoint" in given or "z_c" not in given else "z_c"
        rest = json.dumps({k: v for k, v in given.items() if k != along}, sort_keys=True, default=str)
        groups.setdefault((along, rest), []).append(item)
    chains = []
    for (along, _), items in groups.items():
        items.sort(key=lambda it: -it[1].get(along, 0.0))
        if along == "z_c":
            n = math.ceil(len(items) / CHUNK_POINTS)
            size = math.ceil(len(items) / n)
            chains += [items[k:k + size] for k in range(0, len(items), size)]
        else:
            chains.append(items)
    return chains


def store_point(store, i, key, res):
    if store is None:
        return
    text = json.dumps(_jsonable(res))
    atomic_write(_point_file(store, i, key), lambda fh: fh.write(text))     # a point is stored whole or not at all


def _failed_point(given, err, kind="tapping"):
    """The row of a point whose run failed: its values, NaN observables, failed and the message."""
    row = dict(given)
    if "setpoint" in given:
        row["setpoint_target"] = row.pop("setpoint")
    row.update({k: float("nan") for k in (RAMP_COLUMNS if kind == "ramp" else SUMMARY_COLUMNS + ["setpoint_runs"])})
    row.update(failed=True, error=str(err))
    return {"row": row, "failed": True}


def run_chain(payload, chain, cache=None, on_point=None, budget=None):
    """Run the points of one chain in order; store each as soon as it is done. Top level: it pickles.
    A point whose run fails (SpringnetError) is returned marked failed, not stored, and the chain goes on.
    ``budget``: the sweep's whole budget (each point runs on a part of it; once it is spent, the points left
    are returned failed, not run), or None (each point its own run's budget)."""
    spec, base, file, keep_curve, store, targets, make_model = payload
    cache = _WORKER_CACHE if cache is None else cache
    sweep = Sweep()
    out = []
    run = {"tr": None, "prev": [], "seed": None}   # the chain's TipRun, (setpoint, z_c) done, orbit to resume
    for i, given, key, label, done in chain:
        if done is not None:
            if "setpoint" in given:
                run["prev"].append((done["row"]["setpoint"], done["row"]["z_c"], done["row"].get("phase_deg")))
            run["seed"] = done.get("state")
            run["seed_z_c"] = done["row"].get("z_c")        # (the setpoint search continues from near z_c only)
            run["orbit"] = None             # a z_c chain's next point starts cold after a stored one
            continue
        exp_raw = sweep._experiment_for(base, given, targets)
        if budget is not None and budget.exhausted():
            res = _failed_point(given, f"not run: {budget.describe()} was reached", exp_raw["type"])
            res["not_run"] = True
            out.append((i, key, res))
            if on_point is not None:
                on_point(i, key, res)
            continue
        try:
            res = _run_point(spec, exp_raw, given, targets, file, keep_curve, cache, run, make_model,
                             budget=budget.part() if budget is not None else None)
        except SpringnetError as err:
            res = _failed_point(given, err, exp_raw["type"])
            if budget is not None and budget.exhausted():
                res["not_run"] = True        # stopped by the sweep's budget: run again by the same command
        else:
            res["key"] = key
            store_point(store, i, key, res)
        out.append((i, key, res))
        if on_point is not None:
            on_point(i, key, res)
    return out


def _run_point(spec, exp_raw, given, targets, file, keep_curve, cache, run, make_model, budget=None):
    """One point's row (and state, curve); ``make_model(spec)``: a model of a spec (springnet.api.Model, for
    a point that sets model parameters and is not in ``cache``); ``budget``: its part of the sweep's whole
    budget, or None (the run's own)."""
    params = {targets[k][1]: v for k, v in given.items() if targets[k][0] == "parameters"}
    mkey = (spec.name, json.dumps(_plain(spec.parameters), sort_keys=True, default=str),
            tuple(sorted((k, str(v)) for k, v in params.items())))
    if mkey not in cache:
        cache[mkey] = make_model(apply_overrides(spec.copy(), params, source="sweep vary") if params else spec)
    model = cache[mkey]
    if exp_raw["type"] == "ramp":
        return _ramp_point(model, exp_raw, given, file, keep_curve, budget)
    tp = Tapping().parse(exp_raw, file)
    if run["tr"] is None:
        run["tr"] = TipRun(model, tp["cantilever"], tp["tip"], tp["solver"], tp["steady"], tp["samples_per_period"])
        run["tr"].show_status = False          # the sweep's bar is the progress
        if budget is not None:
            budget.exclude(run["tr"].compile_time)      # deriving the scene is not the sweep's work
    tr = run["tr"]
    if run["seed"] is not None:
        tr.last_state = (run["seed"][0], np.array(run["seed"][1], dtype=float))
        tr.last_z_c = run.pop("seed_z_c", None)
        run["seed"] = None
    extra = {}
    z_c = tp["z_c"]
    prev = run["prev"]
    if "setpoint" in given:
        target = given["setpoint"]
        guess = None
        if prev:            # (setpoint, z_c) of the chain's points so far: z_c predicted along them
            guess = _predict_z_c(prev, target, tr.cant.free_amplitude)
        found = {}
        # the chain's last two points give the search its first Newton step's slope (afm.setpoint)
        z_c, evals = tr.z_c_for_setpoint(target, z_guess=guess if guess is not None else z_c,
                                         warm=bool(prev), results=found, budget=budget,
                                         neighbours=[(z, sp, ph) for sp, z, ph in prev[-2:]])
        extra = {"setpoint_runs": evals}
        summary, ts, _ = found[z_c]
        prev.append((summary["setpoint"], z_c, summary.get("phase_deg")))
    else:
        start = None
        last = run.get("orbit")     # a z_c chain's previous point: (z_c, summary, final state), docs/numerics.md
        if last is not None and "z_c" in given and tr.continues(z_c, last[0], last[1]):
            start = tr.predicted(last[2], last[1]["amplitude"], last[1]["amplitude"] + (z_c - last[0]))
        summary, ts = tr.tapping(z_c, record_samples=True, budget=budget, start=start)
        run["orbit"] = (z_c, summary, tr.last_state)
    row = {k: v for k, v in given.items()}
    if "setpoint" in given:
        row["setpoint_target"] = row.pop("setpoint")
    row.update({k: summary[k] for k in SUMMARY_COLUMNS + BIMODAL_COLUMNS if k in summary})
    row.update(extra)
    row["warnings"] = list(summary.get("warnings") or [])
    res = {"row": _jsonable(row), "time_s": summary["solver_stats"]["run_time_s"],
           "state": [tr.last_state[0], tr.last_state[1].tolist()]}
    if keep_curve and ts:
        # the resolved last period (afm.observables.resolved_period: every contact and release, dense near
        # the surface), else the timeseries' last period
        per = getattr(tr, "periods", {}).get(z_c, tr.last_period)
        if per and len(per["t"]) > 1:
            res["curve"] = {"tip": per["tip"].tolist(), "force": per["force"].tolist()}
        else:
            T = tp["cantilever"].period             # the drive's
            last = ts["t"] >= ts["t"][-1] - T
            res["curve"] = {"tip": ts["tip"][last].tolist(), "force": ts["force"][last].tolist()}
    return res


def _predict_z_c(prev, target, A01):
    """A setpoint chain's predictor: z_c at ``target`` from the chain's points (setpoint, z_c) so far, along the
    parabola through the last three (the secant of the last two, or the slope A01 from one, where they give
    no increasing curve: across a jump, or too few points)."""
    prev = [p[:2] for p in prev]
    slope = secant_slope(prev[-2], prev[-1], A01) if len(prev) > 1 else A01
    linear = prev[-1][1] + slope * (target - prev[-1][0])
    if len(prev) < 3:
        return linear
    (s0, z0), (s1, z1), (s2, z2) = prev[-3:]
    if len({s0, s1, s2}) < 3 or not all(0.1 * A01 < d < 10 * A01 for d in
                                         ((z1 - z0) / (s1 - s0), (z2 - z1) / (s2 - s1))):
        return linear
    # Newton's form of the parabola through the three points
    d1, d2 = (z1 - z0) / (s1 - s0), (z2 - z1) / (s2 - s1)
    dd = (d2 - d1) / (s2 - s0)
    return z2 + (target - s2) * (d2 + dd * (target - s1))


def _ramp_point(model, exp_raw, given, file, keep_curve, budget=None):
    """One force ramp of a sweep: its row (RAMP_COLUMNS) and its force against the base (at most 2000 rows)."""
    exp = REGISTRY["ramp"]
    p = exp.parse(exp_raw, file)
    if budget is not None:                  # the point's part of the sweep's budget
        p["solver"] = dict(p["solver"], max_wall_time=max(budget.wall_time, 1e-3))
    result = model._run(exp, p)
    summary, ts = result.summary, result.timeseries
    row = dict(given)
    row.update({k: summary[k] for k in RAMP_COLUMNS if k in summary})
    snap, pull = summary.get("snap_in") or {}, summary.get("pull_off") or {}
    row.update({"snap_in_base": snap.get("base"), "pull_off_base": pull.get("base"),
                "pull_off_force": pull.get("force_before")})
    row["warnings"] = list(summary.get("warnings") or [])
    res = {"row": _jsonable(row), "time_s": summary["solver_stats"]["run_time_s"], "state": None}
    if keep_curve and ts:
        every = max(1, ts["t"].size // 2000)
        res["curve"] = {"base": ts["base"][::every].tolist(), "force": ts["force"][::every].tolist(),
                        "leg": ts["leg"][::every].tolist()}
        if summary.get("indenter"):             # over a material: also the indentation in contact
            res["curve"]["indentation"] = np.where(ts["contact"] > 0, ts["indentation"], np.nan)[::every].tolist()
    return res


# ---------------------------------------------------------------------------- workers
CHUNK_POINTS = 25          # points per worker task at most, where the chains allow (less scheduling per point)


def _chunks(chains, workers):
    """The chains grouped into worker tasks: at least 4 tasks per worker (for balance), and tasks of at most
    CHUNK_POINTS points where that gives more; a chain is never split (its points continue each other)."""
    total = sum(len(c) for c in chains)
    n = max(1, min(len(chains), max(4 * max(int(workers or 1), 1), math.ceil(total / CHUNK_POINTS))))
    size = math.ceil(len(chains) / n)
    return [chains[k:k + size] for k in range(0, len(chains), size)]


def run_chains(payload, chains, deadline=None):
    """run_chain over several chains in one task (top level: it pickles). ``deadline``: the sweep's whole
    budget (_deadline), or None."""
    budget = None
    if deadline is not None:
        end, total, point, source = deadline
        budget = Budget(wall_time=total, what="sweep")
        budget.start -= total - (end - time.time())          # what is left of the sweep's budget
        budget.point_wall_time, budget.source = point, source
    out = []
    for chain in chains:
        out.extend(run_chain(payload, chain, budget=budget))
    return out


def _deadline(budget):
    """The sweep's budget as run_chains takes it (its end on the wall clock: the workers' processes, or
    machines, share no monotonic clock with this one)."""
    return None if budget is None else (time.time() + budget.remaining, budget.wall_time, budget.point_wall_time,
                                        budget.source)


def _run_processes(workers, payload, chains, finished, budget=None):
    from concurrent.futures import as_completed
    from ..parallel import Pool
    groups = _chunks(chains, workers)
    with Pool(min(workers, len(groups)), "sweep",
              note="the points finished are kept in the store: the same command again runs the rest") as pool:
        futs = [pool.submit(run_chains, payload, group, _deadline(budget)) for group in groups]
        for fut in as_completed(futs):
            for i, key, res in fut.result():
                finished(i, key, res)


def _distributed():
    from ..optional import require
    return require("distributed", "--scheduler")


def connect(scheduler, timeout=10.0):
    """A dask.distributed Client for ``scheduler`` (an address), or a one-line SpringnetError."""
    distributed = _distributed()
    from distributed.comm.addressing import get_address_host_port
    try:
        get_address_host_port(scheduler)
    except ValueError as err:
        raise SpringnetError(f"--scheduler {shorten(scheduler)}: {shorten(err, 200)}") from None
    try:
        return distributed.Client(scheduler, timeout=timeout)
    except (ValueError, TypeError) as err:           # an address dask cannot use (tls:// without a context, ...)
        raise SpringnetError(f"--scheduler {shorten(scheduler)}: {shorten(' '.join(str(err).split()), 200)}") from None
    except (OSError, TimeoutError) as err:
        cause = err
        while cause.__cause__ is not None or cause.__context__ is not None:
            cause = cause.__cause__ or cause.__context__
        text = os_cause(cause) if isinstance(cause, OSError) and cause.errno else str(cause)
        raise SpringnetError(f"could not reach the dask scheduler at {shorten(scheduler)} (tried for {timeout:g} s: "
                             f"{text})") from None


def _run_dask(scheduler, timeout, payload, chains, finished, budget=None):
    das_completed = _distributed().as_completed
    own = isinstance(scheduler, str)
    client = connect(scheduler, timeout) if own else scheduler
    futs = []
    try:
        try:
            workers = sum(client.nthreads().values()) or 1
        except Exception:  # noqa: BLE001 - a scheduler that cannot say: as many tasks as chains allow
            workers = len(chains)
        futs = [client.submit(run_chains, payload, group, _deadline(budget), pure=False)
                for group in _chunks(chains, workers)]
        for fut in das_completed(futs):
            for i, key, res in fut.result():
                finished(i, key, res)
    except BaseException:
        client.cancel(futs)
        raise
    finally:
        if own:
            client.close()


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


def _progress(total, done, progress):
    """The sweep's bar on stderr (counting resumed points, rating only those computed now): on a terminal,
    or when asked (springnet.progress)."""
    from .. import progress as shown
    if not shown.enabled(progress):
        return _NoBar()
    from tqdm import tqdm
    return tqdm(total=total, initial=done, desc="sweep", unit="point", file=sys.stderr)
