"""``springnet figures``: a cheap panel end to end (PNG, SVG and CSV written), the validation page, and
bad input in one line."""
from __future__ import annotations

import csv

import pytest

from springnet import figures
from springnet.figures import FIGURES, is_output, panels, select
from springnet.figures.jobs import scene_path, scenes_dir
from helpers import run_cli


def test_quick_fig3_writes_png_svg_csv_and_validation(tmp_path):
    out = tmp_path / "figs"
    val = tmp_path / "validation.md"
    rc, stdout, err = run_cli("figures", "--quick", "--only", "fig3", "--out", str(out), "--workers", "1",
                          "--validation", str(val))
    assert rc == 0, err
    assert "Traceback" not in err
    png, svg = out / "fig3.png", out / "fig3.svg"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert svg.read_text().lstrip().startswith(("<?xml", "<svg"))
    with open(out / "fig3b_sls_relaxation.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:2] == ["t [s]", "force [N]"]
    forces = [float(r[1]) for r in rows[1:]]
    assert max(forces) == 75e-9 or abs(max(forces) - 75e-9) < 1e-15      # the SLS peak, computed
    text = val.read_text()
    assert "| 3 | b | SLS: a restoring force of 75 nN" in text and "agrees" in text
    assert "figures: 1 of 1 figures (quick grid)" in stdout
    # the page names the command that ran (issue 17: not the full command)
    assert f"    springnet figures --validation {val} --quick --only fig3 --out {out}\n" in text
    # every file the run wrote is one is_output() names (the rule --validation is refused by)
    assert sorted(p.name for p in out.iterdir()) and all(is_output(p.name, ["fig3"]) for p in out.iterdir())


@pytest.mark.parametrize("only", ["", ",", " , "])
def test_only_that_names_no_figure_is_refused(only, tmp_path):
    rc, out, err = run_cli("figures", "--only", only, "--out", str(tmp_path / "x"))
    assert rc == 2 and err.count("\n") == 1 and err.startswith("error: --only"), err
    assert "names no figure" in err and "fig1, fig2" in err and "figS3" in err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("name, only", [("fig1.png", None), ("fig3.svg", "fig3"),
                                        ("fig3b_sls_relaxation.csv", "3"), ("figS1.png", "S1")])
def test_validation_path_that_is_one_of_the_runs_files_is_refused(name, only, tmp_path):
    out = tmp_path / "fv"
    args = ["figures", "--validation", str(out / name), "--out", str(out)] + (["--only", only] if only else [])
    rc, stdout, err = run_cli(*args)
    assert rc == 2 and err.count("\n") == 1, err
    assert f"--validation {out / name}" in err and "one of this run's figure files" in err, err
    assert not out.exists()


def test_validation_path_beside_the_figures_is_welcome():
    assert not is_output("validation.md", list(FIGURES)) and not is_output("fig10.png", ["fig1"])
    assert is_output("fig10_x.csv", ["fig10"]) and not is_output("fig10_x.csv", ["fig1"])


@pytest.mark.parametrize("where", ["draw", "svg"])
def test_a_figure_stopped_while_written_leaves_none_of_its_files(where, tmp_path, monkeypatch):
    """Issue 18, item 23: SIGINT while fig3 is written (its tables are, its PNG is) leaves no fig3 file."""
    import matplotlib.figure

    def stop(*a, **kw):
        raise KeyboardInterrupt
    if where == "draw":
        monkeypatch.setattr(FIGURES["fig3"], "draw", stop)
    else:
        real = matplotlib.figure.Figure.savefig
        monkeypatch.setattr(matplotlib.figure.Figure, "savefig",
                            lambda self, fh, format=None, **kw: stop() if format == "svg" else real(self, fh, format=format, **kw))
    out = tmp_path / "figs"
    out.mkdir()
    with pytest.raises(KeyboardInterrupt):
        figures.compute(["fig3"], quick=True, workers=1, outdir=out)
    assert sorted(p.name for p in out.iterdir()) == [], "a figure's files are written all together or not at all"


def test_unknown_figure_is_one_line():
    rc, out, err = run_cli("figures", "--only", "fig11")
    assert rc == 2
    assert err.count("\n") == 1 and "no figure 'fig11'" in err and "fig10" in err


def test_bad_workers_is_one_line(tmp_path):
    rc, out, err = run_cli("figures", "--only", "fig3", "--workers", "0", "--out", str(tmp_path / "x"))
    assert rc == 2 and err.count("\n") == 1 and "--workers" in err


def test_selection_spellings():
    assert select("fig7") == ["fig7"]
    assert select("7,fig08, S1") == ["fig7", "fig8", "figS1"]
    assert select(None) == list(FIGURES)


def test_every_scene_of_the_registry_exists_and_every_scene_is_used():
    """The registry runs every scene of examples/figures/ (and nothing else)."""
    used = set()
    for fid, fig in FIGURES.items():
        for quick in (False, True):
            for name, jobs in fig.jobs(quick).items():
                for j in jobs:
                    assert scene_path(j.scene).is_file()
                    used.add(j.scene)
    shipped = {p.stem for p in scenes_dir().glob("*.yaml")}
    assert used == shipped, (shipped - used, used - shipped)
    assert panels.ORDER == list(FIGURES)
