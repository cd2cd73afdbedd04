"""Generate plain scalar Python source from sympy expressions (with common subexpressions).

The generated functions use only arithmetic and the ``math`` module, read the
state from ``Y`` and runtime parameters from ``P``, and write into an output
array, so that the very same source runs under CPython (reference path) and
under numba (compiled path). The source is printed from sympy expressions built
by springnet itself — user text only ever reaches sympy through the
whitelisted parser of :mod:`springnet.network.expr`.
"""
from __future__ import annotations

import math

import numpy as np
import sympy as sp
from sympy.printing.pycode import PythonCodePrinter


def _literal(x: float) -> str:
    """A double as source text that parses: ``repr`` if finite, else ``math.inf``, ``(-math.inf)``, ``math.nan``
    (a sympy number beyond double precision, e.g. k**2 of k = 1e300 folded to 1e600, is inf in double
    arithmetic as it would be at run time)."""
    if math.isfinite(x):
        return repr(x)
    return "math.nan" if math.isnan(x) else "math.inf" if x > 0 else "(-math.inf)"


class Choices:
    """The printing choices of springnet's generated code, in every language it prints (this module's Python,
    equations.ccodegen's C): doubles printed exactly (``literal``), Heaviside's value at 0 (its second
    argument, default 0.5), sign, DiracDelta as 0 (the derivative of Heaviside or sign in a Jacobian: 0
    wherever it is defined), Max and Min of several arguments as nested calls of two, and small constant
    powers as products and square roots (pow() is a library call: a dmt law's x**1.5 at every evaluation;
    x*x and x*sqrt(x) are a few instructions). A language gives ``literal``, ``conditional(c, a, b)``,
    ``COPYSIGN``, ``MAX``, ``MIN`` and ``general_power``."""

    def _print_Float(self, expr):
        return self.literal(float(expr))

    def _print_Integer(self, expr):
        return f"{int(expr)}.0" if abs(int(expr)) < 2 ** 53 else self.literal(float(expr))

    def _print_Rational(self, expr):
        return self.literal(float(expr))

    def _print_Infinity(self, expr):
        return self.literal(math.inf)

    def _print_NegativeInfinity(self, expr):
        return self.literal(-math.inf)

    def _print_NaN(self, expr):
        return self.literal(math.nan)

    _print_ComplexInfinity = _print_NaN

    def _print_Heaviside(self, expr):
        a = self._print(expr.args[0])
        h0 = float(expr.args[1]) if len(expr.args) > 1 else 0.5
        return self.conditional(f"({a}) > 0", "1.0", self.conditional(f"({a}) == 0", self.literal(h0), "0.0"))

    def _print_DiracDelta(self, expr):
        return "0.0"

    def _print_sign(self, expr):
        a = self._print(expr.args[0])
        return self.conditional(f"({a}) == 0", "0.0", f"{self.COPYSIGN}(1.0, {a})")

    def _fold(self, name, expr):
        """``name(name(a, b), c)``: Max and Min of several arguments as nested calls of two."""
        args = [self._print(a) for a in expr.args]
        out = args[0]
        for a in args[1:]:
            out = f"{name}({out}, {a})"
        return out

    def _print_Max(self, expr):
        return self._fold(self.MAX, expr)

    def _print_Min(self, expr):
        return self._fold(self.MIN, expr)

    def _print_Pow(self, expr, rational=False):
        e = expr.exp
        if e.is_number and e.is_real:
            ev = float(e)
            b = f"({self._print(expr.base)})"
            forms = {2.0: f"({b}*{b})", 3.0: f"({b}*{b}*{b})", 0.5: f"sqrt{b}", 1.5: f"({b}*sqrt{b})",
                     -1.0: f"(1.0/{b})", -2.0: f"(1.0/({b}*{b}))", -0.5: f"(1.0/sqrt{b})",
                     -1.5: f"(1.0/({b}*sqrt{b}))"}
            if ev in forms:
                return forms[ev]
        return self.general_power(expr, rational)


class _Printer(Choices, PythonCodePrinter):
    literal = staticmethod(_literal)
    COPYSIGN, MAX, MIN = "math.copysign", "max", "min"

    def __init__(self):
        super().__init__({"fully_qualified_modules": False, "standard": "python3"})

    @staticmethod
    def conditional(c, a, b):
        return f"({a} if {c} else {b})"

    def general_power(self, expr, rational=False):
        return PythonCodePrinter._print_Pow(self, expr, rational=rational)


def _names(mapping):
    return {sym: name for sym, name in mapping.items()}


class FunctionWriter:
    """Collects generated functions into one module source."""

    def __init__(self):
        self.printer = _Printer()
        self.parts = ["import math", "import numpy as np",
                      "from math import sqrt, exp, log, sin, cos, tan, sinh, cosh, tanh, atan, copysign", ""]

    def expr_block(self, exprs, indent="    ", prefix="_c"):
        """cse + print; returns (lines, printed final expressions)."""
        exprs = [sp.sympify(e) for e in exprs]
        if not exprs:
            return [], []
        syms = sp.numbered_symbols(prefix)
        repl, reduced = sp.cse(exprs, symbols=syms, optimizations="basic")
        lines = [f"{indent}{self.printer.doprint(s)} = {self.printer.doprint(v)}" for s, v in repl]
        return lines, [self.printer.doprint(r) for r in reduced]

    def add(self, text):
        self.parts.append(text)

    def source(self):
        return "\n".join(self.parts) + "\n"


def compile_source(source: str, name: str = "<springnet-generated>"):
    """Execute generated source (our own sympy printout) and return its namespace."""
    ns = {"math": math, "np": np}
    code = compile(source, name, "exec")
    exec(code, ns)  # noqa: S102 - source printed from springnet's own sympy expressions
    return ns
