"""The fuzzer's corpus of what springnet keeps on disk (issue 18): hostile SPRINGNET_CACHE values, damaged
kernel-cache states, output-folder states and figure options that name files, each run through
springnet.cli.main with the harness of fuzz_helpers.py and judged by its contract (a success or one clear
error; never a traceback, exit 3 or a hang), with the invariants of each class on top:

* an unusable cache: a run that compiles nothing says nothing and leaves no temporary folder; warmup, whose
  kernels the package holds, succeeds and says nothing about it either (that warmup refuses such a cache
  where the package cannot hold the kernels: tests/solver/test_kernel_cache.py);
* a damaged cache: the tapping run succeeds, at most one `warning:` line, no code run from a pickle -- a
  nonlinear network's equations compiled by numba (module, numba's files) or as a C library (run in a
  process of its own: a library that crashes the process when loaded must not take the session along);
* an output folder: what is not springnet's is never removed (also with --force), a rerun takes it over;
* figures: an --only naming nothing, a --validation that is a run's file or cannot be written: refused first.

The cases that make numba compile the equations again (a damaged module or numba file: a compile each) are
`slow`; the rest take a few seconds in all (the kernel is copied from the session's cache, not compiled; a
C library is compiled again in a fraction of a second)."""
from __future__ import annotations

import json
import os
import pickle
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

import fuzz_helpers as fh

sys.path.insert(0, str(fh.REPO / "tests" / "solver"))
from kernel_cache_helpers import NUMBA, entry_files, seed, tapping_scene, truncate_all  # noqa: E402

pytestmark = pytest.mark.fuzz

RELAXATION = "model: sls\nexperiment: {type: relaxation, displacement: -5 nm, duration: 20 us}\n"


def _record(label, o, tmp_path, text=None, path=None, outdir=None):
    """A case counted in the fuzzer's session report (and a reproducer if it breaks the contract): its kind."""
    return fh.expect(f"store corpus: {label}", o, outdir=outdir, mutant_text=text, mutant_path=path,
                     reproducers=tmp_path / "fuzz-reproducers")


@pytest.fixture()
def fresh_compiled(monkeypatch):
    """This process's memory of kernels and caches forgotten, so that a case reads the cache's files."""
    from springnet import cachedir
    from springnet.solver import compiled, csample, kernel_api
    monkeypatch.setattr(compiled, "_MODULES", {})
    monkeypatch.setattr(kernel_api, "_ENTRY", {})          # (the entry points compiled or loaded, by sample)
    monkeypatch.setattr(compiled, "_LOADED", set())
    monkeypatch.setattr(csample, "_LOADED", {})
    monkeypatch.setattr(csample, "_SAID", [])
    monkeypatch.setattr(cachedir, "_FALLBACK", {})
    monkeypatch.setattr(cachedir, "_DAMAGE_SAID", [])
    return compiled


@pytest.fixture(scope="module")
def kernels_ready():
    """The package's kernels compiled (or loaded: they usually are), so that a warmup case has nothing to
    compile and stays within the case's time bound."""
    from springnet.solver import kernels
    kernels.compile_all()


# ------------------------------------------------------------------ hostile SPRINGNET_CACHE values
def _hostile_cache(name, case: Path):
    """(value, usable): a SPRINGNET_CACHE value and whether a folder can be kept there."""
    blocker = case / "a_file"
    blocker.write_text("not a folder")
    if name == "a file":
        return str(blocker), False
    if name == "inside a file":
        return str(blocker / "cache"), False
    if name == "/dev/null":
        return "/dev/null", False
    if name == "inside /dev/null":
        return "/dev/null/cache", False
    if name == "a broken link":
        (case / "dangling").symlink_to(case / "nowhere" / "at all")
        return str(case / "dangling"), False
    if name == "a link loop":
        (case / "loop_a").symlink_to(case / "loop_b")
        (case / "loop_b").symlink_to(case / "loop_a")
        return str(case / "loop_a"), False
    if name == "a name too long":
        return str(case / ("x" * 300)), False
    if name == "/proc (not writable)":
        return "/proc", False
    if name == "a file in /proc":
        return "/proc/version", False
    if name == "relative":
        return "rel/cache", True
    if name == "an unknown user's ~":
        return "~no_such_user_springnet/cache", True
    if name == "a newline and spaces":
        return str(case / "with\nnewline and spaces"), True
    raise ValueError(name)


