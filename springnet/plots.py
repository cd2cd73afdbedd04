"""PNG figures for results (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _plot_step(result, outdir: Path, column: str, ylabel: str, title: str, after: str, name: str):
    """A bench step response on linear time and on log time after the step."""
    plt = _plt()
    ts = result.timeseries
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    ax.plot(ts["t"] * 1e6, ts[column] * 1e9)
    ax.set(xlabel="time (µs)", ylabel=ylabel, title=f"{result.model}: {title}")
    t0 = result.summary.get("parameters", {}).get("t_step", 0.0) or 0.0
    m = ts["t"] > t0
    ax2.semilogx((ts["t"][m] - t0) * 1e6, ts[column][m] * 1e9)
    ax2.set(xlabel=f"time after {after} (µs)", ylabel=ylabel, title="log time")
    for a in (ax, ax2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    path = outdir / f"{name}.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


def plot_relaxation(result, outdir: Path):
    return _plot_step(result, outdir, "force", "holding force (nN)", "stress relaxation", "step", "relaxation")


def plot_creep(result, outdir: Path):
    return _plot_step(result, outdir, "surface", "surface position (nm)", "creep", "load", "creep")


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


def _fd_axes(ax, tip, force, approach, label=None, colors=("tab:blue", "tab:red")):
    """Force-distance curve: approach (tip moving down) blue, retract red, as in the paper."""
    tip = np.asarray(tip) * 1e9
    force = np.asarray(force) * 1e9
    seg_start = 0
    for i in range(1, len(tip) + 1):
        if i == len(tip) or approach[i] != approach[seg_start]:
            c = colors[0] if approach[seg_start] else colors[1]
            ax.plot(tip[max(seg_start - 1, 0):i], force[max(seg_start - 1, 0):i], color=c, lw=1.2)
            seg_start = i
    ax.set(xlabel="tip position z_tip (nm)", ylabel="tip-sample force F_ts (nN)")
    ax.grid(alpha=0.3)
    # zoom on the interaction: where |F| exceeds 1% of its peak, plus a margin
    big = np.abs(force) > 0.01 * np.max(np.abs(force)) if force.size else []
    if np.any(big):
        lo, hi = np.min(tip[big]), np.max(tip[big])
        pad = max(0.3 * (hi - lo), 2.0)
        ax.set_xlim(lo - pad, hi + pad)


def _last_period(ts, period):
    t = ts["t"]
    return t >= t[-1] - period * (1 + 1e-9)


def plot_tapping(result, outdir: Path):
    plt = _plt()
    ts = result.timeseries
    if not ts:
        return []
    f0 = result.summary.get("cantilever", {}).get("f0")
    T = 1.0 / f0 if f0 else (ts["t"][-1] - ts["t"][0])
    m = _last_period(ts, T)
    v = np.gradient(ts["tip"], ts["t"])
    fig, ax = plt.subplots(figsize=(6, 4.5))
    _fd_axes(ax, ts["tip"][m], ts["force"][m], v[m] < 0)
    s = result.summary
    ax.set_title(f"{result.model}: A1/A01 = {s.get('setpoint', float('nan')):.3f}, "
                 f"E_ts = {s.get('dissipated_energy', float('nan')) / 1.602176634e-19:.3g} eV")
    ax.plot([], [], color="tab:blue", label="approach")
    ax.plot([], [], color="tab:red", label="retract")
    ax.legend()
    fig.tight_layout()
    p1 = outdir / "force_distance.png"
    fig.savefig(p1, dpi=120)
    plt.close(fig)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    tt = (ts["t"][m] - ts["t"][m][0]) / T
    a1.plot(tt, ts["force"][m] * 1e9, color="k")
    a1.set(ylabel="F_ts (nN)")
    a2.plot(tt, ts["tip"][m] * 1e9, label="tip")
    a2.plot(tt, ts["surface"][m] * 1e9, label="surface")
    for k in ts:
        if k.startswith("x_"):
            a2.plot(tt, ts[k][m] * 1e9, lw=0.8, label=k[2:])
    a2.set(xlabel="time (periods)", ylabel="position (nm)")
    a2.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    p2 = outdir / "period.png"
    fig.savefig(p2, dpi=120)
    plt.close(fig)
    return [p1, p2]


def plot_prescribed(result, outdir: Path):
    plt = _plt()
    ts = result.timeseries
    v = np.gradient(ts["tip"], ts["t"])
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    _fd_axes(ax, ts["tip"], ts["force"], v < 0)
    ax.set_title(f"{result.model}: prescribed tip, force-distance")
    ax2.plot(ts["t"] * 1e6, ts["tip"] * 1e9, label="tip")
    ax2.plot(ts["t"] * 1e6, ts["surface"] * 1e9, label="surface")
    lo = min(np.min(ts["surface"]), 0) * 1e9
    ax2.set_ylim(lo * 1.5 - 2, max(5, -lo))
    ax2.set(xlabel="time (µs)", ylabel="position (nm)", title="taps (surface yields)")
    ax2.legend()
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    path = outdir / "prescribed.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


def plot_sweep(result, outdir: Path):
    plt = _plt()
    runs = result.summary.get("runs", [])
    if not runs:
        return []
    eV = 1.602176634e-19
    paths = []
    sp_key = "setpoint"
    freq = sorted({r.get("f0") for r in runs if r.get("f0") is not None})
    fig, ax = plt.subplots(figsize=(6, 4.5))
    groups = freq or [None]
    for f in groups:
        rr = sorted([r for r in runs if f is None or r.get("f0") == f], key=lambda r: r[sp_key])
        ax.plot([r[sp_key] for r in rr], [r["dissipated_energy"] / eV for r in rr], "o-",
                label=f"{f / 1e3:g} kHz" if f else None)
    ax.set(xlabel="setpoint A1/A01", ylabel="E_ts (eV per cycle)", title=f"{result.model}: dissipation vs setpoint")
    if freq:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    p = outdir / "dissipation_vs_setpoint.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)
    if len(freq) > 1:
        fig, ax = plt.subplots(figsize=(6, 4.5))
        key = "setpoint_target" if "setpoint_target" in runs[0] else None
        targets = sorted({r.get(key) for r in runs}) if key else [None]
        for s in targets:
            rr = sorted([r for r in runs if key is None or r.get(key) == s], key=lambda r: r["f0"])
            ax.plot([r["f0"] / 1e3 for r in rr], [r["dissipated_energy"] / eV for r in rr], "o-",
                    label=f"A1/A01 = {s:g}" if s is not None else None)
        ax.set(xlabel="cantilever frequency f0 (kHz)", ylabel="E_ts (eV per cycle)",
               title=f"{result.model}: dissipation vs frequency")
        if key:
            ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        p = outdir / "dissipation_vs_frequency.png"
        fig.savefig(p, dpi=120)
        plt.close(fig)
        paths.append(p)
    curves = getattr(result, "curves", None) or []
    if curves:
        fig, ax = plt.subplots(figsize=(6, 4.5))
        cmap = plt.get_cmap("viridis")
        for i, c in enumerate(curves):
            lab = ", ".join(f"{k}={v:g}" for k, v in c["given"].items())
            ax.plot(np.asarray(c["tip"]) * 1e9, np.asarray(c["force"]) * 1e9, color=cmap(i / max(len(curves) - 1, 1)),
                    lw=1, label=lab if len(curves) <= 12 else None)
        ax.set(xlabel="tip position (nm)", ylabel="F_ts (nN)", title=f"{result.model}: force-distance curves")
        if len(curves) <= 12:
            ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        p = outdir / "force_distance_curves.png"
        fig.savefig(p, dpi=120)
        plt.close(fig)
        paths.append(p)
    return paths


PLOTTERS.update({"tapping": plot_tapping, "prescribed": plot_prescribed, "sweep": plot_sweep})
