"""Convergence: observables at the default tolerances agree with a 100x tighter run (solver rtol and
steady-state tol both divided by 100) to 1e-5 relative."""
from __future__ import annotations

import pytest

from tapping_helpers import SMALL_Q, SMALL_Q3, rel, report, run_cached, tapping_experiment

DEFAULT_RTOL, DEFAULT_STEADY_TOL = 1e-9, 1e-7      # the documented defaults (solver.rtol, steady.tol)
OBSERVABLES = ("amplitude", "phase_deg", "dissipated_energy")


def _pair(model, Q):
    default = run_cached(model, tapping_experiment(Q=Q)).summary
    tight = run_cached(model, tapping_experiment(Q=Q, solver={"rtol": DEFAULT_RTOL / 100},
                                                 steady={"tol": DEFAULT_STEADY_TOL / 100})).summary
    return default, tight


def _check(default, tight, label):
    assert default["steady_state"] is True and tight["steady_state"] is True
    # the runs really used the tolerances they were given
    assert default["steady_tol"] == DEFAULT_STEADY_TOL and tight["steady_tol"] == DEFAULT_STEADY_TOL / 100
    diffs = {k: rel(default[k], tight[k]) for k in OBSERVABLES}
    report(f"convergence {label}: " + ", ".join(f"{k} {d:.1e}" for k, d in diffs.items()))
    for k, d in diffs.items():
        assert d < 1e-5, (k, default[k], tight[k])


@pytest.mark.parametrize("model,Q", [("sls", SMALL_Q), ("snls", SMALL_Q3)], ids=["sls-1mode", "snls-3modes"])
def test_default_tolerance_is_converged_small_Q(model, Q):
    default, tight = _pair(model, Q)
    _check(default, tight, f"{model} Q={Q}")


@pytest.mark.slow
@pytest.mark.parametrize("model", ["sls", "snls"])
def test_default_tolerance_is_converged_paper_cantilever(model):
    """The paper's cantilever, Q = (220, 450, 750), three modes, z_c 80 nm."""
    default, tight = _pair(model, [220, 450, 750])
    _check(default, tight, f"{model} Q=[220, 450, 750]")
