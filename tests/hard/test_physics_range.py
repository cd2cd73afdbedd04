"""Numerically hard scenes across the parameter range, each checked against an invariant or a converged
reference (a 10x tighter run, or shooting against brute force), each within the suite's work bound.

Invariants used: the energy balance E_ts = E_dash + W_vdw of a steady orbit (docs/physics.md §8); shooting and
brute force (plain periods from the free cantilever, the contract's initial state) reaching the same
orbit; a run at 10x tighter tolerance agreeing to the stated error.
"""
import math

import numpy as np
import pytest

import hard_helpers as hh

T75 = 1 / 75e3          # the drive period of the default cantilever (s)


def wiechert_fast_arm(tau):
    """k_e 5 N/m; a fast arm k 10 N/m of time tau; a slow arm k 5 N/m, 20 us."""
    return {"name": f"wiechert_tau_{tau:g}", "parameters": {"c1": 10.0 * tau},
            "elements": [{"type": "spring", "between": ["surface", "ground"], "k": 5.0},
                         {"type": "spring", "between": ["surface", "n1"], "k": 10.0},
                         {"type": "dashpot", "between": ["n1", "ground"], "c": "c1"},
                         {"type": "spring", "between": ["surface", "n2"], "k": 5.0},
                         {"type": "dashpot", "between": ["n2", "ground"], "c": 1e-4}]}


@pytest.mark.parametrize("tau", [1e-7 * T75, 1e-10, 1e-9, 1e-7, 1e-2 * T75, 1e3 * T75],
                         ids=["1e-7T", "1e-10s", "1e-9s", "1e-7s", "1e-2T", "1e3T"])
def test_dashpot_times_across_ten_decades(tau):
    """From quasi-static fast modes (1e-7 T) through Radau IIA (1e-10, 1e-9 s) to an arm that barely moves
    in a period (1e3 T): E_ts within 1e-5 of a 10x tighter run, energy balance to 1e-6."""
    s, dt = hh.tapping(wiechert_fast_arm(tau), z_c="75 nm")
    t, _ = hh.tapping(wiechert_fast_arm(tau), z_c="75 nm", solver={"rtol": 1e-10}, steady={"tol": 1e-9})
    d = hh.rel(s["dissipated_energy"], t["dissipated_energy"])
    hh.record(f"Maxwell arm tau = {tau:.3g} s ({s['solver']['method']})", "E_ts vs 10x tighter", d, "1e-5", dt,
              s["periods"])
    assert s["steady_state"] and t["steady_state"]
    assert d < 1e-5
    assert hh.balance(s) < 1e-6


@pytest.mark.parametrize("ratio", [1e-3, 10])
def test_sample_to_cantilever_stiffness(ratio):
    """SLS with k_e = k = ratio x k_1 (the preset's time c/k): a sample 1000x softer than the cantilever
    (the tip drags it; E_ts < 0, see test_very_soft_sample) and one 10x stiffer: shooting equals brute
    force, energy balance to 1e-6. (From ~30x stiffer the period-1 orbit is unstable, see below.)"""
    k = ratio * 4.0
    set_ = {"k_e": k, "k": k, "c": k * 5e-5 / 7.5}
    s, dt = hh.tapping("sls", set=set_, z_c="80 nm")
    b, _ = hh.tapping("sls", set=set_, z_c="80 nm", steady={"method": "brute"})
    d = max(hh.rel(s["amplitude"], b["amplitude"]),
            hh.rel(s["dissipated_energy"], b["dissipated_energy"], 1e-3 * hh.energy_scale(s)))
    hh.record(f"SLS stiffness ratio {ratio:g}", "shooting vs brute (A_1, E_ts)", d, "1e-6", dt, s["periods"])
    assert s["steady_state"] and b["steady_state"]
    assert d < 1e-6 and hh.balance(s) < 1e-6


@pytest.mark.parametrize("ratio", [1e2, 1e3, 1e4])
def test_much_stiffer_samples_are_reported(ratio):
    """SLS 1e2 to 1e4 x stiffer than the cantilever: the period-1 orbit is unstable (shooting finds it and
    its Floquet multiplier > 1) and the tip does not tap every period. The run says so (steady_state
    false, with the reason), within its period bound: never a hang, never a fake steady state."""
    k = ratio * 4.0
    set_ = {"k_e": k, "k": k, "c": k * 5e-5 / 7.5}
    s, dt = hh.tapping("sls", set=set_, z_c="80 nm", steady={"max_periods": 600})
    verdict = "steady" if s["steady_state"] else ("irregular" if s.get("orbit_note") else "not steady")
    hh.record(f"SLS stiffness ratio {ratio:g}", "a verdict within 600 periods", verdict, "bounded", dt, s["periods"])
    assert s["periods"] <= 600 + 2 * 8 + 40
    assert not s["steady_state"]
    assert s.get("orbit_note") or s.get("steady_state_note")


