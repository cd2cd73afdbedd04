"""Hostile and extreme fit input (issue 18): tolerances, sigmas and weights at the ends of double precision, an
over-parameterised model, huge standard errors, a FIFO as data, data columns that name conditions, custom-law
bounds, the data's grid in fitted_model.yaml, and Python warnings that must never reach the user."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import springnet
from springnet.cli import main
from fit_helpers import noisy, record, sls_creep, sls_relaxation, write_csv
from helpers import run_cli

REPO = Path(__file__).resolve().parents[2]
K = ["0.1 N/m", "100 N/m"]
C = ["1e-7 N*s/m", "1e-2 N*s/m"]
RELAX = {"type": "relaxation", "displacement": "-5 nm"}
T = np.linspace(0.0, 200e-6, 201)
F = noisy(sls_relaxation(T, 7.5, 7.5, 5e-5), 0.005, 1)
SLS_FREE = {"k_e": K, "k": K, "c": C}


def fit_sls(table, **kw):
    return springnet.fit("sls", data=[{"table": table, "experiment": RELAX, **kw.pop("entry", {})}], free=SLS_FREE,
                         **kw)


@pytest.fixture(scope="module")
def reference():
    """The SLS fit of the plain data (rms weighting, weight 1)."""
    return fit_sls({"t [s]": T, "force [N]": F})


# ---------------------------------------------------------------------------- 18.1
def test_a_tolerance_below_machine_precision_is_refused_with_its_line(tmp_path):
    write_csv(tmp_path / "r.csv", {"t [s]": T, "force [N]": F})
    (tmp_path / "f.yaml").write_text("model: sls\nfit:\n  free: {k: [0.1 N/m, 100 N/m]}\n  tolerance: 1e-20\n"
                                     "  data:\n    - {file: r.csv, experiment: {type: relaxation, displacement: -5 nm}}\n")
    r = run_cli("fit", "f.yaml", "-q", cwd=tmp_path)
    status, err, caught = r.returncode, r.stderr, r.python_warnings
    assert status == 2 and err.startswith("error: f.yaml:4: fit.tolerance = '1e-20' must be at least 1e-15"), err
    assert caught == []


# ---------------------------------------------------------------------------- 18.2, 18.11, 18.12: the residuals' scale
@pytest.mark.parametrize("what, table, entry", [
    ("weight 1e-12", {"t [s]": T, "force [N]": F}, {"weight": 1e-12}),
    ("weight 1e308", {"t [s]": T, "force [N]": F}, {"weight": 1e308}),
    ("sigma 1e-300", {"t [s]": T, "force [N]": F, "sigma [N]": np.full(T.size, 1e-300)}, {}),
    ("sigma 1e-300 nN", {"t [s]": T, "force [N]": F, "sigma [nN]": np.full(T.size, 1e-300)}, {}),
    ("sigma in SI holding nN values", {"t [s]": T, "force [N]": F, "sigma": np.full(T.size, 0.18)}, {}),
])
def test_the_estimate_does_not_depend_on_the_residuals_scale(reference, what, table, entry):
    """Issues 18.2, 18.11, 18.12: one weight or one common sigma scales every residual alike: the estimate and
    its errors are those of the plain fit (the optimizer does not stop at its start on a vanishing gradient,
    nothing overflows, no standard error is 0), and no Python warning escapes."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = record(f"sls relaxation, {what}", fit_sls(table, entry=entry))
    assert [str(w.message) for w in caught] == []
    assert res.converged and res.summary["evaluations"]["residuals"] > 3
    for name in SLS_FREE:
        assert res.values[name] == pytest.approx(reference.values[name], rel=1e-7), name
        assert res.standard_errors[name] == pytest.approx(reference.standard_errors[name], rel=1e-5), name
    ratio = res.summary["statistics"]["ssr"] / reference.summary["statistics"]["ssr"]
    scale = entry.get("weight", 1.0) if "sigma" not in str(list(table)) else None
    if scale is not None:
        assert ratio == pytest.approx(scale, rel=1e-9)          # the reported sums of squares keep their scale


def test_sigmas_far_from_the_scatter_are_said_to_be(tmp_path):
    """Issue 18.11: a plain `sigma` header is SI; values meant as nN make the reduced chi-square ~1e-17: a
    warning says so (the estimate is right, the errors are scaled by the residual variance as always)."""
    write_csv(tmp_path / "r.csv", {"t [us]": T * 1e6, "force [nN]": F * 1e9, "sigma": np.full(T.size, 0.18)})
    (tmp_path / "f.yaml").write_text("model: sls\nfit:\n  free: {k_e: [0.1 N/m, 100 N/m], k: [0.1 N/m, 100 N/m], "
                                     "c: [1e-7 N*s/m, 1e-2 N*s/m]}\n"
                                     "  data:\n    - {file: r.csv, experiment: {type: relaxation, displacement: -5 nm}}\n")
    r = run_cli("fit", "f.yaml", "-q", cwd=tmp_path)
    status, err, caught = r.returncode, r.stderr, r.python_warnings
    assert status == 0 and caught == [], (err, caught)
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: the residual variance (reduced chi-square) is ") \
        and "is each sigma in the unit of its header?" in lines[0], err
    fit = json.loads((tmp_path / "f_fit" / "fit.json").read_text())
    assert fit["parameters"]["k"]["value"] == pytest.approx(7.5, rel=0.01)


