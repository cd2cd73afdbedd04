"""The hard-case suite (marker ``hard``, in the default run); its table of what each case measured is
printed by tests/conftest.py through hard_helpers.terminal_summary."""
import pytest


def pytest_collection_modifyitems(items):
    for item in items:
        if "tests/hard/" in str(item.fspath).replace("\\", "/"):
            item.add_marker(pytest.mark.hard)
