"""Helpers of the whole suite, importable from every test folder as ``helpers`` (tests/conftest.py puts
tests/ on sys.path): a springnet command run in-process (``run_cli``), a pointwise closeness assertion
with an array tolerance (``assert_close_pointwise``) and a copy of the package without its compiled
kernels (``package_copy``). The folders' own helper modules (``robust_helpers``, ``fuzz_helpers``, ...)
build on these."""
from __future__ import annotations

import contextlib
import io
import os
import shutil
import time
import traceback
import warnings
from pathlib import Path

import numpy as np


class CliRun:
    """One ``springnet`` command run in-process: ``returncode`` (the exit status; ``"escaped"`` when an
    exception escaped ``springnet.cli.main``: its traceback, as a user would see it, then ends ``stderr``,
    and the exception is ``exception``), ``stdout``, ``stderr``, ``python_warnings`` (each Python warning
    raised, ``file:line: Category: message``: a real run would print them on stderr), ``args``, ``seconds``."""

    def __init__(self, args, returncode, stdout, stderr, python_warnings, seconds, exception=None):
        self.args, self.returncode, self.stdout, self.stderr = list(args), returncode, stdout, stderr
        self.python_warnings, self.seconds, self.exception = list(python_warnings), seconds, exception

    @property
    def errors(self):
        return [ln for ln in self.stderr.splitlines() if ln.startswith("error: ")]

    @property
    def warnings(self):
        return [ln for ln in self.stderr.splitlines() if ln.startswith("warning: ")]

    def __iter__(self):
        """``rc, out, err = run_cli(...)``."""
        return iter((self.returncode, self.stdout, self.stderr))

    def __repr__(self):
        return (f"exit {self.returncode}\n--- stderr ---\n{self.stderr}--- stdout ---\n{self.stdout}"
                + ("--- python warnings ---\n" + "\n".join(self.python_warnings[:5]) if self.python_warnings else ""))


def warning_text(w) -> str:
    return f"{Path(w.filename).name}:{w.lineno}: {w.category.__name__}: {w.message}"


def run_cli(*args, cwd=None) -> CliRun:
    """``springnet.cli.main(args)`` in-process (from ``cwd`` if given), stdout, stderr and Python warnings
    captured; argparse's SystemExit is its status, any other exception (a BaseException too: a test's
    time bound) is caught and reported (``returncode`` ``"escaped"``), never raised."""
    from springnet.cli import main
    args = [str(a) for a in args]
    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    exception = None
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if cwd is not None:
            os.chdir(cwd)
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                try:
                    rc = main(args)
                except SystemExit as exc:          # argparse
                    rc = exc.code if isinstance(exc.code, int) else 1
        except BaseException as exc:  # noqa: BLE001 - that is the failure being looked for
            err.write(traceback.format_exc())
            rc, exception = "escaped", exc
        finally:
            os.chdir(old)
    return CliRun(args, rc, out.getvalue(), err.getvalue(), [warning_text(w) for w in caught],
                  time.perf_counter() - t0, exception)


def assert_close_pointwise(actual, expected, rtol, atol, what=""):
    """assert |actual - expected| <= rtol |expected| + atol at every point, ``atol`` a number or an array
    (a tolerance of its own at each point); the message names the first point off and the worst one."""
    actual = np.asarray(actual, float)
    expected = np.asarray(expected, float)
    assert actual.shape == expected.shape, (what, actual.shape, expected.shape)
    err = np.abs(actual - expected)
    bad = ~(err <= rtol * np.abs(expected) + atol)
    if bad.any():
        i = np.flatnonzero(bad)
        rel = err[bad] / np.maximum(np.abs(expected[bad]), 1e-300)
        raise AssertionError(
            f"{what}: {bad.sum()}/{bad.size} points off; first at index {i[0]}: got "
            f"{actual[i[0]]!r}, expected {expected[i[0]]!r}; worst relative error {rel.max():.3g}")


PACKAGE = Path(__file__).resolve().parents[1] / "springnet"


def package_copy(dst, kernels="empty") -> dict:
    """A copy of the springnet package in the folder ``dst`` (``dst``/springnet: its files, none of its
    ``__pycache__`` folders, so none of the integrators the package's cache holds) and the environment
    that runs it (PYTHONPATH=``dst``, NUMBA_DISABLE_JIT unset): a fresh install's kernels, for a process
    that must compile them. ``kernels`` "empty": the package can hold its kernels (an editable install
    before ``springnet warmup``); "unwritable": it cannot (a file where springnet/solver/__pycache__
    would be, as a system-wide install's folder that the user cannot write)."""
    dst = Path(dst)
    shutil.copytree(PACKAGE, dst / "springnet", ignore=shutil.ignore_patterns("__pycache__"))
    if kernels == "unwritable":
        (dst / "springnet" / "solver" / "__pycache__").write_text("not a folder: the package cannot be written")
    elif kernels != "empty":
        raise ValueError(kernels)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_DISABLE_JIT"}
    env["PYTHONPATH"] = str(dst)
    return env
