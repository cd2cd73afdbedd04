"""Bad fit files and bad data files: one clear line each (file:line, the key, the problem), exit status 2,
no traceback, nothing written."""
from __future__ import annotations

import numpy as np
import pytest

from springnet.cli import main
from fit_helpers import sls_relaxation, write_csv

GOOD_DATA = "    - {file: relax.csv, experiment: {type: relaxation, displacement: -5 nm}}\n"
FREE = "  free: {k_e: [0.1 N/m, 100 N/m], k: [0.1 N/m, 100 N/m], c: [1e-7 N*s/m, 1e-2 N*s/m]}\n"


def fit_file(free=FREE, data=GOOD_DATA, extra="", top="model: sls\n"):
    return top + "fit:\n" + free + extra + "  data:\n" + data


def case(id, text, line, *substrings, files=None):
    return pytest.param(text, line, substrings, files or {}, id=id)


T = np.linspace(0, 100e-6, 21)
RELAX = {"t [us]": T * 1e6, "force [nN]": sls_relaxation(T, 7.5, 7.5, 5e-5) * 1e9}

CASES = [
    case("unknown top key", "model: sls\nfitt: {}\n", 2, "unknown key 'fitt'", "did you mean 'fit'?"),
    case("no fit block", "model: sls\n", 1, "missing key 'fit'"),
    case("unknown model", fit_file(top="model: slss\n"), 1, "unknown model 'slss'", "did you mean 'sls'?"),
    case("unknown fit key", fit_file(extra="  startz: 3\n"), 4, "unknown key 'startz'", "did you mean 'start'"),
    case("free not a model parameter", fit_file(free="  free: {ke: [0.1 N/m, 100 N/m]}\n"), 3,
         "'ke' is not a parameter of model 'sls'", "did you mean 'k_e'?"),
    case("bounds not a list", fit_file(free="  free:\n    k: 7.5 N/m\n"), 4, "fit.free k", "bounds must be a list"),
    case("bounds wrong unit", fit_file(free="  free:\n    k: [0.1 nm, 100 nm]\n"), 4, "fit.free k",
         "has the wrong unit: expected N/m"),
    case("bounds reversed", fit_file(free="  free:\n    k: [100 N/m, 0.1 N/m]\n"), 4,
         "lower bound 100 N/m must be below the upper bound 100 mN/m"),
    case("bound not a valid value", fit_file(free="  free:\n    c: [0 N*s/m, 1e-2 N*s/m]\n"), 4,
         "the lower bound 0 N*s/m is not a valid value", "must be positive"),
    case("start outside bounds", fit_file(extra="  start: {k: 500 N/m}\n"), 4, "fit.start",
         "lies outside its bounds"),
    case("start of a fixed parameter", fit_file(free="  free: {k: [0.1 N/m, 100 N/m]}\n",
                                                extra="  start: {c: 1e-5}\n"), 4,
         "'c' is not a free parameter"),
    case("starts too many", fit_file(extra="  starts: 1000\n"), 4, "fit.starts", "at most 64"),
    case("starts not whole", fit_file(extra="  starts: 2.5\n"), 4, "fit.starts", "whole number"),
    case("tolerance below machine precision", fit_file(extra="  tolerance: 1e-20\n"), 4, "fit.tolerance",
         "at least 1e-15"),
    case("jacobian unknown", fit_file(extra="  jacobian: numerical\n"), 4, "fit.jacobian",
         "auto, analytic or finite_differences"),
    case("analytic for a nonlinear model", "model: snls\nfit:\n  free: {k: [1 N/m, 10 N/m]}\n"
         "  jacobian: analytic\n  data:\n" + GOOD_DATA, None, "analytic needs a linear spring-dashpot network"),
    case("data not a list", fit_file(data="    relax.csv\n"), 4, "fit.data: must be a non-empty list"),
    case("data entry no file", fit_file(data="    - {experiment: {type: relaxation, displacement: -5 nm}}\n"), 5,
         "fit.data[1]", "missing key 'file'"),
    case("data entry unknown key", fit_file(data="    - {file: relax.csv, wieght: 2, experiment: {type: creep, "
                                                 "force: -35 nN}}\n"), 5, "unknown key 'wieght'",
         "did you mean 'weight'?"),
    case("no such data file", fit_file(data="    - {file: nothere.csv, experiment: {type: relaxation, "
                                            "displacement: -5 nm}}\n"), None, "nothere.csv", "no such data file"),
    case("data file is a folder", fit_file(data="    - {file: sub, experiment: {type: relaxation, "
                                                "displacement: -5 nm}}\n"), None, "is a directory",
         files={"sub/x": ""}),
    case("tapping is not a fit experiment", fit_file(data="    - {file: relax.csv, experiment: {type: tapping, "
                                                            "z_c: 80 nm}}\n"), 5,
         "must be relaxation, creep, dynamic, ramp or sweep", "a sweep with one row"),
    case("times from the data", fit_file(data="    - {file: relax.csv, experiment: {type: relaxation, "
                                              "displacement: -5 nm, times: [0, 1 us]}}\n"), 5,
         "times: the data file's t column gives the model's grid"),
    case("experiment key wrong unit", fit_file(data="    - {file: relax.csv, experiment: {type: relaxation, "
                                                    "displacement: -5 nN}}\n"), 5, "displacement",
         "wrong unit: expected m"),
    case("duration shorter than the data", fit_file(data="    - {file: relax.csv, experiment: {type: relaxation, "
                                                         "displacement: -5 nm, duration: 10 us}}\n"), 5,
         "duration = 1e-05 s is shorter than the data"),
    case("weight negative", fit_file(data="    - {file: relax.csv, weight: -1, experiment: {type: relaxation, "
                                          "displacement: -5 nm}}\n"), 5, "weight = -1 must be positive"),
    case("columns not an observable", fit_file(data="    - {file: relax.csv, columns: [surface], experiment: "
                                                    "{type: relaxation, displacement: -5 nm}}\n"), 5,
         "'surface' is not an observable of a relaxation experiment"),
    case("fewer residuals than parameters", fit_file(data="    - {file: two.csv, experiment: {type: relaxation, "
                                                          "displacement: -5 nm}}\n"), None,
         "2 residuals for 3 free parameters", files={"two.csv": "t,force\n0,7.5e-8\n1e-5,4e-8\n"}),
    case("sweep without vary columns", "model: kelvin_voigt\nfit:\n  free: {c: [1e-7 N*s/m, 1e-5 N*s/m]}\n"
         "  data:\n    - {file: afm.csv, experiment: {type: sweep, base: {type: tapping}}}\n", None,
         "afm.csv:1: no vary column", files={"afm.csv": "phase_deg,dissipated_energy\n40,1e-17\n50,2e-17\n"}),
]

