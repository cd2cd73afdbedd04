"""The Python API; the command line calls exactly these functions.

>>> import springnet
>>> m = springnet.load("sls")
>>> r = m.relaxation(displacement="-5 nm", t_step="20 us", duration="200 us")
>>> r.summary["initial_force"]      # 75 nN
"""
from __future__ import annotations

import copy
import hashlib
import json
import time
from pathlib import Path

import numpy as np

from .errors import SpringnetError, did_you_mean
from .io.loader import LineDict, shorten
from .io.model import ModelSpec, load_spec, preset_names, presets_dir, spec_from_data, spec_from_text
from .network.graph import build_network
from .equations.derive import derive
from .equations.codegen import compile_phase
from . import experiments  # noqa: F401  (registers the experiment types)
from .experiments.base import REGISTRY, experiment_for, parse_solver
from .experiments.bench import DEFAULT_SOLVER


class Model:
    """A loaded model: spec, network (built lazily), compiled phases (cached)."""

    def __init__(self, spec: ModelSpec):
        self.spec = spec
        self._network = None
        self._phases = {}
        if not spec.is_static:
            self._network = build_network(spec)

    # -- basic properties
    @property
    def name(self):
        return self.spec.name

    @property
    def network(self):
        return self._network

    @property
    def parameters(self) -> dict:
        from .io.units import quantity
        out = {}
        for k, v in self.spec.parameters.items():
            try:
                out[k] = quantity(v, None, what=k)
            except SpringnetError:
                out[k] = v
        return out

    def __repr__(self):
        kind = f"static law {self.spec.tip_force}" if self.spec.is_static else f"{len(self.network.elements)} elements"
        return f"<springnet.Model {self.name}: {kind}>"

    # -- derivation
    def phase(self, name: str):
        if self.network is None:
            raise SpringnetError(f"model '{self.name}' is a static sample law (tip_force: {self.spec.tip_force}); "
                                 "it has no network for bench experiments", file=self.spec.file)
        if name not in self._phases:
            self._phases[name] = compile_phase(derive(self.network, name))
        return self._phases[name]

    def scene(self, n_modes: int, prescribed: bool = False):
        """The compiled tip scene (cached per number of modes)."""
        from .afm.scene import Scene
        key = ("scene", n_modes, prescribed)
        if key not in self._phases:
            self._phases[key] = Scene(self, n_modes, prescribed=prescribed)
        return self._phases[key]

    def equations(self, phase="held", numeric=False):
        return derive(self.network, phase, numeric=numeric)

    def static_stiffness_estimate(self) -> float:
        """Sum of all linear spring stiffnesses (a scale for tolerances)."""
        ks = [el.values.get("k", 0.0) for el in self.network.elements]
        return float(sum(ks)) or 1.0

    def relaxation_times(self):
        """Relaxation times (s) of the held network, from the eigenvalues of its linear(ised) state matrix."""
        from .equations.derive import rest_state_matrix
        try:
            A = rest_state_matrix(self.phase("held").system)
        except (SpringnetError, TypeError, ValueError):
            return []
        if A.size == 0:
            return []
        ev = np.linalg.eigvals(A)
        return sorted(float(-1 / e.real) for e in ev if e.real < 0)

    def solver_options(self, p):
        return parse_solver(p.get("solver"), self.spec.experiment_file, DEFAULT_SOLVER)

    # -- experiments
    def run(self, experiment: dict | None = None, *, workers=None, scheduler=None, scheduler_timeout=10.0,
            store=None, progress=None, **overrides):
        """Run an experiment block (a dict as in the YAML); default: the file's own.

        Sweeps also take ``workers`` (local processes), ``scheduler`` (a dask.distributed address or
        Client; ``scheduler_timeout``: seconds to try to reach an address), ``store`` (a folder where each
        finished point is kept, so an interrupted sweep resumes) and ``progress`` (a progress bar; default:
        when stderr is a terminal)."""
        raw = experiment if experiment is not None else self.spec.experiment
        file = self.spec.experiment_file if experiment is None else "<experiment>"
        if raw is None:
            raise SpringnetError(f"model '{self.name}' has no experiment: block; give one, e.g. "
                                 "experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}",
                                 file=self.spec.file)
        raw = dict(raw, **overrides) if overrides else raw
        exp = experiment_for(raw, file)
        params = exp.parse(raw, file)
        kw = {}
        if exp.name == "sweep":
            kw = {"workers": workers, "scheduler": scheduler, "scheduler_timeout": scheduler_timeout,
                  "store": store, "progress": progress}
        return self._run(exp, params, **kw)

    simulate = run

    def _run(self, exp, params, **kw):
        if exp.needs_network and self.network is None:
            raise SpringnetError(f"the {exp.name} experiment needs a network, but model '{self.name}' is the static "
                                 f"sample law {self.spec.tip_force} (use a tapping experiment)", file=self.spec.file)
        t0 = time.perf_counter()
        result, info = exp.run(self, params, **kw)
        wall = time.perf_counter() - t0
        head = {
            "model": self.name,
            "experiment": exp.name,
            "parameters": {k: _si(v) for k, v in params.items() if k != "solver"},
            "wall_time_s": wall,
            "states": info.pop("states", None) or self._states_for(exp),
            "solver": info,
        }
        if self.network is not None:
            head["model_parameters"] = {k: v for k, v in self.network.parameters.items()}
        head.update(result.summary)
        result.summary = head
        return result

    def _states_for(self, exp):
        phase = {"creep": "free"}.get(exp.name, "held")
        if self.network is None:
            return []
        return list(self.phase(phase).state_names)

    def _kw(self, etype, kw):
        exp = REGISTRY[etype]
        extra = {k: kw.pop(k) for k in ("times", "frequencies", "workers", "scheduler", "scheduler_timeout", "store",
                                        "progress", "_interrupt_after") if k in kw}
        raw = {"type": etype, **{k: v for k, v in kw.items() if v is not None}}   # None: the default
        params = exp.parse(raw, "<api>")
        return exp, params, {k: v for k, v in extra.items() if v is not None}

    def relaxation(self, displacement, duration, t_step=0.0, **kw):
        exp, p, extra = self._kw("relaxation", dict(displacement=displacement, duration=duration, t_step=t_step, **kw))
        return self._run(exp, p, **extra)

    def creep(self, force, duration, t_step=0.0, **kw):
        exp, p, extra = self._kw("creep", dict(force=force, duration=duration, t_step=t_step, **kw))
        return self._run(exp, p, **extra)

    def dynamic(self, f_min=1.0, f_max=1e8, points=200, **kw):
        exp, p, extra = self._kw("dynamic", dict(f_min=f_min, f_max=f_max, points=points, **kw))
        return self._run(exp, p, **extra)

    def __getattr__(self, item):
        # model.tapping(...), model.prescribed(...), model.sweep(...) for every registered experiment
        if item.startswith("_") or item not in REGISTRY:
            raise AttributeError(item)

        def runner(**kw):
            exp, p, extra = self._kw(item, dict(kw))
            return self._run(exp, p, **extra)
        return runner


