"""Stress relaxation: the probe is held at 0 until t_step, then at ``displacement`` (docs/physics.md §4)."""
from __future__ import annotations

from .base import MAX_POINTS, SOLVER_KEYS, Experiment, Field, check_step_times, register, with_relaxation_times
from .bench import step_run, step_timeseries, time_grid
from ..results import Result


@register
class Relaxation(Experiment):
    """Stress relaxation: the probe held at 0, stepped to displacement at t_step; the force F(t) to hold it."""
    name = "relaxation"
    fields = {
        "displacement": Field("m", required=True, doc="probe step, e.g. -5 nm"),
        "t_step": Field("s", 0.0, doc="time of the step (the probe is at 0 before)"),
        "duration": Field("s", required=True, doc="length of the run, from t = 0"),
        "points": Field("", 2001, kind="int", maximum=MAX_POINTS, doc="number of sample times"),
        "spacing": Field(None, "linear", kind="str", choices=("linear", "log"),
                         doc="linear, or log: points log-spaced over six decades after t_step"),
        "times": Field("s", None, kind="list", doc="sample times instead of points and spacing"),
        "solver": Field(None, None, kind="mapping", fields=SOLVER_KEYS,
                        doc="integrator of a nonlinear network (solver keys)"),
    }

    def parse(self, raw, file=None):
        return check_step_times(super().parse(raw, file), raw, file, f"experiment {self.name}")

    def run(self, model, p, times=None):
        phase = model.phase("held")
        t = time_grid(p["duration"], p["t_step"], p["points"], times if times is not None else p["times"],
                      p["spacing"])
        u1 = p["displacement"]
        Y, W, info = step_run(phase, [0.0, 0.0], [u1, 0.0], p["t_step"], t, model.solver_options(p),
                              state_scale=max(abs(u1), 1e-12))
        ts = step_timeseries(model, phase, Y, W, t, {"force": "reaction", "surface": "surface"})
        after = t >= p["t_step"]
        F = ts["force"]
        summary = {
            "initial_force": float(F[after][0]) if after.any() else 0.0,
            "final_force": float(F[-1]),
            "relaxed_fraction": float(1 - F[-1] / F[after][0]) if after.any() and F[after][0] != 0 else 0.0,
        }
        with_relaxation_times(model, summary)
        if phase.implicit:
            summary["constraint_residual"] = phase.max_residual
        return Result("relaxation", model.name, ts, summary), info
