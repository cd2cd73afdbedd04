"""The hard-case suite (marker ``hard``, in the default run): print what each case measured."""
import hard_helpers as hh
import pytest


def pytest_collection_modifyitems(items):
    for item in items:
        if "tests/hard/" in str(item.fspath).replace("\\", "/"):
            item.add_marker(pytest.mark.hard)


def pytest_terminal_summary(terminalreporter):
    if not hh.ROWS:
        return
    tr = terminalreporter
    tr.section("hard cases: measured (bound), seconds, periods")
    for case, check, measured, bound, seconds, periods in hh.ROWS:
        m = f"{measured:.3g}" if isinstance(measured, float) else str(measured)
        tr.write_line(f"{case:<44} {check:<38} {m:>10} ({bound})  {seconds:6.2f} s  {periods if periods is not None else ''}")
