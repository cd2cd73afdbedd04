"""Whitelisted parsing of force-law strings into sympy expressions.

The text is parsed by Python's ``ast`` module (which never executes it) and
the tree is walked node by node: only numbers, names, ``+ - * / **``, unary
signs and calls of a fixed set of functions are accepted. No ``eval``, no
``sympify`` of user text.
"""
from __future__ import annotations

import ast

import sympy as sp

from ..errors import SpringnetError

FUNCTIONS = {
    "exp": sp.exp, "log": sp.log, "sqrt": sp.sqrt, "sin": sp.sin, "cos": sp.cos,
    "tan": sp.tan, "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh, "atan": sp.atan,
    "Abs": sp.Abs, "abs": sp.Abs, "Heaviside": lambda x: sp.Heaviside(x, 0), "Max": sp.Max, "Min": sp.Min,
    "sign": sp.sign,
}
CONSTANTS = {"pi": sp.pi}
MAX_LENGTH = 2000
MAX_EXPONENT = 64

_ALLOWED_TEXT = "numbers, names, + - * / ** and the functions " + ", ".join(sorted(set(FUNCTIONS)))


def parse_expression(text: str, symbols: dict) -> sp.Expr:
    """Parse ``text`` with the names in ``symbols`` (name -> sympy Symbol)."""
    if not isinstance(text, str):
        raise SpringnetError(f"force must be a string expression, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise SpringnetError(f"force expression is longer than {MAX_LENGTH} characters")
    if "^" in text:
        raise SpringnetError(f"force '{text}': '^' is not allowed, write powers as '**'")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as err:
        raise SpringnetError(f"force '{text}' is not a valid expression ({err.msg})") from None
    return _Builder(text, symbols).visit(tree.body)


class _Builder:
    def __init__(self, text, symbols):
        self.text = text
        self.symbols = symbols

    def fail(self, what):
        raise SpringnetError(f"force '{self.text}': {what} is not allowed (only {_ALLOWED_TEXT})")

    def visit(self, node):
        method = getattr(self, "visit_" + type(node).__name__, None)
        if method is None:
            self.fail(f"'{type(node).__name__}' syntax")
        return method(node)

    def visit_Constant(self, node):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            self.fail(f"the constant {node.value!r}")
        return sp.Integer(node.value) if isinstance(node.value, int) else sp.Float(node.value)

    def visit_Name(self, node):
        if node.id in self.symbols:
            return self.symbols[node.id]
        if node.id in CONSTANTS:
            return CONSTANTS[node.id]
        if node.id in FUNCTIONS:
            self.fail(f"the function name '{node.id}' without a call")
        known = ", ".join(sorted(self.symbols))
        raise SpringnetError(f"force '{self.text}': unknown name '{node.id}' "
                             f"(known: {known}; other names must be entries of parameters:)")

    def visit_UnaryOp(self, node):
        operand = self.visit(node.operand)
        if isinstance(node.op, ast.USub):
            return -operand
        if isinstance(node.op, ast.UAdd):
            return operand
        self.fail(f"the operator '{type(node.op).__name__}'")

    def visit_BinOp(self, node):
        left, right = self.visit(node.left), self.visit(node.right)
        op = node.op
        if isinstance(op, ast.Add):
            return left + right
        if isinstance(op, ast.Sub):
            return left - right
        if isinstance(op, ast.Mult):
            return left * right
        if isinstance(op, ast.Div):
            return left / right
        if isinstance(op, ast.Pow):
            if right.is_number and abs(float(right)) > MAX_EXPONENT:
                self.fail(f"an exponent larger than {MAX_EXPONENT}")
            return left ** right
        self.fail(f"the operator '{type(op).__name__}'")

    def visit_Call(self, node):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            if isinstance(node.func, ast.Name):
                self.fail(f"calling '{node.func.id}'")
            self.fail("calling a method or attribute")
        if node.keywords:
            self.fail("a keyword argument")
        args = [self.visit(a) for a in node.args]
        if not args:
            self.fail(f"'{node.func.id}()' without arguments")
        try:
            return FUNCTIONS[node.func.id](*args)
        except TypeError:
            self.fail(f"'{node.func.id}' with {len(args)} arguments")
