"""The bimodal drive (docs/physics.md §10): modes 1 and 2 each driven at its own resonance with the force
that gives its free amplitude; the quasi-periodic window (whole periods of both drives), the free limits,
a vanishing second drive, the energy balance of each mode, the compiled kernels against solve_ivp,
setpoint targeting on A_1, the command line and sweeps over free_amplitude_2."""
import json
import math
import subprocess
import sys

import pytest

import springnet
from springnet.afm.cantilever import Cantilever
from springnet.afm.tiprun import quasi_periodic_window
from springnet.errors import SpringnetError
from springnet.io.columns import read_csv

K, F0, A01, A02 = 4.0, 75e3, 100e-9, 2e-9
TWO = {"Q": [220, 450], "free_amplitude": ["100 nm", "2 nm"]}


@pytest.fixture(scope="module")
def sls():
    return springnet.load("sls")


def test_drive_forces_and_windows():
    """F_2 = k_2 A_02 / Q_2 at w_2 = 6.27 w_1; the window of a 6.27 ratio is 100 mode-1 periods (627 of
    mode 2), of a rational ratio its denominator, and an irrational one states its leakage."""
    c = Cantilever(k=K, f0=F0, Q=[220, 450, 750], free_amplitude=A01, free_amplitude_2=A02)
    assert c.bimodal and c.drive_force_2 == pytest.approx(K * 6.27 ** 2 * A02 / 450, rel=1e-14)
    assert c.omega_drive_2 == pytest.approx(2 * math.pi * F0 * 6.27, rel=1e-14)
    assert not Cantilever(k=K, f0=F0, Q=[220, 450]).bimodal
    w = quasi_periodic_window(6.27)
    assert (w["window_periods"], w["mode2_window_periods"], w["leakage"]) == (100, 627.0, 0.0)
    assert quasi_periodic_window(2.5)["window_periods"] == 2 and quasi_periodic_window(3.0)["window_periods"] == 1
    irr = quasi_periodic_window(math.pi)
    assert irr["window_periods"] == 100 and 0 < irr["leakage"] < 1e-2


def test_free_bimodal_cantilever(sls):
    """Out of the sample's reach (no attraction) each driven mode is its free driven oscillator: A_1 = A_01,
    A_2 = A_02, both 90 degrees behind their drives; each drive's work is its damping's, pi F_i A_0i per
    period of its drive, and no energy goes to the tip."""
    r = sls.tapping(z_c="1 um", cantilever=TWO, tip={"hamaker": 0})
    s = r.summary
    F2 = K * 6.27 ** 2 * A02 / 450
    assert s["amplitude"] == pytest.approx(A01, rel=1e-8) and s["phase_deg"] == pytest.approx(90, abs=1e-5)
    assert s["amplitude_2"] == pytest.approx(A02, rel=1e-7) and s["phase_2_deg"] == pytest.approx(90, abs=1e-5)
    per_mode1_period = math.pi * F2 * A02 * 6.27
    assert s["mode2_drive_work"] == pytest.approx(per_mode1_period, rel=1e-7)
    assert s["mode2_damping_loss"] == pytest.approx(per_mode1_period, rel=1e-7)
    assert s["mode2_tip_work"] == 0 and s["dissipated_energy"] == 0
    assert s["setpoint_2"] == pytest.approx(1, rel=1e-7)
    qp = s["quasi_periodic"]
    assert qp["window_periods"] == 100 and qp["mode2_window_periods"] == 627 and qp["leakage"] == 0
    assert "no shooting" in s["steady_method"] and not s["shooting"] and s["steady_state"]
    assert s["cantilever"]["free_amplitude_2"] == A02 and s["cantilever"]["drive_force_2"] == pytest.approx(F2)
    # mode 2 oscillates at its own frequency in the time series: 2 nm at 6.27 f0
    assert abs(r.timeseries["z2"]).max() == pytest.approx(A02, rel=1e-3)


def test_vanishing_second_drive_is_the_single_mode_result(sls):
    """A_02 = 0 (the bimodal machinery, its windows, no shooting) gives the single-drive result."""
    tight = {"tol": 1e-10, "method": "brute", "window": 100}
    one = sls.tapping(z_c="70 nm", cantilever={"Q": [220, 450]}, steady=tight).summary
    two = sls.tapping(z_c="70 nm", cantilever={"Q": [220, 450], "free_amplitude_2": 0}, steady=tight).summary
    assert two["quasi_periodic"]["window_periods"] == 100 and one["steady_state"] and two["steady_state"]
    for key in ("amplitude", "dissipated_energy", "virial", "max_force", "contact_fraction"):
        assert two[key] == pytest.approx(one[key], rel=1e-8), key
    assert two["phase_deg"] == pytest.approx(one["phase_deg"], abs=1e-8)
    assert two["mode2_drive_work"] == 0 and two["setpoint_2"] is None


