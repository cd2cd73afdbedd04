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
import io
import numbers
import os
import re
import stat
from dataclasses import dataclass, field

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
    # materials (docs/physics.md §14): bench columns and summaries, the complex modulus
    "stress": "Pa", "strain": "1", "initial_stress": "Pa", "final_stress": "Pa", "instant_strain": "1",
    "final_strain": "1", "storage_modulus": "Pa", "loss_modulus": "Pa", "static_modulus": "Pa",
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
    # the Maxwell ladders of a network's springpots (experiments.fractional)
    "springpots.alpha": "1", "springpots.band": "Hz", "springpots.tolerance": "1", "springpots.error": "1",
    "springpots.arms": "1", "springpots.equilibrium_spring": "N/m", "springpots.dashpot": "N*s/m",
    "solver.inversion_error": "1", "solver.nodes": "1",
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
    # indentation ramps over a material (docs/physics.md §14)
    "hertz_modulus": "Pa", "hertz_depth": "m", "hertz_points": "1", "base_work": "J", "dwell_force_start": "N",
    "dwell_force_end": "N", "dwell_relaxed_fraction": "1", "dwell_indentation_change": "m", "solves": "1",
    "indenter.exponent": "1", "indenter.nu": "1", "indenter.half_angle_deg": "deg", "indenter.R": "m",
    "relaxation_modulus.E_inf": "Pa", "relaxation_modulus.E": "Pa", "relaxation_modulus.tau": "s",
    "relaxation_modulus.eta_0": "Pa*s",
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
    (re.compile(r"strain_.+"), "1"),    # strain of a material's internal node
    (re.compile(r"stress_.+"), "Pa"),   # stress of a material's element (its label)
    (re.compile(r"power_density_.+"), "W/m^3"),   # power dissipated per unit volume in a material's dashpot
    (re.compile(r"force_.+"), "N"),     # force of an element (its label)
    (re.compile(r"power_.+"), "W"),     # power dissipated in a rate element
    (re.compile(r".+_s"), "s"),         # wall_time_s, run_time_s, max_wall_time_s, ...
    (re.compile(r"(.+_)?periods"), "1"),    # counts of drive periods: periods, picard_periods, ...
]

_HEADER_CELL = re.compile(r"^\s*([^\[\]]*?)\s*(?:\[\s*([^\[\]]*?)\s*\])?\s*$")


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
    m = _HEADER_CELL.match(text)
    return (m.group(1), m.group(2)) if m and m.group(1) else (text.strip(), None)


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
# The one reader of CSV files with ``name [unit]`` headers: springnet's own outputs (read_csv) and measured
# data (springnet fit, which reads a column only when it uses it, in the unit it needs).
MAX_DATA_BYTES = 256_000_000     # a CSV file: at most 256 MB of text (a 1e6-sample relaxation of 8 columns: ~190 MB)
MAX_ROWS = 2_000_000             # and at most this many rows (twice the samples an experiment records)
# a number as a CSV cell: ASCII decimal digits (Python's float() also takes '7_5' and other scripts' digits)
_NUMBER_TEXT = r"[-+]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|nan|inf|infinity)"
_NUMBER_CELL = re.compile(_NUMBER_TEXT, re.ASCII | re.IGNORECASE)


