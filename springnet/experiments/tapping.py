"""Tapping-mode AFM over any model (PHYSICS §5-§8): an n-mode cantilever driven at resonance.

Steady state is declared when A_1 and E_ts change by less than ``steady.tol``
(relative; E_ts against max(|E_ts|, 1e-3 k_1 A_01^2 / Q_1)) between two successive
windows of ``steady.window`` periods; the observables are those of the final
window. At ``steady.max_periods`` the run stops and says ``steady_state: false``.
"""
from __future__ import annotations

import math
import time

import numpy as np
from scipy import optimize

from ..errors import SpringnetError, SimulationError
from ..afm.cantilever import Cantilever, Tip, DEFAULT_Q, DEFAULT_RATIOS
from ..afm.observables import OI, QI, refined_max, sample, window_observables
from ..afm.scene import OBSERVABLES, QUADRATURES, Scene
from ..results import Result
from ..solver.events import PhaseMachine
from ..solver.generic_kernel import QS_THRESHOLD, linear_data, reduce_stiff
from ..solver.auto import AutoStepper
from ..solver.budget import Budget, WorkLimitExceeded
from ..solver.scipy_path import ScipyStepper
from .base import Experiment, Field, parse_block, parse_solver, register

CANTILEVER_FIELDS = {
    "k": Field("N/m", 4.0), "f0": Field("Hz", 75e3), "Q": Field("", None, kind="list"),
    "free_amplitude": Field("m", 100e-9), "modes": Field("", None, kind="int"),
    "frequency_ratios": Field("", None, kind="list"),
}
TIP_FIELDS = {"R": Field("m", 10e-9), "hamaker": Field("J", 2e-19), "a0": Field("m", 0.2e-9)}
STEADY_FIELDS = {"tol": Field("", 1e-7), "window": Field("", 10, kind="int"),
                 "max_periods": Field("", 4000, kind="int"), "min_periods": Field("", 0, kind="int"),
                 "method": Field(None, "shooting", kind="str", doc="shooting or brute"),
                 "shooting_warmup": Field("", 3, kind="int"), "shooting_iterations": Field("", 40, kind="int"),
                 "confirm_window": Field("", 5, kind="int", doc="window after a converged shooting"),
                 "start": Field(None, "auto", kind="str", doc="shooting's first state: auto, free, repulsive or attractive")}
TAPPING_SOLVER = {"rtol": 1e-9, "backend": "auto"}
STIFF_THRESHOLD = 1e3     # max |rate| x period above which the implicit method (Radau IIA) is chosen
SETPOINT_RUNS = 40         # tapping runs a setpoint search may take
Z_SEARCH_LOW, Z_SEARCH_HIGH = -10.0, 2.0   # the z_c searched for a setpoint, in units of A_01
HARMONIC_BELOW = 0.9      # steady.start auto: the harmonic guess below this z_c / A_01, the free start above
START_CHOICES = ("auto", "free", "repulsive", "attractive")
PICARD_MAX = 320           # shooting: the longest run of plain periods between Newton attempts
FAR = 1e3                 # shooting: a residual above FAR x target is far from the orbit
SLOW_REF = 1e-2           # shooting's residual target applies as stated to orbits whose slowest multiplier is 1 - SLOW_REF
ORBIT_MAX, ORBIT_TOL = 8, 1e-5   # brute force: orbits of up to 8 drive periods are recognised
UNSTABLE_MARGIN = 1e-3    # an orbit with a Floquet multiplier above 1 + this is unstable
TRUST = 0.25              # a Newton step of shooting moves no state by more than this fraction of its scale


def parse_cantilever(raw, file=None):
    c = parse_block(raw, CANTILEVER_FIELDS, file=file, context="experiment cantilever", allow_type=False)
    where = {"file": file, "line": getattr(raw, "line", None), "context": "experiment cantilever"}
    Q = c["Q"] if c["Q"] is not None else list(DEFAULT_Q)
    modes = c["modes"] if c["modes"] is not None else len(Q)
    if modes > len(Q):
        raise SpringnetError(f"cantilever.modes = {modes} but Q lists only {len(Q)} quality factors "
                             "(give one Q per mode)", **where)
    if modes < 1 or modes > 3:
        raise SpringnetError("cantilever.modes must be 1, 2 or 3", **where)
    ratios = c["frequency_ratios"] if c["frequency_ratios"] is not None else list(DEFAULT_RATIOS)
    if len(ratios) == len(DEFAULT_RATIOS) - 1 and ratios[0] != 1.0:
        ratios = [1.0] + ratios
    try:
        return Cantilever(k=c["k"], f0=c["f0"], Q=Q[:modes], free_amplitude=c["free_amplitude"], ratios=ratios)
    except SpringnetError as err:
        raise err.located(**where) from None


def parse_tip(raw, file=None):
    t = parse_block(raw, TIP_FIELDS, file=file, context="experiment tip", allow_type=False)
    try:
        return Tip(**t)
    except SpringnetError as err:
        raise err.located(file=file, line=getattr(raw, "line", None), context="experiment tip") from None


