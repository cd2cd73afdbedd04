"""Experiment registry and strict, unit-checked parsing of experiment blocks."""
from __future__ import annotations

import contextvars
from collections.abc import Mapping
from dataclasses import dataclass

from ..errors import SpringnetError, did_you_mean, location, unknown_key
from ..io.loader import expect_text, kind_of, shorten, where
from ..io.units import implausible, is_bare, quantity
from ..solver.budget import MAX_STEPS_PER_PERIOD


class _Registry(Mapping):
    """Experiment type -> its Experiment. Every type's module is imported when the registry first hands
    that type out (a run imports its own experiment's module only: the others pull scipy, sympy, the
    sweep's process pools); names, ``in`` and iteration need no import, and iterate in MODULES order."""

    # the module of springnet.experiments that registers each type
    MODULES = {"relaxation": "bench", "creep": "bench", "dynamic": "dynamic", "tapping": "tapping",
               "prescribed": "prescribed", "sweep": "sweep", "ramp": "ramp", "approach": "approach"}

    def __init__(self):
        self._items = {}

    def __setitem__(self, name, experiment):
        self._items[name] = experiment

    def __getitem__(self, name):
        if name not in self._items and name in self.MODULES:
            import importlib
            importlib.import_module(f"{__package__}.{self.MODULES[name]}")
        return self._items[name]

    def _names(self):
        return list(self.MODULES) + [n for n in self._items if n not in self.MODULES]

    def __iter__(self):
        return iter(self._names())

    def __len__(self):
        return len(self._names())

    def __contains__(self, name):
        return name in self.MODULES or name in self._items


REGISTRY: Mapping[str, "Experiment"] = _Registry()
MAX_POINTS = 1_000_000     # samples of a relaxation or creep curve, frequencies of a spectrum
MAX_EVALUATIONS = 20_000_000      # a nonlinear bench run stops (one clear error) beyond this many evaluations


@dataclass
class Field:
    """One key of a block: what the parser accepts, and what the docs and the JSON schema say of it."""
    unit: str | None = None        # SI unit, "" dimensionless; None: not a quantity
    default: object = None
    required: bool = False
    kind: str = "quantity"         # quantity | int | str | bool | list | mapping | any
    doc: str = ""
    maximum: float | None = None   # int: the largest value accepted
    choices: tuple = ()            # str: the values accepted (empty: any text)
    fields: dict | None = None     # mapping: the keys of the block (its Fields), where it has fixed ones
    as_list: int = 0               # quantity: also accepted as a list of this many (free_amplitude: [A_01, A_02])


# solver: the keys of every experiment's solver block (a number's default depends on the experiment)
SOLVER_KEYS = {
    "method": Field(None, kind="str", choices=("RK23", "RK45", "DOP853", "Radau", "BDF", "LSODA", "ExpDOP853"),
                    doc="integration method (scipy's solve_ivp names; the compiled backend runs DOP853 and Radau, and "
                        "for linear networks ExpDOP853: DOP853 with the linear states propagated exactly)"),
    "rtol": Field("", doc="relative tolerance (bench: 1e-10, tip experiments: 1e-9)"),
    "atol": Field("", doc="absolute tolerance, in SI units of the states (default: rtol times each state's scale)"),
    "backend": Field(None, kind="str", choices=("auto", "compiled", "scipy"),
                     doc="tip experiments: compiled (numba), scipy (solve_ivp) or auto (compiled when available)"),
    "max_step": Field("s", doc="largest step of a tip experiment's integrator (default: a 50th of the drive period)"),
    "fast_modes": Field(None, kind="str", choices=("auto", "integrate", "quasi-static"),
                        doc="tapping: very fast linear modes followed quasi-statically or integrated"),
    "max_steps_per_period": Field("", doc="work bound: attempted steps per drive period "
                                          f"(default {MAX_STEPS_PER_PERIOD})"),
    "max_wall_time": Field("s", doc="work bound: wall time of a run, of a sweep or an approach as a whole (default "
                                    "$SPRINGNET_MAX_WALL_TIME, else 600 s; a sweep or approach: its points' budgets)"),
    "max_point_wall_time": Field("s", doc="work bound: wall time of one point of a sweep or an approach (default 600 "
                                          "s; never more than what is left of max_wall_time)"),
    "max_evaluations": Field("", doc="work bound of a nonlinear bench run: evaluations of the equations "
                                     f"(default {MAX_EVALUATIONS})"),
}
SOLVER_CHOICES = {key: f.choices for key, f in SOLVER_KEYS.items() if f.choices}


