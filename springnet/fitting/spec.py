"""The fit file (docs/fitting.md): a model, the parameters to fit with their bounds, and the data.

```yaml
model: sls                       # a preset or a path; parameters: may fix values, as in a scene file
parameters: {k_e: 7.5 N/m}
fit:
  free: {k: [0.1 N/m, 100 N/m], c: [1e-7 N*s/m, 1e-2 N*s/m]}    # bounds (positive: fitted in log)
  start: {k: 5 N/m}              # optional; default: the geometric mean of the bounds
  starts: 8                      # optional: several starts (the first from start:, then a Latin hypercube)
  data:
    - {file: relax.csv, experiment: {type: relaxation, displacement: -5 nm, t_step: 0 s}}
    - {file: creep.csv, experiment: {type: creep, force: -35 nN}, weight: 1}
```

Everything is checked before anything runs, with the file and line of the offending key
(springnet.io.loader keeps them); the data files are read here too (springnet.io.columns, springnet's one
CSV reader).
"""
from __future__ import annotations

import copy
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import SpringnetError, did_you_mean, unknown_key
from ..io.loader import LineDict, LineList, check_keys, expect_text, kind_of, line_of, load_yaml_file, shorten
from ..io.model import ModelSpec, check_static_law, spec_from_data
from ..network.static import UNITS as STATIC_UNITS
from ..io.units import human, quantity
from ..io.columns import DataTable, read_table, table_from_columns
from ..experiments.base import Field

TOP_KEYS = {
    "model": "the model to fit: a preset name or a model file (.yaml)",
    "parameters": "values of the model's parameters that differ from its file (the fixed ones, and others' defaults)",
    "fit": "what to fit: free parameters with bounds, the data, and how",
    "name": "a name for the fit (default: the fit file's name)",
    "description": "one line on what is fitted",
    "notes": "free text, ignored",
}
MIN_TOLERANCE = 1e-15            # scipy's least_squares refuses tolerances below machine epsilon
MAX_STARTS = 64
MAX_EVALUATIONS_LIMIT = 100_000
# how the fit runs: fit:'s other keys (the parser below and the JSON schema, springnet/io/schema.py, read them)
OPTIONS = {
    "starts": Field("", 1, kind="int", maximum=MAX_STARTS, doc="optimizer starts (1 to 64): the first from start:, "
                    "the others a Latin hypercube in the bounds"),
    "seed": Field("", 0, kind="int", maximum=2 ** 32 - 1, doc="seed of the Latin-hypercube starts"),
    "max_evaluations": Field("", 1000, kind="int", maximum=MAX_EVALUATIONS_LIMIT,
                             doc="work bound: residual evaluations per start"),
    "max_wall_time": Field("s", 600.0, doc="work bound: wall time of the whole fit"),
    "jacobian": Field(None, "auto", kind="str", choices=("auto", "analytic", "finite_differences"),
                      doc="auto (analytic for linear networks, finite differences otherwise), analytic or "
                          "finite_differences"),
    "fd_step": Field("", None, doc="finite-difference step, relative (in log of the parameter); default 1e-6, "
                                   "sweeps 1e-4"),
    "tolerance": Field("", None, doc=f"tolerance of the optimizer (ftol, xtol, gtol; at least {MIN_TOLERANCE:g}); "
                                     "default 1e-10, sweeps 1e-6"),
}
FIT_KEYS = {
    "free": "the parameters to fit, each with its bounds [lower, upper]",
    "start": "first values of free parameters (default: the geometric mean of the bounds)",
    "data": "the data files, each with the experiment that produced it",
    **{key: f.doc for key, f in OPTIONS.items()},
}
DATA_KEYS = {
    "file": "the CSV file (relative to the fit file)",
    "experiment": "the experiment that produced the data (relaxation, creep, dynamic, ramp or sweep)",
    "weight": "relative weight of the file's residuals (default 1)",
    "columns": "the observables to fit (default: every observable column of the file)",
}
API_DATA_KEYS = dict(DATA_KEYS, table="the data as columns, {'t [us]': [...], 'force [nN]': [...]} (Python only)")

FIT_EXPERIMENTS = ("relaxation", "creep", "dynamic", "ramp", "sweep")
GRID = {"relaxation": ("t", "s"), "creep": ("t", "s"), "dynamic": ("frequency", "Hz"), "ramp": ("t", "s")}
OBSERVABLES = {
    "relaxation": {"force": "N"},
    "ramp": {"force": "N"},
    "creep": {"surface": "m"},
    "dynamic": {"storage": "N/m", "loss": "N/m"},
    "sweep": {"amplitude": "m", "phase_deg": "deg", "dissipated_energy": "J", "virial": "J", "max_force": "N",
              "max_indentation": "m"},
}
FROM_DATA = {"relaxation": ("times", "points", "spacing"), "creep": ("times", "points", "spacing"),
             "dynamic": ("f_min", "f_max", "points", "frequencies")}
# free parameters of the data, not of the model (ramp data only): name -> (SI unit, meaning)
DATA_PARAMETERS = {
    "contact_point": ("m", "where the sample's surface lies on the data's base-position axis: the model's base is "
                           "the data's minus it"),
    "baseline": ("N", "a constant force offset of the data: the model's force plus it is compared with the data's"),
}
RAMP_FROM_DATA = ("from", "to", "velocity")      # a ramp's keys the data's t and base columns give when left out
BASE_TOLERANCE = 1e-3    # of the span: the data's base column must follow the ramp's schedule this closely
SWEEP_KEYS = {"type": "sweep", "base": "the tapping block every row of the data was run with",
              "vary": "the data's vary columns (default: those named like a vary name)"}
