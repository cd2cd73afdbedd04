"""Approach and retract curves (docs/physics.md §11): tapping observables against z_c by continuation.

z_c steps from ``from`` to ``to`` (approach) and back (retract). Every point starts from the previous
point's final state (mode and network states; the phase, free or contact, re-decided at the new z_c by
the phase machine), with the modes' amplitude scaled to the secant prediction of A_1 (a predictor step),
so each branch of a bistable scene is followed until it ends. A jump is a step where A_1 changes by more
than ``jump_ratio`` times the step in z_c (on a branch A_1 changes by about the step or less: ~1 on the
repulsive branch, less on the attractive and free ones), phi_1 by more than JUMP_PHASE, or the regime
(afm.observables.regime: the oscillating virial's sign), and the two orbits differ by more than JUMP_MIN
(|dA_1|/A_01 + |dphi_1|/180 deg: a grazing orbit changing regime by a hair is no jump). Two brute-force
runs (plain periods, the window criterion) check a candidate: one from the previous point's orbit at the
new z_c (if it stays near the old orbit, the old branch goes on and the continuation's run left it on its
own: the brute-force result replaces the point), one from the new orbit at the previous z_c (if it finds
the old orbit again, the two are one branch that changes fast). A jump passes both.
"""
from __future__ import annotations

import math
import time

from ..solver.budget import WorkLimitExceeded
from .setpoint import secant_slope
from .tiprun import TipRun

MAX_POINTS = 20_000          # z_c points of one approach (both directions)
JUMP_PHASE = 45.0            # deg: a jump candidate also where phi_1 changes by more than this in one step
JUMP_MIN = 1e-3              # ... and never where the orbits differ by less than this (|dA_1|/A_01 + |dphi_1|/180)


def z_grid(z_from, z_to, step):
    """z_c from ``z_from`` to ``z_to`` by ``step`` (the last point is ``z_to`` itself)."""
    n = int(math.floor(abs(z_from - z_to) / step + 1e-9))
    zs = [z_from - math.copysign(step, z_from - z_to) * i for i in range(n + 1)]
    if abs(zs[-1] - z_to) > 1e-9 * step:
        zs.append(z_to)
    return zs


