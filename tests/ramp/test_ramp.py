"""Force ramps (docs/physics.md §12): closed forms and limits, the energy balance, sweeps and bad input."""
import math

import numpy as np
import pytest

import springnet
from springnet import layout
from springnet.afm.ramp import end_of_branch, far_root
from springnet.errors import SpringnetError

K1 = 4.0                      # the default cantilever
HR6 = 2e-19 * 10e-9 / 6       # the default tip: H R / 6
A0 = 0.2e-9
ADHESION = HR6 / A0 ** 2      # H R / (6 a0^2)


def hard_spring(k="1000 N/m"):
    return springnet.from_dict({"name": "hard", "parameters": {"k": k},
                                "elements": [{"type": "spring", "between": ["surface", "ground"], "k": "k"}]})


def contact_rows(r, margin):
    """Samples in contact, ``margin`` (s) away from every contact and release."""
    ts = r.timeseries
    m = ts["contact"] > 0.5
    for ev in r.summary["events"]:
        m &= np.abs(ts["t"] - ev["time_s"]) > margin
    return m


def test_far_branch_closed_forms():
    """The tip's equilibrium out of contact solves k_1 (g - d) = -HR/(6 (g + a0)^2) on its far branch,
    which ends at the fold 1.5 (2 HR/(6 k_1))^(1/3) (snap-in), or at the surface for a stiff lever."""
    c = HR6 / K1
    for d in (0.7e-9, 2e-9, 30e-9):
        u = far_root(d + A0, c)
        g = u - A0
        # (g - d is a difference of nearly equal numbers far away: 1e-16 of d against a ~1e-13 m deflection)
        assert K1 * (g - d) == pytest.approx(-HR6 / u ** 2, rel=1e-9)
        assert 2 * HR6 / u ** 3 < K1                     # stable: the spring is stiffer than the attraction
    assert end_of_branch(c, A0) == pytest.approx(1.5 * (2 * c) ** (1 / 3), rel=1e-15)
    assert math.isnan(far_root(0.99 * end_of_branch(c, A0), c))
    stiff = HR6 / 200.0            # k_1 = 200 N/m > 2 HR/(6 a0^3): the branch reaches the surface
    assert end_of_branch(stiff, A0) == pytest.approx(A0 + stiff / A0 ** 2, rel=1e-15)
    assert far_root(A0 + stiff / A0 ** 2, stiff) == pytest.approx(A0, rel=1e-9)


def test_slow_ramp_on_kelvin_voigt_is_the_static_force_law():
    """An infinitely slow ramp on Kelvin-Voigt: in contact F = -k_1 (k z_b + HR/(6 a0^2)) / (k_1 + k), the
    static law of the spring k in series with the lever; the dashpot's share vanishes with the velocity
    (c x'_s k_1/(k_1 + k), x'_s = k_1 v/(k_1 + k)). Snap-in and pull-off at their closed forms."""
    m = springnet.load("kelvin_voigt")
    k, c = 7.5, 1e-6
    errors = {}
    for v in (1e-6, 1e-5):
        r = m.ramp("20 nm", "-5 nm", velocity=v, points=1500)
        ts = r.timeseries
        sel = contact_rows(r, 200 * c / (k + K1))
        static = -K1 * (k * ts["base"][sel] + ADHESION) / (K1 + k)
        errors[v] = float(np.max(np.abs(ts["force"][sel] - static)))
        bound = c * K1 ** 2 * v / (K1 + k) ** 2              # the dashpot's share at this velocity
        assert errors[v] <= 1.01 * bound and errors[v] >= 0.5 * bound, (v, errors[v], bound)
        s = r.summary
        d_snap = 1.5 * (2 * HR6 / K1) ** (1 / 3) - A0
        assert s["snap_in"]["base"] == pytest.approx(d_snap, rel=1e-9)
        assert s["pull_off"]["base"] == pytest.approx(ADHESION / K1, rel=20 * bound / ADHESION + 1e-9)
    assert errors[1e-5] / errors[1e-6] == pytest.approx(10.0, rel=0.05)     # linear in the velocity: -> 0


