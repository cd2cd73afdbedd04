"""Prescribed tip trajectory z_tip = z_c + A sin(2 pi f t) over any model (docs/physics.md §4, paper Fig. 1c)."""
from __future__ import annotations

import time

import numpy as np

from ..afm.cantilever import MAX_AMPLITUDE, Cantilever
from ..afm.observables import DENSE_PER_PERIOD, NEAR_GAP, extra_samples, resolved_period, window_observables
from ..afm.scene import QUADRATURES
from ..errors import SpringnetError
from ..results import Result
from ..io.loader import where
from .base import MAX_POINTS, SOLVER_KEYS, Experiment, Field, parse_solver, register
from .tapping import TAPPING_SOLVER, TIP_FIELDS, TipRun, parse_tip


@register
class Prescribed(Experiment):
    """A prescribed tip trajectory z_tip = z_c + A sin(2 pi f t) over the sample, cycles periods long."""
    name = "prescribed"
    fields = {
        "z_c": Field("m", required=True, doc="centre of the tip trajectory, e.g. 80 nm"),
        "amplitude": Field("m", required=True, doc="amplitude A of the tip trajectory, e.g. 100 nm"),
        "frequency": Field("Hz", required=True, doc="frequency f of the tip trajectory, e.g. 25 kHz"),
        "cycles": Field("", 3, kind="int", doc="drive periods to run"),
        "tip": Field(None, None, kind="mapping", fields=TIP_FIELDS, doc="tip radius and van der Waals attraction"),
        "solver": Field(None, None, kind="mapping", fields=SOLVER_KEYS,
                        doc="integrator (solver keys); backend auto means scipy here"),
        "samples_per_period": Field("", 2000, kind="int", doc="rows of timeseries.csv per period"),
    }
    needs_network = False

    def parse(self, raw, file=None):
        p = super().parse(raw, file)
        p["tip"] = parse_tip(p["tip"], file)
        p["solver"] = parse_solver(p["solver"], file, TAPPING_SOLVER)
        if not p["amplitude"] > 0 or not p["frequency"] > 0 or p["cycles"] < 1:
            bad = next(k for k in ("amplitude", "frequency", "cycles") if not p[k] > (0 if k != "cycles" else 0.5))
            raise SpringnetError("amplitude and frequency must be positive and cycles at least 1",
                                 context="experiment prescribed", **where(raw, bad, file))
        if p["amplitude"] > MAX_AMPLITUDE:
            raise SpringnetError(f"amplitude = {p['amplitude']:g} m is above the {MAX_AMPLITUDE:g} m springnet accepts",
                                 context="experiment prescribed", **where(raw, "amplitude", file))
        if p["samples_per_period"] < 1 or p["cycles"] * p["samples_per_period"] > MAX_POINTS:
            raise SpringnetError(f"cycles x samples_per_period = {p['cycles']} x {p['samples_per_period']} must lie "
                                 f"between 1 and the {MAX_POINTS} samples springnet records",
                                 context="experiment prescribed",
                                 **where(raw, "samples_per_period" if "samples_per_period" in raw else "cycles", file))
        return p

    def run(self, model, p):
        t0 = time.perf_counter()
        # a stand-in cantilever only carries the scales (force k*A, energy) used for tolerances
        cant = Cantilever(k=1.0, f0=p["frequency"], Q=[1.0], free_amplitude=p["amplitude"])
        solver = dict(p["solver"])
        if solver.get("backend", "auto") == "auto":
            solver["backend"] = "scipy"    # a few cycles, and taps from the exact event log
        run = TipRun(model, cant, p["tip"], solver, {"window": p["cycles"]}, p["samples_per_period"],
                     prescribed={"amplitude": p["amplitude"], "frequency": p["frequency"], "cycles": p["cycles"]})
        machine = run._machine(p["z_c"])
        machine.keep_log = True
        stepper = run._stepper(machine)
        name, Y = machine.initial(0.0, np.zeros(0), np.zeros(0))
        T = run.period
        N = p["cycles"]
        nq = len(QUADRATURES)
        q0 = Y[-nq:].copy()
        times = run._sample_times(0.0, N)
        # every cycle also resolved where it changes: samples at each contact and release, and near the surface
        extra = (0.0, T / DENSE_PER_PERIOD, NEAR_GAP * p["amplitude"])
        if stepper.name == "scipy":
            record = []
            name, Y = stepper.advance(name, 0.0, Y, N * T, record=record)
            samples = _scipy_samples(stepper, machine, record, times)
            samples["extra"] = extra_samples(machine, record, *extra)
        else:
            name, Y, samples = stepper.advance_window(name, 0.0, Y, N * T, sample_times=times, track=True,
                                                      extra=extra)
        probe = model.network.probe if model.network is not None else None
        resolved, _lost = resolved_period(machine, samples, times, 0.0, probe)
        obs = window_observables(Y[-nq:] - q0, N, cant, prescribed=True)
        ts, peaks = run._samples(machine, samples, times)
        if stepper.name != "scipy":
            machine.log = _log_from_samples(ts)
        for k in ("z1", "v1"):
            ts.pop(k, None)
        taps = []
        current = None
        for (t, old, new, xs, zt, f) in machine.log:
            if new == "contact":
                current = {"contact_time": t, "approach_surface": xs, "approach_tip": zt}
            elif current is not None:
                current.update({"release_time": t, "retract_surface": xs, "retract_tip": zt})
                taps.append(current)
                current = None
        summary = {k: v for k, v in obs.items()}
        summary.update(peaks)
        summary.update({"z_c": p["z_c"], "cycles": N, "taps": taps, "events": machine.events,
                        "final_surface": float(ts["surface"][-1]),
                        "solver_stats": {"nfev": stepper.nfev, "steps": stepper.steps,
                                         "run_time_s": time.perf_counter() - t0}})
        info = {"method": (f"solve_ivp {p['solver'].get('method')}" if stepper.name == "scipy"
                           else f"{stepper.method} (compiled, numba)"), "backend": stepper.name, "rtol": p["solver"].get("rtol"),
                "taps_from": "event log" if stepper.name == "scipy" else "samples (samples_per_period)",
                "states": [f"{s} ({ph.name})" for ph in run.scene.phases.values() for s in ph.state_names],
                "quadratures": list(QUADRATURES)}
        run.with_notes(summary)
        result = Result("prescribed", model.name, ts, summary)
        result.period = resolved        # every cycle, resolved at its events and near the surface
        return result, info


def _scipy_samples(stepper, machine, record, times):
    from ..afm.observables import refined_max, sample
    from ..afm.scene import OBSERVABLES
    obs, contact, modes, node_names, nodes = sample(machine, record, times)
    peaks = {}
    for which in (0, 1, 6):
        vals = np.where(contact, obs[which], -np.inf) if which == 1 else obs[which]
        if which == 1 and not contact.any():
            continue
        peaks[which] = refined_max(machine, record, times, vals, OBSERVABLES[which])[0]
    return {"obs": obs, "contact": contact, "modes": modes, "node_names": node_names, "nodes": nodes, "peaks": peaks}


def _log_from_samples(ts):
    """Contact and release from the sampled contact flag: the surface and tip at the samples that
    bracket each event on the free side (exact for a surface at rest out of contact)."""
    c = ts["contact"] > 0.5
    log = []
    for i in range(1, c.size):
        if c[i] and not c[i - 1]:
            log.append((ts["t"][i], "free", "contact", ts["surface"][i - 1], ts["tip"][i], ts["force"][i]))
        elif c[i - 1] and not c[i]:
            log.append((ts["t"][i], "contact", "free", ts["surface"][i], ts["tip"][i - 1], ts["force"][i]))
    return log
