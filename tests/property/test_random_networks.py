"""Property tests: random linear spring/dashpot networks against an independent oracle.

The oracle below is written from scratch here (numpy/scipy only) and never calls
springnet internals.  Conventions (docs/physics.md §1-§4):

* element between (a, b): extension e = x_a - x_b, spring f = k e, dashpot f = c de/dt;
  the element exerts -f on a and +f on b; node ``ground`` is fixed at 0;
* massless nodes: at every free node  sum(element forces) + external = 0, i.e.
      C xdot + K x = b_ext
  with K, C the (Laplacian-style) stiffness / damping matrices over all non-ground nodes;
* relaxation output ``force`` = force the network exerts on the probe
      F = -(K x + C xdot)_probe          (positive = pushes up);
* K*(w) = force one must APPLY per unit probe displacement (Schur complement).

Solution method (descriptor system, exact): C and K are symmetric positive
semi-definite and C + K is positive definite for a network in which every node
has a path to ground, so the pencil is simultaneously diagonalisable by
congruence: with  V^T (C/T0 + K) V = I,  V^T (C/T0) V = diag(d),
the modes decouple into  T0 d_i y_i' + l_i y_i = v_i^T b.  Modes with d_i = 0 are
algebraic (index <= 1; no network of this class is ill-posed, so none is
excluded).  A held step of the probe with a dashpot on the probe gives an impulse
-C_fp u0 delta(t) on the free nodes, i.e. the jump T0 d_i dy_i = -v_i^T C_fp u0
(equivalently C_ff dx_f = -C_fp u0); algebraic modes receive no impulse because
v^T C_fp = 0 whenever C_ff v = 0 (C is psd).  This is handled, so networks with a
dashpot on the probe are *kept* in the relaxation tests.

The time-domain answer is kept as  F(t) = F_inf + beta t + sum a_i exp(-lambda_i t),
and it is cross-checked in its Laplace transform against the direct solve
-K*(s) u0 / s  (an oracle-vs-oracle check, see test_oracle_*).
"""

import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import HealthCheck, Phase, example, given, settings
from hypothesis import strategies as st

from helpers import assert_close_pointwise

GROUND = "ground"
PROBE = "surface"