@pytest.mark.parametrize("amp", ["1 nm", "500 nm"])
def test_free_amplitudes_1_to_500_nm(amp):
    """A01 1 nm (the tip held in contact by adhesion) and 500 nm, z_c = 0.8 A01: E_ts within 1e-5 of a
    10x tighter run, energy balance to 1e-6."""
    a = float(amp.split()[0])
    cant = {"free_amplitude": amp}
    s, dt = hh.tapping("sls", z_c=f"{0.8 * a} nm", cantilever=cant)
    t, _ = hh.tapping("sls", z_c=f"{0.8 * a} nm", cantilever=cant, solver={"rtol": 1e-10}, steady={"tol": 1e-9})
    d = hh.rel(s["dissipated_energy"], t["dissipated_energy"], 1e-3 * hh.energy_scale(s))
    hh.record(f"SLS A01 = {amp}", "E_ts vs 10x tighter", d, "1e-5", dt, s["periods"])
    assert s["steady_state"] and d < 1e-5 and hh.balance(s) < 1e-6


def test_grazing_scan_through_first_contact():
    """z_c in 0.01 nm steps through first contact (SLS preset, default cantilever): on the contact branch
    A_1 and E_ts are smooth (A_1 peaks as the phase crosses 90 degrees: regime repulsive -> attractive),
    then the contact orbit ends and the run jumps, once, to the orbit that no longer touches (contact
    fraction 0, E_ts ~ 0). Never a spike: a point off both its neighbours by more than their own
    difference (on main, runs flipped between a contact orbit and an unstable one with E_ts < 0)."""
    import time
    zs = np.round(np.arange(99.02, 99.105, 0.01), 2)
    t0 = time.perf_counter()
    runs = [hh.tapping("sls", z_c=f"{z} nm")[0] for z in zs]
    assert all(s["steady_state"] for s in runs)
    A = np.array([s["amplitude"] for s in runs])
    E = np.array([s["dissipated_energy"] for s in runs])
    touching = np.array([s["contact_fraction"] > 0 for s in runs])
    first_free = int(np.argmin(touching))
    assert 0 < first_free < len(zs) and not touching[first_free:].any()      # one transition, found
    for y, floor in ((A, 2e-5 * A.max()), (E, 0.05 * np.abs(E).max())):
        for i in range(1, len(zs) - 1):
            if i in (first_free - 1, first_free):            # the jump itself
                continue
            off = abs(y[i] - 0.5 * (y[i - 1] + y[i + 1]))
            assert off <= 5 * abs(y[i + 1] - y[i - 1]) + floor, (zs[i], y[i - 1:i + 2])
    jump = abs(A[first_free] - A[first_free - 1])
    assert jump > 10 * np.max(np.abs(np.diff(A[:first_free])))           # a clean jump, not a slope
    assert E[touching].min() > 0 and np.abs(E[~touching]).max() < 1e-3 * E[touching].min()
    regimes = [s["regime"] for s in runs]
    assert regimes[0] == "repulsive" and regimes[first_free - 1] == "attractive"
    hh.record(f"grazing scan z_c {zs[0]}..{zs[-1]} nm, 0.01 nm steps", "contact orbit ends (jump of A_1)",
              f"{zs[first_free]:.2f} nm", f"{jump * 1e9:.3g} nm", time.perf_counter() - t0,
              sum(s["periods"] for s in runs))


def test_chattering_contact_is_bounded():
    """A stiff sample struck by a ringing high mode (SLS 1000x stiffer, Q3 = 10000, z_c 98 nm: a graze).
    Contact and release could follow in quick succession (chattering, bounded by CHATTER_LIMIT); they do
    not: every contact lasts (no phase ends at once) and the tip touches on a few periods only (about one
    in five), and the run ends with the verdict "no steady state within max_periods" (said in its
    warnings), its observables finite."""
    set_ = {"k_e": 4000.0, "k": 4000.0, "c": 4000.0 * 5e-5 / 7.5}
    s, dt = hh.tapping("sls", set=set_, z_c="98 nm", cantilever={"Q": [220, 5000, 10000]},
                       steady={"max_periods": 400})
    per_period = s["events"] / s["periods"]
    hh.record("stiff SLS grazed by a ringing mode 3", "events per period, max chatter run",
              f"{per_period:.2f}, {s['max_chatter_run']}", "0.2-0.8, 0", dt, s["periods"])
    assert s["steady_state"] is False
    assert any("no steady state within 400 periods" in w for w in s["warnings"]), s["warnings"]
    assert s["max_chatter_run"] == 0                    # no phase ended at once: no chattering at all
    # 0.40 measured (168 events in 418 periods): a contact (two events) on one period in five; at most one
    # contact per period is 2, chattering far more, no contact at all 0
    assert 0.2 <= per_period <= 0.8, per_period
    assert math.isfinite(s["amplitude"]) and math.isfinite(s["dissipated_energy"])


