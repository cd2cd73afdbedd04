"""Shooting on the period map of a tapping run: the steady orbit in a few tens of periods.

The unknowns are the cantilever's and the network's states at a drive period boundary; the period map
Phi advances them one period (always from the same initial step size, so Phi is one deterministic
function of the state and its differences are not integrator noise). Two phases:

1. **Anderson acceleration** of the plain periods: every period evaluated is also a secant pair of Phi,
   and the next state is the one that the least-squares combination of the last pairs predicts to be
   fixed (a multisecant quasi-Newton method; on a linear map it is GMRES). One period per iteration, no
   Jacobian columns: a state that decays within a period never enters the secant space. Steps bounded
   by a trust region; a state that fails (or is far worse than the best) restarts from the best.
2. **Newton's method** from the best state, with one finite-difference Jacobian (one period per state),
   Broyden updates, trust region and backtracking; plain periods with extrapolation outside Newton's
   basin. The same Jacobian gives the Floquet multipliers: the residual target (scaled by the slowest
   one) and the stability check of the orbit found.

docs/numerics.md states the rules and bounds.
"""
from __future__ import annotations

import numpy as np

from ..errors import SimulationError
from ..solver.budget import WorkLimitExceeded
from .observables import window_observables

PICARD_MAX = 320           # the longest run of plain periods between Newton attempts
FAR = 1e3                  # a residual above FAR x target is far from the orbit
SLOW_REF = 1e-2            # the residual target applies as stated to orbits whose slowest multiplier is 1 - SLOW_REF
UNSTABLE_MARGIN = 1e-3     # an orbit with a Floquet multiplier above 1 + this is unstable
TRUST = 0.25               # a step moves no state by more than this fraction of its scale
NOISE_FLOOR = 0.1          # the residual target is never below this x solver.rtol (the map's own accuracy)
ANDERSON_SWITCH = 1e-4     # Anderson hands over to Newton below this residual (Newton's basin)
ANDERSON_RESTART = 10.0    # an Anderson state this many times worse than the best is dropped (a plain period next)
ANDERSON_STALL = 4         # this many iterations past the state dimension without a new best restart the memory
ANDERSON_CYCLES = 2        # ... at most this many times; then Newton takes over from the best state
ANDERSON_REACH = 15.0      # an Anderson step moves at most this x the best residual (the distance to the orbit
                           # is the residual over 1 - |mu|, 25-70 x for a Q 220 mode 1 in contact: a step
                           # covers half of it or more and cannot leap across the contact's nonlinearity);
                           # chosen on the preset scenes (10-50 tried)
NEWTON_FRESH = 2           # far from the orbit, the Jacobian is formed afresh after the first Newton step