def test_snap_in_loss_is_the_lever_and_attraction_energy_released():
    """A Kelvin-Voigt surface does not move at snap-in: the jump loses the energy of the lever spring and
    of the attraction between the fold and the surface, in closed form."""
    r = springnet.load("kelvin_voigt").ramp("20 nm", "-5 nm", velocity="1 um/s", points=300)
    ev = r.summary["snap_in"]
    u = (2 * HR6 / K1) ** (1 / 3)
    g, d = u - A0, 1.5 * u - A0

    def U(gap):
        return 0.5 * K1 * (gap - d) ** 2 - HR6 / (gap + A0)
    assert ev["jump_loss"] == pytest.approx(U(g) - U(0.0), rel=1e-8)
    assert ev["surface_after"] == ev["surface_before"] == 0.0


@pytest.mark.parametrize("name", ["sls", "kelvin_voigt"])
def test_linear_sample_loop_energy_is_the_dashpot_dissipation(name):
    """Without attraction nothing jumps: the loop energy -∮ F dz_b (here by the trapezoid rule over the
    written rows, independent of the run's quadratures) equals the integral of the dashpot power."""
    m = springnet.load(name)
    r = m.ramp("10 nm", "-5 nm", velocity="20 um/s", tip={"hamaker": 0}, points=20001)
    s, ts = r.summary, r.timeseries
    loop = -float(np.trapezoid(ts["force"], ts["base"])) if hasattr(np, "trapezoid") else \
        -float(np.trapz(ts["force"], ts["base"]))
    assert abs(s["jump_losses"]) < 1e-15 * s["dashpot_dissipation"] and s["vdw_work"] == 0.0
    assert s["dashpot_dissipation"] > 0
    assert loop == pytest.approx(s["dashpot_dissipation"] + s["stored_energy_change"], rel=2e-6)
    assert s["hysteresis_energy"] == pytest.approx(s["dashpot_dissipation"] + s["stored_energy_change"], rel=1e-9)


@pytest.mark.parametrize("name", ["sls", "dmt_garcia", "dmt_gotsmann", pytest.param("snls", marks=pytest.mark.slow),
                                  pytest.param("maxwell", marks=pytest.mark.slow)])
def test_loop_energy_balance_with_attraction(name):
    """-∮ F dz_b = E_dash + W_vdw + jump losses + the change of stored energy, to the integration's
    accuracy: the quadratures against energies computed from the state."""
    r = springnet.load(name).ramp("15 nm", "-5 nm", velocity="5 um/s", points=200)
    s = r.summary
    assert s["contacts"] == 1 and s["snap_in"] and s["pull_off"]
    scale = abs(s["hysteresis_energy"]) + s["jump_losses"] + abs(s["vdw_work"])
    assert abs(s["energy_balance_residual"]) < 1e-7 * scale, s["energy_balance_residual"]
    assert s["dashpot_dissipation"] > 0 and s["jump_losses"] >= -1e-12 * scale


def test_pull_off_force_of_a_hard_sample_is_the_contact_adhesion():
    """Only van der Waals adhesion holds the tip: the pull-off force is HR/(6 a0^2), on a stiff spring and
    on a purely elastic DMT law."""
    r = hard_spring().ramp("10 nm", "-2 nm", velocity="1 um/s", points=200)
    assert r.summary["adhesion_force"] == pytest.approx(ADHESION, rel=1e-12)
    assert r.summary["pull_off"]["force_before"] == pytest.approx(-ADHESION, rel=1e-12)
    dmt = springnet.load("dmt_garcia", set={"eta": 0})
    r = dmt.ramp("10 nm", "-2 nm", velocity="1 um/s", points=200)
    assert r.summary["adhesion_force"] == pytest.approx(ADHESION, rel=1e-12)
    assert r.summary["pull_off"]["base"] == pytest.approx(ADHESION / K1, rel=1e-12)   # the sample stays at 0


