"""Springpots (docs/physics.md, springpots): K*(w) = c_alpha (i w)^alpha through the nodal engine, the
closed-form step responses of the inverse Laplace transform against a Mittag-Leffler function computed here
by mpmath (its series, at as many digits as its terms need), the limits alpha -> 0 and alpha -> 1, and the
Maxwell ladder of the time-domain scenes."""
import math

import mpmath as mp
import numpy as np
import pytest

import springnet
from springnet.network.ladder import fit_ladder

C_ALPHA, ALPHA, K = 2.0, 0.3, 5.0
TAU = (C_ALPHA / K) ** (1 / ALPHA)          # tau^alpha = c_alpha / k


def network(elements, **params):
    return springnet.from_dict({"name": "fractional", "parameters": params, "elements": elements})


def springpot(a, b, c=C_ALPHA, alpha=ALPHA, **extra):
    return {"type": "springpot", "between": [a, b], "c_alpha": c, "alpha": alpha, **extra}


ALONE = [springpot("surface", "ground")]
MAXWELL = [{"type": "spring", "between": ["surface", "n1"], "k": K}, springpot("n1", "ground")]
KELVIN_VOIGT = [{"type": "spring", "between": ["surface", "ground"], "k": K}, springpot("surface", "ground")]


def mittag_leffler(alpha, x):
    """E_alpha(-x), x >= 0, from its series sum (-x)^n / Gamma(alpha n + 1), at enough digits that the terms'
    cancellation (the largest is about e^(x^(1/alpha))) leaves 30 of them."""
    x = mp.mpf(x)
    digits = int(float(x) ** (1 / alpha) / math.log(10)) + 40
    with mp.workdps(digits):
        a = mp.mpf(alpha)
        total, n = mp.mpf(0), 0
        while True:
            term = (-x) ** n / mp.gamma(a * n + 1)
            total += term
            if n > 10 and abs(term) < mp.mpf(10) ** -35 * max(abs(total), mp.mpf(10) ** -30):
                return float(total)
            n += 1


def relative(a, b):
    return float(np.max(np.abs(np.asarray(a) / np.asarray(b) - 1)))


def test_complex_stiffness_is_c_alpha_i_omega_to_the_alpha():
    r = network(ALONE).dynamic(f_min=1e-3, f_max=1e9, points=61)
    w = 2 * np.pi * r.spectrum["frequency"]
    K = r.spectrum["storage"] + 1j * r.spectrum["loss"]
    assert relative(K, C_ALPHA * (1j * w) ** ALPHA) < 1e-12
    assert r.summary["peak_loss_tangent"] == pytest.approx(math.tan(ALPHA * math.pi / 2), rel=1e-12)
    assert r.summary["states"] == []


def test_fractional_maxwell_complex_stiffness_through_the_nodal_solve():
    r = network(MAXWELL).dynamic(f_min=1e-2, f_max=1e7, points=43)
    w = 2 * np.pi * r.spectrum["frequency"]
    ks = C_ALPHA * (1j * w) ** ALPHA
    assert relative(r.spectrum["storage"] + 1j * r.spectrum["loss"], K * ks / (K + ks)) < 1e-12


def test_springpot_alone_relaxes_as_a_power_law():
    r = network(ALONE).relaxation(displacement=-5e-9, duration=1e3, points=41, spacing="log")
    t, F = r.timeseries["t"][1:], r.timeseries["force"][1:]
    exact = -C_ALPHA * -5e-9 * t ** -ALPHA / math.gamma(1 - ALPHA)     # the reaction, positive: pushes up
    assert relative(F, exact) < 1e-9
    assert r.summary["solver"]["inversion_error"] < 1e-9
    assert r.timeseries["force"][0] == np.inf           # t^-alpha at the step


def test_fractional_maxwell_relaxes_as_a_mittag_leffler_function():
    x0 = -5e-9
    r = network(MAXWELL).relaxation(displacement=x0, duration=100 * TAU, points=31, spacing="log")
    t, F = r.timeseries["t"], r.timeseries["force"]
    exact = [-K * x0 * mittag_leffler(ALPHA, (ti / TAU) ** ALPHA) for ti in t]
    assert relative(F, exact) < 1e-8
    assert r.summary["initial_force"] == pytest.approx(-K * x0, rel=1e-12)     # the spring alone at the step
    # the node between spring and springpot: x_n1 = x0 + F/k (the spring's force is the reaction)
    assert np.max(np.abs(r.timeseries["x_n1"] - (x0 + F / K))) < 1e-9 * abs(x0)


