"""DOP853 with the linear part of each phase propagated exactly ("ExpDOP853", compiled).

For a linear network every phase holds a block of states whose equations are linear with constant
coefficients and a forcing that is a constant plus a sinusoid of the drive frequency:

* free phase: the network's states, ``y' = A_f y`` (the attraction acts on the tip only, so the free
  surface moves with its network alone);
* contact: the cantilever modes *and* the network, ``x' = M x + u0 + uc cos(w t) + us sin(w t)``
  (the probe held at the tip, the reaction linear in the states and the van der Waals force constant).

Over a step from t0 that block is ``x(t) = x_p(t) + sum_j V_j exp(lambda_j (t - t0)) W_j (x(t0) - x_p(t0))``
(eigenvectors V, W = V^-1 of the balanced matrix; the particular solution x_p of the forcing), which is
exact for any step size and any stiffness: a Maxwell arm of tau = 1e-10 s costs no small steps. DOP853
integrates the rest -- the free phase's cantilever modes under the attraction, whose gap reads the
exact surface, and every phase's quadratures -- with the exact block evaluated at its stage times,
its error norm over those components only. The dense output is DOP853's for them and the exact
propagator for the block, so events, samples and peaks are located on the exact block.

The kernel is solver.dop853's driver (its events, samples and restarts) with DOP853's step, dense output,
interpolant, error norm, step grid and step cap replaced by this module's (``kernel``), on the generic
sample (solver.generic), whose functions it calls directly.
A phase whose matrix is not safely diagonalisable (nearly defective eigenvectors, a propagator that
disagrees with a matrix exponential, a singular forcing solve) has no exact block: the caller then
uses Radau IIA, as before.
"""
from __future__ import annotations

import math

import numpy as np

from .dop853 import A, B, C, D, E3, E5, NS, method
from .generic import _core, _quadratures
from .kernel_api import L_NQ, njit
from .methods import EXP as METHOD  # noqa: F401 (the method's name)

COND_MAX = 1e6            # eigenvector condition number (balanced) above which a block is refused
PROPAGATOR_TOL = 1e-11    # |exp(M h) from the eigenvectors - expm(M h)| / scale at h = T/50 and T/2000
NSLOT = 32                # cached step sizes per phase (the exponentials at the 16 DOP853 nodes)


class Unavailable(Exception):
    """The phases have no safe exact block (the reason is the message)."""




@njit
def _xblk(ph, P):
    """(offset, first state, size, modal entries, Lawson entries) of phase ph's block."""
    b = int(P[40 + ph])
    return b, int(P[b]), int(P[b + 1]), int(P[b + 2]), int(P[b + 4])


@njit
def _xscr(P):
    """Scratch offsets: coefficients (re, im), xi (re, im), the block's deviation, per-component error sums
    (2 m), stage forces, and the cache of exp(lambda c_s h), its inverse and the drive's cos/sin(w c_s h) at
    the 16 DOP853 nodes (NSLOT step sizes per phase, direct-mapped; L doubles a slot)."""
    S = int(P[42])
    NE = int(P[S + 4])
    M = int(P[S + 5])
    oc = S + 10
    ox = oc + 2 * NE
    od = ox + 2 * NE
    oa = od + M
    of = oa + 2 * M
    oq = of + 16
    return S, NE, oc, ox, od, oa, of, oq, 64 * NE + 33


@njit
def _xes(b, m, e):
    """Offset of modal entry e of the block at b: lr, li, beta re, beta im, slot, nnz, then the nnz
    components it touches (idx), V re, V im, W re, W im over them (m places each)."""
    return b + 6 + 3 * m + e * (6 + 5 * m)


@njit
def _xslot(P, ph, h):
    """(tag, forward exp, inverse exp, drive trig) offsets of the cache slot of step size h in phase ph."""
    S, NE, oc, ox, od, oa, of, oq, LS = _xscr(P)
    k = int(-4.0 * math.log2(h) + 0.5) % NSLOT
    base = oq + (ph * NSLOT + k) * LS
    return base, base + 1, base + 1 + 32 * NE, base + 1 + 64 * NE


