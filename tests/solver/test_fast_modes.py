"""Opt-in quasi-static treatment of very fast network modes (solver.fast_modes: quasi-static)."""
import numpy as np
import pytest

import springnet
from springnet.solver.generic_kernel import linear_data, reduce_stiff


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
    m = stiff_wiechert(1e-11)
    full = m.tapping(z_c="80 nm").summary                                  # Radau IIA, chosen by stiffness
    fast = m.tapping(z_c="80 nm", solver={"fast_modes": "quasi-static"}).summary
    assert "Radau" in full["solver"]["method"] and "DOP853" in fast["solver"]["method"]
    assert full["steady_state"] and fast["steady_state"]
    assert abs(fast["amplitude"] / full["amplitude"] - 1) < 1e-6
    assert abs(fast["phase_deg"] - full["phase_deg"]) < 1e-4
    assert abs(fast["dashpot_dissipation"] / full["dashpot_dissipation"] - 1) < 1e-4
    # documented limitation: the fast relaxation right after release is not represented (W_vdw)
    assert abs(fast["dissipated_energy"] / full["dissipated_energy"] - 1) < 1e-3


def test_fast_modes_option_is_checked():
    with pytest.raises(springnet.SpringnetError, match="fast_modes"):
        springnet.load("sls").tapping(z_c="80 nm", cantilever={"Q": [20]}, solver={"fast_modes": "drop"})
