"""PNG figures for results (matplotlib, Agg backend).

Axes are labelled as the CSV headers are, ``name [unit]`` (``force [nN]``, ``t [µs]``, ``setpoint``),
scaled to the SI prefix that reads best; the label then states the prefixed unit.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .io.columns import header, unit_of
from .io.units import ELECTRONVOLT, human, prefixed


PNG_DPI = 200
CURVE_COLORS = ("viridis", 0.0, 0.8)      # a family of curves: dark blue to green (no pale yellow end)
MAX_LEGEND = 12                           # more curves than this: a colour bar instead of a legend


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path, legends=()):
    """Lay ``fig`` out, place its ``legends`` [(axes, keywords)] where they cover no data
    (springnet.layout.best_legend), write it to ``path`` (PNG_DPI) and close it."""
    from .layout import best_legend
    fig.tight_layout()
    placed = [best_legend(ax, **kw) for ax, kw in legends]
    if any(not getattr(lg, "_springnet_inside", False) for lg in placed):
        fig.tight_layout()                 # a legend beside its axes: room for it
    fig.savefig(path, dpi=PNG_DPI)
    _plt().close(fig)
    return path


def curve_colors(n):
    """``n`` colours of a family of curves, in order."""
    cm = _plt().get_cmap(CURVE_COLORS[0])
    a, b = CURVE_COLORS[1:]
    return [cm(a + (b - a) * i / max(n - 1, 1)) for i in range(n)]


def interaction_xlim(tip_nm, force_nN, share=0.01):
    """x limits (nm) of a force-distance plot on the interaction: where |F| exceeds ``share`` of its
    peak, plus a margin; None when there is no force."""
    tip = np.concatenate([np.asarray(t, dtype=float).ravel() for t in tip_nm]) if tip_nm else np.zeros(0)
    force = np.concatenate([np.asarray(f, dtype=float).ravel() for f in force_nN]) if force_nN else np.zeros(0)
    if not force.size or not np.any(np.abs(force) > 0):
        return None
    big = np.abs(force) > share * np.max(np.abs(force))
    lo, hi = min(np.min(tip[big]), np.min(tip)), np.max(tip[big])
    span = hi - lo
    return lo - 0.05 * span - 0.2, hi + max(0.3 * span, 1.0)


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
    from matplotlib.ticker import NullFormatter
    ax2.xaxis.set_minor_formatter(NullFormatter())      # (a span of under two decades labels its minor ticks)
    ax2.set(xlabel=header("t - t_step", ut), ylabel=ylabel, title="log time after the step")
    for a in (ax, ax2):
        a.grid(alpha=0.3)
    return [_save(fig, outdir / f"{name}.png")]


def plot_relaxation(result, outdir: Path):
    if "stress" in result.timeseries:           # a material (docs/physics.md §14)
        return _plot_step(result, outdir, "stress", "stress relaxation (material)", "relaxation")
    return _plot_step(result, outdir, "force", "stress relaxation (holding force)", "relaxation")


def plot_creep(result, outdir: Path):
    if "strain" in result.timeseries:
        return _plot_step(result, outdir, "strain", "creep (material: strain)", "creep")
    return _plot_step(result, outdir, "surface", "creep (surface position)", "creep")


def plot_dynamic(result, outdir: Path):
    plt = _plt()
    sp = result.spectrum
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    material = "storage_modulus" in sp             # a material: E* = E' + i E'' (docs/physics.md §14)
    store, loss, K = ("storage_modulus", "loss_modulus", "E") if material else ("storage", "loss", "K")
    ax.loglog(sp["frequency"], np.abs(sp[store]), label=f"{store} {K}'")
    ax.loglog(sp["frequency"], np.abs(sp[loss]), label=f"{loss} {K}''")
    what = "complex modulus" if material else "complex stiffness"
    ax.set(xlabel=header("frequency", "Hz"), ylabel=header(f"|{store}|, |{loss}|", unit_of(store)),
           title=f"{result.model}: {what} {K}* = {K}' + i {K}''")
    ax2.semilogx(sp["frequency"], sp["loss_tangent"])
    ax2.set(xlabel=header("frequency", "Hz"), ylabel=f"loss_tangent ({K}''/{K}')")
    for a in (ax, ax2):
        a.grid(alpha=0.3, which="both")
    return [_save(fig, outdir / "dynamic.png", [(ax, {})])]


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
    lim = interaction_xlim([tip], [force])       # zoom on the interaction
    if lim is not None:
        ax.set_xlim(*lim)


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
    p1 = _save(fig, outdir / "force_distance.png", [(ax, {})])
    p2 = _plot_period(result, outdir, ts, m, T)
    return [p1, p2]


def _plot_period(result, outdir, ts, m, T):
    """period.png: over the last drive period, the force, the tip, and the surface with the network's
    nodes on an axis of their own (nanometres, not the tip's 100 nm swing)."""
    plt = _plt()
    nodes = [k for k in ts if k.startswith("x_")]
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(7, 7.5), sharex=True, gridspec_kw={"height_ratios": [1, 1, 1.2]})
    tt = (ts["t"][m] - ts["t"][m][0]) / T
    a1.plot(tt, ts["force"][m] * 1e9, color="k")
    a1.set(ylabel=header("force", "nN"), title=f"{result.model}: the last drive period")
    a2.plot(tt, ts["tip"][m] * 1e9, color="tab:blue")
    a2.set(ylabel=header("tip", "nm"))
    a3.plot(tt, ts["surface"][m] * 1e9, color="k", lw=1.4, label="surface")
    for k, c in zip(nodes, curve_colors(max(len(nodes), 2))):
        a3.plot(tt, ts[k][m] * 1e9, color=c, lw=1.0, label=k)
    a3.set(xlabel="(t - t_0)/T  (drive periods, T = 1/f0)", ylabel=header(", ".join(["surface"] + nodes), "nm"))
    for a in (a1, a2, a3):
        a.grid(alpha=0.3)
    return _save(fig, outdir / "period.png", [(a3, {"fontsize": 8})])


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
    ax2.grid(alpha=0.3)
    ax.plot([], [], color="tab:blue", label="approach")
    ax.plot([], [], color="tab:red", label="retract")
    return [_save(fig, outdir / "prescribed.png", [(ax, {}), (ax2, {})])]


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
    for f, c in zip(groups, curve_colors(len(groups))):
        rr = sorted([r for r in runs if f is None or r.get("f0") == f], key=lambda r: r[sp_key])
        ax.plot([r[sp_key] for r in rr], [r["dissipated_energy"] / eV for r in rr], "o-", color=c,
                label=f"f0 = {human(f, 'Hz')}" if f else None)
    ax.set(xlabel="setpoint  (A1/A01)", ylabel=header("dissipated_energy", "eV") + "  (E_ts per cycle)",
           title=f"{result.model}: dissipation vs setpoint")
    ax.grid(alpha=0.3)
    paths.append(_save(fig, outdir / "dissipation_vs_setpoint.png", [(ax, {"fontsize": 8})] if freq else []))
    if len(freq) > 1:
        fig, ax = plt.subplots(figsize=(6, 4.5))
        key = "setpoint_target" if "setpoint_target" in runs[0] else None
        targets = sorted({r.get(key) for r in runs}) if key else [None]
        for s, c in zip(targets, curve_colors(len(targets))):
            rr = sorted([r for r in runs if key is None or r.get(key) == s], key=lambda r: r["f0"])
            ax.plot([r["f0"] / 1e3 for r in rr], [r["dissipated_energy"] / eV for r in rr], "o-", color=c,
                    label=f"setpoint = {s:g}" if s is not None else None)
        ax.set(xlabel=header("f0", "kHz"), ylabel=header("dissipated_energy", "eV") + "  (E_ts per cycle)",
               title=f"{result.model}: dissipation vs frequency")
        ax.grid(alpha=0.3)
        paths.append(_save(fig, outdir / "dissipation_vs_frequency.png", [(ax, {"fontsize": 8})] if key else []))
    curves = getattr(result, "curves", None) or []
    if curves:
        fig, ax = plt.subplots(figsize=(6.5, 4.5))
        tips = [np.asarray(c["tip"]) * 1e9 for c in curves]
        forces = [np.asarray(c["force"]) * 1e9 for c in curves]
        legends = _curve_family(result, ax, curves, tips, forces)
        lim = interaction_xlim(tips, forces)
        if lim is not None:
            ax.set_xlim(*lim)
        ax.set(xlabel=header("tip", "nm"), ylabel=header("force", "nN"),
               title=f"{result.model}: force-distance curves ({len(curves)})")
        ax.grid(alpha=0.3)
        paths.append(_save(fig, outdir / "force_distance_curves.png", legends))
    return paths