def _si(v):
    if isinstance(v, (int, float, str, bool)) or v is None:
        return v
    if isinstance(v, (list, tuple)):
        return [_si(x) for x in v]
    if isinstance(v, dict):
        return {k: _si(x) for k, x in v.items()}
    return str(v)


def spec_digest(spec: ModelSpec, **extra) -> str:
    """A digest of what a run's results depend on: the model (name, probe, parameters, elements, static
    law), the springnet version and ``extra`` (e.g. the experiment block and the --set overrides)."""
    from . import __version__
    from .experiments.sweep import _plain
    data = {"springnet": __version__, "model": spec.name, "probe": spec.probe, "parameters": spec.parameters,
            "elements": [(e.type, e.a, e.b, e.raw) for e in spec.elements], "tip_force": spec.tip_force, **extra}
    return hashlib.sha256(json.dumps(_plain(data), sort_keys=True, default=str).encode()).hexdigest()


# -- loading ---------------------------------------------------------------
def apply_overrides(spec: ModelSpec, overrides) -> ModelSpec:
    """``--set`` style overrides: a parameter name, or ``experiment.key[.sub]``."""
    if not overrides:
        return spec
    items = overrides.items() if isinstance(overrides, dict) else overrides
    for name, value in items:
        name = str(name).strip()
        if name.startswith("experiment."):
            path = name.split(".")[1:]
            if spec.experiment is None:
                raise SpringnetError(f"--set {shorten(name)}: the model has no experiment: block", file=spec.file)
            spec.experiment = copy.deepcopy(spec.experiment)
            node = spec.experiment
            for key in path[:-1]:
                if key not in node or node[key] is None:
                    node[key] = LineDict()
                if not isinstance(node[key], dict):
                    raise SpringnetError(f"--set {shorten(name)}: '{shorten(key)}' is not a mapping", file=spec.file)
                node = node[key]
            node[path[-1]] = value
        elif name in spec.parameters:
            spec.parameters[name] = value
            spec.parameter_lines[name] = ("--set", None)
        else:
            raise SpringnetError(f"--set {shorten(name)}: unknown parameter '{shorten(name)}'" + did_you_mean(name, spec.parameters)
                                 + f" (parameters: {', '.join(spec.parameters) or 'none'}; experiment keys as experiment.KEY)",
                                 file=spec.file)
    return spec


def load(name_or_path, set=None) -> Model:  # noqa: A002 - 'set' mirrors --set
    """Load a preset (by name) or a model/scene file, with optional parameter overrides."""
    spec = load_spec(name_or_path)
    return Model(apply_overrides(spec, set))


def loads(text: str, filename: str = "<string>", set=None) -> Model:  # noqa: A002
    return Model(apply_overrides(spec_from_text(text, filename), set))


def from_dict(data: dict, filename: str = "<dict>", set=None) -> Model:  # noqa: A002
    return Model(apply_overrides(spec_from_data(data, filename, Path.cwd()), set))


def presets() -> list[dict]:
    """The shipped presets: name, description, reference, default experiment type."""
    out = []
    for name in preset_names():
        path = presets_dir() / f"{name}.yaml"
        try:
            spec = load_spec(path)
            exp = spec.experiment.get("type") if isinstance(spec.experiment, dict) else None
            out.append({"name": name, "description": spec.description, "reference": spec.reference,
                        "experiment": exp, "path": str(path)})
        except SpringnetError as err:
            out.append({"name": name, "description": f"(invalid: {err})", "reference": "", "experiment": None,
                        "path": str(path)})
    return out
