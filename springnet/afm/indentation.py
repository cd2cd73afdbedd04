"""Indentation ramps over a material (docs/physics.md §14): a sphere or a cone pressed into a linear
viscoelastic half-space by the cantilever of a force ramp (§12).

The material's relaxation modulus is the Prony series of its network, exact (``Model.relaxation_series``):
``E(t) = E_inf + sum_i E_i exp(-t/tau_i) (+ eta_0 delta(t))``. With the indentation delta(t) (the tip's
depth below the undeformed surface), ``u = delta^p`` (p = 3/2 sphere, 2 cone) and the indenter's constant C:

* loading (the contact radius grows), Lee and Radok: ``F(t) = C int E(t - s) du(s)``, i.e. the network
  driven by u: one state per arm, ``q_i(t) = int exp(-(t - s)/tau_i) du(s)``, propagated exactly from step
  to step (:func:`arm_integrals`);
* unloading (after the largest indentation, at t_m), Ting: ``F(t) = C int_0^{t_1} E(t - s) du(s)``, where
  ``t_1 <= t_m`` solves ``int_{t_1}^{t} E(t - s) d delta(s) = 0``; a second set of arm states, driven by
  delta, gives both sides of that equation at every earlier step, so t_1 is found by bisection over the
  steps of the loading and Brent's method within one; the tip leaves the sample when t_1 reaches the
  contact's start (F = 0 from then on).

Between two time steps delta is taken linear in time, and the arms' integrals over a step are computed
exactly for that (Gauss-Legendre in sqrt(delta), on sub-intervals graded toward the step's end for arms
faster than the step): with a prescribed indentation (``rigid``: the tip follows the base) delta *is*
linear between steps and the forces are exact to round-off; with a cantilever the scheme is of second order
in the step. The cantilever is quasi-static, ``k_1 (z_tip - z_b) = F``, ``z_tip = -delta`` in contact: at
each step a scalar equation in delta, monotone, solved by Brent's method in a bracket (bounded).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import SimulationError, SpringnetError

SHAPES = ("sphere", "cone")
GL_NODES, GL_WEIGHTS = np.polynomial.legendre.leggauss(12)
# an arm's step integral on sub-intervals of (t_step_end - s)/tau: the weight exp(-x) is smooth on each, and
# beyond 45 it is below 3e-20 of the weight at the step's end (left out)
BREAKS = np.array([0.0, 0.5, 1.0, 2.0, 3.0, 4.5, 6.5, 9.0, 12.0, 16.0, 21.0, 27.0, 35.0, 45.0])
MAX_STEPS = 2_000_000           # time steps of one indentation ramp
BRENT_ITER = 200                # iterations of one Brent solve (delta of a step, t_1 of Ting's condition)
HERTZ_DEPTH_FRACTION = 0.5      # default hertz_depth: this x the largest indentation of the approach


@dataclass
class Indenter:
    """The indenter of a ramp over a material: a sphere of radius R or a cone of half-angle theta, and the
    sample's Poisson ratio nu (the indenter rigid)."""
    shape: str
    R: float | None = None
    half_angle: float | None = None
    nu: float = 0.5

    def __post_init__(self):
        if self.shape not in SHAPES:
            raise SpringnetError(f"shape = '{self.shape}' must be sphere or cone", key="shape")
        if self.shape == "sphere":
            if self.R is None:
                raise SpringnetError("a sphere needs its radius R (e.g. R: 5 um)", key="shape")
            if not (self.R > 0 and math.isfinite(self.R)):
                raise SpringnetError(f"R = {self.R:g} m must be positive", key="R")
            if self.half_angle is not None:
                raise SpringnetError("half_angle is a cone's; a sphere takes R", key="half_angle")
        else:
            if self.half_angle is None:
                raise SpringnetError("a cone needs its half_angle (e.g. half_angle: 35 deg)", key="shape")
            if not 0 < self.half_angle < math.pi / 2:
                raise SpringnetError(f"half_angle = {math.degrees(self.half_angle):g} deg must lie between 0 and "
                                     "90 deg", key="half_angle")
            if self.R is not None:
                raise SpringnetError("R is a sphere's; a cone takes half_angle", key="R")
        if not -1.0 < self.nu <= 0.5:
            raise SpringnetError(f"nu = {self.nu:g} must lie in (-1, 0.5] (a Poisson ratio)", key="nu")

    @property
    def C(self) -> float:
        """F = C E u for an elastic half-space: 4 sqrt(R) / (3 (1 - nu^2)) (sphere, Hertz) or
        2 tan(theta) / (pi (1 - nu^2)) (cone, Sneddon)."""
        if self.shape == "sphere":
            return 4.0 * math.sqrt(self.R) / (3.0 * (1.0 - self.nu ** 2))
        return 2.0 * math.tan(self.half_angle) / (math.pi * (1.0 - self.nu ** 2))

    @property
    def p(self) -> float:
        """The power of the indentation in u = delta^p."""
        return 1.5 if self.shape == "sphere" else 2.0

    def as_dict(self) -> dict:
        out = {"shape": self.shape, "nu": self.nu, "C": self.C, "exponent": self.p}
        if self.shape == "sphere":
            out["R"] = self.R
        else:
            out["half_angle_deg"] = math.degrees(self.half_angle)
        return out


