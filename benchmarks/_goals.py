"""The registry of benchmarks/goals.py: one function per goal of issue 11, each measuring its figure and
its baseline in the same run.

A goal module (benchmarks/goals.py, benchmarks/goals_kernels.py, any benchmarks/goals_*.py) registers
its functions with ``@goal(name, item, title)``. A goal function takes the run's context (``ctx.args``:
the parsed command line, ``ctx.log``: print and keep a line, ``ctx.repeat``: repeats of cheap
measurements) and returns a :class:`Outcome`: its table (headers, rows), the headline figure against its
target and baseline, whether it is met (None: not decidable here) and its raw data for the JSON.
"""
from __future__ import annotations

import dataclasses
import statistics
import time

REGISTRY = {}        # name -> Goal, in registration order


@dataclasses.dataclass
class Goal:
    name: str
    item: str          # the item, e.g. "6"
    title: str
    func: object
    slow: bool = False  # skipped by --quick


@dataclasses.dataclass
class Outcome:
    figure: str                      # the measured headline, e.g. "max 55 periods"
    target: str                      # e.g. "<= 60 periods on every scene"
    baseline: str = "-"              # the same figure for the baseline, measured in this run
    met: bool | None = None
    headers: list = dataclasses.field(default_factory=list)
    rows: list = dataclasses.field(default_factory=list)
    notes: list = dataclasses.field(default_factory=list)
    data: dict = dataclasses.field(default_factory=dict)


def goal(name, item, title, slow=False):
    """Register a goal function under ``name`` (issue 11 item ``item``)."""
    def wrap(func):
        if name in REGISTRY:
            raise ValueError(f"goal '{name}' is registered twice")
        REGISTRY[name] = Goal(name, str(item), title, func, slow)
        return func
    return wrap


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def timed(func, *args, **kw):
    """(result, wall seconds, process CPU seconds) of one call."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = func(*args, **kw)
    return out, time.perf_counter() - t0, time.process_time() - c0
