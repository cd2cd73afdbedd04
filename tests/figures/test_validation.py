"""docs/validation.md graded honestly: three verdicts (agrees, partly, differs) each by a stated rule, the
rows that test the model's own definitions apart and out of the count, every row naming the dissipation
it measures and the runs behind it, the paper's 10-200 kHz range, the statements the paper makes that
the page used to miss, and a0 stated as springnet's choice."""
from __future__ import annotations

import re

import numpy as np
import pytest

from springnet import figures
from springnet.figures import FIGURES, statements as st
from springnet.figures.jobs import scene_experiment, scenes_dir
from springnet.figures.panels import VERDICTS, Check
from springnet.figures.validation import adhesion_text, counts, render

kHz = 1e3
F = np.array([10, 25, 50, 75, 100, 125, 150, 175, 200]) * kHz


def _grid(E, f=F, sp=(0.2, 0.4)):
    E = np.asarray(E, dtype=float)
    return {"f0": np.asarray(f, dtype=float), "setpoint": np.asarray(sp, dtype=float), "E": E, "A": np.full_like(E, np.nan)}


def _falling_from(i, n=len(F)):
    """A column rising to index i and falling after it."""
    return np.array([10.0 + k if k <= i else 10.0 + i - 2 * (k - i) for k in range(n)])


# ----------------------------------------------------------------------------- the rules
@pytest.mark.parametrize("peak, want", [(3, "agrees"), (1, "partly"), (7, "partly"), (0, "differs"), (8, "differs")])
def test_maximum_inside_the_range_rests_on_more_than_one_point(peak, want):
    """'Low at both extremes' (Figs. 8a, 9b/d, 10a insets): a maximum with a single lower point on one side
    (the 10 kHz point below a maximum at 25 kHz, E_ts falling after it) is only partly the statement."""
    col = _falling_from(peak)
    c = st.inner_maximum(_grid(np.column_stack([col, col])), "low at both extremes", "fig10", "a inset", "k")
    assert c.verdict == want
    if want == "partly" and peak == 1:
        assert "single 10 kHz point below it" in c.reason and "falls at every step to 200 kHz" in c.reason
    assert c.measure == "E_ts" and "9 frequencies 10–200 kHz" in c.grid


def _fig8_data(down_at_low):
    sp = np.array([0.1, 0.2, 0.3, 0.5, 0.7, 0.9])
    f = np.array([25, 75, 125, 175]) * kHz
    E = np.array([[5.0] * 6, [9.0] * 6, [7.0] * 6, [6.0] * 6])
    if not down_at_low:
        E[3, 0] = 9.5                                   # the setpoint below 0.15 rises from 75 to 175 kHz
    g = _grid(E, f, sp)
    gf = _grid(np.column_stack([_falling_from(3)] * 2))
    return {"freq": gf, "sp": g, "peaks": [None] * 4}


@pytest.mark.parametrize("down_at_low, want", [(True, "partly"), (False, "agrees")])
def test_fig8b_exception_below_0_15_must_be_reproduced(down_at_low, want):
    (c,) = [c for c in st.fig8(_fig8_data(down_at_low)) if c.key == "nafion8_down_75_175"]
    assert c.verdict == want
    if want == "partly":
        assert "exception is not reproduced" in c.reason


def test_fig8b_maximum_near_75kHz_is_read_on_the_inset_grid():
    (c,) = [c for c in st.fig8(_fig8_data(True)) if c.key == "nafion8_peak_near_75kHz"]
    assert "a inset's chains" in c.grid and "10–200 kHz" in c.grid


def test_minima_invisible_at_figure_scale_are_partly(figure_data):
    """Fig. S3: minima 0.07-0.09 nm apart in curves 1-2 nm wide are seen only in the zoom: partly."""
    d = figure_data("figS3")
    (c,) = [c for c in figures.checks("figS3", d) if c.key == "wiechert_like_sls"]
    seps = [d[k]["minima"]["separation"] for k in ("wiechert", "sls")]
    assert max(seps) < 0.1e-9 and c.verdict == "partly" and "zoom" in c.reason


