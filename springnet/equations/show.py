"""Human-readable (or LaTeX) account of a model: nodes, elements, states, equations."""
from __future__ import annotations

import sympy as sp

from .derive import derive

SYMBOLIC_LIMIT = 12   # elements; beyond this the numeric elimination is shown


def describe(model, latex: bool = False, numeric: bool = False) -> str:
    spec = model.spec
    lines = [f"model: {spec.name}" + (f" — {spec.description}" if spec.description else "")]
    if spec.reference:
        lines.append(f"reference: {spec.reference}")
    if spec.is_static:
        lines.append(f"static sample law: {spec.tip_force}")
        for k, v in spec.parameters.items():
            lines.append(f"  {k} = {v}")
        return "\n".join(lines)
    net = model.network
    lines.append(f"probe: {net.probe}    nodes: {', '.join(net.nodes)} (+ ground)")
    lines.append("elements:")
    for el in net.elements:
        vals = ", ".join(f"{k}={v:g}" if el.refs[k] in (None, k) else f"{k}={el.refs[k]}={v:g}"
                         for k, v in el.values.items())
        law = el.f0_sym + el.f1_sym * sp.Symbol("v")
        lines.append(f"  {el.index}. {el.label:<12} {el.type:<13} {el.a}-{el.b}   {vals}   f(e, v) = {_fmt(law, latex)}")
    use_numeric = numeric or len(net.elements) > SYMBOLIC_LIMIT
    for phase, what in (("free", "free probe, external force F on it"), ("held", "probe held at u(t), velocity ud")):
        sysm = derive(net, phase, numeric=use_numeric)
        lines.append("")
        lines.append(f"phase {phase} ({what}):")
        lines.append(f"  states: {', '.join(sysm.state_names) or '(none)'}")
        elim = ", ".join(sysm.z_names) or "(none)"
        how = "solved by Newton's method at run time" if sysm.implicit else "eliminated exactly"
        lines.append(f"  algebraic nodes: {elim}" + (f"  [{how}]" if sysm.z_names else ""))
        if sysm.floating:
            for anchor, members in sysm.floating:
                lines.append(f"  floating dashpot cluster {', '.join(members)}: common position x_{anchor} is algebraic")
        for name, d in zip(sysm.state_names, sysm.rhs):
            lines.append(f"  d({name})/dt = {_fmt(d, latex)}")
        if sysm.implicit:
            for g in sysm.residual:
                lines.append(f"  0 = {_fmt(g, latex)}")
        elif sysm.z_explicit:
            for zs, ex in sysm.z_explicit.items():
                lines.append(f"  {zs} = {_fmt(ex, latex)}")
        lines.append(f"  reaction on the probe: R = {_fmt(sysm.outputs['reaction'], latex)}")
    return "\n".join(lines)


def _fmt(expr, latex):
    return sp.latex(expr) if latex else str(expr)
