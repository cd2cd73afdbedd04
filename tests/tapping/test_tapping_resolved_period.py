"""The resolved period of a tapping or prescribed run (``result.period``, springnet.afm.observables.
resolved_period): samples at every contact and release (one row in the phase that ends, one in the
phase that starts, at the same instant, where the gap is 0), and dense samples near the surface, so
that the Kelvin-Voigt impact jump and the adhesion neck are drawn as they are. The extra samples
never change the steps taken: the observables are those of a run without them."""
from __future__ import annotations

import numpy as np
import pytest

from tapping_helpers import A01, BACKEND, run_cached, tapping_experiment, prescribed_experiment
from helpers import run_cli

DENSE_IN_CONTACT = 200          # at least this many samples in contact in the stored period


def _events(P):
    ev = P["event"]
    ends = np.nonzero(ev == 1)[0]
    return [(i, i + 1) for i in ends if i + 1 < ev.size and ev[i + 1] == 2]


@pytest.mark.parametrize("model, c", [("kelvin_voigt", 1e-6), ("sls", None)])
def test_period_has_dense_contact_and_event_samples(model, c):
    r = run_cached(model, tapping_experiment(), set={"c": c} if c else None)
    P = r.period
    T = 1 / 75e3
    t = P["t"]
    assert np.all(np.diff(t) >= 0)
    assert t[-1] - t[0] == pytest.approx(T, rel=1e-6)          # one drive period, the last of the window
    contact = P["contact"] > 0.5
    assert contact.sum() >= DENSE_IN_CONTACT, contact.sum()
    pairs = _events(P)
    kinds = [(bool(contact[i]), bool(contact[j])) for i, j in pairs]
    assert (False, True) in kinds and (True, False) in kinds       # a contact and a release
    for i, j in pairs:
        assert t[i] == t[j]                                        # one instant, two phases
        assert abs(P["gap"][i]) < 1e-6 * A01 and abs(P["gap"][j]) < 1e-6 * A01
        assert P["tip"][i] == pytest.approx(P["tip"][j], abs=1e-15)
    # the uniform grid of the last period is all in there, and the timeseries is untouched
    ts = r.timeseries
    last = ts["t"] >= t[0] - 1e-18
    assert np.isin(ts["t"][last], t).all()
    assert len(ts["t"]) == r.summary["window_periods"] * 400 + 1


def test_kelvin_voigt_impact_jump_is_two_samples_at_contact():
    """The force jumps by -c dz_tip/dt at impact (docs/physics.md §6): the stored period holds the force
    just before (attraction only) and just after (plus the dashpot's reaction) at the contact instant."""
    c = 1e-6
    r = run_cached("kelvin_voigt", tapping_experiment(), set={"c": c})
    P = r.period
    contact = P["contact"] > 0.5
    (i, j), = [(i, j) for i, j in _events(P) if not contact[i] and contact[j]]
    jump = P["force"][j] - P["force"][i]
    assert jump == pytest.approx(c * abs(P["tip_velocity"][i]), rel=1e-8)
    # near the surface the samples are dense: the adhesion neck after release (its width is a0 = 0.2 nm)
    # is resolved by samples a quarter of a0 apart or closer (the 400-per-period grid: ~2 a0 apart)
    (k, _), = [(i, j) for i, j in _events(P) if contact[i] and not contact[j]]
    after = slice(k + 2, k + 40)
    assert np.max(np.diff(P["tip"][after])) < 0.25 * 0.2e-9


def test_extra_samples_do_not_change_the_observables():
    """A run that records samples and extra samples and one that records nothing take the same steps
    (samples are interpolated on the dense output, never stepped to): the same observables, bit for bit."""
    from springnet.experiments.tapping import Tapping, TipRun
    from tapping_helpers import load_model
    model = load_model("sls")
    p = Tapping().parse(tapping_experiment())
    out = []
    for record in (True, False):
        run = TipRun(model, p["cantilever"], p["tip"], p["solver"], p["steady"], p["samples_per_period"])
        summary, ts = run.tapping(p["z_c"], record_samples=record)
        out.append((summary, ts, run.last_period))
    (a, ts_a, per_a), (b, ts_b, per_b) = out
    assert per_a is not None and per_b is None and ts_a and not ts_b
    for key in ("amplitude", "phase_deg", "dissipated_energy", "dashpot_dissipation", "vdw_work", "periods"):
        assert a[key] == b[key], key


