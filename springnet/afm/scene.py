"""Tip experiments over a model: the phases, their equations and generated code (docs/physics.md §5-§8).

A *scene* couples the sample (a network, or a static force law) to a tip that
is either prescribed (``z_tip = z_c + A sin(w t)``) or carried by an n-mode
cantilever. Every phase has one state vector

    Y = [z_1..z_n, v_1..v_n, y (the network's states in this phase), q (quadratures)]

and generated functions ``rhs``, ``event`` (the exit condition: a root falling
through zero ends the phase), ``obs`` (observables) and ``pos`` (all node
positions, so that the next phase starts from the same positions). Runtime
parameters live in ``P`` (drive, z_c, attraction, cantilever, then the model's own parameters), so a
sweep or a fit over setpoint, frequency or any of the model's parameters reuses one compiled scene: the
generated code holds no parameter value, only the structure (which elements join which nodes, which
nodes are algebraic). P's layout:

    P_BASE | k, w, Q of every mode | w_d2, F_2 | the model's parameters | derived entries

The model's parameters are the symbols of its elements' laws (a name from ``parameters:``, or an element's
own value, ``k_2``) or of its static law, in SI; the derived entries are what the code would otherwise
compute from them at every call (a Hertz coefficient, ``k/c``, the inverse of a constant damping matrix),
computed once by :meth:`Scene.parameters` from ``derived_source``.

Where the values cannot be runtime entries the code holds them as literals, for that model only
(``Scene.literal`` says why): a value that is structural (a custom law's rate coefficient zero, which
makes its nodes spring-only), a derivation's check that the symbolic form cannot pass where the values
do, or a derived entry that is not a finite double (a law overflowing at these values, which the literal
form's exact arithmetic carries).
"""
from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..equations.derive import derive
from ..equations.pycodegen import FunctionWriter, _literal, compile_source
from ..errors import SpringnetError
from ..network.graph import runtime_symbol
from ..network.static import LAWS, reduced_modulus

from ..solver.tables import OBSERVABLES, P_BASE, QUADRATURES, QUADRATURES_2, p_index  # noqa: F401


@dataclass
class ScenePhase:
    name: str
    n_net: int
    state_names: list
    next_phase: str
    exit_direction: int            # -1: the event falling through 0 ends the phase; +1 rising
    node_names: list
    state_matrix: np.ndarray       # network y = S @ x_nodes
    implicit: bool
    nz: int
    in_contact: bool
    z_nodes: list = field(default_factory=list)
    fns: dict = field(default_factory=dict)
    nq: int = len(QUADRATURES)     # quadratures at the end of the state (more with a bimodal drive)

    def size(self, n_modes):
        return 2 * n_modes + self.n_net + self.nq


