"""Force ramps (force spectroscopy, docs/physics.md §12): the cantilever's base moves at constant velocity
toward the sample, dwells, and returns; the force F = k_1 (z_tip - z_b) is recorded against the base
position and against time.

Two cantilever models:

* **quasi-static** (default): the tip is massless and in equilibrium, ``k_1 (z_tip - z_b) = F_ts``. Out
  of contact the tip's position is the stable root of that equation in the gap (a cubic for the Hamaker
  law); where that root disappears the tip jumps to contact (snap-in), and where the contact ends on an
  unstable equilibrium it jumps off (pull-off). The energy a jump releases is reported as lost. In
  contact the probe node is tied to the base through k_1 and carries the constant attraction F_vdW(a0).
* **dynamic** (``dynamic: true``): mode 1 keeps its mass and damping (undriven; the damping acts on the
  deflection), the tip's position and velocity are states, and contact and release are events as in
  tapping; nothing jumps.

Every phase is integrated by solve_ivp (Radau by default: the sample's rates are fast against a ramp)
with its exit as a terminal event, and four quadratures ride along: the work the base does through the
cantilever spring ``W_F = -∫F dz_b``, the dashpot dissipation ``E_dash``, the work of the attraction on
the moving surface ``W_vdw = -∫F_vdW dx_surface`` and (dynamic) the cantilever's damping
``E_cant = ∫ b (dz_1/dt) (dz_tip/dt) dt``. The stored energy U (cantilever spring, its kinetic energy,
the sample's springs, the van der Waals potential of the gap) is computed from the state, so the balance
``W_F = E_dash + W_vdw + E_cant + jump losses + ΔU`` is a check of the integration, not an identity.
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..errors import SimulationError, SpringnetError
from ..network.elements import E_SYM
from ..network.static import LAWS, NUMERIC, hertz, reduced_modulus, repulsion, repulsion_energy
from ..network.graph import GROUND, Element, Network
from ..solver.budget import Budget, WorkLimitExceeded
from ..solver.events import CHATTER_LIMIT           # consecutive phases that end at once: the tapping engine's
from ..solver.scipy_path import Guarded, StopIntegration

MAX_SWITCHES = 1000          # contact and release events of one ramp
MAX_SEGMENTS = 10 * MAX_SWITCHES   # stretches integrated or crossed in closed form, of one ramp
NQ = 4                       # quadratures: W_F, E_dash, W_vdw, E_cant
EDGE_STEPS = 3               # García: steps next to a contact's ends integrated adaptively (posthoc_dash)
STIFF_DYNAMIC = 1e3          # dynamic ramps: Radau when the sample's fastest rate x mode 1's period is above
GAMMA_FLOOR = 1e-12          # quasi-static Gotsmann damping: at least this x k_1 x the approach time (StaticSample)
NEAR_SPANS = 10              # the tolerances' length: the span, at most this x the interaction's length (RampRun)
BALANCE_TOL = 1e-6           # the energy balance must hold to this x its largest term (RampRun.run)
RTOL_FLOOR = 1e-13           # ... tightening solver.rtol down to this at most
BALANCE_ATTEMPTS = 3         # ... in at most this many integrations
ROUNDOFF = 8 * np.finfo(float).eps    # a residual below this x the largest energy involved is round-off
BALANCE_TERMS = ("hysteresis_energy", "dashpot_dissipation", "vdw_work", "cantilever_damping", "jump_losses",
                 "stored_energy_change")
FAR_ENTRY = 1.5              # out of range from this x g_far on, back in at g_far, out again at 2 g_far (a terminal event)
RAMP_ADVICE = ("make the ramp cheaper (a higher velocity, fewer points, a shorter span near the surface; "
               "dynamic: false)")


# ---------------------------------------------------------------------------- the base's motion
@dataclass
class Leg:
    name: str          # approach, dwell, retract
    t0: float
    t1: float
    z0: float
    velocity: float    # dz_b/dt on this leg

    def base(self, t):
        return self.z0 + self.velocity * (t - self.t0)


def schedule(z_from, z_to, velocity, dwell, back):
    """The legs of a ramp: approach from ``z_from`` to ``z_to`` at ``velocity``, dwell, and retract."""
    T = abs(z_from - z_to) / velocity
    legs = [Leg("approach", 0.0, T, z_from, -velocity)]
    t = T
    if dwell > 0:
        legs.append(Leg("dwell", t, t + dwell, z_to, 0.0))
        t += dwell
    if back:
        legs.append(Leg("retract", t, t + T, z_to, velocity))
    return legs


# ---------------------------------------------------------------------------- the tip out of contact
def far_root(D, c):
    """The largest root u of u^3 - D u^2 + c = 0 (u = g + a0, D = z_b - x_surface + a0, c = HR/(6 k_1)):
    the stable tip equilibrium out of contact; NaN where it does not exist (below the fold)."""
    s = far_deflection(D, c)
    return D - s if np.isfinite(s) else math.nan


def far_deflection(D, c):
    """s = D - u >= 0, the lever's deflection toward the surface at the stable equilibrium out of contact
    (u = far_root): the root of s (D - s)^2 = c on 0 < s < D/3, computed as itself, so that the force -k_1 s
    keeps its digits however far the tip is (D - u cancels them all beyond D ~ (c/eps)^(1/3), a few um for
    the default tip); NaN below the fold, 27 c > 4 D^3 (the cubic's discriminant, 27 c^2 - 4 c D^3, in a
    form without cancellation)."""
    if c == 0.0:
        return 0.0
    if D <= 0 or 27.0 * c > 4.0 * D ** 3:
        return math.nan
    if c <= 1e-3 * D ** 3:
        s = c / (D * D)                     # far: Newton from below converges monotonically (concave)
    else:
        p = -D * D / 3.0
        q = c - 2.0 * D ** 3 / 27.0
        r = 2.0 * math.sqrt(-p / 3.0)
        arg = max(-1.0, min(1.0, 3.0 * q / (p * r)))
        s = D - (r * math.cos(math.acos(arg) / 3.0) + D / 3.0)
    for _ in range(50):                     # polish on h(s) = s (D - s)^2 - c
        h = s * (D - s) ** 2 - c
        dh = (D - s) * (D - 3.0 * s)
        if dh <= 0:
            break
        step = h / dh
        s -= step
        if abs(step) <= 1e-16 * s:
            break
    return s


def end_of_branch(c, a0):
    """The D at which the far branch ends: the fold ``1.5 (2c)^(1/3)`` (snap-in) when the fold lies above
    the surface, else where the branch reaches the surface (``a0 + c/a0^2``: the tip meets it smoothly)."""
    if c == 0.0:
        return a0
    u_fold = (2.0 * c) ** (1.0 / 3.0)
    return 1.5 * u_fold if u_fold >= a0 else a0 + c / a0 ** 2


class Lever:
    """The tip's interaction and the cantilever's spring (and mass, damping when dynamic)."""

    def __init__(self, cantilever, tip):
        self.k1 = cantilever.k
        self.HR6 = tip.HR6
        self.a0 = tip.a0
        self.c = self.HR6 / self.k1
        self.D_end = end_of_branch(self.c, self.a0)
        w = cantilever.omega
        self.m = self.k1 / w ** 2
        self.b = self.m * w / cantilever.Q[0]
        self.adhesion = self.HR6 / self.a0 ** 2

    def vdw(self, g):
        return -self.HR6 / (g + self.a0) ** 2 if g > 0 else -self.adhesion

    def vdw_energy(self, g):
        return -self.HR6 / (g + self.a0) if g > 0 else -self.HR6 / self.a0

    def free_deflection(self, D):
        """The massless tip's deflection toward the surface out of contact (far_deflection), at the end of the
        branch below it (where only an integrator's trial stage goes, before the event)."""
        D = max(D, self.D_end)
        s = far_deflection(D, self.c)
        if not np.isfinite(s):          # round-off at the fold itself
            s = D - (2.0 * self.c) ** (1.0 / 3.0)
        return s

    def free_gap(self, D):
        """Gap of the massless tip out of contact; below the end of the branch the gap at its end."""
        return max(D, self.D_end) - self.free_deflection(D) - self.a0

    def free_force(self, D):
        """F = k_1 (z_tip - z_b) of the massless tip out of contact, -k_1 s (no difference of positions); below
        the end of the branch the tip held at its end: -k_1 (s_end + D - D_end)."""
        return -self.k1 * (self.free_deflection(D) + min(D - self.D_end, 0.0))

    def free_energy(self, D):
        """The massless tip's energy out of contact: its lever spring and the attraction's potential."""
        s = self.free_deflection(D)
        return 0.5 * self.k1 * s * s + self.vdw_energy(self.free_gap(D))

    def far_gap(self, pos_tol, energy_tol, damping_tol=None, gamma0=0.0, z0=1.0):
        """The gap beyond which the interaction is out of range for the dynamic lever (RampRun._far): the
        attraction's potential HR/(6 (g + a0)) below ``energy_tol``, its static deflection HR/(6 k_1 (g + a0)^2)
        below ``pos_tol`` and Gotsmann's damping gamma0 exp(-(g + a0)/z0) below ``damping_tol``."""
        u = max(self.HR6 / energy_tol, math.sqrt(self.c / pos_tol))
        if gamma0 > 0 and damping_tol:
            u = max(u, z0 * math.log(max(gamma0 / damping_tol, 1.0)))
        return u - self.a0


# ---------------------------------------------------------------------------- phases
class Phase:
    """One phase of a ramp. ``n`` ODE states (then the NQ quadratures); ``rates(t, y, leg)`` returns
    (dy, dict of observables used by the quadratures); ``observe`` all observables; ``exit`` falls
    through 0 when the phase ends."""
    name = "free"
    in_contact = False
    n = 0

    def exit(self, t, y, leg):  # pragma: no cover - abstract
        raise NotImplementedError

    def posthoc_dash(self, sol, leg):
        """Dissipation of an integrated stretch computed after it (0: the quadrature state has it)."""
        return 0.0




class _NetworkFns:
    """Fast evaluations of a network phase at (y, w), its algebraic nodes solved once per call:
    the state rates, the surface, its rate (through the states, ``rate``, and through the inputs,
    ``sens`` = d x_surface / d w), the original elements' reaction on the probe, the dashpot power;
    and the positions of every node."""

    def __init__(self, phase, extra_k=None):
        from ..afm.scene import _surface_rate
        from ..equations.codegen import _lambdify
        sysm = phase.system
        self.phase = phase
        self.n = phase.n
        self.m = len(sysm.inputs)
        probe = sysm.network.probe
        pos = sysm.positions[probe]
        powers = sum((v for k, v in sysm.outputs.items() if k.startswith("power_")), sp.Integer(0))
        reaction = sysm.outputs["reaction"]
        if extra_k is not None:                  # the cantilever's spring is no element of the sample
            reaction = reaction + extra_k * pos
        sens = []
        for w in sysm.inputs:
            d = sp.diff(pos, w)
            if sysm.implicit:
                G = sp.Matrix(sysm.residual)
                dz = -G.jacobian(sysm.z).LUsolve(sp.diff(G, w))
                d += sum((sp.diff(pos, z) * dzi for z, dzi in zip(sysm.z, dz)), sp.Integer(0))
            sens.append(d)
        exprs = list(sysm.rhs) + [pos, _surface_rate(sysm), reaction, powers] + sens
        self.f = _lambdify(phase._args, exprs)
        self.pos = phase._pos

    def _args(self, y, w):
        """The phase's arguments (y, z, w), its algebraic nodes solved by the phase (CompiledPhase.solve_z)."""
        return self.phase._full_args(y, w)

    def __call__(self, y, w):
        """(state rates, x_surface, its rate through the states, R_c, dashpot power, [d x_surface/d w])."""
        out = self.f(*self._args(y, w))
        n = self.n
        dy = np.array([float(v) for v in out[:n]]) if n else np.zeros(0)
        return dy, float(out[n]), float(out[n + 1]), float(out[n + 2]), float(out[n + 3]), out[n + 4:]

    def positions(self, y, w):
        return np.array([float(v) for v in self.pos(*self._args(y, w))])


def _element_energy(el):
    """U(e) = ∫_0^e f0 de of one element (its elastic energy; 0 for rate elements)."""
    f0 = el.f0
    if f0 == 0:
        return lambda e: 0.0
    if el.type == "spring":
        k = float(el.values["k"])
        return lambda e: 0.5 * k * e * e
    fn = sp.lambdify([E_SYM], f0, modules="numpy")

    def energy(e):
        if e == 0:
            return 0.0
        from scipy import integrate as _integrate      # (on use: scipy.integrate is a slow import)
        val, _ = _integrate.quad(lambda s: float(fn(s)), 0.0, e, epsabs=0.0, epsrel=1e-12, limit=200)
        return val
    return energy


class NetworkSample:
    """A network sample: its free phase (probe loaded by F = 0), the quasi-static contact phase (the
    network plus the cantilever's spring to the base, probe loaded by k_1 z_b - HR/(6 a0^2)) and the
    dynamic contact phase (the probe held at the tip)."""

    def __init__(self, model, tip: Lever):
        from ..equations.codegen import compile_phase
        from ..equations.derive import derive
        net = model.network
        self.net = net
        self.free = model.phase("free")
        self.free_fns = _NetworkFns(self.free)
        labels = {el.label for el in net.elements}
        label = "cantilever_k1"
        while label in labels:
            label += "_"
        from ..network.elements import Spring
        spring = Element(index=len(net.elements) + 1, label=label, kind=Spring({}), a=net.probe, b=GROUND,
                         values={"k": tip.k1}, refs={"k": None}, line=None, file=None,
                         f0=sp.Float(tip.k1) * E_SYM, f1=sp.Integer(0))
        loaded = Network(name=net.name, probe=net.probe, elements=list(net.elements) + [spring], file=net.file,
                         parameters=dict(net.parameters))
        self.loaded = compile_phase(derive(loaded, "free"))
        self.loaded_fns = _NetworkFns(self.loaded, extra_k=tip.k1)
        self.held = model.phase("held")
        self.held_fns = _NetworkFns(self.held)
        self.nodes = list(net.nodes)
        self.energies = [(net.nodes.index(el.a) if el.a != GROUND else None,
                          net.nodes.index(el.b) if el.b != GROUND else None, _element_energy(el))
                         for el in net.elements]

    def energy(self, x):
        """Elastic energy of the sample's elements at node positions ``x`` (order: network.nodes)."""
        total = 0.0
        for ia, ib, fn in self.energies:
            e = (x[ia] if ia is not None else 0.0) - (x[ib] if ib is not None else 0.0)
            total += fn(e)
        return total


class StaticSample:
    """A static sample law (dmt_garcia, dmt_gotsmann): surface fixed at 0, g = z_tip."""

    def __init__(self, model):
        spec = model.spec
        self.law = LAWS[spec.tip_force]
        self.p = v = self.law.values(spec.parameters)
        self.Es = float(reduced_modulus(v))
        self.R = v["R"]
        self.eta = v.get("eta", 0.0)
        self.gamma0 = v.get("gamma0", 0.0)
        self.z0 = v.get("z0", 1.0)
        self.hertz = hertz(v, self.Es)
        # quasi-static Gotsmann damping: gamma(g) dz/dt = F(z, t) relaxes at k_1/gamma, 1e24/s far from the
        # surface; the damping is taken as at least gamma_floor (RampRun: 1e-12 k_1 times the approach time),
        # so the tip lags its equilibrium by at most 1e-12 of that time's worth of motion
        self.gamma_floor = 0.0

    def repulsion(self, delta):
        return repulsion(self.hertz, delta) if delta > 0 else 0.0

    def repulsion_energy(self, delta):
        return repulsion_energy(self.hertz, delta) if delta > 0 else 0.0

    def gotsmann(self, g, a0):
        """Gotsmann's damping coefficient gamma0 exp(-(g + a0)/z0) (kg/s)."""
        return self.law.damping(self.p, g, a0, 0.0)

    def force(self, g, v, a0, contact):
        """The law's (F_rep, F_diss), numerically."""
        return self.law.force(self.p, g, v, a0, contact, self.Es, NUMERIC)


# --- quasi-static phases, network sample
class QSNetworkFree(Phase):
    name = "free"

    def __init__(self, sample: NetworkSample, tip: Lever):
        self.s, self.tip = sample, tip
        self.n = sample.free.n
        self.zero = np.zeros(1)

    def rates(self, t, y, leg):
        zb = leg.base(t)
        dy, xs, xs_rate, _, p_dash, _ = self.s.free_fns(y, self.zero)
        D = self.tip.a0 + zb - xs
        g = self.tip.free_gap(D)
        F = self.tip.free_force(D)
        return dy, {"F": F, "p_dash": p_dash, "w_vdw": -self.tip.vdw(g) * xs_rate, "e_cant": 0.0}

    def at_rest(self, t, y, leg):
        """Whether the sample is at rest (every state rate exactly 0): out of contact nothing acts on it, so it
        stays so, and the massless tip follows the base in closed form (RampRun._closed_form)."""
        return not self.n or not np.any(self.s.free_fns(y, self.zero)[0])

    def surface(self, y):
        return self.s.free_fns(y, self.zero)[1]

    def exit(self, t, y, leg):
        xs = self.s.free_fns(y, self.zero)[1]
        return (self.tip.a0 + leg.base(t) - xs) - self.tip.D_end

    def observe(self, t, y, leg):
        zb = leg.base(t)
        xs = self.s.free_fns(y, self.zero)[1]
        D = self.tip.a0 + zb - xs
        g = self.tip.free_gap(D)
        return {"base": zb, "tip": xs + g, "surface": xs, "gap": g, "force": self.tip.free_force(D),
                "reaction": 0.0, "F_vdw": self.tip.vdw(g), "indentation": -xs}

    def positions(self, t, y, leg):
        return self.s.free_fns.positions(y, self.zero)

    def state(self, x):
        return self.s.free.state_from_positions(x)

    def energy(self, t, y, leg):
        xs = self.s.free_fns(y, self.zero)[1]
        return self.tip.free_energy(self.tip.a0 + leg.base(t) - xs) + self.s.energy(self.positions(t, y, leg))


class QSNetworkContact(Phase):
    name = "contact"
    in_contact = True

    def __init__(self, sample: NetworkSample, tip: Lever):
        self.s, self.tip = sample, tip
        self.n = sample.loaded.n

    def _w(self, t, leg):
        return np.array([self.tip.k1 * leg.base(t) - self.tip.adhesion])

    def rates(self, t, y, leg):
        w = self._w(t, leg)
        dy, xs, xs_rate, _, p_dash, sens = self.s.loaded_fns(y, w)
        xs_rate += float(sens[0]) * self.tip.k1 * leg.velocity      # the load k_1 z_b moves the surface too
        F = self.tip.k1 * (xs - leg.base(t))
        return dy, {"F": F, "p_dash": p_dash, "w_vdw": self.tip.adhesion * xs_rate, "e_cant": 0.0}

    def exit(self, t, y, leg):
        return self.s.loaded_fns(y, self._w(t, leg))[3]        # R_c falls through 0: release

    def observe(self, t, y, leg):
        zb = leg.base(t)
        _, xs, _, R, _, _ = self.s.loaded_fns(y, self._w(t, leg))
        return {"base": zb, "tip": xs, "surface": xs, "gap": 0.0, "force": self.tip.k1 * (xs - zb),
                "reaction": R, "F_vdw": -self.tip.adhesion, "indentation": -xs}

    def positions(self, t, y, leg):
        return self.s.loaded_fns.positions(y, self._w(t, leg))

    def state(self, x):
        return self.s.loaded.state_from_positions(x)

    def energy(self, t, y, leg):
        o = self.observe(t, y, leg)
        return (0.5 * self.tip.k1 * (o["tip"] - o["base"]) ** 2 + self.tip.vdw_energy(0.0)
                + self.s.energy(self.positions(t, y, leg)))


# --- quasi-static phases, static sample
class QSStaticFree(Phase):
    """Out of contact over a static law: the tip algebraic (no damping there), or, with Gotsmann's
    damping gamma(g) > 0, one state z_tip: gamma(g) dz/dt = F_vdW(g) - k_1 (z - z_b)."""
    name = "free"

    def __init__(self, sample: StaticSample, tip: Lever):
        self.s, self.tip = sample, tip
        self.n = 1 if sample.gamma0 > 0 else 0

    def _z(self, t, y, leg):
        if self.n:
            return float(y[0])
        return self.tip.free_gap(self.tip.a0 + leg.base(t))

    def _force(self, t, y, leg):
        zb = leg.base(t)
        if not self.n:
            return self.tip.free_force(self.tip.a0 + zb)
        return self.tip.k1 * (float(y[0]) - zb)

    def rates(self, t, y, leg):
        z = self._z(t, y, leg)
        F = self._force(t, y, leg)
        if not self.n:
            return np.zeros(0), {"F": F, "p_dash": 0.0, "w_vdw": 0.0, "e_cant": 0.0}
        gam = max(self.s.gotsmann(z, self.tip.a0), self.s.gamma_floor)    # (the floor's work counted too)
        zd = (self.tip.vdw(z) - F) / gam
        return np.array([zd]), {"F": F, "p_dash": gam * zd * zd, "w_vdw": 0.0, "e_cant": 0.0}

    def at_rest(self, t, y, leg):
        """No state (no damping out of contact): the massless tip follows the base in closed form."""
        return not self.n

    def surface(self, y):
        return 0.0

    def gap(self, t, y, leg):
        return self._z(t, y, leg)

    def exit(self, t, y, leg):
        if self.n:
            return float(y[0])                         # the gap falls through 0
        return (self.tip.a0 + leg.base(t)) - self.tip.D_end

    def observe(self, t, y, leg):
        zb = leg.base(t)
        z = self._z(t, y, leg)
        return {"base": zb, "tip": z, "surface": 0.0, "gap": z, "force": self._force(t, y, leg), "reaction": 0.0,
                "F_vdw": self.tip.vdw(z), "indentation": max(-z, 0.0)}

    def positions(self, t, y, leg):
        return np.array([self._z(t, y, leg)])

    def state(self, x):
        return np.array([x[0]]) if self.n else np.zeros(0)

    def energy(self, t, y, leg):
        if not self.n:
            return self.tip.free_energy(self.tip.a0 + leg.base(t))
        z = self._z(t, y, leg)
        return 0.5 * self.tip.k1 * (z - leg.base(t)) ** 2 + self.tip.vdw_energy(z)


class QSStaticContact(Phase):
    """In contact with a static law: F_ts = -HR/(6 a0^2) + (4/3) E* sqrt(R) delta^(3/2) + F_diss.
    García (eta > 0): the state w = delta^(3/2), in which the viscous force is (2/3) eta sqrt(R) dw/dt
    (regular where delta -> 0); Gotsmann (gamma0 > 0): the state z_tip; no damping: delta algebraic."""
    name = "contact"
    in_contact = True

    def __init__(self, sample: StaticSample, tip: Lever):
        self.s, self.tip = sample, tip
        self.kind = "garcia" if sample.eta > 0 else ("gotsmann" if sample.gamma0 > 0 else "elastic")
        self.n = 0 if self.kind == "elastic" else 1
        self.visc = 2.0 / 3.0 * sample.eta * math.sqrt(sample.R)

    def _delta(self, t, y, leg):
        if self.kind == "garcia":
            return max(float(y[0]), 0.0) ** (2.0 / 3.0)
        if self.kind == "gotsmann":
            return max(-float(y[0]), 0.0)
        # elastic: k_1 (-delta - z_b) + HR/(6 a0^2) = (4/3) E* sqrt(R) delta^(3/2), decreasing in delta
        lhs0 = -self.tip.k1 * leg.base(t) + self.tip.adhesion
        if lhs0 <= 0:
            return 0.0
        f = lambda d: lhs0 - self.tip.k1 * d - self.s.repulsion(d)
        hi = lhs0 / self.tip.k1
        return float(_brentq(f, 0.0, hi))

    def _z(self, t, y, leg):
        if self.kind == "gotsmann":
            return float(y[0])
        return -self._delta(t, y, leg)

    def rates(self, t, y, leg):
        zb = leg.base(t)
        z = self._z(t, y, leg)
        F = self.tip.k1 * (z - zb)
        delta = max(-z, 0.0)
        cons = -self.tip.adhesion + self.s.repulsion(delta)
        if self.kind == "elastic":
            return np.zeros(0), {"F": F, "p_dash": 0.0, "w_vdw": 0.0, "e_cant": 0.0}
        if self.kind == "garcia":
            wd = (F - cons) / self.visc
            p = 0.0                 # E_dash: by posthoc_dash (its integrand is singular where delta -> 0)
            return np.array([wd]), {"F": F, "p_dash": p, "w_vdw": 0.0, "e_cant": 0.0}
        gam = max(self.s.gotsmann(z, self.tip.a0), self.s.gamma_floor)
        zd = (cons - F) / gam
        return np.array([zd]), {"F": F, "p_dash": gam * zd * zd, "w_vdw": 0.0, "e_cant": 0.0}

    def posthoc_dash(self, sol, leg):
        """García's E_dash over an integrated stretch: (4/9) eta sqrt(R) w'^2 w^(-1/3) (w = delta^(3/2)), whose
        t^(-1/3) singularity where the contact starts or ends defeats an integrator's error estimate,
        integrated step by step on the dense output by adaptive Gauss-Kronrod quadrature (QAGS), w' from
        the state."""
        if self.kind != "garcia":
            return 0.0
        c = (4.0 / 9.0) * self.s.eta * math.sqrt(self.s.R)
        k1, adh, hz, visc = self.tip.k1, self.tip.adhesion, self.s.hertz, self.visc

        def power(s):
            w = np.maximum(np.asarray(sol.sol(s), dtype=float).reshape(len(sol.y), -1)[0], 0.0)
            with np.errstate(divide="ignore", invalid="ignore"):
                wd = (k1 * (-w ** (2.0 / 3.0) - leg.base(np.asarray(s))) + adh - hz * w) / visc
                out = np.where(w > 0, c * wd * wd * w ** (-1.0 / 3.0), 0.0)
            return out
        ts = np.asarray(sol.t, dtype=float)
        nsteps = ts.size - 1
        edge = [i for i in range(nsteps) if i < EDGE_STEPS or i >= nsteps - EDGE_STEPS]
        inner = np.array([i for i in range(nsteps) if i not in edge], dtype=int)
        total = 0.0
        from scipy import integrate as _integrate
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", _integrate.IntegrationWarning)   # the kink where w reaches 0
            for i in edge:
                if ts[i + 1] > ts[i]:
                    total += _integrate.quad(lambda s: float(power(s)[0]), ts[i], ts[i + 1], epsabs=0.0,
                                             epsrel=1e-10, limit=200)[0]
        if inner.size:          # smooth there: Gauss-Legendre, all steps at once
            x, wts = np.polynomial.legendre.leggauss(16)
            a, h = ts[inner], ts[inner + 1] - ts[inner]
            nodes = (a[:, None] + 0.5 * h[:, None] * (x[None, :] + 1)).ravel()
            vals = power(nodes).reshape(inner.size, x.size)
            total += float(np.sum(0.5 * h * (vals @ wts)))
        return total

    def exit(self, t, y, leg):
        if self.kind == "garcia":
            return float(y[0])                              # delta^(3/2) falls to 0
        if self.kind == "gotsmann":
            return -float(y[0])                             # the gap rises through 0
        return -self.tip.k1 * leg.base(t) + self.tip.adhesion   # the contact equilibrium reaches delta = 0

    def observe(self, t, y, leg):
        zb = leg.base(t)
        z = self._z(t, y, leg)
        F = self.tip.k1 * (z - zb)
        return {"base": zb, "tip": z, "surface": 0.0, "gap": z, "force": F, "reaction": F + self.tip.adhesion,
                "F_vdw": -self.tip.adhesion, "indentation": max(-z, 0.0)}

    def positions(self, t, y, leg):
        return np.array([self._z(t, y, leg)])

    def state(self, x):
        z = float(x[0])
        if self.kind == "garcia":
            return np.array([max(-z, 0.0) ** 1.5])
        if self.kind == "gotsmann":
            return np.array([z])
        return np.zeros(0)

    def energy(self, t, y, leg):
        z = self._z(t, y, leg)
        return (0.5 * self.tip.k1 * (z - leg.base(t)) ** 2 + self.tip.vdw_energy(min(z, 0.0))
                + self.s.repulsion_energy(max(-z, 0.0)))


# --- dynamic phases (mode 1 with mass and damping): states [d, d', sample...], d = z_tip - z_b the deflection
class DynamicPhase(Phase):
    """The lever's states are its deflection d = z_tip - z_b and its rate d' (z_tip = z_b + d, its velocity
    v_b + d'): the force k_1 d then keeps its digits however far the base is from the surface (z_tip - z_b
    would lose them to the positions' and the time's round-off), and so do the base's work -k_1 d v_b and
    the lever's energy exchanges (the tip's own velocity, ~v_b, would carry a kinetic energy that dwarfs
    them). Within a leg the base's velocity is constant: m d'' = -k_1 d - b d' + F_ts; where it changes (a
    new leg) the tip's velocity is continuous and d' jumps (RampRun._integrate)."""

    def __init__(self, sample, tip: Lever, name):
        self.s, self.tip = sample, tip
        self.name = name
        self.in_contact = name == "contact"
        self.network = isinstance(sample, NetworkSample)
        self.zero = np.zeros(1)
        if self.network:
            self.ph = sample.held if self.in_contact else sample.free
            self.fns = sample.held_fns if self.in_contact else sample.free_fns
            self.n = 2 + self.ph.n
        else:
            self.n = 2

    def sample_at_rest(self, y):
        """Out of contact: whether the sample's states stand still (every rate exactly 0)."""
        return not self.network or not self.ph.n or not np.any(self.fns(np.asarray(y[2:], dtype=float), self.zero)[0])

    def surface(self, y):
        return self.fns(np.asarray(y[2:], dtype=float), self.zero)[1] if self.network else 0.0

    @staticmethod
    def tip_of(t, y, leg):
        """(z_tip, its velocity) from the deflection states."""
        return leg.base(t) + float(y[0]), leg.velocity + float(y[1])

    def _sample(self, t, y, leg):
        """(F_ts, surface, its rate, dashpot power, R_c, gap, F_vdW, network rates)."""
        z, v = self.tip_of(t, y, leg)
        tip = self.tip
        if self.network:
            ys = y[2:]
            if self.in_contact:
                dy, _, _, R, p, _ = self.fns(ys, np.array([z, v]))
                return R - tip.adhesion, z, v, p, R, 0.0, -tip.adhesion, dy
            dy, xs, xs_rate, _, p, _ = self.fns(ys, self.zero)
            g = z - xs
            Fv = tip.vdw(g) if g > 0 else -tip.HR6 / tip.a0 ** 2
            return Fv, xs, xs_rate, p, 0.0, g, Fv, dy
        g = z
        rep, diss = self.s.force(g, v, tip.a0, self.in_contact)
        if self.in_contact:
            R = rep + diss
            return R - tip.adhesion, 0.0, 0.0, -diss * v, R, g, -tip.adhesion, np.zeros(0)
        Fv = -tip.HR6 / (max(g, 0.0) + tip.a0) ** 2
        return Fv + diss, 0.0, 0.0, -diss * v, 0.0, g, Fv, np.zeros(0)

    def rates(self, t, y, leg):
        d, dd = float(y[0]), float(y[1])
        Fts, xs, xs_rate, p, R, g, Fv, dy = self._sample(t, y, leg)
        F = self.tip.k1 * d
        acc = (-F - self.tip.b * dd + Fts) / self.tip.m
        out = np.concatenate([[dd, acc], dy])
        return out, {"F": F, "p_dash": p, "w_vdw": -Fv * xs_rate,
                     "e_cant": self.tip.b * dd * (leg.velocity + dd)}

    def exit(self, t, y, leg):
        Fts, xs, _, _, R, g, _, _ = self._sample(t, y, leg)
        if self.in_contact:
            return R if self.network else -g        # release: R_c (network) or the gap (static) through 0
        return g

    def gap(self, t, y, leg):
        return self.tip_of(t, y, leg)[0] - self.surface(y)

    def observe(self, t, y, leg):
        zb = leg.base(t)
        Fts, xs, _, _, R, g, Fv, _ = self._sample(t, y, leg)
        ind = -xs if self.network else max(-g, 0.0)
        return {"base": zb, "tip": zb + float(y[0]), "surface": xs, "gap": g, "force": self.tip.k1 * float(y[0]),
                "reaction": R, "F_vdw": Fv, "indentation": ind, "tip_sample_force": Fts}

    def positions(self, t, y, leg):
        """[z_tip, its velocity, the nodes' positions]."""
        tipx = np.array(self.tip_of(t, y, leg))
        if not self.network:
            return tipx
        w = tipx if self.in_contact else self.zero
        return np.concatenate([tipx, self.fns.positions(y[2:], w)])

    def state(self, x, t=None, leg=None):
        """The states from :meth:`positions` at ``t`` on ``leg``."""
        lever = np.array([x[0] - leg.base(t), x[1] - leg.velocity], dtype=float)
        if not self.network:
            return lever
        return np.concatenate([lever, self.ph.state_from_positions(x[2:])])

    def energy(self, t, y, leg):
        d = float(y[0])
        v = self.tip_of(t, y, leg)[1]
        Fts, xs, _, _, R, g, Fv, _ = self._sample(t, y, leg)
        U = 0.5 * self.tip.k1 * d * d + 0.5 * self.tip.m * v * v
        U += self.tip.vdw_energy(g if not self.in_contact else min(g, 0.0))
        if self.network:
            U += self.s.energy(self.positions(t, y, leg)[2:])
        else:
            U += self.s.repulsion_energy(max(-g, 0.0))
        return U


class _Constant:
    """The dense output of a stretch where the states stand still: the same state at every time."""

    def __init__(self, y):
        self.y = np.array(y, dtype=float)

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        return self.y.copy() if t.ndim == 0 else np.repeat(self.y[:, None], t.size, axis=1)


class _Follows:
    """The dense output of a damped quasi-static tip out of the damping's range: at its equilibrium, the gap
    free_gap(a0 + z_b) (a static sample: the surface at 0)."""

    def __init__(self, leg, lever):
        self.leg, self.lever = leg, lever

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        g = np.array([self.lever.free_gap(self.lever.a0 + float(self.leg.base(s))) for s in np.ravel(t)])
        return g.reshape(1) if t.ndim == 0 else g.reshape(1, -1)


class _Slice:
    """The first ``n`` components of a dense output (a sample's states without its quadrature)."""

    def __init__(self, dense, n):
        self.dense, self.n = dense, n

    def __call__(self, t):
        return np.asarray(self.dense(t))[:self.n]


class _LeverMotion:
    """The free damped lever, m d'' + b d' + k d = 0 from (d0, d0'): (d, d') after tau, from the eigenvalues
    lambda = -b/(2m) +- sqrt((b/2m)^2 - k/m) (complex below critical damping), by the matrix exponential
    where they nearly coincide."""

    def __init__(self, m, b, k, d0, dd0):
        self.x0 = np.array([d0, dd0], dtype=float)
        w = math.sqrt(k / m)
        root = np.sqrt(complex((b / (2 * m)) ** 2 - k / m))
        self.lam = (-b / (2 * m) + root, -b / (2 * m) - root)
        self.A = np.array([[0.0, 1.0], [-k / m, -b / m]])
        self.exact = abs(2 * root) < 1e-3 * w

    def __call__(self, tau):
        tau = np.asarray(tau, dtype=float)
        d0, dd0 = self.x0
        if self.exact:
            from scipy.linalg import expm
            out = np.array([expm(self.A * s) @ self.x0 for s in np.ravel(tau)]).T
            return out.reshape((2,) + tau.shape)
        l1, l2 = self.lam
        e1, e2 = np.exp(l1 * tau), np.exp(l2 * tau)
        a1, a2 = (l2 * d0 - dd0) / (l2 - l1), (l1 * d0 - dd0) / (l2 - l1)
        return np.array([(a1 * e1 - a2 * e2).real, (a1 * l1 * e1 - a2 * l2 * e2).real])


class _FarDense:
    """The dense output of a dynamic lever out of range: its deflection d and d' (its free motion from ``t0``)
    and the sample's states."""

    def __init__(self, t0, leg, motion, sample):
        self.t0, self.leg, self.motion, self.sample = t0, leg, motion, sample

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        lever = np.asarray(self.motion(t - self.t0))
        rest = np.asarray(self.sample(t), dtype=float)
        if t.ndim == 0:
            return np.concatenate([lever.reshape(-1), rest.reshape(-1)])
        return np.vstack([lever.reshape(2, -1), rest.reshape(-1, t.size)])


def _brentq(f, a, b):
    from scipy.optimize import brentq
    if f(b) >= 0:
        return b
    return brentq(f, a, b, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=200)


# ---------------------------------------------------------------------------- the run
class RampRun:
    """One force ramp over a model (docs/physics.md §12)."""

    def __init__(self, model, cantilever, tip, legs, dynamic=False, solver=None, points=2001, error_control=True):
        self.model = model
        self.error_control = bool(error_control)   # tighten rtol until the energy balance holds (run)
        self.cant = cantilever
        self.tipdata = tip
        self.tip = Lever(cantilever, tip)
        self.legs = legs
        self.dynamic = bool(dynamic)
        self.solver = dict(solver or {})
        self.points = int(points)
        self.max_evaluations = int(self.solver.get("max_evaluations") or 20_000_000)
        t0 = time.perf_counter()
        if model.network is not None:
            self.sample = NetworkSample(model, self.tip)
        else:
            self.sample = StaticSample(model)
            self.sample.gamma_floor = GAMMA_FLOOR * self.tip.k1 * legs[0].t1
        if self.dynamic:
            self.phases = {"free": DynamicPhase(self.sample, self.tip, "free"),
                           "contact": DynamicPhase(self.sample, self.tip, "contact")}
        elif model.network is not None:
            self.phases = {"free": QSNetworkFree(self.sample, self.tip), "contact": QSNetworkContact(self.sample, self.tip)}
        else:
            self.phases = {"free": QSStaticFree(self.sample, self.tip), "contact": QSStaticContact(self.sample, self.tip)}
        self.compile_time = time.perf_counter() - t0
        # quasi-static: the sample's rates are fast against a ramp (Radau); dynamic: the cantilever rings
        # (DOP853), unless the sample's rates are fast against its period too
        self.notes = []         # warnings of every run: what was chosen in place of what could not be done
        self.stiffness = self._stiffness()
        self.method = self.solver.get("method") or ("DOP853" if self.dynamic and self.stiffness <= STIFF_DYNAMIC
                                                    else "Radau")
        # the tolerances' length (positions to rtol x 1e-3 of it, energies to rtol x 1e-3 k_1 x its square): the
        # span, but at most NEAR_SPANS x the length over which the tip interacts (the depth below the surface,
        # the snap-in distance, the pull-off deflection), so that a long approach from afar (a 1 m ramp) does
        # not loosen what happens at the surface
        span = max(abs(legs[0].z0 - legs[0].base(legs[0].t1)), 1e-9)
        near = abs(legs[0].base(legs[0].t1)) + (self.tip.D_end - self.tip.a0) + self.tip.adhesion / self.tip.k1
        self.span = min(span, NEAR_SPANS * near)
        self.rtol = float(self.solver.get("rtol", 1e-8))

    def _stiffness(self):
        """Fastest rate of the sample (linearised at rest, free and held) times mode 1's period; a phase
        without rates at rest (Model.rest_rates) is left out, said in ``self.notes`` when it chooses the method."""
        if self.model.network is None:
            return 0.0
        rates, problems = self.model.rest_rates(("free", "held"))
        if self.dynamic and not self.solver.get("method"):
            self.notes += [f"{p}: the rates that choose the integrator leave that phase out" for p in problems]
        return max(rates, default=0.0) / self.cant.f0

    # -- tolerances
    def _atol(self, phase):
        rtol = self.rtol
        if "atol" in self.solver:
            return float(self.solver["atol"])
        pos = 1e-3 * self.span
        scales = []
        if self.dynamic:
            scales += [pos, pos * self.cant.omega]
            nnet = phase.n - 2
        else:
            nnet = phase.n
        if isinstance(self.sample, StaticSample) and not self.dynamic and phase.n:
            scales = [pos ** 1.5 if getattr(phase, "kind", "") == "garcia" else pos]
            nnet = 0
        scales += [pos] * nnet
        energy = 1e-3 * self.tip.k1 * self.span ** 2
        scales += [energy] * NQ
        return rtol * np.array(scales)

    # -- initial state
    def _initial(self):
        leg = self.legs[0]
        zb = leg.base(0.0)
        ph = self.phases["free"]
        if self.dynamic:
            # the tip moving with the base, at its equilibrium over the sample at rest: deflected by -s, d' = 0
            s = self.tip.free_deflection(max(self.tip.a0 + zb, self.tip.D_end))
            return "free", np.concatenate([[-s, 0.0], np.zeros(ph.n - 2)])
        if isinstance(self.sample, StaticSample) and ph.n:
            return "free", np.array([self.tip.free_gap(self.tip.a0 + zb)])
        return "free", np.zeros(ph.n)

    def run(self, budget=None):
        """The ramp, its error controlled: the energy balance must hold to BALANCE_TOL of its largest term.
        Where it does not, and solver.rtol was not given, the ramp is integrated again with rtol tightened by
        the factor missing (and 10 more; at most BALANCE_ATTEMPTS integrations, rtol >= RTOL_FLOOR, within
        the wall-time budget); a residual at round-off of the energies involved (ROUNDOFF) cannot be
        tightened. What still misses is a warning. Returns (timeseries, summary)."""
        budget = budget if budget is not None else Budget(wall_time=self.solver.get("max_wall_time"),
                                                          advice=RAMP_ADVICE)
        attempts = []
        best = None
        while True:
            try:
                ts, summary, floor = self._integrate(budget)
            except WorkLimitExceeded:
                if best is None:
                    raise
                break           # the budget ended a tightened run: the last whole one stands
            rel = summary["energy_balance_relative"]
            attempts.append({"rtol": self.rtol, "energy_balance_relative": float(rel)})
            best = (ts, summary)
            if rel <= BALANCE_TOL or not self.error_control or self.rtol <= RTOL_FLOOR \
                    or abs(summary["energy_balance_residual"]) <= floor or len(attempts) >= BALANCE_ATTEMPTS:
                break
            self.rtol = max(RTOL_FLOOR, self.rtol * max(1e-3, 0.1 * BALANCE_TOL / rel))
        ts, summary = best
        summary.setdefault("warnings", []).extend(self.notes)
        self.rtol = attempts[-1]["rtol"]
        summary["solver_stats"].update(rtol=self.rtol, attempts=attempts)
        rel = summary["energy_balance_relative"]
        if not rel <= BALANCE_TOL:
            why = ("the round-off of the energies involved" if abs(summary["energy_balance_residual"]) <= floor else
                   f"solver.rtol = {self.rtol:g}" + ("" if self.error_control else " (as given)"))
            summary.setdefault("warnings", []).append(
                f"the energy balance holds to {rel:.2g} of its largest term only (energy_balance_residual "
                f"{summary['energy_balance_residual']:.3g} J; wanted {BALANCE_TOL:g}), limited by {why}")
        return ts, summary

    def _integrate(self, budget):
        """One integration of the whole ramp at ``self.rtol``: (timeseries, summary, the residual's round-off
        floor)."""
        t_start = time.perf_counter()
        method = self.method
        rtol = self.rtol
        max_step = self.solver.get("max_step") or np.inf
        limit = self.max_evaluations
        counter = [0]
        name, y = self._initial()
        if self.phases[name].exit(0.0, y, self.legs[0]) <= 0:
            raise SpringnetError(f"the ramp starts in contact: from = {self.legs[0].z0 * 1e9:.4g} nm is at or below "
                                 f"the snap-in distance of this cantilever and tip ({(self.tip.D_end - self.tip.a0) * 1e9:.4g} nm "
                                 "above the surface at rest); start further away", key="from")
        self.g_far = self._far_gap()
        q = np.zeros(NQ)
        segments = []          # (t0, t1, phase name, leg index, dense solution or constant state)
        events = []
        switches = 0
        instant = 0
        nfev = 0
        steps_t = []
        closed = 0.0           # ramp time crossed in closed form
        t = 0.0
        U0 = self.phases[name].energy(0.0, y, self.legs[0])
        for li, leg in enumerate(self.legs):
            t = leg.t0
            if self.dynamic and li:         # the base's velocity changes, the tip's does not: d' jumps
                y = y.copy()
                y[1] += self.legs[li - 1].velocity - leg.velocity
            while t < leg.t1:
                ph = self.phases[name]
                if len(segments) > MAX_SEGMENTS:
                    raise SimulationError(f"more than {MAX_SEGMENTS} stretches in one ramp (at t = {t:.6g} s, "
                                          f"base at {leg.base(t) * 1e9:.6g} nm)")
                if switches > MAX_SWITCHES:
                    raise SimulationError(f"more than {MAX_SWITCHES} contact and release events in one ramp "
                                          f"(at t = {t:.6g} s); the tip chatters on the surface")
                budget.check(t)
                if name == "free":
                    # out of the interaction's range, or over a sample at rest: no integration of the tip
                    far = self._closed_form(t, y, q, leg, counter, limit, budget) if not self.dynamic else \
                        self._far(t, y, q, leg, counter, limit, budget)
                    if far is not None:
                        t1, y, q, dense, steps, snap = far
                        nfev = counter[0]
                        segments.append((t, t1, name, li, dense))
                        steps_t.append((steps, name, li, dense))
                        closed += t1 - t
                        if snap:
                            name, y, q, ev = self._switch(name, t1, y, q, leg, li)
                            events.append(ev)
                            switches += 1
                        t = t1
                        continue
                Y0 = np.concatenate([y, q])

                def fun(s, Y, ph=ph, leg=leg):
                    dy, r = ph.rates(s, Y[:ph.n], leg)
                    return np.concatenate([dy, [-r["F"] * leg.velocity, r["p_dash"], r["w_vdw"], r["e_cant"]]])

                def event(s, Y, ph=ph, leg=leg):
                    return ph.exit(s, Y[:ph.n], leg)
                event.terminal = True
                event.direction = -1
                evs = [event]
                if name == "free" and math.isfinite(self.g_far) and hasattr(ph, "gap"):
                    def leaves(s, Y, ph=ph, leg=leg):    # the gap rises out of the interaction's range
                        return ph.gap(s, Y[:ph.n], leg) - 2.0 * self.g_far
                    leaves.terminal = True
                    leaves.direction = 1
                    evs.append(leaves)
                rhs = Guarded(fun, counter, limit, budget)
                try:
                    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                        from scipy.integrate import solve_ivp
                        sol = solve_ivp(rhs, (t, leg.t1), Y0, method=method, rtol=rtol, atol=self._atol(ph),
                                        events=evs, dense_output=True, max_step=max_step)
                except StopIntegration:
                    raise self._evaluations_exceeded(t, name) from None
                except ValueError as err:
                    from ..solver.scipy_path import NON_FINITE, non_finite_jacobian
                    if not non_finite_jacobian(err):
                        raise
                    raise SimulationError(f"the integrator ({method}) failed in the {name} phase after t = {t:.6g} s "
                                          f"(base at {leg.base(t) * 1e9:.6g} nm): {NON_FINITE}") from None
                if not sol.success:
                    raise SimulationError(f"the integrator failed in the {name} phase at t = {sol.t[-1]:.6g} s "
                                          f"(base at {leg.base(sol.t[-1]) * 1e9:.6g} nm): {rhs.failed(sol.message)}")
                nfev = counter[0]
                t1 = float(sol.t[-1])
                segments.append((t, t1, name, li, sol.sol))
                steps_t.append((sol.t, name, li, sol.sol))
                Y1 = sol.y[:, -1]
                y, q = Y1[:ph.n].copy(), Y1[ph.n:].copy()
                q[1] += ph.posthoc_dash(sol, leg)
                if sol.status == 1 and t1 < leg.t1 and sol.t_events[0].size:      # an event: the phase ends
                    instant = instant + 1 if t1 - t <= 1e-12 * (leg.t1 - leg.t0) else 0
                    if instant > CHATTER_LIMIT:
                        raise SimulationError(f"chattering: {instant} contact/release events in a row at t = {t1:.9g} s "
                                              f"(base at {leg.base(t1) * 1e9:.6g} nm)")
                    name, y, q, ev = self._switch(name, t1, y, q, leg, li)
                    events.append(ev)
                    switches += 1
                    t = t1
                elif sol.status == 1 and t1 < leg.t1:      # out of range: the free motion in closed form next
                    t = t1
                else:
                    t = leg.t1
        last_leg = self.legs[-1]
        U1 = self.phases[name].energy(t, y, last_leg)
        ts, summary = self._result(segments, steps_t, events, q, U0, U1, nfev, time.perf_counter() - t_start, budget)
        summary["solver_stats"]["closed_form_time_s"] = closed
        terms = [summary[k] for k in BALANCE_TERMS]
        largest = max(abs(v) for v in terms)
        summary["energy_balance_relative"] = float(abs(summary["energy_balance_residual"]) / largest) if largest > 0 else 0.0
        floor = ROUNDOFF * max([abs(U0), abs(U1)] + [abs(v) for v in terms])
        return ts, summary, floor

    def _evaluations_exceeded(self, t, name):
        return SimulationError(f"the ramp needed more than {self.max_evaluations} evaluations of its equations (at "
                               f"t = {t:.6g} s, phase {name}); raise solver.max_evaluations, loosen solver.rtol, or "
                               "make the ramp cheaper (a higher velocity, a shorter span near the surface; "
                               "dynamic: false)")

    # -- out of the interaction's range
    def _closed_form(self, t, y, q, leg, counter, limit, budget):
        """Quasi-static, out of contact, over a sample at rest (its states' rates exactly 0: nothing acts on it,
        so it stays at rest): the massless tip follows the base in closed form (far_deflection), to the snap-in
        (D = a0 + z_b - x_surface falls to the branch's end: a linear equation in t) or the leg's end. The base's
        work through the lever is the change of the tip's energy (spring and attraction: nothing else moves or
        dissipates). Returns (t1, y, q, dense, steps, snap) or None."""
        ph = self.phases["free"]
        damped = isinstance(ph, QSStaticFree) and ph.n > 0     # Gotsmann: the tip a state, damped everywhere
        if damped:
            # out of the damping's range (g_far) the damped tip is at its equilibrium: the same closed form,
            # to where the gap falls to g_far (D = u + c/u^2 at u = g_far + a0), then integrated again
            if not float(y[0]) >= FAR_ENTRY * self.g_far:
                return None
            u = self.g_far + self.tip.a0
            D_stop = u + self.tip.c / u ** 2
        elif not ph.at_rest(t, y, leg):
            return None
        else:
            D_stop = self.tip.D_end
        xs = ph.surface(y)
        D0 = self.tip.a0 + leg.base(t) - xs
        t1, stop = leg.t1, False
        if leg.velocity < 0:
            t_stop = t + (D0 - D_stop) / -leg.velocity
            if t_stop < leg.t1:
                t1, stop = max(t_stop, t), True
        if damped and not t1 > t:
            return None
        q = q.copy()
        D1 = self.tip.a0 + leg.base(t1) - xs
        q[0] += self.tip.free_energy(D1) - self.tip.free_energy(D0)
        if damped:
            return t1, np.array([self.tip.free_gap(D1)]), q, _Follows(leg, self.tip), np.array([t, t1]), False
        return t1, np.array(y, dtype=float), q, _Constant(y), np.array([t, t1]), stop

    def _far_gap(self):
        """Beyond this gap the interaction is out of range (inf: no such gap is needed). The dynamic lever moves
        freely there (Lever.far_gap): the attraction's potential below the energies' tolerance and its static
        deflection below the positions' (the atol of the quadratures and of the states: rtol x 1e-3 k_1 L^2 and
        rtol x 1e-3 L), Gotsmann's damping below rtol x the lever's. A quasi-static tip damped by Gotsmann's law
        is at its equilibrium there: its lag gamma v/k_1 below the positions' tolerance and the damping's work
        beyond, v gamma(g) z0, below the energies' (the attraction needs no bound: the closed form has it)."""
        pos = self.rtol * 1e-3 * self.span
        energy = self.rtol * 1e-3 * self.tip.k1 * self.span ** 2
        s = self.sample
        gamma0 = s.gamma0 if isinstance(s, StaticSample) else 0.0
        if self.dynamic:
            return self.tip.far_gap(pos, energy, self.rtol * self.tip.b, gamma0, getattr(s, "z0", 1.0))
        if not gamma0:
            return math.inf
        v = abs(self.legs[0].velocity)       # (the attraction is exact in the closed form: only the damping)
        return s.z0 * math.log(max(gamma0 / min(energy / (v * s.z0), self.tip.k1 * pos / v), 1.0)) - self.tip.a0

    def _far(self, t, y, q, leg, counter, limit, budget):
        """The dynamic lever out of the interaction's range (the gap above ``g_far`` throughout, as a bound on
        the lever's free swing and on the surface says): the lever's free motion in closed form
        (m d'' + b d' + k_1 d = 0 for its deflection d = z_tip - z_b, the base moving at a constant velocity;
        _LeverMotion), with the base's work and the lever's damping from its end states (W_F = v_b (m dd' + b dd),
        E_cant = -d(m d'^2/2 + k_1 d^2/2) + b v_b dd); the sample, which feels no tip out of contact, on its
        own (its free phase integrated, or at rest). Until the gap could reach g_far (a linear equation in t)
        or the leg's end. Returns (t1, y, q, dense, steps, snap=False) or None."""
        ph = self.phases["free"]
        lever = self.tip
        d0, dd0 = float(y[0]), float(y[1])
        swing = math.sqrt(d0 * d0 + (dd0 / self.cant.omega) ** 2)       # |d| never exceeds it (no energy enters)
        xs = ph.surface(y)
        reach = max(xs, 0.0) + abs(xs)                                 # the surface stays below it (it relaxes)
        margin = leg.base(t) - reach - swing - self.g_far
        if margin < (FAR_ENTRY - 1.0) * self.g_far:
            return None
        t1 = leg.t1 if leg.velocity >= 0 else min(leg.t1, t + margin / -leg.velocity)
        if not t1 > t:
            return None
        motion = _LeverMotion(lever.m, lever.b, lever.k1, d0, dd0)
        q = q.copy()
        ys, steps = np.asarray(y[2:], dtype=float), np.array([t, t1])
        sample = _Constant(ys)
        if not ph.sample_at_rest(y):
            fns, n = self.sample.free_fns, ys.size

            def fun(s, Y):
                dy, _, _, _, p_dash, _ = fns(Y[:n], ph.zero)
                return np.concatenate([dy, [p_dash]])
            atol = self.rtol * np.concatenate([np.full(n, 1e-3 * self.span), [1e-3 * self.tip.k1 * self.span ** 2]])
            rhs = Guarded(fun, counter, limit, budget)
            try:
                with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                    from scipy.integrate import solve_ivp
                    sol = solve_ivp(rhs, (t, t1), np.concatenate([ys, [0.0]]),
                                    method="Radau", rtol=self.rtol, atol=atol, dense_output=True)
            except StopIntegration:
                raise self._evaluations_exceeded(t, "free") from None
            except ValueError as err:
                from ..solver.scipy_path import NON_FINITE, non_finite_jacobian
                if not non_finite_jacobian(err):
                    raise
                raise SimulationError(f"the integrator (Radau) failed for the sample out of contact after t = {t:.6g} s: "
                                      f"{NON_FINITE}") from None
            if not sol.success:
                raise SimulationError(f"the integrator failed for the sample out of contact at t = {sol.t[-1]:.6g} s: "
                                      f"{rhs.failed(sol.message)}")
            ys, steps = sol.y[:n, -1].copy(), sol.t
            q[1] += float(sol.y[n, -1])
            sample = _Slice(sol.sol, n)
        d1, dd1 = (float(x) for x in motion(t1 - t))
        m, b, k1, vb = lever.m, lever.b, lever.k1, leg.velocity
        q[0] += vb * (m * (dd1 - dd0) + b * (d1 - d0))
        q[3] += -(0.5 * m * (dd1 * dd1 - dd0 * dd0) + 0.5 * k1 * (d1 * d1 - d0 * d0)) + b * vb * (d1 - d0)
        dense = _FarDense(t, leg, motion, sample)
        return t1, np.concatenate([[d1, dd1], ys]), q, dense, steps, False

    def _refine(self, step, j, key, sign):
        """The largest ``sign`` x observable (2: force, 3: indentation) between the steps next to step j."""
        from .observables import maximum_between
        tt, name, li, dense = step
        ph, leg = self.phases[name], self.legs[li]
        a, b = float(tt[max(j - 1, 0)]), float(tt[min(j + 1, len(tt) - 1)])
        field = "force" if key == 2 else "indentation"

        def value(s):
            return sign * ph.observe(s, np.asarray(dense(s), dtype=float)[:ph.n], leg)[field]
        if not b > a:
            return value(a)
        return maximum_between(value, a, b)[0]

    def _switch(self, name, t, y, q, leg, li):
        """The next phase at an event: node positions kept (the massless tip and the sample's algebraic
        nodes move to their new equilibrium: a jump, its energy lost)."""
        old = self.phases[name]
        new_name = "contact" if name == "free" else "free"
        new = self.phases[new_name]
        before = old.observe(t, y, leg)
        U_before = old.energy(t, y, leg)
        x = old.positions(t, y, leg)
        if self.dynamic:
            y_new = new.state(x, t, leg)
        elif isinstance(self.sample, NetworkSample):
            y_new = new.state(x)
        else:
            y_new = new.state(np.array([before["tip"]]))
        after = new.observe(t, y_new, leg)
        U_after = new.energy(t, y_new, leg)
        q = q.copy()
        jump = 0.0
        if not self.dynamic:
            # the surface moves with the tip in contact, under the constant attraction: W_vdw of the jump
            w_jump = self.tip.adhesion * (after["surface"] - before["surface"]) if new_name == "contact" else 0.0
            q[2] += w_jump
            jump = U_before - U_after - w_jump
        ev = {"kind": "contact" if new_name == "contact" else "release", "t": t, "leg": leg.name,
              "base": before["base"], "tip_before": before["tip"], "tip_after": after["tip"],
              "surface_before": before["surface"], "surface_after": after["surface"],
              "force_before": before["force"], "force_after": after["force"], "jump_loss": jump}
        return new_name, y_new, q, ev

    # -- outputs
    def _result(self, segments, steps_t, events, q, U0, U1, nfev, run_time, budget):
        t_end = self.legs[-1].t1
        times = np.linspace(0.0, t_end, max(self.points, 2))
        rows = []          # (t, order, phase name, leg index, state)
        for i, (t0, t1, name, li, dense) in enumerate(segments):
            sel = times[(times >= t0) & ((times < t1) | ((i == len(segments) - 1) & (times <= t1)))]
            if sel.size:
                Ys = np.asarray(dense(sel)).reshape(-1, sel.size)
                rows += [(float(s), 0, name, li, Ys[:, j]) for j, s in enumerate(sel)]
        # every event twice: in the phase that ends and in the one that starts
        k = 0
        for i in range(len(segments) - 1):
            t0, t1, name, li, dense = segments[i]
            nt0, _, nname, nli, ndense = segments[i + 1]
            if nt0 == t1 and nname != name:
                rows.append((t1, 1, name, li, dense(t1)))
                rows.append((t1, 2, nname, nli, ndense(t1)))
                k += 1
        rows.sort(key=lambda r: (r[0], r[1]))
        cols = {c: [] for c in ("t", "base", "tip", "surface", "gap", "force", "reaction", "indentation", "contact",
                                "leg", "event")}
        if self.dynamic:
            cols["tip_sample_force"] = []
        node_cols = {}
        leg_code = {"approach": 0.0, "dwell": 1.0, "retract": 2.0}
        net = isinstance(self.sample, NetworkSample)
        for row, (s, order, name, li, Y) in enumerate(rows):
            if row % 1000 == 999:
                budget.check(s)             # (the rows cost too: points up to 1e6)
            ph = self.phases[name]
            leg = self.legs[li]
            y = np.asarray(Y[:ph.n], dtype=float)
            o = ph.observe(s, y, leg)
            cols["t"].append(s)
            for c in ("base", "tip", "surface", "gap", "force", "reaction", "indentation"):
                cols[c].append(o[c])
            if self.dynamic:
                cols["tip_sample_force"].append(o["tip_sample_force"])
            cols["contact"].append(1.0 if ph.in_contact else 0.0)
            cols["leg"].append(leg_code[leg.name])
            cols["event"].append(float(order))
            if net:
                x = ph.positions(s, y, leg)
                x = x[2:] if self.dynamic else x
                for j, nd in enumerate(self.sample.nodes):
                    if nd != self.sample.net.probe:
                        node_cols.setdefault(f"x_{nd}", []).append(float(x[j]))
        ts = {k: np.asarray(v, dtype=float) for k, v in cols.items()}
        ts.update({k: np.asarray(v, dtype=float) for k, v in node_cols.items()})
        # extremes: the best step point (or sample, or event), refined on the dense output between its
        # neighbouring steps (a dynamic ramp rings: its extremes lie between steps)
        obs = []            # (steps_t index, step index, force, indentation)
        for k, (tt, name, li, dense) in enumerate(steps_t):
            ph = self.phases[name]
            leg = self.legs[li]
            Ys = np.asarray(dense(np.asarray(tt))).reshape(-1, len(tt))
            for j, s in enumerate(tt):
                o = ph.observe(float(s), Ys[:ph.n, j], leg)
                obs.append((k, j, o["force"], o["indentation"]))
        retract = any(lg.name == "retract" for lg in self.legs)
        ret_legs = {i for i, lg in enumerate(self.legs) if lg.name == "retract"}

        def extreme(key, sign, where=None):
            pool = [o for o in obs if where is None or steps_t[o[0]][2] in where]
            vals = [sign * o[key] for o in pool]
            best = max(vals) if vals else -np.inf
            if pool:
                k, j = pool[int(np.argmax(vals))][:2]
                at = steps_t[k][0][j]
                # the best step point, in every segment that has it (a leg's end is the next leg's start: the
                # extreme may lie on either side)
                for kk, jj in {(o[0], o[1]) for o in pool if steps_t[o[0]][0][o[1]] == at}:
                    best = max(best, self._refine(steps_t[kk], jj, key, sign))
            for f, lg in zip(ts["force" if key == 2 else "indentation"], ts["leg"]):
                if where is None or lg == 2.0:
                    best = max(best, sign * f)
            for ev in events:
                if where is None or ev["leg"] == "retract":
                    for f in ((ev["force_before"], ev["force_after"]) if key == 2 else ()):
                        best = max(best, sign * f)
            return sign * best
        F_max = extreme(2, 1.0)
        F_min = extreme(2, -1.0, ret_legs if retract else None)
        ind_max = extreme(3, 1.0)
        W_F, E_dash, W_vdw, E_cant = (float(v) for v in q)
        losses = float(sum(ev["jump_loss"] for ev in events))
        dU = U1 - U0
        contacts = [ev for ev in events if ev["kind"] == "contact"]
        releases = [ev for ev in events if ev["kind"] == "release"]
        contact_time = 0.0
        for (t0, t1, name, li, dense) in segments:
            if self.phases[name].in_contact:
                contact_time += t1 - t0
        summary = {
            "max_force": float(F_max),
            "adhesion_force": float(max(0.0, -F_min)),
            "hysteresis_energy": W_F,
            "dashpot_dissipation": E_dash,
            "vdw_work": W_vdw,
            "jump_losses": losses,
            "cantilever_damping": E_cant,
            "stored_energy_change": dU,
            "energy_balance_residual": W_F - E_dash - W_vdw - E_cant - losses - dU,
            "max_indentation": float(max(0.0, ind_max)),
            "contact_time_s": contact_time,
            "snap_in": _event_summary(contacts[0]) if contacts else None,
            "pull_off": _event_summary(releases[-1]) if releases else None,
            "events": [_event_summary(ev) for ev in events],
            "contacts": len(contacts),
            "cantilever_model": ("dynamic: mode 1 with its mass and damping, undriven" if self.dynamic else
                                 "quasi-static: massless tip in equilibrium, k_1 (z_tip - z_b) = F_ts"),
            "solver_stats": {"method": self.method, "nfev": int(nfev),
                             "steps": int(sum(len(tt) for tt, *_ in steps_t)), "run_time_s": run_time},
            "budget": {"max_wall_time_s": budget.wall_time, "max_evaluations": self.max_evaluations, "hit": budget.hit},
        }
        if not contacts:
            summary.setdefault("warnings", []).append(
                "the tip never touched the sample: lower 'to' (the base must come within "
                f"{(self.tip.D_end - self.tip.a0) * 1e9:.4g} nm of the surface to snap in)")
        return ts, summary


def _event_summary(ev):
    out = {k: ev[k] for k in ("t", "leg", "base", "tip_before", "tip_after", "surface_before", "surface_after",
                              "force_before", "force_after", "jump_loss")}
    out["time_s"] = out.pop("t")
    return out