HOSTILE = ["a file", "inside a file", "/dev/null", "inside /dev/null", "a broken link", "a link loop",
           "a name too long", "/proc (not writable)", "a file in /proc", "relative", "an unknown user's ~",
           "a newline and spaces"]


@pytest.mark.parametrize("name", HOSTILE)
def test_hostile_cache_value(name, tmp_path, monkeypatch, fresh_compiled, kernels_ready):
    from springnet import cachedir
    case = tmp_path / "case"
    case.mkdir()
    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir()
    value, usable = _hostile_cache(name, case)
    monkeypatch.chdir(case)                 # a relative value names a folder here, not in the repository
    monkeypatch.setenv("SPRINGNET_CACHE", value)
    monkeypatch.setenv("TMPDIR", str(tmpdir))
    import tempfile
    monkeypatch.setattr(tempfile, "tempdir", None)          # (tempfile reads TMPDIR again)
    scene = case / "relax.yaml"
    scene.write_text(RELAXATION)
    out = case / "out"
    o = fh.run_cli(["simulate", scene, "--out", out], cwd=case)
    assert _record(f"SPRINGNET_CACHE: {name}", o, tmp_path, RELAXATION, scene) == "success"
    assert o.stderr == "", f"a run that compiles nothing warned about the cache:\n{o.describe()}"
    assert not list(tmpdir.glob("springnet-cache-*")), "a temporary kernel folder was made for nothing"
    assert (cachedir.usable_cache() is not None) == usable, (name, cachedir.cache_problem(
        cachedir.configured_cache()))
    if not usable:
        w = fh.run_cli(["warmup"], cwd=case)
        assert _record(f"warmup, SPRINGNET_CACHE: {name}", w, tmp_path) == "success", w.describe()
        assert w.stderr == "" and w.stdout.startswith("nothing to compile"), w.describe()
        assert not list(tmpdir.glob("springnet-cache-*")), "a temporary kernel folder was made for nothing"


# ------------------------------------------------------------------ damaged kernel-cache states
@pytest.fixture(scope="module")
def pristine(tmp_path_factory):
    """A kernel cache holding what a tapping run leaves there (copied from the session's cache)."""
    base = tmp_path_factory.mktemp("pristine")
    seed(base / "cache", base)
    return base / "cache"


def _module(cache: Path) -> Path:
    return next(cache.glob("scene_*.py"))


def _evil_pickle(path: Path):
    class Evil:
        def __reduce__(self):
            return (os.system, (f"touch {fh.PWNED}",))
    path.write_bytes(pickle.dumps({"format": 1, "kind": "scene", "key": path.stem.split("_", 1)[1],
                                   "payload": Evil()}))


def _folder_for(path: Path):
    """A folder (with a file in it) where the file ``path`` was."""
    path.unlink(missing_ok=True)
    path.mkdir()
    (path / "inside").write_text("x")


def _file_for(folder: Path):
    """A file where the folder ``folder`` was."""
    shutil.rmtree(folder)
    folder.write_text("a file in place of a folder")


def _stray_temporaries(cache, module, numba):
    (cache / f".{module.name}.123.tmp").write_text("half")
    (cache / "__pycache__" / f"{numba[0].name}.tmp.abcdef").write_bytes(b"\x00")
    (cache / "derived" / ".x.pkl.99.tmp").write_bytes(b"\x00")


def _each(files, fn):
    for f in files:
        fn(f)