class Experiment:
    """One experiment type: ``fields`` (schema) and ``run(model, params) -> Result``."""
    name = ""
    fields: dict[str, Field] = {}
    requires_one_of: tuple[str, ...] = ()     # keys of which at least one must be given
    needs_network = True

    def parse(self, raw, file=None) -> dict:
        return parse_block(raw, self.fields, file=file, context=f"experiment {self.name}")

    def run(self, model, params: dict):  # pragma: no cover - abstract
        raise NotImplementedError


def register(cls):
    REGISTRY[cls.name] = cls()
    return cls


def parse_value(value, f: Field, what: str):
    if f.kind == "quantity":
        return quantity(value, f.unit, what=what)
    if f.kind == "int":
        v = quantity(value, "", what=what)
        if v != int(v) or v < 0:
            raise SpringnetError(f"{what} = {kind_of(value)} must be a whole number")
        if f.maximum is not None and v > f.maximum:
            raise SpringnetError(f"{what} = {kind_of(value)} is more than the {f.maximum:.0f} springnet accepts")
        return int(v)
    if f.kind == "bool":
        if not isinstance(value, bool):
            raise SpringnetError(f"{what} = {kind_of(value)} must be true or false")
        return value
    if f.kind == "str":
        text = expect_text(value, what)
        if f.choices and text not in f.choices:
            raise SpringnetError(f"{what} = '{shorten(text)}' must be {_or(f.choices)}" + did_you_mean(text, f.choices))
        return text
    if f.kind == "list":
        if not isinstance(value, list):
            value = [value]
        return [quantity(v, f.unit, what=f"{what}[{i}]") for i, v in enumerate(value)]
    if f.kind == "mapping" and value is not None and not isinstance(value, dict) and f.fields is not SOLVER_KEYS:
        raise SpringnetError(f"{what} = {kind_of(value)} must be a mapping" + (f" ({f.doc})" if f.doc else ""))
    return value


def _or(choices) -> str:
    """'a or b', 'a, b or c'."""
    return " or ".join([", ".join(choices[:-1]), choices[-1]] if len(choices) > 1 else list(choices))


def parse_block(raw, fields: dict, *, file=None, context=None, allow_type=True) -> dict:
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise SpringnetError(f"must be a mapping, not {kind_of(raw)}", context=context, **where(raw, None, file))
    allowed = list(fields) + (["type"] if allow_type else [])
    out = {}
    for key, value in raw.items():
        loc = where(raw, key, file)
        if key not in allowed:
            raise SpringnetError(unknown_key(shorten(key), allowed), context=context, **loc)
        if key == "type":
            continue
        try:
            out[key] = parse_value(value, fields[key], key)
        except SpringnetError as err:
            raise err.located(context=context, **loc) from None
        note_bare(key, value, fields[key], out[key], loc, context)
    for key, f in fields.items():
        if key not in out:
            if f.required:
                raise SpringnetError(f"missing key '{key}'" + (f" ({f.doc})" if f.doc else ""), context=context,
                                     **where(raw, None, file))
            out[key] = f.default
    return out


_BARE = contextvars.ContextVar("springnet_bare_numbers", default=None)    # parse_block notes bare numbers here


def note_bare(key, value, f: Field, si, loc, context) -> None:
    """A bare number ``value`` (read as ``si``) of the quantity field ``f``, noted for parse_checked's
    plausibility warnings while it collects them (parse_block's keys; a sweep's base)."""
    noted = _BARE.get()
    if noted is not None and f.kind == "quantity" and f.unit and is_bare(value):
        noted.append((key, value, f.unit, si, loc, context))


