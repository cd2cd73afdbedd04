"""The paper's statements about Figs. 1-5 and S1-S3 (relaxation, creep, prescribed taps, single tapping
runs), each asserted from the numbers ``springnet figures --quick`` computes (docs/validation.md holds the
same rows with the full run's values)."""
from __future__ import annotations

import numpy as np
import pytest

from figure_helpers import check_of

# analysis.log_inflections locates an inflection on a grid of 600 points over the log-time run (six decades:
# steps of ln(1e6)/599 = 2.3 % in t); the inflection of one exponential lies at its time constant exactly
GRID = 0.025


def exact_inflections(amplitudes, rates):
    """The inflection points on log time of sum a_i exp(-r_i t): the maxima of |dF/d ln t| = |sum a_i r_i t
    exp(-r_i t)| that stand out (above 1e-3 of the largest), on a grid of steps ~1e-5 in ln t."""
    t = np.geomspace(1e-3 / max(rates), 30 / min(rates), 1_000_001)
    g = np.abs(sum(a * r * t * np.exp(-r * t) for a, r in zip(amplitudes, rates)))
    i = np.flatnonzero((g[1:-1] >= g[:-2]) & (g[1:-1] > g[2:]) & (g[1:-1] > 1e-3 * g.max())) + 1
    return list(t[i])


def relaxation_modes(model, p):
    """(amplitudes, rates) of the relaxation modulus G(t) = k_e + sum a_i exp(-r_i t) of a Fig. 3 preset:
    Wiechert's two Maxwell arms as they are; Nafion's (k1 in series with c1 beside the arm k2-c2) from the
    partial fractions of G's transform k_e/s + k1 P(s)/Q(s), P = c1 c2 s + k2 (c1 + c2), Q = s P + k1 (k2 + c2 s)."""
    if model == "wiechert":
        return [p["k1"], p["k2"]], [p["k1"] / p["c1"], p["k2"] / p["c2"]]
    from numpy.polynomial import polynomial as poly
    P = np.array([p["k2"] * (p["c1"] + p["c2"]), p["c1"] * p["c2"]])
    Q = poly.polyadd(poly.polymul([0.0, 1.0], P), p["k1"] * np.array([p["k2"], p["c2"]]))
    poles = poly.polyroots(Q).real
    return [p["k1"] * poly.polyval(s, P) / poly.polyval(s, poly.polyder(Q)) for s in poles], list(-poles)


# ----------------------------------------------------------------------------- Fig. 1: Maxwell
def test_maxwell_relaxes_to_zero_with_one_relaxation_time(figure_data):
    d = figure_data("fig1")
    assert d["initial"] == pytest.approx(7.5 * 5e-9, rel=1e-9)       # k x 5 nm at the step
    assert abs(d["final"]) < 1e-3 * d["initial"]                     # the stress relaxes to zero
    (t1, _), = d["inflections"]                                      # one inflection point on log time
    assert t1 == pytest.approx(d["tau"], rel=GRID)                   # at c/k (0.96 % measured)
    assert check_of("fig1", d, "maxwell_one_inflection").agrees


def test_maxwell_yields_at_every_tap_and_loops_shift_left(figure_data):
    d = figure_data("fig1")
    cs, ct, rt = d["contact_surface"], d["contact_tips"], d["release_tips"]
    assert len(ct) == len(rt) == 3
    assert all(b < a for a, b in zip(cs, cs[1:])) and d["final_surface"] < cs[-1] < 0
    for k in range(2):
        assert ct[k + 1] == pytest.approx(rt[k], abs=1e-12)           # next approach point = last retract point
        assert ct[k + 1] < ct[k] - 1e-9                                # each loop shifted left
    assert min(c - r for c, r in zip(ct, rt)) > 1e-9                   # two minima per loop


# ----------------------------------------------------------------------------- Fig. 2 and S1, S2: Kelvin-Voigt
def test_kelvin_voigt_creep_one_retardation_time_and_no_instant_response(figure_data):
    d = figure_data("fig2")
    (t1, _), = d["inflections"]
    assert t1 == pytest.approx(d["tau"], rel=GRID)                   # at c/k (0.33 % measured)
    assert d["creep"]["surface"][-1] == pytest.approx(-35e-9 / 7.5, rel=1e-6)
    s = figure_data("figS2")
    assert s["kv_instant"] == 0.0
    assert s["sls_instant"] == pytest.approx(-35e-9 / 15.0, rel=1e-9)     # F/(k_e + k): the springs at once
    assert s["sls_final"] == pytest.approx(-35e-9 / 7.5, rel=1e-6)        # F/k_e: then creep


