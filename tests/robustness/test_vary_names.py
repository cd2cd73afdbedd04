"""Defect 2: vary over model parameters with units (SI in rows and in the model), and ambiguous names."""
from pathlib import Path

import pytest

import springnet
from helpers import run_cli
from robust_helpers import csv_header, csv_rows, one_error_line, summary_of, write_scene

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_model_parameter_with_units_is_si_everywhere(tmp_path):
    """The real engine: c given with units and bare; rows, vary and the model all hold SI floats."""
    scene = write_scene(tmp_path / "sweep.yaml", vary={"c": ["1e-6 N*s/m", "1e-5"], "setpoint": [0.5, 0.8]})
    proc = run_cli("simulate", scene, "--out", tmp_path / "out", "--workers", "1")
    assert proc.returncode == 0, proc
    s = summary_of(tmp_path / "out")
    assert s["vary"]["c"] == [1e-6, 1e-5]
    assert sorted({r["c"] for r in s["runs"]}) == [1e-6, 1e-5]
    assert [float(r["c"]) for r in csv_rows(tmp_path / "out" / "sweep.csv")] == [1e-6, 1e-6, 1e-5, 1e-5]
    assert csv_header(tmp_path / "out" / "sweep.csv")[0] == "c [N*s/m]"     # the unit of the dashpot's c
    assert s["units"]["vary.c"] == s["units"]["runs.c"] == "N*s/m"
    by_c = {(r["c"], r["setpoint_target"]): r for r in s["runs"]}
    # the override reached the model: a 10x dashpot changes the phase
    assert abs(by_c[(1e-6, 0.5)]["phase_deg"] - by_c[(1e-5, 0.5)]["phase_deg"]) > 1e-3


def test_the_model_gets_the_si_value(fake_engine):
    m = springnet.load("sls")
    m.run({"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"},
           "vary": {"c": ["2e-6 N*s/m", "3 uN*s/m"], "setpoint": [0.5]}})
    assert sorted(c[2]["c"] for c in fake_engine.calls) == pytest.approx([2e-6, 3e-6], rel=1e-12)


def test_explicit_spellings(tmp_path, fake_engine):
    scene = write_scene(tmp_path / "sweep.yaml", vary={"cantilever.k": ["3 N/m"], "parameters.k": ["9 N/m"],
                                                       "setpoint": [0.5]})
    proc = run_cli("simulate", scene, "--out", tmp_path / "out", "--workers", "1")
    assert proc.returncode == 0, proc
    (f0, k_cantilever, params, target), = fake_engine.calls
    assert k_cantilever == 3.0 and params["k"] == 9.0
    (row,) = summary_of(tmp_path / "out")["runs"]
    assert row["cantilever.k"] == 3.0 and row["parameters.k"] == 9.0
    assert list(csv_rows(tmp_path / "out" / "sweep.csv")[0])[:3] == ["cantilever.k", "parameters.k", "setpoint_target"]
    assert csv_header(tmp_path / "out" / "sweep.csv")[:3] == ["cantilever.k [N/m]", "parameters.k [N/m]",
                                                             "setpoint_target"]


@pytest.mark.parametrize("model, name, spellings", [("sls", "k", ("cantilever.k", "parameters.k")),
                                                     ("dmt_garcia", "R", ("tip.R", "parameters.R"))])
def test_ambiguous_name_is_refused(tmp_path, model, name, spellings):
    scene = write_scene(tmp_path / "sweep.yaml", model=model, vary={name: ["5 nm" if name == "R" else "3 N/m"]})
    line = one_error_line(run_cli("simulate", scene, "--out", tmp_path / "out"))
    assert "sweep.yaml:" in line and "ambiguous" in line, line
    for s in spellings:
        assert s in line, line
    assert not (tmp_path / "out").exists()


def test_static_law_parameter_unit(fake_engine):
    m = springnet.load("dmt_garcia")
    r = m.run({"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"},
               "vary": {"parameters.R": ["5 nm"], "eta": ["100 Pa*s"], "setpoint": [0.5]}})
    assert r.summary["vary"]["parameters.R"] == [pytest.approx(5e-9)] and r.summary["vary"]["eta"] == [100.0]
    with pytest.raises(springnet.SpringnetError, match=r"parameters\.R.*wrong unit"):
        m.run({"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"}, "vary": {"parameters.R": ["5 N"]}})


def test_wrong_unit_names_the_vary_line(tmp_path):
    scene = tmp_path / "sweep.yaml"
    scene.write_text("model: sls\nexperiment:\n  type: sweep\n  base: {type: tapping, z_c: 80 nm}\n"
                     "  vary:\n    setpoint: [0.5]\n    c: [1e-6 N*s/m, 1 nm]\n")
    line = one_error_line(run_cli("simulate", scene, "--out", tmp_path / "out"))
    assert f"{scene}:7:" in line and "N*s/m" in line and "'1 nm'" in line, line


def test_invalid_parameter_value_is_an_input_error(tmp_path):
    scene = write_scene(tmp_path / "sweep.yaml", vary={"c": ["-1e-6 N*s/m"], "setpoint": [0.5]})
    line = one_error_line(run_cli("simulate", scene, "--out", tmp_path / "out"))
    assert "sweep vary c" in line and "positive" in line, line


@pytest.mark.parametrize("path", [p for p in sorted(EXAMPLES.glob("*.yaml")) + sorted((EXAMPLES / "figures").glob("*.yaml"))
                                  if "type: sweep" in p.read_text()], ids=lambda p: p.stem)
def test_example_sweeps_parse(path):
    """Every name and value of the examples' vary blocks resolves (nothing is run)."""
    from springnet.experiments.sweep import Sweep
    m = springnet.load(path)
    sweep = Sweep()
    p = sweep.parse(m.spec.experiment, m.spec.experiment_file)
    for key, values in p["vary_raw"].items():
        target = sweep._target(m, key, m.spec.experiment_file, None)
        for v in values if isinstance(values, list) else [values]:
            assert isinstance(sweep._value(m, target, key, v, m.spec.experiment_file, None), float)
