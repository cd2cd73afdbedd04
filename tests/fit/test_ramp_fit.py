"""Fitting force curves (docs/fitting.md, "Force curves"): ramp data made by springnet's own ramp on a known
SLS (k_e = k = 7.5 N/m, c = 50 uN*s/m) with 1 % Gaussian noise (seeded), fitted back; a free contact point
and baseline; fitted_model.yaml; --compare; bad ramp fit files."""
from __future__ import annotations

import functools
import json

import numpy as np
import pytest

import springnet
from springnet.cli import main
from springnet.io.columns import read_csv
from fit_helpers import noisy, record, write_csv

TRUE = {"k_e": 7.5, "k": 7.5, "c": 5e-5}
FREE = {"k_e": ["0.5 N/m", "50 N/m"], "k": ["0.5 N/m", "50 N/m"], "c": ["1e-6 N*s/m", "1e-3 N*s/m"]}
# a coarse, fast ramp: the base from 5 nm to -10 nm and back at 1 mm/s (the 15 nm take 15 us, about twice
# the arm's relaxation time c/k = 6.7 us: the curve depends on c), the default 4 N/m lever and tip
RAMP = {"type": "ramp", "from": "5 nm", "to": "-10 nm", "velocity": "1 mm/s"}
NOISE = 0.01


# without attraction: no snap-in and no pull-off. A jump makes the sum of squares a step function of the
# parameters for a row between the model's jump and the data's (its residual the jump's size), which a
# contact point, that moves the jumps, meets at once (docs/fitting.md, "Force curves")
NO_ATTRACTION = {"hamaker": 0}


@functools.lru_cache(maxsize=None)
def clean_curve(points, attraction=True):
    """springnet's ramp over the SLS (its preset values, TRUE): its timeseries (t, base, force, leg, event)."""
    model = springnet.load("sls")
    r = model.ramp(RAMP["from"], RAMP["to"], velocity=RAMP["velocity"], points=points,
                   tip=None if attraction else NO_ATTRACTION)
    ts = r.timeseries
    return {k: np.array(ts[k]) for k in ("t", "base", "force", "leg", "event")}


def ramp_file(path, points=61, seed=0, shift=0.0, baseline=0.0, columns=("t", "base", "force", "leg", "event"),
              attraction=True):
    """A data file as a user would have it: springnet's ramp, 1 % noise (of the curve's rms), the base axis
    shifted by ``shift`` (the surface at base = shift) and a force offset ``baseline``."""
    ts = clean_curve(points, attraction)
    force = noisy(ts["force"], NOISE, seed) + baseline
    cols = {"t [us]": ts["t"] * 1e6, "base [nm]": (ts["base"] + shift) * 1e9, "force [nN]": force * 1e9,
            "leg": ts["leg"], "event": ts["event"]}
    chosen = {k: v for k, v in cols.items() if k.split(" ")[0] in columns}
    if "event" not in columns:                       # a measured curve has no rows at the model's jumps
        keep = ts["event"] == 0
        chosen = {k: v[keep] for k, v in chosen.items()}
    return write_csv(path, chosen, comment=f"springnet ramp over sls (k_e = 7.5 N/m, k = 7.5 N/m, c = 5e-5 N*s/m), "
                                           f"{RAMP}, points {points}\n1 % rms Gaussian noise (seed {seed}), base "
                                           f"shifted by {shift} m, baseline {baseline} N")


def z_scores(res, truth):
    return {n: (res.values[n] - truth[n]) / res.standard_errors[n] for n in truth}


def test_force_curve_fit_recovers_the_sls(tmp_path):
    """One draw, from the default start (the bounds' geometric means): converged, every parameter within three
    reported errors of the truth, the residuals at the noise, the data read at the ramp's own samples."""
    path = ramp_file(tmp_path / "ramp.csv", seed=0)
    res = record("ramp: SLS force curve, 1 % noise", springnet.fit("sls", data=[{"file": str(path),
                                                                                 "experiment": RAMP}], free=FREE))
    assert res.converged and res.identifiable
    z = z_scores(res, TRUE)
    assert all(abs(v) < 3 for v in z.values()), (res.values, z)
    d = res.summary["data"][0]
    noise = NOISE * np.sqrt(np.mean(clean_curve(61)["force"] ** 2))
    assert d["residual_rms"]["force"] == pytest.approx(noise, rel=0.25)
    assert "61 of the ramp's own samples" in d["engine"]
    assert d["interpolation_error_estimate"] == 0.0
    assert d["left_out_rows"] and "contact or release" in d["left_out_rows"][0]
    assert d["points"] == 61
    # fitted_model.yaml runs the ramp at the fitted values: the fitted curve
    fitted = res.model()
    sim = fitted.run()
    ts = sim.timeseries
    keep = ts["event"] == 0
    np.testing.assert_allclose(ts["force"][keep], res.predictions[0]["force"], rtol=0, atol=1e-6 * noise)


