"""Radau IIA (order 5) with dense output, events and phase restarts, compiled once per machine (numba):
the stiff integrator.

``advance`` and ``refine`` have exactly the arguments, return values and semantics of solver.dop853's
(phase starts with the grazing test, events located by the Illinois method on the dense output,
samples, running maxima, chattering detection, stats); only the step and its dense output differ. The
sample is called through the layout L (solver.kernel_api); phase starts, events, samples and peaks are
solver.stepping's, whose dense-output readers (``after_step``, ``golden``, ``peak_in_step``) are bound
to this module's interpolant (``interp``) and compiled as ``<name>__Radau``, with ``advance__Radau``
and ``refine__Radau``.

The step is a port of scipy's ``Radau`` (scipy/integrate/_ivp/radau.py): simplified Newton iterations
on the transformed real and complex systems (LU factors written here, kept while the step size and the
Jacobian stay), scipy's error estimate (filtered through the real LU, re-filtered after a rejection),
the predictive (Gustafsson) step-size controller with scipy's safety factor, the cubic collocation
polynomial as dense output and the extrapolated previous polynomial as Newton predictor. The Jacobian
is a forward-difference one with scipy's adaptive increments (``num_jac``), evaluated in compiled code
from the sample's right-hand side. Every phase start is a fresh scipy solver: Jacobian at the start,
no step history, no predictor. The constants are scipy's (solver.coefficients, as literals: loading
this module imports no scipy).

The last L[NQ] entries of every phase's state are quadratures: their rates depend on the other states
only. They are left out of the Newton system (which therefore has size n - L[NQ]); their stage values
follow explicitly from the converged stages (q + h sum_j a_ij g(Y_j)), and they take part in the error
estimate (through the block lower-triangular structure of the full iteration matrix, so the estimate
equals the full system's) and in the dense output, exactly as if the whole system had been integrated
by Radau. (Their weight in the error norm is scipy's, relative part included, unlike DOP853's
absolute-only weight for them: this port keeps scipy's step sequence, which its tests check.)

Two deliberate differences from scipy, both about cost, neither about the step-size control:

* the Newton iterate that is accepted is one whose stage rates have been evaluated (its correction
  bounds its error: accepted when |dW| / (1 - rate) < newton_tol); those rates give the quadratures'
  stages and f(t_new, y_new) for free. The iteration count that enters the safety factor and scipy's
  Jacobian refresh rule is the one scipy would have reported.
* a solve that needed a third round of rate evaluations with a contraction rate above ``JAC_RATE``
  (1e-5) refreshes the Jacobian (scipy: only above 1e-3 after three of its iterations). The Jacobian
  taken where the tip leaves the surface carries the van der Waals stiffness, and scipy's rule would
  keep it through the whole free flight at three rounds a step.

With a stats vector of 13 or more entries (the caller's choice; 8 are required), stats[8:13] receive
diagnostics: rounds of stage evaluations, Jacobians, Newton failures, error rejections, LU
factorisations.

Units: times (t, h, max_step, period, the sample times) in s; states, ATOL and the event tolerances in
the sample's SI units; rtol dimensionless.

The integrator used to be a source template (solver.radau_template, spliced with solver.event_block
and compiled into every scene's module). It is now an ordinary module with step for step the same
numerics: the quadrature count is the layout's (L[NQ]) instead of a constant, the phase start, the
event handling and the sample recording are solver.stepping's calls, and the step's helpers are
compiled once as ordinary functions instead of being inlined into the step loop (that costs no
measurable run time).
"""
from __future__ import annotations

import math

import numpy as np

from . import coefficients as co
from .kernel_api import L_MAXSIZE, L_NNODES, L_NQ, njit, rhs_, size_, specialize
from .stepping import at_event, exitf, for_method, phase_start, record