def test_dynamic_ramp_balance_and_slow_limit():
    """With mode 1's mass and damping nothing jumps; the balance holds with the lever's damping, and the
    peak force approaches the quasi-static one."""
    m = springnet.load("sls")
    dyn = m.ramp("5 nm", "-5 nm", velocity="100 um/s", dynamic=True, points=400).summary
    qs = m.ramp("5 nm", "-5 nm", velocity="100 um/s", points=400).summary
    assert dyn["jump_losses"] == 0.0 and dyn["cantilever_damping"] > 0
    scale = dyn["hysteresis_energy"]
    assert abs(dyn["energy_balance_residual"]) < 1e-6 * scale
    assert dyn["max_force"] == pytest.approx(qs["max_force"], rel=2e-2)
    assert dyn["cantilever_model"].startswith("dynamic") and qs["cantilever_model"].startswith("quasi-static")


def test_velocity_sweep_shows_the_rate_dependence(tmp_path):
    """vary: {velocity: [...]} over ramps: a viscoelastic network dissipates more per loop at a higher
    velocity (its dashpots move faster), and its peak force grows."""
    m = springnet.load("sls")
    r = m.sweep({"type": "ramp", "from": "10 nm", "to": "-5 nm", "points": 200},
                {"velocity": ["1 um/s", "100 um/s"]}, workers=1)
    rows = r.extra_csv["sweep.csv"]
    assert list(rows["velocity"]) == [1e-6, 1e-4]
    assert rows["dashpot_dissipation"][1] > 1.5 * rows["dashpot_dissipation"][0]
    assert rows["max_force"][1] > rows["max_force"][0]
    assert r.summary["non_steady_points"] == 0 and not r.summary["failed_points"]
    with layout.watch() as found:
        paths = r.plot(tmp_path)
    assert [p.name for p in paths] == ["ramp_sweep.png"]
    assert found == {"ramp_sweep.png": []}


@pytest.mark.parametrize("keys, message", [
    ({"from": "5 nm", "to": "10 nm"}, "must lie below from"),
    ({"from": "5 nm", "to": "-1 nm", "velocity": "0 um/s"}, "velocity = 0 m/s must be positive"),
    ({"from": "0.3 nm", "to": "-1 nm"}, "the ramp starts in contact"),
    ({"from": "5 nm", "to": "-1 nm", "velocity": "1 pm/s"}, "would last"),
    ({"from": "5 nm", "to": "-1 nm", "dwell": "-1 s"}, "must not be negative"),
    ({"from": "5 nm", "to": "-1 nm", "velocity": "5 nm"}, "wrong unit"),
])
def test_bad_ramps_are_one_clear_error(keys, message):
    m = springnet.load("sls")
    with pytest.raises(SpringnetError) as err:
        m.run({"type": "ramp", **keys})
    assert message in str(err.value) and "\n" not in str(err.value)


def test_ramp_outputs_and_plot(tmp_path):
    """The written table carries base, force, indentation, contact and the leg; every summary number a
    unit; the plot is ramp.png."""
    from springnet.io.columns import read_csv
    r = springnet.load("sls").ramp("10 nm", "-3 nm", velocity="2 um/s", dwell="1 ms", points=300)
    with layout.watch() as found:
        written = r.save(tmp_path / "out", plot=True)
    assert {p.name for p in written} == {"timeseries.csv", "ramp.png", "summary.json"}
    assert found == {"ramp.png": []}
    cols = read_csv(tmp_path / "out" / "timeseries.csv")
    assert {"t", "base", "tip", "surface", "force", "indentation", "contact", "leg", "x_n1"} <= set(cols)
    assert set(np.unique(cols["leg"])) == {0.0, 1.0, 2.0}
    dwell = cols["leg"] == 1.0
    assert np.allclose(cols["base"][dwell], -3e-9)
    # the SLS relaxes under the held base: the force falls during the dwell
    assert cols["force"][dwell][-1] < cols["force"][dwell][0]
    units = r.summary["units"]
    assert (units["adhesion_force"], units["hysteresis_energy"], units["snap_in.base"]) == ("N", "J", "m")