def test_ten_thousand_periods_of_brute_force():
    """1e4 plain periods (one mode, Q 30): the energy balance of every window stays at round-off (no
    drift), and the orbit equals the one shooting finds."""
    s, dt = hh.tapping("sls", z_c="80 nm", cantilever={"Q": [30]},
                       steady={"method": "brute", "min_periods": 10000, "max_periods": 10010})
    sh, _ = hh.tapping("sls", z_c="80 nm", cantilever={"Q": [30]})
    drift = abs(s["energy_balance_residual"]) / s["dissipated_energy"]
    hh.record("SLS 1e4 brute-force periods", "energy balance / E_ts (per period)", drift, "1e-8", dt, s["periods"])
    assert s["periods"] >= 10000 and s["steady_state"]
    assert drift < 1e-8
    assert s["amplitude"] == pytest.approx(sh["amplitude"], rel=1e-8)


@pytest.mark.parametrize("z_c", ["10 nm", "-20 nm"])
def test_snls_deep_indentation(z_c):
    """The standard nonlinear solid pressed deep (its DMT spring's node solved by Newton at every
    evaluation): shooting equals brute force, energy balance to 1e-6."""
    s, dt = hh.tapping("snls", z_c=z_c)
    b, _ = hh.tapping("snls", z_c=z_c, steady={"method": "brute"})
    d = max(hh.rel(s["amplitude"], b["amplitude"]), hh.rel(s["dissipated_energy"], b["dissipated_energy"]))
    hh.record(f"snls z_c = {z_c} (indentation {s['max_indentation'] * 1e9:.3g} nm)", "shooting vs brute", d, "1e-6",
              dt, s["periods"])
    assert s["steady_state"] and b["steady_state"] and d < 1e-6 and hh.balance(s) < 1e-6


def test_steep_nearly_singular_custom_law():
    """A custom spring that stiffens 1e4-fold within 2 nm of compression and is nearly flat at rest
    (k0 1e-3 N/m), beside a dashpot: E_ts within 1e-5 of a 10x tighter run."""
    model = {"name": "steep_custom",
             "parameters": {"k0": "1e-3 N/m", "k3": "2.5e15 N/m^3", "c": "2e-6 N*s/m"},
             "elements": [{"type": "custom", "between": ["surface", "ground"], "force": "k0*e + k3*e**3"},
                          {"type": "dashpot", "between": ["surface", "ground"], "c": "c"}]}
    s, dt = hh.tapping(model, z_c="80 nm")
    t, _ = hh.tapping(model, z_c="80 nm", solver={"rtol": 1e-10}, steady={"tol": 1e-9})
    d = hh.rel(s["dissipated_energy"], t["dissipated_energy"])
    hh.record("custom k0 e + k3 e^3 (steep, soft at rest)", "E_ts vs 10x tighter", d, "1e-5", dt, s["periods"])
    assert s["steady_state"] and d < 1e-5 and hh.balance(s) < 1e-6


@pytest.mark.parametrize("law", ["dmt_garcia", "dmt_gotsmann"])
@pytest.mark.parametrize("z_c", ["80 nm", "20 nm"])
def test_static_laws_shooting_equals_brute_force(law, z_c):
    s, dt = hh.tapping(law, z_c=z_c)
    b, _ = hh.tapping(law, z_c=z_c, steady={"method": "brute"})
    d = max(hh.rel(s["amplitude"], b["amplitude"]), hh.rel(s["dissipated_energy"], b["dissipated_energy"]))
    hh.record(f"{law} z_c = {z_c}", "shooting vs brute (A_1, E_ts)", d, "1e-6", dt, s["periods"])
    assert s["steady_state"] and b["steady_state"] and d < 1e-6
    assert s["periods"] < b["periods"]


