"""The static sample laws (``tip_force:``, docs/physics.md §6): one definition each.

A static law is a force on the tip at gap ``g = z_tip`` (the surface fixed at 0) and tip velocity ``v``,
without the tip's van der Waals attraction: the DMT repulsion ``(4/3) E* sqrt(R) delta^(3/2)``,
``delta = max(-g, 0)``, in contact, and a damping ``-gamma(g) v``: García's ``eta sqrt(R delta)`` in contact
(``dmt_garcia``), Gotsmann's ``gamma0 exp(-(g + a0)/z0)`` in contact and out of it (``dmt_gotsmann``).

Every user of the laws reads them here: the loader (parameter names, units and ranges), the tip scene's
code generation and ``show`` (the symbolic forms), the generic kernel's data and the force ramps (the numeric
forms), sweeps and fits (the units). The forms are written once, over a namespace of functions: ``NUMERIC``
(floats, :mod:`math`) or :func:`symbolic` (sympy, imported on first use).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace


RANGES = {"positive": " (positive)", "nonnegative": " (not negative)", "poisson": ", in (-1, 0.5]",
          "fraction": ", strictly between 0 and 1"}


def range_problem(name: str, value: float, unit: str, kind: str | None) -> str | None:
    """What is wrong with a parameter's value for its range (a key of RANGES; None: any), or None."""
    unit = f" {unit}" if unit else ""
    if kind == "positive" and not value > 0:
        return f"{name} = {value:g}{unit} must be positive"
    if kind == "nonnegative" and value < 0:
        return f"{name} = {value:g}{unit} must not be negative"
    if kind == "poisson" and not -1 < value < 0.5 + 1e-12:
        return f"{name} = {value:g} must lie in (-1, 0.5]"
    if kind == "fraction" and not 0 < value < 1:
        return (f"{name} = {value:g} must lie strictly between 0 and 1 (a springpot of order 0 is a spring, of "
                "order 1 a dashpot: use a spring or a dashpot element)")
    return None


@dataclass(frozen=True)
class Parameter:
    unit: str                   # SI
    doc: str
    range: str                  # a key of RANGES

    @property
    def described(self) -> str:
        """Its doc with its range (docs/format.md, the JSON schema)."""
        return self.doc + RANGES[self.range]


PARAMETERS = {
    "E_sample": Parameter("Pa", "Young's modulus of the sample", "positive"),
    "E_tip": Parameter("Pa", "Young's modulus of the tip", "positive"),
    "nu_sample": Parameter("", "Poisson ratio of the sample", "poisson"),
    "nu_tip": Parameter("", "Poisson ratio of the tip", "poisson"),
    "R": Parameter("m", "tip radius", "positive"),
    "eta": Parameter("Pa*s", "García's viscosity", "nonnegative"),
    "gamma0": Parameter("kg/s", "Gotsmann's damping", "nonnegative"),
    "z0": Parameter("m", "the decay length of Gotsmann's damping", "positive"),
}
UNITS = {name: p.unit for name, p in PARAMETERS.items()}
HERTZ = ("E_sample", "E_tip", "nu_sample", "nu_tip", "R")       # the DMT repulsion's parameters

NUMERIC = SimpleNamespace(sqrt=math.sqrt, exp=math.exp, ratio=lambda a, b: a / b, max0=lambda x: max(x, 0.0),
                          zero=0.0)
_SYMBOLIC = []


def symbolic():
    """The sympy namespace of the forms."""
    if not _SYMBOLIC:
        import sympy as sp
        _SYMBOLIC.append(SimpleNamespace(sqrt=sp.sqrt, exp=sp.exp, ratio=sp.Rational, max0=lambda x: sp.Max(x, 0),
                                         zero=sp.Integer(0)))
    return _SYMBOLIC[0]


def reduced_modulus(p):
    """E* = 1 / ((1 - nu_tip^2)/E_tip + (1 - nu_sample^2)/E_sample) (numbers or symbols)."""
    return 1 / ((1 - p["nu_tip"] ** 2) / p["E_tip"] + (1 - p["nu_sample"] ** 2) / p["E_sample"])


def hertz(p, Es=None, m=NUMERIC):
    """The Hertz coefficient (4/3) E* sqrt(R): the DMT repulsion is hertz delta^(3/2). ``Es``: E* (default:
    from ``p``)."""
    Es = reduced_modulus(p) if Es is None else Es
    return m.ratio(4, 3) * Es * m.sqrt(p["R"])


def repulsion(coefficient, delta, m=NUMERIC):
    """The DMT repulsion at indentation ``delta`` >= 0 from the Hertz coefficient."""
    return coefficient * delta ** m.ratio(3, 2)


def repulsion_energy(coefficient, delta, m=NUMERIC):
    """Its stored energy, (2/5) hertz delta^(5/2)."""
    return m.ratio(2, 5) * coefficient * delta ** m.ratio(5, 2)


class StaticLaw:
    """One static sample law: its parameters (names; their units, docs and ranges in PARAMETERS) and its force."""
    damping_parameters: tuple[str, ...] = ()
    damps_out_of_contact = False

    def __init__(self, name: str):
        self.name = name
        self.params = HERTZ + self.damping_parameters

    def values(self, parameters) -> dict:
        """The law's parameters in SI from a spec's ``parameters:`` (numbers or quantity strings)."""
        from ..io.units import quantity
        return {k: quantity(parameters[k], UNITS[k], what=f"parameter '{k}'") for k in self.params if k in parameters}

    def damping(self, p, g, a0, delta, m=NUMERIC):
        """The damping coefficient gamma (kg/s), the dissipative force being -gamma v."""
        raise NotImplementedError

    def force(self, p, g, v, a0, contact: bool, Es=None, m=None):
        """``(F_rep, F_diss)`` at gap ``g`` and tip velocity ``v`` in the phase ``contact`` (in contact: the
        repulsion of delta = max(-g, 0), as an integrator's stages may overshoot the contact event). ``p``: the
        law's parameters (numbers or symbols), ``a0`` the tip's intermolecular distance, ``Es`` the reduced
        modulus (default: from ``p``); ``m``: NUMERIC or symbolic() (default)."""
        m = symbolic() if m is None else m
        delta = m.max0(-g) if contact else m.zero
        rep = repulsion(hertz(p, Es, m), delta, m) if contact else m.zero
        diss = -self.damping(p, g, a0, delta, m) * v if contact or self.damps_out_of_contact else m.zero
        return rep, diss


class Garcia(StaticLaw):
    """F_diss = -eta sqrt(R delta) dz/dt while delta > 0 (García)."""
    damping_parameters = ("eta",)

    def damping(self, p, g, a0, delta, m=NUMERIC):
        return p["eta"] * m.sqrt(p["R"] * delta)


class Gotsmann(StaticLaw):
    """F_diss = -gamma0 exp(-(g + a0)/z0) dz/dt, in contact and out of it (Gotsmann)."""
    damping_parameters = ("gamma0", "z0")
    damps_out_of_contact = True

    def damping(self, p, g, a0, delta, m=NUMERIC):
        return p["gamma0"] * m.exp(-(g + a0) / p["z0"])


LAWS = {law.name: law for law in (Garcia("dmt_garcia"), Gotsmann("dmt_gotsmann"))}
