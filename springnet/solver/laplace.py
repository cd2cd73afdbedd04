"""Numerical inverse Laplace transform on Talbot's contour (the optimised contour of Weideman and Trefethen).

For a transform F(s) analytic off the negative real axis (a passive network's K(s) and what is built from
it: singularities, poles and branch cuts, on the negative real axis only),

    f(t) = 1/(2 pi i) integral over the contour of e^{s t} F(s) ds,

with the contour s(theta) = (N/t) (sigma + mu theta cot(a theta) + i nu theta), theta in (-pi, pi), and the
midpoint rule of N points on it: the error falls as e^{-1.358 N} until round-off (each term is at most
e^{0.17 N} times F's scale) takes over. N = 24 gives about 1e-14 relative on the closed forms of the tests
(tests/springpot); the run reports the difference to N = 32 as its error estimate.

A transform that tends to a constant as s -> infinity (the impulse of a dashpot at the step, F(s) -> c x_0)
is no function of t > 0: the caller subtracts that constant (its inverse is a delta at t = 0) first.
"""
from __future__ import annotations

import numpy as np

SIGMA, MU, A, NU = -0.6122, 0.5017, 0.6407, 0.2645     # Weideman & Trefethen (2007), Talbot's contour
NODES = 24
CHECK_NODES = 32


def contour(t, n: int = NODES):
    """(s, w): the contour's points for each time of ``t`` (shape t.shape + (n,)) and the weights that make
    f(t) = Re sum_k w_k e^{s_k t} F(s_k)."""
    t = np.asarray(t, dtype=float)
    h = 2 * np.pi / n
    theta = -np.pi + (np.arange(n) + 0.5) * h
    z = SIGMA + MU * theta / np.tan(A * theta) + 1j * NU * theta
    dz = MU / np.tan(A * theta) - MU * A * theta / np.sin(A * theta) ** 2 + 1j * NU
    scale = (n / t)[..., None]
    s = scale * z
    w = h / (2j * np.pi) * scale * dz * np.exp(s * t[..., None])
    return s, w


def invert(transform, t, n: int = NODES):
    """f(t) at every t > 0 of ``t`` from ``transform`` (complex s array -> array of the same shape, or shape
    s.shape + (c,) for c functions at once: then f has shape t.shape + (c,))."""
    t = np.asarray(t, dtype=float)
    s, w = contour(t, n)
    F = transform(s)
    if F.ndim == s.ndim:
        return np.real(np.sum(w * F, axis=-1))
    return np.real(np.einsum("...k,...kc->...c", w, F))


def invert_checked(transform, t):
    """(f(t), estimated error): f from NODES points, the error its largest difference to CHECK_NODES points,
    relative to the largest |f| (per function, where there are several)."""
    f = invert(transform, t, NODES)
    g = invert(transform, t, CHECK_NODES)
    scale = np.max(np.abs(f), axis=0) if f.size else np.zeros(f.shape[1:])
    diff = np.max(np.abs(f - g), axis=0) if f.size else np.zeros(f.shape[1:])
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.where(scale > 0, diff / np.where(scale > 0, scale, 1.0), diff)
    return f, float(np.max(rel)) if np.size(rel) else 0.0
