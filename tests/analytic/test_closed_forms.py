"""Closed-form oracles for the classic linear viscoelastic models.

Relaxation F(t) (force of the network on the probe, positive = pushes up),
creep x(t) of the probe under a constant external force, and the complex
stiffness K*(w) = K' + i K'' at the probe.  All formulas are written here from
the force laws of docs/physics.md §2-§4; springnet is only used through its
public API (load / from_dict / relaxation / creep / dynamic).

Notation: u = probe step displacement (u < 0 pushes into the sample), F = applied
creep force (F < 0 downward), t measured from the step.
"""

import math

import numpy as np
import pytest

from helpers import assert_close_pointwise

RTOL = 1e-8          # time series
RTOL_K = 1e-8        # spectra
U0 = -5e-9           # m
F0 = -35e-9          # N
T_STEP = 20e-6       # s


# ============================================================== closed forms
def maxwell_relax(k, c, u, t):
    return -u * k * np.exp(-t * k / c)


def maxwell_creep(k, c, F, t):
    return F / k + F * t / c


def maxwell_kstar(k, c, w):
    tau = c / k
    return k * 1j * w * tau / (1 + 1j * w * tau)


def kv_relax(k, c, u, t):  # after the delta impulse c*u*delta(t)
    return -k * u * np.ones_like(t)


def kv_creep(k, c, F, t):
    return F / k * (1 - np.exp(-k * t / c))


def kv_kstar(k, c, w):
    return k + 1j * w * c


def sls_relax(ke, k, c, u, t):
    return -u * (ke + k * np.exp(-t * k / c))


def sls_creep(ke, k, c, F, t):
    # instantaneous compliance 1/(ke+k), equilibrium 1/ke, retardation c(ke+k)/(ke k)
    tr = c * (ke + k) / (ke * k)
    return F * (1 / ke - (1 / ke - 1 / (ke + k)) * np.exp(-t / tr))


def sls_kstar(ke, k, c, w):
    return ke + maxwell_kstar(k, c, w)


def wiechert_relax(ke, k1, c1, k2, c2, u, t):
    return -u * (ke + k1 * np.exp(-t * k1 / c1) + k2 * np.exp(-t * k2 / c2))


def wiechert_kstar(ke, k1, c1, k2, c2, w):
    return ke + maxwell_kstar(k1, c1, w) + maxwell_kstar(k2, c2, w)


def wiechert_creep(ke, k1, c1, k2, c2, F, t):
    """Inverse Laplace of F / (s K*(s)).  K*(s) = N(s) / ((1+t1 s)(1+t2 s)) with
    N(s) = a s^2 + b s + ke = a (s+m1)(s+m2); residues at 0, -m1, -m2."""
    t1, t2 = c1 / k1, c2 / k2
    a = t1 * t2 * (ke + k1 + k2)
    b = ke * (t1 + t2) + k1 * t1 + k2 * t2
    disc = math.sqrt(b * b - 4 * a * ke)
    m1, m2 = (b - disc) / (2 * a), (b + disc) / (2 * a)

    def P(s):
        return (1 + t1 * s) * (1 + t2 * s)

    r1 = P(-m1) / (-m1 * a * (m2 - m1))
    r2 = P(-m2) / (-m2 * a * (m1 - m2))
    return F * (1 / ke + r1 * np.exp(-m1 * t) + r2 * np.exp(-m2 * t))


def burgers_relax(k1, c1, k2, c2, u, t):
    """s-k1-n1, n1-c1-n2, n2-k2-0, n2-c2-0.
    G(s) = K*(s)/s = (k1/c2)(k2 + c2 s) / ((s+r1)(s+r2)),  with r1, r2 the roots of
    c1 c2 r^2 - (c1 k2 + k1 c2 + k1 c1) r + k1 k2 = 0 (from 1/K* = 1/k1 + 1/(s c1) + 1/(k2 + s c2))."""
    B = c1 * k2 + k1 * c2 + k1 * c1
    disc = math.sqrt(B * B - 4 * c1 * c2 * k1 * k2)
    r1, r2 = (B - disc) / (2 * c1 * c2), (B + disc) / (2 * c1 * c2)
    A1 = (k1 / c2) * (k2 - c2 * r1) / (r2 - r1)
    A2 = (k1 / c2) * (k2 - c2 * r2) / (r1 - r2)
    return -u * (A1 * np.exp(-r1 * t) + A2 * np.exp(-r2 * t))