@njit
def _xquant(h, max_step):
    """Step sizes on the grid max_step 2^(-j/4) (rounded down): the propagator's exponentials at the
    DOP853 nodes are then cached by step size (_xprep)."""
    if h >= max_step:
        return max_step
    j = math.ceil(4.0 * math.log2(max_step / h))
    return max_step * 2.0 ** (-0.25 * j)


@njit
def _xq(h, max_step, min_step):
    if h <= 2.0 * min_step:
        return h
    return _xquant(h, max_step)


@njit
def _xprep(ph, P, t0, h):
    """Per step: cos/sin of the drive at t0, and the cache slot of (phase, h): exp(lambda c_s h), its
    inverse and cos/sin(w c_s h) at the 16 DOP853 nodes (filled when it holds another step size)."""
    b, lo, m, ne, nl = _xblk(ph, P)
    S, NE, oc, ox, od, oa, of, oq, LS = _xscr(P)
    tag, oe, oi, ot = _xslot(P, ph, h)
    P[S] = oi
    P[S + 1] = oe
    P[S + 9] = ot
    w = P[b + 3]
    if w != 0.0:
        P[S + 2] = np.cos(w * t0)
        P[S + 3] = np.sin(w * t0)
    if abs(P[tag] - h) <= 1e-13 * h:
        return
    P[tag] = h
    for k in range(16):
        x = C[k] * h
        if w != 0.0:
            P[ot + k] = np.cos(w * x)
            P[ot + 16 + k] = np.sin(w * x)
        for e in range(ne):
            q = _xes(b, m, e)
            a = P[q] * x
            li = P[q + 1] * x
            if a < -700.0:
                er = 0.0
                ei = 0.0
            else:
                g = np.exp(a)
                if li == 0.0:
                    er = g
                    ei = 0.0
                else:
                    er = g * np.cos(li)
                    ei = g * np.sin(li)
            P[oe + 32 * e + k] = er
            P[oe + 32 * e + 16 + k] = ei
            if e < nl:                       # exp(-lambda x) = conj(E) / |E|^2
                r2 = er * er + ei * ei
                P[oi + 32 * e + k] = er / r2
                P[oi + 32 * e + 16 + k] = -ei / r2


@njit
def _xcoef(ph, P, t0, y0):
    """The modal coefficients c = W (x(t0) - x_p(t0)) of the block, into P's scratch; xi = 0."""
    b, lo, m, ne, nl = _xblk(ph, P)
    if m == 0:
        return
    S, NE, oc, ox, od, oa, of, oq, LS = _xscr(P)
    w = P[b + 3]
    c = 1.0
    s = 0.0
    if w != 0.0:
        c = np.cos(w * t0)
        s = np.sin(w * t0)
    p = b + 6
    for i in range(m):
        P[od + i] = y0[lo + i] - (P[p + i] + P[p + m + i] * c + P[p + 2 * m + i] * s)
    for e in range(ne):
        q = _xes(b, m, e)
        nz = int(P[q + 5])
        ix = q + 6
        wr = ix + 3 * m
        wi = ix + 4 * m
        ar = 0.0
        ai = 0.0
        for r in range(nz):
            d = P[od + int(P[ix + r])]
            ar += P[wr + r] * d
            ai += P[wi + r] * d
        P[oc + e] = ar
        P[oc + NE + e] = ai
        P[ox + e] = 0.0
        P[ox + NE + e] = 0.0


@njit
def _xadd(P, b, m, NE, oc, ox, lo, er_, ei_, e, out):
    """out[lo:lo+m] += Re(V_e (er + i ei) (c_e + xi_e)) over the components entry e touches."""
    q = _xes(b, m, e)
    cr = P[oc + e] + P[ox + e]
    ci = P[oc + NE + e] + P[ox + NE + e]
    ar = er_ * cr - ei_ * ci
    ai = er_ * ci + ei_ * cr
    nz = int(P[q + 5])
    ix = q + 6
    vr = ix + m
    vi = ix + 2 * m
    for r in range(nz):
        out[lo + int(P[ix + r])] += P[vr + r] * ar - P[vi + r] * ai