def test_fractional_kelvin_voigt_creeps_as_a_mittag_leffler_function():
    F0 = -35e-9
    r = network(KELVIN_VOIGT).creep(force=F0, duration=100 * TAU, points=31, spacing="log")
    t, x = r.timeseries["t"], r.timeseries["surface"]
    exact = [F0 / K * (1 - mittag_leffler(ALPHA, (ti / TAU) ** ALPHA)) for ti in t]
    after = t > 0
    assert relative(x[after], np.asarray(exact)[after]) < 1e-8
    assert abs(x[0]) < 1e-30 * abs(F0 / K)          # nothing moves at the step itself


def test_ordinary_networks_keep_their_exact_step_response():
    """No springpot: the matrix exponential path, as before (not the inversion)."""
    r = springnet.load("sls").relaxation(displacement="-5 nm", duration="200 us", points=11)
    assert r.summary["solver"]["method"].startswith("exact (matrix exponential")


@pytest.mark.parametrize("alpha, other", [(1e-9, {"type": "spring", "k": C_ALPHA}),
                                          (1 - 1e-9, {"type": "dashpot", "c": C_ALPHA})])
def test_the_limits_alpha_to_0_and_1_are_a_spring_and_a_dashpot(alpha, other):
    spring = {"type": "spring", "between": ["surface", "n1"], "k": K}
    frac = network([spring, springpot("n1", "ground", alpha=alpha)])
    plain = network([spring, {**other, "between": ["n1", "ground"]}])
    f = np.logspace(-2, 4, 13)
    a, b = frac.dynamic(frequencies=list(f)).spectrum, plain.dynamic(frequencies=list(f)).spectrum
    Ka, Kb = a["storage"] + 1j * a["loss"], b["storage"] + 1j * b["loss"]
    assert relative(Ka, Kb) < 1e-7
    times = list(np.logspace(-3, 1, 9))
    Fa = frac.relaxation(displacement=-1e-9, duration=10.0, times=times).timeseries["force"]
    Fb = plain.relaxation(displacement=-1e-9, duration=10.0, times=times).timeseries["force"]
    assert np.max(np.abs(Fa - Fb)) < 1e-7 * K * 1e-9
    xa = frac.creep(force=-1e-9, duration=10.0, times=times).timeseries["surface"]
    xb = plain.creep(force=-1e-9, duration=10.0, times=times).timeseries["surface"]
    assert np.max(np.abs(xa - xb)) < 1e-6 * np.max(np.abs(xb))


@pytest.mark.parametrize("alpha", [0.1, 0.5, 0.9])
@pytest.mark.parametrize("tolerance", [1e-2, 1e-4])
def test_the_ladder_is_within_its_tolerance_over_its_band(alpha, tolerance):
    ladder = fit_ladder(C_ALPHA, alpha, (10.0, 1e7), tolerance)
    w = 2 * np.pi * np.geomspace(10.0, 1e7, 20001)
    error = relative(ladder.complex_stiffness(w), C_ALPHA * (1j * w) ** alpha)
    assert error <= tolerance
    assert error == pytest.approx(ladder.error, rel=1e-2)
    assert np.all(ladder.k > 0) and ladder.k0 >= 0 and ladder.c_inf >= 0
    assert ladder.arms <= 60


def test_an_unreachable_tolerance_is_one_clear_error():
    with pytest.raises(springnet.SpringnetError, match="loosen tolerance .* or narrow the band"):
        fit_ladder(C_ALPHA, ALPHA, (1e-3, 1e9), 1e-7)


def test_a_nonlinear_relaxation_runs_on_the_ladder():
    """A DMT contact spring makes the network nonlinear: the relaxation then integrates the ladder's states; it
    agrees with the exact fractional Maxwell response (the contact spring is compressed, a stiff spring k_c
    in parallel) to the ladder's tolerance."""
    x0 = -2e-9
    elements = MAXWELL + [{"type": "custom", "between": ["surface", "ground"], "force": "kc*e + kn*e**3"}]
    m = network(elements, kc=3.0, kn="1e3 N/m^3")     # (kn e^3: 1e-15 of kc e, but nonlinear)
    times = list(TAU * np.logspace(-2, 2, 9))
    r = m.relaxation(displacement=x0, duration=100 * TAU, times=times)
    (entry,) = r.summary["springpots"]
    assert entry["error"] <= entry["tolerance"] == 1e-4
    assert entry["band"][0] == pytest.approx(1 / (10 * 100 * TAU))
    exact = -np.array([3.0 * x0 + K * x0 * mittag_leffler(ALPHA, (ti / TAU) ** ALPHA) for ti in times])
    assert relative(r.timeseries["force"], exact) < 3e-4
    assert any(s.startswith("x_c_alpha") or "arm" in s for s in r.summary["states"])