class Scene:
    """Symbolic phases of a tip experiment and their generated code. ``literal``: the model's values as
    literals in the code, as where they cannot be runtime entries of P (for comparisons)."""

    def __init__(self, model, n_modes: int, prescribed: bool = False, bimodal: bool = False, literal: bool = False):
        self.model = model
        self.n = 0 if prescribed else n_modes
        self.prescribed = prescribed
        # mode 2 driven too, F_2 cos(w_d2 t), w_d2 = P[i_omega2], F_2 = P[i_omega2 + 1] (always there)
        self.bimodal = bool(bimodal) and self.n >= 2
        self.quadratures = QUADRATURES + (QUADRATURES_2 if self.bimodal else [])
        self.static = model.spec.is_static
        t = sp.Symbol("t", real=True)
        self.t = t
        self._fixed = len(P_BASE) + 3 * max(self.n, 1) + 2
        self.P = [sp.Symbol(f"P_{i}", real=True) for i in range(self._fixed)]
        P = self.P
        n = self.n
        zs = [sp.Symbol(f"zm{i + 1}", real=True) for i in range(n)]
        vs = [sp.Symbol(f"vm{i + 1}", real=True) for i in range(n)]
        self.zs, self.vs = zs, vs
        omega, F1, zc, HR6, a0, Ap = P[:6]
        if prescribed:
            z_tip = zc + Ap * sp.sin(omega * t)
            v_tip = Ap * omega * sp.cos(omega * t)
        else:
            z_tip = zc + sum(zs)
            v_tip = sum(vs)
        self.z_tip, self.v_tip = z_tip, v_tip
        self.literal = None                # why (some of) the model's values are literals in the code, or None
        try:
            if literal:
                raise _Literal("asked for")
            self._build(runtime=True)
            self._check_derived()
        except _Literal as why:
            self.literal = str(why)
            self._build(runtime=False)

    def _build(self, runtime):
        del self.P[self._fixed:]
        self.parameter_names = []          # the model's parameters, P[i_params:i_derived] (SI)
        self._params = {"symbols": {}, "inverses": [], "derived": {}}   # derivation symbol -> P; S = M^-1; hoisted
        self.phases: dict[str, ScenePhase] = {}
        self._exprs = {}
        if self.static:
            self._static_phases(runtime)
        else:
            self._network_phases(runtime)
        for ph in self.phases.values():
            ph.nq = len(self.quadratures)
        self._generate()

    @property
    def i_omega2(self) -> int:
        """P's index of mode 2's drive frequency w_d2 (rad/s); F_2 follows it."""
        return len(P_BASE) + 3 * max(self.n, 1)

    @property
    def i_params(self) -> int:
        """P's index of the model's first parameter (``parameter_names`` follow in order)."""
        return self.i_omega2 + 2

    @property
    def i_derived(self) -> int:
        """P's index of the first derived entry (computed from the model's parameters by :meth:`parameters`)."""
        return self.i_params + len(self.parameter_names)

    @property
    def parameter_index(self) -> dict:
        """The model's parameter name -> its index in P (empty where the code holds the values: ``literal``)."""
        return {name: self.i_params + i for i, name in enumerate(self.parameter_names)}

    def _parameter(self, sym, name):
        """The P symbol of the model's parameter ``name`` (derivation symbol ``sym``), a new entry on first use."""
        table = self._params["symbols"]
        if sym not in table:
            if name not in self.parameter_names:
                if len(self.P) != self.i_derived:       # pragma: no cover - parameters come first
                    raise AssertionError("a model parameter after a derived entry")
                self.parameter_names.append(name)
                self.P.append(sp.Symbol(f"P_{len(self.P)}", real=True))
            table[sym] = self.P[self.i_params + self.parameter_names.index(name)]
        return table[sym]

    def _entry(self):
        self.P.append(sp.Symbol(f"P_{len(self.P)}", real=True))
        return self.P[-1]

    # ------------------------------------------------------------------ phases
    def _network_phases(self, runtime):
        net = self.model.network
        omega, F1, zc, HR6, a0, Ap = self.P[:6]
        systems = {}
        if runtime:
            try:
                systems = {ph: derive(net, ph, runtime=True) for ph in ("free", "held")}
            except SpringnetError as err:
                derive(net, "free")          # the values' own error, if they have one
                derive(net, "held")
                raise _Literal(f"the runtime form fails a check the values pass ({err.problem})") from None
            names = {}
            for el in net.elements:
                for k, sname in el.symbol_names.items():
                    names[runtime_symbol(sname)] = sname
            for sysm in systems.values():
                for sym in sysm.parameters:
                    self._parameter(sym, names[sym])
            if any(sym not in self._params["symbols"] for el in net.elements for sym in el.runtime_law()[2]):
                self.literal = ("a custom law's rate coefficient is zero at these values (its nodes spring-only): "
                                "its element holds its values as literals")
            inverted = {}                    # the same matrix in both phases: one inverse
            for ph, sysm in systems.items():
                for S, M in sysm.inverses:
                    M = sp.ImmutableMatrix(M.xreplace(self._params["symbols"]))
                    if M not in inverted:
                        inverted[M] = S.applyfunc(lambda s: self._entry() if s.is_Symbol else s)
                        self._params["inverses"].append((inverted[M], M))
                    self._params["symbols"].update({a: b for a, b in zip(S, inverted[M]) if a.is_Symbol})
        for name, held in (("free", False), ("contact", True)):
            sysm = systems.get("held" if held else "free") or derive(net, "held" if held else "free")
            ysafe = [sp.Symbol(f"yn{i}", real=True) for i in range(len(sysm.y))]
            zsafe = [sp.Symbol(f"zz{i}", real=True) for i in range(len(sysm.z))] if sysm.implicit else []
            sub = dict(self._params["symbols"])
            sub.update(zip(sysm.y, ysafe))
            sub.update(dict(zip(sysm.z, zsafe)) if sysm.implicit else {})
            if held:
                u, ud = sysm.inputs
                sub[u] = self.z_tip
                sub[ud] = self.v_tip
            else:
                sub[sysm.inputs[0]] = sp.Integer(0)
            X = lambda e: sp.sympify(e).xreplace(sub)
            rhs = [X(r) for r in sysm.rhs]
            outs = {k: X(v) for k, v in sysm.outputs.items() if k == "reaction" or k.startswith("power_")}
            pos = [X(sysm.positions[nd]) for nd in net.nodes]
            probe = net.probe
            if held:
                x_s = self.z_tip
                xs_rate = self.v_tip
                R_c = outs["reaction"]
                F_vdw = -HR6 / a0 ** 2
                F_ts = R_c + F_vdw
                gap = sp.Integer(0)
                event = R_c
            else:
                x_s = X(sysm.positions[probe])
                xs_rate = X(_surface_rate(sysm))
                gap = self.z_tip - x_s
                F_vdw = -HR6 / (gap + a0) ** 2
                F_ts = F_vdw
                R_c = sp.Integer(0)
                event = gap
            p_dash = sum((v for k, v in outs.items() if k.startswith("power_")), sp.Integer(0))
            resid = [X(g) for g in sysm.residual] if sysm.implicit else []
            self._add_phase(name, ysafe, rhs, event, F_ts, R_c, x_s, gap, F_vdw, -x_s, p_dash,
                            -F_vdw * xs_rate, pos, zsafe, resid,
                            ScenePhase(name=name, n_net=len(ysafe), state_names=list(sysm.state_names),
                                       z_nodes=[zn[2:] for zn in sysm.z_names] if sysm.implicit else [],
                                       next_phase="free" if held else "contact", exit_direction=-1,
                                       node_names=list(net.nodes), state_matrix=sysm.state_matrix,
                                       implicit=sysm.implicit, nz=len(zsafe), in_contact=held))

    def _static_phases(self, runtime):
        spec = self.model.spec
        law = LAWS[spec.tip_force]
        if runtime:
            vals = {k: self._parameter(runtime_symbol(k), k) for k in law.values(spec.parameters)}
        else:
            vals = {k: sp.Float(v) for k, v in law.values(spec.parameters).items()}
        omega, F1, zc, HR6, a0, Ap = self.P[:6]
        g = self.z_tip
        vt = self.v_tip
        Es = reduced_modulus(vals)
        for name, contact in (("free", False), ("contact", True)):
            delta = sp.Max(-g, 0) if contact else sp.Integer(0)   # RK stages may overshoot the event
            F_rep, F_diss = law.force(vals, g, vt, a0, contact, Es)
            F_vdw = -HR6 / a0 ** 2 if contact else -HR6 / (g + a0) ** 2
            F_ts = F_vdw + F_rep + F_diss
            R_c = F_rep + F_diss if contact else sp.Integer(0)
            self._add_phase(name, [], [], g, F_ts, R_c, sp.Integer(0), g, F_vdw,
                            delta, -F_diss * vt, sp.Integer(0), [], [], [],
                            ScenePhase(name=name, n_net=0, state_names=[], next_phase="free" if contact else "contact",
                                       exit_direction=+1 if contact else -1, node_names=[],
                                       state_matrix=np.zeros((0, 0)), implicit=False, nz=0, in_contact=contact))

    def _add_phase(self, name, ynet, rhs_net, event, F_ts, R_c, x_s, gap, F_vdw, indentation,
                   p_dash, w_vdw_rate, pos, zsafe, resid, phase: ScenePhase):
        t = self.t
        omega, F1 = self.P[0], self.P[1]
        n = self.n
        omega2, F2 = self.P[self.i_omega2], self.P[self.i_omega2 + 1]
        mode_rhs = []
        for i in range(n):
            k, w, Q = (self.P[p_index(x, i)] for x in ("k", "w", "Q"))
            drive = F1 * sp.cos(omega * t) if i == 0 else F2 * sp.cos(omega2 * t) if (i == 1 and self.bimodal) else 0
            mode_rhs.append(w ** 2 * (drive + F_ts) / k - w ** 2 * self.zs[i] - (w / Q) * self.vs[i])
        if n:
            z1, v1 = self.zs[0], self.vs[0]
            k1, w1, Q1 = (self.P[p_index(x, 0)] for x in ("k", "w", "Q"))
            modes_q = [z1 * sp.cos(omega * t), z1 * sp.sin(omega * t)]
            m1q = [-F_ts * v1, F1 * sp.cos(omega * t) * v1, (k1 / (w1 * Q1)) * v1 ** 2]
            vir = F_ts * z1
        else:
            zrel = self.z_tip - self.P[2]
            modes_q = [zrel * sp.cos(omega * t), zrel * sp.sin(omega * t)]
            m1q = [sp.Integer(0)] * 3
            vir = F_ts * zrel
        quad = modes_q + [-F_ts * self.v_tip, p_dash, w_vdw_rate, vir,
                          sp.Integer(1 if phase.in_contact else 0)] + m1q
        if self.bimodal:
            z2, v2 = self.zs[1], self.vs[1]
            k2, w2, Q2 = (self.P[p_index(x, 1)] for x in ("k", "w", "Q"))
            quad += [z2 * sp.cos(omega2 * t), z2 * sp.sin(omega2 * t), F_ts * z2, -F_ts * v2,
                     F2 * sp.cos(omega2 * t) * v2, (k2 / (w2 * Q2)) * v2 ** 2]
        state = list(self.zs) + list(self.vs) + list(ynet) + [sp.Symbol(f"q{i}", real=True)
                                                              for i in range(len(self.quadratures))]
        rhs = list(self.vs) + mode_rhs + list(rhs_net) + quad
        obs = [F_ts, R_c, x_s, self.z_tip, gap, F_vdw, indentation, self.v_tip]
        self.phases[name] = phase
        self._exprs[name] = dict(state=state, rhs=rhs, event=event, obs=obs, pos=pos, z=zsafe, resid=resid)

    # ------------------------------------------------------------------ codegen
    def _generate(self):
        hoist = _Hoist(self)
        for ex in self._exprs.values():
            if ex["z"]:
                ex["jac"] = list(sp.Matrix(ex["resid"]).jacobian(ex["z"]))
            for k in ("rhs", "obs", "pos", "resid", "jac"):
                if k in ex:
                    ex[k] = [hoist(e) for e in ex[k]]
            ex["event"] = hoist(ex["event"])
        self.derived_source = self._derived_source()
        w = FunctionWriter()
        for name, ex in self._exprs.items():
            state = ex["state"]
            used = set()
            for e in list(ex["rhs"]) + list(ex["obs"]) + list(ex["pos"]) + [ex["event"]] + list(ex["resid"]):
                used |= sp.sympify(e).free_symbols
            for e in ex.get("jac", []):
                used |= sp.sympify(e).free_symbols
            head = [f"    {s.name} = Y[{i}]" for i, s in enumerate(state) if s in used]
            head += [f"    {p.name} = P[{i}]" for i, p in enumerate(self.P) if p in used]
            zs = ex["z"]
            if zs:
                w.add(self._newton_source(name, head, zs, ex["resid"], ex["jac"]))
                head = head + [f"    solvez_{name}(t, Y, P, ZG)"] + [f"    {z.name} = ZG[{i}]" for i, z in enumerate(zs)]
            for fname, exprs, kind in (("rhs", ex["rhs"], "array"), ("obs", ex["obs"], "array"),
                                        ("pos", ex["pos"], "array"), ("event", [ex["event"]], "scalar")):
                lines, printed = w.expr_block(exprs)
                if kind == "scalar":
                    body = head + lines + [f"    return {printed[0]}"]
                    w.add(f"def {fname}_{name}(t, Y, P, ZG):\n" + "\n".join(body) + "\n")
                else:
                    body = head + lines + [f"    out[{i}] = {p}" for i, p in enumerate(printed)] + ["    return out"]
                    w.add(f"def {fname}_{name}(t, Y, P, ZG, out):\n" + "\n".join(body) + "\n")
        self.source = w.source()
        from ..equations.ccodegen import scene_c_source
        self.c_source = scene_c_source(self)      # the same functions as C (solver.csample compiles it)
        self.key = hashlib.sha256(self.source.encode()).hexdigest()[:16]
        self._compile()

    def _compile(self):
        # in Python, the model's entries are read as floats, as the literals they stand for were: arithmetic of
        # them alone raises (ZeroDivisionError, OverflowError) as it did, where numpy's scalars would warn
        source = re.sub(r"^( +P_\d+) = P\[(\d+)\]$",
                        lambda m: f"{m.group(1)} = float(P[{m.group(2)}])" if int(m.group(2)) >= self.i_params
                        else m.group(0), self.source, flags=re.M)
        ns = compile_source(source, f"<springnet scene {self.model.name}>")
        for name, ph in self.phases.items():
            ph.fns = {k: ns[f"{k}_{name}"] for k in ("rhs", "obs", "pos", "event")}
        self.namespace = ns
        self._derived_fn = _derived_function(self.derived_source, self.model.name, self.i_derived)

    def _derived_source(self) -> str:
        """``derived(P)``: the derived entries of P from the model's parameters (in place), in double
        arithmetic (numpy's: an overflow is inf, a square root of a negative nan, never an exception)."""
        w = FunctionWriter()
        w.parts = []
        body = [f"    {p.name} = P[{i}]" for i, p in enumerate(self.P[self.i_params:self.i_derived], self.i_params)]
        for j, (S, M) in enumerate(self._params["inverses"]):
            n = M.shape[0]
            if n == 1:
                body += [f"    {S[0, 0].name} = 1.0/({w.printer.doprint(M[0, 0])})",
                         f"    P[{self.P.index(S[0, 0])}] = {S[0, 0].name}"]
                continue
            lines, printed = w.expr_block(list(M), prefix=f"_m{j}_")
            body += lines + [f"    _M = np.array([{', '.join(printed)}], dtype=float).reshape({n}, {n})",
                             "    _Mi = np.full((%d, %d), np.nan) if not np.all(np.isfinite(_M)) or "
                             "np.linalg.matrix_rank(_M) < %d else np.linalg.inv(_M)" % (n, n, n)]
            for (a, b), s in np.ndenumerate(np.array(S.tolist(), dtype=object)):
                if s.is_Symbol:
                    body += [f"    {s.name} = _Mi[{a}, {b}]", f"    P[{self.P.index(s)}] = {s.name}"]
        for e, s in self._params["derived"].items():        # (an entry may use the entries before it)
            body += [f"    {s.name} = {_arithmetic(e, w.printer)}", f"    P[{self.P.index(s)}] = {s.name}"]
        return "def derived(P):\n" + "\n".join(body + ["    return P"]) + "\n"

    def _check_derived(self):
        """Literals (_Literal) where a derived entry at the model's values is not a finite double."""
        if len(self.P) == self.i_derived:
            return
        P = np.zeros(len(self.P))
        P[self.i_params:self.i_derived] = self._values(self.model)
        self._derived_fn(P)
        bad = [i for i in range(self.i_derived, len(P)) if not math.isfinite(P[i])]
        if bad:
            raise _Literal(f"{len(bad)} derived entries of P are not finite doubles at these values")

    def _newton_source(self, name, head, zs, resid, jac):
        w = FunctionWriter()
        lines, printed = w.expr_block(list(resid) + list(jac), indent="        ")
        nz = len(zs)
        src = [f"def solvez_{name}(t, Y, P, ZG):"] + head
        src += ["    for _it in range(100):"]
        src += [f"        {z.name} = ZG[{i}]" for i, z in enumerate(zs)]
        src += lines
        if nz == 1:
            src += [f"        _g = {printed[0]}", f"        _j = {printed[1]}",
                    "        if _j == 0.0:", "            _j = 1e-300",
                    "        _dz = _g / _j",
                    "        ZG[0] = ZG[0] - _dz",
                    "        if abs(_dz) <= 4e-16 * abs(ZG[0]) or _dz == 0.0:", "            break"]
        else:
            src += [f"        _G = np.array([{', '.join(printed[:nz])}])",
                    f"        _J = np.array([{', '.join(printed[nz:])}]).reshape({nz}, {nz})",
                    "        _dz = np.linalg.solve(_J, _G)",
                    "        for _i in range(%d):" % nz, "            ZG[_i] = ZG[_i] - _dz[_i]",
                    "        if np.max(np.abs(_dz)) <= 4e-16 * np.max(np.abs(ZG[:%d])) or np.max(np.abs(_dz)) == 0.0:" % nz,
                    "            break"]
        src += ["    return ZG"]
        return "\n".join(src) + "\n"

    # ------------------------------------------------------------------ helpers
    def _values(self, model):
        """The model's parameters (SI) in the order of ``parameter_names``."""
        if model.spec.is_static:
            have = LAWS[model.spec.tip_force].values(model.spec.parameters)
        else:
            have = {sname: el.values[k] for el in model.network.elements for k, sname in el.symbol_names.items()}
        missing = [n for n in self.parameter_names if n not in have]
        if missing or model.spec.is_static != self.static:
            raise SpringnetError(f"model '{model.name}' is not of this scene's structure (it has no parameter "
                                 f"{', '.join(missing) or 'of a network'})")
        return np.array([float(have[n]) for n in self.parameter_names])

    def parameters(self, cantilever, tip, z_c, amplitude=0.0, frequency=None, model=None):
        """The runtime parameter vector P: the drive, z_c, the tip's attraction, the cantilever's modes and
        the model's parameters with their derived entries, all SI; ``model`` (default: the scene's) a model
        of the same structure whose values to take."""
        P = np.zeros(len(self.P))
        if len(self.P) > self.i_params:
            P[self.i_params:self.i_derived] = self._values(self.model if model is None else model)
            self._derived_fn(P)
        if self.prescribed:
            omega = 2 * np.pi * frequency
            P[p_index("F1")] = 0.0
        else:
            omega = cantilever.omega_drive          # mode 1's drive (f0, or drive_frequency: §10)
            P[p_index("F1")] = cantilever.drive_force
            for i, (k, w, Q) in enumerate(zip(cantilever.stiffnesses(), cantilever.omegas(), cantilever.Q)):
                if i < self.n:
                    P[p_index("k", i)], P[p_index("w", i)], P[p_index("Q", i)] = k, w, Q
            if self.bimodal and cantilever.bimodal:
                P[self.i_omega2], P[self.i_omega2 + 1] = cantilever.omega_drive_2, cantilever.drive_force_2
        P[p_index("omega")] = omega
        P[p_index("z_c")] = z_c
        P[p_index("HR6")] = tip.HR6
        P[p_index("a0")] = tip.a0
        P[p_index("A_p")] = amplitude
        return P

    # ------------------------------------------------------------------ disk cache (springnet/cache.py)
    def to_cache(self):
        """Every instance attribute as plain data, but the model, the compiled namespace (rebuilt from
        ``source``) and the sympy-valued ones (only the derivation reads them; P as its symbols' names);
        None when an attribute is neither plain nor sympy (then the scene is not cached)."""
        from ..cache import is_plain

        def symbolic(v):
            if isinstance(v, (list, tuple)):
                return all(symbolic(x) for x in v)
            if isinstance(v, dict):
                return all(symbolic(x) for x in v.values())
            return isinstance(v, sp.Basic)

        attrs, dropped = {}, []
        for k, v in vars(self).items():
            if k in ("model", "namespace", "_derived_fn"):
                continue
            if k == "phases":
                v = {name: {f: x for f, x in vars(ph).items() if f != "fns"} for name, ph in v.items()}
            elif k == "P":
                v = [str(s) for s in v]
            if is_plain(v):
                attrs[k] = v
            elif k in ("_exprs", "_params") or symbolic(v):
                dropped.append(k)
            else:
                return None
        return {"attrs": attrs, "dropped": dropped}

    @classmethod
    def from_cache(cls, model, data, args):
        """The scene of :meth:`to_cache`'s ``data`` over ``model`` (its code compiled again from the
        source); ``args`` its constructor's (n_modes, prescribed, bimodal), to derive the dropped
        symbolic attributes should something read them."""
        self = cls.__new__(cls)
        attrs = dict(data["attrs"])
        phases = attrs.pop("phases")
        vars(self).update(attrs)
        self.model = model
        self.phases = {}
        for name, fields in phases.items():
            ph = object.__new__(ScenePhase)
            vars(ph).update(fields)
            self.phases[name] = ph
        self._compile()
        self._symbolic = (list(data["dropped"]), dict(args))
        return self

    def __getattr__(self, name):
        # a scene from the disk cache derives its symbolic attributes again on first use
        symbolic = self.__dict__.get("_symbolic")
        if symbolic is None or name not in symbolic[0] + ["P"]:
            raise AttributeError(f"'{type(self).__name__}' object has no attribute '{name}'")
        args = symbolic[1]
        fresh = Scene(self.model, args["n_modes"], prescribed=args["prescribed"], bimodal=args["bimodal"])
        for k in symbolic[0] + ["P"]:
            self.__dict__[k] = fresh.__dict__[k]
        del self.__dict__["_symbolic"]
        return self.__dict__[name]


