"""Issue 18.6: ``springnet warmup`` stopped by SIGTERM or Ctrl-C takes its compiling children along and exits
143 or 130 with one line, as every command (real processes; a copy of the package without its compiled
kernels, as a fresh editable install, so the children are still compiling when the signal comes)."""
import os
import signal
import sys
import time

import pytest

from helpers import package_copy
from robust_helpers import springnet_process

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="signals and /proc: Linux")


def _children(pid):
    from test_signals import _children as children
    return children(pid)


def _alive(pid):
    from test_signals import _alive as alive
    return alive(pid)


@pytest.mark.parametrize("how, status", [("SIGTERM to the process", 143), ("Ctrl-C at the terminal", 130)])
def test_a_stopped_warmup_takes_its_children_along(tmp_path, how, status):
    env = dict(package_copy(tmp_path / "package"), SPRINGNET_CACHE=str(tmp_path / "cache"))
    # a terminal's Ctrl-C goes to the whole foreground process group, with SIGINT not ignored
    proc = springnet_process(["warmup"], cwd=tmp_path, ignore_sigint=False, env=env)
    children = []
    try:
        end = time.monotonic() + 120
        while time.monotonic() < end and len(children) < 2 and proc.poll() is None:
            children = _children(proc.pid)
            time.sleep(0.05)
        assert len(children) == 2, f"no two compiling children: exit {proc.poll()} {proc.communicate()}"
        time.sleep(1.0)                                  # the children are importing, or compiling
        if how.startswith("SIGTERM"):
            os.kill(proc.pid, signal.SIGTERM)
        else:
            os.killpg(proc.pid, signal.SIGINT)           # (springnet_process: the run leads its own group)
        stdout, stderr = proc.communicate(timeout=30)
        end = time.monotonic() + 5
        while time.monotonic() < end and [p for p in children if _alive(p)]:
            time.sleep(0.1)
        assert not [p for p in children if _alive(p)], "the compiling children outlived the command"
    finally:
        for pid in [proc.pid, *children]:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
        proc.wait()
    name = "SIGTERM" if status == 143 else "SIGINT"
    assert proc.returncode == status, stderr
    assert "Traceback" not in stderr + stdout, stderr
    assert stderr.splitlines() == [f"error: interrupted ({name})"], stderr