def shoot(run, machine, stepper, name, t, Y, accelerate=True, prior=None, near=False):
    """The steady orbit by shooting on the period map x -> Phi(x) (x: mode and network states at t = k T).

    Anderson acceleration first, then Newton's method from one finite-difference Jacobian (module
    docstring). An iterate whose period fails (a perturbed orbit that the integrator cannot follow within
    its bounds, or a changed phase at the section) counts as a worse point. Returns the state one period
    after the best state found, at t + T, and a report (with ``orbit_observables``, the observables of
    that period, when converged: the confirmation window is compared with them).

    ``prior``: (phase at the section, J[, its orbit's Floquet multiplier]) of a nearby orbit (a continuation's previous point): Newton starts
    from it, Broyden-updated, instead of a fresh finite-difference Jacobian (m periods); a step it does not
    improve forms a fresh one as before. The report's ``jacobian`` is the one at the end, for the next point.
    ``near``: the start is a nearby orbit's (tiprun.NEAR_ORBIT): no plain periods before Newton.
    """
    T = run.period
    n2 = 2 * machine.n
    # plain periods first, against the fast transients of a start off the orbit; a start on a neighbour's
    # orbit (``near``: a continuation's next point within NEAR_ORBIT) has none: a plain period there would
    # only contract by the slowest multiplier
    warm = 0 if near else int(run.steady.get("shooting_warmup", 3))
    iterations = int(run.steady.get("shooting_iterations", 40))
    report = {"used": True, "periods": 0, "iterations": 0, "converged": False, "failed_iterates": 0,
              "method": "Anderson acceleration, then Newton with one finite-difference Jacobian and Broyden updates"}
    name, Y, _ = stepper.advance_window(name, t, Y, t + warm * T)
    t += warm * T
    report["periods"] += warm
    sc = run._scales()
    ph = machine.phase(name)
    m = n2 + ph.n_net
    scale = np.concatenate([sc["modes"], np.full(ph.n_net, sc["net"] * 10)])[:m]
    # the trust region is measured in the free amplitude for every position (a soft sample's surface
    # may sit tens of nm below its rest), in A_01 w for velocities
    trust_scale = np.concatenate([sc["modes"], np.full(ph.n_net, sc["modes"][0] if n2 else sc["net"] * 100)])[:m]
    pinned = {}

    def period_map(x, trial=True):
        """Phi(x) from the section at t, always from the same initial step size (a deterministic map)."""
        inner = getattr(stepper, "current", stepper)          # an AutoStepper's current integrator
        if hasattr(inner, "h"):
            if pinned.get("stepper") is not inner:
                pinned["stepper"], pinned["h"] = inner, float(inner.h)
            inner.h = pinned["h"]
        Yx = np.concatenate([x, q])
        report["periods"] += 1
        try:
            nm, Y1, _ = stepper.advance_window(name, t, Yx, t + T, trial=trial)
        except WorkLimitExceeded as err:
            if err.kind == "wall_time" or not trial:
                raise
            report["failed_iterates"] += 1
            return None, None, None
        except SimulationError:
            if not trial:
                raise
            report["failed_iterates"] += 1
            return None, None, None
        if nm != name:
            return None, nm, Y1
        return Y1[:m].copy(), nm, Y1

    x = Y[:m].copy()
    q = Y[m:].copy()
    fx, nm, Y1 = period_map(x, trial=False)
    if fx is None:
        return nm, t + T, Y1, dict(report, note="the phase at the Poincare section changed; brute force")

    norm = lambda v: float(np.sqrt(np.mean((v / scale) ** 2)))
    target = 1e-3 * float(run.steady["tol"])
    floor = NOISE_FLOOR * float(run.solver.get("rtol", 1e-9))
    budget_periods = int(run.steady["max_periods"]) // 2      # shooting leaves half to brute force
    best = (norm(fx - x), x, fx, Y1)

    # ---- phase 1: Anderson acceleration (from a start near the orbit's branch; the free start near
    # grazing follows the physical transient into Newton's basin instead: no long extrapolations there)
    far = True
    if accelerate:
        best, stop = _anderson(period_map, best, scale, trust_scale, m, norm, min(iterations, budget_periods),
                               report, lambda: report["periods"] + 1 > budget_periods, getattr(run, "_status", None))
        if stop is not None:
            return name, t + T, best[3].copy(), dict(report, note=stop)
        far = best[0] >= ANDERSON_SWITCH
    elif not near:
        # one more plain period (the free start's first swings are far from any orbit)
        fx2, nm, Y2 = period_map(fx, trial=False)
        if fx2 is None:
            return nm, t + T, Y2, dict(report, note="the phase at the Poincare section changed; brute force")
        best = (norm(fx2 - fx), fx, fx2, Y2)

    # ---- phase 2: Newton's method from the best state
    res, x, fx, Y1 = best
    r = fx - x

    # forward differences: an increment ~ sqrt(rtol) balances the integrator's error (~rtol, not smooth
    # in x) against the map's curvature
    def jacobian(x, fx, rel=1e-6):
        J = np.empty((m, m))
        for j in range(m):
            eps = rel * scale[j]
            xp = x.copy()
            xp[j] += eps
            fp, _, _ = period_map(xp)
            if fp is None:
                return None
            J[:, j] = (fp - fx) / eps
        return J

    M = J_fd = None
    last_rate = 1.0
    if prior is not None and prior[0] == name and np.shape(prior[1]) == (m, m) and np.all(np.isfinite(prior[1])):
        J_fd = np.array(prior[1], dtype=float)
        M = J_fd - np.eye(m)
        last_rate = 0.0                       # trusted for the first step: a poor one forms a fresh Jacobian
        far = False                           # (a continuation starts next to its orbit)
        report["jacobian_reused"] = True
    picard = int(run.steady.get("shooting_picard", 10))
    slowest = {}

    def goal():
        # the distance to the orbit is the residual over 1 - |mu| (mu: the slowest multiplier, from the
        # finite-difference Jacobian): a high-Q cantilever's orbit needs a smaller residual; never below
        # the map's own accuracy (~ rtol)
        need = target
        if J_fd is not None:
            if slowest.get("J") is not J_fd:
                slowest["J"], slowest["mu"] = J_fd, float(np.max(np.abs(np.linalg.eigvals(J_fd))))
            slow = 1.0 - slowest["mu"]
            need = target * min(1.0, max(slow, 1e-3) / SLOW_REF)
        return max(need, floor)

    newton = 0
    fresh = fresh_failed = False
    while newton < iterations:
        if report["periods"] + picard + m + 1 > budget_periods:
            report["note"] = f"shooting stopped at {report['periods']} periods (half of steady.max_periods)"
            break
        fresh = M is None or last_rate > 0.5 or (far and 0 < newton < NEWTON_FRESH)
        if fresh and fresh_failed and norm(r) < FAR * goal():
            # a fresh Jacobian's step did not help near the orbit: the integrator's noise floor (the
            # confirmation window decides); another Jacobian would only ride the noise
            report["converged"] = True
            report["stalled_at"] = norm(r)
            break
        if fresh:
            J = jacobian(x, fx)
            if J is None:
                report["note"] = "a perturbation changed the contact pattern"
                break
            M = J - np.eye(m)
            J_fd = J
            report["jacobians"] = report.get("jacobians", 0) + 1
        res0 = norm(r)
        if res0 < goal():
            report["converged"] = True           # (Anderson reached it: the Jacobian is the stability check's)
            break
        newton += 1
        report["iterations"] += 1
        try:
            dx = np.linalg.solve(M, -r)
        except np.linalg.LinAlgError:
            report["note"] = "singular shooting matrix"
            break
        if not np.all(np.isfinite(dx)):
            report["note"] = "singular shooting matrix"
            break
        size = float(np.max(np.abs(dx) / trust_scale))
        if size > TRUST:
            dx *= TRUST / size            # trust region: a linearisation is not trusted further
        lam = 1.0
        plain = False
        while not plain:                  # backtracking: never accept a step that makes things worse
            xn = x + lam * dx
            fn, _, Yn = period_map(xn)
            rn = fn - xn if fn is not None else None
            if rn is not None and norm(rn) < res0:
                break
            lam *= 0.5
            plain = lam < 0.1
        if plain and res0 < FAR * goal() and not fresh:
            # no step of a Jacobian from elsewhere (a nearby orbit's, Broyden-updated) helps: a fresh one
            # decides whether this is the noise floor
            M, last_rate = None, 1.0
            continue
        if plain and res0 < FAR * goal():
            # no step helps, near the orbit: stalled at the integrator's noise floor (the confirmation
            # window decides); plain periods would only ride the noise
            report["converged"] = True
            report["stalled_at"] = res0
            break
        if plain:
            # outside Newton's basin: take plain periods (the physical transient) instead, more each
            # time (a high-Q cantilever's basin is small and its transient slow)
            xn, fn = fx, None
            report["picard_periods"] = report.get("picard_periods", 0) + picard
            seq = [x, fx]
            for _k in range(picard):
                fn, _, Yn = period_map(xn, trial=False)
                if fn is None:
                    break
                xn = fn
                seq.append(fn)
            if fn is not None:
                fn, _, Yn = period_map(xn, trial=False)
                seq.append(fn)
            rn = fn - xn if fn is not None else None
            if rn is not None and len(seq) >= 5:
                # the tail of a slow transient is a few modes decaying geometrically: reduced-rank
                # extrapolation of the plain periods to their limit, kept only if it is closer
                xe = _extrapolate(np.array(seq[-min(len(seq), 2 * m + 2):]) / scale) * scale
                if xe is not None:
                    fe, _, Ye = period_map(xe)
                    if fe is not None and norm(fe - xe) < norm(rn):
                        xn, fn, Yn, rn = xe, fe, Ye, fe - xe
                        report["extrapolations"] = report.get("extrapolations", 0) + 1
            lam = 0.0
            M = None
            picard = min(2 * picard, PICARD_MAX)
        if rn is None:
            report["note"] = "a Newton step changed the contact pattern"
            break
        step = xn - x
        if M is not None and lam > 0:
            # Broyden update, in the scaled states (positions and velocities weigh alike)
            s_ = step / scale
            M = M + np.outer((rn - r) - M @ step, s_ / scale) / float(s_ @ s_)
        last_rate = norm(rn) / max(res0, 1e-300)
        fresh_failed = fresh and last_rate > 0.5
        x, r, fx, Y1 = xn, rn, fn, Yn
        res = norm(r)
        report.setdefault("residuals", []).append(float(res))
        status = getattr(run, "_status", None)
        if status is not None:
            status.update(f"{report['periods']} periods, shooting residual {res:.1e} (target {goal():.0e})")
        report.setdefault("steps", []).append(float(lam))
        if res < best[0]:
            best = (res, x, fx, Y1)
        if res < goal():
            report["converged"] = True
            break
    report["target"] = goal()
    report["residual"] = best[0]
    if report["converged"] and J_fd is not None:
        # stability of the orbit found: Newton converges to unstable fixed points as well (and so does
        # Anderson). The Jacobian (finite differences, or Broyden-updated after them) decides clear
        # cases; near 1 a fresh one at the orbit with larger increments does
        mult = float(np.max(np.abs(np.linalg.eigvals(M + np.eye(m) if M is not None else J_fd))))
        if near and report.get("jacobian_reused") and report.get("jacobians") is None:
            # a nearby orbit's (within NEAR_ORBIT, its own stability checked): its multiplier, not the
            # Broyden-updated estimate's (a few updates on steps at the noise floor move it by ~1e-2)
            mult = float(prior[2]) if len(prior) > 2 else mult
        if mult > 1.0 - 1e-2:
            J = jacobian(best[1], best[2], rel=1e-5)
            if J is not None:
                mult = float(np.max(np.abs(np.linalg.eigvals(J))))
        report["floquet_multiplier"] = mult
        if mult > 1.0 + UNSTABLE_MARGIN:
            report["converged"] = False
            report["unstable_orbit"] = True
            report["note"] = (f"the periodic orbit found is unstable (Floquet multiplier {mult:.6g}): the steady "
                              "state is that of the physical transient from the free cantilever (brute force)")
    if report["converged"]:
        # the observables of the period from the best state: the confirmation window is compared with them
        report["orbit_observables"] = window_observables(best[3][m:] - q, 1, run.cant)
        J_end = M + np.eye(m) if M is not None else J_fd
        if J_end is not None and not report.get("unstable_orbit"):
            report["jacobian"] = (name, J_end, mult)      # (and the multiplier its orbit was found stable with)
    # continue from the image of the best point: the state one period after it, at t + T
    return name, t + T, best[3].copy(), report