TEXT_COLUMNS = ("error",)         # the text columns springnet writes (sweep.csv)


@dataclass
class FreeParameter:
    name: str
    lower: float
    upper: float
    start: float
    unit: str | None               # SI unit ('' dimensionless, None: unknown)
    log: bool                      # fitted in log space (a positive lower bound)
    line: int | None = None
    data_parameter: bool = False   # a parameter of the data (DATA_PARAMETERS), not of the model

    def to_x(self, value):
        return math.log(value) if self.log else value / self.scale

    def from_x(self, x):
        return math.exp(x) if self.log else x * self.scale

    @property
    def scale(self) -> float:
        return max(abs(self.lower), abs(self.upper)) or 1.0

    def dvalue_dx(self, value):
        return value if self.log else self.scale

    def show(self, value, digits=4):
        return human(value, self.unit or "", digits)


@dataclass
class DataEntry:
    index: int                     # 1-based
    label: str                     # the file as shown (or <table N>)
    kind: str                      # relaxation | creep | dynamic | sweep
    params: dict                   # the experiment's parsed block (SI)
    raw_experiment: dict           # as written (for fitted_model.yaml)
    table: DataTable
    observables: list              # the columns fitted
    units: dict                    # observable -> SI unit
    shown_units: dict              # column -> unit text in the header
    y: dict                        # observable -> data (SI)
    sigma: dict                    # observable -> sigma (SI) or None
    weight: float = 1.0
    grid: np.ndarray | None = None            # t or frequency (SI), bench and dynamic
    grid_name: str | None = None
    points: list | None = None                # sweep: the vary values of every row
    vary_columns: dict | None = None          # sweep: vary name -> column
    targets: dict | None = None               # sweep: vary name -> (where, name, unit)
    base: dict | None = None                  # sweep: the tapping base block
    left_out: list = field(default_factory=list)   # ramp: rows of the file not fitted, and why
    interpolation: str = ""                   # ramp: how the model is read at the data's times
    ignored: list = field(default_factory=list)
    warnings: list = field(default_factory=list)   # columns that look meant but are not used, ...
    line: int | None = None

    @property
    def n(self) -> int:
        return self.table.rows

    @property
    def residual_count(self) -> int:
        return self.n * len(self.observables)


@dataclass
class FitSpec:
    name: str
    file: str
    model: ModelSpec
    model_ref: str
    free: list
    data: list
    starts: int = 1
    seed: int = 0
    max_evaluations: int = 1000
    max_wall_time: float = 600.0
    jacobian: str = "auto"
    fd_step: float | None = None
    tolerance: float | None = None
    description: str = ""
    source_text: str = ""

    @property
    def free_names(self):
        return [f.name for f in self.free]

    @property
    def model_free_names(self):
        """The free parameters of the model (not the data's contact point and baseline)."""
        return [f.name for f in self.free if not f.data_parameter]


# ---------------------------------------------------------------------------- reading
def load_fit_file(path) -> FitSpec:
    from ..io.columns import read_regular_file
    from ..io.loader import MAX_BYTES
    path = Path(path)
    read_regular_file(path, str(path), MAX_BYTES, "fit file")      # a FIFO or a device: refused, not read
    data = load_yaml_file(path)
    from ..io.loader import read_text
    spec = parse_fit(data, str(path), path.parent)
    spec.source_text = read_text(path)
    return spec


def parse_fit(data, file: str, base_dir: Path | None, *, model=None, api=False) -> FitSpec:
    """A FitSpec from the mapping of a fit file (``api``: a dict from Python; ``model``: a ModelSpec
    that replaces the ``model:`` key)."""
    if not isinstance(data, LineDict):
        data = _to_linedict(data)
    base_dir = Path(base_dir) if base_dir is not None else Path.cwd()
    required = ("fit",) if model is not None else ("model", "fit")
    check_keys(data, TOP_KEYS, file=file, required=required)
    spec, ref = _model(data, file, base_dir, model)
    fit = data["fit"]
    if not isinstance(fit, dict):
        raise SpringnetError(f"fit: must be a mapping with free: and data:, not {kind_of(fit)}", file=file,
                             line=data.line_of("fit"))
    if not isinstance(fit, LineDict):
        fit = _to_linedict(fit)
        fit.line = data.line_of("fit")
    check_keys(fit, FIT_KEYS, file=file, context="fit", required=("free", "data"))
    free = _free(fit, spec, file)
    _starts(fit, free, file)
    opts = _options(fit, file)
    entries = _data(fit, spec, free, file, base_dir, api)
    _data_parameters_used(free, entries, file)
    name = data.get("name") or Path(file).stem
    description = data.get("description") or ""
    for key, value in (("name", name), ("description", description)):
        expect_text(value, f"{key}:", file=file, line=data.line_of(key))
    return FitSpec(name=str(name), file=file, model=spec, model_ref=ref, free=free, data=entries,
                   description=str(description), **opts)


def _to_linedict(obj):
    if isinstance(obj, LineDict):
        return obj
    if isinstance(obj, dict):
        return LineDict({k: _to_linedict(v) for k, v in obj.items()})
    if isinstance(obj, (list, tuple)):
        return LineList(_to_linedict(v) for v in obj)
    return obj


