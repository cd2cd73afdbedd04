"""The kernel cache folder: where compiled kernels, generated samples and derived scenes are kept.

``$SPRINGNET_CACHE``, default ``~/.cache/springnet``; when it cannot be used (said once on stderr, with
why) a temporary folder removed at exit. This module sits below everything that caches (cache.py, the
solver's kernels): it imports nothing of springnet but its errors, environment and results helpers.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

from .errors import SpringnetError

_FALLBACK = {}
_DAMAGE_SAID = []


def configured_cache() -> Path:
    """The kernel cache folder asked for: $SPRINGNET_CACHE, default ~/.cache/springnet."""
    from .environment import get
    d = get("SPRINGNET_CACHE")
    return Path(os.path.expanduser(d)) if d else Path.home() / ".cache" / "springnet"


def cache_problem(path: Path) -> str | None:
    """Why the folder ``path`` cannot hold the kernel cache ('/dev/null is a device, not a folder',
    'permission denied', ...), or None when it can (it is made if missing, and written to)."""
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".write-test-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
        return None
    except (OSError, ValueError) as err:
        from .results import not_a_folder, os_cause
        return not_a_folder(path) or (os_cause(err) if isinstance(err, OSError) else str(err))


def usable_cache() -> Path | None:
    """The configured kernel cache if it can be used, else None (nothing is kept between runs)."""
    path = configured_cache()
    return None if cache_problem(path) else path


def require_cache() -> Path:
    """The configured kernel cache, or a SpringnetError saying what is wrong with it (``springnet warmup``:
    compiling into a folder that is not kept would be of no use to a later run)."""
    path = configured_cache()
    problem = cache_problem(path)
    if problem:
        raise SpringnetError(f"the kernel cache {path} cannot be used ({problem}): warmup compiles the kernels "
                             "into it for later runs; set SPRINGNET_CACHE to a writable folder")
    return path


def cache_dir() -> Path:
    """The folder kernels are compiled into: the kernel cache ($SPRINGNET_CACHE, default
    ~/.cache/springnet), or, when that one cannot be used (said once on stderr, with why), a temporary
    folder made at the first compilation of the process and removed when it exits (a read-only home
    still runs, compiling each time)."""
    path = configured_cache()
    problem = cache_problem(path)
    if problem is None:
        return path
    if str(path) not in _FALLBACK:
        import tempfile
        folder = Path(tempfile.mkdtemp(prefix="springnet-cache-"))
        _FALLBACK[str(path)] = folder
        _remove_at_exit(folder)
        print(f"warning: the kernel cache {path} cannot be used ({problem}); compiling into a temporary folder "
              "for this run, removed at exit (set SPRINGNET_CACHE to a writable folder to keep the kernels)",
              file=sys.stderr)
    return _FALLBACK[str(path)]


def _remove_at_exit(folder: Path) -> None:
    """Remove ``folder`` when this process exits (also a pool worker: multiprocessing runs its finalizers,
    not atexit); a forked child never removes its parent's."""
    import atexit
    import shutil
    owner = os.getpid()

    def remove():
        if os.getpid() == owner:
            shutil.rmtree(folder, ignore_errors=True)
    atexit.register(remove)
    try:
        from multiprocessing import util
        util.Finalize(None, remove, exitpriority=0)
    except ImportError:      # pragma: no cover
        pass


RUN_DAMAGE_FLAG = None     # a pool's shared flag: the damage was said in this run (parallel.run_wide_damage_notice)


def damaged(path, why: str) -> None:
    """Discard a damaged cache file or folder ``path`` (it is rebuilt by its user); said once a process on
    stderr (the first one found: truncated files are usually many), and once a run of a pool's processes."""
    from .results import _discard
    _discard(Path(path))
    if _DAMAGE_SAID:
        return
    _DAMAGE_SAID.append(path)
    flag = RUN_DAMAGE_FLAG
    if flag is not None:
        with flag.get_lock():
            first, flag.value = not flag.value, 1
        if not first:
            return
    print(f"warning: discarded a damaged kernel cache entry ({path}: {why}); rebuilding it", file=sys.stderr)
