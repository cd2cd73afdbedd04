"""Quantitative statements of the paper (Lopez-Guerra & Solares 2014, bench
experiments), checked on the shipped presets through the public API.

Preset values (docs/physics.md §9): maxwell k 7.5, c 1e-4; kelvin_voigt k 7.5,
c 1e-6; sls k_e = k = 7.5, c 5e-5; wiechert / nafion k_e 20, k1 10, k2 5,
c1 1e-5, c2 1e-4.
"""

import math

import numpy as np
import pytest
from scipy.optimize import least_squares

U0, F0, T_STEP = -5e-9, -35e-9, 20e-6


@pytest.fixture(scope="module")
def sn():
    import springnet

    return springnet


def relax(model, times, t_step=T_STEP):
    r = model.relaxation(displacement=U0, t_step=t_step, duration=float(times[-1]), times=times)
    t = np.asarray(r.timeseries["t"], float)
    np.testing.assert_allclose(t, times, rtol=1e-12)
    return t, np.asarray(r.timeseries["force"], float)


# ------------------------------------------------------------------ SLS (Fig. 3b)
def test_sls_relaxation_75_to_37p5_nN(sn):
    times = np.array([0.0, 10e-6, 19.9e-6, T_STEP + 1e-12, T_STEP + 1e-9, 100e-6, 200e-6])
    t, F = relax(sn.load("sls"), times)
    np.testing.assert_allclose(F[:3], 0.0, atol=1e-20)
    # instantaneous: both springs, (7.5 + 7.5) N/m * 5 nm = 75 nN
    assert F[3] == pytest.approx(75e-9, rel=1e-6)
    assert F[4] == pytest.approx(37.5e-9 * (1 + math.exp(-1e-9 * 7.5 / 5e-5)), rel=1e-8)
    # tau = c/k = 6.67 us; 180 us later the arm is relaxed to exp(-27) ~ 2e-12
    exact_end = 37.5e-9 * (1 + math.exp(-180e-6 * 7.5 / 5e-5))
    assert abs(exact_end / 37.5e-9 - 1) < 1e-11
    assert F[-1] == pytest.approx(exact_end, rel=1e-8)
    assert F[-1] == pytest.approx(37.5e-9, rel=1e-8)


def test_sls_relaxation_default_grid_endpoints(sn):
    r = sn.load("sls").relaxation(displacement=U0, t_step=T_STEP, duration=200e-6, points=2001)
    t = np.asarray(r.timeseries["t"], float)
    F = np.asarray(r.timeseries["force"], float)
    assert len(t) >= 2001 - 2  # the step instant may be (de)duplicated
    assert t[-1] == pytest.approx(200e-6, rel=1e-12)
    assert F[-1] == pytest.approx(37.5e-9, rel=1e-8)
    assert F.max() <= 75e-9 * (1 + 1e-8)
    np.testing.assert_allclose(F[t < T_STEP], 0.0, atol=1e-20)


# ------------------------------------------------------------------ two relaxation times
def _wiechert_exact():
    ke, k1, c1, k2, c2 = 20.0, 10.0, 1e-5, 5.0, 1e-4
    return -ke * U0, np.array([-k1 * U0, -k2 * U0]), np.array([k1 / c1, k2 / c2])


def _nafion_exact():
    """s-k_e-0, s-k1-A, A-c1-0, A-k2-B, B-c2-0 with the probe held at u.
    Free nodes A, B:  C x' + K x = b,  C = diag(c1, c2),
    K = [[k1+k2, -k2], [-k2, k2]],  b = [k1 u, 0];  x(0+) = 0 (no dashpot on the probe),
    x(inf) = (u, u).  F = -k_e u - k1 (u - x_A).
    Rates: det(K - lam C) = 0  ->  c1 c2 lam^2 - ((k1+k2) c2 + k2 c1) lam + k1 k2 = 0.
    Amplitudes: F(0+) - F_inf = -k1 u  and  F'(0+) = k1 x_A'(0+) = k1^2 u / c1."""
    ke, k1, c1, k2, c2 = 20.0, 10.0, 1e-5, 5.0, 1e-4
    a, b, c = c1 * c2, (k1 + k2) * c2 + k2 * c1, k1 * k2
    d = math.sqrt(b * b - 4 * a * c)
    lam = np.array([(b - d) / (2 * a), (b + d) / (2 * a)])
    A = np.linalg.solve(np.array([[1.0, 1.0], [-lam[0], -lam[1]]]),
                        np.array([-k1 * U0, k1 ** 2 * U0 / c1]))
    return -ke * U0, A, lam


