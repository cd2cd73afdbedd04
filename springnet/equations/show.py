"""Human-readable (or LaTeX) account of a model: nodes, elements with their values and laws, states,
equations. Values are printed with their units (``k = 7.5 N/m``), in aligned columns; every symbol of
the equations stands for one thing (the reaction on the probe is ``F_R``, never a parameter's name)."""
from __future__ import annotations

import sympy as sp

from ..io.units import parameter_text
from ..network.dimensions import parameter_units
from ..network.elements import V_SYM
from ..network.graph import own_symbol
from .derive import derive

SYMBOLIC_LIMIT = 12   # elements; beyond this the numeric elimination is shown
REACTION = "F_R"      # the network's reaction on the probe (R_c of docs/physics.md in contact)
DIGITS = 6            # significant digits of a value


def describe(model, latex: bool = False, numeric: bool = False) -> str:
    spec = model.spec
    lines = [f"model: {spec.name}" + (f" — {spec.description}" if spec.description else "")]
    if spec.reference:
        lines.append(f"reference: {spec.reference}")
    if spec.is_static:
        lines.append(f"static sample law: {spec.tip_force}")
        lines += _columns([[name, f"= {text}"] for name, text in _static_values(spec)])
        return "\n".join(lines + _static_law_lines(spec, latex))
    net = model.network
    use_numeric = numeric or len(net.elements) > SYMBOLIC_LIMIT
    # a springpot has no finite set of states: no phase equations (K(s) exactly; time-domain scenes a ladder)
    systems = {} if net.springpots else {phase: derive(net, phase, numeric=use_numeric) for phase in ("free", "held")}
    names = _Names(net, systems.values())
    units = parameter_units(net, spec)
    lines.append(f"probe: {net.probe}    nodes: {', '.join(net.nodes)} (+ ground)")
    if net.material:
        lines.append("material: every element gives a modulus (E in Pa, eta in Pa*s); the network per unit area and "
                     "length, its reaction a stress (Pa) per unit strain (docs/physics.md §14)")
    lines.append("elements:")
    lines += _columns([[f"{el.index}.", el.label, el.type, f"{el.a}-{el.b}", _element_values(spec, el, units)]
                       for el in net.elements])
    lines.append("laws f(e, v) (e = x_a - x_b, v = de/dt):")
    lines += _columns([[f"{el.index}.", el.label, _springpot_law(el, spec, numeric, latex) if el.is_fractional
                        else f"f = {names.fmt(_law(el, numeric), latex)}"] for el in net.elements])
    if net.springpots:
        lines += ["", "springpots (no finite set of states): the dynamic experiment and the relaxation and creep of a "
                      "linear network use K(s) with c_alpha s^alpha exactly (inverse Laplace transform); every other "
                      "scene replaces each springpot by a ladder of Maxwell arms fitted over the band it needs "
                      "(summary.json: springpots)"]
    for phase, sysm in systems.items():
        inputs = [names.fmt(w, False) for w in sysm.inputs]
        what = f"free probe, external force {inputs[0]} on it" if phase == "free" else \
            f"probe held at {inputs[0]}(t), velocity {inputs[1]}"
        lines += ["", f"phase {phase} ({what}; {names.reaction}: the network's reaction on the probe):"]
        lines += _phase_lines(sysm, names, latex)
    return "\n".join(lines + _relaxation_lines(model))


def _relaxation_lines(model) -> list[str]:
    """The relaxation function of a linear network in closed form (a Prony series, Model.relaxation_series):
    the material's relaxation modulus E(t) in Pa, or the network's G(t) in N/m; nothing for a nonlinear one."""
    from ..errors import SpringnetError
    if not model.network.is_linear:
        return []
    try:
        s = model.relaxation_series()
    except SpringnetError:
        return []
    material = model.network.material
    name, unit, vunit = ("E(t)", "Pa", "Pa*s") if material else ("G(t)", "N/m", "N*s/m")
    terms = [parameter_text(s["g_inf"], unit, DIGITS)] if s["g_inf"] or not s["g"] else []
    terms += [f"{parameter_text(g, unit, DIGITS)} exp(-t/{parameter_text(tau, 's', DIGITS)})"
              for g, tau in zip(s["g"], s["tau"])]
    if s["g_0"]:
        terms.append(f"{parameter_text(s['g_0'], vunit, DIGITS)} delta(t)")
    what = "relaxation modulus" if material else "relaxation function (reaction per unit probe step)"
    return ["", f"{what}:", f"  {name} = " + " + ".join(terms)]


def _phase_lines(sysm, names, latex) -> list[str]:
    fmt = names.fmt
    states = [fmt(y, False) for y in sysm.y]
    lines = [f"  states: {', '.join(states) or '(none)'}"]
    elim = ", ".join(fmt(z, False) for z in sysm.z) or "(none)"
    how = "solved by Newton's method at run time" if sysm.implicit else "eliminated exactly"
    lines.append(f"  algebraic nodes: {elim}" + (f"  [{how}]" if sysm.z_names else ""))
    for anchor, members in sysm.floating:
        lines.append(f"  floating dashpot cluster {', '.join(members)}: common position x_{anchor} is algebraic")
    rows = [[f"d({name})/dt", f"= {fmt(d, latex)}"] for name, d in zip(states, sysm.rhs)]
    if sysm.implicit:
        rows += [["0", f"= {fmt(g, latex)}"] for g in sysm.residual]
    elif sysm.z_explicit:
        rows += [[fmt(zs, False), f"= {fmt(ex, latex)}"] for zs, ex in sysm.z_explicit.items()]
    rows.append([names.reaction, f"= {fmt(sysm.outputs['reaction'], latex)}"])
    return lines + _columns(rows, sep=" ")


