"""A linear network with its parameters as data: exact step responses and K*(w), with their derivatives.

Every element of a linear network has a force ``f = k e + c v`` whose coefficients ``k(p)``, ``c(p)`` are
expressions in the model's parameters (a spring's k, a dashpot's c, the coefficients of a linear custom
law). The network's nodal matrices are ``K = sum k_e d_e d_e^T`` and ``C = sum c_e d_e d_e^T`` (``d_e``:
the element's incidence vector), so a fit can rebuild them for any parameter values in microseconds,
where rebuilding the model would derive its equations again with sympy.

**Step responses** (relaxation: the probe held, ``w = [u, ud]``; creep: a force on the probe, ``w = [F]``)
solve the nodal equations ``C x' + K x = G w`` of the free nodes. The dashpots' incidence vectors span
the *rate* directions ``Q_r``; their orthogonal complement ``Q_n`` (nodes joined by springs only, and the
common motion of a floating dashpot cluster, docs/physics.md §3) holds no damping, ``C Q_n = 0``
whatever the values. Both bases come from the structure alone (an SVD of a 0/±1 matrix), so with
``x = Q_r a + Q_n b`` the algebraic part is eliminated exactly:
``b = M^-1 (Q_n^T G w - K_nr a)``, ``M = Q_n^T K Q_n``, and ``a' = A a + B w`` with
``A = -C_r^-1 (K_rr - K_rn M^-1 K_nr)``. This is the reduction springnet's derivation performs
(springnet/equations/derive.py), in other coordinates; the response comes from the same exact solver
(springnet.solver.linear.step_response), and a step of the held probe moves the rate states by
``B[:, ud] du`` as in springnet.experiments.bench.

**Sensitivities.** The matrices are assembled by products and solves only, so their derivatives with
respect to each parameter come from one complex-step evaluation each (the element coefficients'
derivatives are sympy's, exact): ``dA = Im A(k + i h dk) / h`` with h = 1e-30, exact to round-off. The
response's derivative ``S_j = da/dp_j`` obeys ``S_j' = A S_j + A_j a + b_j`` and is solved, exactly,
together with ``a`` as one block-triangular linear system. K*(w) and its derivatives come from
springnet/network/nodal.py, the dynamic experiment's engine.
"""
from __future__ import annotations

import numpy as np
import sympy as sp
from scipy import linalg

from ..errors import SpringnetError
from ..network.nodal import Nodal, incidence
from ..solver.linear import step_response

CSTEP = 1e-30          # complex step


def linear_coefficients(net):
    """[(element, k_expr, c_expr)] when the network is linear (network.graph.Element.linear_coefficients, in
    the parameters' symbols), else None."""
    out = []
    for el in net.elements:
        kc = el.linear_coefficients(symbolic=True)
        if kc is None:
            return None
        out.append((el, *kc))
    return out


def _symbol_values(net):
    """name -> SI value of every symbol the elements' symbolic laws use (parameters and literal values)."""
    values = {}
    for el in net.elements:
        for pname, v in el.values.items():
            values[el.refs.get(pname) or f"{pname}_{el.index}"] = float(v)
    return values


