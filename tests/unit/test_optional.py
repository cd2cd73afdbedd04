"""Issue 17.7: an optional dependency that is not installed is one line with the command that installs it
(exit 2), never a ModuleNotFoundError (exit 3). A plain ``pip install .`` is simulated by hiding the
modules (``None`` in sys.modules makes their import fail)."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

import springnet
from springnet.errors import SpringnetError
from helpers import run_cli

REPO = Path(__file__).resolve().parents[2]


def _hide(monkeypatch, package):
    for name in [m for m in sys.modules if m == package or m.startswith(package + ".")] + [package]:
        monkeypatch.setitem(sys.modules, name, None)


def test_scheduler_without_dask_says_how_to_install_it(monkeypatch, tmp_path):
    _hide(monkeypatch, "distributed")
    scene = tmp_path / "s.yaml"
    scene.write_text("model: sls\nexperiment:\n  type: sweep\n  base: {z_c: 80 nm, cantilever: {Q: [30]}}\n"
                     "  vary: {setpoint: [0.5, 0.8]}\n")
    r = run_cli("simulate", scene, "--out", tmp_path / "o", "--scheduler", "tcp://127.0.0.1:1",
                "--scheduler-timeout", "1")
    assert r.returncode == 2, r
    assert r.stderr.splitlines() == [
        "error: --scheduler needs dask.distributed, which is not installed (no module 'distributed'): "
        'pip install "springnet[distributed]"'], r
    assert not (tmp_path / "o" / "summary.json").exists()


def test_to_dataframe_without_pandas_says_how_to_install_it(monkeypatch):
    r = springnet.load("sls").dynamic(points=3)
    _hide(monkeypatch, "pandas")
    with pytest.raises(SpringnetError) as err:
        r.to_dataframe()
    assert str(err.value) == ("Result.to_dataframe needs pandas, which is not installed (no module 'pandas'): "
                              'pip install "springnet[dataframe]"')


def test_every_optional_module_has_its_extra_in_pyproject():
    from springnet.optional import EXTRAS
    text = (REPO / "pyproject.toml").read_text()
    for module, (_, extra) in EXTRAS.items():
        assert f"\n{extra} = [" in text, (module, extra)
