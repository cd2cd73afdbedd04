"""The generic sample's data: a linear network's matrices or a static law's constants, packed into P.

solver.generic runs them (compiled once per machine); this module only prepares numbers, with numpy:
``linear_data`` (the phases' matrices, or None for a network that is not linear), ``pack`` (the scene's P
with the header and the chunks the generic sample reads) and ``reduce_stiff`` (very fast network modes
followed quasi-statically). Units: SI throughout (P's entries are those of the scene and the model).
"""
from __future__ import annotations

import numpy as np


BASE = 15            # P[0:15]: P_BASE (6) + 3 modes x (k, w, Q)
H = 15               # header
DATA = 48            # P[26:26+len(ORDER)]: the offsets of the ORDER chunks; the chunks from here on
I_OMEGA2, I_F2 = 43, 44   # a bimodal drive: mode 2's drive frequency and force (the scene's last two P entries)
I_NQ, I_BIMODAL = 45, 46  # the quadratures per state (10, 16 bimodal); mode 2 driven (1.0) or not (0.0)
_KIND = {"network": 0, "dmt_garcia": 1, "dmt_gotsmann": 2}
# network modes with |rate| x T above this follow their input quasi-statically (reduce_stiff): the
# expansion's error falls as (1/(rate T))^2, ~3e-7 of E_ts at this threshold, ~2e-8 at 1e7
QS_THRESHOLD = 3e6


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


# X0, X1, XS: the exact blocks of the free and contact phase and their scratch (solver.expdop853; empty
# unless the ExpDOP853 kernel runs)
ORDER = ["Af", "cf", "Qf", "Pf", "Ac", "Bc", "rc", "rcu", "Qc", "Pc", "Sf", "Sc", "Jd", "Jq", "X0", "X1", "XS"]


def pack(model, scene_P, n_modes, prescribed, data=None, bimodal=False):
    """Extend the scene's P with the generic sample's header and data (``bimodal``: mode 2 driven too)."""
    from .tables import QUADRATURES, QUADRATURES_2
    P = np.zeros(DATA)
    P[I_NQ] = len(QUADRATURES) + (len(QUADRATURES_2) if bimodal else 0)
    P[I_BIMODAL] = 1.0 if bimodal else 0.0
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