def test_every_row_has_a_verdict_a_rule_and_its_runs(figure_data):
    for fid in FIGURES:
        for c in figures.checks(fid, figure_data(fid)):
            assert c.verdict in VERDICTS and c.rule.startswith("agrees "), c.key
            assert c.grid, c.key
            if re.search(r"dissipat(ion|es|ed)", c.statement.lower()) and c.kind == "statement":
                assert c.measure, c.key                 # E_ts, E_dash or both
    with pytest.raises(ValueError):
        Check("fig1", "b", "x", "y", "agree")


def test_model_definitions_are_consistency_checks_out_of_the_count(figure_data):
    ids = ["fig2", "fig3", "fig4"]
    checks = {f: figures.checks(f, figure_data(f)) for f in ids}
    kinds = {c.key: c.kind for cs in checks.values() for c in cs}
    for key in ("kv_impact_jump", "kv_jump_at_contact", "nafion_rate_follows_c1", "static_one_minimum"):
        assert kinds[key] == "consistency"
    n = counts(checks, ids)
    assert n["consistency"] == 4 and sum(n[v] for v in VERDICTS) == sum(k == "statement" for k in kinds.values())
    page = render(ids, checks, quick=True)
    main, rest = page.split("## Consistency checks", 1)
    assert "magnitude c_d × v" not in main and "magnitude c_d × v" in rest
    assert f"{sum(n[v] for v in VERDICTS)} statements: {n['agrees']} agree, {n['partly']} partly, {n['differs']} differ" in page


def test_dissipation_ambiguous_rows_show_e_ts_and_e_dash(figure_data):
    """Fig. 10c 'dissipates more': E_ts and E_dash of the same runs side by side, with W_vdw, E_ts = E_dash + W_vdw."""
    d = figure_data("fig10")
    (c,) = [c for c in figures.checks("fig10", d) if c.key == "snls_more_dissipation_at_low_f"]
    assert c.measure == "E_ts and E_dash" and "E_ts " in c.measured and "E_dash " in c.measured and "W_vdw" in c.measured
    for r in d["resp"]:
        s = r["summary"]
        assert s["dissipated_energy"] == pytest.approx(s["dashpot_dissipation"] + s["vdw_work"], rel=1e-6, abs=1e-22)
    page = render(["fig10"], {"fig10": figures.checks("fig10", d)}, quick=True)
    assert "E_ts = E_dash + W_vdw" in page and "acts on the tip alone" in page


def test_the_statements_the_page_missed_are_there(figure_data):
    keys = {c.key for fid in FIGURES for c in figures.checks(fid, figure_data(fid))}
    for key in ("wiechert_low_at_extremes", "sls_low_at_extremes", "wiechert_peak_shifts_left", "sls_peak_shifts_left",
                "snls_similar_to_sls", "dashpot_constant_dependence", "maxwell_no_steady_tapping",
                "maxwell_hysteresis_loop"):
        assert key in keys, key


def test_maxwell_never_steady_and_loops_dissipate(figure_data):
    d = figure_data("fig1")
    assert d["tapping"]["steady_state"] is False and d["tapping"]["surface_drift_per_period"] < 0
    assert all(e > 0 for e in d["loops"]) and len(d["loops"]) == 3


# ----------------------------------------------------------------------------- the paper's range, a0
def test_fig6_insets_on_the_papers_10_to_200_kHz():
    for quick in (False, True):
        for slot, jobs in FIGURES["fig6"].jobs(quick).items():
            if slot.endswith("_fd"):
                continue
            f = sorted(dict(j.given)["f0"] for j in jobs)
            assert f[0] == 10e3 and f[-1] == 200e3, (slot, quick, f)


def test_every_scene_with_a_tip_says_a0_is_springnets_choice():
    for path in sorted(scenes_dir().glob("*.yaml")):
        exp = scene_experiment(path.stem)
        block = exp.get("base", {}) if exp.get("type") == "sweep" else exp
        if block.get("type") in ("tapping", "prescribed"):
            assert "a0 = 0.2 nm is springnet's choice" in " ".join(path.read_text().split()), path.name


def test_page_computes_the_adhesion_of_the_scenes_tip():
    text = adhesion_text()
    want = -2e-19 * 10e-9 / (6 * (0.2e-9) ** 2)
    assert f"{want * 1e9:.3g} nN" in text.replace("−", "-")
