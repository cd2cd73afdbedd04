"""``springnet fit --plot``: data and fit, and the residuals, per data file (matplotlib, Agg)."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..results import atomic_write

AXIS = {"t": "time", "frequency": "frequency", "force": "force", "surface": "surface position",
        "storage": "storage stiffness K'", "loss": "loss stiffness K''", "amplitude": "amplitude A1",
        "phase_deg": "phase", "dissipated_energy": "dissipated energy E_ts", "virial": "virial V_ts",
        "max_force": "peak force", "max_indentation": "peak indentation", "setpoint": "setpoint A1/A01",
        "z_c": "z_c", "f0": "f0", "base": "base position z_b"}


def _factor(values, unit):
    """(factor, prefixed unit) that shows ``values`` (SI ``unit``) in the prefix of the largest."""
    from ..plots import _scaled as factor_of
    return factor_of(values, unit or "")


def _scaled(values, unit):
    """values in a prefixed unit (nN, µs) and the axis label's unit."""
    factor, shown = _factor(values, unit)
    return np.asarray(values, dtype=float) / factor, shown


def _label(name, unit):
    return f"{AXIS.get(name, name)} ({unit})" if unit not in ("", "1", None) else AXIS.get(name, name)


def plot_fit(result, outdir) -> list:
    """One PNG per data file, fit_<n>_<file>.png: for every observable, data (points, with error bars
    where the file gives a sigma column) and fit (line), and below it the residuals (data - fit), in the
    data's units."""
    from ..layout import best_legend
    from ..plots import PNG_DPI, _plt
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
        elif entry.kind == "ramp":                  # force against the data's base position, in time order
            xraw, xname, unit = entry.base["base"], "base", "m"
        else:
            xraw, xname, unit = entry.grid, entry.grid_name, "s" if entry.grid_name == "t" else "Hz"
        x, xunit = _scaled(xraw, unit)
        order = np.argsort(entry.grid if entry.kind == "ramp" else xraw, kind="stable")
        log_x = entry.kind == "dynamic" or (entry.kind not in ("sweep", "ramp") and _log_spaced(xraw))
        for j, o in enumerate(obs):
            ax, axr = axes[0, j], axes[1, j]
            fy, yunit = _factor(np.concatenate([entry.y[o], pred[o]]), entry.units[o])
            sigma = entry.sigma.get(o)
            err = None if sigma is None else np.broadcast_to(np.asarray(sigma, dtype=float), entry.y[o].shape)
            if err is not None:
                ax.errorbar(x[order], entry.y[o][order] / fy, yerr=err[order] / fy, fmt="o", ms=3, color="0.35",
                            ecolor="0.6", elinewidth=0.8, capsize=1.5, label="data ± sigma", zorder=1)
            else:
                ax.plot(x[order], entry.y[o][order] / fy, "o", ms=3, color="0.35", label="data", zorder=1)
            ax.plot(x[order], pred[o][order] / fy, "-", color="tab:red", lw=1.5, label="fit", zorder=2)
            ax.set_ylabel(_label(o, yunit))
            ax.grid(alpha=0.3, which="both")
            res = entry.y[o] - pred[o]
            fr, runit = _factor(res if err is None else np.concatenate([res, err]), entry.units[o])
            if err is not None:
                axr.errorbar(x[order], res[order] / fr, yerr=err[order] / fr, fmt=".", ms=3, color="tab:blue",
                             ecolor="0.6", elinewidth=0.8, capsize=1.5)
            else:
                axr.plot(x[order], res[order] / fr, ".", ms=3, color="tab:blue")
            axr.axhline(0.0, color="k", lw=0.8)
            axr.set_ylabel(f"data - fit ({runit})" if runit not in ("", "1") else "data - fit")
            axr.set_xlabel(_label(xname, xunit))
            axr.grid(alpha=0.3, which="both")
            if log_x:
                ax.set_xscale("log")
                axr.set_xscale("log")
            if entry.kind == "dynamic" and np.all(entry.y[o] > 0) and np.all(pred[o] > 0):
                ax.set_yscale("log")
        fig.suptitle(f"{result.summary['model']} fitted to {Path(entry.label).name} ({entry.kind})", fontsize=10)
        fig.tight_layout()
        for j in range(len(obs)):
            best_legend(axes[0, j], fontsize=8)
        stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", Path(entry.label).stem)[:40] or "data"
        path = outdir / f"fit_{entry.index}_{stem}.png"
        try:                                                   # whole or not at all
            atomic_write(path, lambda fh: fig.savefig(fh, dpi=PNG_DPI, format="png"), binary=True)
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
