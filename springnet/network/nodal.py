"""K*(w) at the probe from the network's nodal form, exact to round-off at every w: springnet's one engine
(the dynamic experiment's spectrum, a fit's dynamic data and their sensitivities).

Every element is an admittance y = k + i w c between its two nodes (a spring's k, a dashpot's c; a
nonlinear law's slopes at rest, when the dynamic experiment linearises it), plus q (i w)^alpha for a
springpot (c_alpha, alpha). The same solve at any complex s in place of i w gives the Laplace-domain K(s)
that the bench experiments of a springpot network invert (network.springpot). With the probe displaced by 1,
the unknowns are the internal nodes' displacements *relative to the probe*, u = 1 - x: their equations
Z u = g, Z = K + i w C the element admittances stamped on the internal nodes they join, have as right-hand
side each node's admittance to ground (summed from the elements, not cancelled), and K* = y_p0 + y_pI . u,
the probe's element admittances times their extensions (1 to ground, u_j to node j). The Schur complement
Z_pp - Z_pI Z^-1 Z_Ip equals it, but subtracts nearly equal numbers where the internal nodes follow the
probe (a fluid network at low frequency: K* -> 0); and no state-space realisation is involved, so a fluid
network's K*(w -> 0) does not depend on round-off left in a zero eigenvalue.

A derivative of K* along a change (dk, dc) of the admittances (a parameter's, or d/dw: (i c, 0)) comes from
the same factorisation: dK* = dy_p0 + dy_pI . u + y_pI . Z^-1 (dg - dZ u).
"""
from __future__ import annotations

import numpy as np

from .graph import GROUND

CHUNK = 1 << 20            # complex entries of Z solved at once (the frequencies are taken in chunks)


def incidence(net):
    """(nodes, D): the network's nodes but ground, probe first, and D[e, n] = +1 at element e's node a,
    -1 at its node b."""
    nodes = list(net.nodes)
    index = {n: i for i, n in enumerate(nodes)}
    D = np.zeros((len(net.elements), len(nodes)))
    for e, el in enumerate(net.elements):
        if el.a != GROUND:
            D[e, index[el.a]] += 1.0
        if el.b != GROUND:
            D[e, index[el.b]] -= 1.0
    return nodes, D


