"""Exact solutions of linear phases: matrix exponentials."""
from __future__ import annotations

import numpy as np


def step_response(A, b, y0, tau):
    """y(tau) for ydot = A y + b (b constant), y(0) = y0, at the times ``tau`` (>= 0). Shape (n, T).

    By the eigen-decomposition of A when it is well conditioned (networks of springs and dashpots have
    real, negative, distinct-enough rates), otherwise by one matrix exponential per time."""
    n = A.shape[0]
    tau = np.asarray(tau, dtype=float)
    if n == 0:
        return np.zeros((0, tau.size))
    out = _by_eigenvectors(A, b, y0, tau)
    if out is not None:
        return out
    return _by_expm(A, b, y0, tau)


def _by_eigenvectors(A, b, y0, tau):
    try:
        lam, V = np.linalg.eig(A)
        if np.linalg.cond(V) > 1e6:
            return None
        Vi = np.linalg.inv(V)
        scale = np.linalg.norm(A)
        if np.linalg.norm((V * lam) @ Vi - A) > 1e-13 * scale * np.linalg.cond(V):
            return None
        # y = y0 + V diag((e^(lam t) - 1) / lam) V^-1 (A y0 + b): no equilibrium y_inf = -A^-1 b, which a
        # flow mode (a rate that is zero up to round-off, e.g. a dashpot to ground in series with springs
        # under a constant force) makes huge and the difference of two huge numbers at small t
        g = Vi @ (A @ y0 + b)
        lt = np.outer(lam, tau)
        with np.errstate(divide="ignore", invalid="ignore"):
            phi = np.where(lam[:, None] == 0, tau[None, :], np.expm1(lt) / lam[:, None])
        out = y0[:, None] + V @ (g[:, None] * phi)
    except np.linalg.LinAlgError:
        return None
    if np.iscomplexobj(out):
        if np.max(np.abs(out.imag)) > 1e-12 * (np.max(np.abs(out.real)) + 1e-300):
            return None
        out = out.real
    return out


def _by_expm(A, b, y0, tau):
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = A
    M[:n, n] = b
    out = np.empty((n, tau.size))
    # batch the exponentials in chunks to bound memory
    for start in range(0, tau.size, 512):
        t = tau[start:start + 512]
        from scipy import linalg
        E = linalg.expm(M[None, :, :] * t[:, None, None])
        out[:, start:start + 512] = (E[:, :n, :n] @ y0 + E[:, :n, n]).T
    return out


class NoSeries(ValueError):
    """A linear phase whose step response is no sum of decaying exponentials (rates not real and negative)."""


def relaxation_series(A, B, C, D, rtol=1e-12):
    """The relaxation function of a held linear phase as a Prony series: the output ``o = C y + D w`` per unit
    step of the held position at t = 0 (inputs ``w = [u, ud]``, ``ydot = A y + B w``) is
    ``g_inf + sum_i g_i exp(-t / tau_i) + g_0 delta(t)`` exactly. Returns ``(g_inf, g, tau, g_0)`` (arrays for
    g, tau, slowest first). From the eigen-decomposition of A: the step makes the states jump by ``B[:, 1]``
    (the rate input is an impulse), then relax to their equilibrium along A's modes. Raises NoSeries when a
    rate is not real and negative or the modes are too ill-conditioned to separate."""
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    C, D = np.asarray(C, dtype=float), np.asarray(D, dtype=float)
    n = A.shape[0]
    g0 = float(D[1]) if D.size > 1 else 0.0
    if n == 0:
        return float(D[0]), np.zeros(0), np.zeros(0), g0
    lam, V = np.linalg.eig(A)
    if np.max(np.abs(lam.imag)) > rtol * np.max(np.abs(lam)) or np.linalg.cond(V) > 1e8:
        raise NoSeries("its rates are not distinct real numbers")
    lam, V = lam.real, V.real
    if np.any(lam >= 0):
        raise NoSeries("a rate is not negative (a mode that does not relax)")
    y0 = B[:, 1]
    gvec = np.linalg.solve(V, A @ y0 + B[:, 0])          # y = y0 + V diag((e^(lam t) - 1)/lam) g
    amp = (C @ V) * gvec / lam
    g_inf = float(C @ y0 + D[0] - np.sum(amp))
    order = np.argsort(lam)[::-1]                         # slowest (smallest |lam|) first
    return g_inf, amp[order], -1.0 / lam[order], g0
