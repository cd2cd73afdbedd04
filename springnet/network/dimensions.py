"""Dimension check of custom force laws: every additive term must be a force.

``e`` is a length and ``v`` a velocity. A parameter has the dimension of its
quantity string (``c: 5e-5 N*s/m``), or the one another element gives it (a
spring's ``k`` is N/m); a bare number is SI but of no stated dimension, and
is taken to have the one its use implies, as soon as some term leaves only
that parameter open. Then, with these dimensions:

- every additive term of a law is a force (N);
- the operands of ``+``, ``-``, ``Max`` and ``Min`` agree; a number among
  them is SI and takes their dimension (``Max(-e, 0)``, ``e - 1e-9``);
- a number factor is dimensionless, ``sqrt`` halves a dimension and a power
  by a number scales it; a power by anything else needs a dimensionless base
  and exponent;
- the arguments of exp, log, sin, cos, tan, sinh, cosh, tanh and atan are
  dimensionless; ``Abs`` keeps its argument's dimension; ``sign`` and
  ``Heaviside`` are pure numbers of an argument of any dimension.

A product of two parameters of unknown dimension that nothing else fixes is
left unchecked.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from fractions import Fraction

import sympy as sp

from ..errors import SpringnetError
from ..io.loader import shorten
from ..io.units import dimension, unit_dimension
from .elements import Custom

BASE = ("[length]", "[mass]", "[time]", "[current]", "[temperature]", "[substance]", "[luminosity]")
ZERO = (Fraction(0),) * len(BASE)
DIMENSIONLESS_ARGS = (sp.exp, sp.log, sp.sin, sp.cos, sp.tan, sp.sinh, sp.cosh, sp.tanh, sp.atan)


def _vec(dims: dict) -> tuple:
    return tuple(Fraction(dims.get(b, 0)) for b in BASE)


def _add(a: tuple, b: tuple, k=1) -> tuple:
    return tuple(x + k * y for x, y in zip(a, b))


def describe(dim: tuple) -> str:
    """A dimension in N, m and s: ``N/m``, ``N*s/m``, ``m/s``, ``dimensionless``."""
    length, mass, time = dim[:3]
    powers = [("N", mass), ("m", length - mass), ("s", time + 2 * mass)]
    powers += [(u, p) for u, p in zip(("A", "K", "mol", "cd"), dim[3:])]

    def part(unit, p):
        p = abs(p)
        return unit if p == 1 else f"{unit}^{p}" if p.denominator == 1 else f"{unit}^({p})"

    num = [part(u, p) for u, p in powers if p > 0]
    den = [part(u, p) for u, p in powers if p < 0]
    if not num and not den:
        return "dimensionless"
    return "*".join(num or ["1"]) + "".join("/" + d for d in den)


@dataclass
class Form:
    """A dimension: ``known`` plus ``coef[name]`` times the (unknown) dimension of each parameter."""
    known: tuple = ZERO
    coef: dict = field(default_factory=dict)

    def times(self, other: "Form", k=1) -> "Form":
        coef = dict(self.coef)
        for name, c in other.coef.items():
            coef[name] = coef.get(name, 0) + k * c
        return Form(_add(self.known, other.known, k), {n: c for n, c in coef.items() if c})

    def power(self, k: Fraction) -> "Form":
        return Form(tuple(k * x for x in self.known), {n: k * c for n, c in self.coef.items() if k * c})

    def given(self, dims: dict) -> "Form":
        """With every parameter of known dimension substituted."""
        out = Form(self.known)
        for name, c in self.coef.items():
            out = out.times(Form(dims[name]) if name in dims else Form(coef={name: 1}), c)
        return out


@dataclass
class Constraint:
    """``lhs`` and ``rhs`` must be equal; ``message`` takes the texts ``{a}``, ``{b}``, ``{A}``, ``{B}``."""
    element: object
    lhs: Form
    rhs: Form
    message: str
    a: str = ""
    b: str = ""


class _Law:
    """Collects the constraints of one custom element's law."""

    def __init__(self, element, symbols: dict, out: list):
        self.element, self.symbols, self.out = element, symbols, out

    def need(self, lhs, rhs, message, a="", b=""):
        self.out.append(Constraint(self.element, lhs, rhs, message, shorten(a, 40), shorten(b, 40)))

    def terms(self, expr):
        for term in sp.Add.make_args(expr):
            f = self.form(term)
            if f is not None:
                self.need(f, Form(_unit("N")), "the term {a} is {A} but a force law's terms must be forces (N)",
                          str(term))

    def pure(self, x, what):
        f = self.form(x)
        if f is not None:
            self.need(f, Form(), what + " is {A} but must be dimensionless", str(x))

    def agree(self, x, args, what):
        forms = [(a, self.form(a)) for a in args]
        forms = [(a, f) for a, f in forms if f is not None]
        for a, f in forms[1:]:
            self.need(f, forms[0][1], f"the {what} of {shorten(x, 40)} differ: " + "{a} is {A} but {b} is {B}",
                      str(a), str(forms[0][0]))
        return forms[0][1] if forms else None

    def form(self, x):
        """The Form of ``x``, or None for a number (SI, of the dimension its context needs)."""
        if x.is_number:
            return None
        if x.is_Symbol:
            return self.symbols[x.name]
        if x.is_Add:
            return self.agree(x, x.args, "terms")
        if x.is_Mul:
            out = Form()
            for a in x.args:
                out = out.times(self.form(a) or Form())
            return out
        if x.is_Pow:
            base, exp = x.args
            if exp.is_Rational or exp.is_Float:
                f = self.form(base)
                k = Fraction(int(exp.p), int(exp.q)) if exp.is_Rational else Fraction(str(float(exp)))
                return None if f is None else f.power(k)
            self.pure(base, f"the base of {shorten(x, 40)}, a power by a variable,")
            self.pure(exp, f"the exponent of {shorten(x, 40)}")
            return Form()
        if isinstance(x, (sp.Max, sp.Min)):
            return self.agree(x, x.args, "arguments")
        if isinstance(x, sp.Abs):
            return self.form(x.args[0])
        if isinstance(x, (sp.sign, sp.Heaviside)):
            return Form()
        name = type(x).__name__
        for a in x.args:
            self.pure(a, f"the argument of {name}" if isinstance(x, DIMENSIONLESS_ARGS) else f"an argument of {name}")
        return Form()


