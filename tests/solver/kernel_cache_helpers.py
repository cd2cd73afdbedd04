"""A kernel cache of one's own holding a real tapping kernel, without compiling it again: the files a
tapping run of TAPPING leaves in a cache (the generic kernel's module, numba's index and object code of
it, its lock, the derived scenes), copied from the test session's cache; and the damage done to them.
(A module of its own: tests/solver/test_kernel_cache.py and tests/fuzz/test_store_corpus.py use it.)"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

TAPPING = "model: sls\nexperiment: {type: tapping, z_c: 80 nm, cantilever: {Q: [30]}}\n"


def tapping_scene(folder: Path) -> Path:
    path = Path(folder) / "tapping.yaml"
    path.write_text(TAPPING)
    return path


def session_kernel(tmp: Path) -> Path:
    """The generic kernel's module in the session's kernel cache, after a run of TAPPING there (which
    compiles it once if that cache does not hold it yet, else only loads it)."""
    from springnet.cli import main
    from springnet.solver import compiled
    assert main(["simulate", str(tapping_scene(tmp)), "--out", str(tmp / "seed-run"), "-q"]) == 0
    path = compiled.load_module(source=compiled.generic_source()).__springnet_path__
    assert compiled.numba_files(path), "the session's cache holds no numba files of the generic kernel"
    return path


def seed(dst: Path, tmp: Path, numba_dir: Path | None = None) -> Path:
    """Copy into the empty folder ``dst`` what TAPPING leaves in a kernel cache; numba's files in the layout
    it uses with NUMBA_CACHE_DIR=``numba_dir`` (default: ``__pycache__`` beside the module). Returns the
    module's path in ``dst``."""
    from numba.core.caching import UserProvidedCacheLocator
    src = session_kernel(tmp)
    dst = Path(dst).resolve()
    dst.mkdir(parents=True, exist_ok=True)
    module = dst / src.name
    shutil.copy(src, module)
    if src.with_suffix(".lock").exists():
        shutil.copy(src.with_suffix(".lock"), module.with_suffix(".lock"))
    where = (Path(numba_dir).resolve() / UserProvidedCacheLocator.get_suitable_cache_subpath(str(module))
             if numba_dir is not None else dst / "__pycache__")
    where.mkdir(parents=True, exist_ok=True)
    from springnet.solver import compiled
    for f in compiled.numba_files(src):
        shutil.copy(f, where / f.name)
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