def burgers_creep(k1, c1, k2, c2, F, t):
    return F / k1 + F * t / c1 + F / k2 * (1 - np.exp(-k2 * t / c2))


def burgers_kstar(k1, c1, k2, c2, w):
    return 1 / (1 / k1 + 1 / (1j * w * c1) + 1 / (k2 + 1j * w * c2))


# ============================================================== oracle self-checks
def test_closed_forms_are_mutually_consistent():
    """Cheap checks that the formulas above are right (limits, initial values,
    and the Laplace relation K*(s) = s * L[G](s) done by numerical quadrature)."""
    from scipy.integrate import quad

    def laplace(fun, s, T):
        edges = np.concatenate([[0.0], np.geomspace(1e-12, T, 80)])
        return sum(quad(lambda t: fun(np.array([t]))[0] * math.exp(-s * t), a, b,
                        limit=200, epsabs=0, epsrel=1e-13)[0] for a, b in zip(edges[:-1], edges[1:]))

    # Burgers: G(0+) = k1 (k1 is the only instantaneous path), G(inf) = 0
    k1, c1, k2, c2 = 3.0, 2e-5, 11.0, 7e-5
    assert burgers_relax(k1, c1, k2, c2, -1.0, np.array([0.0]))[0] == pytest.approx(k1, rel=1e-13)
    assert abs(burgers_relax(k1, c1, k2, c2, -1.0, np.array([1.0]))[0]) < 1e-12
    # Wiechert creep: x(0+) = F/(ke+k1+k2), x(inf) = F/ke
    p = (6.0, 13.0, 2.6e-5, 2.5, 1e-4)
    assert wiechert_creep(*p, 1.0, np.array([0.0]))[0] == pytest.approx(1 / 21.5, rel=1e-12)
    assert wiechert_creep(*p, 1.0, np.array([1.0]))[0] == pytest.approx(1 / 6.0, rel=1e-12)
    # Laplace relations on the real axis s > 0 (K* written as a function of w,
    # so K*(s) = kstar(w = s / i)):  s L[G](s) = K*(s),  s L[J](s) = 1 / K*(s)
    for relax, kstar, args in [
        (burgers_relax, burgers_kstar, (k1, c1, k2, c2)),
        (wiechert_relax, wiechert_kstar, p),
        (sls_relax, sls_kstar, (4.0, 9.0, 3e-5)),
        (maxwell_relax, maxwell_kstar, (3.2, 4.1e-5)),
    ]:
        for sr in (3e3, 1e5, 4e6):
            val = laplace(lambda t: relax(*args, -1.0, t), sr, 60 / sr)
            assert sr * val == pytest.approx(kstar(*args, sr / 1j).real, rel=1e-8)
    for creep, kstar, args in [
        (burgers_creep, burgers_kstar, (k1, c1, k2, c2)),
        (wiechert_creep, wiechert_kstar, p),
        (sls_creep, sls_kstar, (4.0, 9.0, 3e-5)),
        (kv_creep, kv_kstar, (5.0, 2e-6)),
        (maxwell_creep, maxwell_kstar, (3.2, 4.1e-5)),
    ]:
        for sr in (3e3, 1e5, 4e6):
            val = laplace(lambda t: creep(*args, 1.0, t), sr, 80 / sr)
            assert sr * val == pytest.approx(1 / kstar(*args, sr / 1j).real, rel=1e-8)


# ============================================================== helpers (public API only)
@pytest.fixture(scope="module")
def sn():
    import springnet

    return springnet


def _relax_times(tmax_after, t_step=T_STEP, n=120):
    return np.concatenate([np.linspace(0.0, 0.95 * t_step, 6),
                           t_step + np.geomspace(1e-12, tmax_after, n)])


