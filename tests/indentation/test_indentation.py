"""Materials and indentation ramps (docs/physics.md §14): Hertz on both legs of an elastic material, Lee-Radok
loading and Ting unloading of a standard linear solid against quadrature of its closed-form E(t) (t_1 found
here by root finding, independently of the code), the relaxation modulus from the network, and bad input."""
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy import integrate, optimize

import springnet

E1, E2, ETA = 10e3, 20e3, 200.0          # Pa, Pa, Pa*s: the SLS material, tau = eta/E2 = 10 ms
TAU = ETA / E2
V = 10e-6                                # m/s
FROM, TO = 0.5e-6, -2e-6                 # m: contact at t_c = 50 ms, largest indentation 2 um at t_m = 250 ms


def material(elastic=False):
    elements = [{"type": "spring", "between": ["surface", "ground"], "E": f"{E1} Pa"}]
    if not elastic:
        elements += [{"type": "spring", "between": ["surface", "n1"], "E": f"{E2} Pa"},
                     {"type": "dashpot", "between": ["n1", "ground"], "eta": f"{ETA} Pa*s"}]
    return springnet.from_dict({"name": "elastic" if elastic else "sls", "elements": elements})


SPHERE = {"shape": "sphere", "R": "5 um", "nu": 0.5}
CONE = {"shape": "cone", "half_angle": "35 deg", "nu": 0.3}


def C_of(ind):
    if ind["shape"] == "sphere":
        return 4 * math.sqrt(5e-6) / (3 * (1 - ind["nu"] ** 2)), 1.5
    return 2 * math.tan(math.radians(35)) / (math.pi * (1 - ind["nu"] ** 2)), 2.0


def ramp(model, indenter, **kw):
    return model.ramp(FROM, TO, velocity=V, indenter=indenter, **kw)


def E_sls(t):
    return E1 + E2 * math.exp(-t / TAU)


@pytest.mark.parametrize("indenter", [SPHERE, CONE], ids=["sphere", "cone"])
def test_elastic_material_is_hertz_on_both_legs(indenter):
    """A purely elastic material: F = C E delta^p on approach and retract, through the cantilever's
    equilibrium k_1 (z_tip - z_b) = F, to 1e-9 (relative)."""
    r = ramp(material(elastic=True), indenter, cantilever={"k": "0.2 N/m"}, points=301)
    ts = r.timeseries
    C, p = C_of(indenter)
    on = (ts["contact"] > 0) & (ts["indentation"] > 1e-3 * r.summary["max_indentation"])
    for leg in (0.0, 2.0):
        m = on & (ts["leg"] == leg)
        assert m.sum() > 20, leg
        hertz = C * E1 * ts["indentation"][m] ** p
        err = np.max(np.abs(ts["force"][m] / hertz - 1))
        assert err < 1e-9, (leg, err)
    # the lever: F = k_1 (z_tip - z_b), z_tip = -delta in contact
    assert np.allclose(ts["force"][on], 0.2 * (ts["tip"][on] - ts["base"][on]), rtol=1e-12, atol=0)
    assert r.summary["hertz_modulus"] == pytest.approx(E1, rel=1e-9)
    assert abs(r.summary["hysteresis_energy"]) < 1e-9 * r.summary["max_force"] * r.summary["max_indentation"]


def lee_radok(t, C, p, t_c):
    """C int_0^t E(t - s) du/ds ds, u = (v s)^p, by quadrature (s from the contact)."""
    T = t - t_c
    f = lambda s: E_sls(T - s) * p * V ** p * s ** (p - 1)
    return C * integrate.quad(f, 0.0, T, epsabs=0, epsrel=1e-13, limit=200)[0]


def ting(t, C, p, t_c, t_m):
    """Ting's unloading: t_1 <= t_m solving int_{t_1}^{t} E(t - s) d delta(s) = 0 (delta = v s up to t_m, then
    decreasing at v), by brentq on quadratures; F = C int_0^{t_1} E(t - s) du(s). None once the tip has left."""
    T, Tm = t - t_c, t_m - t_c

    def rate(s):
        return V if s <= Tm else -V

    def g(t1):
        up = integrate.quad(lambda s: E_sls(T - s) * V, t1, Tm, epsabs=0, epsrel=1e-13)[0] if t1 < Tm else 0.0
        down = integrate.quad(lambda s: E_sls(T - s) * -V, Tm, T, epsabs=0, epsrel=1e-13)[0]
        return up + down
    if g(0.0) <= 0:
        return None
    t1 = optimize.brentq(g, 0.0, Tm, xtol=1e-16, rtol=1e-15)
    f = lambda s: E_sls(T - s) * p * V ** p * s ** (p - 1)
    return C * integrate.quad(f, 0.0, t1, epsabs=0, epsrel=1e-13, limit=200)[0]


