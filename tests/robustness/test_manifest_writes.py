"""Issue 18, items 20 and 22: the manifest names every file before it is written, so a run stopped by a
full disk at any write leaves a folder its rerun takes over; --force removes only the files the manifest
lists, never a user's file inside a subfolder springnet wrote."""
import builtins
import errno
import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

import springnet.results
from helpers import run_cli
from robust_helpers import manifest_of, summary_of

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "fit"


class DiskFull:
    """springnet.results' writes fail with ENOSPC from the ``n``-th on (each write opens a file): a disk
    that fills up at that write and stays full."""

    def __init__(self, monkeypatch, n):
        self.n, self.calls = n, 0
        real = builtins.open

        def fake(path, mode="r", *a, **kw):
            if "w" in mode:
                self.calls += 1
                if self.calls >= self.n:
                    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
            return real(path, mode, *a, **kw)
        monkeypatch.setattr(springnet.results, "open", fake, raising=False)


def _listed_or_absent(out):
    """Every entry of ``out`` is in its manifest (or ``out`` is gone); returns the manifest (or None)."""
    if not out.exists():
        return None
    m = manifest_of(out)
    on_disk = sorted(n for n in os.listdir(out) if n != ".springnet-run.json")
    assert set(on_disk) <= set(m["files"]), (on_disk, m)
    return m


# sls relaxation: 6 writes (the manifest at the start, before each of its 2 files and at the end, and the
# 2 files); the 7th case is a disk that never fills
@pytest.mark.parametrize("n", range(1, 8))
def test_disk_full_at_any_write_leaves_a_folder_the_rerun_takes_over(tmp_path, monkeypatch, n):
    out = tmp_path / "out"
    disk = DiskFull(monkeypatch, n)
    proc = run_cli("simulate", "sls", "--out", out)
    assert "Traceback" not in proc.stderr, proc
    wrote = (out / "summary.json").is_file()
    if n > disk.calls:                          # the disk never filled
        assert proc.returncode == 0 and wrote, proc
    elif wrote:                                 # only the manifest's last word was lost: the results stand
        assert proc.returncode == 0, proc
        assert len(proc.warnings) == 1 and "no space left on device" in proc.warnings[0], proc
        assert "the results are complete" in proc.warnings[0], proc
    else:
        assert proc.returncode == 2 and proc.errors and "no space left on device" in proc.errors[0], proc
    _listed_or_absent(out)
    monkeypatch.undo()                          # space again: the same command finishes in that folder
    again = run_cli("simulate", "sls", "--out", out)
    assert again.returncode == 0, again
    assert summary_of(out)["model"] == "sls"
    m = manifest_of(out)
    assert m["status"] == "complete" and m["files"] == ["timeseries.csv", "summary.json"], m


def test_a_manifest_of_this_run_still_running_is_taken_over(tmp_path):
    """A run killed mid-way (the manifest says running and lists what it was writing)."""
    out = tmp_path / "out"
    assert run_cli("simulate", "sls", "--out", out).returncode == 0
    m = manifest_of(out)
    m["status"] = "running"
    (out / ".springnet-run.json").write_text(json.dumps(m))
    (out / "summary.json").unlink()
    assert run_cli("simulate", "sls", "--out", out).returncode == 0
    assert manifest_of(out)["status"] == "complete"


def _tmpfs(path, size):
    path.mkdir()
    try:
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                              capture_output=True, timeout=20)
    except (OSError, subprocess.TimeoutExpired):
        done = None
    if done is None or done.returncode:
        pytest.skip("cannot mount a small tmpfs here (not root?)")