@functools.lru_cache(maxsize=None)
def _unit(unit: str) -> tuple:
    return _vec(unit_dimension(unit))


def _solve(net, spec):
    """The constraints of every custom law, and the dimensions of the parameters they use (stated or
    inferred): (constraints, dims, origin)."""
    customs = [el for el in net.elements if isinstance(el.kind, Custom)]
    used = {name for el in customs for name in el.kind.used}
    dims, origin = _parameter_dims(net, spec, used)
    constraints = []
    for el in customs:
        symbols = {"e": Form(_unit("m")), "v": Form(_unit("m/s"))}
        symbols.update({name: Form(coef={name: 1}) for name in el.kind.used})
        _Law(el, symbols, constraints).terms(el.kind.expr)
    _infer(constraints, dims, origin)
    return constraints, dims, origin


def parameter_units(net, spec) -> dict:
    """The SI unit of every parameter the network uses: the unit of the element parameter it gives
    (``k`` of a spring: ``N/m``), else the dimension of its quantity string or the one a custom law
    implies, in N, m and s (``N/m^3``); ``1`` if dimensionless, None if nothing fixes it."""
    units = {}
    for el in net.elements:
        for pname, ref in el.refs.items():
            unit = el.unit(pname)
            if ref and unit is not None:
                units.setdefault(ref, unit or "1")
    open_names = [name for name in net.parameters if name not in units]
    if open_names:
        _, dims, _ = _solve(net, spec)
        for name in open_names:
            d = dims.get(name)
            if d is None and dimension(spec.parameters.get(name)) is not None:
                d = _vec(dimension(spec.parameters.get(name)))
            units[name] = None if d is None else ("1" if d == ZERO else describe(d))
    return units


def check_dimensions(net, spec) -> None:
    """Raise SpringnetError for the first custom element whose law is not a sum of forces."""
    if not any(isinstance(el.kind, Custom) for el in net.elements):
        return
    constraints, dims, origin = _solve(net, spec)
    for c in constraints:
        lhs, rhs = c.lhs.given(dims), c.rhs.given(dims)
        if lhs.coef or rhs.coef or lhs.known == rhs.known:
            continue
        notes = [origin[n] for n in sorted(set(c.lhs.coef) | set(c.rhs.coef)) if n in origin]
        problem = c.message.format(a=c.a, b=c.b, A=describe(lhs.known), B=describe(rhs.known))
        el = c.element
        raise SpringnetError(f"force '{shorten(el.kind.text)}': {problem}"
                             + (f" ({'; '.join(notes)})" if notes else ""),
                             file=el.file, line=el.line, context=el.context)


def _parameter_dims(net, spec, used):
    """Dimensions of the parameters a custom law uses, where stated: name -> dim, and name -> why."""
    dims, origin = {}, {}
    for el in net.elements:
        if isinstance(el.kind, Custom):
            continue
        for pname, ref in el.refs.items():
            unit = el.unit(pname)
            if ref in used and unit is not None and ref not in dims:
                dims[ref] = _unit(unit)
                origin[ref] = f"{ref} is the {pname} of {el.context}"
    for name in used - set(dims):
        d = dimension(spec.parameters.get(name))
        if d is not None:
            dims[name] = _vec(d)
    return dims, origin


def _infer(constraints, dims, origin) -> None:
    """Give each parameter of no stated dimension the one a constraint with it as the only unknown implies."""
    changed = True
    while changed:
        changed = False
        for c in constraints:
            diff = c.lhs.given(dims).times(c.rhs.given(dims), -1)
            if len(diff.coef) == 1:
                (name, k), = diff.coef.items()
                dims[name] = tuple(-x / k for x in diff.known)
                origin[name] = (f"{name}, a bare number, taken as {describe(dims[name])} from "
                                f"{c.a or 'its use'} in {c.element.context}")
                changed = True
