"""Free cantilever, energy balance (docs/physics.md §8) and the mode-1 energy balance per cycle.

Default-run scenes use the paper's cantilever and tip with a small Q (Q1 = 30, or [30, 60, 100]
for three modes) so that steady state comes after ~100-200 periods.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import trapezoid      # (numpy has np.trapezoid from 2.0 only: the floor is 1.23)

from tapping_helpers import (A01, SMALL_Q, SMALL_Q3, rel, report, run_cached, tapping_experiment)

BALANCE_MODELS = ["sls", "wiechert", "nafion", "snls"]


# --------------------------------------------------------------------------- free cantilever
@pytest.mark.parametrize("Q", [SMALL_Q, SMALL_Q3], ids=["1mode", "3modes"])
def test_free_cantilever_amplitude_and_phase(Q):
    """z_c = 1 um: the tip never comes near the surface; mode 1 is the driven resonator at resonance,
    so A_1 = A_01 (to 1e-6 relative) and phi_1 = 90 deg (to 1e-4 deg), with no contact at all."""
    r = run_cached("sls", tapping_experiment(Q=Q, z_c="1 um"))
    s = r.summary
    assert s["steady_state"] is True
    assert rel(s["amplitude"], A01) < 1e-6, s["amplitude"]
    assert abs(s["setpoint"] - 1.0) < 1e-6
    assert abs(s["phase_deg"] - 90.0) < 1e-4, s["phase_deg"]
    assert s["contact_fraction"] == 0.0
    assert not np.any(r.timeseries["contact"] > 0)
    assert s["max_reaction"] == 0.0
    # no contact: the tip-sample force is the far attraction only, ~1e-15 N at 900 nm
    assert np.max(np.abs(r.timeseries["force"])) < 1e-12


# --------------------------------------------------------------------------- energy balance
def _balance_check(s, tol=1e-6):
    E_ts, E_dash, W_vdw = s["dissipated_energy"], s["dashpot_dissipation"], s["vdw_work"]
    assert s["steady_state"] is True, s.get("steady_state_note")
    assert E_ts > 0 and E_dash > 0
    resid = E_ts - E_dash - W_vdw
    assert abs(resid) <= tol * abs(E_ts), f"E_ts {E_ts:.10g} E_dash {E_dash:.10g} W_vdw {W_vdw:.10g} " \
                                          f"residual/E_ts {resid / E_ts:.3g}"
    # the summary's own residual is the same quantity
    assert abs(s["energy_balance_residual"] - resid) <= 1e-9 * abs(E_ts)
    return resid / E_ts


@pytest.mark.parametrize("model", BALANCE_MODELS)
def test_energy_balance_with_attraction(model):
    """Steady state, attraction on the tip only: E_ts = E_dash + W_vdw to 1e-6 of E_ts (docs/physics.md §8).
    W_vdw must be a real contribution here (the surface moves under the attraction), not zero."""
    s = run_cached(model, tapping_experiment()).summary
    r = _balance_check(s)
    assert abs(s["vdw_work"]) > 1e-3 * s["dissipated_energy"], "W_vdw unexpectedly ~0 with attraction on"
    report(f"energy balance {model} Q={SMALL_Q}: residual/E_ts = {r:.2e} (E_ts {s['dissipated_energy']:.6g} J)")


def test_energy_balance_three_modes():
    """The same balance with three cantilever modes (sls, Q = [30, 60, 100])."""
    s = run_cached("sls", tapping_experiment(Q=SMALL_Q3)).summary
    r = _balance_check(s)
    report(f"energy balance sls Q={SMALL_Q3}: residual/E_ts = {r:.2e}")


@pytest.mark.parametrize("model", ["sls", "snls"])
def test_energy_balance_without_attraction(model):
    """hamaker 0: no attraction, so W_vdw vanishes (to 1e-12 of E_ts) and E_ts = E_dash (1e-6)."""
    r = run_cached(model, tapping_experiment(tip={"hamaker": 0}))
    s = r.summary
    assert s["steady_state"] is True
    assert s["contact_fraction"] > 0
    E_ts = s["dissipated_energy"]
    assert abs(s["vdw_work"]) <= 1e-12 * abs(E_ts), s["vdw_work"]
    assert rel(s["dashpot_dissipation"], E_ts) <= 1e-6
    # without attraction F_ts = R_c >= 0 everywhere
    F = r.timeseries["force"]
    assert np.min(F) >= -1e-12 * np.max(np.abs(F))


# --------------------------------------------------------------------------- mode-1 energy balance
def test_one_mode_tip_work_is_E_ts():
    """With one mode z_tip = z_c + z_1, so -(1/N) oint F_ts dz_1 is E_ts itself."""
    s = run_cached("sls", tapping_experiment()).summary
    assert rel(s["mode1_tip_work"], s["dissipated_energy"]) < 1e-9
    report(f"sls Q={SMALL_Q} (one mode): cleveland_minus_mode1_work = {s['cleveland_minus_mode1_work']:.4e} J "
           f"({s['cleveland_minus_mode1_work'] / s['mode1_tip_work']:+.3%} of E_ts)")


@pytest.mark.parametrize("hamaker", ["2e-19 J", 0], ids=["attraction", "no_attraction"])
def test_mode1_energy_balance(hamaker):
    """Per cycle, in steady state, mode 1's energy does not change, so the work the tip-sample force
    takes out of mode 1, -(1/N) oint F_ts dz_1, equals the drive's work on mode 1 minus mode 1's
    damping loss (to 1e-6).  Three modes, so this is not simply E_ts."""
    s = run_cached("sls", tapping_experiment(Q=SMALL_Q3, tip={"hamaker": hamaker})).summary
    assert s["steady_state"] is True
    W, drive, damp = s["mode1_tip_work"], s["mode1_drive_work"], s["mode1_damping_loss"]
    assert W > 0 and drive > 0 and damp > 0
    assert abs(W - (drive - damp)) <= 1e-6 * abs(W), f"{W!r} vs {drive - damp!r}: {(W - drive + damp) / W:.3g}"
    # with three modes, mode 1's share differs from E_ts (the higher modes carry some of the work)
    assert rel(W, s["dissipated_energy"]) > 1e-4
    report(f"mode-1 balance sls Q={SMALL_Q3} hamaker={hamaker}: (W1 - (drive - damping))/W1 = "
           f"{(W - drive + damp) / W:.2e}; cleveland_minus_mode1_work = {s['cleveland_minus_mode1_work']:.4e} J "
           f"({s['cleveland_minus_mode1_work'] / W:+.3%} of mode1_tip_work); "
           f"cleveland {s['cleveland_dissipation']:.6e} J, E_ts {s['dissipated_energy']:.6e} J")


# the trapezoid over the sampled (z1, force) pairs is second order in the sample spacing.  Without
# attraction F_ts is continuous with kinks at impact/release: 4000 samples per period give ~1e-5.
# With attraction F_ts has the sharp Hamaker well (width ~a0 = 0.2 nm, crossed in ~10 ns, ~1e-3 of
# a period), which needs ~40000 samples per period for ~1e-6 (4000 give only ~5e-4).
TRAPEZOID_CASES = {
    "no_attraction_spp4000": (dict(tip={"hamaker": 0}, samples_per_period=4000), 5e-5),
    "attraction_spp40000": (dict(samples_per_period=40000, steady={"window": 4}), 5e-5),
}


@pytest.mark.parametrize("case", list(TRAPEZOID_CASES))
def test_mode1_tip_work_from_timeseries(case):
    """-(1/N) oint F_ts dz_1 by the trapezoid rule over the final window's samples equals the
    summary's mode1_tip_work (a quadrature integrated with the solution) to what the sampling allows."""
    extra, tol = TRAPEZOID_CASES[case]
    r = run_cached("sls", tapping_experiment(Q=SMALL_Q3, **extra))
    s, ts = r.summary, r.timeseries
    N = s["window_periods"]
    T = 1 / 75e3
    spp = extra["samples_per_period"]
    assert len(ts["t"]) == N * spp + 1
    assert abs((ts["t"][-1] - ts["t"][0]) - N * T) < 1e-9 * T       # whole periods
    assert abs(ts["z1"][-1] - ts["z1"][0]) < 1e-6 * A01              # a closed orbit
    W_trap = -trapezoid(ts["force"], ts["z1"]) / N
    # same integral written as -(1/N) int F_ts v_1 dt (a check on the z1/v1 columns themselves)
    W_trap_v = -trapezoid(ts["force"] * ts["v1"], ts["t"]) / N
    W = s["mode1_tip_work"]
    report(f"trapezoid mode-1 work {case}: rel. diff {rel(W_trap, W):.2e} (v-form {rel(W_trap_v, W):.2e}), "
           f"cleveland_minus_mode1_work {s['cleveland_minus_mode1_work']:.4e} J")
    assert rel(W_trap, W) < tol, (W_trap, W)
    assert rel(W_trap_v, W) < tol, (W_trap_v, W)
    # and the trapezoid over z_tip reproduces E_ts
    E_trap = -trapezoid(ts["force"], ts["tip"]) / N
    assert rel(E_trap, s["dissipated_energy"]) < tol