class TipRun:
    """One compiled scene + phase machine + stepper; runs tapping at any z_c (and prescribed)."""

    def __init__(self, model, cantilever: Cantilever, tip: Tip, solver: dict, steady: dict,
                 samples_per_period=400, prescribed=None):
        self.model = model
        self.cant = cantilever
        self.tip = tip
        self.solver = solver
        self.steady = steady
        self.spp = int(samples_per_period)
        self.prescribed = prescribed          # dict(amplitude, frequency, cycles) or None
        t0 = time.perf_counter()
        self.scene = model.scene(0 if prescribed else cantilever.modes, prescribed=bool(prescribed))
        self.compile_time = time.perf_counter() - t0

    @property
    def period(self):
        return 1.0 / (self.prescribed["frequency"] if self.prescribed else self.cant.f0)

    def _machine(self, z_c):
        amp = self.prescribed["amplitude"] if self.prescribed else 0.0
        freq = self.prescribed["frequency"] if self.prescribed else None
        P = self.scene.parameters(self.cant, self.tip, z_c, amplitude=amp, frequency=freq)
        A = amp if self.prescribed else self.cant.free_amplitude
        force_scale = max(self.cant.k * A, 1e-30)
        return PhaseMachine(self.scene, P, self.period, gap_scale=A, force_scale=force_scale,
                            rtol=float(self.solver.get("rtol", 1e-9)))

    def new_budget(self) -> Budget:
        """The work bounds of one run (solver.max_steps_per_period, solver.max_wall_time)."""
        from ..solver.budget import MAX_STEPS_PER_PERIOD
        return Budget(self.solver.get("max_steps_per_period") or MAX_STEPS_PER_PERIOD, self.solver.get("max_wall_time"))

    def _stepper(self, machine, budget=None):
        budget = budget if budget is not None else self.new_budget()
        rtol = float(self.solver.get("rtol", 1e-9))
        backend = self.solver.get("backend", "auto")
        scales = self._scales()
        if "atol" in self.solver:
            atol = lambda name: float(self.solver["atol"])
        else:
            def atol(name):
                ph = machine.phase(name)
                return rtol * np.concatenate([scales["modes"], scales["net"] * np.ones(ph.n_net), scales["q"]])
        requested = self.solver.get("method")
        max_step = self.solver.get("max_step") or self._default_max_step()
        if backend == "auto":
            from ..solver.compiled import available
            backend = "compiled" if available() and requested in (None, "DOP853", "Radau") else "scipy"
        if backend not in ("compiled", "scipy"):
            raise SpringnetError(f"solver.backend '{backend}' is unknown (known: auto, compiled, scipy)")
        if backend == "compiled":
            from ..solver.compiled import CompiledStepper
            qs = self._quasi_static("compiled")
            stiff = self.stiffness(after_fast_modes=qs) > STIFF_THRESHOLD

            def make(method, steps_per_period=None):
                st = CompiledStepper(machine, rtol=rtol, atol=atol, max_step=max_step, method=method, fast_modes=qs,
                                     budget=budget, steps_per_period=steps_per_period)
                self.compile_time += st.load_time
                return st
        else:
            if self._quasi_static("scipy"):
                raise SpringnetError("solver.fast_modes: quasi-static needs the compiled backend (numba)")
            stiff = self.stiffness() > STIFF_THRESHOLD

            def make(method, steps_per_period=None):
                return ScipyStepper(machine, method=method, rtol=rtol, atol=atol, max_step=max_step, budget=budget)
        if requested is None and not stiff:
            return AutoStepper(make)           # DOP853, handed over to Radau IIA where the run turns stiff
        return make(requested or "Radau")

    def _default_max_step(self) -> float:
        """T/50. (The compiled integrator also learns a step cap just below the size where a lightly
        damped high mode makes DOP853 alternate accept/reject: 40 -> ~10 rejections per period.)"""
        return self.period / 50

    def _quasi_static(self, backend="compiled") -> bool:
        """solver.fast_modes: "auto" (default), "integrate" or "quasi-static".

        quasi-static: a linear network's modes faster than QS_THRESHOLD/T (3e6/T) follow their input to
        second order, and entering the free phase they relax at once with their surface move, its van der
        Waals work and its dissipation accounted for (solver.generic_kernel.reduce_stiff); no arm is
        dropped, the rest runs on DOP853. integrate: every mode integrated (Radau IIA when stiff).
        auto: quasi-static on the compiled backend when a linear network has such modes, else integrate."""
        mode = str(self.solver.get("fast_modes", "auto"))
        if mode not in ("auto", "integrate", "quasi-static"):
            raise SpringnetError(f"solver.fast_modes must be 'auto', 'integrate' or 'quasi-static', not '{mode}'")
        if mode == "auto":
            return backend == "compiled" and self._reducible()
        return mode == "quasi-static"

    def _reducible(self) -> bool:
        """Whether reduce_stiff takes modes out of this sample (a linear network with modes faster than
        QS_THRESHOLD/T and real, well-separated rates): the one place that decides it, so that the stiffness
        that picks the integrator is that of what the compiled path really integrates."""
        if getattr(self, "_reducible_cache", None) is None:
            data = linear_data(self.model) if self.model.network is not None else None
            self._reducible_cache = data is not None and reduce_stiff(data, self.period)[1] is not None
        return self._reducible_cache

    def stiffness(self, after_fast_modes=False) -> float:
        """Fastest internal rate of the sample times the drive period (max |eigenvalue| x T over the
        network's free and contact phases, linearised at rest); DOP853 pays for it above ~1e3.
        ``after_fast_modes``: of the rates the compiled path integrates — a linear network's modes
        faster than QS_THRESHOLD/T follow their input quasi-statically (solver.generic_kernel.reduce_stiff)."""
        if after_fast_modes and self._reducible():
            rates = [r for r in self._rates() if r * self.period <= QS_THRESHOLD]
            return max(rates, default=0.0) * self.period
        return max(self._rates(), default=0.0) * self.period

    def _rates(self):
        if getattr(self, "_rate_list", None) is not None:
            return self._rate_list
        rates = []
        net = self.model.network
        if net is not None:
            from .dynamic import linear_reaction
            for phase in ("held", "free"):
                try:
                    sysm = self.model.phase(phase).system
                    A = sysm.linear.A if sysm.linear is not None else linear_reaction(self.model.phase("held").system)[0]
                    if A.size:
                        rates += [float(r) for r in np.abs(np.linalg.eigvals(A))]
                except Exception:  # noqa: BLE001 - a diagnostic; never fails a run
                    pass
        self._rate_list = rates
        return rates

    def _scales(self):
        T = self.period
        A = self.prescribed["amplitude"] if self.prescribed else self.cant.free_amplitude
        n = self.scene.n
        w = 2 * math.pi / T
        Es = self.cant.k * A ** 2 / self.cant.Q[0]
        modes = np.concatenate([np.full(n, A), np.full(n, A * w)])
        q = np.array([A * T, A * T, Es, Es, Es, Es / self.cant.Q[0] * T * self.cant.Q[0], T, Es, Es, Es]) * 1e-2
        return {"modes": modes, "net": 1e-2 * A, "q": q}

    def initial(self, machine, z_c=None, guess=None):
        """Mode 1's free steady state z_1 = A01 sin(w t) (PHYSICS §7); with ``guess`` ("repulsive" or
        "attractive"), for shooting, a harmonic estimate of the tapping orbit instead: A = z_c and the
        phase lag of a conservative interaction, sin(phi) = A/A01, below 90 degrees (repulsive) or
        above (attractive)."""
        n = self.scene.n
        z = np.zeros(n)
        v = np.zeros(n)
        if n:
            A01, w = self.cant.free_amplitude, self.cant.omega
            if guess and z_c is not None and 0 < z_c < A01:
                A = z_c
                phi = math.asin(A / A01)
                if guess == "attractive":
                    phi = math.pi - phi
                z[0], v[0] = A * math.cos(phi), A * w * math.sin(phi)   # z_1 = A cos(w t - phi)
            else:
                v[0] = A01 * w   # z_1 = A01 sin(w t)
        return machine.initial(0.0, z, v)

    def _start(self, machine, z_c):
        """Shooting's first state. steady.start auto: the harmonic estimate on the repulsive branch well
        below the surface's reach (z_c < HARMONIC_BELOW A01, where the contract's free start, too, ends
        on that branch: its first swings indent the sample), the free start near grazing, where an
        attractive and a repulsive orbit may coexist and the free start decides which one the run
        reaches (as brute force does); free, repulsive, attractive: that start."""
        start = str(self.steady.get("start", "auto"))
        if start not in START_CHOICES:
            raise SpringnetError(f"steady.start must be one of {', '.join(START_CHOICES)}, not '{start}'")
        A01 = self.cant.free_amplitude
        if start == "auto":
            start = "repulsive" if z_c is not None and 0 < z_c < HARMONIC_BELOW * A01 else "free"
        return self.initial(machine, z_c, None if start == "free" else start)

    # ---------------------------------------------------------------- tapping
    last_state = None

    def tapping(self, z_c, record_samples=True, start=None, budget=None):
        t_start = time.perf_counter()
        budget = budget if budget is not None else self.new_budget()
        machine = self._machine(z_c)
        stepper = self._stepper(machine, budget)
        T = self.period
        N = int(self.steady["window"])
        tol = float(self.steady["tol"])
        floor = 1e-3 * self.cant.k * self.cant.free_amplitude ** 2 / self.cant.Q[0]
        max_p = int(self.steady["max_periods"])
        min_p = int(self.steady["min_periods"])
        use_shooting = self.steady.get("method", "shooting") == "shooting"
        t = 0.0
        periods = 0
        if start is not None and start[1].size == machine.phase(start[0]).size(machine.n):
            name, Y = start[0], start[1].copy()         # continuation from a nearby orbit
        elif use_shooting:
            name, Y = self._start(machine, z_c)
        else:
            name, Y = self.initial(machine, z_c)
        nq = len(QUADRATURES)
        prev = None
        obs = None
        history = []
        steady = False
        changes = (float("nan"), float("nan"))
        converged_once = False
        samples = None
        stopped = None
        orbit = None
        shooting = {"used": False}
        if use_shooting:
            name, t, Y, shooting = self._shoot(machine, stepper, name, t, Y)
            periods += shooting["periods"]
            converged_once = shooting["converged"]
            if shooting.get("unstable_orbit"):
                name, Y = self.initial(machine, z_c)          # PHYSICS §7: from the free steady state
        prev_ok_possible = not converged_once      # after shooting, the first window has nothing to compare to
        if converged_once:
            N = int(self.steady.get("confirm_window", 5))   # on the orbit: short windows confirm it
        while True:
            # the last window is recorded: when it is expected to confirm, or at the period or time bound
            final = converged_once or periods + N >= max_p or budget.elapsed > 0.8 * budget.wall_time
            Y[-nq:] = 0.0           # quadratures restart every window: their error control stays relative
            q0 = Y[-nq:].copy()
            t_a = t
            times = self._sample_times(t_a, N) if (final and record_samples) else None
            try:
                name, Y, samples = stepper.advance_window(name, t, Y, t + N * T, sample_times=times,
                                                          track=times is not None)
            except WorkLimitExceeded as err:
                if err.kind != "wall_time" or obs is None:
                    raise
                stopped = err            # the time bound: report the last whole window
                budget.hit = err.problem
                samples = None
                break
            t = t_a + N * T
            periods += N
            obs = window_observables(Y[-nq:] - q0, N, self.cant)
            history.append((periods, obs["amplitude"], obs["dissipated_energy"]))
            if prev is not None:
                dA = abs(obs["amplitude"] - prev["amplitude"]) / max(abs(obs["amplitude"]), 1e-300)
                dE = abs(obs["dissipated_energy"] - prev["dissipated_energy"]) / max(abs(obs["dissipated_energy"]), floor)
                changes = (dA, dE)
                ok = dA < tol and dE < tol and periods >= min_p
            else:
                ok = False
            prev = obs
            if final and (ok or periods + N > max_p or budget.elapsed > 0.8 * budget.wall_time):
                if orbit is None and not shooting.get("converged") and budget.elapsed < 0.8 * budget.wall_time:
                    # brute force: which orbit is this (or is there none)? a period-p orbit is steady in
                    # windows of whole orbits only: measure it again in those
                    orbit = self._orbit_period(machine, stepper, name, t, Y)
                    name, t, Y = orbit.pop("state")
                    periods += orbit["periods"]
                    p = orbit["period"]
                    if not ok and p is not None and p > 1 and N % p:
                        N = p * math.ceil(N / p)
                        max_p = periods + 2 * N
                        prev = None
                        continue
                steady = ok
                break
            # converged: one more window, recorded, confirms it and is the measured window
            if prev_ok_possible:
                converged_once = ok
            prev_ok_possible = True
        summary = dict(obs)
        summary.update({"z_c": z_c, "steady_state": bool(steady), "periods": periods, "window_periods": N,
                        "steady_tol": tol, "last_rel_change_amplitude": changes[0],
                        "last_rel_change_dissipation": changes[1], "events": machine.events,
                        "max_chatter_run": machine.max_chatter_run,
                        "steady_method": ("Newton shooting on the period map, confirmed by the window criterion"
                                          if shooting.get("used") else "brute force (window criterion)"),
                        "shooting": {k: v for k, v in shooting.items() if k != "used"},
                        "budget": budget.as_dict()})
        if orbit is not None:
            summary["orbit"] = orbit
        summary["orbit_period"] = (1 if orbit is None else orbit["period"]) if steady else None
        if orbit is not None and orbit["period"] is None:
            summary["orbit_note"] = (f"no periodic orbit of up to {ORBIT_MAX} drive periods: irregular tapping "
                                     f"(contact and release events per period over the last {2 * ORBIT_MAX}: "
                                     f"{orbit['events_per_period']}); the observables are those of the last window")
        # the branch (AFM regimes): a phase lag below 90 degrees means a net repulsive interaction
        summary["regime"] = "repulsive" if obs["phase_deg"] < 90.0 else "attractive"
        if getattr(stepper, "switch", None):
            summary["method_switch"] = stepper.switch
        if not steady:
            bound = (f"the wall-time budget ({budget.wall_time:g} s, solver.max_wall_time)"
                     if budget.elapsed > 0.8 * budget.wall_time or stopped is not None else f"{max_p} periods")
            summary["steady_state_note"] = (
                f"no steady state within {bound} (relative changes {changes[0]:.3g} in A_1, "
                f"{changes[1]:.3g} in E_ts per {N}-period window, tolerance {tol:g})"
                + ("; a sample without recovery keeps yielding" if self._no_recovery() else ""))
            if budget.hit is None and bound != f"{max_p} periods":
                budget.hit = summary["steady_state_note"]
                summary["budget"] = budget.as_dict()
        ts = {}
        if record_samples and samples is not None:
            ts, peaks = self._samples(machine, samples, self._sample_times(t - N * T, N))
            summary.update(peaks)
            if self.model.network is not None and ts["t"].size > 1:
                summary["surface_drift_per_period"] = float(ts["surface"][-1] - ts["surface"][0]) / N
        if self._no_recovery() and summary.get("contact_fraction", 0.0) > 0:
            # no static stiffness: every contact yields the sample further, so no orbit with contact repeats
            summary["steady_state"] = False
            summary["steady_state_note"] = (
                "no steady state: the sample has no recovery (zero static stiffness), so every contact yields it "
                f"further (surface drift {summary.get('surface_drift_per_period', float('nan')):.3g} m per period); "
                "the tip reaches a free oscillation only once the surface has yielded out of reach")
        summary["solver_stats"] = {"backend": stepper.name, "kernel": getattr(stepper, "kernel", "scipy solve_ivp"),
                                   "method": getattr(stepper, "method", None),
                                   "fast_modes": getattr(stepper, "fast_modes", "every mode integrated"),
                                   "nfev": stepper.nfev, "steps": stepper.steps,
                                   "run_time_s": time.perf_counter() - t_start,
                                   "time_per_period_s": (time.perf_counter() - t_start) / periods}
        summary["history"] = [list(h) for h in history]
        self.last_state = (name, Y.copy())
        return summary, ts

    def _shoot(self, machine, stepper, name, t, Y):
        """Newton's method on the period map x -> Phi(x) (x: mode and network states at t = k T).

        The Jacobian of Phi is formed by finite differences (one period per state), then updated by
        Broyden's rule. Steps are bounded (a trust region of ``TRUST`` in the state's scale) and
        backtracked; an iterate whose period fails (a perturbed orbit that the integrator cannot
        follow within its bounds, or a changed phase at the section) counts as a worse point, and
        outside Newton's basin plain periods (the physical transient) are taken instead. Returns the
        state on the orbit (or where it stopped) and a report.
        """
        T = self.period
        n2 = 2 * machine.n
        warm = int(self.steady.get("shooting_warmup", 3))
        report = {"used": True, "periods": 0, "iterations": 0, "converged": False, "failed_iterates": 0}
        name, Y, _ = stepper.advance_window(name, t, Y, t + warm * T)
        t += warm * T
        report["periods"] += warm
        sc = self._scales()
        ph = machine.phase(name)
        m = n2 + ph.n_net
        scale = np.concatenate([sc["modes"], np.full(ph.n_net, sc["net"] * 10)])[:m]
        # the trust region is measured in the free amplitude for every position (a soft sample's surface
        # may sit tens of nm below its rest), in A_01 w for velocities
        trust_scale = np.concatenate([sc["modes"], np.full(ph.n_net, sc["modes"][0] if n2 else sc["net"] * 100)])[:m]

        def period_map(x, name0, t0, Yq, trial=True):
            Yx = np.concatenate([x, Yq])
            report["periods"] += 1
            try:
                nm, Y1, _ = stepper.advance_window(name0, t0, Yx, t0 + T, trial=trial)
            except WorkLimitExceeded as err:
                if err.kind == "wall_time" or not trial:
                    raise
                report["failed_iterates"] += 1
                return None, None, None
            except SimulationError:
                if not trial:
                    raise
                report["failed_iterates"] += 1
                return None, None, None
            if nm != name0:
                return None, nm, Y1
            return Y1[:m].copy(), nm, Y1

        x = Y[:m].copy()
        q = Y[m:].copy()
        fx, nm, Y1 = period_map(x, name, t, q, trial=False)
        if fx is None:
            return nm, t + T, Y1, dict(report, note="the phase at the Poincare section changed; brute force")
        t += T
        x, q, Y = fx, Y1[m:].copy(), Y1
        fx, nm, Y1 = period_map(x, name, t, q, trial=False)
        if fx is None:
            return nm, t + T, Y1, dict(report, note="the phase at the Poincare section changed; brute force")
        r = fx - x

        # forward differences: an increment ~ sqrt(rtol) balances the integrator's error (~rtol, not smooth
        # in x) against the map's curvature; 1e-6 gave multipliers off by 1e-3 (wrong near 1, high Q)


        def jacobian(x, fx, rel=1e-6):
            J = np.empty((m, m))
            for j in range(m):
                eps = rel * scale[j]
                xp = x.copy()
                xp[j] += eps
                fp, _, _ = period_map(xp, name, t, q)
                if fp is None:
                    return None
                J[:, j] = (fp - fx) / eps
            return J

        norm = lambda v: float(np.sqrt(np.mean((v / scale) ** 2)))
        best = (norm(r), x, fx, Y1)
        target = 1e-3 * float(self.steady["tol"])
        M = J_fd = None
        last_rate = 1.0
        picard = int(self.steady.get("shooting_picard", 10))
        budget_periods = int(self.steady["max_periods"]) // 2      # shooting leaves half to brute force
        for it in range(int(self.steady.get("shooting_iterations", 40))):
            if report["periods"] + picard + m + 1 > budget_periods:
                report["note"] = f"shooting stopped at {report['periods']} periods (half of steady.max_periods)"
                break
            report["iterations"] = it + 1
            if M is None or it < 2 or last_rate > 0.5:
                J = jacobian(x, fx)
                if J is None:
                    report["note"] = "a perturbation changed the contact pattern"
                    break
                M = J - np.eye(m)
                J_fd = J
                report["jacobians"] = report.get("jacobians", 0) + 1
            try:
                dx = np.linalg.solve(M, -r)
            except np.linalg.LinAlgError:
                report["note"] = "singular shooting matrix"
                break
            if not np.all(np.isfinite(dx)):
                report["note"] = "singular shooting matrix"
                break
            size = float(np.max(np.abs(dx) / trust_scale))
            if size > TRUST:
                dx *= TRUST / size            # trust region: a linearisation is not trusted further
            lam, res0 = 1.0, norm(r)
            plain = False
            while not plain:                  # backtracking: never accept a step that makes things worse
                xn = x + lam * dx
                fn, _, Yn = period_map(xn, name, t, q)
                rn = fn - xn if fn is not None else None
                if rn is not None and norm(rn) < res0:
                    break
                lam *= 0.5
                plain = lam < 0.1
            if plain and res0 < FAR * target:
                # no step helps, near the orbit: stalled at the integrator's noise floor (the confirmation
                # windows decide); plain periods would only ride the noise
                report["converged"] = True
                report["stalled_at"] = res0
                break
            if plain:
                # outside Newton's basin: take plain periods (the physical transient) instead, more each
                # time (a high-Q cantilever's basin is small and its transient slow)
                xn, fn = fx, None
                report["picard_periods"] = report.get("picard_periods", 0) + picard
                seq = [x, fx]
                for _k in range(picard):
                    fn, _, Yn = period_map(xn, name, t, q, trial=False)
                    if fn is None:
                        break
                    xn, fn = fn, fn
                    seq.append(fn)
                if fn is not None:
                    fn, _, Yn = period_map(xn, name, t, q, trial=False)
                    seq.append(fn)
                rn = fn - xn if fn is not None else None
                if rn is not None and len(seq) >= 5:
                    # the tail of a slow transient is a few modes decaying geometrically: reduced-rank
                    # extrapolation of the plain periods to their limit, kept only if it is closer
                    xe = _extrapolate(np.array(seq[-min(len(seq), 2 * m + 2):]) / scale) * scale
                    if xe is not None:
                        fe, _, Ye = period_map(xe, name, t, q)
                        if fe is not None and norm(fe - xe) < norm(rn):
                            xn, fn, Yn, rn = xe, fe, Ye, fe - xe
                            report["extrapolations"] = report.get("extrapolations", 0) + 1
                lam = 0.0
                M = None
                picard = min(2 * picard, PICARD_MAX)
            if rn is None:
                report["note"] = "a Newton step changed the contact pattern"
                break
            step = xn - x
            if M is not None and lam > 0:
                M = M + np.outer((rn - r) - M @ step, step) / float(step @ step)     # Broyden update
            last_rate = norm(rn) / max(res0, 1e-300)
            x, r, fx, Y1 = xn, rn, fn, Yn
            res = norm(r)
            report.setdefault("residuals", []).append(float(res))
            report.setdefault("steps", []).append(float(lam))
            if res < best[0]:
                best = (res, x, fx, Y1)
            if res < target and J_fd is not None:
                # the distance to the orbit is the residual over 1 - |mu| (mu: the slowest multiplier, from
                # the last finite-difference Jacobian): a high-Q cantilever's orbit needs a smaller residual
                slow = 1.0 - float(np.max(np.abs(np.linalg.eigvals(J_fd))))
                need = target * min(1.0, max(slow, 1e-3) / SLOW_REF)
                report["target"] = need
                if res < need:
                    report["converged"] = True
                    break
            elif res < target:
                report["converged"] = True
                break
        report["residual"] = best[0]
        if report["converged"] and M is not None:
            # stability of the orbit found: Newton converges to unstable fixed points as well. The
            # secant estimate of the period map's Jacobian decides clear cases; near 1 a fresh one
            # (larger increments: its error is the integrator's tolerance over the increment) does
            mult = float(np.max(np.abs(np.linalg.eigvals(M + np.eye(m)))))
            if mult > 1.0 - 1e-2:
                # increments of 1e-5: the integrator's error (~rtol, not smooth in x) over the increment
                # would move multipliers near 1 by ~1e-3 at 1e-6
                J = jacobian(best[1], best[2], rel=1e-5)
                if J is not None:
                    mult = float(np.max(np.abs(np.linalg.eigvals(J))))
            report["floquet_multiplier"] = mult
            if mult > 1.0 + UNSTABLE_MARGIN:
                report["converged"] = False
                report["unstable_orbit"] = True
                report["note"] = (f"the periodic orbit found is unstable (Floquet multiplier {mult:.6g}): the steady "
                                  "state is that of the physical transient from the free cantilever (brute force)")
        # continue from the image of the best point: the state one period after it, at t + T
        Yout = best[3].copy()
        return name, t + T, Yout, report

    def _orbit_period(self, machine, stepper, name, t, Y):
        """The smallest p <= ORBIT_MAX for which the cantilever's state at the drive period repeats every
        p periods (to ORBIT_TOL of its scale), from 2 ORBIT_MAX plain periods; None if there is none."""
        T = self.period
        n2 = 2 * machine.n
        scale = self._scales()["modes"]
        xs, events = [], []
        for _k in range(2 * ORBIT_MAX):
            ev = machine.events
            name, Y, _ = stepper.advance_window(name, t, Y, t + T)
            t += T
            xs.append(Y[:n2] / scale)
            events.append(machine.events - ev)
        xs = np.array(xs)
        period = None
        for p in range(1, ORBIT_MAX + 1):
            if float(np.max(np.abs(xs[p:] - xs[:-p]))) < ORBIT_TOL:
                period = p
                break
        return {"period": period, "events_per_period": events, "periods": 2 * ORBIT_MAX, "tol": ORBIT_TOL,
                "state": (name, t, Y)}

    def _no_recovery(self):
        """True when nothing but rate elements joins the probe to ground: at rest every dashpot is
        force-free, so no element can pull the surface back (Maxwell, Burgers). Elastic elements include
        nonlinear ones (dmt, custom laws with an e-dependent part)."""
        net = self.model.network
        if net is None:
            return False
        import networkx as nx
        g = nx.Graph()
        g.add_nodes_from(net.nodes + ["ground"])
        for el in net.elements:
            if el.f0 != 0:
                g.add_edge(el.a, el.b)
        return not nx.has_path(g, net.probe, "ground")

    def _sample_times(self, t_a, N):
        return t_a + np.arange(int(N * self.spp) + 1) * (self.period / self.spp)

    def _samples(self, machine, samples, times):
        obs, contact = samples["obs"], samples["contact"]
        modes, node_names, nodes = samples["modes"], samples["node_names"], samples["nodes"]
        ts = {"t": times, "tip": obs[OI["tip"]], "surface": obs[OI["surface"]], "force": obs[OI["F_ts"]],
              "reaction": obs[OI["R_c"]], "gap": obs[OI["gap"]], "contact": contact.astype(float)}
        for i in range(machine.n):
            ts[f"z{i + 1}"] = modes[i]
        for i in range(machine.n):
            ts[f"v{i + 1}"] = modes[machine.n + i]
        if nodes is not None:
            for j, nd in enumerate(node_names):
                if nd != self.model.network.probe:
                    ts[f"x_{nd}"] = nodes[j]
        peaks = {}
        for key, which in (("max_force", "F_ts"), ("max_reaction", "R_c"), ("max_indentation", "indentation")):
            vals = obs[OI[which]]
            if which == "R_c":
                vals = vals[contact] if contact.any() else np.zeros(1)
            best = float(np.max(vals)) if vals.size else 0.0
            refined = samples["peaks"].get(OI[which], np.nan)
            if np.isfinite(refined):
                best = max(best, float(refined))
            peaks[key] = best
        if not contact.any():
            peaks["max_reaction"] = 0.0
        peaks["max_indentation"] = max(peaks["max_indentation"], 0.0)
        peaks["min_reaction_in_contact"] = float(np.min(obs[OI["R_c"]][contact])) if contact.any() else 0.0
        return ts, peaks

    # ---------------------------------------------------------------- setpoint targeting
    def z_c_for_setpoint(self, target, z_guess=None, xtol=None, z_second=None, warm=False, ftol=1e-7,
                         results=None, budget=None):
        """Find z_c with A_1/A_01 = target; returns (z_c, number of tapping runs).

        A_1 grows with z_c, and on the repulsive branch A_1 ~ z_c (the tip reaches the surface at the
        bottom of its swing), so d(setpoint)/dz_c ~ 1/A_01: that slope is the model step wherever the
        secant says nothing (the flat free branch above the surface, a non-increasing pair). Every
        step stays inside the bracket found so far (bisection when it would leave it) and inside
        [Z_SEARCH_LOW A_01, Z_SEARCH_HIGH A_01]; at most SETPOINT_RUNS tapping runs, each warm-started
        from the previous orbit. The result's summary says whether the target was reached
        (``setpoint_reached``; a target inside a jump between branches cannot be)."""
        A01 = self.cant.free_amplitude
        if not 0 < target < 1:
            raise SpringnetError(f"setpoint {target:g} must lie strictly between 0 and 1")
        xtol = xtol or 1e-6 * A01
        budget = budget if budget is not None else self.new_budget()
        z_min, z_max = Z_SEARCH_LOW * A01, Z_SEARCH_HIGH * A01
        cache = {}

        def f(zc):
            zc = float(min(max(zc, z_min), z_max))
            if zc not in cache:
                start = self.last_state if (cache or warm) else None
                s, ts = self.tapping(zc, record_samples=results is not None, start=start, budget=budget)
                cache[zc] = s
                if results is not None:
                    results[zc] = (s, ts, self.last_state)
            return zc, cache[zc]["setpoint"] - target

        lo = hi = None                      # bracket: f(lo) < 0 < f(hi)

        def note(z, fz):
            nonlocal lo, hi
            if fz < 0:
                lo = z if lo is None or z > lo else lo
            else:
                hi = z if hi is None or z < hi else hi

        z0, f0 = f(z_guess if z_guess is not None else target * A01)
        note(z0, f0)
        z1 = z_second if z_second is not None else z0 - f0 * A01
        if abs(z1 - z0) < xtol:
            z1 = z0 + (0.02 if f0 < 0 else -0.02) * A01
        z1, f1 = f(z1)
        note(z1, f1)
        while len(cache) < SETPOINT_RUNS and abs(f1) >= ftol:
            if lo is not None and hi is not None and hi - lo < xtol:
                break
            slope = (f1 - f0) / (z1 - z0) if z1 != z0 else 0.0
            if not slope > 0.1 / A01:
                slope = 1.0 / A01           # the repulsive-branch model: the secant says nothing here
            z2 = z1 - f1 / slope
            if lo is not None and hi is not None:
                if not lo < z2 < hi:
                    z2 = 0.5 * (lo + hi)
            elif hi is not None and z2 >= hi:
                z2 = hi - max(abs(f1) * A01, 0.05 * A01)
            elif lo is not None and z2 <= lo:
                z2 = lo + max(abs(f1) * A01, 0.05 * A01)
            z2 = min(max(z2, z_min), z_max)
            if z2 in cache:                 # at a bound of the search, or no progress
                if lo is not None and hi is not None and 0.5 * (lo + hi) not in cache:
                    z2 = 0.5 * (lo + hi)
                else:
                    break
            z2, f2 = f(z2)
            note(z2, f2)
            z0, f0, z1, f1 = z1, f1, z2, f2
        best = min(cache, key=lambda z: abs(cache[z]["setpoint"] - target))
        s = cache[best]
        miss = s["setpoint"] - target
        s["setpoint_error"] = miss
        s["setpoint_reached"] = bool(abs(miss) <= 100 * ftol)
        if not s["setpoint_reached"]:
            if lo is not None and hi is not None and hi - lo < 1e-3 * A01:
                why = (f"A_1 jumps between z_c = {lo * 1e9:.6g} nm (setpoint {cache[lo]['setpoint']:.6g}) and "
                       f"{hi * 1e9:.6g} nm ({cache[hi]['setpoint']:.6g}): the target lies between two branches")
            elif hi is None or lo is None:
                why = (f"no z_c in [{z_min * 1e9:.4g} nm, {z_max * 1e9:.4g} nm] brackets it"
                       if len(cache) < SETPOINT_RUNS else f"not bracketed within {SETPOINT_RUNS} runs")
            else:
                why = f"not reached within {len(cache)} tapping runs"
            s.setdefault("warnings", []).append(
                f"setpoint {target:g} not reached: got {s['setpoint']:.7g} at z_c = {best * 1e9:.6g} nm ({why})")
        if results is not None:
            self.last_state = results[best][2]
        return best, len(cache)