# ---------------------------------------------------------------------------- 18.3, 18.4
def test_an_over_parameterised_fit_reports_what_it_cannot_determine(tmp_path):
    """Issue 18.3: nafion with all five parameters free, fitted to an SLS's relaxation and creep: the log
    standard errors are huge; the fit reports those parameters NOT DETERMINED (or at a bound), no overflow,
    and fitted_model.yaml is written (issue 18.4: errors of 100 or more in display units are formatted)."""
    for name in ("sls.yaml", "relaxation.csv", "creep.csv"):
        (tmp_path / name).write_text((REPO / "examples" / "fit" / name).read_text())
    text = (tmp_path / "sls.yaml").read_text().replace("model: sls", "model: nafion").replace(
        "    k: [0.1 N/m, 100 N/m]\n", "    k1: [0.1 N/m, 100 N/m]\n    k2: [0.1 N/m, 100 N/m]\n").replace(
        "    c: [1e-7 N*s/m, 1e-2 N*s/m]\n", "    c1: [1e-7 N*s/m, 1e-2 N*s/m]\n    c2: [1e-7 N*s/m, 1e-2 N*s/m]\n")
    (tmp_path / "nafion.yaml").write_text(text)
    r = run_cli("fit", "nafion.yaml", "-q", cwd=tmp_path)
    status, out, err, caught = r.returncode, r.stdout, r.stderr, r.python_warnings
    assert status == 0 and caught == [], (err, caught)
    fit = json.loads((tmp_path / "nafion_fit" / "fit.json").read_text())
    assert not fit["identifiable"] and fit["parameters"]["k_e"]["identifiable"]
    assert len(fit["undetermined"]) >= 2
    for name in fit["undetermined"]:
        line = next(ln for ln in out.splitlines() if ln.strip().startswith(name + " "))
        assert "NOT DETERMINED" in line or "AT A BOUND" in line, line
    assert (tmp_path / "nafion_fit" / "fitted_model.yaml").is_file()


@pytest.mark.parametrize("value, se, unit, text", [
    (12345.0, 230.0, "", "12340 ± 230"),
    (999.0, 100.0, "", "1000 ± 100"),
    (5.0, 1e6, "N/m", "5 ± 1e+06 N/m"),
    (7.4998, 0.0012, "N/m", "7.4998 ± 0.0012 N/m"),
])
def test_an_error_of_100_or_more_in_display_units_is_formatted(value, se, unit, text):
    """Issue 18.4: 'Format specifier missing precision' for decimals < 0."""
    from springnet.fitting.report import with_error
    assert with_error(value, se, unit) == text


def test_a_failing_candidate_of_compare_is_reported_and_the_others_kept(tmp_path):
    """Issue 18.3: a candidate whose fit fails (here: 7 free parameters for 6 data points) is ranked last as
    failed with its error; the other candidates' results are written; exit 1 (not every fit converged)."""
    t = np.linspace(0, 100e-6, 6)
    write_csv(tmp_path / "r.csv", {"t [s]": t, "force [N]": sls_relaxation(t, 7.5, 7.5, 5e-5)})
    (tmp_path / "f.yaml").write_text("model: sls\nfit:\n  free: {k_e: [0.1 N/m, 100 N/m], k: [0.1 N/m, 100 N/m], "
                                     "c: [1e-7 N*s/m, 1e-2 N*s/m]}\n"
                                     "  data:\n    - {file: r.csv, experiment: {type: relaxation, displacement: -5 nm}}\n")
    r = run_cli("fit", "--compare", "generalized_maxwell,sls", "f.yaml", "-q", cwd=tmp_path)
    status, out, err, caught = r.returncode, r.stdout, r.stderr, r.python_warnings
    assert status == 1 and caught == [], (out, err)
    data = json.loads((tmp_path / "f_compare" / "compare.json").read_text())
    rows = {r["model"]: r for r in data["ranking"]}
    assert data["best"] == "sls" and rows["sls"]["rank"] == 1 and not rows["sls"]["failed"]
    gm = rows["generalized_maxwell"]
    assert gm["failed"] and "6 residuals for 7 free parameters" in gm["error"] and gm["rank"] == 2
    assert (tmp_path / "f_compare" / "sls" / "fit.json").is_file()
    assert "FAILED: " in out and "warning: generalized_maxwell: the fit failed: " in err


