"""Whitelisted parsing of force-law strings into sympy expressions.

The text is parsed by Python's ``ast`` module (which never executes it) and
the tree is walked node by node: only numbers, names, ``+ - * / **``, unary
signs and calls of a fixed set of functions are accepted. No ``eval``, no
``sympify`` of user text.

Numbers are checked before sympy computes anything with them: every numeric
sub-expression is also evaluated as a double while the tree is built (a
function of numbers with :mod:`math`, a power with ``math.pow``), and one that
overflows, divides by zero or is not real (``exp(1e10)``, ``1/0``,
``sqrt(-1)``) is refused, as is any expression sympy turns into an infinity,
NaN or imaginary value. Limits: MAX_LENGTH characters, MAX_DEPTH levels of
nesting, exponents up to MAX_EXPONENT, literals up to MAX_LITERAL; exact
rationals beyond EXACT_BITS bits are carried as floats.
"""
from __future__ import annotations

import ast
import math
import operator

import sympy as sp

from ..errors import SpringnetError
from ..io.loader import shorten

FUNCTIONS = {
    "exp": sp.exp, "log": sp.log, "sqrt": sp.sqrt, "sin": sp.sin, "cos": sp.cos,
    "tan": sp.tan, "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh, "atan": sp.atan,
    "Abs": sp.Abs, "abs": sp.Abs, "Heaviside": lambda x: sp.Heaviside(x, 0), "Max": sp.Max, "Min": sp.Min,
    "sign": sp.sign,
}
CONSTANTS = {"pi": (sp.pi, math.pi)}
MAX_LENGTH = 2000
MAX_EXPONENT = 64
MAX_DEPTH = 50            # nesting of the syntax tree (operators, calls, parentheses that group)
MAX_LITERAL = 1e300
EXACT_BITS = 1024

_ALLOWED_TEXT = "numbers, names, + - * / ** and the functions " + ", ".join(sorted(set(FUNCTIONS)))


class _NotFinite(ArithmeticError):
    pass


def _log(x, base=None):
    if x == 0 or base == 0:
        raise _NotFinite
    if base is None:
        return math.log(x)
    if base == 1:
        raise ZeroDivisionError
    return math.log(x, base)


def _pow(a, b):
    if a == 0 and b < 0:
        raise ZeroDivisionError
    return math.pow(a, b)


# the same functions on doubles; math raises OverflowError / ValueError where the result is no real double
NUMERIC = {
    "exp": math.exp, "log": _log, "sqrt": math.sqrt, "sin": math.sin, "cos": math.cos,
    "tan": math.tan, "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh, "atan": math.atan,
    "Abs": abs, "abs": abs, "Heaviside": lambda x: 1.0 if x > 0 else 0.0,
    "Max": lambda *a: max(a), "Min": lambda *a: min(a), "sign": lambda x: float((x > 0) - (x < 0)),
}
_BINARY = {    # operator: (on sympy expressions, on doubles)
    ast.Add: (operator.add, operator.add),
    ast.Sub: (operator.sub, operator.sub),
    ast.Mult: (operator.mul, operator.mul),
    ast.Div: (operator.truediv, operator.truediv),
    ast.Pow: (operator.pow, _pow),
}
_SPECIAL = ((sp.zoo, "is a division by zero"), (sp.nan, "is not a number"), (sp.oo, "is not finite"),
            (sp.I, "is not real"))


def parse_expression(text: str, symbols: dict) -> sp.Expr:
    """Parse ``text`` with the names in ``symbols`` (name -> sympy Symbol)."""
    if not isinstance(text, str):
        raise SpringnetError("force must be a string expression in e and v (e.g. \"k*e + c*v\")")
    if len(text) > MAX_LENGTH:
        raise SpringnetError(f"force expression is longer than {MAX_LENGTH} characters")
    text = text.strip()
    if "^" in text:
        raise SpringnetError(f"force '{shorten(text)}': '^' is not allowed, write powers as '**'")
    too_deep = f"force '{shorten(text)}' is nested more than {MAX_DEPTH} levels deep"
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as err:
        if "nested" in str(err.msg):
            raise SpringnetError(too_deep) from None
        raise SpringnetError(f"force '{shorten(text)}' is not a valid expression ({err.msg})") from None
    except (RecursionError, MemoryError):
        raise SpringnetError(too_deep) from None
    except ValueError:               # e.g. a NUL character
        raise SpringnetError(f"force '{shorten(text)}' is not a valid expression") from None
    if _depth(tree.body) > MAX_DEPTH:
        raise SpringnetError(too_deep)
    expr, _ = _Builder(text, symbols).visit(tree.body)
    return expr


