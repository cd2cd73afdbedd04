"""What the compiled integrators and the samples they integrate agree on.

The integrators (solver.dop853, solver.radau, solver.expdop853) are ordinary modules compiled once per
machine (at ``pip install``, or on first use) and never per model: a sample -- a linear network or a
static law (solver.generic), or a nonlinear network's generated functions -- enters a run as data,

* its six functions as C entry points whose addresses the integrator reads from the *layout* ``L``
  (an int64 array, see ``LAY``) and calls through a function pointer (``rhs_``, ``obs_``, ``pos_``,
  ``event_``, ``switch_``, ``startband_`` below: numba intrinsics), and
* its runtime parameters ``P`` and Newton guesses ``ZG``, handed through unchanged.

A sample function's arrays are passed as (pointer, length) pairs, so the sample's compiled code sees
ordinary arrays (``carray``). The C signatures are fixed here (``SIGNATURES``); ``entry_points`` makes
a sample's six entry points from its six numba functions.

``specialize`` makes a copy of a set of plain Python functions with some module globals bound to other
objects (an integrator's method functions: DOP853's step or ExpDOP853's) under a new qualified name, so
that numba compiles and caches each variant on its own, from one source. With ``NUMBA_DISABLE_JIT=1``
everything here runs as plain Python (the entry points are then the sample functions themselves, by a
registry index in place of an address): a traceback or a coverage report reaches every line.
"""
from __future__ import annotations

import types as _pytypes

import numba
from numba import types as nt

from . import numba_cache  # noqa: F401 (registers springnet's cache locator before any kernel is defined)

DISABLED = bool(numba.config.DISABLE_JIT)


def njit(*args, **kw):
    """numba.njit with the options every kernel function uses: IEEE arithmetic (a division by zero gives
    inf or nan, which the integrators reject as a failed step, never a ZeroDivisionError out of compiled
    code) and the on-disk cache."""
    kw.setdefault("error_model", "numpy")
    kw.setdefault("cache", True)
    return numba.njit(*args, **kw)


# ------------------------------------------------------------------------------------------ the layout L
L_RHS, L_OBS, L_POS, L_EVENT, L_SWITCH, L_STARTBAND = range(6)     # the sample's entry points (addresses)
L_NPH = 6          # phases
L_MAXSIZE = 7      # the longest phase state
L_NMODE2 = 8       # 2 x cantilever modes (the states recorded as samples' modes)
L_NNODES = 9       # node positions recorded (pos_)
L_NQ = 10          # quadratures at the end of every phase's state (out of the error control's relative part)
L_ZCOL = 11        # columns of ZG (Newton guesses per phase)
L_HEADER = 12      # then per phase ph: size, kind, in contact, exit direction (+1/-1) at L_HEADER + 4 ph
L_PER_PHASE = 4


class LAY:
    """The indices of the layout array L (int64) an integrator is called with, for Python code (compiled
    code reads the L_ constants)."""
    RHS, OBS, POS, EVENT, SWITCH, STARTBAND = L_RHS, L_OBS, L_POS, L_EVENT, L_SWITCH, L_STARTBAND
    NPH, MAXSIZE, NMODE2, NNODES, NQ, ZCOL = L_NPH, L_MAXSIZE, L_NMODE2, L_NNODES, L_NQ, L_ZCOL
    HEADER, PER_PHASE = L_HEADER, L_PER_PHASE


@njit(inline="always")
def size_(L, ph):
    return L[L_HEADER + L_PER_PHASE * ph]


@njit(inline="always")
def kind_(L, ph):
    """Which tolerance of TOL/NUDGE/RATETOL the phase's exit function is measured in: 0 gap, 1 force."""
    return L[L_HEADER + L_PER_PHASE * ph + 1]


@njit(inline="always")
def incontact_(L, ph):
    return L[L_HEADER + L_PER_PHASE * ph + 2]


@njit(inline="always")
def exitdir_(L, ph):
    return float(L[L_HEADER + L_PER_PHASE * ph + 3])


# ------------------------------------------------------------------------ the sample's C entry points
_F8P = nt.CPointer(nt.float64)
_ARR = (_F8P, nt.int64)
SIGNATURES = {
    # rhs, obs, pos: (ph, t, Y, P, ZG row, out) -> None
    "vector": nt.void(nt.int64, nt.float64, *_ARR, *_ARR, *_ARR, *_ARR),
    # event: (ph, t, Y, P, ZG row) -> the phase's exit function
    "event": nt.float64(nt.int64, nt.float64, *_ARR, *_ARR, *_ARR),
    # switch: (ph, t, Y, P, ZG: pointer, rows, columns) -> the next phase (Y and ZG updated in place)
    "switch": nt.int64(nt.int64, nt.float64, *_ARR, *_ARR, _F8P, nt.int64, nt.int64),
    # startband: (ph, P, ZG row) -> a start band the sample knows to be safe (0 for most)
    "startband": nt.float64(nt.int64, *_ARR, *_ARR),
}


