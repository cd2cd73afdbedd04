"""Force ramps (force spectroscopy, docs/physics.md §12): the experiment block and its outputs.

The base of the cantilever moves from ``from`` to ``to`` at ``velocity``, dwells, and returns
(``back``); the run is springnet.afm.ramp."""
from __future__ import annotations

from ..afm.ramp import RampRun, schedule
from ..errors import SpringnetError
from ..io.loader import where
from ..results import Result
from .base import MAX_POINTS, SOLVER_KEYS, Experiment, Field, parse_solver, register
from .tapping import CANTILEVER_FIELDS, TIP_FIELDS, parse_cantilever, parse_tip

RAMP_SOLVER = {}                 # rtol: 1e-8 (afm.ramp.RampRun), tightened where the energy balance needs it
MAX_RAMP_DURATION = 1e4          # s: a ramp longer than this (a typo in velocity, usually) is refused
MAX_VELOCITY = 3e8               # m/s: the speed of light (beyond ~1e150 m/s the ramp's times underflow)


@register
class Ramp(Experiment):
    """A force ramp: approach at constant velocity, dwell, retract; the force against base and time."""
    name = "ramp"
    fields = {
        "from": Field("m", required=True, doc="base position where the ramp starts, above the surface, e.g. 30 nm"),
        "to": Field("m", required=True, doc="lowest base position, e.g. -5 nm (below the surface: pushes into it)"),
        "velocity": Field("m/s", 1e-6, doc="speed of the base on approach and retract, e.g. 1 um/s"),
        "dwell": Field("s", 0.0, doc="time the base rests at 'to' before it returns"),
        "back": Field(None, True, kind="bool", doc="retract to 'from' after the dwell (false: approach only)"),
        "dynamic": Field(None, False, kind="bool",
                         doc="keep mode 1's mass and damping (false: massless tip in equilibrium, jumps at snap-in "
                             "and pull-off)"),
        "cantilever": Field(None, None, kind="mapping", fields=CANTILEVER_FIELDS,
                            doc="the cantilever: k (the spring of the ramp); f0 and Q (mode 1) when dynamic"),
        "tip": Field(None, None, kind="mapping", fields=TIP_FIELDS, doc="tip radius and van der Waals attraction"),
        "points": Field("", 2001, kind="int", doc="rows of timeseries.csv, evenly in time (each contact and release "
                                                  "adds two)"),
        "solver": Field(None, None, kind="mapping", fields=SOLVER_KEYS,
                        doc="integrator (solve_ivp; Radau, or DOP853 when dynamic; rtol 1e-8) and work bounds"),
    }
    needs_network = False

    def parse(self, raw, file=None):
        p = super().parse(raw, file)
        ctx = "experiment ramp"

        def refuse(key, problem):
            raise SpringnetError(problem, context=ctx, **where(raw, key, file))

        p["cantilever"] = parse_cantilever(p["cantilever"], file)
        p["tip"] = parse_tip(p["tip"], file)
        p["solver"] = parse_solver(p["solver"], file, RAMP_SOLVER)
        if not p["velocity"] > 0:
            refuse("velocity", f"velocity = {p['velocity']:g} m/s must be positive")
        if p["velocity"] > MAX_VELOCITY:
            refuse("velocity", f"velocity = {p['velocity']:g} m/s is faster than light; springnet accepts at most "
                               f"{MAX_VELOCITY:g} m/s")
        if not p["from"] > p["to"]:
            refuse("to", f"to = {p['to'] * 1e9:.6g} nm must lie below from = {p['from'] * 1e9:.6g} nm "
                         "(the base approaches the sample from above)")
        if p["from"] - p["to"] > 1.0:
            refuse("from", f"the ramp spans {p['from'] - p['to']:g} m; springnet accepts at most 1 m")
        if p["dwell"] < 0:
            refuse("dwell", f"dwell = {p['dwell']:g} s must not be negative")
        duration = (p["from"] - p["to"]) / p["velocity"] * (2 if p["back"] else 1) + p["dwell"]
        if duration > MAX_RAMP_DURATION:
            refuse("velocity", f"the ramp would last {duration:.3g} s (more than the {MAX_RAMP_DURATION:g} s springnet "
                               "accepts); check velocity and dwell")
        if not 2 <= p["points"] <= MAX_POINTS:
            refuse("points", f"points = {p['points']} must lie between 2 and {MAX_POINTS}")
        return p

    def run(self, model, p):
        legs = schedule(p["from"], p["to"], p["velocity"], p["dwell"], p["back"])
        run = RampRun(model, p["cantilever"], p["tip"], legs, dynamic=p["dynamic"], solver=p["solver"],
                      points=p["points"], error_control="rtol" not in p["solver"])
        ts, summary = run.run()
        summary["duration_s"] = legs[-1].t1
        summary["compile_time_s"] = run.compile_time
        summary["cantilever"] = p["cantilever"].as_dict()
        summary["tip"] = p["tip"].as_dict()
        method = run.method
        states = ["z_tip", "v_tip"] if p["dynamic"] else []
        if model.network is not None:
            states += [f"{s} ({name})" for name, ph in (("free", run.sample.free), ("contact", run.sample.loaded
                                                                                    if not p["dynamic"] else run.sample.held))
                       for s in ph.state_names]
        elif not p["dynamic"]:
            states += [f"{s} ({name})" for name, s in (("free", "z_tip"), ("contact", "delta^(3/2)"))
                       if run.phases[name].n]
        info = {"method": f"solve_ivp {method}", "backend": "scipy", "rtol": run.rtol,
                "stiffness_rate_x_period": run.stiffness,
                "events": "contact (snap-in) and release (pull-off) located by root finding (terminal events)",
                "quadratures": ["W_F", "E_dash", "W_vdw", "E_cant"], "states": states}
        result = Result("ramp", model.name, ts, summary)
        return result, info
