"""Tapping observables (docs/physics.md §8) from quadratures over whole drive periods and from samples."""
from __future__ import annotations

import math

import numpy as np

from ..solver.sampling import (EVENT_END, EVENT_START, NEAR, OI, extra_samples, maximum_between,  # noqa: F401
                                refined_max, sample)
from ..solver.tables import OBSERVABLES, QUADRATURES, QUADRATURES_2

QI = {name: i for i, name in enumerate(QUADRATURES + QUADRATURES_2)}


def resolved_phase(phi, amplitude, resolution):
    """A phase lag in degrees, or None when its amplitude is not above the integration's ``resolution`` (the
    absolute tolerance of the mode deflections, TipRun.resolution): the integrator controls z_i no finer, so
    the direction of so small a projection (I, K) is noise and its phase no number (docs/physics.md §8)."""
    return phi if amplitude > resolution else None


def regime(obs, k1, mean_z1=None) -> str:
    """The branch of a tapping orbit (docs/physics.md §8): ``repulsive`` when the oscillating virial
    <F_ts (z_1 - <z_1>)> = V_ts - k_1 <z_1>^2 is negative (over whole periods of an orbit <F_ts> = k_1 <z_1>)
    — the force pushes the tip up where mode 1 is low: the sample's repulsion dominates its dynamics —, else
    ``attractive`` (the attraction dominates, or nothing acts). Without the mean deflection ``mean_z1`` (a
    window without samples: a run stopped by its wall-time budget) the virial itself. At resonance this is
    phi_1 < 90 deg (in steady state the oscillating virial is -(k_1 A_1 A_01 / 2 Q_1) cos phi_1 up to the
    harmonics of z_1); unlike the phase it does not depend on the drive frequency. The one rule of
    summary.json's ``regime``, approach.csv's ``repulsive`` and the approach's jump rule."""
    V = obs["virial"] - (k1 * mean_z1 * mean_z1 if mean_z1 is not None else 0.0)
    return "repulsive" if V < 0.0 else "attractive"


def window_observables(dq, N, cantilever, prescribed=False, mode2_periods=None, resolution=0.0):
    """Observables of one window of N periods from the change ``dq`` of the quadratures; with a bimodal
    drive (``dq`` holding scene.QUADRATURES_2 too) mode 2's, its window holding ``mode2_periods`` periods
    of its drive (docs/physics.md §10). A phase whose amplitude is not above ``resolution`` (m) is None
    (resolved_phase); the estimates from observables use the computed angle all the same (their size is
    bounded by the amplitude)."""
    T = 1.0 / cantilever.f_drive            # the drive's (docs/physics.md §10)
    w = cantilever.omega_drive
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
            "phase_deg": resolved_phase(phi, A1, resolution),
            "setpoint": A1 / A01,
            # §10: E_obs = pi A (F sin phi - m w_1 w_d A / Q), V_obs = -(A/2)(F cos phi - (k - m w_d^2) A),
            # m = k/w_1^2; at resonance the §8 forms
            "cleveland_dissipation": math.pi * A1 * (cantilever.drive_force * math.sin(math.radians(phi))
                                                     - k1 * (w / cantilever.omega) * A1 / Q1),
            "virial_estimate": -(A1 / 2) * (cantilever.drive_force * math.cos(math.radians(phi))
                                            - k1 * (1 - (w / cantilever.omega) ** 2) * A1),
            "mode1_tip_work": dq[QI["W_ts_mode1"]] / N,
            "mode1_drive_work": dq[QI["W_drive1"]] / N,
            "mode1_damping_loss": dq[QI["W_damp1"]] / N,
        })
        out["cleveland_minus_mode1_work"] = out["cleveland_dissipation"] - out["mode1_tip_work"]
        if len(dq) > len(QUADRATURES):
            out.update(_mode2(dq, N, cantilever, mode2_periods, resolution))
    out["energy_balance_residual"] = out["dissipated_energy"] - out["dashpot_dissipation"] - out["vdw_work"]
    return out


