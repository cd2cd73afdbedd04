"""One tip scene run at any z_c: the tapping window loop, its steady-state criterion and orbit analysis.

Steady state is declared when A_1 and E_ts change by less than ``steady.tol`` (relative; E_ts against
max(|E_ts|, 1e-3 k_1 A_01^2 / Q_1)) between two successive windows of ``steady.window`` periods; the
observables are those of the final window. Newton shooting (springnet.afm.shooting) finds the orbit
first; at ``steady.max_periods`` or the run's wall-time bound the run stops and says
``steady_state: false`` and why.
"""
from __future__ import annotations

import math
import time

import numpy as np

from .. import progress
from ..errors import SpringnetError
from ..solver.auto import AutoStepper
from ..solver.budget import Budget, WorkLimitExceeded
from ..solver.events import PhaseMachine
from ..solver.methods import EXP as EXACT
from ..solver.generic_data import QS_THRESHOLD, linear_data, reduce_stiff
from ..solver.scipy_path import ScipyStepper
from .cantilever import Cantilever, Tip
from .observables import DENSE_PER_PERIOD, NEAR_GAP, OI, regime, resolved_period, window_observables
from .setpoint import z_c_for_setpoint
from .shooting import shoot

STIFF_THRESHOLD = 1e3     # max |rate| x period above which a run starts stiff: ExpDOP853 (a linear network), else Radau IIA
HARMONIC_BELOW = 0.9      # steady.start auto: the harmonic guess below this z_c / A_01, the free start above
START_CHOICES = ("auto", "free", "repulsive", "attractive")
ORBIT_MAX, ORBIT_TOL = 8, 1e-5   # brute force: orbits of up to 8 drive periods are recognised
JACOBIAN_WITHIN = 0.1     # a continuation reuses the previous orbit's Jacobian within this z_c distance (x A_01)
NEAR_ORBIT = 1e-2         # ... and starts Newton at once (no plain periods) within this one (x A_01): farther, the
#                           amplitude-scaled start's fast transients cost Newton more than three plain periods
QP_MAX_WINDOW = 1000      # bimodal drive: the window holds whole periods of both drives if some N <= this does
QP_EXACT = 1e-9           # ... to this fraction of a mode-2 period per mode-2 period (N r an integer to 1e-9 N r)
QP_MIN_WINDOW = 100       # ... else (an irrational ratio) at least this many mode-1 periods, the leakage stated