def test_kelvin_voigt_impact_jump_is_c_times_velocity_at_contact(figure_data):
    d = figure_data("fig2")
    assert d["jump"] == pytest.approx(d["cv"], rel=1e-8)
    assert d["jump"] > 0.5 * d["summary"]["max_force"]                   # a step, not a detail
    assert abs(d["contact_gap"]) < 1e-15


def test_kelvin_voigt_recovers_and_follows_the_tip_up(figure_data):
    d = figure_data("fig2")
    assert abs(d["contact_surface"]) < 1e-3 * d["max_indentation"]        # creeps back to its rest
    assert 0 < d["release_surface"] / -d["max_indentation"] < 0.5          # up with the tip, then free


def test_stiffer_dashpot_leaves_the_tip_at_once(figure_data):
    rows = sorted(figure_data("figS1")["rows"], key=lambda r: r["c"])
    soft, stiff = rows[0], rows[-1]
    assert stiff["release_fraction"] > 0.8 > 0.5 > soft["release_fraction"]
    assert stiff["release_delay"] < soft["release_delay"]


# ----------------------------------------------------------------------------- Fig. 3: SLS, Wiechert, Nafion
def test_sls_75_to_37_5_nN(figure_data):
    d = figure_data("fig3")["sls"]
    assert d["initial"] == pytest.approx(75e-9, rel=1e-9)
    assert d["final"] == pytest.approx(37.5e-9, rel=1e-6)
    assert len(d["inflections"]) == 1


@pytest.mark.parametrize("model", ["wiechert", "nafion"])
def test_two_relaxation_times_two_inflections(figure_data, model):
    d = figure_data("fig3")[model]
    t = [x for x, _ in d["inflections"]]
    assert len(t) == 2
    amplitudes, rates = relaxation_modes(model, d["parameters"])
    assert sorted(1 / r for r in rates) == pytest.approx(sorted(d["times"]), rel=1e-9)     # the model's two times
    # near the two times (up to 6.5 % off: each exponential's tail shifts the other's inflection), where the
    # closed form has them (measured: within 1.9 %)
    exact = exact_inflections(amplitudes, rates)
    assert len(exact) == 2
    for ti, te in zip(t, exact):
        assert ti == pytest.approx(te, rel=GRID), (t, exact)


def test_nafion_force_follows_c1_maxwell_arm_rises_then_falls_keeps_ke(figure_data):
    d = figure_data("fig3")
    n = d["nafion"]
    k1, ke = n["parameters"]["k1"], n["parameters"]["k_e"]
    assert np.allclose(d["nafion_ratio"], k1, rtol=1e-3)                 # dF/dt = k1 dx_A/dt
    k2 = np.abs(d["k2_force"])
    t = n["ts"]["t"]
    i = int(np.argmax(k2))
    assert k2[t >= 20e-6][0] < 1e-3 * k2[i] and t[i] > 20e-6           # rises from 0 after the step ...
    assert k2[-1] < 0.01 * k2[i]                                         # ... then falls
    assert n["final"] == pytest.approx(ke * 5e-9, rel=1e-2)


# ----------------------------------------------------------------------------- Figs. S3, 4, 5
def test_wiechert_and_sls_curves_two_minima_no_jump(figure_data):
    d = figure_data("figS3")
    for k in ("wiechert", "sls"):
        assert d[k]["minima"]["separation"] > 1e-11
        assert d[k]["E"] > 0
        assert d[k]["jump"] < 1e-6 * d[k]["max_force"]


@pytest.mark.parametrize("law", ["garcia", "gotsmann"])
def test_static_laws_symmetry_and_one_minimum(figure_data, law):
    d = figure_data("fig4")[law]
    (cons_s, _), (_, diss_a), (tot_s, tot_a) = d["S"]["cons"], d["S"]["diss"], d["S"]["total"]
    assert cons_s < 0.05 and diss_a < 0.05                               # symmetric, antisymmetric
    assert tot_s > 2 * cons_s and tot_a > 2 * diss_a                    # the total is neither
    assert abs(d["minima"]["separation"]) < 1e-12                        # one fixed point of contact


def test_gotsmann_dissipates_out_of_contact_garcia_does_not(figure_data):
    d = figure_data("fig4")
    assert abs(d["garcia"]["diss_out_of_contact"]) < 1e-9
    assert d["gotsmann"]["diss_out_of_contact"] > 0.01


def test_snls_two_minima(figure_data):
    m = figure_data("fig5")["minima"]
    assert m["separation"] > 1e-11
    assert m["contact_tip"] > m["release_tip"]                          # leaves lower than it met the sample
