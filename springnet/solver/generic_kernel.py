"""One compiled kernel for every *linear* network and both static sample laws.

A linear network's phases are fully described by matrices (ydot = A y + B w,
reaction R = r.y + r_w.w, dashpot power a quadratic form, node positions and
the state maps between phases). They are packed into the runtime parameter
vector P after the scene's own entries, so this single module — compiled
once per machine and cached on disk — runs maxwell, kelvin_voigt, sls,
wiechert, nafion, burgers, any user-defined linear network, dmt_garcia and
dmt_gotsmann, and a sweep over model parameters recompiles nothing.
It is written by hand, independently of the sympy-generated scene code that
the scipy path runs, so comparing the two paths cross-checks both.
"""
from __future__ import annotations

import numpy as np


BASE = 15            # P[0:15]: P_BASE (6) + 3 modes x (k, w, Q)
H = 15               # header
DATA = 48            # P[26:26+len(ORDER)]: the offsets of the ORDER chunks; the chunks from here on
I_OMEGA2, I_F2 = 43, 44   # a bimodal drive: mode 2's drive frequency and force (the scene's last two P entries)
_KIND = {"network": 0, "dmt_garcia": 1, "dmt_gotsmann": 2}
# network modes with |rate| x T above this follow their input quasi-statically (reduce_stiff): the
# expansion's error falls as (1/(rate T))^2, ~3e-7 of E_ts at this threshold, ~2e-8 at 1e7
QS_THRESHOLD = 3e6

def header(bimodal=False):
    """The module constants SOURCE reads: the number of quadratures and whether mode 2 is driven too (a
    bimodal drive: another module, so that the single-drive kernel carries none of it)."""
    from ..afm.scene import QUADRATURES, QUADRATURES_2
    nq = len(QUADRATURES) + (len(QUADRATURES_2) if bimodal else 0)
    return f"_GNQ = {nq}\n_BIMODAL = {bool(bimodal)}\n"