def check_relaxation(model, expected, tmax_after, u=U0, t_step=T_STEP, times=None, rtol=RTOL):
    if times is None:
        times = _relax_times(tmax_after, t_step)
    r = model.relaxation(displacement=u, t_step=t_step, duration=float(times[-1]), times=times)
    t = np.asarray(r.timeseries["t"], float)
    F = np.asarray(r.timeseries["force"], float)
    np.testing.assert_allclose(t, times, rtol=1e-12, atol=0, err_msg="output times != requested")
    after = t > t_step
    exp = expected(t[after] - t_step)
    np.testing.assert_allclose(F[after], exp, rtol=rtol, atol=rtol * np.max(np.abs(exp)))
    np.testing.assert_allclose(F[t < t_step], 0.0, atol=1e-12 * np.max(np.abs(exp)))
    if "surface" in r.timeseries:
        x = np.asarray(r.timeseries["surface"], float)
        np.testing.assert_allclose(x[after], u, rtol=1e-12)
        np.testing.assert_allclose(x[t < t_step], 0.0, atol=1e-20)
    return t, F


def check_creep(model, expected, tmax_after, F=F0, t_step=0.0, rtol=RTOL):
    times = np.concatenate([np.linspace(0.0, 0.9 * t_step, 4) if t_step > 0 else [],
                            t_step + np.geomspace(1e-12, tmax_after, 120)])
    r = model.creep(force=F, t_step=t_step, duration=float(times[-1]), times=times)
    t = np.asarray(r.timeseries["t"], float)
    x = np.asarray(r.timeseries["surface"], float)
    np.testing.assert_allclose(t, times, rtol=1e-12, atol=0, err_msg="output times != requested")
    after = t > t_step
    exp = expected(t[after] - t_step)
    np.testing.assert_allclose(x[after], exp, rtol=rtol, atol=rtol * np.max(np.abs(exp)))
    if t_step > 0:
        np.testing.assert_allclose(x[t < t_step], 0.0, atol=1e-12 * np.max(np.abs(exp)))
    return t, x


FREQS = np.logspace(0, 8, 81)


def check_dynamic(model, kstar_fn, freqs=FREQS):
    r = model.dynamic(frequencies=freqs)
    f = np.asarray(r.spectrum["frequency"], float)
    np.testing.assert_allclose(f, freqs, rtol=1e-12)
    ks = kstar_fn(2 * np.pi * f)
    atol = 1e-12 * np.abs(ks)
    assert_close_pointwise(r.spectrum["storage"], ks.real, RTOL_K, atol, "K'")
    assert_close_pointwise(r.spectrum["loss"], ks.imag, RTOL_K, atol, "K''")
    np.testing.assert_allclose(r.spectrum["loss_tangent"], ks.imag / ks.real, rtol=1e-7,
                               err_msg="loss tangent")
    return r


def el(t, a, b, v):
    return {"type": t, "between": [a, b], ("k" if t == "spring" else "c"): v}


# ============================================================== Maxwell
MX = dict(k=3.2, c=4.1e-5)                   # tau = 12.8 us


@pytest.fixture(scope="module")
def maxwell(sn):
    return sn.from_dict({"name": "mx", "parameters": {"k": "3.2 N/m", "c": "4.1e-5 N*s/m"},
                         "elements": [el("spring", "surface", "n1", "k"),
                                      el("dashpot", "n1", "ground", "c")]})


@pytest.fixture(scope="module")
def maxwell_reversed(sn):
    # dashpot on the probe side: the held step drags n1 along through the dashpot
    return sn.from_dict({"name": "mxr", "elements": [el("dashpot", "ground", "n1", 4.1e-5),
                                                     el("spring", "n1", "surface", 3.2)]})


def test_maxwell_relaxation(maxwell):
    check_relaxation(maxwell, lambda t: maxwell_relax(**MX, u=U0, t=t), 200e-6)


def test_maxwell_creep(maxwell):
    check_creep(maxwell, lambda t: maxwell_creep(**MX, F=F0, t=t), 50e-6)
    check_creep(maxwell, lambda t: maxwell_creep(**MX, F=F0, t=t), 50e-6, t_step=5e-6)


def test_maxwell_dynamic(maxwell):
    check_dynamic(maxwell, lambda w: maxwell_kstar(**MX, w=w))


def test_maxwell_dashpot_first_relaxation(maxwell_reversed):
    check_relaxation(maxwell_reversed, lambda t: maxwell_relax(**MX, u=U0, t=t), 200e-6)


def test_maxwell_dashpot_first_creep_and_dynamic(maxwell_reversed):
    check_creep(maxwell_reversed, lambda t: maxwell_creep(**MX, F=F0, t=t), 50e-6)
    check_dynamic(maxwell_reversed, lambda w: maxwell_kstar(**MX, w=w))