def parse_checked(exp: "Experiment", raw, file=None):
    """``exp.parse(raw, file)`` and the warnings on its bare numbers that io.units.PLAUSIBLE finds implausible
    for the run (e.g. a tapping ``z_c: 80``, 80 m): ``(params, warnings)``."""
    token = _BARE.set([])
    try:
        params = exp.parse(raw, file)
        noted = _BARE.get()
    finally:
        _BARE.reset(token)
    a01 = getattr(params.get("cantilever"), "free_amplitude", None)
    warnings = []
    for key, value, unit, si, loc, context in noted:
        text = implausible(key, value, unit, si, a01)
        if text:
            warnings.append(": ".join(part for part in (location(**loc), context, text) if part))
    return params, warnings


def parse_solver(raw, file=None, defaults=None) -> dict:
    out = dict(defaults or {})
    if raw is None:
        return out
    if isinstance(raw, str):
        raw = {"backend": raw} if raw in ("scipy", "compiled", "auto") else {"method": raw}
    if not isinstance(raw, dict):
        raise SpringnetError("solver: must be a mapping such as {method: Radau, rtol: 1e-10}, or a backend name "
                             "(scipy, compiled)", file=file)
    for key, value in raw.items():
        loc = where(raw, key, file)
        if key not in SOLVER_KEYS:
            raise SpringnetError(unknown_key(shorten(key), SOLVER_KEYS), context="solver", **loc)
        unit = SOLVER_KEYS[key].unit
        try:
            out[key] = expect_text(value, f"solver.{key}") if unit is None else quantity(value, unit, what=f"solver.{key}")
        except SpringnetError as err:
            raise err.located(**loc) from None
        if key in SOLVER_CHOICES and out[key] not in SOLVER_CHOICES[key]:
            raise SpringnetError(f"solver.{key} '{shorten(out[key])}' is unknown" + did_you_mean(out[key], SOLVER_CHOICES[key])
                                 + f" (known: {', '.join(SOLVER_CHOICES[key])})", **loc)
        if unit is not None and not out[key] > 0:
            raise SpringnetError(f"solver.{key} must be positive", **loc)
    return out


def experiment_for(raw, file=None) -> "Experiment":
    if not isinstance(raw, dict):
        raise SpringnetError("experiment: must be a mapping with a type", **where(raw, None, file))
    etype = raw.get("type")
    loc = where(raw, "type", file)
    if etype is None:
        raise SpringnetError(f"experiment: missing key 'type' (one of {', '.join(sorted(REGISTRY))})",
                             **where(raw, None, file))
    etype = expect_text(etype, "experiment type", **loc)
    if etype not in REGISTRY:
        raise SpringnetError(f"unknown experiment type '{shorten(etype)}'" + did_you_mean(etype, REGISTRY)
                             + f" (known: {', '.join(sorted(REGISTRY))})", **loc)
    return REGISTRY[etype]


def check_step_times(p: dict, raw, file=None, context=None) -> dict:
    """Relaxation and creep: 0 <= t_step < duration, and at least two points."""
    def refuse(key, problem):
        raise SpringnetError(problem, context=context, **where(raw, key, file))

    if not p["duration"] > 0:
        refuse("duration", f"duration = {p['duration']:g} s must be positive")
    if p["t_step"] < 0:
        refuse("t_step", f"t_step = {p['t_step']:g} s must not be negative")
    if not p["t_step"] < p["duration"]:
        refuse("duration", f"duration = {p['duration']:g} s must be longer than t_step = {p['t_step']:g} s "
                           "(the step must happen within the run)")
    if p["points"] < 2:
        refuse("points", f"points = {p['points']} must be at least 2")
    times = p.get("times")
    if times is not None:
        if len(times) < 2:
            refuse("times", "times: give at least two sample times")
        if min(times) < 0 or max(times) > p["duration"]:
            refuse("times", f"times must lie in [0, duration = {p['duration']:g} s]")
    return p


def with_relaxation_times(model, summary: dict) -> dict:
    """``summary`` with the held network's ``relaxation_times`` (Model.relaxation_times), or ``[]`` and a
    warning saying why there are none (a law whose slope at rest is infinite or not real)."""
    from ..equations.derive import NoRestMatrix
    try:
        summary["relaxation_times"] = model.relaxation_times()
    except NoRestMatrix as err:
        summary["relaxation_times"] = []
        summary.setdefault("warnings", []).append(f"no relaxation_times: {err.problem}")
    return summary
