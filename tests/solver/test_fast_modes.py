"""Opt-in quasi-static treatment of very fast network modes (solver.fast_modes: quasi-static)."""
import numpy as np
import pytest

import springnet
from springnet.solver.generic_data import linear_data, reduce_stiff


def stiff_wiechert(c1):
    return springnet.from_dict({"name": "stiff", "elements": [
        {"type": "spring", "between": ["surface", "ground"], "k": 20},
        {"type": "spring", "between": ["surface", "n1"], "k": 10},
        {"type": "dashpot", "between": ["n1", "ground"], "c": c1},
        {"type": "spring", "between": ["surface", "n2"], "k": 5},
        {"type": "dashpot", "between": ["n2", "ground"], "c": 1e-4}]})


def test_fast_arm_becomes_its_dashpot_in_contact():
    """tau = 1e-12 s: held at the tip, the fast Maxwell arm pushes back like its dashpot, -c ud."""
    m = stiff_wiechert(1e-11)
    red, maps = reduce_stiff(linear_data(m), 1 / 75e3)
    assert maps is not None and red["nc"] == 1 and red["nf"] == 1
    # static stiffness k_e + k2 (the fast arm has relaxed), and -c ud from the fast arm
    np.testing.assert_allclose(red["rcu"], [-(20 + 5), -1e-11], rtol=1e-9)
    # slow dynamics untouched: the c2 arm's rate in contact
    np.testing.assert_allclose(np.linalg.eigvals(red["Ac"]), [-5e4], rtol=1e-12)


def test_nothing_to_reduce_for_ordinary_arms():
    m = stiff_wiechert(1e-6)
    data = linear_data(m)
    red, maps = reduce_stiff(data, 1 / 75e3)
    assert maps is None and red is data


def test_quasi_static_against_integrating_every_mode():
    """tau = 1e-12 s: the default (fast_modes auto -> quasi-static, DOP853) against every mode
    integrated (ExpDOP853: the linear states propagated exactly): the same contacts and observables, and each
    balances its energy."""
    m = stiff_wiechert(1e-11)
    full = m.tapping(z_c="80 nm", solver={"fast_modes": "integrate"}).summary
    fast = m.tapping(z_c="80 nm").summary
    assert full["solver"]["method"].startswith("ExpDOP853") and fast["solver"]["method"].startswith("DOP853")
    assert fast["solver"]["fast_modes"].startswith("quasi-static") and full["solver"]["fast_modes"] == "every mode integrated"
    assert full["steady_state"] and fast["steady_state"]
    # the same contacts: the fast modes' relaxation at release (the surface moves by O(tau v)) is
    # not taken for a new contact
    # (per period: the two runs may take different numbers of periods to their steady state)
    assert fast["events"] / fast["periods"] == full["events"] / full["periods"] and fast["max_chatter_run"] == 0
    assert abs(fast["amplitude"] / full["amplitude"] - 1) < 1e-8
    assert abs(fast["phase_deg"] - full["phase_deg"]) < 1e-6
    for k in ("dissipated_energy", "dashpot_dissipation", "vdw_work"):
        assert abs(fast[k] / full[k] - 1) < 1e-6, (k, fast[k], full[k])
    for s in (fast, full):
        assert abs(s["energy_balance_residual"]) < 1e-7 * s["dissipated_energy"]


def test_stiff_default_against_a_ten_times_tighter_run():
    m = stiff_wiechert(1e-11)
    a = m.tapping(z_c="80 nm").summary
    b = m.tapping(z_c="80 nm", solver={"rtol": 1e-10}, steady={"tol": 1e-8}).summary
    assert a["solver"]["fast_modes"].startswith("quasi-static")
    assert abs(a["amplitude"] / b["amplitude"] - 1) < 1e-7
    for k in ("dissipated_energy", "dashpot_dissipation", "vdw_work"):
        assert abs(a[k] / b[k] - 1) < 1e-6, k


def test_auto_integrates_modes_below_the_threshold():
    """tau = 1e-10 s (rate x T ~ 1e5 < 3e6): every mode integrated, stiff: by ExpDOP853 (the linear states
    propagated exactly; Radau IIA before)."""
    s = stiff_wiechert(1e-9).tapping(z_c="80 nm").summary
    assert s["solver"]["method"].startswith("ExpDOP853") and s["solver"]["fast_modes"] == "every mode integrated"
    assert 1e3 < s["solver"]["stiffness_rate_x_period"] < 3e6


def test_quasi_static_release_jump_terms():
    """Entering the free phase the fast mode relaxes at once: the slow state is the exact modal
    projection, the surface moves by Jd.pos and the relaxation dissipates pos.Jq.pos >= 0."""
    m = stiff_wiechert(1e-11)
    data = linear_data(m)
    red, maps = reduce_stiff(data, 1 / 75e3)
    rng = np.random.default_rng(3)
    for _ in range(5):
        pos = rng.normal(size=data["nn"]) * 1e-9
        y = data["Sf"] @ pos
        # exact free evolution for 1e-10 s (>> the fast time 1.4e-12 s, << the slow one 25 us)
        from scipy.linalg import expm
        y1 = expm(data["Af"] * 1e-10) @ y
        ys = maps[0][1] @ (red["Sf"] @ pos)
        np.testing.assert_allclose(red["cf"] @ (red["Sf"] @ pos) - data["cf"] @ y, red["Jd"] @ pos, rtol=1e-9)
        assert abs((data["cf"] @ y1 - data["cf"] @ y) - red["Jd"] @ pos) < 1e-5 * np.max(np.abs(y))
        np.testing.assert_allclose(y1, ys, rtol=0, atol=1e-5 * np.max(np.abs(y)))
        assert pos @ red["Jq"] @ pos >= -1e-30


def test_fast_modes_option_is_checked():
    with pytest.raises(springnet.SpringnetError, match="fast_modes"):
        springnet.load("sls").tapping(z_c="80 nm", cantilever={"Q": [20]}, solver={"fast_modes": "drop"})
