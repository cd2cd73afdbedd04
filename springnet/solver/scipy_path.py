"""Reference time stepping: scipy's solve_ivp, one call per phase, terminal events, restarts."""
from __future__ import annotations

import numpy as np

from ..errors import SimulationError
from .budget import Budget, WorkLimitExceeded
from .events import PhaseMachine
from .sampling import extra_samples, refined_max, sample
from .tables import OBSERVABLES

# a right-hand side evaluation costs about this fraction of an attempted step (DOP853: 12 stages)
_EVALS_PER_STEP = 12


class StopIntegration(Exception):
    """Raised by a Guarded right-hand side at its evaluation bound."""


class Guarded:
    """``f`` with a bound on its calls (StopIntegration) and the wall-time budget checked every 2000 calls. An
    overflow returns inf, and so does a domain error (ZeroDivisionError; ValueError, math's "math domain
    error"): the integrator rejects that trial step and tries a shorter one. The first domain error or
    non-finite value is kept (``undefined``: what, at which t) and :meth:`failed` says it when the
    integration fails."""

    def __init__(self, f, counter, limit, budget, axis=("t", "s")):
        self.f, self.counter, self.limit, self.budget = f, counter, limit, budget
        self.axis = axis                # the integration variable and its unit, as the message names them
        self.undefined = None

    def __call__(self, t, Y):
        counter = self.counter
        counter[0] += 1
        if counter[0] > self.limit:
            raise StopIntegration
        if counter[0] % 2000 == 0:
            self.budget.check(t if self.axis[0] == "t" else None)
        try:
            out = self.f(t, Y)
        except OverflowError:
            return np.full(np.shape(Y), np.inf)
        except (ZeroDivisionError, ValueError) as err:
            if self.undefined is None:
                self.undefined = f"{str(err) or type(err).__name__} at {self.axis[0]} = {float(t):.9g} {self.axis[1]}"
            return np.full(np.shape(Y), np.inf)
        if self.undefined is None and not np.all(np.isfinite(out)):
            self.undefined = f"a non-finite value at {self.axis[0]} = {float(t):.9g} {self.axis[1]}"
        return out

    def failed(self, message: str) -> str:
        """``message`` (a failed integration's), with the equations' first domain error when there was one."""
        if self.undefined is None:
            return message
        return f"{message} (the equations were undefined at a trial state: {self.undefined})"


def non_finite_jacobian(err: ValueError) -> bool:
    """Whether a ValueError out of solve_ivp is scipy's lu_factor refusing a Jacobian with inf or nan entries:
    an implicit method (Radau, BDF) estimates it by differences of the guarded right-hand side, which is inf
    where a force law overflows or leaves its domain (an explicit method rejects such a step instead)."""
    return "must not contain infs or NaNs" in str(err)


NON_FINITE = "the equations give a non-finite value (a force law overflows, or leaves its domain)"


