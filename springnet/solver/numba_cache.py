"""Where numba keeps springnet's compiled kernels.

The package's own kernel modules (solver.dop853, solver.radau, solver.expdop853, solver.generic and the
entry points of solver.kernel_api) are cached beside them, in the package's ``__pycache__``: that is
where ``pip install``'s build step compiles them (setup.py), so a fresh install runs without compiling.
Their stamp is the file's content (not its modification time, which an install changes). Where the
package folder cannot be written (a system-wide install), they are compiled once into the kernel cache
folder instead (``$SPRINGNET_CACHE``, default ``~/.cache/springnet``). The entry points of a generated
sample (qualified names ``<name>__m<hash>``) always go to the kernel cache folder, beside the sample's
module, so that ``springnet cache clear`` removes them with it.

Registered with numba when this module is imported (solver.kernel_api imports it before defining any
kernel function, so every springnet kernel is located here).
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

from numba.core import caching

PACKAGE = Path(__file__).resolve().parents[1]          # the springnet package folder
BUILT_TAGS = ("generic", "DOP853", "ExpDOP853", "Radau")


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / f".write-test-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
        return True
    except OSError:
        return False


def kernel_folder(py_file: str, qualname: str) -> Path:
    """The folder numba caches the kernel function ``qualname`` of the package file ``py_file`` in."""
    tag = qualname.rsplit("__", 1)[1] if "__" in qualname else None
    here = Path(py_file).resolve().parent / "__pycache__"
    if tag is not None and tag not in BUILT_TAGS:           # a generated sample's entry points
        from ..cachedir import cache_dir
        return cache_dir() / "__pycache__"
    if _writable(here):
        return here
    from ..cachedir import cache_dir
    rel = Path(py_file).resolve().parent.relative_to(PACKAGE.parent)
    return cache_dir() / "package" / rel


class PackageLocator(caching._CacheLocator):
    """numba cache locator of springnet's kernel modules (see the module docstring)."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(kernel_folder(py_file, getattr(py_func, "__qualname__", py_func.__name__)))

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        with open(self._py_file, "rb") as f:
            return hashlib.sha256(f.read()).hexdigest()

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            inside = Path(py_file).resolve().is_relative_to(PACKAGE / "solver")
        except (OSError, ValueError):
            return None
        if not inside or not os.path.exists(py_file):
            return None
        self = cls(py_func, py_file)
        try:
            self.ensure_cache_path()
        except OSError:
            return None
        return self


def register() -> None:
    """Put PackageLocator first in numba's list of cache locators (once)."""
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")
    for holder in {impl, *impl.__subclasses__()}:
        classes = holder.__dict__.get("_locator_classes")
        if classes is not None and PackageLocator not in classes:
            classes.insert(0, PackageLocator)


register()
