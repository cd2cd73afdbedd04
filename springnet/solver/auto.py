"""The automatic method choice at run time: DOP853, handed over to Radau IIA where the run turns stiff.

A sample's stiffness can depend on where the tip is (Gotsmann's damping grows
as exp(indentation / z0), a Hertz contact stiffens with depth, a nonlinear
network's rates change with its state), so no estimate made at rest decides it.
An automatic DOP853 runs under a tight step bound
(:data:`~springnet.solver.budget.AUTO_DOP853_STEPS_PER_PERIOD`); when a window
hits it, that window is repeated with Radau IIA, which runs the rest of the
run. The hand-over is reported (``solver.method_switch`` in summary.json).
"""
from __future__ import annotations

from .budget import AUTO_DOP853_STEPS_PER_PERIOD, WorkLimitExceeded


class AutoStepper:
    """``make(method, steps_per_period)`` builds a stepper; this one starts with ``first`` (DOP853)."""

    def __init__(self, make, first="DOP853"):
        self._make = make
        self.first = first           # DOP853, or ExpDOP853 (a stiff linear network, solver.expdop853)
        self.current = make(first, AUTO_DOP853_STEPS_PER_PERIOD)
        self.switch = None           # why and where DOP853 handed over to Radau IIA
        self._retired = []

    @property
    def name(self):
        return self.current.name

    @property
    def method(self):
        return self.current.method

    @property
    def nfev(self):
        return self.current.nfev + sum(s.nfev for s in self._retired)

    @property
    def steps(self):
        return self.current.steps + sum(s.steps for s in self._retired)

    def __getattr__(self, item):
        if item.startswith("_") or item == "current":
            raise AttributeError(item)
        return getattr(self.current, item)

    def advance_window(self, name, t, Y, t_end, sample_times=None, track=False, trial=False, extra=None):
        """As the stepper's; ``trial`` (a shooting iterate): a stiff window raises instead of switching."""
        try:
            return self.current.advance_window(name, t, Y, t_end, sample_times=sample_times, track=track, extra=extra)
        except WorkLimitExceeded as err:
            if err.kind != "steps" or self.switch is not None or trial:
                raise
            self._retired.append(self.current)
            self.current = self._make("Radau", None)
            self.switch = (f"{self.first} handed over to Radau IIA at t = {err.t:.6g} s (more than "
                           f"{AUTO_DOP853_STEPS_PER_PERIOD} steps per drive period: stiff there)")
            return self.current.advance_window(name, t, Y, t_end, sample_times=sample_times, track=track, extra=extra)
