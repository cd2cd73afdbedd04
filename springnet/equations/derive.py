"""Sympy derivation of the equations of the massless nodes, per phase.

Phases (docs/physics.md §3-§6):

* ``free``: every node but ground moves; an external force ``F`` acts on the probe.
* ``held``: the probe position ``u`` and velocity ``ud`` are prescribed (relaxation,
  dynamic, and tip contact).

Force balance at every free node. Nodes touched by a rate element (dashpot,
hertz_dashpot, custom law with ``v``) are *dynamic*: their balances are linear
in the node velocities, ``C(x) xdot = g(x)``. Nodes touched by springs only are
*algebraic*. A cluster of dynamic nodes joined to no fixed node through rate
elements ("floating") moves freely as a whole: its members' relative positions
are states and the cluster's common position is algebraic, fixed by the sum of
the cluster's balances (in which internal dashpot forces cancel).
Algebraic unknowns are eliminated exactly when their equations are linear, and
kept as a residual solved by Newton's method at run time when not (dmt).

Three forms: ``numeric`` (the parameters' values folded in, what the bench experiments run), symbolic
(``numeric=False``: the parameters' symbols, simplified, for ``show``), and ``runtime`` (the tip scene's:
one symbol per parameter, its value given at run time, so that one generated code serves every value;
the equations expanded as the numeric form's, the checks made on the values, and a matrix of parameters
only that the numeric form inverts — the damping matrix of a linear dashpot cluster, the stiffness matrix
of linear spring-only nodes — left as symbols for its inverse, computed at run time: PhaseSystem.inverses).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..errors import SpringnetError
from ..network.elements import E_SYM
from ..network.graph import GROUND, Graph, Network

PHASES = ("free", "held")


@dataclass
class LinearForm:
    """``ydot = A y + B w`` with inputs ``w`` (held: [u, ud]; free: [F]); outputs ``o = Cy y + Dw w``."""
    A: np.ndarray
    B: np.ndarray
    outputs: dict = field(default_factory=dict)   # name -> (Cy row, Dw row), for linear outputs only


@dataclass
class PhaseSystem:
    phase: str
    network: Network
    numeric: bool
    state_names: list
    y: list
    input_names: list
    inputs: list
    z_names: list
    z: list
    z_explicit: dict | None          # z symbol -> expression in y, inputs (None if implicit)
    residual: list                   # algebraic residuals G(y, z, w) = 0 (implicit case)
    rhs: list                        # ydot in y, inputs (and z if implicit)
    positions: dict                  # node -> expression
    outputs: dict                    # name -> expression
    state_matrix: np.ndarray         # y = S @ x_nodes (x over network.nodes), numeric
    dynamic_nodes: list
    algebraic_nodes: list
    floating: list                   # list of (anchor, [members])
    balances: dict                   # node -> balance expression (before elimination), for show
    rates: dict = field(default_factory=dict)   # rate element -> (f1, rate v): its power is f1 v^2
    linear: LinearForm | None = None
    runtime: bool = False
    parameters: dict = field(default_factory=dict)   # runtime: parameter symbol -> SI value
    inverses: list = field(default_factory=list)     # runtime: (S, M) sympy matrices, S = M^-1 at run time

    @property
    def implicit(self) -> bool:
        return bool(self.z) and self.z_explicit is None


def _sym(name):
    return sp.Symbol(name, real=True)


def fold(expr, params, expand=True):
    """``expr`` (``expand``: expanded first) with its terms that differ by a factor of parameters only summed
    into one, a product of parameters times a sum distributed over it: what sympy does with numbers in the
    numeric form (``2.5 x + 1.5 x = 4 x``, ``2 (x + y) = 2 x + 2 y``), with ``(k1 + k2) x``."""
    if expand:
        expr = sp.expand(expr)
    groups = {}

    def terms(e, coeff):
        for term in sp.Add.make_args(e):
            const, rest = [], []
            for f in sp.Mul.make_args(term):
                (const if f.free_symbols <= params else rest).append(f)
            c = coeff * sp.Mul(*const)
            if len(rest) == 1 and rest[0].is_Add:
                terms(rest[0], c)
            else:
                groups.setdefault(sp.Mul(*rest), []).append(c)

    terms(expr, sp.Integer(1))
    return sp.Add(*[sp.Add(*c) * key for key, c in groups.items()])


def _blocks(M):
    """The index sets of the diagonal blocks of ``M`` (its nonzero pattern's connected components)."""
    n = M.shape[0]
    g = Graph()
    for i in range(n):
        g.add_node(i)
        for j in range(n):
            if i != j and (M[i, j] != 0 or M[j, i] != 0):
                g.add_edge(i, j)
    return [sorted(c) for c in g.components()]


def _runtime_inverse(M, name, inverses, params):
    """A matrix of symbols ``S`` standing for ``M^-1`` (``M`` of parameters only), computed at run time: ``(S, M)``
    appended to ``inverses``; entries between diagonal blocks of ``M`` zero. (A symbol even for ``1/M_ii``: the
    expressions then carry it, not ``M_ii``, which may be a long sum.)"""
    n = M.shape[0]
    S = sp.zeros(n, n)
    for block in _blocks(M):
        for i in block:
            for j in block:
                S[i, j] = sp.Symbol(f"inv[{name}][{i},{j}]", real=True)
    inverses.append((S, M))
    params |= S.free_symbols            # (a coefficient of parameters only, as they are)
    return S


def derive(net: Network, phase: str = "held", numeric: bool = True, runtime: bool = False) -> PhaseSystem:
    """The phase's equations (the module's docstring): ``numeric`` the values folded in, else symbolic;
    ``runtime`` (``numeric`` then ignored) one symbol per parameter, its value at run time (the outputs then the
    reaction, the surface and the powers, what the tip scene reads: no element's force)."""
    if phase not in PHASES:
        raise ValueError(f"unknown phase {phase!r}")
    if net.springpots:
        el = net.springpots[0]
        raise SpringnetError("a springpot has no finite set of states: a time-domain scene replaces it by a Maxwell "
                             "ladder first (experiments.fractional)", file=el.file, line=el.line, context=el.context)
    if runtime:
        numeric = False
    checked = numeric or runtime             # the checks on the values
    probe = net.probe
    held = phase == "held"
    nodes = net.nodes
    X = {n: _sym(f"x_{n}") for n in nodes}
    V = {n: _sym(f"v_{n}") for n in nodes}
    X[GROUND] = sp.Integer(0)
    V[GROUND] = sp.Integer(0)
    if held:
        u, ud = _sym("u"), _sym("ud")
        X[probe], V[probe] = u, ud
        inputs, input_names = [u, ud], ["u", "ud"]
    else:
        F = _sym("F")
        inputs, input_names = [F], ["F"]
    fixed = {GROUND} | ({probe} if held else set())
    free_nodes = [n for n in nodes if n not in fixed]

    laws = []
    values = {}                     # runtime: parameter symbol -> its value (SI)
    for el in net.elements:
        if runtime:
            f0, f1, vals = el.runtime_law()
            if (f1 == 0) != (el.f1 == 0):
                f0, f1 = el.f0, el.f1       # a rate coefficient zero for this value: its structure, literal
            else:
                values.update(vals)
        else:
            f0 = el.f0 if numeric else el.f0_sym
            f1 = el.f1 if numeric else el.f1_sym
        laws.append((el, f0, f1))
    params = set(values)
    inverses = []
    at_values = {s: sp.Float(v) for s, v in values.items()}

    def value(M):
        return M.xreplace(at_values) if runtime else M

    def expand(e):                  # runtime: products of parameters distributed over sums, as numbers are
        return fold(e, params, expand=False) if runtime else sp.expand(e)

    # -- rate graph and node classification
    rg = Graph()
    for n in nodes + [GROUND]:
        rg.add_node(n)
    for el, f0, f1 in laws:
        if f1 != 0:
            rg.add_edge(el.a, el.b)
    dynamic = [n for n in free_nodes if rg.degree(n) > 0]
    algebraic = [n for n in free_nodes if rg.degree(n) == 0]
    floating, grounded_dyn = [], []
    seen = set()
    for n in dynamic:
        if n in seen:
            continue
        comp = rg.component(n)
        seen |= comp
        members = [m for m in dynamic if m in comp]
        if comp & fixed:
            grounded_dyn += members
        else:
            floating.append((members[0], members))

    # -- states, algebraic unknowns, velocity substitution
    y, names, yd = [], [], []
    Xsub, Vsub = {}, {}
    z, z_names = [], []
    rows = []                       # state_matrix rows over nodes
    idx = {n: i for i, n in enumerate(nodes)}
    for n in dynamic:
        if n in grounded_dyn:
            s = X[n]
            y.append(s); names.append(f"x_{n}")
            d = _sym(f"xdot_{n}"); yd.append(d); Vsub[V[n]] = d
            row = np.zeros(len(nodes)); row[idx[n]] = 1.0; rows.append(row)
    for anchor, members in floating:
        va = _sym(f"vcommon_{anchor}")
        Vsub[V[anchor]] = va
        z.append(X[anchor]); z_names.append(f"x_{anchor}")
        for m in members[1:]:
            r = _sym(f"r_{m}_{anchor}")
            y.append(r); names.append(f"x_{m}-x_{anchor}")
            d = _sym(f"rdot_{m}_{anchor}"); yd.append(d)
            Xsub[X[m]] = X[anchor] + r
            Vsub[V[m]] = va + d
            row = np.zeros(len(nodes)); row[idx[m]] = 1.0; row[idx[anchor]] = -1.0; rows.append(row)
    for n in algebraic:
        z.append(X[n]); z_names.append(f"x_{n}")

    def node_x(n):
        return X[n].xreplace(Xsub) if n in Xsub or X[n] in Xsub else X[n]

    Xfull = {n: (Xsub.get(X[n], X[n]) if isinstance(X[n], sp.Symbol) else X[n]) for n in X}
    forces = {}       # label -> (f0, f1, v) in terms of y, z, yd, inputs
    for el, f0, f1 in laws:
        e = Xfull[el.a] - Xfull[el.b]
        a0 = f0.xreplace({E_SYM: e})
        a1 = f1.xreplace({E_SYM: e})
        if a1 != 0:
            v = sp.expand((V[el.a] - V[el.b]).xreplace(Vsub))
            if any(s.name.startswith("vcommon_") for s in v.free_symbols):
                raise AssertionError("floating cluster velocity did not cancel")  # pragma: no cover
        else:
            v = sp.Integer(0)
        forces[el.label] = (a0, a1, v)

    def balance(n):
        total = sp.Integer(0)
        for el, _, _ in laws:
            if n not in (el.a, el.b):
                continue
            a0, a1, v = forces[el.label]
            f = a0 + a1 * v
            total += -f if el.a == n else f
        if not held and n == probe:
            total += inputs[0]
        return total

    balances = {n: balance(n) for n in free_nodes}
    ctx_file = net.file

    # -- algebraic equations: spring-only nodes and floating clusters
    # (order as z: floating anchors first, then spring-only nodes). Inside a floating cluster the
    # dashpot forces cancel in the sum exactly; drop their floating-point remainders.
    no_rates = {d: 0 for d in yd}
    G = ([sp.expand(sum(balances[m] for m in members)).xreplace(no_rates) for _, members in floating]
         + [balances[n] for n in algebraic])
    for g in G:
        if any(d in g.free_symbols for d in yd):  # pragma: no cover - guaranteed by construction
            raise AssertionError("rate term in an algebraic equation")

    # -- dynamic equations: C(y, z) yd = -B0
    anchors = {a for a, _ in floating}
    dyn_eqs = [balances[n] for n in dynamic if n not in anchors]
    if dyn_eqs:
        Bm = sp.Matrix(dyn_eqs)
        C = Bm.jacobian(yd)
        B0 = Bm.xreplace({d: 0 for d in yd})
        rest = {s: 0 for s in list(y) + list(z) + list(inputs)}
        Crest = C.xreplace(rest)
        if checked:
            try:
                Cnum = np.array(value(Crest).evalf(), dtype=float)
            except TypeError:
                Cnum = None
            if Cnum is None or not np.all(np.isfinite(Cnum)) or np.linalg.matrix_rank(Cnum) < Cnum.shape[0]:
                bad = [n for n in dynamic if n not in anchors]
                raise SpringnetError(
                    f"the dashpot cluster at nodes {', '.join(bad)} leaves the damping matrix singular "
                    f"(a rate coefficient vanishes at rest, e.g. a hertz_dashpot with no dashpot in parallel)",
                    file=ctx_file)
        if numeric and not C.free_symbols:
            Cinv = np.linalg.inv(np.array(C.evalf(), dtype=float))
            rhs = list(sp.Matrix(-Cinv) * B0)
        elif runtime and C.free_symbols <= params:
            rhs = [fold(r, params, expand=False) for r in -_runtime_inverse(C, f"C_{phase}", inverses, params) * B0]
        else:
            rhs = list(C.LUsolve(-B0))
    else:
        rhs = []

    # -- eliminate algebraic unknowns
    z_explicit = None
    residual = list(G)
    if z:
        Gm = sp.Matrix(G)
        Jz = Gm.jacobian(z)
        linear = not (Jz.free_symbols & set(z))
        if linear:
            G0 = Gm.xreplace({s: 0 for s in z})
            if checked and not value(Jz).free_symbols:
                Jn = np.array(value(Jz).evalf(), dtype=float)
                if np.linalg.matrix_rank(Jn) < len(z):
                    raise SpringnetError(
                        f"the spring-only nodes {', '.join(z_names)} are not held in place: the stiffness matrix is "
                        "singular (check for zero stiffness)", file=ctx_file)
            if numeric and not Jz.free_symbols:
                sol = list(sp.Matrix(-np.linalg.inv(Jn)) * G0)
            elif runtime and Jz.free_symbols <= params:
                sol = list(-_runtime_inverse(Jz, f"K_{phase}", inverses, params) * G0)
            else:
                sol = list(Jz.LUsolve(-G0))
                if not checked:
                    sol = [sp.simplify(s) for s in sol]
            z_explicit = dict(zip(z, sol))
            rhs = [expand(r.xreplace(z_explicit)) if checked else sp.simplify(r.xreplace(z_explicit))
                   for r in rhs]
        elif checked:
            try:
                Jrest = np.array(value(Jz.xreplace({s: 0 for s in list(y) + list(z) + list(inputs)})).evalf(),
                                 dtype=float)
            except TypeError:           # a complex or symbolic entry
                Jrest = np.full((len(z), len(z)), np.nan)
            if not np.all(np.isfinite(Jrest)):
                raise SpringnetError(
                    f"the spring-only nodes {', '.join(z_names)} have no finite stiffness at rest (a law whose slope "
                    "at rest is infinite or not real, e.g. a square root of the extension): Newton's method on their "
                    "positions cannot start there (a dashpot in parallel makes them dynamic nodes)",
                    file=ctx_file)
            if np.linalg.matrix_rank(Jrest) < len(z):
                raise SpringnetError(
                    f"the spring-only nodes {', '.join(z_names)} have a singular stiffness at rest", file=ctx_file)

    def finish(expr):
        if z_explicit is not None:
            expr = expr.xreplace(z_explicit)
        return expand(expr) if checked else sp.simplify(expr)

    ydsub = dict(zip(yd, rhs))
    positions = {n: finish(Xfull[n]) for n in nodes}
    outputs = {}
    rates = {}
    reaction = sp.Integer(0)
    for el, _, _ in laws:
        a0, a1, v = forces[el.label]
        v = v.xreplace(ydsub)
        f = a0 + a1 * v
        if not runtime:                 # (the tip scene reads the reaction and the powers only)
            outputs[f"force_{el.label}"] = finish(f)
        if a1 != 0:
            # the power f1 v^2 is kept as a product: expanding it would square the size of v
            vf, a1f = finish(v), finish(a1)
            rates[el.label] = (a1f, vf)
            outputs[f"power_{el.label}"] = a1f * vf * vf
        if probe in (el.a, el.b):
            reaction += -f if el.a == probe else f
    outputs["reaction"] = finish(reaction)
    outputs["surface"] = positions[probe]

    sys = PhaseSystem(phase=phase, network=net, numeric=numeric, state_names=names, y=y,
                      input_names=input_names, inputs=inputs, z_names=z_names, z=z,
                      z_explicit=z_explicit, residual=residual, rhs=rhs, positions=positions,
                      outputs=outputs, state_matrix=np.array(rows).reshape(len(rows), len(nodes)),
                      dynamic_nodes=dynamic, algebraic_nodes=algebraic, floating=floating,
                      balances=balances, rates=rates, runtime=runtime, parameters=values, inverses=inverses)
    if numeric and not sys.implicit:
        sys.linear = _linear_form(sys)
    return sys


def linear_coefficients(expr, syms):
    """(row, constant) if ``expr`` is affine in ``syms`` with numeric coefficients, else None.

    Reads the coefficients off the expanded sum (linear in its number of terms; no differentiation)."""
    expr = sp.expand(sp.sympify(expr))
    index = {s: i for i, s in enumerate(syms)}
    row = np.zeros(len(syms))
    const = 0.0
    for term, coeff in expr.as_coefficients_dict().items():
        if not coeff.is_number:
            return None
        if term == 1:
            const += float(coeff)
        elif term in index:
            row[index[term]] += float(coeff)
        else:
            return None
    return row, const


def _const_matrix(exprs, syms):
    rows = []
    for e in exprs:
        rc = linear_coefficients(e, syms)
        if rc is None or rc[1] != 0.0:
            return None
        rows.append(rc[0])
    return np.array(rows).reshape(len(exprs), len(syms))


def _linear_form(sys: PhaseSystem) -> LinearForm | None:
    syms = list(sys.y) + list(sys.inputs)
    M = _const_matrix(sys.rhs, syms)
    if M is None:
        return None
    n = len(sys.y)
    lf = LinearForm(A=M[:, :n], B=M[:, n:])
    for name, expr in list(sys.outputs.items()) + [(f"x_{k}", v) for k, v in sys.positions.items()]:
        if name.startswith("power_"):
            continue                     # quadratic by construction
        rc = linear_coefficients(expr, syms)
        if rc is not None and rc[1] == 0.0:
            lf.outputs[name] = (rc[0][:n], rc[0][n:])
    return lf


class NoRestMatrix(SpringnetError):
    """A phase without a finite real state matrix at rest (a law whose slope there is infinite or not
    real); the message says which phase and what the Jacobian holds."""


def rest_state_matrix(sysm: PhaseSystem) -> np.ndarray:
    """The state matrix A of ydot = A y + B w: exact for a linear phase, linearised about rest (y = 0,
    inputs 0, algebraic nodes 0) otherwise — with nonlinear algebraic nodes (residuals G(y, z, w) = 0)
    through the implicit function, A = f_y - f_z G_z^-1 G_y. Its eigenvalues are the phase's rates
    (relaxation times, stiffness). Raises :class:`NoRestMatrix` when it is not finite and real."""
    if sysm.linear is not None:
        return sysm.linear.A
    n = len(sysm.y)
    if not n:
        return np.zeros((0, 0))
    rest = {s: 0 for s in list(sysm.y) + list(sysm.z) + list(sysm.inputs)}

    def at_rest(M, what):
        M = M.xreplace(rest).evalf()
        try:
            out = np.array(M, dtype=complex).reshape(M.shape)
        except TypeError:
            out = None
        if out is None or not np.all(np.isfinite(out)) or np.any(out.imag != 0):
            bad = next((v for v in M if not (v.is_number and v.is_finite and v.is_real)), None)
            raise NoRestMatrix(f"the {sysm.phase} phase has no finite real state matrix at rest ({what} holds {bad}: "
                               "a law whose slope at rest is infinite or not real)")
        return out.real

    f = sp.Matrix(sysm.rhs)
    A = at_rest(f.jacobian(list(sysm.y)), "d ydot/d y")
    if sysm.implicit:
        G = sp.Matrix(sysm.residual)
        Gz = at_rest(G.jacobian(list(sysm.z)), "the residuals' d G/d z")
        A = A - at_rest(f.jacobian(list(sysm.z)), "d ydot/d z") @ np.linalg.solve(
            Gz, at_rest(G.jacobian(list(sysm.y)), "the residuals' d G/d y"))
    return A