class Approach:
    """A continuation in z_c over one TipRun (the scene compiled once)."""

    def __init__(self, run: TipRun, warm_start=True, jump_ratio=2.0, confirm=True):
        self.run = run
        self.warm = bool(warm_start)
        self.jump_ratio = float(jump_ratio)
        self.confirm = bool(confirm)
        run.show_status = False
        self.brute = None
        self.rejected = []           # candidates the checks turned down
        self.rule = (f"|dA_1| > {self.jump_ratio:g} |dz_c|, |dphi_1| > {JUMP_PHASE:g} deg or the regime (the "
                     f"oscillating virial's sign) changing between neighbouring points whose orbits differ by more "
                     f"than {JUMP_MIN:g} (|dA_1|/A_01 + |dphi_1|/180 deg), the old branch ended (a brute-force run from its orbit at the new z_c leaves it) and "
                     "not found again from the new orbit at the previous z_c")

    def _brute(self):
        """A TipRun on the same compiled scene, brute force (the jump check)."""
        if self.brute is None:
            r = self.run
            steady = dict(r.steady, method="brute")
            self.brute = TipRun(r.model, r.cant, r.tip, r.solver, steady, r.spp)
            self.brute.show_status = False
        return self.brute

    def curve(self, zs, retract=True, on_point=None, budget=None):
        """Rows (one per point: direction, z_c, the tapping summary, time), the final state of each point,
        and the jumps found. ``zs``: the approach's z_c values. ``budget``: the whole approach's (each point
        runs on a part of it, its jump checks included); once it is spent the curve ends where it is
        (``stopped``: the points done, of ``total``; ``budget.hit`` says so)."""
        sequence = [("approach", z) for z in zs]
        if retract:
            sequence += [("retract", z) for z in list(reversed(zs))[1:]]
        self.total, self.stopped = len(sequence), None
        rows, states, jumps = [], [], []
        state = None
        history = []             # (z_c, A_1) of the current direction, for the predictor
        direction = None
        for k, (d, z) in enumerate(sequence):
            if budget is not None and budget.exhausted():
                self.stopped = k
                break
            if d != direction:
                direction, history = d, history[-1:]     # the retract starts where the approach ended
            try:
                summary, new_state, cost = self._point(d, z, state, history, rows, jumps,
                                                       budget.part() if budget is not None else None)
            except WorkLimitExceeded:
                if budget is None or not budget.exhausted():
                    raise
                self.stopped = k             # the whole approach's budget ran out during this point
                break
            rows.append({"direction": d, "z_c": z, "summary": summary, "time_s": cost, "periods": summary["periods"]})
            states.append((new_state[0], new_state[1].copy()))
            state = new_state
            history.append((z, summary["amplitude"]))
            if on_point is not None:
                on_point(k, len(sequence))
        if self.stopped is not None:
            budget.hit = (f"{budget.describe()} was reached after {self.stopped} of {self.total} points; raise "
                          "solver.max_wall_time (or $SPRINGNET_MAX_WALL_TIME), or make the grid coarser")
        return rows, states, jumps

    def _point(self, d, z, state, history, rows, jumps, budget):
        """One point of the curve from the previous one's ``state``: (its tapping summary, its final state,
        its wall time with the jump checks); a jump candidate is checked and kept in ``jumps`` or
        ``rejected``."""
        start = None
        if self.warm and state is not None:
            A_prev = history[-1][1] if history else None
            A_pred = A_prev
            if len(history) >= 2:                          # (not across a jump: then the last amplitude)
                slope = secant_slope(history[-2], history[-1], 0.0, lambda s: abs(s) <= self.jump_ratio)
                A_pred = A_prev + slope * (z - history[-1][0])
            start = self.run.predicted(state, A_prev, A_pred) if A_prev else state
        t0 = time.perf_counter()
        summary, _ = self.run.tapping(z, record_samples=True, start=start, budget=budget)
        new_state = self.run.last_state
        cost = time.perf_counter() - t0
        if history and self.warm:
            z1, a1 = history[-1]
            prev = rows[-1]["summary"]
            if self._distance(summary, prev) > JUMP_MIN and (
                    abs(summary["amplitude"] - a1) > self.jump_ratio * abs(z - z1)
                    or _phase_change(summary, prev) > JUMP_PHASE
                    or summary["regime"] != prev["regime"]):
                jump = self._jump(d, z1, z, rows[-1], summary, state, new_state, budget)
                cost += jump.get("check_time_s", 0.0)
                if "replacement" in jump:
                    summary, new_state = jump.pop("replacement")
                (jumps if jump["confirmed"] else self.rejected).append(jump)
        return summary, new_state, cost

    def _distance(self, s, t):
        """How far apart two orbits are: |dA_1|/A_01 + |dphi_1|/180 deg."""
        return abs(s["amplitude"] - t["amplitude"]) / self.run.cant.free_amplitude + _phase_change(s, t) / 180.0

    def _jump(self, direction, z_before, z_after, before, summary, state, new_state, budget=None):
        """A jump candidate, checked by two brute-force runs: from the previous orbit at the new z_c (does
        the old branch go on there? then the continuation's run left it on its own, and this run replaces
        it) and from the new orbit at the previous z_c (is the old branch found again? then the two are one
        branch, changing fast, not two)."""
        old = before["summary"]
        out = {"direction": direction, "z_c_before": z_before, "z_c_after": z_after,
               "amplitude_before": old["amplitude"], "amplitude_after": summary["amplitude"],
               "phase_deg_before": old["phase_deg"], "phase_deg_after": summary["phase_deg"],
               "regime_before": old["regime"], "regime_after": summary["regime"],
               "rule": self.rule, "confirmed": True, "check": "none"}
        if not self.confirm:
            return out
        t0 = time.perf_counter()
        brute = self._brute()
        ahead, _ = brute.tapping(z_after, record_samples=True, start=state, budget=budget)
        ahead_state = brute.last_state
        out["check"] = ("brute-force runs from the previous orbit at the new z_c and from the new orbit at the "
                        "previous z_c")
        out["check_amplitude"] = ahead["amplitude"]
        if self._distance(ahead, old) < self._distance(ahead, summary):
            out.update(confirmed=False, outcome="the old branch goes on: the brute-force run replaces the point",
                       replacement=(ahead, ahead_state))
        else:
            back, _ = brute.tapping(z_before, record_samples=False, start=new_state, budget=budget)
            out["back_amplitude"] = back["amplitude"]
            if self._distance(back, old) <= 0.1 * self._distance(summary, old):
                out.update(confirmed=False, outcome="the old orbit is found again from the new one: one branch")
            else:
                out["outcome"] = "the old branch has ended, and is not found again from the new orbit"
        out["check_time_s"] = time.perf_counter() - t0
        return out


def _phase_change(s, t) -> float:
    """|dphi_1| (deg) between two orbits; 0 where a phase is not resolved (None: its amplitude is below the
    integration's resolution, afm.observables.resolved_phase)."""
    if s["phase_deg"] is None or t["phase_deg"] is None:
        return 0.0
    return abs(s["phase_deg"] - t["phase_deg"])
