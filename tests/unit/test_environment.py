"""Issue 18.9: every SPRINGNET_* variable is read by one parser (springnet/environment.py) and documented in
docs/format.md; an invalid value is refused in one line naming the variable, the value and what is valid
(exit 2), never silently replaced by a default."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from springnet import environment
from springnet.solver.budget import Budget
from helpers import run_cli

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("value, why", [("abc", "is not a time"), ("-1", "is not positive"), ("0", "is not positive"),
                                        ("nan", "is not a number (NaN)"), ("inf", "is not finite"), ("-inf", "is not finite"),
                                        ("1e400", "is beyond double precision"), ("5 m", "is not a time"),
                                        ("1_0", "is not a time"), ("5 parsecs", "is not a time")])
def test_an_invalid_wall_time_is_refused_in_one_line(monkeypatch, value, why):
    monkeypatch.setenv("SPRINGNET_MAX_WALL_TIME", value)
    rc, out, err = run_cli("presets")
    assert rc == 2 and out == "", (rc, err)
    assert err.splitlines() == [f"error: SPRINGNET_MAX_WALL_TIME='{value}' {why}: give a positive, finite time: "
                                "seconds (600) or with a unit (90 s, 10 min, 2 h)"], err


@pytest.mark.parametrize("value, seconds", [("5", 5.0), ("5s", 5.0), ("5 s", 5.0), ("1.5e3", 1500.0),
                                            ("3 min", 180.0), ("2 h", 7200.0), (" 90 ", 90.0)])
def test_a_wall_time_with_or_without_unit_is_the_budget(monkeypatch, value, seconds):
    monkeypatch.setenv("SPRINGNET_MAX_WALL_TIME", value)
    assert run_cli("presets").returncode == 0
    assert Budget().wall_time == seconds


def test_unset_or_empty_is_the_default(monkeypatch):
    monkeypatch.delenv("SPRINGNET_MAX_WALL_TIME", raising=False)
    assert Budget().wall_time == 600.0
    monkeypatch.setenv("SPRINGNET_MAX_WALL_TIME", "")
    assert Budget().wall_time == 600.0


@pytest.mark.parametrize("name", ["SPRINGNET_PROGRESS", "SPRINGNET_DERIVED_CACHE", "SPRINGNET_DEBUG"])
@pytest.mark.parametrize("value", ["2", "maybe", "-1"])
def test_a_switch_is_1_or_0(monkeypatch, name, value):
    monkeypatch.setenv(name, value)
    rc, _, err = run_cli("presets")
    assert rc == 2
    assert err.splitlines() == [f"error: {name}='{value}' is not a switch: give 1 or 0 (also true/false, yes/no, "
                                "on/off)"], err


@pytest.mark.parametrize("value, shown", [("1", True), ("YES", True), ("on", True), ("0", False), ("false", False),
                                          ("Off", False)])
def test_progress_takes_the_documented_values(monkeypatch, value, shown):
    from springnet import progress
    monkeypatch.setenv("SPRINGNET_PROGRESS", value)
    assert progress.enabled() is shown


def test_a_near_miss_of_a_variable_is_a_warning(monkeypatch):
    monkeypatch.setenv("SPRINGNET_MAX_WALLTIME", "5")
    rc, _, err = run_cli("presets")
    assert rc == 0
    assert err.splitlines() == ["warning: SPRINGNET_MAX_WALLTIME is not a springnet variable (did you mean "
                                "SPRINGNET_MAX_WALL_TIME?); it has no effect"], err


def test_every_variable_is_read_by_the_parser_and_documented():
    """No module reads a SPRINGNET_* variable itself; each one the code names is in the parser's table and
    in docs/format.md's environment table."""
    names = set()
    for path in (REPO / "springnet").rglob("*.py"):
        if path.name == "environment.py":           # the table itself
            continue
        text = path.read_text(encoding="utf-8")
        names |= set(re.findall(r"SPRINGNET_[A-Z_]+", text))
        assert not re.search(r"environ(\.get)?[(\[]\s*[\"']SPRINGNET_", text), path
    assert names <= set(environment.VARIABLES), names - set(environment.VARIABLES)
    doc = (REPO / "docs" / "format.md").read_text(encoding="utf-8")
    section = doc.split("### Environment", 1)[1].split("\n## ", 1)[0]
    for name in environment.VARIABLES:
        assert f"| `{name}` |" in section, name
