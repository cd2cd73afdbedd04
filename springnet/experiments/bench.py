"""The bench experiments, relaxation and creep: a step input on one phase (docs/physics.md §4).

Relaxation: the probe is held at 0 until t_step, then at ``displacement``; the force to hold it. Creep: a
constant external force on the probe from t_step on; the surface position. A linear phase is solved exactly
(matrix exponential); any other by solve_ivp at a tolerance the user sets.
"""
from __future__ import annotations

import time

import numpy as np

from ..errors import SimulationError, SpringnetError
from ..solver.budget import Budget
from ..results import Result
from .base import MAX_EVALUATIONS, MAX_POINTS, SOLVER_KEYS, Experiment, Field, check_step_times, register, with_relaxation_times
from ..solver.linear import step_response
from ..solver.scipy_path import Guarded, StopIntegration

DEFAULT_SOLVER = {"method": "Radau", "rtol": 1e-10}


LOG_DECADES = 6     # spacing: log covers six decades of time after the step


def time_grid(duration, t_step, points, times=None, spacing="linear"):
    """The sample times of a step response: ``times`` as given (sorted), else ``points`` samples over
    [0, duration], evenly (``linear``) or, after the step, evenly in log time over LOG_DECADES decades
    (``log``: the fast part of a response resolved, smooth on a log-time axis), the step instant included."""
    if times is not None:
        t = np.asarray(times, dtype=float)
        return np.sort(t)
    n = int(points)
    if spacing == "log":
        span = duration - t_step
        before = np.linspace(0.0, t_step, max(2, n // 10), endpoint=False) if t_step > 0 else np.zeros(0)
        after = t_step + np.geomspace(span * 10.0 ** -LOG_DECADES, span, n - before.size - 1)
        return np.union1d(np.concatenate([before, after]), [t_step])
    t = np.linspace(0.0, duration, n)
    if 0 < t_step < duration:
        t = np.union1d(t, [t_step])
    return t


def step_run(phase, w_before, w_after, t_step, t, solver, state_scale):
    """Integrate ``phase`` at rest with inputs ``w_before`` until ``t_step``, then ``w_after``.

    Returns (Y (n, T), W (m, T), info). At exactly ``t_step`` the value after the step is reported.
    """
    n = phase.n
    W = np.where(t[None, :] < t_step, np.asarray(w_before)[:, None], np.asarray(w_after)[:, None])
    Y = np.zeros((n, t.size))
    after = t >= t_step
    info = {"method": "none (no internal states)"}
    if n == 0 or not after.any():
        return Y, W, info
    y0 = np.zeros(n)
    budget = Budget(wall_time=solver.get("max_wall_time"))
    limit = int(solver.get("max_evaluations") or MAX_EVALUATIONS)
    # an input that enters through its rate (ud) makes the states jump with it
    if phase.phase == "held":
        du = w_after[0] - w_before[0]
        if du != 0:
            y0 = _jump(phase, y0, w_before[0], w_after[0], limit, budget)
    tau = t[after] - t_step
    lf = phase.linear
    if lf is not None:
        b = lf.B @ np.asarray(w_after, dtype=float)
        Y[:, after] = step_response(lf.A, b, y0, tau)
        info = {"method": "exact (matrix exponential of the linear reduced system)"}
        return Y, W, info
    method = solver.get("method", "Radau")
    rtol = float(solver.get("rtol", 1e-10))
    atol = float(solver.get("atol", rtol * state_scale))
    from scipy.integrate import solve_ivp      # (on use: scipy.integrate is a slow import)
    wa = np.asarray(w_after, dtype=float)
    t0 = time.perf_counter()
    rhs = Guarded(lambda s, y: phase.rhs(y, wa), [0], limit, budget)
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            sol = solve_ivp(rhs, (0.0, float(tau[-1]) if tau[-1] > 0 else 1e-30), y0,
                            method=method, t_eval=tau, rtol=rtol, atol=atol, dense_output=False)
    except StopIntegration:
        raise SimulationError(f"solve_ivp ({method}) needed more than {limit} evaluations of the equations "
                              f"for {float(tau[-1]):.3g} s; shorten duration, loosen solver.rtol or raise "
                              "solver.max_evaluations") from None
    except ValueError as err:
        from ..solver.scipy_path import NON_FINITE, non_finite_jacobian
        if not non_finite_jacobian(err):
            raise
        raise SimulationError(f"the integrator ({method}) failed: {NON_FINITE}") from None
    if not sol.success:
        raise SimulationError(f"the integrator failed: {rhs.failed(sol.message)}")
    Y[:, after] = sol.y
    info = {"method": f"solve_ivp {method}", "rtol": rtol, "atol": atol, "nfev": int(sol.nfev),
            "integration_time_s": time.perf_counter() - t0}
    return Y, W, info


def _jump(phase, y0, u0, u1, limit, budget):
    """States after a position step of the held probe: dy/du = d(rhs)/d(ud) (dashpots are rigid to impulses),
    integrated over u from u0 to u1 within ``limit`` evaluations and the wall-time ``budget``."""
    lf = phase.linear
    if lf is not None:
        return y0 + lf.B[:, 1] * (u1 - u0)

    def dydu(u, y):
        return phase.rhs(y, np.array([u, 1.0])) - phase.rhs(y, np.array([u, 0.0]))

    from scipy.integrate import solve_ivp
    rhs = Guarded(dydu, [0], limit, budget, axis=("u", "m"))
    try:
        with np.errstate(all="ignore"):
            if np.allclose(dydu(u0, y0), 0) and np.allclose(dydu(u1, y0), 0):
                return y0
            sol = solve_ivp(rhs, (u0, u1), y0, method="DOP853", rtol=1e-12, atol=1e-15 * max(abs(u1 - u0), 1e-30))
    except StopIntegration:
        raise SimulationError(f"the states' jump at the step ({u1 - u0:.3g} m) needed more than {limit} "
                              "evaluations of the equations; raise solver.max_evaluations") from None
    if not sol.success:
        raise SimulationError(f"the states' jump at the step ({u1 - u0:.3g} m) could not be integrated: "
                              f"{rhs.failed(sol.message)}")
    return sol.y[:, -1]


FAR = (1e100, 1e200, 1e300)     # real s (times 1/duration) where K(s) is read for its limit at the step


def _step_limit(transform, scale):
    """lim s F(s), s -> infinity (the initial value theorem: each function's value just after the step) from
    s F(s) at the points FAR / scale, extrapolated (Aitken): its last value where it has settled to round-off,
    else finite where the increments shrink, else infinite
    (a springpot meeting the step without a spring in series)."""
    import numpy as np
    with np.errstate(over="ignore", under="ignore"):
        f1, f2, f3 = (np.real(transform(np.array([s / scale], dtype=complex))[0]) * (s / scale) for s in FAR)
    d1, d2 = f2 - f1, f3 - f2
    with np.errstate(all="ignore"):
        r = np.where(d1 != 0, d2 / np.where(d1 != 0, d1, 1.0), 0.0)
        limit = np.where(np.abs(r) < 1, f3 + d2 * r / (1 - r), np.copysign(np.inf, f3))
    return np.where(np.abs(d2) <= 1e-12 * np.abs(f3), f3, limit)       # (settled to round-off)


def laplace_step(model, phase: str, amplitude: float, t_step: float, t, columns) -> tuple[dict, dict]:
    """The step response of a linear network with springpots, by the inverse Laplace transform (solver.laplace)
    of the nodal K(s) (network.nodal): held, the reaction -K(s) x_0 / s less the impulse -c_inf x_0 of the
    dashpots at the step (c_inf = lim K(s)/s); free, X(s) = F_0 / (s K(s)). Internal nodes: x_j = x_probe (1 - u_j). At the
    step itself the limit s -> infinity (the initial value theorem; infinite where a springpot meets the step
    without a spring in series). Returns (columns, solver info)."""
    import numpy as np
    from .dynamic import NodalForm
    from ..solver.laplace import NODES, invert_checked
    nodal = NodalForm(model.network)
    held = phase == "held"
    c_inf = nodal.nodal.static_stiffness(nodal.c) if held else 0.0
    inner = [n for n in model.network.nodes if n != model.network.probe]

    def transform(s):
        K, u = nodal.laplace_stiffness(s, nodes=True)
        x = amplitude / s if held else amplitude / (s * K)
        first = -(K - c_inf * s) * amplitude / s if held else x       # (the reaction: the network pushes back)
        return np.concatenate([first[..., None], x[..., None], x[..., None] * (1 - u)], axis=-1)

    after = t >= t_step
    tau = t[after] - t_step
    cols = np.zeros((t.size, 2 + len(inner)))
    pos = tau > 0
    err = 0.0
    if np.any(pos):
        cols[np.flatnonzero(after)[pos]], err = invert_checked(transform, tau[pos])
    warnings = []
    if np.any(tau == 0):
        # (the dashpots' impulse c_inf s x_0 would swamp the rest of K(s) at these s: that instant is not read)
        jump = _step_limit(transform, max(float(tau[-1]), 1e-300)) if c_inf == 0 else np.full(cols.shape[1], np.nan)
        if c_inf != 0:
            warnings.append("the force at the step instant itself is not computed (NaN) for a network whose "
                            "dashpots take an impulse at the step and that has springpots; the samples after it are")
        cols[np.flatnonzero(after)[tau == 0]] = jump
    out = {"reaction": cols[:, 0] if held else np.zeros(t.size), "surface": cols[:, 1] if held else cols[:, 0]}
    # ``columns`` (the experiment's, as step_timeseries takes them) of the outputs and the input (the applied force)
    ts = {"t": t, **_first_columns(columns([np.where(after, amplitude, 0.0)], model.network.material), out)}
    for j, node in enumerate(inner):
        ts[node_column(model, node)] = cols[:, 2 + j]
    info = {"method": "inverse Laplace transform of the nodal K(s) (Talbot contour)", "nodes": NODES,
            "inversion_error": err}
    if warnings:
        info["warnings"] = warnings
    return ts, info


def _first_columns(first: dict, out: dict) -> dict:
    """A step run's leading columns: ``first`` maps a column to an output's name, ``(name, sign)`` (that output
    times the sign) or an array (an input)."""
    cols = {}
    for k, v in first.items():
        if isinstance(v, tuple):
            cols[k] = v[1] * out[v[0]]
        else:
            cols[k] = out[v] if isinstance(v, str) else v
    return cols


def node_column(model, node: str) -> str:
    """The column of an internal node's position: x_<node> (m), or strain_<node> in a material."""
    return f"strain_{node}" if model.network.material else f"x_{node}"


def step_timeseries(model, phase, Y, W, t, first: dict) -> dict:
    """Columns of a bench step run: ``first`` (t, force, surface in the order wanted; a value ``(name, sign)``:
    that output times the sign), then every internal node's position and every element's force and dashpot's
    power (a material: each node's strain, each element's stress and its dissipated power per unit volume)."""
    out = phase.outputs(Y, W)
    pos = phase.positions(Y, W)
    ts = {"t": t, **_first_columns(first, out)}
    material = model.network.material
    for node in phase.node_names:
        if node != model.network.probe:
            ts[node_column(model, node)] = pos[node]
    for k, v in out.items():
        if k.startswith(("force_", "power_")):
            if material:
                k = "stress_" + k[6:] if k.startswith("force_") else "power_density_" + k[6:]
            ts[k] = v
    return ts


def material_input(model, p, network_key, material_key, example):
    """The step of a bench experiment: ``p[network_key]`` over a network, ``p[material_key]`` over a material
    (docs/physics.md §14), the other refused with one clear message (located at the key written)."""
    material = model.network.material
    want, other = (material_key, network_key) if material else (network_key, material_key)
    if p.get(other) is not None:
        what = "a material (its elements give moduli)" if material else "a network of stiffnesses, not a material"
        raise SpringnetError(f"{other} is for {'networks' if material else 'materials'}; model '{model.name}' is "
                             f"{what}: give {want} (e.g. {want}: {example[want]})", key=other)
    if p.get(want) is None:
        raise SpringnetError(f"missing key '{want}' (e.g. {want}: {example[want]})", key="type")
    return p[want]


class StepExperiment(Experiment):
    """A step of one input at t_step on one phase, sampled at a time grid: ``fields`` from :meth:`step_fields`;
    a subclass says which phase, the inputs before and after the step, the columns and the summary."""
    phase = ""

    @staticmethod
    def step_fields(key: str, field: Field, t_step_doc: str) -> dict:
        return {
            key: field,
            "t_step": Field("s", 0.0, doc=t_step_doc),
            "duration": Field("s", required=True, doc="length of the run, from t = 0"),
            "points": Field("", 2001, kind="int", maximum=MAX_POINTS, doc="number of sample times"),
            "spacing": Field(None, "linear", kind="str", choices=("linear", "log"),
                             doc="linear, or log: points log-spaced over six decades after t_step"),
            "times": Field("s", None, kind="list", doc="sample times instead of points and spacing"),
            "solver": Field(None, None, kind="mapping", fields=SOLVER_KEYS,
                            doc="integrator of a nonlinear network (solver keys)"),
        }

    def parse(self, raw, file=None):
        return check_step_times(super().parse(raw, file), raw, file, f"experiment {self.name}")

    def run(self, model, p, times=None):
        t = time_grid(p["duration"], p["t_step"], p["points"], times if times is not None else p["times"],
                      p["spacing"])
        if model.network.springpots:            # a linear network with springpots: K(s), inverted
            ts, info = laplace_step(model, self.phase, self.inputs(model, p)[1][0], p["t_step"], t, self.columns)
            return Result(self.name, model.name, ts, self.summary(model, ts, t >= p["t_step"])), info
        phase = model.phase(self.phase)
        before, after_step, scale = self.inputs(model, p)
        Y, W, info = step_run(phase, before, after_step, p["t_step"], t, model.solver_options(p), state_scale=scale)
        ts = step_timeseries(model, phase, Y, W, t, self.columns(W, model.network.material))
        summary = self.summary(model, ts, t >= p["t_step"])
        if phase.implicit:
            summary["constraint_residual"] = phase.max_residual
        return Result(self.name, model.name, ts, summary), info


@register
class Relaxation(StepExperiment):
    """Stress relaxation: the probe held at 0, stepped to displacement at t_step; the force F(t) to hold it."""
    name = "relaxation"
    phase = "held"
    fields = {**StepExperiment.step_fields("displacement", Field("m", doc="probe step, e.g. -5 nm (a network)"),
                                           "time of the step (the probe is at 0 before)"),
              "strain": Field("", doc="strain step of a material, e.g. 0.01 (docs/physics.md §14)")}
    requires_one_of = ("displacement", "strain")
    EXAMPLE = {"displacement": "-5 nm", "strain": 0.01}

    def inputs(self, model, p):
        u1 = material_input(model, p, "displacement", "strain", self.EXAMPLE)
        return [0.0, 0.0], [u1, 0.0], max(abs(u1), 1e-12)

    def columns(self, W, material=False):
        # a material: strain plays the displacement and the stress its reaction with the sign of a spring's
        # E strain (tension positive)
        if material:
            return {"stress": ("reaction", -1.0), "strain": "surface"}
        return {"force": "reaction", "surface": "surface"}

    def summary(self, model, ts, after):
        material = model.network.material
        F = ts["stress" if material else "force"]
        name = "stress" if material else "force"
        return with_relaxation_times(model, {
            f"initial_{name}": float(F[after][0]) if after.any() else 0.0,
            f"final_{name}": float(F[-1]),
            "relaxed_fraction": float(1 - F[-1] / F[after][0]) if after.any() and F[after][0] != 0 else 0.0,
        })


@register
class Creep(StepExperiment):
    """Creep: a constant force on the probe from t_step on; the surface position x(t)."""
    name = "creep"
    phase = "free"
    fields = {**StepExperiment.step_fields("force", Field("N", doc="applied force, e.g. -35 nN (downward; a network)"),
                                           "time the force is switched on"),
              "stress": Field("Pa", doc="applied stress on a material, e.g. 1 kPa (docs/physics.md §14)")}
    requires_one_of = ("force", "stress")
    EXAMPLE = {"force": "-35 nN", "stress": "1 kPa"}

    def inputs(self, model, p):
        F = material_input(model, p, "force", "stress", self.EXAMPLE)
        return [0.0], [F], max(abs(F) / max(model.static_stiffness_estimate(), 1e-30), 1e-15)

    def columns(self, W, material=False):
        if material:
            return {"strain": "surface", "stress": W[0]}
        return {"surface": "surface", "force": W[0]}

    def summary(self, model, ts, after):
        name = "strain" if model.network.material else "displacement"
        x = ts["strain" if model.network.material else "surface"]
        return {f"instant_{name}": float(x[after][0]) if after.any() else 0.0,
                f"final_{name}": float(x[-1])}
