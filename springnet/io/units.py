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
from fractions import Fraction

from ..errors import SpringnetError
from .loader import kind_of, shorten

# human names for the units we expect, used in messages
UNIT_NAMES = {
    "N/m": "a stiffness", "N*s/m": "a damping coefficient", "Pa": "a modulus",
    "m": "a length", "Pa*s": "a viscosity", "": "a pure number", "kg/s": "a damping rate",
    "J": "an energy", "N": "a force", "s": "a time", "Hz": "a frequency",
}
MAX_TEXT = 200             # characters of a quantity string
MAX_UNIT_POWER = 64
_INVALID = "is not a valid quantity (write a number and a unit, e.g. '7.5 N/m', '5e-5 N*s/m', '20 nm')"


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
    else:
        text = value.strip()
        try:
            out = float(text)
        except ValueError:
            out = _parse_with_pint(text, unit, what)
    return _finite(out, value, what)


def _finite(out: float, value, what: str) -> float:
    if math.isnan(out):
        raise SpringnetError(f"{what} = {kind_of(value)} is not a number (NaN)")
    if math.isinf(out):
        if isinstance(value, float) or "inf" in str(value).lower():
            raise SpringnetError(f"{what} = {kind_of(value)} is not finite")
        raise SpringnetError(f"{what} = {kind_of(value)} is too large (beyond double precision)")
    return out


_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")
_POWER = re.compile(r"(\*\*|\^)\s*(\(\s*[-+]?\d+(?:\.\d+)?\s*\)|[-+]?\d+(?:\.\d+)?(?![\w.]))")
_UNIT_TEXT = re.compile(r"(?:[^\W\d]\w*|(?<![\w.])1(?![\w.])|[\s*/()°%\x00])*")


def _check_unit_text(unit_text: str, what: str, text: str) -> None:
    """A unit expression: names, '*', '/', parentheses, and powers by one plain number."""
    powers = [float(number.strip("() ")) for _, number in _POWER.findall(unit_text)]
    rest = _POWER.sub("\x00", unit_text)          # each power by a number becomes one marker
    if (not _UNIT_TEXT.fullmatch(rest) or "**" in rest or "^" in rest or re.search(r"\x00\s*\x00", rest)
            or any(abs(p) > MAX_UNIT_POWER for p in powers)):
        raise SpringnetError(f"{what} = '{shorten(text)}' {_INVALID}")


def _parse_with_pint(text: str, unit: str | None, what: str) -> float:
    """Number times the SI factor of its unit; powers of ten are divided, not multiplied,
    so that '20 us' is exactly 2e-05."""
    if len(text) > MAX_TEXT:
        raise SpringnetError(f"{what} = '{shorten(text, 40)}' is too long to be a quantity")
    m = _NUMBER.match(text)
    if m and m.group(2):
        number = float(m.group(1))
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
        want = f"{unit or 'dimensionless'} ({UNIT_NAMES.get(unit, 'another dimension')})"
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


def check_dimension(value, unit):
    """True if the raw value (number or string) is compatible with ``unit``."""
    try:
        quantity(value, unit)
        return True
    except SpringnetError:
        return False