LINE_STYLES = ("-", "--", ":", "-.")


def _curve_family(result, ax, curves, xs, ys):
    """Draw a sweep's curves (``xs``, ``ys``: one array each) so that each can be told apart: one colour
    per value of the vary name with the most values (a legend up to MAX_LEGEND values, else a colour
    bar), a line style per value of a second one (up to four values; a legend). Returns the legends to
    place [(axes, keywords)]."""
    plt = _plt()
    names = [k for k in (curves[0].get("given") or {})]
    values = {k: sorted({c["given"][k] for c in curves}) for k in names}
    varying = sorted([k for k in names if len(values[k]) > 1], key=lambda k: -len(values[k]))
    unit = {k: result.column_unit(k) or "" for k in names}

    def show(k, v):
        return f"{k} = {human(v, unit[k])}" if isinstance(v, (int, float)) else f"{k} = {v}"
    if not varying:
        for x, y in zip(xs, ys):
            ax.plot(x, y, lw=1.0, color=curve_colors(1)[0])
        return []
    first = varying[0]
    styled = varying[1] if len(varying) > 1 and len(values[varying[1]]) <= len(LINE_STYLES) else None
    numeric = all(isinstance(v, (int, float)) for v in values[first])
    bar = numeric and len(values[first]) > MAX_LEGEND
    colors = dict(zip(values[first], curve_colors(len(values[first]))))
    if bar:
        from matplotlib.colors import Normalize
        lo, hi = float(min(values[first])), float(max(values[first]))
        norm = Normalize(lo, hi if hi > lo else lo + 1.0)
        cmap = plt.get_cmap(CURVE_COLORS[0])
        a, b = CURVE_COLORS[1:]
        colors = {v: cmap(a + (b - a) * norm(float(v))) for v in values[first]}
    for c, x, y in zip(curves, xs, ys):
        ls = LINE_STYLES[values[styled].index(c["given"][styled])] if styled else "-"
        ax.plot(x, y, lw=1.0, color=colors[c["given"][first]], ls=ls)
    legends = []
    if bar:
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import ListedColormap
        fu, uu = _scaled(values[first], unit[first]) if unit[first] not in ("", "1") else (1.0, "")
        cm = ListedColormap([plt.get_cmap(CURVE_COLORS[0])(q) for q in np.linspace(*CURVE_COLORS[1:], 256)])
        sm = ScalarMappable(norm=Normalize(lo / fu, (hi if hi > lo else lo + 1.0) / fu), cmap=cm)
        ax.figure.colorbar(sm, ax=ax, label=header(first, uu) if uu else first)
    else:
        for v in values[first]:
            ax.plot([], [], color=colors[v], label=show(first, v))
    if styled:
        for v, ls in zip(values[styled], LINE_STYLES):
            ax.plot([], [], color="0.3", ls=ls, label=show(styled, v))
    if not bar or styled:
        legends.append((ax, {"fontsize": 7}))
    return legends