# --------------------------------------------------------------------------- oracle
class LinearNet:
    """Independent linear-algebra oracle for a linear spring/dashpot network."""

    def __init__(self, elements, probe=PROBE):
        # elements: list of (type, a, b, value) with type in {"spring", "dashpot"}
        names = []
        for _, a, b, _ in elements:
            for n in (a, b):
                if n != GROUND and n != probe and n not in names:
                    names.append(n)
        self.nodes = [probe] + names
        self.idx = {n: i for i, n in enumerate(self.nodes)}
        n = len(self.nodes)
        self.K = np.zeros((n, n))
        self.C = np.zeros((n, n))
        self.elements = list(elements)
        for typ, a, b, v in elements:
            M = self.K if typ == "spring" else self.C
            ia = self.idx.get(a)
            ib = self.idx.get(b)
            if ia is not None:
                M[ia, ia] += v
            if ib is not None:
                M[ib, ib] += v
            if ia is not None and ib is not None:
                M[ia, ib] -= v
                M[ib, ia] -= v

    # ------------------------------------------------------------ frequency domain
    def kstar(self, s):
        """Complex stiffness at the probe for Laplace variable s (s = i w)."""
        Z = self.K + s * self.C
        if Z.shape[0] == 1:
            return complex(Z[0, 0])
        zpp, zpf, zfp, zff = Z[0, 0], Z[0, 1:], Z[1:, 0], Z[1:, 1:]
        return complex(zpp - zpf @ np.linalg.solve(zff, zfp))

    def compliance_hat(self, s):
        """e_p^T (K + s C)^{-1} e_p (creep transfer function times s)."""
        Z = self.K + s * self.C
        e = np.zeros(Z.shape[0])
        e[0] = 1.0
        return complex(np.linalg.solve(Z, e.astype(complex))[0])

    def static_stiffness(self):
        """K condensed onto the probe, ignoring damping (w -> 0 limit of K*).

        Free nodes whose spring-connected component touches neither the probe nor
        ground have a singular (floating) stiffness block; they are decoupled from
        the probe in K and are dropped explicitly."""
        n = len(self.nodes)
        adj = {i: set() for i in range(n)}
        anchored = set()
        for typ, a, b, v in self.elements:
            if typ != "spring":
                continue
            ia, ib = self.idx.get(a), self.idx.get(b)
            if ia is None or ib is None:  # spring to ground
                anchored.add(ia if ia is not None else ib)
            else:
                adj[ia].add(ib)
                adj[ib].add(ia)
        # BFS over free nodes from anchored ones (probe is Dirichlet -> anchor too)
        keep = set()
        frontier = [i for i in anchored if i != 0 and i is not None]
        frontier += [j for j in adj[0] if j != 0]
        while frontier:
            i = frontier.pop()
            if i in keep or i == 0:
                continue
            keep.add(i)
            frontier.extend(j for j in adj[i] if j not in keep and j != 0)
        f = sorted(keep)
        k = self.K[0, 0]
        if f:
            k -= self.K[0, f] @ np.linalg.solve(self.K[np.ix_(f, f)], self.K[f, 0])
        return float(k)

    # ------------------------------------------------------------ time domain
    @staticmethod
    def _modes(Cm, Km):
        """Congruence diagonalisation of the pencil (Cm, Km)."""
        trC, trK = np.trace(Cm), np.trace(Km)
        if trC > 0 and trK > 0:
            T0 = trC / trK
        elif trC > 0:
            T0 = trC
        else:
            T0 = 1.0
        Cs = Cm / T0
        d, V = scipy.linalg.eigh(Cs, Cs + Km)
        l = np.einsum("ij,jk,ki->i", V.T, Km, V)
        dyn = d > 1e-11
        return T0, d, l, V, dyn

    @classmethod
    def _solve_modal(cls, Cm, Km, b, impulse):
        """Response for t > 0 of  C x' + K x = b H(t) + impulse delta(t), x(0-) = 0.

        Returns (x0plus, const, slope, amps, rates): for t > 0
            x(t) = const + slope t + sum_i amps[:, i] exp(-rates[i] t)
        and x(0+) = x0plus."""
        n = Km.shape[0]
        T0, d, l, V, dyn = cls._modes(Cm, Km)
        g = V.T @ b
        h_imp = V.T @ impulse
        const = np.zeros(n)
        slope = np.zeros(n)
        amps, rates = [], []
        for i in range(n):
            v = V[:, i]
            if not dyn[i]:
                # algebraic mode; it cannot receive an impulse (psd argument)
                assert abs(h_imp[i]) <= 1e-9 * np.linalg.norm(v) * np.linalg.norm(impulse) + 1e-300
                const += v * (g[i] / l[i])
                continue
            y0 = h_imp[i] / (T0 * d[i])
            hh = g[i] / (T0 * d[i])
            lam = l[i] / (T0 * d[i])
            if l[i] < 1e-10:  # a zero-stiffness mode: y = y0 + hh t
                const += v * y0
                slope += v * hh
            else:
                yinf = hh / lam
                const += v * yinf
                amps.append(v * (y0 - yinf))
                rates.append(lam)
        amps = np.array(amps).T if amps else np.zeros((n, 0))
        rates = np.array(rates)
        x0plus = const + amps.sum(axis=1)
        return x0plus, const, slope, amps, rates

    def relaxation_model(self, u0):
        """Probe held at 0 then stepped to u0 at t=0.  Returns a dict with
        F(t) = Finf + sum a_i exp(-rates_i t) for t > 0 and the delta weight
        of the force at t = 0 (impulse, N s)."""
        K, C = self.K, self.C
        if K.shape[0] == 1:
            return dict(Finf=-K[0, 0] * u0, a=np.zeros(0), rates=np.zeros(0),
                        slope=0.0, delta=-C[0, 0] * u0)
        Kff, Cff = K[1:, 1:], C[1:, 1:]
        b = -K[1:, 0] * u0
        imp = -C[1:, 0] * u0
        x0p, const, slope, amps, rates = self._solve_modal(Cff, Kff, b, imp)
        # F = -(K_pp u0 + K_pf x_f + C_pf x_f')
        Kpf, Cpf = K[0, 1:], C[0, 1:]
        Finf = -(K[0, 0] * u0 + Kpf @ const + Cpf @ slope)
        Fslope = -(Kpf @ slope)
        a = -(Kpf @ amps) + (Cpf @ amps) * rates  # d/dt exp(-r t) = -r exp
        delta = -(C[0, 0] * u0 + Cpf @ x0p)
        return dict(Finf=float(Finf), a=np.asarray(a, float), rates=rates,
                    slope=float(Fslope), delta=float(delta))

    def creep_model(self, F):
        n = self.K.shape[0]
        b = np.zeros(n)
        b[0] = F
        x0p, const, slope, amps, rates = self._solve_modal(self.C, self.K, b, np.zeros(n))
        return dict(xinf=float(const[0]), slope=float(slope[0]), a=amps[0].copy(), rates=rates)

    @staticmethod
    def eval_model(mdl, tau, key0):
        tau = np.asarray(tau, float)
        out = np.full(tau.shape, mdl[key0]) + mdl["slope"] * tau
        for a, r in zip(mdl["a"], mdl["rates"]):
            out = out + a * np.exp(-r * tau)
        return out

    def relaxation(self, u0, tau):
        return self.eval_model(self.relaxation_model(u0), tau, "Finf")

    def creep(self, F, tau):
        return self.eval_model(self.creep_model(F), tau, "xinf")


