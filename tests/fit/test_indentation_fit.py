"""Fitting force curves of materials (docs/fitting.md, "Force curves"): indentation ramps made by springnet's own
indentation ramp (a 5 um sphere, Lee-Radok loading, Ting unloading; docs/physics.md §14) on a known material with
1 % Gaussian noise (seeded), fitted back: a standard linear solid (E_inf, E_arm, eta) and a power-law material
(a spring E0 in series with a springpot c_alpha, alpha; the springpot on its Maxwell ladder, refitted at each
evaluation); a free contact point and baseline; the fitted model file at the fitted alpha."""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

import springnet
from springnet.cli import main
from fit_helpers import noisy, record, write_csv

# the ramp of examples/hydrogel_indentation.yaml: a soft lever (0.5 N/m) drives a 5 um sphere 2 um into the
# material at 10 um/s (contact at t = 0.1 s), holds the base 0.1 s and retracts; coarse grids keep a fit cheap
RAMP = {"type": "ramp", "from": "1 um", "to": "-2 um", "velocity": "10 um/s", "dwell": "0.1 s",
        "cantilever": {"k": "0.5 N/m"}, "indenter": {"shape": "sphere", "R": "5 um", "nu": 0.5}}
NOISE = 0.01

SLS = """name: gel_sls
description: standard linear solid material (E(t) = E_inf + E_arm exp(-t E_arm/eta); tau = 10 ms)
parameters: {E_inf: 10 kPa, E_arm: 20 kPa, eta: 200 Pa*s}
elements:
  - {type: spring,  between: [surface, ground], E: E_inf}
  - {type: spring,  between: [surface, n1],     E: E_arm}
  - {type: dashpot, between: [n1, ground],      eta: eta}
"""
SLS_TRUE = {"E_inf": 1e4, "E_arm": 2e4, "eta": 200.0}
SLS_FREE = {"E_inf": ["1 kPa", "100 kPa"], "E_arm": ["1 kPa", "100 kPa"], "eta": ["10 Pa*s", "10000 Pa*s"]}

# a spring in series with a springpot (fractional Maxwell: E(t) = E0 E_alpha(-(t/tau)^alpha), tau^alpha =
# c_alpha/E0, tau = 26 ms); the ladder's tolerance loosened to 1e-3 (15 arms instead of 26 at 1e-4: the ladder's
# error, 6e-4 of K*, is well below the 1 % noise), which halves a run's cost
POWER_LAW = """name: gel_power_law
description: power-law material, a spring E0 in series with a springpot (c_alpha in Pa*s^alpha)
parameters: {E0: 30 kPa, c_alpha: 10 kPa*s^0.3, alpha: 0.3}
elements:
  - {type: spring,    between: [surface, n1], E: E0}
  - {type: springpot, between: [n1, ground],  c_alpha: c_alpha, alpha: alpha, tolerance: 1e-3}
"""
PL_TRUE = {"E0": 3e4, "c_alpha": 1e4, "alpha": 0.3}
PL_FREE = {"E0": ["1 kPa", "300 kPa"], "c_alpha": ["1 kPa*s^0.3", "100 kPa*s^0.3"], "alpha": [0.05, 0.95]}
MODELS = {"sls": SLS, "power_law": POWER_LAW}


@functools.lru_cache(maxsize=None)
def clean_curve(which, points):
    """springnet's indentation ramp over the material ``which`` at its true values: t, base, force, leg at the
    ramp's ``points`` even samples (the row springnet adds at the contact instant left out)."""
    r = springnet.loads(MODELS[which], filename=f"{which}.yaml").run(dict(RAMP, points=points))
    ts = {k: np.asarray(r.timeseries[k], dtype=float) for k in ("t", "base", "force", "leg")}
    keep = np.isin(ts["t"], np.linspace(0.0, ts["t"][-1], points))
    assert keep.sum() == points
    return {k: v[keep] for k, v in ts.items()}


