"""Defect 3: SIGINT and SIGTERM stop a run at once and keep what is finished; SIGKILL of the main
process takes the pool's workers with it. Real processes, started the way a background job of a
non-interactive shell starts them (own session, SIGINT ignored)."""
import os
import signal
import sys
import time
from pathlib import Path

import pytest

from helpers import run_cli
from robust_helpers import csv_rows, manifest_of, springnet_process, summary_of, write_scene, write_tapping

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="signals and /proc: Linux")

# two chains of 8 points: plenty left to do when the first point is stored
VARY = {"f0": ["50 kHz", "75 kHz"], "setpoint": [0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2]}
START_TIMEOUT = 300          # a cold kernel cache compiles first (~20 s per worker)


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _children(pid):
    try:
        import psutil
        return [p.pid for p in psutil.Process(pid).children()]
    except ImportError:
        pass
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(d.name))
    return out


def _with_cmdline(text):
    found = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit() and int(d.name) != os.getpid():
            try:
                cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            except OSError:
                continue
            if text in cmd and _alive(int(d.name)):
                found.append(int(d.name))
    return found


def _wait_for(cond, timeout, proc=None, what=""):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"the run ended before {what}: exit {proc.returncode}\n{proc.communicate()}")
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _cleanup(proc, out):
    for pid in [proc.pid] + _with_cmdline(str(out)):
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass
    proc.wait()


def _sweep(tmp_path, sig):
    scene = write_scene(tmp_path / "sweep.yaml", vary=VARY)
    out = tmp_path / "out"
    proc = springnet_process(["simulate", scene, "--workers", "2", "--out", out], cwd=tmp_path)
    try:
        _wait_for(lambda: any((out / "points").glob("point-*.json")), START_TIMEOUT, proc, "a stored point")
        workers = _children(proc.pid)
        t0 = time.monotonic()
        os.kill(proc.pid, sig)
        stdout, stderr = proc.communicate(timeout=60)
        took = time.monotonic() - t0
    finally:
        _cleanup(proc, out)
    return out, proc.returncode, stdout, stderr, took, workers


@pytest.mark.parametrize("sig, name, status", [(signal.SIGINT, "SIGINT", 130), (signal.SIGTERM, "SIGTERM", 143)])
def test_signal_stops_a_sweep_and_keeps_its_points(tmp_path, sig, name, status, fake_engine):
    out, rc, stdout, stderr, took, workers = _sweep(tmp_path, sig)
    why = f"exit {rc}\n{stderr}\n{stdout}"
    assert rc == status, why
    assert "Traceback" not in stderr, why
    kept = sorted((out / "points").glob("point-*.json"))
    lines = [ln for ln in stderr.splitlines() if ln.startswith("error: ")]
    assert lines == [f"error: interrupted ({name}); {len(kept)} of 16 points kept in {out}/points "
                     "— rerun the same command to finish"], why
    assert 1 <= len(kept) < 16, why
    assert took < 10, f"took {took:.1f} s to stop"
    assert not [p for p in workers if _alive(p)], "pool workers outlived the run"
    time.sleep(0.5)
    assert len(list((out / "points").glob("point-*.json"))) == len(kept), "points were stored after the exit"
    s = summary_of(out)
    assert s["complete"] is False and s["interrupted"] == name, s
    assert s["points_done"] == len(kept) and s["points_total"] == 16
    assert len(s["runs"]) == len(kept) == len(csv_rows(out / "sweep.csv"))
    assert manifest_of(out)["status"] == "interrupted"
    assert not list(out.glob(".*.tmp")) and not list((out / "points").glob("*.tmp"))

    # what the message promises: the same command again computes only the missing points (here with the
    # in-process stand-in engine, for speed: the store and its resume are the point)
    proc = run_cli("simulate", tmp_path / "sweep.yaml", "--workers", "1", "--out", out)
    assert proc.returncode == 0, proc
    s = summary_of(out)
    assert s["complete"] is True and s["resumed_points"] == len(kept) and len(s["runs"]) == 16
    assert len(fake_engine.calls) == 16 - len(kept) and "interrupted" not in s
    assert manifest_of(out)["status"] == "complete"



def test_sigkill_takes_the_workers_along(tmp_path):
    scene = write_scene(tmp_path / "sweep.yaml", vary=VARY)
    out = tmp_path / "out"
    proc = springnet_process(["simulate", scene, "--workers", "2", "--out", out], cwd=tmp_path)
    try:
        _wait_for(lambda: len(_children(proc.pid)) >= 2, START_TIMEOUT, proc, "two workers")
        workers = _children(proc.pid)
        _wait_for(lambda: any((out / "points").glob("point-*.json")), START_TIMEOUT, proc, "a stored point")
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        end = time.monotonic() + 5
        while time.monotonic() < end and ([p for p in workers if _alive(p)] or _with_cmdline(str(out))):
            time.sleep(0.1)
        assert not [p for p in workers if _alive(p)], "orphaned pool workers"
        assert not _with_cmdline(str(out)), "orphaned processes of the run"
        assert not (out / "summary.json").exists()
    finally:
        _cleanup(proc, out)


def test_sigint_of_a_single_run_leaves_no_summary(tmp_path):
    scene = write_tapping(tmp_path / "tap.yaml",
                          steady={"method": "brute", "tol": 1e-30, "window": 10, "max_periods": 2000000})
    out = tmp_path / "out"
    proc = springnet_process(["simulate", scene, "--out", out], cwd=tmp_path)
    try:
        manifest = out / ".springnet-run.json"
        _wait_for(manifest.exists, START_TIMEOUT, proc, "the run to start")
        time.sleep(1.0)
        os.kill(proc.pid, signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=30)
    finally:
        _cleanup(proc, out)
    assert proc.returncode == 130, stderr
    assert stderr.splitlines() == ["error: interrupted (SIGINT)"], stderr
    assert not out.exists() or not (out / "summary.json").exists()


def test_handlers_are_restored_after_main(tmp_path, fake_engine):
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    proc = run_cli("simulate", write_scene(tmp_path / "s.yaml"), "--out", tmp_path / "out", "--workers", "1")
    assert proc.returncode == 0, proc
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before


def test_an_interrupt_prints_one_line_even_when_finalizers_fail(tmp_path):
    """A signal that arrives during a numba compilation can leave llvmlite objects half-built; their finalizers
    then fail at shutdown and Python would print "Exception ignored in ..." tracebacks after springnet's
    one-line message (seen in CI). An object whose finalizer fails stands in for them here."""
    import subprocess
    code = (
        "import sys\n"
        "import springnet.cli as cli\n"
        "class HalfBuilt:\n"
        "    def __del__(self):\n"
        "        raise AttributeError('half-built')\n"
        "keep = [HalfBuilt()]\n"
        "def interrupted(args):\n"
        "    raise KeyboardInterrupt\n"
        "cli.cmd_presets = interrupted\n"
        "sys.exit(cli.main(['presets']))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.splitlines() == ["error: interrupted (SIGINT)"], proc.stderr