class Nodal:
    """The nodal structure of a network (incidence ``D``, probe first): K*(w) for any element admittances."""

    def __init__(self, D):
        D = np.asarray(D, dtype=float)
        inner = D[:, 1:]
        self.m = inner.shape[1]
        self.stamps = np.einsum("ei,ej->eij", inner, inner)        # internal nodal stamps
        self.ground = np.zeros_like(inner)                         # element -> its internal node, to ground
        self.probe_link = np.zeros_like(inner)                     # element -> its internal node, to the probe
        self.p0 = np.zeros(D.shape[0])                             # elements from the probe to ground
        for e in range(D.shape[0]):
            ends = np.nonzero(inner[e])[0]
            if D[e, 0] != 0 and ends.size == 0:
                self.p0[e] = 1.0
            elif D[e, 0] != 0:
                self.probe_link[e, ends[0]] = 1.0
            elif ends.size == 1:
                self.ground[e, ends[0]] = 1.0

    def _parts(self, k, c):
        """The nodal matrices and vectors of admittances k + i w c: ((K, C), (gk, gc), (pk, pc), (p0k, p0c))."""
        k, c = np.asarray(k), np.asarray(c)
        return ((np.tensordot(k, self.stamps, 1), np.tensordot(c, self.stamps, 1)),
                (k @ self.ground, c @ self.ground), (k @ self.probe_link, c @ self.probe_link), (k @ self.p0, c @ self.p0))

    def _fractional_parts(self, fractional):
        """Springpot admittances q s^alpha, grouped by order: [(alpha, parts of q as _parts gives k)]."""
        if fractional is None:
            return []
        q, alpha = (np.asarray(x, dtype=float) for x in fractional)
        out = []
        for a in sorted(set(alpha[q != 0].tolist())):
            qa = np.where(alpha == a, q, 0.0)
            (Q, _), (gq, _), (pq, _), (q0, _) = self._parts(qa, np.zeros_like(qa))
            out.append((a, Q, gq, pq, q0))
        return out

    def complex_stiffness(self, k, c, omega, along=(), fractional=None):
        """K*(w) at every angular frequency of ``omega`` for element admittances k + i w c (+ q (i w)^alpha of
        the springpots in ``fractional`` = (q, alpha), per element), and (shape (len(along), F)) its derivatives
        along each (dk, dc) of ``along`` (complex welcome)."""
        omega = np.ravel(np.asarray(omega, dtype=float))
        out, slopes, _ = self.evaluate(k, c, 1j * omega, along, fractional)
        return out, slopes

    def laplace_stiffness(self, k, c, s, fractional=None, nodes=False):
        """K(s) at every complex s of ``s`` (any shape; the same engine as :meth:`complex_stiffness`, at s = i w)
        and, with ``nodes``, the internal nodes' displacements relative to the probe's, u (shape s.shape + (m,):
        x_j = x_probe (1 - u_j))."""
        s = np.asarray(s, dtype=complex)
        out, _, u = self.evaluate(k, c, s.ravel(), (), fractional, nodes=nodes)
        return (out.reshape(s.shape), u.reshape(s.shape + (self.m,))) if nodes else out.reshape(s.shape)

    def evaluate(self, k, c, s, along=(), fractional=None, nodes=False):
        """(K(s), dK(s) along each of ``along``, u or None) at the complex points ``s`` (1-d): the nodal solve."""
        F, m = s.size, self.m
        (K, C), (gk, gc), (pk, pc), (qk, qc) = self._parts(k, c)
        frac = self._fractional_parts(fractional)
        dirs = [self._parts(dk, dc) for dk, dc in along]
        out = np.empty(F, dtype=complex)
        slopes = np.empty((len(dirs), F), dtype=complex)
        U = np.empty((F, m), dtype=complex) if nodes else None
        step = max(1, CHUNK // max(m * m, 1))
        for s0 in range(0, F, step):
            iw = s[s0:s0 + step]
            powers = [iw ** a for a, *_ in frac]
            out[s0:s0 + step] = qk + iw * qc
            for sa, (_, _, _, _, q0) in zip(powers, frac):
                out[s0:s0 + step] += sa * q0
            for j, (_, _, _, (dqk, dqc)) in enumerate(dirs):
                slopes[j, s0:s0 + step] = dqk + iw * dqc
            if not m:
                continue
            Z = K + iw[:, None, None] * C
            yp = pk + iw[:, None] * pc
            g = gk + iw[:, None] * gc
            for sa, (_, Q, gq, pq, _) in zip(powers, frac):
                Z = Z + sa[:, None, None] * Q
                yp = yp + sa[:, None] * pq
                g = g + sa[:, None] * gq
            u = np.linalg.solve(Z, g[:, :, None])[:, :, 0]
            if nodes:
                U[s0:s0 + step] = u
            out[s0:s0 + step] += np.einsum("fj,fj->f", yp, u)
            if dirs:
                rhs = np.stack([(dgk + iw[:, None] * dgc) - np.einsum("fij,fj->fi", dK + iw[:, None, None] * dC, u)
                                for (dK, dC), (dgk, dgc), _, _ in dirs], axis=2)
                du = np.linalg.solve(Z, rhs)
                for j, (_, _, (dpk, dpc), _) in enumerate(dirs):
                    slopes[j, s0:s0 + step] += (np.einsum("fj,fj->f", dpk + iw[:, None] * dpc, u)
                                                + np.einsum("fj,fj->f", yp, du[:, :, j]))
        return out, slopes, U

    def static_stiffness(self, k) -> float:
        """K*(0) (internal nodes held by no spring carry no static force: pseudo-inverse)."""
        (K, _), (gk, _), (pk, _), (qk, _) = self._parts(k, np.zeros_like(np.asarray(k)))
        val = qk
        if self.m:
            val = val + pk @ (np.linalg.pinv(K, rcond=1e-13) @ gk)
        return float(val)
