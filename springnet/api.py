"""The Python API; the command line calls exactly these functions.

>>> import springnet
>>> m = springnet.load("sls")
>>> r = m.relaxation(displacement="-5 nm", t_step="20 us", duration="200 us")
>>> r.summary["initial_force"]      # 75 nN
"""
from __future__ import annotations

import copy
import time
from pathlib import Path

import numpy as np

from .errors import SpringnetError
from .io.loader import LineDict, locate
# the overrides and the digest of a run live below the experiments (a sweep, a fit and the figures use
# them too); their names stay importable from here
from .io.model import (ModelSpec, apply_overrides, load_spec, override_label, spec_digest,  # noqa: F401
                       spec_from_data, spec_from_text)
from .network.graph import build_network
from .equations.derive import derive
from .equations.codegen import compile_phase
from .experiments.base import REGISTRY, SOLVER_KEYS, experiment_for, parse_checked, parse_solver
from .experiments.bench import DEFAULT_SOLVER
from .results import Result, _jsonable, with_warnings


class Model:
    """A loaded model: its spec (the file as read), its network (elements between nodes, values in SI) and
    compiled phases (cached). The experiment methods (:meth:`relaxation`, :meth:`creep`, :meth:`dynamic`,
    :meth:`prescribed`, :meth:`tapping`, :meth:`approach`, :meth:`ramp`, :meth:`sweep`, or :meth:`run` with a
    block) return a :class:`~springnet.Result`; their arguments are the keys of the experiment block, as SI floats or
    quantity strings (``"80 nm"``), None meaning the block's default."""

    def __init__(self, spec: ModelSpec):
        self.spec = spec
        self._network = None
        self._phases = {}
        if not spec.is_static:
            self._network = build_network(spec)

    # -- basic properties
    @property
    def name(self):
        """The model's name (``name:`` of its file)."""
        return self.spec.name

    @property
    def network(self):
        """The :class:`~springnet.network.graph.Network` (None for a static sample law)."""
        return self._network

    @property
    def parameters(self) -> dict:
        """The ``parameters:`` of the file, in SI (a value that is not a quantity as written)."""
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
        """The compiled equations of a phase: ``"held"`` (the probe's position given) or ``"free"``."""
        if self.network is None:
            raise SpringnetError(f"model '{self.name}' is a static sample law (tip_force: {self.spec.tip_force}); "
                                 "it has no network for bench experiments", file=self.spec.file)
        if name not in self._phases:
            self._phases[name] = compile_phase(derive(self.network, name))
        return self._phases[name]

    def scene(self, n_modes: int, prescribed: bool = False, bimodal: bool = False):
        """The compiled tip scene (cached per number of modes; ``bimodal``: mode 2 driven too), from the
        disk cache of derived scenes when it holds it (springnet/cache.py)."""
        from .afm.scene import cached_scene
        key = ("scene", n_modes, prescribed, bool(bimodal))
        if key not in self._phases:
            self._phases[key] = cached_scene(self, n_modes, prescribed=prescribed, bimodal=bimodal)
        return self._phases[key]

    def equations(self, phase="held", numeric=False):
        """The derived (sympy) equations of a phase, symbolic or with the parameter values (``numeric``)."""
        return derive(self.network, phase, numeric=numeric)

    def diagram(self, path: str | Path | None = None):
        """The schematic of the model (springnet/diagram.py): springs, dashpots, DMT and custom elements
        with their values and units, between hatched ground and the probe under the tip; a static sample
        law as the tip over a surface held by the law's elements. Returns the matplotlib ``Figure``; with
        ``path`` (a ``.png`` or ``.svg`` name) also writes it there, whole or not at all."""
        from . import diagram
        fig = diagram.draw(self).figure
        if path is not None:
            diagram.save(fig, path)
        return fig

    def _repr_svg_(self):
        """Jupyter: the model's schematic (the drawing of :meth:`diagram`), as SVG; None (the text repr)
        when it cannot be drawn."""
        import io
        from . import diagram
        try:
            fig = diagram.draw(self).figure
        except SpringnetError:
            return None
        buf = io.StringIO()
        fig.savefig(buf, format="svg", metadata={"Date": None})
        return buf.getvalue()

    def static_stiffness_estimate(self) -> float:
        """Sum of all linear spring stiffnesses (a scale for tolerances)."""
        ks = [el.values.get(el.kind.primary, 0.0) for el in self.network.elements if el.type == "spring"]
        return float(sum(ks)) or 1.0

    def rest_eigenvalues(self, phase: str) -> np.ndarray:
        """The eigenvalues (1/s) of a phase's state matrix at rest, exact for a linear network and linearised
        otherwise (equations.derive.rest_state_matrix); raises :class:`~springnet.equations.derive.NoRestMatrix`
        (a SpringnetError saying why) when a law's slope at rest is infinite or not real."""
        from .equations.derive import rest_state_matrix
        key = ("rest", phase)
        if key not in self._phases:
            A = rest_state_matrix(self.phase(phase).system)
            self._phases[key] = np.linalg.eigvals(A) if A.size else np.zeros(0, dtype=complex)
        return self._phases[key]

    def rest_rates(self, phases=("held", "free")) -> tuple[list, list]:
        """The rates |lambda| (1/s) of the ``phases`` at rest (the stiffness that chooses an integrator:
        afm.tiprun, afm.ramp), and the problem of each phase that has none (NoRestMatrix's message)."""
        from .equations.derive import NoRestMatrix
        rates, problems = [], []
        for phase in phases:
            try:
                rates += [float(r) for r in np.abs(self.rest_eigenvalues(phase))]
            except NoRestMatrix as err:
                problems.append(err.problem)
        return rates, problems

    def relaxation_times(self):
        """Relaxation times (s) of the held network, from the eigenvalues of its linear(ised) state matrix;
        raises :class:`~springnet.equations.derive.NoRestMatrix` when it has none at rest (also a network with
        springpots: their relaxation is a continuous spectrum of times)."""
        if self.network is not None and self.network.springpots:
            from .equations.derive import NoRestMatrix
            raise NoRestMatrix(f"{self.network.springpots[0].context} relaxes as t^-alpha, over a continuous "
                               "spectrum of times, not a finite set")
        return sorted(float(-1 / e.real) for e in self.rest_eigenvalues("held") if e.real < 0)

    def relaxation_series(self):
        """The held network's relaxation function as a Prony series, exact for a linear network: the reaction
        per unit step of the probe, with the sign that makes a spring's positive, ``G(t) = g_inf + sum_i g_i
        exp(-t/tau_i) (+ g_0 delta(t))``: a dict of ``g_inf``, ``g``, ``tau``, ``g_0`` (N/m, N/m, s, N*s/m; for a
        material E(t): Pa, Pa, s, Pa*s, E_inf and E_i). Raises SpringnetError for a nonlinear network."""
        from .solver.linear import NoSeries, relaxation_series
        key = ("series",)
        if key not in self._phases:
            lf = self.phase("held").linear
            if lf is None or "reaction" not in lf.outputs:
                raise SpringnetError(f"model '{self.name}' is not a linear network: its relaxation function has no "
                                     "Prony series", file=self.spec.file)
            Cy, Dw = lf.outputs["reaction"]
            try:
                g_inf, g, tau, g0 = relaxation_series(lf.A, lf.B, -np.asarray(Cy), -np.asarray(Dw))
            except NoSeries as err:
                raise SpringnetError(f"model '{self.name}': the relaxation function has no Prony series ({err})",
                                     file=self.spec.file) from None
            self._phases[key] = {"g_inf": g_inf, "g": [float(x) for x in g], "tau": [float(x) for x in tau],
                                 "g_0": g0}
        return dict(self._phases[key])

    @property
    def is_material(self) -> bool:
        """A material (docs/physics.md §14): every element gives a modulus (spring E, dashpot eta)."""
        return self.network is not None and self.network.material

    def solver_options(self, p):
        """The solver block of parsed experiment keys ``p``, with the bench experiments' defaults."""
        return parse_solver(p.get("solver"), self.spec.experiment_file, DEFAULT_SOLVER)

    # -- experiments
    def run(self, experiment: dict | None = None, *, workers=None, scheduler=None, scheduler_timeout=10.0,
            store=None, progress=None, overrides: dict | None = None) -> Result:
        """Run an experiment block (a dict shaped like the YAML ``experiment:``; default: the file's own),
        with ``overrides`` (a dict of keys) replacing keys of it. Returns a :class:`~springnet.Result`.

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
        if overrides:
            raw = copy.copy(raw) if isinstance(raw, LineDict) else LineDict(raw)    # (keeps the file's lines)
            raw.update(overrides)
            raw.origins = {**getattr(raw, "origins", {}), **{k: ("overrides", None) for k in overrides}}
        exp = experiment_for(raw, file)
        params, warnings = parse_checked(exp, raw, file)
        kw = {}
        if exp.name == "sweep":
            kw = {"workers": workers, "scheduler": scheduler, "scheduler_timeout": scheduler_timeout,
                  "store": store, "progress": progress}
        return self._warned(self._run(exp, params, raw=raw, file=file, **kw), warnings)

    simulate = run

    def relaxation(self, displacement=None, duration=None, t_step=0.0, points=None, spacing=None, times=None,
                   solver=None, strain=None) -> Result:
        """Stress relaxation (docs/physics.md §4): the probe is held at 0 until ``t_step``, then at
        ``displacement`` (e.g. ``"-5 nm"``), for ``duration``; ``points`` samples (default 2001),
        ``spacing`` ``"linear"`` or ``"log"`` (log-spaced after the step), or the sample ``times``;
        ``solver`` e.g. ``{"method": "Radau", "rtol": 1e-10}`` for a nonlinear network.

        The timeseries has t, the holding force, surface, every node's x_<node>, every element's
        force_<label> (and power_<label> of rate elements); the summary initial_force, final_force,
        relaxed_fraction and relaxation_times. Values are SI floats or quantity strings.

        A material (docs/physics.md §14) takes ``strain`` instead of ``displacement``: the timeseries has the
        stress (Pa) and strain, the summary initial_stress and final_stress."""
        return self._experiment("relaxation", dict(displacement=displacement, duration=duration, t_step=t_step,
                                                   points=points, spacing=spacing, times=times, solver=solver,
                                                   strain=strain))

    def creep(self, force=None, duration=None, t_step=0.0, points=None, spacing=None, times=None, solver=None,
              stress=None) -> Result:
        """Creep (docs/physics.md §4): a constant ``force`` on the probe (e.g. ``"-35 nN"``, downward) from
        ``t_step`` on, for ``duration``; sampling and ``solver`` as for :meth:`relaxation`.

        The timeseries has t, surface (the probe's position), force (the applied one), the nodes and
        the element forces; the summary instant_displacement and final_displacement. A material takes
        ``stress`` (Pa) instead of ``force``: the timeseries has the strain, the summary instant_strain and
        final_strain."""
        return self._experiment("creep", dict(force=force, duration=duration, t_step=t_step, points=points,
                                              spacing=spacing, times=times, solver=solver, stress=stress))

    def dynamic(self, f_min=1.0, f_max=1e8, points=200, amplitude=None, frequencies=None) -> Result:
        """Complex stiffness K*(f) = K' + i K'' at the probe, exact (docs/physics.md §4): ``points``
        log-spaced frequencies from ``f_min`` to ``f_max`` (Hz, or strings such as ``"1 MHz"``), or the
        given ``frequencies``. ``amplitude`` is recorded only (the analysis is linear).

        The spectrum has frequency, storage (K'), loss (K'') and loss_tangent; the summary
        static_stiffness, peak_loss_tangent and its frequency."""
        extra = {}
        if frequencies is not None:
            extra["frequencies"] = _si_values(frequencies, "Hz", "frequencies")
        return self._experiment("dynamic", dict(f_min=f_min, f_max=f_max, points=points, amplitude=amplitude),
                                extra)

    def prescribed(self, z_c, amplitude, frequency, cycles=None, tip=None, solver=None,
                   samples_per_period=None) -> Result:
        """A prescribed tip trajectory z_tip = z_c + amplitude sin(2 pi frequency t) over the sample for
        ``cycles`` periods (default 3; paper Fig. 1c): ``tip`` as in :meth:`tapping`, ``solver`` e.g.
        ``{"backend": "scipy"}``, ``samples_per_period`` rows per period (default 2000).

        The timeseries has t, tip, surface, force (F_ts), reaction, gap, contact and the nodes; the
        summary the energies per cycle, max_force, max_indentation and every tap (contact and release)."""
        return self._experiment("prescribed", dict(z_c=z_c, amplitude=amplitude, frequency=frequency,
                                                   cycles=cycles, tip=tip, solver=solver,
                                                   samples_per_period=samples_per_period))

    def tapping(self, z_c=None, setpoint=None, cantilever=None, tip=None, steady=None, solver=None,
                samples_per_period=None, attraction_on_sample=None) -> Result:
        """Tapping-mode AFM over the sample (docs/physics.md §5-§8), to its steady state.

        ``z_c``: the cantilever's rest position above the surface (e.g. ``"80 nm"``), or ``setpoint``:
        the A_1/A_01 to reach (z_c is then found). ``cantilever``: ``{"k": "4 N/m", "f0": "75 kHz",
        "Q": [220, 450, 750], "free_amplitude": "100 nm"}`` (any of them; 1-3 modes = len(Q));
        ``tip``: ``{"R": "10 nm", "hamaker": "2e-19 J", "a0": "0.2 nm"}``; ``steady``: ``{"tol": 1e-7,
        "method": "shooting" | "brute", ...}``; ``solver``: ``{"backend": "compiled" | "scipy", "rtol":
        1e-9, ...}``; ``samples_per_period``: rows per period of the last window (default 400);
        ``attraction_on_sample``: only false is supported. None everywhere means the block's default.

        The timeseries (the last window) has t, tip, surface, force (F_ts), reaction, gap, contact, the
        modes z_i, v_i and the nodes; the summary amplitude, phase_deg, setpoint, dissipated_energy
        (E_ts), dashpot_dissipation, vdw_work, max_force, steady_state, ... (docs/format.md)."""
        return self._experiment("tapping", dict(z_c=z_c, setpoint=setpoint, cantilever=cantilever, tip=tip,
                                                steady=steady, solver=solver, samples_per_period=samples_per_period,
                                                attraction_on_sample=attraction_on_sample))

    def approach(self, z_c, retract=None, warm_start=None, jump_ratio=None, cantilever=None, tip=None, steady=None,
                 solver=None, samples_per_period=None) -> Result:
        """Approach and retract curves (docs/physics.md §11): tapping at every z_c of ``z_c`` (``{"from":
        "120 nm", "to": "10 nm", "step": "0.5 nm"}``), approaching and, with ``retract`` (default true),
        retracting; each point starts from the previous point's steady state (``warm_start``, default
        true; false: every point as a lone tapping run), so both branches of a bistable scene appear. A
        jump between branches: A_1 changes by more than ``jump_ratio`` (default 2) times the step, or
        phi_1 by more than 45 deg, checked by brute-force runs. ``cantilever``, ``tip``, ``steady``,
        ``solver`` as in :meth:`tapping`; ``samples_per_period`` of each point's last window (default 100).

        The table approach.csv (``result.extra_csv["approach.csv"]``) has z_c, direction (0 approach, 1
        retract), every tapping observable, repulsive (1/0) and each point's time_s; the summary the jumps,
        bistable_z_c and the cost per point; ``result.states`` each point's final state."""
        return self._experiment("approach", dict(z_c=z_c, retract=retract, warm_start=warm_start,
                                                 jump_ratio=jump_ratio, cantilever=cantilever, tip=tip,
                                                 steady=steady, solver=solver,
                                                 samples_per_period=samples_per_period))

    def ramp(self, from_, to, velocity=None, dwell=None, back=None, dynamic=None, cantilever=None, tip=None,
             points=None, solver=None, indenter=None, rigid=None, hertz_depth=None) -> Result:
        """A force ramp (force spectroscopy, docs/physics.md §12): the cantilever's base moves from ``from_``
        (the block's ``from``, e.g. ``"30 nm"``) to ``to`` (e.g. ``"-5 nm"``) at ``velocity`` (default
        ``"1 um/s"``), rests ``dwell`` (default 0 s) and, with ``back`` (default true), returns.
        ``dynamic``: keep mode 1's mass and damping (default false: a massless tip in equilibrium, which
        jumps at snap-in and pull-off); ``cantilever``: ``{"k": "4 N/m"}`` (and f0, Q when dynamic);
        ``tip`` as in :meth:`tapping`; ``points``: rows of the timeseries (default 2001); ``solver``:
        ``{"rtol": 1e-8, "method": "Radau"}``.

        The timeseries has t, base, tip, surface, gap, force (k_1 times the deflection), reaction,
        indentation, contact, leg (0 approach, 1 dwell, 2 retract) and the nodes; the summary max_force,
        adhesion_force, hysteresis_energy (-∮ F dz_b) with its parts (dashpot_dissipation, vdw_work,
        jump_losses, stored_energy_change) and the snap_in and pull_off points.

        Over a material (docs/physics.md §14) the ramp indents it: ``indenter`` ``{"shape": "sphere", "R": "5 um",
        "nu": 0.5}`` or ``{"shape": "cone", "half_angle": "35 deg", "nu": 0.5}`` (required), ``rigid``: the tip
        follows the base (a prescribed indentation), ``hertz_depth``: the depth the Hertz modulus is fitted to
        (default half the approach's largest indentation). The summary has hertz_modulus, hysteresis_energy
        (the loop's area), the dwell's forces and the contact and pull-off points."""
        return self._experiment("ramp", {"from": from_, "to": to, "velocity": velocity, "dwell": dwell,
                                         "back": back, "dynamic": dynamic, "cantilever": cantilever, "tip": tip,
                                         "points": points, "solver": solver, "indenter": indenter, "rigid": rigid,
                                         "hertz_depth": hertz_depth})

    def sweep(self, base, vary, curves=None, workers=None, scheduler=None, scheduler_timeout=10.0, store=None,
              progress=None) -> Result:
        """A grid of tapping runs (paper Figs. 6-10) or of force ramps: ``base`` is a tapping block (a dict,
        e.g. ``{"z_c": "80 nm"}``) or a ramp block (``{"type": "ramp", "from": "20 nm", "to": "-5 nm"}``),
        ``vary`` maps names to value lists (``{"f0": ["50 kHz", "75 kHz"], "setpoint": [0.5, 0.8]}``; also
        z_c, cantilever.k, cantilever.Q1, tip.R, parameters.NAME, a ramp's velocity, ...); ``curves`` keeps
        each run's force-distance curve (default true). ``workers``, ``scheduler``, ``scheduler_timeout``,
        ``store`` and ``progress`` as in :meth:`run`.

        The table sweep.csv has one row per point (its values, then the observables); the summary its
        runs, failed_points and how the sweep ran."""
        extra = {"workers": workers, "scheduler": scheduler, "scheduler_timeout": scheduler_timeout, "store": store,
                 "progress": progress}
        return self._experiment("sweep", dict(base=base, vary=vary, curves=curves),
                                {k: v for k, v in extra.items() if v is not None})

    def _experiment(self, etype, keys: dict, extra=None) -> Result:
        """Run experiment ``etype`` with the block ``keys`` (None: the block's default), parsed and
        checked as a file's block is, and the run's ``extra`` arguments."""
        exp = REGISTRY[etype]
        raw = {"type": etype, **{k: _as_input(v) for k, v in keys.items() if v is not None}}
        params, warnings = parse_checked(exp, raw, "<api>")
        return self._warned(self._run(exp, params, raw=raw, file="<api>", **(extra or {})), warnings)

    def _warned(self, result, warnings):
        """``result`` with the warnings on its input (the model's, then the experiment block's ``warnings``)
        first in its summary's ``warnings``."""
        given = list(self.network.warnings if self.network is not None else []) + list(warnings)
        if given:
            result.summary["warnings"] = given + [w for w in result.summary.get("warnings") or [] if w not in given]
        return result

    def _run(self, exp, params, raw=None, file=None, **kw):
        """Run parsed ``params`` of ``exp``; a run-time error about a key of the block (``raw``, read from
        ``file``) names where that key was written."""
        if exp.needs_network and self.network is None:
            raise SpringnetError(f"the {exp.name} experiment needs a network, but model '{self.name}' is the static "
                                 f"sample law {self.spec.tip_force} (use a tapping experiment)", file=self.spec.file)
        from .experiments.fractional import ladder_spec, needs_ladder, on_ladders, scene_band
        if needs_ladder(self, exp, params):      # springpots: the scene on their Maxwell ladders
            spec, entries = ladder_spec(self, scene_band(self, exp, params))
            ladder = Model(spec)
            return on_ladders(self, ladder, ladder._run(exp, params, raw=raw, file=file, **kw), entries)
        t0 = time.perf_counter()
        try:
            result, info = exp.run(self, params, **kw)
        except SpringnetError as err:
            if err.key is not None:
                locate(err, raw, file, f"experiment {exp.name}")
            raise
        wall = time.perf_counter() - t0
        head = {
            "model": self.name,
            "experiment": exp.name,
            "parameters": _jsonable(_summary_parameters(params, result.summary)),
            "wall_time_s": wall,
            "states": info.pop("states", None) or self._states_for(exp),
            "solver": info,
        }
        if self.network is not None:
            head["model_parameters"] = {k: v for k, v in self.network.parameters.items()}
        head.update(result.summary)
        result.summary = with_warnings(head)        # every summary: its warnings, [] when none
        result.summary_hints.update(self._summary_hints(exp, result.summary_hints))
        result.summary["units"] = result.summary_units()
        return result

    def parameter_units(self) -> dict:
        """The SI unit of each model parameter the model uses (``{"k": "N/m", "c": "N*s/m"}``; ``1``:
        dimensionless; None: nothing fixes it)."""
        if self.network is not None:
            from .network.dimensions import parameter_units
            return parameter_units(self.network, self.spec)
        from .network.static import UNITS as STATIC_UNITS
        return {k: _unit_of_field(STATIC_UNITS[k]) if k in STATIC_UNITS else None for k in self.spec.parameters}

    def _summary_hints(self, exp, hints) -> dict:
        """Units of the summary paths io.columns cannot know: the experiment block's keys (from its field
        tables), the cantilever and tip, the model parameters."""
        tables = _subtables()
        out = _field_units(exp.fields, "parameters.", tables)
        for key in ("cantilever", "tip"):
            out.update(_field_units(tables[key], f"{key}.", tables))
        out.update({f"parameters.{k}": u for k, u in hints.items() if k.startswith("vary.")})
        if self.network is not None:
            out.update({f"model_parameters.{k}": u for k, u in self.parameter_units().items()})
        return out

    def _states_for(self, exp):
        phase = {"creep": "free"}.get(exp.name, "held")
        if self.network is None or self.network.springpots:    # (springpots: K(s) exactly, no states)
            return []
        return list(self.phase(phase).state_names)


def _as_input(value):
    """A Python argument as a block value: arrays and tuples become lists (of SI floats or strings)."""
    if isinstance(value, (np.ndarray, tuple)):
        return [_as_input(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _si_values(values, unit, what):
    """A list of numbers or quantity strings as an array of SI floats."""
    from .io.units import quantity
    if isinstance(values, np.ndarray) and values.dtype.kind in "fiu":
        return values.astype(float)
    return np.array([quantity(v, unit, what=f"{what}[{i}]") for i, v in enumerate(np.ravel(values).tolist())])


def _subtables() -> dict:
    """The field tables of the mapping keys of experiment blocks (a sweep's base is a tapping block)."""
    from .experiments.tapping import CANTILEVER_FIELDS, STEADY_FIELDS, TIP_FIELDS
    return {"cantilever": CANTILEVER_FIELDS, "tip": TIP_FIELDS, "steady": STEADY_FIELDS,
            "solver": SOLVER_KEYS, "base": REGISTRY["tapping"].fields}


def _subtable(key, f, tables):
    """The field table of a mapping key: its Field's own ``fields``, else the table of that key."""
    sub = getattr(f, "fields", None)
    return sub if sub else (tables.get(key) if getattr(f, "kind", None) == "mapping" else None)


def _unit_of_field(f):
    """The SI unit of a field ('1' for a dimensionless number or count; None: not a number)."""
    unit = getattr(f, "unit", f)          # a Field, or a bare unit string
    if unit is None or getattr(f, "kind", "quantity") in ("str", "bool", "mapping", "any"):
        return None
    return unit or "1"


def _field_units(fields: dict, prefix: str, tables: dict) -> dict:
    """``{prefix + key: unit}`` for every numeric key of a field table, and of its mapping keys' tables."""
    out = {}
    for key, f in fields.items():
        sub = _subtable(key, f, tables)
        if sub:
            out.update(_field_units(sub, f"{prefix}{key}.", tables))
        elif _unit_of_field(f) is not None:
            out[prefix + key] = _unit_of_field(f)
    return out


def _si_block(raw, fields: dict, tables: dict):
    """A block as written, its quantities in SI by its field table (for a sweep's base; a value every
    point replaces, and that is no quantity, stays as written)."""
    out = {}
    for key, value in raw.items():
        f = fields.get(key)
        sub = _subtable(key, f, tables) if f is not None else None
        if sub and isinstance(value, dict):
            value = _si_block(value, sub, tables)
        elif f is not None and _unit_of_field(f) is not None and value is not None:
            value = _si_value(value, _unit_of_field(f), key)
        out[str(key)] = value
    return out


def _si_value(value, unit, what):
    from .io.units import quantity
    unit = "" if unit == "1" else unit
    try:
        if isinstance(value, list):
            return [quantity(v, unit, what=what) for v in value]
        return quantity(value, unit, what=what)
    except SpringnetError:
        return value


def _summary_parameters(params: dict, summary: dict) -> dict:
    """The experiment block as summary.json states it: the parsed keys in SI (the cantilever and tip as
    mappings; a sweep's base as written, in SI, and its vary as the grid's SI values); no solver block."""
    tables = _subtables()
    out = {}
    for key, value in params.items():
        if key == "solver" or key.endswith("_raw"):
            continue
        if key == "base" and isinstance(value, dict):       # a sweep's base: as written, not yet parsed
            value = _si_block(value, tables[key], tables)
        out[key] = value
    if "vary" in out and isinstance(summary.get("vary"), dict):
        out["vary"] = summary["vary"]
    return out


def load(name_or_path, set=None) -> Model:  # noqa: A002 - 'set' mirrors --set
    """Load a preset (by name) or a model/scene file, with optional parameter overrides."""
    spec = load_spec(name_or_path)
    return Model(apply_overrides(spec, set))


def loads(text: str, filename: str = "<string>", set=None) -> Model:  # noqa: A002
    """A model from YAML text (``filename`` names it in messages), with optional parameter overrides."""
    return Model(apply_overrides(spec_from_text(text, filename), set))


def from_dict(data: dict, filename: str = "<dict>", set=None) -> Model:  # noqa: A002
    """A model from a dict shaped like the YAML file, with optional parameter overrides."""
    return Model(apply_overrides(spec_from_data(data, filename, Path.cwd()), set))


def presets() -> list[dict]:
    """The shipped presets: name, description, reference, default experiment type."""
    from .io.presets import presets as listed     # (springnet presets imports only that module)
    return listed()
