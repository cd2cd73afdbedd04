"""Approach and retract curves (docs/physics.md §11): continuation in z_c, branches and jumps."""
import numpy as np
import pytest

import springnet
from springnet.afm.tiprun import TipRun
from springnet.errors import SpringnetError
from springnet.experiments.tapping import Tapping
from helpers import run_cli

A01 = 2e-9
BISTABLE = {"z_c": {"from": "4 nm", "to": "0.5 nm", "step": "0.25 nm"},
            "cantilever": {"Q": [220], "free_amplitude": "2 nm"}}


@pytest.fixture(scope="module")
def bistable():
    """A small free amplitude over a strongly attracting static sample: the tip snaps into contact on the
    approach and stays stuck on the retract well above the point where it snapped."""
    m = springnet.load("dmt_garcia")
    return m, m.run({"type": "approach", **BISTABLE})


def branches(result):
    t = result.extra_csv["approach.csv"]
    app = {round(z, 13): i for i, (z, d) in enumerate(zip(t["z_c"], t["direction"])) if d == 0}
    ret = {round(z, 13): i for i, (z, d) in enumerate(zip(t["z_c"], t["direction"])) if d == 1}
    return t, app, ret


def test_monostable_scene_gives_identical_branches():
    """Without attraction there is one orbit at every z_c: approach and retract agree to the steady-state
    tolerance, and no jump is reported."""
    m = springnet.load("sls")
    r = m.approach({"from": "60 nm", "to": "30 nm", "step": "5 nm"}, tip={"hamaker": 0},
                   cantilever={"Q": [100], "free_amplitude": "50 nm"})
    t, app, ret = branches(r)
    assert len(app) == 7 and len(ret) == 6
    for z, i in ret.items():
        j = app[z]
        assert t["amplitude"][i] == pytest.approx(t["amplitude"][j], rel=1e-6)
        assert t["phase_deg"][i] == pytest.approx(t["phase_deg"][j], abs=1e-4)
        assert t["dissipated_energy"][i] == pytest.approx(t["dissipated_energy"][j], rel=1e-4, abs=1e-24)
    assert r.summary["jumps"] == [] and r.summary["bistable_z_c"] is None
    assert r.summary["all_steady"]


def test_bistable_scene_gives_two_branches_and_the_jumps(bistable):
    """The approach stays on the attractive (non-contact) branch until it ends and jumps into contact;
    the retract stays in contact until that branch ends, higher up: one jump each way, hysteresis
    between them."""
    _, r = bistable
    s = r.summary
    jumps = {j["direction"]: j for j in s["jumps"]}
    assert set(jumps) == {"approach", "retract"} and len(s["jumps"]) == 2
    a, b = jumps["approach"], jumps["retract"]
    assert (a["regime_before"], a["regime_after"]) == ("attractive", "repulsive")
    assert (b["regime_before"], b["regime_after"]) == ("repulsive", "attractive")
    assert a["z_c_after"] < a["z_c_before"] < b["z_c_before"] < b["z_c_after"]
    lo, hi = s["bistable_z_c"]
    assert lo == pytest.approx(a["z_c_before"]) and hi == pytest.approx(b["z_c_before"])
    t, app, ret = branches(r)
    for z in ret:
        if lo - 1e-12 <= z <= hi + 1e-12:      # two orbits: attractive (approach), in contact (retract)
            assert t["phase_deg"][app[z]] > 90 > t["phase_deg"][ret[z]]
            assert t["repulsive"][ret[z]] == 1.0 and t["contact_fraction"][ret[z]] > 0.5
        else:
            assert t["amplitude"][ret[z]] == pytest.approx(t["amplitude"][app[z]], rel=1e-5)
    assert all(j["outcome"].startswith("the old branch has ended") for j in s["jumps"])


def test_each_branch_point_is_a_steady_state_of_a_brute_force_run(bistable):
    """Every point of both branches in the bistable range, started again from its own final state with
    plain periods and the window criterion, stays where it is."""
    m, r = bistable
    t, app, ret = branches(r)
    lo, hi = r.summary["bistable_z_c"]
    p = Tapping().parse({"type": "tapping", "z_c": 1e-9, "cantilever": BISTABLE["cantilever"],
                         "steady": {"method": "brute"}})
    brute = TipRun(m, p["cantilever"], p["tip"], p["solver"], p["steady"], 50)
    brute.show_status = False
    checked = 0
    for z in ret:
        if not lo - 1e-12 <= z <= hi + 1e-12:
            continue
        for i in (app[z], ret[z]):
            s, _ = brute.tapping(float(t["z_c"][i]), record_samples=False, start=r.states[i])
            assert s["steady_state"]
            assert s["amplitude"] == pytest.approx(t["amplitude"][i], abs=1e-5 * A01)
            assert s["phase_deg"] == pytest.approx(t["phase_deg"][i], abs=0.05)
            checked += 1
    assert checked >= 8


def test_warm_start_costs_less_per_point():
    """Starting every point from its neighbour's orbit needs far fewer periods than lone tapping runs."""
    m = springnet.load("dmt_garcia")
    keys = {"z_c": {"from": "28 nm", "to": "26 nm", "step": "0.5 nm"}, "retract": False,
            "cantilever": {"Q": [220], "free_amplitude": "30 nm"}}
    warm = m.run({"type": "approach", **keys}).summary["cost"]
    cold = m.run({"type": "approach", **keys, "warm_start": False}).summary["cost"]
    assert warm["points"] == cold["points"] == 5
    # the first point is a lone run in both; the continued ones are the cost of the method
    assert warm["continued_periods_per_point"] < 0.3 * cold["continued_periods_per_point"], (warm, cold)
    assert warm["continued_time_per_point_s"] < 0.5 * cold["continued_time_per_point_s"], (warm, cold)