def quasi_periodic_window(ratio: float, at_least: int = 1) -> dict:
    """The averaging window of a two-frequency drive (docs/physics.md §10): the smallest N >= at_least of
    mode-1 drive periods holding a whole number of mode-2 drive periods (ratio = f_d2 / f_d1; 6.27: N = 100,
    627 mode-2 periods), the drive state then repeating every window; when no N <= QP_MAX_WINDOW does, N =
    max(at_least, QP_MIN_WINDOW) and ``leakage`` the fraction of a mode-2 period left over, per mode-2 period
    in the window (the projections' relative error is of that order)."""
    for N in range(max(1, at_least), QP_MAX_WINDOW + 1):
        x = N * ratio
        if abs(x - round(x)) <= QP_EXACT * x and round(x) >= 1:
            return {"window_periods": N, "mode2_window_periods": float(round(x)), "leakage": 0.0,
                    "frequency_ratio": ratio}
    N = max(at_least, QP_MIN_WINDOW)
    x = N * ratio
    return {"window_periods": N, "mode2_window_periods": x, "leakage": abs(x - round(x)) / x, "frequency_ratio": ratio}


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
        self.notes = []                       # what the run chose in place of what it could not do (warnings)
        t0 = time.perf_counter()
        self.bimodal = bool(cantilever.bimodal) and not prescribed
        self.scene = model.scene(0 if prescribed else cantilever.modes, prescribed=bool(prescribed),
                                 bimodal=self.bimodal)
        self.compile_time = time.perf_counter() - t0

    @property
    def period(self):
        return 1.0 / (self.prescribed["frequency"] if self.prescribed else self.cant.f_drive)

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
            backend = "compiled" if available() and requested in (None, "DOP853", "Radau", EXACT) else "scipy"
            if backend == "scipy" and requested in (None, "DOP853", "Radau"):
                self._note("the compiled backend is unavailable (numba cannot be imported): solver.backend auto runs "
                           "on scipy's solve_ivp instead, far slower (pip install numba)")
        if backend not in ("compiled", "scipy"):
            raise SpringnetError(f"solver.backend '{backend}' is unknown (known: auto, compiled, scipy)")
        if backend == "compiled":
            from ..solver.compiled import CompiledStepper
            qs = self._quasi_static("compiled")
            stiff = requested is None and self.stiffness(after_fast_modes=qs) > STIFF_THRESHOLD

            def make(method, steps_per_period=None):
                st = CompiledStepper(machine, rtol=rtol, atol=atol, max_step=max_step, method=method, fast_modes=qs,
                                     budget=budget, steps_per_period=steps_per_period)
                self.compile_time += st.load_time
                return st
        else:
            if requested == EXACT:
                raise SpringnetError(f"solver.method {EXACT} needs the compiled backend (numba)")
            if self._quasi_static("scipy"):
                raise SpringnetError("solver.fast_modes: quasi-static needs the compiled backend (numba)")
            stiff = requested is None and self.stiffness() > STIFF_THRESHOLD

            def make(method, steps_per_period=None):
                return ScipyStepper(machine, method=method, rtol=rtol, atol=atol, max_step=max_step, budget=budget,
                                    steps_per_period=steps_per_period)
        first = "DOP853"
        if backend == "compiled" and requested is None and stiff and self._exact_ok(machine, qs):
            first, stiff = EXACT, False        # a stiff linear network: its linear states propagated exactly
        if requested is None and not stiff:
            return AutoStepper(make, first)    # DOP853, handed over to Radau IIA where the run turns stiff
        return make(requested or "Radau")

    def _exact_ok(self, machine, fast_modes) -> bool:
        """Whether ExpDOP853 can run this scene: a linear network whose phases have safe exact blocks
        (solver.expdop853); otherwise a stiff sample runs on Radau IIA."""
        from ..solver.expdop853 import Unavailable, check
        if self.bimodal:
            return False                       # its Lawson modes carry mode 1's drive only
        try:
            check(self.model, machine, fast_modes)
            return True
        except Unavailable:
            return False

    def _default_max_step(self) -> float:
        """T/50. (The compiled integrator also learns a step cap just below the size where a lightly
        damped high mode makes DOP853 alternate accept/reject: 40 -> ~10 rejections per period.)"""
        return self.period / 50

    def _quasi_static(self, backend="compiled") -> bool:
        """solver.fast_modes: "auto" (default), "integrate" or "quasi-static".

        quasi-static: a linear network's modes faster than QS_THRESHOLD/T (3e6/T) follow their input to
        second order, and entering the free phase they relax at once with their surface move, its van der
        Waals work and its dissipation accounted for (solver.generic_data.reduce_stiff); no arm is
        dropped, the rest runs on DOP853. integrate: every mode integrated (when stiff, ExpDOP853 on a
        linear network that allows it, else Radau IIA; _stepper).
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
        faster than QS_THRESHOLD/T follow their input quasi-statically (solver.generic_data.reduce_stiff)."""
        if after_fast_modes and self._reducible():
            rates = [r for r in self._rates() if r * self.period <= QS_THRESHOLD]
            return max(rates, default=0.0) * self.period
        return max(self._rates(), default=0.0) * self.period

    def _rates(self):
        """The sample's rates at rest (Model.rest_rates over the held and free phases); a phase without them
        is left out, said in ``self.notes``."""
        if getattr(self, "_rate_list", None) is not None:
            return self._rate_list
        rates, problems = self.model.rest_rates(("held", "free")) if self.model.network is not None else ([], [])
        for p in problems:
            self._note(f"{p}: the rates that choose the integrator leave that phase out")
        self._rate_list = rates
        return rates

    def _note(self, text):
        """A warning of every run of this TipRun (its summary's ``warnings``), said once."""
        if text not in self.notes:
            self.notes.append(text)

    def with_notes(self, summary: dict) -> dict:
        """``summary`` with this TipRun's notes among its ``warnings``."""
        warnings = summary.setdefault("warnings", [])
        warnings += [w for w in self.notes if w not in warnings]
        return summary

    def resolution(self) -> float:
        """The integration's resolution of a mode deflection (m): its absolute tolerance, ``solver.atol`` or
        ``solver.rtol`` x the modes' position scale (A_01). An amplitude not above it has no phase
        (afm.observables.resolved_phase)."""
        if "atol" in self.solver:
            return float(self.solver["atol"])
        return float(self.solver.get("rtol", 1e-9)) * float(self._scales()["modes"][0])

    def _scales(self):
        T = self.period
        A = self.prescribed["amplitude"] if self.prescribed else self.cant.free_amplitude
        n = self.scene.n
        w = 2 * math.pi / T
        Es = self.cant.k * A ** 2 / self.cant.Q[0]
        modes = np.concatenate([np.full(n, A), np.full(n, A * w)])
        q = [A * T, A * T, Es, Es, Es, Es * T, T, Es, Es, Es]
        if self.bimodal:
            q += [A * T, A * T, Es * T, Es, Es, Es]           # scene.QUADRATURES_2
        q = np.array(q) * 1e-2
        return {"modes": modes, "net": 1e-2 * A, "q": q}

    def initial(self, machine, z_c=None, guess=None):
        """Mode 1's free steady state z_1 = A01 sin(w t) (docs/physics.md §7); with ``guess`` ("repulsive" or
        "attractive"), for shooting, a harmonic estimate of the tapping orbit instead: A = z_c and the
        phase lag of a conservative interaction, sin(phi) = A/A01, below 90 degrees (repulsive) or
        above (attractive)."""
        n = self.scene.n
        z = np.zeros(n)
        v = np.zeros(n)
        if n:
            A01, w = self.cant.free_amplitude, self.cant.omega_drive
            if guess and z_c is not None and 0 < z_c < A01:
                A = z_c
                phi = math.asin(A / A01)
                if guess == "attractive":
                    phi = math.pi - phi
                z[0], v[0] = A * math.cos(phi), A * w * math.sin(phi)   # z_1 = A cos(w t - phi)
            else:
                # z_1 = A01 cos(w t - phi_0), phi_0 the free lag (90 deg at resonance: A01 sin(w t))
                phi0 = self.cant.free_phase
                z[0], v[0] = A01 * math.cos(phi0), A01 * w * math.sin(phi0)
            if self.bimodal:
                # mode 2's free steady state at its resonance: z_2 = A02 sin(w_2 t) (docs/physics.md §10)
                z[1], v[1] = 0.0, self.cant.free_amplitude_2 * self.cant.omega_drive_2
        return machine.initial(0.0, z, v)

    def predicted(self, state, A_prev, A_pred, turn=0.0):
        """A continuation's start: the previous orbit's state with its modes scaled to the predicted amplitude
        A_pred (the sample's states as they were); unchanged unless both amplitudes are positive. ``turn``
        (rad): mode 1's state at the section turned by the predicted change of phi_1 too (z_1 = A cos(w t -
        phi_1): at t = k T, (z_1, v_1 / w) = A (cos phi_1, sin phi_1))."""
        name, Y = state
        Y = Y.copy()
        if A_prev > 0 and A_pred > 0 and np.isfinite(A_pred):
            Y[:2 * self.scene.n] *= A_pred / A_prev
            if turn and np.isfinite(turn) and self.scene.n:
                n, w = self.scene.n, self.cant.omega_drive
                z, u = Y[0], Y[n] / w
                c, s = math.cos(turn), math.sin(turn)
                Y[0], Y[n] = z * c - u * s, (u * c + z * s) * w
        return name, Y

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
        self.start_kind = start
        return self.initial(machine, z_c, None if start == "free" else start)

    def continues(self, z_c, z_prev, prev) -> bool:
        """Whether a run at ``z_c`` may start from the orbit of a run at ``z_prev`` (its summary ``prev``) and
        reach the orbit a cold start reaches (a z_c sweep's continuation, docs/numerics.md): both where the
        cold start is the harmonic estimate of the repulsive branch (steady.start auto or repulsive, below
        HARMONIC_BELOW A_01, shooting, a sample with recovery, one drive), the previous orbit steady and
        repulsive, and the two within JACOBIAN_WITHIN A_01. Near grazing, where the cold start's own free
        start decides between coexisting branches, every point starts cold."""
        A01 = self.cant.free_amplitude
        return (str(self.steady.get("start", "auto")) in ("auto", "repulsive")
                and self.steady.get("method", "shooting") == "shooting" and not self.bimodal
                and not self._no_recovery() and 0 < z_c < HARMONIC_BELOW * A01 and 0 < z_prev < HARMONIC_BELOW * A01
                and abs(z_c - z_prev) <= JACOBIAN_WITHIN * A01 and bool(prev.get("steady_state"))
                and prev.get("regime") == "repulsive" and prev.get("amplitude", 0) > 0)

    # ---------------------------------------------------------------- tapping
    last_jacobian = None        # (z_c, phase at the section, J, Floquet multiplier) of the last converged shooting
    last_state = None
    last_z_c = None             # the z_c of last_state's run
    show_status = True          # a status line on a terminal (a sweep shows its bar instead)

    def tapping(self, z_c, record_samples=True, start=None, budget=None, confirm=True):
        """The steady state at ``z_c``: (summary, timeseries). ``confirm`` False (a setpoint search's intermediate
        run, docs/numerics.md): where shooting converges, its orbit's own period is the result, with no
        confirmation window and no samples (``steady_method`` says so); it is never a point's final result."""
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
        # a two-frequency drive is quasi-periodic: no period map to shoot on; windows of whole periods of both
        # drives decide the steady state (docs/physics.md §10)
        use_shooting = self.steady.get("method", "shooting") == "shooting" and not self.bimodal
        qp = None
        if self.bimodal:
            qp = quasi_periodic_window(self.cant.omega_drive_2 / self.cant.omega_drive, at_least=N)
            N = qp["window_periods"]
            max_p = max(max_p, N)
        t = 0.0
        periods = 0
        self._status = progress.Status(f"{self.model.name}: tapping at z_c = {z_c * 1e9:.5g} nm") if self.show_status \
            else None
        self.start_kind = None
        if start is not None and start[1].size == machine.phase(start[0]).size(machine.n):
            name, Y = start[0], start[1].copy()         # continuation from a nearby orbit
            self.start_kind = "continuation"
        elif use_shooting:
            name, Y = self._start(machine, z_c)
        else:
            name, Y = self.initial(machine, z_c)
        nq = len(self.scene.quadratures)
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
        # no elastic path from the probe to ground (Maxwell, Burgers): every contact yields the sample further,
        # so no orbit with contact exists; the first window with contact says so (no shooting for one)
        no_orbit = self._no_recovery()
        if use_shooting and not no_orbit:
            # from the free start the physical transient leads (no Anderson extrapolation across branches)
            reuse = None
            near = False
            last_j = getattr(self, "last_jacobian", None)
            if self.start_kind == "continuation" and last_j is not None \
                    and abs(z_c - last_j[0]) <= JACOBIAN_WITHIN * self.cant.free_amplitude:
                reuse = last_j[1:]            # a nearby orbit's Jacobian (springnet.afm.shooting)
                near = abs(z_c - last_j[0]) <= NEAR_ORBIT * self.cant.free_amplitude
            name, t, Y, shooting = shoot(self, machine, stepper, name, t, Y,
                                         accelerate=self.start_kind in ("repulsive", "attractive"), prior=reuse,
                                         near=near)
            J_end = shooting.pop("jacobian", None)
            self.last_jacobian = (z_c, *J_end) if J_end is not None else None
            periods += shooting["periods"]
            converged_once = shooting["converged"]
            if shooting.get("unstable_orbit"):
                # docs/physics.md §7: from the free steady state; a continuation (approach curves, §11) from
                # the state it was given, so that it stays on its branch
                name, Y = (start[0], start[1].copy()) if self.start_kind == "continuation" \
                    else self.initial(machine, z_c)
            orbit_obs = shooting.pop("orbit_observables", None)
            if converged_once and orbit_obs is not None:
                prev = orbit_obs        # the orbit's own period: the first window is compared with it
        prev_ok_possible = not converged_once      # after shooting, the first window has nothing to compare to
        unconfirmed = not confirm and converged_once and prev is not None and not self.bimodal
        if unconfirmed:            # the orbit's own period is the result (an intermediate run): no window
            obs, steady, N = dict(prev), True, 1
        elif converged_once:
            N = int(self.steady.get("confirm_window", 5))   # on the orbit: short windows confirm it
        while not unconfirmed:
            # the last window is recorded: when it is expected to confirm, or at the period or time bound
            final = converged_once or no_orbit or periods + N >= max_p or budget.elapsed > 0.8 * budget.wall_time
            Y[-nq:] = 0.0           # quadratures restart every window: their error control stays relative
            q0 = Y[-nq:].copy()
            t_a = t
            times = self._sample_times(t_a, N) if (final and record_samples) else None
            # the window's last period is also resolved where it changes: samples at every contact and
            # release and near the surface (they never change the steps taken)
            extra = (t_a + (N - 1) * T, T / DENSE_PER_PERIOD, NEAR_GAP * self.cant.free_amplitude) \
                if times is not None else None
            try:
                name, Y, samples = stepper.advance_window(name, t, Y, t + N * T, sample_times=times,
                                                          track=times is not None, extra=extra)
            except WorkLimitExceeded as err:
                if err.kind != "wall_time" or obs is None:
                    raise
                stopped = err            # the time bound: report the last whole window
                budget.hit = err.problem
                samples = None
                break
            t = t_a + N * T
            periods += N
            obs = window_observables(Y[-nq:] - q0, N, self.cant, mode2_periods=qp and qp["mode2_window_periods"],
                                     resolution=self.resolution())
            history.append((periods, obs["amplitude"], obs["dissipated_energy"]))
            if self._status is not None and prev is not None:
                change = abs(obs["amplitude"] - prev["amplitude"]) / max(abs(obs["amplitude"]), 1e-300)
                self._status.update(f"{periods} periods, change per window {change:.1e} in A_1 (tolerance {tol:g})")
            if prev is not None:
                dA = abs(obs["amplitude"] - prev["amplitude"]) / max(abs(obs["amplitude"]), 1e-300)
                dE = abs(obs["dissipated_energy"] - prev["dissipated_energy"]) / max(abs(obs["dissipated_energy"]), floor)
                changes = (dA, dE)
                ok = dA < tol and dE < tol and periods >= min_p
                if qp is not None:          # mode 2's amplitude too (against 1e-3 A_01: A_02 may be 0)
                    dA2 = abs(obs["amplitude_2"] - prev["amplitude_2"]) / max(abs(obs["amplitude_2"]),
                                                                               1e-3 * self.cant.free_amplitude)
                    qp["last_rel_change_amplitude_2"] = dA2
                    ok = ok and dA2 < tol
            else:
                ok = False
            prev = obs
            if final and (ok or periods + N > max_p or budget.elapsed > 0.8 * budget.wall_time
                          or (no_orbit and obs["contact_fraction"] > 0)):
                if orbit is None and not shooting.get("converged") and budget.elapsed < 0.8 * budget.wall_time \
                        and not self.bimodal:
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
        if self._status is not None:
            self._status.close()
        summary = dict(obs)
        summary.update({"z_c": z_c, "steady_state": bool(steady), "periods": periods, "window_periods": N,
                        "steady_tol": tol, "last_rel_change_amplitude": changes[0],
                        "last_rel_change_dissipation": changes[1], "events": machine.events,
                        "max_chatter_run": machine.max_chatter_run,
                        "steady_method": ("Newton shooting on the period map, unconfirmed (an intermediate run of a "
                                          "setpoint search: no window)" if unconfirmed else
                                          "Newton shooting on the period map, confirmed by the window criterion"
                                          if shooting.get("used") else
                                          "brute force (window criterion; a bimodal drive is quasi-periodic: no "
                                          "shooting)" if self.bimodal else "brute force (window criterion)"),
                        "shooting": {k: v for k, v in shooting.items() if k != "used"},
                        "budget": budget.as_dict()})
        if orbit is not None:
            summary["orbit"] = orbit
        summary["orbit_period"] = (1 if orbit is None else orbit["period"]) if steady else None
        if qp is not None:
            summary["orbit_period"] = None
            summary["quasi_periodic"] = dict(
                qp, criterion=(f"relative change of A_1, A_2 and E_ts below {tol:g} between successive windows of "
                               f"{N} mode-1 drive periods ({qp['mode2_window_periods']:.6g} mode-2 drive periods)"),
                window=("whole periods of both drives" if not qp["leakage"] else
                        f"no whole number of mode-2 periods within {QP_MAX_WINDOW} mode-1 periods: leakage "
                        f"{qp['leakage']:.2g} of a mode-2 period per mode-2 period"))
        if orbit is not None and orbit["period"] is None:
            summary["orbit_note"] = (f"no periodic orbit of up to {ORBIT_MAX} drive periods: irregular tapping "
                                     f"(contact and release events per period over the last {2 * ORBIT_MAX}: "
                                     f"{orbit['events_per_period']}); the observables are those of the last window")
        if getattr(stepper, "switch", None):
            summary["method_switch"] = stepper.switch
        if not steady:
            bound = (budget.describe()          # the run's, a point's or the whole sweep's
                     if budget.elapsed > 0.8 * budget.wall_time or stopped is not None else f"{max_p} periods")
            summary["steady_state_note"] = (
                f"no steady state within {bound} (relative changes {changes[0]:.3g} in A_1, "
                f"{changes[1]:.3g} in E_ts per {N}-period window, tolerance {tol:g})"
                + ("; a sample without recovery keeps yielding" if self._no_recovery() else ""))
            if budget.hit is None and bound != f"{max_p} periods":
                budget.hit = summary["steady_state_note"]
                summary["budget"] = budget.as_dict()
        ts = {}
        self.last_period = None
        if record_samples and samples is not None:
            ts, peaks = self._samples(machine, samples, self._sample_times(t - N * T, N))
            self._keep_period(z_c, machine, samples, self._sample_times(t - N * T, N), t - T, summary)
            summary.update(peaks)
            if self.model.network is not None and ts["t"].size > 1:
                summary["surface_drift_per_period"] = float(ts["surface"][-1] - ts["surface"][0]) / N
        # the branch (AFM regimes): the sign of the oscillating virial, mode 1's mean deflection over the window
        # from its uniform samples (the trapezoidal mean of a smooth periodic function: far below the amplitude)
        z1 = ts.get("z1") if ts else None
        mean_z1 = float((np.sum(z1) - 0.5 * (z1[0] + z1[-1])) / (z1.size - 1)) \
            if z1 is not None and z1.size > 1 else None
        summary["regime"] = regime(obs, self.cant.k, mean_z1)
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
        summary["history"] = [{"periods": n, "amplitude": A, "dissipated_energy": E} for n, A, E in history]
        self.with_notes(summary)
        self.last_state = (name, Y.copy())
        self.last_confirmed = not unconfirmed      # False: an unconfirmed intermediate run (confirm=False)
        self.last_z_c = z_c
        self.last_amplitude = summary.get("amplitude")
        return summary, ts

    last_period = None          # the resolved last period of the last tapping run (resolved_period)
    KEEP_PERIODS = 64           # resolved periods kept by z_c (a setpoint search's runs)

    def _keep_period(self, z_c, machine, samples, times, t_from, summary):
        """The last period of the recorded window, resolved (springnet.afm.observables.resolved_period),
        as ``self.last_period`` and in ``self.periods[z_c]`` (the last KEEP_PERIODS runs)."""
        if "extra" not in samples:
            return
        probe = self.model.network.probe if self.model.network is not None else None
        table, lost = resolved_period(machine, samples, times, t_from, probe)
        if lost:
            summary.setdefault("warnings", []).append(
                f"the resolved period misses {lost} of its extra samples (buffer full)")
        self.last_period = table
        periods = self.__dict__.setdefault("periods", {})
        periods.pop(z_c, None)
        periods[z_c] = table
        while len(periods) > self.KEEP_PERIODS:
            periods.pop(next(iter(periods)))

    def z_c_for_setpoint(self, target, **kw):
        """The z_c at which A_1/A_01 = target (springnet.afm.setpoint); returns (z_c, tapping runs)."""
        return z_c_for_setpoint(self, target, **kw)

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
        from ..network.graph import Graph
        g = Graph()
        for n in net.nodes + ["ground"]:
            g.add_node(n)
        for el in net.elements:
            if el.f0 != 0:
                g.add_edge(el.a, el.b)
        return "ground" not in g.component(net.probe)

    def _sample_times(self, t_a, N):
        """The regular grid of a window of N periods from t_a, its last sample at the window's end
        t_a + N T exactly (a rounded k T/spp past the end would never be recorded: a row of zeros)."""
        times = t_a + np.arange(int(N * self.spp) + 1) * (self.period / self.spp)
        times[-1] = t_a + N * self.period
        return times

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
