"""Element types: one small class each, in a registry.

An element joins node ``a`` to node ``b``; extension ``e = x_a - x_b``, rate
``v = de/dt``. ``force(e, v, p)`` is the law ``f(e, v)``; the element exerts
``-f`` on ``a`` and ``+f`` on ``b`` (docs/physics.md §2). Rate terms must be linear in
``v``; the split ``f = f0(e) + f1(e) v`` is done symbolically and checked.
"""
from __future__ import annotations

import sympy as sp

from ..errors import SpringnetError
from ..io.loader import kind_of
from ..io.units import FRACTIONAL_UNITS, fractional_unit
from .expr import parse_expression
from .static import HERTZ, PARAMETERS, hertz, repulsion, symbolic

REGISTRY: dict[str, type["ElementType"]] = {}

# The modulus form of an element kind (docs/physics.md §14): kind -> (stiffness key, modulus key, modulus unit).
# A network whose elements all give the modulus key is a material: E plays k, eta plays c (per unit area and
# length), so the engines run it unchanged. One entry per kind that has such a form.
MODULUS_FORMS: dict[str, tuple[str, str, str]] = {
    "spring": ("k", "E", "Pa"),
    "dashpot": ("c", "eta", "Pa*s"),
    "springpot": ("c_alpha", "c_alpha", "Pa*s^{alpha}"),   # one key: its unit follows the rest of the model
}
MODULUS_DOCS = {"E": "Young's modulus (not negative; a material's spring)",
                "eta": "viscosity (positive; a material's dashpot)"}


def modulus_keys(etype: str) -> tuple[str, ...]:
    """The key a kind takes in a material besides its own parameters (``E`` of a spring), if any."""
    entry = MODULUS_FORMS.get(etype)
    return (entry[1],) if entry and entry[1] != entry[0] else ()


def form_of(etype: str, raw) -> str | None:
    """``"modulus"`` or ``"stiffness"``: which form an element written as ``raw`` (its YAML mapping) takes; None
    when it does not say (neither key written, or a kind whose two keys are one name)."""
    entry = MODULUS_FORMS.get(etype)
    if entry is None:
        return "stiffness"
    stiff, mod, _ = entry
    if stiff == mod:
        return None
    if mod in raw:
        return "modulus"
    return "stiffness" if stiff in raw else None


def register(cls):
    REGISTRY[cls.name] = cls
    return cls


class ElementType:
    """Base class. Subclasses set ``name``, ``params`` (name -> SI unit), ``param_docs`` (name -> a short
    description, for docs/format.md and the JSON schema) and ``law``."""
    name = ""
    params: dict[str, str] = {}
    param_docs: dict[str, str] = {}
    positive: tuple[str, ...] = ()       # parameters that must be > 0
    nonnegative: tuple[str, ...] = ()    # parameters that must be >= 0
    poisson: tuple[str, ...] = ()        # Poisson ratios, in (-1, 0.5]
    primary: str | None = None           # the parameter that names the element in outputs
    extra_keys: tuple[str, ...] = ()     # YAML keys other than parameters
    optional: dict[str, str] = {}        # optional YAML keys other than parameters -> their JSON-schema kind
    extra_docs: dict[str, str] = {}      # ... and what docs/format.md and the JSON schema say of each
    fractional = False                   # a law with memory (no f(e, v)): network.springpot

    modulus = False                      # the modulus form (MODULUS_FORMS): an element of a material

    def __init__(self, spec: dict | None = None, modulus: bool = False):
        self.spec = spec or {}
        if modulus:
            self._as_modulus()

    def _as_modulus(self):
        """This element in its modulus form: the stiffness key replaced by the modulus key and unit (the law,
        which reads ``p[self.primary]``, is the same)."""
        stiff, mod, unit = MODULUS_FORMS[self.name]
        rename = {stiff: mod}
        self.params = {rename.get(k, k): (unit if k == stiff else u) for k, u in self.params.items()}
        self.param_docs = {rename.get(k, k): MODULUS_DOCS.get(mod, d) if k == stiff else d
                           for k, d in self.param_docs.items()}
        for attr in ("positive", "nonnegative", "poisson"):
            setattr(self, attr, tuple(rename.get(k, k) for k in getattr(self, attr)))
        self.primary = rename.get(self.primary, self.primary)
        self.modulus = True

    def parameter_names(self) -> list[str]:
        return list(self.params)

    def parameter_unit(self, pname):
        return self.params.get(pname)

    def unit_of(self, pname, values: dict):
        """The SI unit of parameter ``pname`` given the values resolved before it (``values``, in the order of
        ``params``): its entry in ``params``, unless the unit depends on another parameter (a springpot's)."""
        return self.parameter_unit(pname)

    def range_of(self, pname):
        """The parameter's range (a key of network.static.RANGES), None: any value."""
        return "positive" if pname in self.positive else "nonnegative" if pname in self.nonnegative else \
            "poisson" if pname in self.poisson else None

    def law(self, e, v, p):  # pragma: no cover - abstract
        raise NotImplementedError