@njit
def _xnode(ph, P, k, out):
    """The block at DOP853 node k of the current step (cached exponentials, xi in the scratch)."""
    b, lo, m, ne, nl = _xblk(ph, P)
    if m == 0:
        return
    S, NE, oc, ox, od, oa, of, oq, LS = _xscr(P)
    oe, ot = int(P[S + 1]), int(P[S + 9])
    p = b + 6
    if P[b + 3] != 0.0:
        c = P[S + 2] * P[ot + k] - P[S + 3] * P[ot + 16 + k]
        s = P[S + 3] * P[ot + k] + P[S + 2] * P[ot + 16 + k]
        for i in range(m):
            out[lo + i] = P[p + i] + P[p + m + i] * c + P[p + 2 * m + i] * s
    else:
        for i in range(m):
            out[lo + i] = P[p + i]
    for e in range(ne):
        _xadd(P, b, m, NE, oc, ox, lo, P[oe + 32 * e + k], P[oe + 32 * e + 16 + k], e, out)


@njit
def _xat(ph, P, t0, s, out):
    """The block at any time s of the step from t0 (coefficients and xi in the scratch)."""
    b, lo, m, ne, nl = _xblk(ph, P)
    if m == 0:
        return
    S, NE, oc, ox, od, oa, of, oq, LS = _xscr(P)
    w = P[b + 3]
    p = b + 6
    if w != 0.0:
        c = np.cos(w * s)
        sn = np.sin(w * s)
        for i in range(m):
            out[lo + i] = P[p + i] + P[p + m + i] * c + P[p + 2 * m + i] * sn
    else:
        for i in range(m):
            out[lo + i] = P[p + i]
    dt = s - t0
    for e in range(ne):
        q = _xes(b, m, e)
        a = P[q] * dt
        if a < -700.0:
            continue
        g = np.exp(a)
        li = P[q + 1] * dt
        if li == 0.0:
            _xadd(P, b, m, NE, oc, ox, lo, g, 0.0, e, out)
        else:
            _xadd(P, b, m, NE, oc, ox, lo, g * np.cos(li), g * np.sin(li), e, out)


@njit
def _xxi(P, b, m, nl, NE, ox, of, oi, row, ncol, h):
    """xi_e = h beta_e sum_j row[j] exp(-lambda_e c_j h) F_j for the Lawson entries (row: a Butcher row)."""
    for e in range(nl):
        q = _xes(b, m, e)
        sr = 0.0
        si = 0.0
        for j in range(ncol):
            a = row[j]
            if a != 0.0:
                fa = a * P[of + j]
                sr += fa * P[oi + 32 * e + j]
                si += fa * P[oi + 32 * e + 16 + j]
        br = P[q + 2]
        bi = P[q + 3]
        P[ox + e] = h * (br * sr - bi * si)
        P[ox + NE + e] = h * (br * si + bi * sr)


@njit
def _xrhs(ph, t, c, s, Y, P, out):
    """The quadratures' rates into out (the modes and the network are in the block: no rates needed for
    them); returns F_ts. c, s: cos/sin of the drive at t."""
    nm = int(P[16])
    nnet = int(P[18]) if ph == 0 else int(P[19])
    if int(P[15]) != 0:
        nnet = 0
    Fts, Rc, xs, zt, gap, fv, ind, vt, pd, rate = _core(ph, t, Y, P, out, 2 * nm, False, c, s)
    _quadratures(ph, Y, P, out, 2 * nm + nnet, nm, c, s, 0.0, 0.0, Fts, zt, vt, pd, fv, rate)   # solver.generic
    return Fts


@njit
def _xcs(P, b, S, ot, k, t):
    """cos/sin of the drive at node k (from the step's cache), or computed when the block is unforced."""
    if P[b + 3] != 0.0:
        return (P[S + 2] * P[ot + k] - P[S + 3] * P[ot + 16 + k],
                P[S + 3] * P[ot + k] + P[S + 2] * P[ot + 16 + k])
    return np.cos(P[0] * t), np.sin(P[0] * t)


