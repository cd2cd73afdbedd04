"""``springnet fit --plot``: data and fit, and the residuals, per data file (matplotlib, Agg)."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..io.units import prefixed
from ..results import atomic_write

AXIS = {"t": "time", "frequency": "frequency", "force": "force", "surface": "surface position",
        "storage": "storage stiffness K'", "loss": "loss stiffness K''", "amplitude": "amplitude A1",
        "phase_deg": "phase", "dissipated_energy": "dissipated energy E_ts", "virial": "virial V_ts",
        "max_force": "peak force", "max_indentation": "peak indentation", "setpoint": "setpoint A1/A01",
        "z_c": "z_c", "f0": "f0"}


def _scaled(values, unit):
    """values in a prefixed unit (nN, µs) and the axis label's unit."""
    finite = np.asarray(values, dtype=float)[np.isfinite(values)]
    big = float(np.max(np.abs(finite))) if finite.size else 0.0
    factor, shown = prefixed(big, unit or "")
    return np.asarray(values, dtype=float) / factor, shown


def _label(name, unit):
    return f"{AXIS.get(name, name)} ({unit})" if unit not in ("", "1", None) else AXIS.get(name, name)


def plot_fit(result, outdir) -> list:
    """One PNG per data file, fit_<n>_<file>.png: for every observable, data (points) and fit (line), and
    below it the residuals (data - fit), in the data's units."""
    from ..plots import _plt
    plt = _plt()
    outdir = Path(outdir)
    paths = []
    for entry, pred in zip(result.spec.data, result.predictions):
        obs = entry.observables
        fig, axes = plt.subplots(2, len(obs), figsize=(5.5 * len(obs), 6), sharex="col", squeeze=False,
                                 gridspec_kw={"height_ratios": [3, 1.3]})
        if entry.kind == "sweep":
            key = next(iter(entry.vary_columns))
            from ..experiments.sweep import CANTILEVER_KEYS, EXPERIMENT_KEYS, TIP_KEYS
            unit = {**EXPERIMENT_KEYS, **CANTILEVER_KEYS, **TIP_KEYS}.get(key.split(".")[-1], "")
            xraw, xname = np.array([p[key] for p in entry.points]), key
        else:
            xraw, xname, unit = entry.grid, entry.grid_name, "s" if entry.grid_name == "t" else "Hz"
        x, xunit = _scaled(xraw, unit)
        order = np.argsort(xraw, kind="stable")
        log_x = entry.kind == "dynamic" or (entry.kind != "sweep" and _log_spaced(xraw))
        for j, o in enumerate(obs):
            ax, axr = axes[0, j], axes[1, j]
            y, yunit = _scaled(np.concatenate([entry.y[o], pred[o]]), entry.units[o])
            yd, yf = y[:entry.n], y[entry.n:]
            ax.plot(x[order], yd[order], "o", ms=3, color="0.35", label="data", zorder=1)
            ax.plot(x[order], yf[order], "-", color="tab:red", lw=1.5, label="fit", zorder=2)
            ax.set_ylabel(_label(o, yunit))
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=8)
            res, runit = _scaled(entry.y[o] - pred[o], entry.units[o])
            axr.plot(x[order], res[order], ".", ms=3, color="tab:blue")
            axr.axhline(0.0, color="k", lw=0.8)
            axr.set_ylabel(f"data - fit ({runit})" if runit not in ("", "1") else "data - fit")
            axr.set_xlabel(_label(xname, xunit))
            axr.grid(alpha=0.3, which="both")
            if log_x:
                ax.set_xscale("log")
                axr.set_xscale("log")
            if entry.kind == "dynamic" and np.all(entry.y[o] > 0) and np.all(pred[o] > 0):
                ax.set_yscale("log")
        fig.suptitle(f"{result.summary['model']} fitted to {entry.label} ({entry.kind})", fontsize=10)
        fig.tight_layout()
        stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", Path(entry.label).stem)[:40] or "data"
        path = outdir / f"fit_{entry.index}_{stem}.png"
        try:                                                   # whole or not at all
            atomic_write(path, lambda fh: fig.savefig(fh, dpi=110, format="png"), binary=True)
        finally:
            plt.close(fig)
        paths.append(path)
    return paths


def _log_spaced(t):
    t = np.sort(np.asarray(t, dtype=float))
    t = t[t > 0]
    if t.size < 10:
        return False
    d = np.diff(t)
    return bool(t[-1] / t[0] > 1e3 and d[-1] > 20 * max(d[0], 1e-300))