@pytest.mark.skipif(BACKEND == "compiled", reason="the prescribed default is the scipy path")
def test_prescribed_taps_resolved_on_the_scipy_path():
    """The prescribed experiment (solve_ivp by default) stores every cycle resolved the same way."""
    r = run_cached("maxwell", prescribed_experiment(cycles=2))
    P = r.period
    contact = P["contact"] > 0.5
    pairs = _events(P)
    assert sum(1 for i, j in pairs if not contact[i] and contact[j]) == 2
    assert sum(1 for i, j in pairs if contact[i] and not contact[j]) == 2
    assert contact.sum() >= 2 * DENSE_IN_CONTACT
    for i, j in pairs:
        assert abs(P["gap"][i]) < 1e-6 * 100e-9


def test_sample_grid_ends_at_the_window_end():
    """The regular grid of a window ends exactly at its end t_a + N T: a last sample rounded one ulp past it
    was never recorded, leaving a row of zeros (F = 0 at z_tip = 0) at the end of the timeseries and the
    resolved period (the stray 125 kHz segment of Fig. 8a)."""
    from types import SimpleNamespace
    from springnet.afm.tiprun import TipRun
    past = 0
    for f0 in np.arange(10e3, 210e3, 5e3):
        run = SimpleNamespace(period=1 / f0, spp=400)
        for k in range(1, 40):
            t_a, N = 7 * k / f0, 5
            times = TipRun._sample_times(run, t_a, N)
            assert times[-1] == t_a + N * run.period and np.all(np.diff(times) > 0)
            past += bool((t_a + np.arange(N * 400 + 1) * (run.period / 400))[-1] > t_a + N * run.period)
    assert past          # the grid as it was computed goes past the end somewhere in this range


def test_simulate_writes_the_resolved_period_and_draws_force_distance_from_it(tmp_path, monkeypatch):
    """Issue 17.13: ``springnet simulate examples/sls_tapping.yaml --plot`` writes the resolved last period as
    period.csv (timeseries.csv's 400 samples per period miss the adhesion minimum: -6.63 nN) and draws
    force_distance.png from it: both reach the minimum -H R / (6 a0^2) = -8.333 nN, the force at release."""
    from pathlib import Path
    from matplotlib.figure import Figure
    from springnet.io.columns import read_csv
    drawn = {}
    real = Figure.savefig

    def record(fig, path, *a, **kw):
        ys = [np.asarray(line.get_ydata(), dtype=float) for ax in fig.axes for line in ax.get_lines()]
        ys = [y for y in ys if y.size]
        drawn[Path(path).name] = min(float(np.min(y)) for y in ys) if ys else None
        return real(fig, path, *a, **kw)

    monkeypatch.setattr(Figure, "savefig", record)
    scene = Path(__file__).resolve().parents[2] / "examples" / "sls_tapping.yaml"
    r = run_cli("simulate", scene, "--out", tmp_path / "out", "--plot", "--quiet")
    assert r.returncode == 0, r
    adhesion = 2e-19 * 10e-9 / (6 * 0.2e-9 ** 2)
    P = read_csv(tmp_path / "out" / "period.csv")
    assert float(np.min(P["force"])) == pytest.approx(-adhesion, rel=1e-6)
    assert {"t", "tip", "force", "tip_velocity", "F_vdw", "indentation", "event", "z1", "x_n1"} <= set(P)
    assert float(np.min(read_csv(tmp_path / "out" / "timeseries.csv")["force"])) > -0.9 * adhesion   # (why)
    assert drawn["force_distance.png"] * 1e-9 == pytest.approx(-adhesion, rel=1e-6)     # drawn in nN
    header = (tmp_path / "out" / "period.csv").read_text().splitlines()[0]
    assert header.startswith("t [s],tip [m],surface [m],force [N],reaction [N],gap [m],contact,tip_velocity [m/s],"
                             "F_vdw [N],indentation [m],event,z1 [m]")