def curve_file(path, which, points, seed, shift=0.0, baseline=0.0):
    """A measured force curve: 1 % rms Gaussian noise, the base axis shifted by ``shift`` (the surface at base =
    shift) and a force offset ``baseline``."""
    ts = clean_curve(which, points)
    force = noisy(ts["force"], NOISE, seed) + baseline
    return write_csv(path, {"t [s]": ts["t"], "base [um]": (ts["base"] + shift) * 1e6, "force [nN]": force * 1e9,
                            "leg": ts["leg"]},
                     comment=f"springnet indentation ramp over {which} {RAMP}, points {points}\n1 % rms Gaussian "
                             f"noise (seed {seed}), base shifted by {shift} m, baseline {baseline} N")


def fit(which, path, free, **kw):
    model = springnet.loads(MODELS[which], filename=f"{which}.yaml")
    return springnet.fit(model, data=[{"file": str(path), "experiment": kw.pop("experiment", RAMP)}], free=free, **kw)


def z_scores(res, truth):
    return {n: (res.values[n] - truth[n]) / res.standard_errors[n] for n in truth}


def test_indentation_fit_recovers_the_sls_material(tmp_path):
    """One draw (61 samples), from the default start (the bounds' geometric means): converged, each modulus and
    the viscosity within three reported errors of the truth, the residuals at the noise, the data read at the
    ramp's own samples, and the fitted model's ramp the fitted curve."""
    path = curve_file(tmp_path / "curve.csv", "sls", 61, seed=0)
    res = record("indentation: SLS material, 1 % noise", fit("sls", path, SLS_FREE))
    assert res.converged and res.identifiable, res.text()
    z = z_scores(res, SLS_TRUE)
    assert all(abs(v) < 3 for v in z.values()), (res.values, z)
    d = res.summary["data"][0]
    noise = NOISE * np.sqrt(np.mean(clean_curve("sls", 61)["force"] ** 2))
    assert d["residual_rms"]["force"] == pytest.approx(noise, rel=0.3)
    assert "61 of the ramp's own samples" in d["engine"]
    assert res.summary["parameters"]["E_inf"]["unit"] == "Pa" and res.summary["parameters"]["eta"]["unit"] == "Pa*s"
    sim = res.model().run()
    ts = sim.timeseries
    on_grid = np.isin(ts["t"], np.linspace(0.0, ts["t"][-1], 61))
    np.testing.assert_allclose(ts["force"][on_grid], res.predictions[0]["force"], rtol=0, atol=1e-6 * noise)


@pytest.mark.slow
def test_free_contact_point_and_baseline_of_an_indentation(tmp_path):
    """The surface at base = 0.4 um on the data's axis, a 2 nN baseline: both fitted with the SLS (from the
    bounds' means), each within two of its errors, the moduli within three."""
    shift, base = 0.4e-6, 2e-9
    path = curve_file(tmp_path / "curve.csv", "sls", 61, seed=1, shift=shift, baseline=base)
    exp = {k: v for k, v in RAMP.items() if k not in ("from", "to")}          # from and to: the data's base
    res = record("indentation: SLS + contact point + baseline", fit(
        "sls", path, dict(SLS_FREE, contact_point=["-0.5 um", "0.5 um"], baseline=["-10 nN", "10 nN"]),
        experiment=exp))
    assert res.converged, res.text()
    z = z_scores(res, dict(SLS_TRUE, contact_point=shift, baseline=base))
    assert abs(z["contact_point"]) < 2 and abs(z["baseline"]) < 2, (res.values, z)
    assert all(abs(z[n]) < 3 for n in SLS_TRUE), (res.values, z)
    assert res.summary["data"][0]["from_data"] == ["from", "to"]
    assert "fitted contact point" in res.model_yaml()


def monte_carlo(tmp_path, which, truth, free, points, seeds):
    zs, est, ses = [], {n: [] for n in truth}, {n: [] for n in truth}
    for seed in seeds:
        path = curve_file(tmp_path / f"curve_{seed}.csv", which, points, seed=seed)
        res = fit(which, path, free, start=truth)
        if seed == seeds[0]:
            record(f"indentation: one Monte-Carlo draw of {which} (from the truth)", res)
        assert res.converged, res.text()
        for n, z in z_scores(res, truth).items():
            zs.append(z)
            est[n].append(res.values[n])
            ses[n].append(res.standard_errors[n])
    zs = np.abs(np.array(zs))
    print(f"\nindentation Monte Carlo ({which}, {len(seeds)} draws): fraction |z| < 2 = {np.mean(zs < 2):.3f}, "
          f"max |z| = {zs.max():.2f}; " + ", ".join(f"{n}: mean {np.mean(est[n]):.5g}, sd {np.std(est[n], ddof=1):.3g},"
                                                    f" mean se {np.mean(ses[n]):.3g}" for n in truth))
    return zs