def cached_scene(model, n_modes: int, prescribed: bool = False, bimodal: bool = False) -> Scene:
    """``Scene(model, n_modes, prescribed, bimodal)``, from the disk cache of derived scenes when it holds
    it (springnet/cache.py: then no derivation and no code generation run), else derived and stored."""
    from .. import cache
    from ..cachedir import damaged, usable_cache
    args = {"n_modes": int(n_modes), "prescribed": bool(prescribed), "bimodal": bool(bimodal)}
    root = usable_cache() if cache.enabled() else None      # (the kernel cache is not probed when off)
    return cache.derived("scene", model.spec, args,
                         lambda: Scene(model, n_modes, prescribed=prescribed, bimodal=bimodal),
                         lambda data: Scene.from_cache(model, data, args), root, damaged)


class _Literal(Exception):
    """The model's values are to be literals in the generated code (why: its message)."""


class _Hoist:
    """An expression with its sub-expressions of the model's parameters only (the parameters, the inverse
    entries) replaced by derived entries of P (one per distinct sub-expression): what the code then reads
    instead of computing it at every call. A sum's or product's terms of parameters only become one entry
    (``k/c`` of ``k x / c``); ``-e`` is the negative of ``e``'s entry."""

    def __init__(self, scene):
        self.scene = scene
        self.params = set(scene.P[scene.i_params:])
        self.memo = {}

    def entry(self, e):
        if e.is_Atom:
            return e
        if e.could_extract_minus_sign():            # -D for -e: the code's common sub-expressions stay common
            return -self.entry(-e)
        derived = self.scene._params["derived"]
        if e not in derived:
            derived[e] = self.scene._entry()
            self.params.add(derived[e])
        return derived[e]

    def group(self, e):
        """A sum or product's terms of parameters only (derived entries among them) as one entry."""
        if not (e.is_Add or e.is_Mul):
            return e
        const = [a for a in e.args if a.free_symbols <= self.params]
        if len(const) < 2 and all(a.is_Atom for a in const):
            return e
        return e.func(*[a for a in e.args if not a.free_symbols <= self.params], self.entry(e.func(*const)))

    def __call__(self, e):
        e = sp.sympify(e)
        if not self.params or e.is_Atom:
            return e
        if e in self.memo:
            return self.memo[e]
        fs = e.free_symbols
        if fs <= self.params:
            out = self.entry(e)
        elif not fs & self.params:
            out = e
        elif e.is_Add or e.is_Mul:
            const = [a for a in e.args if a.free_symbols <= self.params]
            rest = [self(a) for a in e.args if not a.free_symbols <= self.params]
            c = e.func(*const)
            out = self.group(e.func(*rest, c if c.is_Atom else self.entry(c)))
        else:
            out = e.func(*[self(a) for a in e.args])
        self.memo[e] = out
        return out


