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
from .spec import units_at
from .symmetry import canonical, interchangeable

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
    classes = interchangeable(spec)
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
                _unusable_start(spec, problem, x0)
            problem.set_norm(x0, r0)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = optimize.least_squares(problem.residuals, np.clip(x0, lo, hi), jac=problem.jacobian,
                                             bounds=(lo, hi), method="trf", ftol=tol, xtol=tol, gtol=tol,
                                             max_nfev=spec.max_evaluations, x_scale=1.0)
            x, perm = canonical(classes, spec.free, res.x)
            r = problem.residuals(x)
            record.update(x=np.array(x), cost=0.5 * float(r @ r), status=int(res.status),
                          message=STATUS_TEXT.get(int(res.status), res.message), converged=res.status > 0,
                          active=[int(res.active_mask[i]) for i in perm])
        except OutOfTime:
            best = canonical(classes, spec.free, problem.best[1] if problem.best is not None else x0)[0]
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


def _unusable_start(spec, problem, x0):
    """SpringnetError: the residuals at the first start are not finite (the model's values, or a sigma so
    small next to the others that the quotient overflows)."""
    preds = problem.predictions(x0)
    if all(np.all(np.isfinite(pred[o])) for e, pred in zip(spec.data, preds) for o in e.observables):
        with np.errstate(over="ignore", invalid="ignore"):
            e = next(e for e, pred, s in zip(spec.data, preds, problem.scales)
                     if not all(np.all(np.isfinite((pred[o] - e.y[o]) / s[o])) for o in e.observables))
        raise SpringnetError(f"the sigmas (or weight) of {e.label} are so small next to the other files' that their "
                             "residuals overflow double precision; give sigmas in the unit of the column's header",
                             file=spec.file, line=e.line)
    why = "; ".join(problem.notes[:3]) or "the model gives non-finite values"
    raise SpringnetError(f"the model cannot be evaluated at the start values "
                         f"({_values_text(spec, problem.values(x0))}): {why}", file=spec.file)


def _exp(x: float) -> float:
    return math.exp(x) if x < 709.7 else math.inf


def statistics(spec, problem: Problem, x, active):
    """Standard errors, correlations, identifiability and information criteria at ``x``. They are computed
    from the optimizer's (normalised) residuals and Jacobian, whose scale cancels in the covariance; sums of
    squares, the residual variance and the singular values are reported in the weighted residuals' scale."""
    from scipy.special import stdtrit
    r = problem.residuals(x)
    J = problem.jacobian(x)
    N, p = J.shape
    with np.errstate(over="ignore"):
        ssr_n = float(r @ r)
    dof = N - p
    s2 = ssr_n / dof if dof > 0 else math.nan
    U, S, Vt = np.linalg.svd(J, full_matrices=False) if p else (None, np.zeros(0), np.zeros((0, 0)))
    smax = float(S[0]) if S.size else 0.0
    tiny = max(N, p) * np.finfo(float).eps * smax
    null = S <= tiny if smax > 0 else np.ones(S.size, dtype=bool)
    with np.errstate(divide="ignore", over="ignore"):
        inv2 = np.where(null, 0.0, 1.0 / np.where(null, 1.0, S) ** 2)     # the pseudo-inverse: null directions apart
    with np.errstate(over="ignore", invalid="ignore"):
        cov = s2 * (Vt.T * inv2) @ Vt if p else np.zeros((0, 0))
    cov = np.where(np.isfinite(cov), cov, math.inf)
    singular = np.zeros(p, dtype=bool)
    for k in np.nonzero(null)[0]:
        singular |= np.abs(Vt[k]) > 1e-6
    se_x = np.sqrt(np.maximum(np.diag(cov), 0.0))
    se_x = np.where(singular, math.inf, se_x)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        corr = cov / np.outer(se_x, se_x)
    corr = np.clip(np.where(np.isfinite(corr), corr, np.nan), -1.0, 1.0)
    corr[singular, :] = np.nan                  # a parameter along a null direction has no correlation either
    corr[:, singular] = np.nan
    np.fill_diagonal(corr, 1.0)
    lo, hi = problem.bounds()
    vals = problem.values(x)
    tq = float(stdtrit(dof, 0.975)) if dof > 0 else math.nan       # Student's t, 97.5 % quantile
    params = {}
    units = units_at(spec.model, vals)         # (c_alpha's unit at the fitted alpha)
    for j, f in enumerate(spec.free):
        v = vals[f.name]
        se_v = f.dvalue_dx(v) * float(se_x[j])
        rse = float(se_x[j]) if f.log else (abs(se_v / v) if v != 0 else math.inf)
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
        interval = None
        if f.log and math.isfinite(se_x[j]):
            interval = [v * _exp(-tq * se_x[j]), v * _exp(tq * se_x[j])]
        elif math.isfinite(se_v):
            interval = [v - tq * se_v, v + tq * se_v]
        if interval is not None and not all(math.isfinite(b) for b in interval):
            interval = None                 # beyond double precision: no interval to state
        params[f.name] = {
            "value": v, "unit": f.unit if f.data_parameter else units.get(f.name, f.unit), "standard_error": se_v if math.isfinite(se_v) else None,
            "relative_standard_error": rse if math.isfinite(rse) else None,
            "interval_95": interval, "status": status, "identifiable": status in ("determined", "correlated"),
            "flags": flags, "bounds": [f.lower, f.upper], "start": f.start, "log_scale": f.log,
        }
    k = p + 1
    ssr = problem.ssr(ssr_n)
    if ssr_n > 0 and N > 0:
        log_mean = problem.log_ssr(ssr_n) - math.log(N)
        aic = N * log_mean + 2 * k
        bic = N * log_mean + k * math.log(N)
        aicc = aic + (2 * k * (k + 1) / (N - k - 1) if N - k - 1 > 0 else math.nan)
    else:
        aic = bic = aicc = None
    factor = problem.residual_factor
    with np.errstate(over="ignore", invalid="ignore"):
        singular_values = (S * factor).tolist()
    return {
        "parameters": params,
        "determined_combinations": determined_combinations(spec, params, vals, S, Vt, s2, corr),
        "correlation": {"names": [f.name for f in spec.free], "matrix": corr.tolist()},
        "residuals": N, "free_parameters": p, "degrees_of_freedom": dof, "ssr": ssr,
        "residual_variance": ssr / dof if dof > 0 else math.nan, "rms_residual": math.sqrt(ssr / N) if N else None,
        "aic": aic, "aicc": aicc if aicc is None or math.isfinite(aicc) else None, "bic": bic,
        "singular_values": singular_values,
        "condition_number": (float(S[0] / S[-1]) if S.size and S[-1] > 0 else None),
        "jacobian": J, "residual_vector": r,
    }


