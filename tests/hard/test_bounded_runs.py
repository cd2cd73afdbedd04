"""Scenes that used to hang, blow up or fail, and the work bounds that keep every run finite.

Each case here failed on the main of 2026-12-16 (issue 7): a hang (> 15 min, nothing printed), a step-size
underflow of a shipped paper example, a traceback. Each now ends, within the suite's wall-time bound,
with the right answer (checked against brute force or a tighter run) or with one clear error.
"""
import math
import time

import pytest

import springnet
from springnet.errors import SimulationError

import hard_helpers as hh

GOTSMANN_25K = {"k": "4 N/m", "f0": "25 kHz", "Q": [220, 450, 750], "free_amplitude": "100 nm"}


@pytest.mark.parametrize("label, extra", [
    ("z_c -20 nm (tip held deep in the sample)", {"z_c": "-20 nm"}),
    ("a0 0.002 nm (adhesion 100x)", {"z_c": "80 nm", "tip": {"a0": "0.002 nm"}}),
])
def test_stiff_static_law_hands_over_to_radau(label, extra):
    """Gotsmann's damping grows as exp(indentation / z0): deep in the sample the rates reach ~1e19/s.
    No estimate at rest sees that; the automatic DOP853 hits its step bound there and hands the run to
    Radau IIA (said in summary.json). Today's main: hung with the default, 2.5 s with method: Radau."""
    s, dt = hh.tapping("dmt_gotsmann", **extra)
    ref, _ = hh.tapping("dmt_gotsmann", solver={"method": "Radau"}, **extra)
    hh.record(f"dmt_gotsmann {label}", "A_1 vs explicit Radau", hh.rel(s["amplitude"], ref["amplitude"]), "1e-6",
              dt, s["periods"])
    assert s["steady_state"] and "Radau" in s.get("method_switch", "")
    assert s["amplitude"] == pytest.approx(ref["amplitude"], rel=1e-6)
    assert s["max_indentation"] == pytest.approx(ref["max_indentation"], rel=1e-4)


def test_gotsmann_scene_of_the_report_shooting_equals_brute_force():
    """The scene of issue 7 item 1 (k 10 N/m, f0 50 kHz, A01 50 nm, z_c 40 nm): shooting sent a perturbed
    state into the integrator, which never returned. Now its iterates are bounded (a trust region, failed
    iterates backtracked) and it agrees with plain periods."""
    cant = {"k": "10 N/m", "f0": "50 kHz", "Q": [220, 450, 750], "free_amplitude": "50 nm"}
    s, dt = hh.tapping("dmt_gotsmann", z_c="40 nm", cantilever=cant)
    b, dtb = hh.tapping("dmt_gotsmann", z_c="40 nm", cantilever=cant, steady={"method": "brute"})
    d = max(hh.rel(s["amplitude"], b["amplitude"]), hh.rel(s["dissipated_energy"], b["dissipated_energy"]))
    hh.record("dmt_gotsmann report scene (shooting)", "A_1, E_ts vs brute force", d, "1e-6", dt, s["periods"])
    assert s["steady_state"] and b["steady_state"]
    assert d < 1e-6
    assert s["periods"] < b["periods"] / 3


def test_fig6c_points_that_underflowed():
    """examples/fig6c at 25 kHz: 'step size underflowed at t = 0.00016 s' at every setpoint (a Newton
    iterate with z_1 = -177 nm). Each setpoint is reached now, and agrees with brute force."""
    m = springnet.load("dmt_gotsmann")
    for sp in (0.2, 0.5, 0.9):
        t0 = time.perf_counter()
        s = m.tapping(setpoint=sp, cantilever=GOTSMANN_25K, solver={"max_wall_time": hh.WALL}).summary
        dt = time.perf_counter() - t0
        assert s["steady_state"] and s["setpoint_reached"]
        assert s["setpoint"] == pytest.approx(sp, abs=1e-6)
        hh.record(f"fig6c 25 kHz setpoint {sp}", "setpoint reached", abs(s["setpoint"] - sp), "1e-6", dt, s["periods"])
    b, _ = hh.tapping("dmt_gotsmann", z_c=s["z_c"], cantilever=GOTSMANN_25K, steady={"method": "brute"})
    assert s["dissipated_energy"] == pytest.approx(b["dissipated_energy"], rel=1e-6)


def test_scipy_path_turns_overflow_into_a_clear_error():
    """The reference path (solve_ivp on generated Python) raised OverflowError: math range error from
    exp() of the state where that Newton iterate sent it. From that very state one period now ends in a
    SimulationError naming where, or completes: never a traceback."""
    from springnet.experiments.base import REGISTRY
    from springnet.experiments.tapping import TipRun
    m = springnet.load("dmt_gotsmann")
    p = REGISTRY["tapping"].parse({"type": "tapping", "z_c": "20 nm", "cantilever": GOTSMANN_25K,
                                   "solver": {"backend": "scipy", "method": "DOP853", "max_steps_per_period": 3000}})
    run = TipRun(m, p["cantilever"], p["tip"], p["solver"], p["steady"])
    machine = run._machine(20e-9)
    stepper = run._stepper(machine)
    name, Y = run.initial(machine, 20e-9)
    Y[:6] = [-1.77497824e-07, 1.35993354e-09, -1.08709224e-09, 4.78125766e-02, -3.23650505e-03, 1.85558226e-03]
    name, Y = machine.initial(0.0, Y[:3], Y[3:6])
    T = run.period
    with pytest.raises(SimulationError) as err:
        stepper.advance_window(name, 4 * T, Y, 5 * T)
    msg = str(err.value)
    assert "t = " in msg and "tip at" in msg and any(w in msg for w in ("steps", "non-finite", "Radau"))


