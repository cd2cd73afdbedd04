"""Every fit is bounded: evaluations per start, wall time of the whole fit; a fit that stops at a bound
says so (converged false, the reason, exit status 1) and reports the best point it reached."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

import springnet
from springnet.cli import main
from fit_helpers import noisy, record, sls_relaxation, write_csv

T = np.linspace(0, 200e-6, 101)
DATA = [{"table": {"t [us]": T * 1e6, "force [nN]": noisy(sls_relaxation(T, 7.5, 7.5, 5e-5), 0.005, 8) * 1e9},
         "experiment": {"type": "relaxation", "displacement": "-5 nm"}}]
FREE = {"k_e": ["0.1 N/m", "100 N/m"], "k": ["0.1 N/m", "100 N/m"], "c": ["1e-7 N*s/m", "1e-2 N*s/m"]}


def test_the_evaluation_bound_ends_a_start():
    res = record("sls, max_evaluations 3", springnet.fit("sls", data=DATA, free=FREE, max_evaluations=3))
    assert not res.converged
    assert "evaluation bound" in res.summary["reason"]
    assert res.summary["starts"][0]["evaluations"] <= 4        # the bound, and the final residual at the best
    assert "DID NOT CONVERGE" in res.text()


def test_the_wall_time_bound_ends_the_fit_with_the_best_point(monkeypatch):
    """A clock that advances 1 s per reading: the 20 s bound stops the fit within its first starts."""
    import springnet.fitting.residuals as residuals
    clock = itertools.count(0.0, 1.0)
    monkeypatch.setattr(residuals.time, "perf_counter", lambda: next(clock))
    res = springnet.fit("sls", data=DATA, free=FREE, starts=8, max_wall_time=20.0)
    assert not res.converged
    assert "wall-time bound" in res.summary["reason"]
    assert len(res.summary["starts"]) < 8
    assert any("starts ran" in w for w in res.summary["warnings"])
    assert np.isfinite(res.summary["statistics"]["ssr"])


def test_a_wall_time_bound_too_short_for_one_evaluation_is_an_error():
    with pytest.raises(springnet.SpringnetError, match="before the model was evaluated once"):
        springnet.fit("sls", data=DATA, free=FREE, max_wall_time=1e-12)


def test_exit_status_1_when_the_fit_does_not_converge(tmp_path, capsys):
    write_csv(tmp_path / "relax.csv", DATA[0]["table"])
    (tmp_path / "f.yaml").write_text(
        "model: sls\nfit:\n  free: {k_e: [0.1 N/m, 100 N/m], k: [0.1 N/m, 100 N/m], c: [1e-7 N*s/m, 1e-2 N*s/m]}\n"
        "  max_evaluations: 2\n  data:\n    - {file: relax.csv, experiment: {type: relaxation, displacement: -5 nm}}\n")
    assert main(["fit", str(tmp_path / "f.yaml"), "--out", str(tmp_path / "o"), "-q"]) == 1
    err = capsys.readouterr().err
    assert "warning: the fit did not converge: the evaluation bound (max_evaluations) was reached" in err
    assert (tmp_path / "o" / "fit.json").is_file()
