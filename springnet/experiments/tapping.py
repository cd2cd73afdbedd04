"""Tapping-mode AFM over any model (docs/physics.md §5-§8): the experiment block and its parsing.

The run itself is springnet.afm.tiprun (window loop, steady state, orbit analysis), with
springnet.afm.shooting (Newton on the period map) and springnet.afm.setpoint (the z_c of a setpoint).
"""
from __future__ import annotations

from ..errors import SpringnetError
from ..afm.cantilever import Cantilever, Tip, DEFAULT_Q, DEFAULT_RATIOS
from ..afm.scene import QUADRATURES
from ..afm.tiprun import STIFF_THRESHOLD, TipRun  # noqa: F401 - TipRun is what sweep and prescribed run
from ..results import Result
from ..solver.generic_kernel import QS_THRESHOLD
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


def _states(model, scene):
    names = [f"z{i + 1}" for i in range(scene.n)] + [f"v{i + 1}" for i in range(scene.n)]
    for ph in scene.phases.values():
        for s in ph.state_names:
            label = f"{s} ({ph.name})"
            names.append(label)
    return names