@pytest.mark.parametrize("name, z_c", [("sls", "75 nm"), ("dmt_garcia", "80 nm"),
                                       pytest.param("snls", "80 nm", marks=pytest.mark.slow)])   # (its own kernel)
def test_energy_balance_per_mode(name, z_c):
    """Over the window (whole periods of both drives, the orbit repeating) each mode's drive work is its
    damping loss plus the energy it gives the tip; E_ts is the two modes' tip work, = E_dash + W_vdw."""
    m = springnet.load(name)
    s = m.tapping(z_c=z_c, cantilever=TWO, steady={"tol": 1e-9}).summary
    assert s["steady_state"] and s["contact_fraction"] > 0
    E = abs(s["dissipated_energy"])
    for i in (1, 2):
        drive, damp, tip = s[f"mode{i}_drive_work"], s[f"mode{i}_damping_loss"], s[f"mode{i}_tip_work"]
        assert drive - damp - tip == pytest.approx(0, abs=1e-6 * drive), i
    assert s["mode1_tip_work"] + s["mode2_tip_work"] == pytest.approx(s["dissipated_energy"], rel=1e-9)
    assert abs(s["energy_balance_residual"]) < 1e-6 * E
    # mode 2 is not free any more: its amplitude and phase moved
    assert abs(s["amplitude_2"] - A02) > 1e-3 * A02 and abs(s["phase_2_deg"] - 90) > 1e-2


def test_compiled_equals_solve_ivp(sls):
    """The hand-written bimodal kernel against the sympy-generated scene on solve_ivp: the same first
    window from the same free start (mode 2 at 6.25 f0: a window of 4 periods holds 25 of mode 2, so
    the 10-period default window becomes 12)."""
    cant = dict(TWO, frequency_ratios=[1, 6.25])
    kw = dict(z_c="80 nm", cantilever=cant, steady={"max_periods": 12})
    a = sls.tapping(solver={"backend": "compiled"}, **kw).summary
    b = sls.tapping(solver={"backend": "scipy"}, **kw).summary
    assert a["solver_stats"]["backend"] != b["solver_stats"]["backend"] and a["periods"] == b["periods"] == 12
    assert a["quasi_periodic"]["mode2_window_periods"] == 75 and a["quasi_periodic"]["leakage"] == 0
    for key in ("amplitude", "amplitude_2", "dissipated_energy", "mode2_tip_work", "mode2_drive_work"):
        assert a[key] == pytest.approx(b[key], rel=1e-5), key
    assert a["phase_2_deg"] == pytest.approx(b["phase_2_deg"], abs=1e-3)


def test_setpoint_targets_mode_1(sls):
    r = sls.run({"type": "tapping", "setpoint": 0.8, "cantilever": TWO})
    s = r.summary
    assert s["steady_state"] and s["amplitude"] / A01 == pytest.approx(0.8, abs=1e-5)
    assert s["amplitude_2"] > 0


@pytest.mark.parametrize("cant, message", [
    ({"Q": [220], "free_amplitude": ["100 nm", "2 nm"]}, "needs mode 2"),
    ({"free_amplitude": ["100 nm", "2 nm", "1 nm"]}, "lists 3 amplitudes"),
    ({"free_amplitude": ["100 nm", "2 nm"], "free_amplitude_2": "1 nm"}, "give A_02 once"),
    ({"free_amplitude_2": "-1 nm"}, "free_amplitude_2"),
    ({"free_amplitude_2": "3 N"}, "wrong unit"),
])
def test_bad_bimodal_drives_are_one_clear_error(sls, cant, message):
    with pytest.raises(SpringnetError) as err:
        sls.run({"type": "tapping", "z_c": "80 nm", "cantilever": cant})
    assert message in str(err.value) and "\n" not in str(err.value)


