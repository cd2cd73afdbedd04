"""Result: timeseries (and spectrum) + summary, with CSV/JSON export and plots; output folders.

Every file is written atomically (a temporary name in the same folder, then os.replace), so a file is
whole or absent; ``summary.json`` is written last: its presence means a finished run. A file-system
fault is a one-line SpringnetError naming the path and the cause.
"""
from __future__ import annotations

import contextlib
import csv
import json
import math
import os
import re
import shutil
import signal
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import SpringnetError
from .io import columns as _columns


def _jsonable(obj):
    """Plain JSON values: mappings, lists, finite floats (NaN and infinities become null), ints, bools,
    text; an object with ``as_dict()`` (a cantilever, a tip) becomes that mapping."""
    if hasattr(obj, "as_dict"):
        return _jsonable(obj.as_dict())
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


# ---------------------------------------------------------------------------- warnings
MAX_LISTED_FAILURES = 10        # failed sweep points named one by one in the warnings


def with_warnings(summary: dict) -> dict:
    """Give ``summary`` its ``warnings`` list: every ``warning:`` line the run prints (docs/format.md), in
    order — failed sweep points (the first MAX_LISTED_FAILURES), no steady state and why, sweep points
    without a steady state, the engine's own warnings, sweep points that have warnings —, an empty list
    when there is none; every row of a sweep's ``runs`` gets its own list too. Idempotent."""
    lines = []
    failed = summary.get("failed_points") or []
    lines += [f"point {f['point']}: {f['error']}" for f in failed[:MAX_LISTED_FAILURES]]
    if len(failed) > MAX_LISTED_FAILURES:
        lines.append(f"... and {len(failed) - MAX_LISTED_FAILURES} more (summary.json: failed_points)")
    if summary.get("steady_state") is False:
        note = summary.get("steady_state_note")
        lines.append("no steady state: the observables are those of the last window (summary.json: steady_state "
                     "false" + (f"; {note})" if note else ")"))
    if summary.get("non_steady_points"):
        lines.append(f"{summary['non_steady_points']} of {summary['points']} sweep points reached no steady state "
                     "(steady_state false in sweep.csv and summary.json runs)")
    runs = summary.get("runs")
    noted = 0
    for row in runs if isinstance(runs, list) else []:
        if isinstance(row, dict):
            row["warnings"] = list(row.get("warnings") or [])
            noted += bool(row["warnings"])
    own = [str(w) for w in summary.get("warnings") or []]
    tail = [f"{noted} of {summary['points']} sweep points have warnings (summary.json runs: warnings)"] if noted else []
    summary["warnings"] = lines + [w for w in own if w not in lines and w not in tail] + tail
    return summary


# ---------------------------------------------------------------------------- file-system faults
def os_cause(err: OSError) -> str:
    """'no space left on device', 'permission denied', 'is a directory', ..."""
    text = os.strerror(err.errno) if err.errno else (err.strerror or str(err) or type(err).__name__)
    return text[:1].lower() + text[1:]


def write_error(path, err: OSError) -> SpringnetError:
    return SpringnetError(f"cannot write {os.path.abspath(path)}: {os_cause(err)}")


def not_a_folder(path) -> str | None:
    """What stands where a folder ``path`` (or one of its parents) should be: 'X is a file, not a folder'
    ('a device', 'a broken link'), or None when nothing does."""
    path = Path(path)
    for part in (path, *path.parents):
        if os.path.lexists(part):
            if part.is_dir():
                return None
            what = "a file" if part.is_file() else "a broken link" if part.is_symlink() else "a device"
            return f"{part} is {what}, not a folder"
    return None