def test_interpolated_times_are_said_and_estimated(tmp_path):
    """Data off the ramp's sample grid (every other row dropped after the first): read by interpolation,
    said in the engine, with the reading's error estimate below the noise (its largest, at the base's turn)."""
    ts = clean_curve(61)
    keep = (ts["event"] == 0)
    idx = np.flatnonzero(keep)
    idx = np.concatenate([idx[:1], idx[1:][::2] + 0])
    t = ts["t"][idx] * (1 + 1e-7)                       # off the grid
    t[0] = 0.0
    f = noisy(ts["force"], NOISE, 5)[idx]
    path = write_csv(tmp_path / "ramp.csv", {"t [s]": t, "force [N]": f}, comment="springnet ramp, times off grid")
    res = springnet.fit("sls", data=[{"file": str(path), "experiment": RAMP}], free={"c": FREE["c"]},
                        start={"c": 5e-5})
    d = res.summary["data"][0]
    assert "linear interpolation" in d["engine"] and d["read_at"].startswith("linear interpolation")
    noise = NOISE * np.sqrt(np.mean(ts["force"] ** 2))
    assert 0 < d["interpolation_error_estimate"] < 0.5 * noise
    assert abs(res.values["c"] - 5e-5) < 3 * res.standard_errors["c"]


def test_free_contact_point_and_baseline_alone(tmp_path):
    """The network known, only the contact point (surface at base = -0.8 nm) and a -0.2 nN baseline free
    (from 0): both recovered within two of their errors, in linear coordinates, reported as parameters."""
    shift, base = -0.8e-9, -0.2e-9
    path = ramp_file(tmp_path / "ramp.csv", points=41, seed=3, shift=shift, baseline=base, attraction=False)
    res = record("ramp: contact point and baseline alone", springnet.fit(
        "sls", data=[{"file": str(path), "experiment": {"type": "ramp", "velocity": "1 mm/s", "tip": NO_ATTRACTION}}],
        free={"contact_point": ["-3 nm", "3 nm"], "baseline": ["-1 nN", "1 nN"]}))
    assert res.converged and res.identifiable, res.text()
    z = z_scores(res, {"contact_point": shift, "baseline": base})
    assert all(abs(v) < 2 for v in z.values()), (res.values, z)
    assert res.summary["optimizer"]["coordinates"] == {"contact_point": "linear", "baseline": "linear"}
    assert res.summary["data"][0]["from_data"] == ["from", "to"]
    assert set(res.summary["fixed_parameters"]) == set(TRUE)


@pytest.mark.slow
def test_free_contact_point_and_baseline_are_recovered(tmp_path):
    """Base-position data (no t column; a leg column) whose surface lies at base = 1.2 nm, with a 0.3 nN
    baseline: contact_point and baseline are fitted with the network (from the network's true values, the
    contact point and baseline from 0), each within two of its errors."""
    shift, base = 1.2e-9, 0.3e-9
    path = ramp_file(tmp_path / "ramp.csv", seed=1, shift=shift, baseline=base, columns=("base", "force", "leg"),
                     attraction=False)
    assert "t" not in read_csv(path)
    res = record("ramp: SLS + contact point + baseline", springnet.fit(
        "sls", data=[{"file": str(path), "experiment": {"type": "ramp", "velocity": "1 mm/s",
                                                        "tip": NO_ATTRACTION}}],
        free=dict(FREE, contact_point=["-3 nm", "3 nm"], baseline=["-1 nN", "1 nN"]), start=TRUE))
    assert res.converged
    z = z_scores(res, dict(TRUE, contact_point=shift, baseline=base))
    assert abs(z["contact_point"]) < 2 and abs(z["baseline"]) < 2, (res.values, z)
    assert all(abs(z[n]) < 3 for n in TRUE), (res.values, z)
    p = res.summary["parameters"]
    assert p["contact_point"]["unit"] == "m" and p["baseline"]["unit"] == "N"
    assert p["contact_point"]["log_scale"] is False and p["contact_point"]["status"] == "determined"
    assert "contact_point" in res.text() and "baseline" in res.text()
    assert res.summary["data"][0]["from_data"] == ["from", "to"]
    # the fitted model is in the model's frame: from and to less the contact point, the baseline said
    text = res.model_yaml()
    assert "fitted contact point" in text and "fitted baseline" in text
    assert "contact_point" not in text.split("parameters:")[1].split("elements:")[0]