@pytest.mark.parametrize("indenter", [SPHERE, CONE], ids=["sphere", "cone"])
def test_sls_prescribed_indentation_is_lee_radok_then_ting(indenter):
    """A standard linear solid indented at a constant rate (rigid: the tip follows the base): the loading's
    force is Lee and Radok's integral to 1e-6, the unloading's Ting's to 1e-5, and the tip leaves where
    Ting's t_1 reaches the contact's start."""
    r = ramp(material(), indenter, rigid=True, points=401)
    ts = r.timeseries
    C, p = C_of(indenter)
    t_c = FROM / V
    t_m = (FROM - TO) / V
    assert r.summary["contact_point"]["time_s"] == pytest.approx(t_c, rel=1e-12)
    errs = {"loading": 0.0, "unloading": 0.0}
    F_max = r.summary["max_force"]
    for t, F, leg, on in zip(ts["t"], ts["force"], ts["leg"], ts["contact"]):
        if t <= t_c:
            continue
        if leg == 0.0:
            ref = lee_radok(t, C, p, t_c)
            errs["loading"] = max(errs["loading"], abs(F / ref - 1))
        elif on and t > t_m + 1e-9:
            ref = ting(t, C, p, t_c, t_m)
            assert ref is not None, t
            if ref > 1e-3 * F_max:
                errs["unloading"] = max(errs["unloading"], abs(F / ref - 1))
    assert errs["loading"] < 1e-6, errs
    assert errs["unloading"] < 1e-5, errs
    # where the tip leaves, Ting's t_1 is at the contact's start: g(0) = 0 there
    t_off = r.summary["pull_off"]["time_s"]
    assert ting(t_off - 2e-3, C, p, t_c, t_m) is not None
    assert ting(t_off + 2e-3, C, p, t_c, t_m) is None
    print(f"{indenter['shape']}: loading {errs['loading']:.2e}, unloading {errs['unloading']:.2e}")


def test_dwell_relaxes_as_lee_radok():
    """At constant indentation (rigid, a dwell at the turning point) the force relaxes as Lee and Radok's
    integral says; the summary's dwell forces are its ends."""
    dwell = 0.05
    r = material().ramp(FROM, TO, velocity=V, dwell=dwell, indenter=SPHERE, rigid=True, points=401)
    C, p = C_of(SPHERE)
    t_c, t_m = FROM / V, (FROM - TO) / V
    ts = r.timeseries
    m = ts["leg"] == 1.0

    def ref(t):
        T, Tm = t - t_c, t_m - t_c
        f = lambda s: E_sls(T - s) * p * V ** p * s ** (p - 1)
        return C * integrate.quad(f, 0.0, Tm, epsabs=0, epsrel=1e-13, limit=200)[0]
    err = max(abs(F / ref(t) - 1) for t, F in zip(ts["t"][m], ts["force"][m]))
    assert err < 1e-6, err
    s = r.summary
    assert s["dwell_force_start"] == pytest.approx(ref(t_m), rel=1e-6)
    assert s["dwell_force_end"] == pytest.approx(ref(t_m + dwell), rel=1e-6)
    assert s["dwell_force_end"] < s["dwell_force_start"]


def test_relaxation_modulus_from_the_network():
    """The Prony series of the SLS material: E_inf = E1, one arm E2 with tau = eta/E2; and a relaxation
    experiment of the material gives stress = E(t) strain."""
    s = material().relaxation_series()
    assert s["g_inf"] == pytest.approx(E1, rel=1e-12)
    assert s["g"] == pytest.approx([E2], rel=1e-12) and s["tau"] == pytest.approx([TAU], rel=1e-12)
    r = material().relaxation(strain=0.01, duration=0.05, points=11)
    ref = [0.01 * E_sls(t) for t in r.timeseries["t"]]
    assert np.allclose(r.timeseries["stress"], ref, rtol=1e-10, atol=0)
    assert r.summary["units"]["initial_stress"] == "Pa"


