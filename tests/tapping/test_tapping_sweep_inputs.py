"""Sweep smoke test and bad tapping input."""
from __future__ import annotations

import itertools

import pytest

import springnet
from tapping_helpers import A01, load_model, run_cached, tapping_experiment, with_backend

F0S = ["50 kHz", "75 kHz"]
SETPOINTS = [0.5, 0.8]


def _tiny_base(**kw):
    # Q1 = 10: the transient dies within ~10 periods; 5-period windows; tol 1e-6 on A_1 keeps the
    # setpoint search (several tapping runs per point) cheap and still far inside 1e-4
    return tapping_experiment(Q=[10], samples_per_period=50,
                              steady={"window": 5, "min_periods": 10, "tol": 1e-6}, **kw)


@pytest.fixture(scope="module")
def sweep():
    exp = {"type": "sweep", "base": _tiny_base(), "vary": {"f0": F0S, "setpoint": SETPOINTS}}
    return run_cached("sls", with_backend(exp))


def test_sweep_rows(sweep):
    runs = sweep.summary["runs"]
    assert len(runs) == 4
    got = sorted((row["f0"], row["setpoint_target"]) for row in runs)
    want = sorted(itertools.product([50e3, 75e3], SETPOINTS))
    assert len(got) == len(want)
    for g, w in zip(got, want):
        assert g == pytest.approx(w, rel=1e-12)
    for row in runs:
        assert abs(row["setpoint"] - row["setpoint_target"]) < 1e-4, row
        assert abs(row["amplitude"] / A01 - row["setpoint"]) < 1e-12
        assert row["steady_state"] is True
        assert row["dissipated_energy"] > 0
        assert 0 < row["z_c"] < A01


def test_sweep_lower_setpoint_needs_lower_z_c(sweep):
    runs = sweep.summary["runs"]
    for f0 in (50e3, 75e3):
        rows = {r["setpoint_target"]: r for r in runs if r["f0"] == pytest.approx(f0)}
        assert rows[0.5]["z_c"] < rows[0.8]["z_c"]


def test_sweep_setpoint_without_z_c_in_base():
    """A sweep that varies the setpoint reaches it by adjusting z_c, so its base block needs no z_c
    (docs/format.md: setpoint instead of z_c)."""
    exp = {"type": "sweep", "base": _tiny_base(z_c=None), "vary": {"setpoint": [0.8]}}
    r = run_cached("sls", with_backend(exp))
    (row,) = r.summary["runs"]
    assert abs(row["setpoint"] - 0.8) < 1e-4


@pytest.mark.parametrize("api", ["run", "tapping"])
def test_more_modes_than_Q_is_an_error(api):
    m = load_model("sls")
    exp = tapping_experiment(cantilever={"modes": 3, "Q": [220]})
    with pytest.raises(springnet.SpringnetError) as err:
        if api == "run":
            m.run(exp)
        else:
            m.tapping(**{k: v for k, v in exp.items() if k != "type"})
    assert "Q" in str(err.value)
    assert not isinstance(err.value, springnet.SimulationError)