@njit
def _xcap(ph, P, n, hh, min_step, max_step):
    """The template's step cap after a step that grew a little into a rejection (a lightly damped mode at
    DOP853's stability limit). Here the modes are propagated exactly, or in Lawson form: no cap (it would
    hold the steps at the size of a transient, e.g. the one that starts a phase, or of the attraction's
    steep part near the surface, for hundreds of steps)."""
    b, lo, m, ne, nl = _xblk(ph, P)
    if lo == 0 and m > 0 and m >= 2 * int(P[16]):
        return max_step
    return max(0.9 * hh, min_step)


@njit
def step(L, ph, t, y, f, h, P, ZG, K, n, ynew, tmp):
    # DOP853 on the components outside the block and on the Lawson variables xi; the block evaluated at the
    # stage times from its propagator
    b, lo, m, ne, nl = _xblk(ph, P)
    hi = lo + m
    S, NE, oc, ox, od, oa, of, oq, LS = _xscr(P)
    _xprep(ph, P, t, h)
    oi, ot = int(P[S]), int(P[S + 9])
    _xcoef(ph, P, t, y)
    nd = n - L[L_NQ]
    if P[S + 6] == t and P[S + 7] == ph and P[S + 8] == y[0]:
        # the end of the last step (FSAL): F_ts and the quadratures' rates
        P[of] = P[of + 12]
        for i in range(n):
            K[0, i] = f[i]
    else:
        c0, s0 = _xcs(P, b, S, ot, 0, t)
        P[of] = _xrhs(ph, t, c0, s0, y, P, tmp)
        for i in range(n):
            K[0, i] = tmp[i] if i >= nd else f[i]
    for s in range(1, NS + 1):
        if s < NS:
            for i in range(nd):
                if i >= lo and i < hi:
                    continue
                acc = 0.0
                for j in range(s):
                    acc += K[j, i] * A[s, j]
                tmp[i] = y[i] + h * acc
            if nl > 0:
                _xxi(P, b, m, nl, NE, ox, of, oi, A[s], s, h)
            _xnode(ph, P, s, tmp)
            arg = tmp
        else:
            for i in range(n):
                if i >= lo and i < hi:
                    continue
                acc = 0.0
                for j in range(NS):
                    acc += K[j, i] * B[j]
                ynew[i] = y[i] + h * acc
            if nl > 0:
                _xxi(P, b, m, nl, NE, ox, of, oi, B, NS, h)
            _xnode(ph, P, s, ynew)
            arg = ynew
        ts = t + C[s] * h
        cs, sn = _xcs(P, b, S, ot, s, ts)
        P[of + s] = _xrhs(ph, ts, cs, sn, arg, P, K[s])
    P[S + 6] = t + h
    P[S + 7] = ph
    P[S + 8] = ynew[0]


@njit
def error_norm(L, ph, P, K, h, y, ynew, n, rtol, atol):
    # DOP853's norm over the integrated components (the exact part of the block has atol = inf); the
    # Lawson modes' error is that of xi carried to t + h by the propagator: Re(V_e G_e) summed over e,
    # G_e = exp(lambda_e h) beta_e sum_j E_j exp(-lambda_e c_j h) F_j
    b, lo, m, ne, nl = _xblk(ph, P)
    S, NE, oc, ox, od, oa, of, oq, LS = _xscr(P)
    oe, oi = int(P[S + 1]), int(P[S])
    hi = lo + m
    for i in range(2 * m):
        P[oa + i] = 0.0
    for e in range(nl):
        q = _xes(b, m, e)
        s5r = 0.0
        s5i = 0.0
        s3r = 0.0
        s3i = 0.0
        for j in range(NS + 1):
            fr = P[of + j] * P[oi + 32 * e + j]
            fi = P[of + j] * P[oi + 32 * e + 16 + j]
            s5r += E5[j] * fr
            s5i += E5[j] * fi
            s3r += E3[j] * fr
            s3i += E3[j] * fi
        br = P[q + 2]
        bi = P[q + 3]
        er = P[oe + 32 * e + NS]
        ei = P[oe + 32 * e + 16 + NS]
        gr = er * br - ei * bi
        gi = er * bi + ei * br
        g5r = gr * s5r - gi * s5i
        g5i = gr * s5i + gi * s5r
        g3r = gr * s3r - gi * s3i
        g3i = gr * s3i + gi * s3r
        nz = int(P[q + 5])
        ix = q + 6
        for r in range(nz):
            i = int(P[ix + r])
            vr = P[ix + m + r]
            vi = P[ix + 2 * m + r]
            P[oa + i] += vr * g5r - vi * g5i
            P[oa + m + i] += vr * g3r - vi * g3i
    e5 = 0.0
    e3 = 0.0
    nd = n - L[L_NQ]
    cnt = 0
    for i in range(n):
        if atol[i] == np.inf:
            continue
        cnt += 1
        sc = atol[i] + max(abs(y[i]), abs(ynew[i])) * rtol if i < nd else atol[i]
        if i >= lo and i < hi:
            a5 = P[oa + i - lo]
            a3 = P[oa + m + i - lo]
        else:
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
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * max(cnt, 1))


