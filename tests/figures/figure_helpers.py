"""Helpers of the figure tests (a module of its own: two conftest.py files cannot both be imported as
``conftest`` in one session)."""
from springnet import figures


def check_of(fid, data, key):
    """The validation row ``key`` of figure ``fid`` (its measured text is what docs/validation.md shows)."""
    found = [c for c in figures.checks(fid, data) if c.key == key]
    assert len(found) == 1, key
    return found[0]
