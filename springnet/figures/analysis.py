"""Numbers read off computed curves: force-distance branches and minima, inflection points on a log-time
axis, grids of a dissipation sweep, slopes and maxima, symmetry of a force about the turning point.
Everything here works on the in-memory results of springnet.figures.jobs (SI units)."""
from __future__ import annotations

import math

import numpy as np

EV = 1.602176634e-19         # J per eV


def events(period) -> dict:
    """Contact and release instants of a resolved period: index pairs (end of one phase, start of the
    next) at one time, with the tip position and the force on either side."""
    ev = np.asarray(period["event"])
    c = np.asarray(period["contact"]) > 0.5
    out = {"contact": [], "release": []}
    for i in np.nonzero(ev == 1)[0]:
        j = i + 1
        if j >= ev.size or ev[j] != 2:
            continue
        kind = "contact" if (c[j] and not c[i]) else "release" if (c[i] and not c[j]) else None
        if kind:
            out[kind].append({"t": float(period["t"][i]), "tip": float(period["tip"][i]),
                              "surface": float(period["surface"][i]), "force_before": float(period["force"][i]),
                              "force_after": float(period["force"][j]), "gap": float(period["gap"][i]),
                              "tip_velocity": float(period["tip_velocity"][i]), "i": int(i)})
    return out


def fd_minima(period) -> dict:
    """The two force minima of a force-distance curve (the tip meets the sample at one height and
    leaves it at another): the tip positions and forces at the contact and the release of the period."""
    ev = events(period)
    if not ev["contact"] or not ev["release"]:
        return {"separation": float("nan"), "contact_tip": float("nan"), "release_tip": float("nan"),
                "min_force": float(np.min(period["force"])) if len(period["force"]) else float("nan")}
    c, r = ev["contact"][0], ev["release"][-1]
    return {"contact_tip": c["tip"], "release_tip": r["tip"], "separation": c["tip"] - r["tip"],
            "contact_force": min(c["force_before"], c["force_after"]),
            "release_force": min(r["force_before"], r["force_after"]),
            "min_force": float(np.min(period["force"]))}


def largest_jump(period) -> float:
    """The largest force jump at a contact or release event of the period (N)."""
    ev = events(period)
    jumps = [abs(e["force_after"] - e["force_before"]) for k in ("contact", "release") for e in ev[k]]
    return max(jumps) if jumps else 0.0


def loop_energy(period) -> float:
    """-closed integral of F dz_tip over the resolved period (J): the area of the force-distance loop."""
    z = np.asarray(period["tip"])
    f = np.asarray(period["force"])
    return float(-np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(z)))


def log_inflections(t, y, t0=0.0):
    """Inflection points of y against log(t - t0): the local extrema of dy/dln(t - t0) that stand out
    (above 5% of the largest), with their times. Returns [(time, |slope|), ...] in time order."""
    t = np.asarray(t, dtype=float) - t0
    y = np.asarray(y, dtype=float)
    m = t > 0
    lt, yy = np.log(t[m]), y[m]
    if lt.size < 5:
        return []
    grid = np.linspace(lt[0], lt[-1], 600)
    yi = np.interp(grid, lt, yy)
    slope = np.abs(np.gradient(yi, grid))
    k = max(3, grid.size // 60)
    smooth = np.convolve(slope, np.ones(k) / k, mode="same")
    top = float(np.max(smooth)) if smooth.size else 0.0
    peaks = []
    for i in range(1, smooth.size - 1):
        if smooth[i] >= smooth[i - 1] and smooth[i] > smooth[i + 1] and smooth[i] > 0.05 * top:
            peaks.append((float(math.exp(grid[i])), float(smooth[i])))
    # two peaks closer than a factor 1.5 in time are one
    merged = []
    for p in peaks:
        if merged and p[0] / merged[-1][0] < 1.5:
            if p[1] > merged[-1][1]:
                merged[-1] = p
        else:
            merged.append(p)
    return merged


def grid_of(jobs, results, key="dissipated_energy", setpoints=None):
    """A dissipation sweep as arrays: frequencies (one chain job each, in increasing order), setpoint
    targets (``setpoints``, default the first job's: a chain may hold more, which are left out), ``key``
    per point (NaN where a point failed or is missing) and the setpoints reached."""
    jobs = sorted(jobs, key=lambda j: dict(j.given)["f0"])
    f0 = [dict(j.given)["f0"] for j in jobs]
    sps = np.asarray(sorted(setpoints if setpoints is not None else jobs[0].setpoints), dtype=float)
    E = np.full((len(jobs), len(sps)), np.nan)
    A = np.full_like(E, np.nan)
    for i, j in enumerate(jobs):
        for row in results[j].get("rows", []):
            if row.get("failed"):
                continue
            k = int(np.argmin(np.abs(sps - row["setpoint_target"])))
            if abs(sps[k] - row["setpoint_target"]) > 1e-9:
                continue
            E[i, k] = row.get(key, np.nan)
            A[i, k] = row.get("setpoint", np.nan)
    return {"f0": np.asarray(f0), "setpoint": sps, "E": E, "A": A}


def slope(sp, E):
    """dE/d(setpoint) by central differences (one-sided at the ends)."""
    return np.gradient(E, sp)


def argmax_setpoint(sp, E):
    """The setpoint of the maximum of E(setpoint): the zero crossing (falling) of the slope, linearly
    interpolated; None when the slope does not cross zero inside the grid (the maximum on an edge)."""
    s = slope(np.asarray(sp), np.asarray(E))
    for i in range(len(s) - 1):
        if s[i] > 0 >= s[i + 1]:
            return float(sp[i] + (sp[i + 1] - sp[i]) * s[i] / (s[i] - s[i + 1]))
    return None


def setpoint_maxima(g):
    """Per frequency of a dissipation grid (grid_of): the setpoint of its maximum (argmax_setpoint), or None."""
    return [argmax_setpoint(g["setpoint"], g["E"][i]) for i in range(len(g["f0"]))]


def maxima_text(g) -> str:
    """'25 kHz: 0.412, 175 kHz: edge': the setpoint maxima of a grid, per frequency."""
    return ", ".join(f"{f / 1e3:g} kHz: " + ("edge" if p is None else f"{p:.3f}") for f, p in zip(g["f0"], setpoint_maxima(g)))


def maxima_shift_left(g) -> bool:
    """Whether every frequency has a maximum inside the setpoint range, each at a lower setpoint than the last."""
    p = setpoint_maxima(g)
    return all(x is not None for x in p) and all(b < a for a, b in zip(p, p[1:]))


def symmetry(t, f, t_star, half):
    """How symmetric (S) and antisymmetric (A) f is about t_star over |t - t_star| < half: S = |f(+) - f(-)| /
    (|f(+)| + |f(-)|), A = |f(+) + f(-)| / (|f(+)| + |f(-)|), in the RMS over the window (0: perfectly)."""
    tau = np.linspace(0.0, half, 400)[1:]
    fp = np.interp(t_star + tau, t, f)
    fm = np.interp(t_star - tau, t, f)
    norm = np.sqrt(np.mean(fp ** 2)) + np.sqrt(np.mean(fm ** 2))
    if norm == 0:
        return float("nan"), float("nan")
    return float(np.sqrt(np.mean((fp - fm) ** 2)) / norm), float(np.sqrt(np.mean((fp + fm) ** 2)) / norm)


def unique_time(period):
    """The period's (t, index) with the second sample of every event pair dropped (for interpolation)."""
    ev = np.asarray(period["event"])
    keep = ev != 2
    return np.asarray(period["t"])[keep], keep
