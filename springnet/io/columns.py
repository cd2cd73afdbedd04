"""The SI unit of every output column and summary quantity, CSV headers with units, and reading them back.

One table (:data:`UNITS`, exact names) and a few rules (:data:`RULES`, name patterns: node positions
``x_<node>``, modal coordinates ``z1``/``v1``, element forces ``force_<label>`` and powers
``power_<label>``, times ``*_s``) give the unit of a name. Units are SI symbols as pint reads them
(``N/m``, ``N*s/m``); ``deg`` for phases; ``1`` for a dimensionless number, count or 0/1 flag.

CSV headers are ``name [unit]`` (``t [s]``, ``force [N]``); a dimensionless column is its plain name
(``setpoint``, ``contact``), as is a text column (a sweep's ``error``). :func:`read_csv` reads such a file
back, and measured data whose headers carry other units (``t [ms]``, ``force [nN]``), converting to SI.

summary.json has a ``units`` map: dotted paths from the summary's root (``dissipated_energy``,
``cantilever.k``, ``shooting.residual``; the items of a list share their list's path: ``runs.amplitude``,
``relaxation_times``) to the SI unit of every numeric value there (:func:`summary_units`).
"""
from __future__ import annotations

import csv
import math
import numbers
import os
import re

import numpy as np

from ..errors import SpringnetError
from .loader import shorten
from .units import si_factor

DIMENSIONLESS = "1"

UNITS = {
    # timeseries.csv (bench and tip experiments)
    "t": "s", "force": "N", "surface": "m", "tip": "m", "reaction": "N", "gap": "m", "contact": "1",
    # period.csv (the resolved period of a tip experiment: also indentation and event)
    "tip_velocity": "m/s", "F_vdw": "N",
    # spectrum.csv (dynamic)
    "frequency": "Hz", "storage": "N/m", "loss": "N/m", "loss_tangent": "1",
    # bench summaries
    "initial_force": "N", "final_force": "N", "relaxed_fraction": "1", "relaxation_times": "s",
    "constraint_residual": "N", "instant_displacement": "m", "final_displacement": "m",
    "static_stiffness": "N/m", "peak_loss_tangent": "1", "peak_loss_tangent_frequency": "Hz",
    # tapping observables (also the columns of sweep.csv)
    "amplitude": "m", "phase_deg": "deg", "setpoint": "1", "setpoint_target": "1", "setpoint_runs": "1",
    "setpoint_error": "1",
    "dissipated_energy": "J", "dashpot_dissipation": "J", "vdw_work": "J", "cleveland_dissipation": "J",
    "virial": "J", "virial_estimate": "J", "mode1_tip_work": "J", "mode1_drive_work": "J",
    "mode1_damping_loss": "J", "cleveland_minus_mode1_work": "J", "energy_balance_residual": "J",
    "max_force": "N", "max_reaction": "N", "max_indentation": "m", "min_reaction_in_contact": "N",
    "surface_drift_per_period": "m", "contact_fraction": "1", "z_c": "m", "steady_state": "1", "failed": "1",
    # how a tip run went
    "periods": "1", "window_periods": "1", "steady_tol": "1", "last_rel_change_amplitude": "1",
    "last_rel_change_dissipation": "1", "events": "1", "max_chatter_run": "1", "orbit_period": "1",
    "iterations": "1", "failed_iterates": "1", "jacobians": "1", "residuals": "1", "residual": "1",
    "target": "1", "floquet_multiplier": "1", "steps": "1", "nfev": "1", "max_steps_per_period": "1",
    "extrapolations": "1", "stalled_at": "1",
    "period": "1", "events_per_period": "1", "tol": "1", "rtol": "1", "stiffness_rate_x_period": "1",
    "solver.atol": "m",                 # bench runs: the states are node positions
    # prescribed
    "cycles": "1", "final_surface": "m", "contact_time": "s", "release_time": "s", "approach_surface": "m",
    "approach_tip": "m", "retract_surface": "m", "retract_tip": "m",
    # force ramps (timeseries.csv columns, summary keys)
    "base": "m", "indentation": "m", "leg": "1", "event": "1", "tip_sample_force": "N",
    "adhesion_force": "N", "hysteresis_energy": "J", "jump_losses": "J", "jump_loss": "J", "cantilever_damping": "J",
    "stored_energy_change": "J", "contacts": "1", "tip_before": "m", "tip_after": "m", "surface_before": "m",
    "surface_after": "m", "force_before": "N", "force_after": "N", "velocity": "m/s", "max_evaluations": "1",
    "snap_in_base": "m", "pull_off_base": "m", "pull_off_force": "N", "drive_force": "N",
    "energy_balance_relative": "1",
    # approach curves (approach.csv columns, summary keys)
    "direction": "1", "repulsive": "1", "z_c_before": "m", "z_c_after": "m", "amplitude_before": "m",
    "amplitude_after": "m", "phase_deg_before": "deg", "phase_deg_after": "deg", "check_amplitude": "m",
    "periods_per_point": "1", "continued_periods_per_point": "1", "max_periods": "1", "bistable_z_c": "m",
    "jumps_found": "1", "back_amplitude": "m",
    # the second drive of a bimodal tapping run (docs/physics.md §10)
    "amplitude_2": "m", "phase_2_deg": "deg", "setpoint_2": "1", "virial_2": "J", "virial_estimate_2": "J",
    "cleveland_dissipation_2": "J", "mode2_tip_work": "J", "mode2_drive_work": "J", "mode2_damping_loss": "J",
    "free_amplitude_2": "m", "drive_frequency_2": "Hz",
    "drive_force_2": "N", "mode2_window_periods": "1", "leakage": "1", "frequency_ratio": "1",
    "last_rel_change_amplitude_2": "1",
    # sweeps
    "points": "1", "points_total": "1", "points_done": "1", "resumed_points": "1", "computed_points": "1",
    "non_steady_points": "1",
}