@pytest.mark.parametrize("size", ["12k", "16k", "20k", "24k"])
def test_a_real_full_disk(tmp_path, size):
    disk = tmp_path / "disk"
    _tmpfs(disk, size)
    try:
        out = disk / "out"
        proc = run_cli("simulate", "sls", "--out", out, "--set", "experiment.points=60")
        assert "Traceback" not in proc.stderr, proc
        assert proc.returncode in (0, 2), proc
        assert (proc.returncode == 0) == (out / "summary.json").is_file(), proc
        _listed_or_absent(out)
        subprocess.run(["mount", "-o", "remount,size=1m", str(disk)], check=True, timeout=20)
        again = run_cli("simulate", "sls", "--out", out, "--set", "experiment.points=60")
        assert again.returncode == 0, again
        assert manifest_of(out)["status"] == "complete"
    finally:
        subprocess.run(["umount", str(disk)], timeout=20)


@pytest.fixture()
def fit_example(tmp_path):
    for name in ("sls.yaml", "relaxation.csv", "creep.csv"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    return tmp_path / "sls.yaml"


def test_force_keeps_a_users_file_inside_a_subfolder_springnet_wrote(fit_example, tmp_path):
    out = tmp_path / "cmpx"
    proc = run_cli("fit", "--compare", "maxwell,sls", fit_example, "--out", out, "-q")
    assert proc.returncode == 0, proc
    files = manifest_of(out)["files"]
    assert "maxwell/fit.json" in files and "compare.json" in files and "maxwell" not in files, files
    (out / "maxwell" / "notes.txt").write_text("mine")
    proc = run_cli("simulate", "sls", "--out", out, "--force")
    assert proc.returncode == 0, proc
    assert (out / "maxwell" / "notes.txt").read_text() == "mine"
    assert sorted(os.listdir(out / "maxwell")) == ["notes.txt"]      # springnet's own files there are gone
    assert not (out / "sls").exists() and not (out / "compare.json").exists()   # (emptied: removed)
    # the folder now holds the user's subfolder: a plain rerun says so, --force leaves it alone again
    line = run_cli("simulate", "sls", "--out", out).errors[0]
    assert "did not write (maxwell)" in line, line
    assert run_cli("simulate", "maxwell", "--out", out, "--force").returncode == 0
    assert (out / "maxwell" / "notes.txt").read_text() == "mine"


def test_force_removes_only_the_stores_own_files(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "points").mkdir()
    (out / "points" / "point-00000-abc.json").write_text("{}")
    (out / "points" / "mine.txt").write_text("mine")
    (out / ".springnet-run.json").write_text(json.dumps({"inputs": "another", "files": [], "store": "points",
                                                         "store_files": "point-*"}))
    assert run_cli("simulate", "sls", "--out", out, "--force").returncode == 0     # (not a sweep itself)
    assert sorted(os.listdir(out / "points")) == ["mine.txt"]


def test_an_old_manifest_listing_a_subfolder_never_removes_it_whole(tmp_path):
    out = tmp_path / "out"
    (out / "maxwell").mkdir(parents=True)
    (out / "maxwell" / "notes.txt").write_text("mine")
    (out / ".springnet-run.json").write_text(json.dumps({"inputs": "another", "files": ["maxwell"], "store": None}))
    assert run_cli("simulate", "sls", "--out", out, "--force").returncode == 0
    assert (out / "maxwell" / "notes.txt").read_text() == "mine"


def test_force_on_a_sweeps_folder_keeps_a_users_file_in_the_store(tmp_path, fake_engine):
    from robust_helpers import write_scene
    out = tmp_path / "out"
    a = write_scene(tmp_path / "a.yaml")
    b = write_scene(tmp_path / "b.yaml", vary={"f0": ["50 kHz"], "setpoint": [0.5, 0.8]})
    assert run_cli("simulate", a, "--out", out, "--workers", "1").returncode == 0
    assert manifest_of(out)["store_files"] == "point-*"
    (out / "points" / "mine.txt").write_text("mine")
    assert run_cli("simulate", b, "--out", out, "--workers", "1", "--force").returncode == 0
    assert sorted(p.name for p in (out / "points").iterdir() if not p.name.startswith("point-")) == ["mine.txt"]
    assert len(list((out / "points").glob("point-*.json"))) == 2        # the other sweep's points are gone
