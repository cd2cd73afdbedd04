"""Bounded nonlinear least squares, several starts, and the statistics of the optimum (docs/fitting.md).

``scipy.optimize.least_squares`` (trust-region reflective, bounds) minimises ``sum r^2 / 2`` over the
free parameters in their fit coordinates (the log of positive ones: steps are relative and the bounds
stay positive). The first start is ``start:`` (default the geometric mean of the bounds), the others a
Latin hypercube in the box of the bounds (``seed``), so a fit is reproducible. Each start is bounded
by ``max_evaluations``, the whole fit by ``max_wall_time``; the best start is kept and all are reported.

At the optimum, with J the Jacobian of the weighted residuals, N residuals and p free parameters:
``s^2 = sum r^2 / (N - p)`` and ``cov = s^2 (J^T J)^-1`` (by the SVD of J; directions with singular values
below ``max(N, p) eps s_max`` are null: their parameters have no finite error). Errors of a log parameter
are relative: ``se(p) = p se(log p)``; the 95 % interval is ``p exp(+-t se(log p))`` with Student's t for
N - p degrees of freedom. AIC = N ln(SSR/N) + 2(p + 1), AICc and BIC likewise (the + 1: the variance).
"""
from __future__ import annotations

import math
import time
import warnings

import numpy as np

from ..errors import SpringnetError
from .residuals import OutOfTime, Problem

RSE_UNDETERMINED = 1.0       # a relative standard error above this: the data do not determine the parameter
CORRELATION_LIMIT = 0.99     # |correlation| above this is reported
BOUND_TOLERANCE = 1e-6       # of the fit-coordinate range: a parameter this close to a bound is at it
STATUS_TEXT = {
    -1: "improper input to the optimizer",
    0: "the evaluation bound (max_evaluations) was reached",
    1: "the gradient vanished (gtol)",
    2: "the sum of squares stopped changing (ftol)",
    3: "the parameters stopped changing (xtol)",
    4: "the sum of squares and the parameters stopped changing (ftol, xtol)",
}


def start_points(spec, problem):
    """The start of each optimizer run in fit coordinates: start: first, then a Latin hypercube in the box
    of the bounds (log of positive parameters), from numpy's generator seeded with ``seed``: every stratum
    of every parameter once, and the same starts on every run of the same fit."""
    x0 = np.array([f.to_x(f.start) for f in spec.free])
    points = [x0]
    n = spec.starts - 1
    if n > 0:
        lo, hi = problem.bounds()
        rng = np.random.default_rng(spec.seed)
        u = np.empty((n, len(spec.free)))
        for d in range(len(spec.free)):
            u[:, d] = (rng.permutation(n) + rng.uniform(size=n)) / n
        points += [lo + (hi - lo) * row for row in u]
    return points


def _tolerance(spec, problem):
    if spec.tolerance is not None:
        return spec.tolerance
    return 1e-6 if any(g.kind == "sweep" for g in problem.engines) else 1e-10


def optimise(spec, problem: Problem):
    """Every start: [{start, x, cost, status, message, nfev, njev, wall_time_s}], and the best index."""
    from scipy import optimize
    lo, hi = problem.bounds()
    tol = _tolerance(spec, problem)
    runs = []
    for k, x0 in enumerate(start_points(spec, problem)):
        t0 = time.perf_counter()
        ev0, jac0 = problem.evaluations, problem.jacobians
        problem.best_of_start = None
        record = {"start": k + 1, "x0": x0}
        if k == 0:
            try:
                r0 = problem._evaluate(x0)[1]
            except OutOfTime:
                raise SpringnetError(f"the wall-time bound (max_wall_time = {spec.max_wall_time:g} s) was reached "
                                     "before the model was evaluated once; raise fit.max_wall_time",
                                     file=spec.file) from None
            if not np.all(np.isfinite(r0)):
                why = "; ".join(problem.notes[:3]) or "the model gives non-finite values"
                raise SpringnetError(f"the model cannot be evaluated at the start values "
                                     f"({_values_text(spec, problem.values(x0))}): {why}", file=spec.file)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = optimize.least_squares(problem.residuals, np.clip(x0, lo, hi), jac=problem.jacobian,
                                             bounds=(lo, hi), method="trf", ftol=tol, xtol=tol, gtol=tol,
                                             max_nfev=spec.max_evaluations, x_scale=1.0)
            r = problem.residuals(res.x)
            record.update(x=np.array(res.x), cost=0.5 * float(r @ r), status=int(res.status),
                          message=STATUS_TEXT.get(int(res.status), res.message), converged=res.status > 0,
                          active=[int(a) for a in res.active_mask])
        except OutOfTime:
            best = problem.best[1] if problem.best is not None else x0
            r = problem.residuals(best)
            record.update(x=np.array(best), cost=0.5 * float(r @ r), status=-2,
                          message=f"the wall-time bound (max_wall_time = {spec.max_wall_time:g} s) was reached; "
                                  "the best point so far is reported", converged=False, active=[0] * len(spec.free))
            record.update(evaluations=problem.evaluations - ev0, jacobians=problem.jacobians - jac0,
                          wall_time_s=time.perf_counter() - t0)
            runs.append(record)
            break
        record.update(evaluations=problem.evaluations - ev0, jacobians=problem.jacobians - jac0,
                      wall_time_s=time.perf_counter() - t0)
        runs.append(record)
    finite = [i for i, r in enumerate(runs) if math.isfinite(r["cost"])]
    if not finite:
        raise SpringnetError("no start of the fit reached a point where the model could be evaluated",
                             file=spec.file)
    best = min(finite, key=lambda i: runs[i]["cost"])
    return runs, best