@pytest.mark.parametrize("z, extra, message", [
    ({"from": "10 nm", "to": "5 nm", "step": "0 nm"}, {}, "must be positive"),
    ({"from": "10 nm", "to": "10 nm", "step": "1 nm"}, {}, "give a range"),
    ({"from": "1 m", "to": "0 m", "step": "1 pm"}, {}, "at most"),
    ({"from": "10 nm", "to": "5 nm"}, {}, "missing key 'step'"),
    ({"from": "10 nm", "to": "5 nm", "step": "1 nm"}, {"jump_ratio": -1}, "must be positive"),
    ({"from": "10 nm", "to": "5 nm", "step": "1 nN"}, {}, "wrong unit"),
])
def test_bad_approach_blocks_are_one_clear_error(z, extra, message):
    with pytest.raises(SpringnetError) as err:
        springnet.load("sls").run({"type": "approach", "z_c": z, **extra})
    assert message in str(err.value) and "\n" not in str(err.value)


def test_the_wall_time_budget_covers_the_whole_approach(tmp_path, monkeypatch):
    """Issue 18.8: SPRINGNET_MAX_WALL_TIME bounds the whole approach (today's main ran a 4001-point approach
    for 37 s with a 5 s budget, exit 0, no budget key): the curve ends where the budget runs out, says so in
    summary.json (budget.hit, complete false) and in a warning line; each point has its own budget beside."""
    scene = tmp_path / "approach.yaml"
    scene.write_text("model: sls\nexperiment:\n  type: approach\n  z_c: {from: 120 nm, to: 20 nm, step: 0.05 nm}\n"
                     "  cantilever: {Q: [220]}\n")
    monkeypatch.setenv("SPRINGNET_MAX_WALL_TIME", "2")
    import json
    r = run_cli("simulate", scene, "--out", tmp_path / "out", "-q")
    took = r.seconds
    assert r.returncode == 0, r
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["points_total"] == 4001 and 0 < s["points"] < 4001 and s["complete"] is False
    b = s["budget"]
    assert b["max_wall_time_s"] == 2 and b["max_point_wall_time_s"] == 600
    assert b["hit"].startswith(f"the approach's wall-time budget of 2 s ($SPRINGNET_MAX_WALL_TIME) was reached "
                               f"after {s['points']} of 4001 points")
    assert b["hit"] in s["warnings"] and f"warning: {b['hit']}" in r.stderr.splitlines()
    assert took < 2 + s["compile_time_s"] + 10, took          # the budget, compilation and the outputs
    rows = (tmp_path / "out" / "approach.csv").read_text().splitlines()
    assert len(rows) == 1 + s["points"]


def test_an_approach_within_its_budget_states_it(tmp_path):
    m = springnet.load("sls")
    r = m.approach({"from": "60 nm", "to": "50 nm", "step": "5 nm"}, cantilever={"Q": [100]},
                   solver={"max_wall_time": "1 h", "max_point_wall_time": "30 s"})
    s = r.summary
    assert s["complete"] is True and s["points"] == s["points_total"] == 5
    assert s["budget"]["max_wall_time_s"] == 3600 and s["budget"]["max_point_wall_time_s"] == 30
    assert s["budget"]["hit"] is None and s["warnings"] == []


def test_repulsive_column_is_the_regime_rule_off_resonance():
    """Issue 18.15: approach.csv's ``repulsive`` is the regime's one rule (the oscillating virial's sign,
    afm.observables.regime), not phi_1 < 90 deg: far from the sample, driven below resonance (74 kHz: the
    free lag is 9.6 deg), the cantilever is only attracted, never repulsive; nothing jumps."""
    m = springnet.load("sls")
    r = m.approach({"from": "1.2 um", "to": "1 um", "step": "0.1 um"}, cantilever={"Q": [220], "drive_frequency": "74 kHz"})
    t = r.extra_csv["approach.csv"]
    assert np.all(t["phase_deg"] < 15) and np.all(t["contact_fraction"] == 0)
    assert list(t["repulsive"]) == [0.0] * 5 and np.all(t["virial"] > 0)
    assert r.summary["jumps"] == [] and r.summary["rejected_jump_candidates"] == []


def test_repulsive_column_and_jump_regimes_are_the_points_regimes(bistable):
    """approach.csv's ``repulsive``, every jump's regimes and every point's ``regime`` are one rule: the tip
    stuck in contact (its mean force adhesive, its virial <F_ts z_1> positive from the static deflection
    alone) is repulsive, as its phase (< 90 deg at resonance) says; the branch that never touches attractive."""
    _, r = bistable
    t = r.extra_csv["approach.csv"]
    assert list(t["repulsive"]) == [1.0 if s["regime"] == "repulsive" else 0.0 for s in r.runs]
    for s in r.runs:
        assert s["regime"] == ("repulsive" if s["contact_fraction"] > 0.5 else "attractive"), s["z_c"]
        assert s["regime"] == ("repulsive" if s["phase_deg"] < 90 else "attractive"), s["z_c"]
    regimes = {(round(s["z_c"], 13), d): s["regime"] for s, d in zip(r.runs, t["direction"])}
    for j in r.summary["jumps"]:
        d = 0.0 if j["direction"] == "approach" else 1.0
        assert j["regime_after"] == regimes[(round(j["z_c_after"], 13), d)]