def test_cantilever_ramp_energy_and_hertz_modulus():
    """Over the SLS with a soft cantilever: the loop's area oint F d delta equals the base's work -oint F dz_b
    (the lever's energy returns to zero), the Hertz modulus fitted to the approach lies between E(inf) and
    E(0), and faster approaches give a stiffer E_Hertz."""
    out = []
    for v in (2e-6, 50e-6):
        r = material().ramp(FROM, TO, velocity=v, indenter=SPHERE, cantilever={"k": "0.5 N/m"}, points=801)
        s = r.summary
        assert s["hysteresis_energy"] > 0
        assert s["base_work"] == pytest.approx(s["hysteresis_energy"], rel=2e-3)
        assert E1 < s["hertz_modulus"] < E1 + E2
        assert s["hertz_depth"] == pytest.approx(0.5 * np.max(r.timeseries["indentation"][r.timeseries["leg"] == 0]))
        out.append(s["hertz_modulus"])
    assert out[1] > out[0]


BAD = {
    "missing_indenter": ("model: m.yaml\nexperiment: {type: ramp, from: 1 um, to: -1 um}\n",
                         "needs an indenter"),
    "bad_nu": ("model: m.yaml\nexperiment: {type: ramp, from: 1 um, to: -1 um,\n"
               "  indenter: {shape: sphere, R: 5 um, nu: 0.7}}\n", "nu = 0.7 must lie in (-1, 0.5]"),
    "bad_R": ("model: m.yaml\nexperiment: {type: ramp, from: 1 um, to: -1 um,\n"
              "  indenter: {shape: sphere, R: -5 um}}\n", "R = -5e-06 m must be positive"),
    "cone_without_angle": ("model: m.yaml\nexperiment: {type: ramp, from: 1 um, to: -1 um,\n"
                           "  indenter: {shape: cone, nu: 0.5}}\n", "a cone needs its half_angle"),
    "indenter_over_network": ("model: sls\nexperiment: {type: ramp, from: 30 nm, to: -5 nm,\n"
                              "  indenter: {shape: sphere, R: 5 um}}\n", "indenter is for a ramp over a material"),
    "dynamic": ("model: m.yaml\nexperiment: {type: ramp, from: 1 um, to: -1 um, dynamic: true,\n"
                "  indenter: {shape: sphere, R: 5 um}}\n", "dynamic: true is not available"),
    "tip": ("model: m.yaml\nexperiment: {type: ramp, from: 1 um, to: -1 um, tip: {R: 10 nm},\n"
            "  indenter: {shape: sphere, R: 5 um}}\n", "tip: (van der Waals attraction) does not apply"),
    "mixed": (None, "mixes stiffness and modulus elements"),
}
MODEL = """name: m
elements:
  - {type: spring, between: [surface, ground], E: 10 kPa}
  - {type: spring, between: [surface, n1], E: 20 kPa}
  - {type: dashpot, between: [n1, ground], eta: 200 Pa*s}
"""


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_is_one_clear_line(case, tmp_path):
    """Bad indentation input: a non-zero exit and one line naming the file and the problem, never a traceback."""
    text, expected = BAD[case]
    (tmp_path / "m.yaml").write_text(MODEL)
    if text is None:
        text = MODEL.replace("E: 20 kPa", "k: 3 N/m") + "experiment: {type: relaxation, strain: 0.01, duration: 1 s}\n"
    f = tmp_path / f"{case}.yaml"
    f.write_text(text)
    p = subprocess.run([sys.executable, "-m", "springnet", "simulate", str(f), "--out", str(tmp_path / "out")],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode != 0
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert expected in lines[0] and lines[0].startswith("error: ") and ".yaml:" in lines[0], lines[0]


def test_show_and_dynamic_of_a_material(tmp_path):
    """``springnet show`` says the model is a material and prints E(t); the dynamic experiment gives the
    complex modulus E* = E1 + E2 i w tau / (1 + i w tau) in Pa."""
    (tmp_path / "m.yaml").write_text(MODEL)
    p = subprocess.run([sys.executable, "-m", "springnet", "show", str(tmp_path / "m.yaml")], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "material: every element gives a modulus" in p.stdout
    assert "E(t) = 10 kPa + 20 kPa exp(-t/10 ms)" in p.stdout
    r = material().dynamic(f_min=0.1, f_max=1e4, points=30)
    w = 2 * np.pi * r.spectrum["frequency"]
    ref = E1 + E2 * 1j * w * TAU / (1 + 1j * w * TAU)
    assert np.allclose(r.spectrum["storage_modulus"], ref.real, rtol=1e-12)
    assert np.allclose(r.spectrum["loss_modulus"], ref.imag, rtol=1e-12)
    assert r.summary["static_modulus"] == pytest.approx(E1) and r.summary["units"]["static_modulus"] == "Pa"