EPS = 2.220446049250313e-16
RC = np.array(co.RADAU_C)
RE = np.array(co.RADAU_E)
RT = np.array(co.RADAU_T)
RTI = np.array(co.RADAU_TI)
RPD = np.array(co.RADAU_P)          # dense output: Q = Z^T P
MU_REAL = co.RADAU_MU_REAL
MU_CR = co.RADAU_MU_COMPLEX[0]
MU_CI = co.RADAU_MU_COMPLEX[1]
_S6 = 6.0 ** 0.5
# Radau IIA (order 5) Butcher matrix, for the explicit quadrature stages
RA = np.array([[(88.0 - 7.0 * _S6) / 360.0, (296.0 - 169.0 * _S6) / 1800.0, (-2.0 + 3.0 * _S6) / 225.0],
               [(296.0 + 169.0 * _S6) / 1800.0, (88.0 + 7.0 * _S6) / 360.0, (-2.0 - 3.0 * _S6) / 225.0],
               [(16.0 - _S6) / 36.0, (16.0 + _S6) / 36.0, 1.0 / 9.0]])
NEWTON_MAXITER = 6
JAC_RATE = 1e-5
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
J_REJECT = EPS ** 0.875
J_SMALL = EPS ** 0.75
J_BIG = EPS ** 0.25
J_MINF = 1e3 * EPS


@njit
def lu(A, piv, m):
    """In-place LU factorisation with partial pivoting of A[:m, :m] (real or complex), LAPACK getrf style."""
    for k in range(m):
        p = k
        amax = abs(A[k, k])
        for i in range(k + 1, m):
            v = abs(A[i, k])
            if v > amax:
                amax = v
                p = i
        piv[k] = p
        if p != k:
            for j in range(m):
                tmp = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = tmp
        d = A[k, k]
        if d != 0:
            for i in range(k + 1, m):
                l = A[i, k] / d
                A[i, k] = l
                if l != 0:
                    for j in range(k + 1, m):
                        A[i, j] -= l * A[k, j]


@njit
def lu_solve(A, piv, b, m):
    """Solve with the factors of ``lu``, b overwritten."""
    for k in range(m):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(m):
        acc = b[i]
        for j in range(i):
            acc -= A[i, j] * b[j]
        b[i] = acc
    for i in range(m - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, m):
            acc -= A[i, j] * b[j]
        b[i] = acc / A[i, i]


@njit
def factor(J, h, LUr, pr, LUc, pc, m):
    """LU factors of MU_REAL/h I - J and MU_COMPLEX/h I - J (the Newton block)."""
    mr = MU_REAL / h
    mc = complex(MU_CR / h, MU_CI / h)
    for i in range(m):
        for j in range(m):
            LUr[i, j] = -J[i, j]
            LUc[i, j] = -J[i, j]
        LUr[i, i] += mr
        LUc[i, i] += mc
    lu(LUr, pr, m)
    lu(LUc, pc, m)


@njit
def jacobian(L, ph, t, y, f, P, Z, thr, fac, J, n, m, ytmp, f1, f2, stats):
    """Forward-difference Jacobian columns d f / d y_j (all n rows, the m non-quadrature columns),
    with the increments of scipy's num_jac and their adaptation (fac, updated in place)."""
    if stats.shape[0] >= 13:
        stats[9] += 1.0
    for i in range(n):
        ytmp[i] = y[i]
    for j in range(m):
        if fac[j] <= 0.0:
            fac[j] = EPS ** 0.5
        fsign = 1.0 if f[j] >= 0.0 else -1.0
        ysc = fsign * max(thr[j], abs(y[j]))
        if ysc == 0.0:
            ysc = fsign * 1e-300
        hj = (y[j] + fac[j] * ysc) - y[j]
        it = 0
        while hj == 0.0 and it < 400:
            fac[j] *= 10.0
            hj = (y[j] + fac[j] * ysc) - y[j]
            it += 1
        ytmp[j] = y[j] + hj
        rhs_(L, ph, t, ytmp, P, Z, f1)
        stats[0] += 1.0
        mi = 0
        md = -1.0
        for i in range(n):
            d = abs(f1[i] - f[i])
            if d > md:
                md = d
                mi = i
        sc = max(abs(f[mi]), abs(f1[mi]))
        use2 = False
        if md < J_REJECT * sc:
            nf = 10.0 * fac[j]
            hn = (y[j] + nf * ysc) - y[j]
            ytmp[j] = y[j] + hn
            rhs_(L, ph, t, ytmp, P, Z, f2)
            stats[0] += 1.0
            mi2 = 0
            md2 = -1.0
            for i in range(n):
                d = abs(f2[i] - f[i])
                if d > md2:
                    md2 = d
                    mi2 = i
            sc2 = max(abs(f[mi2]), abs(f2[mi2]))
            if md * sc2 < md2 * sc:
                fac[j] = nf
                hj = hn
                md = md2
                sc = sc2
                use2 = True
        if use2:
            for i in range(n):
                J[i, j] = (f2[i] - f[i]) / hj
        else:
            for i in range(n):
                J[i, j] = (f1[i] - f[i]) / hj
        if md < J_SMALL * sc:
            fac[j] *= 10.0
        elif md > J_BIG * sc:
            fac[j] *= 0.1
        fac[j] = max(fac[j], J_MINF)
        ytmp[j] = y[j]