def test_explicit_method_ends_at_its_step_bound():
    """A method the user asked for is not replaced: at its step bound the run ends in a clear error that
    says where and what to change, in seconds (not a hang)."""
    t0 = time.perf_counter()
    with pytest.raises(SimulationError) as err:
        hh.tapping("dmt_gotsmann", z_c="-20 nm", solver={"method": "DOP853", "max_steps_per_period": 2000})
    msg = str(err.value)
    assert "DOP853" in msg and "steps" in msg and "Radau" in msg and "tip at" in msg
    assert time.perf_counter() - t0 < 60


def test_wall_time_budget_is_stated_in_the_summary():
    """A run that cannot settle within its wall-time budget stops at it and says so (summary.json
    budget.hit, steady_state false with the reason), keeping the observables of its last whole window."""
    s, dt = hh.tapping("sls", z_c="80 nm", cantilever={"Q": [20000]},
                       steady={"method": "brute", "max_periods": 10 ** 7}, solver={"max_wall_time": "2 s"})
    hh.record("sls Q 2e4 brute force, 2 s budget", "stops at the budget", dt, "< 2 s + one window", dt, s["periods"])
    assert not s["steady_state"]
    assert "wall-time budget" in s["steady_state_note"]
    assert s["budget"]["hit"] and s["budget"]["max_wall_time_s"] == 2.0
    assert dt < 10 and math.isfinite(s["amplitude"])


@pytest.mark.parametrize("given, target", [("150 nm", 0.8), ("1 m", 0.5), (None, 0.02), (None, 0.99)])
def test_setpoint_search_is_bracketed(given, target):
    """The secant on the flat free branch sent z_c to -8.9 m (from 1 m: -6.8e5 m) and never returned.
    The search now keeps a bracket, takes the repulsive-branch slope 1/A01 where the secant says nothing,
    stays within [-10, 2] A01 and reaches the target."""
    exp = {"setpoint": target}
    if given:
        exp["z_c"] = given
    s, dt = hh.tapping("sls", **exp)
    hh.record(f"sls setpoint {target} from z_c {given or 'default'}", "setpoint error", abs(s["setpoint"] - target),
              "1e-6", dt, s["periods"])
    assert s["setpoint_reached"] and s["setpoint"] == pytest.approx(target, abs=1e-6)
    assert s["setpoint_runs"] <= 12
    assert -1e-6 < s["z_c"] < 2e-7


def test_missed_setpoint_is_said(monkeypatch):
    """A target the search does not reach (here: too few runs allowed) is reported as missed, with the
    value reached, in summary.json warnings: never a silent 1e-4 short."""
    from springnet.afm import setpoint
    monkeypatch.setattr(setpoint, "SETPOINT_RUNS", 2)
    s, _ = hh.tapping("sls", setpoint=0.5, z_c="95 nm")
    assert s["setpoint_reached"] is False
    assert any("setpoint 0.5 not reached" in w for w in s["warnings"])


@pytest.mark.parametrize("label, model, set_, extra, expected", [
    ("dmt_gotsmann z_c -80 nm, R 10000 nm", "dmt_gotsmann", {"R": "10000 nm"}, {"z_c": "-80 nm"}, "clear error"),
    ("fig6c base, a0 0.0002 nm", "dmt_gotsmann", None, {"setpoint": 0.5, "cantilever": GOTSMANN_25K,
                                                        "tip": {"a0": "0.0002 nm"},
                                                        "solver": {"max_wall_time": "8 s"}}, "result"),
])
def test_fuzzer_hangs_end(label, model, set_, extra, expected):
    """Two of the three fuzzer mutants that ran past 10 minutes: they end now. The tip held 80 nm deep in a
    10 um sphere with one clear SimulationError (the compiled integrator's step size underflows where the
    contact force reaches ~1e38 N, and it says to try Radau); the strong adhesion (a0 0.0002 nm) with a
    result: steady, the setpoint search saying that the target lies between the glued and the free branch
    (an adhesion of 8 mN holds the tip or lets it go)."""
    t0 = time.perf_counter()
    if expected == "clear error":
        with pytest.raises(SimulationError) as err:
            hh.tapping(model, set=set_, **extra)
        text = str(err.value)
        assert "t = " in text and "\n" not in text and "step size underflowed" in text, text
        assert "method: Radau" in text, text
        outcome = "clear error"
    else:
        s, _ = hh.tapping(model, set=set_, **extra)
        assert s["steady_state"] and math.isfinite(s["amplitude"])
        assert s["setpoint_reached"] is False
        assert any("setpoint 0.5 not reached" in w and "the target lies between two branches" in w
                   for w in s["warnings"]), s["warnings"]
        outcome = "steady, setpoint between two branches (reported)"
    dt = time.perf_counter() - t0
    hh.record(label, "ends with the result or the error expected", outcome, "bounded", dt)
    assert dt < 150
