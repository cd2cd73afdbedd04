"""Phase bookkeeping shared by every time-stepping backend: the state layout, the start-of-phase
exit test (grazing), the restart in the next phase with continuous positions, chattering detection."""
from __future__ import annotations

import numpy as np

from ..errors import SimulationError
from .tables import QUADRATURES

CHATTER_LIMIT = 25          # consecutive phases that end at once
INSTANT = 1e-9              # a phase shorter than INSTANT * period "ends at once"
DRIVEN_CYCLES = 100         # a driven mode 2 oscillating more often per drive period is what a work bound meets
# what the generated functions raise under CPython where numba's arithmetic gives inf or nan: a force law
# outside its domain (math.log or math.sqrt of a negative number, a division by zero, an overflow)
DOMAIN_ERRORS = (ValueError, ZeroDivisionError, OverflowError)


class PhaseMachine:
    """Knows the phases of a scene and how to go from one to the next."""

    def __init__(self, scene, P, period, gap_scale, force_scale, rtol=1e-10):
        self.scene = scene
        self.P = np.asarray(P, dtype=float)
        self.period = period
        self.n = scene.n
        self.nq = None
        # "on the boundary" means within the integrator's own accuracy
        eps = max(1e-12, 10 * rtol)
        self.tol = {"gap": eps * gap_scale, "force": eps * force_scale}
        # a phase that stays although it starts a hair past its boundary gets its event shifted by just
        # enough to start positive (far below the integrator's accuracy, so no energy goes missing)
        self.nudge = {"gap": 1e-13 * gap_scale, "force": 1e-13 * force_scale}
        self.rate_tol = {"gap": 1e3 * eps * gap_scale / period, "force": 1e3 * eps * force_scale / period}
        self.zg = {name: np.zeros(max(ph.nz, 1)) for name, ph in scene.phases.items()}
        self.events = 0
        self.log = []            # (t, from phase, to phase, surface position, tip position, F_ts before)
        self.keep_log = False
        self.chatter_run = 0
        self.max_chatter_run = 0

    def phase(self, name):
        return self.scene.phases[name]

    def kind(self, name):
        ph = self.phase(name)
        return "force" if (ph.in_contact and not self.scene.static) else "gap"

    # h(t, Y) falls through 0 when the phase ends
    def exit_function(self, name):
        ph = self.phase(name)
        ev = ph.fns["event"]
        zg = self.zg[name]
        P = self.P
        sign = 1.0 if ph.exit_direction < 0 else -1.0

        def h(t, Y):
            try:
                return sign * ev(t, Y, P, zg)
            except DOMAIN_ERRORS as err:
                raise self.undefined(name, t, err) from None
        return h

    def undefined(self, name, t, err) -> SimulationError:
        """The error of a phase's equations that cannot be evaluated at t (a force law outside its domain)."""
        return SimulationError(f"the equations of phase {name} cannot be evaluated at t = {t:.9g} s ({err}): a force "
                               "law outside its domain there (the log or the square root of a negative number, a "
                               "division by zero)")

    def rhs(self, name):
        ph = self.phase(name)
        f = ph.fns["rhs"]
        zg = self.zg[name]
        P = self.P
        size = ph.size(self.n)
        out = np.empty(size)

        def rhs(t, Y):
            return f(t, Y, P, zg, out).copy()
        return rhs

    def starts_exiting(self, name, t, Y):
        """(exit_now, offset): at a phase start on its own boundary, does the phase end at once?

        "On the boundary" allows for the integrator's accuracy and for the time resolution of the event
        location (|dh/dt| times a few ulps of t): within that band the sign of dh/dt decides."""
        h = self.exit_function(name)
        kind = self.kind(name)
        f = self.rhs(name)
        dt = 1e-7 * self.period
        with np.errstate(all="ignore"):         # a non-finite value is the integration's to report
            h0 = h(t, Y)
            try:
                d = f(t, Y)
            except DOMAIN_ERRORS as err:
                raise self.undefined(name, t, err) from None
            slope = (h(t + dt, Y + dt * d) - h(t - dt, Y - dt * d)) / (2 * dt)
        tol = self.tol[kind] + abs(slope) * (1e-15 + 64 * np.finfo(float).eps * abs(t))
        if h0 > tol:
            return False, 0.0
        if h0 < -tol:
            return True, 0.0
        if slope < -self.rate_tol[kind]:
            return True, 0.0
        return False, max(0.0, -h0) + self.nudge[kind]

    def switch(self, name, t, Y):
        """State of the next phase, with every node at the same position."""
        ph = self.phase(name)
        nxt = self.phase(ph.next_phase)
        n2 = 2 * self.n
        q = Y[n2 + ph.n_net:]
        if ph.node_names:
            xpos = np.empty(len(ph.node_names))
            ph.fns["pos"](t, Y, self.P, self.zg[name], xpos)
            ynew = nxt.state_matrix @ xpos
            if nxt.implicit:
                zg = self.zg[ph.next_phase]
                for i, node in enumerate(nxt.z_nodes):
                    zg[i] = xpos[ph.node_names.index(node)]
        else:
            ynew = np.zeros(0)
        self.events += 1
        if self.keep_log:
            o = self.observe(name, t, Y)
            self.log.append((t, name, ph.next_phase, o[2], o[3], o[0]))
        return ph.next_phase, np.concatenate([Y[:n2], ynew, q])

    def note_duration(self, name, duration, t):
        if duration < INSTANT * self.period:
            self.chatter_run += 1
            self.max_chatter_run = max(self.max_chatter_run, self.chatter_run)
            if self.chatter_run > CHATTER_LIMIT:
                raise SimulationError(
                    f"chattering: {self.chatter_run} contact/release events within {INSTANT:g} periods at "
                    f"t = {t:.9g} s (phase {name}); the tip grazes the surface with no consistent contact state")
        else:
            self.chatter_run = 0

    def initial(self, t, z, v):
        """Start free (or in contact if the tip starts below the surface at rest)."""
        name = "free"
        ph = self.phase(name)
        Y = np.concatenate([z, v, np.zeros(ph.n_net), np.zeros(len(self.scene_quadratures()))])
        if self.exit_function(name)(t, Y) < 0:
            name, Y = self.switch(name, t, Y)
        return name, Y

    def scene_quadratures(self):
        return getattr(self.scene, "quadratures", QUADRATURES)

    def observe(self, name, t, Y):
        ph = self.phase(name)
        out = np.empty(8)
        ph.fns["obs"](t, Y, self.P, self.zg[name], out)
        return out

    def describe(self, name, t, Y) -> str:
        """'phase contact, tip at -3.1 nm, gap ... nm, F_ts ... N' for messages (never fails)."""
        try:
            with np.errstate(all="ignore"):
                o = self.observe(name, t, np.asarray(Y, dtype=float))
            return f"phase {name}, tip at {o[3] * 1e9:.4g} nm, gap {o[4] * 1e9:.4g} nm, F_ts {o[0]:.4g} N"
        except Exception:  # noqa: BLE001 - a diagnostic inside an error message
            return f"phase {name}"

    def why_stiff(self, name) -> tuple:
        """What makes phase ``name`` need many steps, for a work-bound message: ``(cause, advice, key)``, the
        advice and the experiment key at fault None where the message's own advice holds. A driven mode 2 that
        oscillates many times per drive period (a bimodal drive with a high frequency ratio) must be resolved
        by every method, in contact or not; otherwise the sample is stiff in contact, and out of contact the
        rates are the cantilever's modes or the sample's own relaxation."""
        touching = self.phase(name).in_contact
        if getattr(self.scene, "bimodal", False) and self.P[0] > 0:
            w_d2 = self.P[self.scene.i_omega2]
            cycles = w_d2 / self.P[0]
            if cycles > DRIVEN_CYCLES:
                return (f"mode 2 is driven at {w_d2 / (2 * np.pi):.4g} Hz, {cycles:.4g} oscillations per drive "
                        "period that every method must resolve (the tip "
                        + ("touches" if touching else "does not touch") + " the sample there)",
                        "lower cantilever.frequency_ratios[1], or drive mode 1 alone (no free_amplitude_2)",
                        "cantilever.frequency_ratios")
        if touching:
            return "the sample is too stiff there for this method", None, None
        return ("the equations are too stiff there for this method (the tip is not in contact: the rates are the "
                "cantilever's higher modes or the sample's own relaxation)"), None, None

    def not_finite(self, name, t, Y) -> bool:
        """Whether the state or its rate is not finite (a force law overflowing)."""
        try:
            with np.errstate(all="ignore"):
                f = self.rhs(name)(t, np.asarray(Y, dtype=float))
            return not (np.all(np.isfinite(f)) and np.all(np.isfinite(Y)))
        except (OverflowError, ValueError, ZeroDivisionError, FloatingPointError):
            return True

    def positions(self, name, t, Y):
        ph = self.phase(name)
        out = np.empty(len(ph.node_names))
        if ph.node_names:
            ph.fns["pos"](t, Y, self.P, self.zg[name], out)
        return out
