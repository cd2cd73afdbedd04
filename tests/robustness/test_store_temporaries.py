"""Issue 20: a sweep's point store is written through results.atomic_write, whose temporaries
(``.point-....json.PID.tmp``) --force removes with the store's own files, a user's file staying."""
import json
import os

from robust_helpers import run_cli


def test_force_removes_the_point_stores_temporaries(tmp_path):
    out = tmp_path / "out"
    (out / "points").mkdir(parents=True)
    (out / "points" / "point-00000-abc.json").write_text("{}")
    (out / "points" / ".point-00001-abc.json.123.tmp").write_text("half")      # a run stopped mid-write
    (out / "points" / "mine.txt").write_text("mine")
    (out / ".springnet-run.json").write_text(json.dumps({"inputs": "another", "files": [], "store": "points",
                                                         "store_files": "point-*"}))
    assert run_cli("simulate", "sls", "--out", out, "--force").returncode == 0
    assert sorted(os.listdir(out / "points")) == ["mine.txt"]