# --------------------------------------------------------------------------- closed forms (for oracle self-checks)
def sls_relax(ke, k, c, u0, t):
    return -u0 * (ke + k * np.exp(-t * k / c))


def sls_creep(ke, k, c, F, t):
    tc = c * (ke + k) / (ke * k)
    return F * (1 / ke - (1 / ke - 1 / (ke + k)) * np.exp(-t / tc))


def burgers_relax(k1, c1, k2, c2, u0, t):
    B = c1 * k2 + k1 * c2 + k1 * c1
    disc = math.sqrt(B * B - 4 * c1 * c2 * k1 * k2)
    r1, r2 = (B - disc) / (2 * c1 * c2), (B + disc) / (2 * c1 * c2)
    A1 = (k1 / c2) * (k2 - c2 * r1) / (r2 - r1)
    A2 = (k1 / c2) * (k2 - c2 * r2) / (r1 - r2)
    return -u0 * (A1 * np.exp(-r1 * t) + A2 * np.exp(-r2 * t))


def burgers_creep(k1, c1, k2, c2, F, t):
    return F / k1 + F * t / c1 + F / k2 * (1 - np.exp(-k2 * t / c2))


SLS = [("spring", "surface", "ground", 7.5), ("spring", "surface", "n1", 7.5),
       ("dashpot", "n1", "ground", 5e-5)]
BURGERS = [("spring", "surface", "n1", 3.0), ("dashpot", "n1", "n2", 2e-5),
           ("spring", "n2", "ground", 11.0), ("dashpot", "n2", "ground", 7e-5)]


def wiechert_creep(ke, k1, c1, k2, c2, F, t):
    t1, t2 = c1 / k1, c2 / k2
    a = t1 * t2 * (ke + k1 + k2)
    b = ke * (t1 + t2) + k1 * t1 + k2 * t2
    disc = math.sqrt(b * b - 4 * a * ke)
    m1, m2 = (b - disc) / (2 * a), (b + disc) / (2 * a)
    P = lambda s: (1 + t1 * s) * (1 + t2 * s)  # noqa: E731
    r1 = P(-m1) / (-m1 * a * (m2 - m1))
    r2 = P(-m2) / (-m2 * a * (m1 - m2))
    return F * (1 / ke + r1 * np.exp(-m1 * t) + r2 * np.exp(-m2 * t))


def _close(a, b, rtol):
    a, b = np.asarray(a), np.asarray(b)
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * np.max(np.abs(b)))


