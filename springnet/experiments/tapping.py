"""Tapping-mode AFM over any model (docs/physics.md §5-§8): the experiment block and its parsing.

The run itself is springnet.afm.tiprun (window loop, steady state, orbit analysis), with
springnet.afm.shooting (Newton on the period map) and springnet.afm.setpoint (the z_c of a setpoint).
"""
from __future__ import annotations

import copy

from ..errors import SpringnetError
from ..io.loader import line_of, locate, where
from ..afm.cantilever import Cantilever, Tip, DEFAULT_Q, DEFAULT_RATIOS
from ..afm.tiprun import START_CHOICES, STIFF_THRESHOLD, TipRun  # noqa: F401 - TipRun: what sweep, prescribed run
from ..results import Result
from ..solver.generic_data import QS_THRESHOLD
from .base import SOLVER_KEYS, Experiment, Field, parse_block, parse_solver, register

CANTILEVER_FIELDS = {
    "k": Field("N/m", 4.0, doc="stiffness of mode 1"),
    "f0": Field("Hz", 75e3, doc="resonance frequency of mode 1 (also the drive frequency, unless drive_frequency)"),
    "drive_frequency": Field("Hz", None, doc="mode 1's drive frequency (default f0); off resonance the drive force is "
                                          "the one that gives free_amplitude at this frequency"),
    "Q": Field("", None, kind="list", doc="quality factors, one per mode, 1 to 3 modes (default "
               + ", ".join(f"{q:g}" for q in DEFAULT_Q) + ")"),
    "free_amplitude": Field("m", 100e-9, as_list=2, doc="A_01, mode 1's free amplitude (sets the drive force); a list "
                            "[A_01, A_02] is a bimodal drive (the same as free_amplitude_2: A_02)"),
    "free_amplitude_2": Field("m", None, doc="A_02: mode 2 driven too, at its resonance f0 x frequency_ratios[1], "
                              "with the force k_2 A_02 / Q_2 (a bimodal drive; 0 switches its drive off but keeps "
                              "the bimodal observables)"),
    "modes": Field("", None, kind="int", doc="modes simulated, at most the length of Q (default: all of Q)"),
    "frequency_ratios": Field("", None, kind="list", doc="f_i/f0 of the modes (default "
                              + ", ".join(f"{r:g}" for r in DEFAULT_RATIOS) + "; the first is 1)"),
}
TIP_FIELDS = {"R": Field("m", 10e-9, doc="tip radius (van der Waals attraction)"),
              "hamaker": Field("J", 2e-19, doc="Hamaker constant H; 0 switches the attraction off"),
              "a0": Field("m", 0.2e-9, doc="intermolecular distance of the attraction")}
STEADY_FIELDS = {"tol": Field("", 1e-7, doc="relative change of A_1 and E_ts between windows that is steady"),
                 "window": Field("", 10, kind="int", doc="periods per window of the brute-force criterion"),
                 "max_periods": Field("", 4000, kind="int", doc="cap on the periods of a run"),
                 "min_periods": Field("", 0, kind="int", doc="periods to run at least"),
                 "method": Field(None, "shooting", kind="str", choices=("shooting", "brute"),
                                 doc="shooting (Anderson acceleration then Newton on the period map, then windows) "
                                     "or brute (windows only)"),
                 "shooting_warmup": Field("", 3, kind="int", doc="plain periods before shooting starts (before "
                                                                  "Anderson acceleration or Newton)"),
                 "shooting_iterations": Field("", 40, kind="int", doc="cap on the iterations of each shooting phase: "
                                                                      "Anderson's, then Newton's"),
                 "confirm_window": Field("", 5, kind="int", doc="periods per window after a converged shooting"),
                 "start": Field(None, "auto", kind="str", choices=START_CHOICES,
                                doc="shooting's first state: auto, free, repulsive or attractive")}
TAPPING_SOLVER = {"rtol": 1e-9, "backend": "auto"}


def _bimodal_list(raw, file=None):
    """``free_amplitude: [A_01, A_02]`` (a bimodal drive) as free_amplitude and free_amplitude_2."""
    fa = raw.get("free_amplitude")
    line = line_of(raw, "free_amplitude")
    if len(fa) != CANTILEVER_FIELDS["free_amplitude"].as_list:
        raise SpringnetError(f"free_amplitude lists {len(fa)} amplitudes: give one (mode 1) or two (a bimodal drive "
                             "of modes 1 and 2, e.g. [100 nm, 2 nm])", file=file, line=line, context="experiment cantilever")
    if raw.get("free_amplitude_2") is not None:
        raise SpringnetError("free_amplitude lists two amplitudes and free_amplitude_2 is given too: give A_02 once",
                             file=file, line=line, context="experiment cantilever")
    out = copy.copy(raw)          # keeps the line numbers (LineDict)
    out["free_amplitude"], out["free_amplitude_2"] = fa[0], fa[1]
    return out


