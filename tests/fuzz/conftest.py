"""The fuzzer's session report (runs, clean errors and successes by command) is printed by
tests/conftest.py through fuzz_helpers.terminal_summary."""
