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
