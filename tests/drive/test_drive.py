"""Mode 1 driven off resonance (docs/physics.md §10): the driven damped oscillator's closed forms, the
free amplitude honoured, the energy balance of mode 1, setpoint targeting, sweeps (the bimodal drive: test_bimodal.py)."""
import math

import pytest

import springnet
from springnet.afm.cantilever import Cantilever
from springnet.errors import SpringnetError

K, F0, Q, A01 = 4.0, 75e3, 220.0, 100e-9


def lag(r, Q=Q):
    """The free phase lag of a driven damped oscillator at w_d = r w_1: atan2(r/Q, 1 - r^2)."""
    return math.degrees(math.atan2(r / Q, 1 - r * r))


@pytest.fixture(scope="module")
def sls():
    return springnet.load("sls")


@pytest.mark.parametrize("fd", [60e3, 73.5e3, 75e3, 76.2e3, 90e3])
def test_free_cantilever_off_resonance(sls, fd):
    """Far from the sample (no attraction), mode 1 is a driven damped oscillator: its amplitude is the
    requested free amplitude (the drive force is chosen for it) and its lag behind the drive
    atan2(c w_d, k - m w_d^2); the drive's work per cycle pi F A sin(phi) is the damping's, and the other
    modes stay at rest."""
    r = sls.tapping(z_c="1 um", cantilever={"Q": [Q, 450, 750], "drive_frequency": fd}, tip={"hamaker": 0})
    s = r.summary
    ratio = fd / F0
    F = K * A01 * math.hypot(1 - ratio ** 2, ratio / Q)
    assert s["cantilever"]["drive_force"] == pytest.approx(F, rel=1e-14)
    assert s["cantilever"]["drive_frequency"] == fd
    assert s["amplitude"] == pytest.approx(A01, rel=1e-9)
    assert s["phase_deg"] == pytest.approx(lag(ratio), abs=1e-7)
    drive = math.pi * F * A01 * math.sin(math.radians(lag(ratio)))
    assert s["mode1_drive_work"] == pytest.approx(drive, rel=1e-7)
    assert s["mode1_damping_loss"] == pytest.approx(drive, rel=1e-7)
    assert abs(s["cleveland_dissipation"]) < 1e-7 * drive and abs(s["virial_estimate"]) < 1e-7 * F * A01
    assert s["steady_state"] and abs(r.timeseries["z2"]).max() < 1e-12 * A01


def test_at_resonance_the_drive_frequency_is_f0():
    """drive_frequency = f0 gives the resonant drive exactly: F = k A_01/Q, lag 90 degrees."""
    c = Cantilever(k=K, f0=F0, Q=[Q], free_amplitude=A01, drive_frequency=F0)
    assert c.drive_force == pytest.approx(K * A01 / Q, rel=1e-14)
    assert math.degrees(c.free_phase) == pytest.approx(90.0, abs=1e-12)
    plain = Cantilever(k=K, f0=F0, Q=[Q], free_amplitude=A01)
    assert plain.f_drive == F0 and plain.drive_force == K * A01 / Q


@pytest.mark.parametrize("fd", [74e3, 76e3])
def test_tapping_off_resonance_energy_balance_and_estimates(sls, fd):
    """Tapping off resonance: E_ts = E_dash + W_vdw, mode 1's drive work = damping + tip work, and the
    generalised Cleveland estimate pi A (F sin phi - m w_1 w_d A/Q) is mode 1's tip work in a one-mode
    scene (no other mode takes energy)."""
    r = sls.tapping(z_c="70 nm", cantilever={"Q": [Q], "drive_frequency": fd})
    s = r.summary
    assert s["steady_state"]
    E = s["dissipated_energy"]
    assert abs(s["energy_balance_residual"]) < 1e-7 * abs(E)
    assert s["mode1_drive_work"] == pytest.approx(s["mode1_damping_loss"] + s["mode1_tip_work"], rel=1e-6)
    assert s["cleveland_dissipation"] == pytest.approx(s["mode1_tip_work"], rel=1e-5)
    assert s["mode1_tip_work"] == pytest.approx(E, rel=1e-6)
    # the virial estimate -(A/2)(F cos phi - (k - m w_d^2) A) is the virial of the harmonic part
    assert s["virial_estimate"] == pytest.approx(s["virial"], rel=1e-2)


def test_setpoint_targeting_off_resonance(sls):
    r = sls.tapping(setpoint=0.7, cantilever={"Q": [Q], "drive_frequency": "74 kHz"})
    s = r.summary
    assert s["setpoint_reached"] and s["setpoint"] == pytest.approx(0.7, abs=1e-6)


def test_drive_frequency_sweep(sls):
    """vary: {drive_frequency: [...]} (or cantilever.drive_frequency) sweeps the drive across resonance."""
    r = sls.sweep({"z_c": "1 um", "cantilever": {"Q": [Q]}, "tip": {"hamaker": 0}},
                  {"drive_frequency": ["74 kHz", "76 kHz"]}, workers=1)
    rows = r.extra_csv["sweep.csv"]
    assert list(rows["drive_frequency"]) == [74e3, 76e3]
    for fd, phi in zip(rows["drive_frequency"], rows["phase_deg"]):
        assert phi == pytest.approx(lag(fd / F0), abs=1e-6)


@pytest.mark.parametrize("cant, message", [
    ({"drive_frequency": "0 Hz"}, "drive_frequency"),
    ({"drive_frequency": "1 GHz"}, "drive_frequency"),
    ({"drive_frequency": "5 nm"}, "wrong unit"),
])
def test_bad_drives_are_one_clear_error(sls, cant, message):
    with pytest.raises(SpringnetError) as err:
        sls.run({"type": "tapping", "z_c": "80 nm", "cantilever": cant})
    assert message in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("fd, z_c, regime", [(74e3, "1 um", "attractive"), (76e3, "1 um", "attractive"),
                                             (150e3, "80 nm", "repulsive")])
def test_regime_is_the_sign_of_the_virial_at_any_drive_frequency(sls, fd, z_c, regime):
    """Issue 18.15: the regime is not phi_1 against 90 degrees (meaningless off resonance: a free cantilever
    lags its drive by 9.6 deg at 74 kHz and 170 deg at 76 kHz) but the sign of the oscillating virial
    <F_ts (z_1 - <z_1>)> (afm.observables.regime): the free cantilever, only attracted, is attractive on both
    sides of resonance; at 150 kHz a tip that pushes 15 nm into the sample (phi_1 = 180 deg) is repulsive."""
    s = sls.tapping(z_c=z_c, cantilever={"Q": [Q, 450, 750], "drive_frequency": fd}).summary
    assert s["regime"] == regime
    if regime == "repulsive":
        assert s["max_indentation"] > 10e-9 and s["max_force"] > 100e-9 and s["phase_deg"] > 170
        assert s["virial"] < 0
    else:
        assert s["contact_fraction"] == 0 and s["virial"] > 0