@register
class Spring(ElementType):
    """Linear spring: f = k e (in a material: stress = E strain)."""
    name = "spring"
    params = {"k": "N/m"}
    param_docs = {"k": "stiffness (not negative)"}
    nonnegative = ("k",)
    primary = "k"

    def law(self, e, v, p):
        return p[self.primary] * e


@register
class Dashpot(ElementType):
    """Linear dashpot: f = c v (in a material: stress = eta strain rate)."""
    name = "dashpot"
    params = {"c": "N*s/m"}
    param_docs = {"c": "damping coefficient (positive)"}
    positive = ("c",)
    primary = "c"

    def law(self, e, v, p):
        return p[self.primary] * v


@register
class Springpot(ElementType):
    """Scott-Blair's fractional element: f = c_alpha D^alpha e (Caputo, from rest at t = 0), 0 < alpha < 1;
    K*(w) = c_alpha (i w)^alpha. It has no law f(e, v): network.springpot gives its K(s), and the Maxwell
    ladder that stands for it in time-domain scenes over the band they need."""
    name = "springpot"
    form = "N*s^{alpha}/m"                    # the unit of c_alpha: a template of io.units.FRACTIONAL_UNITS
    params = {"alpha": "", "c_alpha": form}  # (alpha first: the unit of c_alpha is read at its value)
    param_docs = {"alpha": "fractional order, strictly between 0 (a spring) and 1 (a dashpot)",
                  "c_alpha": "springpot coefficient, in N*s^alpha/m (positive)"}
    positive = ("c_alpha",)
    optional = {"band": "band", "tolerance": "number"}
    extra_docs = {"band": "[f_lo, f_hi]: the frequency band (Hz) over which a time-domain scene's Maxwell "
                          "ladder must match c_alpha (i w)^alpha (default: the band the scene needs)",
                  "tolerance": "largest relative error of the ladder's K* over that band (default 1e-4)"}
    fractional = True
    primary = "c_alpha"
    assert form in FRACTIONAL_UNITS
    TOLERANCE = 1e-4

    def __init__(self, spec=None, modulus=False):
        super().__init__(spec, modulus)
        from ..io.units import quantity
        self.band = None
        band = self.spec.get("band")
        if band is not None:
            if not isinstance(band, list) or len(band) != 2:
                raise SpringnetError(f"band must list two frequencies [f_lo, f_hi], e.g. [1 Hz, 1 MHz], not "
                                     f"{kind_of(band)}")
            lo, hi = (quantity(f, "Hz", what=f"band {name}") for f, name in zip(band, ("f_lo", "f_hi")))
            if not 0 < lo < hi:
                raise SpringnetError(f"band [{lo:g} Hz, {hi:g} Hz] must have 0 < f_lo < f_hi")
            self.band = (lo, hi)
        self.tolerance = self.TOLERANCE
        if self.spec.get("tolerance") is not None:
            tol = quantity(self.spec["tolerance"], "", what="tolerance")
            if not 0 < tol < 1:
                raise SpringnetError(f"tolerance = {tol:g} must lie strictly between 0 and 1 (a relative error of K*)")
            self.tolerance = tol

    def unit_of(self, pname, values):
        if pname != "c_alpha":
            return self.parameter_unit(pname)
        alpha = values.get("alpha")
        # N*s^alpha/m, or Pa*s^alpha in a material (the modulus form, MODULUS_FORMS)
        return fractional_unit(self.params["c_alpha"], alpha) if alpha is not None and 0 < alpha < 1 else None

    def range_of(self, pname):
        return "fraction" if pname == "alpha" else super().range_of(pname)

    def law(self, e, v, p):
        raise SpringnetError("a springpot has no force law f(e, v) (its force depends on the whole history of e)")


