"""DOP853 with dense output, events and phase restarts, compiled once per machine (numba).

The method, its error norm, step-size control and dense output are those of scipy's DOP853 (Hairer's
coefficients, solver.coefficients), so the compiled and the reference path agree step for step in
spirit. The sample is called through the layout L (solver.kernel_api); phase starts, events, samples
and peaks are solver.stepping's.

``advance`` and ``refine`` are written once for every explicit Runge-Kutta method of DOP853's shape:
they call the method through ``step_``, ``error_norm_``, ``dense_``, ``interp_``, ``grid_`` (a step
size as the method takes it) and ``cap_`` (the step cap after a step that grew into a rejection).
``METHODS`` binds them to DOP853's functions here, and solver.expdop853 to its own (the linear states
propagated exactly), each compiled as its own kernel (``advance__DOP853``, ``advance__ExpDOP853``).

The last L[NQ] entries of every phase's state are quadratures (observables' integrals): no right-hand
side reads them, so the intermediate stages skip them (only the step's result and its error estimate
need them), and their error weight is absolute only (atol = rtol x their per-period scale), so that
their accuracy does not loosen as they accumulate over a long window.
"""
from __future__ import annotations

import math

import numpy as np

from . import coefficients as co
from .kernel_api import L_MAXSIZE, L_NNODES, L_NQ, njit, rhs_, size_, specialize, unbound
from .stepping import after_step, at_event, exitf, for_method, golden, peak_in_step, phase_start, record

# the method's functions in advance and refine, bound by method()
step_ = error_norm_ = dense_ = interp_ = grid_ = cap_ = unbound

NS = 12
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERR_EXP = -1.0 / 8.0
BETA = 0.0
A = np.array(co.DOP853_A)
B = np.array(co.DOP853_B)
C = np.array(co.DOP853_C)
E3 = np.array(co.DOP853_E3)
E5 = np.array(co.DOP853_E5)
D = np.array(co.DOP853_D)


@njit
def step(L, ph, t, y, f, h, P, ZG, K, n, ynew, tmp):
    """One DOP853 step of size h from (t, y) with f = rates at its start: stages into K, result ynew."""
    for i in range(n):
        K[0, i] = f[i]
    nd = n - L[L_NQ]
    for s in range(1, NS + 1):
        if s < NS:
            for i in range(nd):
                acc = 0.0
                for j in range(s):
                    acc += K[j, i] * A[s, j]
                tmp[i] = y[i] + h * acc
            ts = t + C[s] * h
            rhs_(L, ph, ts, tmp, P, ZG, K[s])
        else:
            for i in range(n):
                acc = 0.0
                for j in range(NS):
                    acc += K[j, i] * B[j]
                ynew[i] = y[i] + h * acc
            rhs_(L, ph, t + h, ynew, P, ZG, K[s])


@njit
def error_norm(L, ph, P, K, h, y, ynew, n, rtol, atol):
    """DOP853's error norm (its 5th- and 3rd-order estimates); quadratures by absolute tolerance."""
    e5 = 0.0
    e3 = 0.0
    nd = n - L[L_NQ]
    for i in range(n):
        sc = atol[i] + max(abs(y[i]), abs(ynew[i])) * rtol if i < nd else atol[i]
        a5 = 0.0
        a3 = 0.0
        for j in range(NS + 1):
            a5 += K[j, i] * E5[j]
            a3 += K[j, i] * E3[j]
        a5 /= sc
        a3 /= sc
        e5 += a5 * a5
        e3 += a3 * a3
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)


@njit
def dense(L, ph, t, y, ynew, h, P, ZG, K, n, F, tmp):
    """The step's dense output (three extra stages) into F (7 rows)."""
    nd = n - L[L_NQ]
    for s in range(NS + 1, 16):
        for i in range(nd):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * A[s, j]
            tmp[i] = y[i] + h * acc
        rhs_(L, ph, t + C[s] * h, tmp, P, ZG, K[s])
    for i in range(n):
        dy = ynew[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[NS, i] + K[0, i])
        for r in range(4):
            acc = 0.0
            for j in range(16):
                acc += D[r, j] * K[j, i]
            F[3 + r, i] = h * acc


@njit
def interp(ph, P, t0, h, y0, F, n, s, out):
    """The dense output of the step [t0, t0 + h] at s."""
    x = (s - t0) / h
    for i in range(n):
        v = 0.0
        for k in range(7):
            v += F[6 - k, i]
            if k % 2 == 0:
                v *= x
            else:
                v *= 1.0 - x
        out[i] = v + y0[i]