class ScipyStepper:
    """Advance a scene through its phases with solve_ivp (any of its methods)."""

    name = "scipy"

    def __init__(self, machine: PhaseMachine, method="DOP853", rtol=1e-10, atol=None, max_step=None, budget=None,
                 steps_per_period=None):
        self.m = machine
        self.steps_per_period = steps_per_period      # a tighter per-call bound than the budget's (auto DOP853)
        self.method = method
        self.rtol = rtol
        self.atol = atol           # callable(phase) -> vector, or None
        self.max_step = max_step or machine.period / 50
        self.budget = budget if budget is not None else Budget()
        self.nfev = 0
        self.steps = 0

    def advance(self, name, t, Y, t_end, record=None):
        """Integrate from t to t_end; returns (phase, Y). ``record`` collects (t0, t1, phase, dense)."""
        from scipy.integrate import solve_ivp      # (on use: scipy.integrate is a slow import)
        m = self.m
        first = 1e-7 * m.period
        self.budget.check(t)
        limit = _EVALS_PER_STEP * self.budget.max_work(t_end - t, m.period, self.steps_per_period)
        counter = [0]
        while t < t_end:
            exit_now, offset = m.starts_exiting(name, t, Y)
            if exit_now:
                m.note_duration(name, 0.0, t)
                name, Y = m.switch(name, t, Y)
                continue
            h = m.exit_function(name)
            event = lambda s, y, h=h, off=offset: h(s, y) + off
            event.terminal = True
            event.direction = -1
            atol = self.atol(name) if self.atol else 1e-12
            counter[0] += 1                   # a phase start counts as work (instant phases)
            rhs = Guarded(m.rhs(name), counter, limit, self.budget)
            try:
                with np.errstate(over="ignore", invalid="ignore"):
                    sol = solve_ivp(rhs, (t, t_end), Y,
                                    method=self.method, rtol=self.rtol, atol=atol, events=event,
                                    max_step=self.max_step, first_step=min(first, t_end - t),
                                    dense_output=record is not None)
            except StopIntegration:
                cause, advice, key = m.why_stiff(name)
                hint = advice or ("raise solver.max_steps_per_period if this is expected" if self.method == "Radau"
                                  else "try solver: {method: Radau}, or raise solver.max_steps_per_period")
                err = WorkLimitExceeded(
                    f"solve_ivp ({self.method}) needed more than {limit} evaluations for "
                    f"{(t_end - t) / m.period:.3g} drive periods from t = {t:.9g} s ({m.describe(name, t, Y)}): "
                    f"{cause}; {hint}", kind="steps", t=t, state=(name, Y))
                err.key = key
                raise err from None
            except ValueError as err:
                if not non_finite_jacobian(err):
                    raise
                raise SimulationError(f"solve_ivp ({self.method}) failed after t = {t:.9g} s ({m.describe(name, t, Y)}): "
                                      + NON_FINITE) from None
            if sol.status < 0:
                yl = sol.y[:, -1]
                why = (": " + NON_FINITE
                       if m.not_finite(name, sol.t[-1], yl) else
                       ": " + rhs.failed(sol.message) + ("" if self.method in ("Radau", "BDF", "LSODA") else
                                                        f" ({m.why_stiff(name)[0]}: try solver: {{method: Radau}})"))
                raise SimulationError(f"solve_ivp ({self.method}) failed at t = {sol.t[-1]:.9g} s "
                                      f"({m.describe(name, sol.t[-1], yl)}){why}")
            self.nfev += sol.nfev
            self.steps += len(sol.t) - 1
            if record is not None:
                record.append((t, sol.t[-1], name, sol.sol))
            t_new = sol.t[-1]
            Y = sol.y[:, -1].copy()
            if sol.status == 1:
                t_ev = sol.t_events[0][-1]
                Y = sol.y_events[0][-1].copy()
                m.note_duration(name, t_ev - t, t_ev)
                t = t_ev
                name, Y = m.switch(name, t, Y)
            else:
                t = t_new
        return name, Y

    def advance_window(self, name, t, Y, t_end, sample_times=None, track=False, trial=False, extra=None):
        """Like the compiled stepper: integrate a window; optionally sample and find the peaks; ``extra``
        (t_from, spacing, gap): samples at the events and near the surface (samples["extra"])."""
        record = [] if (sample_times is not None or extra is not None) else None
        name, Y = self.advance(name, t, Y, t_end, record=record)
        samples = None
        if sample_times is not None:
            times = np.asarray(sample_times, dtype=float)
            obs, contact, modes, node_names, nodes = sample(self.m, record, times)
            peaks = {}
            if track:
                for which in (0, 1, 6):
                    vals = obs[which]
                    if which == 1:
                        if not contact.any():
                            peaks[which] = np.nan
                            continue
                        vals = np.where(contact, vals, -np.inf)
                    peaks[which] = refined_max(self.m, record, times, vals, OBSERVABLES[which])[0]
            samples = {"obs": obs, "contact": contact, "modes": modes, "node_names": node_names,
                       "nodes": nodes, "peaks": peaks}
        if extra is not None:
            samples = samples or {"node_names": self.m.phase(name).node_names}
            samples["extra"] = extra_samples(self.m, record, *extra)
        return name, Y, samples