@njit
def newton(L, ph, t, t_new, y, h, Z0, Zs, iscale, tol, LUr, pr, LUc, pc, P, Z, n, m, Fs, ytmp, W, dW,
           fr, fc, stats, maxiter, tight):
    """scipy's solve_collocation_system on the m non-quadrature components, then the quadratures' stages
    (Zs: the stages' increments, Z: the phase's row of Newton guesses of the sample).

    Returns (converged, n_rounds, n_iter, rate), rate < 0 meaning "none"; n_rounds counts the rounds of
    three rate evaluations, n_iter is the count scipy would have reported. One difference in bookkeeping
    from scipy: the iterate that is accepted is one whose stage rates Fs have been evaluated (scipy
    accepts Z + dZ unevaluated and then needs f(t_new, y_new) anyway), so the quadratures' stages
    q + h sum_j a_ij g(Y_j) and f(t_new, y_new) = Fs[2] come from converged stages at no extra cost. Its
    correction dW then bounds its error, and it is accepted when |dW| / (1 - rate) < tol (scipy:
    rate / (1 - rate) |dW| for Z + dZ); divergence is judged exactly as in scipy. With ``tight``
    (refinement): up to maxiter rounds until |dW| <= tol or the corrections stop decreasing."""
    mr = MU_REAL / h
    mc = complex(MU_CR / h, MU_CI / h)
    for i in range(3):
        for j in range(m):
            W[i, j] = RTI[i, 0] * Z0[0, j] + RTI[i, 1] * Z0[1, j] + RTI[i, 2] * Z0[2, j]
            Zs[i, j] = Z0[i, j]
    for j in range(m, n):
        ytmp[j] = y[j]
    tic0 = complex(RTI[1, 0], RTI[2, 0])
    tic1 = complex(RTI[1, 1], RTI[2, 1])
    tic2 = complex(RTI[1, 2], RTI[2, 2])
    dW_old = -1.0
    rate = -1.0
    converged = False
    evaluated = False
    n_scipy = 0
    k = 0
    for k in range(maxiter):
        for i in range(3):
            for j in range(m):
                ytmp[j] = y[j] + Zs[i, j]
            rhs_(L, ph, t_new if i == 2 else t + RC[i] * h, ytmp, P, Z, Fs[i])
        stats[0] += 3.0
        tot = 0.0
        for i in range(3):
            for j in range(n):
                tot += Fs[i, j]
        if not np.isfinite(tot):           # some rate is inf or nan (or they overflow together)
            break
        evaluated = True
        for j in range(m):
            fr[j] = Fs[0, j] * RTI[0, 0] + Fs[1, j] * RTI[0, 1] + Fs[2, j] * RTI[0, 2] - mr * W[0, j]
            fc[j] = Fs[0, j] * tic0 + Fs[1, j] * tic1 + Fs[2, j] * tic2 - mc * complex(W[1, j], W[2, j])
        lu_solve(LUr, pr, fr, m)
        lu_solve(LUc, pc, fc, m)
        acc = 0.0
        for j in range(m):
            dW[0, j] = fr[j]
            dW[1, j] = fc[j].real
            dW[2, j] = fc[j].imag
            for i in range(3):
                v = dW[i, j] * iscale[j]
                acc += v * v
        dW_norm = math.sqrt(acc / (3 * m)) if m > 0 else 0.0
        if dW_old >= 0.0:
            rate = dW_norm / dW_old if dW_old > 0.0 else 0.0
        if n_scipy == 0 and (dW_norm == 0.0 or (0.0 <= rate < 1.0 and rate / (1.0 - rate) * dW_norm < tol)):
            n_scipy = k + 1          # where scipy would have stopped (accepting Z + dZ)
        if tight:
            if dW_norm <= tol:
                converged = True
                break
            if rate >= 1.0 and k >= 2:
                break
        else:
            if dW_norm == 0.0 or (0.0 <= rate < 1.0 and dW_norm / (1.0 - rate) < tol):
                converged = True
                break
            if rate >= 0.0 and (rate >= 1.0 or rate ** (maxiter - k) / (1.0 - rate) * dW_norm > tol):
                break
        if k == maxiter - 1:
            break
        for i in range(3):
            for j in range(m):
                W[i, j] += dW[i, j]
        for i in range(3):
            for j in range(m):
                Zs[i, j] = RT[i, 0] * W[0, j] + RT[i, 1] * W[1, j] + RT[i, 2] * W[2, j]
        dW_old = dW_norm
    if evaluated and (converged or tight):
        for i in range(3):
            for j in range(m, n):
                Zs[i, j] = h * (RA[i, 0] * Fs[0, j] + RA[i, 1] * Fs[1, j] + RA[i, 2] * Fs[2, j])
    if n_scipy == 0:
        n_scipy = k + 1
    return converged, k + 1, n_scipy, rate


