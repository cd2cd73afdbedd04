"""The layout of every figure and plot, checked from the artists as drawn (springnet.layout.problems):
no two texts overlap, no text crosses a frame, no legend covers more than 3 % of its axes' data points or
overlaps another axes, no inset covers more than 3 % of its host's data points. On every figure of
``springnet figures --quick`` (the session's computed data, shared with the other figure tests), every
plot ``simulate --plot`` makes (one scene per experiment kind) and the plots of ``fit --plot`` (with
sigma columns: error bars); and what a reader needs of each plot (the surface on an axis of its own,
force-distance curves zoomed on the contact, every curve of a sweep told apart)."""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from springnet import layout
from springnet.figures import FIGURES
from springnet.figures.draw import STYLE, plt
from helpers import run_cli

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


# ----------------------------------------------------------------------------- the check can fail
def _fig():
    return plt().subplots(figsize=(4, 3))


def test_check_finds_overlapping_texts_and_texts_across_a_frame():
    fig, ax = _fig()
    ax.plot([0, 1], [0, 1])
    ax.text(0.5, 0.5, "one label", transform=ax.transAxes)
    ax.text(0.52, 0.5, "another label", transform=ax.transAxes)
    ax.text(0.95, 0.2, "runs out of the frame", transform=ax.transAxes)
    found = layout.problems(fig)
    assert any("'one label' overlaps text 'another label'" in p for p in found), found
    assert any("'runs out of the frame' crosses the frame" in p for p in found), found


def test_check_counts_a_drawn_line_not_its_vertices():
    """A straight line of two vertices under a legend: resampled every 2 px, the legend covers part of it."""
    fig, ax = _fig()
    ax.plot([0, 1], [0.5, 0.5], label="a long horizontal line")
    ax.set_ylim(0, 1)
    ax.legend(loc="center")
    found = layout.problems(fig)
    assert any("the legend of axes 0" in p and "covers" in p for p in found), found


def test_check_finds_an_inset_over_the_data_and_a_legend_over_an_inset():
    fig, ax = _fig()
    x = np.linspace(0, 1, 50)
    ax.plot(x, x, label="rising")
    ia = ax.inset_axes((0.3, 0.3, 0.4, 0.4))
    ia.plot(x, x ** 2)
    ax.legend(loc="center")
    found = layout.problems(fig)
    assert any(p.startswith("inset 1") and "covers" in p for p in found), found
    assert any("overlaps inset 1" in p for p in found), found


def test_check_passes_a_clean_figure():
    fig, ax = _fig()
    ax.plot([0, 1], [0, 1], label="line")
    ax.set(xlabel="x (nm)", ylabel="y (nN)", ylim=(0, 2))
    ax.legend(loc="upper left")
    fig.tight_layout()
    assert layout.problems(fig) == []


# ----------------------------------------------------------------------------- every figure (quick grid)
@pytest.mark.parametrize("fid", list(FIGURES))
def test_figure_layout(figure_data, fid):
    with plt().rc_context(STYLE):
        fig = FIGURES[fid].draw(figure_data(fid))
        found = layout.problems(fig)
        plt().close(fig)
    assert found == [], f"{fid}: " + "; ".join(found)


def test_schematic_panels_are_drawn_from_the_presets(figure_data):
    """Figs. 1a, 2a, 3a/c/e and 5a: the model's schematic (springnet.diagram) inside the figure, every
    element of the preset labelled with its value."""
    import springnet
    want = {"fig1": ["maxwell"], "fig2": ["kelvin_voigt"], "fig3": ["sls", "wiechert", "nafion"], "fig5": ["snls"]}
    with plt().rc_context(STYLE):
        for fid, presets in want.items():
            fig = FIGURES[fid].draw(figure_data(fid))
            texts = " | ".join(t.get_text() for ax in fig.axes for t in ax.texts)
            for name in presets:
                net = springnet.load(name).network
                for el in net.elements:
                    assert f"{el.label} = " in texts or el.type == "dmt", (fid, name, el.label)
            plt().close(fig)


def test_figures_png_at_200_dpi_or_more():
    from springnet.figures.draw import PNG_DPI
    assert PNG_DPI >= 200


