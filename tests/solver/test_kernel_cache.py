"""The kernel cache survives damage and concurrency (issue 7, item 13).

A truncated generated module in the cache folder gave SyntaxError on every later run; a damaged numba
cache file UnpicklingError ('invalid load key'). A small module stands in for a kernel here (the same
load_module / warm_module a kernel goes through), so the tests compile in a second.
"""
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytest.importorskip("numba")

from springnet.solver import compiled  # noqa: E402

SOURCE = compiled.NJIT + textwrap.dedent("""
    @njit(cache=True)
    def twice(x):
        return 2.0 * x


    @njit(cache=True)
    def ratio(x, y):
        return x / y
""")


@pytest.fixture()
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SPRINGNET_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(compiled, "_MODULES", {})
    return tmp_path / "cache"


def _load(source=SOURCE):
    mod = compiled.load_module(source=source)
    compiled.warm_module(mod, source, lambda m: m.twice(1.5))
    return compiled.load_module(source=source)


def test_truncated_module_is_written_again(cache):
    mod = _load()
    path = mod.__springnet_path__
    path.write_text(SOURCE[: len(SOURCE) // 2])               # a crash while writing it, say
    compiled._MODULES.clear()
    mod = _load()
    assert mod.twice(2.0) == 4.0
    assert path.read_text() == SOURCE


def test_damaged_numba_cache_is_rebuilt_once(cache, capsys):
    mod = _load()
    index = list((cache / "__pycache__").glob(mod.__springnet_path__.stem + ".twice*.nbi"))
    assert index, "numba wrote no cache index"
    for f in index:
        f.write_bytes(b"\x00\x01 not a pickle")
    code = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(Path(compiled.__file__).parents[2])!r})
        from springnet.solver import compiled
        src = {SOURCE!r}
        mod = compiled.load_module(source=src)
        compiled.warm_module(mod, src, lambda m: m.twice(1.5))
        print(compiled.load_module(source=src).twice(3.0))
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, SPRINGNET_CACHE=str(cache)))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "6.0"
    warnings = [ln for ln in proc.stderr.splitlines() if ln.startswith("warning:")]
    assert len(warnings) == 1 and "damaged kernel cache entry" in warnings[0] and "UnpicklingError" in warnings[0]
    assert "Traceback" not in proc.stderr


def test_compiled_arithmetic_never_raises(cache):
    """error_model numpy: 1/0 in compiled code is inf, not a ZeroDivisionError escaping the kernel."""
    mod = _load()
    assert mod.ratio(1.0, 0.0) == float("inf")


def test_unwritable_cache_falls_back_once(tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("a file where the cache folder should be")
    monkeypatch.setenv("SPRINGNET_CACHE", str(blocker / "cache"))
    monkeypatch.setattr(compiled, "_FALLBACK", {})
    first = compiled.cache_dir()
    second = compiled.cache_dir()
    assert first == second and first.is_dir() and first != blocker / "cache"
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("warning: the kernel cache") and str(blocker / "cache") in err[0]