def _depth(tree) -> int:
    """Nesting depth of an ast (without recursion; stops counting past MAX_DEPTH)."""
    deepest, stack = 0, [(tree, 1)]
    while stack and deepest <= MAX_DEPTH:
        node, d = stack.pop()
        deepest = max(deepest, d)
        stack.extend((child, d + 1) for child in ast.iter_child_nodes(node)
                     if not isinstance(child, (ast.operator, ast.unaryop, ast.expr_context)))
    return deepest


class _Builder:
    """Visits an ast; every visit returns ``(sympy expression, float value or None if not numeric)``."""

    def __init__(self, text, symbols):
        self.text = text
        self.symbols = symbols

    def fail(self, what):
        raise SpringnetError(f"force '{shorten(self.text)}': {what} is not allowed (only {_ALLOWED_TEXT})")

    def refuse(self, node, problem):
        part = ast.get_source_segment(self.text, node) or "a sub-expression"
        raise SpringnetError(f"force '{shorten(self.text)}': {shorten(part, 40)} {problem}")

    def visit(self, node):
        method = getattr(self, "visit_" + type(node).__name__, None)
        if method is None:
            self.fail(f"'{type(node).__name__}' syntax")
        return method(node)

    def number(self, node, fn, *args) -> float:
        """``fn(*args)`` on doubles, refused unless it is a finite real double."""
        try:
            value = fn(*args)
        except ZeroDivisionError:
            self.refuse(node, "is a division by zero")
        except OverflowError:
            self.refuse(node, "overflows double precision")
        except _NotFinite:
            self.refuse(node, "is not finite")
        except ValueError:
            self.refuse(node, "is not real")
        if isinstance(value, complex):
            self.refuse(node, "is not real")
        if not math.isfinite(value):
            self.refuse(node, "overflows double precision")
        return float(value)

    def checked(self, node, expr, value):
        """Refuse what sympy made infinite, NaN or imaginary; carry huge exact numbers as floats."""
        for special, problem in _SPECIAL:
            if expr.has(special) or (special is sp.oo and expr.has(-sp.oo)):
                self.refuse(node, problem)
        if value is None and expr.is_Number:
            value = self.number(node, float, expr)
        if value is not None and expr.is_Rational and max(abs(expr.p), expr.q).bit_length() > EXACT_BITS:
            expr = sp.Float(value)
        return expr, value

    def visit_Constant(self, node):
        v = node.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(f"the constant {shorten(repr(v), 40)}")
        if not abs(v) <= MAX_LITERAL:
            self.refuse(node, "is too large (beyond double precision)")
        return (sp.Integer(v) if isinstance(v, int) else sp.Float(v)), float(v)

    def visit_Name(self, node):
        if node.id in self.symbols:
            return self.symbols[node.id], None
        if node.id in CONSTANTS:
            return CONSTANTS[node.id]
        if node.id in FUNCTIONS:
            self.fail(f"the function name '{node.id}' without a call")
        known = ", ".join(sorted(self.symbols))
        raise SpringnetError(f"force '{shorten(self.text)}': unknown name '{shorten(node.id, 40)}' "
                             f"(known: {shorten(known)}; other names must be entries of parameters:)")

    def visit_UnaryOp(self, node):
        if not isinstance(node.op, (ast.USub, ast.UAdd)):
            self.fail(f"the operator '{type(node.op).__name__}'")
        operand, value = self.visit(node.operand)
        if isinstance(node.op, ast.USub):
            return -operand, (None if value is None else -value)
        return operand, value

    def visit_BinOp(self, node):
        if type(node.op) not in _BINARY:
            self.fail(f"the operator '{type(node.op).__name__}'")
        symbolic, numeric = _BINARY[type(node.op)]
        (left, a), (right, b) = self.visit(node.left), self.visit(node.right)
        if isinstance(node.op, ast.Pow):
            if b is not None and abs(b) > MAX_EXPONENT:
                self.fail(f"an exponent larger than {MAX_EXPONENT}")
            if a is not None and a < 0 and b is None:
                self.refuse(node, "is not real (a negative number to a variable power)")
        if isinstance(node.op, ast.Div) and b == 0:
            self.refuse(node, "is a division by zero")
        value = self.number(node, numeric, a, b) if a is not None and b is not None else None
        return self.checked(node, symbolic(left, right), value)

    def visit_Call(self, node):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            if isinstance(node.func, ast.Name):
                self.fail(f"calling '{shorten(node.func.id, 40)}'")
            self.fail("calling a method or attribute")
        name = node.func.id
        if node.keywords:
            self.fail("a keyword argument")
        if not node.args:
            self.fail(f"'{name}()' without arguments")
        args = [self.visit(a) for a in node.args]
        exprs, values = [a[0] for a in args], [a[1] for a in args]
        try:     # the double first: sympy never sees a number that is not a finite real double
            value = self.number(node, NUMERIC[name], *values) if None not in values else None
            expr = FUNCTIONS[name](*exprs)
        except TypeError:
            self.fail(f"'{name}' with {len(args)} arguments")
        return self.checked(node, expr, value)
