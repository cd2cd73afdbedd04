"""Result: timeseries (and spectrum) + summary, with CSV/JSON export and plots."""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


def _jsonable(obj):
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


def write_csv(path, columns: dict):
    names = list(columns)
    data = np.column_stack([np.asarray(columns[k], dtype=float) for k in names]) if names else np.zeros((0, 0))
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")


@dataclass
class Result:
    kind: str
    model: str
    timeseries: dict = field(default_factory=dict)
    summary: dict = field(default_factory=dict)
    spectrum: dict | None = None
    extra_csv: dict = field(default_factory=dict)   # file name -> columns
    plotter: object = None                           # callable(result, outdir) -> [paths]

    def to_csv(self, path):
        write_csv(path, self.timeseries)
        return Path(path)

    def to_json(self, path=None):
        text = json.dumps(_jsonable(self.summary), indent=2)
        if path is not None:
            Path(path).write_text(text + "\n")
        return text

    def save(self, outdir, plot: bool = False) -> list:
        """Write every output file into ``outdir``; summary.json last, so its presence means complete."""
        outdir = Path(outdir)
        outdir.mkdir(parents=True, exist_ok=True)
        stale = outdir / "summary.json"
        if stale.exists():
            stale.unlink()
        written = []
        if self.timeseries:
            written.append(self.to_csv(outdir / "timeseries.csv"))
        if self.spectrum is not None:
            write_csv(outdir / "spectrum.csv", self.spectrum)
            written.append(outdir / "spectrum.csv")
        for name, cols in self.extra_csv.items():
            write_csv(outdir / name, cols)
            written.append(outdir / name)
        if plot:
            written += self.plot(outdir)
        self.summary.setdefault("files", [p.name for p in written] + ["summary.json"])
        self.to_json(outdir / "summary.json")
        written.append(outdir / "summary.json")
        return written

    def plot(self, outdir) -> list:
        from . import plots
        outdir = Path(outdir)
        outdir.mkdir(parents=True, exist_ok=True)
        fn = self.plotter or plots.PLOTTERS.get(self.kind)
        return list(fn(self, outdir)) if fn else []

    def __repr__(self):
        keys = ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}"
                         for k, v in self.summary.items() if isinstance(v, (int, float, str)) and k not in ("model",))
        return f"<Result {self.kind} of {self.model}: {keys[:300]}>"