def _model(data, file, base_dir, model):
    """The model spec (a scene over the named model, with the fit file's parameters: applied)."""
    if model is not None:
        spec = model.copy()
        params = data.get("parameters") or {}
        if not isinstance(params, dict):
            raise SpringnetError("parameters: must be a mapping of names to values", file=file,
                                 line=data.line_of("parameters"))
        for key, value in params.items():
            line = line_of(params, key)
            if key not in spec.parameters:
                raise SpringnetError(f"parameter '{shorten(key)}' is not a parameter of model '{spec.name}'"
                                     + did_you_mean(key, spec.parameters), file=file, line=line)
            spec.parameters[key] = value
            spec.parameter_lines[key] = (file, line)
        ref = spec.name
    else:
        if not isinstance(data["model"], str) or not data["model"]:
            raise SpringnetError(f"model: must be a preset name or a path, not {kind_of(data['model'])}", file=file,
                                 line=data.line_of("model"))
        scene = LineDict({k: data[k] for k in ("model", "parameters") if k in data})
        scene.line = data.line
        scene.key_lines = {k: data.line_of(k) for k in scene}
        spec = spec_from_data(scene, file, base_dir)
        ref = str(data["model"])
    spec.experiment = None
    spec.experiment_file = None
    _build(spec)
    return spec, ref


_NETWORKS: dict = {}


def _build(spec):
    """The network (or the static law) with the spec's values, checked; SpringnetError otherwise. Built
    networks are kept (by the digest of the model and its values): a fit checks its model at its bounds,
    and a script that fits many data sets to one model builds each network once. The fit only reads them."""
    from ..api import spec_digest
    from ..network.graph import build_network
    if spec.is_static:
        check_static_law(spec)
        return None
    key = spec_digest(spec, file=spec.file)
    if key not in _NETWORKS:
        net = build_network(spec)
        if len(_NETWORKS) >= 64:
            _NETWORKS.pop(next(iter(_NETWORKS)))
        _NETWORKS[key] = net
    return _NETWORKS[key]


def parameter_units(spec, net=None) -> dict:
    """The SI unit of every model parameter ('' dimensionless): that of the element parameters that use it,
    or of its quantity string, or the one a custom law implies (k3 in ``k3*e**3``: N/m^3; the dimension
    check's, springnet.network.dimensions); None when nothing fixes it."""
    if spec.is_static:
        return {name: STATIC_UNITS.get(name) for name in spec.parameters}
    from ..network import dimensions
    net = net if net is not None else _build(spec)
    return {name: ("" if unit == "1" else unit) for name, unit in dimensions.parameter_units(net, spec).items()}


def units_at(spec, values) -> dict:
    """:func:`parameter_units` of the model with ``values`` (name -> SI) for its parameters: a unit that depends
    on another parameter (a springpot's c_alpha, N*s^alpha/m or Pa*s^alpha, on alpha) is the one at those values."""
    s = spec.copy()
    for name, v in values.items():
        if name in s.parameters:
            s.parameters[name] = float(v)
    return parameter_units(s)


def _free(fit, spec, file):
    free_raw = fit["free"]
    fline = fit.line_of("free")
    if not isinstance(free_raw, dict) or not free_raw:
        raise SpringnetError("fit.free: must map parameter names to bounds, e.g. {k: [0.1 N/m, 100 N/m]}",
                             file=file, line=fline)
    units = parameter_units(spec, _build(spec))
    out = []
    for name, bounds in free_raw.items():
        line = line_of(free_raw, name) or fline
        where = {"file": file, "line": line, "context": f"fit.free {shorten(name)}"}
        data_parameter = isinstance(name, str) and name in DATA_PARAMETERS
        if data_parameter and name in spec.parameters:
            raise SpringnetError(f"'{name}' is both a parameter of model '{spec.name}' and the ramp data's "
                                 f"{name} (fit.free {name}: {DATA_PARAMETERS[name][1]}); rename the model's "
                                 "parameter", **where)
        if not data_parameter and name not in spec.parameters:
            raise SpringnetError(f"'{shorten(name)}' is not a parameter of model '{spec.name}'"
                                 + did_you_mean(name, list(spec.parameters) + list(DATA_PARAMETERS))
                                 + f" (its parameters: {', '.join(spec.parameters) or 'none'}; of ramp data: "
                                 f"{', '.join(DATA_PARAMETERS)})", **where)
        unit = DATA_PARAMETERS[name][0] if data_parameter else units.get(name)
        if not isinstance(bounds, list) or len(bounds) != 2:
            raise SpringnetError(f"bounds must be a list [lower, upper] such as [0.1 {unit or 'N/m'}, "
                                 f"100 {unit or 'N/m'}], not {kind_of(bounds)}", **where)
        try:
            lo, hi = (quantity(b, unit, what=w) for b, w in zip(bounds, ("the lower bound", "the upper bound")))
        except SpringnetError as err:
            raise err.located(**where) from None
        if not lo < hi:
            raise SpringnetError(f"the lower bound {human(lo, unit or '')} must be below the upper bound "
                                 f"{human(hi, unit or '')}", **where)
        log = lo > 0 and not data_parameter       # a shift and an offset: linear, whatever their bounds' sign
        start = math.sqrt(lo * hi) if log else 0.5 * (lo + hi)
        out.append(FreeParameter(name=name, lower=lo, upper=hi, start=start, unit=unit, log=log, line=line,
                                 data_parameter=data_parameter))
    _check_bounds(spec, [f for f in out if not f.data_parameter], file)
    return out


def _data_parameters_used(free, entries, file):
    """The data's free parameters (contact point, baseline) need ramp data to act on."""
    if any(e.kind == "ramp" for e in entries):
        return
    for f in free:
        if f.data_parameter:
            raise SpringnetError(f"fit.free {f.name}: {DATA_PARAMETERS[f.name][1]}; it needs ramp data (an entry of "
                                 "fit.data with experiment: {type: ramp, ...}), and this fit has none", file=file,
                                 line=f.line, context=f"fit.free {f.name}")


