"""``springnet.fit(...)``, ``springnet fit FILE`` and ``--compare``: one code path."""
from __future__ import annotations

import copy
import json
import math
import time
from pathlib import Path

import numpy as np

from .. import progress
from ..errors import SpringnetError
from ..io.loader import LineDict, LineList
from ..results import atomic_write, make_folder
from . import report
from .residuals import Problem, rms as rms_of
from .solve import optimise, statistics
from .spec import DATA_PARAMETERS, FitSpec, parse_fit, parameter_units

SIGMA_SANE = (1e-4, 1e4)      # a reduced chi-square outside this: the sigma columns are not the data's scatter


class FitResult:
    """The outcome of a fit: ``summary`` (what fit.json holds), ``values`` (fitted, SI), ``predictions``
    (the model on every data file's grid at the fitted values), the fit spec, and writers."""

    def __init__(self, spec: FitSpec, summary: dict, values: dict, predictions: list, jacobian, residuals):
        self.spec = spec
        self.summary = summary
        self.values = values
        self.predictions = predictions
        self.jacobian = jacobian
        self.residuals = residuals

    @property
    def converged(self) -> bool:
        return bool(self.summary["converged"])

    @property
    def identifiable(self) -> bool:
        return bool(self.summary["identifiable"])

    @property
    def standard_errors(self) -> dict:
        return {n: p["standard_error"] for n, p in self.summary["parameters"].items()}

    def text(self) -> str:
        """The terminal summary."""
        return report.terminal_summary(self.summary)

    def model_yaml(self) -> str:
        """fitted_model.yaml: a model file with the fitted values and the first data file's experiment."""
        return report.fitted_model_yaml(self)

    def model(self):
        """The fitted model (springnet.Model)."""
        from ..api import loads
        return loads(self.model_yaml(), filename="fitted_model.yaml")

    def to_json(self) -> str:
        return json.dumps(report.json_ready(self.summary), indent=2)

    def save(self, outdir, plot: bool = False) -> list:
        """fitted_model.yaml, the plots (``plot``) and fit.json (last) into ``outdir``."""
        outdir = make_folder(outdir)
        written = [atomic_write(outdir / "fitted_model.yaml", lambda fh: fh.write(self.model_yaml()))]
        if plot:
            from .plot import plot_fit
            written += plot_fit(self, outdir)
        self.summary["files"] = [p.name for p in written] + ["fit.json"]
        text = self.to_json()
        written.append(atomic_write(outdir / "fit.json", lambda fh: fh.write(text + "\n")))
        return written

    def __repr__(self):
        vals = ", ".join(f"{n}={v:.6g}" for n, v in self.values.items())
        return f"<FitResult {self.summary['model']}: {vals}; converged={self.converged}>"