RULES = [
    (re.compile(r"x_.+"), "m"),         # position of an internal node
    (re.compile(r"v_.+"), "m/s"),       # velocity of an internal node
    (re.compile(r"z\d+"), "m"),         # deflection of cantilever mode i
    (re.compile(r"v\d+"), "m/s"),       # velocity of cantilever mode i
    (re.compile(r"force_.+"), "N"),     # force of an element (its label)
    (re.compile(r"power_.+"), "W"),     # power dissipated in a rate element
    (re.compile(r".+_s"), "s"),         # wall_time_s, run_time_s, max_wall_time_s, ...
    (re.compile(r"(.+_)?periods"), "1"),    # counts of drive periods: periods, picard_periods, ...
]

_HEADER = re.compile(r"^\s*(.*?)\s*\[([^\[\]]*)\]\s*$")


def unit_of(name: str) -> str | None:
    """The SI unit of a column or summary quantity (a plain or dotted name: the longest known dotted
    ending wins, e.g. ``solver.atol``, then the last part by :data:`UNITS` and :data:`RULES`); None if
    unknown."""
    parts = str(name).split(".")
    for i in range(len(parts)):
        tail = ".".join(parts[i:])
        if tail in UNITS:
            return UNITS[tail]
    last = parts[-1]
    for pattern, unit in RULES:
        if pattern.fullmatch(last):
            return unit
    return None


def header(name: str, unit: str | None) -> str:
    """``name [unit]``; the plain name for a dimensionless (or unknown) unit."""
    return name if unit in (None, "", DIMENSIONLESS) else f"{name} [{unit}]"


def split_header(text: str) -> tuple[str, str | None]:
    """``'force [nN]'`` -> ``('force', 'nN')``; a header without brackets -> ``(text, None)``."""
    m = _HEADER.match(text)
    return (m.group(1), m.group(2).strip()) if m else (text.strip(), None)


# ---------------------------------------------------------------------------- summary.json
def _numeric(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def summary_units(summary: dict, known: dict | None = None) -> dict:
    """The ``units`` map of a summary: dotted path -> SI unit of every numeric value (and of null values
    of a known quantity), from ``known`` (paths the producer states, e.g. ``parameters.cantilever.k``;
    None there: unknown, no guess) or else :func:`unit_of`. Lists share their path; ``units`` and ``files`` are skipped."""
    known = known or {}
    out = {}

    def walk(node, path):
        if isinstance(node, dict):
            for key, value in node.items():
                if path or key not in ("units", "files"):
                    walk(value, f"{path}.{key}" if path else str(key))
        elif isinstance(node, (list, tuple)):
            for value in node:
                walk(value, path)
        elif (_numeric(node) or node is None) and path not in out:
            unit = known[path] if path in known else unit_of(path)
            if unit is not None:
                out[path] = unit

    walk(summary, "")
    return out


# ---------------------------------------------------------------------------- reading CSV files
def read_csv(path) -> dict:
    """A CSV file with ``name [unit]`` headers (springnet's, or measured data) as ``{name: array}`` in SI.

    The ``[unit]`` is removed from each name and the column converted from it to the name's SI unit
    (``t [ms]`` -> seconds, ``force [nN]`` -> newtons, ``phase_deg [deg]`` stays in degrees); a column of
    a name springnet does not know goes to SI base units; a header without brackets is taken as SI.
    Empty cells are NaN; a column with any other text is returned as an array of strings, unconverted."""
    path = os.fspath(path)
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.reader(fh))
    except OSError as err:
        raise SpringnetError(f"cannot read {os.path.abspath(path)}: {os.strerror(err.errno) if err.errno else err}") from None
    except (UnicodeDecodeError, csv.Error) as err:
        raise SpringnetError(f"{path} is not a readable CSV file ({shorten(err, 80)})") from None
    if not rows or not any(cell.strip() for cell in rows[0]):
        raise SpringnetError(f"{path} has no header row")
    names = [split_header(h) for h in rows[0]]
    seen = set()
    for name, _ in names:
        if name in seen:
            raise SpringnetError(f"{path}: column '{shorten(name)}' appears twice")
        seen.add(name)
    body = [r for r in rows[1:] if any(cell.strip() for cell in r)]
    for n, r in enumerate(body, start=2):
        if len(r) != len(names):
            raise SpringnetError(f"{path}: a row has {len(r)} cells but the header {len(names)} columns "
                                 f"(row {n} of the data)")
    return {name: _column(path, name, unit, [r[j] for r in body]) for j, (name, unit) in enumerate(names)}


def _column(path, name, unit, cells):
    try:
        values = np.array([float(c) if c.strip() else math.nan for c in cells], dtype=float)
    except ValueError:
        return np.array(cells, dtype=str)
    if unit is None:
        return values
    target = unit_of(name)
    try:
        factor, divide = si_factor(unit, target, what=f"column '{name} [{unit}]'")
    except SpringnetError as err:
        raise SpringnetError(f"{path}: {err}") from None
    return values / factor if divide else values * factor