@njit
def grid(h, max_step, min_step):
    """The step size as DOP853 takes it: any."""
    return h


@njit
def cap(ph, P, n, hh, min_step, max_step):
    """The step cap after a step that grew a little into a rejection."""
    return max(0.9 * hh, min_step)


def advance(L, ph, t, Y, t_end, P, ZG, h, rtol, ATOL, max_step, TOL, NUDGE, RATETOL, period,
            samp_t, samp_obs, samp_Y, samp_pos, samp_ph, ns, track, best, best_state, stats,
            chatter_limit, instant, max_work, ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl):
    """Integrate from t to t_end through any number of phase changes.

    Returns (ph, t, h, ns, status): status 0 done, 2 chattering, 3 step size underflow, 4 work bound:
    more than ``max_work`` attempted steps and phase starts in this call (the state is where it stopped).
    best[w] / best_state[w]: running maxima of observables TRACKED[w] with the start of their step
    (t0, h, ph in best_state[w, :3], the state after that) for refinement.
    Extra samples (a buffer of ev_ph.shape[0] columns; none when 0): at every phase change from
    t = ev_ctl[0] on, one in the phase that ends and one in the phase that starts (the force may jump),
    and near the surface (in contact, or the gap below ev_ctl[2]) at most ev_ctl[1] apart; ev_obs rows
    0-7 the observables and row 8 the time, ev_ph phase + 8 x kind (0 near, 1 ending, 2 starting);
    ev_ctl[3] counts the samples asked for. They never change the steps taken.
    """
    ms = L[L_MAXSIZE]
    K = np.zeros((16, ms))
    F = np.zeros((7, ms))
    ynew = np.empty(ms)
    f = np.empty(ms)
    ytmp = np.empty(ms)
    work = np.empty(ms)
    o = np.empty(8)
    pp = np.empty(max(L[L_NNODES], 1))
    nsamp = samp_t.shape[0]
    need_start = True
    offset = 0.0
    ev_old = 0.0
    err_old = 1e-4
    h_cap = max_step
    h_acc = 0.0
    t_phase = t
    nwork = 0
    while t < t_end:
        if need_start:
            nwork += 1
            if nwork > max_work:
                return ph, t, h, ns, 4
            ph, started, offset, ev_old, status = phase_start(
                L, ph, t, Y, P, ZG, f, ytmp, TOL, NUDGE, RATETOL, period, stats, chatter_limit,
                ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, o, pp)
            if status != 0:
                return ph, t, h, ns, status
            if not started:
                t_phase = t
                continue
            need_start = False
        n = size_(L, ph)
        Z = ZG[ph]
        while ns < nsamp and samp_t[ns] <= t:
            record(L, ph, samp_t[ns], Y, P, Z, samp_obs, samp_Y, samp_pos, samp_ph, ns, o, pp)
            ns += 1
        # ---- one accepted step
        # (at t ~ 0 ten ulps of t would allow steps of 1e-300 s: a floor of 1e-14 periods)
        min_step = max(10.0 * abs(np.nextafter(t, np.inf) - t), 1e-14 * period)
        h_abs = grid_(min(max(h, min_step), max_step, h_cap), max_step, min_step)
        rejected = False
        while True:
            if h_abs < min_step:
                return ph, t, h_abs, ns, 3
            nwork += 1
            if nwork > max_work:
                return ph, t, h_abs, ns, 4
            t_new = t + h_abs
            if t_new > t_end:
                t_new = t_end
            hh = t_new - t
            step_(L, ph, t, Y, f, hh, P, Z, K, n, ynew, work)
            stats[0] += 12.0
            err = error_norm_(L, ph, P, K, hh, Y, ynew, n, rtol, ATOL[ph])
            if err < 1.0:
                if err == 0.0:
                    factor = MAX_FACTOR
                else:
                    # PI step-size control (Gustafsson; Hairer's DOPRI "beta"): damps accept/reject cycles
                    factor = min(MAX_FACTOR, SAFETY * err ** (ERR_EXP + 0.75 * BETA) * err_old ** (-BETA))
                if rejected:
                    factor = min(1.0, factor)
                h_next = hh * factor if t_new < t_end else max(h_abs * factor, hh * factor)
                break
            if not rejected and hh <= 1.5 * h_acc:
                # a step that grew a little into a rejection: remember the size (a lightly damped high mode
                # makes the controller alternate accept/reject just above it); the cap relaxes 0.5% a step
                h_cap = cap_(ph, P, n, hh, min_step, max_step)
            h_abs = grid_(hh * max(MIN_FACTOR, SAFETY * err ** ERR_EXP), max_step, min_step)
            rejected = True
            stats[2] += 1.0
            stats[6 + ph] += 1.0
        stats[1] += 1.0
        err_old = max(err, 1e-4)
        h_cap = min(h_cap * 1.005, max_step)
        h_acc = hh
        ev_new = exitf(L, ph, t_new, ynew, P, Z) + offset
        crossing = ev_old >= 0.0 and ev_new <= 0.0 and not (ev_old == 0.0 and ev_new == 0.0)
        want_samples = ns < nsamp and samp_t[ns] <= t_new
        want_extra = ev_ph.shape[0] > 0 and t_new > ev_ctl[0]
        t_cut = t_new
        if crossing or want_samples or track or want_extra:
            dense_(L, ph, t, Y, ynew, hh, P, Z, K, n, F, work)
            stats[0] += 3.0
            ns, t_cut = after_step(L, ph, t, t_new, hh, Y, P, ZG, F, n, ev_old, ev_new, offset,
                                   crossing, True, samp_t, samp_obs, samp_Y, samp_pos, samp_ph, ns, track,
                                   best, best_state, ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, ytmp, work, o, pp)
        if crossing:
            ph, status = at_event(L, ph, t_cut, t_phase, Y, P, ZG, n, ytmp, stats, chatter_limit, instant,
                                  period, ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, o, pp)
            t = t_cut
            if status != 0:
                return ph, t, h, ns, status
            t_phase = t
            need_start = True
            h = max(h_next, 1e-6 * period)
            h_cap = max_step
        else:
            for i in range(n):
                Y[i] = ynew[i]
                f[i] = K[NS, i]
            t = t_new
            ev_old = ev_new
            h = h_next
            if offset > 0.0 and ev_new - offset > offset:
                # clear of its start band: the phase's event is its plain boundary again
                ev_old = ev_new - offset
                offset = 0.0
    while ns < nsamp and samp_t[ns] <= t:
        record(L, ph, samp_t[ns], Y, P, ZG[ph], samp_obs, samp_Y, samp_pos, samp_ph, ns, o, pp)
        ns += 1
    return ph, t, h, ns, 0


