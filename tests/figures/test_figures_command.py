"""``springnet figures``: a cheap panel end to end (PNG, SVG and CSV written), the validation page, and
bad input in one line."""
from __future__ import annotations

import contextlib
import csv
import io

from springnet.cli import main
from springnet.figures import FIGURES, panels, select
from springnet.figures.jobs import scene_path, scenes_dir


def cli(*args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(args))
    return rc, out.getvalue(), err.getvalue()


def test_quick_fig3_writes_png_svg_csv_and_validation(tmp_path):
    out = tmp_path / "figs"
    val = tmp_path / "validation.md"
    rc, stdout, err = cli("figures", "--quick", "--only", "fig3", "--out", str(out), "--workers", "1",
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


def test_unknown_figure_is_one_line():
    rc, out, err = cli("figures", "--only", "fig11")
    assert rc == 2
    assert err.count("\n") == 1 and "no figure 'fig11'" in err and "fig10" in err


def test_bad_workers_is_one_line(tmp_path):
    rc, out, err = cli("figures", "--only", "fig3", "--workers", "0", "--out", str(tmp_path / "x"))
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
