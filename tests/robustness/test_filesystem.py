"""Defect 7: file-system faults are one line naming the path and the cause (exit 2), and nothing
half-written is left looking complete."""
import builtins
import errno
import os
from pathlib import Path

import pytest

import springnet.results
from helpers import run_cli
from robust_helpers import manifest_of, one_error_line, write_scene


def _fail_open(monkeypatch, err, when):
    """Make springnet.results' writes fail with ``err`` for files whose final name satisfies ``when``
    (after creating the temporary file, as a full disk does)."""
    real = builtins.open

    def fake(path, mode="r", *a, **kw):
        f = real(path, mode, *a, **kw)
        name = Path(path).name
        final = name[1:].rsplit(".", 2)[0] if name.endswith(".tmp") else name
        if "w" in mode and when(Path(path).parent, final):
            f.close()
            raise OSError(err, os.strerror(err), str(path))
        return f
    monkeypatch.setattr(springnet.results, "open", fake, raising=False)


def test_out_is_an_existing_file(tmp_path):
    (tmp_path / "taken").write_text("x")
    line = one_error_line(run_cli("simulate", "sls", "--out", tmp_path / "taken"))
    assert str(tmp_path / "taken") in line and "not a folder" in line, line


def test_out_inside_a_file(tmp_path):
    (tmp_path / "taken").write_text("x")
    line = one_error_line(run_cli("simulate", "sls", "--out", tmp_path / "taken" / "sub"))
    assert str(tmp_path / "taken" / "sub") in line and "not a directory" in line, line


@pytest.mark.parametrize("name", ["summary.json", "timeseries.csv"])
def test_an_output_file_that_is_a_directory(tmp_path, name):
    out = tmp_path / "out"
    assert run_cli("simulate", "sls", "--out", out).returncode == 0
    (out / name).unlink()
    (out / name).mkdir()
    line = one_error_line(run_cli("simulate", "sls", "--out", out))
    assert line == f"error: cannot write {out / name}: is a directory", line
    assert not (out / "summary.json").is_file()
    assert not [p for p in os.listdir(out) if p.endswith(".tmp")]
    assert manifest_of(out)["status"] == "failed"


@pytest.mark.parametrize("name", ["summary.json", "timeseries.csv"])
def test_disk_full(tmp_path, monkeypatch, name):
    out = tmp_path / "out"
    _fail_open(monkeypatch, errno.ENOSPC, lambda folder, final: final == name)
    line = one_error_line(run_cli("simulate", "sls", "--out", out))
    assert line == f"error: cannot write {out / name}: no space left on device", line
    assert not (out / "summary.json").exists(), "a summary.json beside results that were not all written"
    if name == "summary.json":      # the CSV before it was written whole
        assert len((out / "timeseries.csv").read_text().splitlines()) > 100
        assert not [p for p in os.listdir(out) if p.endswith(".tmp")]
    else:                           # nothing kept: the folder this run made is gone again
        assert not out.exists()
    # the next run, with space again, finishes in the same folder
    monkeypatch.undo()
    assert run_cli("simulate", "sls", "--out", out).returncode == 0
    assert (out / "summary.json").exists()


def test_read_only_folder(tmp_path, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    _fail_open(monkeypatch, errno.EACCES, lambda folder, final: folder == out)
    line = one_error_line(run_cli("simulate", "sls", "--out", out))
    assert line.startswith(f"error: cannot write {out}/") and line.endswith(": permission denied"), line


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0, reason="root ignores permissions")
def test_read_only_folder_for_real(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    out.chmod(0o500)
    try:
        line = one_error_line(run_cli("simulate", "sls", "--out", out))
    finally:
        out.chmod(0o700)
    assert str(out) in line and "permission denied" in line, line


def test_disk_full_in_the_point_store(tmp_path, monkeypatch, fake_engine):
    _fail_open(monkeypatch, errno.ENOSPC, lambda folder, final: folder.name == "points")    # (results.atomic_write)
    out = tmp_path / "out"
    line = one_error_line(run_cli("simulate", write_scene(tmp_path / "s.yaml"), "--out", out, "--workers", "1"))
    assert line.startswith(f"error: cannot write {out}/points/point-") and line.endswith("no space left on device"), line
    assert not out.exists(), "nothing was kept: no folder is left behind"