@njit
def dense(L, ph, t, y, ynew, h, P, ZG, K, n, F, tmp):
    b, lo, m, ne, nl = _xblk(ph, P)
    hi = lo + m
    S, NE, oc, ox, od, oa, of, oq, LS = _xscr(P)
    _xprep(ph, P, t, h)
    oi, ot = int(P[S]), int(P[S + 9])
    _xcoef(ph, P, t, y)
    nd = n - L[L_NQ]
    for s in range(NS + 1, 16):
        for i in range(nd):
            if i >= lo and i < hi:
                continue
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * A[s, j]
            tmp[i] = y[i] + h * acc
        if nl > 0:
            _xxi(P, b, m, nl, NE, ox, of, oi, A[s], s, h)
        _xnode(ph, P, s, tmp)
        ts = t + C[s] * h
        cs, sn = _xcs(P, b, S, ot, s, ts)
        P[of + s] = _xrhs(ph, ts, cs, sn, tmp, P, K[s])
    for i in range(n):
        if i >= lo and i < hi:
            continue
        dy = ynew[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[NS, i] + K[0, i])
        for r in range(4):
            acc = 0.0
            for j in range(16):
                acc += D[r, j] * K[j, i]
            F[3 + r, i] = h * acc
    # the Lawson variables xi_e (xi = 0 at t): DOP853's continuous extension of their stage rates
    # beta_e exp(-lambda_e c_j h) F_j, complex, into the columns slot_e (re) and slot_e + 1 (im)
    for e in range(nl):
        q = _xes(b, m, e)
        br = P[q + 2]
        bi = P[q + 3]
        slot = int(P[q + 4])
        for c in range(7):
            F[c, slot] = 0.0
            F[c, slot + 1] = 0.0
        for j in range(16):
            fr = P[of + j] * P[oi + 32 * e + j]
            fi = P[of + j] * P[oi + 32 * e + 16 + j]
            kr = h * (br * fr - bi * fi)
            ki = h * (br * fi + bi * fr)
            if j < NS:
                F[0, slot] += B[j] * kr
                F[0, slot + 1] += B[j] * ki
            if j == 0:
                F[1, slot] += kr
                F[1, slot + 1] += ki
                F[2, slot] -= kr
                F[2, slot + 1] -= ki
            if j == NS:
                F[2, slot] -= kr
                F[2, slot + 1] -= ki
            for r in range(4):
                F[3 + r, slot] += D[r, j] * kr
                F[3 + r, slot + 1] += D[r, j] * ki
        F[1, slot] -= F[0, slot]
        F[1, slot + 1] -= F[0, slot + 1]
        F[2, slot] += 2.0 * F[0, slot]
        F[2, slot + 1] += 2.0 * F[0, slot + 1]


@njit
def _xpoly(F, col, x):
    v = 0.0
    for k in range(7):
        v += F[6 - k, col]
        if k % 2 == 0:
            v *= x
        else:
            v *= 1.0 - x
    return v


