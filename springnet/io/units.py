"""Quantity strings through pint, with a dimension check per parameter.

A bare number is SI; so is a string that is a plain number (YAML 1.1 reads
``5e-5`` as the string "5e-5"). Every quantity is a finite double: NaN,
infinity and values beyond double precision are refused.

Only a number followed by a unit expression goes to pint: unit names,
``* /``, parentheses and powers by a plain number (``N/m^3``, ``m**-2``).
Numbers elsewhere are refused before pint could compute with them
(``(9**9**9) m`` would otherwise never end).
"""
from __future__ import annotations

import functools
import math
import re
import numbers
import sys
from fractions import Fraction

from ..errors import SpringnetError
from .loader import kind_of, shorten

# human names for the units we expect, used in messages
UNIT_NAMES = {
    "N/m": "a stiffness", "N*s/m": "a damping coefficient", "Pa": "a modulus",
    "m": "a length", "Pa*s": "a viscosity", "": "a pure number", "kg/s": "a damping rate",
    "J": "an energy", "N": "a force", "s": "a time", "Hz": "a frequency",
}
# units with a fractional power of the second, one entry per form: a template in which {alpha} stands for
# the element's exponent (a springpot's c_alpha between nodes is N*s^alpha/m), and its human name
FRACTIONAL_UNITS = {
    "N*s^{alpha}/m": "a springpot coefficient",
    "Pa*s^{alpha}": "a material's springpot coefficient",
}
MAX_TEXT = 200             # characters of a quantity string
MAX_UNIT_POWER = 64
_INVALID = "is not a valid quantity (write a number and a unit, e.g. '7.5 N/m', '5e-5 N*s/m', '20 nm')"


def fractional_unit(template: str, alpha: float) -> str:
    """The SI unit of a FRACTIONAL_UNITS ``template`` at exponent ``alpha``: ``N*s^0.2/m``."""
    return template.replace("{alpha}", repr(float(alpha)))


def unit_name(unit: str | None) -> str:
    """What a unit measures, for messages: 'a stiffness' for N/m, 'a springpot coefficient' for N*s^0.2/m."""
    if unit in UNIT_NAMES:
        return UNIT_NAMES[unit]
    for template, name in FRACTIONAL_UNITS.items():
        head, _, tail = template.partition("{alpha}")
        if unit and unit.startswith(head) and unit.endswith(tail):
            try:
                float(unit[len(head):len(unit) - len(tail)])
                return name
            except ValueError:
                pass
    return "another dimension"


@functools.lru_cache(maxsize=1)
def ureg():
    import pint
    reg = pint.UnitRegistry()
    return reg


def quantity(value, unit: str | None, *, what: str = "value") -> float:
    """Convert ``value`` (number or quantity string) to a float in SI ``unit``.

    ``unit=None`` accepts any dimension and converts to SI base units.
    Raises :class:`SpringnetError` with a message naming ``what``.
    """
    if isinstance(value, bool) or value is None or not isinstance(value, (numbers.Real, str)):
        raise SpringnetError(f"{what} is {kind_of(value)}, not a number or a quantity (e.g. '20 nm')")
    if isinstance(value, numbers.Real):
        try:
            out = float(value)
        except OverflowError:
            raise SpringnetError(f"{what} = {shorten(value)} is too large (beyond double precision)") from None
        written = out
    else:
        text = value.strip()
        if _UNDERSCORED.match(text):        # Python's float() reads '7_5' as 75
            raise SpringnetError(f"{what} = '{shorten(text)}': '_' between digits is not part of a number springnet "
                                 f"reads (write '{shorten(text.replace('_', ''))}' if that is meant)")
        if any(c.isdecimal() and not c.isascii() for c in text):     # ... and '١٢' as 12
            raise SpringnetError(f"{what} = '{shorten(text)}': write its digits as 0-9")
        m = _NUMBER.match(text)
        written = float(m.group(1)) if m else None
        try:
            out = float(text)
        except ValueError:
            out = _parse_with_pint(text, unit, what)
        if m and written == 0 and not _is_zero(m.group(1)):
            written = math.inf               # a nonzero number written with an exponent below double precision
    return _finite(out, value, what, written)


def _is_zero(number_text: str) -> bool:
    """Whether a decimal number's text (``0.0e5``, ``-0``) is zero as written (not merely below double precision)."""
    return not any(c in "123456789" for c in number_text.lower().split("e")[0])