PLOTTERS.update({"tapping": plot_tapping, "prescribed": plot_prescribed, "sweep": plot_sweep})


def plot_ramp(result, outdir: Path):
    """A force ramp: force against the base position (approach blue, dwell grey, retract red; snap-in and
    pull-off marked), against time, and against the indentation."""
    plt = _plt()
    ts = result.timeseries
    if not ts:
        return []
    s = result.summary
    if s.get("indenter"):
        return plot_indentation(result, outdir)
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
    ax2.plot(ts["t"] / ft, ts["force"] / ff, color="k", lw=1)
    ax2.set(xlabel=header("t", ut), ylabel=header("force", uf),
            title=f"max {human(s.get('max_force', float('nan')), 'N')}, "
                  f"adhesion {human(s.get('adhesion_force', float('nan')), 'N')}")
    ax3.set(xlabel=header("indentation", ui), ylabel=header("force", uf), title="force against indentation")
    for a in (ax, ax2, ax3):
        a.grid(alpha=0.3)
    return [_save(fig, outdir / "ramp.png", [(ax, {"fontsize": 8})])]


def plot_indentation(result, outdir: Path):
    """An indentation ramp over a material (docs/physics.md §14): force against indentation per leg (approach
    blue, dwell grey, retract red, in contact), with the Hertz curve of the fitted modulus up to hertz_depth;
    and force against time, the dwell's relaxation marked."""
    plt = _plt()
    ts, s = result.timeseries, result.summary
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    on = ts["contact"] > 0
    ff, uf = _scaled(ts["force"], "N")
    fi, ui = _scaled(np.where(on, ts["indentation"], 0.0), "m")
    ft, ut = _scaled(ts["t"], "s")
    colors = {0.0: ("tab:blue", "approach"), 1.0: ("0.5", "dwell"), 2.0: ("tab:red", "retract")}
    for code, (color, label) in colors.items():
        m = on & (ts["leg"] == code)
        if m.any():
            ax.plot(ts["indentation"][m] / fi, ts["force"][m] / ff, color=color, lw=1.4, label=label)
    ind = s["indenter"]
    E, depth = s.get("hertz_modulus"), s.get("hertz_depth")
    if E and depth:
        d = np.linspace(0.0, depth, 200)
        ax.plot(d / fi, ind["C"] * E * d ** ind["exponent"] / ff, color="k", ls="--", lw=1,
                label=f"Hertz fit, E_Hertz = {human(E, 'Pa')} (to {human(depth, 'm')})")
    shape = (f"sphere R = {human(ind['R'], 'm')}" if ind["shape"] == "sphere"
             else f"cone {ind['half_angle_deg']:.4g} deg")
    ax.set(xlabel=header("indentation", ui), ylabel=header("force", uf),
           title=f"{result.model}: {shape}, hysteresis {human(s.get('hysteresis_energy', float('nan')), 'J')}")
    ax.set_xlim(left=0.0)
    ax2.plot(ts["t"] / ft, ts["force"] / ff, color="k", lw=1)
    for code, (color, label) in colors.items():
        m = ts["leg"] == code
        if m.any():
            ax2.axvspan(ts["t"][m][0] / ft, ts["t"][m][-1] / ft, color=color, alpha=0.08, lw=0)
    title = f"max {human(s.get('max_force', float('nan')), 'N')}"
    if s.get("dwell_force_start") is not None:
        title += (f"; dwell {human(s['dwell_force_start'], 'N')} -> {human(s['dwell_force_end'], 'N')}")
    ax2.set(xlabel=header("t", ut), ylabel=header("force", uf), title=title)
    for a in (ax, ax2):
        a.grid(alpha=0.3)
    return [_save(fig, outdir / "ramp.png", [(ax, {"fontsize": 8})])]


