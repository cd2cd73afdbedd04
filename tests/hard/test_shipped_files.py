"""Every shipped preset and example, at its shipped parameters, through the command line a user runs:
each finishes with exit 0 and a complete output folder, tapping runs steady, sweeps with every point
steady. (A paper example that does not run as shipped was issue 7's item 2.) Sweeps other than fig6c
are marked slow: `python -m pytest -m slow tests/hard` runs them."""
import json
import time
from pathlib import Path

import pytest

import hard_helpers as hh
from helpers import run_cli

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = sorted(p for p in (REPO / "examples").rglob("*.yaml")   # examples/ and the figure scenes, examples/figures/
                  if "fit" not in p.relative_to(REPO / "examples").parts[:-1])   # (fit files: tests/fit/test_cli.py)
# the default run takes every single-run example and the sweep that failed as shipped on main (fig6c); the
# other sweeps (a few seconds to a minute each) run with -m slow
DEFAULT_SWEEPS = {"fig6c_dmt_gotsmann_sweep"}
# scenes shipped to show that no steady state exists (the paper: a Maxwell sample never reaches one), with
# the reason the run must give
NEVER_STEADY = {"fig1c_maxwell_tapping": "the sample has no recovery (zero static stiffness)"}


def _example(path):
    slow = "type: sweep" in path.read_text() and path.stem not in DEFAULT_SWEEPS
    return pytest.param(path, id=path.stem, marks=[pytest.mark.slow] if slow else [])
PRESETS = sorted(p.stem for p in (REPO / "models").glob("*.yaml"))


def simulate(target, out):
    rc, _, err = run_cli("simulate", target, "--out", out, "--workers", "2")
    return rc, err


def check(label, target, out):
    t0 = time.perf_counter()
    rc, err = simulate(target, out)
    dt = time.perf_counter() - t0
    assert rc == 0, err
    assert "Traceback" not in err
    s = json.loads((out / "summary.json").read_text())
    for name in s["files"]:
        assert (out / name).is_file(), name
    if s["experiment"] == "tapping" and label.split()[-1] in NEVER_STEADY:
        assert s["steady_state"] is False and NEVER_STEADY[label.split()[-1]] in s["steady_state_note"], s
    elif s["experiment"] == "tapping":
        assert s["steady_state"], s.get("steady_state_note")
    if s["experiment"] == "sweep":
        assert s["all_steady"] and not s.get("failed_points"), [r for r in s["runs"] if not r.get("steady_state")]
    hh.record(label, "exit 0, complete, steady" if label.split()[-1] not in NEVER_STEADY else "exit 0, complete, never steady (as the paper says)", s["experiment"], "as shipped", dt, s.get("periods"))


@pytest.mark.parametrize("name", PRESETS)
def test_preset_runs_as_shipped(name, tmp_path, monkeypatch):
    monkeypatch.setenv("SPRINGNET_MAX_WALL_TIME", "120")
    check(f"preset {name}", name, tmp_path / "out")


@pytest.mark.parametrize("path", [_example(p) for p in EXAMPLES])
def test_example_runs_as_shipped(path, tmp_path, monkeypatch):
    # a run's bound; a sweep's covers the whole sweep (its points: 600 s each at most)
    monkeypatch.setenv("SPRINGNET_MAX_WALL_TIME", "1 h" if "type: sweep" in path.read_text() else "120")
    check(f"example {path.stem}", path, tmp_path / "out")
