"""The figures' computed data on the coarse grid (``springnet figures --quick``), computed once per test
session and shared by the xdist workers (a file under the session's base temporary folder, behind a
lock): every test asserts a trend from these numbers, never from an image."""
from __future__ import annotations

import fcntl
import pickle

import pytest

from springnet import figures


@pytest.fixture(scope="session")
def figure_data(tmp_path_factory, request):
    worker = getattr(request.config, "workerinput", None)
    root = tmp_path_factory.getbasetemp()
    root = root.parent if worker is not None else root
    cache = {}

    def get(fid):
        if fid in cache:
            return cache[fid]
        path = root / f"springnet-figure-{fid}-quick.pkl"
        with open(root / f"springnet-figure-{fid}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            if path.exists():
                data = pickle.loads(path.read_bytes())
            else:
                data = figures.compute([fid], quick=True, workers=1)[fid]
                path.write_bytes(pickle.dumps(data))
        assert not isinstance(data, Exception), data
        cache[fid] = data
        return data

    return get
