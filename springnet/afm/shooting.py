"""Newton shooting on the period map of a tapping run: the steady orbit in tens of periods.

The unknowns are the cantilever's and the network's states at a drive period boundary; the period map
Phi advances them one period. Newton's method on Phi(x) - x, with a finite-difference Jacobian, Broyden
updates, a trust region and backtracking; plain periods (the physical transient) with reduced-rank
extrapolation outside Newton's basin; a residual target scaled by the slowest Floquet multiplier; and
a stability check of the orbit found. docs/numerics.md states the rules and bounds.
"""
from __future__ import annotations

import numpy as np

from ..errors import SimulationError
from ..solver.budget import WorkLimitExceeded

PICARD_MAX = 320           # the longest run of plain periods between Newton attempts
FAR = 1e3                  # a residual above FAR x target is far from the orbit
SLOW_REF = 1e-2            # the residual target applies as stated to orbits whose slowest multiplier is 1 - SLOW_REF
UNSTABLE_MARGIN = 1e-3     # an orbit with a Floquet multiplier above 1 + this is unstable
TRUST = 0.25               # a Newton step moves no state by more than this fraction of its scale


def shoot(run, machine, stepper, name, t, Y):
    """Newton's method on the period map x -> Phi(x) (x: mode and network states at t = k T).

    The Jacobian of Phi is formed by finite differences (one period per state), then updated by
    Broyden's rule. Steps are bounded (a trust region of ``TRUST`` in the state's scale) and
    backtracked; an iterate whose period fails (a perturbed orbit that the integrator cannot
    follow within its bounds, or a changed phase at the section) counts as a worse point, and
    outside Newton's basin plain periods (the physical transient) are taken instead. Returns the
    state on the orbit (or where it stopped) and a report.
    """
    T = run.period
    n2 = 2 * machine.n
    warm = int(run.steady.get("shooting_warmup", 3))
    report = {"used": True, "periods": 0, "iterations": 0, "converged": False, "failed_iterates": 0}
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

    def period_map(x, name0, t0, Yq, trial=True):
        Yx = np.concatenate([x, Yq])
        report["periods"] += 1
        try:
            nm, Y1, _ = stepper.advance_window(name0, t0, Yx, t0 + T, trial=trial)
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
        if nm != name0:
            return None, nm, Y1
        return Y1[:m].copy(), nm, Y1

    x = Y[:m].copy()
    q = Y[m:].copy()
    fx, nm, Y1 = period_map(x, name, t, q, trial=False)
    if fx is None:
        return nm, t + T, Y1, dict(report, note="the phase at the Poincare section changed; brute force")
    t += T
    x, q, Y = fx, Y1[m:].copy(), Y1
    fx, nm, Y1 = period_map(x, name, t, q, trial=False)
    if fx is None:
        return nm, t + T, Y1, dict(report, note="the phase at the Poincare section changed; brute force")
    r = fx - x

    # forward differences: an increment ~ sqrt(rtol) balances the integrator's error (~rtol, not smooth
    # in x) against the map's curvature; 1e-6 gave multipliers off by 1e-3 (wrong near 1, high Q)


    def jacobian(x, fx, rel=1e-6):
        J = np.empty((m, m))
        for j in range(m):
            eps = rel * scale[j]
            xp = x.copy()
            xp[j] += eps
            fp, _, _ = period_map(xp, name, t, q)
            if fp is None:
                return None
            J[:, j] = (fp - fx) / eps
        return J

    norm = lambda v: float(np.sqrt(np.mean((v / scale) ** 2)))
    best = (norm(r), x, fx, Y1)
    target = 1e-3 * float(run.steady["tol"])
    M = J_fd = None
    last_rate = 1.0
    picard = int(run.steady.get("shooting_picard", 10))
    budget_periods = int(run.steady["max_periods"]) // 2      # shooting leaves half to brute force
    for it in range(int(run.steady.get("shooting_iterations", 40))):
        if report["periods"] + picard + m + 1 > budget_periods:
            report["note"] = f"shooting stopped at {report['periods']} periods (half of steady.max_periods)"
            break
        report["iterations"] = it + 1
        if M is None or it < 2 or last_rate > 0.5:
            J = jacobian(x, fx)
            if J is None:
                report["note"] = "a perturbation changed the contact pattern"
                break
            M = J - np.eye(m)
            J_fd = J
            report["jacobians"] = report.get("jacobians", 0) + 1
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
        lam, res0 = 1.0, norm(r)
        plain = False
        while not plain:                  # backtracking: never accept a step that makes things worse
            xn = x + lam * dx
            fn, _, Yn = period_map(xn, name, t, q)
            rn = fn - xn if fn is not None else None
            if rn is not None and norm(rn) < res0:
                break
            lam *= 0.5
            plain = lam < 0.1
        if plain and res0 < FAR * target:
            # no step helps, near the orbit: stalled at the integrator's noise floor (the confirmation
            # windows decide); plain periods would only ride the noise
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
                fn, _, Yn = period_map(xn, name, t, q, trial=False)
                if fn is None:
                    break
                xn, fn = fn, fn
                seq.append(fn)
            if fn is not None:
                fn, _, Yn = period_map(xn, name, t, q, trial=False)
                seq.append(fn)
            rn = fn - xn if fn is not None else None
            if rn is not None and len(seq) >= 5:
                # the tail of a slow transient is a few modes decaying geometrically: reduced-rank
                # extrapolation of the plain periods to their limit, kept only if it is closer
                xe = _extrapolate(np.array(seq[-min(len(seq), 2 * m + 2):]) / scale) * scale
                if xe is not None:
                    fe, _, Ye = period_map(xe, name, t, q)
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
            M = M + np.outer((rn - r) - M @ step, step) / float(step @ step)     # Broyden update
        last_rate = norm(rn) / max(res0, 1e-300)
        x, r, fx, Y1 = xn, rn, fn, Yn
        res = norm(r)
        report.setdefault("residuals", []).append(float(res))
        status = getattr(run, "_status", None)
        if status is not None:
            status.update(f"{report['periods']} periods, shooting residual {res:.1e} (target {target:.0e})")
        report.setdefault("steps", []).append(float(lam))
        if res < best[0]:
            best = (res, x, fx, Y1)
        if res < target and J_fd is not None:
            # the distance to the orbit is the residual over 1 - |mu| (mu: the slowest multiplier, from
            # the last finite-difference Jacobian): a high-Q cantilever's orbit needs a smaller residual
            slow = 1.0 - float(np.max(np.abs(np.linalg.eigvals(J_fd))))
            need = target * min(1.0, max(slow, 1e-3) / SLOW_REF)
            report["target"] = need
            if res < need:
                report["converged"] = True
                break
        elif res < target:
            report["converged"] = True
            break
    report["residual"] = best[0]
    if report["converged"] and M is not None:
        # stability of the orbit found: Newton converges to unstable fixed points as well. The
        # secant estimate of the period map's Jacobian decides clear cases; near 1 a fresh one
        # (larger increments: its error is the integrator's tolerance over the increment) does
        mult = float(np.max(np.abs(np.linalg.eigvals(M + np.eye(m)))))
        if mult > 1.0 - 1e-2:
            # increments of 1e-5: the integrator's error (~rtol, not smooth in x) over the increment
            # would move multipliers near 1 by ~1e-3 at 1e-6
            J = jacobian(best[1], best[2], rel=1e-5)
            if J is not None:
                mult = float(np.max(np.abs(np.linalg.eigvals(J))))
        report["floquet_multiplier"] = mult
        if mult > 1.0 + UNSTABLE_MARGIN:
            report["converged"] = False
            report["unstable_orbit"] = True
            report["note"] = (f"the periodic orbit found is unstable (Floquet multiplier {mult:.6g}): the steady "
                              "state is that of the physical transient from the free cantilever (brute force)")
    # continue from the image of the best point: the state one period after it, at t + T
    Yout = best[3].copy()
    return name, t + T, Yout, report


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