def run_fit(spec: FitSpec, workers=1, show_progress=None) -> FitResult:
    """Fit ``spec`` (a parsed fit file): every start, then the statistics of the best."""
    from .. import __version__
    t0 = time.perf_counter()
    status = progress.Status(f"fit {spec.model.name}", show_progress) if progress.enabled(show_progress) else None
    problem = Problem(spec, workers=workers, jacobian=spec.jacobian, deadline=t0 + spec.max_wall_time,
                      status=status)
    try:
        n_res, p = problem.n_residuals, len(spec.free)
        if n_res <= p:
            raise SpringnetError(f"the data give {n_res} residuals for {p} free parameters; a fit needs more "
                                 "residuals than parameters", file=spec.file)
        runs, best = optimise(spec, problem)
        xb = runs[best]["x"]
        deadline, problem.deadline = problem.deadline, None      # the statistics are computed whatever the time
        st = statistics(spec, problem, xb, runs[best]["active"])
        preds = problem.predictions(xb)
        problem.deadline = deadline
    finally:
        problem.close()
        if status is not None:
            status.close()
    values = problem.values(xb)
    wall = time.perf_counter() - t0
    params = st["parameters"]
    J, r = st.pop("jacobian"), st.pop("residual_vector")
    data = []
    row = 0
    for e, g, pred, scale in zip(spec.data, problem.engines, preds, problem.scales):
        rms, wssr = {}, 0.0
        for o in e.observables:
            d = pred[o] - e.y[o]
            rms[o] = rms_of(d)
            wssr += float(np.sum(r[row:row + e.n] ** 2))
            row += e.n
        wssr = problem.ssr(wssr)
        data.append({"file": e.label, "experiment": e.kind, "points": e.n, "observables": list(e.observables),
                     "units": dict(e.units), "weight": e.weight,
                     "sigma": {o: ("column " + (f"sigma_{o}" if e.table.has(f"sigma_{o}") else "sigma"))
                               if e.sigma[o] is not None else "rms of the column" for o in e.observables},
                     "residual_rms": rms, "weighted_ssr": wssr, "engine": g.describe,
                     "ignored_columns": list(e.ignored)})
        if e.kind == "ramp":
            data[-1].update(_ramp_record(e, g))
    kinds = {g.kind for g in problem.engines}
    if kinds == {"linear"}:
        jac = "analytic"
    elif "linear" in kinds:
        jac = f"analytic and finite differences (step {problem.default_step():g})"
    else:
        jac = f"finite differences (step {problem.default_step():g} in the fit coordinates)"
    starts = []
    for k, rr in enumerate(runs):
        v0 = problem.values(rr["x0"])
        v1 = problem.values(rr["x"])
        starts.append({"start": rr["start"], "start_values": v0, "values": v1, "ssr": problem.ssr(2 * rr["cost"]),
                       "converged": rr["converged"], "reason": rr["message"], "evaluations": rr["evaluations"],
                       "jacobians": rr["jacobians"], "wall_time_s": rr["wall_time_s"]})
    warnings = [w for e in spec.data for w in e.warnings]
    warnings += _sigma_warnings(spec, problem, st, r)
    spread = _start_spread(spec, runs, best, params)
    for name, ratio in spread.items():
        warnings.append(f"starts that reach the best sum of squares disagree on {name} (max/min {ratio:.3g})")
    if spec.starts > len(runs):
        warnings.append(f"only {len(runs)} of {spec.starts} starts ran (the wall-time bound)")
    undetermined = [n for n, p_ in params.items() if not p_["identifiable"]]
    converged = bool(runs[best]["converged"])
    summary = {
        "springnet": __version__, "fit": spec.name, "fit_file": spec.file, "model": spec.model.name,
        "model_ref": spec.model_ref, "converged": converged, "reason": runs[best]["message"],
        "identifiable": not undetermined, "undetermined": undetermined,
        "parameters": params,
        "determined_combinations": st.pop("determined_combinations"),
        "fixed_parameters": {k: v for k, v in _fixed(spec).items()},
        "correlation": st.pop("correlation"),
        "statistics": st,
        "data": data,
        "starts": starts, "best_start": runs[best]["start"],
        "evaluations": {"residuals": problem.evaluations, "jacobians": problem.jacobians,
                        "finite_difference_vectors": problem.fd_evaluations, "model_runs": problem.model_runs},
        "wall_time_s": wall,
        "jacobian": jac,
        "optimizer": {"method": "scipy.optimize.least_squares (trf, bounds)",
                      "coordinates": {f.name: ("log" if f.log else "linear") for f in spec.free},
                      "tolerance": _tol(spec, problem), "max_evaluations": spec.max_evaluations,
                      "max_wall_time_s": spec.max_wall_time, "starts": spec.starts, "seed": spec.seed,
                      "workers": problem.workers},
        "warnings": warnings, "notes": list(problem.notes),
    }
    return FitResult(spec, summary, values, preds, J, r)


def _ramp_record(entry, engine):
    """What fit.json says of ramp data: the rows left out, the keys the data gave, how the model is read at
    the data's times and the reading's error estimate at the optimum (N; 0: the data's times are samples)."""
    from .residuals import ramp_sampling
    points, exact = ramp_sampling(entry)
    return {"left_out_rows": list(entry.left_out), "from_data": list(entry.params.get("filled_from_data", [])),
            "grid": "base position on each leg (times by the ramp's schedule)" if not entry.table.has("t")
            else "t",
            "ramp_points": points, "read_at": "the ramp's own samples" if exact else
            "linear interpolation between the ramp's samples within one phase",
            "interpolation_error_estimate": engine.interpolation_error}


