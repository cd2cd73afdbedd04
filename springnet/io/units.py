"""Quantity strings through pint, with a dimension check per parameter.

A bare number is SI; so is a string that is a plain number (YAML 1.1 reads
``5e-5`` as the string "5e-5").
"""
from __future__ import annotations

import functools
import math
import re
import numbers

from ..errors import SpringnetError

# human names for the units we expect, used in messages
UNIT_NAMES = {
    "N/m": "a stiffness", "N*s/m": "a damping coefficient", "Pa": "a modulus",
    "m": "a length", "Pa*s": "a viscosity", "": "a pure number", "kg/s": "a damping rate",
    "J": "an energy", "N": "a force", "s": "a time", "Hz": "a frequency",
}


@functools.lru_cache(maxsize=1)
def ureg():
    import pint
    reg = pint.UnitRegistry()
    return reg


def _display(value) -> str:
    return str(value)


def quantity(value, unit: str | None, *, what: str = "value") -> float:
    """Convert ``value`` (number or quantity string) to a float in SI ``unit``.

    ``unit=None`` accepts any dimension and converts to SI base units.
    Raises :class:`SpringnetError` with a message naming ``what``.
    """
    if isinstance(value, bool) or value is None:
        raise SpringnetError(f"{what} = {value!r} is not a number or a quantity")
    if isinstance(value, numbers.Real):
        out = float(value)
    elif isinstance(value, str):
        text = value.strip()
        try:
            out = float(text)
        except ValueError:
            out = _parse_with_pint(text, unit, what)
    else:
        raise SpringnetError(f"{what} = {value!r} is not a number or a quantity string")
    if not math.isfinite(out):
        raise SpringnetError(f"{what} = {value!r} is not finite")
    return out


_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def _parse_with_pint(text: str, unit: str | None, what: str) -> float:
    """Number times the SI factor of its unit; powers of ten are divided, not multiplied,
    so that '20 us' is exactly 2e-05."""
    m = _NUMBER.match(text)
    if m and m.group(2):
        number = float(m.group(1))
        factor = _unit_factor("1 " + m.group(2), unit, what, text)
        if 0 < abs(factor) < 1:
            inv = 1.0 / factor
            if abs(inv - round(inv)) <= 1e-9 * abs(inv):
                return number / round(inv)
        return number * factor
    return _unit_factor(text, unit, what, text)


def _unit_factor(expr: str, unit: str | None, what: str, text: str) -> float:
    import pint
    reg = ureg()
    if len(text) > 200:
        raise SpringnetError(f"{what} = {text[:40]!r}... is too long to be a quantity")
    try:
        q = reg.Quantity(expr)
    except (pint.UndefinedUnitError, pint.errors.DefinitionSyntaxError) as err:
        raise SpringnetError(f"{what} = '{text}': unknown unit ({err})") from None
    except Exception as err:  # pint raises a variety of parser errors
        raise SpringnetError(f"{what} = '{text}' is not a valid quantity (write e.g. '7.5 N/m', '5e-5 N*s/m', '20 nm')") from None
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
            f"{what} = '{text}' has the wrong unit: expected {want}, got {q.dimensionality}"
        ) from None
    try:
        return float(mag)
    except (TypeError, ValueError):
        raise SpringnetError(f"{what} = '{text}' is not a single number") from None


def check_dimension(value, unit):
    """True if the raw value (number or string) is compatible with ``unit``."""
    try:
        quantity(value, unit)
        return True
    except SpringnetError:
        return False
