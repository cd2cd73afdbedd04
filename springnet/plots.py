"""PNG figures for results (matplotlib, Agg backend).

Axes are labelled as the CSV headers are, ``name [unit]`` (``force [nN]``, ``t [µs]``, ``setpoint``),
scaled to the SI prefix that reads best; the label then states the prefixed unit.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .io.columns import header, unit_of
from .io.units import ELECTRONVOLT, human, prefixed


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _scaled(values, unit: str):
    """``(factor, prefixed unit)`` for plotting ``values`` (in SI ``unit``): the prefix of the largest."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return prefixed(float(np.max(np.abs(v))) if v.size else 0.0, unit)


def _plot_step(result, outdir: Path, column: str, title: str, name: str):
    """A bench step response on linear time and on log time after the step."""
    plt = _plt()
    ts = result.timeseries
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    ft, ut = _scaled(ts["t"], "s")
    fy, uy = _scaled(ts[column], unit_of(column))
    ax.plot(ts["t"] / ft, ts[column] / fy)
    ylabel = header(column, uy)
    ax.set(xlabel=header("t", ut), ylabel=ylabel, title=f"{result.model}: {title}")
    t0 = result.summary.get("parameters", {}).get("t_step", 0.0) or 0.0
    m = ts["t"] > t0
    ax2.semilogx((ts["t"][m] - t0) / ft, ts[column][m] / fy)
    ax2.set(xlabel=header("t - t_step", ut), ylabel=ylabel, title="log time after the step")
    for a in (ax, ax2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    path = outdir / f"{name}.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


def plot_relaxation(result, outdir: Path):
    return _plot_step(result, outdir, "force", "stress relaxation (holding force)", "relaxation")


def plot_creep(result, outdir: Path):
    return _plot_step(result, outdir, "surface", "creep (surface position)", "creep")


def plot_dynamic(result, outdir: Path):
    plt = _plt()
    sp = result.spectrum
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    ax.loglog(sp["frequency"], np.abs(sp["storage"]), label="storage K'")
    ax.loglog(sp["frequency"], np.abs(sp["loss"]), label="loss K''")
    ax.set(xlabel=header("frequency", "Hz"), ylabel=header("|storage|, |loss|", unit_of("storage")),
           title=f"{result.model}: complex stiffness K* = K' + i K''")
    ax.legend()
    ax2.semilogx(sp["frequency"], sp["loss_tangent"])
    ax2.set(xlabel=header("frequency", "Hz"), ylabel="loss_tangent (K''/K')")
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
    ax.set(xlabel=header("tip", "nm"), ylabel=header("force", "nN") + "  (F_ts)")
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
    cant = result.summary.get("cantilever", {})
    f0 = cant.get("drive_frequency") or cant.get("f0")          # the drive's period
    T = 1.0 / f0 if f0 else (ts["t"][-1] - ts["t"][0])
    m = _last_period(ts, T)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    # the resolved last period (period.csv: every contact and release, dense near the surface), so the curve
    # holds the adhesion minimum that uniform samples miss; the timeseries' last period without one
    per = result.period
    if per and len(per["t"]) > 1:
        _fd_axes(ax, per["tip"], per["force"], np.asarray(per["tip_velocity"]) < 0)
    else:
        v = np.gradient(ts["tip"], ts["t"])
        _fd_axes(ax, ts["tip"][m], ts["force"][m], v[m] < 0)
    s = result.summary
    E = s.get("dissipated_energy", float("nan"))
    ax.set_title(f"{result.model}: setpoint = {human(s.get('setpoint', float('nan')))}, "
                 f"E_ts = {human(E, 'J')} ({human(E / ELECTRONVOLT, 'eV')})", fontsize=10)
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
    a1.set(ylabel=header("force", "nN"), title=f"{result.model}: the last drive period")
    a2.plot(tt, ts["tip"][m] * 1e9, label="tip")
    a2.plot(tt, ts["surface"][m] * 1e9, label="surface")
    nodes = [k for k in ts if k.startswith("x_")]
    for k in nodes:
        a2.plot(tt, ts[k][m] * 1e9, lw=0.8, label=k)
    a2.set(xlabel="(t - t_0)/T  (drive periods, T = 1/f0)", ylabel=header(", ".join(["tip", "surface"] + nodes), "nm"))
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
    ft, ut = _scaled(ts["t"], "s")
    ax2.plot(ts["t"] / ft, ts["tip"] * 1e9, label="tip")
    ax2.plot(ts["t"] / ft, ts["surface"] * 1e9, label="surface")
    lo = min(np.min(ts["surface"]), 0) * 1e9
    ax2.set_ylim(lo * 1.5 - 2, max(5, -lo))
    ax2.set(xlabel=header("t", ut), ylabel=header("tip, surface", "nm"), title="taps (surface yields)")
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
    if any("hysteresis_energy" in r for r in runs):
        return _plot_ramp_sweep(result, outdir, runs)
    eV = ELECTRONVOLT
    paths = []
    sp_key = "setpoint"
    freq = sorted({r.get("f0") for r in runs if r.get("f0") is not None})
    fig, ax = plt.subplots(figsize=(6, 4.5))
    groups = freq or [None]
    for f in groups:
        rr = sorted([r for r in runs if f is None or r.get("f0") == f], key=lambda r: r[sp_key])
        ax.plot([r[sp_key] for r in rr], [r["dissipated_energy"] / eV for r in rr], "o-",
                label=f"f0 = {human(f, 'Hz')}" if f else None)
    ax.set(xlabel="setpoint  (A1/A01)", ylabel=header("dissipated_energy", "eV") + "  (E_ts per cycle)",
           title=f"{result.model}: dissipation vs setpoint")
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
                    label=f"setpoint = {s:g}" if s is not None else None)
        ax.set(xlabel=header("f0", "kHz"), ylabel=header("dissipated_energy", "eV") + "  (E_ts per cycle)",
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
            lab = ", ".join(f"{k} = {human(v, result.column_unit(k) or '')}" for k, v in c["given"].items())
            ax.plot(np.asarray(c["tip"]) * 1e9, np.asarray(c["force"]) * 1e9, color=cmap(i / max(len(curves) - 1, 1)),
                    lw=1, label=lab if len(curves) <= 12 else None)
        ax.set(xlabel=header("tip", "nm"), ylabel=header("force", "nN"), title=f"{result.model}: force-distance curves")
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


def plot_ramp(result, outdir: Path):
    """A force ramp: force against the base position (approach blue, dwell grey, retract red; snap-in and
    pull-off marked), against time, and against the indentation."""
    plt = _plt()
    ts = result.timeseries
    if not ts:
        return []
    s = result.summary
    fig, (ax, ax2, ax3) = plt.subplots(1, 3, figsize=(15, 4.5))
    fb, ub = _scaled(ts["base"], "m")
    ff, uf = _scaled(ts["force"], "N")
    fi, ui = _scaled(ts["indentation"], "m")
    ft, ut = _scaled(ts["t"], "s")
    colors = {0.0: ("tab:blue", "approach"), 1.0: ("0.5", "dwell"), 2.0: ("tab:red", "retract")}
    for code, (color, label) in colors.items():
        m = ts["leg"] == code
        if m.any():
            ax.plot(ts["base"][m] / fb, ts["force"][m] / ff, color=color, lw=1.2, label=label)
            ax3.plot(ts["indentation"][m] / fi, ts["force"][m] / ff, color=color, lw=1.2, label=label)
    for key, marker, label in (("snap_in", "v", "snap-in"), ("pull_off", "^", "pull-off")):
        ev = s.get(key)
        if ev:
            ax.plot([ev["base"] / fb], [ev["force_before"] / ff], marker, color="k", ms=7, label=label)
    ax.set(xlabel=header("base", ub), ylabel=header("force", uf),
           title=f"{result.model}: force ramp, hysteresis {human(s.get('hysteresis_energy', float('nan')), 'J')}")
    ax.legend(fontsize=8)
    ax2.plot(ts["t"] / ft, ts["force"] / ff, color="k", lw=1)
    ax2.set(xlabel=header("t", ut), ylabel=header("force", uf),
            title=f"max {human(s.get('max_force', float('nan')), 'N')}, "
                  f"adhesion {human(s.get('adhesion_force', float('nan')), 'N')}")
    ax3.set(xlabel=header("indentation", ui), ylabel=header("force", uf), title="force against indentation")
    for a in (ax, ax2, ax3):
        a.grid(alpha=0.3)
    fig.tight_layout()
    path = outdir / "ramp.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


def _plot_ramp_sweep(result, outdir: Path, runs):
    """A sweep of force ramps: hysteresis energy and adhesion force against the first vary name (log axis
    for a velocity), and every ramp's force against the base."""
    plt = _plt()
    key = next(iter(result.summary.get("vary") or {}), None)
    ok = [r for r in runs if not r.get("failed")]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    if key is not None and ok:
        rr = sorted(ok, key=lambda r: r[key])
        x = np.array([r[key] for r in rr], dtype=float)
        unit = result.column_unit(key) or ""
        fx, ux = _scaled(x, unit) if unit not in ("", "1") else (1.0, "")
        E = np.array([r.get("hysteresis_energy", np.nan) for r in rr], dtype=float)
        A = np.array([r.get("adhesion_force", np.nan) for r in rr], dtype=float)
        fE, uE = _scaled(E, "J")
        fA, uA = _scaled(A, "N")
        ax.plot(x / fx, E / fE, "o-", label="hysteresis_energy")
        ax.set(xlabel=header(key, ux), ylabel=header("hysteresis_energy", uE), title=f"{result.model}: ramps")
        axb = ax.twinx()
        axb.plot(x / fx, A / fA, "s--", color="tab:red", label="adhesion_force")
        axb.set_ylabel(header("adhesion_force", uA))
        axb.ticklabel_format(axis="y", useOffset=False)
        if np.isfinite(A).any():
            axb.set_ylim(0.0, 1.2 * float(np.nanmax(A / fA)) or 1.0)
        if key.split(".")[-1] == "velocity" and np.all(x > 0):
            ax.set_xscale("log")
        ax.grid(alpha=0.3)
    curves = getattr(result, "curves", None) or []
    cmap = plt.get_cmap("viridis")
    for i, c in enumerate(curves):
        lab = ", ".join(f"{k} = {human(v, result.column_unit(k) or '')}" for k, v in c["given"].items())
        ax2.plot(np.asarray(c["base"]) * 1e9, np.asarray(c["force"]) * 1e9, color=cmap(i / max(len(curves) - 1, 1)),
                 lw=1, label=lab if len(curves) <= 12 else None)
    ax2.set(xlabel=header("base", "nm"), ylabel=header("force", "nN"), title="force against base")
    if curves and len(curves) <= 12:
        ax2.legend(fontsize=7)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    path = outdir / "ramp_sweep.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


PLOTTERS["ramp"] = plot_ramp


def plot_approach(result, outdir: Path):
    """Approach and retract curves: A_1, phi_1 and E_ts against z_c, approach blue, retract red, the jumps
    between branches marked."""
    plt = _plt()
    t = result.extra_csv.get("approach.csv") or {}
    if not t or not len(t.get("z_c", [])):
        return []
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    fz, uz = _scaled(t["z_c"], "m")
    fa, ua = _scaled(t["amplitude"], "m")
    fe, ue = _scaled(t["dissipated_energy"], "J")
    for code, color, label in ((0.0, "tab:blue", "approach"), (1.0, "tab:red", "retract")):
        m = t["direction"] == code
        if not m.any():
            continue
        for ax, col, f in zip(axes, ("amplitude", "phase_deg", "dissipated_energy"), (fa, 1.0, fe)):
            ax.plot(t["z_c"][m] / fz, t[col][m] / f, ".-", color=color, lw=1, ms=3, label=label)
    for j in result.summary.get("jumps") or []:
        color = "tab:blue" if j["direction"] == "approach" else "tab:red"
        for ax in axes:
            ax.axvline(0.5 * (j["z_c_before"] + j["z_c_after"]) / fz, color=color, ls=":", lw=1)
    axes[0].set(xlabel=header("z_c", uz), ylabel=header("amplitude", ua), title=f"{result.model}: A1 (dotted: jumps)")
    axes[1].set(xlabel=header("z_c", uz), ylabel=header("phase_deg", "deg"), title="phase (> 90 deg: attractive)")
    axes[1].axhline(90.0, color="0.6", lw=0.8)
    axes[2].set(xlabel=header("z_c", uz), ylabel=header("dissipated_energy", ue), title="E_ts per cycle")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    path = outdir / "approach.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


PLOTTERS["approach"] = plot_approach