def _finite(out: float, value, what: str, written=None) -> float:
    """``out`` (the SI value of ``value``, whose number as written is ``written``) if it is a finite double
    that did not underflow: NaN, infinity, values beyond double precision and nonzero values that come out
    below the smallest normal double (2.2e-308: 0 or a subnormal) are refused."""
    if math.isnan(out):
        raise SpringnetError(f"{what} = {kind_of(value)} is not a number (NaN)")
    if math.isinf(out):
        if isinstance(value, float) or "inf" in str(value).lower():
            raise SpringnetError(f"{what} = {kind_of(value)} is not finite")
        raise SpringnetError(f"{what} = {kind_of(value)} is too large (beyond double precision)")
    if abs(out) < sys.float_info.min and written not in (None, 0):
        raise SpringnetError(f"{what} = {kind_of(value)} is too small (beyond double precision: it would be "
                             + ("0" if out == 0 else "a subnormal number") + f", below {sys.float_info.min:.3g} in SI)")
    return out


_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")
_UNDERSCORED = re.compile(r"^[-+]?[0-9.]*(?:[eE][-+]?)?[0-9]*[0-9]_")     # 7_5, 1_000, 1e3_0, 7_5 N/m
_POWER = re.compile(r"(\*\*|\^)\s*(\(\s*[-+]?\d+(?:\.\d+)?\s*\)|[-+]?\d+(?:\.\d+)?(?![\w.]))")
_UNIT_TEXT = re.compile(r"(?:[^\W\d]\w*|(?<![\w.])1(?![\w.])|[\s*/()°%\x00])*")


def _check_unit_text(unit_text: str, what: str, text: str) -> None:
    """A unit expression: names, '*', '/', parentheses, and powers by one plain number."""
    powers = [float(number.strip("() ")) for _, number in _POWER.findall(unit_text)]
    rest = _POWER.sub("\x00", unit_text)          # each power by a number becomes one marker
    if (not _UNIT_TEXT.fullmatch(rest) or "**" in rest or "^" in rest or re.search(r"\x00\s*\x00", rest)
            or any(abs(p) > MAX_UNIT_POWER for p in powers)):
        raise SpringnetError(f"{what} = '{shorten(text)}' {_INVALID}")
    if re.search(r"(?:^|[*/(])\s*\x00", rest):   # '5**2 s': a power of the number, or of nothing
        raise SpringnetError(f"{what} = '{shorten(text)}': a power must follow a unit (springnet does no arithmetic "
                             "on the number: write the number itself, e.g. '25 s', not '5**2 s')")


# a decimal prefix on the unit asked for ('nm' for m, 'kHz' for Hz, 'mN/m' for N/m): the power of ten,
# applied as _parse_with_pint applies pint's factor (tests/unit/test_imports.py checks every pair
# against pint); anything else goes to pint
_PREFIX_POWERS = {"": 0, "f": -15, "p": -12, "n": -9, "u": -6, "\u00b5": -6, "\u03bc": -6, "m": -3,
                  "k": 3, "M": 6, "G": 9, "T": 12}
_PREFIXABLE = ("m", "s", "Hz", "N", "J", "Pa", "N/m", "N*s/m", "Pa*s", "W")
_PREFIXED = {(prefix + base, base): power for base in _PREFIXABLE for prefix, power in _PREFIX_POWERS.items()}
_PREFIXED.update({("cm", "m"): -2, ("kg/s", "kg/s"): 0})


def _parse_with_pint(text: str, unit: str | None, what: str) -> float:
    """Number times the SI factor of its unit; powers of ten are divided, not multiplied,
    so that '20 us' is exactly 2e-05."""
    if len(text) > MAX_TEXT:
        raise SpringnetError(f"{what} = '{shorten(text, 40)}' is too long to be a quantity")
    m = _NUMBER.match(text)
    if m and m.group(2):
        number = float(m.group(1))
        power = _PREFIXED.get((m.group(2), unit))
        if power is not None:            # '80 nm' as 'm': exactly pint's result, without loading pint
            return number / 10 ** -power if power < 0 else number * float(10 ** power)
        factor = _unit_factor(_parse(m.group(2), what, text), unit, what, text)
        if 0 < abs(factor) < 1:
            inv = 1.0 / factor
            if abs(inv - round(inv)) <= 1e-9 * abs(inv):
                return number / round(inv)
        return number * factor
    return _unit_factor(_parse(text, what, text), unit, what, text)


def _parse(unit_text: str, what: str, text: str):
    """The pint quantity of one unit expression (``1 * unit_text``)."""
    import pint
    _check_unit_text(unit_text, what, text)
    try:
        return ureg().Quantity("1 " + unit_text)
    except (pint.UndefinedUnitError, pint.errors.DefinitionSyntaxError) as err:
        raise SpringnetError(f"{what} = '{shorten(text)}': unknown unit ({shorten(err)})") from None
    except Exception:  # pint raises a variety of parser errors
        raise SpringnetError(f"{what} = '{shorten(text)}' {_INVALID}") from None


