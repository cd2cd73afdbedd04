"""Generate a scene's sample functions as C: what a nonlinear network's first tapping run compiles.

The compiled integrators call a sample through six C entry points (solver.kernel_api.SIGNATURES). A
linear network or a static law runs on the generic sample (compiled once per machine); a nonlinear
network or a custom law has its own equations, printed here from the same sympy expressions as the
Python source of equations.pycodegen (same common subexpressions, same Newton iteration of the
algebraic nodes) as one small C file. Where the machine has a C compiler, solver.csample compiles it in
a fraction of a second (numba would take ~15 s for the same functions) and the integrators call it
directly; without one, the numba path compiles the Python source instead.

The C is plain C99 with <math.h> only, IEEE arithmetic (no -ffast-math: a division by zero gives inf or
nan, which the integrators reject as a failed step). Units: those of the scene (SI).
"""
from __future__ import annotations

import math

import sympy as sp
from sympy.printing.c import C99CodePrinter

from .pycodegen import Choices


def _literal(x: float) -> str:
    if math.isfinite(x):
        return repr(float(x))
    return "NAN" if math.isnan(x) else "INFINITY" if x > 0 else "(-INFINITY)"


class CPrinter(Choices, C99CodePrinter):
    """sympy's C99 printer with pycodegen's choices (equations.pycodegen.Choices)."""
    literal = staticmethod(_literal)
    COPYSIGN, MAX, MIN = "copysign", "_smax", "_smin"

    @staticmethod
    def conditional(c, a, b):
        return f"({c} ? {a} : {b})"

    def general_power(self, expr, rational=False):
        return f"pow({self._print(expr.base)}, {self._print(expr.exp)})"


PRELUDE = """#include <math.h>
#include <stdint.h>
/* Python's max/min of two doubles (the first one unless the second is greater/smaller) */
static inline double _smax(double a, double b) { return b > a ? b : a; }
static inline double _smin(double a, double b) { return b < a ? b : a; }
"""


def _block(printer, exprs, indent):
    """cse + print: (declaration lines, printed final expressions)."""
    exprs = [sp.sympify(e) for e in exprs]
    if not exprs:
        return [], []
    repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("_c"), optimizations="basic")
    lines = [f"{indent}const double {printer.doprint(s)} = {printer.doprint(v)};" for s, v in repl]
    return lines, [printer.doprint(r) for r in reduced]


def _head(state, P, used, t, indent="    "):
    lines = [f"{indent}const double {s.name} = Y[{i}];" for i, s in enumerate(state) if s in used]
    lines += [f"{indent}const double {p.name} = P[{i}];" for i, p in enumerate(P) if p in used]
    if t not in used:
        lines.append(f"{indent}(void)t;")
    return lines


def _newton(printer, name, state, P, t, zs, resid):
    """The Newton iteration of a phase's algebraic node positions ZG (as pycodegen's solvez_)."""
    G = sp.Matrix(resid)
    J = G.jacobian(zs)
    used = set().union(*(sp.sympify(e).free_symbols for e in list(G) + list(J))) | {t}
    nz = len(zs)
    out = [f"static void solvez_{name}(double t, const double *Y, const double *P, double *ZG) {{"]
    out += _head(state, P, used, t)
    out += ["    for (int it = 0; it < 100; it++) {"]
    out += [f"        const double {z.name} = ZG[{i}];" for i, z in enumerate(zs)]
    lines, printed = _block(printer, list(G) + list(J), "        ")
    out += lines
    if nz == 1:
        out += [f"        double g = {printed[0]};", f"        double j = {printed[1]};",
                "        if (j == 0.0) j = 1e-300;", "        double dz = g / j;", "        ZG[0] = ZG[0] - dz;",
                "        if (fabs(dz) <= 4e-16 * fabs(ZG[0]) || dz == 0.0) break;"]
    else:
        out += [f"        double g[{nz}] = {{{', '.join(printed[:nz])}}};",
                f"        double a[{nz * nz}] = {{{', '.join(printed[nz:])}}};",
                f"        double dz[{nz}];", f"        _solve({nz}, a, g, dz);",
                "        double big = 0.0, zmax = 0.0;",
                f"        for (int i = 0; i < {nz}; i++) {{ ZG[i] -= dz[i]; if (fabs(dz[i]) > big) big = fabs(dz[i]);"
                " if (fabs(ZG[i]) > zmax) zmax = fabs(ZG[i]); }",
                "        if (big <= 4e-16 * zmax || big == 0.0) break;"]
    out += ["    }", "}"]
    return "\n".join(out) + "\n"


SOLVE = """/* a x = b by Gaussian elimination with partial pivoting (a, b overwritten) */
static void _solve(int n, double *a, double *b, double *x) {
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++) if (fabs(a[i * n + k]) > fabs(a[p * n + k])) p = i;
        if (p != k) {
            for (int j = 0; j < n; j++) { double s = a[k * n + j]; a[k * n + j] = a[p * n + j]; a[p * n + j] = s; }
            double s = b[k]; b[k] = b[p]; b[p] = s;
        }
        for (int i = k + 1; i < n; i++) {
            double l = a[i * n + k] / a[k * n + k];
            for (int j = k; j < n; j++) a[i * n + j] -= l * a[k * n + j];
            b[i] -= l * b[k];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = b[i];
        for (int j = i + 1; j < n; j++) s -= a[i * n + j] * x[j];
        x[i] = s / a[i * n + i];
    }
}
"""


