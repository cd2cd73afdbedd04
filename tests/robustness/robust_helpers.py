"""Helpers for the robustness tests (a module of its own: two conftest.py files cannot both be imported as
``conftest`` in one session): scenes, the CLI in a real interpreter (in-process: helpers.run_cli), what a
run wrote."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import yaml

from helpers import run_cli  # noqa: F401 - the suite's one (tests/helpers.py), for the tests that import it here

BASE = {"type": "tapping", "z_c": "80 nm", "cantilever": {"Q": [30]}}
VARY = {"f0": ["50 kHz", "75 kHz"], "setpoint": [0.5, 0.8]}


def write_scene(path, vary=None, model="sls", base=None, **top) -> Path:
    """A scene file: ``model`` with a sweep over ``vary`` (default: 2 f0 x 2 setpoints, one mode, Q 30)."""
    data = {"model": model, **top,
            "experiment": {"type": "sweep", "base": base or BASE, "vary": vary or VARY}}
    path = Path(path)
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def write_tapping(path, model="sls", **experiment) -> Path:
    exp = {"type": "tapping", "z_c": "80 nm", "cantilever": {"Q": [30]}, **experiment}
    path = Path(path)
    path.write_text(yaml.safe_dump({"model": model, "experiment": exp}, sort_keys=False))
    return path


def springnet_process(args, cwd, ignore_sigint=True, **kw) -> subprocess.Popen:
    """``python -m springnet ...`` in its own session; with SIGINT ignored, as a background job of a
    non-interactive shell starts it."""
    import signal

    def pre():
        if ignore_sigint:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
    return subprocess.Popen([sys.executable, "-m", "springnet", *[str(a) for a in args]], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, preexec_fn=pre, **kw)


def one_error_line(proc, status=2) -> str:
    """The one ``error:`` line of a command run (helpers.run_cli) that exited with ``status``."""
    assert proc.returncode == status, proc
    assert "Traceback" not in proc.stderr + proc.stdout, proc
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), proc
    return lines[0]


def summary_of(outdir) -> dict:
    return json.loads((Path(outdir) / "summary.json").read_text())


def manifest_of(outdir) -> dict:
    return json.loads((Path(outdir) / ".springnet-run.json").read_text())


def csv_rows(path):
    """The rows of a CSV file as dicts of text by column name (the header's ``[unit]`` removed)."""
    import csv
    from springnet.io.columns import split_header
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    names = [split_header(h)[0] for h in rows[0]]
    return [dict(zip(names, r)) for r in rows[1:]]


def csv_header(path):
    """The header row of a CSV file, as written (``name [unit]``)."""
    with open(path, newline="") as fh:
        return fh.readline().rstrip("\n").split(",")
