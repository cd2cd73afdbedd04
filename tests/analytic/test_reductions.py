"""Reduction identities: networks that must be indistinguishable at the probe.

Each pair is simulated with springnet (public API only) and compared
(a) with each other and (b) with the closed form of the reduced network.
"""

import numpy as np
import pytest

from helpers import assert_close_pointwise

U0, F0, T_STEP = -5e-9, -35e-9, 10e-6
FREQS = np.logspace(0, 8, 61)


@pytest.fixture(scope="module")
def sn():
    import springnet

    return springnet


def el(t, a, b, v):
    return {"type": t, "between": [a, b], ("k" if t == "spring" else "c"): v}


def relax(model, tmax_after):
    times = np.concatenate([np.linspace(0, 0.9 * T_STEP, 4), T_STEP + np.geomspace(1e-12, tmax_after, 100)])
    r = model.relaxation(displacement=U0, t_step=T_STEP, duration=float(times[-1]), times=times)
    t = np.asarray(r.timeseries["t"], float)
    np.testing.assert_allclose(t, times, rtol=1e-12)
    F = np.asarray(r.timeseries["force"], float)
    return t, F


def creep(model, tmax_after):
    times = T_STEP + np.geomspace(1e-12, tmax_after, 100)
    times = np.concatenate([[0.0, 0.5 * T_STEP], times])
    r = model.creep(force=F0, t_step=T_STEP, duration=float(times[-1]), times=times)
    t = np.asarray(r.timeseries["t"], float)
    np.testing.assert_allclose(t, times, rtol=1e-12)
    return t, np.asarray(r.timeseries["surface"], float)


def kstar(model):
    r = model.dynamic(frequencies=FREQS)
    np.testing.assert_allclose(r.spectrum["frequency"], FREQS, rtol=1e-12)
    return np.asarray(r.spectrum["storage"], float) + 1j * np.asarray(r.spectrum["loss"], float)


def close(a, b, rtol=1e-8):
    a, b = np.asarray(a), np.asarray(b)
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * np.max(np.abs(b)))


def close_k(a, b, rtol=1e-8):
    assert_close_pointwise(a.real, b.real, rtol, 1e-12 * np.abs(b), "K'")
    assert_close_pointwise(a.imag, b.imag, rtol, 1e-12 * np.abs(b), "K''")


# ------------------------------------------------------------------ one-arm Wiechert == SLS
KE, K, C = 4.0, 9.0, 3e-5


def test_one_arm_wiechert_equals_sls(sn):
    w1 = sn.from_dict({"name": "w1", "parameters": {"k_e": KE, "k1": K, "c1": C},
                       "elements": [el("spring", "surface", "ground", "k_e"),
                                    el("spring", "surface", "n1", "k1"),
                                    el("dashpot", "n1", "ground", "c1")]})
    sls = sn.from_dict({"name": "sls", "parameters": {"k_e": "4 N/m", "k": "9 N/m", "c": "3e-5 N*s/m"},
                        "elements": [el("spring", "surface", "ground", "k_e"),
                                     el("spring", "surface", "arm", "k"),
                                     el("dashpot", "ground", "arm", "c")]})
    tau = C / K
    t, Fw = relax(w1, 60e-6)
    _, Fs = relax(sls, 60e-6)
    a = t > T_STEP
    close(Fw[a], Fs[a], 1e-10)
    close(Fw[a], -U0 * (KE + K * np.exp(-(t[a] - T_STEP) / tau)))
    t, xw = creep(w1, 150e-6)
    _, xs = creep(sls, 150e-6)
    a = t > T_STEP
    close(xw[a], xs[a], 1e-10)
    tr = C * (KE + K) / (KE * K)
    close(xw[a], F0 * (1 / KE - (1 / KE - 1 / (KE + K)) * np.exp(-(t[a] - T_STEP) / tr)))
    kw, ks = kstar(w1), kstar(sls)
    close_k(kw, ks, 1e-10)
    w = 2 * np.pi * FREQS
    close_k(kw, KE + K * 1j * w * tau / (1 + 1j * w * tau))


# ------------------------------------------------------------------ springs in series
K1, K2 = 3.0, 12.0
KSER = K1 * K2 / (K1 + K2)


def test_two_springs_in_series_equal_one(sn):
    series = sn.from_dict({"name": "ser", "elements": [el("spring", "surface", "mid", K1),
                                                      el("spring", "ground", "mid", K2)]})
    one = sn.from_dict({"name": "one", "elements": [el("spring", "surface", "ground", KSER)]})
    t, F2 = relax(series, 10e-6)
    _, F1 = relax(one, 10e-6)
    a = t > T_STEP
    close(F2[a], F1[a], 1e-10)
    close(F2[a], np.full(a.sum(), -KSER * U0))
    np.testing.assert_allclose(F2[~a & (t < T_STEP)], 0.0, atol=1e-20)
    close_k(kstar(series), np.full(FREQS.shape, KSER + 0j))
    close_k(kstar(one), np.full(FREQS.shape, KSER + 0j))
    t, x = creep(series, 10e-6)
    a = t > T_STEP
    close(x[a], np.full(a.sum(), F0 / KSER))