@register
class DMT(ElementType):
    """Compression-only Hertz/DMT equilibrium spring: f = -(4/3) E* sqrt(R) delta^(3/2), delta = max(-e, 0)."""
    name = "dmt"
    params = {k: PARAMETERS[k].unit for k in HERTZ}             # the static laws' Hertz parameters
    param_docs = {k: PARAMETERS[k].described for k in HERTZ}
    positive = tuple(k for k in HERTZ if PARAMETERS[k].range == "positive")
    poisson = tuple(k for k in HERTZ if PARAMETERS[k].range == "poisson")

    def law(self, e, v, p):
        m = symbolic()
        return -repulsion(hertz(p, m=m), m.max0(-e), m)


@register
class HertzDashpot(ElementType):
    """García's contact dashpot: f = eta sqrt(R delta) de/dt while delta = max(-e, 0) > 0."""
    name = "hertz_dashpot"
    params = {"eta": "Pa*s", "R": "m"}
    param_docs = {"eta": "viscosity (positive)", "R": "tip radius (positive)"}
    positive = ("eta", "R")
    primary = "eta"

    def law(self, e, v, p):
        return p["eta"] * sp.sqrt(p["R"] * sp.Max(-e, 0)) * v


@register
class Custom(ElementType):
    """Any force law ``force: "<expression in e, v and parameter names>"``."""
    name = "custom"
    params = {}
    extra_keys = ("force",)
    param_docs = {"force": "the law f(e, v) as an expression in e, v and names from parameters:, linear in v"}

    def __init__(self, spec=None, parameter_names=()):
        super().__init__(spec)
        text = self.spec.get("force")
        if text is None:
            raise SpringnetError("missing key 'force' (a custom element needs force: \"<expression in e, v>\")")
        if not isinstance(text, str):
            raise SpringnetError(f"force must be a string expression in e and v (e.g. \"k*e + c*v\"), not {kind_of(text)}")
        self.text = text
        syms = {n: sp.Symbol(n, real=True) for n in parameter_names}
        syms["e"] = E_SYM
        syms["v"] = V_SYM
        self.expr = parse_expression(self.text, syms)
        self.used = sorted(s.name for s in self.expr.free_symbols if s.name not in ("e", "v"))
        self.params = {n: None for n in self.used}

    def law(self, e, v, p):
        sub = {sp.Symbol(n, real=True): p[n] for n in self.used}
        sub[E_SYM] = e
        sub[V_SYM] = v
        return self.expr.xreplace(sub)


E_SYM = sp.Symbol("e", real=True)
V_SYM = sp.Symbol("v", real=True)


def split_rate(expr):
    """Split ``f(e, v)`` into ``(f0(e), f1(e))`` with ``f = f0 + f1 v``; raise if not linear in v."""
    f1 = sp.diff(expr, V_SYM)
    if f1.has(V_SYM) or sp.simplify(sp.diff(f1, V_SYM)) != 0:
        raise SpringnetError("force law is not linear in the rate v (rate terms must be of the form f1(e)*v)")
    f0 = expr.xreplace({V_SYM: 0})
    if sp.simplify(expr - (f0 + f1 * V_SYM)) != 0:
        raise SpringnetError("force law is not linear in the rate v")
    return f0, f1