# ---------------------------------------------------------------------------- 18.7
def test_a_fifo_as_data_file_is_refused_at_once(tmp_path):
    """Issue 18.7: reading a FIFO blocks until a writer comes; the data file is refused before it is read."""
    os.mkfifo(tmp_path / "r.csv")
    (tmp_path / "f.yaml").write_text("model: sls\nfit:\n  free: {k: [0.1 N/m, 100 N/m]}\n"
                                     "  data:\n    - {file: r.csv, experiment: {type: relaxation, displacement: -5 nm}}\n")
    try:
        run = subprocess.run([sys.executable, "-m", "springnet", "fit", "f.yaml", "-q"], cwd=tmp_path,
                             capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        pytest.fail("springnet fit blocked on a FIFO")
    assert run.returncode == 2 and run.stderr.startswith("error: r.csv: is not a regular file"), run.stderr


# ---------------------------------------------------------------------------- 18.13
AFM = ("model: kelvin_voigt\nfit:\n  free: {c: [1e-7 N*s/m, 1e-5 N*s/m]}\n  data:\n    - file: afm.csv\n"
       "      experiment: {type: sweep, base: {type: tapping, cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450], "
       "free_amplitude: [100 nm, 2 nm]}}VARY}\n")


def _afm_spec(tmp_path, header, vary=""):
    from springnet.fitting.spec import parse_fit
    rows = "\n".join(",".join(c) for c in (["0.5", "1e-17", "75 000", "2e-9"], ["0.7", "2e-17", "76000", "3e-9"]))
    (tmp_path / "afm.csv").write_text(header + "\n" + rows.replace("75 000", "75000") + "\n")
    from springnet.io.loader import load_yaml_text
    text = AFM.replace("VARY", vary)
    return parse_fit(load_yaml_text(text, str(tmp_path / "f.yaml")), str(tmp_path / "f.yaml"), tmp_path)


def test_every_sweep_vary_name_is_a_data_column(tmp_path):
    """Issue 18.13: drive_frequency and free_amplitude_2 columns are conditions per row (as every vary name of
    a sweep is), not ignored."""
    spec = _afm_spec(tmp_path, "setpoint,dissipated_energy [J],drive_frequency [Hz],free_amplitude_2 [m]")
    e = spec.data[0]
    assert set(e.vary_columns) == {"setpoint", "drive_frequency", "free_amplitude_2"}
    assert [p["drive_frequency"] for p in e.points] == [75e3, 76e3]
    assert [p["free_amplitude_2"] for p in e.points] == [2e-9, 3e-9]
    assert e.warnings == []


def test_a_condition_column_left_out_or_unknown_is_a_warning(tmp_path):
    """Issue 18.13: a vary-name column that vary: leaves out, or a column springnet does not know (a misspelt
    condition), is a warning in fit.json and on stderr, not silence."""
    spec = _afm_spec(tmp_path, "setpoint,dissipated_energy [J],drive_frequency [Hz],drive_freq [Hz]",
                     ", vary: [setpoint]")
    warned = spec.data[0].warnings
    assert any("column 'drive_frequency' names a condition" in w and "vary: leaves it out" in w for w in warned), warned
    assert any("column 'drive_freq' is not used" in w and "did you mean 'drive_frequency'?" in w for w in warned), warned


# ---------------------------------------------------------------------------- 18.14
def test_bounds_of_custom_law_parameters_are_checked_against_their_inferred_units(tmp_path):
    """Issue 18.14: k and k3 of a custom law k*e + k3*e**3 are N/m and N/m^3 (the dimension check's units):
    bounds in nm or s are refused with the line; right ones run and fit.json states the units."""
    (tmp_path / "cubic.yaml").write_text("name: cubic\nparameters: {k: 5, k3: 2e17, c: 1e-5 N*s/m}\nelements:\n"
                                         "  - {type: custom, between: [surface, ground], force: \"k*e + k3*e**3\"}\n"
                                         "  - {type: dashpot, between: [surface, ground], c: c}\n")
    t = np.linspace(0, 30e-6, 31)
    write_csv(tmp_path / "c.csv", {"t [s]": t, "surface [m]": sls_creep(t, 5.0, 1e-3, 1e-5)})
    fit = "model: cubic.yaml\nfit:\n  free: {FREE}\n  data:\n    - {file: c.csv, experiment: {type: creep, force: -35 nN}}\n"
    (tmp_path / "bad.yaml").write_text(fit.replace("FREE", "k: [1 nm, 20 nm], k3: [1e16 s, 1e18 s]"))
    r = run_cli("fit", "bad.yaml", "-q", cwd=tmp_path)
    status, err = r.returncode, r.stderr
    assert status == 2 and err.startswith("error: bad.yaml:3: fit.free k: ") and "expected N/m" in err, err
    (tmp_path / "bad3.yaml").write_text(fit.replace("FREE", "k: [1 N/m, 20 N/m], k3: [1e16 s, 1e18 s]"))
    r = run_cli("fit", "bad3.yaml", "-q", cwd=tmp_path)
    status, err = r.returncode, r.stderr
    assert status == 2 and "fit.free k3: " in err and "expected N/m^3" in err, err
    from springnet.fitting.spec import load_fit_file
    (tmp_path / "good.yaml").write_text(fit.replace("FREE", "k: [1 N/m, 20 N/m], k3: [1e16 N/m^3, 1e18 N/m^3]"))
    assert {f.name: f.unit for f in load_fit_file(tmp_path / "good.yaml").free} == {"k": "N/m", "k3": "N/m^3"}


# ---------------------------------------------------------------------------- 18.18
def test_fitted_model_reproduces_the_datas_own_grid(tmp_path):
    """Issue 18.18: fitted_model.yaml lists the data's times (12000 non-uniform ones, not a uniform points: N)
    and a spectrum's frequencies (1, 12, 23 kHz, not a log grid): springnet simulate runs on them."""
    t = np.unique(np.concatenate([np.linspace(0, 10e-6, 10000), np.geomspace(1e-5, 2e-4, 2001)]))
    res = springnet.fit("sls", data=[{"table": {"t [s]": t, "force [N]": sls_relaxation(t, 7.5, 7.5, 5e-5)},
                                      "experiment": RELAX}], free={"k": K}, parameters={"c": "5e-5 N*s/m"})
    res.save(tmp_path / "rel")
    assert main(["simulate", str(tmp_path / "rel" / "fitted_model.yaml"), "--out", str(tmp_path / "rs"), "-q"]) == 0
    assert np.array_equal(springnet.read_csv(tmp_path / "rs" / "timeseries.csv")["t"], t)
    f = np.array([1e3, 12e3, 23e3])
    res = springnet.fit("kelvin_voigt", data=[{"table": {"frequency [Hz]": f, "storage [N/m]": [7.5] * 3,
                                                         "loss [N/m]": 2 * np.pi * f * 1e-6},
                                               "experiment": {"type": "dynamic"}}], free={"k": K, "c": C})
    res.save(tmp_path / "dyn")
    assert main(["simulate", str(tmp_path / "dyn" / "fitted_model.yaml"), "--out", str(tmp_path / "ds"), "-q"]) == 0
    assert np.array_equal(springnet.read_csv(tmp_path / "ds" / "spectrum.csv")["frequency"], f)


# ---------------------------------------------------------------------------- 18: messages
def test_a_column_beyond_double_precision_is_one_error_and_no_python_warning(tmp_path):
    """Issue 18 (messages): `force [GN]` holding 1e308 is beyond double precision in SI: one error line with
    the data file's line, and no numpy RuntimeWarning with its source line."""
    (tmp_path / "r.csv").write_text("t [us],force [GN]\n0,1e308\n1,2\n2,3\n")
    (tmp_path / "f.yaml").write_text("model: sls\nfit:\n  free: {k: [0.1 N/m, 100 N/m]}\n"
                                     "  data:\n    - {file: r.csv, experiment: {type: relaxation, displacement: -5 nm}}\n")
    r = run_cli("fit", "f.yaml", "-q", cwd=tmp_path)
    status, err, caught = r.returncode, r.stderr, r.python_warnings
    assert status == 2 and err.startswith("error: r.csv:2: column 'force': 1e308 [GN] is beyond double precision"), err
    assert caught == [] and len(err.splitlines()) == 1


def test_data_that_end_at_the_step_blame_the_data_not_duration(tmp_path):
    """Issue 18 (messages): one row at t = 0 (duration defaults to the data's last time): the message names the
    data file and its row, not a `duration` the user never wrote."""
    (tmp_path / "r.csv").write_text("# one row\nt [us],force [nN]\n0,75\n")
    (tmp_path / "f.yaml").write_text("model: sls\nfit:\n  free: {k: [0.1 N/m, 100 N/m]}\n"
                                     "  data:\n    - {file: r.csv, experiment: {type: relaxation, displacement: -5 nm}}\n")
    r = run_cli("fit", "f.yaml", "-q", cwd=tmp_path)
    status, err = r.returncode, r.stderr
    assert status == 2 and err.startswith("error: r.csv:3: the data end at t = 0 s, not after the step"), err
    assert "duration =" not in err