# ----------------------------------------------------------------------------- simulate --plot
SCENES = {
    "relaxation": "model: sls\nexperiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us, "
                  "points: 40}\n",
    "creep": "model: sls\nexperiment: {type: creep, force: -35 nN, duration: 30 us, points: 30}\n",
    "dynamic": "model: wiechert\nexperiment: {type: dynamic, f_min: 1 Hz, f_max: 1 MHz, points: 20}\n",
    "prescribed": "model: maxwell\nexperiment: {type: prescribed, z_c: 80 nm, amplitude: 100 nm, frequency: 25 kHz, "
                  "cycles: 2, samples_per_period: 200}\n",
    "tapping": "model: nafion\nexperiment: {type: tapping, setpoint: 0.7, cantilever: {Q: [100]}, steady: {window: 4}, "
               "samples_per_period: 100}\n",
    "sweep": "model: sls\nexperiment:\n  type: sweep\n  base: {type: tapping, z_c: 80 nm, cantilever: {Q: [40]}}\n"
             "  vary: {f0: [60 kHz, 90 kHz], setpoint: [0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, "
             "0.9]}\n",
    "ramp": "model: sls\nexperiment: {type: ramp, from: 10 nm, to: -3 nm, velocity: 5 um/s, points: 100}\n",
    "ramp_sweep": "model: sls\nexperiment:\n  type: sweep\n  base: {type: ramp, from: 10 nm, to: -3 nm, points: 100}\n"
                  "  vary: {velocity: [1 um/s, 10 um/s, 100 um/s]}\n",
    "approach": "model: dmt_garcia\nexperiment: {type: approach, z_c: {from: 3 nm, to: 1 nm, step: 0.5 nm}, "
                "cantilever: {Q: [220], free_amplitude: 2 nm}}\n",
    # a material (docs/physics.md §14): its bench plots and its indentation ramps
    "material_relaxation": f"model: {EXAMPLES / 'hydrogel_indentation.yaml'}\nexperiment: {{type: relaxation, "
                           "strain: 0.01, duration: 50 ms, points: 40}\n",
    "material_dynamic": f"model: {EXAMPLES / 'hydrogel_indentation.yaml'}\nexperiment: {{type: dynamic, "
                        "f_min: 0.1 Hz, f_max: 10 kHz, points: 20}\n",
    "indentation": f"model: {EXAMPLES / 'hydrogel_indentation.yaml'}\nexperiment: {{type: ramp, from: 1 um, to: -2 um, "
                   "velocity: 10 um/s, dwell: 0.1 s, cantilever: {k: 0.5 N/m}, indenter: {shape: cone, "
                   "half_angle: 35 deg}, points: 200}\n",
    "indentation_sweep": f"model: {EXAMPLES / 'hydrogel_indentation.yaml'}\nexperiment:\n  type: sweep\n"
                         "  base: {type: ramp, from: 1 um, to: -2 um, cantilever: {k: 0.5 N/m}, indenter: {shape: "
                         "sphere, R: 5 um}, points: 150}\n  vary: {velocity: [1 um/s, 100 um/s]}\n",
}
PLOTS = {"material_relaxation": ["relaxation.png"], "material_dynamic": ["dynamic.png"], "indentation": ["ramp.png"],
         "indentation_sweep": ["ramp_sweep.png"], "relaxation": ["relaxation.png"], "creep": ["creep.png"], "dynamic": ["dynamic.png"],
         "prescribed": ["prescribed.png"], "tapping": ["force_distance.png", "period.png"],
         "sweep": ["dissipation_vs_setpoint.png", "dissipation_vs_frequency.png", "force_distance_curves.png"],
         "ramp": ["ramp.png"], "ramp_sweep": ["ramp_sweep.png"], "approach": ["approach.png"]}


@pytest.fixture(scope="module")
def simulated(tmp_path_factory, simulate_scenes):
    """The layout check of every plot of every scene: {kind: {file name: problems}} (``figures``: the figures)."""
    done = simulate_scenes(SCENES, tmp_path_factory.mktemp("plots"), plot=True)
    return {kind: watched for kind, (_, _, _, watched) in done.items()}


@pytest.mark.parametrize("kind", list(SCENES))
def test_simulate_plot_layout(simulated, kind):
    found = simulated[kind]
    assert sorted(found) == sorted(PLOTS[kind])
    bad = {name: p for name, p in found.items() if p}
    assert not bad, bad


def _lines(ax):
    return [ln for ln in ax.lines if len(ln.get_xdata())]


def test_period_plot_gives_the_surface_its_own_axis(simulated):
    """period.png: the surface and the network's nodes on an axis scaled to them, not on the tip's."""
    fig = simulated["tapping"].figures["period.png"]
    (ax,) = [a for a in fig.axes if any(ln.get_label() == "surface" for ln in a.lines)]
    labels = {ln.get_label() for ln in ax.lines}
    assert labels >= {"surface", "x_A", "x_B"} and "tip" not in labels
    ys = np.concatenate([np.asarray(ln.get_ydata(), float) for ln in _lines(ax)])
    lo, hi = ax.get_ylim()
    assert hi - lo < 3 * np.ptp(ys)                    # the axis spans the surface's nanometres