def _c_rhs(ph, t, y, ny, p, np_, z, nz, o, no):
    rhs_ph(ph, t, carray(y, (ny,)), carray(p, (np_,)), carray(z, (nz,)), carray(o, (no,)))   # noqa: F821


def _c_obs(ph, t, y, ny, p, np_, z, nz, o, no):
    obs_ph(ph, t, carray(y, (ny,)), carray(p, (np_,)), carray(z, (nz,)), carray(o, (no,)))   # noqa: F821


def _c_pos(ph, t, y, ny, p, np_, z, nz, o, no):
    pos_ph(ph, t, carray(y, (ny,)), carray(p, (np_,)), carray(z, (nz,)), carray(o, (no,)))   # noqa: F821


def _c_event(ph, t, y, ny, p, np_, z, nz):
    return event_ph(ph, t, carray(y, (ny,)), carray(p, (np_,)), carray(z, (nz,)))   # noqa: F821


def _c_switch(ph, t, y, ny, p, np_, z, nrow, ncol):
    return switch_ph(ph, t, carray(y, (ny,)), carray(p, (np_,)), carray(z, (nrow, ncol)))   # noqa: F821


def _c_startband(ph, p, np_, z, nz):
    return startband_ph(ph, carray(p, (np_,)), carray(z, (nz,)))   # noqa: F821


ENTRY = (("rhs", _c_rhs, "vector"), ("obs", _c_obs, "vector"), ("pos", _c_pos, "vector"),
         ("event", _c_event, "event"), ("switch", _c_switch, "switch"), ("startband", _c_startband, "startband"))
SAMPLE_NAMES = ("rhs_ph", "obs_ph", "pos_ph", "event_ph", "switch_ph", "startband_ph")
_PY = []          # NUMBA_DISABLE_JIT: the registered sample functions (L holds their index)


def entry_points(tag: str, sample: dict) -> list:
    """The six entry points of a sample (``sample``: SAMPLE_NAMES -> its numba functions), as the values
    for L[0:6]: their addresses (numba cfuncs, compiled and cached as ``<name>__<tag>``; ``tag`` names the
    sample uniquely, e.g. by the hash of its source), or with NUMBA_DISABLE_JIT registry indices."""
    if DISABLED:
        out = []
        for name in SAMPLE_NAMES:
            _PY.append(sample[name])
            out.append(len(_PY) - 1)
        return out
    if tag not in _ENTRY:          # (kept alive: an address is valid while its cfunc lives)
        bound = dict(sample, carray=numba.carray)
        funcs = specialize(tag, [f for _, f, _ in ENTRY], bound)
        _ENTRY[tag] = [numba.cfunc(SIGNATURES[kind], cache=True, error_model="numpy")(funcs[f.__name__])
                       for (_, f, kind) in ENTRY]
    return [c.address for c in _ENTRY[tag]]


_ENTRY = {}