def _plot_ramp_sweep(result, outdir: Path, runs):
    """A sweep of force ramps: hysteresis energy and adhesion force against the first vary name (log axis
    for a velocity), one legend for both axes, and every ramp's force against the base."""
    plt = _plt()
    key = next(iter(result.summary.get("vary") or {}), None)
    ok = [r for r in runs if not r.get("failed")]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    legends = []
    if key is not None and ok:
        rr = sorted(ok, key=lambda r: r[key])
        x = np.array([r[key] for r in rr], dtype=float)
        unit = result.column_unit(key) or ""
        fx, ux = _scaled(x, unit) if unit not in ("", "1") else (1.0, "")
        E = np.array([r.get("hysteresis_energy", np.nan) for r in rr], dtype=float)
        # the right axis: the adhesion force, or over a material the Hertz modulus (docs/physics.md §14)
        right, runit = ("hertz_modulus", "Pa") if any(r.get("hertz_modulus") is not None for r in rr) \
            else ("adhesion_force", "N")
        A = np.array([np.nan if r.get(right) is None else r[right] for r in rr], dtype=float)
        fE, uE = _scaled(E, "J")
        fA, uA = _scaled(A, runit)
        ax.plot(x / fx, E / fE, "o-", color="tab:blue", label=f"hysteresis_energy (left, {uE})")
        ax.set(xlabel=header(key, ux), ylabel=header("hysteresis_energy", uE), title=f"{result.model}: ramps")
        ax.tick_params(axis="y", colors="tab:blue")
        axb = ax.twinx()
        axb.plot(x / fx, A / fA, "s--", color="tab:red", label=right)
        axb.set_ylabel(header(right, uA), color="tab:red")
        axb.tick_params(axis="y", colors="tab:red")
        axb.ticklabel_format(axis="y", useOffset=False)
        if np.isfinite(A).any():
            axb.set_ylim(0.0, 1.2 * float(np.nanmax(A / fA)) or 1.0)
        if key.split(".")[-1] == "velocity" and np.all(x > 0):
            ax.set_xscale("log")
        ax.plot([], [], "s--", color="tab:red", label=f"{right} (right, {uA})")
        ax.grid(alpha=0.3)
        legends.append((ax, {"fontsize": 8}))
    curves = getattr(result, "curves", None) or []
    if curves and all("indentation" in c for c in curves):      # over a material: force against indentation
        legends += _curve_family(result, ax2, curves, [np.asarray(c["indentation"], dtype=float) * 1e6
                                                       for c in curves],
                                 [np.asarray(c["force"]) * 1e9 for c in curves])
        ax2.set(xlabel=header("indentation", "µm"), ylabel=header("force", "nN"), title="force against indentation")
    elif curves:
        legends += _curve_family(result, ax2, curves, [np.asarray(c["base"]) * 1e9 for c in curves],
                                 [np.asarray(c["force"]) * 1e9 for c in curves])
    if not (curves and all("indentation" in c for c in curves)):
        ax2.set(xlabel=header("base", "nm"), ylabel=header("force", "nN"), title="force against base")
    ax2.grid(alpha=0.3)
    return [_save(fig, outdir / "ramp_sweep.png", legends)]


