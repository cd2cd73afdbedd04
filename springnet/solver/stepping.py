"""What every compiled integrator does around its steps: phase starts, events, samples, peaks.

A run integrates one phase at a time (free flight, contact, ...). At a phase start the sample's exit
function is tested for a start on the phase's own boundary (grazing: the phase ends at once, counted
against the chatter limit); after an accepted step with dense output a sign change of the exit function
is located by the Illinois method, the requested samples up to the cut are recorded, the running maxima
of the peak observables are tracked (with the step's start state, for refinement) and extra samples near
the surface are taken; at an event the sample switches phase. DOP853, ExpDOP853 and Radau IIA all call
these functions; only the step and its dense output (``interp_``: the method's interpolant, bound by
``solver.kernel_api.specialize``) differ.

The functions that read the dense output are plain functions here (``after_step``, ``golden``), compiled
per method as ``<name>__<method>``; the others are compiled once.
"""
from __future__ import annotations

import numpy as np

from .kernel_api import (L_NMODE2, L_NNODES, event_, exitdir_, incontact_, kind_, njit, obs_, pos_, rhs_, size_,
                         startband_, switch_, unbound)

interp_ = unbound          # the method's interpolant, bound by for_method

EPS = 2.220446049250313e-16
TRACKED = np.array([0, 1, 6], dtype=np.int64)   # F_ts, R_c, indentation (solver.compiled.TRACKED)
NTRACK = 3


@njit
def exitf(L, ph, t, Y, P, ZG):
    """The phase's exit function, falling through zero where the phase ends."""
    return exitdir_(L, ph) * event_(L, ph, t, Y, P, ZG)


@njit
def record(L, ph, s, Ys, P, ZG, samp_obs, samp_Y, samp_pos, samp_ph, k, o, pp):
    """Sample k at time s (observables, mode states, node positions, phase); o, pp: scratch (8, nnodes)."""
    obs_(L, ph, s, Ys, P, ZG, o)
    for i in range(8):
        samp_obs[i, k] = o[i]
    for i in range(L[L_NMODE2]):
        samp_Y[i, k] = Ys[i]
    nn = L[L_NNODES]
    if nn > 0:
        pos_(L, ph, s, Ys, P, ZG, pp)
        for i in range(nn):
            samp_pos[i, k] = pp[i]
    samp_ph[k] = ph


@njit
def evrec(L, ph, s, Ys, P, ZG, ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, kind, o, pp):
    """One extra sample (kind 0: near the surface; 1: at an event, in the phase that ends; 2: at an
    event, in the phase that starts) into the extra-sample buffer; ev_ctl[3] counts every sample asked
    for, also those beyond the buffer's capacity (the caller sees the overflow)."""
    k = int(ev_ctl[3])
    ev_ctl[3] += 1.0
    if k >= ev_ph.shape[0]:
        return
    obs_(L, ph, s, Ys, P, ZG, o)
    for i in range(8):
        ev_obs[i, k] = o[i]
    ev_obs[8, k] = s
    for i in range(L[L_NMODE2]):
        ev_Y[i, k] = Ys[i]
    nn = L[L_NNODES]
    if nn > 0:
        pos_(L, ph, s, Ys, P, ZG, pp)
        for i in range(nn):
            ev_pos[i, k] = pp[i]
    ev_ph[k] = ph + 8 * kind


@njit
def switch(L, ph, t, Y, P, ZG, stats, ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, o, pp):
    """The event: the sample's next phase (its states continuous in the node positions), extra samples on
    both sides of it; returns the new phase."""
    if ev_ph.shape[0] > 0 and t >= ev_ctl[0]:
        evrec(L, ph, t, Y, P, ZG[ph], ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, 1, o, pp)
    ph = switch_(L, ph, t, Y, P, ZG)
    if ev_ph.shape[0] > 0 and t >= ev_ctl[0]:
        evrec(L, ph, t, Y, P, ZG[ph], ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, 2, o, pp)
    stats[3] += 1.0
    return ph


@njit
def chatter(stats, chatter_limit):
    """Count an event within the 'instant' of the last one; True when that makes too many in a row."""
    stats[4] += 1.0
    if stats[4] > stats[5]:
        stats[5] = stats[4]
    return stats[4] > chatter_limit