@register
class Tapping(Experiment):
    name = "tapping"
    fields = {
        "z_c": Field("m", None, doc="cantilever rest position above the surface, e.g. 80 nm"),
        "setpoint": Field("", None, doc="A_1/A_01 to reach by adjusting z_c (instead of z_c)"),
        "cantilever": Field(None, None, kind="mapping"),
        "tip": Field(None, None, kind="mapping"),
        "attraction_on_sample": Field(None, False, kind="bool"),
        "solver": Field(None, None, kind="mapping"),
        "steady": Field(None, None, kind="mapping"),
        "samples_per_period": Field("", 400, kind="int"),
    }
    needs_network = False

    def parse(self, raw, file=None):
        p = super().parse(raw, file)
        p["cantilever"] = parse_cantilever(p["cantilever"], file)
        p["tip"] = parse_tip(p["tip"], file)
        p["steady"] = parse_block(p["steady"], STEADY_FIELDS, file=file, context="experiment steady", allow_type=False)
        p["solver"] = parse_solver(p["solver"], file, TAPPING_SOLVER)
        if p["attraction_on_sample"]:
            raise SpringnetError("attraction_on_sample: true is not supported yet (the attraction acts on the tip only)",
                                 file=file, context="experiment tapping")
        if p["z_c"] is None and p["setpoint"] is None:
            raise SpringnetError("give z_c (e.g. 80 nm) or a setpoint (A_1/A_01)", file=file,
                                 context="experiment tapping")
        return p

    def run(self, model, p):
        run = TipRun(model, p["cantilever"], p["tip"], p["solver"], p["steady"], p["samples_per_period"])
        extra = {}
        z_c = p["z_c"]
        if p["setpoint"] is not None:
            found = {}
            z_c, evals = run.z_c_for_setpoint(p["setpoint"], z_guess=z_c, results=found)
            extra = {"setpoint_target": p["setpoint"], "setpoint_runs": evals}
            summary, ts, _ = found[z_c]
        else:
            summary, ts = run.tapping(z_c)
        summary.update(extra)
        summary["compile_time_s"] = run.compile_time
        summary["cantilever"] = p["cantilever"].as_dict()
        summary["tip"] = p["tip"].as_dict()
        backend = summary["solver_stats"]["backend"]
        method = summary["solver_stats"].get("method") or "DOP853"
        info = {"method": (f"{method} (compiled, numba)" if backend == "compiled" else f"solve_ivp {method}"),
                "backend": backend, "stiffness_rate_x_period": run.stiffness(),
                "stiffness_rule": (f"linear-network modes with |rate| x T > {QS_THRESHOLD:g} quasi-static (fast_modes: "
                                   f"auto), then Radau IIA when max|rate| x T > {STIFF_THRESHOLD:g} and no method is given"),
                "fast_modes": summary["solver_stats"]["fast_modes"],
                "rtol": p["solver"].get("rtol"), "events": "contact/release located by root finding (terminal events)",
                "states": _states(model, run.scene), "quadratures": list(QUADRATURES)}
        return Result("tapping", model.name, ts, summary), info


def _extrapolate(X):
    """Reduced-rank extrapolation of the iterates X[0..k] (rows, scaled) to their limit, or None."""
    D = np.diff(X, axis=0)                    # differences, one per row
    G = D @ D.T
    k = G.shape[0]
    try:
        gamma = np.linalg.lstsq(G + 1e-14 * np.trace(G) * np.eye(k), np.ones(k), rcond=None)[0]
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(gamma)) or abs(gamma.sum()) < 1e-300:
        return None
    gamma /= gamma.sum()
    return gamma @ X[:-1]


def _states(model, scene):
    names = [f"z{i + 1}" for i in range(scene.n)] + [f"v{i + 1}" for i in range(scene.n)]
    for ph in scene.phases.values():
        for s in ph.state_names:
            label = f"{s} ({ph.name})"
            names.append(label)
    return names
