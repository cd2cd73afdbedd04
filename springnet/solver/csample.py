"""A generated sample compiled as C: a nonlinear network's first tapping run in a fraction of a second.

The C source (equations.ccodegen, printed with the scene's Python source) is compiled by the machine's C
compiler into a shared library in the kernel cache folder (``c_<hash>.so``, named by a hash of the source
and the compiler), loaded with ctypes, and its six entry points handed to the integrators as addresses
(solver.kernel_api). A later run loads the library,
after checking it against the SHA-256 written beside it (``c_<hash>.so.sha256``: a truncated library
would crash the process that loads it; a damaged one is discarded and compiled again, said once). The compiler is ``$SPRINGNET_CC`` if set (``0``: none,
use numba), else ``$CC``, else the first of cc, gcc, clang on the PATH; without one -- or if it fails
(said once, with why) -- the numba path compiles the Python source instead (~15 s on a model's first run).
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import sys

from ..cachedir import cache_dir, damaged

FLAGS = ["-O2", "-shared", "-fPIC", "-std=c99", "-fno-fast-math"]
ENTRY = ("rhs", "obs", "pos", "event", "switch", "startband")     # kernel_api.SAMPLE_NAMES' order
COMPILE_TIMEOUT = 120.0     # s
_LOADED = {}
_SAID = []


def compiler() -> str | None:
    """The C compiler to use (a path), or None (numba instead)."""
    from ..environment import get
    chosen = get("SPRINGNET_CC")
    if chosen is not None:
        chosen = str(chosen).strip()
        if chosen in ("", "0"):
            return None
        return shutil.which(chosen) or (chosen if os.path.isfile(chosen) else None)
    for cand in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cand:
            path = shutil.which(cand.split()[0])
            if path:
                return path
    return None


def _say_once(text: str) -> None:
    if not _SAID:
        _SAID.append(text)
        print(f"warning: {text}", file=sys.stderr)


def entry_points(source: str):
    """The six entry-point addresses of the compiled C sample ``source``, or None when there is no usable
    C compiler (the caller compiles the numba sample instead)."""
    cc = compiler()
    if cc is None:
        from ..environment import get
        asked = str(get("SPRINGNET_CC") or "").strip()
        if asked not in ("", "0"):
            _say_once(f"SPRINGNET_CC='{asked}' is no command on the PATH and no file: compiling the model's equations "
                      "with numba instead (~18 s on its first run)")
        return None
    key = hashlib.sha256((source + "\0" + cc + "\0" + " ".join(FLAGS)).encode()).hexdigest()[:20]
    if key not in _LOADED:
        lib = _load(key, source, cc)
        if lib is None:
            return None
        _LOADED[key] = lib          # kept alive: the addresses are valid while the library is loaded
    lib = _LOADED[key]
    return [ctypes.cast(getattr(lib, f"springnet_{name}"), ctypes.c_void_p).value for name in ENTRY]


def _digest(path) -> str:
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def _intact(lib, stamp) -> bool:
    """Whether the library is the one compiled (its SHA-256 in the stamp file beside it): loading a
    truncated or damaged shared library can crash the process, so it is checked first."""
    try:
        return stamp.read_text().strip() == _digest(lib)
    except (OSError, UnicodeDecodeError):
        return False


def _load(key: str, source: str, cc: str):
    folder = cache_dir()
    lib = folder / f"c_{key}.so"
    stamp = folder / f"c_{key}.so.sha256"
    if os.path.lexists(lib) or os.path.lexists(stamp):
        if lib.is_file() and _intact(lib, stamp):
            try:
                return ctypes.CDLL(str(lib))
            except OSError as err:
                damaged(lib, f"cannot be loaded: {err}")
        else:
            damaged(lib, "not the library compiled (its checksum differs)" if lib.is_file() else "not a file")
        damaged(stamp, "its library was damaged")
    src = folder / f"c_{key}.{os.getpid()}.c"
    tmp = folder / f"c_{key}.{os.getpid()}.so.tmp"
    try:
        src.write_text(source)
        out = subprocess.run([cc, *FLAGS, "-o", str(tmp), str(src), "-lm"], capture_output=True, text=True,
                             timeout=COMPILE_TIMEOUT)
        if out.returncode != 0:
            why = (out.stderr.strip().splitlines() or ["no message"])[-1][:300]
            _say_once(f"the C compiler {cc} failed on a model's equations ({why}); compiling them with numba instead "
                      "(set SPRINGNET_CC=0 to skip the C compiler)")
            return None
        digest = _digest(tmp)
        stamp_tmp = folder / f"c_{key}.{os.getpid()}.sha256.tmp"
        stamp_tmp.write_text(digest + "\n")
        os.replace(tmp, lib)              # the library first, then its stamp: a library without one is redone
        os.replace(stamp_tmp, stamp)
        return ctypes.CDLL(str(lib))
    except (OSError, subprocess.TimeoutExpired) as err:
        _say_once(f"the C compiler {cc} could not be used ({type(err).__name__}: {err}); compiling the model's "
                  "equations with numba instead (set SPRINGNET_CC=0 to skip the C compiler)")
        return None
    finally:
        for f in (src, tmp):
            try:
                f.unlink()
            except OSError:
                pass