@pytest.mark.slow
def test_compare_ranks_networks_on_a_force_curve(tmp_path, capsys):
    """`springnet fit --compare sls,kelvin_voigt` on the SLS's force curve: SLS first by AIC, the contact point
    freed in both candidates."""
    ramp_file(tmp_path / "ramp.csv", points=41, seed=2, attraction=False)
    fit = tmp_path / "ramp_fit.yaml"
    fit.write_text("model: sls\nfit:\n  free:\n    k_e: [0.5 N/m, 50 N/m]\n    k: [0.5 N/m, 50 N/m]\n"
                   "    c: [1e-6 N*s/m, 1e-3 N*s/m]\n    contact_point: [-2 nm, 2 nm]\n  data:\n"
                   "    - {file: ramp.csv, experiment: {type: ramp, from: 5 nm, to: -10 nm, velocity: 1 mm/s, "
                   "tip: {hamaker: 0}}}\n")
    out = tmp_path / "cmp"
    status = main(["fit", "--compare", "sls,kelvin_voigt", str(fit), "--out", str(out), "-q"])
    assert status == 0, capsys.readouterr()
    cmp = json.loads((out / "compare.json").read_text())
    assert cmp["best"] == "sls"
    ranking = {r["model"]: r for r in cmp["ranking"]}
    assert ranking["kelvin_voigt"]["delta_aic"] > 10
    assert set(ranking["kelvin_voigt"]["values"]) == {"k", "c", "contact_point"}
    assert "contact_point" in ranking["sls"]["values"]


@pytest.mark.slow
def test_force_curve_errors_are_honest_monte_carlo(tmp_path):
    """16 noisy draws of the same curve (seeds 100-115), each fitted from the truth: |z| < 2 in at least 90 %
    of the 48 estimates, and per parameter the mean reported error within a factor 1.6 of the spread of the
    estimates."""
    est = {n: [] for n in TRUE}
    ses = {n: [] for n in TRUE}
    zs = []
    for seed in range(100, 116):
        path = ramp_file(tmp_path / f"ramp_{seed}.csv", points=41, seed=seed)
        res = springnet.fit("sls", data=[{"file": str(path), "experiment": RAMP}], free=FREE, start=TRUE)
        if seed == 100:
            record("ramp: one Monte-Carlo draw (from the truth)", res)
        assert res.converged
        for n, z in z_scores(res, TRUE).items():
            zs.append(z)
            est[n].append(res.values[n])
            ses[n].append(res.standard_errors[n])
    zs = np.abs(np.array(zs))
    print(f"\nramp Monte Carlo: fraction |z| < 2 = {np.mean(zs < 2):.3f}, max |z| = {zs.max():.2f}; "
          + ", ".join(f"{n}: mean {np.mean(est[n]):.5g}, sd {np.std(est[n], ddof=1):.3g}, mean se {np.mean(ses[n]):.3g}"
                      for n in TRUE))
    assert np.mean(zs < 2) >= 0.9, zs
    for n in TRUE:
        ratio = np.mean(ses[n]) / np.std(est[n], ddof=1)
        assert 1 / 1.6 < ratio < 1.6, (n, ratio)


# ---------------------------------------------------------------------------- bad ramp fit files
GOOD_FREE = "  free: {k: [0.5 N/m, 50 N/m]}\n"
RAMP_DATA = "    - {file: ramp.csv, experiment: {type: ramp, from: 5 nm, to: -10 nm, velocity: 1 mm/s}}\n"


def fit_text(free=GOOD_FREE, data=RAMP_DATA):
    return "model: sls\nfit:\n" + free + "  data:\n" + data


