"""The network: a validated graph of nodes and typed elements.

Validation refuses a probe that no element touches, nodes without a path to
ground, parts not joined to the probe, a node other than ground and the
probe that only one element joins (a misspelt node name), and custom force
laws whose terms are not forces (:mod:`.dimensions`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from ..errors import SpringnetError, did_you_mean, location
from ..io.loader import shorten
from ..io.model import ModelSpec
from ..io.units import implausible, quantity
from .dimensions import check_dimensions
from .elements import MODULUS_FORMS, REGISTRY, Custom, form_of, split_rate, E_SYM, V_SYM
from .static import range_problem

GROUND = "ground"


@dataclass
class Element:
    index: int
    label: str
    kind: object              # ElementType instance
    a: str
    b: str
    values: dict              # parameter -> SI float
    refs: dict                # parameter -> name in parameters: (or None)
    line: int | None
    file: str | None
    f0: object = None         # f = f0(e) + f1(e) v, with E_SYM, V_SYM and numeric values
    f1: object = None
    f0_sym: object = None     # the same with parameter symbols (for show)
    f1_sym: object = None
    symbol_names: dict = field(default_factory=dict)   # parameter -> its symbol's name in f0_sym, f1_sym
    _runtime: object = field(default=None, repr=False, compare=False)

    @property
    def type(self) -> str:
        return self.kind.name

    @property
    def context(self) -> str:
        return f"element {self.index} ({self.type} {shorten(self.a, 30)}-{shorten(self.b, 30)})"

    @property
    def is_rate(self) -> bool:
        return self.f1 != 0

    @property
    def is_fractional(self) -> bool:
        """A springpot: no law f(e, v) (f0, f1 None), its admittance c_alpha s^alpha (network.springpot)."""
        return self.kind.fractional

    def unit(self, pname):
        """The SI unit of parameter ``pname`` of this element (a springpot's c_alpha: at its alpha)."""
        return self.kind.unit_of(pname, self.values)

    def linear_coefficients(self, symbolic: bool = False):
        """``(k, c)`` when the law is ``f = k e + c v`` with k and c free of e and v (a linear element: what
        "a linear network" means, every element so), else None. ``symbolic``: read off the law in the
        parameters' symbols (k, c expressions in them), else the numeric law (k, c sympy numbers)."""
        if self.is_fractional:
            return None
        f0, f1 = (sp.sympify(self.f0_sym), sp.sympify(self.f1_sym)) if symbolic else \
            (sp.sympify(self.f0), sp.sympify(self.f1))
        k = sp.diff(f0, E_SYM)
        if (sp.simplify(f0.xreplace({E_SYM: 0})) != 0 or sp.diff(k, E_SYM) != 0 or sp.diff(f1, E_SYM) != 0
                or V_SYM in (k.free_symbols | f1.free_symbols)):
            return None
        return k, f1

    def nodes(self):
        return (self.a, self.b)

    def runtime_law(self):
        """``(f0, f1, values)``: the law ``f = f0(e) + f1(e) v`` over one real symbol per parameter, named
        ``param[<name>]`` after :attr:`symbol_names` (a name no ``parameters:`` entry can clash with, and no
        sign assumed: a custom law's parameter may be negative), and ``values`` those symbols' SI values.
        What the tip scene's generated code reads from its runtime parameters (afm.scene)."""
        if self._runtime is None:
            syms = {k: runtime_symbol(self.symbol_names[k]) for k in self.values}
            law = sp.sympify(self.kind.law(E_SYM, V_SYM, syms))
            f1 = sp.diff(law, V_SYM)                    # linear in v (split_rate checked it when built)
            self._runtime = (law.xreplace({V_SYM: 0}), f1, {syms[k]: float(v) for k, v in self.values.items()})
        return self._runtime


def runtime_symbol(name: str):
    """The symbol of parameter ``name`` in runtime laws (Element.runtime_law, the static laws of afm.scene)."""
    return sp.Symbol(f"param[{name}]", real=True)


@dataclass
class Network:
    name: str
    probe: str
    elements: list
    file: str | None = None
    parameters: dict = field(default_factory=dict)   # name -> SI float (those that were resolved)
    graph: "Graph" = None      # the nodes and the elements joining them (validate)
    material: bool = False     # every element in its modulus form (E, eta): a material (docs/physics.md §14)
    warnings: list = field(default_factory=list)     # on implausible bare numbers (io.units.PLAUSIBLE)

    @property
    def nodes(self) -> list[str]:
        """Every node but ground, probe first, then in order of appearance."""
        seen = [self.probe]
        for el in self.elements:
            for n in el.nodes():
                if n != GROUND and n not in seen:
                    seen.append(n)
        return seen

    @property
    def is_linear(self) -> bool:
        """Every element linear (Element.linear_coefficients): K*(w) and the step responses in closed form. (A
        phase's equations may be linear, PhaseSystem.linear, where a nonlinear element is out of its reach.)"""
        return all(el.is_fractional or el.linear_coefficients() is not None for el in self.elements)

    @property
    def springpots(self) -> list:
        """The fractional elements (springpots): a network with any has no finite set of states as written."""
        return [el for el in self.elements if el.is_fractional]

    def element(self, label):
        for el in self.elements:
            if el.label == label:
                return el
        raise KeyError(label)


def blame(spec: ModelSpec, ref, file, line, context) -> dict:
    """Where a problem with an element's value is to be reported (``file``, ``line``, ``context`` of a
    SpringnetError): at the parameter ``ref`` the value comes from when a scene file or ``--set`` gave it (what
    the user wrote), the element following as context; else at the element."""
    if ref:
        pfile, pline = spec.parameter_lines.get(ref, (file, None))
        if pfile != file:
            return {"file": pfile, "line": pline,
                    "context": f"parameter '{ref}' (used by {context} of {location(file, line)})"}
    return {"file": file, "line": line, "context": context}


def resolve_value(raw, unit, spec: ModelSpec, what: str, context: str, line, file):
    """A number, a quantity string, or the name of a parameter; returns (SI float, ref name or None)."""
    if isinstance(raw, str) and raw.strip() in spec.parameters:
        ref = raw.strip()
        pfile, pline = spec.parameter_lines.get(ref, (file, None))
        try:
            return quantity(spec.parameters[ref], unit, what=f"{what} (parameter '{ref}')"), ref
        except SpringnetError as err:
            if pfile != file:       # overridden by a scene file or --set: point there
                raise SpringnetError(err.problem, **blame(spec, ref, file, line, context)) from None
            raise SpringnetError(err.problem + f" (parameter '{ref}' at {pfile}:{pline})",
                                 file=file, line=line, context=context) from None
    if isinstance(raw, str) and raw.strip().isidentifier():
        raise SpringnetError(f"{what}: '{shorten(raw)}' is not a number, a quantity or a name in parameters:"
                             + (f" (parameters: {', '.join(spec.parameters)})" if spec.parameters else " (there is no parameters: block)"),
                             file=file, line=line, context=context)
    try:
        return quantity(raw, unit, what=what), None
    except SpringnetError as err:
        raise err.located(file=file, line=line, context=context) from None


def build_network(spec: ModelSpec) -> Network:
    if spec.is_static:
        raise SpringnetError(f"model '{spec.name}' is a static sample law (tip_force: {spec.tip_force}), not a network",
                             file=spec.file)
    elements = []
    resolved = {}
    labels = set()
    warnings = []
    material = material_form(spec)
    for es in spec.elements:
        cls = REGISTRY[es.type]
        ctx, line, file = es.context, es.line, es.file or spec.file
        try:
            kind = cls(es.raw, parameter_names=list(spec.parameters)) if cls is Custom else cls(es.raw, modulus=material)
        except SpringnetError as err:
            raise err.located(file=file, line=line, context=ctx) from None
        values, refs = {}, {}
        for pname in kind.params:
            unit = kind.unit_of(pname, values)
            if cls is Custom:
                raw = pname
            elif pname in es.raw:
                raw = es.raw[pname]
            else:
                raise SpringnetError(f"missing parameter '{pname}' ({unit or 'dimensionless'})",
                                     file=file, line=line, context=ctx)
            values[pname], refs[pname] = resolve_value(raw, unit, spec, pname, ctx, line, file)
            if refs[pname]:
                resolved[refs[pname]] = values[pname]
        for pname, value in values.items():
            unit = kind.unit_of(pname, values)
            _note_implausible(warnings, spec, es, pname, refs[pname], unit, value, file, line, ctx)
            problem = range_problem(pname, value, unit, kind.range_of(pname))
            if problem:
                raise SpringnetError(problem, **blame(spec, refs[pname], file, line, ctx))
        label = es.name or (refs.get(kind.primary) if kind.primary else None) or f"{es.type}_{es.a}_{es.b}"
        base, n = str(label), 2
        label = base
        while label in labels:
            label = f"{base}_{n}"
            n += 1
        labels.add(label)
        el = Element(index=es.index, label=label, kind=kind, a=es.a, b=es.b, values=values, refs=refs,
                     line=line, file=file)
        if kind.fractional:                 # no law f(e, v): its K(s) (network.springpot), f0 ... None
            el.symbol_names = {k: refs[k] or own_symbol(k, es.index, spec.parameters) for k in values}
            elements.append(el)
            continue
        try:
            numeric = kind.law(E_SYM, V_SYM, {k: sp.Float(v) for k, v in values.items()})
            el.f0, el.f1 = split_rate(sp.sympify(numeric))
            el.symbol_names = {k: refs[k] or own_symbol(k, es.index, spec.parameters) for k in values}
            syms = {k: sp.Symbol(el.symbol_names[k], real=True, positive=k not in ("nu_sample", "nu_tip") or None)
                    for k in values}
            el.f0_sym, el.f1_sym = split_rate(sp.sympify(kind.law(E_SYM, V_SYM, syms)))
        except SpringnetError as err:
            raise err.located(file=file, line=line, context=ctx) from None
        elements.append(el)
    net = Network(name=spec.name, probe=spec.probe, elements=elements, file=spec.file, parameters=resolved,
                  warnings=warnings, material=material)
    validate(net)
    check_dimensions(net, spec)
    return net


def material_form(spec: ModelSpec) -> bool:
    """Whether the model's elements are a material (each in its modulus form, network.elements.MODULUS_FORMS) or
    a network of stiffnesses; an element of the other form than the first that says is refused, named."""
    forms = [(es, form_of(es.type, es.raw)) for es in spec.elements]
    decided = [(es, f) for es, f in forms if f is not None]
    if not decided:
        return False
    first, form = decided[0]
    for es, f in decided[1:]:
        if f != form:
            mat, net = (first, es) if form == "modulus" else (es, first)
            moduli = ", ".join(f"{kind} {mod} ({unit})" for kind, (_, mod, unit) in MODULUS_FORMS.items())
            entry = MODULUS_FORMS.get(net.type)
            given = f"gives {entry[0]}" if entry else "has no modulus form"
            raise SpringnetError(f"mixes stiffness and modulus elements: it {given}, but {mat.context} gives a "
                                 f"modulus ({MODULUS_FORMS[mat.type][1]}), which makes the model a material; a "
                                 f"material's elements all give moduli ({moduli}), a network's all give "
                                 "stiffnesses (k, c, ...)", file=es.file or spec.file, line=es.line, context=es.context)
    return form == "modulus"


def _note_implausible(warnings, spec, es, pname, ref, unit, value, file, line, ctx):
    """A warning (once per parameter) for an element value written as a bare number that io.units.PLAUSIBLE
    finds implausible (a stiffness beyond 1e6 N/m), at the line where the number was written."""
    raw = spec.parameters[ref] if ref else es.raw.get(pname)
    text = implausible(ref or pname, raw, unit, value)
    if not text:
        return
    pfile, pline = spec.parameter_lines.get(ref, (file, None)) if ref else (file, line)
    warning = ": ".join(part for part in (location(pfile, pline), None if ref else ctx, text) if part)
    if warning not in warnings:
        warnings.append(warning)


def own_symbol(pname, index, parameters) -> str:
    """The symbol of an element's own value (not a parameter's): k_2, or k_el2 where a parameter is k_2."""
    name = f"{pname}_{index}"
    if name in parameters:
        name = f"{pname}_el{index}"
    while name in parameters:
        name += "_"
    return name


class Graph:
    """An undirected multigraph of nodes joined by elements (no networkx: this is all validation needs,
    and networkx is a slow import). ``nodes`` in order of appearance; ``edges`` (a, b, element)."""

    def __init__(self):
        self._adj = {}            # node -> neighbours, in order of appearance
        self._degree = {}
        self.edges = []

    def add_node(self, n):
        if n not in self._adj:
            self._adj[n] = []
            self._degree[n] = 0

    def add_edge(self, a, b, element=None):
        self.add_node(a)
        self.add_node(b)
        self._adj[a].append(b)
        if a != b:
            self._adj[b].append(a)
        self._degree[a] += 1
        self._degree[b] += 1      # a self-loop counts twice, as in networkx
        self.edges.append((a, b, element))

    def __contains__(self, n):
        return n in self._adj

    def __iter__(self):
        return iter(self._adj)

    @property
    def nodes(self) -> list:
        return list(self._adj)

    def degree(self, n) -> int:
        return self._degree[n]

    def component(self, n) -> set:
        """The nodes connected to ``n`` (``n`` included)."""
        seen, todo = {n}, [n]
        while todo:
            for m in self._adj[todo.pop()]:
                if m not in seen:
                    seen.add(m)
                    todo.append(m)
        return seen

    def components(self):
        """The connected components (sets), in order of their first node's appearance."""
        seen = set()
        for n in self._adj:
            if n not in seen:
                comp = self.component(n)
                seen |= comp
                yield comp


def validate(net: Network) -> None:
    g = Graph()
    for el in net.elements:
        g.add_edge(el.a, el.b, element=el)
    net.graph = g
    file = net.file
    if net.probe not in g:
        raise SpringnetError(f"the probe node '{shorten(net.probe)}' appears in no element (set probe: to the node the tip touches)",
                             file=net.elements[0].file if net.elements else file,
                             line=net.elements[0].line if net.elements else None)
    comp_probe = g.component(net.probe)
    if GROUND not in comp_probe:
        nodes = sorted(comp_probe, key=lambda n: (n != net.probe, n))
        el = next(e for e in net.elements if e.a in comp_probe or e.b in comp_probe)
        raise SpringnetError(f"nodes {shorten(', '.join(nodes))} have no path to ground (join them to 'ground' through springs or dashpots)",
                             file=el.file, line=el.line)
    for comp in g.components():
        if net.probe in comp:
            continue
        el = next(e for e in net.elements if e.a in comp)
        raise SpringnetError(f"the network is not connected: nodes {shorten(', '.join(sorted(comp)))} are not joined to "
                             f"the probe '{shorten(net.probe)}'", file=el.file, line=el.line, context=el.context)
    _check_dangling(net, g)


def _check_dangling(net: Network, g: Graph) -> None:
    """A node other than ground and the probe that one element only joins carries no force: a typo."""
    for node in net.nodes:
        if node != net.probe and g.degree(node) == 1:
            el = next(e for e in net.elements if node in e.nodes())
            others = [GROUND] + [n for n in g if n not in (node, GROUND)]
            hint = did_you_mean(node, others) or " (a node other than ground and the probe needs two or more)"
            raise SpringnetError(f"node '{shorten(node)}' is joined by one element only" + hint,
                                 file=el.file, line=el.line, context=el.context)