def make_folder(path):
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise SpringnetError(f"cannot use {os.path.abspath(path)} as an output folder: it is a file, not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise SpringnetError(f"cannot create the folder {os.path.abspath(path)}: {os_cause(err)}") from None
    return path


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` runs on this machine (another user's counts; a zombie too)."""
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except (OSError, OverflowError, ValueError):
        return False
    return True


def stale_temporaries(folder, pattern=None) -> list:
    """springnet's temporaries in ``folder`` left by a process that is gone (SIGKILL): the files and
    staging folders named ``.<name>.<pid>.tmp`` (atomic_write, Staging; ``pattern``: another such name
    with its ``pid`` group) whose process does not run; none of a process that still does."""
    try:
        names = os.listdir(folder)
    except OSError:
        return []
    out = []
    for name in sorted(names):
        m = (pattern or _TEMPORARY).match(name)
        if m and int(m["pid"]) != os.getpid() and not pid_alive(int(m["pid"])):
            out.append(Path(folder) / name)
    return out


def _discard(path):
    try:
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        else:
            path.unlink(missing_ok=True)
    except (OSError, ValueError):       # (ValueError: a NUL byte in the name)
        pass


def atomic_write(path, write, binary=False):
    """``write(file)`` into a temporary file beside ``path`` (opened as text, or ``binary``: e.g. a figure's
    ``savefig``), then rename it to ``path``. The output folder being written records ``path`` in its
    manifest first (:func:`claim`)."""
    path = Path(path)
    claim(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with (open(tmp, "wb") if binary else open(tmp, "w", newline="")) as fh:
            write(fh)
        os.replace(tmp, path)
    except OSError as err:
        _discard(tmp)
        raise write_error(path, err) from None
    except BaseException:
        _discard(tmp)
        raise
    return path


@contextlib.contextmanager
def signals_held():
    """SIGINT and SIGTERM held back (delivered when the block ends): for a few renames that belong together."""
    held = {signal.SIGINT, signal.SIGTERM}
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    except (AttributeError, OSError, ValueError):       # no POSIX signal masks here
        old = None
    try:
        yield
    finally:
        if old is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)


class Staging:
    """Files that belong together (a figure's PNG, SVG and tables), all or none: written into a temporary
    folder inside ``outdir`` (:attr:`folder`), then moved into ``outdir`` by :meth:`publish`, each claimed
    in the output folder's manifest first and the renames with SIGINT and SIGTERM held back, so that a
    stopped run leaves every one of them or none. :meth:`discard` (the end of a ``with`` block) removes the
    temporary folder whatever happened; the folder's name holds this process's id (another process may
    fill it: a pool worker drawing a figure, published here).

    >>> with Staging(outdir, "fig9") as stage:
    ...     paths = stage.publish([write_csv(stage.folder / "a.csv", cols), ...])"""

    def __init__(self, outdir, label: str = "files"):
        self.outdir = Path(outdir)
        self.folder = self.outdir / f".{label}.{os.getpid()}.tmp"

    def open(self) -> "Staging":
        """Make the staging folder; the temporaries of processes that are gone (a SIGKILLed run's staging
        folders and half-written files, :func:`stale_temporaries`) are removed from ``outdir`` first."""
        for stale in stale_temporaries(self.outdir):
            _discard(stale)
        _discard(self.folder)
        try:
            self.folder.mkdir()
        except OSError as err:
            raise write_error(self.folder, err) from None
        return self

    def publish(self, paths) -> list:
        """Move ``paths`` (files in :attr:`folder`) into ``outdir``; returns their new paths, in order."""
        names = [Path(p).name for p in paths]
        for n in names:
            claim(self.outdir / n)
        with signals_held():
            for n in names:
                try:
                    os.replace(self.folder / n, self.outdir / n)
                except OSError as err:
                    raise write_error(self.outdir / n, err) from None
        return [self.outdir / n for n in names]

    def discard(self):
        _discard(self.folder)

    def __enter__(self) -> "Staging":
        return self.open()

    def __exit__(self, kind, err, tb):
        self.discard()
        if isinstance(err, OSError):        # a plotter's own write into the folder
            name = Path(err.filename).name if err.filename else None
            raise write_error(self.outdir / name if name else self.outdir, err) from None
        return False


def write_csv(path, columns: dict):
    """Header row (the names of ``columns`` as given: :meth:`Result.headed` adds the units), then one row
    per sample: numbers as %.17g, text columns (e.g. a sweep's error) quoted as CSV needs."""
    names = list(columns)
    numeric = {}
    for k in names:
        try:
            numeric[k] = np.asarray(columns[k], dtype=float)
        except (TypeError, ValueError):
            pass

    def write(fh):
        out = csv.writer(fh, lineterminator="\n")
        out.writerow(names)
        if len(numeric) == len(names):
            if names:
                np.savetxt(fh, np.column_stack([numeric[k] for k in names]), delimiter=",", fmt="%.17g")
            return
        cols = [["%.17g" % v for v in numeric[k]] if k in numeric else list(columns[k]) for k in names]
        out.writerows(zip(*cols))
    return atomic_write(path, write)


@dataclass
class Result:
    """What an experiment gives: tables of samples in SI (``timeseries``: relaxation, creep, prescribed,
    tapping; ``spectrum``: dynamic; ``period``: a tip experiment's resolved period, afm.observables.
    resolved_period, written as ``period.csv``; ``extra_csv``: a sweep's ``sweep.csv``), the ``summary`` (the
    content of summary.json, with its ``units`` map) and the SI unit of every column and summary value
    (:attr:`units`).

    ``r.timeseries["force"]`` is a numpy array in newtons; ``r.units["force"]`` is ``"N"``."""
    kind: str
    model: str
    timeseries: dict = field(default_factory=dict)
    summary: dict = field(default_factory=dict)
    spectrum: dict | None = None
    extra_csv: dict = field(default_factory=dict)   # file name -> columns
    plotter: object = None                           # callable(result, outdir) -> [paths]
    column_units: dict = field(default_factory=dict)    # column -> SI unit, where io.columns has no rule
    summary_hints: dict = field(default_factory=dict)   # summary path -> SI unit, where io.columns has none
    period: dict | None = None                          # the resolved period (period.csv), tip experiments

    # -- units
    def tables(self) -> dict:
        """The result's tables by file name: ``timeseries.csv``, ``period.csv``, ``spectrum.csv``, ``sweep.csv``
        (the non-empty ones), each ``{column: array}`` in SI."""
        out = {"timeseries.csv": self.timeseries, "period.csv": self.period, "spectrum.csv": self.spectrum,
               **self.extra_csv}
        return {name: cols for name, cols in out.items() if cols}

    def column_unit(self, name: str) -> str | None:
        """The SI unit of a column (``'1'``: dimensionless; None: text, or not known)."""
        return self.column_units[name] if name in self.column_units else _columns.unit_of(name)

    def headed(self, columns: dict) -> dict:
        """``columns`` with CSV headers as keys: ``name [unit]``, or the plain name if dimensionless."""
        return {_columns.header(name, self.column_unit(name)): values for name, values in columns.items()}

    def summary_units(self) -> dict:
        """The ``units`` map of summary.json: dotted path -> SI unit of every numeric summary value."""
        return _columns.summary_units(self.summary, self.summary_hints)

    @property
    def units(self) -> dict:
        """The SI unit of every column of :meth:`tables` (``'force': 'N'``) and of every numeric summary
        value (``'dissipated_energy': 'J'``, ``'cantilever.k': 'N/m'``; as summary.json's ``units``);
        ``'1'`` for a dimensionless one."""
        out = {}
        for cols in self.tables().values():
            for name in cols:
                unit = self.column_unit(name)
                if unit is not None:
                    out[name] = unit
        out.update(self.summary_units())
        return out

    # -- export
    def to_dataframe(self, table: str | None = None):
        """A table as a pandas DataFrame: ``timeseries``, ``period``, ``spectrum`` or ``sweep`` (default: the
        first the result has). Columns keep their plain names and SI values; ``df.attrs["units"]`` maps each column
        to its SI unit. pandas is optional: without it, a SpringnetError says how to install it
        (``pip install "springnet[dataframe]"``)."""
        from .optional import require
        pd = require("pandas", "Result.to_dataframe")
        tables = self.tables()
        if not tables:
            raise SpringnetError(f"this {self.kind} result has no table")
        if table is None:
            name = next(iter(tables))
        else:
            name = table if table.endswith(".csv") else f"{table}.csv"
            if name not in tables:
                raise SpringnetError(f"this {self.kind} result has no table '{table}' (it has: "
                                     + ", ".join(n[:-4] for n in tables) + ")")
        cols = tables[name]
        df = pd.DataFrame({k: np.asarray(v) for k, v in cols.items()})
        df.attrs["units"] = {k: self.column_unit(k) for k in cols if self.column_unit(k) is not None}
        return df

    def to_csv(self, path):
        """Write the timeseries as CSV (headers ``name [unit]``, values in SI) to ``path``."""
        return write_csv(path, self.headed(self.timeseries))

    def to_json(self, path=None):
        """The summary as JSON text with its ``units`` map (also written to ``path`` if given)."""
        text = json.dumps(_jsonable(dict(self.summary, units=self.summary_units())), indent=2)
        if path is not None:
            atomic_write(path, lambda fh: fh.write(text + "\n"))
        return text

    def save(self, outdir, plot: bool = False) -> list:
        """Write every output file into ``outdir``; summary.json last, so its presence means complete."""
        outdir = make_folder(outdir)
        stale = outdir / "summary.json"
        if stale.is_file() or stale.is_symlink():
            try:
                stale.unlink()
            except OSError as err:
                raise SpringnetError(f"cannot remove {os.path.abspath(stale)}: {os_cause(err)}") from None
        written = []
        if self.timeseries:
            written.append(self.to_csv(outdir / "timeseries.csv"))
        if self.period:
            written.append(write_csv(outdir / "period.csv", self.headed(self.period)))
        if self.spectrum is not None:
            written.append(write_csv(outdir / "spectrum.csv", self.headed(self.spectrum)))
        for name, cols in self.extra_csv.items():
            written.append(write_csv(outdir / name, self.headed(cols)))
        if plot:
            written += self.plot(outdir)
        self.summary.setdefault("files", [p.name for p in written] + ["summary.json"])
        self.to_json(outdir / "summary.json")
        written.append(outdir / "summary.json")
        return written

    def plot(self, outdir) -> list:
        """PNG figures, drawn in a temporary folder and moved into ``outdir`` whole."""
        from . import plots
        outdir = make_folder(outdir)
        fn = self.plotter or plots.PLOTTERS.get(self.kind)
        if not fn:
            return []
        with Staging(outdir, "plots") as stage:
            return stage.publish(fn(self, stage.folder))

    def _repr_html_(self):
        """Jupyter: the summary as the command line prints it (values with their units) and the plots of
        :meth:`plot`, inline."""
        import base64
        import html
        import tempfile
        from .terminal import summary_text
        s = dict(self.summary, units=self.summary_units())
        s.setdefault("model", self.model)
        s.setdefault("experiment", self.kind)
        s.setdefault("wall_time_s", float("nan"))
        try:
            text = summary_text(s)
        except (KeyError, TypeError, ValueError):
            text = repr(self)
        out = [f"<div><b>{html.escape(self.model)}: {html.escape(self.kind)}</b>",
               f"<pre>{html.escape(text)}</pre>"]
        with tempfile.TemporaryDirectory(prefix="springnet-repr-") as tmp:
            try:
                paths = self.plot(tmp)
            except (SpringnetError, OSError, ValueError):
                paths = []
            for p in paths:
                data = base64.b64encode(Path(p).read_bytes()).decode("ascii")
                out.append(f'<img alt="{html.escape(Path(p).name)}" style="max-width:100%" '
                           f'src="data:image/png;base64,{data}">')
        out.append("</div>")
        return "\n".join(out)

    def __repr__(self):
        keys = ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}"
                         for k, v in self.summary.items() if isinstance(v, (int, float, str)) and k not in ("model",))
        return f"<Result {self.kind} of {self.model}: {keys[:300]}>"


# ---------------------------------------------------------------------------- output folders
MANIFEST = ".springnet-run.json"
_TEMPORARY = re.compile(r"^\..+\.(?P<pid>\d+)\.tmp$")      # atomic_write's and Staging's temporaries
_ACTIVE = []                                        # the output folders being written (OutputFolder.open)


def claim(path) -> None:
    """Before springnet writes ``path``: the output folder being written that holds it (if any) lists it in
    its manifest first, so that whatever stops the run (a full disk, a signal) leaves no file there that
    the manifest does not name."""
    for folder in _ACTIVE:
        folder.claim(path)


class OutputFolder:
    """An output folder and its manifest ``DIR/.springnet-run.json``:

        {"springnet": "0.1.0", "inputs": "<digest of model, parameters, --set, experiment, version>",
         "status": "running" | "complete" | "failed_points" | "interrupted" | "failed",
         "files": ["timeseries.csv", "maxwell/fit.json", "summary.json", ...],  # what springnet wrote there
         "store": "points" | null,                               # a sweep's per-point store (a folder)
         "store_files": "point-*" | null}                        # the store's own files (a glob)

    While a run writes (between ``open`` and ``close``) every file is listed in the manifest before it is
    written (:func:`claim`), so a run stopped at any point (a full disk, a signal) leaves only files the
    manifest names. ``open`` refuses a folder that holds another run (other inputs) or files springnet did
    not write, unless ``force``, which first removes the files the manifest lists and the store's own
    files (its ``store_files`` glob, else this run's) — files only: a folder is removed only when that leaves it empty, so a
    user's file inside a subfolder springnet wrote stays; the same inputs again are welcome, whatever the
    manifest's status (a sweep resumes from its store). ``close`` records what the run wrote and removes
    the files of its own previous run that this one did not write."""

    def __init__(self, path, inputs: str, store: str | None = None, store_files: str | None = None):
        self.path = Path(path)
        self.inputs = inputs
        self.store = store
        self.store_files = store_files
        self.created = False
        self.previous = []          # files of the previous run of these inputs, still there
        self.claimed = []           # files this run listed before writing them, in order

    @property
    def where(self) -> str:
        return os.path.abspath(self.path)

    def open(self, force: bool = False) -> "OutputFolder":
        self.created = not self.path.exists()
        make_folder(self.path)
        old = self._manifest()
        ours = {n.split("/")[0] for n in old["files"]} | ({old["store"]} if old["store"] else set()) if old else set()
        entries = self._entries()
        foreign = sorted(n for n in entries if n != MANIFEST and n not in ours and not _TEMPORARY.match(n))
        problem = None
        if old is not None and old["inputs"] != self.inputs:
            problem = ("holds the results of another run (other model, parameters, --set, experiment or "
                       "springnet version)")
        elif foreign:
            problem = "holds files springnet did not write (" + ", ".join(foreign[:3]) + (", ..." if len(foreign) > 3 else "") + ")"
        if problem and not force:
            self._forget()
            raise SpringnetError(f"output folder {self.where} {problem}; give another --out, or --force to remove "
                                 "what springnet wrote there and run again")
        for n in entries:
            if _TEMPORARY.match(n):
                _discard(self.path / n)
        if force and old:
            for n in old["files"]:
                self._remove(n)
            pattern = old["store_files"] or self.store_files
            if old["store"] and pattern and self._inside(f"{old['store']}/{pattern}"):
                store = self.path / old["store"]
                temporaries = [f for f in store.glob(".*.tmp") if _TEMPORARY.match(f.name)]    # atomic_write's
                for f in sorted([*store.glob(pattern), *temporaries]):
                    if f.is_file() or f.is_symlink():
                        self._remove(f"{old['store']}/{f.name}")
                self._prune(old["store"])
            old = None
        self.previous = [n for n in old["files"] if os.path.lexists(self.path / n)] if old else []
        self.claimed = []
        try:
            self._write("running", self.previous)
        except SpringnetError:
            self._forget()
            raise
        _ACTIVE.append(self)
        return self

    def claim(self, path):
        """List ``path`` (if it is in this folder, outside the store) in the manifest before it is written."""
        name = self._name(path)
        if name is None or name in self.claimed:
            return
        self.claimed.append(name)
        self._write("running", list(dict.fromkeys(self.previous + self.claimed)))

    def close(self, written, status: str):
        """``written``: the paths this run wrote (None: it failed or was stopped before writing its results;
        whatever it did write is then listed all the same)."""
        if self in _ACTIVE:
            _ACTIVE.remove(self)
        if written is None:
            files = self._listed(self.previous + self.claimed)
        else:
            extra = [n for n in map(self._name, written) if n and not (self.path / n).is_dir()]
            files = self._listed(self.claimed + extra)
            for n in self.previous:
                if n not in files:
                    self._remove(n)         # stale: of this run's previous run, not written this time
        store = self.path / self.store if self.store else None
        if status in ("failed", "interrupted") and self.created and not files and \
                (store is None or not store.exists() or not any(store.iterdir())):
            if self.store:
                self._prune(self.store)
            self._forget()                  # nothing kept: leave no folder behind
            return
        try:
            self._write(status, files)
        except SpringnetError as err:
            if written is None or any(n not in self.claimed for n in files):
                raise
            # every file is written and already listed: only the status could not be recorded
            print(f"warning: {err}; the results are complete (the manifest still says 'running': a rerun of "
                  "the same command takes the folder over)", file=sys.stderr)

    # -- helpers
    def _name(self, path):
        """``path`` as a manifest entry ('maxwell/fit.json'), or None: outside this folder, the manifest,
        inside the store or a temporary (a Staging folder's files are claimed when they are moved)."""
        try:
            rel = Path(os.path.abspath(path)).relative_to(os.path.abspath(self.path))
        except ValueError:
            return None
        parts = rel.parts
        if not parts or parts[0] in (MANIFEST, self.store) or any(_TEMPORARY.match(q) for q in parts):
            return None
        name = "/".join(parts)
        return name if _plain_name(name) else None

    def _listed(self, names):
        """``names`` that exist, each once, in order."""
        return [n for n in dict.fromkeys(names) if os.path.lexists(self.path / n)]

    def _forget(self):
        """Remove the manifest, and the folder if this run made it and it is empty."""
        if self in _ACTIVE:
            _ACTIVE.remove(self)
        if self.created:
            _discard(self.path / MANIFEST)
            try:
                self.path.rmdir()
            except OSError:
                pass

    def _entries(self):
        try:
            return os.listdir(self.path)
        except OSError as err:
            raise SpringnetError(f"cannot read the folder {self.where}: {os_cause(err)}") from None

    def _manifest(self):
        try:
            data = json.loads((self.path / MANIFEST).read_text())
        except (OSError, ValueError):
            return None
        if not (isinstance(data, dict) and isinstance(data.get("inputs"), str) and isinstance(data.get("files"), list)):
            return None
        # only relative names inside the folder: --force never reaches outside it
        files = [n for n in data["files"] if isinstance(n, str) and _plain_name(n)]
        store = data.get("store") if isinstance(data.get("store"), str) and _plain_name(data["store"]) \
            and "/" not in data["store"] else None
        pattern = data.get("store_files")
        pattern = pattern if isinstance(pattern, str) and _plain_name(pattern) and "/" not in pattern else None
        return {"inputs": data["inputs"], "files": files, "store": store, "store_files": pattern}

    def _write(self, status, files):
        from . import __version__
        manifest = {"springnet": __version__, "inputs": self.inputs, "status": status, "files": list(files),
                    "store": self.store, "store_files": self.store_files if self.store else None}
        atomic_write(self.path / MANIFEST, lambda fh: fh.write(json.dumps(manifest, indent=2) + "\n"))

    def _inside(self, name) -> bool:
        """Whether every folder on the way to ``name`` is a real folder inside this one (not a link that
        leads out of it)."""
        parts = name.split("/")[:-1]
        return all((self.path.joinpath(*parts[:i + 1])).is_dir() and not self.path.joinpath(*parts[:i + 1]).is_symlink()
                   for i in range(len(parts)))

    def _remove(self, name):
        """Remove the file ``name`` (a folder only if it is empty: never a user's file inside it), then its
        parent folders inside this one that this leaves empty. Nothing behind a link to a folder."""
        path = self.path / name
        if not self._inside(name):
            return
        try:
            if path.is_dir() and not path.is_symlink():
                path.rmdir()
            else:
                path.unlink(missing_ok=True)
        except OSError as err:
            if not path.is_dir():
                raise SpringnetError(f"cannot remove {os.path.abspath(path)}: {os_cause(err)}") from None
        if "/" in name:
            self._prune(name.rsplit("/", 1)[0])

    def _prune(self, folder):
        """Remove ``folder`` (relative) and its parents inside this folder while they are empty."""
        parts = folder.split("/")
        while parts:
            try:
                (self.path / "/".join(parts)).rmdir()
            except OSError:
                return
            parts.pop()


def _plain_name(name: str) -> bool:
    """A relative path inside the folder: no absolute path, no '.' or '..' part, not the manifest."""
    parts = name.split("/")
    return all(q not in ("", ".", "..") and "\\" not in q for q in parts) and parts[0] != MANIFEST
