"""The generic sample: every *linear* network and both static sample laws, as data.

A linear network's phases are fully described by matrices (ydot = A y + B w, reaction R = r.y + r_w.w,
dashpot power a quadratic form, node positions and the state maps between phases). They are packed into
the runtime parameter vector P after the scene's own entries (solver.generic_data.pack), so these
functions -- compiled once per machine, like the integrators -- run maxwell, kelvin_voigt, sls, wiechert,
nafion, burgers, any user-defined linear network, dmt_garcia and dmt_gotsmann, with one or two driven
modes, and a sweep over model parameters recompiles nothing. They are written by hand, independently of
the sympy-generated scene code that the scipy path runs, so comparing the two paths cross-checks both.
The integrators call them through their C entry points (``layout``: the layout array L of a run).
"""
from __future__ import annotations

import numpy as np

from .generic_data import I_BIMODAL, I_NQ
from .kernel_api import LAY, entry_points, njit



















@njit
def _off(P, k):
    return int(P[26 + k])


@njit
def _tipcs(Y, P, c, s):
    """Tip position and velocity, given c = cos(w t), s = sin(w t). (The drive's trigonometry is
    computed once per evaluation by the caller: LLVM speculates cos/sin out of a branch, so a
    branch that computed them here would cost them at every call, prescribed or not.)"""
    nm = int(P[16])
    if int(P[17]) == 1:
        return P[2] + P[5] * s, P[5] * P[0] * c
    z = P[2]
    v = 0.0
    for i in range(nm):
        z += Y[i]
        v += Y[nm + i]
    return z, v


@njit
def _tip(t, Y, P):
    w = P[0]
    return _tipcs(Y, P, np.cos(w * t), np.sin(w * t))


@njit
def _core(ph, t, Y, P, dy, odd, write, c, s):
    """Network/sample part. Writes the network state rates into dy[odd:] when ``write`` and returns
    (F_ts, R_c, x_s, z_tip, gap, F_vdw, indentation, v_tip, p_dash, xs_rate) — no allocation."""
    nm = int(P[16])
    kind = int(P[15])
    zt, vt = _tipcs(Y, P, c, s)
    HR6 = P[3]
    a0 = P[4]
    o = 2 * nm
    if kind == 0:
        nf = int(P[18])
        nc = int(P[19])
        if ph == 0:
            Af, cf, Qf = _off(P, 0), _off(P, 1), _off(P, 2)
            xs = 0.0
            for i in range(nf):
                xs += P[cf + i] * Y[o + i]
            rate = 0.0
            pd = 0.0
            for i in range(nf):
                acc = 0.0
                qa = 0.0
                for j in range(nf):
                    acc += P[Af + i * nf + j] * Y[o + j]
                    qa += P[Qf + i * nf + j] * Y[o + j]
                if write:
                    dy[odd + i] = acc
                rate += P[cf + i] * acc
                pd += Y[o + i] * qa
            g = zt - xs
            d = g + a0
            fv = -HR6 / (d * d)
            return fv, 0.0, xs, zt, g, fv, -xs, vt, pd, rate
        else:
            Ac, Bc, rc, rcu, Qc = _off(P, 4), _off(P, 5), _off(P, 6), _off(P, 7), _off(P, 8)
            R = P[rcu] * zt + P[rcu + 1] * vt
            for i in range(nc):
                acc = P[Bc + 2 * i] * zt + P[Bc + 2 * i + 1] * vt
                for j in range(nc):
                    acc += P[Ac + i * nc + j] * Y[o + j]
                if write:
                    dy[odd + i] = acc
                R += P[rc + i] * Y[o + i]
            m = nc + 2
            pd = 0.0
            for i in range(m):
                xi = Y[o + i] if i < nc else (zt if i == nc else vt)
                acc = 0.0
                for j in range(m):
                    xj = Y[o + j] if j < nc else (zt if j == nc else vt)
                    acc += P[Qc + i * m + j] * xj
                pd += xi * acc
            fv = -HR6 / (a0 * a0)
            return R + fv, R, zt, zt, 0.0, fv, -zt, vt, pd, vt
    else:
        Ered, Rl, eta, g0, z0 = P[21], P[22], P[23], P[24], P[25]
        g = zt
        if ph == 0:
            d = g + a0
            fv = -HR6 / (d * d)
            frep = 0.0
            delta = 0.0
        else:
            fv = -HR6 / (a0 * a0)
            delta = max(-g, 0.0)
            frep = Ered * delta * np.sqrt(delta)
        if kind == 1:
            fd = -eta * np.sqrt(Rl * delta) * vt if ph == 1 else 0.0
        else:
            fd = -g0 * np.exp(-(g + a0) / z0) * vt
        Rc = frep + fd if ph == 1 else 0.0
        return fv + frep + fd, Rc, 0.0, zt, g, fv, delta, vt, -fd * vt, 0.0