def refine(L, ph, t0, hh, Y0, P, ZG, which, ta, tb):
    """Maximum of observable ``which`` within one step [t0, t0+hh] (golden section on the dense output);
    a maximum on the step's right end is followed into one more step of the same size (same phase)."""
    n = size_(L, ph)
    ms = L[L_MAXSIZE]
    K = np.zeros((16, ms))
    F = np.zeros((7, ms))
    ynew = np.empty(ms)
    f = np.empty(ms)
    y = np.empty(ms)
    o = np.empty(8)
    work = np.empty(ms)
    Z = ZG[ph]
    rhs_(L, ph, t0, Y0, P, Z, f)
    step_(L, ph, t0, Y0, f, hh, P, Z, K, n, ynew, work)
    dense_(L, ph, t0, Y0, ynew, hh, P, Z, K, n, F, work)
    best, tbest = peak_in_step(L, ph, t0, hh, Y0, F, n, P, ZG, which, ta, tb, y, o)
    full = abs((tb - t0) - hh) <= 1e-12 * abs(hh)
    if full and tbest >= tb - 1e-9 * (tb - ta):
        y1 = ynew.copy()
        rhs_(L, ph, tb, y1, P, Z, f)
        step_(L, ph, tb, y1, f, hh, P, Z, K, n, ynew, work)
        dense_(L, ph, tb, y1, ynew, hh, P, Z, K, n, F, work)
        b2, t2 = golden(L, ph, tb, hh, y1, F, n, P, ZG, which, tb, tb + hh, y, o)
        if b2 > best:
            best = b2
    return best


def method(tag: str, step, error_norm, dense, interp, grid, cap) -> dict:
    """The driver (advance, refine) compiled for one method of DOP853's shape."""
    per = for_method(tag, interp)
    out = specialize(tag, (advance, refine),
                     {"step_": step, "error_norm_": error_norm, "dense_": dense, "interp_": interp,
                      "grid_": grid, "cap_": cap, **per},
                     {"advance": {}, "refine": {}})
    return out


_METHODS = {}


def kernel(name: str = "DOP853") -> dict:
    """{'advance': ..., 'refine': ...} of DOP853 (made on first use: importing this module compiles nothing)."""
    if name not in _METHODS:
        _METHODS[name] = method(name, step, error_norm, dense, interp, grid, cap)
    return _METHODS[name]
