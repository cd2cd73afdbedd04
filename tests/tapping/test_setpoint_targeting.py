"""Setpoint targeting by Newton steps on z_c, and z_c sweeps as continuations (issue 22, goals 2 and 3;
docs/numerics.md). Counts and agreements only: the timings are benchmarks/setpoint_sweep.py's."""
from __future__ import annotations

import pytest

import springnet
from springnet.experiments.sweep import CHUNK_POINTS, _chains

SETPOINTS = [0.75, 0.7, 0.65, 0.6, 0.55, 0.5]


@pytest.fixture(scope="module")
def sls():
    return springnet.load("sls")


def test_setpoint_chain_in_about_one_run_per_point(sls):
    """Along a chain of setpoints every point after the first few takes two tapping runs (one unconfirmed
    at the chain's predicted z_c, one confirmed after the Newton step; 5a4cc87 took three: a second run
    1e-3 A_01 away for the secant), and reaches its target to the search's tolerance."""
    r = sls.run({"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"},
                 "vary": {"f0": ["75 kHz"], "setpoint": SETPOINTS}}, workers=1, store=None, progress=False)
    rows = sorted(r.summary["runs"], key=lambda x: -x["setpoint_target"])
    assert [x["setpoint_target"] for x in rows] == SETPOINTS
    for x in rows:
        assert x["steady_state"]
        assert x["setpoint"] == pytest.approx(x["setpoint_target"], abs=1e-6)
    runs = [x["setpoint_runs"] for x in rows]
    assert all(n <= 2 for n in runs[2:]), runs          # the parabola's predictor and the Newton step
    assert sum(runs) / len(runs) <= 2.5, runs


def test_a_setpoint_result_is_a_confirmed_run(sls):
    """The intermediate runs of a search have no confirmation window; the result is always a confirmed one."""
    s = sls.tapping(setpoint=0.6).summary
    assert s["setpoint_reached"] and s["setpoint"] == pytest.approx(0.6, abs=1e-6)
    assert "confirmed by the window criterion" in s["steady_method"], s["steady_method"]
    assert "unconfirmed" not in s["steady_method"]


def test_unconfirmed_run_says_so(sls):
    """TipRun.tapping(confirm=False): shooting's orbit, no window, said in steady_method."""
    from springnet.afm.tiprun import TipRun
    from springnet.experiments.tapping import Tapping
    p = Tapping().parse({"type": "tapping", "z_c": "60 nm"})
    tr = TipRun(sls, p["cantilever"], p["tip"], p["solver"], p["steady"], p["samples_per_period"])
    tr.show_status = False
    quick, _ = tr.tapping(60e-9, record_samples=False, confirm=False)
    assert "unconfirmed" in quick["steady_method"] and tr.last_confirmed is False
    full, _ = tr.tapping(60e-9, record_samples=False)
    # the same shooting from the same cold start, and the confirmed run's window of 5 periods on top
    assert tr.last_confirmed is True and quick["periods"] + 5 <= full["periods"]
    assert quick["amplitude"] == pytest.approx(full["amplitude"], rel=1e-7)


def test_z_c_sweep_continuation_equals_cold_starts(sls):
    """Each point of a z_c sweep starts from its neighbour's orbit, and its A_1 is the cold start's (a tapping
    run of its own) to 1e-7, in fewer periods than the cold starts take."""
    zs = [40e-9 + 1e-9 * i for i in range(6)]
    r = sls.run({"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm"}, "vary": {"z_c": zs}, "curves": False},
                workers=1, store=None, progress=False)
    rows = r.summary["runs"]
    assert [x["z_c"] for x in rows] == zs                   # the grid's order
    cold = [sls.tapping(z_c=z).summary for z in zs]
    for x, c in zip(rows, cold):
        assert x["steady_state"] and c["steady_state"]
        assert x["amplitude"] == pytest.approx(c["amplitude"], rel=1e-7)
        assert x["phase_deg"] == pytest.approx(c["phase_deg"], abs=1e-5)
    assert sum(x["periods"] for x in rows) < sum(c["periods"] for c in cold)


def test_z_c_chain_cut_into_contiguous_runs():
    """A long z_c sweep is one chain per combination of the other values, cut into contiguous runs of at
    most CHUNK_POINTS points in order of decreasing z_c, every point in exactly one of them."""
    n = 2 * CHUNK_POINTS + 7
    tasks = [(i, {"z_c": 1e-9 * i, "f0": f}, f"k{i}", "", None) for i, f in ((i, 75e3 + 1e3 * (i % 2))
                                                                             for i in range(n))]
    chains = _chains(tasks)
    seen = sorted(item[0] for c in chains for item in c)
    assert seen == list(range(n))
    for c in chains:
        assert len(c) <= CHUNK_POINTS
        assert len({item[1]["f0"] for item in c}) == 1
        z = [item[1]["z_c"] for item in c]
        assert z == sorted(z, reverse=True)
    setpoint_tasks = [(i, {"setpoint": 0.1 + 0.01 * i}, f"k{i}", "", None) for i in range(n)]
    assert len(_chains(setpoint_tasks)) == 1                # a setpoint chain is never cut
