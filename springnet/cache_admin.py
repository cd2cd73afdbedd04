"""What the kernel cache holds, and its eviction: ``springnet cache`` (where, how much, entries by kind),
``springnet cache clear`` and the automatic pruning of entries no run has used for a while.

The cache folder ($SPRINGNET_CACHE, default ~/.cache/springnet; solver/compiled.py) holds, by kind:

* a **compiled kernel** -- a nonlinear network's own equations (the integrators and the generic sample are
  compiled into the package, solver/numba_cache.py): as C, the library ``c_<hash>.so`` and its checksum ``.sha256``; with numba, its
  module ``scene_<hash>.py``, its ``.lock`` and numba's index and object code of it and of its entry points
  (``__pycache__/scene_<hash>.*`` and ``__pycache__/kernel_api._c_*__m<hash>-*``, or under
  ``NUMBA_CACHE_DIR``) — named by the hash of its source, so that every upgrade of springnet (or numba,
  or Python, or the C compiler) leaves the previous kernels unused;
* a **derived scene** (springnet/cache.py): ``derived/scene_<hash>.pkl``, keyed by springnet's own source;
* a **temporary** (``<name>.<pid>.tmp``) a process killed while writing left behind.

An entry was last used at the latest modification or access time of its files (a derived scene's file is
touched when it is read; the kernels this process loaded are touched before pruning). Pruning removes the
entries not used for :data:`UNUSED_DAYS` days and the temporaries of processes that are gone; it runs at
the end of a command at most once every :data:`PRUNE_EVERY_HOURS` hours (a stamp file ``.last-prune`` in the
folder says when it last ran), said in one line when it removed anything. A kernel whose lock another
process holds (compiling or loading it) is never removed. Only files springnet names are touched: anything
else in the folder stays.
"""
from __future__ import annotations

import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

UNUSED_DAYS = 30              # an entry not used for this long is pruned
PRUNE_EVERY_HOURS = 24        # automatic pruning at most this often
STAMP = ".last-prune"
KINDS = {"kernel": "compiled kernels (c_*.so; scene_*.py, their numba object code and locks)",
         "derived": "derived scenes (derived/*.pkl)",
         "temporary": "temporaries left by killed processes (*.<pid>.tmp)"}
_KERNEL = re.compile(r"^(scene_[0-9a-f]+)\.")        # scene_<hash>.py, .lock, numba's scene_<hash>.<fn>-...
_C_KERNEL = re.compile(r"^(c_[0-9a-f]+)\.so(\.sha256)?$")    # a generated sample compiled as C, its checksum
_ENTRY = re.compile(r"^kernel_api\._c_[a-z]+__m([0-9a-f]+)-")    # numba's entry points of scene_<hash>
_DERIVED = re.compile(r"^[a-z]+_[0-9a-f]+\.pkl$")
_TEMPORARY = re.compile(r"^\.?.+\.(?P<pid>\d+)\.tmp$")    # load_module's scene_<hash>.<pid>.tmp, cache.store's


@dataclass
class Entry:
    kind: str                 # "kernel", "derived" or "temporary"
    name: str
    files: list = field(default_factory=list)

    @property
    def size(self) -> int:
        return sum(_stat(f, "st_size") for f in self.files)

    @property
    def last_used(self) -> float:
        return max((max(_stat(f, "st_mtime"), _stat(f, "st_atime")) for f in self.files), default=0.0)

    @property
    def lock(self) -> Path | None:
        return next((f for f in self.files if f.suffix == ".lock"), None)


def _stat(path: Path, what: str):
    try:
        return getattr(path.lstat(), what)
    except OSError:
        return 0


def root() -> Path:
    """The cache folder asked for (it may not exist)."""
    from .cachedir import configured_cache
    return configured_cache()


def _numba_folder(folder: Path) -> list:
    """Where numba keeps the object code of modules in ``folder`` (solver.compiled.numba_folders; without
    numba, ``__pycache__`` beside them)."""
    try:
        from .solver.compiled import numba_folders
        places = numba_folders(folder / "scene_0.py")
    except ImportError:
        places = [folder / "__pycache__"]
    return [f for f in places if f.is_dir()]