def _values_text(spec, values):
    return ", ".join(f"{f.name} = {f.show(values[f.name])}" for f in spec.free)


def statistics(spec, problem: Problem, x, active):
    """Standard errors, correlations, identifiability and information criteria at ``x``."""
    from scipy.special import stdtrit
    r = problem.residuals(x)
    J = problem.jacobian(x)
    N, p = J.shape
    ssr = float(r @ r)
    dof = N - p
    s2 = ssr / dof if dof > 0 else math.nan
    U, S, Vt = np.linalg.svd(J, full_matrices=False) if p else (None, np.zeros(0), np.zeros((0, 0)))
    smax = float(S[0]) if S.size else 0.0
    tiny = max(N, p) * np.finfo(float).eps * smax
    null = S <= tiny if smax > 0 else np.ones(S.size, dtype=bool)
    floor = max(tiny, 1e-300)
    inv2 = 1.0 / np.maximum(S, floor) ** 2
    cov = s2 * (Vt.T * inv2) @ Vt if p else np.zeros((0, 0))
    singular = np.zeros(p, dtype=bool)
    for k in np.nonzero(null)[0]:
        singular |= np.abs(Vt[k]) > 1e-6
    se_x = np.sqrt(np.maximum(np.diag(cov), 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        corr = cov / np.outer(se_x, se_x)
    corr = np.clip(np.where(np.isfinite(corr), corr, np.nan), -1.0, 1.0)
    np.fill_diagonal(corr, 1.0)
    lo, hi = problem.bounds()
    vals = problem.values(x)
    tq = float(stdtrit(dof, 0.975)) if dof > 0 else math.nan       # Student's t, 97.5 % quantile
    params = {}
    for j, f in enumerate(spec.free):
        v = vals[f.name]
        se_v = f.dvalue_dx(v) * se_x[j]
        rse = se_x[j] if f.log else (se_v / abs(v) if v != 0 else math.inf)
        width = BOUND_TOLERANCE * (hi[j] - lo[j])
        at = "lower" if x[j] - lo[j] <= width or active[j] < 0 else ("upper" if hi[j] - x[j] <= width or active[j] > 0 else None)
        flags = []
        if at:
            flags.append(f"at its {at} bound ({f.show(f.lower if at == 'lower' else f.upper)})")
        if singular[j]:
            flags.append("not seen by the data (the Jacobian has no component along it)")
            rse, se_v = math.inf, math.inf
        elif not (rse <= RSE_UNDETERMINED):
            flags.append(f"relative standard error {rse:.3g} (above {RSE_UNDETERMINED:g})")
        partners = [(spec.free[k].name, float(corr[j, k])) for k in range(p)
                    if k != j and np.isfinite(corr[j, k]) and abs(corr[j, k]) > CORRELATION_LIMIT]
        if partners:
            flags.append("correlated with " + ", ".join(f"{n} ({c:+.4f})" for n, c in partners))
        if at:
            status = "at_bound"
        elif singular[j] or not (rse <= RSE_UNDETERMINED):
            status = "undetermined"
        elif partners:
            status = "correlated"
        else:
            status = "determined"
        if f.log and math.isfinite(se_x[j]) and not singular[j]:
            interval = [v * math.exp(-tq * se_x[j]), v * math.exp(tq * se_x[j])]
        elif math.isfinite(se_v):
            interval = [v - tq * se_v, v + tq * se_v]
        else:
            interval = None
        params[f.name] = {
            "value": v, "unit": f.unit, "standard_error": se_v if math.isfinite(se_v) else None,
            "relative_standard_error": rse if math.isfinite(rse) else None,
            "interval_95": interval, "status": status, "identifiable": status in ("determined", "correlated"),
            "flags": flags, "bounds": [f.lower, f.upper], "start": f.start, "log_scale": f.log,
        }
    k = p + 1
    if ssr > 0 and N > 0:
        aic = N * math.log(ssr / N) + 2 * k
        bic = N * math.log(ssr / N) + k * math.log(N)
        aicc = aic + (2 * k * (k + 1) / (N - k - 1) if N - k - 1 > 0 else math.nan)
    else:
        aic = bic = aicc = None
    return {
        "parameters": params,
        "correlation": {"names": [f.name for f in spec.free], "matrix": corr.tolist()},
        "residuals": N, "free_parameters": p, "degrees_of_freedom": dof, "ssr": ssr,
        "residual_variance": s2, "rms_residual": math.sqrt(ssr / N) if N else None,
        "aic": aic, "aicc": aicc if aicc is None or math.isfinite(aicc) else None, "bic": bic,
        "singular_values": S.tolist(), "condition_number": (float(S[0] / S[-1]) if S.size and S[-1] > 0 else None),
        "jacobian": J, "residual_vector": r,
    }
