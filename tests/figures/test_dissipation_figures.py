"""The paper's statements about the dissipation figures (Figs. 6-10), asserted from computed numbers.

The default run checks each trend on a handful of points (a few seconds each); the coarse grid of
``springnet figures --quick`` behind every statement of docs/validation.md runs with ``-m slow``."""
from __future__ import annotations

import numpy as np
import pytest

from springnet.figures import analysis as an
from springnet.figures.jobs import Job, run_job

from figure_helpers import check_of

EV = an.EV


def E_at(scene, f0, setpoint):
    r = run_job(Job("chain", scene, (("f0", f0),), (setpoint,)))
    assert "error" not in r, r.get("error")
    (row,) = r["rows"]
    assert row["steady_state"] and row["setpoint"] == pytest.approx(setpoint, abs=1e-5)
    return row["dissipated_energy"]


# ----------------------------------------------------------------------------- a few points (default run)
@pytest.mark.parametrize("scene", ["fig6a_kelvin_voigt_sweep", "fig6b_dmt_garcia_sweep"])
def test_dissipation_grows_with_frequency_kv_and_garcia(scene):
    """Fig. 6: Kelvin-Voigt and DMT-García dissipate more at a higher frequency (same setpoint)."""
    assert E_at(scene, 175e3, 0.5) > 2 * E_at(scene, 25e3, 0.5)


def test_nafion_equal_dashpots_dissipation_falls_with_frequency():
    """Fig. 7: with c1 = c2 the Nafion sample dissipates less at a higher frequency."""
    assert E_at("fig7b_nafion_sweep", 175e3, 0.5) < 0.7 * E_at("fig7b_nafion_sweep", 25e3, 0.5)


def test_wiechert_close_to_and_slightly_above_sls():
    """Fig. 9: the SLS that approximates the Wiechert model dissipates a little less."""
    w, s = E_at("fig9a_wiechert_sweep", 75e3, 0.5), E_at("fig9c_sls_sweep", 75e3, 0.5)
    assert s < w < 1.1 * s


def test_snls_dashpot_moves_more_at_low_frequency():
    """Fig. 10c: at 25 kHz the dashpot of the SNLS moves much more than at 175 kHz, and dissipates more."""
    runs = {f: run_job(Job("tap", "fig10c_snls_responses", (("f0", f),))) for f in (25e3, 175e3)}
    travel = {f: float(np.ptp(r["period"]["x_n1"])) for f, r in runs.items()}
    assert travel[25e3] > 2 * travel[175e3]
    assert runs[25e3]["summary"]["dashpot_dissipation"] > runs[175e3]["summary"]["dashpot_dissipation"]


# ----------------------------------------------------------------------------- the coarse grid (slow)
def _grows(E):
    return all(np.all(np.diff(col[np.isfinite(col)]) > 0) for col in E.T)


@pytest.mark.slow
@pytest.mark.parametrize("model", ["kelvin_voigt", "dmt_garcia", "dmt_gotsmann"])
def test_fig6_grows_with_frequency_at_every_setpoint(figure_data, model):
    g = figure_data("fig6")[model]["grid"]
    assert np.isfinite(g["E"]).all()
    assert _grows(g["E"])


@pytest.mark.slow
def test_fig7_falls_with_frequency_no_overlap_peak_moves_left(figure_data):
    d = figure_data("fig7")
    gf, g = d["freq"], d["sp"]
    assert all(np.all(np.diff(col) < 0) for col in gf["E"].T)          # inset: falls at every setpoint
    assert np.all(np.diff(g["E"], axis=0) < 0)                          # b: curves ordered by frequency
    peaks = d["peaks"]
    assert all(p is not None for p in peaks)
    assert all(b < a for a, b in zip(peaks, peaks[1:]))                 # the maximum moves left
    assert check_of("fig7", d, "nafion7_peak_shifts_left").agrees


@pytest.mark.slow
def test_fig8_maximum_in_frequency(figure_data):
    d = figure_data("fig8")
    gf = d["freq"]
    for k in range(len(gf["setpoint"])):
        col = gf["E"][:, k]
        i = int(np.argmax(col))
        assert 0 < i < len(col) - 1, (gf["setpoint"][k], col)            # up, then down again
    g = d["sp"]                                                          # b inset: the setpoint chains
    peaks = [an.argmax_setpoint(g["setpoint"], g["E"][i]) for i in range(len(g["f0"]))]
    assert all(p is not None for p in peaks), peaks                      # a maximum inside at every frequency
    assert all(b < a for a, b in zip(peaks, peaks[1:])), peaks           # ... moving left as f0 rises
    assert check_of("fig8", d, "nafion8_peak_shifts_left").agrees is True


@pytest.mark.slow
def test_fig9_wiechert_close_and_higher(figure_data):
    d = figure_data("fig9")
    for a, b in (("w_sp", "s_sp"), ("w_f", "s_f")):
        W, S = d[a]["E"], d[b]["E"]
        assert np.all(W > S) and np.all(W < 1.15 * S)


@pytest.mark.slow
def test_fig10_low_frequency_larger_loop_deeper_tip(figure_data):
    d = figure_data("fig10")
    fd = sorted(d["fd"], key=lambda r: r["f0"])
    lo, hi = fd[0]["period"], fd[-1]["period"]
    assert an.loop_energy(lo) > an.loop_energy(hi)
    assert np.min(lo["tip"]) < np.min(hi["tip"])
    assert an.fd_minima(lo)["release_tip"] < an.fd_minima(hi)["release_tip"]
    peaks = d["peaks"]
    assert all(p is not None for p in peaks) and all(b < a for a, b in zip(peaks, peaks[1:]))