class LinearNetwork:
    """The nodal matrices of a linear network as functions of its parameters ``free`` (names)."""

    def __init__(self, net, free):
        coeffs = linear_coefficients(net)
        if coeffs is None:
            raise SpringnetError(f"model '{net.name}' is not a linear spring-dashpot network")
        self.net = net
        self.free = list(free)
        self.fixed = _symbol_values(net)
        symbols = sorted({s for _, k, c in coeffs for s in (k.free_symbols | c.free_symbols)}, key=lambda s: s.name)
        unknown = [s.name for s in symbols if s.name not in self.fixed and s.name not in self.free]
        if unknown:
            raise SpringnetError(f"cannot evaluate the network's coefficients: unknown names {', '.join(unknown)}")
        self.symbols = symbols
        names = [s.name for s in symbols]
        self._arg_index = {n: i for i, n in enumerate(names)}
        self.nodes, self.incidence = incidence(net)           # probe first
        self.nodal = Nodal(self.incidence)
        self._k, self._c, self._dk, self._dc = [], [], [], []
        self.rate = np.zeros(len(coeffs), dtype=bool)
        for e, (el, k, c) in enumerate(coeffs):
            self.rate[e] = c != 0
            self._k.append(sp.lambdify(symbols, k, "numpy"))
            self._c.append(sp.lambdify(symbols, c, "numpy"))
            self._dk.append([self._derivative(k, n) for n in self.free])
            self._dc.append([self._derivative(c, n) for n in self.free])
        self._stamps = np.einsum("ei,ej->eij", self.incidence, self.incidence)
        self._bases = {}

    def _derivative(self, expr, name):
        """d expr / d (parameter ``name``) as a function of the symbols, or None where it is zero."""
        for s in self.symbols:
            if s.name == name:
                d = sp.diff(expr, s)
                return None if d == 0 else sp.lambdify(self.symbols, d, "numpy")
        return None

    # -- element coefficients
    def coefficients(self, values: dict):
        """(k, c, dk, dc): element coefficients at ``values`` (free name -> SI) and their derivatives
        with respect to each free parameter (shape (p, elements))."""
        args = [values[s.name] if s.name in values else self.fixed[s.name] for s in self.symbols]
        m, p = len(self._k), len(self.free)
        k = np.array([float(f(*args)) for f in self._k])
        c = np.array([float(f(*args)) for f in self._c])
        dk, dc = np.zeros((p, m)), np.zeros((p, m))
        for e in range(m):
            for j in range(p):
                if self._dk[e][j] is not None:
                    dk[j, e] = float(self._dk[e][j](*args))
                if self._dc[e][j] is not None:
                    dc[j, e] = float(self._dc[e][j](*args))
        return k, c, dk, dc

    def matrices(self, k, c):
        """Full nodal matrices over every node but ground (probe first); complex k, c welcome."""
        return np.tensordot(k, self._stamps, 1), np.tensordot(c, self._stamps, 1)

    # -- step responses
    def _basis(self, phase):
        if phase not in self._bases:
            free = list(range(1, len(self.nodes))) if phase == "held" else list(range(len(self.nodes)))
            D = self.incidence[self.rate][:, free]
            if D.size:
                Qn = linalg.null_space(D)
                Qr = linalg.orth(D.T)
            else:
                Qn, Qr = np.eye(len(free)), np.zeros((len(free), 0))
            if Qr.shape[1] + Qn.shape[1] != len(free):      # pragma: no cover - guaranteed by linear algebra
                raise SpringnetError("internal error: rate and algebraic bases do not split the nodes")
            self._bases[phase] = (free, Qr, Qn)
        return self._bases[phase]

    def state_space(self, phase, k, c):
        """(A, B, Px, Pw) of ``a' = A a + B w``, node positions ``x = Px a + Pw w`` (the phase's free nodes),
        and the nodal matrices, for coefficient arrays ``k``, ``c`` (real or complex)."""
        free, Qr, Qn = self._basis(phase)
        Kf, Cf = self.matrices(k, c)
        K = Kf[np.ix_(free, free)]
        C = Cf[np.ix_(free, free)]
        if phase == "held":
            G = np.stack([-Kf[free, 0], -Cf[free, 0]], axis=1)          # w = [u, ud]
        else:
            G = np.zeros((len(free), 1), dtype=Kf.dtype)
            G[0, 0] = 1.0                                               # w = [F] on the probe
        nr = Qr.shape[1]
        if Qn.shape[1]:
            M = Qn.T @ K @ Qn
            if not np.all(np.isfinite(M)) or np.linalg.cond(M.real) > 1e14:
                raise SpringnetError("the spring-only nodes are not held in place at these parameter values "
                                     "(a stiffness near zero?)")
            Minv_Knr = np.linalg.solve(M, Qn.T @ K @ Qr) if nr else np.zeros((Qn.shape[1], 0))
            Gn = Qn.T @ G
            if phase == "held":
                Gn[:, 1] = 0.0               # structurally zero: no dashpot joins the probe to a spring-only direction
            Minv_Gn = np.linalg.solve(M, Gn)
        else:
            Minv_Knr = np.zeros((0, nr))
            Minv_Gn = np.zeros((0, G.shape[1]))
        Px = Qr - Qn @ Minv_Knr
        Pw = Qn @ Minv_Gn
        if nr:
            Cr = Qr.T @ C @ Qr
            S = Qr.T @ K @ Px
            A = -np.linalg.solve(Cr, S)
            B = np.linalg.solve(Cr, Qr.T @ G - Qr.T @ K @ Pw)
            self.pencil = (Cr, S)
        else:
            A = np.zeros((0, 0), dtype=Kf.dtype)
            B = np.zeros((0, G.shape[1]), dtype=Kf.dtype)
            self.pencil = None
        return A, B, Px, Pw, Kf, Cf

    def _outputs(self, phase, k, c, w):
        """(A, b, a0, Cy, d): after the step ``a' = A a + b`` from ``a0``, observable ``o = Cy a + d``."""
        free, Qr, _ = self._basis(phase)
        A, B, Px, Pw, Kf, Cf = self.state_space(phase, k, c)
        w = np.asarray(w, dtype=float)
        if phase == "held":
            # a step of the held probe: dashpots are rigid to the impulse, the rate states move with B[:, ud]
            a0 = B[:, 1] * w[0]
            wa = np.array([w[0], 0.0])
            b = B @ wa
            x_w = Pw @ wa
            kp, cp = Kf[0, free], Cf[0, free]
            # reaction: -(K_pp u + K_pN x + C_pN x'), x' = Px a' (w constant after the step; C_pN Q_n = 0)
            Cy = -(kp @ Px) - (cp @ Qr) @ A
            d = -Kf[0, 0] * wa[0] - kp @ x_w - (cp @ Qr) @ b
        else:
            a0 = np.zeros(A.shape[0], dtype=A.dtype)
            b = B @ w
            Cy = Px[0]
            d = Pw[0] @ w
        return A, b, a0, Cy, d

    def step(self, phase, values, w, t_step, t, sensitivities=True):
        """The observable of a step (relaxation: the holding force; creep: the probe position) at the
        times ``t``, and its derivatives with respect to each free parameter (shape (p, T)) or None."""
        k, c, dk, dc = self.coefficients(values)
        A, b, a0, Cy, d = self._outputs(phase, k, c, w)
        pencil = self.pencil
        t = np.asarray(t, dtype=float)
        after = t >= t_step
        tau = t[after] - t_step
        out = np.zeros(t.size)
        n = A.shape[0]
        Y = step_response(A, b, a0, tau) if n else np.zeros((0, tau.size))
        out[after] = Cy @ Y + d
        if not sensitivities:
            return out, None
        p = len(self.free)
        J = np.zeros((p, t.size))
        if p == 0:
            return out, J
        parts = []
        for j in range(p):
            Aj, bj, a0j, Cyj, dj = (np.imag(x) / CSTEP for x in
                                    self._outputs(phase, k + 1j * CSTEP * dk[j], c + 1j * CSTEP * dc[j], w))
            parts.append((Aj, bj, a0j, Cyj, dj))
        if n:
            modal = _modal(A, pencil) if pencil is not None else None
            divided = _divided(modal[0], tau) if modal is not None else None
            for j, (Aj, bj, a0j, Cyj, dj) in enumerate(parts):
                S = _sensitivity(A, b, a0, Aj, bj, a0j, tau, modal, divided)
                J[j, after] = Cyj @ Y + Cy @ S + dj
        else:
            for j, (_, _, _, _, dj) in enumerate(parts):
                J[j, after] = dj
        return out, J

    # -- complex stiffness
    def complex_stiffness(self, values, omega, sensitivities=True):
        """K*(w) at the probe (network.nodal, as the dynamic experiment) and dK*/dp_j (shape (p, F))."""
        k, c, dk, dc = self.coefficients(values)
        along = list(zip(dk, dc)) if sensitivities else []
        K, dK = self.nodal.complex_stiffness(k, c, omega, along)
        return K, (dK if sensitivities else None)