def test_nafion_exact_solution_is_right():
    """Oracle self-check: the 2-exponential above satisfies the ODEs for A and B."""
    ke, k1, c1, k2, c2 = 20.0, 10.0, 1e-5, 5.0, 1e-4
    Finf, A, lam = _nafion_exact()
    # reconstruct x_A from F, then x_B from the A equation, check the B equation
    t = np.geomspace(1e-11, 3e-4, 50)
    # x_A = u + (F - Finf)/k1 ... from F = -ke u - k1 (u - xA)
    xA = U0 + (A @ np.exp(-np.outer(lam, t))) / k1
    dxA = (-(A * lam) @ np.exp(-np.outer(lam, t))) / k1
    ddxA = ((A * lam ** 2) @ np.exp(-np.outer(lam, t))) / k1
    # A: k1 (u - xA) - c1 xA' - k2 (xA - xB) = 0  ->  xB
    xB = xA - (k1 * (U0 - xA) - c1 * dxA) / k2
    dxB = dxA - (-k1 * dxA - c1 * ddxA) / k2
    resB = k2 * (xA - xB) - c2 * dxB
    assert np.max(np.abs(resB)) < 1e-9 * k2 * abs(U0)
    assert abs(xA[0]) < 1e-3 * abs(U0) and abs(xB[0]) < 1e-6 * abs(U0)
    assert xA[-1] == pytest.approx(U0, rel=1e-6) and xB[-1] == pytest.approx(U0, rel=1e-3)


def _best_single_exponential_residual(tau, F):
    """RMS residual (relative to the relaxing amplitude) of the best fit
    F ~ Finf + A exp(-lam tau), all three free, several starts."""
    amp = abs(F[0] - F[-1])
    best = np.inf
    for lam0 in np.geomspace(1 / tau[-1], 1 / tau[0], 9)[1:-1]:
        def res(p):
            return (p[0] + p[1] * np.exp(-p[2] * tau) - F) / amp
        p0 = [F[-1], F[0] - F[-1], lam0]
        r = least_squares(res, p0, x_scale=[abs(F[-1]) + amp, amp, lam0])
        best = min(best, float(np.sqrt(np.mean(r.fun ** 2))))
    return best


@pytest.mark.parametrize("preset,exact", [("wiechert", _wiechert_exact), ("nafion", _nafion_exact)])
def test_two_relaxation_times(sn, preset, exact):
    Finf, A, lam = exact()
    assert lam.max() / lam.min() > 5          # two well separated rates
    assert np.all(np.abs(A) > 0.1 * np.abs(A).sum())  # both visibly present
    tau = np.geomspace(1e-9, 15 / lam.min(), 300)
    times = np.concatenate([[0.0, 0.5 * T_STEP], T_STEP + tau])
    t, F = relax(sn.load(preset), times)
    a = t > T_STEP
    expect = Finf + A @ np.exp(-np.outer(lam, t[a] - T_STEP))
    np.testing.assert_allclose(F[a], expect, rtol=1e-8, atol=1e-8 * np.abs(expect).max())
    # the springnet curve is NOT a single exponential
    assert _best_single_exponential_residual(t[a] - T_STEP, F[a]) > 1e-3
    # and d ln(F - Finf)/dt is not constant
    rate = -np.gradient(np.log(F[a][:-40] - Finf), t[a][:-40])
    assert rate.min() > 0 and rate.max() / rate.min() > 2


def test_wiechert_instantaneous_and_equilibrium_forces(sn):
    times = np.array([0.0, T_STEP + 1e-13, 2e-3])
    _, F = relax(sn.load("wiechert"), times)
    assert F[1] == pytest.approx(35 * 5e-9, rel=1e-6)     # k_e + k1 + k2
    assert F[2] == pytest.approx(20 * 5e-9, rel=1e-8)     # k_e


def test_nafion_instantaneous_and_equilibrium_forces(sn):
    times = np.array([0.0, T_STEP + 1e-13, 5e-3])
    _, F = relax(sn.load("nafion"), times)
    assert F[1] == pytest.approx(30 * 5e-9, rel=1e-6)     # k_e + k1 (k2 sits behind k1)
    assert F[2] == pytest.approx(20 * 5e-9, rel=1e-8)     # k_e


# ------------------------------------------------------------------ Maxwell relaxes to zero
def test_maxwell_relaxes_to_zero(sn):
    # tau = c/k = 13.3 us; after 380 us exp(-28.5) ~ 4e-13
    times = np.concatenate([[0.0], T_STEP + np.array([1e-12, 1e-6, 50e-6, 380e-6])])
    _, F = relax(sn.load("maxwell"), times)
    assert F[1] == pytest.approx(7.5 * 5e-9, rel=1e-6)
    assert np.all(np.diff(F[1:]) < 0)
    assert 0 <= F[-1] < 1e-6 * F[1]


# ------------------------------------------------------------------ Kelvin-Voigt creeps to F/k
def test_kelvin_voigt_creeps_to_F_over_k(sn):
    m = sn.load("kelvin_voigt")
    times = np.array([0.0, 1e-9, 0.133e-6, 1e-6, 10e-6, 50e-6])
    r = m.creep(force=F0, t_step=0.0, duration=50e-6, times=times)
    t = np.asarray(r.timeseries["t"], float)
    x = np.asarray(r.timeseries["surface"], float)
    np.testing.assert_allclose(t, times, rtol=1e-12)
    tau = 1e-6 / 7.5
    np.testing.assert_allclose(x[1:], F0 / 7.5 * (1 - np.exp(-t[1:] / tau)), rtol=1e-8)
    assert x[-1] == pytest.approx(F0 / 7.5, rel=1e-8)     # -4.667 nm
    assert x[-1] == pytest.approx(-4.6666666666667e-9, rel=1e-8)
    assert np.all(np.diff(x[1:4]) < 0) and np.all(np.diff(x) <= 0)   # goes down monotonically
