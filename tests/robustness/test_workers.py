"""Worker processes (issues 17.5, 18.5, 20: springnet.parallel): --workers is a whole number of at least 1 on
every command that takes it, more than the machine's cores run as many as it has (one warning line), and a
worker that dies is a one-line error, not an internal error."""
from __future__ import annotations

import concurrent.futures
import json
import os
import shutil
import signal
from pathlib import Path

import numpy as np
import pytest

import springnet
from springnet.errors import SimulationError, SpringnetError
from springnet.parallel import Pool, cores, workers
from helpers import run_cli
from robust_helpers import write_scene

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "fit"


def _fit_file(tmp_path):
    for name in ("sls.yaml", "relaxation.csv", "creep.csv"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    return tmp_path / "sls.yaml"


def _commands(tmp_path):
    return {"simulate": ["simulate", write_scene(tmp_path / "s.yaml"), "--out", tmp_path / "o1"],
            "figures": ["figures", "--quick", "--only", "fig3", "--out", tmp_path / "o2"],
            "fit": ["fit", _fit_file(tmp_path), "--out", tmp_path / "o3", "-q"]}


@pytest.mark.parametrize("command", ["simulate", "figures", "fit"])
@pytest.mark.parametrize("value", ["0", "-2", "abc", "2.5", ""])
def test_workers_out_of_range_is_refused_in_one_line(tmp_path, command, value, fake_engine):
    args = _commands(tmp_path)[command] + ["--workers", value]
    proc = run_cli(*args)
    assert proc.returncode == 2, proc
    assert "Traceback" not in proc.stderr, proc
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: --workers {value}: "), proc
    assert "at least 1" in lines[0] and f"this machine has {cores()} core" in lines[0], lines[0]
    assert not any((tmp_path / o).exists() for o in ("o1", "o2", "o3"))        # refused before the folder


def test_the_python_api_checks_workers_too(fake_engine):
    m = springnet.load("sls")
    with pytest.raises(SpringnetError, match=r"^workers 0: give a whole number of worker processes, at least 1"):
        m.sweep({"z_c": "80 nm", "cantilever": {"Q": [30]}}, {"setpoint": [0.5, 0.8]}, workers=0)
    with pytest.raises(SpringnetError, match=r"^workers True: "):
        workers(True, option="workers")


class _Recording(concurrent.futures.ProcessPoolExecutor):
    """A pool that records how many workers it was asked for and refuses (before forking any) more than
    the machine has: on today's main `--workers 100000` forked thousands of processes."""
    asked = []

    def __init__(self, max_workers=None, *args, **kw):
        _Recording.asked.append(max_workers)
        assert max_workers is not None and max_workers <= cores(), f"a pool of {max_workers} workers"
        super().__init__(max_workers, *args, **kw)


@pytest.fixture()
def recording_pool(monkeypatch):
    _Recording.asked = []
    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", _Recording)
    import springnet.experiments.sweep as sweep
    monkeypatch.setattr(sweep, "ProcessPoolExecutor", _Recording, raising=False)     # (main imported it there)
    return _Recording


def _capped(proc):
    warnings = [ln for ln in proc.stderr.splitlines() if ln.startswith("warning: --workers 100000")]
    assert warnings == [f"warning: --workers 100000: this machine has {cores()} core{'s' if cores() != 1 else ''}; "
                        f"running {cores()} worker process{'es' if cores() != 1 else ''}"], proc


def test_a_sweep_with_more_workers_than_cores_runs_on_the_cores(tmp_path, fake_engine, recording_pool):
    out = tmp_path / "out"
    proc = run_cli("simulate", write_scene(tmp_path / "s.yaml"), "--out", out, "--workers", "100000")
    assert proc.returncode == 0, proc
    _capped(proc)
    s = json.loads((out / "summary.json").read_text())
    assert len(s["runs"]) == 4
    assert all(n <= cores() for n in recording_pool.asked)
    if cores() > 1:
        assert recording_pool.asked and s["parallel"] == f"{min(cores(), 2)} local processes", s["parallel"]


def test_figures_with_more_workers_than_cores_run_on_the_cores(tmp_path, recording_pool):
    out = tmp_path / "figs"
    proc = run_cli("figures", "--quick", "--only", "fig3", "--out", out, "--workers", "100000", "-q")
    assert proc.returncode == 0, proc
    _capped(proc)
    assert f"on {cores()} worker" in proc.stdout, proc
    assert all(n <= cores() for n in recording_pool.asked)


def test_a_fit_with_more_workers_than_cores_runs_on_the_cores(tmp_path, recording_pool):
    out = tmp_path / "out"
    proc = run_cli("fit", _fit_file(tmp_path), "--out", out, "--workers", "100000", "-q")
    assert proc.returncode == 0, proc
    _capped(proc)
    assert json.loads((out / "fit.json").read_text())["optimizer"]["workers"] == cores()


# ---------------------------------------------------------------------------- a worker that dies
_PARENT = []


def killed_task(*args):
    """A fit task that kills its worker (top level: it pickles); in the test's own process, the task."""
    if os.getpid() != _PARENT[0]:
        os.kill(os.getpid(), signal.SIGKILL)
    return _PARENT[1](*args)


@pytest.mark.skipif(cores() < 2, reason="a pool needs two cores")
def test_a_fit_worker_that_dies_is_a_one_line_error(monkeypatch):
    """On today's main a BrokenProcessPool reached the command line's last resort (exit 3)."""
    import springnet.fitting.residuals as residuals
    _PARENT[:] = [os.getpid(), residuals._task]
    monkeypatch.setattr(residuals, "_task", killed_task)
    t = np.linspace(0, 200e-6, 21)
    table = {"t [us]": t * 1e6, "force [nN]": 75 - 37.5 * (1 - np.exp(-t / 1.3e-5))}
    with pytest.raises(SimulationError, match=r"^a fit worker process died \(killed by SIGKILL: out of memory, or "
                                              r"killed by someone\?\); try fewer --workers$"):
        springnet.fit("sls", data=[{"table": table, "experiment": {"type": "relaxation", "displacement": "-5 nm",
                                                                    "t_step": "0 s"}}],
                      free={"k": ["1 N/m", "100 N/m"], "c": ["1e-7 N*s/m", "1e-2 N*s/m"]},
                      parameters={"k_e": "7.5 N/m"}, jacobian="finite_differences", workers=2)


def exit_three(x):
    os._exit(3)


def test_the_pool_says_how_a_worker_died():
    with pytest.raises(SimulationError, match=r"^a sweep worker process died \(exited with status 3\); try fewer"):
        with Pool(2, "sweep") as pool:
            for f in [pool.submit(exit_three, i) for i in range(4)]:
                f.result()