# ---------------------------------------------------------------------------- sensitivities of a step response
def _modal(A, pencil):
    """(lam, V, Vinv) of A = -Cr^-1 S from the symmetric-definite pencil (S, Cr): real rates, a
    Cr-orthonormal (well-conditioned) basis also where rates repeat (identical arms). None when the
    pencil is not definite (a custom law with negative damping): the sensitivities are then integrated
    as one block-triangular system by matrix exponentials."""
    Cr, S = pencil
    try:
        mu, V = linalg.eigh((S + S.T) / 2, (Cr + Cr.T) / 2)
    except (linalg.LinAlgError, ValueError):
        return None
    Vinv = V.T @ Cr
    if np.linalg.norm(A @ V + V * mu) > 1e-9 * (np.linalg.norm(A) * np.linalg.norm(V) + 1e-300):
        return None
    return -mu, V, Vinv


def _phi(lam, tau):
    """(e^(lam tau) - 1)/lam, tau where lam = 0; shape (T, n)."""
    x = np.outer(tau, lam)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = np.where(x == 0, 1.0, np.expm1(x) / np.where(x == 0, 1.0, x))
    return tau[:, None] * g


def _dphi(lam, tau):
    """d/dlam of (e^(lam tau) - 1)/lam; tau^2/2 at lam = 0 (series where |lam tau| is small)."""
    x = np.outer(tau, lam)
    t2 = (tau ** 2)[:, None]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        exact = (x * np.exp(x) - np.expm1(x)) / np.where(x == 0, 1.0, x ** 2)
    series = 0.5 + x / 3 + x ** 2 / 8 + x ** 3 / 30
    return t2 * np.where(np.abs(x) < 1e-3, series, exact)