def _sigma_warnings(spec, problem, st, r):
    """With sigma columns the residual variance is the reduced chi-square, near 1 when the sigmas are the
    data's scatter: far from it, they are not (a plain `sigma` header is SI: nN values read as N)."""
    with_sigma = [e.label for e in spec.data if any(e.sigma[o] is not None for o in e.observables)]
    ssr_n = float(np.sum(r ** 2))
    dof = st["degrees_of_freedom"]
    if not with_sigma or not ssr_n > 0 or not dof > 0:
        return []
    log10_v = (problem.log_ssr(ssr_n) - math.log(dof)) / math.log(10)      # exact beyond double precision
    if math.log10(SIGMA_SANE[0]) <= log10_v <= math.log10(SIGMA_SANE[1]):
        return []
    return [f"the residual variance (reduced chi-square) is {_power_of_ten(log10_v)} with the sigma columns of "
            f"{', '.join(with_sigma)}: the sigmas are about {_power_of_ten(-log10_v / 2)} times the scatter of the "
            "data about the fit (is each sigma in the unit of its header? a header without [unit] is SI)"]


def _power_of_ten(log10_value) -> str:
    """'3.3e-15' for a number given by its decimal logarithm (also beyond double precision)."""
    exponent = math.floor(log10_value)
    return f"{10 ** (log10_value - exponent):.2g}e{exponent:+d}"


def _tol(spec, problem):
    from .solve import _tolerance
    return _tolerance(spec, problem)


def _fixed(spec):
    from .spec import _build
    free = set(spec.free_names)
    if spec.model.is_static:
        from ..io.units import quantity
        from ..network.static import UNITS as STATIC_UNITS
        return {k: quantity(v, STATIC_UNITS.get(k), what=k) for k, v in spec.model.parameters.items() if k not in free}
    net = _build(spec.model)
    return {k: v for k, v in net.parameters.items() if k not in free}


def _start_spread(spec, runs, best, params):
    """Determined free parameters on which the starts that reach the best sum of squares disagree by more
    than three standard errors (several minima, or a valley the data do not close). Interchangeable arms are
    in one order already (fitting.symmetry); an undetermined parameter is reported as such instead."""
    if len(runs) < 2:
        return {}
    cbest = runs[best]["cost"]
    near = [r for r in runs if r["cost"] <= cbest * (1 + 1e-6) + 1e-300 and r["converged"]]
    out = {}
    for j, f in enumerate(spec.free):
        if not params[f.name]["identifiable"]:
            continue
        xs = np.array([r["x"][j] for r in near])
        if xs.size < 2:
            continue
        se = params[f.name]["relative_standard_error"] if f.log else None
        span = float(xs.max() - xs.min())
        limit = 3 * se if se is not None else 1e-3
        if f.log and span > max(limit, 1e-6):
            out[f.name] = math.exp(span)
    return out


# ---------------------------------------------------------------------------- the Python API
def fit(model, data, free, *, start=None, parameters=None, starts=1, seed=0, max_evaluations=1000,
        max_wall_time=600.0, jacobian="auto", fd_step=None, tolerance=None, workers=1, base_dir=None,
        name=None, progress=None) -> FitResult:
    """Fit free parameters of ``model`` to measured data; the same fit as ``springnet fit FILE``.

    model: a preset name or model file path, or a springnet.Model.
    data: a list of data files, each ``{"file": "relax.csv", "experiment": {"type": "relaxation",
        "displacement": "-5 nm"}}`` (``"weight"``, ``"columns"`` optional), or ``{"table": {"t [us]": [...],
        "force [nN]": [...]}, "experiment": {...}}`` with the columns themselves.
    free: ``{"k": ["0.1 N/m", "100 N/m"], ...}``: the parameters to fit and their bounds.
    start: first values (default: the geometric mean of each parameter's bounds); parameters: other
        parameter values (fixed); starts, seed, max_evaluations, max_wall_time, jacobian, fd_step,
        tolerance: as the fit file's fit: keys (docs/fitting.md); workers: processes for finite
        differences of AFM (sweep) data; base_dir: where relative file names are (default: the current
        folder); progress: a status line on stderr (default: when stderr is a terminal).

    Returns a FitResult: ``.values``, ``.standard_errors``, ``.summary`` (fit.json), ``.text()``,
    ``.model()`` (the fitted springnet.Model), ``.save(folder, plot=True)``.
    """
    from ..api import Model
    block = {"free": free, "data": data}
    options = {"start": start, "starts": starts, "seed": seed, "max_evaluations": max_evaluations,
               "max_wall_time": max_wall_time, "jacobian": jacobian, "fd_step": fd_step, "tolerance": tolerance}
    block.update({k: v for k, v in options.items() if v is not None})
    raw = {"fit": block}
    if parameters:
        raw["parameters"] = parameters
    raw["name"] = name or "fit"
    spec_model = None
    if isinstance(model, Model):
        spec_model = model.spec
    elif isinstance(model, str):
        raw["model"] = model
    else:
        raise SpringnetError(f"model must be a preset name, a model file or a springnet.Model, not "
                             f"{type(model).__name__}")
    spec = parse_fit(raw, "<fit>", base_dir, model=spec_model, api=True)
    return run_fit(spec, workers=workers, show_progress=progress)