@njit
def err_solve(r, J, LUr, pr, h, n, m, e):
    """e = (MU_REAL/h I - J_full)^-1 r for the full (block lower triangular) iteration matrix."""
    for j in range(m):
        e[j] = r[j]
    lu_solve(LUr, pr, e, m)
    mr = MU_REAL / h
    for i in range(m, n):
        acc = r[i]
        for j in range(m):
            acc += J[i, j] * e[j]
        e[i] = acc / mr


@njit
def err_norm(e, y, ynew, atol, rtol, n):
    """scipy's RMS error norm (every component, quadratures included, with scipy's weight)."""
    acc = 0.0
    for i in range(n):
        sc = atol[i] + max(abs(y[i]), abs(ynew[i])) * rtol
        v = e[i] / sc
        acc += v * v
    return math.sqrt(acc / n)


@njit
def predict(h_abs, h_abs_old, err, err_old):
    """scipy's predictive (Gustafsson) step factor, before the safety factor."""
    if err == 0.0:
        return np.inf
    if err_old <= 0.0 or h_abs_old <= 0.0:
        mult = 1.0
    else:
        mult = h_abs / h_abs_old * (err_old / err) ** 0.25
    return min(1.0, mult) * err ** -0.25


@njit
def dense(Zs, n, Qd):
    """The step's collocation polynomial (dense output) from its stage increments: Qd (n x 3)."""
    for i in range(n):
        for k in range(3):
            Qd[i, k] = Zs[0, i] * RPD[0, k] + Zs[1, i] * RPD[1, k] + Zs[2, i] * RPD[2, k]


@njit
def interp(ph, P, t0, h, y0, Qd, n, s, out):
    """The dense output of the step [t0, t0 + h] at s."""
    x = (s - t0) / h
    x2 = x * x
    x3 = x2 * x
    for i in range(n):
        out[i] = y0[i] + Qd[i, 0] * x + Qd[i, 1] * x2 + Qd[i, 2] * x3


