"""Shared machinery of the bench experiments (relaxation, creep): a step input on one phase.

A linear phase is solved exactly (matrix exponential); any other by solve_ivp
at a tolerance the user sets.
"""
from __future__ import annotations

import time

import numpy as np

from ..errors import SimulationError
from ..solver.budget import Budget
from .base import MAX_EVALUATIONS
from ..solver.linear import step_response
from ..solver.scipy_path import StopIntegration, guarded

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
    # an input that enters through its rate (ud) makes the states jump with it
    if phase.phase == "held":
        du = w_after[0] - w_before[0]
        if du != 0:
            y0 = _jump(phase, y0, w_before[0], w_after[0])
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
    budget = Budget(wall_time=solver.get("max_wall_time"))
    limit = int(solver.get("max_evaluations") or MAX_EVALUATIONS)
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            sol = solve_ivp(guarded(lambda s, y: phase.rhs(y, wa), [0], limit, budget),
                            (0.0, float(tau[-1]) if tau[-1] > 0 else 1e-30), y0,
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
        raise SimulationError(f"the integrator failed: {sol.message}")
    Y[:, after] = sol.y
    info = {"method": f"solve_ivp {method}", "rtol": rtol, "atol": atol, "nfev": int(sol.nfev),
            "integration_time_s": time.perf_counter() - t0}
    return Y, W, info


def _jump(phase, y0, u0, u1):
    """States after a position step of the held probe: dy/du = d(rhs)/d(ud) (dashpots are rigid to impulses)."""
    lf = phase.linear
    if lf is not None:
        return y0 + lf.B[:, 1] * (u1 - u0)

    def dydu(u, y):
        return phase.rhs(y, np.array([u, 1.0])) - phase.rhs(y, np.array([u, 0.0]))

    if np.allclose(dydu(u0, y0), 0) and np.allclose(dydu(u1, y0), 0):
        return y0
    from scipy.integrate import solve_ivp
    sol = solve_ivp(dydu, (u0, u1), y0, method="DOP853", rtol=1e-12, atol=1e-15 * max(abs(u1 - u0), 1e-30))
    return sol.y[:, -1]


def step_timeseries(model, phase, Y, W, t, first: dict) -> dict:
    """Columns of a bench step run: ``first`` (t, force, surface in the order wanted),
    then every internal node's position and every element's force and dashpot's power."""
    out = phase.outputs(Y, W)
    pos = phase.positions(Y, W)
    ts = {"t": t}
    for k, v in first.items():
        ts[k] = out[v] if isinstance(v, str) else v
    for node in phase.node_names:
        if node != model.network.probe:
            ts[f"x_{node}"] = pos[node]
    for k, v in out.items():
        if k.startswith(("force_", "power_")):
            ts[k] = v
    return ts
