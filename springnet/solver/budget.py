"""Work bounds of a run: no input may make springnet integrate unboundedly.

Every integrator call gets a step bound proportional to the time it covers
(``solver.max_steps_per_period`` attempted steps and phase starts per drive
period), and a run has a wall-clock budget (``solver.max_wall_time``; kernel compilation is not
counted), checked before every call. Both end in a :class:`WorkLimitExceeded` that says which
bound bit, where, and what to change.
"""
from __future__ import annotations

import os
import time

from ..errors import SimulationError

MAX_STEPS_PER_PERIOD = 50_000        # attempted steps + phase starts per drive period, per call
AUTO_DOP853_STEPS_PER_PERIOD = 5_000  # an automatic DOP853 beyond this hands the run to Radau IIA


def default_wall_time() -> float:
    """600 s per run (a sweep: per point), or $SPRINGNET_MAX_WALL_TIME (seconds) where it is set."""
    try:
        value = float(os.environ.get("SPRINGNET_MAX_WALL_TIME", "600"))
    except ValueError:
        return 600.0
    return value if value > 0 else 600.0




class WorkLimitExceeded(SimulationError):
    """A work bound was hit. ``kind`` is "steps" or "wall_time"; ``t`` where the integration stopped."""

    def __init__(self, problem, *, kind, t=None, state=None):
        super().__init__(problem)
        self.kind = kind
        self.t = t
        self.state = state           # (phase name, Y) where it stopped, for a steps bound


class Budget:
    """The bounds of one run (shared by every stepper and window of it)."""

    ADVICE = "make the scene cheaper (fewer modes, looser steady.tol)"

    def __init__(self, steps_per_period=MAX_STEPS_PER_PERIOD, wall_time=None, advice=None):
        self.advice = advice or self.ADVICE     # what makes the run cheaper (a ramp has its own)
        self.steps_per_period = float(steps_per_period)
        self.wall_time = float(wall_time if wall_time is not None else default_wall_time())
        self.start = time.monotonic()
        self.excluded = 0.0          # s not counted: compiling or loading kernels (a first run on a machine)
        self.hit = None              # a description of the bound that stopped the run, for summary.json

    @property
    def elapsed(self) -> float:
        return time.monotonic() - self.start - self.excluded

    def exclude(self, seconds: float) -> None:
        """Do not count ``seconds`` (kernel compilation) against the wall-time budget."""
        self.excluded += max(float(seconds), 0.0)

    def max_work(self, duration, period, steps_per_period=None) -> int:
        """Attempted steps and phase starts allowed for an integration over ``duration``."""
        spp = self.steps_per_period if steps_per_period is None else min(steps_per_period, self.steps_per_period)
        return int(spp * max(1.0, duration / period)) + 100

    def check(self, t=None):
        """Raise at the wall-clock bound."""
        if self.elapsed > self.wall_time:
            raise WorkLimitExceeded(
                f"the run exceeded its wall-time budget of {self.wall_time:g} s"
                + (f" (at t = {t:.6g} s)" if t is not None else "")
                + f"; raise solver.max_wall_time, or {self.advice}",
                kind="wall_time", t=t)

    def as_dict(self) -> dict:
        return {"max_steps_per_period": self.steps_per_period, "max_wall_time_s": self.wall_time,
                "hit": self.hit}