def test_maxwell_preset(sn):
    m = sn.load("maxwell")
    p = dict(k=7.5, c=1e-4)
    check_relaxation(m, lambda t: maxwell_relax(**p, u=U0, t=t), 300e-6)
    check_creep(m, lambda t: maxwell_creep(**p, F=F0, t=t), 50e-6)
    check_dynamic(m, lambda w: maxwell_kstar(**p, w=w))


# ============================================================== Kelvin-Voigt
KV = dict(k=5.0, c=2e-6)                     # tau = 0.4 us


@pytest.fixture(scope="module")
def kelvin_voigt(sn):
    return sn.from_dict({"name": "kv", "parameters": {"k": 5.0, "c": "2e-6 N*s/m"},
                         "elements": [el("spring", "surface", "ground", "k"),
                                      el("dashpot", "ground", "surface", "c")]})


def test_kelvin_voigt_relaxation(kelvin_voigt):
    # delta impulse at the step, then F = -k u exactly
    check_relaxation(kelvin_voigt, lambda t: kv_relax(**KV, u=U0, t=t), 20e-6)


def test_kelvin_voigt_creep(kelvin_voigt):
    check_creep(kelvin_voigt, lambda t: kv_creep(**KV, F=F0, t=t), 20e-6)
    check_creep(kelvin_voigt, lambda t: kv_creep(**KV, F=F0, t=t), 20e-6, t_step=3e-6)


def test_kelvin_voigt_dynamic(kelvin_voigt):
    check_dynamic(kelvin_voigt, lambda w: kv_kstar(**KV, w=w))


def test_kelvin_voigt_preset(sn):
    m = sn.load("kelvin_voigt")
    p = dict(k=7.5, c=1e-6)
    check_relaxation(m, lambda t: kv_relax(**p, u=U0, t=t), 20e-6)
    check_creep(m, lambda t: kv_creep(**p, F=F0, t=t), 50e-6)
    check_dynamic(m, lambda w: kv_kstar(**p, w=w))


# ============================================================== SLS
SL = dict(ke=4.0, k=9.0, c=3e-5)             # tau = 3.33 us, retardation 10.8 us


@pytest.fixture(scope="module")
def sls(sn):
    # element orientations deliberately mixed
    return sn.from_dict({"name": "sls", "parameters": {"k_e": "4 N/m", "k": 9.0, "c": 3e-5},
                         "elements": [el("spring", "ground", "surface", "k_e"),
                                      el("spring", "n1", "surface", "k"),
                                      el("dashpot", "n1", "ground", "c")]})


def test_sls_relaxation(sls):
    check_relaxation(sls, lambda t: sls_relax(**SL, u=U0, t=t), 100e-6)


def test_sls_creep(sls):
    check_creep(sls, lambda t: sls_creep(**SL, F=F0, t=t), 150e-6)


def test_sls_dynamic(sls):
    check_dynamic(sls, lambda w: sls_kstar(**SL, w=w))


def sls_peak_loss_tangent(ke, k, c):
    """The SLS's loss tangent tan(delta) = k x / (ke + (ke + k) x^2), x = w c/k, peaks at x^2 = ke/(ke + k):
    (its value k / (2 sqrt(ke (ke + k))), its frequency in Hz)."""
    x = math.sqrt(ke / (ke + k))
    return k / (2 * math.sqrt(ke * (ke + k))), x * k / c / (2 * math.pi)


@pytest.mark.parametrize("points", [2, 7, 300, 3001])
def test_sls_peak_loss_tangent_is_exact_on_any_grid(sls, points):
    """Issue 17.16: peak_loss_tangent and its frequency are the exact loss tangent's maximum (the root of its
    derivative on the exact K*), not the grid's largest value: to 1e-9 on a grid of any size over 10 decades
    (main: the grid maximum, 5e-5 off with 300 points)."""
    tan_max, f_max = sls_peak_loss_tangent(**SL)
    s = sls.dynamic(f_min=1.0, f_max=1e10, points=points).summary
    assert s["peak_loss_tangent"] == pytest.approx(tan_max, rel=1e-9)
    assert s["peak_loss_tangent_frequency"] == pytest.approx(f_max, rel=1e-9)


