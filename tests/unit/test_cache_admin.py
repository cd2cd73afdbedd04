"""``springnet cache`` and ``springnet cache clear``, the automatic pruning of unused kernel-cache entries
(springnet/cache_admin.py), and the temporaries a killed process leaves (issue 20, 8d).

main: the cache grew without bound — each upgrade orphaned every kernel and derived scene, scene_*.py
stayed forever — and there was no command to see or empty it; a SIGKILLed figures run left its
.figN.PID.tmp staging folders in the output folder for good."""
import fcntl
import os
import subprocess
import sys
import time

import pytest

from springnet import cache_admin
from springnet.cli import main
from springnet.results import Staging, stale_temporaries

DAY = 86400.0
KERNEL_OLD, KERNEL_NEW = "scene_0123456789abcdef0123", "scene_fedcba9876543210fedc"


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def _kernel(folder, stem, age_days=0.0):
    files = [folder / f"{stem}.py", folder / f"{stem}.lock", folder / "__pycache__" / f"{stem}.advance-12.py311.nbi",
             folder / "__pycache__" / f"{stem}.advance-12.py311.1.nbc"]
    for f in files:
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_bytes(b"x" * 1000)
        t = time.time() - age_days * DAY
        os.utime(f, (t, t))
    return files


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("SPRINGNET_CACHE", str(folder))
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    old = _kernel(folder, KERNEL_OLD, age_days=cache_admin.UNUSED_DAYS + 1)
    new = _kernel(folder, KERNEL_NEW)
    derived = folder / "derived" / ("scene_" + "a" * 32 + ".pkl")
    derived.parent.mkdir()
    derived.write_bytes(b"y" * 500)
    stale = folder / f"{KERNEL_NEW}.{_dead_pid()}.tmp"
    stale.write_text("half a module")
    mine = folder / "notes.txt"            # not springnet's: never touched
    mine.write_text("keep me")
    return {"folder": folder, "old": old, "new": new, "derived": derived, "stale": stale, "mine": mine}


def test_the_cache_command_says_where_and_what(cache, capsys):
    assert main(["cache"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == f"cache: {cache['folder']}"
    assert out[1].split()[:3] == ["2", "8", "kB"] and "compiled kernels" in out[1]
    assert out[2].split()[:3] == ["1", "500", "B"] and "derived scenes" in out[2]
    assert out[3].split()[:2] == ["1", "13"] and "temporaries" in out[3]
    assert out[4].split()[:2] == ["4", "8.51"] and out[4].endswith("in all")
    assert out[5].startswith(f"1 not used for {cache_admin.UNUSED_DAYS} days (4 kB)")


def test_unused_entries_are_pruned_once_a_day_and_said(cache, capsys, monkeypatch):
    monkeypatch.setenv("SPRINGNET_PROGRESS", "1")           # (a progress notice: shown on a terminal)
    assert main(["simulate", "sls", "--out", str(cache["folder"].parent / "out")]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == [f"springnet cache: removed 2 entries (4.01 kB) not used for {cache_admin.UNUSED_DAYS} days "
                   f"from {cache['folder']}"]
    assert not any(f.exists() for f in cache["old"]) and not cache["stale"].exists()
    assert all(f.exists() for f in cache["new"]) and cache["derived"].exists() and cache["mine"].exists()
    again = _kernel(cache["folder"], KERNEL_OLD, age_days=cache_admin.UNUSED_DAYS + 1)
    assert main(["simulate", "sls", "--out", str(cache["folder"].parent / "out")]) == 0
    assert capsys.readouterr().err == ""                 # the stamp: not again within PRUNE_EVERY_HOURS
    assert all(f.exists() for f in again)


def test_a_derived_scene_read_is_used(cache, monkeypatch):
    """Reading a derived entry marks it used: pruning keeps what runs read."""
    from springnet import cache as derived
    from springnet.cachedir import damaged, usable_cache
    k = "b" * 32
    assert derived.store("scene", k, {"a": 1}, usable_cache(), damaged)
    path = cache["folder"] / "derived" / f"scene_{k}.pkl"
    t = time.time() - 2 * cache_admin.UNUSED_DAYS * DAY
    os.utime(path, (t, t))
    assert derived.load("scene", k, usable_cache(), damaged) == {"a": 1}
    assert time.time() - path.stat().st_mtime < 60
    cache_admin.prune(cache["folder"])
    assert path.exists()


def test_clear_removes_every_entry_but_one_in_use_and_nothing_else(cache, capsys):
    lock = cache["folder"] / f"{KERNEL_NEW}.lock"
    with open(lock, "a") as held:                           # another process compiling (or loading) it
        fcntl.flock(held, fcntl.LOCK_EX)
        assert main(["cache", "clear"]) == 0
    out = capsys.readouterr().out.strip()
    assert out == f"removed 3 entries (4.51 kB) from {cache['folder']}; 1 in use by another process kept"
    assert all(f.exists() for f in cache["new"]) and cache["mine"].exists()
    assert not cache["derived"].exists() and not any(f.exists() for f in cache["old"])
    assert main(["cache", "clear"]) == 0
    assert not any(f.exists() for f in cache["new"]) and cache["mine"].read_text() == "keep me"


def test_a_cache_not_made_yet_is_not_made(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SPRINGNET_CACHE", str(tmp_path / "none"))
    assert main(["cache"]) == 0 and main(["cache", "clear"]) == 0
    assert "(not made yet)" in capsys.readouterr().out and not (tmp_path / "none").exists()


def test_a_killed_run_s_staging_folders_go_at_the_next_run(tmp_path):
    """8d: a figures run SIGKILLed while drawing leaves .figN.PID.tmp; the next run's staging removes it
    (its process is gone), never one of a process that still runs."""
    dead = tmp_path / f".fig3.{_dead_pid()}.tmp"
    dead.mkdir()
    (dead / "fig3.png").write_bytes(b"half")
    half = tmp_path / f".summary.json.{_dead_pid()}.tmp"
    half.write_text("{")
    alive = tmp_path / f".fig4.{os.getppid()}.tmp"
    alive.mkdir()
    assert set(stale_temporaries(tmp_path)) == {dead, half}
    with Staging(tmp_path, "fig1") as stage:
        assert stage.folder.is_dir()
    assert not dead.exists() and not half.exists() and alive.is_dir()
