"""The kernel cache survives damage and concurrency (issue 7, item 13).

A truncated generated module in the cache folder gave SyntaxError on every later run; a damaged numba
cache file UnpicklingError ('invalid load key'). A small module stands in for a generated sample here (the
same load_module / warm_module a nonlinear network's equations go through), so the tests compile in a
second; the cache folder's functions are springnet.cachedir's (solver.compiled re-exports cache_dir).
"""
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import numba  # noqa: F401 - a required dependency (pyproject.toml): missing, this module fails, never skips

from springnet import cachedir
from springnet.solver import compiled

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
    monkeypatch.setattr(cachedir, "_FALLBACK", {})
    first = compiled.cache_dir()
    second = compiled.cache_dir()
    assert first == second and first.is_dir() and first != blocker / "cache"
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("warning: the kernel cache") and str(blocker / "cache") in err[0]


# ------------------------------------------------------------------ issue 17 item 8, issue 18 messages
from helpers import package_copy  # noqa: E402
from kernel_cache_helpers import NUMBA, seed, tapping_scene, truncate_all  # noqa: E402

REPO = Path(__file__).resolve().parents[2]


def _springnet(args, env, cwd, timeout=600):
    env = dict({k: v for k, v in os.environ.items() if k != "SPRINGNET_PROGRESS"}, MPLBACKEND="Agg", **env)
    return subprocess.run([sys.executable, "-m", "springnet", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=env, cwd=cwd)


@pytest.mark.parametrize("sample", ["numba", "C"])
def test_a_damaged_kernel_cache_is_rebuilt_whatever_is_damaged(tmp_path, sample):
    """SPRINGNET_CACHE and NUMBA_CACHE_DIR in one folder, every file there (the generated sample's module,
    numba's index and object code of it and of its entry points, the lock, its C library, the derived
    scenes) cut to half with garbage appended: the tapping run -- its equations compiled by numba, or by
    the C compiler -- rebuilds what it reads, saying so once (it was exit 3, 'UnpicklingError: pickle
    data was truncated'; a truncated C library must not crash the process either: a bus error when
    loaded)."""
    private = tmp_path / "cache"
    seed(private, tmp_path, numba_dir=private)
    damaged = truncate_all(private)
    kinds = {f.suffix for f in damaged}
    assert {".py", ".nbi", ".nbc", ".lock", ".pkl", ".so"} <= kinds, kinds
    env = {"SPRINGNET_CACHE": str(private), "NUMBA_CACHE_DIR": str(private), **(NUMBA if sample == "numba" else {})}
    scene = tapping_scene(tmp_path)
    run = _springnet(["simulate", scene, "--out", tmp_path / "out"], env, tmp_path)
    assert run.returncode == 0, run.stderr
    assert "Traceback" not in run.stderr
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: discarded a damaged kernel cache entry ("), run.stderr
    again = _springnet(["simulate", scene, "--out", tmp_path / "out"], dict(env, SPRINGNET_PROGRESS="1"), tmp_path)
    assert again.returncode == 0, again.stderr
    assert "warning" not in again.stderr and "compiling" not in again.stderr, again.stderr   # rebuilt for good


def test_damaged_numba_cache_under_numba_cache_dir_is_rebuilt(cache, tmp_path):
    """numba's files where NUMBA_CACHE_DIR puts them (not __pycache__ beside the module)."""
    code = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(REPO)!r})
        from springnet.solver import compiled
        src = {SOURCE!r}
        mod = compiled.load_module(source=src)
        compiled.warm_module(mod, src, lambda m: m.twice(1.5))
        print(compiled.load_module(source=src).twice(3.0))
    """)
    env = dict(os.environ, SPRINGNET_CACHE=str(cache), NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    first = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert first.returncode == 0 and first.stderr == "", first.stderr
    files = truncate_all(tmp_path / "numba")
    assert any(f.suffix == ".nbi" for f in files)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "6.0"
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and "damaged kernel cache entry" in lines[0], proc.stderr


def _one_warning(capsys, *parts):
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("warning: "), err
    for p in parts:
        assert p in err[0], err
    return err[0]


def test_a_kernel_file_replaced_by_a_folder_is_rebuilt(cache, capsys, monkeypatch):
    monkeypatch.setattr(cachedir, "_DAMAGE_SAID", [])
    path = _load().__springnet_path__
    path.unlink()
    path.mkdir()
    (path / "something").write_text("x")
    compiled._MODULES.clear()
    assert _load().twice(2.0) == 4.0
    assert path.read_text() == SOURCE
    _one_warning(capsys, "damaged kernel cache entry", str(path))


def test_a_lock_or_numba_folder_replaced_is_rebuilt(cache, capsys, monkeypatch):
    monkeypatch.setattr(cachedir, "_DAMAGE_SAID", [])
    path = _load().__springnet_path__
    lock = path.with_suffix(".lock")
    lock.unlink(missing_ok=True)
    lock.mkdir()
    with compiled.compile_lock(compiled.load_module(source=SOURCE)):
        pass
    assert lock.is_file()
    _one_warning(capsys, "damaged kernel cache entry", str(lock))
    shutil.rmtree(cache / "__pycache__")
    (cache / "__pycache__").write_text("not a folder")
    compiled._MODULES.clear()
    monkeypatch.setattr(cachedir, "_DAMAGE_SAID", [])
    assert _load().twice(2.0) == 4.0
    assert (cache / "__pycache__").is_dir()
    _one_warning(capsys, "damaged kernel cache entry", "__pycache__")


@pytest.mark.parametrize("where, says", [("file", "is a file, not a folder"), ("inside", "is a file, not a folder"),
                                         ("/dev/null", "/dev/null is a device, not a folder")])
def test_an_unusable_cache_says_what_is_wrong(tmp_path, monkeypatch, capsys, where, says):
    blocker = tmp_path / "blocker"
    blocker.write_text("a file where the cache folder should be")
    path = {"file": blocker, "inside": blocker / "cache", "/dev/null": Path("/dev/null")}[where]
    monkeypatch.setenv("SPRINGNET_CACHE", str(path))
    monkeypatch.setattr(cachedir, "_FALLBACK", {})
    folder = compiled.cache_dir()
    line = _one_warning(capsys, f"the kernel cache {path} cannot be used (", says + ")", "removed at exit")
    assert "File exists" not in line and folder.is_dir()
    shutil.rmtree(folder)
    assert cachedir.usable_cache() is None and cachedir.cache_problem(path).endswith(says)


FALLBACK_CHILD = textwrap.dedent("""
    import sys
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing as mp
    from springnet import cachedir
    from springnet.cli import main
    from springnet.solver import compiled
    assert main(["simulate", "sls", "--out", "relax", "-q"]) == 0      # a relaxation compiles nothing
    print("after relaxation:", cachedir._FALLBACK)
    def in_worker():
        return str(compiled.cache_dir())
    if sys.argv[1] == "worker":
        with ProcessPoolExecutor(1, mp_context=mp.get_context("fork")) as ex:
            print("worker:", ex.submit(in_worker).result())
    else:
        src = sys.argv[2]
        mod = compiled.load_module(source=src)
        compiled.warm_module(mod, src, lambda m: m.twice(1.5))
        print("here:", mod.__springnet_path__)