def _springpot_law(el, spec, numeric, latex) -> str:
    """F = c_alpha D^alpha (x_a - x_b): the Caputo derivative of order alpha of the extension, from rest."""
    c = f"{el.values['c_alpha']:.{DIGITS}g}" if numeric else (el.refs.get("c_alpha") or own_symbol("c_alpha", el.index,
                                                                                                    spec.parameters))
    a = f"{el.values['alpha']:.{DIGITS}g}" if numeric or not el.refs.get("alpha") else el.refs["alpha"]
    x_a, x_b = (f"x_{n}" if n != "ground" else "0" for n in (el.a, el.b))
    if latex:
        return f"F = {c} D^{{{a}}} ({x_a} - {x_b})"
    return f"F = {c}*D^{a}({x_a} - {x_b})  (Caputo derivative of order {a}; K*(w) = {c}*(i w)^{a})"


def _law(el, numeric):
    """The element's law f(e, v): in its parameters' symbols, or with their values (``numeric``)."""
    return el.f0 + el.f1 * V_SYM if numeric else el.f0_sym + el.f1_sym * V_SYM


def _element_values(spec, el, units) -> str:
    """``k = k_e = 7.5 N/m``: each parameter, the symbol of the laws (a parameter's name, or the element's
    own: k_2), its value with its unit (``units``: those of the model's parameters)."""
    parts = []
    for pname, value in el.values.items():
        ref = el.refs.get(pname)
        unit = el.unit(pname)
        unit = units.get(ref) if unit is None and ref else unit
        text = parameter_text(value, unit, DIGITS) if unit is not None else _as_written(spec, ref, value)
        symbol = ref or own_symbol(pname, el.index, spec.parameters)
        parts.append(f"{pname} = {symbol} = {text}" if symbol != pname else f"{pname} = {text}")
    return ", ".join(parts)


def _static_values(spec):
    """A static law's parameters with their units (their unit and range were checked on loading)."""
    from ..network.static import UNITS as STATIC_UNITS
    from ..io.units import quantity
    for name, raw in spec.parameters.items():
        unit = STATIC_UNITS.get(name)
        yield name, parameter_text(quantity(raw, unit, what=name), unit, DIGITS) if unit is not None else str(raw)


def _static_law_lines(spec, latex) -> list[str]:
    """A static law's force on the tip (network.static.StaticLaw.force, the one the tip experiments run), in its
    parameters' symbols and with their values."""
    from ..network.static import LAWS, reduced_modulus
    g, v, a0, delta, Es = (sp.Symbol(n, real=True) for n in ("g", "v", "a0", "delta", "E_star"))
    law_of = LAWS[spec.tip_force]
    symbols = {n: sp.Symbol(n, positive=True) for n in law_of.params}
    values = {n: sp.Float(value, DIGITS) for n, value in law_of.values(spec.parameters).items()}
    es_value = reduced_modulus(values)

    def fmt(expr):
        expr = expr.xreplace({sp.Max(-g, 0): delta, sp.Max(0, -g): delta})
        return sp.latex(expr) if latex else str(expr)

    lines = ["law (the sample's force on the tip at gap g = z_tip, delta = max(-g, 0), v = dz_tip/dt; SI; the tip's "
             "van der Waals attraction, of H, R and a0 of the tip block, adds to it):"]
    rows = []
    for phase, contact in (("contact (g < 0)", True), ("free (g > 0)", False)):
        law = sum(law_of.force(symbols, g, v, a0, contact, Es))
        numeric = sum(law_of.force(values, g, v, a0, contact, sp.Float(es_value, DIGITS)))
        rows.append([f"{phase}:", f"F = {fmt(law)}"])
        if law != 0:
            rows.append(["", f"  = {fmt(sp.N(numeric, DIGITS))}"])
    lines += _columns(rows, sep=" ")
    es_law = reduced_modulus(symbols)
    lines += _columns([["E_star", f"= {fmt(es_law)} = {parameter_text(float(es_value), 'Pa', DIGITS)}"]])
    return lines


def _as_written(spec, ref, value) -> str:
    return str(spec.parameters[ref]) if ref in spec.parameters else f"{value:g}"


def _columns(rows, indent="  ", sep="  ") -> list[str]:
    """Rows of cells, each column as wide as its widest cell (the last one is not padded)."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]) - 1)] if rows else []
    return [indent + sep.join([c.ljust(w) for c, w in zip(r, widths)] + [r[-1]]).rstrip() for r in rows]


class _Names:
    """Display names: a symbol of the equations that shares its name with another one (an input or a state
    named like a parameter) is primed, and the reaction gets a name that no symbol has."""

    def __init__(self, net, systems):
        params = {s for el in net.elements if not el.is_fractional for f in (el.f0_sym, el.f1_sym)
                  for s in sp.sympify(f).free_symbols}
        params = {s for s in params if s.name not in ("e", "v")}
        taken = {s.name for s in params}
        others = set()
        for sysm in systems:
            for expr in list(sysm.rhs) + list(sysm.residual) + list(sysm.outputs.values()) \
                    + list((sysm.z_explicit or {}).values()):
                others |= sp.sympify(expr).free_symbols - params
        self.rename = {}
        for s in sorted(others, key=lambda s: s.name):
            if s.name in taken:
                self.rename[s] = sp.Symbol(_fresh(s.name, taken), **s.assumptions0)
            taken.add(self.rename.get(s, s).name)
        self.reaction = _fresh(REACTION, taken)

    def fmt(self, expr, latex: bool) -> str:
        expr = sp.sympify(expr).xreplace(self.rename)
        return sp.latex(expr) if latex else str(expr)


def _fresh(name, taken) -> str:
    while name in taken:
        name += "'"
    return name