@njit
def phase_start(L, ph, t, Y, P, ZG, f, ytmp, TOL, NUDGE, RATETOL, period, stats, chatter_limit,
                ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, o, pp):
    """The start of phase ``ph`` at (t, Y). A phase that starts on its own exit boundary may end at once
    (grazing): then the next phase is returned with started False (status 2 when that makes the chatter
    limit). Otherwise started True, f = the rates at the start, ``offset`` the start band's nudge and
    ``ev_old`` the exit function there. Returns (ph, started, offset, ev_old, status)."""
    n = size_(L, ph)
    kind = kind_(L, ph)
    Z = ZG[ph]
    h0 = exitf(L, ph, t, Y, P, Z)
    exit_now = False
    offset = 0.0
    rhs_(L, ph, t, Y, P, Z, f)
    dt = 1e-7 * period
    for i in range(n):
        ytmp[i] = Y[i] + dt * f[i]
    hp = exitf(L, ph, t + dt, ytmp, P, Z)
    for i in range(n):
        ytmp[i] = Y[i] - dt * f[i]
    hm = exitf(L, ph, t - dt, ytmp, P, Z)
    slope = (hp - hm) / (2.0 * dt)
    band = TOL[kind] + abs(slope) * (1e-15 + 64.0 * EPS * abs(t)) + startband_(L, ph, P, Z)
    if h0 < -band:
        exit_now = True
    elif h0 <= band:
        if slope < -RATETOL[kind]:
            exit_now = True
        else:
            offset = max(0.0, -h0) + NUDGE[kind]
    if exit_now:
        if chatter(stats, chatter_limit):
            return ph, False, 0.0, 0.0, 2
        ph = switch(L, ph, t, Y, P, ZG, stats, ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, o, pp)
        return ph, False, 0.0, 0.0, 0
    rhs_(L, ph, t, Y, P, Z, f)
    stats[0] += 1.0
    return ph, True, offset, exitf(L, ph, t, Y, P, Z) + offset, 0


def after_step(L, ph, t, t_new, hh, Y, P, ZG, F, n, ev_old, ev_new, offset, crossing, have_dense,
               samp_t, samp_obs, samp_Y, samp_pos, samp_ph, ns, track, best, best_state,
               ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, yev, ytmp, o, pp):
    """After an accepted step [t, t_new] with dense output F: locate the event (``crossing``) by the
    Illinois method, record the samples up to the cut, track the peaks, take the extra samples.
    Returns (ns, t_cut); at a crossing yev holds the state at the cut."""
    nsamp = samp_t.shape[0]
    t_cut = t_new
    Z = ZG[ph]
    if crossing:
        a, b = t, t_new
        fa, fb = ev_old, ev_new
        side = 0
        for _it in range(200):
            if fa == fb:
                s = 0.5 * (a + b)
            else:
                s = b - fb * (b - a) / (fb - fa)
            if not (a < s < b):
                s = 0.5 * (a + b)
            interp_(ph, P, t, hh, Y, F, n, s, yev)
            fs = exitf(L, ph, s, yev, P, Z) + offset
            if fs <= 0.0:
                b, fb = s, fs
                if side == -1:
                    fa *= 0.5
                side = -1
            else:
                a, fa = s, fs
                if side == 1:
                    fb *= 0.5
                side = 1
            if b - a <= 4.0 * EPS * max(abs(a), abs(b)) + 1e-300:
                break
        t_cut = b
        interp_(ph, P, t, hh, Y, F, n, t_cut, yev)
    while ns < nsamp and samp_t[ns] <= t_cut:
        interp_(ph, P, t, hh, Y, F, n, samp_t[ns], ytmp)
        record(L, ph, samp_t[ns], ytmp, P, Z, samp_obs, samp_Y, samp_pos, samp_ph, ns, o, pp)
        ns += 1
    if track and have_dense:
        for q in range(6):
            s = t + (t_cut - t) * q / 5.0
            interp_(ph, P, t, hh, Y, F, n, s, ytmp)
            obs_(L, ph, s, ytmp, P, Z, o)
            for w in range(NTRACK):
                v = o[TRACKED[w]]
                if TRACKED[w] == 1 and incontact_(L, ph) == 0:
                    continue
                if v > best[w]:
                    best[w] = v
                    best_state[w, 0] = t
                    best_state[w, 1] = hh
                    best_state[w, 2] = ph
                    best_state[w, 3] = t_cut
                    for i in range(n):
                        best_state[w, 4 + i] = Y[i]
    if ev_ph.shape[0] > 0 and t_cut > ev_ctl[0] and have_dense:
        # extra samples near the surface (in contact, or the gap below ev_ctl[2] at either end of
        # the step), at most ev_ctl[1] apart and at least 2 per step; from t = ev_ctl[0] on
        e_near = incontact_(L, ph) == 1
        if not e_near:
            obs_(L, ph, t, Y, P, Z, o)
            e_gap = o[4]
            interp_(ph, P, t, hh, Y, F, n, t_cut, ytmp)
            obs_(L, ph, t_cut, ytmp, P, Z, o)
            e_near = min(e_gap, o[4]) < ev_ctl[2]
        if e_near:
            e_a = max(t, ev_ctl[0])
            e_m = int((t_cut - e_a) / ev_ctl[1]) + 1
            if e_m < 2:
                e_m = 2
            e_last = e_m - 1 if crossing else e_m
            for e_q in range(1, e_last + 1):
                e_s = e_a + (t_cut - e_a) * e_q / e_m
                interp_(ph, P, t, hh, Y, F, n, e_s, ytmp)
                evrec(L, ph, e_s, ytmp, P, Z, ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, 0, o, pp)
    return ns, t_cut