def test_peak_loss_tangent_of_a_wiechert_is_the_dense_grid_maximum(sn):
    """No closed form for two arms: the refined peak is above every value of a grid 1e-5 decades fine around
    it, and no further from that grid's best frequency than its spacing."""
    m = sn.load("wiechert")
    s = m.dynamic(f_min=1.0, f_max=1e10, points=300).summary
    f = s["peak_loss_tangent_frequency"] * np.logspace(-0.05, 0.05, 10001)
    tan = m.dynamic(frequencies=f).spectrum["loss_tangent"]
    assert s["peak_loss_tangent"] >= tan.max() and s["peak_loss_tangent"] == pytest.approx(tan.max(), rel=1e-10)
    assert s["peak_loss_tangent_frequency"] == pytest.approx(f[np.argmax(tan)], rel=2.5e-5)


def test_peak_loss_tangent_at_an_end_of_the_range(sls):
    """A range that holds no peak: the largest value is at its end, and the end is reported."""
    tan_max, f_max = sls_peak_loss_tangent(**SL)
    r = sls.dynamic(f_min=f_max / 1e4, f_max=f_max / 10, points=50)
    assert r.summary["peak_loss_tangent_frequency"] == r.spectrum["frequency"][-1]
    assert r.summary["peak_loss_tangent"] == r.spectrum["loss_tangent"][-1] < tan_max


def test_sls_preset(sn):
    m = sn.load("sls")
    p = dict(ke=7.5, k=7.5, c=5e-5)
    check_relaxation(m, lambda t: sls_relax(**p, u=U0, t=t), 180e-6)
    check_creep(m, lambda t: sls_creep(**p, F=F0, t=t), 50e-6)
    check_dynamic(m, lambda w: sls_kstar(**p, w=w))


def test_sls_preset_with_overrides(sn):
    m = sn.load("sls", set={"k": "10 N/m"})
    p = dict(ke=7.5, k=10.0, c=5e-5)
    check_relaxation(m, lambda t: sls_relax(**p, u=U0, t=t), 180e-6)
    check_dynamic(m, lambda w: sls_kstar(**p, w=w))
    m = sn.load("sls", set={"k_e": 2.0, "c": "1e-5 N*s/m"})
    p = dict(ke=2.0, k=7.5, c=1e-5)
    check_creep(m, lambda t: sls_creep(**p, F=F0, t=t), 50e-6)


def test_sls_default_time_grid(sn):
    """times=None: whatever grid is returned must satisfy the closed form."""
    m = sn.load("sls")
    r = m.relaxation(displacement=U0, t_step=T_STEP, duration=200e-6, points=2001)
    t = np.asarray(r.timeseries["t"], float)
    F = np.asarray(r.timeseries["force"], float)
    assert t[0] == pytest.approx(0.0, abs=1e-15) and t[-1] == pytest.approx(200e-6, rel=1e-12)
    assert np.all(np.diff(t) >= 0)
    after = t > T_STEP
    exp = sls_relax(7.5, 7.5, 5e-5, U0, t[after] - T_STEP)
    np.testing.assert_allclose(F[after], exp, rtol=RTOL, atol=RTOL * exp.max())
    np.testing.assert_allclose(F[t < T_STEP], 0.0, atol=1e-12 * exp.max())


# ============================================================== Burgers
BU = dict(k1=3.0, c1=2e-5, k2=11.0, c2=7e-5)


def _burgers_dict(p):
    return {"name": "burgers", "parameters": dict(p),
            "elements": [el("spring", "surface", "n1", "k1"), el("dashpot", "n1", "n2", "c1"),
                         el("spring", "n2", "ground", "k2"), el("dashpot", "n2", "ground", "c2")]}


@pytest.fixture(scope="module")
def burgers(sn):
    return sn.from_dict(_burgers_dict(BU))


def test_burgers_relaxation(burgers):
    check_relaxation(burgers, lambda t: burgers_relax(**BU, u=U0, t=t), 150e-6)


def test_burgers_creep(burgers):
    check_creep(burgers, lambda t: burgers_creep(**BU, F=F0, t=t), 60e-6)


def test_burgers_dynamic(burgers):
    check_dynamic(burgers, lambda w: burgers_kstar(**BU, w=w))