@njit
def _xinterp(ph, P, t0, h, y0, F, n, s, out):
    # DOP853's continuous extension outside the block; inside it the propagator, with the Lawson variables
    # xi from their continuous extension
    b, lo, m, ne, nl = _xblk(ph, P)
    hi = lo + m
    S, NE, oc, ox, od, oa, of, oq, LS = _xscr(P)
    x = (s - t0) / h
    for i in range(n):
        if i >= lo and i < hi:
            continue
        out[i] = _xpoly(F, i, x) + y0[i]
    _xcoef(ph, P, t0, y0)
    for e in range(nl):
        slot = int(P[_xes(b, m, e) + 4])
        P[ox + e] = _xpoly(F, slot, x)
        P[ox + NE + e] = _xpoly(F, slot + 1, x)
    _xat(ph, P, t0, s, out)


# ---------------------------------------------------------------------------------------- exact blocks
def _offsets(P):
    from .generic_data import ORDER
    return {key: int(P[26 + i]) for i, key in enumerate(ORDER)}


def _linear_forms(P):
    """Each phase's block of a packed generic-kernel P: (lo, m, subs) with the block's states lo..lo+m-1 and
    its diagonal sub-blocks subs = [(idx, M, u0, uc, us, b)]: the states lo + idx obey
    x' = M x + u0 + uc cos(w t) + us sin(w t) + b F_ts(t), b None where F_ts does not enter (docs: this module).

    Linear network: free, the modes (each its own 2x2 sub-block, F_ts = the attraction entering through b:
    Lawson) and the network (autonomous); contact, modes and network coupled, all linear (b None).
    Static law: the modes in both phases, F_ts (attraction, Hertz, damping) through b."""
    nm, prescribed = int(P[16]), int(P[17]) == 1
    w, F1, zc, HR6, a0, Ap = (float(P[i]) for i in range(6))
    modes = []
    for i in range(nm):
        k, wi, Q = float(P[6 + 3 * i]), float(P[7 + 3 * i]), float(P[8 + 3 * i])
        g = wi * wi / k
        M = np.array([[0.0, 1.0], [-wi * wi, -wi / Q]])
        uc = np.array([0.0, g * F1 if i == 0 else 0.0])
        modes.append((np.array([i, nm + i]), M, np.zeros(2), uc, np.zeros(2), np.array([0.0, g])))
    if int(P[15]) != 0:                          # static law: no network
        return [(0, 2 * nm, modes), (0, 2 * nm, modes)]
    off = _offsets(P)
    nf, nc = int(P[18]), int(P[19])
    Af = P[off["Af"]:off["Af"] + nf * nf].reshape(nf, nf)
    Ac = P[off["Ac"]:off["Ac"] + nc * nc].reshape(nc, nc)
    Bc = P[off["Bc"]:off["Bc"] + 2 * nc].reshape(nc, 2)
    rc = P[off["rc"]:off["rc"] + nc]
    rcu = P[off["rcu"]:off["rcu"] + 2]
    o = 2 * nm
    net = (o + np.arange(nf), Af.copy(), np.zeros(nf), np.zeros(nf), np.zeros(nf), None)
    free = (0, o + nf, modes + ([net] if nf else []))
    fv = -HR6 / (a0 * a0)
    if prescribed:
        # z_tip = z_c + A sin(w t), v_tip = A w cos(w t)
        return [free, (0, nc, [(np.arange(nc), Ac.copy(), Bc[:, 0] * zc, Bc[:, 1] * Ap * w, Bc[:, 0] * Ap, None)])]
    m = o + nc
    M = np.zeros((m, m))
    u0, uc, us = np.zeros(m), np.zeros(m), np.zeros(m)
    for i in range(nm):
        k, wi, Q = float(P[6 + 3 * i]), float(P[7 + 3 * i]), float(P[8 + 3 * i])
        g = wi * wi / k
        M[i, nm + i] = 1.0
        M[nm + i, :nm] = g * rcu[0]
        M[nm + i, nm:o] = g * rcu[1]
        M[nm + i, o:] = g * rc
        M[nm + i, i] -= wi * wi
        M[nm + i, nm + i] -= wi / Q
        u0[nm + i] = g * (rcu[0] * zc + fv)
        if i == 0:
            uc[nm + i] = g * F1
    M[o:, :nm] = Bc[:, :1]
    M[o:, nm:o] = Bc[:, 1:2]
    M[o:, o:] = Ac
    u0[o:] = Bc[:, 0] * zc
    return [free, (0, m, [(np.arange(m), M, u0, uc, us, None)])]


