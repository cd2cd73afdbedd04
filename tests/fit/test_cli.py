"""`springnet fit` as a user runs it: the example fit file, its outputs, fitted_model.yaml through
`springnet simulate`, the output folder's manifest, and --compare."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from springnet import layout
from springnet.cli import main
from springnet.io.columns import read_csv
from fit_helpers import sls_relaxation

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "fit"
TRUE = {"k_e": 7.5, "k": 7.5, "c": 5e-5}


@pytest.fixture()
def example(tmp_path):
    for name in ("sls.yaml", "relaxation.csv", "creep.csv"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    return tmp_path / "sls.yaml"


def test_fit_example_writes_its_outputs_and_fitted_model_runs(example, tmp_path, capsys):
    out = tmp_path / "out"
    with layout.watch() as found:
        assert main(["fit", str(example), "--out", str(out), "--plot", "-q"]) == 0
    assert found == {"fit_1_relaxation.png": [], "fit_2_creep.png": []}
    text = capsys.readouterr().out
    assert "sls: fit of 3 parameters to 2 data files" in text and "converged" in text
    assert f"wrote {out}" in text
    assert sorted(p.name for p in out.iterdir()) == [".springnet-run.json", "fit.json", "fit_1_relaxation.png",
                                                     "fit_2_creep.png", "fitted_model.yaml"]
    fit = json.loads((out / "fit.json").read_text())
    assert fit["converged"] and fit["identifiable"] and fit["jacobian"] == "analytic"
    assert fit["files"] == ["fitted_model.yaml", "fit_1_relaxation.png", "fit_2_creep.png", "fit.json"]
    for name, v in TRUE.items():
        p = fit["parameters"][name]
        assert p["unit"] == ("N/m" if name != "c" else "N*s/m")
        assert abs(p["value"] - v) <= 3 * p["standard_error"], (name, p)
    assert len(fit["starts"]) == 4 and fit["evaluations"]["residuals"] > 0 and fit["wall_time_s"] > 0
    assert [d["file"] for d in fit["data"]] == [str(example.parent / "relaxation.csv"), str(example.parent / "creep.csv")]
    st = fit["statistics"]
    assert st["residuals"] == 402 and st["degrees_of_freedom"] == 399
    assert st["aic"] < 0 and st["bic"] > st["aic"]
    corr = np.array(fit["correlation"]["matrix"])
    assert np.allclose(corr, corr.T) and np.allclose(np.diag(corr), 1.0)
    # fitted_model.yaml through `springnet simulate`: the fitted curve on the data's times
    sim = tmp_path / "sim"
    assert main(["simulate", str(out / "fitted_model.yaml"), "--out", str(sim), "-q"]) == 0
    table = read_csv(sim / "timeseries.csv")
    t, force = table["t"], table["force"]
    data_t = read_csv(example.parent / "relaxation.csv")["t"]          # the one reader: comments skipped
    assert np.array_equal(t, data_t)
    fitted = [fit["parameters"][n]["value"] for n in ("k_e", "k", "c")]
    assert np.allclose(force, sls_relaxation(t, *fitted), rtol=1e-9, atol=0)
    # the same inputs again reuse the folder; another fit there is refused
    assert main(["fit", str(example), "--out", str(out), "-q"]) == 0
    capsys.readouterr()
    other = example.with_name("other.yaml")
    other.write_text(example.read_text().replace("starts: 4", "starts: 2"))
    assert main(["fit", str(other), "--out", str(out), "-q"]) == 2
    assert "holds the results of another run" in capsys.readouterr().err


def test_compare_ranks_the_candidates_by_aic(example, tmp_path, capsys):
    out = tmp_path / "cmp"
    status = main(["fit", "--compare", "maxwell,kelvin_voigt,sls,wiechert", str(example), "--out", str(out), "-q"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    table = captured.out
    assert "ranked by AIC" in table and "ΔAIC" in table
    data = json.loads((out / "compare.json").read_text())
    ranking = [r["model"] for r in data["ranking"]]
    assert set(ranking) == {"maxwell", "kelvin_voigt", "sls", "wiechert"}
    assert ranking[0] == "sls" and set(ranking[2:]) == {"maxwell", "kelvin_voigt"}
    rows = {r["model"]: r for r in data["ranking"]}
    assert rows["sls"]["delta_aic"] == 0 and rows["sls"]["identifiable"]
    assert not rows["wiechert"]["identifiable"]          # one relaxation time: the second arm is not seen
    assert rows["maxwell"]["delta_aic"] > 100
    assert sum(r["akaike_weight"] for r in data["ranking"]) == pytest.approx(1.0)
    for r in data["ranking"]:
        assert (out / r["folder"] / "fit.json").is_file() and (out / r["folder"] / "fitted_model.yaml").is_file()
    for line in table.splitlines()[2:6]:
        assert line.split()[1] in ranking


def test_compare_has_its_own_default_folder(example, tmp_path, monkeypatch, capsys):
    """Issue 17.10: `springnet fit FILE` writes FILE_fit/; `springnet fit --compare ... FILE` wrote there too and
    was refused ("holds the results of another run"); it writes FILE_compare/."""
    monkeypatch.chdir(example.parent)
    assert main(["fit", "sls.yaml", "-q"]) == 0
    assert main(["fit", "--compare", "maxwell,sls", "sls.yaml", "-q"]) == 0, capsys.readouterr().err
    assert (example.parent / "sls_fit" / "fit.json").is_file()
    assert (example.parent / "sls_compare" / "compare.json").is_file()
    assert main(["fit", "sls.yaml", "-q"]) == 0                # each folder is its own run's again


def test_the_command_line_entry_point(example, tmp_path):
    """`python -m springnet fit` in a fresh process: exit 0, the summary on stdout, nothing on stderr, the
    outputs in FILE's name with _fit (not the folder `springnet simulate sls` writes)."""
    run = subprocess.run([sys.executable, "-m", "springnet", "fit", "sls.yaml"],
                         capture_output=True, text=True, timeout=300, cwd=example.parent)
    assert run.returncode == 0, run.stderr
    assert run.stderr == ""
    assert "k_e" in run.stdout and "wrote" in run.stdout
    assert (example.parent / "sls_fit" / "fit.json").is_file()