def test_burgers_preset_with_overrides(sn):
    m = sn.load("burgers", set={"k1": "3 N/m", "c1": "2e-5 N*s/m", "k2": 11.0, "c2": 7e-5})
    check_relaxation(m, lambda t: burgers_relax(**BU, u=U0, t=t), 150e-6)
    check_creep(m, lambda t: burgers_creep(**BU, F=F0, t=t), 60e-6)
    check_dynamic(m, lambda w: burgers_kstar(**BU, w=w))


# ============================================================== Wiechert (two arms)
WI = dict(ke=6.0, k1=13.0, c1=2.6e-5, k2=2.5, c2=1e-4)   # tau1 = 2 us, tau2 = 40 us


def _wiechert_dict(p):
    return {"name": "w2", "parameters": {"k_e": p["ke"], "k1": p["k1"], "c1": p["c1"],
                                         "k2": p["k2"], "c2": p["c2"]},
            "elements": [el("spring", "surface", "ground", "k_e"),
                         el("spring", "surface", "n1", "k1"), el("dashpot", "n1", "ground", "c1"),
                         el("spring", "n2", "surface", "k2"), el("dashpot", "ground", "n2", "c2")]}


@pytest.fixture(scope="module")
def wiechert(sn):
    return sn.from_dict(_wiechert_dict(WI))


def test_wiechert_relaxation(wiechert):
    check_relaxation(wiechert, lambda t: wiechert_relax(**WI, u=U0, t=t), 500e-6)


def test_wiechert_creep(wiechert):
    check_creep(wiechert, lambda t: wiechert_creep(**WI, F=F0, t=t), 500e-6)


def test_wiechert_dynamic(wiechert):
    check_dynamic(wiechert, lambda w: wiechert_kstar(**WI, w=w))


def test_wiechert_preset(sn):
    m = sn.load("wiechert")
    p = dict(ke=20.0, k1=10.0, c1=1e-5, k2=5.0, c2=1e-4)
    check_relaxation(m, lambda t: wiechert_relax(**p, u=U0, t=t), 300e-6)
    check_creep(m, lambda t: wiechert_creep(**p, F=F0, t=t), 300e-6)
    check_dynamic(m, lambda w: wiechert_kstar(**p, w=w))


# ============================================================== dynamic sweep defaults
def test_dynamic_default_grid(sn):
    r = sn.load("sls").dynamic(f_min=1.0, f_max=1e8, points=200)
    f = np.asarray(r.spectrum["frequency"], float)
    assert len(f) == 200
    assert f[0] == pytest.approx(1.0, rel=1e-12) and f[-1] == pytest.approx(1e8, rel=1e-12)
    ks = sls_kstar(7.5, 7.5, 5e-5, 2 * np.pi * f)
    np.testing.assert_allclose(r.spectrum["storage"], ks.real, rtol=RTOL_K)
    np.testing.assert_allclose(r.spectrum["loss"], ks.imag, rtol=RTOL_K)
    np.testing.assert_allclose(r.spectrum["loss_tangent"], ks.imag / ks.real, rtol=1e-7)


# ============================================================== fluids at low frequency
@pytest.mark.parametrize("which", ["maxwell", "burgers"])
def test_fluid_kstar_exact_down_to_millihertz(sn, which):
    """A fluid's K*(w) -> 0 as w -> 0: K' ~ w^2 is many decades below |K*| and the network's stiffness.
    Computed from the nodal equations relative to the probe, it stays exact to round-off at every
    frequency (the state-space transfer function, or the plain Schur complement, lose ~1e-7 at 1 Hz)."""
    f = np.logspace(-3, 9, 25)
    w = 2 * np.pi * f
    if which == "maxwell":
        m = sn.load("maxwell", set={"k": 7.5, "c": 1e-4})
        ks = maxwell_kstar(7.5, 1e-4, w)
    else:
        m = sn.load("burgers", set={"k1": BU["k1"], "c1": BU["c1"], "k2": BU["k2"], "c2": BU["c2"]})
        ks = burgers_kstar(**BU, w=w)
    r = m.dynamic(frequencies=f)
    assert_close_pointwise(r.spectrum["storage"], ks.real, 1e-13, 0.0, "K'")
    assert_close_pointwise(r.spectrum["loss"], ks.imag, 1e-13, 0.0, "K''")
    # the regime where a subtraction of the network's stiffness scale (~3-7.5 N/m) would lose it all
    assert r.spectrum["storage"][0] < 1e-12
    assert r.summary["static_stiffness"] == 0.0
