"""Session reports of the test suite (tapping run times, the hard-case table, the fuzzer's counts),
printed at the end of a run, with or without pytest-xdist; and tests/ on sys.path, for tests/helpers.py.

Each report lives in a helper module (``tests/<dir>/<dir>_helpers.py``) as module-level state named by
its ``REPORT_STATE`` ({attribute: how to merge}) and a ``terminal_summary(terminalreporter)``. Under
xdist every worker pickles its state into a folder the controller created, and the controller merges
the pieces before printing; a plain run prints its own state.
"""
from __future__ import annotations

import importlib
import pickle
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

HERE = Path(__file__).parent
if str(HERE) not in sys.path:          # tests/helpers.py, importable as ``helpers`` from every test folder
    sys.path.insert(0, str(HERE))
SECTIONS = [("tapping", "tapping_helpers"), ("hard", "hard_helpers"), ("fuzz", "fuzz_helpers"), ("fit", "fit_helpers")]
_DIR: dict = {}


def _module(sub, name, load=False):
    if name not in sys.modules and load:
        folder = str(HERE / sub)
        if folder not in sys.path:
            sys.path.insert(0, folder)
        importlib.import_module(name)
    return sys.modules.get(name)


def _merge(mod, state):
    for attr, how in mod.REPORT_STATE.items():
        mine, theirs = getattr(mod, attr), state.get(attr)
        if theirs is None:
            continue
        if how == "extend":
            mine.extend(theirs)
        elif how == "add":                       # Counters, or dicts of numbers
            for k, v in theirs.items():
                mine[k] = mine.get(k, 0) + v
        elif how == "add_nested":                # dict of Counters
            for k, v in theirs.items():
                mine[k].update(v)
        elif how == "max":                       # dict of comparable values (e.g. (seconds, label))
            for k, v in theirs.items():
                if k not in mine or v > mine[k]:
                    mine[k] = v
        elif how == "update":
            mine.update(theirs)
        else:
            raise ValueError(f"unknown merge {how!r} for {mod.__name__}.{attr}")


def pytest_configure(config):
    if hasattr(config, "workerinput"):
        return
    _DIR["path"] = Path(tempfile.mkdtemp(prefix="springnet-test-reports-"))


@pytest.hookimpl(optionalhook=True)
def pytest_configure_node(node):
    """(xdist) tell each worker where to leave its report state."""
    node.workerinput["springnet_report_dir"] = str(_DIR["path"])


def pytest_sessionfinish(session):
    config = session.config
    if not hasattr(config, "workerinput"):
        return
    folder = config.workerinput.get("springnet_report_dir")
    if not folder:
        return
    state = {}
    for _sub, name in SECTIONS:
        mod = sys.modules.get(name)
        if mod is not None:
            state[name] = {attr: getattr(mod, attr) for attr in mod.REPORT_STATE}
    path = Path(folder) / f"{config.workerinput.get('workerid', 'worker')}.pkl"
    path.write_bytes(pickle.dumps(state))


def pytest_terminal_summary(terminalreporter):
    folder = _DIR.get("path")
    pieces = []
    if folder is not None:
        for f in sorted(folder.glob("*.pkl")):
            pieces.append(pickle.loads(f.read_bytes()))
        shutil.rmtree(folder, ignore_errors=True)
    for sub, name in SECTIONS:
        mod = _module(sub, name, load=any(name in p for p in pieces))
        if mod is None:
            continue
        for p in pieces:
            if name in p:
                _merge(mod, p[name])
        mod.terminal_summary(terminalreporter)


@pytest.fixture(scope="session")
def simulate_scenes():
    """``run(scenes, root, plot=False)``: every scene text of ``scenes`` {kind: YAML} through ``springnet
    simulate`` (one worker, quiet) in a folder of ``root``; returns {kind: (summary, folder, stdout,
    watched)}, ``watched`` the layout check of every figure the run saved (springnet.layout.watch)."""
    import json

    from helpers import run_cli
    from springnet import layout

    def run(scenes, root, plot=False):
        out = {}
        for kind, text in scenes.items():
            scene = root / f"{kind}.yaml"
            scene.write_text(text)
            with layout.watch() as watched:
                r = run_cli("simulate", scene, "--out", root / kind, "--workers", "1", "--quiet",
                            *(["--plot"] if plot else []))
            assert r.returncode == 0, (kind, r)
            out[kind] = (json.loads((root / kind / "summary.json").read_text()), root / kind, r.stdout, watched)
        return out
    return run