# ---------------------------------------------------------------------------- far from the surface (issue 18.10)
def test_the_far_tip_deflection_keeps_its_digits():
    """Out of contact the massless tip's deflection s solves s (D - s)^2 = HR/(6 k_1): solved for s itself
    (far_deflection), -k_1 s is the attraction HR/(6 u^2) to round-off however far the tip is; a difference
    of positions (D - far_root) has no digit left beyond a few micrometres (main: the force flickered
    between 0 and -k_1 z_b = -4 mN at a base 1 mm away, and 1 mm at 1 mm/s did not finish in 60 s)."""
    from springnet.afm.ramp import Lever, far_deflection
    from springnet.afm.cantilever import Cantilever, Tip
    c = HR6 / K1
    for D in (30e-9, 1e-6, 1e-3, 1.0):
        s = far_deflection(D, c)
        assert K1 * s == pytest.approx(HR6 / (D - s) ** 2, rel=1e-14)
        assert s == pytest.approx(c / D ** 2, rel=3 * c / D ** 3 + 1e-15)
    lever = Lever(Cantilever(k=K1, f0=75e3, Q=[220], free_amplitude=100e-9), Tip(R=10e-9, hamaker=2e-19, a0=A0))
    for zb in np.linspace(1e-3, 1e-3 + 1e-9, 7):
        assert lever.free_force(zb + A0) == pytest.approx(-HR6 / (zb + A0) ** 2, rel=1e-9)


@pytest.mark.parametrize("dynamic", [False, True])
def test_a_one_metre_ramp_at_one_metre_per_second_is_cheap(dynamic):
    """Issue 18.10: a 0.99 m ramp to -5 nm at 1 m/s and back (within the documented limits) finishes well
    inside a 20 s budget (main: not in 300 s; at 20 s it stopped at t = 0.63 s): the far legs are crossed in
    closed form (the quasi-static tip over the sample at rest; the dynamic lever's free motion beyond the
    interaction's range), and what happens at the surface is that of a short ramp from 30 nm."""
    m = springnet.load("sls")
    far = m.ramp("0.99 m", "-5 nm", velocity="1 m/s", dynamic=dynamic, solver={"max_wall_time": 20}).summary
    near = m.ramp("30 nm", "-5 nm", velocity="1 m/s", dynamic=dynamic).summary
    # the approach (the sample at rest) in closed form; the retract: the lever's free motion (dynamic), or
    # the sample's relaxation integrated on its own, the tip algebraic (quasi-static)
    assert far["solver_stats"]["closed_form_time_s"] > (0.99 if dynamic else 0.49) * far["duration_s"]
    assert far["energy_balance_relative"] <= 1e-6 and far["warnings"] == []
    assert far["solver_stats"]["run_time_s"] < 15
    # the same snap-in, to a picometre (a dynamic tip started at 30 nm keeps its initial static deflection,
    # 0.09 pm, to the surface: at 1 m/s it has no time to move)
    assert far["snap_in"]["base"] == pytest.approx(near["snap_in"]["base"], abs=1e-12)
    assert far["snap_in"]["tip_before"] == pytest.approx(near["snap_in"]["tip_before"], abs=1e-12)
    if not dynamic:     # (a dynamic tip at 1 m/s is still plowing on when the short ramp ends)
        assert far["max_force"] == pytest.approx(near["max_force"], rel=1e-6)
        assert far["adhesion_force"] == pytest.approx(ADHESION, rel=1e-6)


