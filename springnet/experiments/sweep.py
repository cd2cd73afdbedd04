"""Sweeps: a grid of tapping runs over setpoint, cantilever keys (f0, k, Q, free_amplitude), z_c and
any model parameter (paper Figs. 6-10)."""
from __future__ import annotations

import itertools
import time

import numpy as np

from ..errors import SpringnetError, did_you_mean
from ..io.loader import LineDict
from ..io.units import quantity
from ..results import Result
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

    def run(self, model, p):
        file = model.spec.experiment_file
        vary = p["vary_raw"]
        axes = {}
        for key, values in vary.items():
            line = vary.line_of(key) if isinstance(vary, LineDict) else None
            vals = values if isinstance(values, list) else [values]
            axes[key] = [self._value(model, key, v, file, line) for v in vals]
        names = list(axes)
        grid = list(itertools.product(*[axes[k] for k in names]))
        runs = []
        t0 = time.perf_counter()
        base_raw = dict(p["base_raw"])
        curves = []
        model_cache = {}
        for point in grid:
            given = dict(zip(names, point))
            run_model = self._model_for(model, given, model_cache)
            exp_raw = self._experiment_for(base_raw, given)
            tap = Tapping()
            tp = tap.parse(dict(exp_raw, type="tapping"), file)
            tr = TipRun(run_model, tp["cantilever"], tp["tip"], tp["solver"], tp["steady"], tp["samples_per_period"])
            extra = {}
            z_c = tp["z_c"]
            if "setpoint" in given:
                z_c, evals = tr.z_c_for_setpoint(given["setpoint"], z_guess=z_c)
                extra = {"setpoint_runs": evals}
            summary, ts = tr.tapping(z_c, record_samples=True)
            row = {k: (v if k != "setpoint" else v) for k, v in given.items()}
            if "setpoint" in given:
                row["setpoint_target"] = row.pop("setpoint")
            row.update({k: summary[k] for k in SUMMARY_COLUMNS if k in summary})
            row.update(extra)
            runs.append(row)
            if p["curves"]:
                T = 1.0 / tp["cantilever"].f0
                last = ts["t"] >= ts["t"][-1] - T
                curves.append({"given": given, "tip": ts["tip"][last], "force": ts["force"][last],
                               "tip_velocity": np.gradient(ts["tip"][last], ts["t"][last])})
        columns = list(runs[0]) if runs else []
        table = {c: np.array([float(r[c]) if r.get(c) is not None else np.nan for r in runs]) for c in columns}
        summary = {"runs": runs, "vary": {k: list(v) for k, v in axes.items()}, "points": len(runs),
                   "sweep_time_s": time.perf_counter() - t0,
                   "all_steady": all(r.get("steady_state") for r in runs)}
        res = Result("sweep", model.name, {}, summary, extra_csv={"sweep.csv": table})
        res.curves = curves
        return res, {"method": "sequential tapping runs (solve_ivp)", "states": []}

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
            exp.pop("setpoint", None)
        elif exp.get("z_c") is None:
            exp["z_c"] = exp.get("z_c")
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
