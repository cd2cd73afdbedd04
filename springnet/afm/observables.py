"""Tapping observables (docs/physics.md §8) from quadratures over whole drive periods and from samples."""
from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from .scene import OBSERVABLES, QUADRATURES

QI = {name: i for i, name in enumerate(QUADRATURES)}
OI = {name: i for i, name in enumerate(OBSERVABLES)}


def window_observables(dq, N, cantilever, tip_only=False, prescribed=False):
    """Observables of one window of N periods from the change ``dq`` of the quadratures."""
    T = 1.0 / cantilever.f0
    w = 2 * math.pi * cantilever.f0
    I, K = dq[QI["I"]], dq[QI["K"]]
    A1 = w / (math.pi * N) * math.hypot(I, K)
    phi = math.degrees(math.atan2(K, I))
    out = {
        "dissipated_energy": dq[QI["E_ts"]] / N,
        "dashpot_dissipation": dq[QI["E_dash"]] / N,
        "vdw_work": dq[QI["W_vdw"]] / N,
        "virial": dq[QI["virial"]] / (N * T),
        "contact_fraction": dq[QI["contact_time"]] / (N * T),
    }
    if not prescribed:
        A01, k1, Q1 = cantilever.free_amplitude, cantilever.k, cantilever.Q[0]
        out.update({
            "amplitude": A1,
            "phase_deg": phi,
            "setpoint": A1 / A01,
            "cleveland_dissipation": math.pi * k1 * A1 / Q1 * (A01 * math.sin(math.radians(phi)) - A1),
            "virial_estimate": -(k1 * A1 * A01 / (2 * Q1)) * math.cos(math.radians(phi)),
            "mode1_tip_work": dq[QI["W_ts_mode1"]] / N,
            "mode1_drive_work": dq[QI["W_drive1"]] / N,
            "mode1_damping_loss": dq[QI["W_damp1"]] / N,
        })
        out["cleveland_minus_mode1_work"] = out["cleveland_dissipation"] - out["mode1_tip_work"]
    out["energy_balance_residual"] = out["dissipated_energy"] - out["dashpot_dissipation"] - out["vdw_work"]
    return out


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

        def neg(s):
            return -machine.observe(name, s, dense(s).reshape(-1))[OI[which]]
        res = optimize.minimize_scalar(neg, bounds=(a, b), method="bounded",
                                       options={"xatol": 1e-12 * (b - a) + 1e-18})
        if -res.fun > best:
            best, best_t = float(-res.fun), float(res.x)
        for edge in (a, b):   # maxima can sit on a phase boundary (force jumps)
            v = -neg(edge)
            if v > best:
                best, best_t = float(v), edge
    return best, best_t
