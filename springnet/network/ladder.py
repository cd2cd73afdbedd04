"""The Maxwell ladder that stands for a springpot in a time-domain scene (docs/physics.md, springpots).

A springpot's K*(w) = c_alpha (i w)^alpha has a continuous spectrum of relaxation times (its relaxation
modulus is c_alpha t^-alpha / Gamma(1 - alpha)); no finite set of states reproduces it at every frequency,
but a ladder of Maxwell arms (spring k_j in series with a dashpot c_j = k_j tau_j), with a spring k_0 and a
dashpot c_inf beside them, does over a band [f_lo, f_hi]:

    K*_ladder(w) = k_0 + sum_j k_j i w tau_j / (1 + i w tau_j) + i w c_inf.

The spring stands for the arms slower than the band (at the band's frequencies they have not relaxed), the
dashpot for the faster ones (they have). The times tau_j are log-spaced, ``per_decade`` of them per decade
over the band widened by MARGIN decades on both sides; the weights are non-negative (a passive ladder) and
fitted by non-negative least squares to the relative error K*_ladder / K* - 1 on a log-spaced grid of the
band, reweighted (Lawson) towards the smallest worst-case error. The worst relative error over a grid
CHECK_PER_DECADE times denser is the error reported. Arms are added (a denser spacing) until the error is
within the tolerance; a ladder of more than MAX_ARMS arms is refused.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import SpringnetError

MARGIN = 0.5                       # decades of relaxation times beyond the band on each side
MAX_ARMS = 60
FIT_PER_ARM = 8                    # fit frequencies per relaxation time
CHECK_PER_DECADE = 200             # frequencies per decade of the final check
LAWSON = 12                        # reweighting passes
DENSITIES = (1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0)     # relaxation times per decade tried


@dataclass
class Ladder:
    """A fitted ladder: arm stiffnesses ``k`` (N/m) and times ``tau`` (s) (zero weights dropped), the spring
    ``k0`` and dashpot ``c_inf`` beside them, the band (Hz), the worst relative error of K* over it and the
    tolerance asked for."""
    k: np.ndarray
    tau: np.ndarray
    k0: float
    c_inf: float
    band: tuple
    error: float
    tolerance: float

    @property
    def arms(self) -> int:
        return int(self.k.size)

    def complex_stiffness(self, omega):
        iw = 1j * np.asarray(omega, dtype=float)[..., None]
        return self.k0 + np.sum(self.k * iw * self.tau / (1 + iw * self.tau), axis=-1) + iw[..., 0] * self.c_inf


def _basis(omega, tau, w_hi, alpha):
    iw = 1j * omega[:, None]
    cols = np.hstack([iw * tau / (1 + iw * tau), np.ones((omega.size, 1)), iw / w_hi])
    return cols / ((1j * omega) ** alpha)[:, None]


def _fit(c_alpha, alpha, f_lo, f_hi, per_decade):
    from scipy.optimize import nnls
    w_lo, w_hi = 2 * math.pi * f_lo, 2 * math.pi * f_hi
    decades = math.log10(w_hi / w_lo)
    n = int(math.ceil((decades + 2 * MARGIN) * per_decade)) + 1
    tau = np.logspace(-math.log10(w_hi) - MARGIN, -math.log10(w_lo) + MARGIN, n)
    omega = np.geomspace(w_lo, w_hi, max(FIT_PER_ARM * n, 50))
    check = np.geomspace(w_lo, w_hi, max(int(CHECK_PER_DECADE * decades), 2) + 1)
    B = _basis(omega, tau, w_hi, alpha)
    Bc = _basis(check, tau, w_hi, alpha)
    A = np.vstack([B.real, B.imag])
    b = np.concatenate([np.ones(omega.size), np.zeros(omega.size)])
    weights = np.ones(omega.size)
    best = None
    for _ in range(LAWSON):
        root = np.sqrt(np.concatenate([weights, weights]))
        g, _ = nnls(A * root[:, None], b * root, maxiter=50 * A.shape[1])
        error = float(np.max(np.abs(Bc @ g - 1)))
        if best is None or error < best[1]:
            best = (g, error)
        r = np.abs(B @ g - 1)
        if not np.all(np.isfinite(r)) or r.max() == 0:
            break
        weights = weights * r
        weights /= weights.sum()
    g, error = best
    arms = g[:n] > 0
    return Ladder(k=c_alpha * g[:n][arms], tau=tau[arms], k0=float(c_alpha * g[n]), c_inf=float(c_alpha * g[n + 1] / w_hi),
                  band=(f_lo, f_hi), error=error, tolerance=0.0)


def fit_ladder(c_alpha: float, alpha: float, band, tolerance: float) -> Ladder:
    """The ladder of fewest arms (of the DENSITIES tried) whose K* is within ``tolerance`` of c_alpha (i w)^alpha
    over ``band`` (Hz); a SpringnetError saying what to change when none of at most MAX_ARMS arms is."""
    f_lo, f_hi = (float(f) for f in band)
    best = None
    for per_decade in DENSITIES:
        n = int(math.ceil((math.log10(f_hi / f_lo) + 2 * MARGIN) * per_decade)) + 1
        if n > MAX_ARMS:
            break
        ladder = _fit(c_alpha, alpha, f_lo, f_hi, per_decade)
        if best is None or ladder.error < best.error:
            best = ladder
        if ladder.error <= tolerance:
            ladder.tolerance = tolerance
            return ladder
    reached = f"; the best was {best.error:.2g} with {best.arms} arms" if best is not None else ""
    raise SpringnetError(f"no ladder of at most {MAX_ARMS} Maxwell arms matches the springpot's K* within tolerance "
                         f"{tolerance:g} over {f_lo:.3g} Hz to {f_hi:.3g} Hz ({math.log10(f_hi / f_lo):.1f} decades)"
                         f"{reached}: loosen tolerance (key tolerance:) or narrow the band (key band: [f_lo, f_hi], "
                         "or a shorter scene)")


def ladder_elements(label: str, a: str, b: str, ladder: Ladder, taken, material: bool = False) -> list[dict]:
    """The YAML element mappings of a ladder between nodes ``a`` and ``b``: the spring k_0, one spring and one
    dashpot per arm (through a new node ``<label>_arm<j>``, a name not in ``taken``), the dashpot c_inf. In a
    material (``material``) the springs give E and the dashpots eta (the ladder's values are then in Pa, Pa*s)."""
    from .elements import MODULUS_FORMS
    k_key = MODULUS_FORMS["spring"][1] if material else "k"
    c_key = MODULUS_FORMS["dashpot"][1] if material else "c"
    out = []
    if ladder.k0 > 0:
        out.append({"type": "spring", "between": [a, b], k_key: float(ladder.k0), "name": f"{label}_k0"})
    for j, (k, tau) in enumerate(zip(ladder.k, ladder.tau), start=1):
        node = f"{label}_arm{j}"
        while node in taken:
            node += "_"
        out.append({"type": "spring", "between": [a, node], k_key: float(k), "name": f"{label}_k{j}"})
        out.append({"type": "dashpot", "between": [node, b], c_key: float(k * tau), "name": f"{label}_c{j}"})
    if ladder.c_inf > 0:
        out.append({"type": "dashpot", "between": [a, b], c_key: float(ladder.c_inf), "name": f"{label}_c_inf"})
    return out