# ---------------------------------------------------------------------------- --compare
class CompareResult:
    def __init__(self, rows, results, spec):
        self.rows = rows
        self.results = results          # name -> FitResult
        self.spec = spec

    @property
    def best(self):
        return self.rows[0]["model"] if self.rows else None

    def text(self) -> str:
        return report.compare_table(self.rows)

    def summary(self) -> dict:
        return {"criterion": "AIC", "ranking": self.rows, "best": self.best,
                "data": [e.label for e in self.spec.data], "fit_file": self.spec.file}

    def save(self, outdir, plot=False) -> list:
        outdir = make_folder(outdir)
        written = []
        for row in self.rows:
            if row["failed"]:
                continue
            sub = outdir / row["folder"]
            self.results[row["model"]].save(sub, plot=plot)
            written.append(sub)
        text = json.dumps(report.json_ready(self.summary()), indent=2)
        written.append(atomic_write(outdir / "compare.json", lambda fh: fh.write(text + "\n")))
        return written


SPRINGPOT_ALPHA = (0.02, 0.98)      # --compare: a candidate springpot's order, free within these bounds
SPRINGPOT_C_SPAN = (1e-3, 1e3)      # and its coefficient within these factors of the candidate's own value


def candidate_raw(raw, spec: FitSpec, candidate: str):
    """The fit file's mapping with ``model: candidate`` and its free parameters: the ones the fit file
    names, and every other parameter its elements use whose unit is that of a free parameter of the fit
    file (bounds: the widest of theirs), and a springpot's alpha and c_alpha (SPRINGPOT_ALPHA, SPRINGPOT_C_SPAN)
    when the fit file frees any model parameter. Other parameters keep the candidate's values."""
    from .spec import _model
    data = copy.deepcopy(raw)
    data["model"] = candidate
    data.pop("parameters", None)
    cspec, _ = _model(LineDict({"model": candidate}), spec.file, Path(spec.file).parent, None)
    by_name = {f.name: f for f in spec.free}
    by_unit = {}
    for f in spec.free:
        if f.data_parameter:
            continue
        lo, hi = by_unit.get(f.unit, (f.lower, f.upper))
        by_unit[f.unit] = (min(lo, f.lower), max(hi, f.upper))
    free = LineDict()
    fit = data["fit"]
    free.line = fit.line_of("free") if isinstance(fit, LineDict) else None
    units = parameter_units(cspec)
    fractional = {}                 # a springpot's parameters (named in parameters:) -> (bounds in SI)
    if cspec.is_static:
        used = list(cspec.parameters)
    else:
        from .spec import _build
        net = _build(cspec)
        used = list(net.parameters)
        for el in net.springpots:
            for key, (lo, hi) in (("alpha", SPRINGPOT_ALPHA), ("c_alpha", SPRINGPOT_C_SPAN)):
                name = el.refs.get(key)
                if name:
                    v = el.values[key]
                    fractional[name] = (lo, hi) if key == "alpha" else (v * lo, v * hi)
    frees_model = any(not f.data_parameter for f in spec.free)
    for f in spec.free:                       # the data's contact point and baseline: for every candidate
        if f.data_parameter:
            free[f.name] = LineList([f.lower, f.upper])
            free.key_lines[f.name] = f.line or free.line
    for name in used:
        if name in by_name:
            f = by_name[name]
            free[name] = LineList([f.lower, f.upper])
        elif name in fractional and frees_model:
            # a springpot's order and coefficient have no counterpart of their unit in a fit file of ordinary
            # elements: free in every candidate that has them (alpha within SPRINGPOT_ALPHA, c_alpha within
            # SPRINGPOT_C_SPAN of the candidate's value), so that fractional models compete on equal terms
            free[name] = LineList(list(fractional[name]))
        else:
            unit = units.get(name)
            if unit in by_unit and unit is not None:
                free[name] = LineList(list(by_unit[unit]))
        free.key_lines[name] = free.line
    if all(name in DATA_PARAMETERS for name in free):
        raise SpringnetError(f"--compare: model '{candidate}' has no parameter of the units the fit file frees "
                             f"({', '.join(sorted(str(u) for u in by_unit))})", file=spec.file)
    fit["free"] = free
    if isinstance(fit.get("start"), dict):
        kept = LineDict({k: v for k, v in fit["start"].items() if k in free})
        kept.key_lines = {k: fit["start"].line_of(k) for k in kept} if isinstance(fit["start"], LineDict) else {}
        if kept:
            fit["start"] = kept
        else:
            fit.pop("start")
    return data