@dataclass
class DataTable:
    """The columns of one CSV file as written: ``cells[name]`` the text of every row, ``units[name]`` the unit
    in the header ('' when none: SI), ``lines`` the file line of every row (None for columns from Python)."""
    file: str                                      # as shown in messages
    names: list = field(default_factory=list)
    units: dict = field(default_factory=dict)
    cells: dict = field(default_factory=dict)
    lines: list = field(default_factory=list)
    header_line: int | None = 1
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def rows(self) -> int:
        return len(self.lines)

    def has(self, name) -> bool:
        return name in self.cells

    def numbers(self, name) -> np.ndarray | None:
        """Column ``name`` as written (no unit conversion): empty cells NaN; None if a cell is not a number
        (decimal ASCII digits: Python's float() would also read '7_5' as 75, and other scripts' digits)."""
        key = ("numbers", name)
        if key not in self._cache:
            cells = self.cells[name]
            joined = "\n".join(cells)
            values = None
            if "_" not in joined and joined.isascii():
                try:
                    values = np.array([c or "nan" for c in cells], dtype=float)
                except ValueError:
                    pass
            self._cache[key] = values
        return self._cache[key]

    def column(self, name: str, si_unit: str | None, *, missing: bool = False) -> np.ndarray:
        """Column ``name`` in SI ``si_unit`` ('' dimensionless, None: SI base units of whatever it is). Every
        cell must be a finite number (``missing``: empty cells are NaN); SpringnetError with the line otherwise."""
        key = (name, si_unit, missing)
        if key in self._cache:
            return self._cache[key]
        what = f"column '{shorten(name)}'"
        cells = self.cells[name]
        values = self.numbers(name)
        if values is None:
            i = next(i for i, c in enumerate(cells) if c and not _NUMBER_CELL.fullmatch(c))
            raise SpringnetError(f"{what}: '{shorten(cells[i])}' is not a number", file=self.file, line=self.lines[i])
        if not missing and not np.all(np.isfinite(values)):
            i = int(np.argmin(np.isfinite(values)))
            problem = f"'{shorten(cells[i])}' is not a finite number" if cells[i] else "an empty cell (every row needs a number)"
            raise SpringnetError(f"{what}: {problem}", file=self.file, line=self.lines[i])
        unit_text = self.units.get(name, "")
        out = values
        if unit_text:
            try:
                factor, divide = si_factor(unit_text, si_unit, what=f"the unit [{shorten(unit_text)}] of {what}")
            except SpringnetError as err:
                raise SpringnetError(err.problem, file=self.file, line=self.header_line) from None
            with np.errstate(over="ignore", under="ignore", invalid="ignore"):
                out = values / factor if divide else values * factor
            beyond = np.isinf(out) & np.isfinite(values)
            if np.any(beyond):
                i = int(np.argmax(beyond))
                raise SpringnetError(f"{what}: {shorten(cells[i])} [{shorten(unit_text)}] is beyond double precision "
                                     "in SI", file=self.file, line=self.lines[i])
        self._cache[key] = out
        return out

    def as_si(self) -> dict:
        """``{name: array}``: each number column in its SI unit (:func:`unit_of`; SI base units for a name
        springnet does not know; a header without brackets is SI), empty cells NaN; other columns as text."""
        out = {}
        for name in self.names:
            if self.numbers(name) is None:
                out[name] = np.array(self.cells[name], dtype=str)
            else:
                out[name] = self.column(name, unit_of(name) if self.units[name] else None, missing=True)
        return out


def _parse_header(cells, file, line):
    names, units = [], {}
    for cell in cells:
        m = _HEADER_CELL.match(cell)
        if not m or not m.group(1):
            raise SpringnetError(f"header cell '{shorten(cell)}' is not a column name such as t or 't [ms]'",
                                 file=file, line=line)
        name, unit = m.group(1), (m.group(2) or "")
        if name in units:
            raise SpringnetError(f"column '{shorten(name)}' appears twice in the header", file=file, line=line)
        names.append(name)
        units[name] = unit
    return names, units


def parse_csv_text(text: str, file: str) -> DataTable:
    """A table from CSV text (``file`` names it in messages). Lines that start with ``#`` are comments (a data
    set's provenance), blank lines are skipped; the first other line is the header."""
    table = DataTable(file=file)
    reader = csv.reader(io.StringIO(text))
    header, rows, lines = None, [], table.lines
    try:
        for cells in reader:
            first = cells[0].lstrip() if cells else ""
            if first.startswith("#") or not first and all(not c.strip() for c in cells):
                continue
            if header is None:
                header = [c.strip() for c in cells]
                table.names, table.units = _parse_header(header, file, reader.line_num)
                table.header_line = reader.line_num
                continue
            if len(cells) != len(header):
                raise SpringnetError(f"this row has {len(cells)} values but the header names {len(header)} columns",
                                     file=file, line=reader.line_num)
            if len(lines) >= MAX_ROWS:
                raise SpringnetError(f"more than {MAX_ROWS} rows; springnet refuses it", file=file, line=reader.line_num)
            lines.append(reader.line_num)
            rows.append(cells)
    except csv.Error as err:
        raise SpringnetError(f"not a readable CSV file ({shorten(err, 80)})", file=file,
                             line=reader.line_num or None) from None
    if header is None:
        raise SpringnetError("the data file is empty (no header line such as 't [s],force [N]')", file=file)
    if not rows:
        raise SpringnetError("the data file has a header but no rows", file=file, line=table.header_line)
    table.cells = {name: [c.strip() for c in column] for name, column in zip(table.names, zip(*rows))}
    return table


