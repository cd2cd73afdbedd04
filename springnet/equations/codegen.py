"""Compile a PhaseSystem to numpy functions (sympy.lambdify with common subexpressions).

The compiled phase works on a state vector ``y`` and an input vector ``w``
(held: ``[u, ud]``; free: ``[F]``). Implicit algebraic unknowns (dmt) are
solved by Newton's method on every evaluation, to round-off.
"""
from __future__ import annotations

import functools
import math

import numpy as np
import sympy as sp

from ..errors import SimulationError
from .derive import PhaseSystem

# DiracDelta: the derivative of Heaviside or sign (in a Jacobian), 0 wherever it is defined (as pycodegen prints it)
_MODULES = [{"Heaviside": lambda x, h=0.0: np.heaviside(x, h),
             "DiracDelta": lambda x, k=0: np.zeros(np.shape(x))}, "numpy"]


def _lambdify(args, exprs):
    return sp.lambdify(args, exprs, modules=_MODULES, cse=True)


class CompiledPhase:
    def __init__(self, system: PhaseSystem):
        self.system = system
        self.phase = system.phase
        self.n = len(system.y)
        self.m = len(system.inputs)
        self.nz = len(system.z)
        self.implicit = system.implicit
        self.state_names = list(system.state_names)
        self.input_names = list(system.input_names)
        self.linear = system.linear
        args = list(system.y) + list(system.z if self.implicit else []) + list(system.inputs)
        self._args = args
        self.output_names = list(system.outputs)
        self.node_names = list(system.positions)
        # the numeric functions (sympy.lambdify, the costly part) are made on first use: a run that
        # reads only the phase's system (the compiled tapping path: linear_data) makes none of them
        if self.linear is not None and self.n:
            A, B = self.linear.A, self.linear.B
            self._rhs = lambda y, w: A @ y + B @ w
        else:
            self._rhs = self._rhs_eval
        if self.implicit:
            self._z_last = np.zeros(self.nz)
            self.max_residual = 0.0
            # a force scale for the Newton tolerance
            self._zscale = 1e-12

    @functools.cached_property
    def _rhs_raw(self):
        return _lambdify(self._args, list(self.system.rhs) or [0])

    @functools.cached_property
    def _out(self):
        return _lambdify(self._args, [self.system.outputs[k] for k in self.output_names])

    @functools.cached_property
    def _pos(self):
        return _lambdify(self._args, [self.system.positions[k] for k in self.node_names])

    @functools.cached_property
    def _residual(self):
        G = sp.Matrix(self.system.residual)
        return G, G.jacobian(self.system.z)

    @functools.cached_property
    def _G(self):
        return _lambdify(self._args, list(self._residual[0]))

    @functools.cached_property
    def _J(self):
        return _lambdify(self._args, self._residual[1].tolist())

    @functools.cached_property
    def _GJ(self):
        """(G, its Jacobian) in one evaluation (common subexpressions shared)."""
        return _lambdify(self._args, [list(self._residual[0]), self._residual[1].tolist()])

    def _residual_and_jacobian(self, y, z, w):
        g, J = self._GJ(*y, *z, *w)
        return np.asarray(g, dtype=float).reshape(self.nz), np.atleast_2d(np.asarray(J, dtype=float))

    # -- algebraic unknowns
    def solve_z(self, y, w, z0=None):
        """Newton's method on G(y, z, w) = 0 from the last solution (``z0``), to round-off: |dz| <= 1e-15 |z|
        (one unknown, the dmt node of snls, in scalar arithmetic: the force ramps call this on every
        evaluation); then a bracketing fallback for one unknown, a root finder for several. Every caller of
        a phase's algebraic nodes comes here (the bench experiments, the force ramps)."""
        z = np.array(self._z_last if z0 is None else z0, dtype=float)
        exhausted = False                   # 60 steps without reaching round-off
        if self.nz == 1:
            zs = float(z[0])
            for _ in range(60):
                g, J = self._GJ(*y, zs, *w)
                g, j = float(g[0]), float(J[0][0])
                if not j:
                    break
                dz = g / j
                zs -= dz
                if abs(dz) <= 1e-15 * max(abs(zs), 1e-9) or dz == 0:
                    # converged: the residual before this last step bounds the one after it (no evaluation more)
                    self._record(abs(g) / (abs(j) * max(abs(zs), 1e-12)), np.array([zs]))
                    return self._z_last
            else:
                exhausted = True
            z = np.array([zs])
        else:
            for _ in range(60):
                g, J = self._residual_and_jacobian(y, z, w)
                try:
                    dz = np.linalg.solve(J, g)
                except np.linalg.LinAlgError:
                    break
                z = z - dz
                if np.all(np.abs(dz) <= 1e-15 * np.maximum(np.abs(z), 1e-9)) or np.all(dz == 0):
                    break
            else:
                exhausted = True
        if exhausted:
            z = self._fallback(y, w, z)
        g, J = self._GJ(*y, *z, *w)
        size = lambda a: max(abs(float(x)) for x in np.ravel(a))        # (plain floats: called per evaluation)
        scale = size(J) * max(size(z), 1e-12)
        res = size(g) / scale if scale > 0 else size(g)
        if not math.isfinite(res) or res > 1e-6:
            z = self._fallback(y, w, z)
            g = self._G(*y, *z, *w)
            res = size(g) / scale if scale > 0 else size(g)
        self._record(res, z)
        return z

    def _record(self, res, z):
        if res > self.max_residual:
            self.max_residual = res
        self._z_last = z

    def _fallback(self, y, w, z):
        from scipy import optimize      # (imported on use: it is the slowest import of a run's start)
        if self.nz == 1:
            f = lambda s: float(np.asarray(self._G(*y, s, *w), dtype=float)[0])
            lo, hi = z[0] - 1e-9, z[0] + 1e-9
            for _ in range(200):
                if f(lo) * f(hi) <= 0:
                    root, info = optimize.brentq(f, lo, hi, xtol=1e-300, rtol=4 * np.finfo(float).eps,
                                                 full_output=True, disp=False)
                    if info.converged:
                        return np.array([root])
                    break               # a sign change at a pole (a law singular there), not at a root
                lo, hi = lo - 2 * (hi - lo), hi + 2 * (hi - lo)
        sol = optimize.root(lambda s: np.asarray(self._G(*y, *s, *w), dtype=float), z, tol=1e-15)
        if not sol.success:
            raise SimulationError(f"the algebraic node equations of phase {self.phase} have no solution: {sol.message}")
        return sol.x

    def _full_args(self, y, w):
        if self.implicit:
            return (*y, *self.solve_z(y, w), *w)
        return (*y, *w)

    def _rhs_eval(self, y, w):
        return np.asarray(self._rhs_raw(*self._full_args(y, w)), dtype=float).reshape(self.n)

    def rhs(self, y, w):
        """State derivative."""
        if self.implicit:
            return self._rhs_eval(y, w)
        return self._rhs(y, w)

    # -- vectorised evaluations over a trajectory: Y (n, T), W (m, T)
    def _eval_many(self, fn, names, Y, W):
        Y = np.asarray(Y, dtype=float)
        W = np.atleast_2d(np.asarray(W, dtype=float)).reshape(self.m, -1)
        Y = Y.reshape(self.n, -1) if self.n else np.zeros((0, W.shape[1]))
        T = max(Y.shape[1], W.shape[1])
        Y = np.broadcast_to(Y, (self.n, T))
        W = np.broadcast_to(W, (self.m, T))
        if self.implicit:
            cols = [fn(*Y[:, i], *self.solve_z(Y[:, i], W[:, i]), *W[:, i]) for i in range(T)]
            arr = np.array(cols, dtype=float).reshape(T, len(names)).T
        else:
            vals = fn(*Y, *W)
            arr = np.array([np.broadcast_to(np.asarray(v, dtype=float), (T,)) for v in vals])
        return {k: arr[i] for i, k in enumerate(names)}

    def outputs(self, Y, W):
        return self._eval_many(self._out, self.output_names, Y, W)

    def positions(self, Y, W):
        return self._eval_many(self._pos, self.node_names, Y, W)

    def position_vector(self, y, w):
        d = self.positions(np.asarray(y).reshape(self.n, 1), np.asarray(w).reshape(self.m, 1))
        return np.array([d[k][0] for k in self.node_names])

    def state_from_positions(self, x_nodes):
        """Phase state from the positions of every node (order: network.nodes)."""
        return self.system.state_matrix @ np.asarray(x_nodes, dtype=float)


def compile_phase(system: PhaseSystem) -> CompiledPhase:
    return CompiledPhase(system)
