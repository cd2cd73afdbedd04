"""Dimension check of custom force laws (springnet.network.dimensions): every additive term a force.

``force: "k + c*v"`` with k in N/m used to be accepted silently.
"""
import pytest

import springnet
from springnet.errors import SpringnetError
from springnet.network.dimensions import describe, _vec
from springnet.io.units import unit_dimension


def model(force, parameters, extra=()):
    return {"name": "law", "parameters": parameters,
            "elements": [{"type": "custom", "between": ["surface", "ground"], "force": force}, *extra]}


SPRING_K = {"type": "spring", "between": ["surface", "ground"], "k": "k"}
DASHPOT_C = {"type": "dashpot", "between": ["surface", "ground"], "c": "c"}

# (law, parameters, other elements, the unit of each parameter: stated, or inferred from the law)
KC = {"k": "N/m", "c": "N*s/m"}
ACCEPTED = [
    ("k*e + c*v", {"k": "7.5 N/m", "c": "5e-5 N*s/m"}, (), KC),
    ("k*e + c*v", {"k": 7.5, "c": 5e-5}, (), KC),                   # bare numbers: inferred
    ("k*e + k3*e**3", {"k": "5 N/m", "k3": "2e17 N/m^3"}, (), {"k": "N/m", "k3": "N/m^3"}),
    ("k*Max(-e, 0)**1.5", {"k": "1e5 N/m^1.5"}, (), {"k": "N/m^(3/2)"}),
    ("k*Max(-e, 0)**1.5", {"k": 1e5}, (), {"k": "N/m^(3/2)"}),
    ("k*lam*(1 - exp(-e/lam))", {"k": "5 N/m", "lam": 2e-9}, (), {"k": "N/m", "lam": "m"}),   # lam inferred
    ("k*(e - 1e-9)", {"k": "5 N/m"}, (), {"k": "N/m"}),              # an added number is SI
    ("k*e + 1e-9", {"k": "5 N/m"}, (), {"k": "N/m"}),                # ... also a constant force
    ("Heaviside(-e)*k*e", {"k": "5 N/m"}, (), {"k": "N/m"}),
    ("k*Abs(e)*sign(e)", {"k": "5 N/m"}, (), {"k": "N/m"}),
    ("k*sqrt(e**2)", {"k": "5 N/m"}, (), {"k": "N/m"}),
    ("F0*tanh(e/lam)", {"F0": "1 nN", "lam": "1 nm"}, (), {"F0": "N", "lam": "m"}),
    ("k*e + c*v", {"k": 7.5, "c": 5e-5}, (SPRING_K, DASHPOT_C), KC),  # the same k and c as the spring's
    ("E*R**2*e/R", {"E": "1 GPa", "R": "10 nm"}, (), {"E": "N/m^2", "R": "m"}),
    ("a*b*e", {"a": 1.0, "b": 2.0}, (), {"a": None, "b": None}),     # undetermined: not checked
]

REFUSED = [
    ("k + c*v", {"k": "7.5 N/m", "c": "5e-5 N*s/m"}, (),
     "force 'k + c*v': the term k is N/m but a force law's terms must be forces (N)"),
    ("k*e + c*e", {"k": "7.5 N/m", "c": "5e-5 N*s/m"}, (), "the term c*e is N*s but"),
    ("k*e + k*v", {"k": 7.5}, (), "the term k*v is N/s but"),
    ("k", {"k": 7.5}, (SPRING_K,), "the term k is N/m"),
    ("c*e", {"c": 5e-5}, (DASHPOT_C,), "the term c*e is N*s"),
    ("k*e*exp(e)", {"k": "7.5 N/m"}, (), "the argument of exp is m but must be dimensionless"),
    ("k*e*log(e)", {"k": "7.5 N/m"}, (), "the argument of log is m but must be dimensionless"),
    ("k*e*sin(c)", {"k": "7.5 N/m", "c": "5e-5 N*s/m"}, (), "the argument of sin is N*s/m"),
    ("k*Max(e, F)", {"k": "7.5 N/m", "F": "1 nN"}, (), "the arguments of Max(F, e) differ: e is m but F is N"),
    ("k*(e + v)", {"k": "7.5 N/m"}, (), "the terms of e + v differ: v is m/s but e is m"),
    ("k*e**2", {"k": "7.5 N/m"}, (), "the term e**2*k is N*m but"),
    ("k*sqrt(e)", {"k": "7.5 N/m"}, (), "is N/m^(1/2) but"),
    ("k*e**k", {"k": "7.5 N/m"}, (), "the base of e**k, a power by a variable, is m but must be dimensionless"),
    ("(e/lam)**k", {"k": "7.5 N/m", "lam": "1 nm"}, (), "the exponent of (e/lam)**k is N/m but must be dimensionless"),
    ("E*e", {"E": "3 GPa"}, (), "the term E*e is N/m but"),
]


@pytest.mark.parametrize("force, parameters, extra, units", ACCEPTED, ids=[a[0] for a in ACCEPTED])
def test_accepted(force, parameters, extra, units):
    """Accepted, and each parameter has the unit its quantity string states or the law implies."""
    assert springnet.from_dict(model(force, parameters, extra)).parameter_units() == units


@pytest.mark.parametrize("force, parameters, extra, message", REFUSED, ids=[r[0] for r in REFUSED])
def test_refused(force, parameters, extra, message):
    with pytest.raises(SpringnetError) as info:
        springnet.from_dict(model(force, parameters, extra))
    text = str(info.value)
    assert message in text, text
    assert "element 1 (custom surface-ground)" in text, text


def test_second_custom_element_conflicts_with_first():
    """A bare-number parameter inferred from one law and used otherwise in another."""
    spec = model("k*e", {"k": 7.5}, ({"type": "custom", "between": ["surface", "ground"], "force": "k*v"},))
    with pytest.raises(SpringnetError) as info:
        springnet.from_dict(spec)
    text = str(info.value)
    assert "element 2 (custom surface-ground)" in text
    assert "the term k*v is N/s" in text and "taken as N/m from e*k in element 1" in text


@pytest.mark.parametrize("unit, text", [("N/m", "N/m"), ("N*s/m", "N*s/m"), ("m/s", "m/s"), ("m", "m"),
                                        ("Pa", "N/m^2"), ("J", "N*m"), ("Hz", "1/s"), ("", "dimensionless"),
                                        ("Pa*s", "N*s/m^2"), ("N/m^1.5", "N/m^(3/2)")])
def test_describe(unit, text):
    assert describe(_vec(unit_dimension(unit))) == text