def arm_integrals(da, db, h, tau, p):
    """``int_a^b exp(-(b - s)/tau_i) d(delta(s)^p)`` for each arm i, delta linear from ``da`` (at a) to ``db``
    (at b = a + h), both >= 0: Gauss-Legendre in sigma = sqrt(delta) (smooth where delta starts from 0) on the
    sub-intervals BREAKS of x = (b - s)/tau."""
    if db == da or h <= 0 or tau.size == 0:
        return np.zeros(tau.size)
    span = h / tau
    nb = min(int(np.searchsorted(BREAKS, float(np.max(span)))) + 1, BREAKS.size)   # the sub-intervals needed
    X = np.minimum(BREAKS[None, :nb], span[:, None])                    # (arms, breaks)
    frac = X * (tau[:, None] / h)                                       # (b - s)/h at each break
    d = db + (da - db) * frac                                           # delta there
    sig = np.sqrt(np.maximum(d, 0.0))
    s_late, s_early = sig[:, :-1], sig[:, 1:]                           # each sub-interval's ends
    half = 0.5 * (s_late - s_early)
    mid = 0.5 * (s_late + s_early)
    sg = mid[..., None] + half[..., None] * GL_NODES                    # (arms, intervals, nodes)
    x = (db - sg * sg) / (db - da) * (h / tau)[:, None, None]
    f = 2.0 * p * sg ** (2.0 * p - 1.0) * np.exp(-x)
    return np.sum(half * np.tensordot(f, GL_WEIGHTS, axes=([2], [0])), axis=1)


def arm_linear(r, h, tau):
    """``int_a^b exp(-(b - s)/tau_i) d delta(s)`` for delta of constant rate ``r`` over a step h (exact)."""
    return -r * tau * np.expm1(-h / tau)


def _root(f, a, b, xtol, t):
    """The root of f in [a, b] by Brent's method, at most BRENT_ITER iterations; a bracket without a sign change
    or no convergence is a SimulationError naming the time t."""
    from scipy.optimize import brentq
    fa, fb = f(a), f(b)
    if fa == 0:
        return a
    if fb == 0:
        return b
    if not (np.isfinite(fa) and np.isfinite(fb)) or (fa > 0) == (fb > 0):
        raise SimulationError(f"the indentation's equation has no root in its bracket at t = {t:.6g} s "
                              f"(residuals {fa:.3g}, {fb:.3g})")
    try:
        return brentq(f, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps, maxiter=BRENT_ITER)
    except RuntimeError:
        raise SimulationError(f"the indentation's equation did not converge in {BRENT_ITER} iterations at "
                              f"t = {t:.6g} s") from None


class Series:
    """The relaxation modulus as a Prony series: E_inf, E_i, tau_i (arrays) and eta_0 (the delta(t) term)."""

    def __init__(self, E_inf, E, tau, eta0=0.0):
        self.E_inf = float(E_inf)
        self.E = np.asarray(E, dtype=float)
        self.tau = np.asarray(tau, dtype=float)
        self.eta0 = float(eta0)

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        return self.E_inf + np.sum(self.E[:, None] * np.exp(-np.atleast_1d(t)[None, :] / self.tau[:, None]), axis=0)

    @property
    def instantaneous(self) -> float:
        return self.E_inf + float(np.sum(self.E))

    def as_dict(self) -> dict:
        return {"E_inf": self.E_inf, "E": self.E.tolist(), "tau": self.tau.tolist(), "eta_0": self.eta0}


