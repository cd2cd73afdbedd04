"""A kernel cache of one's own holding a real model's compiled equations, without compiling them again: the
files a tapping run of TAPPING (a nonlinear network: its equations are compiled for it into the kernel
cache, the integrators are the package's) leaves in a cache -- the generated sample's module, numba's
index and object code of it and of its entry points, its lock, the C library of the same equations, the
derived scenes -- copied from the test session's cache; and the damage done to them. (A module of its
own: tests/solver/test_kernel_cache.py and tests/fuzz/test_store_corpus.py use it.)"""
from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
from pathlib import Path

TAPPING = "model: snls\nexperiment: {type: tapping, z_c: 80 nm, cantilever: {Q: [30]}}\n"
NUMBA = {"SPRINGNET_CC": "0"}           # the environment of a run whose equations numba compiles (no C compiler)


def tapping_scene(folder: Path) -> Path:
    path = Path(folder) / "tapping.yaml"
    path.write_text(TAPPING)
    return path


@contextlib.contextmanager
def environment(**values):
    """os.environ with ``values`` set (None: unset) for the block."""
    old = {k: os.environ.get(k) for k in values}
    try:
        for k, v in values.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _scene():
    """TAPPING's tip scene (one cantilever mode), whose sample the run compiles."""
    import springnet
    return springnet.load("snls").scene(1)


def library_path(folder: Path, scene) -> Path:
    """Where solver.csample keeps the C library of ``scene``'s equations in the cache ``folder`` (its name:
    a hash of the C source, the compiler and its flags)."""
    from springnet.solver import csample
    key = hashlib.sha256((scene.c_source + "\0" + csample.compiler() + "\0" + " ".join(csample.FLAGS)).encode()
                         ).hexdigest()[:20]
    return Path(folder) / f"c_{key}.so"


def session_kernel(tmp: Path) -> tuple:
    """(module, library): the generated sample's module and its C library in the session's kernel cache,
    after runs of TAPPING there with numba and with the C compiler (which compile them once if that cache
    does not hold them yet, else only load them)."""
    from springnet.cli import main
    from springnet.solver import compiled, csample
    assert csample.compiler() is not None, "no C compiler on this machine (cc, gcc or clang)"
    for env, out in ((NUMBA, "seed-numba"), ({"SPRINGNET_CC": None}, "seed-c")):
        with environment(**env):
            assert main(["simulate", str(tapping_scene(tmp)), "--out", str(tmp / out), "-q"]) == 0
    scene = _scene()
    path = compiled.load_module(source=compiled.sample_source(scene)).__springnet_path__
    assert compiled.numba_files(path), "the session's cache holds no numba files of the generated sample"
    library = library_path(path.parent, scene)
    assert library.is_file(), f"the session's cache holds no C library of the generated sample ({library.name})"
    return path, library


def entry_files(module: Path) -> list:
    """numba's files of the generated sample's entry points (solver.kernel_api: ``<name>__m<hash>``, always in
    the kernel cache's ``__pycache__``, whatever NUMBA_CACHE_DIR says)."""
    key = module.stem.split("_", 1)[1]
    return sorted((module.parent / "__pycache__").glob(f"kernel_api.*__m{key}-*"))


def seed(dst: Path, tmp: Path, numba_dir: Path | None = None) -> Path:
    """Copy into the empty folder ``dst`` what TAPPING leaves in a kernel cache; numba's files of the module
    in the layout it uses with NUMBA_CACHE_DIR=``numba_dir`` (default: ``__pycache__`` beside the module),
    those of the entry points in ``__pycache__``. Modification times are kept (numba's index checks the
    module's). Returns the module's path in ``dst``."""
    from numba.core.caching import UserProvidedCacheLocator

    from springnet.solver import compiled
    src, library = session_kernel(tmp)
    dst = Path(dst).resolve()
    dst.mkdir(parents=True, exist_ok=True)
    module = dst / src.name
    shutil.copy2(src, module)
    shutil.copy2(library, dst / library.name)
    if src.with_suffix(".lock").exists():
        shutil.copy2(src.with_suffix(".lock"), module.with_suffix(".lock"))
    where = (Path(numba_dir).resolve() / UserProvidedCacheLocator.get_suitable_cache_subpath(str(module))
             if numba_dir is not None else dst / "__pycache__")
    where.mkdir(parents=True, exist_ok=True)
    for f in compiled.numba_files(src):
        shutil.copy2(f, where / f.name)
    entries = entry_files(src)
    assert entries, "the session's cache holds no numba files of the generated sample's entry points"
    (dst / "__pycache__").mkdir(exist_ok=True)
    for f in entries:
        shutil.copy2(f, dst / "__pycache__" / f.name)
    if (src.parent / "derived").is_dir():
        shutil.copytree(src.parent / "derived", dst / "derived")
    return module


def truncate_all(folder: Path) -> list:
    """Every file under ``folder`` cut to half its size, garbage bytes appended; returns them."""
    damaged = []
    for root, _dirs, files in os.walk(folder):
        for name in files:
            f = Path(root) / name
            data = f.read_bytes()
            f.write_bytes(data[: len(data) // 2] + b"\x80\x04garbage\xff\x00")
            damaged.append(f)
    return damaged
