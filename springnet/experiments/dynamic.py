"""Dynamic test: complex stiffness K*(w) = K' + i K'' at the probe, exact from the reduced linear system.

K* is the force one must apply per unit probe displacement u e^{iwt} in steady state:
K* = -(C (iw - A)^{-1} (B_u + iw B_ud) + D_u + iw D_ud) for the network reaction R = C y + D w.
A nonlinear network is linearised about its rest state (said in the summary).
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from .base import Experiment, Field, register
from ..results import Result
from ..solver.linear import transfer


@register
class Dynamic(Experiment):
    name = "dynamic"
    fields = {
        "f_min": Field("Hz", 1.0),
        "f_max": Field("Hz", 1e8),
        "points": Field("", 200, kind="int"),
        "amplitude": Field("m", None, doc="unused by the linear analysis; kept for documentation"),
    }

    def run(self, model, p, frequencies=None):
        phase = model.phase("held")
        sysm = phase.system
        A, B, C, D, linearised = linear_reaction(sysm)
        if frequencies is None:
            f = np.logspace(np.log10(p["f_min"]), np.log10(p["f_max"]), int(p["points"]))
        else:
            f = np.asarray(frequencies, dtype=float)
        w = 2 * np.pi * f
        Bcol = lambda s: B[:, 0] + s * B[:, 1]
        Dfun = lambda s: D[0] + s * D[1]
        K = -transfer(A, Bcol, C, Dfun, 1j * w)
        spec = {"frequency": f, "storage": K.real, "loss": K.imag,
                "loss_tangent": np.divide(K.imag, K.real, out=np.full_like(K.real, np.inf), where=K.real != 0)}
        i = int(np.argmax(spec["loss_tangent"])) if f.size else 0
        summary = {
            "static_stiffness": float(-(C @ np.linalg.solve(A, -B[:, 0]) + D[0])) if A.size and np.linalg.matrix_rank(A) == A.shape[0] else (float(-D[0]) if not A.size else None),
            "peak_loss_tangent": float(spec["loss_tangent"][i]) if f.size else None,
            "peak_loss_tangent_frequency": float(f[i]) if f.size else None,
            "linearised_about_rest": linearised,
            "relaxation_times": model.relaxation_times(),
        }
        return Result("dynamic", model.name, {}, summary, spectrum=spec), {"method": "exact (transfer function of the reduced linear system)"}


def linear_reaction(sysm):
    """(A, B, C, D, linearised): ydot = A y + B [u, ud], R = C y + D [u, ud], at the rest state."""
    syms = list(sysm.y) + list(sysm.inputs)
    rest = {s: 0 for s in syms}
    n = len(sysm.y)
    lf = sysm.linear
    linearised = False
    if lf is not None:
        A, B = lf.A, lf.B
    else:
        J = sp.Matrix(sysm.rhs).jacobian(syms).xreplace(rest) if n else sp.zeros(0, len(syms))
        M = np.array(J.evalf(), dtype=float).reshape(n, len(syms))
        A, B = M[:, :n], M[:, n:]
        linearised = True
    if lf is not None and "reaction" in lf.outputs:
        C, D = lf.outputs["reaction"]
    else:
        row = sp.Matrix([sysm.outputs["reaction"]]).jacobian(syms).xreplace(rest)
        r = np.array(row.evalf(), dtype=float).reshape(-1)
        C, D = r[:n], r[n:]
        linearised = True
    return A, B, C, np.asarray(D), linearised
