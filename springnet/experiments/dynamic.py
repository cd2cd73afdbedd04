"""Dynamic test: complex stiffness K*(w) = K' + i K'' at the probe, exact to round-off at every w.

K* is the force one must apply per unit probe displacement u e^{iwt} in steady state, from the network's
nodal form (springnet/network/nodal.py: one complex linear solve per frequency, no state-space
realisation). A nonlinear network is linearised about its rest state (said in the summary).
"""
from __future__ import annotations

import math

import numpy as np
import sympy as sp

from .base import MAX_POINTS, Experiment, Field, register, with_relaxation_times
from ..errors import SpringnetError
from ..io.loader import where
from ..results import Result
from ..network.elements import E_SYM

PEAK_SCAN_PER_DECADE = 40      # the exact loss tangent scanned this densely for its peak (NodalForm.peak_loss_tangent)
PEAK_SCAN_MAX = 40_000         # ... at most this many points (1000 decades)
PEAK_CANDIDATES = 5            # local maxima of the scan refined (the highest)


@register
class Dynamic(Experiment):
    """Complex stiffness K*(w) = K' + i K'' at the probe and the loss tangent, from f_min to f_max (a material:
    the complex modulus E* = E' + i E'' in Pa)."""
    name = "dynamic"
    fields = {
        "f_min": Field("Hz", 1.0, doc="lowest frequency of the spectrum"),
        "f_max": Field("Hz", 1e8, doc="highest frequency of the spectrum"),
        "points": Field("", 200, kind="int", maximum=MAX_POINTS, doc="frequencies, log-spaced from f_min to f_max"),
        "amplitude": Field("m", None, doc="unused by the linear analysis; kept for documentation"),
        "frequencies": Field("Hz", None, kind="list", doc="the frequencies themselves, instead of f_min, f_max and "
                                                          "points"),
    }

    def parse(self, raw, file=None):
        p = super().parse(raw, file)

        def refuse(key, problem):
            raise SpringnetError(problem, context="experiment dynamic", **where(raw, key, file))

        if not p["f_min"] > 0:
            refuse("f_min", f"f_min = {p['f_min']:g} Hz must be positive (the spectrum is on a log scale)")
        if not p["f_max"] > p["f_min"]:
            refuse("f_max", f"f_max = {p['f_max']:g} Hz must be above f_min = {p['f_min']:g} Hz")
        if p["points"] < 1:
            refuse("points", "points must be at least 1")
        f = p["frequencies"]
        if f is not None:
            given = [key for key in ("f_min", "f_max", "points") if key in raw]
            if given:
                refuse(given[0], f"{given[0]}: give frequencies or f_min, f_max and points, not both")
            if not 1 <= len(f) <= MAX_POINTS:
                refuse("frequencies", f"frequencies: give 1 to {MAX_POINTS} frequencies, not {len(f)}")
            if not min(f) > 0:
                refuse("frequencies", f"frequencies: {min(f):g} Hz must be positive")
        return p

    def run(self, model, p, frequencies=None):
        nodal = NodalForm(model.network)
        if frequencies is None:
            frequencies = p.get("frequencies")
        if frequencies is None:
            f = np.logspace(np.log10(p["f_min"]), np.log10(p["f_max"]), int(p["points"]))
        else:
            f = np.asarray(frequencies, dtype=float)
        K = nodal.complex_stiffness(2 * np.pi * f)
        with np.errstate(divide="ignore", invalid="ignore"):
            tan = np.where(K.real != 0, K.imag / np.where(K.real != 0, K.real, 1.0), np.inf)
        material = model.network.material
        # a material: the same solve per unit area and length, E* = E' + i E'' (Pa)
        spec = {"frequency": f, "storage_modulus" if material else "storage": K.real,
                "loss_modulus" if material else "loss": K.imag, "loss_tangent": tan}
        peak, f_peak = nodal.peak_loss_tangent(f, tan) if f.size else (None, None)
        summary = {
            "static_modulus" if material else "static_stiffness": nodal.static_stiffness(),
            "peak_loss_tangent": peak,
            "peak_loss_tangent_frequency": f_peak,
            "linearised_about_rest": nodal.linearised,
        }
        if nodal.warnings:
            summary["warnings"] = list(nodal.warnings)
        with_relaxation_times(model, summary)
        return (Result("dynamic", model.name, {}, summary, spectrum=spec),
                {"method": "exact (complex solve of the nodal equations K + i w C, relative to the probe)"})


def _slope(expr, at=0.0):
    """d expr / d e at e = at, as a float; where the law has a kink (its derivative there no number), the
    one-sided limit from compression, when the derivative just below ``at`` has one (the same at 1e-30 and
    1e-20 below it); None where it has none (an infinite or complex slope: a square-root law at rest)."""
    d = sp.diff(expr, E_SYM)

    def value(point):
        try:
            v = complex(d.xreplace({E_SYM: point}).evalf())
        except TypeError:
            return None
        return float(v.real) if np.isfinite(v.real) and v.imag == 0 else None

    here = value(at)
    if here is not None:
        return here
    near, nearer = value(at - 1e-20), value(at - 1e-30)
    if near is not None and nearer is not None and abs(near - nearer) <= 1e-9 * max(abs(near), abs(nearer)):
        return nearer
    return None