def _mode2(dq, N, cant, N2, resolution=0.0):
    """Mode 2's observables of a bimodal window (docs/physics.md §10): A_2, phi_2 by projection on its own
    drive over the N2 periods of that drive in the window; the §10 estimates E_obs,2 and V_obs,2 (at
    resonance, m_2 w_2 w_d2 = k_2); the tip's, the drive's and the damping's work on mode 2 per mode-1 period."""
    T = 1.0 / cant.f_drive
    w2 = cant.omega_drive_2
    N2 = N * w2 / cant.omega_drive if N2 is None else N2
    I2, K2 = dq[QI["I2"]], dq[QI["K2"]]
    A2 = w2 / (math.pi * N2) * math.hypot(I2, K2)
    phi2 = math.degrees(math.atan2(K2, I2))
    k2, Q2, F2 = cant.k * cant.ratios[1] ** 2, cant.Q[1], cant.drive_force_2
    out = {"amplitude_2": A2, "phase_2_deg": resolved_phase(phi2, A2, resolution),
           "setpoint_2": A2 / cant.free_amplitude_2 if cant.free_amplitude_2 else None,
           "virial_2": dq[QI["virial2"]] / (N * T),
           "cleveland_dissipation_2": math.pi * A2 * (F2 * math.sin(math.radians(phi2)) - k2 * A2 / Q2),
           "virial_estimate_2": -(A2 / 2) * F2 * math.cos(math.radians(phi2)),
           "mode2_tip_work": dq[QI["W_ts_mode2"]] / N,
           "mode2_drive_work": dq[QI["W_drive2"]] / N,
           "mode2_damping_loss": dq[QI["W_damp2"]] / N}
    return out


# ---------------------------------------------------------------------------- the resolved period
DENSE_PER_PERIOD = 8000      # extra samples near the surface: at most T/8000 apart
NEAR_GAP = 0.05              # "near the surface": in contact, or the gap below 5% of the amplitude


def resolved_period(machine, samples, times, t_from, probe=None):
    """The samples from ``t_from`` on (the regular grid) with the extra ones (events, near the surface)
    merged in time order: columns t, tip, surface, force, reaction, gap, contact, tip_velocity, F_vdw,
    indentation, z_i,
    x_<node> and ``event`` (0: a sample; 1: at a contact or release, in the phase that ends; 2: the same
    instant in the phase that starts, so a force jump is two rows at one time). Returns (columns, lost):
    ``lost`` counts extra samples beyond the kernel's buffer (0 normally)."""
    ex = samples["extra"]
    times = np.asarray(times, dtype=float)
    sel = times >= t_from if times.size else np.zeros(0, dtype=bool)
    parts_t = [times[sel], ex["t"]]
    order = np.concatenate([np.zeros(int(sel.sum())), np.where(ex["kind"] == 0, 0, ex["kind"])])
    t = np.concatenate(parts_t)
    idx = np.lexsort((order, t))
    obs = np.concatenate([samples["obs"][:, sel] if times.size else np.zeros((len(OBSERVABLES), 0)), ex["obs"]], axis=1)
    contact = np.concatenate([samples["contact"][sel] if times.size else np.zeros(0, dtype=bool), ex["contact"]])
    out = {"t": t[idx], "tip": obs[OI["tip"]][idx], "surface": obs[OI["surface"]][idx],
           "force": obs[OI["F_ts"]][idx], "reaction": obs[OI["R_c"]][idx], "gap": obs[OI["gap"]][idx],
           "contact": contact[idx].astype(float), "tip_velocity": obs[OI["tip_velocity"]][idx],
           "F_vdw": obs[OI["F_vdw"]][idx], "indentation": obs[OI["indentation"]][idx],
           "event": np.concatenate([np.zeros(int(sel.sum())), ex["kind"]])[idx].astype(float)}
    n = machine.n
    if n:
        modes = np.concatenate([samples["modes"][:, sel] if times.size else np.zeros((2 * n, 0)), ex["modes"]], axis=1)
        for i in range(n):
            out[f"z{i + 1}"] = modes[i][idx]
    names = samples.get("node_names") or []
    if names and samples.get("nodes") is not None and ex["nodes"] is not None:
        nodes = np.concatenate([samples["nodes"][:, sel], ex["nodes"]], axis=1)
        for j, nd in enumerate(names):
            if nd != probe:
                out[f"x_{nd}"] = nodes[j][idx]
    return out, int(ex.get("lost", 0))