# --------------------------------------------------------------- calls through the layout (intrinsics)
def _intrinsic(slot, kind):
    """An intrinsic calling entry point ``slot`` of L with C signature SIGNATURES[kind]."""
    from llvmlite import ir
    from numba.core import cgutils
    from numba.extending import intrinsic

    i64 = ir.IntType(64)
    f64 = ir.DoubleType()
    ret = {"vector": ir.VoidType(), "event": f64, "switch": i64, "startband": f64}[kind]

    def arrays(context, builder, tys, vals):
        out = []
        for ty, v in zip(tys, vals):
            a = context.make_array(ty)(context, builder, v)
            shape = cgutils.unpack_tuple(builder, a.shape)
            if kind == "switch" and ty.ndim == 2:
                out += [a.data, shape[0], shape[1]]
            else:
                out += [a.data, shape[0]]
        return out

    def fnptr(context, builder, L_ty, L):
        la = context.make_array(L_ty)(context, builder, L)
        addr = builder.load(builder.gep(la.data, [ir.Constant(i64, slot)]))
        return addr

    if kind == "startband":
        def typer(typingctx, L, ph, P, ZG):
            def codegen(context, builder, sig, args):
                addr = fnptr(context, builder, sig.args[0], args[0])
                ph_ = context.cast(builder, args[1], sig.args[1], nt.int64)
                argv = [ph_] + arrays(context, builder, sig.args[2:], args[2:])
                fnty = ir.FunctionType(ret, [a.type for a in argv])
                return builder.call(builder.inttoptr(addr, fnty.as_pointer()), argv)
            return nt.float64(L, ph, P, ZG), codegen
    elif kind == "vector":
        def typer(typingctx, L, ph, t, Y, P, ZG, out):
            def codegen(context, builder, sig, args):
                addr = fnptr(context, builder, sig.args[0], args[0])
                ph_ = context.cast(builder, args[1], sig.args[1], nt.int64)
                t_ = context.cast(builder, args[2], sig.args[2], nt.float64)
                argv = [ph_, t_] + arrays(context, builder, sig.args[3:], args[3:])
                fnty = ir.FunctionType(ret, [a.type for a in argv])
                builder.call(builder.inttoptr(addr, fnty.as_pointer()), argv)
                return context.get_dummy_value()
            return nt.void(L, ph, t, Y, P, ZG, out), codegen
    else:
        restype = nt.float64 if kind == "event" else nt.int64

        def typer(typingctx, L, ph, t, Y, P, ZG):
            def codegen(context, builder, sig, args):
                addr = fnptr(context, builder, sig.args[0], args[0])
                ph_ = context.cast(builder, args[1], sig.args[1], nt.int64)
                t_ = context.cast(builder, args[2], sig.args[2], nt.float64)
                argv = [ph_, t_] + arrays(context, builder, sig.args[3:], args[3:])
                fnty = ir.FunctionType(ret, [a.type for a in argv])
                return builder.call(builder.inttoptr(addr, fnty.as_pointer()), argv)
            return restype(L, ph, t, Y, P, ZG), codegen
    typer.__name__ = f"call_{SAMPLE_NAMES[slot]}"
    return intrinsic(typer)


if DISABLED:
    def rhs_(L, ph, t, Y, P, ZG, out):
        _PY[L[L_RHS]](ph, t, Y, P, ZG, out)

    def obs_(L, ph, t, Y, P, ZG, out):
        _PY[L[L_OBS]](ph, t, Y, P, ZG, out)

    def pos_(L, ph, t, Y, P, ZG, out):
        _PY[L[L_POS]](ph, t, Y, P, ZG, out)

    def event_(L, ph, t, Y, P, ZG):
        return _PY[L[L_EVENT]](ph, t, Y, P, ZG)

    def switch_(L, ph, t, Y, P, ZG):
        return _PY[L[L_SWITCH]](ph, t, Y, P, ZG)

    def startband_(L, ph, P, ZG):
        return _PY[L[L_STARTBAND]](ph, P, ZG)
else:
    rhs_ = _intrinsic(L_RHS, "vector")
    obs_ = _intrinsic(L_OBS, "vector")
    pos_ = _intrinsic(L_POS, "vector")
    event_ = _intrinsic(L_EVENT, "event")
    switch_ = _intrinsic(L_SWITCH, "switch")
    startband_ = _intrinsic(L_STARTBAND, "startband")


# --------------------------------------------------------------------------------------- specialize
def unbound(*args):
    """The placeholder of a method function in a module's source (``step_`` ...): bound by specialize."""
    raise RuntimeError("a method function called unspecialized: kernel_api.specialize binds it")


def specialize(tag: str, functions, bindings: dict, options=None) -> dict:
    """Copies of the plain Python ``functions`` (all from one module) whose globals are that module's with
    ``bindings`` on top and with each other's copies in place of the originals, named ``<name>__<tag>``
    (numba caches by qualified name: each variant gets its own cache entry). ``options``: name -> numba
    options to jit the copy with (``{}``: the njit defaults); a function not in ``options`` is returned
    plain (a cfunc, say, is made by the caller). Returns name -> the copy."""
    functions = list(functions)
    base = dict(functions[0].__globals__)
    base.update(bindings)
    out = {}
    for f in functions:
        g = _pytypes.FunctionType(f.__code__, base, f.__name__, f.__defaults__, f.__closure__)
        g.__qualname__ = f"{f.__name__}__{tag}"
        g.__doc__ = f.__doc__
        g.__module__ = f.__module__
        out[f.__name__] = g
    if options:
        for name, opts in options.items():
            out[name] = njit(**opts)(out[name])
    base.update(out)          # the copies call each other (jitted where asked)
    return out