def test_high_q_cantilever_shooting_equals_brute_force():
    """Q = (2000, 5000, 10000): plain periods need ~8000 periods; shooting reaches the same orbit in a few
    hundred (its residual target scaled by the slowest multiplier's distance from 1)."""
    Q = [2000, 5000, 10000]
    s, dt = hh.tapping("sls", z_c="80 nm", cantilever={"Q": Q})
    b, dtb = hh.tapping("sls", z_c="80 nm", cantilever={"Q": Q}, steady={"method": "brute", "max_periods": 20000})
    d = max(hh.rel(s["amplitude"], b["amplitude"]), hh.rel(s["dissipated_energy"], b["dissipated_energy"]))
    hh.record("SLS Q (2000, 5000, 10000)", "shooting vs brute (A_1, E_ts)", d, "1e-6", dt,
              f"{s['periods']} vs {b['periods']}")
    assert s["steady_state"] and b["steady_state"] and d < 1e-6
    assert s["periods"] < b["periods"] / 5


def test_very_high_q_cantilever_reaches_a_periodic_orbit():
    """Q = (2e4, 5e4, 1e5): brute force would need ~1e5 periods. Shooting reaches a stable periodic orbit
    (Floquet multiplier < 1), confirmed by the window criterion; its energy balances hold: the sample's
    (E_ts = E_dash + W_vdw) and mode 1's (drive work = damping loss + work on the tip)."""
    s, dt = hh.tapping("sls", z_c="80 nm", cantilever={"Q": [20000, 50000, 100000]})
    mode1 = abs(s["mode1_drive_work"] - s["mode1_damping_loss"] - s["mode1_tip_work"]) / s["mode1_drive_work"]
    hh.record("SLS Q (2e4, 5e4, 1e5)", "mode-1 energy balance", mode1, "1e-6", dt, s["periods"])
    assert s["steady_state"] and s["shooting"]["converged"]
    assert s["shooting"]["floquet_multiplier"] < 1
    assert mode1 < 1e-6
    assert abs(s["energy_balance_residual"]) <= 1e-6 * max(abs(s["dissipated_energy"]), 1e-3 * hh.energy_scale(s))


def test_hard_sample_without_periodic_orbit_is_reported():
    """SLS k_e = k = 1000 N/m, c 5e-5 N s/m, z_c 80 nm (issue 7): not steady after 4004 periods on main,
    without a word of why. The tip taps every second or third period in no repeating pattern: the run
    says so (orbit_note: no periodic orbit of up to 8 periods, with the contact events per period)."""
    s, dt = hh.tapping("sls", set={"k_e": 1000, "k": 1000, "c": 5e-5}, z_c="80 nm", steady={"max_periods": 800})
    hh.record("SLS k_e = k = 1000 N/m", "verdict", "irregular" if s.get("orbit_note") else str(s["steady_state"]),
              "reported", dt, s["periods"])
    assert not s["steady_state"]
    assert "no periodic orbit" in s["orbit_note"] and s["orbit"]["period"] is None
    assert sum(s["orbit"]["events_per_period"]) > 0


def test_very_soft_sample_negative_dissipation_is_the_one_sided_attraction():
    """SLS 4000x softer than the cantilever (k_e = k = 1e-3 N/m): E_ts = -4.5e-19 J < 0, the tip *gains*
    energy. Not an error: the attraction acts on the tip only (docs/physics.md §5), and a surface that is lower
    at release than at contact lets the constant contact adhesion do more work on the tip while it
    descends than the weaker free-flight attraction takes back: W_vdw < -E_dash. The balance
    E_ts = E_dash + W_vdw holds to round-off, and without attraction E_ts = E_dash >= 0."""
    set_ = {"k_e": 1e-3, "k": 1e-3, "c": 1e-3 * 5e-5 / 7.5}
    s, dt = hh.tapping("sls", set=set_, z_c="80 nm")
    n, _ = hh.tapping("sls", set=set_, z_c="80 nm", tip={"hamaker": 0})
    hh.record("SLS k_e = k = 1e-3 N/m", "E_ts (J), balance", f"{s['dissipated_energy']:.3g}, {hh.balance(s):.1e}",
              "< 0, 1e-6", dt, s["periods"])
    assert s["steady_state"] and s["dissipated_energy"] < 0
    assert s["vdw_work"] < -s["dashpot_dissipation"] < 0
    assert hh.balance(s) < 1e-6
    assert n["dissipated_energy"] >= 0
    assert n["dissipated_energy"] == pytest.approx(n["dashpot_dissipation"], rel=1e-6)
