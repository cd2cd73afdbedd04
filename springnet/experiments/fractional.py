"""Experiments on networks with springpots (docs/physics.md, springpots).

The dynamic experiment and the relaxation and creep of a linear network need no time stepping: K*(w) and
K(s) come from the nodal solve with the springpots' admittances c_alpha s^alpha (network.nodal), the step
responses from the inverse Laplace transform of K(s) x_0 / s and F_0 / (s K(s)) (solver.laplace). Every
other scene integrates states: there each springpot is replaced by a Maxwell ladder (network.ladder) fitted
over the band the scene needs, and the scene runs on that ordinary network. Its summary lists per springpot
the band, the arms and the error reached (``springpots``).

The band of a scene (each springpot's own ``band:`` wins): from a decade below 1/duration (a tip scene in
steady state: 1/(100 T), T its drive period) to the fastest rate the run resolves, FAST_RATE times its fastest sampled rate
(a tip scene: FAST_RATE times its drive frequency, the harmonics of the contact; a bench run: its samples).
"""
from __future__ import annotations

from ..errors import SpringnetError

EXACT = ("dynamic",)                 # exact on any network with springpots
EXACT_IF_LINEAR = ("relaxation", "creep")
FAST_RATE = 1000.0                   # the band's top: this times the scene's drive or sampling rate
SLOW_PERIODS = 100.0                 # a steady tip scene's band starts at 1/(100 T)
SLOW_SPAN = 10.0                     # a transient's band starts a decade below 1/duration (its response at
                                     # t = duration is made of rates down to 1/(2 pi t))


def needs_ladder(model, exp, p=None) -> bool:
    """Whether ``exp`` (parsed keys ``p``) on ``model`` runs on the springpots' ladders. A sweep of ramps does not
    as a whole: each of its ramps runs through the model (experiments.sweep), on a ladder over its own band."""
    net = model.network
    if net is None or not net.springpots:
        return False
    if exp.name == "sweep" and p is not None and (p.get("base_raw") or {}).get("type") == "ramp":
        return False
    return not (exp.name in EXACT or (exp.name in EXACT_IF_LINEAR and net.is_linear))


def scene_band(model, exp, p) -> tuple:
    """(f_lo, f_hi) in Hz: the band of frequencies the scene ``exp`` with parsed keys ``p`` needs."""
    name = exp.name
    if name in ("tapping", "approach"):
        f = p["cantilever"].f_drive
        return f / SLOW_PERIODS, FAST_RATE * f
    if name == "prescribed":
        f = p["frequency"]
        return f / (SLOW_SPAN * max(p.get("cycles") or 1, 1)), FAST_RATE * f
    if name in ("relaxation", "creep"):
        span = p["duration"] - p["t_step"]
        times = p.get("times")
        if times is not None and len(times) > 1:
            import numpy as np
            gaps = np.diff(np.unique(np.asarray(times, dtype=float)))
            finest = float(np.min(gaps[gaps > 0])) if np.any(gaps > 0) else span
        elif p.get("spacing") == "log":
            from .bench import LOG_DECADES
            finest = span * 10.0 ** -LOG_DECADES
        else:
            finest = span / max(int(p.get("points") or 2) - 1, 1)
        return 1.0 / (SLOW_SPAN * span), FAST_RATE / finest
    if name == "ramp":
        span = 2 * abs(p["from"] - p["to"]) / p["velocity"] + (p.get("dwell") or 0.0)
        hi = FAST_RATE * max(int(p.get("points") or 2) - 1, 1) / span
        if p.get("dynamic") and p.get("cantilever") is not None:
            hi = max(hi, FAST_RATE * p["cantilever"].f_drive)
        return 1.0 / (SLOW_SPAN * span), hi
    raise SpringnetError(f"the {name} experiment does not run on networks with springpots yet (their Maxwell "
                         "ladders need one band for all its runs; a sweep of ramps does): run its scenes one by one")


def ladder_spec(model, band):
    """(the ModelSpec whose network has each springpot replaced by its ladder, the summary entries): the ladders
    fitted over each springpot's own band, else ``band``, within its tolerance."""
    from ..network.ladder import fit_ladder, ladder_elements
    from ..io.model import ElementSpec
    net, spec = model.network, model.spec.copy()
    taken = set(net.nodes) | {"ground"}
    ladders = {}
    entries = []
    for el in net.springpots:
        own = el.kind.band
        try:
            lad = fit_ladder(el.values["c_alpha"], el.values["alpha"], own or band, el.kind.tolerance)
        except SpringnetError as err:
            raise SpringnetError(err.problem, file=el.file, line=el.line, context=el.context) from None
        ladders[el.index] = lad
        entries.append({"element": el.label, "between": [el.a, el.b], "alpha": el.values["alpha"],
                        "c_alpha": el.values["c_alpha"], "c_alpha_unit": el.unit("c_alpha"), "band": list(lad.band), "band_from": "element" if own else "scene",
                        "tolerance": lad.tolerance, "error": lad.error, "arms": lad.arms,
                        "equilibrium_spring": lad.k0, "dashpot": lad.c_inf})
    elements = []
    for es in spec.elements:
        if es.index not in ladders:
            elements.append(es)
            continue
        el = next(e for e in net.elements if e.index == es.index)
        for raw in ladder_elements(el.label, es.a, es.b, ladders[es.index], taken, material=net.material):
            taken.update(raw["between"])
            elements.append(ElementSpec(index=len(elements) + 1, type=raw["type"], a=raw["between"][0],
                                        b=raw["between"][1], raw=raw, line=es.line, name=raw["name"], file=es.file))
    for i, es in enumerate(elements, start=1):
        es.index = i
    spec.elements = elements
    return spec, entries


def on_ladders(model, ladder, result, entries):
    """``result`` of a scene run on the ``ladder`` model of ``model``: its summary with the model's parameters
    and, per springpot, its ladder (``springpots``)."""
    result.summary["model_parameters"] = dict(model.network.parameters)
    result.summary["springpots"] = entries
    result.summary_hints.update({f"model_parameters.{k}": u for k, u in model.parameter_units().items()})
    result.summary_hints["springpots.c_alpha"] = None       # (its unit, at its alpha, is c_alpha_unit)
    result.summary["units"] = result.summary_units()
    return result
