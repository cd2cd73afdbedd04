"""Measured data: CSV files (or columns handed over from Python) with units in their header.

A header cell is ``name`` (SI) or ``name [unit]`` (``t [ms]``, ``force [nN]``, ``phase_deg [deg]``);
the unit is converted to the column's SI unit exactly as springnet converts input quantities
(springnet.io.units: ``1 nN`` is exactly 1e-9 N). Lines that start with ``#`` are comments (a data
set's provenance); blank lines are skipped. Columns are read as numbers only when they are used, so a
file springnet wrote (sweep.csv, with its text columns) can be fitted as it is.
"""
from __future__ import annotations

import csv
import io
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import SpringnetError
from ..io.loader import shorten
from ..io.units import si_factor

MAX_DATA_BYTES = 64_000_000      # a data file: at most 64 MB of text
MAX_ROWS = 1_000_000             # and at most this many rows
_HEADER = re.compile(r"^\s*([^\[\]]*?)\s*(?:\[\s*([^\[\]]*?)\s*\])?\s*$")


@dataclass
class DataTable:
    """The columns of one data file: ``raw[name]`` is the list of (line, text) cells, ``units[name]`` the
    unit written in the header ('' when none: SI)."""
    file: str                                      # as shown in messages
    names: list = field(default_factory=list)
    units: dict = field(default_factory=dict)
    raw: dict = field(default_factory=dict)
    lines: list = field(default_factory=list)      # the file line of every row
    header_line: int = 1
    _cache: dict = field(default_factory=dict)

    @property
    def rows(self) -> int:
        return len(self.lines)

    def has(self, name) -> bool:
        return name in self.raw

    def column(self, name: str, si_unit: str | None) -> np.ndarray:
        """Column ``name`` in SI ``si_unit`` ('' dimensionless, None: SI base units of whatever it is)."""
        key = (name, si_unit)
        if key in self._cache:
            return self._cache[key]
        cells = self.raw[name]
        unit_text = self.units.get(name, "")
        what = f"column '{shorten(name)}'"
        if unit_text:
            try:
                factor, divide = si_factor(unit_text, si_unit if si_unit is not None else None,
                                           what=f"the unit [{shorten(unit_text)}] of {what}")
            except SpringnetError as err:
                raise SpringnetError(err.problem, file=self.file, line=self.header_line) from None
        else:
            factor, divide = 1.0, False
        out = np.empty(len(cells))
        for i, (line, text) in enumerate(cells):
            try:
                v = float(text)
            except ValueError:
                raise SpringnetError(f"{what}: '{shorten(text)}' is not a number", file=self.file, line=line) from None
            if not math.isfinite(v):
                raise SpringnetError(f"{what}: '{shorten(text)}' is not a finite number", file=self.file, line=line)
            out[i] = v
        out = out / factor if divide else out * factor
        if not np.all(np.isfinite(out)):
            i = int(np.argmin(np.isfinite(out)))
            raise SpringnetError(f"{what}: {cells[i][1]} [{unit_text}] is beyond double precision in SI",
                                 file=self.file, line=cells[i][0])
        self._cache[key] = out
        return out


def _parse_header(cells, file, line):
    names, units = [], {}
    for cell in cells:
        m = _HEADER.match(cell)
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
    """A table from CSV text (``file`` names it in messages)."""
    table = DataTable(file=file)
    reader = csv.reader(io.StringIO(text))
    header = None
    for cells in reader:
        line = reader.line_num
        if not cells or all(not c.strip() for c in cells) or cells[0].lstrip().startswith("#"):
            continue
        cells = [c.strip() for c in cells]
        if header is None:
            header = cells
            table.names, table.units = _parse_header(cells, file, line)
            table.header_line = line
            table.raw = {n: [] for n in table.names}
            continue
        if len(cells) != len(header):
            raise SpringnetError(f"this row has {len(cells)} values but the header names {len(header)} columns",
                                 file=file, line=line)
        if len(table.lines) >= MAX_ROWS:
            raise SpringnetError(f"more than {MAX_ROWS} rows; springnet refuses it", file=file, line=line)
        table.lines.append(line)
        for name, cell in zip(table.names, cells):
            table.raw[name].append((line, cell))
    if header is None:
        raise SpringnetError("the data file is empty (no header line such as 't [s],force [N]')", file=file)
    if not table.lines:
        raise SpringnetError("the data file has a header but no rows", file=file, line=table.header_line)
    return table


def read_csv(path, shown: str | None = None) -> DataTable:
    """A data file: at most MAX_DATA_BYTES bytes of UTF-8 CSV."""
    path = Path(path)
    shown = shown or str(path)
    try:
        if path.is_dir():
            raise SpringnetError("is a directory, not a data file", file=shown)
        with path.open("rb") as fh:
            raw = fh.read(MAX_DATA_BYTES + 1)
    except FileNotFoundError:
        raise SpringnetError("no such data file", file=shown) from None
    except OSError as err:
        raise SpringnetError(f"cannot read the data file: {os.strerror(err.errno) if err.errno else err}",
                             file=shown) from None
    except ValueError:                       # a NUL byte in the path
        raise SpringnetError("cannot use this path (it holds a NUL character)", file=shorten(repr(shown))) from None
    if len(raw) > MAX_DATA_BYTES:
        raise SpringnetError(f"the data file is larger than {MAX_DATA_BYTES // 1_000_000} MB; springnet refuses it",
                             file=shown)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise SpringnetError(f"the data file is not UTF-8 text (byte 0x{raw[err.start]:02x} at offset {err.start})",
                             file=shown, line=raw.count(b"\n", 0, err.start) + 1) from None
    if "\x00" in text:
        raise SpringnetError("the data file holds NUL characters (not a text file?)", file=shown)
    return parse_csv_text(text, shown)


def table_from_columns(columns: dict, name: str = "<data>") -> DataTable:
    """A table from Python: ``{"t [us]": array, "force [nN]": array, ...}``."""
    if not isinstance(columns, dict) or not columns:
        raise SpringnetError("a data table must be a mapping of column names to sequences of numbers", file=name)
    table = DataTable(file=name)
    table.names, table.units = _parse_header([str(k) for k in columns], name, None)
    lengths = set()
    for (key, values), cname in zip(columns.items(), table.names):
        try:
            arr = np.asarray(values, dtype=float).ravel()
        except (TypeError, ValueError):
            raise SpringnetError(f"column '{shorten(cname)}' is not a sequence of numbers", file=name) from None
        lengths.add(arr.size)
        table.raw[cname] = [(None, repr(float(v))) for v in arr]
    if len(lengths) != 1:
        raise SpringnetError(f"the columns have different lengths ({', '.join(str(n) for n in sorted(lengths))})",
                             file=name)
    n = lengths.pop()
    if n == 0:
        raise SpringnetError("the data table has no rows", file=name)
    if n > MAX_ROWS:
        raise SpringnetError(f"more than {MAX_ROWS} rows; springnet refuses it", file=name)
    table.lines = [None] * n
    table.header_line = None
    return table