def entries(folder: Path | None = None) -> list:
    """The cache's entries, by kind (kernels, derived scenes, temporaries), each with its files."""
    from .results import stale_temporaries
    folder = Path(folder) if folder is not None else root()
    if not folder.is_dir():
        return []
    kernels: dict = {}
    temps = [Entry("temporary", p.name, [p]) for p in stale_temporaries(folder, _TEMPORARY)]
    stale = {t.files[0] for t in temps}
    places = [folder] + _numba_folder(folder)
    for place in places:
        try:
            names = sorted(os.listdir(place))
        except OSError:
            continue
        for name in names:
            path = place / name
            if path in stale or name.endswith(".tmp"):
                continue
            m = _KERNEL.match(name) or _C_KERNEL.match(name)
            key = m[1] if m else None
            if key is None:
                e = _ENTRY.match(name)
                key = f"scene_{e[1]}" if e else None
            if key:
                kernels.setdefault(key, Entry("kernel", key)).files.append(path)
    out = list(kernels.values())
    derived = folder / "derived"
    if derived.is_dir():
        temps += [Entry("temporary", f"derived/{p.name}", [p]) for p in stale_temporaries(derived, _TEMPORARY)]
        for name in sorted(os.listdir(derived)):
            if _DERIVED.match(name):
                out.append(Entry("derived", f"derived/{name}", [derived / name]))
    return out + temps


def in_use(entry: Entry) -> bool:
    """Whether another process holds the kernel's lock (compiling or loading it)."""
    lock = entry.lock
    if lock is None:
        return False
    try:
        import fcntl
    except ImportError:             # pragma: no cover - no file locks: none is held
        return False
    try:
        with open(lock, "a") as handle:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                return True
            fcntl.flock(handle, fcntl.LOCK_UN)
    except OSError:
        return False
    return False


def remove(entry: Entry) -> int:
    """Remove an entry's files; returns the bytes freed."""
    from .results import _discard
    size = entry.size
    for f in entry.files:
        _discard(f)
    return size


def touch_loaded() -> None:
    """Mark the kernels this process loaded as used now (their module and numba's files of it)."""
    compiled = sys.modules.get("springnet.solver.compiled")
    if compiled is None:
        return                      # none loaded
    for mod in list(compiled._MODULES.values()):
        path = getattr(mod, "__springnet_path__", None)
        if path is None:
            continue
        for f in [path, *compiled.numba_files(path)]:
            try:
                os.utime(f)
            except OSError:
                pass


def prune(folder: Path | None = None, days: float = UNUSED_DAYS, now: float | None = None) -> tuple:
    """Remove the entries not used for ``days`` days and the temporaries of processes that are gone
    (kernels in use by another process are kept); returns (entries removed, bytes freed)."""
    folder = Path(folder) if folder is not None else root()
    touch_loaded()
    now = time.time() if now is None else now
    removed, freed = 0, 0
    for e in entries(folder):
        if e.kind != "temporary" and (now - e.last_used < days * 86400 or in_use(e)):
            continue
        freed += remove(e)
        removed += 1
    return removed, freed


def clear(folder: Path | None = None) -> tuple:
    """Remove every entry (kernels in use by another process are kept); returns (removed, bytes freed,
    kept in use)."""
    removed, freed, kept = 0, 0, 0
    for e in entries(folder):
        if in_use(e):
            kept += 1
            continue
        freed += remove(e)
        removed += 1
    return removed, freed, kept


def prune_now_and_then() -> None:
    """At the end of a command: prune (:func:`prune`) when the last pruning is older than PRUNE_EVERY_HOURS
    (or never ran), saying in one line on stderr what it removed. Never makes the cache folder, never fails
    a command."""
    folder = root()
    try:
        if not folder.is_dir():
            return
        stamp = folder / STAMP
        if time.time() - _stat(stamp, "st_mtime") < PRUNE_EVERY_HOURS * 3600:
            return
        stamp.touch()
        removed, freed = prune(folder)
    except OSError:
        return
    if removed:          # (a progress message: on a terminal, not with --quiet)
        from . import progress
        from .io.units import human
        progress.say(f"springnet cache: removed {removed} entr{'y' if removed == 1 else 'ies'} "
                     f"({human(float(freed), 'B')}) not used for {UNUSED_DAYS} days from {folder}")


def report(folder: Path | None = None, now: float | None = None) -> str:
    """``springnet cache``: the folder, its size and its entries by kind."""
    from .io.units import human
    folder = Path(folder) if folder is not None else root()
    now = time.time() if now is None else now
    lines = [f"cache: {folder}" + ("" if folder.is_dir() else " (not made yet)")]
    found = entries(folder)
    for kind, what in KINDS.items():
        mine = [e for e in found if e.kind == kind]
        lines.append(f"  {len(mine):6d}  {human(float(sum(e.size for e in mine)), 'B'):>9}  {what}")
    total = sum(e.size for e in found)
    old = [e for e in found if e.kind != "temporary" and now - e.last_used >= UNUSED_DAYS * 86400]
    lines.append(f"  {len(found):6d}  {human(float(total), 'B'):>9}  in all")
    lines.append(f"{len(old)} not used for {UNUSED_DAYS} days ({human(float(sum(e.size for e in old)), 'B')}): "
                 f"removed automatically, at most once every {PRUNE_EVERY_HOURS} h; 'springnet cache clear' "
                 "removes every entry")
    return "\n".join(lines)