def advance(L, ph, t, Y, t_end, P, ZG, h, rtol, ATOL, max_step, TOL, NUDGE, RATETOL, period,
            samp_t, samp_obs, samp_Y, samp_pos, samp_ph, ns, track, best, best_state, stats,
            chatter_limit, instant, max_work, ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl):
    """Like solver.dop853's ``advance`` (same arguments, returns (ph, t, h, ns, status)), stepping with
    Radau IIA."""
    ms = L[L_MAXSIZE]
    nph = ZG.shape[0]
    J = np.zeros((ms, ms))
    LUr = np.zeros((ms, ms))
    LUc = np.zeros((ms, ms), dtype=np.complex128)
    pr = np.zeros(ms, dtype=np.int64)
    pc = np.zeros(ms, dtype=np.int64)
    jfac = np.zeros((nph, ms))           # num_jac's increments, per phase
    Zs = np.zeros((3, ms))
    Z0 = np.zeros((3, ms))
    Fs = np.zeros((3, ms))
    W = np.zeros((3, ms))
    dW = np.zeros((3, ms))
    fr = np.zeros(ms)
    fc = np.zeros(ms, dtype=np.complex128)
    Qd = np.zeros((ms, 3))               # dense output of the step being taken / last taken
    Qp = np.zeros((ms, 3))               # dense output of the previous step (predictor)
    yprev = np.zeros(ms)
    scale = np.empty(ms)
    ZE = np.empty(ms)
    r = np.empty(ms)
    er = np.empty(ms)
    f1 = np.empty(ms)
    f2 = np.empty(ms)
    ynew = np.empty(ms)
    f = np.empty(ms)
    ytmp = np.empty(ms)
    work = np.empty(ms)
    o = np.empty(8)
    pp = np.empty(max(L[L_NNODES], 1))
    nq = L[L_NQ]
    newton_tol = max(10.0 * EPS / rtol, min(0.03, rtol ** 0.5))
    nsamp = samp_t.shape[0]
    need_start = True
    offset = 0.0
    ev_old = 0.0
    t_phase = t
    current_jac = False
    lu_ok = False
    lu_h = 0.0
    have_sol = False
    t_sol = 0.0
    h_sol = 1.0
    h_old = -1.0
    err_old = -1.0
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
            # a fresh Radau solver for the phase: Jacobian at the start, no history
            n = size_(L, ph)
            jacobian(L, ph, t, Y, f, P, ZG[ph], ATOL[ph], jfac[ph], J, n, max(n - nq, 0), ytmp, f1, f2, stats)
            current_jac = True
            lu_ok = False
            have_sol = False
            h_old = -1.0
            err_old = -1.0
        n = size_(L, ph)
        Z = ZG[ph]
        m = max(n - nq, 0)
        while ns < nsamp and samp_t[ns] <= t:
            record(L, ph, samp_t[ns], Y, P, Z, samp_obs, samp_Y, samp_pos, samp_ph, ns, o, pp)
            ns += 1
        # ---- one accepted step (scipy Radau._step_impl)
        # (at t ~ 0 ten ulps of t would allow steps of 1e-300 s: a floor of 1e-14 periods)
        min_step = max(10.0 * abs(np.nextafter(t, np.inf) - t), 1e-14 * period)
        h_entry = h
        if h > max_step:
            h_abs = max_step
            hold_l = -1.0
            eold_l = -1.0
        elif h < min_step:
            h_abs = min_step
            hold_l = -1.0
            eold_l = -1.0
        else:
            h_abs = h
            hold_l = h_old
            eold_l = err_old
        rejected = False
        n_iter = 1
        n_rounds = 1
        rate = -1.0
        error_norm = 0.0
        safety = 0.9
        h_req = h_abs
        while True:
            if h_abs < min_step:
                return ph, t, h_abs, ns, 3
            nwork += 1
            if nwork > max_work:
                return ph, t, h_abs, ns, 4
            h_req = h_abs
            t_new = t + h_abs
            if t_new > t_end:
                t_new = t_end
            hh = t_new - t
            h_abs = hh
            if have_sol:
                for i in range(3):
                    x = (t + hh * RC[i] - t_sol) / h_sol
                    x2 = x * x
                    x3 = x2 * x
                    for j in range(m):
                        Z0[i, j] = yprev[j] + Qp[j, 0] * x + Qp[j, 1] * x2 + Qp[j, 2] * x3 - Y[j]
            else:
                for i in range(3):
                    for j in range(m):
                        Z0[i, j] = 0.0
            for j in range(m):
                scale[j] = 1.0 / (ATOL[ph, j] + abs(Y[j]) * rtol)      # (inverse) Newton scale
            converged = False
            while not converged:
                if lu_ok and lu_h != hh:
                    lu_ok = False
                if not lu_ok:
                    if stats.shape[0] >= 13:
                        stats[12] += 1.0
                    factor(J, hh, LUr, pr, LUc, pc, m)
                    lu_ok = True
                    lu_h = hh
                converged, n_rounds, n_iter, rate = newton(
                    L, ph, t, t_new, Y, hh, Z0, Zs, scale, newton_tol, LUr, pr, LUc, pc, P, Z, n, m,
                    Fs, ytmp, W, dW, fr, fc, stats, NEWTON_MAXITER, False)
                if not converged:
                    if current_jac:
                        break
                    jacobian(L, ph, t, Y, f, P, Z, ATOL[ph], jfac[ph], J, n, m, ytmp, f1, f2, stats)
                    current_jac = True
                    lu_ok = False
            if stats.shape[0] >= 13:
                stats[8] += n_rounds          # optional diagnostics, see the module docstring
            if not converged:
                if stats.shape[0] >= 13:
                    stats[10] += 1.0
                h_abs *= 0.5
                lu_ok = False
                stats[2] += 1.0
                if ph < 2:
                    stats[6 + ph] += 1.0
                continue
            for i in range(n):
                ynew[i] = Y[i] + Zs[2, i]
                ZE[i] = (Zs[0, i] * RE[0] + Zs[1, i] * RE[1] + Zs[2, i] * RE[2]) / hh
                r[i] = f[i] + ZE[i]
            err_solve(r, J, LUr, pr, hh, n, m, er)
            error_norm = err_norm(er, Y, ynew, ATOL[ph], rtol, n)
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            if rejected and error_norm > 1.0:
                for i in range(n):
                    ytmp[i] = Y[i] + er[i]
                rhs_(L, ph, t, ytmp, P, Z, f1)
                stats[0] += 1.0
                for i in range(n):
                    r[i] = f1[i] + ZE[i]
                err_solve(r, J, LUr, pr, hh, n, m, er)
                error_norm = err_norm(er, Y, ynew, ATOL[ph], rtol, n)
            if error_norm > 1.0 or not np.isfinite(error_norm):
                if np.isfinite(error_norm):
                    fct = predict(h_abs, hold_l, error_norm, eold_l)
                    h_abs *= max(MIN_FACTOR, safety * fct)
                else:
                    h_abs *= 0.5
                lu_ok = False
                rejected = True
                if stats.shape[0] >= 13:
                    stats[11] += 1.0
                stats[2] += 1.0
                if ph < 2:
                    stats[6 + ph] += 1.0
                continue
            break
        recompute_jac = (n_iter > 2 and rate > 1e-3) or (n_rounds > 2 and rate > JAC_RATE)
        fac = predict(h_abs, hold_l, error_norm, eold_l)
        fac = min(MAX_FACTOR, safety * fac)
        if not recompute_jac and fac < 1.2:
            fac = 1.0
        else:
            lu_ok = False
        if t_new < t_end:
            h_next = h_abs * fac
        else:
            h_next = max(h_req, h_abs) * fac
        h_old = h_entry
        err_old = error_norm
        dense(Zs, n, Qd)
        stats[1] += 1.0
        ev_new = exitf(L, ph, t_new, ynew, P, Z) + offset
        crossing = ev_old >= 0.0 and ev_new <= 0.0 and not (ev_old == 0.0 and ev_new == 0.0)
        want_samples = ns < nsamp and samp_t[ns] <= t_new
        want_extra = ev_ph.shape[0] > 0 and t_new > ev_ctl[0]
        if crossing or want_samples or track or want_extra:
            ns, t_cut = after_step(L, ph, t, t_new, hh, Y, P, ZG, Qd, n, ev_old, ev_new, offset,   # noqa: F821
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
        else:
            for i in range(n):
                yprev[i] = Y[i]
                Y[i] = ynew[i]
                f[i] = Fs[2, i]
                for k in range(3):
                    Qp[i, k] = Qd[i, k]
            t_sol = t
            h_sol = hh
            have_sol = True
            t = t_new
            ev_old = ev_new
            h = h_next
            if offset > 0.0 and ev_new - offset > offset:
                # clear of its start band: the phase's event is its plain boundary again
                ev_old = ev_new - offset
                offset = 0.0
            if recompute_jac:
                if t < t_end:
                    jacobian(L, ph, t, Y, f, P, Z, ATOL[ph], jfac[ph], J, n, m, ytmp, f1, f2, stats)
                current_jac = True
            else:
                current_jac = False
    while ns < nsamp and samp_t[ns] <= t:
        record(L, ph, samp_t[ns], Y, P, ZG[ph], samp_obs, samp_Y, samp_pos, samp_ph, ns, o, pp)
        ns += 1
    return ph, t, h, ns, 0


@njit
def rebuild(L, ph, t0, hh, Y0, P, Z, n, m, J, LUr, pr, LUc, pc, Z0, Zs, Fs, W, dW, fr, fc, ytmp, scale, Qd,
            ynew, fresh):
    """Rebuild one Radau step [t0, t0+hh] from its start (Newton iterated to convergence): dense output
    Qd and end state ynew. ``fresh``: Jacobian and LU at (t0, Y0), otherwise the ones passed are reused."""
    st = np.zeros(8)
    ms = L[L_MAXSIZE]
    f = np.empty(ms)
    f1 = np.empty(ms)
    f2 = np.empty(ms)
    thr = np.empty(ms)
    fac = np.zeros(ms)
    ymax = 0.0
    for j in range(m):
        ymax = max(ymax, abs(Y0[j]))
    for j in range(ms):
        thr[j] = 1e-8 * ymax + 1e-300
    for j in range(m):
        scale[j] = 1.0 / (abs(Y0[j]) + thr[j])
    if fresh:
        rhs_(L, ph, t0, Y0, P, Z, f)
        jacobian(L, ph, t0, Y0, f, P, Z, thr, fac, J, n, m, ytmp, f1, f2, st)
        factor(J, hh, LUr, pr, LUc, pc, m)
    for i in range(3):
        for j in range(m):
            Z0[i, j] = 0.0
    newton(L, ph, t0, t0 + hh, Y0, hh, Z0, Zs, scale, 1e-14, LUr, pr, LUc, pc, P, Z, n, m,
           Fs, ytmp, W, dW, fr, fc, st, 60, True)
    dense(Zs, n, Qd)
    for i in range(n):
        ynew[i] = Y0[i] + Zs[2, i]


def refine(L, ph, t0, hh, Y0, P, ZG, which, ta, tb):
    """Like solver.dop853's ``refine``: maximum of observable ``which`` within one Radau step [t0, t0+hh]
    (the step's collocation polynomial rebuilt by Newton iterations to convergence, then golden section
    and both ends); a maximum on the step's right end is followed into one more step of the same size
    (same phase)."""
    n = size_(L, ph)
    m = max(n - L[L_NQ], 0)
    ms = L[L_MAXSIZE]
    J = np.zeros((ms, ms))
    LUr = np.zeros((ms, ms))
    LUc = np.zeros((ms, ms), dtype=np.complex128)
    pr = np.zeros(ms, dtype=np.int64)
    pc = np.zeros(ms, dtype=np.int64)
    Zs = np.zeros((3, ms))
    Z0 = np.zeros((3, ms))
    Fs = np.zeros((3, ms))
    W = np.zeros((3, ms))
    dW = np.zeros((3, ms))
    fr = np.zeros(ms)
    fc = np.zeros(ms, dtype=np.complex128)
    Qd = np.zeros((ms, 3))
    ytmp = np.empty(ms)
    scale = np.empty(ms)
    ynew = np.empty(ms)
    y = np.empty(ms)
    o = np.empty(8)
    Z = ZG[ph]
    rebuild(L, ph, t0, hh, Y0, P, Z, n, m, J, LUr, pr, LUc, pc, Z0, Zs, Fs, W, dW, fr, fc, ytmp, scale, Qd,
            ynew, True)
    best, tbest = peak_in_step(L, ph, t0, hh, Y0, Qd, n, P, ZG, which, ta, tb, y, o)      # noqa: F821
    full = abs((tb - t0) - hh) <= 1e-12 * abs(hh)
    if full and tbest >= tb - 1e-9 * (tb - ta):
        y1 = ynew.copy()
        rebuild(L, ph, tb, hh, y1, P, Z, n, m, J, LUr, pr, LUc, pc, Z0, Zs, Fs, W, dW, fr, fc, ytmp, scale,
                Qd, ynew, False)
        b2, t2 = golden(L, ph, tb, hh, y1, Qd, n, P, ZG, which, tb, tb + hh, y, o)      # noqa: F821
        if b2 > best:
            best = b2
    return best


_KERNEL = {}


def kernel() -> dict:
    """{'advance': ..., 'refine': ...} of Radau IIA (made on first use: importing this module compiles
    nothing)."""
    if not _KERNEL:
        per = for_method("Radau", interp)
        _KERNEL.update(specialize("Radau", (advance, refine), {**per}, {"advance": {}, "refine": {}}))
    return _KERNEL
