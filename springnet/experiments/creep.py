"""Creep: a constant external force on the probe from t_step on (docs/physics.md §4)."""
from __future__ import annotations

from .base import MAX_POINTS, SOLVER_KEYS, Experiment, Field, check_step_times, register
from .bench import step_run, step_timeseries, time_grid
from ..results import Result


@register
class Creep(Experiment):
    """Creep: a constant force on the probe from t_step on; the surface position x(t)."""
    name = "creep"
    fields = {
        "force": Field("N", required=True, doc="applied force, e.g. -35 nN (downward)"),
        "t_step": Field("s", 0.0, doc="time the force is switched on"),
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
        phase = model.phase("free")
        t = time_grid(p["duration"], p["t_step"], p["points"], times if times is not None else p["times"],
                      p["spacing"])
        F = p["force"]
        scale = abs(F) / max(model.static_stiffness_estimate(), 1e-30)
        Y, W, info = step_run(phase, [0.0], [F], p["t_step"], t, model.solver_options(p),
                              state_scale=max(scale, 1e-15))
        ts = step_timeseries(model, phase, Y, W, t, {"surface": "surface", "force": W[0]})
        after = t >= p["t_step"]
        x = ts["surface"]
        summary = {
            "instant_displacement": float(x[after][0]) if after.any() else 0.0,
            "final_displacement": float(x[-1]),
        }
        if phase.implicit:
            summary["constraint_residual"] = phase.max_residual
        return Result("creep", model.name, ts, summary), info
