"""A disk cache of derived, generated results: what sympy derives and generates for a model is stored
as plain data under $SPRINGNET_CACHE (next to the compiled kernels, in ``derived/``), so that a run of a
model seen before skips the derivation and the code generation.

An entry's key hashes its kind, the model's canonical content (name, probe, parameters, elements, static
law) and the arguments of what was derived, with the springnet version, a hash of springnet's own source
files and of sympy's release: an entry is never trusted across a code change. Entries hold plain data
only (strings, numbers, booleans, None, numpy arrays, lists, tuples, dicts; generated Python source is
recompiled on load), are written atomically (a temporary file renamed) and read by an unpickler that
refuses anything else; an entry that cannot be read or does not match is removed and rebuilt (said once
on stderr). When the kernel cache cannot be used, nothing is kept. ``SPRINGNET_DERIVED_CACHE=0`` turns the
cache off. An entry read is touched (its modification time now): entries no run has used for 30 days are
pruned with the kernels' (springnet/cache_admin.py).

The cache sits below the solver and the tip experiments and imports neither: who reads or stores an entry
passes the kernel cache folder and how a damaged entry is discarded (cachedir's ``usable_cache()``
and ``damaged``); the scenes' entries are afm.scene.cached_scene's.
"""
from __future__ import annotations

import hashlib
import io
import json
import os
import pickle
import sys
from pathlib import Path

from .errors import SpringnetError

FORMAT = 2             # 2: a scene's P holds the model's parameters and their derived entries
_SOURCE_HASH = []


def enabled() -> bool:
    from .environment import get
    return get("SPRINGNET_DERIVED_CACHE")


def source_hash() -> str:
    """A hash of springnet's version and source files and of sympy's release (computed once a process)."""
    if not _SOURCE_HASH:
        from . import __version__
        root = Path(__file__).resolve().parent
        h = hashlib.sha256(f"springnet {__version__} format {FORMAT} python {sys.version_info[:2]}\n".encode())
        for path in sorted(root.rglob("*.py")):
            h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
        try:
            import importlib.util
            spec = importlib.util.find_spec("sympy")        # (not imported: its release file is read)
            if spec is not None and spec.origin:
                h.update(Path(spec.origin).with_name("release.py").read_bytes())
        except (ImportError, OSError, ValueError):
            h.update(b"sympy ?")
        _SOURCE_HASH.append(h.hexdigest())
    return _SOURCE_HASH[0]


def model_content(spec) -> dict:
    """What a model's derived equations depend on: its name, probe, parameters, elements and static law
    (not where its lines are)."""
    return {"name": spec.name, "probe": spec.probe, "parameters": spec.parameters,
            "elements": [(e.index, e.type, e.a, e.b, e.name, e.raw) for e in spec.elements],
            "tip_force": spec.tip_force}


def key(kind: str, spec, **args) -> str:
    data = {"kind": kind, "source": source_hash(), "model": model_content(spec), "args": args}
    text = json.dumps(data, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _path(kind: str, k: str, root: Path | None) -> Path | None:
    """The entry's file in ``derived/`` of the kernel cache ``root``; None when there is no usable one."""
    return root / "derived" / f"{kind}_{k}.pkl" if root is not None else None


def is_plain(value) -> bool:
    """Strings, numbers, booleans, None, numpy arrays of numbers, and lists, tuples and dicts of them."""
    if value is None or isinstance(value, (str, bool, int, float, complex)):
        return True
    if isinstance(value, (list, tuple)):
        return all(is_plain(v) for v in value)
    if isinstance(value, dict):
        return all(isinstance(k, (str, int, tuple)) and is_plain(v) for k, v in value.items())
    try:
        import numpy as np
    except ImportError:         # pragma: no cover
        return False
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "biufc"
    return isinstance(value, (np.integer, np.floating, np.bool_))


# what the unpickler may build: numpy arrays and scalars, nothing else
_ALLOWED = {("numpy.core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "_reconstruct"),
            ("numpy.core.multiarray", "scalar"), ("numpy._core.multiarray", "scalar"),
            ("numpy.core.numeric", "_frombuffer"), ("numpy._core.numeric", "_frombuffer"),
            ("numpy", "ndarray"), ("numpy", "dtype"), ("builtins", "complex")}


class _PlainUnpickler(pickle.Unpickler):
    def find_class(self, module, name):
        if (module, name) in _ALLOWED:
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"{module}.{name} is not plain data")


def load(kind: str, k: str, root: Path | None, damaged):
    """The payload stored under ``k`` in the kernel cache ``root``, or None (absent, unreadable, damaged: a
    damaged entry is removed by ``damaged(path, why)``; ``root`` None: the kernel cache cannot be used)."""
    if not enabled():
        return None
    path = _path(kind, k, root)
    if path is None:
        return None
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as err:      # a folder in its place, say: discarded (rebuilt by store)
        damaged(path, type(err).__name__)
        return None
    try:
        entry = _PlainUnpickler(io.BytesIO(raw)).load()
        if not (isinstance(entry, dict) and entry.get("key") == k and entry.get("kind") == kind
                and entry.get("format") == FORMAT):
            raise ValueError("not this entry")
    except Exception as err:    # noqa: BLE001 - whatever is wrong with the file, it is rebuilt
        damaged(path, type(err).__name__)
        return None
    try:
        os.utime(path)          # used now: the cache's pruning keeps it (springnet/cache_admin.py)
    except OSError:
        pass
    return entry["payload"]


def store(kind: str, k: str, payload, root: Path | None, damaged) -> bool:
    """Write ``payload`` (plain data) under ``k`` in the kernel cache ``root``, atomically; False when it is
    not plain, ``root`` is None or it cannot be written (the cache is an optimisation: a run never fails for
    it). A file where ``derived/`` should be is discarded by ``damaged(path, why)``."""
    if not enabled() or not is_plain(payload) or root is None:
        return False
    folder = root / "derived"
    from .results import atomic_write
    try:
        if os.path.lexists(folder) and not folder.is_dir():
            damaged(folder, "not a folder")
        folder.mkdir(parents=True, exist_ok=True)
        data = pickle.dumps({"format": FORMAT, "kind": kind, "key": k, "payload": payload},
                            protocol=pickle.HIGHEST_PROTOCOL)
        atomic_write(_path(kind, k, root), lambda fh: fh.write(data), binary=True)
        return True
    except (OSError, SpringnetError, pickle.PicklingError):
        return False


def derived(kind: str, spec, args: dict, build, restore, root: Path | None, damaged):
    """What ``build()`` derives for the model ``spec`` with the arguments ``args``, from the disk cache when
    it holds its entry (``restore(data)`` rebuilds it from the entry's plain data; then no derivation and
    no code generation run), else built and stored (its ``to_cache()``: plain data, or None to keep
    nothing). ``root``: the kernel cache (None when it cannot be used), ``damaged(path, why)``: discards a
    damaged entry and says so. An entry that does not fit this code (``restore`` fails) is rebuilt."""
    if not enabled():
        return build()
    k = key(kind, spec, **args)
    data = load(kind, k, root, damaged)
    if data is not None:
        try:
            return restore(data)
        except Exception as err:    # noqa: BLE001 - an entry that does not fit this code: rebuilt
            damaged(_path(kind, k, root), type(err).__name__)
    made = build()
    try:
        data = made.to_cache()
    except Exception:           # noqa: BLE001 - the cache never fails a run: this one is not kept
        data = None
    if data is not None:
        store(kind, k, data, root, damaged)
    return made