def _unit_factor(q, unit: str | None, what: str, text: str) -> float:
    import pint
    reg = ureg()
    if not isinstance(q, reg.Quantity):
        return float(q)
    try:
        if unit is None:
            mag = q.to_base_units().magnitude
        else:
            mag = q.to(unit if unit else "dimensionless").magnitude
    except pint.DimensionalityError:
        want = f"{unit or 'dimensionless'} ({unit_name(unit)})"
        raise SpringnetError(
            f"{what} = '{shorten(text)}' has the wrong unit: expected {want}, got {q.dimensionality}"
        ) from None
    try:
        return float(mag)
    except (TypeError, ValueError, OverflowError):
        raise SpringnetError(f"{what} = '{shorten(text)}' is not a single number") from None


def dimension(value) -> dict | None:
    """The dimension of a raw value as {'[length]': Fraction(1), ...}, or None for a bare number
    (SI, but of no stated dimension). ``value`` must be a valid quantity (see :func:`quantity`)."""
    if not isinstance(value, str):
        return None
    text = value.strip()
    try:
        float(text)
        return None
    except ValueError:
        pass
    m = _NUMBER.match(text)
    q = _parse(m.group(2) if m and m.group(2) else text, "value", text)
    return {k: Fraction(v).limit_denominator(1000) for k, v in q.dimensionality.items()}


def unit_dimension(unit: str) -> dict:
    """The dimension of an SI unit string such as 'N/m' ('' is dimensionless)."""
    if not unit:
        return {}
    return {k: Fraction(v).limit_denominator(1000) for k, v in ureg().Quantity(1, unit).dimensionality.items()}


# ---------------------------------------------------------------------------- bare numbers
# A bare number is SI. Where it is implausible for its key it was most likely meant in another unit (z_c: 80
# meaning 80 nm): springnet runs it as written and warns. The rules, one per row (docs/format.md lists them):
# SI unit, the keys it applies to (None: every key of that unit), the largest plausible value in SI and as
# said in the warning, the largest as a multiple of the run's free amplitude A_01 (None: no such bound), and
# the unit the warning suggests.
PLAUSIBLE = (
    ("m", ("z_c", "from", "to", "free_amplitude", "free_amplitude_2"), 1e-3, "1 mm", 100.0, "nm"),
    ("s", ("duration",), 3600.0, "1 h", None, "us"),
    ("N/m", None, 1e6, "1e6 N/m", None, "mN/m"),
)


def is_bare(value) -> bool:
    """Whether a raw value is a bare number (a number, or a string that is only a number): SI by rule."""
    if isinstance(value, bool):
        return False
    if isinstance(value, numbers.Real):
        return True
    if isinstance(value, str):
        try:
            float(value.strip())
            return True
        except ValueError:
            return False
    return False


def implausible(key: str, value, unit: str | None, si: float, free_amplitude: float | None = None) -> str | None:
    """The warning for a bare number ``value`` (read as ``si`` in ``unit``) of ``key`` that a rule of
    PLAUSIBLE finds implausible, or None. ``free_amplitude``: A_01 of the run, where there is one."""
    if not unit or not is_bare(value):
        return None
    for rule_unit, keys, limit, said, per_a01, meant in PLAUSIBLE:
        if unit != rule_unit or (keys is not None and key not in keys):
            continue
        bounds = [(limit, said)]
        if per_a01 is not None and free_amplitude and key != "free_amplitude":
            bounds.append((per_a01 * free_amplitude, f"{per_a01:g} x A_01 = {human(per_a01 * free_amplitude, unit)}"))
        beyond = [text for bound, text in bounds if abs(si) > bound]
        if beyond:
            shown = shorten(value, 30)
            return (f"{key} = {shown} is read as {shown} {unit} (a bare number is SI), beyond {beyond[0]}: write the "
                    f"unit meant, e.g. '{shown} {meant}' ('{shown} {unit}' keeps it and silences this warning)")
    return None