def scene_c_source(scene) -> str:
    """The C source of a scene's sample: per phase its rhs, obs, pos, event (and the Newton iteration of
    its algebraic nodes), and the six entry points of solver.kernel_api.SIGNATURES, dispatching on the
    phase index."""
    printer = CPrinter()
    names = list(scene.phases)
    parts = [PRELUDE]
    if any(len(scene._exprs[nm]["z"]) > 1 for nm in names):
        parts.append(SOLVE)
    t = scene.t
    for name in names:
        ex = scene._exprs[name]
        state, zs = ex["state"], ex["z"]
        used = set()
        for e in list(ex["rhs"]) + list(ex["obs"]) + list(ex["pos"]) + [ex["event"]]:
            used |= sp.sympify(e).free_symbols
        if zs:
            parts.append(_newton(printer, name, state, scene.P, t, zs, ex["resid"]))
        for fname, exprs, scalar in (("rhs", ex["rhs"], False), ("obs", ex["obs"], False),
                                     ("pos", ex["pos"], False), ("event", [ex["event"]], True)):
            fused = set().union(*(sp.sympify(e).free_symbols for e in exprs)) if exprs else set()
            head = _head(state, scene.P, fused | (used & set(zs)) | {t}, t)
            if zs:
                head += [f"    solvez_{name}(t, Y, P, ZG);"]
                head += [f"    const double {z.name} = ZG[{i}];" for i, z in enumerate(zs) if z in fused]
            lines, printed = _block(printer, exprs, "    ")
            if scalar:
                sig = f"static double {fname}_{name}(double t, const double *Y, const double *P, double *ZG) {{"
                body = head + lines + [f"    return {printed[0]};"]
            else:
                sig = (f"static void {fname}_{name}(double t, const double *Y, const double *P, double *ZG, "
                       "double *out) {")
                body = head + lines + [f"    out[{i}] = {p};" for i, p in enumerate(printed)]
                if not printed:
                    body.append("    (void)out;")
            parts.append("\n".join([sig, "    (void)Y; (void)P; (void)ZG;"] + body + ["}"]) + "\n")
    parts.append(_entry_points(scene, names))
    return "\n".join(parts)


def _entry_points(scene, names) -> str:
    args = "int64_t ph, double t, double *Y, int64_t nY, double *P, int64_t nP, double *ZG, int64_t nZ"
    out = []
    for fn, ret in (("rhs", "void"), ("obs", "void"), ("pos", "void"), ("event", "double")):
        vec = ret == "void"
        sig = f"{ret} springnet_{fn}({args}{', double *out, int64_t nout' if vec else ''}) {{"
        call = (lambda nm: f"{fn}_{nm}(t, Y, P, ZG{', out' if vec else ''})")
        body = [sig, "    (void)nY; (void)nP; (void)nZ;" + (" (void)nout;" if vec else ""), "    switch (ph) {"]
        for i, nm in enumerate(names[:-1]):
            body.append(f"    case {i}: {'' if vec else 'return '}{call(nm)};{' return;' if vec else ''}")
        body.append(f"    default: {'' if vec else 'return '}{call(names[-1])};{' return;' if vec else ''}")
        body += ["    }", "}"]
        out.append("\n".join(body) + "\n")
    # the phase switch: the next phase's network states from the node positions (continuous), the
    # quadratures carried over, the next phase's Newton guesses from the node positions
    n = scene.n
    phs = [scene.phases[k] for k in names]
    nnodes = len(phs[0].node_names)
    body = ["int64_t springnet_switch(int64_t ph, double t, double *Y, int64_t nY, double *P, int64_t nP, "
            "double *ZG, int64_t nrow, int64_t ncol) {", "    (void)nY; (void)nP; (void)nrow;",
            f"    double pos[{max(nnodes, 1)}];", "    double q[64];", "    (void)pos; (void)q;"]
    for i, nm in enumerate(names):
        ph = phs[i]
        j = names.index(ph.next_phase)
        nxt = phs[j]
        off = 2 * n
        nq = ph.size(n) - off - ph.n_net
        body.append(f"    if (ph == {i}) {{")
        body.append(f"        for (int i = 0; i < {nq}; i++) q[i] = Y[{off + ph.n_net} + i];")
        if nnodes:
            body.append(f"        pos_{nm}(t, Y, P, ZG + {i} * ncol, pos);")
            S = nxt.state_matrix
            for r in range(nxt.n_net):
                terms = " + ".join(f"{_literal(S[r, c])} * pos[{c}]" for c in range(S.shape[1]) if S[r, c] != 0)
                body.append(f"        Y[{off + r}] = {terms or '0.0'};")
            for k, node in enumerate(nxt.z_nodes):
                body.append(f"        ZG[{j} * ncol + {k}] = pos[{ph.node_names.index(node)}];")
        body.append(f"        for (int i = 0; i < {nq}; i++) Y[{off + nxt.n_net} + i] = q[i];")
        body.append(f"        return {j};")
        body.append("    }")
    body += ["    return ph;", "}"]
    out.append("\n".join(body) + "\n")
    out.append("double springnet_startband(int64_t ph, double *P, int64_t nP, double *ZG, int64_t nZ) {\n"
               "    (void)ph; (void)P; (void)nP; (void)ZG; (void)nZ;\n    return 0.0;\n}\n")
    return "\n".join(out)
