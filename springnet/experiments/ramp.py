"""Force ramps (force spectroscopy, docs/physics.md §12): the experiment block and its outputs.

The base of the cantilever moves from ``from`` to ``to`` at ``velocity``, dwells, and returns
(``back``); the run is springnet.afm.ramp."""
from __future__ import annotations

from ..afm.ramp import RampRun, schedule
from ..errors import SpringnetError
from ..io.loader import where
from ..results import Result
from .base import MAX_POINTS, SOLVER_KEYS, Experiment, Field, parse_block, parse_solver, register
from .tapping import CANTILEVER_FIELDS, TIP_FIELDS, parse_cantilever, parse_tip

# the indenter of a ramp over a material (docs/physics.md §14)
INDENTER_FIELDS = {
    "shape": Field(None, required=True, kind="str", choices=("sphere", "cone"), doc="sphere or cone"),
    "R": Field("m", None, doc="a sphere's radius, e.g. 5 um"),
    "half_angle": Field("rad", None, doc="a cone's half-angle (between axis and flank), e.g. 35 deg"),
    "nu": Field("", 0.5, doc="the sample's Poisson ratio, in (-1, 0.5] (0.5: incompressible)"),
}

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
        "indenter": Field(None, None, kind="mapping", fields=INDENTER_FIELDS,
                          doc="a ramp over a material: the indenter, {shape: sphere, R: 5 um, nu: 0.5} or {shape: "
                              "cone, half_angle: 35 deg, nu: 0.5}"),
        "rigid": Field(None, False, kind="bool",
                       doc="a ramp over a material: the tip follows the base (a prescribed indentation, the force "
                           "the sample's); false: the cantilever spring k"),
        "hertz_depth": Field("m", None, doc="a ramp over a material: the Hertz modulus is fitted to the approach up "
                                            "to this indentation (default: half the approach's largest)"),
    }
    needs_network = False

    def parse(self, raw, file=None):
        p = super().parse(raw, file)
        ctx = "experiment ramp"

        def refuse(key, problem):
            raise SpringnetError(problem, context=ctx, **where(raw, key, file))

        p["cantilever"] = parse_cantilever(p["cantilever"], file)
        p["tip_raw"] = p["tip"]
        p["tip"] = parse_tip(p["tip"], file)
        if p["indenter"] is not None:
            p["indenter"] = parse_indenter(p["indenter"], file)
        if p["hertz_depth"] is not None and not p["hertz_depth"] > 0:
            refuse("hertz_depth", f"hertz_depth = {p['hertz_depth']:g} m must be positive")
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
        material = getattr(model, "is_material", False)
        if material or p["indenter"] is not None or p["rigid"] or p["hertz_depth"] is not None:
            return self._indentation(model, p, legs, material)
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

    def _indentation(self, model, p, legs, material):
        """A ramp over a material (docs/physics.md §14): the indenter pressed into its relaxation modulus
        (afm.indentation); the other keys of a network's ramp that do not apply are refused."""
        from ..afm.indentation import IndentationRun, Series
        from ..solver.budget import Budget
        if not material:
            key = next(k for k in ("indenter", "rigid", "hertz_depth") if p[k] not in (None, False))
            raise SpringnetError(f"{key} is for a ramp over a material, but model '{model.name}' is "
                                 + ("a static sample law" if model.network is None else "a network of stiffnesses")
                                 + " (a material's springs give E and its dashpots eta)", key=key)
        if p["indenter"] is None:
            raise SpringnetError(f"model '{model.name}' is a material: a ramp over it needs an indenter, e.g. "
                                 "indenter: {shape: sphere, R: 5 um, nu: 0.5} or {shape: cone, half_angle: 35 deg, "
                                 "nu: 0.5}", key="type")
        if p["dynamic"]:
            raise SpringnetError("dynamic: true is not available for a ramp over a material (its cantilever is "
                                 "quasi-static, or rigid)", key="dynamic")
        if p["tip_raw"]:                               # (a sweep hands an empty one)
            raise SpringnetError("tip: (van der Waals attraction) does not apply to a ramp over a material: the "
                                 "indenter takes no attraction (its shape and size are in indenter:)", key="tip")
        if not p["from"] > 0:
            raise SpringnetError(f"from = {p['from'] * 1e9:.6g} nm must lie above the surface (the base starts "
                                 "out of contact)", key="from")
        sr = model.relaxation_series()
        series = Series(sr["g_inf"], sr["g"], sr["tau"], sr["g_0"])
        budget = Budget(wall_time=p["solver"].get("max_wall_time"))
        run = IndentationRun(series, p["indenter"], p["cantilever"].k, legs, rigid=p["rigid"], points=p["points"],
                             hertz_depth=p["hertz_depth"], budget=budget)
        ts, summary = run.run()
        summary["duration_s"] = legs[-1].t1
        summary["cantilever"] = p["cantilever"].as_dict()
        summary["indenter"] = p["indenter"].as_dict()
        info = {"method": summary["solver_stats"]["method"], "backend": "numpy",
                "states": [f"q_{i + 1} (arm tau = {tau:.6g} s)" for i, tau in enumerate(series.tau)]}
        result = Result("ramp", model.name, ts, summary)
        # F = C E u: C in m^(1/2) for a sphere (u = delta^(3/2)), dimensionless for a cone (u = delta^2)
        for path in ("indenter.C", "parameters.indenter.C"):
            result.summary_hints[path] = "m^(1/2)" if p["indenter"].shape == "sphere" else "1"
        return result, info


def parse_indenter(raw, file=None):
    """The indenter block (INDENTER_FIELDS) as an afm.indentation.Indenter, every problem located at its key."""
    from ..afm.indentation import Indenter
    from ..io.loader import locate
    t = parse_block(raw, INDENTER_FIELDS, file=file, context="experiment indenter", allow_type=False)
    try:
        return Indenter(**t)
    except SpringnetError as err:
        raise locate(err, raw, file, "experiment indenter") from None
