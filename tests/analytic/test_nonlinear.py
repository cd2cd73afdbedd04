"""Nonlinear networks: the dmt node solved to round-off, and a custom cubic spring against a direct
scalar ODE solution written here."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import springnet

E_RED = 1.0 / ((1 - 0.3 ** 2) / 150e9 + (1 - 0.3 ** 2) / 3e9)
C_DMT = 4.0 / 3.0 * E_RED * math.sqrt(10e-9)          # f_dmt = -C delta^1.5


def test_snls_relaxation_closed_form():
    """Held probe: the dmt force is C |u|^1.5, the Maxwell arm relaxes with tau = c/k."""
    m = springnet.load("snls")
    u, ts = -5e-9, 20e-6
    t = np.linspace(0, 200e-6, 401)
    r = m.relaxation(displacement=u, t_step=ts, duration=200e-6, times=t)
    after = t > ts
    k, c = 7.5, 0.5e-5
    expect = C_DMT * abs(u) ** 1.5 - k * u * np.exp(-(t[after] - ts) * k / c)
    F = r.timeseries["force"][after]
    np.testing.assert_allclose(F, expect, rtol=1e-9, atol=1e-9 * abs(expect).max())
    assert np.all(r.timeseries["force"][t < ts] == 0)


def test_snls_creep_constraint_residual_and_direct_solution():
    """Free probe under -35 nN: the surface is a nonlinear algebraic node (dmt + spring), solved by Newton
    on every evaluation; its residual stays at round-off and the creep matches a direct solution."""
    m = springnet.load("snls")
    F, k, c = -35e-9, 7.5, 0.5e-5
    t = np.linspace(0, 20e-6, 201)
    r = m.creep(force=F, duration=20e-6, times=t, solver={"method": "Radau", "rtol": 1e-11})
    assert r.summary["constraint_residual"] < 1e-12

    def surface(x1):      # F - k (x_s - x1) + C max(-x_s, 0)^1.5 = 0
        g = lambda xs: F - k * (xs - x1) + C_DMT * max(-xs, 0.0) ** 1.5
        w = 1e-6 + 2 * abs(x1)
        return brentq(g, -w, w, xtol=1e-22, rtol=1e-15)

    sol = solve_ivp(lambda s, y: [k * (surface(y[0]) - y[0]) / c], (0, t[-1]), [0.0], t_eval=t,
                    rtol=1e-12, atol=1e-22, method="Radau")
    xs = np.array([surface(x1) for x1 in sol.y[0]])
    np.testing.assert_allclose(r.timeseries["surface"], xs, rtol=1e-7, atol=1e-9 * abs(xs).max())
    # the instantaneous response: dmt and the (unrelaxed) arm carry the load together
    assert r.timeseries["surface"][1] < r.timeseries["surface"][0] <= 0


CUBIC = {"name": "cubic", "parameters": {"k": "5 N/m", "k3": "2e17 N/m^3", "c": "1e-5 N*s/m"},
         "elements": [{"type": "custom", "between": ["surface", "ground"], "force": "k*e + k3*e**3"},
                      {"type": "dashpot", "between": ["surface", "ground"], "c": "c"}]}


def test_custom_cubic_spring_creep_matches_scalar_ode():
    m = springnet.from_dict(CUBIC)
    F, k, k3, c = -35e-9, 5.0, 2e17, 1e-5
    t = np.linspace(0, 30e-6, 301)
    r = m.creep(force=F, duration=30e-6, times=t, solver={"method": "Radau", "rtol": 1e-11})
    sol = solve_ivp(lambda s, x: [(F - k * x[0] - k3 * x[0] ** 3) / c], (0, t[-1]), [0.0], t_eval=t,
                    rtol=1e-12, atol=1e-24, method="DOP853")
    np.testing.assert_allclose(r.timeseries["surface"], sol.y[0], rtol=1e-7, atol=1e-9 * abs(sol.y[0]).max())
    # the cubic term matters here: a linear spring alone would creep to F/k = -7 nm
    assert abs(r.timeseries["surface"][-1] - F / k) > 1e-9


def test_custom_cubic_spring_as_algebraic_node():
    """The cubic spring on a spring-only node (nonlinear elimination by Newton), creep vs direct solution."""
    spec = {"name": "cubic_sls", "parameters": {"k": "5 N/m", "k3": "2e17 N/m^3", "k1": "7.5 N/m", "c": "5e-5 N*s/m"},
            "elements": [{"type": "custom", "between": ["surface", "ground"], "force": "k*e + k3*e**3"},
                         {"type": "spring", "between": ["surface", "n1"], "k": "k1"},
                         {"type": "dashpot", "between": ["n1", "ground"], "c": "c"}]}
    m = springnet.from_dict(spec)
    F, k, k3, k1, c = -35e-9, 5.0, 2e17, 7.5, 5e-5
    t = np.linspace(0, 40e-6, 201)
    r = m.creep(force=F, duration=40e-6, times=t, solver={"method": "Radau", "rtol": 1e-11})
    assert r.summary["constraint_residual"] < 1e-12

    def xs_of(x1):
        w = 1e-6 + 2 * abs(x1)
        return brentq(lambda xs: F - k * xs - k3 * xs ** 3 - k1 * (xs - x1), -w, w, xtol=1e-22, rtol=1e-15)

    sol = solve_ivp(lambda s, y: [k1 * (xs_of(y[0]) - y[0]) / c], (0, t[-1]), [0.0], t_eval=t,
                    rtol=1e-12, atol=1e-22, method="Radau")
    xs = np.array([xs_of(x) for x in sol.y[0]])
    np.testing.assert_allclose(r.timeseries["surface"], xs, rtol=1e-7, atol=1e-9 * abs(xs).max())


@pytest.mark.parametrize("law, msg", [("c*v**2", "not linear in the rate"), ("c*Abs(v)", "not linear in the rate")])
def test_rate_law_must_be_linear(law, msg):
    spec = {"name": "bad", "parameters": {"c": 1e-5},
            "elements": [{"type": "custom", "between": ["surface", "ground"], "force": law}]}
    with pytest.raises(springnet.SpringnetError, match=msg):
        springnet.from_dict(spec)
