"""The compiled integrators of a machine: loaded from their cache, compiled once where missing.

``integrator(method)`` gives a method's ``advance`` and ``refine`` (solver.dop853's driver for DOP853 and
ExpDOP853, solver.radau's for Radau IIA); the first call in a process loads their machine code from the
package's cache (written by ``pip install``'s build step, setup.py) or, where it is missing, compiles it
once, saying so. ``compile_all`` compiles every integrator and the generic sample (the build step and
``springnet warmup``); ``python -m springnet.solver.kernels`` runs it.
"""
from __future__ import annotations

import os
import sys
import time

from .methods import DOP853, EXP, METHOD_NAMES, RADAU

_LOADED = {}


def _make(method: str) -> dict:
    if method == DOP853:
        from .dop853 import kernel
        return kernel(DOP853)
    if method == EXP:
        from .expdop853 import kernel
        return kernel()
    if method == RADAU:
        from .radau import kernel
        return kernel()
    raise ValueError(f"unknown method {method!r}")


def is_compiled(dispatcher) -> bool:
    """Whether numba's cache holds machine code of ``dispatcher`` (a cached njit function) already."""
    cache = getattr(dispatcher, "_cache", None)
    index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
    return bool(index) and os.path.exists(index)


def integrator(method: str) -> dict:
    """{'advance', 'refine'} of ``method`` (DOP853, ExpDOP853 or Radau), compiled or loaded."""
    if method not in _LOADED:
        from .. import progress
        from .compiled import compile_seconds
        k = _make(method)
        if not is_compiled(k["advance"]):
            progress.say(f"compiling the {METHOD_NAMES[method]} integrator (once per machine, ~{compile_seconds(method)} s; "
                         "pip install compiles it beforehand)")
        _LOADED[method] = k
    return _LOADED[method]


def signatures():
    """The argument types of every integrator's ``advance`` and ``refine`` (CompiledStepper's calls)."""
    from numba import types as nt
    f8, i8 = nt.float64, nt.int64
    v, m = f8[::1], f8[:, ::1]
    iv = i8[::1]
    advance = (iv, i8, f8, v, f8, v, m, f8, f8, m, f8, v, v, v, f8,
               v, m, m, m, iv, i8, nt.boolean, v, m, v, f8, f8, i8, m, m, m, iv, v)
    refine = (iv, i8, f8, f8, v, v, m, i8, f8, f8)
    return advance, refine


def compile_method(method: str) -> None:
    """Compile ``method``'s integrator for the argument types CompiledStepper uses (or load it)."""
    k = _make(method)
    advance, refine = signatures()
    k["advance"].compile(advance)
    k["refine"].compile(refine)


PARTS = ("generic", DOP853, EXP, RADAU)       # what a machine compiles once (solver.compiled.BUILT)


def compile_all(parts=PARTS) -> float:
    """Compile (or load) ``parts``: the generic sample's entry points ("generic") and integrators by method
    name; returns the seconds taken."""
    t0 = time.perf_counter()
    for part in parts:
        if part == "generic":
            from .generic import SAMPLE
            from .kernel_api import entry_points
            entry_points("generic", SAMPLE)
        else:
            compile_method(part)
    return time.perf_counter() - t0


def main(argv=None) -> int:
    """``python -m springnet.solver.kernels [PART ...]``: compile the kernels (all PARTS by default)."""
    parts = tuple(argv if argv is not None else sys.argv[1:]) or PARTS
    unknown = [p for p in parts if p not in PARTS]
    if unknown:
        print(f"error: unknown kernel part {unknown[0]!r} (one of {', '.join(PARTS)})", file=sys.stderr)
        return 2
    seconds = compile_all(parts)
    print(f"springnet kernels ready ({', '.join(METHOD_NAMES.get(p, p) for p in parts)}): {seconds:.1f} s",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