def test_oracle_sls_closed_form():
    net = LinearNet(SLS)
    t = np.linspace(1e-9, 60e-6, 300)
    _close(net.relaxation(-5e-9, t), sls_relax(7.5, 7.5, 5e-5, -5e-9, t), 1e-12)
    _close(net.creep(-35e-9, t), sls_creep(7.5, 7.5, 5e-5, -35e-9, t), 1e-12)
    w = 2 * np.pi * np.logspace(0, 8, 50)
    tau = 5e-5 / 7.5
    ks = np.array([net.kstar(1j * x) for x in w])
    _close(ks, 7.5 + 7.5 * 1j * w * tau / (1 + 1j * w * tau), 1e-12)


def test_oracle_burgers_closed_form():
    net = LinearNet(BURGERS)
    t = np.linspace(1e-9, 80e-6, 300)
    _close(net.relaxation(-5e-9, t), burgers_relax(3.0, 2e-5, 11.0, 7e-5, -5e-9, t), 1e-11)
    _close(net.creep(-35e-9, t), burgers_creep(3.0, 2e-5, 11.0, 7e-5, -35e-9, t), 1e-11)
    w = 2 * np.pi * np.logspace(0, 8, 50)
    ks = np.array([net.kstar(1j * x) for x in w])
    expect = 1 / (1 / 3.0 + 1 / (1j * w * 2e-5) + 1 / (11.0 + 1j * w * 7e-5))
    _close(ks, expect, 1e-12)


def test_oracle_wiechert_closed_form():
    ke, k1, c1, k2, c2 = 6.0, 13.0, 2.6e-5, 2.5, 1e-4
    net = LinearNet([("spring", "surface", "ground", ke), ("spring", "surface", "n1", k1),
                     ("dashpot", "n1", "ground", c1), ("spring", "n2", "surface", k2),
                     ("dashpot", "ground", "n2", c2)])
    t = np.geomspace(1e-10, 5e-4, 200)
    _close(net.relaxation(-5e-9, t), 5e-9 * (ke + k1 * np.exp(-t * k1 / c1) + k2 * np.exp(-t * k2 / c2)),
           1e-12)
    _close(net.creep(-35e-9, t), wiechert_creep(ke, k1, c1, k2, c2, -35e-9, t), 1e-11)


def test_oracle_dashpot_on_probe():
    # Kelvin-Voigt: delta c*|u| then -k u;  reversed Maxwell (dashpot on the probe):
    # impulse drags the inner node along, then F = -k u exp(-k t / c)
    kv = LinearNet([("spring", "surface", "ground", 7.5), ("dashpot", "surface", "ground", 1e-6)])
    m = kv.relaxation_model(-5e-9)
    assert m["Finf"] == pytest.approx(7.5 * 5e-9, rel=1e-14) and len(m["a"]) == 0
    assert m["delta"] == pytest.approx(1e-6 * 5e-9, rel=1e-14)
    rm = LinearNet([("dashpot", "surface", "n1", 2e-5), ("spring", "n1", "ground", 4.0)])
    t = np.linspace(1e-9, 30e-6, 100)
    _close(rm.relaxation(-5e-9, t), 4.0 * 5e-9 * np.exp(-4.0 * t / 2e-5), 1e-12)
    assert rm.relaxation_model(-5e-9)["delta"] == pytest.approx(0.0, abs=1e-25)
    # creep of the reversed Maxwell = Maxwell creep
    _close(rm.creep(-35e-9, t), -35e-9 / 4.0 - 35e-9 * t / 2e-5, 1e-12)


def _laplace_check(net, rtol=1e-9):
    """Oracle-vs-oracle: Laplace transform of the modal time-domain solution equals
    the direct frequency-domain solve, for relaxation and for creep."""
    u0, F = -5e-9, -35e-9
    rm = net.relaxation_model(u0)
    cm = net.creep_model(F)
    trC, trK = np.trace(net.C), np.trace(net.K)
    w0 = trK / trC if trC > 0 and trK > 0 else 1e5  # natural rate scale of the network
    rates = np.concatenate([rm["rates"], cm["rates"], [w0]])
    rates = rates[rates > 0]
    for s in [1j * w for w in np.geomspace(0.1 * rates.min(), 10 * rates.max(), 15)] + [
            w0 * (0.3 + 1j)]:
        Fhat = rm["delta"] + rm["Finf"] / s + rm["slope"] / s**2 + sum(
            a / (s + r) for a, r in zip(rm["a"], rm["rates"]))
        expect = -net.kstar(s) * u0 / s
        assert abs(Fhat - expect) <= rtol * abs(expect) + 1e-300
        xhat = cm["xinf"] / s + cm["slope"] / s**2 + sum(
            a / (s + r) for a, r in zip(cm["a"], cm["rates"]))
        expect = net.compliance_hat(s) * F / s
        assert abs(xhat - expect) <= rtol * abs(expect)