_NUMPY = {"sqrt": np.sqrt, "exp": np.exp, "log": np.log, "sin": np.sin, "cos": np.cos, "tan": np.tan,
          "sinh": np.sinh, "cosh": np.cosh, "tanh": np.tanh, "atan": np.arctan, "copysign": np.copysign}


def _arithmetic(e, printer) -> str:
    """``e`` as Python source: sums, products, powers and numbers printed here (a derived entry is mostly those,
    and sympy's printer is slow on hundreds of them), anything else by ``printer``."""
    if e.is_Symbol:
        return e.name
    if e.is_Number:
        text = _literal(float(e))
        return f"({text})" if text.startswith("-") else text
    if e.is_Add or e.is_Mul:
        return "(" + (" + " if e.is_Add else "*").join(_arithmetic(a, printer) for a in e.args) + ")"
    if e.is_Pow and e.exp.is_Integer and abs(int(e.exp)) <= 3:
        b = _arithmetic(e.base, printer)
        prod = "*".join([b] * abs(int(e.exp)))
        return f"({prod})" if e.exp > 0 else f"(1.0/({prod}))"
    return f"({printer.doprint(e)})"


def _derived_function(source, name, first):
    """``derived(P)`` of ``source``, P's entries from ``first`` on nan where one is no double (a complex power)."""
    ns = {"math": math, "np": np, **_NUMPY}
    exec(compile(source, f"<springnet scene {name}: derived parameters>", "exec"), ns)  # noqa: S102 - our printout
    fn = ns["derived"]

    def derived(P):
        with np.errstate(all="ignore"):
            try:
                return fn(P)
            except (ArithmeticError, ValueError, TypeError):
                P[first:] = np.nan
                return P
    return derived


def _surface_rate(sysm):
    """d(x_probe)/dt in the free phase, as an expression in the states (and z if implicit)."""
    probe = sysm.network.probe
    pos = sysm.positions[probe]
    if not sysm.implicit:
        return sum((sp.diff(pos, y) * r for y, r in zip(sysm.y, sysm.rhs)), sp.Integer(0))
    # implicit: G(y, z) = 0 -> dz/dt = -Gz^{-1} Gy ydot
    G = sp.Matrix(sysm.residual)
    Gz = G.jacobian(sysm.z)
    Gy = G.jacobian(sysm.y) if sysm.y else sp.zeros(len(sysm.z), 0)
    ydot = sp.Matrix(sysm.rhs) if sysm.rhs else sp.zeros(0, 1)
    zdot = -Gz.LUsolve(Gy * ydot) if sysm.y else sp.zeros(len(sysm.z), 1)
    rate = sum((sp.diff(pos, y) * r for y, r in zip(sysm.y, sysm.rhs)), sp.Integer(0))
    rate += sum((sp.diff(pos, z) * zd for z, zd in zip(sysm.z, zdot)), sp.Integer(0))
    return rate