@pytest.mark.parametrize("dynamic, start, velocity", [(False, "1 mm", "1 mm/s"), (True, "3 mm", "1 m/s")])
def test_closed_form_far_legs_equal_their_integration(dynamic, start, velocity, monkeypatch):
    """The closed forms change nothing: the same ramp with every leg integrated (the closed forms switched
    off) gives the same observables and energy terms, to 1e-7 of the balance's largest term."""
    from springnet.afm import ramp
    m = springnet.load("sls")
    fast = m.ramp(start, "-5 nm", velocity=velocity, dynamic=dynamic).summary
    assert fast["solver_stats"]["closed_form_time_s"] > 0
    monkeypatch.setattr(ramp.RampRun, "_closed_form", lambda self, *a: None)
    monkeypatch.setattr(ramp.RampRun, "_far", lambda self, *a: None)
    slow = m.ramp(start, "-5 nm", velocity=velocity, dynamic=dynamic).summary
    assert slow["solver_stats"]["closed_form_time_s"] == 0
    scale = max(abs(fast[k]) for k in ramp.BALANCE_TERMS)
    for key in ramp.BALANCE_TERMS + ("max_force", "adhesion_force", "max_indentation"):
        unit = scale if key in ramp.BALANCE_TERMS else abs(slow[key]) or 1e-30
        assert abs(fast[key] - slow[key]) <= 1e-7 * unit, (key, fast[key], slow[key])


def test_a_ramp_at_its_wall_time_bound_gives_ramp_advice():
    """Issue 18.10: the wall-time bound of a ramp names a ramp's remedies (velocity, points, span, dynamic:
    false), not a tapping run's ("fewer modes, looser steady.tol")."""
    m = springnet.load("sls")
    with pytest.raises(SpringnetError) as err:
        m.ramp("30 nm", "-5 nm", velocity="1 um/s", dynamic=True, solver={"max_wall_time": 0.05})
    text = str(err.value)
    assert "wall-time budget" in text and "velocity" in text and "points" in text and "modes" not in text


# ---------------------------------------------------------------------------- the energy balance (issue 18.16)
def _relative_residual(s):
    terms = ("hysteresis_energy", "dashpot_dissipation", "vdw_work", "cantilever_damping", "jump_losses",
             "stored_energy_change")
    return abs(s["energy_balance_residual"]) / max(abs(s[k]) for k in terms)


@pytest.mark.parametrize("velocity", ["1 m/s", "100 m/s", "1e4 m/s"])
def test_fast_dynamic_ramps_balance_to_1e_6_of_the_largest_term(velocity):
    """Issue 18.16: the balance of a fast dynamic ramp holds to 1e-6 of its largest term (main: 1.2e-5 at
    1 m/s, 2.4e-5 at 100 m/s), as energy_balance_relative says."""
    s = springnet.load("sls").ramp("35 nm", "-5 nm", velocity=velocity, dynamic=True).summary
    assert _relative_residual(s) <= 1e-6 and s["energy_balance_relative"] == pytest.approx(_relative_residual(s))
    assert s["warnings"] == []


def test_a_balance_at_round_off_is_a_warning():
    """At 1e6 m/s the lever's kinetic energy (9 J) leaves a round-off (1e-15 J) that is most of the
    hysteresis (6.4e-15 J) and above 1e-6 of the largest term: said in a warning, not passed over."""
    s = springnet.load("sls").ramp("35 nm", "-5 nm", velocity="1e6 m/s", dynamic=True).summary
    assert _relative_residual(s) <= 1e-6 or any("energy balance" in w and "round-off" in w for w in s["warnings"])


def test_the_balance_is_error_controlled(monkeypatch):
    """The control loop: where the balance misses its bound, rtol is tightened (by the factor missing and
    ten more) until it holds; a tolerance the user gave is kept, and the miss is a warning."""
    from springnet.afm import ramp
    m = springnet.load("sls")
    monkeypatch.setattr(ramp, "BALANCE_TOL", 1e-10)
    s = m.ramp("35 nm", "-5 nm", velocity="100 m/s", dynamic=True).summary
    attempts = s["solver_stats"]["attempts"]
    assert len(attempts) >= 2 and attempts[0]["energy_balance_relative"] > 1e-10
    assert s["energy_balance_relative"] <= 1e-10 and s["solver_stats"]["rtol"] < 1e-8 and s["warnings"] == []
    given = m.ramp("35 nm", "-5 nm", velocity="100 m/s", dynamic=True, solver={"rtol": 1e-8}).summary
    assert len(given["solver_stats"]["attempts"]) == 1 and given["solver_stats"]["rtol"] == 1e-8
    assert any("energy balance" in w and "as given" in w for w in given["warnings"])