def _modal(M, u0, uc, us, w, period):
    """Eigen-decomposition (balanced) and particular solution of x' = M x + u0 + uc cos + us sin, checked:
    (lam, V, W, p0, pc, ps) or Unavailable."""
    from scipy.linalg import expm, matrix_balance
    m = M.shape[0]
    Mb, D = matrix_balance(M, permute=False, separate=True)
    d = D[0]
    if not np.all(np.isfinite(Mb)):
        raise Unavailable("non-finite matrix")
    lam, Vb = np.linalg.eig(Mb)
    cond = np.linalg.cond(Vb)
    if not np.isfinite(cond) or cond > COND_MAX:
        raise Unavailable(f"eigenvectors nearly dependent (condition {cond:.3g})")
    Wb = np.linalg.inv(Vb)
    for h in (period / 50, period / 2000):
        E = (Vb * np.exp(lam * h)) @ Wb
        ref = expm(Mb * h)
        err = np.max(np.abs(E - ref)) / max(np.max(np.abs(ref)), 1.0)
        if not err <= PROPAGATOR_TOL:
            raise Unavailable(f"the modal propagator disagrees with expm by {err:.2g}")
    p0, pc, ps = np.zeros(m), np.zeros(m), np.zeros(m)
    if np.any(u0) or np.any(uc) or np.any(us):
        try:
            p0 = np.linalg.solve(M, -u0) if np.any(u0) else p0
            Z = np.linalg.solve(1j * w * np.eye(m) - M, uc - 1j * us)
        except np.linalg.LinAlgError:
            raise Unavailable("singular forcing solve") from None
        scale = max(np.max(np.abs(u0)), np.max(np.abs(uc)), np.max(np.abs(us)))
        res = max(np.max(np.abs(M @ p0 + u0)), np.max(np.abs((1j * w * np.eye(m) - M) @ Z - (uc - 1j * us))))
        if not np.all(np.isfinite(Z)) or not np.all(np.isfinite(p0)) or res > 1e-8 * scale:
            raise Unavailable("inaccurate particular solution")
        pc, ps = Z.real, -Z.imag
    return lam, d[:, None] * Vb, Wb / d[None, :], p0, pc, ps


def _block(lo, m, subs, w, period, slots):
    """One phase's packed block: [lo, m, ne, w, nl, 0, p0, pc, ps, entries x ne], an entry (lr, li, beta re,
    beta im, slot, nnz, the nnz components it touches, V re, V im, W re, W im over them; m places each) per
    real eigenvalue and per conjugate pair (V doubled), the ``nl`` Lawson entries (F_ts enters, beta = W b)
    first, each with the two columns (slot, slot + 1) of the integrator's arrays that carry its variable xi;
    ``slots`` columns are available."""
    if m == 0:
        return np.array([lo, 0, 0, 0.0, 0, 0])
    p0, pc, ps = np.zeros(m), np.zeros(m), np.zeros(m)
    lawson, plain = [], []
    forced = False
    for idx, M, u0, uc, us, b in subs:
        lam, V, W, q0, qc, qs = _modal(M, u0, uc, us, w, period)
        forced |= bool(np.any(u0) or np.any(uc) or np.any(us))
        p0[idx], pc[idx], ps[idx] = q0, qc, qs
        for j in range(len(lam)):
            if lam[j].imag < 0.0:
                continue
            pair = lam[j].imag > 0.0
            V_, W_ = V[:, j] * (2.0 if pair else 1.0), W[j]
            beta = complex(W[j] @ b) if b is not None else 0j
            if not pair:
                V_, W_, beta = V_.real + 0j, W_.real + 0j, complex(beta.real)
            row = {"lr": lam[j].real, "li": lam[j].imag if pair else 0.0, "idx": np.asarray(idx), "V": V_, "W": W_,
                   "beta": beta}
            (lawson if b is not None else plain).append(row)
    if 2 * len(lawson) > slots:
        raise Unavailable("too many Lawson variables (an overdamped mode)")

    def entry(r, slot):
        pad = lambda v: np.concatenate([v, np.zeros(m - len(v))])
        return np.concatenate([[r["lr"], r["li"], r["beta"].real, r["beta"].imag, slot, len(r["idx"])],
                               pad(r["idx"].astype(float)), pad(r["V"].real), pad(r["V"].imag), pad(r["W"].real),
                               pad(r["W"].imag)])
    rows = [entry(r, 2 * k) for k, r in enumerate(lawson)] + [entry(r, 0) for r in plain]
    return np.concatenate([[lo, m, len(rows), w if forced else 0.0, len(lawson), 0.0], p0, pc, ps] + rows)