def parse_cantilever(raw, file=None):
    if isinstance(raw, dict) and isinstance(raw.get("free_amplitude"), list):
        try:
            raw = _bimodal_list(raw, file)
        except SpringnetError as err:          # at the line (or the --set) of free_amplitude
            raise SpringnetError(err.problem, context=err.context, **where(raw, "free_amplitude", file)) from None
    ctx = "experiment cantilever"
    c = parse_block(raw, CANTILEVER_FIELDS, file=file, context=ctx, allow_type=False)
    Q = c["Q"] if c["Q"] is not None else list(DEFAULT_Q)
    if c["modes"] is not None:
        modes, key = c["modes"], "modes"
        if modes > len(Q):
            raise SpringnetError(f"cantilever.modes = {modes} but Q lists only {len(Q)} quality factors "
                                 "(give one Q per mode)", context=ctx, **where(raw, "modes", file))
    else:
        modes, key = len(Q), "Q"
    if modes < 1 or modes > 3:
        said = f"cantilever.modes = {modes}" if key == "modes" else f"cantilever.Q lists {modes} quality factors"
        raise SpringnetError(f"{said} ({modes} modes); 1 to 3 modes are supported", context=ctx, **where(raw, key, file))
    ratios = c["frequency_ratios"] if c["frequency_ratios"] is not None else list(DEFAULT_RATIOS)
    if len(ratios) == len(DEFAULT_RATIOS) - 1 and ratios[0] != 1.0:
        ratios = [1.0] + ratios
    try:
        return Cantilever(k=c["k"], f0=c["f0"], Q=Q[:modes], free_amplitude=c["free_amplitude"], ratios=ratios,
                          drive_frequency=c["drive_frequency"], free_amplitude_2=c["free_amplitude_2"])
    except SpringnetError as err:
        raise locate(err, raw, file, ctx) from None


def parse_tip(raw, file=None):
    t = parse_block(raw, TIP_FIELDS, file=file, context="experiment tip", allow_type=False)
    try:
        return Tip(**t)
    except SpringnetError as err:
        raise locate(err, raw, file, "experiment tip") from None


@register
class Tapping(Experiment):
    """Tapping-mode AFM: the driven cantilever over the sample to its steady state, at z_c or a setpoint."""
    name = "tapping"
    fields = {
        "z_c": Field("m", None, doc="cantilever rest position above the surface, e.g. 80 nm"),
        "setpoint": Field("", None, doc="A_1/A_01 to reach by adjusting z_c (instead of z_c)"),
        "cantilever": Field(None, None, kind="mapping", fields=CANTILEVER_FIELDS,
                            doc="the cantilever's modes and drive"),
        "tip": Field(None, None, kind="mapping", fields=TIP_FIELDS, doc="tip radius and van der Waals attraction"),
        "attraction_on_sample": Field(None, False, kind="bool",
                                      doc="true is refused: the attraction acts on the tip only"),
        "solver": Field(None, None, kind="mapping", fields=SOLVER_KEYS, doc="integrator and work bounds"),
        "steady": Field(None, None, kind="mapping", fields=STEADY_FIELDS,
                        doc="how the steady state is found and confirmed"),
        "samples_per_period": Field("", 400, kind="int", doc="rows of timeseries.csv per period of the last window"),
    }
    requires_one_of = ("z_c", "setpoint")      # at least one of them (a sweep's base: or its vary)
    needs_network = False

    def parse(self, raw, file=None):
        p = super().parse(raw, file)
        p["cantilever"] = parse_cantilever(p["cantilever"], file)
        p["tip"] = parse_tip(p["tip"], file)
        p["steady"] = parse_block(p["steady"], STEADY_FIELDS, file=file, context="experiment steady", allow_type=False)
        p["solver"] = parse_solver(p["solver"], file, TAPPING_SOLVER)
        if p["attraction_on_sample"]:
            raise SpringnetError("attraction_on_sample: true is not supported yet (the attraction acts on the tip only)",
                                 context="experiment tapping", **where(raw, "attraction_on_sample", file))
        if all(p[key] is None for key in self.requires_one_of):
            raise SpringnetError("give z_c (e.g. 80 nm) or a setpoint (A_1/A_01)", context="experiment tapping",
                                 **where(raw, None, file))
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
        stiffness = run.stiffness()
        run.with_notes(summary)
        summary.update(extra)
        summary["compile_time_s"] = run.compile_time
        summary["cantilever"] = p["cantilever"].as_dict()
        summary["tip"] = p["tip"].as_dict()
        backend = summary["solver_stats"]["backend"]
        method = summary["solver_stats"].get("method") or "DOP853"
        info = {"method": (f"{method} (compiled, numba)" if backend == "compiled" else f"solve_ivp {method}"),
                "backend": backend, "stiffness_rate_x_period": stiffness,
                "stiffness_rule": (f"linear-network modes with |rate| x T > {QS_THRESHOLD:g} quasi-static (fast_modes: "
                                   f"auto), then, when max|rate| x T > {STIFF_THRESHOLD:g} and no method is given, ExpDOP853 "
                                   "(a linear network: its linear states propagated exactly) or Radau IIA"),
                "fast_modes": summary["solver_stats"]["fast_modes"],
                "rtol": p["solver"].get("rtol"), "events": "contact/release located by root finding (terminal events)",
                "states": _states(model, run.scene), "quadratures": list(run.scene.quadratures)}
        result = Result("tapping", model.name, ts, summary)
        # the last period resolved at its events and near the surface (afm.observables.resolved_period)
        result.period = getattr(run, "periods", {}).get(z_c, run.last_period)
        return result, info


def _states(model, scene):
    names = [f"z{i + 1}" for i in range(scene.n)] + [f"v{i + 1}" for i in range(scene.n)]
    for ph in scene.phases.values():
        for s in ph.state_names:
            label = f"{s} ({ph.name})"
            names.append(label)
    return names