def _check_bounds(spec, free, file):
    """Every bound must be a value the model accepts (a dashpot's c > 0, a spring's k >= 0, ...): the model
    is built with all lower bounds, then all upper ones, and only on a refusal parameter by parameter."""
    for which in ("lower", "upper"):
        trial = spec.copy()
        for f in free:
            trial.parameters[f.name] = getattr(f, which)
        try:
            _build(trial)
            continue
        except SpringnetError:
            pass
        for f in free:
            trial = spec.copy()
            value = getattr(f, which)
            trial.parameters[f.name] = value
            try:
                _build(trial)
            except SpringnetError as err:
                raise SpringnetError(f"the {which} bound {human(value, f.unit or '')} is not a valid value: "
                                     f"{err.problem}", file=file, line=f.line,
                                     context=f"fit.free {shorten(f.name)}") from None
        trial = spec.copy()
        for f in free:
            trial.parameters[f.name] = getattr(f, which)
        try:
            _build(trial)
        except SpringnetError as err:
            raise SpringnetError(f"the model is not valid with every free parameter at its {which} bound: "
                                 f"{err.problem}", file=file, line=free[0].line, context="fit.free") from None


def _starts(fit, free, file):
    raw = fit.get("start")
    if raw is None:
        return
    if not isinstance(raw, dict):
        raise SpringnetError(f"fit.start: must map free parameters to values, not {kind_of(raw)}", file=file,
                             line=fit.line_of("start"))
    byname = {f.name: f for f in free}
    for name, value in raw.items():
        line = line_of(raw, name) or fit.line_of("start")
        if name not in byname:
            raise SpringnetError(f"'{shorten(name)}' is not a free parameter" + did_you_mean(name, byname)
                                 + f" (free: {', '.join(byname)})", file=file, line=line, context="fit.start")
        f = byname[name]
        try:
            v = quantity(value, f.unit, what=f"start {name}")
        except SpringnetError as err:
            raise err.located(file=file, line=line, context="fit.start") from None
        if not f.lower <= v <= f.upper:
            raise SpringnetError(f"{name} = {f.show(v)} lies outside its bounds [{f.show(f.lower)}, {f.show(f.upper)}]",
                                 file=file, line=line, context="fit.start")
        f.start = v


def _options(fit, file):
    out = {key: f.default for key, f in OPTIONS.items()}

    def number(key, unit="", integer=False, low=None, high=None, low_open=False):
        line = fit.line_of(key)
        try:
            v = quantity(fit[key], unit, what=f"fit.{key}")
        except SpringnetError as err:
            raise err.located(file=file, line=line) from None
        if integer and v != int(v):
            raise SpringnetError(f"fit.{key} = {kind_of(fit[key])} must be a whole number", file=file, line=line)
        if low is not None and (v <= low if low_open else v < low) or high is not None and v > high:
            rng = f"{'above' if low_open else 'at least'} {low:g}" + (f" and at most {high:g}" if high is not None else "")
            raise SpringnetError(f"fit.{key} = {kind_of(fit[key])} must be {rng}", file=file, line=line)
        return int(v) if integer else v

    for key, low in (("starts", 1), ("seed", 0), ("max_evaluations", 1)):
        if key in fit:
            out[key] = number(key, integer=True, low=low, high=OPTIONS[key].maximum)
    if "max_wall_time" in fit:
        out["max_wall_time"] = number("max_wall_time", unit="s", low=0, low_open=True)
    if "fd_step" in fit:
        out["fd_step"] = number("fd_step", low=0, low_open=True, high=0.1)
    if "tolerance" in fit:
        out["tolerance"] = number("tolerance", low=MIN_TOLERANCE, high=1e-2)
    if "jacobian" in fit:
        choices = OPTIONS["jacobian"].choices
        text = expect_text(fit["jacobian"], "fit.jacobian", file=file, line=fit.line_of("jacobian"))
        if text not in choices:
            raise SpringnetError(f"fit.jacobian = '{shorten(text)}' must be auto, analytic or finite_differences"
                                 + did_you_mean(text, choices), file=file, line=fit.line_of("jacobian"))
        out["jacobian"] = text
    return out


def _data(fit, spec, free, file, base_dir, api):
    items = fit["data"]
    dline = fit.line_of("data")
    if not isinstance(items, list) or not items:
        raise SpringnetError("fit.data: must be a non-empty list of {file: ..., experiment: {...}}", file=file,
                             line=dline)
    entries = []
    for i, item in enumerate(items):
        line = (items.line_of(i) if isinstance(items, LineList) else None) or dline
        ctx = f"fit.data[{i + 1}]"
        if not isinstance(item, dict):
            raise SpringnetError(f"must be a mapping such as {{file: relax.csv, experiment: {{type: relaxation, "
                                 f"displacement: -5 nm}}}}, not {kind_of(item)}", file=file, line=line, context=ctx)
        allowed = API_DATA_KEYS if api else DATA_KEYS
        for key in item:
            if key not in allowed:
                raise SpringnetError(unknown_key(shorten(key), allowed), file=file,
                                     line=line_of(item, key) or line, context=ctx)
        entries.append(_entry(i + 1, item, spec, free, file, base_dir, line, ctx, api))
    return entries