@njit
def at_event(L, ph, t_cut, t_phase, Y, P, ZG, n, yev, stats, chatter_limit, instant, period,
             ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, o, pp):
    """The step ended at an event at t_cut (state yev): move there, count chattering, switch phase.
    Returns (ph, status)."""
    for i in range(n):
        Y[i] = yev[i]
    if t_cut - t_phase < instant * period:
        if chatter(stats, chatter_limit):
            return ph, 2
    else:
        stats[4] = 0.0
    return switch(L, ph, t_cut, Y, P, ZG, stats, ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, o, pp), 0


def golden(L, ph, t0, hh, Y0, F, n, P, ZG, which, a, b, y, o):
    """(max, argmax) of observable ``which`` on [a, b] inside one step's dense output."""
    g = 0.6180339887498949
    c = b - g * (b - a)
    d = a + g * (b - a)
    interp_(ph, P, t0, hh, Y0, F, n, c, y)
    obs_(L, ph, c, y, P, ZG[ph], o)
    fc = o[which]
    interp_(ph, P, t0, hh, Y0, F, n, d, y)
    obs_(L, ph, d, y, P, ZG[ph], o)
    fd = o[which]
    for _it in range(200):
        if b - a <= 1e-13 * (abs(b) + abs(a)):
            break
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            interp_(ph, P, t0, hh, Y0, F, n, c, y)
            obs_(L, ph, c, y, P, ZG[ph], o)
            fc = o[which]
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            interp_(ph, P, t0, hh, Y0, F, n, d, y)
            obs_(L, ph, d, y, P, ZG[ph], o)
            fd = o[which]
    if fc > fd:
        return fc, c
    return fd, d


def peak_in_step(L, ph, t0, hh, Y0, F, n, P, ZG, which, ta, tb, y, o):
    """The maximum of observable ``which`` on [ta, tb] within one step: golden section plus both ends.
    Returns (best, at)."""
    best, tbest = golden(L, ph, t0, hh, Y0, F, n, P, ZG, which, ta, tb, y, o)
    for s in (ta, tb):
        interp_(ph, P, t0, hh, Y0, F, n, s, y)
        obs_(L, ph, s, y, P, ZG[ph], o)
        if o[which] >= best:
            best, tbest = o[which], s
    return best, tbest


PER_METHOD = (after_step, golden, peak_in_step)


def for_method(tag: str, interp) -> dict:
    """The PER_METHOD functions compiled for one method (``interp``: its interpolant, with the signature
    (ph, P, t0, h, y0, F, n, s, out))."""
    from .kernel_api import specialize
    return specialize(tag, PER_METHOD, {"interp_": interp}, {f.__name__: {} for f in PER_METHOD})
