"""Defect 1: a sweep point whose run fails is reported and marked; the sweep goes on (exit 1)."""
import math

from helpers import run_cli
from robust_helpers import csv_rows, manifest_of, summary_of, write_scene


def test_a_failing_point_is_marked_and_the_sweep_goes_on(tmp_path, fake_engine):
    fake_engine.fail(lambda tr, target: "chattering at t = 1e-5 s" if tr.cant.f0 == 75e3 and target == 0.5 else None)
    scene = write_scene(tmp_path / "sweep.yaml")
    out = tmp_path / "out"
    proc = run_cli("simulate", scene, "--out", out, "--workers", "1")
    assert proc.returncode == 1, proc
    assert "Traceback" not in proc.stderr and not proc.errors, proc
    assert proc.warnings == ["warning: point f0 = 75 kHz, setpoint = 0.5: chattering at t = 1e-5 s"], proc
    assert len(fake_engine.calls) == 4           # the points after the failed one ran too

    s = summary_of(out)
    assert s["all_steady"] is False
    assert s["failed_points"] == [{"f0": 75e3, "setpoint": 0.5, "point": "f0 = 75 kHz, setpoint = 0.5",
                                   "error": "chattering at t = 1e-5 s"}]
    bad = [r for r in s["runs"] if r.get("failed")]
    assert len(bad) == 1 and bad[0]["error"] == "chattering at t = 1e-5 s"
    assert bad[0]["f0"] == 75e3 and bad[0]["setpoint_target"] == 0.5
    assert bad[0]["dissipated_energy"] is None and bad[0]["z_c"] is None
    good = [r for r in s["runs"] if not r.get("failed")]
    assert len(good) == 3 and all(r["dissipated_energy"] > 0 for r in good)

    rows = csv_rows(out / "sweep.csv")
    assert len(rows) == 4
    failed = [r for r in rows if r["failed"] == "1"]
    assert len(failed) == 1 and failed[0]["error"] == "chattering at t = 1e-5 s"
    assert math.isnan(float(failed[0]["dissipated_energy"]))
    assert all(r["failed"] == "0" and r["error"] == "" for r in rows if r not in failed)
    assert manifest_of(out)["status"] == "failed_points"

    # a failed point is not stored: the same command again computes it (and only it)
    fake_engine.fail(lambda tr, target: None)
    fake_engine.calls.clear()
    again = run_cli("simulate", scene, "--out", out, "--workers", "1")
    assert again.returncode == 0, again
    assert [(c[0], c[3]) for c in fake_engine.calls] == [(75e3, 0.5)]
    s = summary_of(out)
    assert s["failed_points"] == [] and s["all_steady"] is True and s["resumed_points"] == 3
    assert manifest_of(out)["status"] == "complete"


def test_at_most_ten_failed_point_lines(tmp_path, fake_engine):
    fake_engine.fail(lambda tr, target: f"no convergence at {target:g}")
    scene = write_scene(tmp_path / "sweep.yaml", vary={"f0": ["50 kHz", "75 kHz", "100 kHz"],
                                                       "setpoint": [0.3, 0.5, 0.7, 0.9]})
    proc = run_cli("simulate", scene, "--out", tmp_path / "out", "--workers", "1")
    assert proc.returncode == 1, proc
    assert len(proc.warnings) == 11, proc
    assert all(w.startswith("warning: point f0 = ") for w in proc.warnings[:10])
    assert proc.warnings[10].startswith("warning: ... and 2 more"), proc
    s = summary_of(tmp_path / "out")
    assert len(s["failed_points"]) == 12 and s["all_steady"] is False
    assert len(csv_rows(tmp_path / "out" / "sweep.csv")) == 12


def test_api_sweep_with_a_failed_point_returns_it(fake_engine):
    import springnet
    fake_engine.fail(lambda tr, target: "boom" if target == 0.8 else None)
    r = springnet.load("sls").run({"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm", "cantilever": {"Q": [30]}},
                                   "vary": {"setpoint": [0.5, 0.8]}})
    assert [p["setpoint"] for p in r.summary["failed_points"]] == [0.8]
    assert [bool(x.get("failed")) for x in r.summary["runs"]] == [False, True]