def _entry(index, item, spec, free, file, base_dir, line, ctx, api):
    def at(key):
        return line_of(item, key) or line

    if "file" in item and "table" in item:
        raise SpringnetError("give file: or table:, not both", file=file, line=line, context=ctx)
    if "table" in item:
        table = table_from_columns(item["table"], f"<table {index}>")
    elif "file" in item:
        text = expect_text(item["file"], "file:", file=file, line=at("file"), context=ctx)
        given = Path(text)
        path = given if given.is_absolute() else base_dir / given
        if given.is_absolute() or file.startswith("<"):
            shown = text                                   # as written (a fit from Python: relative to base_dir)
        else:
            shown = os.path.normpath(str(Path(file).parent / given))   # as a path from where the fit file was named
        table = read_table(path, shown)
    else:
        raise SpringnetError("missing key 'file' (the CSV file of the data)" + (" or 'table'" if api else ""),
                             file=file, line=line, context=ctx)
    raw = item.get("experiment")
    if raw is None:
        raise SpringnetError("missing key 'experiment' (the experiment that produced the data, e.g. "
                             "{type: relaxation, displacement: -5 nm})", file=file, line=line, context=ctx)
    if not isinstance(raw, dict):
        raise SpringnetError(f"experiment: must be a mapping with a type, not {kind_of(raw)}", file=file,
                             line=at("experiment"), context=ctx)
    eline = getattr(raw, "line", None) or at("experiment")
    kind = raw.get("type")
    if kind is None:
        raise SpringnetError(f"experiment: missing key 'type' ({', '.join(FIT_EXPERIMENTS)})", file=file,
                             line=eline, context=ctx)
    kind = expect_text(kind, "experiment type", file=file, line=line_of(raw, "type") or eline, context=ctx)
    if kind not in FIT_EXPERIMENTS:
        hint = " (a tapping run is a sweep with one row)" if kind in ("tapping", "prescribed") else ""
        raise SpringnetError(f"a fit's experiment type must be {', '.join(FIT_EXPERIMENTS[:-1])} or sweep, not "
                             f"'{shorten(kind)}'" + did_you_mean(kind, FIT_EXPERIMENTS) + hint,
                             file=file, line=line_of(raw, "type") or eline, context=ctx)
    ectx = f"{ctx} experiment {kind}"
    for key in FROM_DATA.get(kind, ()):
        if key in raw:
            grid = GRID[kind][0]
            raise SpringnetError(f"{key}: the data file's {grid} column gives the model's grid; leave {key} out",
                                 file=file, line=line_of(raw, key) or eline, context=ectx)
    weight = 1.0
    if "weight" in item:
        try:
            weight = quantity(item["weight"], "", what="weight")
        except SpringnetError as err:
            raise err.located(file=file, line=at("weight"), context=ctx) from None
        if not weight > 0:
            raise SpringnetError(f"weight = {weight:g} must be positive", file=file, line=at("weight"), context=ctx)
    entry = DataEntry(index=index, label=table.file, kind=kind, params={}, raw_experiment=raw, table=table,
                      observables=[], units={}, shown_units=dict(table.units), y={}, sigma={}, weight=weight,
                      line=line)
    where = {"file": file, "line": eline, "context": ectx}
    if kind == "sweep":
        _sweep_entry(entry, raw, spec, free, file, where)
    elif kind == "ramp":
        _ramp_entry(entry, raw, spec, file, where)
    else:
        _bench_entry(entry, raw, spec, file, where)
    _observables(entry, item, spec, file, at("columns"), ctx)
    return entry


def _need(table, name, kind):
    if not table.has(name):
        grid, _ = GRID.get(kind, (name, None))
        wants = {"relaxation": "t and force", "creep": "t and surface", "dynamic": "frequency and storage and/or loss"}
        raise SpringnetError(f"no column '{name}' (a {kind} data file has the columns {wants.get(kind, grid)}; "
                             f"its header names {', '.join(table.names)})", file=table.file, line=table.header_line)


def _bench_entry(entry, raw, spec, file, where):
    from ..experiments.base import REGISTRY
    kind = entry.kind
    table = entry.table
    gname, gunit = GRID[kind]
    _need(table, gname, kind)
    grid = table.column(gname, gunit)
    entry.grid, entry.grid_name = grid, gname
    block = copy.copy(raw) if isinstance(raw, LineDict) else _to_linedict(dict(raw))
    if kind in ("relaxation", "creep"):
        if np.min(grid) < 0:
            i = int(np.argmin(grid))
            raise SpringnetError(f"t = {grid[i]:g} s is negative (t = 0 is the start of the run; the step is at t_step)",
                                 file=table.file, line=table.lines[i])
        if "duration" not in block:                      # the run lasts as long as the data
            last = int(np.argmax(grid))
            block["duration"] = float(grid[last])
            try:
                t_step = quantity(raw.get("t_step", REGISTRY[kind].fields["t_step"].default), "s", what="t_step")
            except SpringnetError:
                t_step = None                                # the experiment's parser says what is wrong
            if t_step is not None and not grid[last] > t_step:
                raise SpringnetError(f"the data end at t = {grid[last]:g} s, not after the step at t_step = "
                                     f"{t_step:g} s: a {kind} fit needs data after the step (the run's duration is "
                                     "the data's last time)", file=table.file, line=table.lines[last])
        if spec.is_static:
            raise SpringnetError(f"model '{spec.name}' is a static sample law: it has no network for a {kind} "
                                 "experiment (fit it to sweep data)", **where)
        params = REGISTRY[kind].parse(block, file)
        if params["duration"] < np.max(grid):
            raise SpringnetError(f"duration = {params['duration']:g} s is shorter than the data (last t = "
                                 f"{np.max(grid):g} s)", file=file, line=line_of(raw, "duration") or where["line"],
                                 context=where["context"])
    else:
        if np.min(grid) <= 0:
            i = int(np.argmin(grid))
            raise SpringnetError(f"frequency = {grid[i]:g} Hz must be positive", file=table.file, line=table.lines[i])
        if spec.is_static:
            raise SpringnetError(f"model '{spec.name}' is a static sample law: it has no complex stiffness", **where)
        params = REGISTRY[kind].parse(block, file)
    entry.params = params
    entry.ignored = [n for n in table.names if n != gname]