def test_springs_in_series_inside_a_maxwell_arm(sn):
    """SLS whose arm spring is split in two springs in series == SLS with KSER."""
    c = 2e-5
    split = sn.from_dict({"name": "split", "elements": [
        el("spring", "surface", "ground", 1.5), el("spring", "surface", "a", K1),
        el("spring", "a", "b", K2), el("dashpot", "b", "ground", c)]})
    tau = c / KSER
    t, F = relax(split, 60e-6)
    a = t > T_STEP
    close(F[a], -U0 * (1.5 + KSER * np.exp(-(t[a] - T_STEP) / tau)))
    w = 2 * np.pi * FREQS
    close_k(kstar(split), 1.5 + KSER * 1j * w * tau / (1 + 1j * w * tau))


# ------------------------------------------------------------------ parallel dashpots / springs
def test_parallel_dashpots_equal_one_in_maxwell_arm(sn):
    k, c1, c2 = 6.0, 1.5e-5, 4.5e-5
    two = sn.from_dict({"name": "two", "elements": [
        el("spring", "surface", "n1", k), el("dashpot", "n1", "ground", c1),
        el("dashpot", "ground", "n1", c2)]})
    one = sn.from_dict({"name": "one", "elements": [
        el("spring", "surface", "n1", k), el("dashpot", "n1", "ground", c1 + c2)]})
    w = 2 * np.pi * FREQS
    tau = (c1 + c2) / k
    k2, k1 = kstar(two), kstar(one)
    close_k(k2, k1, 1e-10)
    close_k(k2, k * 1j * w * tau / (1 + 1j * w * tau))
    t, F = relax(two, 100e-6)
    a = t > T_STEP
    close(F[a], -U0 * k * np.exp(-(t[a] - T_STEP) / tau))
    t, x = creep(two, 50e-6)
    a = t > T_STEP
    close(x[a], F0 / k + F0 * (t[a] - T_STEP) / (c1 + c2))


def test_parallel_springs_and_dashpot_on_probe(sn):
    """Kelvin-Voigt with its spring split in two parallel springs and its dashpot
    split in two parallel dashpots."""
    m = sn.from_dict({"name": "kv4", "elements": [
        el("spring", "surface", "ground", 2.0), el("spring", "ground", "surface", 3.0),
        el("dashpot", "surface", "ground", 4e-7), el("dashpot", "surface", "ground", 6e-7)]})
    k, c = 5.0, 1e-6
    w = 2 * np.pi * FREQS
    close_k(kstar(m), k + 1j * w * c)
    t, x = creep(m, 10e-6)
    a = t > T_STEP
    close(x[a], F0 / k * (1 - np.exp(-k * (t[a] - T_STEP) / c)))
    t, F = relax(m, 10e-6)
    a = t > T_STEP
    close(F[a], np.full(a.sum(), -k * U0))


def test_dashpots_in_series_equal_one(sn):
    """spring k parallel to (c1 -- mid -- c2) == Kelvin-Voigt with c1 c2/(c1+c2).
    The middle node has dashpots only (an ODE node with no spring)."""
    k, c1, c2 = 5.0, 3e-6, 1.5e-6
    cs = c1 * c2 / (c1 + c2)
    m = sn.from_dict({"name": "cser", "elements": [
        el("spring", "surface", "ground", k), el("dashpot", "surface", "mid", c1),
        el("dashpot", "mid", "ground", c2)]})
    w = 2 * np.pi * FREQS
    close_k(kstar(m), k + 1j * w * cs)
    t, x = creep(m, 10e-6)
    a = t > T_STEP
    close(x[a], F0 / k * (1 - np.exp(-k * (t[a] - T_STEP) / cs)))
    t, F = relax(m, 10e-6)
    a = t > T_STEP
    close(F[a], np.full(a.sum(), -k * U0))


def test_series_springs_and_series_dashpots_in_one_arm(sn):
    """SLS whose arm is k_a -- c1 -- c2 -- k_b in series == SLS with
    k = k_a k_b/(k_a+k_b), c = c1 c2/(c1+c2).  The damping matrix of the free
    nodes (n1, n2, n3) is singular (no dashpot reaches ground) but the system is
    a regular index-1 DAE: n2 is a dashpot-only node between two dashpots."""
    ke, ka, kb, c1, c2 = 3.0, 2.0, 4.0, 1e-5, 2e-5
    m = sn.from_dict({"name": "chain", "elements": [
        el("spring", "surface", "ground", ke), el("spring", "surface", "n1", ka),
        el("dashpot", "n1", "n2", c1), el("dashpot", "n2", "n3", c2),
        el("spring", "n3", "ground", kb)]})
    k, c = ka * kb / (ka + kb), c1 * c2 / (c1 + c2)
    tau = c / k
    w = 2 * np.pi * FREQS
    close_k(kstar(m), ke + k * 1j * w * tau / (1 + 1j * w * tau))
    t, F = relax(m, 60e-6)
    a = t > T_STEP
    close(F[a], -U0 * (ke + k * np.exp(-(t[a] - T_STEP) / tau)))
    t, x = creep(m, 100e-6)
    a = t > T_STEP
    tr = c * (ke + k) / (ke * k)
    close(x[a], F0 * (1 / ke - (1 / ke - 1 / (ke + k)) * np.exp(-(t[a] - T_STEP) / tr)))