@njit
def _quadratures(ph, Y, P, out, q, nm, c, s, c2, s2, Fts, zt, vt, pd, fv, rate):
    """The quadratures' rates (afm.scene.QUADRATURES, with a bimodal drive QUADRATURES_2 too) into out[q:];
    c, s: cos/sin of mode 1's drive, c2, s2: of mode 2's (bimodal). Shared by rhs_ph and
    ExpDOP853's exact right-hand side."""
    if nm > 0:
        z1 = Y[0]
        v1 = Y[nm]
    else:
        z1 = zt - P[2]
        v1 = 0.0
    out[q + 0] = z1 * c
    out[q + 1] = z1 * s
    out[q + 2] = -Fts * vt
    out[q + 3] = pd
    out[q + 4] = -fv * rate
    out[q + 5] = Fts * z1
    out[q + 6] = 1.0 if ph == 1 else 0.0
    if nm > 0:
        out[q + 7] = -Fts * v1
        out[q + 8] = P[1] * c * v1
        out[q + 9] = (P[6] / (P[7] * P[8])) * v1 * v1
    else:
        out[q + 7] = 0.0
        out[q + 8] = 0.0
        out[q + 9] = 0.0
    if P[I_BIMODAL] != 0.0:
        # mode 2 against its own drive (scene.QUADRATURES_2): I2, K2, virial2, W_ts_mode2, W_drive2, W_damp2
        z2 = Y[1]
        v2 = Y[nm + 1]
        out[q + 10] = z2 * c2
        out[q + 11] = z2 * s2
        out[q + 12] = Fts * z2
        out[q + 13] = -Fts * v2
        out[q + 14] = P[44] * c2 * v2
        out[q + 15] = (P[9] / (P[10] * P[11])) * v2 * v2


@njit
def rhs_ph(ph, t, Y, P, ZG, out):
    """The phase's rates: cantilever modes, network states, quadratures."""
    nm = int(P[16])
    nnet = int(P[18]) if ph == 0 else int(P[19])
    if int(P[15]) != 0:
        nnet = 0
    w = P[0]
    c = np.cos(w * t)
    s = np.sin(w * t)
    c2 = 0.0
    s2 = 0.0
    if P[I_BIMODAL] != 0.0:
        c2 = np.cos(P[43] * t)
        s2 = np.sin(P[43] * t)
    Fts, Rc, xs, zt, gap, fv, ind, vt, pd, rate = _core(ph, t, Y, P, out, 2 * nm, True, c, s)
    for i in range(nm):
        k = P[6 + 3 * i]
        wi = P[7 + 3 * i]
        Q = P[8 + 3 * i]
        drive = P[1] * c if i == 0 else 0.0
        if i == 1 and P[I_BIMODAL] != 0.0:
            drive = P[44] * c2
        out[i] = Y[nm + i]
        out[nm + i] = wi * wi * (drive + Fts) / k - wi * wi * Y[i] - (wi / Q) * Y[nm + i]
    _quadratures(ph, Y, P, out, 2 * nm + nnet, nm, c, s, c2, s2, Fts, zt, vt, pd, fv, rate)
    return out


@njit
def _core_obs(ph, t, Y, P, out):
    """_core compiled once for the observables and the event function (off the stage loop, so not inlined:
    one copy of it to compile instead of two)."""
    return _core(ph, t, Y, P, out, 0, False, np.cos(P[0] * t), np.sin(P[0] * t))


@njit
def obs_ph(ph, t, Y, P, ZG, out):
    Fts, Rc, xs, zt, gap, fv, ind, vt, pd, rate = _core_obs(ph, t, Y, P, out)
    out[0] = Fts
    out[1] = Rc
    out[2] = xs
    out[3] = zt
    out[4] = gap
    out[5] = fv
    out[6] = ind
    out[7] = vt
    return out


