"""Custom force laws through the whitelist parser (springnet.network.expr): a table of expressions,
each refused with a stated reason or accepted, and none taking more than 2 s to decide.

Hostile laws are short: a power tower of numbers made sympy compute integers of millions of
digits (a hang), ``exp(exp(exp(100)))`` took minutes, ``exp(1e10)`` and ``sqrt(-1)`` were
accepted and gave NaN or silently dropped an imaginary part at run time.
"""
import time

import pytest
import sympy as sp

from springnet.errors import SpringnetError
from springnet.network.expr import MAX_DEPTH, parse_expression

SYMBOLS = {n: sp.Symbol(n, real=True) for n in ("e", "v", "k", "c", "k3", "lam")}

REFUSED = [
    # numbers that are no finite real double
    ("((((9**64)**64)**64)**64)**64", "(9**64)**64 overflows double precision"),
    ("((9**64)**64)**64", "(9**64)**64 overflows double precision"),
    ("exp(exp(exp(100)))*e + c*v", "exp(exp(100)) overflows double precision"),
    ("exp(1e10)*e + c*v", "exp(1e10) overflows double precision"),
    ("cosh(1000)*e", "cosh(1000) overflows double precision"),
    ("1e200**2*e", "1e200**2 overflows double precision"),
    ("1e300*1e10*e", "1e300*1e10 overflows double precision"),
    ("sqrt(-1)*e + k*e", "sqrt(-1) is not real"),
    ("log(-2)*e", "log(-2) is not real"),
    ("(-8)**(1/3)*e", "(-8)**(1/3) is not real"),
    ("(-1)**e", "(-1)**e is not real"),
    ("sqrt(-e**2)*k", "is not real"),
    ("log(0)*e", "log(0) is not finite"),
    ("1/0*e + k*e", "1/0 is a division by zero"),
    ("e/0", "e/0 is a division by zero"),
    ("k*e/(e - e)", "is a division by zero"),
    ("0**-1*e", "0**-1 is a division by zero"),
    ("log(e, 1)", "log(e, 1) is a division by zero"),
    ("1e400*e", "1e400 is too large (beyond double precision)"),
    ("1" + "0" * 301 + "*e", "is too large (beyond double precision)"),
    # exponents
    ("9**9**9**9", "an exponent larger than 64 is not allowed"),
    ("e**65", "an exponent larger than 64 is not allowed"),
    ("10**301*e", "an exponent larger than 64 is not allowed"),
    # nesting
    ("-" * 1000 + "e", f"nested more than {MAX_DEPTH} levels deep"),
    ("-" * 1999 + "e", f"nested more than {MAX_DEPTH} levels deep"),
    ("(" * 300 + "e" + ")" * 300, f"nested more than {MAX_DEPTH} levels deep"),
    ("sin(" * 60 + "e" + ")" * 60, f"nested more than {MAX_DEPTH} levels deep"),
    ("(" * 60 + "e" + "+1)" * 60, f"nested more than {MAX_DEPTH} levels deep"),
    # escapes
    ("e.__class__", "'Attribute' syntax is not allowed"),
    ("e.__class__.__mro__[1].__subclasses__()", "is not allowed"),
    ("__import__('os').system('true')", "is not allowed"),
    ("(lambda: 1)()", "is not allowed"),
    ("lambda x: x", "'Lambda' syntax is not allowed"),
    ("[x for x in (e,)]", "'ListComp' syntax is not allowed"),
    ("{x: 1 for x in (e,)}", "'DictComp' syntax is not allowed"),
    ("import os", "is not a valid expression"),
    ("getattr(e, 'real')", "calling 'getattr' is not allowed"),
    ("exp(x=1)", "a keyword argument is not allowed"),
    ("exp(*[e])", "is not allowed"),
    ("'e'", "the constant 'e' is not allowed"),
    ("1j*e", "is not allowed"),
    ("True*e", "is not allowed"),
    ("e if k else v", "'IfExp' syntax is not allowed"),
    ("e < k", "'Compare' syntax is not allowed"),
    ("~e", "the operator 'Invert' is not allowed"),
    ("e // 2", "the operator 'FloorDiv' is not allowed"),
    ("e ^ 2", "'^' is not allowed"),
    ("exp", "the function name 'exp' without a call is not allowed"),
    ("exp(1, 2)", "'exp' with 2 arguments is not allowed"),
    ("eval('1')", "calling 'eval' is not allowed"),
    ("x*e", "unknown name 'x'"),
    ("e" * 2001, "longer than 2000 characters"),
    ("e\x00", "is not a valid expression"),
]