def _ramp_entry(entry, raw, spec, file, where):
    """Ramp data: force against time (a ``t`` column) or against the base position (``base``, per leg: the
    ``leg`` column, else the rows down to the lowest base are the approach and the rest the retract). Every
    row becomes a time of the ramp (a base position on a leg is one time of its schedule), so the model is
    read at the data's own instants. The experiment block is springnet's ramp block as it is; ``from``,
    ``to`` and ``velocity`` default to what the data's base (and t) columns give. Rows a springnet ramp
    marks as a contact or release (``event`` 1 or 2: two rows at one instant, either side of a jump) are
    left out: when a jump happens is an outcome of the parameters, not a condition of the measurement."""
    from ..afm.ramp import schedule
    from ..experiments.ramp import Ramp
    table = entry.table
    has_t, has_base = table.has("t"), table.has("base")
    if not has_t and not has_base:
        raise SpringnetError("a ramp data file needs a t column (s) or a base column (m, the base position) beside "
                             f"force; its header names {', '.join(table.names)}", file=table.file,
                             line=table.header_line)
    keep = np.ones(table.rows, dtype=bool)
    if table.has("event"):
        ev = table.column("event", "")
        keep &= ev == 0
        if np.any(~keep):
            entry.left_out.append(f"{int(np.sum(~keep))} rows at a contact or release (event 1 and 2: either side "
                                  "of a jump, at an instant the parameters decide)")
    if not np.any(keep):
        raise SpringnetError("every row is a contact or release row (event 1 or 2): no data to fit", file=table.file,
                             line=table.header_line)
    if np.any(~keep):
        table = _rows(table, keep)
        entry.table = table
    t = table.column("t", "s") if has_t else None
    base = table.column("base", "m") if has_base else None
    legs_col = table.column("leg", "") if table.has("leg") else None
    block = copy.copy(raw) if isinstance(raw, LineDict) else _to_linedict(dict(raw))
    filled = []
    if base is not None:
        if "from" not in block:
            block["from"] = float(base[int(np.argmin(t))] if t is not None else base[0])
            filled.append("from")
        if "to" not in block:
            block["to"] = float(np.min(base))
            filled.append("to")
    if t is not None and base is not None and "velocity" not in block:
        approach = (legs_col == 0) if legs_col is not None else (t <= t[int(np.argmin(base))])
        if np.sum(approach) >= 2 and np.ptp(t[approach]) > 0:
            slope = np.polyfit(t[approach], base[approach], 1)[0]
            if slope < 0:
                block["velocity"] = float(-slope)
                filled.append("velocity")
    for key in ("from", "to"):
        if key not in block:
            raise SpringnetError(f"missing key '{key}' (a ramp's {key}: the data file has no base column to take it "
                                 "from)", **where)
    params = Ramp().parse(block, file)
    legs = schedule(params["from"], params["to"], params["velocity"], params["dwell"], params["back"])
    t_end = legs[-1].t1
    span = params["from"] - params["to"]
    if t is None:
        t = _times_of_base(base, legs_col, legs, table, span)
    else:
        if np.min(t) < 0:
            i = int(np.argmin(t))
            raise SpringnetError(f"t = {t[i]:g} s is negative (t = 0 is the start of the ramp, at from)",
                                 file=table.file, line=table.lines[i])
        if np.max(t) > t_end * (1 + 1e-9):
            i = int(np.argmax(t))
            raise SpringnetError(f"t = {t[i]:g} s lies after the end of the ramp (t = {t_end:g} s: from, to, velocity, "
                                 "dwell and back of the experiment block)", file=table.file, line=table.lines[i])
        if base is not None:
            expected = np.array([_base_at(legs, ti) for ti in t])
            miss = np.abs(expected - base)
            i = int(np.argmax(miss))
            if miss[i] > BASE_TOLERANCE * span:
                raise SpringnetError(f"the data's base at t = {t[i]:g} s is {base[i]:g} m, the ramp of the experiment "
                                     f"block puts it at {expected[i]:g} m (from {params['from']:g} m, to "
                                     f"{params['to']:g} m, velocity {params['velocity']:g} m/s, dwell "
                                     f"{params['dwell']:g} s): they disagree beyond {BASE_TOLERANCE:g} of the span",
                                     file=table.file, line=table.lines[i])
    entry.grid, entry.grid_name = t, "t"
    entry.params = params
    entry.params["filled_from_data"] = filled
    entry.base = {"legs": legs, "t_end": t_end, "base": np.array([_base_at(legs, ti) for ti in t]),
                  "given_base": base is not None}
    entry.ignored = [n for n in table.names if n not in ("t", "base", "leg", "event")]


def _rows(table, keep):
    """The table's rows where ``keep`` is true."""
    idx = np.flatnonzero(keep)
    return DataTable(file=table.file, names=list(table.names), units=dict(table.units),
                     cells={n: [c[i] for i in idx] for n, c in table.cells.items()},
                     lines=[table.lines[i] for i in idx], header_line=table.header_line)


def _base_at(legs, t):
    for leg in legs:
        if t <= leg.t1:
            return leg.base(t)
    return legs[-1].base(t)


LEG_CODES = {0: "approach", 1: "dwell", 2: "retract"}