def _divided(lam, tau):
    """First divided differences over the rates, at every time: of exp(lam tau) (E1) and of
    phi(lam, tau) (F1); shape (T, n, n), the derivatives on and near the diagonal (Daleckii-Krein)."""
    n = lam.size
    T = tau.size
    ex = np.exp(np.outer(tau, lam))
    ph = _phi(lam, tau)
    dph = _dphi(lam, tau)
    E1 = np.empty((T, n, n))
    F1 = np.empty((T, n, n))
    rate = 1.0 / max(float(tau.max()) if T else 1.0, 1e-300)
    for k in range(n):
        for m in range(n):
            hi, lo = (k, m) if lam[k] >= lam[m] else (m, k)
            delta = lam[lo] - lam[hi]                       # <= 0: expm1 stays in [-1, 0]
            if k == m or abs(delta) <= 1e-6 * max(abs(lam[k]), abs(lam[m]), rate):
                mid = 0.5 * (lam[k] + lam[m])               # (nearly) equal rates: the derivative
                E1[:, k, m] = tau * np.exp(mid * tau)
                F1[:, k, m] = dph[:, k] if k == m else _dphi(np.array([mid]), tau)[:, 0]
            else:
                E1[:, k, m] = ex[:, hi] * np.expm1(delta * tau) / delta
                F1[:, k, m] = (ph[:, lo] - ph[:, hi]) / delta
    return E1, F1


def _sensitivity(A, b, a0, Aj, bj, a0j, tau, modal, divided):
    """da/dp at the times tau for a' = A a + b, a(0) = a0, given dA = Aj, db = bj, da0 = a0j; shape (n, T).

    a(tau) = exp(A tau) a0 + phi(A, tau) b, so da = exp(A tau) da0 + phi(A, tau) db + the Frechet
    derivatives of exp and phi in the direction Aj, which in the eigenbasis are the divided differences
    of the scalar functions times V^-1 Aj V (Daleckii-Krein)."""
    if modal is None:
        n = A.shape[0]
        Aug = np.zeros((2 * n, 2 * n))
        Aug[:n, :n] = A
        Aug[n:, :n] = Aj
        Aug[n:, n:] = A
        Z = step_response(Aug, np.concatenate([b, bj]), np.concatenate([a0, a0j]), tau)
        return Z[n:]
    lam, V, Vinv = modal
    E1, F1 = divided
    alpha, beta = Vinv @ a0, Vinv @ b
    alpha_j, beta_j = Vinv @ a0j, Vinv @ bj
    Et = Vinv @ Aj @ V
    s = (np.exp(np.outer(tau, lam)) * alpha_j + _phi(lam, tau) * beta_j
         + np.einsum("km,tkm,m->tk", Et, E1, alpha) + np.einsum("km,tkm,m->tk", Et, F1, beta))
    return V @ s.T