@pytest.mark.slow
def test_tapping_dissipation_converges_as_the_ladder_tightens():
    energies = []
    for tol in (1e-2, 1e-3, 1e-4):
        m = network([{"type": "spring", "between": ["surface", "ground"], "k": 5.0},
                     {"type": "spring", "between": ["surface", "n1"], "k": 5.0},
                     springpot("n1", "ground", c=0.01, tolerance=tol)])
        r = m.tapping(z_c="60 nm", cantilever={"Q": [450]}, tip={"hamaker": 0})
        assert r.summary["steady_state"]
        assert r.summary["springpots"][0]["error"] <= tol
        energies.append(r.summary["dissipated_energy"])
    d1, d2 = abs(energies[1] - energies[0]), abs(energies[2] - energies[1])
    assert d2 < d1
    assert d2 < 1e-2 * abs(energies[2])


def material(elements):
    """The same elements in a material's form: springs give E (Pa), springpots c_alpha in Pa*s^alpha."""
    out = []
    for el in elements:
        el = dict(el)
        if "k" in el:
            el["E"] = el.pop("k")
        out.append(el)
    return springnet.from_dict({"name": "fractional_material", "elements": out})


def test_a_springpot_in_a_material_takes_pa_s_alpha_and_relaxes_exactly():
    """A fractional Maxwell material (E in Pa, c_alpha in Pa*s^alpha): stress = E strain E_alpha(-(t/tau)^alpha),
    tension positive; creep of the fractional Kelvin-Voigt material likewise; N*s^alpha/m is refused there."""
    eps = 0.01
    r = material(MAXWELL).relaxation(strain=eps, duration=100 * TAU, points=31, spacing="log")
    t, sig = r.timeseries["t"], r.timeseries["stress"]
    exact = [K * eps * mittag_leffler(ALPHA, (ti / TAU) ** ALPHA) for ti in t]
    assert relative(sig, exact) < 1e-8
    assert r.summary["initial_stress"] == pytest.approx(K * eps, rel=1e-12)
    c = material(KELVIN_VOIGT).creep(stress=100.0, duration=100 * TAU, points=31, spacing="log")
    t, strain = c.timeseries["t"], c.timeseries["strain"]
    after = t > 0
    exact = np.array([100.0 / K * (1 - mittag_leffler(ALPHA, (ti / TAU) ** ALPHA)) for ti in t])
    assert relative(strain[after], exact[after]) < 1e-8
    wrong = [{"type": "spring", "between": ["surface", "n1"], "E": "1 kPa"},
             springpot("n1", "ground", c=f"2 N*s^{ALPHA}/m")]
    with pytest.raises(springnet.SpringnetError, match=r"wrong unit.*Pa\*s\^0\.3"):
        springnet.from_dict({"name": "bad", "elements": wrong})


def test_a_velocity_sweep_of_indentation_ramps_over_a_power_law_material():
    """A sweep of ramps over a springpot material: each ramp runs on its own Maxwell ladder (its own band); the
    apparent Hertz modulus of a power-law material grows with the indentation rate, and the ladder's error is
    within its tolerance at every point."""
    m = springnet.from_dict({"name": "power_law_gel", "parameters": {"E0": "30 kPa", "c": "10 kPa*s^0.3"},
                             "elements": [{"type": "spring", "between": ["surface", "n1"], "E": "E0"},
                                          springpot("n1", "ground", c="c", tolerance=1e-3)]})
    r = m.sweep(base={"type": "ramp", "from": "1 um", "to": "-2 um", "cantilever": {"k": "0.5 N/m"},
                      "indenter": {"shape": "sphere", "R": "5 um", "nu": 0.5}, "points": 101},
                vary={"velocity": ["1 um/s", "100 um/s"]}, workers=1)
    rows = r.extra_csv["sweep.csv"]
    E = list(rows["hertz_modulus"])
    assert len(E) == 2 and E[1] > 1.5 * E[0] > 0
    assert not r.summary["failed_points"]
