"""Shared helpers for the tip-experiment tests (docs/physics.md §5-§8).

Every test builds its experiment through :func:`tapping_experiment` / :func:`prescribed_experiment`,
so the scenes are written down once and runs can be shared through :func:`run_cached`
(a process-wide cache: a run used by several tests, possibly in several modules, is computed once).

``SPRINGNET_TEST_BACKEND=scipy`` (or ``compiled``) pins ``solver.backend`` in every experiment;
unset, the package's default backend is used.
"""
from __future__ import annotations

import copy
import json
import math
import os
import time

import numpy as np
import pytest

import springnet

BACKEND = os.environ.get("SPRINGNET_TEST_BACKEND") or None

# the paper's default cantilever and tip (docs/physics.md §9), with a small Q so that a run reaches steady
# state in ~100-200 periods instead of ~1200 (Q1 = 220)
A01 = 100e-9
K1 = 4.0
F0 = 75e3
OMEGA = 2 * math.pi * F0
H, R, A0 = 2e-19, 10e-9, 0.2e-9
F_ADHESION = H * R / (6 * A0 ** 2)          # |F_vdW| in contact, H R / (6 a0^2)
SMALL_Q = [30]
SMALL_Q3 = [30, 60, 100]


def _merge(base: dict, extra: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in extra.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def with_backend(exp: dict) -> dict:
    """Pin solver.backend if SPRINGNET_TEST_BACKEND is set (also inside a sweep's base)."""
    if not BACKEND:
        return exp
    exp = copy.deepcopy(exp)
    target = exp["base"] if exp.get("type") == "sweep" else exp
    target.setdefault("solver", {})["backend"] = BACKEND
    return exp


def tapping_experiment(Q=None, z_c="80 nm", **extra) -> dict:
    """A tapping block: paper cantilever/tip, Q (default [30]); ``extra`` is merged (nested dicts too)."""
    exp = {"type": "tapping", "z_c": z_c,
           "cantilever": {"k": "4 N/m", "f0": "75 kHz", "Q": list(Q or SMALL_Q), "free_amplitude": "100 nm"},
           "tip": {"R": "10 nm", "hamaker": "2e-19 J", "a0": "0.2 nm"}}
    if z_c is None:
        exp.pop("z_c")
    return with_backend(_merge(exp, extra))


def prescribed_experiment(**extra) -> dict:
    exp = {"type": "prescribed", "z_c": "80 nm", "amplitude": "100 nm", "frequency": "25 kHz", "cycles": 3}
    return with_backend(_merge(exp, extra))


_MODELS = {}
_RUNS = {}
_TIMES = {}
REPORT = []          # lines printed at the end of the run (recorded, not asserted, quantities)


def load_model(name: str, set=None):  # noqa: A002 - mirrors springnet.load
    key = (name, json.dumps(set, sort_keys=True))
    if key not in _MODELS:
        _MODELS[key] = springnet.load(name, set=set)
    return _MODELS[key]


def run_cached(model: str, experiment: dict, set=None):  # noqa: A002
    """Run (once per process) ``experiment`` on preset/scene ``model``; returns the Result."""
    key = (model, json.dumps(set, sort_keys=True), json.dumps(experiment, sort_keys=True))
    if key not in _RUNS:
        t0 = time.perf_counter()
        _RUNS[key] = load_model(model, set).run(experiment)
        _TIMES[key] = time.perf_counter() - t0
    return _RUNS[key]


def rel(a, b):
    """|a - b| / |b|."""
    return abs(a - b) / abs(b)


def tip_velocity(ts: dict) -> np.ndarray:
    """dz_tip/dt = sum of the mode velocities (docs/physics.md §7)."""
    vs = [ts[k] for k in ts if k[0] == "v" and k[1:].isdigit()]
    return np.sum(vs, axis=0)


def report(line: str):
    """Record a quantity that is reported, not asserted (printed in the terminal summary)."""
    REPORT.append(line)
    print(line)


# -- the session report (merged across xdist workers by tests/conftest.py) --
REPORT_STATE = {"REPORT": "extend", "_TIMES": "max"}


def terminal_summary(terminalreporter):
    """The session report (tests/conftest.py calls it, after merging xdist workers' state)."""
    tr = terminalreporter
    if REPORT:
        tr.section("tapping: recorded quantities (not asserted)")
        for line in REPORT:
            tr.write_line(line)
    if _TIMES:
        tr.section("tapping: wall time per distinct run (slowest first)")
        for (model, _s, exp), dt in sorted(_TIMES.items(), key=lambda kv: -kv[1])[:30]:
            e = json.loads(exp)
            what = {k: e[k] for k in ("type", "z_c", "samples_per_period") if k in e}
            if "cantilever" in e:
                what["Q"] = e["cantilever"].get("Q")
            if (e.get("tip") or {}).get("hamaker") in (0, "0"):
                what["hamaker"] = 0
            if "solver" in e or "steady" in e:
                what.update({k: e[k] for k in ("solver", "steady") if k in e})
            if e.get("type") == "sweep":
                what["vary"] = e.get("vary")
            tr.write_line(f"{dt:7.2f} s  {model}  {what}")
