"""Defects 5 and 6: output folders hold one run (a manifest says which), --force, resume keyed by the
inputs, damaged stored points, and the folder written named on the terminal."""
import json

import pytest

import springnet
from helpers import run_cli
from robust_helpers import manifest_of, one_error_line, summary_of, write_scene


def test_folder_of_another_run_is_refused_and_force_removes_only_springnets_files(tmp_path):
    out = tmp_path / "out"
    assert run_cli("simulate", "sls", "--out", out, "--plot").returncode == 0
    assert (out / "relaxation.png").exists()
    (out / "notes.txt").write_text("mine")
    line = one_error_line(run_cli("simulate", "maxwell", "--out", out))
    assert str(out) in line and "another run" in line and "--force" in line, line
    assert (out / "relaxation.png").exists() and summary_of(out)["model"] == "sls"   # untouched

    line = one_error_line(run_cli("simulate", "sls", "--out", out))     # same inputs, but a foreign file
    assert "did not write" in line and "notes.txt" in line, line

    proc = run_cli("simulate", "maxwell", "--out", out, "--force")
    assert proc.returncode == 0, proc
    assert summary_of(out)["model"] == "maxwell"
    assert not (out / "relaxation.png").exists(), "the previous run's figure is left beside new results"
    assert (out / "notes.txt").read_text() == "mine"
    assert manifest_of(out)["files"] == ["timeseries.csv", "summary.json"]


def test_folder_with_files_springnet_did_not_write_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "data.csv").write_text("precious\n")
    line = one_error_line(run_cli("simulate", "sls", "--out", out))
    assert str(out) in line and "data.csv" in line, line
    assert not (out / "summary.json").exists()
    assert run_cli("simulate", "sls", "--out", out, "--force").returncode == 0
    assert (out / "data.csv").read_text() == "precious\n"


def test_same_inputs_rerun_replaces_its_own_stale_files(tmp_path):
    out = tmp_path / "out"
    assert run_cli("simulate", "sls", "--out", out, "--plot").returncode == 0
    m1 = manifest_of(out)
    assert "relaxation.png" in m1["files"] and m1["status"] == "complete"
    proc = run_cli("simulate", "sls", "--out", out)
    assert proc.returncode == 0, proc
    assert not (out / "relaxation.png").exists()
    m2 = manifest_of(out)
    assert m2["inputs"] == m1["inputs"] and m2["files"] == ["timeseries.csv", "summary.json"]
    # --set is part of the inputs
    line = one_error_line(run_cli("simulate", "sls", "--out", out, "--set", "k=10"))
    assert "another run" in line, line


def test_damaged_stored_points_are_recomputed(tmp_path, fake_engine):
    scene = write_scene(tmp_path / "sweep.yaml")
    out = tmp_path / "out"
    assert run_cli("simulate", scene, "--out", out, "--workers", "1").returncode == 0
    first = (out / "sweep.csv").read_text()
    points = sorted((out / "points").glob("point-*.json"))
    assert len(points) == 4
    points[0].write_text("{}")
    points[1].write_text(points[1].read_text()[:40])       # truncated
    points[2].write_text("[1, 2]")
    fake_engine.calls.clear()
    proc = run_cli("simulate", scene, "--out", out, "--workers", "1")
    assert proc.returncode == 0, proc
    s = summary_of(out)
    assert s["resumed_points"] == 1 and s["computed_points"] == 3 and len(fake_engine.calls) == 3
    assert (out / "sweep.csv").read_text() == first
    assert all(isinstance(json.loads(p.read_text()).get("row"), dict) for p in points)


def test_store_is_keyed_by_the_whole_sweep(tmp_path, fake_engine):
    """A point stored by another sweep (here: same first points, another grid) is never mixed in."""
    m = springnet.load("sls")
    base = {"type": "tapping", "z_c": "80 nm", "cantilever": {"Q": [30]}}
    store = tmp_path / "points"
    m.run({"type": "sweep", "base": base, "vary": {"f0": ["50 kHz", "75 kHz"], "setpoint": [0.5, 0.8]}}, store=store)
    r = m.run({"type": "sweep", "base": base, "vary": {"f0": ["50 kHz"], "setpoint": [0.5, 0.8]}}, store=store)
    assert r.summary["resumed_points"] == 0
    again = m.run({"type": "sweep", "base": base, "vary": {"f0": ["50 kHz"], "setpoint": [0.5, 0.8]}}, store=store)
    assert again.summary["resumed_points"] == 2


def test_sweep_into_another_sweeps_folder_needs_force(tmp_path, fake_engine):
    out = tmp_path / "out"
    a = write_scene(tmp_path / "a.yaml")
    b = write_scene(tmp_path / "b.yaml", vary={"f0": ["50 kHz"], "setpoint": [0.5, 0.8]})
    assert run_cli("simulate", a, "--out", out, "--workers", "1").returncode == 0
    assert "another run" in one_error_line(run_cli("simulate", b, "--out", out, "--workers", "1"))
    assert run_cli("simulate", b, "--out", out, "--workers", "1", "--force").returncode == 0
    assert len(list((out / "points").glob("point-*.json"))) == 2      # --force emptied the old store
    assert summary_of(out)["resumed_points"] == 0


def test_default_folder_is_named_on_the_terminal(tmp_path):
    proc = run_cli("simulate", "sls", cwd=tmp_path)
    assert proc.returncode == 0, proc
    assert f"wrote {tmp_path / 'sls'}/ (timeseries.csv, summary.json)" in proc.stdout.splitlines(), proc
    assert (tmp_path / "sls" / "summary.json").exists()


def test_failed_run_leaves_no_new_folder(tmp_path):
    scene = tmp_path / "bad.yaml"
    scene.write_text("model: sls\nexperiment: {type: relaxation, displacment: -5 nm, duration: 20 us}\n")
    one_error_line(run_cli("simulate", scene, "--out", tmp_path / "out"))
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("text", ["not json", '{"inputs": 3, "files": "x"}', "[]"])
def test_damaged_manifest_is_never_trusted(tmp_path, text):
    out = tmp_path / "out"
    assert run_cli("simulate", "sls", "--out", out).returncode == 0
    (out / ".springnet-run.json").write_text(text)
    line = one_error_line(run_cli("simulate", "sls", "--out", out))
    assert "did not write" in line, line
    assert run_cli("simulate", "sls", "--out", out, "--force").returncode == 0
    assert manifest_of(out)["status"] == "complete"


def test_force_never_reaches_outside_the_folder(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (tmp_path / "sentinel").write_text("keep")
    (out / ".springnet-run.json").write_text(json.dumps({"inputs": "x", "files": ["../sentinel", "/etc/hostname"],
                                                         "store": ".."}))
    assert run_cli("simulate", "sls", "--out", out, "--force").returncode == 0
    assert (tmp_path / "sentinel").read_text() == "keep" and (out / "summary.json").exists()