class NodalForm:
    """The linear(ised) network as element admittances y = k + i w c between nodes (network.nodal: K*(w)
    exact at every w), with the exact loss tangent's peak."""

    def __init__(self, net):
        from ..network.nodal import Nodal, incidence
        self.nodal = Nodal(incidence(net)[1])
        self.linearised = not net.is_linear
        self.warnings = []
        kc = []
        self.q = np.zeros(len(net.elements))          # springpots: admittance q s^alpha
        self.alpha = np.zeros(len(net.elements))
        for i, el in enumerate(net.elements):
            if el.is_fractional:
                self.q[i], self.alpha[i] = el.values["c_alpha"], el.values["alpha"]
                kc.append((0.0, 0.0))
                continue
            k = _slope(el.f0)
            if k is None:
                k = 0.0
                self.warnings.append(f"{el.context}: its law's slope at rest is infinite or not real, so the "
                                     "linearised K* leaves its stiffness out")
            c = float(complex(sp.sympify(el.f1).xreplace({E_SYM: 0}).evalf()).real) if el.f1 != 0 else 0.0
            kc.append((k, c))
        self.k = np.array([k for k, _ in kc], dtype=float)
        self.c = np.array([c for _, c in kc], dtype=float)
        self.fractional = (self.q, self.alpha) if np.any(self.q) else None

    def laplace_stiffness(self, s, nodes=False):
        """K(s) at the complex points ``s`` (and, with ``nodes``, the internal nodes' u: network.nodal)."""
        return self.nodal.laplace_stiffness(self.k, self.c, s, self.fractional, nodes=nodes)

    def element_admittances(self, s):
        """Each element's admittance k + s c + q s^alpha at the complex points ``s``: shape s.shape + (E,)."""
        s = np.asarray(s, dtype=complex)[..., None]
        y = self.k + s * self.c
        if self.fractional is not None:
            y = y + self.q * np.where(self.q != 0, s ** self.alpha, 0)
        return y

    def complex_stiffness(self, omega):
        """K*(w) at every angular frequency of ``omega`` (an array)."""
        return self.nodal.complex_stiffness(self.k, self.c, omega, fractional=self.fractional)[0]

    def complex_stiffness_slope(self, omega):
        """(K*(w), dK*/dw) at every angular frequency of ``omega``: dK*/dw is the derivative along (i c, 0)."""
        if self.fractional is not None:     # d/dw of q (i w)^alpha is alpha q (i w)^alpha / w: one w at a time
            omega = np.ravel(np.asarray(omega, dtype=float))
            pairs = [self.nodal.complex_stiffness(
                self.k, self.c, [w], fractional=self.fractional,
                along=[(1j * self.c + self.alpha * self.q * (1j * w) ** self.alpha / w, np.zeros_like(self.c))])
                for w in omega]
            return (np.array([K[0] for K, _ in pairs], dtype=complex),
                    np.array([d[0, 0] for _, d in pairs], dtype=complex))
        K, d = self.nodal.complex_stiffness(self.k, self.c, omega, along=[(1j * self.c, np.zeros_like(self.c))])
        return K, d[0]

    def peak_loss_tangent(self, f, tan):
        """The largest loss tangent K''/K' over [min f, max f] and its frequency (Hz), not the grid's largest
        value: the exact tan(delta) is scanned at PEAK_SCAN_PER_DECADE log-spaced points (and the grid's), and
        each of the PEAK_CANDIDATES highest interior local maxima refined to the root of d tan(delta)/d ln w
        (Brent's method on the exact slope, to round-off) — a linear(ised) network's peak whatever the grid. A
        maximum at an end of the range is that end's value; a non-finite tangent (K' = 0) the grid's."""
        f = np.asarray(f, dtype=float)
        i = int(np.argmax(tan))
        best = (float(tan[i]), float(f[i]))
        lo, hi = float(np.min(f)), float(np.max(f))
        if not (np.all(np.isfinite(tan)) and hi > lo):
            return best
        n = int(min(math.ceil(math.log10(hi / lo) * PEAK_SCAN_PER_DECADE), PEAK_SCAN_MAX)) + 1
        between = np.geomspace(2 * math.pi * lo, 2 * math.pi * hi, n)[1:-1]
        x = np.log(np.union1d(between[(between > 2 * math.pi * lo) & (between < 2 * math.pi * hi)], 2 * np.pi * f))
        scan = self._loss_tangent(np.exp(x))[0]
        if not np.all(np.isfinite(scan)):
            return best
        j = int(np.argmax(scan))
        if scan[j] > best[0] and 0 < j < x.size - 1:        # (at an end: the grid's own value and frequency)
            best = (float(scan[j]), float(np.exp(x[j]) / (2 * math.pi)))
        inner = [k for k in range(1, x.size - 1) if scan[k] >= scan[k - 1] and scan[k] >= scan[k + 1]]
        from scipy.optimize import brentq
        for k in sorted(inner, key=lambda k: -scan[k])[:PEAK_CANDIDATES]:
            a, b = x[k - 1], x[k + 1]
            slope = lambda s: float(self._loss_tangent(np.exp([s]))[1][0])
            if not (slope(a) > 0 > slope(b)):
                continue            # a plateau at round-off: the scanned value stands
            root = brentq(slope, a, b, xtol=4 * np.finfo(float).eps * max(abs(a), abs(b)), maxiter=200)
            value = float(self._loss_tangent(np.exp([root]))[0][0])
            if value > best[0]:
                best = (value, float(np.exp(root) / (2 * math.pi)))
        return best

    def _loss_tangent(self, omega):
        """(tan(delta), d tan(delta)/d ln w) at ``omega``: (K'' dK' ... ) from K* and its exact slope."""
        K, dK = self.complex_stiffness_slope(omega)
        w = np.asarray(omega, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            tan = K.imag / K.real
            slope = w * (dK.imag * K.real - K.imag * dK.real) / K.real ** 2
        return tan, slope

    def static_stiffness(self) -> float:
        """K*(0)."""
        return self.nodal.static_stiffness(self.k)