ACCEPTED = [
    ("k*e + c*v", "c*v + e*k"),
    ("k*e + k3*e**3", "e**3*k3 + e*k"),
    ("k*e**(3/2)", "e**(3/2)*k"),
    ("k*Max(-e, 0)**1.5", "k*Max(0, -e)**1.5"),
    ("Heaviside(-e)*k*e", "e*k*Heaviside(-e, 0)"),
    ("k*lam*(1 - exp(-e/lam))", None),
    ("2*pi*k*e", "2*pi*e*k"),
    ("(9**20)**3*1e-190*k*e", None),
    ("exp(700)*1e-300*k*e", None),
    ("-" * 40 + "e", "e"),
    ("sin(" * 40 + "e" + ")" * 40, None),
    ("sqrt(4)*k*e", "2*e*k"),
    ("Abs(e)*sign(e)*k + c*v", None),
    ("k*e/(1 + (e/lam)**2)", None),
    ("Max(e)*k", "e*k"),
]


@pytest.mark.parametrize("text, message", REFUSED, ids=[t[:40] for t, _ in REFUSED])
def test_refused_quickly_with_reason(text, message):
    t0 = time.perf_counter()
    with pytest.raises(SpringnetError) as info:
        parse_expression(text, SYMBOLS)
    elapsed = time.perf_counter() - t0
    assert message in str(info.value), str(info.value)
    assert elapsed < 2, f"{elapsed:.2f} s"
    assert len(str(info.value)) < 300, str(info.value)


@pytest.mark.parametrize("text, expected", ACCEPTED, ids=[t[:40] for t, _ in ACCEPTED])
def test_accepted(text, expected):
    t0 = time.perf_counter()
    expr = parse_expression(text, SYMBOLS)
    assert time.perf_counter() - t0 < 2
    assert expr.free_symbols <= set(SYMBOLS.values())
    assert not expr.has(sp.I, sp.zoo, sp.nan, sp.oo)
    if expected is not None:
        assert str(expr) == expected


def test_numbers_stay_exact():
    """Integers and fractions are exact sympy numbers, so the equations print as the user wrote them."""
    expr = parse_expression("k*e**3/2 + k*e**(1/3)", SYMBOLS)
    e, k = SYMBOLS["e"], SYMBOLS["k"]
    assert expr == k * e ** 3 / 2 + k * e ** sp.Rational(1, 3)


def test_huge_exact_numbers_become_floats():
    """An exact rational of thousands of digits whose value is an ordinary double is carried as a float:
    the next power cannot make sympy compute millions of digits."""
    big = "(1" + "0" * 299 + "1/1" + "0" * 300 + ")"
    t0 = time.perf_counter()
    expr = parse_expression(f"(({big}**64)**64)**64*k*e", SYMBOLS)
    assert time.perf_counter() - t0 < 2
    assert expr.free_symbols == {SYMBOLS["k"], SYMBOLS["e"]}


def test_division_by_zero_is_not_reported_as_a_rate_law():
    """``1/0*e + k*e`` used to be refused as 'not linear in the rate v'."""
    import springnet
    spec = {"name": "div0", "parameters": {"k": "7.5 N/m"},
            "elements": [{"type": "custom", "between": ["surface", "ground"], "force": "1/0*e + k*e"}]}
    with pytest.raises(SpringnetError) as info:
        springnet.from_dict(spec)
    assert "1/0 is a division by zero" in str(info.value)
    assert "linear" not in str(info.value)