SOURCE = r'''


@njit(cache=True, inline='always')
def _nm(P):
    return int(P[16])


@njit(cache=True, inline='always')
def size_(ph, P):
    nm = int(P[16])
    if ph == 0:
        return 2 * nm + int(P[18]) + _GNQ
    return 2 * nm + int(P[19]) + _GNQ


@njit(cache=True, inline='always')
def maxsize_(P):
    return 2 * int(P[16]) + max(int(P[18]), int(P[19])) + _GNQ


@njit(cache=True, inline='always')
def nmode2_(P):
    return 2 * int(P[16])


@njit(cache=True, inline='always')
def nnodes_(P):
    return int(P[20])


@njit(cache=True, inline='always')
def exitdir_(ph, P):
    if int(P[15]) == 0 or ph == 0:
        return 1.0
    return -1.0


@njit(cache=True, inline='always')
def kind_(ph, P):
    if ph == 1 and int(P[15]) == 0:
        return 1
    return 0


@njit(cache=True, inline='always')
def incontact_(ph, P):
    return ph


@njit(cache=True, inline='always')
def _off(P, k):
    return int(P[26 + k])


@njit(cache=True, inline='always')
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


@njit(cache=True, inline='always')
def _tip(t, Y, P):
    w = P[0]
    return _tipcs(Y, P, np.cos(w * t), np.sin(w * t))


@njit(cache=True, inline='always')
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


@njit(cache=True, inline='always')
def _quadratures(ph, Y, P, out, q, nm, c, s, c2, s2, Fts, zt, vt, pd, fv, rate):
    """The quadratures' rates (afm.scene.QUADRATURES, with a bimodal drive QUADRATURES_2 too) into out[q:];
    c, s: cos/sin of mode 1's drive, c2, s2: of mode 2's (bimodal). Shared by DOP853's rhs_fast and
    ExpDOP853's _xrhs."""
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
    if _BIMODAL:
        # mode 2 against its own drive (scene.QUADRATURES_2): I2, K2, virial2, W_ts_mode2, W_drive2, W_damp2
        z2 = Y[1]
        v2 = Y[nm + 1]
        out[q + 10] = z2 * c2
        out[q + 11] = z2 * s2
        out[q + 12] = Fts * z2
        out[q + 13] = -Fts * v2
        out[q + 14] = P[44] * c2 * v2
        out[q + 15] = (P[9] / (P[10] * P[11])) * v2 * v2


@njit(cache=True, inline='always')
def rhs_fast(ph, t, Y, P, ZG, out):
    nm = int(P[16])
    nnet = int(P[18]) if ph == 0 else int(P[19])
    if int(P[15]) != 0:
        nnet = 0
    w = P[0]
    c = np.cos(w * t)
    s = np.sin(w * t)
    c2 = 0.0
    s2 = 0.0
    if _BIMODAL:                      # a compile-time constant: the single-drive kernel has no mode-2 drive
        c2 = np.cos(P[43] * t)
        s2 = np.sin(P[43] * t)
    Fts, Rc, xs, zt, gap, fv, ind, vt, pd, rate = _core(ph, t, Y, P, out, 2 * nm, True, c, s)
    for i in range(nm):
        k = P[6 + 3 * i]
        wi = P[7 + 3 * i]
        Q = P[8 + 3 * i]
        drive = P[1] * c if i == 0 else 0.0
        if _BIMODAL and i == 1:
            drive = P[44] * c2
        out[i] = Y[nm + i]
        out[nm + i] = wi * wi * (drive + Fts) / k - wi * wi * Y[i] - (wi / Q) * Y[nm + i]
    _quadratures(ph, Y, P, out, 2 * nm + nnet, nm, c, s, c2, s2, Fts, zt, vt, pd, fv, rate)
    return out


@njit(cache=True)
def rhs_ph(ph, t, Y, P, ZG, out):
    return rhs_fast(ph, t, Y, P, ZG, out)


@njit(cache=True)
def _core_obs(ph, t, Y, P, out):
    """_core compiled once for the observables and the event function (off the stage loop, so not inlined:
    one copy of it to compile instead of two)."""
    return _core(ph, t, Y, P, out, 0, False, np.cos(P[0] * t), np.sin(P[0] * t))


@njit(cache=True)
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


@njit(cache=True)
def event_ph(ph, t, Y, P, ZG):
    Fts, Rc, xs, zt, gap, fv, ind, vt, pd, rate = _core_obs(ph, t, Y, P, Y)
    if int(P[15]) == 0 and ph == 1:
        return Rc
    return gap


@njit(cache=True)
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


@njit(cache=True, inline='always')
def startband_(ph, P, ZG):
    """Quasi-static fast modes: entering the free phase, the surface has been moved by the jump
    ZG[0] (the fast modes' relaxation, resolved in reality within their time while the tip moves
    on); a start gap within that of zero is the boundary, not an exit."""
    if int(P[15]) == 0 and ph == 0:
        return abs(ZG[0])
    return 0.0


@njit(cache=True)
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
    q = Y[o + nold:o + nold + _GNQ].copy()
    S = _off(P, 11) if ph == 0 else _off(P, 10)
    for i in range(nnew):
        acc = 0.0
        for a in range(nn):
            acc += P[S + i * nn + a] * pos[a]
        Y[o + i] = acc
    for i in range(_GNQ):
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
'''


def linear_data(model):
    """The matrices of a linear network's free and contact phases, or None if the network is not linear."""
    net = model.network
    if net is None:
        return None
    cached = getattr(model, "_linear_data", False)
    if cached is not False:
        return cached
    model._linear_data = _linear_data(model, net)
    return model._linear_data


