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

# The first-run compile cost of each compiled part: CPU seconds of one core (the wait on an idle core;
# longer when the cores are shared), each measured in a fresh process with an empty kernel cache by
# benchmarks/compile_cost.py. The integrators and the generic sample are compiled by ``pip install``'s
# build step (or ``springnet warmup``, or on first use); a generated sample on its model's first run. The
# compile notice and springnet warmup's estimate are computed from it; README.md and docs/format.md quote
# it (compile_cost_table; tests/solver/test_kernel_cache.py).
COMPILE_SECONDS = {"generic": 16.6, "DOP853": 26.5, "ExpDOP853": 41.3, "Radau": 50.1, "build": 109.0,
                   "generated C": 0.6, "generated": 18.1}
KERNEL_KINDS = {"generic": "the generic sample (every linear network, both static laws)",
                "DOP853": "the DOP853 integrator",
                "ExpDOP853": "the ExpDOP853 integrator (stiff linear networks)",
                "Radau": "the Radau IIA integrator (stiff networks)",
                "build": "all four together, as pip install or springnet warmup compiles them (they share code)",
                "generated C": "a nonlinear network's or a custom law's equations, as C (measured on snls)",
                "generated": "the same without a C compiler, with numba"}
BUILT = ("generic", "DOP853", "ExpDOP853", "Radau")      # compiled once per machine (pip install's build step)


def compile_seconds(kind: str) -> int:
    """The measured first-run compile time of a compiled part (COMPILE_SECONDS), in whole seconds."""
    return int(COMPILE_SECONDS[kind] + 0.5)


def compile_cost_table() -> str:
    """COMPILE_SECONDS as the markdown table README.md and docs/format.md quote."""
    rows = ["| compiled part | when | compile time |", "|---|---|---|"]
    for kind in COMPILE_SECONDS:
        when = "once per machine (pip install)" if kind in BUILT + ("build",) else "its model's first run"
        rows.append(f"| {KERNEL_KINDS[kind]} | {when} | {compile_seconds(kind)} s |")
    return "\n".join(rows) + "\n"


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