def _anderson(period_map, best, scale, trust_scale, m, norm, max_iterations, report, over_budget, status=None):
    """Anderson acceleration (type II, memory m) of x -> Phi(x) from ``best`` = (residual, x, Phi(x), Y1).

    The next state is the plain image of the current one corrected by the least-squares combination of
    the last m secant pairs (for a linear map: GMRES), moved by at most the trust region and by at most
    ANDERSON_REACH x the best residual. A state that fails or is ANDERSON_RESTART x worse than the best
    is dropped and the memory restarts with a plain period. Returns the best (residual, x, Phi(x), Y1)
    found and None, or a note when shooting must stop (the phase at the section changed in a plain
    period). Ends below ANDERSON_SWITCH, after ``max_iterations``, or at the ANDERSON_CYCLES + 1-th time
    that m + ANDERSON_STALL iterations bring no new best."""
    u = [best[1] / scale]
    g = [best[2] / scale]
    tr = trust_scale / scale
    since_best = 0
    start = report["periods"]
    for _it in range(max_iterations):
        if best[0] < ANDERSON_SWITCH or over_budget():
            break
        if since_best > m + ANDERSON_STALL:
            stalls = report.get("anderson_stalls", 0) + 1
            report["anderson_stalls"] = stalls
            if stalls > ANDERSON_CYCLES:
                break
            u, g = [best[1] / scale], [best[2] / scale]      # a fresh memory from the best state
            since_best = 0
        report["iterations"] += 1
        plain = len(u) < 2
        if plain:
            un = g[-1]                          # a plain period from the current state
        else:
            U = np.array(u[-(m + 1):]).T
            G = np.array(g[-(m + 1):]).T
            dF = np.diff(G - U, axis=1)
            gamma = np.linalg.lstsq(dF, G[:, -1] - U[:, -1], rcond=1e-12)[0]
            un = G[:, -1] - np.diff(G, axis=1) @ gamma
            if not np.all(np.isfinite(un)):
                un = G[:, -1]
            step = un - u[-1]
            cut = min(1.0, TRUST / max(float(np.max(np.abs(step) / tr)), 1e-300),
                      ANDERSON_REACH * best[0] / max(float(np.sqrt(np.mean(step ** 2))), 1e-300))
            un = u[-1] + cut * step         # trust region, and no further than the orbit can be
        fn, _, Yn = period_map(un * scale, trial=not plain)
        if plain and fn is None:
            report["anderson_periods"] = report["periods"] - start
            return best, "the phase at the Poincare section changed; brute force"
        res = norm(fn - un * scale) if fn is not None else np.inf
        since_best += 1
        if not plain and res > ANDERSON_RESTART * best[0]:
            # a failed or far worse state: forget the secants, a plain period from the current state next
            report["anderson_restarts"] = report.get("anderson_restarts", 0) + 1
            u, g = u[-1:], g[-1:]
            continue
        u.append(un)
        g.append(fn / scale)
        report.setdefault("residuals", []).append(res)
        if res < best[0]:
            best = (res, un * scale, fn, Yn)
            since_best = 0
        if status is not None:
            status.update(f"{report['periods']} periods, shooting residual {best[0]:.1e} (Anderson)")
    report["anderson_periods"] = report["periods"] - start
    return best, None


def _extrapolate(X):
    """Reduced-rank extrapolation of the iterates X[0..k] (rows, scaled) to their limit, or None."""
    D = np.diff(X, axis=0)                    # differences, one per row
    G = D @ D.T
    k = G.shape[0]
    try:
        gamma = np.linalg.lstsq(G + 1e-14 * np.trace(G) * np.eye(k), np.ones(k), rcond=None)[0]
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(gamma)) or abs(gamma.sum()) < 1e-300:
        return None
    gamma /= gamma.sum()
    return gamma @ X[:-1]