def _linear_data(model, net):
    import sympy as sp
    from ..equations.derive import linear_coefficients
    free = model.phase("free").system
    held = model.phase("held").system
    if free.linear is None or held.linear is None or free.implicit or held.implicit:
        return None
    yf, yc = list(free.y), list(held.y)
    u, ud = held.inputs
    F = free.inputs[0]
    nodes = net.nodes
    xc = yc + [u, ud]

    def row(expr, syms, what, sub=None):
        e = sp.sympify(expr)
        if sub:
            e = e.xreplace(sub)
        rc = linear_coefficients(e, syms)
        if rc is None or rc[1] != 0.0:
            raise ValueError(what)
        return rc[0]

    def quadratic(sysm, syms, sub=None):
        """Q with sum of dashpot powers = x^T Q x, from each rate element's (constant f1, linear v)."""
        Q = np.zeros((len(syms), len(syms)))
        for label, (a1, v) in sysm.rates.items():
            a1 = sp.sympify(a1)
            if not a1.is_number:
                raise ValueError("rate coefficient depends on the state")
            g = row(v, syms, f"rate of {label}", sub)
            Q += float(a1) * np.outer(g, g)
        return Q

    fz = {F: 0}
    try:
        data = {
            "Af": free.linear.A,
            "cf": row(free.positions[net.probe], yf, "cf", fz),
            "Qf": quadratic(free, yf, fz),
            "Pf": np.array([row(free.positions[n], yf, "Pf", fz) for n in nodes]).reshape(len(nodes), len(yf)),
            "Ac": held.linear.A,
            "Bc": held.linear.B,
            "rc": row(held.outputs["reaction"], xc, "rc")[:len(yc)],
            "rcu": row(held.outputs["reaction"], xc, "rcu")[len(yc):],
            "Qc": quadratic(held, xc),
            "Pc": np.array([row(held.positions[n], xc, "Pc") for n in nodes]).reshape(len(nodes), len(xc)),
        }
    except ValueError:
        return None
    data["Sf"] = free.state_matrix
    data["Sc"] = held.state_matrix
    data["nf"], data["nc"], data["nn"] = len(yf), len(yc), len(nodes)
    return data


# X0, X1, XS: the exact blocks of the free and contact phase and their scratch (solver.exponential; empty
# unless the ExpDOP853 kernel runs)
ORDER = ["Af", "cf", "Qf", "Pf", "Ac", "Bc", "rc", "rcu", "Qc", "Pc", "Sf", "Sc", "Jd", "Jq", "X0", "X1", "XS"]


def pack(model, scene_P, n_modes, prescribed, data=None):
    """Extend the scene's P with the generic kernel's header and data."""
    P = np.zeros(DATA)
    base = np.asarray(scene_P, dtype=float)
    m = 6 + 3 * max(int(n_modes), 1)          # the scene's P_BASE and modes (then w_d2, F_2)
    P[:min(m, BASE)] = base[:min(m, BASE)]
    if base.size >= m + 2:
        P[I_OMEGA2], P[I_F2] = base[m], base[m + 1]
    P[16] = 0 if prescribed else n_modes
    P[17] = 1 if prescribed else 0
    spec = model.spec
    if spec.is_static:
        from ..network.static import LAWS, hertz
        v = LAWS[spec.tip_force].values(spec.parameters)
        P[15] = _KIND[spec.tip_force]
        P[21] = hertz(v)
        P[22] = v["R"]
        P[23] = v.get("eta", 0.0)
        P[24] = v.get("gamma0", 0.0)
        P[25] = v.get("z0", 1.0)
        return P
    P[15] = 0
    P[18], P[19], P[20] = data["nf"], data["nc"], data["nn"]
    chunks = []
    off = DATA
    nn = int(data["nn"])
    jump = {"Jd": np.zeros(nn), "Jq": np.zeros((nn, nn)),      # no quasi-static modes: no jump
            "X0": np.zeros(0), "X1": np.zeros(0), "XS": np.zeros(0)}
    for i, key in enumerate(ORDER):
        arr = np.asarray(data[key] if key in data else jump[key], dtype=float).reshape(-1)
        P[26 + i] = off
        chunks.append(arr)
        off += arr.size
    return np.concatenate([P] + chunks)