def blocks(P, period):
    """(X0, X1, scratch): the packed blocks of the free and contact phase of a generic-kernel P."""
    w = float(P[0])
    nm = int(P[16])
    out = [_block(lo, m, subs, w, period, 2 * nm) for lo, m, subs in _linear_forms(P)]
    NE = max(int(b[2]) for b in out)
    M = max(int(b[1]) for b in out)
    scratch = np.zeros(10 + 4 * NE + 3 * M + 16 + 2 * NSLOT * (64 * NE + 33))
    scratch[4], scratch[5] = NE, M
    scratch[6] = np.nan                       # no step yet (FSAL key)
    return out[0], out[1], scratch


_PACKED = {}              # (generic P, period) -> packed P: the blocks' eigen-decompositions and expm checks are
_PACKED_MAX = 16          # done once per scene (its runs, the method check before the stepper), not per stepper


def pack(P, period):
    """The generic kernel's P with the blocks and the scratch appended (offsets in the X0/X1/XS slots); a fresh
    copy per call (the kernel writes its scratch)."""
    P = np.asarray(P, dtype=float)
    key = (P.tobytes(), float(period))
    if key not in _PACKED:
        if len(_PACKED) >= _PACKED_MAX:
            _PACKED.pop(next(iter(_PACKED)))
        _PACKED[key] = _pack(P, period)
    return _PACKED[key].copy()


def _pack(P, period):
    X0, X1, scratch = blocks(P, period)
    base = P.size
    from .generic_data import ORDER
    out = np.concatenate([P, X0, X1, scratch])
    out[26 + ORDER.index("X0")] = base
    out[26 + ORDER.index("X1")] = base + X0.size
    out[26 + ORDER.index("XS")] = base + X0.size + X1.size
    return out


def exact_ranges(P):
    """[(lo, m, nl)] of each phase's block in a P packed by :func:`pack`."""
    out = []
    for ph in (0, 1):
        b = int(P[40 + ph])
        out.append((int(P[b]), int(P[b + 1]), int(P[b + 4])))
    return out


def exact_components(P, n_modes):
    """Per phase, the state indices without truncation error (the block's, less the Lawson modes)."""
    out = []
    for lo, m, nl in exact_ranges(P):
        idx = np.arange(lo, lo + m)
        if nl:
            idx = idx[idx >= 2 * n_modes]
        out.append(idx)
    return out


def check(model, machine, fast_modes=False):
    """Build the blocks of a tip scene (a linear network or a static law) as CompiledStepper would (raises
    Unavailable with the reason)."""
    from .generic_data import linear_data, pack as pack_generic, reduce_stiff
    data = None
    if not model.spec.is_static:
        data = linear_data(model)
        if data is None:
            raise Unavailable("not a linear network")
        if fast_modes:
            data, _ = reduce_stiff(data, machine.period)
    scene = machine.scene
    return pack(pack_generic(model, machine.P, scene.n, scene.prescribed, data, bimodal=getattr(scene, 'bimodal', False)),
                machine.period)


_KERNEL = []


def kernel() -> dict:
    """{'advance': ..., 'refine': ...} of ExpDOP853: solver.dop853's driver with this module's method."""
    if not _KERNEL:
        _KERNEL.append(method(METHOD, step, error_norm, dense, _xinterp, _xq, _xcap))
    return _KERNEL[0]