@pytest.mark.slow
def test_afm_example_as_shipped(tmp_path):
    """examples/fit/kv_afm.yaml (about a minute: tapping runs): the truth within 3 standard errors."""
    for name in ("kv_afm.yaml", "afm.csv"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    assert main(["fit", str(tmp_path / "kv_afm.yaml"), "--out", str(tmp_path / "o"), "--workers", "2", "-q"]) == 0
    fit = json.loads((tmp_path / "o" / "fit.json").read_text())
    for name, v in {"k": 7.5, "c": 1e-6}.items():
        p = fit["parameters"][name]
        assert abs(p["value"] - v) <= 3 * p["standard_error"], p


def test_a_sweep_csv_springnet_wrote_is_read_as_data(tmp_path):
    """sweep.csv's columns: setpoint_target is the vary column (setpoint and z_c are outcomes), the
    observables are fitted, the other columns ignored and listed."""
    from springnet.fitting.spec import parse_fit
    (tmp_path / "sweep.csv").write_text(
        "setpoint_target,amplitude [m],phase_deg [deg],setpoint,dissipated_energy [J],z_c [m],steady_state,error\n"
        "0.5,5e-08,35.7,0.5,2.39e-17,4.9e-08,1,\n0.7,7e-08,49.9,0.7,2.57e-17,6.9e-08,1,\n")
    raw = {"model": "kelvin_voigt",
           "fit": {"free": {"c": ["1e-7 N*s/m", "1e-5 N*s/m"]},
                   "data": [{"file": "sweep.csv", "columns": ["phase_deg", "dissipated_energy"],
                             "experiment": {"type": "sweep", "base": {"type": "tapping"}}}]}}
    spec = parse_fit(raw, str(tmp_path / "f.yaml"), tmp_path)
    e = spec.data[0]
    assert e.vary_columns == {"setpoint": "setpoint_target"}
    assert [p["setpoint"] for p in e.points] == [0.5, 0.7]
    assert e.observables == ["phase_deg", "dissipated_energy"]
    assert set(e.ignored) == {"amplitude", "setpoint", "z_c", "steady_state", "error"}