# --------------------------------------------------------------------------- random networks
@st.composite
def networks(draw):
    m = draw(st.integers(0, 6))
    names = [PROBE] + [f"n{i}" for i in range(1, m + 1)]
    order = draw(st.permutations(names))
    attached = [GROUND]
    pairs = []
    for nm in order:  # random spanning tree rooted at ground
        pairs.append((nm, draw(st.sampled_from(attached))))
        attached.append(nm)
    allnodes = [GROUND] + names
    for _ in range(draw(st.integers(0, m + 3))):
        a = draw(st.sampled_from(allnodes))
        b = draw(st.sampled_from([x for x in allnodes if x != a]))
        pairs.append((a, b))
    # a node other than ground and the probe joined by one element only carries no force and is refused
    # as a modelling error (a typo such as 'grund'): give every such node a second element
    for nm in names[1:]:
        ends = [x for pair in pairs for x in pair if nm in pair and x != nm]
        if len(ends) == 1:
            pairs.append((nm, draw(st.sampled_from([x for x in allnodes if x != nm]))))
    elements = []
    for a, b in pairs:
        if draw(st.booleans()):
            a, b = b, a
        if draw(st.booleans()):
            elements.append(("spring", a, b, 10 ** draw(st.floats(0.0, 2.0))))
        else:
            elements.append(("dashpot", a, b, 10 ** draw(st.floats(-6.0, -4.0))))
    return elements


def _to_dict(elements, name="random"):
    return {"name": name, "elements": [
        {"type": t, "between": [a, b], ("k" if t == "spring" else "c"): float(v)}
        for t, a, b, v in elements]}


def _sample_taus(rates, n=60):
    rates = np.asarray([r for r in rates if r > 0])
    if rates.size == 0:
        return np.linspace(1e-9, 1e-4, n)
    lo, hi = 1e-3 / rates.max(), 8.0 / rates.min()
    return np.unique(np.concatenate([[1e-6 / rates.max()], np.geomspace(lo, hi, n)]))


@pytest.fixture(scope="module")
def sn():
    import springnet

    return springnet