PLOTTERS["ramp"] = plot_ramp


def plot_approach(result, outdir: Path):
    """Approach and retract curves: A_1, phi_1 and E_ts against z_c, approach blue (solid, filled dots)
    and retract red (dashed, open circles) so that a retract on top of the approach leaves it visible, the
    jumps between branches marked."""
    plt = _plt()
    t = result.extra_csv.get("approach.csv") or {}
    if not t or not len(t.get("z_c", [])):
        return []
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    fz, uz = _scaled(t["z_c"], "m")
    fa, ua = _scaled(t["amplitude"], "m")
    eV = ELECTRONVOLT
    styles = ((0.0, "approach", dict(color="tab:blue", ls="-", marker="o", ms=4, lw=1.6)),
              (1.0, "retract", dict(color="tab:red", ls="--", marker="o", ms=6, mfc="none", lw=1.0)))
    for code, label, style in styles:
        m = t["direction"] == code
        if not m.any():
            continue
        for ax, col, f in zip(axes, ("amplitude", "phase_deg", "dissipated_energy"), (fa, 1.0, eV)):
            ax.plot(t["z_c"][m] / fz, t[col][m] / f, label=label, **style)
    for j in result.summary.get("jumps") or []:
        color = "tab:blue" if j["direction"] == "approach" else "tab:red"
        for ax in axes:
            ax.axvline(0.5 * (j["z_c_before"] + j["z_c_after"]) / fz, color=color, ls=":", lw=1)
    axes[0].set(xlabel=header("z_c", uz), ylabel=header("amplitude", ua), title=f"{result.model}: A1 (dotted: jumps)")
    axes[1].set(xlabel=header("z_c", uz), ylabel=header("phase_deg", "deg"), title="phase (> 90 deg: attractive)")
    axes[1].axhline(90.0, color="0.6", lw=0.8)
    axes[2].set(xlabel=header("z_c", uz), ylabel=header("dissipated_energy", "eV"), title="E_ts per cycle")
    for ax in axes:
        ax.grid(alpha=0.3)
    return [_save(fig, outdir / "approach.png", [(ax, {"fontsize": 8}) for ax in axes])]


PLOTTERS["approach"] = plot_approach
