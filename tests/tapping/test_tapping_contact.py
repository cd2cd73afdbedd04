"""Contact and release (docs/physics.md §6): the Kelvin-Voigt force jump at impact, prescribed taps on a
Maxwell surface (paper Fig. 1c), grazing contact."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import springnet
from tapping_helpers import (F_ADHESION, H, A0, R, SMALL_Q, prescribed_experiment, rel, run_cached,
                             tapping_experiment, tip_velocity, report)


# --------------------------------------------------------------------------- Kelvin-Voigt impact
def test_kelvin_voigt_jump_prescribed_exact():
    """Prescribed z_tip = z_c + A sin(wt) on a KV surface at rest: at the first impact the dashpot
    makes the reaction jump from 0 to R_c(t+) = -k x_s - c z'_tip = -c (z'_tip - x'_s) with x_s = 0,
    x'_s = 0 (surface fully recovered, at rest), i.e. -c A w cos(w t_imp).  With c = 1e-4 N s/m the
    reaction falls monotonically after impact (dR/dt = -k z' - c z'' < 0), so the peak reaction of
    the run *is* the post-impact value: max_reaction = -c A w cos(w t_imp) to 1e-6."""
    c, k = 1e-4, 7.5
    A, f = 100e-9, 25e3
    w = 2 * math.pi * f
    r = run_cached("kelvin_voigt", prescribed_experiment(cycles=1, samples_per_period=4000),
                   set={"c": f"{c} N*s/m"})
    s, ts = r.summary, r.timeseries
    assert len(s["taps"]) == 1
    tap = s["taps"][0]
    t_imp = tap["contact_time"]
    assert abs(tap["approach_surface"]) < 1e-15            # met the unperturbed surface
    assert abs(tap["approach_tip"] - (80e-9 + A * math.sin(w * t_imp))) < 1e-15
    expected = -c * A * w * math.cos(w * t_imp)
    assert expected > 0
    assert rel(s["max_reaction"], expected) < 1e-6, (s["max_reaction"], expected)
    # the peak total force is the jump plus the contact attraction
    assert abs(s["max_force"] - (expected - F_ADHESION)) < 1e-6 * expected
    # in contact the KV reaction is -k z_tip - c z'_tip at every sample (x_s = z_tip)
    con = ts["contact"] > 0.5
    v_tip = A * w * np.cos(w * ts["t"])
    law = -k * ts["tip"][con] - c * v_tip[con]
    assert np.max(np.abs(ts["reaction"][con] - law)) < 1e-6 * expected
    # and the sampled F_ts jumps at the contact sample by about that much (only to O(sample step))
    i = int(np.argmax(con))
    assert ts["force"][i] - ts["force"][i - 1] == pytest.approx(expected, rel=2e-2)


def _hermite(t0, t1, y0, d0, y1, d1):
    """Cubic Hermite interpolant (value, derivative) through (t0, y0, d0), (t1, y1, d1)."""
    h = t1 - t0

    def f(t):
        u = (t - t0) / h
        return ((2 * u ** 3 - 3 * u ** 2 + 1) * y0 + (u ** 3 - 2 * u ** 2 + u) * h * d0
                + (-2 * u ** 3 + 3 * u ** 2) * y1 + (u ** 3 - u ** 2) * h * d1)

    def df(t):
        u = (t - t0) / h
        return ((6 * u ** 2 - 6 * u) / h * y0 + (3 * u ** 2 - 4 * u + 1) * d0
                + (-6 * u ** 2 + 6 * u) / h * y1 + (3 * u ** 2 - 2 * u) * d1)
    return f, df


def kv_impacts(ts, k, c):
    """For every impact in the sampled window: (expected jump -c (z'_tip - x'_s) at t_imp, the reaction
    R_c(t_imp+) extrapolated from the contact side, x'_s(t_imp)).

    Free side (before impact) only: the tip is the cubic Hermite extrapolation of the last two free
    samples (tip, z'_tip); the KV surface, free and massless, obeys k x_s + c x'_s = 0, so
    x_s(t) = x_s(t_i) exp(-(k/c)(t - t_i)).  t_imp is where the two meet.  Contact side only: a
    degree-4 least-squares polynomial through the first 7 contact samples of the reaction,
    evaluated at t_imp.  The two sides are computed independently of each other."""
    t, tip, xs, R_c = ts["t"], ts["tip"], ts["surface"], ts["reaction"]
    v = tip_velocity(ts)
    con = ts["contact"] > 0.5
    out = []
    for i in np.nonzero(~con[:-1] & con[1:])[0]:
        if i < 1 or i + 8 >= len(t) or con[i - 1]:
            continue
        # local time s = t - t_i (keeps the root finding well conditioned)
        f, df = _hermite(t[i - 1] - t[i], 0.0, tip[i - 1], v[i - 1], tip[i], v[i])
        x_free = lambda s, i=i: xs[i] * math.exp(-(k / c) * s)
        s_imp = brentq(lambda s: f(s) - x_free(s), 0.0, t[i + 1] - t[i], xtol=1e-30)
        xdot = -(k / c) * x_free(s_imp)
        jump = -c * (df(s_imp) - xdot)
        j = slice(i + 1, i + 8)
        p = np.polyfit((t[j] - t[i]) - s_imp, R_c[j], 4)
        out.append((jump, float(np.polyval(p, 0.0)), xdot))
    return out


KV_TAPPING = {
    # the paper's KV (c = 1e-6 N s/m): the surface is fully recovered when the tip comes back, so the
    # jump is -c z'_tip.  The Hamaker well makes the free-side trajectory sharp just before impact:
    # 40000 samples per period (4-period window) resolve it.
    "paper_c1e-6": dict(c=1e-6, exp=dict(samples_per_period=40000, steady={"window": 4}), recovered=True),
    # c = 3e-5 N s/m: tau = c/k ~ 0.3 periods, the surface is still rising at impact, and x'_s
    # enters the jump visibly (~1e-3 of it).  No attraction: a smooth free-side trajectory.
    "recovering_c3e-5": dict(c=3e-5, exp=dict(samples_per_period=4000, tip={"hamaker": 0}), recovered=False),
}


@pytest.mark.parametrize("case", list(KV_TAPPING))
def test_kelvin_voigt_jump_tapping(case):
    """Tapping a KV surface (one mode, Q1 = 30): at each impact in the final window the force jumps by
    Delta F_ts = R_c(t_imp+) = -c (z'_tip - x'_surface) (docs/physics.md §6; F_vdW is continuous at g = 0),
    to 1e-6 relative."""
    cfg = KV_TAPPING[case]
    k, c = 7.5, cfg["c"]
    r = run_cached("kelvin_voigt", tapping_experiment(**cfg["exp"]), set={"c": f"{c} N*s/m"})
    s, ts = r.summary, r.timeseries
    assert s["steady_state"] is True
    impacts = kv_impacts(ts, k, c)
    assert len(impacts) >= 3, "expected one impact per period in the window"
    worst = 0.0
    for jump, R_after, xdot in impacts:
        assert jump > 0
        worst = max(worst, rel(R_after, jump))
        assert rel(R_after, jump) < 1e-6, (R_after, jump)
        if cfg["recovered"]:
            assert abs(c * xdot) < 1e-9 * jump          # x'_s ~ 0: the jump is -c z'_tip
        else:
            assert abs(c * xdot) > 1e-4 * jump          # the surface's own velocity matters here
    report(f"KV impact jump {case}: {len(impacts)} impacts, worst rel. diff {worst:.2e}")
    # before impact the force is the attraction alone; in contact R_c = -k z_tip - c z'_tip
    con = ts["contact"] > 0.5
    v = tip_velocity(ts)
    Rmax = s["max_reaction"]
    assert np.max(np.abs(ts["reaction"][con] - (-k * ts["tip"][con] - c * v[con]))) < 1e-7 * Rmax
    HR6 = s["tip"]["hamaker"] * R / 6
    F_free = -HR6 / (ts["gap"][~con] + A0) ** 2
    assert np.max(np.abs(ts["force"][~con] - F_free)) < 1e-9 * max(HR6 / A0 ** 2, Rmax)
    assert np.all(ts["reaction"][~con] == 0.0)


# --------------------------------------------------------------------------- Maxwell, Fig. 1c
@pytest.fixture(scope="module")
def maxwell_taps():
    return run_cached("maxwell", prescribed_experiment())


def test_maxwell_three_taps(maxwell_taps):
    """Fig. 1c: z_c 80 nm, A 100 nm, 25 kHz, 3 cycles: one tap per cycle."""
    taps = maxwell_taps.summary["taps"]
    assert len(taps) == 3
    T = 1 / 25e3
    for n, tap in enumerate(taps):
        assert n * T < tap["contact_time"] < tap["release_time"] < (n + 1) * T


def test_maxwell_each_tap_leaves_surface_lower(maxwell_taps):
    """A Maxwell surface never recovers: each tap leaves it lower than the previous one, and the
    retract point of one tap is the approach point of the next (to 1e-12 m)."""
    taps = maxwell_taps.summary["taps"]
    assert abs(taps[0]["approach_surface"]) < 1e-12               # first tap: unperturbed surface
    for tap in taps:
        assert tap["retract_surface"] < tap["approach_surface"] - 1e-9   # each tap pushes it down
        assert abs(tap["approach_tip"] - tap["approach_surface"]) < 1e-12  # contact at gap 0
        assert abs(tap["retract_tip"] - tap["retract_surface"]) < 1e-12
    for a, b in zip(taps, taps[1:]):
        assert b["retract_surface"] < a["retract_surface"]
        assert abs(b["approach_surface"] - a["retract_surface"]) < 1e-12, (a, b)
        assert abs(b["approach_tip"] - a["retract_surface"]) < 1e-12
    # between taps the free Maxwell surface stays where the tip left it
    ts = maxwell_taps.timeseries
    for a, b in zip(taps, taps[1:] + [None]):
        end = b["contact_time"] if b else ts["t"][-1] + 1
        sel = (ts["t"] > a["release_time"]) & (ts["t"] < end)
        assert sel.any()
        assert np.max(np.abs(ts["surface"][sel] - a["retract_surface"])) < 1e-12


def test_maxwell_tip_reaches_minus_20nm_each_tap(maxwell_taps):
    """z_tip = 80 nm + 100 nm sin(wt) reaches -20 nm once per cycle, and it is in contact there,
    pushing the surface to -20 nm too."""
    ts = maxwell_taps.timeseries
    T = 1 / 25e3
    for n in range(3):
        sel = (ts["t"] >= n * T) & (ts["t"] <= (n + 1) * T)
        i = np.nonzero(sel)[0][np.argmin(ts["tip"][sel])]
        assert abs(ts["tip"][i] + 20e-9) < 1e-12
        assert ts["contact"][i] == 1.0
        assert abs(ts["surface"][i] + 20e-9) < 1e-12
        assert ts["reaction"][i] > 0


# --------------------------------------------------------------------------- grazing
GRAZING_ZC = [99.0, 99.5, 99.9, 99.95, 99.97, 99.99, 100.0, 100.5, 101.0]


@pytest.fixture(scope="module")
def grazing_runs():
    """One-mode sls (Q1 = 30) near the contact threshold, z_c ~ A01 = 100 nm."""
    return {zc: run_cached("sls", tapping_experiment(z_c=f"{zc} nm")) for zc in GRAZING_ZC}


def test_grazing_scan_brackets_the_contact_threshold(grazing_runs):
    """The scan does straddle the threshold: barely-touching runs (contact fraction below 1 %) and
    runs whose final window has no contact at all."""
    frac = {zc: r.summary["contact_fraction"] for zc, r in grazing_runs.items()}
    report("grazing contact fractions: " + ", ".join(f"{zc}: {f:.3g}" for zc, f in frac.items()))
    assert any(0 < f < 0.01 for f in frac.values()), frac
    assert any(f == 0 for f in frac.values()), frac


@pytest.mark.parametrize("zc", GRAZING_ZC)
def test_grazing_finishes_without_negative_reaction(grazing_runs, zc):
    """A tip that barely reaches the surface (and may chatter) must still give a finished run with
    0 <= contact fraction and a reaction that never pulls (R_c >= 0 in contact, docs/physics.md §6)."""
    r = grazing_runs[zc]
    s, ts = r.summary, r.timeseries
    if not s["steady_state"]:
        report(f"grazing z_c = {zc} nm: no steady state ({s.get('steady_state_note')})")
    assert 0.0 <= s["contact_fraction"] <= 1.0
    con = ts["contact"] > 0.5
    R_all = ts["reaction"]
    scale = max(np.max(np.abs(R_all)), 1e-30)
    if con.any():
        assert np.min(R_all[con]) >= -1e-12 * scale, np.min(R_all[con])
    assert s["min_reaction_in_contact"] >= -1e-12 * max(s["max_reaction"], F_ADHESION)
    assert np.all(R_all[~con] == 0.0)
    assert np.all(ts["gap"] >= -1e-15)            # the tip never goes through the surface
    assert s["max_reaction"] >= 0.0
    assert np.all(np.isfinite(ts["force"]))


def test_grazing_exact_threshold_no_attraction():
    """hamaker 0 and z_c = A01: the free orbit just touches the unperturbed surface (g = 0 at the
    bottom, zero approach speed): the run must finish with R_c >= 0."""
    r = run_cached("sls", tapping_experiment(z_c="100 nm", tip={"hamaker": 0}))
    s = r.summary
    assert 0.0 <= s["contact_fraction"] < 0.05
    assert s["min_reaction_in_contact"] >= -1e-12 * max(s["max_reaction"], 1e-12)
    con = r.timeseries["contact"] > 0.5
    if con.any():
        assert np.min(r.timeseries["reaction"][con]) >= -1e-12 * max(np.max(r.timeseries["reaction"]), 1e-30)
