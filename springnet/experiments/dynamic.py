"""Dynamic test: complex stiffness K*(w) = K' + i K'' at the probe, exact to round-off at every w.

K* is the force one must apply per unit probe displacement u e^{iwt} in steady state. It is the
Schur complement at the probe of the network's nodal matrix Z(w) = K + i w C (element stiffnesses
and damping coefficients stamped on the nodes they join, ground removed):
K* = Z_pp - Z_pI Z_II^{-1} Z_Ip, one complex linear solve per frequency. No state-space
realisation is involved, so a fluid network's K*(w -> 0) does not depend on round-off left in
a zero eigenvalue. A nonlinear network is linearised about its rest state (said in the summary).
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
    """Complex stiffness K*(w) = K' + i K'' at the probe and the loss tangent, from f_min to f_max."""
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
        spec = {"frequency": f, "storage": K.real, "loss": K.imag, "loss_tangent": tan}
        peak, f_peak = nodal.peak_loss_tangent(f, tan) if f.size else (None, None)
        summary = {
            "static_stiffness": nodal.static_stiffness(),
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
    """The linear(ised) network as element admittances y = k + i w c between nodes.

    With the probe displaced by 1, the unknowns are the internal nodes' displacements *relative to the
    probe*, u = 1 - x: their equations Z_II u = g have as right-hand side each node's admittance to
    ground (its row sum of the nodal matrix, summed from the elements, not cancelled), and
    K* = sum of the probe's element admittances times their extensions (1 to ground, u_j to node j).
    The Schur complement Z_pp - Z_pI Z_II^-1 Z_Ip equals it, but subtracts nearly equal numbers where
    the internal nodes follow the probe (a fluid network at low frequency: K* -> 0)."""

    def __init__(self, net):
        nodes = net.nodes
        self.probe = net.probe
        inner = [n for n in nodes if n != net.probe]
        idx = {n: i for i, n in enumerate(inner)}
        m = len(inner)
        self.K = np.zeros((m, m))
        self.C = np.zeros((m, m))
        self.gk = np.zeros(m)           # admittance of each internal node to ground (k, c parts)
        self.gc = np.zeros(m)
        self.pk = np.zeros(m)           # admittance between the probe and each internal node
        self.pc = np.zeros(m)
        self.p0 = np.zeros(2)           # probe to ground
        self.linearised = not net.is_linear
        self.warnings = []
        for el in net.elements:
            k = _slope(el.f0)
            if k is None:
                k = 0.0
                self.warnings.append(f"{el.context}: its law's slope at rest is infinite or not real, so the "
                                     "linearised K* leaves its stiffness out")
            c = float(complex(sp.sympify(el.f1).xreplace({E_SYM: 0}).evalf()).real) if el.f1 != 0 else 0.0
            ends = sorted((el.a, el.b), key=lambda n: (n == net.probe, n == "ground"))
            a, b = ends                  # a: an internal node if there is one; b: probe or ground last
            if a in idx and b in idx:
                i, j = idx[a], idx[b]
                for M, v in ((self.K, k), (self.C, c)):
                    M[i, i] += v
                    M[j, j] += v
                    M[i, j] -= v
                    M[j, i] -= v
            elif a in idx:
                i = idx[a]
                self.K[i, i] += k
                self.C[i, i] += c
                if b == "ground":
                    self.gk[i] += k
                    self.gc[i] += c
                else:
                    self.pk[i] += k
                    self.pc[i] += c
            else:                        # probe - ground
                self.p0 += (k, c)

    def complex_stiffness(self, omega):
        """K*(w) at every angular frequency of ``omega`` (an array)."""
        omega = np.ravel(np.asarray(omega, dtype=float))
        out = np.empty(omega.size, dtype=complex)
        for n, w in enumerate(omega):
            val = self.p0[0] + 1j * w * self.p0[1]
            if self.K.size:
                u = np.linalg.solve(self.K + 1j * w * self.C, self.gk + 1j * w * self.gc)
                val = val + (self.pk + 1j * w * self.pc) @ u
            out[n] = val
        return out

    def complex_stiffness_slope(self, omega):
        """(K*(w), dK*/dw) at every angular frequency of ``omega``: with Z = K + i w C and u = Z^-1 g(w),
        du/dw = Z^-1 (i g_c - i C u), exact as K* itself."""
        omega = np.ravel(np.asarray(omega, dtype=float))
        val = np.empty(omega.size, dtype=complex)
        slope = np.empty(omega.size, dtype=complex)
        for n, w in enumerate(omega):
            v, d = self.p0[0] + 1j * w * self.p0[1], 1j * self.p0[1]
            if self.K.size:
                Z = self.K + 1j * w * self.C
                u = np.linalg.solve(Z, self.gk + 1j * w * self.gc)
                du = np.linalg.solve(Z, 1j * self.gc - 1j * (self.C @ u))
                p = self.pk + 1j * w * self.pc
                v, d = v + p @ u, d + 1j * (self.pc @ u) + p @ du
            val[n], slope[n] = v, d
        return val, slope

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
        """K*(0) (internal nodes held by no spring carry no static force: pseudo-inverse)."""
        val = self.p0[0]
        if self.K.size:
            val += self.pk @ (np.linalg.pinv(self.K, rcond=1e-13) @ self.gk)
        return float(val)
