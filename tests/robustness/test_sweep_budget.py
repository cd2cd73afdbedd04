"""Issue 18.8: a sweep's wall-time budget covers the whole sweep (solver.max_wall_time of its base, or
$SPRINGNET_MAX_WALL_TIME), with each point's own budget beside it; once it is spent the points left are
failed points ("not run", exit 1), rerun by the same command, and summary.json says so."""
import pytest

from helpers import run_cli
from robust_helpers import BASE, summary_of, write_scene


@pytest.mark.parametrize("workers", ["1", "2"])
def test_a_spent_sweep_budget_leaves_the_rest_not_run(tmp_path, fake_engine, monkeypatch, workers):
    scene = write_scene(tmp_path / "s.yaml")
    out = tmp_path / "out"
    monkeypatch.setenv("SPRINGNET_MAX_WALL_TIME", "1e-9")           # spent before the first point
    proc = run_cli("simulate", scene, "--out", out, "--workers", workers)
    assert proc.returncode == 1, proc
    s = summary_of(out)
    hit = ("the sweep's wall-time budget of 1e-09 s ($SPRINGNET_MAX_WALL_TIME) was reached: 4 of 4 points not run "
           "(failed_points; the same command again runs them)")
    assert s["budget"]["hit"] == hit and s["budget"]["max_wall_time_s"] == 1e-9
    assert s["budget"]["max_point_wall_time_s"] == 600
    assert [f["error"] for f in s["failed_points"]] == ["not run: the sweep's wall-time budget of 1e-09 s "
                                                        "($SPRINGNET_MAX_WALL_TIME) was reached"] * 4
    # the printed lines are summary.json's warnings: the points not run (each), then the budget that stopped them
    assert proc.warnings == [f"warning: {w}" for w in s["warnings"]] and s["warnings"][-1] == hit
    assert s["warnings"][:4] == [f"point {f['point']}: {f['error']}" for f in s["failed_points"]]
    assert fake_engine.calls == []
    monkeypatch.delenv("SPRINGNET_MAX_WALL_TIME")
    again = run_cli("simulate", scene, "--out", out, "--workers", "1")
    assert again.returncode == 0, again
    s = summary_of(out)
    assert s["points_done"] == 4 and not s["failed_points"] and s["budget"]["hit"] is None
    assert s["budget"]["max_wall_time_s"] == 4 * 600             # its points' budgets: 600 s each


def test_the_base_solver_block_sets_the_whole_and_the_point_budget(tmp_path, fake_engine):
    scene = write_scene(tmp_path / "s.yaml", base=dict(BASE, solver={"max_wall_time": "2 h",
                                                                     "max_point_wall_time": "30 s"}))
    proc = run_cli("simulate", scene, "--out", tmp_path / "out", "--workers", "1")
    assert proc.returncode == 0, proc
    b = summary_of(tmp_path / "out")["budget"]
    assert (b["max_wall_time_s"], b["max_point_wall_time_s"], b["hit"]) == (7200, 30, None)