def determined_combinations(spec, params, vals, S, Vt, s2, corr) -> list:
    """What the data do determine among the parameters they do not: per group of undetermined parameters
    (tied by a weak direction of J or a correlation beyond CORRELATION_LIMIT) and per unit, the sum of the
    group's parameters of that unit when its standard error is at most RSE_UNDETERMINED of it —
    ``k1 + k2 + k3 = 7.50 ± 0.02 N/m`` for three identical arms fitted to one relaxation time (how the sum
    splits is what is not determined). A weak direction of J (singular vector v_k) is one whose own error in
    the fit coordinates, ``s / S_k``, exceeds RSE_UNDETERMINED (null ones included); the sum's derivative w
    (fit coordinates) must have no component along one (the arms' values may differ in their last digits),
    and its variance is ``s² Σ_k (w·v_k)² / S_k²`` over the others."""
    names = [f.name for f in spec.free]
    und = [j for j, n in enumerate(names) if params[n]["status"] == "undetermined"]
    if len(und) < 2 or not s2 > 0:
        return []
    with np.errstate(divide="ignore"):
        weak = ~(np.sqrt(s2) / S <= RSE_UNDETERMINED)
    parent = {j: j for j in und}

    def find(j):
        while parent[j] != j:
            j = parent[j]
        return j

    for a in und:
        for b in und:
            tied = abs(corr[a, b]) > CORRELATION_LIMIT if np.isfinite(corr[a, b]) else False
            tied = tied or any(abs(n[a]) > 1e-6 and abs(n[b]) > 1e-6 for n in Vt[weak])
            if a < b and tied:
                parent[find(a)] = find(b)
    groups = {}
    for j in und:
        groups.setdefault((find(j), spec.free[j].unit), []).append(j)
    out = []
    for (_, unit), members in groups.items():
        if len(members) < 2:
            continue
        w = np.zeros(len(names))
        for j in members:
            w[j] = spec.free[j].dvalue_dx(vals[names[j]])     # d(sum)/dx_j
        along = Vt @ w
        norm = float(np.linalg.norm(w))
        if not norm > 0 or np.any(np.abs(along[weak]) > 1e-6 * norm):
            continue
        var = float(s2 * np.sum((along[~weak] / S[~weak]) ** 2))
        total = sum(vals[names[j]] for j in members)
        if not (math.isfinite(var) and total != 0 and math.sqrt(var) <= RSE_UNDETERMINED * abs(total)):
            continue
        out.append({"parameters": [names[j] for j in members], "value": total, "unit": unit,
                    "standard_error": math.sqrt(var)})
    return out