# No shrink phase: springnet calls cost 0.1-1 s each, and shrinking a failure
# can take many minutes; generation starts from small networks anyway, and the
# hand-picked @example cases below cover the corner cases explicitly.
PROP = settings(max_examples=25, deadline=None, database=None,
                phases=(Phase.explicit, Phase.reuse, Phase.generate),
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
# the time-domain springnet-vs-oracle tests: in the default run the corner cases and FEW random networks,
# with -m slow MANY (the frequency domain, cheap, runs MANY in the default run)
FEW, MANY = 3, 25
SIZES = [pytest.param(FEW, id="few"), pytest.param(MANY, id="many", marks=pytest.mark.slow)]

CORNER_CASES = [
    # pure dashpot on the probe: relaxation F = 0 after the impulse, creep x = F t / c
    [("dashpot", "surface", "ground", 1e-4)],
    # pure spring, nothing to integrate
    [("spring", "surface", "ground", 7.5)],
    # spring-only (algebraic) internal node in series with a Kelvin-Voigt unit
    [("spring", "surface", "n1", 3.0), ("spring", "n1", "ground", 5.0),
     ("dashpot", "n1", "ground", 1e-5)],
    # dashpot-only internal node (dashpots in series)
    [("spring", "surface", "ground", 3.0), ("dashpot", "surface", "n1", 2e-5),
     ("dashpot", "n1", "ground", 5e-5)],
    # held step drags a spring-connected pair through a dashpot; the pair's
    # stiffness block is floating (no spring path to probe or ground)
    [("spring", "surface", "ground", 3.0), ("dashpot", "surface", "n1", 2e-5),
     ("spring", "n1", "n2", 4.0), ("dashpot", "n2", "ground", 1e-5)],
    # chain of two dashpots between spring-held nodes: the damping matrix of the free
    # nodes is singular (no dashpot reaches ground), yet the pencil is regular, index 1
    [("spring", "surface", "ground", 3.0), ("spring", "surface", "n1", 2.0),
     ("dashpot", "n1", "n2", 1e-5), ("dashpot", "n2", "n3", 2e-5), ("spring", "n3", "ground", 4.0)],
    # found by the property test: a flow mode (dashpot to ground behind a spring) whose rate the numeric
    # elimination leaves at ~1e-10 instead of 0, beside a floating dashpot cluster with a loop; the
    # step response once went through y_inf = -A^-1 b (~1e6 m) and lost 30% of the instant creep (it also
    # held a dangling spring to a node n5, which carried no force; such a node is refused now)
    [("dashpot", "n2", "ground", 2.66e-05), ("spring", "n1", "n2", 23.848), ("spring", "surface", "n1", 1.009),
     ("dashpot", "n3", "n1", 8.12e-05), ("dashpot", "n6", "n1", 9.94e-05),
     ("spring", "n6", "n4", 12.15), ("dashpot", "n3", "n4", 2.383e-06), ("dashpot", "surface", "n1", 3.085e-06),
     ("dashpot", "n4", "surface", 5.666e-05), ("spring", "n4", "n3", 41.12)],
    # probe reaches ground only through another node, with parallel duplicates
    [("spring", "n1", "surface", 2.0), ("spring", "surface", "n1", 5.0),
     ("dashpot", "n1", "surface", 3e-6), ("dashpot", "ground", "n1", 4e-5),
     ("spring", "n2", "n1", 9.0), ("dashpot", "n2", "ground", 1e-6)],
]


def corner_cases(f):
    for c in CORNER_CASES:
        f = example(c)(f)
    return f


def check_networks(check, examples):
    """``check(elements)`` on every corner case and on ``examples`` random networks."""
    @settings(PROP, max_examples=examples)
    @corner_cases
    @given(networks())
    def run(elements):
        check(elements)
    run()


@PROP
@corner_cases
@given(networks())
def test_oracle_self_consistency(elements):
    """Laplace transform of the oracle's time-domain answers == direct solve."""
    _laplace_check(LinearNet(elements))


@pytest.mark.parametrize("examples", SIZES)
def test_relaxation_random(sn, examples):
    check_networks(lambda elements: _relaxation(sn, elements), examples)


def _relaxation(sn, elements):
    net = LinearNet(elements)
    u0, t_step = -5e-9, 1e-6
    mdl = net.relaxation_model(u0)
    tau = _sample_taus(mdl["rates"])
    times = np.concatenate([np.linspace(0, 0.9 * t_step, 5), t_step + tau])
    r = sn.from_dict(_to_dict(elements)).relaxation(
        displacement=u0, t_step=t_step, duration=float(times[-1]), times=times)
    t = np.asarray(r.timeseries["t"])
    Fg = np.asarray(r.timeseries["force"])
    kmax = max([v for ty, *_, v in elements if ty == "spring"] + [1.0])
    after = t > t_step
    expect = net.eval_model(mdl, t[after] - t_step, "Finf")
    scale = max(np.abs(expect).max(), abs(u0) * kmax)
    np.testing.assert_allclose(Fg[after], expect, rtol=1e-7, atol=1e-7 * scale,
                               err_msg=f"relaxation of {elements}")
    np.testing.assert_allclose(Fg[t < t_step], 0.0, atol=1e-12 * scale)


@pytest.mark.parametrize("examples", SIZES)
def test_creep_random(sn, examples):
    check_networks(lambda elements: _creep(sn, elements), examples)


def _creep(sn, elements):
    net = LinearNet(elements)
    F, t_step = -35e-9, 1e-6
    mdl = net.creep_model(F)
    tau = _sample_taus(mdl["rates"])
    times = np.concatenate([np.linspace(0, 0.9 * t_step, 5), t_step + tau])
    r = sn.from_dict(_to_dict(elements)).creep(
        force=F, t_step=t_step, duration=float(times[-1]), times=times)
    t = np.asarray(r.timeseries["t"])
    x = np.asarray(r.timeseries["surface"])
    after = t > t_step
    expect = net.eval_model(mdl, t[after] - t_step, "xinf")
    kmax = max([v for ty, *_, v in elements if ty == "spring"] + [1.0])
    scale = max(np.abs(expect).max(), abs(F) / kmax)
    np.testing.assert_allclose(x[after], expect, rtol=1e-7, atol=1e-7 * scale,
                               err_msg=f"creep of {elements}")
    np.testing.assert_allclose(x[t < t_step], 0.0, atol=1e-12 * scale)


@PROP
@corner_cases
@given(networks())
def test_dynamic_random(sn, elements):
    net = LinearNet(elements)
    freqs = np.logspace(0, 8, 40)
    r = sn.from_dict(_to_dict(elements)).dynamic(frequencies=freqs)
    f = np.asarray(r.spectrum["frequency"])
    np.testing.assert_allclose(f, freqs, rtol=1e-12)
    ks = np.array([net.kstar(2j * np.pi * x) for x in f])
    # round-off floor: condensing K + iwC costs ~eps * max|entries| absolutely, which
    # can exceed 1e-9 |K*| when K* is far smaller than the element stiffnesses
    zscale = np.array([np.abs(net.K + 2j * np.pi * x * net.C).max() for x in f])
    atol = 1e-9 * np.abs(ks) + 1e-13 * zscale
    assert_close_pointwise(r.spectrum["storage"], ks.real, 1e-7, atol, f"K' of {elements}")
    assert_close_pointwise(r.spectrum["loss"], ks.imag, 1e-7, atol, f"K'' of {elements}")
    # tan = K''/K'; its tolerance follows from the K', K'' tolerances by propagation:
    # d tan = dK''/|K'| + |K''| dK'/K'^2  (K' may be tiny next to K'')
    good = np.abs(ks.real) > 1e-6 * np.abs(ks)
    kr, ki, at = np.abs(ks.real[good]), np.abs(ks.imag[good]), atol[good]
    tol_tan = (1e-7 * ki + at) / kr + ki * (1e-7 * kr + at) / kr ** 2
    assert_close_pointwise(np.asarray(r.spectrum["loss_tangent"])[good],
                           ks.imag[good] / ks.real[good], 0.0, tol_tan, f"tan delta of {elements}")


@pytest.mark.parametrize("examples", SIZES)
def test_relaxation_long_time_equals_static_stiffness(sn, examples):
    check_networks(lambda elements: _long_time(sn, elements), examples)


def _long_time(sn, elements):
    net = LinearNet(elements)
    u0, t_step = -5e-9, 1e-6
    mdl = net.relaxation_model(u0)
    kstat = net.static_stiffness()
    # oracle vs oracle: modal long-time limit == condensed static stiffness
    kmax = max([v for ty, *_, v in elements if ty == "spring"] + [1.0])
    assert abs(mdl["Finf"] - (-kstat * u0)) <= 1e-9 * abs(u0) * kmax
    rates = mdl["rates"][np.abs(mdl["a"]) > 1e-14 * abs(u0) * kmax]
    t_end = t_step + (40.0 / rates.min() if rates.size else 1e-5)
    assert abs(mdl["slope"]) * t_end <= 1e-12 * abs(u0) * kmax  # a held probe: no drift
    times = np.array([0.0, 0.5 * t_step, t_end])
    r = sn.from_dict(_to_dict(elements)).relaxation(
        displacement=u0, t_step=t_step, duration=t_end, times=times)
    t = np.asarray(r.timeseries["t"])
    Fg = np.asarray(r.timeseries["force"])
    assert t[-1] == pytest.approx(t_end, rel=1e-12)
    assert abs(Fg[-1] - (-kstat * u0)) <= 1e-7 * abs(u0) * kmax, (elements, Fg[-1], -kstat * u0)