def reduce_stiff(data, period, threshold=None):
    """Eliminate the network's very fast modes (|rate| x period > threshold) quasi-statically.

    In modal coordinates eta = W y of each phase's ydot = A y + B w, a mode with rate lambda, |lambda| T
    huge, follows its input: eta_f = -G_f w / lambda - G_f w' / lambda^2 + O((omega/lambda)^3), with
    w = [z_tip, v_tip] and w' taken as [v_tip, 0] (the dropped acceleration term is second order).
    The mode is not dropped: its force, its dissipation and the node positions keep its slaved value.
    Returns (reduced data, maps) or (data, None) when nothing is that fast or A is not diagonalisable
    with real rates (then a stiff method is needed instead)."""
    threshold = QS_THRESHOLD if threshold is None else threshold
    out = dict(data)
    maps = {}
    reduced_any = False
    free_fast = {"lam": np.zeros(0), "V": None, "W": None}
    for ph, (Akey, Bkey) in enumerate((("Af", None), ("Ac", "Bc"))):
        A = np.asarray(data[Akey], dtype=float)
        n = A.shape[0]
        if n == 0:
            maps[ph] = (np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 2)))
            continue
        lam, V = np.linalg.eig(A)
        if np.max(np.abs(lam.imag)) > 1e-9 * np.max(np.abs(lam)) or np.linalg.cond(V) > 1e8:
            return data, None
        lam, V = lam.real, V.real
        W = np.linalg.inv(V)
        fast = np.abs(lam) * period > threshold
        slow = ~fast
        reduced_any |= bool(fast.any())
        Vs, Vf, Ws = V[:, slow], V[:, fast], W[slow, :]
        if Bkey is None:
            free_fast = {"lam": lam[fast], "V": Vf, "W": W[fast, :]}
            U = np.zeros((n, 2))
        else:
            G = W @ np.asarray(data[Bkey], dtype=float)
            Gf, lf = G[fast, :], lam[fast]
            J = np.array([[0.0, 1.0], [0.0, 0.0]])              # [z, v] -> [v, 0]
            Mf = -Gf / lf[:, None] - (Gf @ J) / (lf ** 2)[:, None]
            U = Vf @ Mf
        maps[ph] = (Ws, Vs, U)
    if not reduced_any:
        return data, None
    Wf, Vsf, _ = maps[0]
    Wc, Vsc, Uc = maps[1]
    out["Af"] = Wf @ data["Af"] @ Vsf
    out["cf"] = data["cf"] @ Vsf
    out["Qf"] = Vsf.T @ data["Qf"] @ Vsf
    out["Pf"] = data["Pf"] @ Vsf
    # entering the free phase, the fast modes relax at once (within their time, while the tip moves on):
    # the slow state is the exact modal projection of the full state, the surface moves by
    # dx = Jd.pos, and that relaxation dissipates pos.Jq.pos in the dashpots (y = y_s + Vf e^(Lf t) eta_f)
    Sf = np.asarray(data["Sf"], dtype=float)
    out["Sf"] = Wf @ Sf
    lam_f = free_fast["lam"]
    if lam_f.size:
        Vff, Wff = free_fast["V"], free_fast["W"]
        Qf = np.asarray(data["Qf"], dtype=float)
        ys = Vsf @ Wf                                            # y_full -> slow part
        cross = 2.0 * ys.T @ Qf @ Vff @ np.diag(-1.0 / lam_f) @ Wff
        G = (Vff.T @ Qf @ Vff) / -(lam_f[:, None] + lam_f[None, :])
        out["Jq"] = Sf.T @ (cross + Wff.T @ G @ Wff) @ Sf
        out["Jd"] = -(np.asarray(data["cf"], dtype=float) @ Vff @ Wff @ Sf)
    nc = data["nc"]
    out["Ac"] = Wc @ data["Ac"] @ Vsc
    out["Bc"] = Wc @ (data["Ac"] @ Uc + data["Bc"])
    out["rc"] = data["rc"] @ Vsc
    out["rcu"] = data["rcu"] + data["rc"] @ Uc
    Tc = np.zeros((nc + 2, Vsc.shape[1] + 2))
    Tc[:nc, :Vsc.shape[1]] = Vsc
    Tc[:nc, Vsc.shape[1]:] = Uc
    Tc[nc:, Vsc.shape[1]:] = np.eye(2)
    out["Qc"] = Tc.T @ data["Qc"] @ Tc
    out["Pc"] = data["Pc"] @ Tc
    out["Sc"] = Wc @ data["Sc"]
    out["nf"], out["nc"] = Vsf.shape[1], Vsc.shape[1]
    out["eliminated"] = int(data["nf"] - out["nf"]), int(data["nc"] - out["nc"])
    return out, maps