def _times_of_base(base, legs_col, legs, table, span):
    """The ramp time of every row of base-position data: on its leg (the ``leg`` column, else the rows down
    to the first lowest base are the approach and the rest the retract), the one time the schedule puts the
    base there."""
    by_name = {leg.name: leg for leg in legs}
    if legs_col is None:
        low = int(np.argmin(base))
        names = ["approach" if i <= low else "retract" for i in range(base.size)]
        for i in range(1, low + 1):
            if base[i] > base[i - 1] + BASE_TOLERANCE * span:
                raise SpringnetError(f"base = {base[i]:g} m rises before the lowest base: without a leg column the "
                                     "rows down to the lowest base are the approach (in file order); add a leg column "
                                     "(0 approach, 1 dwell, 2 retract) or a t column", file=table.file,
                                     line=table.lines[i])
    else:
        names = []
        for i, code in enumerate(legs_col):
            if code not in LEG_CODES:
                raise SpringnetError(f"leg = {code:g} must be 0 (approach), 1 (dwell) or 2 (retract)", file=table.file,
                                     line=table.lines[i])
            names.append(LEG_CODES[int(code)])
    t = np.empty(base.size)
    for i, (z, name) in enumerate(zip(base, names)):
        if name == "dwell":
            raise SpringnetError("a dwell row has the one base position of the dwell: its time is not given by the "
                                 "base; give a t column", file=table.file, line=table.lines[i])
        leg = by_name.get(name)
        if leg is None:
            raise SpringnetError(f"a {name} row, but the experiment's ramp has no {name} (back: false?)",
                                 file=table.file, line=table.lines[i])
        lo, hi = sorted((leg.z0, leg.base(leg.t1)))
        if not lo - BASE_TOLERANCE * span <= z <= hi + BASE_TOLERANCE * span:
            raise SpringnetError(f"base = {z:g} m lies outside the {name} of the experiment's ramp ({lo:g} m to "
                                 f"{hi:g} m)", file=table.file, line=table.lines[i])
        t[i] = min(max(leg.t0 + (z - leg.z0) / leg.velocity, leg.t0), leg.t1)
    return t


def vary_names(spec) -> list:
    """The names a data column of a sweep may have to give a condition per row: every vary name of a sweep
    of tapping runs (springnet.experiments.sweep's tables: setpoint, z_c, the cantilever's and the tip's
    keys, plain and as cantilever.KEY, tip.KEY) and the model's parameters (NAME, parameters.NAME)."""
    from ..experiments.sweep import CANTILEVER_KEYS, EXPERIMENT_KEYS, TIP_KEYS
    from ..experiments.tapping import Tapping
    names = [k for k in EXPERIMENT_KEYS if k in Tapping.fields]
    for prefix, table in (("cantilever.", CANTILEVER_KEYS), ("tip.", TIP_KEYS), ("parameters.", spec.parameters)):
        names += [k for k in table if k not in names] + [prefix + k for k in table]
    return names


def is_vary_name(col, spec) -> bool:
    """A vary name, or one spelt as one (``cantilever.kk``: the sweep's own message says what is wrong)."""
    return col in vary_names(spec) or col.startswith(("cantilever.", "tip.", "parameters."))


def _sweep_entry(entry, raw, spec, free, file, where):
    from ..api import Model
    from ..experiments.sweep import Sweep
    from ..experiments.tapping import Tapping
    table = entry.table
    for key in raw:
        if key not in SWEEP_KEYS:
            raise SpringnetError(unknown_key(shorten(key), SWEEP_KEYS)
                                 + " (a fit's sweep: base: the tapping block, vary: the data's vary columns)",
                                 file=file, line=line_of(raw, key) or where["line"], context=where["context"])
    if "base" not in raw:
        raise SpringnetError("missing key 'base' (the tapping block every row of the data was run with)", **where)
    observables = OBSERVABLES["sweep"]
    columns = {}                                          # vary name -> column
    if "vary" in raw:
        vary = raw["vary"]
        vline = line_of(raw, "vary") or where["line"]
        if isinstance(vary, str):
            vary = [vary]
        if not isinstance(vary, list) or not vary:
            raise SpringnetError("vary: must list the data's vary columns, e.g. [setpoint]", file=file, line=vline,
                                 context=where["context"])
        for col in vary:
            col = expect_text(col, "vary", file=file, line=vline, context=where["context"])
            if not table.has(col):
                raise SpringnetError(f"vary: the data file has no column '{shorten(col)}' (its columns: "
                                     f"{', '.join(table.names)})", file=file, line=vline, context=where["context"])
            columns["setpoint" if col == "setpoint_target" else col] = col
    else:
        if table.has("setpoint_target"):                  # a sweep.csv springnet wrote: z_c was the outcome
            columns["setpoint"] = "setpoint_target"
        for col in table.names:
            if col in observables or col.startswith("sigma") or col == "setpoint_target":
                continue
            if table.has("setpoint_target") and col in ("setpoint", "z_c"):
                continue
            if is_vary_name(col, spec):
                columns[col] = col
        if not columns:
            raise SpringnetError(f"no vary column in the data file ({', '.join(vary_names(spec)[:8])}, cantilever.KEY, "
                                 f"tip.KEY, parameters.NAME, ...; its columns: {', '.join(table.names)}); or say which "
                                 "with vary: [...]", file=table.file, line=table.header_line)
    # what a setpoint run finds is an outcome, not a condition (a sweep.csv's setpoint and z_c columns)
    outcomes = ("setpoint", "z_c") if table.has("setpoint_target") else ("z_c",) if "setpoint" in columns else ()
    for col in table.names:
        if col not in columns.values() and col not in outcomes and is_vary_name(col, spec):
            entry.warnings.append(f"{table.file}: column '{col}' names a condition (a sweep's vary name) but vary: "
                                  f"leaves it out: every row runs at the base block's {col}")
    model = Model(spec)
    sweep = Sweep()
    vline = line_of(raw, "vary") or where["line"]
    block = LineDict({"type": "sweep", "base": raw["base"], "vary": LineDict({k: [0.0] for k in columns})})
    block.line = where["line"]
    block.key_lines = {"type": line_of(raw, "type"), "base": line_of(raw, "base"), "vary": vline}
    p = sweep.parse(block, file)
    base = p["base_raw"]
    targets = {}
    for key in columns:
        try:
            targets[key] = sweep._target(model, key, file, vline)
        except SpringnetError as err:
            raise SpringnetError(f"the data column '{columns[key]}': {err.problem}", file=table.file,
                                 line=table.header_line) from None
        where_t, name, _ = targets[key]
        if where_t == "parameters" and name in {f.name for f in free}:
            raise SpringnetError(f"the data column '{columns[key]}' varies the free parameter {name}; a parameter is "
                                 "either fitted or given per row", file=table.file, line=table.header_line)
    values = {}
    for key, col in columns.items():
        unit = targets[key][2]
        values[key] = table.column(col, unit)
    points = []
    for r in range(table.rows):
        given = {}
        for key in columns:
            v = float(values[key][r])
            try:
                given[key] = sweep._value(model, targets[key], key, v, table.file, table.lines[r])
            except SpringnetError as err:
                raise err.located(file=table.file, line=table.lines[r]) from None
        try:
            Tapping().parse(sweep._experiment_for(base, given, targets), file)
        except SpringnetError as err:
            row = ", ".join(f"{k} = {v:g}" for k, v in given.items())
            raise SpringnetError(f"data row {row}: {err.problem}", file=err.file or file,
                                 line=table.lines[r] or err.line, context=err.context) from None
        points.append(given)
    entry.points = points
    entry.vary_columns = columns
    entry.targets = targets
    entry.base = base
    entry.params = {"base": base, "vary": list(columns)}
    entry.ignored = [n for n in table.names if n not in columns.values()]