@njit
def event_ph(ph, t, Y, P, ZG):
    Fts, Rc, xs, zt, gap, fv, ind, vt, pd, rate = _core_obs(ph, t, Y, P, Y)
    if int(P[15]) == 0 and ph == 1:
        return Rc
    return gap


@njit
def pos_ph(ph, t, Y, P, ZG, out):
    nn = int(P[20])
    if nn == 0 or int(P[15]) != 0:
        return out
    nm = int(P[16])
    o = 2 * nm
    if ph == 0:
        nf = int(P[18])
        Pf = _off(P, 3)
        for a in range(nn):
            acc = 0.0
            for j in range(nf):
                acc += P[Pf + a * nf + j] * Y[o + j]
            out[a] = acc
    else:
        nc = int(P[19])
        Pc = _off(P, 9)
        zt, vt = _tip(t, Y, P)
        m = nc + 2
        for a in range(nn):
            acc = P[Pc + a * m + nc] * zt + P[Pc + a * m + nc + 1] * vt
            for j in range(nc):
                acc += P[Pc + a * m + j] * Y[o + j]
            out[a] = acc
    return out


@njit
def startband_ph(ph, P, ZG):
    """Quasi-static fast modes: entering the free phase, the surface has been moved by the jump
    ZG[0] (the fast modes' relaxation, resolved in reality within their time while the tip moves
    on); a start gap within that of zero is the boundary, not an exit."""
    if int(P[15]) == 0 and ph == 0:
        return abs(ZG[0])
    return 0.0


@njit
def switch_ph(ph, t, Y, P, ZG):
    nm = int(P[16])
    o = 2 * nm
    if int(P[15]) != 0:
        return 1 - ph
    nf = int(P[18])
    nc = int(P[19])
    nn = int(P[20])
    pos = np.empty(max(nn, 1))
    pos_ph(ph, t, Y, P, ZG[ph], pos)
    nold = nf if ph == 0 else nc
    nnew = nc if ph == 0 else nf
    q = Y[o + nold:o + nold + int(P[I_NQ])].copy()
    S = _off(P, 11) if ph == 0 else _off(P, 10)
    for i in range(nnew):
        acc = 0.0
        for a in range(nn):
            acc += P[S + i * nn + a] * pos[a]
        Y[o + i] = acc
    for i in range(int(P[I_NQ])):
        Y[o + nnew + i] = q[i]
    if ph == 1:
        # quasi-static fast modes (else Jd, Jq are zero): entering the free phase they relax at once,
        # moving the surface by dx = Jd.pos (the start band of the free phase, see startband_) and
        # dissipating pos.Jq.pos in their dashpots; the van der Waals work over that move (gap ~ 0,
        # force -H R / (6 a0^2)) is added to W_vdw
        Jd, Jq = _off(P, 12), _off(P, 13)
        dx = 0.0
        ed = 0.0
        for a in range(nn):
            dx += P[Jd + a] * pos[a]
            acc = 0.0
            for b in range(nn):
                acc += P[Jq + a * nn + b] * pos[b]
            ed += pos[a] * acc
        Y[o + nnew + 3] += ed
        Y[o + nnew + 4] += P[3] / (P[4] * P[4]) * dx
        ZG[0, 0] = dx
    return 1 - ph


SAMPLE = {"rhs_ph": rhs_ph, "obs_ph": obs_ph, "pos_ph": pos_ph, "event_ph": event_ph, "switch_ph": switch_ph,
          "startband_ph": startband_ph}


def layout(P) -> np.ndarray:
    """The layout array L of a run of the generic sample with parameters P (solver.kernel_api.LAY)."""
    nm, kind = int(P[16]), int(P[15])
    nq = int(P[I_NQ])
    sizes = [2 * nm + int(P[18]) + nq, 2 * nm + int(P[19]) + nq]
    L = np.zeros(LAY.HEADER + 2 * LAY.PER_PHASE, dtype=np.int64)
    L[:6] = entry_points("generic", SAMPLE)
    L[LAY.NPH], L[LAY.MAXSIZE], L[LAY.NMODE2], L[LAY.NNODES], L[LAY.NQ], L[LAY.ZCOL] = \
        2, max(sizes), 2 * nm, int(P[20]), nq, 1
    for ph in (0, 1):
        L[LAY.HEADER + 4 * ph:LAY.HEADER + 4 * ph + 4] = (
            sizes[ph], 1 if (ph == 1 and kind == 0) else 0, ph, 1 if (kind == 0 or ph == 0) else -1)
    return L
