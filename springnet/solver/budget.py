"""Work bounds of a run: no input may make springnet integrate unboundedly.

Every integrator call gets a step bound proportional to the time it covers
(``solver.max_steps_per_period`` attempted steps and phase starts per drive
period), and a run has a wall-clock budget (``solver.max_wall_time``; kernel compilation is not
counted), checked before every call. A sweep's or an approach's budget covers the whole run, and each
of its points has a budget of its own beside it (``solver.max_point_wall_time``), never more than what
is left of the whole (:meth:`Budget.part`). Both end in a :class:`WorkLimitExceeded` that says which
bound bit, where, and what to change.
"""
from __future__ import annotations

import time

from ..errors import SimulationError

MAX_STEPS_PER_PERIOD = 50_000        # attempted steps + phase starts per drive period, per call
AUTO_DOP853_STEPS_PER_PERIOD = 5_000  # an automatic DOP853 beyond this hands the run to Radau IIA
RUN_WALL_TIME = 600.0                # s: a run's budget, and a sweep's or approach's point's, by default


def default_wall_time() -> float:
    """A run's budget: $SPRINGNET_MAX_WALL_TIME where it is set, else 600 s."""
    given = env_wall_time()
    return RUN_WALL_TIME if given is None else given


def env_wall_time():
    """$SPRINGNET_MAX_WALL_TIME in s, or None where it is not set (springnet.environment checks it)."""
    from ..environment import get
    return get("SPRINGNET_MAX_WALL_TIME")


def whole_budget(solver: dict, points: int, what: str) -> "Budget":
    """The budget of a sweep or an approach of ``points`` points (``what``: its name in messages): the
    solver block's ``max_wall_time``, else $SPRINGNET_MAX_WALL_TIME, else the points' own budgets
    (``max_point_wall_time`` each); the point budget is kept in ``point_wall_time``."""
    point = float(solver.get("max_point_wall_time") or RUN_WALL_TIME)
    given, source = solver.get("max_wall_time"), "solver.max_wall_time"
    if given is None:
        given, source = env_wall_time(), "$SPRINGNET_MAX_WALL_TIME"
    if given is None:
        given, source = point * max(int(points), 1), f"{max(int(points), 1)} points x solver.max_point_wall_time"
    whole = Budget(solver.get("max_steps_per_period") or MAX_STEPS_PER_PERIOD, given, what=what)
    whole.point_wall_time = point
    whole.source = source
    return whole


class WorkLimitExceeded(SimulationError):
    """A work bound was hit. ``kind`` is "steps" or "wall_time"; ``t`` where the integration stopped."""

    def __init__(self, problem, *, kind, t=None, state=None):
        super().__init__(problem)
        self.kind = kind
        self.t = t
        self.state = state           # (phase name, Y) where it stopped, for a steps bound


class Budget:
    """The bounds of one run (shared by every stepper and window of it). ``whole``: the budget of the
    sweep or approach this one is a point of (made by :meth:`part`)."""

    ADVICE = "make the scene cheaper (fewer modes, looser steady.tol)"

    def __init__(self, steps_per_period=MAX_STEPS_PER_PERIOD, wall_time=None, advice=None, *, whole=None,
                 what="run"):
        self.advice = advice or self.ADVICE     # what makes the run cheaper (a ramp has its own)
        self.steps_per_period = float(steps_per_period)
        self.wall_time = float(wall_time if wall_time is not None else default_wall_time())
        self.start = time.monotonic()
        self.excluded = 0.0          # s not counted: compiling or loading kernels (a first run on a machine)
        self.hit = None              # a description of the bound that stopped the run, for summary.json
        self.whole = whole
        self.what = what
        self.point_wall_time = None  # (a whole run's) the budget of each of its points
        self.source = "solver.max_wall_time"      # where wall_time came from, for messages

    @property
    def elapsed(self) -> float:
        return time.monotonic() - self.start - self.excluded

    @property
    def remaining(self) -> float:
        return self.wall_time - self.elapsed

    def exclude(self, seconds: float) -> None:
        """Do not count ``seconds`` (kernel compilation) against the wall-time budget (nor the whole's)."""
        self.excluded += max(float(seconds), 0.0)
        if self.whole is not None:
            self.whole.exclude(seconds)

    def part(self) -> "Budget":
        """The budget of one point of this whole run: its point budget, or what is left of the whole
        where that is less."""
        own = self.point_wall_time if self.point_wall_time is not None else self.wall_time
        part = Budget(self.steps_per_period, max(min(own, self.remaining), 0.0), self.advice, whole=self, what="point")
        part.bound = "point" if own <= self.remaining else "whole"
        return part

    def max_work(self, duration, period, steps_per_period=None) -> int:
        """Attempted steps and phase starts allowed for an integration over ``duration``."""
        spp = self.steps_per_period if steps_per_period is None else min(steps_per_period, self.steps_per_period)
        return int(spp * max(1.0, duration / period)) + 100

    def exhausted(self) -> bool:
        """The whole run's budget is spent (a point's: that of the run it belongs to)."""
        whole = self.whole if self.whole is not None else self
        return whole.elapsed > whole.wall_time

    def describe(self) -> str:
        """Which wall-time bound this is, for messages."""
        if self.whole is not None and getattr(self, "bound", None) == "whole":
            return self.whole.describe()
        if self.whole is not None:
            return f"the point's wall-time budget of {self.wall_time:g} s (solver.max_point_wall_time)"
        if self.what != "run":
            return f"the {self.what}'s wall-time budget of {self.wall_time:g} s ({self.source})"
        return f"the run's wall-time budget of {self.wall_time:g} s (solver.max_wall_time)"

    def check(self, t=None):
        """Raise at the wall-clock bound."""
        if self.elapsed > self.wall_time:
            if self.whole is not None and getattr(self, "bound", None) == "whole":
                raise WorkLimitExceeded(
                    f"{self.whole.describe()} was reached" + (f" (at t = {t:.6g} s)" if t is not None else "")
                    + "; raise solver.max_wall_time (or $SPRINGNET_MAX_WALL_TIME), or run fewer points",
                    kind="wall_time", t=t)
            what = "the point" if self.whole is not None else "the run"
            key = "solver.max_point_wall_time" if self.whole is not None else "solver.max_wall_time"
            raise WorkLimitExceeded(
                f"{what} exceeded its wall-time budget of {self.wall_time:g} s"
                + (f" (at t = {t:.6g} s)" if t is not None else "")
                + f"; raise {key}, or {self.advice}",
                kind="wall_time", t=t)

    def as_dict(self) -> dict:
        out = {"max_steps_per_period": self.steps_per_period, "max_wall_time_s": self.wall_time, "hit": self.hit}
        if self.point_wall_time is not None:
            out["max_point_wall_time_s"] = self.point_wall_time
        return out