def test_sweep_curves_zoomed_on_the_contact_and_told_apart(simulated):
    """force_distance_curves.png: zoomed on where the force acts (not the tip's whole swing); more curves
    than a legend holds get a colour bar for one vary name and line styles (in a legend) for the other."""
    fig = simulated["sweep"].figures["force_distance_curves.png"]
    ax = next(a for a in fig.axes if a.get_xlabel().startswith("tip"))
    lo, hi = ax.get_xlim()
    tips = np.concatenate([np.asarray(ln.get_xdata(), float) for ln in _lines(ax)])
    assert hi - lo < 0.25 * np.ptp(tips)
    bars = [a for a in fig.axes if a is not ax]
    assert len(bars) == 1 and bars[0].get_ylabel() == "setpoint"          # the colour bar
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["f0 = 60 kHz", "f0 = 90 kHz"]
    styles = {(ln.get_color() if isinstance(ln.get_color(), str) else tuple(ln.get_color()), ln.get_linestyle())
              for ln in _lines(ax)}
    assert len(styles) == 26                                               # every curve its own look


def test_approach_plot_shows_an_approach_under_an_identical_retract(simulated):
    fig = simulated["approach"].figures["approach.png"]
    for ax in fig.axes:
        app = [ln for ln in ax.lines if ln.get_label() == "approach"]
        ret = [ln for ln in ax.lines if ln.get_label() == "retract"]
        assert app and ret
        assert app[0].get_linestyle() != ret[0].get_linestyle()
        assert ret[0].get_markerfacecolor() == "none"                      # open markers: the approach shows


def test_ramp_sweep_plot_has_one_legend_for_both_axes(simulated):
    fig = simulated["ramp_sweep"].figures["ramp_sweep.png"]
    texts = [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("hysteresis_energy") for t in texts) and any(t.startswith("adhesion_force") for t in texts)
    cmap_end = plt().get_cmap("viridis")(1.0)
    colors = [tuple(ln.get_color()) for ax in fig.axes for ln in _lines(ax) if not isinstance(ln.get_color(), str)]
    assert colors and cmap_end not in colors                               # no pale yellow curve


# ----------------------------------------------------------------------------- fit --plot
def test_fit_plot_layout_and_error_bars(tmp_path):
    """The fit of a relaxation whose file gives a sigma column: data with error bars, fit, residuals
    with error bars; the layout clean."""
    rows = (EXAMPLES / "fit" / "relaxation.csv").read_text().splitlines()
    head = [r for r in rows if r.startswith("#")]
    data = [r for r in rows if r and not r.startswith("#")]
    lines = head + [data[0] + ",sigma_force [nN]"] + [f"{r},0.4" for r in data[1:]]
    (tmp_path / "relaxation.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "fit.yaml").write_text(
        "model: sls\nfit:\n  free: {k_e: [0.1 N/m, 100 N/m], k: [0.1 N/m, 100 N/m], c: [1e-7 N*s/m, 1e-2 N*s/m]}\n"
        "  data:\n    - {file: relaxation.csv, experiment: {type: relaxation, displacement: -5 nm, t_step: 0 s}}\n")
    with layout.watch() as found:
        rc, _, err = run_cli("fit", tmp_path / "fit.yaml", "--out", tmp_path / "out", "--plot", "-q")
    assert rc == 0, err
    assert list(found) == ["fit_1_relaxation.png"] and found["fit_1_relaxation.png"] == []
    fig = found.figures["fit_1_relaxation.png"]
    from matplotlib.container import ErrorbarContainer
    bars = [c for ax in fig.axes for c in ax.containers if isinstance(c, ErrorbarContainer)]
    assert len(bars) == 2                                                  # data and residuals
    assert "data ± sigma" in [t.get_text() for t in fig.axes[0].get_legend().get_texts()]


def test_fit_example_plots_layout(tmp_path):
    """The shipped SLS example (relaxation and creep, no sigma columns): points without error bars."""
    for name in ("sls.yaml", "relaxation.csv", "creep.csv"):
        shutil.copy(EXAMPLES / "fit" / name, tmp_path / name)
    with layout.watch() as found:
        rc, _, err = run_cli("fit", tmp_path / "sls.yaml", "--out", tmp_path / "out", "--plot", "-q")
    assert rc == 0, err
    assert sorted(found) == ["fit_1_relaxation.png", "fit_2_creep.png"]
    assert all(p == [] for p in found.values()), found