# ---------------------------------------------------------------------------- SI factors of unit texts
def si_factor(unit_text: str, unit: str | None, *, what: str = "unit") -> tuple[float, bool]:
    """How to bring a value in ``unit_text`` (e.g. 'nN', 'ms') to the SI ``unit`` ('N', 's'; '' or '1'
    dimensionless; None: SI base units): ``(factor, divide)``, meaning value / factor when ``divide``
    (a power of ten below one, kept exact: 1 nN is exactly 1e-9 N) and value * factor otherwise."""
    text = (unit_text or "").strip()
    target = "" if unit in ("1", "") else unit
    if text in ("", "1") and target == "":
        return 1.0, False
    if text == target:
        return 1.0, False
    factor = quantity(f"1 {text}", target, what=what)
    if 0 < abs(factor) < 1:
        inv = 1.0 / factor
        if abs(inv - round(inv)) <= 1e-9 * abs(inv):
            return float(round(inv)), True
    return factor, False


# ---------------------------------------------------------------------------- readable values
ELECTRONVOLT = 1.602176634e-19      # J
PREFIXES = {-24: "y", -21: "z", -18: "a", -15: "f", -12: "p", -9: "n", -6: "µ", -3: "m", 0: "",
            3: "k", 6: "M", 9: "G", 12: "T", 15: "P", 18: "E"}
UNPREFIXED = ("", "1", "deg", "%")          # dimensionless, or units that take no SI prefix here


def prefixed(value: float, unit: str) -> tuple[float, str]:
    """``(factor, prefixed unit)`` that reads ``value`` best: the SI prefix (a power of 1000) that puts its
    magnitude in [1, 1000), e.g. (1e-9, 'nm') for 8.1e-08 m; (1.0, unit) for zero, non-finite values and
    units of :data:`UNPREFIXED`, and beyond the prefixes yocto to exa."""
    if unit in UNPREFIXED or not math.isfinite(value) or value == 0:
        return 1.0, unit
    if unit.startswith("kg"):                    # the prefix goes on the gram: 3e-7 kg/s is 300 µg/s
        grams = value * 1e3
        factor, shown = prefixed(grams, unit[1:])
        beyond = factor == 1.0 and not 1.0 <= abs(float(f"{grams:.2e}")) < 1e3
        return (1.0, unit) if beyond else (factor / 1e3, shown)
    magnitude = abs(float(f"{value:.2e}"))       # 999.96 nm reads 1 µm
    power = 3 * math.floor(math.log10(magnitude) / 3)
    if power not in PREFIXES:                    # beyond yocto..exa: the plain unit, with an exponent
        return 1.0, unit
    return 10.0 ** power, PREFIXES[power] + unit


PREFIXED = ("N/m", "N*s/m", "Pa", "Pa*s", "m", "s", "N", "J", "Hz")     # units an SI prefix reads right on


def parameter_text(value, unit: str | None, digits: int = 3) -> str:
    """A parameter's value with its unit (``show``, the schematics): an SI prefix on the units of
    :data:`PREFIXED` ('7.5 N/m', '50 µN*s/m'), none on others ('3e-07 kg/s', '2 m**2/s': a prefix on their
    first symbol would misread them); dimensionless ('' or '1') bare, ``unit`` None the number alone."""
    if unit is None:
        return f"{value:.{digits}g}"
    if unit in ("", "1"):
        return human(value, "", digits=digits)
    if unit in PREFIXED:
        return human(value, unit, digits=digits)
    return f"{value:.{digits}g} {unit}"


def _significant(value: float, digits: int) -> str:
    """``value`` to ``digits`` significant digits, no trailing zeros, no exponent for 1e-4 <= |value| < 1e15."""
    rounded = float(f"{value:.{digits - 1}e}")
    if rounded == int(rounded) and abs(rounded) < 1e15:
        return str(int(rounded))
    return f"{rounded:.{digits}g}"


def human(value, unit: str = "", digits: int = 3) -> str:
    """A value with its unit, readable: ``human(8.13e-8, 'm')`` is '81.3 nm', ``human(2.71e-18, 'J')``
    '2.71 aJ', ``human(104.2, 'deg')`` '104 deg', ``human(4.0, 'N/m')`` '4 N/m', ``human(0.8143, '1')``
    '0.814'. ``digits`` significant digits; SI prefixes from yocto to exa (beyond: '1e-30 J'); units of
    :data:`UNPREFIXED` ('1' and '' are dimensionless: no unit is printed) keep their unit; None is 'none',
    booleans 'true' and 'false' (as in JSON), text is printed as it is."""
    suffix = "" if unit in ("", "1") else f" {unit}"
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str) or not isinstance(value, numbers.Real):
        return str(value)
    if isinstance(value, numbers.Integral):
        return f"{int(value)}{suffix}"
    value = float(value)
    if not math.isfinite(value):
        return f"{value}{suffix}"
    factor, shown = prefixed(value, unit)
    text = _significant(value / factor, digits)
    return f"{text} {shown}" if shown not in ("", "1") else text
