"""Exact solutions of linear phases: matrix exponentials and transfer functions."""
from __future__ import annotations

import numpy as np
from scipy import linalg


def step_response(A, b, y0, tau):
    """y(tau) for ydot = A y + b (b constant), y(0) = y0, at the times ``tau`` (>= 0). Shape (n, T)."""
    n = A.shape[0]
    tau = np.asarray(tau, dtype=float)
    if n == 0:
        return np.zeros((0, tau.size))
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = A
    M[:n, n] = b
    out = np.empty((n, tau.size))
    # batch the exponentials in chunks to bound memory
    for start in range(0, tau.size, 512):
        t = tau[start:start + 512]
        E = linalg.expm(M[None, :, :] * t[:, None, None])
        out[:, start:start + 512] = (E[:, :n, :n] @ y0 + E[:, :n, n]).T
    return out


def transfer(A, Bcol, Crow, D, s):
    """C (sI - A)^{-1} B + D for complex ``s`` (array)."""
    n = A.shape[0]
    s = np.asarray(s, dtype=complex)
    I = np.eye(n)
    out = np.empty(s.shape, dtype=complex)
    for i, si in enumerate(s.flat):
        if n == 0:
            out.flat[i] = D(si)
            continue
        B = Bcol(si)
        out.flat[i] = Crow @ np.linalg.solve(si * I - A, B) + D(si)
    return out