def test_command_line_and_sweep(tmp_path):
    """springnet simulate on a bimodal file: summary.json with the mode-2 observables and their units;
    a sweep over free_amplitude_2 (the list form in the base block) gives a row per A_02."""
    scene = tmp_path / "bimodal.yaml"
    scene.write_text("model: sls\nexperiment:\n  type: tapping\n  z_c: 80 nm\n"
                     "  cantilever: {Q: [220, 450], free_amplitude: [100 nm, 2 nm]}\n")
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, "-m", "springnet", "simulate", str(scene), "--out", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "A2 " in p.stdout and "amplitude_2" in p.stdout and "phase_2_deg" in p.stdout
    s = json.loads((out / "summary.json").read_text())
    assert s["amplitude_2"] > 0 and s["units"]["amplitude_2"] == "m" and s["units"]["phase_2_deg"] == "deg"
    assert s["units"]["mode2_tip_work"] == "J" and s["quasi_periodic"]["mode2_window_periods"] == 627
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("model: sls\nexperiment:\n  type: sweep\n  base:\n    type: tapping\n    z_c: 80 nm\n"
                     "    cantilever: {Q: [220, 450], free_amplitude: [100 nm, 2 nm]}\n"
                     "  vary: {free_amplitude_2: [1 nm, 4 nm]}\n")
    p = subprocess.run([sys.executable, "-m", "springnet", "simulate", str(sweep), "--out", str(tmp_path / "sw"),
                        "-q", "--workers", "1"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    rows = read_csv(tmp_path / "sw" / "sweep.csv")
    assert list(rows["free_amplitude_2"]) == pytest.approx([1e-9, 4e-9])
    # a larger second drive: a larger A_2
    assert rows["amplitude_2"][1] > 2 * rows["amplitude_2"][0]


def test_approach_curve_with_a_bimodal_drive(sls):
    """Approach curves keep mode 2's observables per point (approach.csv)."""
    r = sls.run({"type": "approach", "z_c": {"from": "90 nm", "to": "85 nm", "step": "5 nm"}, "retract": False,
                 "cantilever": TWO})
    table = r.extra_csv["approach.csv"]
    assert len(table["amplitude_2"]) == 2 and all(0 < a < 1.5 * A02 for a in table["amplitude_2"])
    assert r.summary["all_steady"]


@pytest.mark.slow
def test_stiff_network_bimodal_on_radau_equals_solve_ivp():
    """A stiff linear network (an arm of 1 ns) with a bimodal drive: ExpDOP853 carries mode 1's drive only,
    so the run goes to the compiled Radau IIA (its bimodal module); against solve_ivp Radau, one window."""
    m = springnet.from_dict({"name": "w9", "elements": [
        {"type": "spring", "between": ["surface", "ground"], "k": 5.0},
        {"type": "spring", "between": ["surface", "n1"], "k": 10.0},
        {"type": "dashpot", "between": ["n1", "ground"], "c": 1e-8},
        {"type": "spring", "between": ["surface", "n2"], "k": 5.0},
        {"type": "dashpot", "between": ["n2", "ground"], "c": 1e-4}]})
    kw = dict(z_c="75 nm", cantilever={"Q": [220, 450], "free_amplitude_2": "2 nm"}, steady={"max_periods": 100})
    a = m.tapping(solver={"fast_modes": "integrate"}, **kw).summary
    b = m.tapping(solver={"fast_modes": "integrate", "backend": "scipy", "method": "Radau"}, **kw).summary
    assert a["solver_stats"]["method"] == "Radau" and a["solver_stats"]["backend"] == "compiled"
    for key in ("amplitude", "amplitude_2", "dissipated_energy"):
        assert a[key] == pytest.approx(b[key], rel=1e-7), key
    assert a["phase_2_deg"] == pytest.approx(b["phase_2_deg"], abs=1e-5)


def test_phase_of_an_amplitude_below_the_resolution_is_no_number(tmp_path):
    """Issue 17.12: with ``free_amplitude: [100 nm, 0 nm]`` mode 2 is undriven and its projection on its drive
    is A_2 ~ 1e-19 m, below the integration's resolution (the deflections' absolute tolerance, rtol x A_01 =
    1e-16 m): phase_2 is null in summary.json and "—" on the terminal (main printed 76.2 deg); mode 1's
    resolved phase is a number as before."""
    scene = tmp_path / "bimodal0.yaml"
    scene.write_text("model: sls\nexperiment:\n  type: tapping\n  z_c: 80 nm\n"
                     "  cantilever: {Q: [220, 450], free_amplitude: [100 nm, 0 nm]}\n")
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, "-m", "springnet", "simulate", str(scene), "--out", str(out), "-q"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["amplitude_2"] < 1e-9 * A01 and s["phase_2_deg"] is None and s["units"]["phase_2_deg"] == "deg"
    assert 0 < s["phase_deg"] < 90
    line = next(ln for ln in p.stdout.splitlines() if ln.strip().startswith("phase_2 "))
    assert line.split("=")[1].split()[0] == "—", line


@pytest.mark.parametrize("A, resolved", [(1e-17, False), (5e-17, False), (2e-16, True), (1e-7, True)])
def test_the_phase_rule_of_mode_1(A, resolved):
    """The same rule for mode 1 (afm.observables.window_observables): phi_1 is a number only where A_1 is
    above the resolution it is given."""
    from springnet.afm.observables import QI, window_observables
    from springnet.afm.scene import QUADRATURES
    c = Cantilever(k=K, f0=F0, Q=[220], free_amplitude=A01)
    N = 10
    dq = [0.0] * len(QUADRATURES)
    dq[QI["I"]] = dq[QI["K"]] = A * math.pi * N / c.omega_drive / math.sqrt(2)   # A_1 = A, phi_1 = 45 deg
    obs = window_observables(dq, N, c, resolution=1e-9 * A01)
    assert obs["amplitude"] == pytest.approx(A, rel=1e-12)
    assert (obs["phase_deg"] == pytest.approx(45.0)) if resolved else obs["phase_deg"] is None
