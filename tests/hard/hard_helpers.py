"""Shared helpers of the hard-case suite: run a scene with work bounds, record what each case measured.

Every case states an invariant or a converged reference it checks and records the measured value next
to its bound; ``conftest.py`` prints the table at the end of the run (docs/numerics.md holds one).
Each run carries a wall-time bound (``solver.max_wall_time``), so no case can run unboundedly.
"""
from __future__ import annotations

import copy
import time

import springnet

ROWS = []            # (case, check, measured, bound, seconds, periods)
WALL = "120 s"       # the work bound of every run in this suite


def record(case, check, measured, bound, seconds, periods=None):
    ROWS.append((case, check, measured, bound, seconds, periods))


def _bounded(exp):
    exp = copy.deepcopy(exp)
    target = exp["base"] if exp.get("type") == "sweep" else exp
    target.setdefault("solver", {}).setdefault("max_wall_time", WALL)
    return exp


def tapping(model, set=None, **exp):  # noqa: A002 - mirrors springnet.load
    """(summary, seconds) of a tapping run of ``model`` (a preset, path or dict) under the suite's bound."""
    m = springnet.from_dict(model) if isinstance(model, dict) else springnet.load(model, set=set)
    t0 = time.perf_counter()
    r = m.run(_bounded({"type": "tapping", **exp}))
    return r.summary, time.perf_counter() - t0


def rel(a, b, floor=0.0):
    return abs(a - b) / max(abs(b), floor, 1e-300)


def energy_scale(s):
    """k_1 A_01^2 / Q_1: the energy floor of the steady criterion (J)."""
    c = s["cantilever"]
    return c["k"] * c["free_amplitude"] ** 2 / c["Q"][0]


def balance(s):
    """|E_ts - E_dash - W_vdw| relative to max(|E_ts|, the energy floor 1e-3 k A^2 / Q)."""
    return abs(s["energy_balance_residual"]) / max(abs(s["dissipated_energy"]), 1e-3 * energy_scale(s))


# -- the session report (merged across xdist workers by tests/conftest.py) --
REPORT_STATE = {"ROWS": "extend"}


def terminal_summary(terminalreporter):
    """The session report (tests/conftest.py calls it, after merging xdist workers' state)."""
    if not ROWS:
        return
    tr = terminalreporter
    tr.section("hard cases: case | check | measured | bound | seconds | periods")
    for case, check, measured, bound, seconds, periods in ROWS:
        m = f"{measured:.3g}" if isinstance(measured, float) else str(measured)
        tr.write_line(f"{case} | {check} | {m} | {bound} | {seconds:.2f} | {periods if periods is not None else ''}")
