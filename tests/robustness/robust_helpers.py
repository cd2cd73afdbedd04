"""Helpers for the robustness tests (a module of its own: two conftest.py files cannot both be imported as
``conftest`` in one session): scenes, the CLI in-process and in a real interpreter, and a fast
stand-in for the tapping engine (for tests about the plumbing around it, not its physics)."""
from __future__ import annotations

import contextlib
import io
import json
import os
import subprocess
import sys
import traceback
from pathlib import Path

import numpy as np
import pytest
import yaml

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


class Proc:
    def __init__(self, returncode, stdout, stderr):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr

    def __repr__(self):
        return f"exit {self.returncode}\n--- stderr ---\n{self.stderr}--- stdout ---\n{self.stdout}"

    @property
    def errors(self):
        return [ln for ln in self.stderr.splitlines() if ln.startswith("error: ")]

    @property
    def warnings(self):
        return [ln for ln in self.stderr.splitlines() if ln.startswith("warning: ")]


def run_cli(*args, cwd=None) -> Proc:
    """``springnet.cli.main`` in-process; an escaping exception shows as the traceback a user would see."""
    from springnet.cli import main
    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    if cwd is not None:
        os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc = main([str(a) for a in args])
            except SystemExit as exc:
                rc = exc.code if isinstance(exc.code, int) else 1
            except BaseException:  # noqa: BLE001 - that is the failure being tested for
                traceback.print_exc()
                rc = 1
    finally:
        os.chdir(old)
    return Proc(rc, out.getvalue(), err.getvalue())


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


def one_error_line(proc: Proc, status=2) -> str:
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
