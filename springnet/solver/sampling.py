"""Samples of a phase machine's run on the Python path (solver/scipy_path.py, the prescribed runs): the
observables at given times from the dense outputs of a run's record, a maximum refined on them, and the
extra samples at the events and near the surface in the compiled kernels' layout.

The record is a list of (t0, t1, phase name, dense output) with t in s; the observables are
solver.tables.OBSERVABLES (SI: N, m, m/s), the modes' deflections and velocities in m and m/s. They live
at the solver's floor so that the solver needs nothing of ``springnet.afm`` (afm.observables imports them
from here).
"""
from __future__ import annotations

import numpy as np

from .tables import OBSERVABLES

OI = {name: i for i, name in enumerate(OBSERVABLES)}
NEAR, EVENT_END, EVENT_START = 0, 1, 2    # the kinds of extra samples (the kernels record the same codes)


def sample(machine, record, times):
    """Y and observables at ``times`` from the dense outputs in ``record``; also phase per time."""
    times = np.asarray(times, dtype=float)
    nobs = len(OBSERVABLES)
    obs = np.full((nobs, times.size), np.nan)
    contact = np.zeros(times.size, dtype=bool)
    modes = np.zeros((2 * machine.n, times.size))
    nodes = None
    node_names = []
    for t0, t1, name, dense in record:
        sel = (times >= t0) & (times <= t1) & np.isnan(obs[0])
        if not sel.any():
            continue
        ph = machine.phase(name)
        if ph.node_names and nodes is None:
            node_names = ph.node_names
            nodes = np.zeros((len(node_names), times.size))
        idx = np.nonzero(sel)[0]
        Ys = dense(times[idx])
        Ys = Ys.reshape(-1, idx.size)
        for j, i in enumerate(idx):
            Y = Ys[:, j]
            obs[:, i] = machine.observe(name, times[i], Y)
            if ph.node_names:
                nodes[:, i] = machine.positions(name, times[i], Y)
            modes[:, i] = Y[:2 * machine.n]
        contact[idx] = ph.in_contact
    return obs, contact, modes, node_names, nodes


def maximum_between(f, a, b):
    """(max, argmax) of ``f`` on [a, b], a stretch of a dense output: Brent's bounded search (to 1e-12 of the
    stretch) and both ends (a maximum may sit on a phase boundary, where a force jumps). The one refinement
    of a maximum on the Python paths (scipy_path, prescribed runs, force ramps); the compiled kernels
    golden-section each step to 1e-13 of its time, and the dynamic experiment's loss tangent, whose exact
    slope it has, is refined to the root of that slope."""
    from scipy import optimize      # (imported on use: it is the slowest import of a run's start)
    res = optimize.minimize_scalar(lambda s: -f(s), bounds=(a, b), method="bounded",
                                   options={"xatol": 1e-12 * (b - a) + 1e-300})
    best, where = float(-res.fun), float(res.x)
    for edge in (a, b):
        v = f(edge)
        if v > best:
            best, where = float(v), edge
    return best, where


def refined_max(machine, record, times, values, which):
    """Maximum of an observable: best sample refined on the dense output of its segment."""
    if values.size == 0 or not np.isfinite(values).any():
        return float("nan"), float("nan")
    i = int(np.nanargmax(values))
    best_t, best = float(times[i]), float(values[i])
    dt = times[1] - times[0] if times.size > 1 else 0.0
    for t0, t1, name, dense in record:
        if not (t0 <= best_t <= t1):
            continue
        a, b = max(t0, best_t - dt), min(t1, best_t + dt)
        if b <= a:
            continue
        v, t = maximum_between(lambda s: machine.observe(name, s, dense(s).reshape(-1))[OI[which]], a, b)
        if v > best:
            best, best_t = v, t
    return best, best_t


def extra_samples(machine, record, t_from, spacing, gap):
    """What the compiled kernels record as extra samples (their layout), from the scipy path's record
    of dense outputs (t0, t1, phase, OdeSolution): at every phase change from ``t_from`` on one sample
    in the phase that ends and one in the phase that starts, and near the surface (in contact, or the
    gap below ``gap`` at either end of a step) at most ``spacing`` apart, at least 2 per step."""
    ts, obs, modes, nodes, kind, contact = [], [], [], [], [], []
    n2 = 2 * machine.n

    def add(name, s, Y, k):
        ph = machine.phase(name)
        ts.append(s)
        obs.append(machine.observe(name, s, Y))
        modes.append(np.asarray(Y[:n2], dtype=float))
        nodes.append(machine.positions(name, s, Y) if ph.node_names else None)
        kind.append(k)
        contact.append(ph.in_contact)

    for j, (t0, t1, name, dense) in enumerate(record):
        if dense is None or t1 < t_from:
            continue
        ph = machine.phase(name)
        if j > 0 and t0 >= t_from and record[j - 1][3] is not None:
            add(record[j - 1][2], t0, np.asarray(record[j - 1][3](t0)).reshape(-1), EVENT_END)
            add(name, t0, np.asarray(dense(t0)).reshape(-1), EVENT_START)
        steps = np.asarray(getattr(dense, "ts", [t0, t1]), dtype=float)
        for a, b in zip(steps[:-1], steps[1:]):
            if b <= t_from:
                continue
            near = ph.in_contact
            if not near:
                ga = machine.observe(name, a, np.asarray(dense(a)).reshape(-1))[OI["gap"]]
                gb = machine.observe(name, b, np.asarray(dense(b)).reshape(-1))[OI["gap"]]
                near = min(ga, gb) < gap
            if not near:
                continue
            a0 = max(a, t_from)
            m = max(int((b - a0) / spacing) + 1, 2)
            last = m - 1 if (b >= t1 and j + 1 < len(record)) else m
            for q in range(1, last + 1):
                s = a0 + (b - a0) * q / m
                add(name, s, np.asarray(dense(s)).reshape(-1), NEAR)
    k = len(ts)
    nn = len(nodes[0]) if k and nodes[0] is not None else 0
    return {"t": np.array(ts, dtype=float), "obs": np.array(obs, dtype=float).T.reshape(len(OBSERVABLES), k),
            "modes": np.array(modes, dtype=float).T.reshape(n2, k),
            "nodes": np.array(nodes, dtype=float).T.reshape(nn, k) if nn else None,
            "kind": np.array(kind, dtype=np.int64), "contact": np.array(contact, dtype=bool), "lost": 0}