""")


@pytest.mark.parametrize("who", ["here", "worker"])
def test_the_fallback_folder_is_made_when_needed_and_removed_at_exit(tmp_path, who):
    """An unusable SPRINGNET_CACHE: a run that compiles nothing makes no temporary folder (nor says
    anything); one that compiles, here or in a pool worker, makes it and removes it at exit."""
    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir()
    env = dict(os.environ, SPRINGNET_CACHE="/dev/null", TMPDIR=str(tmpdir), MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-c", FALLBACK_CHILD, who, SOURCE], capture_output=True, text=True,
                          timeout=300, env=env, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "after relaxation: {}" in proc.stdout, proc.stdout
    assert f"{who}: {tmpdir}{os.sep}springnet-cache-" in proc.stdout, proc.stdout
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and "/dev/null is a device, not a folder" in lines[0], proc.stderr
    assert not list(tmpdir.glob("springnet-cache-*")), "the temporary kernel folder was left behind"


def test_warmup_needs_no_kernel_cache_when_the_package_holds_the_kernels(monkeypatch, capsys):
    """The integrators and the generic sample are compiled into the package (solver.numba_cache): an unusable
    SPRINGNET_CACHE is no reason for warmup to refuse, nor to say anything about it."""
    from springnet.cli import main
    from springnet.solver import warmup
    monkeypatch.setenv("SPRINGNET_CACHE", "/dev/null")
    monkeypatch.setattr(cachedir, "_FALLBACK", {})
    monkeypatch.setattr(warmup, "todo", lambda: {})           # (all compiled: the case of a pip install)
    assert main(["warmup"]) == 0
    err = capsys.readouterr()
    assert err.err == "" and err.out.startswith("nothing to compile: the tapping kernels are ready ("), err
    assert "/dev/null" not in err.out and cachedir._FALLBACK == {}


def test_warmup_refuses_a_cache_that_is_not_kept(tmp_path):
    """A package that cannot hold its kernels (a system-wide install) compiles them into the kernel cache:
    when that cannot be used either, warmup refuses with one line, instead of compiling into a temporary
    folder removed at exit (of no use to a later run)."""
    env = dict(package_copy(tmp_path / "package", "unwritable"), SPRINGNET_CACHE="/dev/null", MPLBACKEND="Agg",
               TMPDIR=str(tmp_path))
    try:
        proc = subprocess.run([sys.executable, "-m", "springnet", "warmup"], capture_output=True, text=True,
                              timeout=120, env=env, cwd=tmp_path)
    except subprocess.TimeoutExpired:
        pytest.fail("warmup compiled the kernels (into a temporary folder) instead of refusing the kernel cache")
    lines = proc.stderr.splitlines()
    assert proc.returncode == 2, proc.stderr + proc.stdout
    assert len(lines) == 1 and lines[0].startswith("error: the kernel cache /dev/null cannot be used (/dev/null is "
                                                    "a device, not a folder)") and "SPRINGNET_CACHE" in lines[0], proc
    assert "only loads them" not in proc.stdout
    assert not list(tmp_path.glob("springnet-cache-*")), "a temporary kernel folder was made for nothing"


def test_the_first_run_compile_cost_is_one_table(cache, monkeypatch):
    """Issue 17: README said ~50 s, the notice ~20 s, measured 23-44 s. One measured table in the code; the
    notices are computed from it (an integrator compiled on its first use, a model's own equations on its
    first run), warmup's estimate too; README and docs/format.md quote it."""
    import springnet
    from springnet import progress
    from springnet.experiments.base import parse_block
    from springnet.experiments.tapping import STEADY_FIELDS, TipRun, parse_cantilever, parse_tip
    from springnet.solver import csample, kernels, warmup
    table = compiled.compile_cost_table()
    readme, fmt = (REPO / "README.md").read_text(), (REPO / "docs" / "format.md").read_text()
    assert table in readme and table in fmt
    every = [p for parts in warmup.GROUPS.values() for p in parts]
    assert sorted(every) == sorted(compiled.BUILT)            # warmup compiles what pip install does
    assert f"~{warmup.cpu_seconds(every)} s of CPU" in readme
    said = []
    monkeypatch.setattr(progress, "say", said.append)
    # an integrator on its first use, as on a machine where none is compiled yet (nothing is compiled here:
    # the notice comes before the first call)
    monkeypatch.setattr(kernels, "_LOADED", {})
    monkeypatch.setattr(kernels, "is_compiled", lambda dispatcher: False)
    for method in ("DOP853", "Radau", "ExpDOP853"):
        said.clear()
        kernels.integrator(method)
        assert len(said) == 1 and f"~{compiled.compile_seconds(method)} s;" in said[0], said
        assert f"| {compiled.compile_seconds(method)} s |" in table

    # a nonlinear network's equations compiled by numba on the model's first run (stopped once said)
    class Said(Exception):
        pass

    def stop(mod, source, warm):
        raise Said

    monkeypatch.setattr(csample, "compiler", lambda: None)
    monkeypatch.setattr(compiled, "will_compile", lambda mod, fn: True)
    monkeypatch.setattr(compiled, "warm_module", stop)
    run = TipRun(springnet.load("snls"), parse_cantilever({}), parse_tip({}), {"backend": "compiled"},
                 parse_block({}, STEADY_FIELDS, allow_type=False))
    said.clear()
    with pytest.raises(Said):
        compiled.CompiledStepper(run._machine(80e-9), method="DOP853", atol=1e-12)
    assert len(said) == 1 and f"~{compiled.compile_seconds('generated')} s;" in said[0], said
    assert f"| {compiled.compile_seconds('generated')} s |" in table
