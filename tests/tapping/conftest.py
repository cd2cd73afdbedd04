"""The tapping tests' session report (recorded quantities, run times) is printed by tests/conftest.py
through tapping_helpers.terminal_summary."""