def compare(raw, spec: FitSpec, candidates, workers=1, show_progress=None) -> CompareResult:
    """Fit every candidate model to the fit file's data; rank by AIC. Every candidate's fit file is checked
    first (a bad one is bad input); a candidate whose fit then fails is ranked last as failed, with its
    error, and the others are kept."""
    specs = []
    for cand in candidates:
        data = candidate_raw(raw, spec, cand)
        specs.append((cand, parse_fit(data, spec.file, Path(spec.file).parent)))
    results, rows = {}, []
    folders = set()
    for cand, cspec in specs:
        name = cspec.model.name
        key = name if name not in results and all(r["model"] != name for r in rows) else f"{name}_{len(rows) + 1}"
        try:
            res = run_fit(cspec, workers=workers, show_progress=show_progress)
        except SpringnetError as err:
            rows.append({"model": key, "candidate": cand, "folder": None, "free_parameters": len(cspec.free),
                         "failed": True, "error": str(err), "ssr": None, "aic": None, "aicc": None, "bic": None,
                         "converged": False, "identifiable": False, "undetermined": [], "values": None,
                         "wall_time_s": None, "evaluations": None})
            continue
        results[key] = res
        folder = Path(cand).stem if Path(cand).stem else key
        while folder in folders:
            folder += "_"
        folders.add(folder)
        st = res.summary["statistics"]
        rows.append({"model": key, "candidate": cand, "folder": folder, "free_parameters": st["free_parameters"],
                     "failed": False, "ssr": st["ssr"], "aic": st["aic"], "aicc": st["aicc"], "bic": st["bic"],
                     "converged": res.converged, "identifiable": res.identifiable,
                     "undetermined": res.summary["undetermined"],
                     "values": res.values, "wall_time_s": res.summary["wall_time_s"],
                     "evaluations": res.summary["evaluations"]["residuals"]})
    if not results:
        raise SpringnetError("--compare: every candidate's fit failed: "
                             + "; ".join(f"{r['model']}: {r['error']}" for r in rows))
    rows.sort(key=lambda r: (r["failed"], r["aic"] if r["aic"] is not None else math.inf))
    finite = [r["aic"] for r in rows if r["aic"] is not None]
    best = min(finite) if finite else None
    weights = [math.exp(-0.5 * (r["aic"] - best)) if r["aic"] is not None and best is not None else 0.0 for r in rows]
    total = sum(weights) or 1.0
    for i, (r, w) in enumerate(zip(rows, weights)):
        r["rank"] = i + 1
        r["delta_aic"] = (r["aic"] - best) if r["aic"] is not None and best is not None else None
        r["akaike_weight"] = w / total if best is not None and r["aic"] is not None else None
    return CompareResult(rows, results, spec)