def _observables(entry, item, spec, file, line, ctx):
    table = entry.table
    available = OBSERVABLES[entry.kind]
    present = [n for n in table.names if n in available]
    if "columns" in item:
        cols = item["columns"]
        if isinstance(cols, str):
            cols = [cols]
        if not isinstance(cols, list) or not cols:
            raise SpringnetError("columns: must list observables to fit, e.g. [storage]", file=file, line=line,
                                 context=ctx)
        chosen = []
        for c in cols:
            c = expect_text(c, "columns", file=file, line=line, context=ctx)
            if c not in available:
                raise SpringnetError(f"columns: '{shorten(c)}' is not an observable of a {entry.kind} experiment "
                                     f"({', '.join(available)})" + did_you_mean(c, available), file=file, line=line,
                                     context=ctx)
            if not table.has(c):
                raise SpringnetError(f"columns: the data file has no column '{shorten(c)}'", file=file, line=line,
                                     context=ctx)
            if c not in chosen:
                chosen.append(c)
    else:
        chosen = present
    if not chosen:
        raise SpringnetError(f"none of the observables of a {entry.kind} experiment ({', '.join(available)}) is a "
                             f"column of the file (its columns: {', '.join(table.names)})", file=table.file,
                             line=table.header_line)
    plain_sigma = table.has("sigma")
    if plain_sigma and len(chosen) > 1:
        raise SpringnetError(f"a sigma column is ambiguous with {len(chosen)} observables ({', '.join(chosen)}); "
                             f"name them sigma_{chosen[0]}, ...", file=table.file, line=table.header_line)
    for c in chosen:
        unit = available[c]
        y = table.column(c, unit)
        entry.y[c] = y
        entry.units[c] = unit
        sname = f"sigma_{c}" if table.has(f"sigma_{c}") else ("sigma" if plain_sigma else None)
        if sname is not None:
            s = table.column(sname, unit)
            if not np.all(s > 0):
                i = int(np.argmin(s > 0))
                raise SpringnetError(f"{sname} = {s[i]:g} must be positive", file=table.file, line=table.lines[i])
            entry.sigma[c] = s
        else:
            entry.sigma[c] = None
            if not np.any(y != 0):
                raise SpringnetError(f"column '{c}' is zero throughout: it has no scale to weigh its residuals by; "
                                     f"give a sigma_{c} column", file=table.file, line=table.header_line)
    entry.observables = chosen
    entry.ignored = [n for n in entry.ignored if n not in chosen and not n.startswith("sigma")]
    _unused_columns(entry, spec)


def _unused_columns(entry, spec):
    """A warning for each column that is neither used nor one springnet writes (io.columns knows the unit of
    every output column; a sweep's ``error`` is text): it looks like a condition or an observable meant."""
    from ..io.columns import unit_of
    available = OBSERVABLES[entry.kind]
    used = set(entry.observables) | set((entry.vary_columns or {}).values()) | {entry.grid_name}
    sweep = entry.kind == "sweep"
    meant = list(available) + [f"sigma_{o}" for o in available] + (vary_names(spec) if sweep else [])
    for n in entry.table.names:
        if n in used or sweep and is_vary_name(n, spec) or n == "sigma" or \
                n.startswith("sigma_") and n[len("sigma_"):] in available:
            continue                              # a vary name that vary: leaves out: said in _sweep_entry
        if not n.startswith("sigma") and (unit_of(n) is not None or n in TEXT_COLUMNS):
            continue                              # an output of springnet's (sweep.csv, timeseries.csv)
        entry.warnings.append(f"{entry.table.file}: column '{shorten(n)}' is not used: it is neither an observable of "
                              f"a {entry.kind} experiment ({', '.join(available)}) nor a sigma of one"
                              + (" nor a vary name" if sweep else "") + did_you_mean(n, meant))