BAD = [
    pytest.param(fit_text(free="  free:\n    k: [0.5 N/m, 50 N/m]\n    contact_pt: [-1 nm, 1 nm]\n"), None, 5,
                 ("fit.free contact_pt", "'contact_pt' is not a parameter of model 'sls'",
                  "did you mean 'contact_point'?"), id="unknown free key"),
    pytest.param(fit_text(free="  free:\n    k: [0.5 N/m, 50 N/m]\n    contact_point: [2 nm, -2 nm]\n"), None, 5,
                 ("fit.free contact_point", "lower bound 2 nm must be below the upper bound -2 nm"),
                 id="contact point bounds reversed"),
    pytest.param(fit_text(free="  free:\n    k: [0.5 N/m, 50 N/m]\n    baseline: [1 nm, 2 nm]\n"), None, 5,
                 ("fit.free baseline", "wrong unit: expected N"), id="baseline in metres"),
    pytest.param(fit_text(free="  free:\n    k: [50 N/m, 0.5 N/m]\n"), None, 4,
                 ("fit.free k", "must be below the upper bound"), id="bounds reversed"),
    pytest.param(fit_text(), "t [us],base [nm],forse [nN]\n0,5,0\n1,4,0.1\n", 1,
                 ("none of the observables of a ramp experiment (force) is a column",), id="no force column"),
    pytest.param(fit_text(), "force [nN]\n0\n0.1\n", 1, ("needs a t column (s) or a base column",),
                 id="neither t nor base"),
    pytest.param(fit_text(data="    - {file: ramp.csv, experiment: {type: ramp, velocity: 1 mm/s}}\n"),
                 "t [us],force [nN]\n0,0\n1,0.1\n", 5, ("missing key 'from'", "no base column"),
                 id="from missing without a base column"),
    pytest.param(fit_text(data="    - {file: ramp.csv, experiment: {type: ramp, from: 5 nm, to: -10 nm, "
                               "velocity: 1 um/s}}\n"),
                 "t [us],base [nm],force [nN]\n0,5,0\n1,4,0.1\n", 3,
                 ("the data's base at t = 1e-06 s is 4e-09 m", "disagree beyond"), id="base off the schedule"),
    pytest.param(fit_text(), "base [nm],force [nN],leg\n5,0,0\n-10,5,1\n", 3, ("a dwell row", "give a t column"),
                 id="dwell rows without times"),
    pytest.param(fit_text(), "t [us],force [nN]\n0,0\n40,0.1\n", 3, ("lies after the end of the ramp",),
                 id="data after the ramp"),
    pytest.param("model: sls\nfit:\n  free: {k: [0.5 N/m, 50 N/m], contact_point: [-1 nm, 1 nm]}\n  data:\n"
                 "    - {file: relax.csv, experiment: {type: relaxation, displacement: -5 nm}}\n", None, 3,
                 ("fit.free contact_point", "needs ramp data"), id="contact point without ramp data"),
    pytest.param(fit_text(data="    - {file: ramp.csv, experiment: {type: ramp, from: 5 nm, to: -10 nm, "
                               "velocity: 1 mm/s, dwel: 1 us}}\n"), None, 5, ("unknown key 'dwel'",),
                 id="unknown ramp key"),
]


@pytest.mark.parametrize("text, data, line, substrings", BAD)
def test_bad_ramp_fit_file_gives_one_clear_error(tmp_path, capsys, text, data, line, substrings):
    if data is None:
        ramp_file(tmp_path / "ramp.csv", points=41)
    else:
        (tmp_path / "ramp.csv").write_text(data)
    t = np.linspace(0, 100e-6, 21)
    write_csv(tmp_path / "relax.csv", {"t [us]": t * 1e6, "force [nN]": 75 - 30 * (1 - np.exp(-t / 1e-5))})
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    status = main(["fit", str(path), "--out", str(tmp_path / "out"), "-q"])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2, err
    assert len(err) == 1, err
    msg = err[0]
    assert msg.startswith("error: ") and "Traceback" not in msg
    where = path if data is None or "ramp.csv" not in msg else tmp_path / "ramp.csv"
    assert f"{where}:{line}:" in msg, msg
    for s in substrings:
        assert s in msg, msg
    assert not (tmp_path / "out" / "fit.json").exists()
