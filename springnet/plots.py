"""PNG figures for results (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_relaxation(result, outdir: Path):
    plt = _plt()
    ts = result.timeseries
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    ax.plot(ts["t"] * 1e6, ts["force"] * 1e9)
    ax.set(xlabel="time (µs)", ylabel="holding force (nN)", title=f"{result.model}: stress relaxation")
    t0 = result.summary.get("parameters", {}).get("t_step", 0.0) or 0.0
    m = ts["t"] > t0
    ax2.semilogx((ts["t"][m] - t0) * 1e6, ts["force"][m] * 1e9)
    ax2.set(xlabel="time after step (µs)", ylabel="force (nN)", title="log time")
    for a in (ax, ax2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    path = outdir / "relaxation.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


def plot_creep(result, outdir: Path):
    plt = _plt()
    ts = result.timeseries
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    ax.plot(ts["t"] * 1e6, ts["surface"] * 1e9)
    ax.set(xlabel="time (µs)", ylabel="surface position (nm)", title=f"{result.model}: creep")
    t0 = result.summary.get("parameters", {}).get("t_step", 0.0) or 0.0
    m = ts["t"] > t0
    ax2.semilogx((ts["t"][m] - t0) * 1e6, ts["surface"][m] * 1e9)
    ax2.set(xlabel="time after load (µs)", ylabel="surface position (nm)", title="log time")
    for a in (ax, ax2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    path = outdir / "creep.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


def plot_dynamic(result, outdir: Path):
    plt = _plt()
    sp = result.spectrum
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    ax.loglog(sp["frequency"], np.abs(sp["storage"]), label="K' (storage)")
    ax.loglog(sp["frequency"], np.abs(sp["loss"]), label="K'' (loss)")
    ax.set(xlabel="frequency (Hz)", ylabel="stiffness (N/m)", title=f"{result.model}: complex stiffness")
    ax.legend()
    ax2.semilogx(sp["frequency"], sp["loss_tangent"])
    ax2.set(xlabel="frequency (Hz)", ylabel="loss tangent K''/K'")
    for a in (ax, ax2):
        a.grid(alpha=0.3, which="both")
    fig.tight_layout()
    path = outdir / "dynamic.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


PLOTTERS = {"relaxation": plot_relaxation, "creep": plot_creep, "dynamic": plot_dynamic}