def _halve(f: Path):
    f.write_bytes(f.read_bytes()[: f.stat().st_size // 2])


OTHER_KEY = pickle.dumps({"format": 1, "kind": "scene", "key": "0" * 32, "payload": [1, 2]})

# name -> (damage(cache, module, numba files, derived entries), whether springnet must say so)
DAMAGES = {
    "lock garbage": (lambda c, m, n, d: m.with_suffix(".lock").write_bytes(b"\xff\x00 garbage"), False),  # never read
    "lock is a folder": (lambda c, m, n, d: _folder_for(m.with_suffix(".lock")), True),
    "stray temporaries": (lambda c, m, n, d: _stray_temporaries(c, m, n), False),
    "derived entries truncated": (lambda c, m, n, d: truncate_all(c / "derived"), True),
    "derived entries are folders": (lambda c, m, n, d: _each(d, _folder_for), True),
    "derived folder is a file": (lambda c, m, n, d: _file_for(c / "derived"), True),
    "derived entry runs code": (lambda c, m, n, d: _each(d, _evil_pickle), True),
    "derived entry of another key": (lambda c, m, n, d: _each(d, lambda f: f.write_bytes(OTHER_KEY)), True),
    "module truncated": (lambda c, m, n, d: m.write_bytes(m.read_bytes()[:500]), True),
    "module is a folder": (lambda c, m, n, d: _folder_for(m), True),
    "numba index truncated": (lambda c, m, n, d: _each([f for f in n if f.suffix == ".nbi"], _halve), True),
    "entry points' numba index truncated": (lambda c, m, n, d: _each([f for f in entry_files(m) if f.suffix == ".nbi"],
                                                                      _halve), True),
    # the module's own numba files are not read while its entry points' are cached (which hold its code)
    "module's numba files truncated": (lambda c, m, n, d: _each([f for f in n if f.name.startswith(m.stem)], _halve),
                                       False),
    "numba object code garbage": (lambda c, m, n, d: _each([f for f in n if f.suffix == ".nbc"],
                                                           lambda f: f.write_bytes(b"\x80\x04 not numba's")), True),
    "__pycache__ is a file": (lambda c, m, n, d: _file_for(c / "__pycache__"), True),
    "everything truncated": (lambda c, m, n, d: truncate_all(c), True),
}


def _damage(name, cache: Path):
    """Apply the damage ``name``; returns whether springnet must say so (a warning line). The numba files
    handed to a damage: the module's, then its entry points' (solver.kernel_api)."""
    module = _module(cache)
    damage, says = DAMAGES[name]
    damage(cache, module, sorted((cache / "__pycache__").glob(module.stem + ".*")) + entry_files(module),
           sorted((cache / "derived").glob("*.pkl")))
    return says


CHEAP = ["lock garbage", "lock is a folder", "stray temporaries", "derived entries truncated",
         "derived entries are folders", "derived folder is a file", "derived entry runs code",
         "derived entry of another key", "module's numba files truncated"]
RECOMPILE = ["module truncated", "module is a folder", "numba index truncated", "entry points' numba index truncated",
             "numba object code garbage", "__pycache__ is a file", "everything truncated"]


def _damaged_cache_case(name, pristine, tmp_path, monkeypatch):
    """A case of DAMAGES: the equations compiled by numba (no C compiler), in this process."""
    cache = tmp_path / "cache"
    shutil.copytree(pristine, cache, symlinks=True)
    says = _damage(name, cache)
    monkeypatch.setenv("SPRINGNET_CACHE", str(cache))
    for k, v in NUMBA.items():
        monkeypatch.setenv(k, v)
    scene = tapping_scene(tmp_path)
    out = tmp_path / "out"
    fh.PWNED.unlink(missing_ok=True)
    o = fh.run_cli(["simulate", scene, "--out", out, "-q"], cwd=tmp_path)
    assert not fh.PWNED.exists(), "a pickle in the cache ran code"
    assert _record(f"damaged cache: {name}", o, tmp_path, scene.read_text(), scene) == "success"
    lines = o.stderr.splitlines()
    assert len(lines) == int(says), f"expected {int(says)} warning line(s):\n{o.describe()}"
    if says:
        assert lines[0].startswith("warning: discarded a damaged kernel cache entry ("), lines
    # rebuilt for good: the next run says nothing
    import springnet.cachedir as cachedir
    import springnet.solver.compiled as compiled
    monkeypatch.setattr(compiled, "_MODULES", {})
    monkeypatch.setattr(cachedir, "_DAMAGE_SAID", [])
    again = fh.run_cli(["simulate", scene, "--out", out, "-q"], cwd=tmp_path)
    assert _record(f"damaged cache: {name}, rebuilt", again, tmp_path) == "success" and again.stderr == "", \
        again.describe()


@pytest.mark.parametrize("name", CHEAP)
def test_damaged_cache(name, pristine, tmp_path, monkeypatch, fresh_compiled):
    _damaged_cache_case(name, pristine, tmp_path, monkeypatch)


@pytest.mark.slow
@pytest.mark.parametrize("name", RECOMPILE)
def test_damaged_cache_rebuilt_by_compiling(name, pristine, tmp_path, monkeypatch, fresh_compiled):
    _damaged_cache_case(name, pristine, tmp_path, monkeypatch)


# the C library of the equations (solver.csample): name -> damage(library), each said
def _library(cache: Path) -> Path:
    return next(cache.glob("c_*.so"))


C_DAMAGES = {
    "C library truncated": lambda lib: lib.write_bytes(lib.read_bytes()[: lib.stat().st_size // 2]),
    "C library truncated, garbage appended": lambda lib: lib.write_bytes(lib.read_bytes()[: lib.stat().st_size // 2]
                                                                         + b"\x80\x04garbage\xff\x00"),
    "C library garbage": lambda lib: lib.write_bytes(b"\x7fELF not a library at all"),
    "C library is a folder": _folder_for,
    "C library empty": lambda lib: lib.write_bytes(b""),
}


def _run_process(args, cwd, env) -> "fh.Outcome":
    """``python -m springnet ARGS`` in a process of its own, judged as fh.run_cli's outcomes are (a signal that
    kills it is an exit status that is no outcome of the contract)."""
    env = dict({k: v for k, v in os.environ.items() if k not in ("SPRINGNET_DEBUG", "SPRINGNET_PROGRESS", "SPRINGNET_CC")},
               SPRINGNET_MAX_WALL_TIME=fh.WALL_TIME, MPLBACKEND="Agg", **env)
    args = [str(a) for a in args]
    t0 = time.perf_counter()
    try:
        p = subprocess.run([sys.executable, "-m", "springnet", *args], capture_output=True, text=True, cwd=cwd,
                           env=env, timeout=fh.CASE_SECONDS + 120)
        return fh.Outcome(args[0], p.returncode, p.stdout, p.stderr, time.perf_counter() - t0, args=args)
    except subprocess.TimeoutExpired as err:
        return fh.Outcome(args[0], None, err.stdout or "", err.stderr or "", time.perf_counter() - t0,
                          timed_out=True, args=args)


@pytest.mark.parametrize("name", list(C_DAMAGES))
def test_damaged_c_library(name, pristine, tmp_path):
    """The equations compiled by the C compiler: a damaged library in the cache is discarded and compiled
    again, said once; the next run says nothing."""
    cache = tmp_path / "cache"
    shutil.copytree(pristine, cache, symlinks=True)
    C_DAMAGES[name](_library(cache))
    scene = tapping_scene(tmp_path)
    out = tmp_path / "out"
    env = {"SPRINGNET_CACHE": str(cache)}
    o = _run_process(["simulate", scene, "--out", out, "-q"], tmp_path, env)
    assert _record(f"damaged cache: {name}", o, tmp_path, scene.read_text(), scene) == "success"
    lines = o.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: discarded a damaged kernel cache entry ("), o.describe()
    assert _library(cache).is_file()
    again = _run_process(["simulate", scene, "--out", out, "-q"], tmp_path, env)
    assert _record(f"damaged cache: {name}, rebuilt", again, tmp_path) == "success" and again.stderr == "", \
        again.describe()


# ------------------------------------------------------------------ output-folder states
def _manifest(out, **data):
    out.mkdir(parents=True, exist_ok=True)
    (out / ".springnet-run.json").write_text(data.pop("_text", None) or json.dumps(data))


def _folder_state(name, case: Path, out: Path):
    """Make the state ``name`` in ``out``; returns (files that are not springnet's, whether a plain run
    must be refused)."""
    (case / "sentinel").write_text("outside")
    if name == "a foreign file":
        out.mkdir()
        (out / "data.csv").write_text("precious")
        return ["data.csv"], True
    if name == "a manifest of another run":
        _manifest(out, inputs="another", files=["timeseries.csv"], store=None, status="complete")
        (out / "timeseries.csv").write_text("theirs")
        return [], True
    if name == "a truncated manifest":
        _manifest(out, _text='{"inputs": "abc", "files": ["timeseries.cs')
        (out / "timeseries.csv").write_text("x")
        return [], True
    if name == "a manifest of the wrong types":
        _manifest(out, inputs=5, files=[1, None, {"a": 1}], store=["points"])
        return [], False
    if name == "a manifest reaching outside":
        _manifest(out, inputs="another", files=["../sentinel", "/etc/hostname", "a/../../sentinel", "."], store="..")
        return [], True
    if name == "a manifest reaching through a link":
        (case / "elsewhere").mkdir()
        (case / "elsewhere" / "precious").write_text("outside")
        (case / "elsewhere" / "point-00000-x.json").write_text("outside")
        out.mkdir()
        (out / "link").symlink_to(case / "elsewhere")
        _manifest(out, inputs="another", files=["link/precious"], store="link", store_files="*")
        return ["link/precious", "link/point-00000-x.json"], True
    if name == "a manifest that is a folder":
        out.mkdir()
        (out / ".springnet-run.json").mkdir()
        return [], True
    if name == "a store that is a file":
        _manifest(out, inputs="another", files=[], store="points")
        (out / "points").write_text("a file named like the store")      # (not a store: left alone)
        return ["points"], True
    if name == "a listed subfolder with a user's file":
        _manifest(out, inputs="another", files=["maxwell", "maxwell/fit.json"], store=None)
        (out / "maxwell").mkdir()
        (out / "maxwell" / "fit.json").write_text("{}")
        (out / "maxwell" / "notes.txt").write_text("mine")
        return ["maxwell/notes.txt"], True
    if name == "stray temporaries":
        out.mkdir()
        (out / ".timeseries.csv.999.tmp").write_text("half")
        (out / ".fig3.999.tmp").mkdir()
        return [], False
    if name == "a file as the folder":
        out.write_text("a file")
        return [], True
    raise ValueError(name)


FOLDERS = ["a foreign file", "a manifest of another run", "a truncated manifest", "a manifest of the wrong types",
           "a manifest reaching outside", "a manifest reaching through a link", "a manifest that is a folder", "a store that is a file",
           "a listed subfolder with a user's file", "stray temporaries", "a file as the folder"]


@pytest.mark.parametrize("name", FOLDERS)
def test_output_folder_state(name, tmp_path):
    case = tmp_path / "case"
    case.mkdir()
    out = case / "out"
    theirs, refused = _folder_state(name, case, out)
    scene = case / "relax.yaml"
    scene.write_text(RELAXATION)
    o = fh.run_cli(["simulate", scene, "--out", out], cwd=case)
    kind = _record(f"output folder: {name}", o, tmp_path, RELAXATION, scene)
    assert kind == ("clean error" if refused else "success"), o.describe()
    if kind == "clean error" and out.is_dir():
        f = fh.run_cli(["simulate", scene, "--out", out, "--force"], cwd=case)
        _record(f"output folder: {name} --force", f, tmp_path, RELAXATION, scene)
    for rel in theirs:
        assert (out / rel).is_file(), f"{rel} (not springnet's) was removed"
    assert (case / "sentinel").read_text() == "outside"
    assert Path("/etc/hostname").exists()
    if (out / "summary.json").is_file():           # a folder springnet ran in: its rerun takes it over
        again = fh.run_cli(["simulate", scene, "--out", out], cwd=case)
        if theirs:
            assert _record(f"output folder: {name}, rerun", again, tmp_path, outdir=False) == "clean error" \
                and "did not write" in again.stderr
        else:
            assert _record(f"output folder: {name}, rerun", again, tmp_path) == "success", again.describe()


# ------------------------------------------------------------------ figure options that name files
FIGURE_CASES = {
    "--only ''": (["--only", ""], "names no figure"),
    "--only ','": (["--only", ","], "names no figure"),
    "--only ' , ,'": (["--only", " , ,"], "names no figure"),
    "--only fig99": (["--only", "fig99"], "no figure 'fig99'"),
    "--validation a figure's PNG": (["--validation", "{out}/fig1.png"], "one of this run's figure files"),
    "--validation a figure's SVG (--only)": (["--only", "fig3", "--validation", "{out}/fig3.svg"],
                                             "one of this run's figure files"),
    "--validation a figure's table": (["--only", "fig3", "--validation", "{out}/fig3b_sls_relaxation.csv"],
                                      "one of this run's figure files"),
    "--validation the output folder": (["--validation", "{out}"], "a folder"),
    "--validation inside a file": (["--validation", "{case}/a_file/validation.md"], "is a file, not a folder"),
}


@pytest.mark.parametrize("name", sorted(FIGURE_CASES))
def test_figures_option(name, tmp_path):
    case = tmp_path / "case"
    out = case / "figs"
    out.mkdir(parents=True)
    (case / "a_file").write_text("x")
    args, says = FIGURE_CASES[name]
    args = [a.format(out=out, case=case) for a in args]
    o = fh.run_cli(["figures", "--quick", "--workers", "1", "--out", out, *args], cwd=case, seconds=30)
    assert _record(f"figures option: {name}", o, tmp_path) == "clean error", o.describe()
    assert says in o.stderr.splitlines()[-1], o.describe()
    assert sorted(os.listdir(out)) == [], "a refused figures run wrote files"