DATA_CASES = [
    # data file text, line of the error in the data file, substrings
    pytest.param("t [us],force [nN],force\n0,1,2\n", 1, ("column 'force' appears twice",), id="duplicate column"),
    pytest.param("t [us],force [nN]\n0,75\n1,abc\n", 3, ("column 'force'", "'abc' is not a number"), id="not a number"),
    pytest.param("t [us],force [nN]\n0,75\n1,70,3\n", 3, ("this row has 3 values but the header names 2",),
                 id="ragged row"),
    pytest.param("t [us],force [nm]\n0,75\n1,70\n", 1, ("the unit [nm] of column 'force'", "wrong unit: expected N"),
                 id="wrong unit in the header"),
    pytest.param("t [us],force [nN]\n-1,75\n1,70\n", 2, ("t = -1e-06 s is negative",), id="negative time"),
    pytest.param("t [us],forse [nN]\n0,75\n1,70\n", 1, ("none of the observables of a relaxation experiment",),
                 id="no observable"),
    pytest.param("time,force\n0,75\n1,70\n", 1, ("no column 't'",), id="no time column"),
    pytest.param("t [us],force [nN],sigma\n0,75,0.1\n1,70,0\n", 3, ("sigma = 0 must be positive",), id="sigma zero"),
    pytest.param("t [us],force [nN]\n0,inf\n1,70\n", 2, ("'inf' is not a finite number",), id="infinite value"),
    pytest.param("t [us],force [nN]\n0,75\n1,7_5\n", 3, ("column 'force'", "'7_5' is not a number"),
                 id="underscore in a number"),
    pytest.param("t [us],force [nN]\n0,75\n1,\n", 3, ("column 'force'", "an empty cell"), id="empty cell"),
    pytest.param("# only a comment\n", None, ("the data file is empty",), id="empty"),
    pytest.param("t [us],force [nN]\n", 1, ("a header but no rows",), id="no rows"),
    pytest.param("t [us],force [nN]\n0,0\n1,0\n", 1, ("column 'force' is zero throughout", "sigma_force"),
                 id="all zero"),
]


def _run(tmp_path, capsys, text, files):
    write_csv(tmp_path / "relax.csv", RELAX)
    for name, content in files.items():
        p = tmp_path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(content)
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    status = main(["fit", str(path), "--out", str(tmp_path / "out"), "-q"])
    err = capsys.readouterr().err.strip().splitlines()
    return status, err, path


@pytest.mark.parametrize("text, line, substrings, files", CASES)
def test_bad_fit_file_gives_one_clear_error(tmp_path, capsys, text, line, substrings, files):
    status, err, path = _run(tmp_path, capsys, text, files)
    assert status == 2, err
    assert len(err) == 1, err
    msg = err[0]
    assert msg.startswith("error: ") and "Traceback" not in msg
    if line is not None:
        assert f"{path}:{line}:" in msg, msg
    for s in substrings:
        assert s in msg, msg
    assert not (tmp_path / "out" / "fit.json").exists()


@pytest.mark.parametrize("data, line, substrings", DATA_CASES)
def test_bad_data_file_gives_one_clear_error(tmp_path, capsys, data, line, substrings):
    text = fit_file(data="    - {file: data.csv, experiment: {type: relaxation, displacement: -5 nm}}\n")
    status, err, _ = _run(tmp_path, capsys, text, {"data.csv": data})
    assert status == 2, err
    assert len(err) == 1, err
    where = f"{tmp_path / 'data.csv'}" + (f":{line}:" if line else ":")
    assert where in err[0], err[0]
    for s in substrings:
        assert s in err[0], err[0]


def test_the_api_refuses_bad_input_in_one_line():
    import springnet
    with pytest.raises(springnet.SpringnetError, match="'kk' is not a parameter of model 'sls'"):
        springnet.fit("sls", data=[{"table": RELAX, "experiment": {"type": "relaxation", "displacement": "-5 nm"}}],
                      free={"kk": ["1 N/m", "2 N/m"]})
    with pytest.raises(springnet.SpringnetError, match="the columns have different lengths"):
        springnet.fit("sls", data=[{"table": {"t": [0, 1], "force": [1]}, "experiment": {"type": "relaxation",
                                                                                       "displacement": "-5 nm"}}],
                      free={"k": ["1 N/m", "2 N/m"]})