@pytest.mark.slow
def test_sls_indentation_errors_are_honest_monte_carlo(tmp_path):
    """10 noisy draws (seeds 200-209, 61 samples), each fitted from the truth: |z| < 2 in at least 90 % of the 30
    estimates."""
    zs = monte_carlo(tmp_path, "sls", SLS_TRUE, SLS_FREE, 61, range(200, 210))
    assert np.mean(zs < 2) >= 0.9, zs


@pytest.mark.slow
def test_power_law_indentation_errors_are_honest_monte_carlo(tmp_path):
    """The power-law material, alpha free: 10 noisy draws (seeds 300-309, 61 samples), each fitted from the
    truth: |z| < 2 in at least 90 % of the 30 estimates."""
    zs = monte_carlo(tmp_path, "power_law", PL_TRUE, PL_FREE, 61, range(300, 310))
    assert np.mean(zs < 2) >= 0.9, zs


@pytest.mark.slow
def test_power_law_fit_file_end_to_end(tmp_path, capsys):
    """`springnet fit FILE` on a power-law material's force curve, alpha free: the fitted model file states
    c_alpha in Pa*s^alpha at the fitted alpha, and it loads and runs."""
    (tmp_path / "gel.yaml").write_text(POWER_LAW)
    curve_file(tmp_path / "curve.csv", "power_law", 61, seed=7)
    (tmp_path / "fit.yaml").write_text(
        "model: gel.yaml\nfit:\n  free:\n    E0: [1 kPa, 300 kPa]\n    c_alpha: [1 kPa*s^0.3, 100 kPa*s^0.3]\n"
        "    alpha: [0.05, 0.95]\n  start: {E0: 30 kPa, c_alpha: 10 kPa*s^0.3, alpha: 0.3}\n  data:\n"
        "    - file: curve.csv\n      experiment: {type: ramp, from: 1 um, to: -2 um, velocity: 10 um/s, dwell: 0.1 s,"
        " cantilever: {k: 0.5 N/m}, indenter: {shape: sphere, R: 5 um, nu: 0.5}}\n")
    out = tmp_path / "out"
    assert main(["fit", str(tmp_path / "fit.yaml"), "--out", str(out), "-q"]) == 0, capsys.readouterr()
    fitted = springnet.load(str(out / "fitted_model.yaml"))
    alpha = fitted.network.parameters["alpha"]
    assert alpha != 0.3 and abs(alpha - 0.3) < 0.1
    assert f"Pa*s^{alpha!r}" in (out / "fitted_model.yaml").read_text()
    assert np.isfinite(fitted.run().summary["max_force"])


def test_compare_frees_a_fractional_candidates_springpot():
    """--compare of an SLS-material fit against a power-law material: the candidate's E0 takes the fit file's
    modulus bounds, and its springpot's alpha and c_alpha are free too (they have no counterpart of their unit in
    the fit file), within SPRINGPOT_ALPHA and SPRINGPOT_C_SPAN of the candidate's own value."""
    from springnet.fitting.api import SPRINGPOT_ALPHA, SPRINGPOT_C_SPAN, candidate_raw
    from springnet.fitting.spec import load_fit_file
    from springnet.io.loader import load_yaml_file
    repo = Path(__file__).resolve().parents[2]
    path = repo / "examples" / "fit" / "gel_indentation.yaml"
    spec = load_fit_file(path)
    data = candidate_raw(load_yaml_file(path), spec, str(repo / "examples" / "power_law_gel.yaml"))
    free = {k: list(v) for k, v in data["fit"]["free"].items()}
    assert set(free) == {"E0", "c", "alpha", "contact_point", "baseline"}
    assert free["alpha"] == list(SPRINGPOT_ALPHA)
    assert free["c"] == pytest.approx([1e4 * SPRINGPOT_C_SPAN[0], 1e4 * SPRINGPOT_C_SPAN[1]])
    assert free["E0"] == pytest.approx([1e3, 1e5])
