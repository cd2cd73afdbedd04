"""Defects 4, 8, 9: the dask scheduler that is not there, warnings on the terminal, the last-resort guard."""
import time

import pytest

import springnet.api
from helpers import run_cli
from robust_helpers import one_error_line, write_scene, write_tapping


def test_unreachable_scheduler(tmp_path):
    pytest.importorskip("distributed")
    t0 = time.monotonic()
    proc = run_cli("simulate", write_scene(tmp_path / "s.yaml"), "--out", tmp_path / "out",
                   "--scheduler", "tcp://127.0.0.1:1", "--scheduler-timeout", "1")
    took = time.monotonic() - t0
    line = one_error_line(proc)
    assert line.startswith("error: could not reach the dask scheduler at tcp://127.0.0.1:1 (tried for 1 s: "), line
    assert took < 15, took
    assert not (tmp_path / "out").exists()


def test_scheduler_address_without_port(tmp_path):
    pytest.importorskip("distributed")
    line = one_error_line(run_cli("simulate", write_scene(tmp_path / "s.yaml"), "--out", tmp_path / "out",
                                  "--scheduler", "localhost"))
    assert "--scheduler localhost" in line and "port" in line, line


def test_scheduler_timeout_default():
    from springnet.cli import build_parser
    args = build_parser().parse_args(["simulate", "x.yaml"])
    assert args.scheduler_timeout == 10.0


def test_no_steady_state_and_engine_warnings_are_shown(tmp_path, monkeypatch):
    from springnet.experiments.tapping import TipRun
    real = TipRun.tapping

    def tapping(self, *a, **kw):
        summary, ts = real(self, *a, **kw)
        summary.setdefault("warnings", []).append("setpoint target 0.5 missed by 0.01")
        return summary, ts
    monkeypatch.setattr(TipRun, "tapping", tapping)
    scene = write_tapping(tmp_path / "t.yaml", steady={"method": "brute", "tol": 1e-30, "window": 5, "max_periods": 20})
    proc = run_cli("simulate", scene, "--out", tmp_path / "out")
    assert proc.returncode == 0, proc
    assert len(proc.warnings) == 2, proc
    assert proc.warnings[0].startswith("warning: no steady state") and "steady_state false; no steady state within 20" \
        in proc.warnings[0], proc
    assert proc.warnings[1] == "warning: setpoint target 0.5 missed by 0.01", proc


def test_sweep_counts_its_non_steady_points(tmp_path, fake_engine):
    fake_engine.steady = lambda tr, target: target > 0.6
    proc = run_cli("simulate", write_scene(tmp_path / "s.yaml"), "--out", tmp_path / "out", "--workers", "1")
    assert proc.returncode == 0, proc
    assert proc.warnings == ["warning: 2 of 4 sweep points reached no steady state (steady_state false in sweep.csv "
                             "and summary.json runs)"], proc


def _presets_raising(monkeypatch, exc):
    def presets():
        raise exc
    import springnet.io.presets           # what `springnet presets` calls (springnet.api.presets delegates to it)
    monkeypatch.setattr(springnet.io.presets, "presets", presets)


def test_internal_error_is_one_line_exit_3(monkeypatch):
    monkeypatch.delenv("SPRINGNET_DEBUG", raising=False)
    _presets_raising(monkeypatch, ZeroDivisionError("boom " + "x" * 300))
    line = one_error_line(run_cli("presets"), status=3)
    assert line.startswith("error: internal error (ZeroDivisionError: boom xxx"), line
    assert line.endswith("); please report it with the input file — set SPRINGNET_DEBUG=1 for the traceback"), line
    assert len(line) < 200 + 150


def test_springnet_debug_reraises(monkeypatch):
    from springnet.cli import main
    monkeypatch.setenv("SPRINGNET_DEBUG", "1")
    _presets_raising(monkeypatch, ZeroDivisionError("boom"))
    with pytest.raises(ZeroDivisionError):
        main(["presets"])


def test_escaping_oserror_names_the_file(monkeypatch):
    _presets_raising(monkeypatch, PermissionError(13, "Permission denied", "/srv/models"))
    assert one_error_line(run_cli("presets")) == "error: /srv/models: permission denied"


def test_memory_error_is_one_line(monkeypatch):
    _presets_raising(monkeypatch, MemoryError())
    assert one_error_line(run_cli("presets")).startswith("error: out of memory")
