"""Issue 20, one definition per idea: what the merged definitions promise. A static law's numeric and
symbolic forms are one law (network/static.py); a linear network is one thing, whoever asks (the dynamic
experiment and the fit: Element.linear_coefficients); one parameter formatter for show and the schematics."""
import numpy as np
import pytest
import sympy as sp

import springnet
from springnet.network.static import LAWS, NUMERIC, PARAMETERS, UNITS

AFFINE = {"name": "preloaded", "parameters": {"k": "5 N/m", "c": "1e-5 N*s/m"},
          "elements": [{"type": "custom", "between": ["surface", "ground"], "force": "k*e + 1e-9"},
                       {"type": "spring", "between": ["surface", "n1"], "k": "k"},
                       {"type": "dashpot", "between": ["n1", "ground"], "c": "c"}]}


@pytest.mark.parametrize("law", sorted(LAWS))
def test_a_static_laws_numeric_and_symbolic_forms_are_one_law(law):
    L = LAWS[law]
    p = L.values(springnet.load(law).spec.parameters)
    assert set(p) == set(L.params) and all(UNITS[k] == PARAMETERS[k].unit for k in p)
    g, v, a0 = sp.symbols("g v a0", real=True)
    for contact in (True, False):
        symbolic = L.force(p, g, v, a0, contact)
        for gap, rate in ((-1e-9, 0.3), (-2e-10, -1.0), (5e-10, 0.7)):
            numeric = L.force(p, gap, rate, 2e-10, contact, m=NUMERIC)
            exact = [float(e.subs({g: gap, v: rate, a0: 2e-10})) for e in symbolic]
            assert np.allclose(numeric, exact, rtol=1e-13, atol=0), (contact, gap, numeric, exact)
    # in contact there is a repulsion, and García's damping acts only there, Gotsmann's everywhere
    rep, diss = L.force(p, -1e-9, 1.0, 2e-10, True, m=NUMERIC)
    assert rep > 0 and diss < 0
    assert (L.force(p, 1e-9, 1.0, 2e-10, False, m=NUMERIC)[1] < 0) == (law == "dmt_gotsmann")


def test_a_linear_network_is_one_thing():
    """A law with a force at rest (k e + f0) is not linear for the dynamic experiment either: it says it
    linearised it, as the fit refuses its exact linear engine (on main, the two disagreed)."""
    from springnet.fitting.linear import linear_coefficients
    m = springnet.from_dict(AFFINE)
    assert not m.network.is_linear and linear_coefficients(m.network) is None
    s = m.run({"type": "dynamic", "f_min": 1, "f_max": 1e3, "points": 3}).summary
    assert s["linearised_about_rest"] is True
    sls = springnet.load("sls")
    assert sls.network.is_linear and linear_coefficients(sls.network) is not None
    assert sls.run({"type": "dynamic", "f_min": 1, "f_max": 1e3, "points": 3}).summary["linearised_about_rest"] is False


def test_one_parameter_formatter_prefixes_only_units_a_prefix_reads_right_on():
    from springnet.io.units import parameter_text
    assert parameter_text(7.5, "N/m") == "7.5 N/m" and parameter_text(5e-5, "N*s/m") == "50 µN*s/m"
    assert parameter_text(2e17, "N/m^3") == "2e+17 N/m^3"         # not '200 PN/m^3'
    assert parameter_text(3e-7, "kg/s") == "3e-07 kg/s"           # not '300 µg/s'
    assert parameter_text(0.3, "") == "0.3" and parameter_text(2.0, None) == "2"