def read_regular_file(path, shown: str, limit: int, what: str = "file") -> bytes:
    """The bytes of a regular file (at most ``limit``), refusing a FIFO, a device or a socket before reading
    it (reading one would block or never end): opened without blocking, then checked."""
    path = os.fspath(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except FileNotFoundError:
        raise SpringnetError(f"no such {what}", file=shown) from None
    except IsADirectoryError:
        raise SpringnetError(f"is a directory, not a {what}", file=shown) from None
    except OSError as err:
        raise SpringnetError(f"cannot read the {what}: {os.strerror(err.errno) if err.errno else err}",
                             file=shown) from None
    except ValueError:                       # a NUL byte in the path
        raise SpringnetError("cannot use this path (it holds a NUL character)", file=shorten(repr(shown))) from None
    try:
        mode = os.fstat(fd).st_mode
        if stat.S_ISDIR(mode):
            raise SpringnetError(f"is a directory, not a {what}", file=shown)
        if not stat.S_ISREG(mode):
            raise SpringnetError(f"is not a regular file (a FIFO, a device or a socket), not a {what}", file=shown)
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as fh:
            raw = fh.read(limit + 1)
    except OSError as err:
        raise SpringnetError(f"cannot read the {what}: {os.strerror(err.errno) if err.errno else err}",
                             file=shown) from None
    finally:
        os.close(fd)
    if len(raw) > limit:
        raise SpringnetError(f"the {what} is larger than {limit // 1_000_000} MB; springnet refuses it", file=shown)
    return raw


def read_table(path, shown: str | None = None) -> DataTable:
    """A CSV file (at most MAX_DATA_BYTES bytes of UTF-8) as a :class:`DataTable`; ``shown`` names it in
    messages (default: the path)."""
    shown = shown or os.fspath(path)
    raw = read_regular_file(path, shown, MAX_DATA_BYTES, "data file")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise SpringnetError(f"the data file is not UTF-8 text (byte 0x{raw[err.start]:02x} at offset {err.start})",
                             file=shown, line=raw.count(b"\n", 0, err.start) + 1) from None
    if "\x00" in text:
        raise SpringnetError("the data file holds NUL characters (not a text file?)", file=shown)
    return parse_csv_text(text, shown)


def read_csv(path) -> dict:
    """A CSV file with ``name [unit]`` headers (springnet's, or measured data) as ``{name: array}`` in SI.

    The ``[unit]`` is removed from each name and the column converted from it to the name's SI unit
    (``t [ms]`` -> seconds, ``force [nN]`` -> newtons, ``phase_deg [deg]`` stays in degrees); a column of
    a name springnet does not know goes to SI base units; a header without brackets is taken as SI.
    Lines that start with ``#`` are comments, blank lines are skipped (the reader of `springnet fit`).
    Empty cells are NaN; a column with any cell that is not a number is returned as an array of strings,
    unconverted."""
    return read_table(path).as_si()


def table_from_columns(columns: dict, name: str = "<data>") -> DataTable:
    """A table from Python: ``{"t [us]": array, "force [nN]": array, ...}``."""
    if not isinstance(columns, dict) or not columns:
        raise SpringnetError("a data table must be a mapping of column names to sequences of numbers", file=name)
    table = DataTable(file=name, header_line=None)
    table.names, table.units = _parse_header([str(k) for k in columns], name, None)
    lengths = set()
    for values, cname in zip(columns.values(), table.names):
        try:
            arr = np.asarray(values, dtype=float).ravel()
        except (TypeError, ValueError):
            raise SpringnetError(f"column '{shorten(cname)}' is not a sequence of numbers", file=name) from None
        lengths.add(arr.size)
        table.cells[cname] = [repr(float(v)) for v in arr]
    if len(lengths) != 1:
        raise SpringnetError(f"the columns have different lengths ({', '.join(str(n) for n in sorted(lengths))})",
                             file=name)
    n = lengths.pop()
    if n == 0:
        raise SpringnetError("the data table has no rows", file=name)
    if n > MAX_ROWS:
        raise SpringnetError(f"more than {MAX_ROWS} rows; springnet refuses it", file=name)
    table.lines = [None] * n
    return table