class History:
    """The loading's record at its time steps (at most ``capacity``): t, delta, u and the arms' states driven by
    u (qu) and by delta (qd), kept while the contact grows (Ting's t_1 lies among them)."""

    def __init__(self, arms, capacity):
        self.n = 0
        self.T, self.D, self.U = np.zeros(capacity), np.zeros(capacity), np.zeros(capacity)
        self.QU, self.QD = np.zeros((capacity, arms)), np.zeros((capacity, arms))

    def add(self, t, d, u, qu, qd):
        k = self.n
        self.T[k], self.D[k], self.U[k], self.QU[k], self.QD[k] = t, d, u, qu, qd
        self.n += 1

    def arrays(self):
        n = self.n
        return self.T[:n], self.D[:n], self.U[:n], self.QU[:n], self.QD[:n]


class IndentationRun:
    """One indentation ramp: the legs of afm.ramp.schedule, the material's Series, the Indenter, the
    cantilever's k_1 (quasi-static) or ``rigid`` (the tip follows the base: prescribed indentation)."""

    def __init__(self, series: Series, indenter: Indenter, k1: float, legs, rigid=False, points=2001,
                 hertz_depth=None, budget=None):
        self.s, self.ind, self.k1, self.legs = series, indenter, float(k1), legs
        self.rigid = bool(rigid)
        self.points = int(points)
        self.hertz_depth = hertz_depth
        self.budget = budget
        self.C, self.p = indenter.C, indenter.p

    # -- the grid
    def _grid(self):
        t_end = self.legs[-1].t1
        t_c = self.legs[0].z0 / -self.legs[0].velocity         # the base reaches the surface
        bounds = [lg.t0 for lg in self.legs] + [t_end]
        t = np.union1d(np.linspace(0.0, t_end, max(self.points, 2)), bounds + ([t_c] if t_c < t_end else []))
        if t.size > MAX_STEPS:
            raise SpringnetError(f"the ramp needs {t.size} time steps, more than the {MAX_STEPS} springnet takes; "
                                 "lower points", key="points")
        return t, t_c

    def base(self, t):
        for lg in self.legs:
            if t <= lg.t1:
                return lg.base(t)
        return self.legs[-1].base(self.legs[-1].t1)

    def leg_of(self, t0, t1):
        """The index of the leg the step (t0, t1] lies on."""
        mid = 0.5 * (t0 + t1)
        for i, lg in enumerate(self.legs):
            if mid <= lg.t1:
                return i
        return len(self.legs) - 1

    # -- forces of one step, delta at its end given
    def _loading(self, d, dn, h, qu, qd):
        """(F, qu', qd') of Lee-Radok's loading with delta = d at the step's end (from dn over h)."""
        s, p = self.s, self.p
        decay = np.exp(-h / s.tau)
        qu1 = decay * qu + arm_integrals(dn, d, h, s.tau, p)
        qd1 = decay * qd + arm_linear((d - dn) / h, h, s.tau)
        rate = p * d ** (p - 1.0) * (d - dn) / h if d > 0 else 0.0
        F = self.C * (s.E_inf * d ** p + float(np.dot(s.E, qu1)) + s.eta0 * rate)
        return F, qu1, qd1

    def _unloading(self, t, dn, h, qd, hist, d=None, zb=None):
        """Ting's unloading at time t: ``(F, delta, qd', t_1, left)``. The step's delta-driven states are linear
        in delta at t, so ``S(delta) = int_0^t E(t - s) d delta(s) = S0 + S1 delta`` (this step included); t_1
        solves ``M(t_1) = S`` with M(t_1) the same integral up to t_1 <= t_m (increasing in t_1), and
        ``F = C N(t_1)``, N the u-driven integral up to t_1. Given ``d`` (a prescribed indentation): t_1 from S(d).
        Else (the lever, base at ``zb``): the t_1 at which ``k_1 (-delta(t_1) - zb) = C N(t_1)``, delta(t_1) =
        (M(t_1) - S0)/S1 (decreasing in t_1). ``left``: t_1 is the contact's start (F = 0, the tip has left)."""
        s = self.s
        decay = np.exp(-h / s.tau)
        c = -s.tau * np.expm1(-h / s.tau) / h                               # d qd' / d delta
        S1 = s.E_inf + float(np.dot(s.E, c)) + s.eta0 / h
        S0 = float(np.dot(s.E, decay * qd - dn * c)) - s.eta0 * dn / h
        T, D, U, QU, QD = hist.arrays()
        w = np.exp(-(t - T)[:, None] / s.tau[None, :])                      # (steps, arms)
        M = s.E_inf * D + (w * QD) @ s.E
        N = s.E_inf * U + (w * QU) @ s.E

        def at(j, t1):
            """(delta, M, N) at t_1 within the loading's step j."""
            tj, hj = T[j], T[j + 1] - T[j]
            rj = (D[j + 1] - D[j]) / hj
            a = t1 - tj
            dec, wt = np.exp(-a / s.tau), np.exp(-(t - t1) / s.tau)
            d1 = D[j] + rj * a
            m = s.E_inf * d1 + float(np.dot(s.E * wt, dec * QD[j] + arm_linear(rj, a, s.tau)))
            nn = s.E_inf * d1 ** self.p + float(np.dot(s.E * wt, dec * QU[j] + arm_integrals(D[j], d1, a, s.tau, self.p)))
            return d1, m, nn

        if d is not None:
            target = S0 + S1 * d
            g = M - target                                                  # increasing in t_1
        else:
            g = self.C * N - self.k1 * (-(M - S0) / S1 - zb)                 # increasing in t_1
        if g[0] >= 0:
            dd = d if d is not None else (M[0] - S0) / S1
            return 0.0, dd, decay * qd + (dd - dn) * c, T[0], True
        if g[-1] <= 0:
            j, t1, nn, mm = T.size - 1, T[-1], N[-1], M[-1]
        else:
            j = int(np.searchsorted(g, 0.0, side="left")) - 1              # g[j] < 0 <= g[j + 1]

            def fun(t1):
                _, m, nn = at(j, t1)
                return m - target if d is not None else self.C * nn - self.k1 * (-(m - S0) / S1 - zb)
            t1 = _root(fun, T[j], T[j + 1], 1e-15 * max(abs(T[j + 1]), 1e-300), t)
            _, mm, nn = at(j, t1)
        dd = d if d is not None else (mm - S0) / S1
        return self.C * nn, dd, decay * qd + (dd - dn) * c, t1, False

    # -- the run
    def run(self):
        t0_wall = time.perf_counter()
        grid, t_c = self._grid()
        s = self.s
        arms = s.tau.size
        qu, qd = np.zeros(arms), np.zeros(arms)
        n = grid.size
        hist = History(arms, n)
        F = np.zeros(n)
        delta = np.zeros(n)
        zb = np.array([self.base(t) for t in grid])
        tip = zb.copy()
        contact = np.zeros(n)
        phase = "free"            # free (before contact), loading, unloading, left
        d_max, t_m, left_at = 0.0, None, None
        solves = 0
        for k in range(n):
            t = grid[k]
            if self.budget is not None and k % 500 == 499:
                self.budget.check(t)
            if phase == "free":
                if t < t_c:
                    delta[k] = -zb[k]
                    continue
                phase = "loading"                       # the contact point (t_c is on the grid)
                zb[k] = tip[k] = 0.0
                hist.add(t, 0.0, 0.0, qu, qd)
                delta[k], contact[k] = 0.0, 1.0
                continue
            if phase == "left":
                delta[k] = -zb[k]
                continue
            h = t - grid[k - 1]
            dn = delta[k - 1]
            if h <= 0:
                delta[k], F[k], tip[k], contact[k] = dn, F[k - 1], tip[k - 1], contact[k - 1]
                continue

            if self.rigid:
                d = max(-zb[k], 0.0)
                if d >= d_max:
                    f, qu1, qd1 = self._loading(d, dn, h, qu, qd)
                    branch, gone = "loading", False
                else:
                    f, d, qd1, t1, gone = self._unloading(t, dn, h, qd, hist, d=d)
                    qu1, branch = qu, "unloading"
            else:
                lhs0 = -self.k1 * zb[k]                 # k_1 (z_tip - z_b) at delta = 0
                res = (lambda x: -self.k1 * (x + zb[k]) - self._loading(x, dn, h, qu, qd)[0])
                if lhs0 > 0 and res(d_max) > 0:         # loading: delta at t beyond the largest so far
                    solves += 1
                    d = _root(res, d_max, -zb[k], 1e-15 * -zb[k], t)
                    f, qu1, qd1 = self._loading(d, dn, h, qu, qd)
                    branch, gone = "loading", False
                else:
                    solves += 1
                    f, d, qd1, t1, gone = self._unloading(t, dn, h, qd, hist, zb=zb[k])
                    qu1, branch = qu, "unloading"
            if phase == "loading" and branch == "unloading" and t_m is None:
                t_m = grid[k - 1]
            if gone:
                phase, left_at = "left", t
                delta[k], F[k], tip[k] = -zb[k], 0.0, zb[k]
                continue
            qu, qd = qu1, qd1
            delta[k], F[k], contact[k] = d, f, 1.0
            tip[k] = zb[k] if self.rigid else -d
            if branch == "loading":
                d_max = d
                hist.add(t, d, d ** self.p, qu, qd)
                if t_m is not None:
                    t_m = None              # loading again (beyond the earlier largest indentation)
                phase = "loading"
            else:
                phase = "unloading"
        if not self.rigid:
            F = np.where(contact > 0, self.k1 * (tip - zb), 0.0)
        legs = np.array([float(self.leg_of(grid[max(k - 1, 0)], grid[k])) for k in range(n)])
        code = {"approach": 0.0, "dwell": 1.0, "retract": 2.0}
        leg_code = np.array([code[self.legs[int(i)].name] for i in legs])
        ts = {"t": grid, "base": zb, "tip": tip, "indentation": delta, "force": F, "contact": contact,
              "leg": leg_code}
        summary = self._summary(ts, t_c, t_m, left_at, d_max)
        summary["solver_stats"] = {"method": "time steps of the Volterra equation (Lee-Radok loading, Ting "
                                             "unloading), delta linear between steps",
                                   "steps": int(n), "solves": int(solves), "run_time_s": time.perf_counter() - t0_wall}
        return ts, summary

    def _summary(self, ts, t_c, t_m, left_at, d_max):
        t, F, d, leg, zb = ts["t"], ts["force"], ts["indentation"], ts["leg"], ts["base"]
        on = ts["contact"] > 0
        app = on & (leg == 0.0)
        d_app = float(np.max(d[app])) if app.any() else 0.0
        depth = self.hertz_depth if self.hertz_depth is not None else HERTZ_DEPTH_FRACTION * d_app
        fit = app & (d > 0) & (d <= depth * (1 + 1e-12))
        u = np.where(d > 0, np.maximum(d, 0.0) ** self.p, 0.0)
        E_hertz = float(np.sum(F[fit] * u[fit]) / (self.C * np.sum(u[fit] ** 2))) if fit.sum() >= 1 and depth > 0 \
            else None
        dd = np.where(on, d, 0.0)
        loop = float(np.sum(0.5 * (F[1:] + F[:-1]) * np.diff(dd)))          # the loop's area, oint F d delta
        base_work = float(-np.sum(0.5 * (F[1:] + F[:-1]) * np.diff(zb)))    # -oint F dz_b
        out = {
            "max_force": float(np.max(F)),
            "max_indentation": float(max(d_max, 0.0)),
            "contact_point": {"time_s": float(t_c), "base": 0.0},
            "time_of_max_indentation_s": float(t_m) if t_m is not None else None,
            "hertz_modulus": E_hertz,
            "hertz_depth": float(depth),
            "hertz_points": int(fit.sum()),
            "hysteresis_energy": loop,
            "base_work": base_work,
            "contact_time_s": float((left_at if left_at is not None else t[-1]) - t_c) if on.any() else 0.0,
            "pull_off": {"time_s": float(left_at), "base": float(self.base(left_at))} if left_at is not None else None,
            "indenter": self.ind.as_dict(),
            "relaxation_modulus": self.s.as_dict(),
            "cantilever_model": ("rigid: the tip follows the base (prescribed indentation)" if self.rigid else
                                 "quasi-static: massless tip in equilibrium, k_1 (z_tip - z_b) = F"),
        }
        dw = leg == 1.0
        if dw.any():
            idx = np.nonzero(dw)[0]
            k0 = max(idx[0] - 1, 0)
            f0, f1 = float(F[k0]), float(F[idx[-1]])
            out["dwell_force_start"], out["dwell_force_end"] = f0, f1
            out["dwell_relaxed_fraction"] = float(1 - f1 / f0) if f0 > 0 else 0.0
            out["dwell_indentation_change"] = float(d[idx[-1]] - d[k0])
        warnings = []
        if not on.any():
            warnings.append("the tip never touched the sample: lower 'to' below 0 (the surface)")
        if left_at is None and any(lg.name == "retract" for lg in self.legs) and on.any():
            warnings.append("the tip was still in contact at the end of the retract")
        if warnings:
            out["warnings"] = warnings
        if not np.all(np.isfinite(F)):
            raise SimulationError("the indentation force is not finite (the Volterra equation failed)")
        return out
