"""The model's prediction of every data file on the data's own grid, and the weighted residuals.

Three engines, chosen per data file:

* ``linear`` — relaxation, creep and K*(w) of a linear network, exact, with analytic sensitivities
  (springnet.fitting.linear: the nodal matrices rebuilt for each parameter vector, the step response by
  springnet.solver.linear).
* ``experiment`` — any other network (nonlinear laws): the model is rebuilt with the parameter values
  and the registered experiment runs on the data's times (or frequencies); finite differences.
* ``sweep`` — AFM observables: one tapping run per data row through springnet.experiments.sweep (rows
  that differ only in setpoint form a chain, as in a sweep); finite differences, the perturbed parameter
  vectors and the chains spread over ``workers`` processes.

The residual of observable o of file i at row n is ``sqrt(w_i) (model - data) / s``, with s the row's
sigma (a ``sigma_o`` column) or, without one, the root mean square of the column (so that every file
weighs by its number of points, whatever its unit). The optimizer sees these residuals divided by one
number, their rms at the first start (:meth:`Problem.set_norm`): its path, its stopping tests (gtol is
absolute) and the estimate do not depend on the residuals' overall scale (a weight of 1e-12 or 1e308, sigmas
of 1e-300 or sigmas in the wrong unit), and no sum of squares overflows. What is reported is in the
residuals' own scale (:meth:`Problem.ssr`).
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..errors import SpringnetError
from .linear import LinearNetwork, linear_coefficients

SETPOINT_MISS = 1e-3        # a sweep row whose setpoint was missed by more than this (relative) failed
RAMP_FD_STEP = 1e-5         # ramp data: the forward-difference step (the ramp integrates to rtol 1e-8)
RESIDUAL_CAP = 1e150        # a normalised residual beyond this is a very bad point: capped (its square stays finite)


def rms(a) -> float:
    """The root mean square of ``a`` without overflow or underflow (scaled by its largest magnitude)."""
    a = np.asarray(a, dtype=float)
    top = float(np.max(np.abs(a))) if a.size else 0.0
    if not top > 0 or not math.isfinite(top):
        return top
    return top * math.sqrt(float(np.mean((a / top) ** 2)))


class OutOfTime(Exception):
    """The fit's wall-time bound was reached (caught by the solver, which keeps the best point)."""


class Engine:
    kind = ""
    analytic = False
    describe = ""


class LinearEngine(Engine):
    kind = "linear"
    analytic = True

    def __init__(self, entry, lin, free=None):
        self.entry = entry
        self.lin = lin
        # the fit's free parameters: the network's are lin.free; the others (a ramp's contact point and
        # baseline) do not act on these data: their rows of the sensitivities are zero
        self.free = list(free) if free is not None else list(lin.free)
        self.describe = {"relaxation": "exact step response of the linear network, analytic sensitivities",
                         "creep": "exact step response of the linear network, analytic sensitivities",
                         "dynamic": "exact nodal solve of K*(w), analytic sensitivities"}[entry.kind]

    def predict(self, values, sensitivities=False):
        pred, jac, n = self._predict({k: values[k] for k in self.lin.free}, sensitivities)
        if jac is not None and self.free != list(self.lin.free):
            rows = [self.free.index(name) for name in self.lin.free]
            for o, J in jac.items():
                full = np.zeros((len(self.free),) + J.shape[1:], dtype=J.dtype)
                full[rows] = J
                jac[o] = full
        return pred, jac, n

    def _predict(self, values, sensitivities=False):
        e = self.entry
        if e.kind == "relaxation":
            out, J = self.lin.step("held", values, [e.params["displacement"], 0.0], e.params["t_step"], e.grid,
                                   sensitivities)
            return {"force": out}, ({"force": J} if sensitivities else None), 0
        if e.kind == "creep":
            out, J = self.lin.step("free", values, [e.params["force"]], e.params["t_step"], e.grid, sensitivities)
            return {"surface": out}, ({"surface": J} if sensitivities else None), 0
        K, dK = self.lin.complex_stiffness(values, 2 * np.pi * e.grid, sensitivities)
        pred = {"storage": K.real, "loss": K.imag}
        jac = {"storage": dK.real, "loss": dK.imag} if sensitivities else None
        return pred, jac, 0


def model_values(values):
    """The model's parameters among the fit's values (without the data's contact point and baseline)."""
    from .spec import DATA_PARAMETERS
    return {k: v for k, v in values.items() if k not in DATA_PARAMETERS}


def model_with(spec, values):
    """A springnet Model of ``spec`` with ``values`` (name -> SI) for its parameters (the data's own free
    parameters, contact point and baseline, left out)."""
    from ..api import Model
    s = spec.copy()
    for k, v in model_values(values).items():
        s.parameters[k] = float(v)
    return Model(s)


def run_experiment(spec, entry, values):
    """The observables of a bench or dynamic data file by springnet's own experiment (model rebuilt)."""
    from ..experiments.base import REGISTRY
    model = model_with(spec, values)
    exp = REGISTRY[entry.kind]
    if entry.kind == "dynamic":
        result, _ = exp.run(model, entry.params, frequencies=entry.grid)
        return {"storage": np.asarray(result.spectrum["storage"]), "loss": np.asarray(result.spectrum["loss"])}
    order = np.argsort(entry.grid, kind="stable")
    result, _ = exp.run(model, entry.params, times=entry.grid[order])
    name = "force" if entry.kind == "relaxation" else "surface"
    out = np.empty(entry.grid.size)
    out[order] = np.asarray(result.timeseries[name], dtype=float)
    return {name: out}


class ExperimentEngine(Engine):
    kind = "experiment"
    describe = "springnet experiment run per evaluation (model rebuilt), finite differences"

    def __init__(self, entry, spec):
        self.entry = entry
        self.spec = spec


def ramp_block(entry, values):
    """The parsed ramp block of ``entry`` in the model's frame: ``from`` and ``to`` are on the data's base axis,
    the model's surface is at the data's contact point (``values['contact_point']``, default 0), so the
    model's ramp runs from ``from - contact_point`` to ``to - contact_point``; every other key as given."""
    p = dict(entry.params)
    p.pop("filled_from_data", None)
    shift = float(values.get("contact_point", 0.0))
    p["from"] = entry.params["from"] - shift
    p["to"] = entry.params["to"] - shift
    return p


def ramp_sampling(entry):
    """(points, exact): the ramp's rows, and whether the data's times are among them. A springnet ramp
    samples ``points`` times evenly over the ramp (and the instants of contact and release): data on such a
    grid are read at those very samples; other times are read by linear interpolation between the samples
    either side within one phase (never across a jump), on a grid of the block's ``points`` or else four
    times the data's rows (at least 2001)."""
    from ..experiments.base import MAX_POINTS
    t, t_end = np.sort(entry.grid), entry.base["t_end"]
    if t_end > 0 and t.size >= 2:
        dt = float(np.min(np.diff(np.unique(t)))) if np.unique(t).size >= 2 else 0.0
        if dt > 0:
            n = int(round(t_end / dt)) + 1
            if 2 <= n <= MAX_POINTS:
                grid = np.linspace(0.0, t_end, n)
                j = np.rint(t / t_end * (n - 1)).astype(int)
                if np.all(np.abs(grid[j] - t) <= 1e-9 * t_end):
                    return n, True
    given = entry.raw_experiment.get("points") if isinstance(entry.raw_experiment, dict) else None
    points = int(entry.params["points"]) if given is not None else max(2001, 4 * entry.n)
    return min(points, MAX_POINTS), False


def read_ramp(ts, times):
    """The ramp's force at ``times`` from its timeseries (rows by time; a contact or release is two rows at one
    instant, the phase that ends first): at a sample's own time its value, between samples the straight line
    between the samples either side, which are in one phase (a time just after a jump lies between the jump's
    second row and the next sample). Also an estimate of that reading's error: the same reading from every
    other sample, at the samples left out, over 2 (linear interpolation's error goes as the spacing where the
    curve has a kink, the base's turn at ``to``, and as its square where it is smooth: over 2 is the bound of
    the two)."""
    tm = np.asarray(ts["t"], dtype=float)
    fm = np.asarray(ts["force"], dtype=float)
    times = np.asarray(times, dtype=float)
    hi = np.clip(np.searchsorted(tm, times, side="right"), 1, tm.size - 1)
    lo = hi - 1
    exact = tm[lo] == times
    width = tm[hi] - tm[lo]
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(width > 0, (times - tm[lo]) / np.where(width > 0, width, 1.0), 0.0)
    out = np.where(exact, fm[lo], fm[lo] + w * (fm[hi] - fm[lo]))
    samples = np.flatnonzero(np.asarray(ts.get("event", np.zeros(tm.size))) == 0)
    if samples.size >= 5:
        odd = samples[1:-1:2]
        keep = np.setdiff1d(np.arange(tm.size), odd)
        ts2 = {"t": tm[keep], "force": fm[keep]}
        h = np.clip(np.searchsorted(ts2["t"], tm[odd], side="right"), 1, keep.size - 1)
        l_ = h - 1
        wd = ts2["t"][h] - ts2["t"][l_]
        ww = np.where(wd > 0, (tm[odd] - ts2["t"][l_]) / np.where(wd > 0, wd, 1.0), 0.0)
        est = float(np.max(np.abs(ts2["force"][l_] + ww * (ts2["force"][h] - ts2["force"][l_]) - fm[odd]))) / 2
    else:
        est = float("nan")
    return out, est


def run_ramp(spec, entry, values):
    """The force of ramp data at the data's times by springnet's ramp (the model rebuilt with the values), plus
    the fitted baseline; and the reading's error estimate (0 when the data's times are the ramp's samples). The
    ramp runs as the model's own does (a springpot on its Maxwell ladder, fitted at these values)."""
    from ..experiments.ramp import Ramp
    model = model_with(spec, values)
    p = ramp_block(entry, values)
    points, exact = ramp_sampling(entry)
    p["points"] = points
    result = model._run(Ramp(), p)
    force, est = read_ramp(result.timeseries, entry.grid)
    return {"force": force + float(values.get("baseline", 0.0))}, (0.0 if exact else est)


class RampEngine(Engine):
    kind = "ramp"

    def __init__(self, entry, spec):
        self.entry = entry
        self.spec = spec
        points, exact = ramp_sampling(entry)
        self.describe = ("springnet ramp run per evaluation (model rebuilt), read at the data's times: "
                         + (f"they are {points} of the ramp's own samples" if exact else
                            f"linear interpolation between the ramp's {points} samples, within a phase")
                         + "; finite differences")
        self.interpolation_error = None      # the reading's error estimate at the last evaluation (N)


def sweep_chains(entry):
    """Row indices in chains: rows that differ only in setpoint, in order of decreasing setpoint (each
    starts from its neighbour's z_c and orbit, as a sweep does)."""
    import json
    groups = {}
    for i, given in enumerate(entry.points):
        rest = json.dumps({k: v for k, v in given.items() if k != "setpoint"}, sort_keys=True, default=str)
        groups.setdefault(rest, []).append(i)
    chains = []
    for rows in groups.values():
        rows.sort(key=lambda i: -entry.points[i].get("setpoint", 0.0))
        chains.append(rows)
    return chains


def run_sweep_rows(spec, entry, values, rows, guesses=None):
    """Tapping runs of some rows at ``values``: [(row, observables or None, message, tapping runs, found)],
    ``found`` = (setpoint reached, z_c, orbit state) for the next evaluation's start.

    The rows are one chain (rows that differ only in setpoint, by decreasing setpoint: each searches its z_c
    from its neighbour's, as a sweep does) or, with ``guesses`` (row -> what an earlier evaluation found;
    the parameters differ little between evaluations), any rows, each searching from its own. A
    process keeps the compiled scene of the last few parameter vectors, so the rows of one vector that
    run in the same process compile it once."""
    import json
    from ..api import Model, apply_overrides
    from ..experiments.sweep import Sweep, _failed_point, _run_point
    sweep = Sweep()
    s = apply_overrides(spec.copy(), {k: float(v) for k, v in model_values(values).items()}, source="fit value")
    models = _STATE.setdefault("models", {})
    runs_cache = _STATE.setdefault("tipruns", {})
    if len(models) > 8:
        models.clear()
    out = []
    theta = tuple(sorted((k, float(v)) for k, v in values.items()))
    previous_chain = None
    for i in rows:
        given = dict(entry.points[i])
        chain = json.dumps({k: v for k, v in given.items() if k != "setpoint"}, sort_keys=True, default=str)
        key = (entry.index, theta, chain)
        if key not in runs_cache:
            while len(runs_cache) >= 16:
                runs_cache.pop(next(iter(runs_cache)))
            runs_cache[key] = {"tr": None, "prev": [], "seed": None}
        run = runs_cache[key]
        if chain != previous_chain:
            run["prev"] = []                 # a chain's continuation starts afresh in every call
            previous_chain = chain
        targets = entry.targets
        try:
            if guesses and guesses.get(i) is not None and "setpoint" in given:
                res = _run_from(s, sweep, entry, given, targets, models, run, guesses[i])
            else:
                res = _run_point(s, sweep._experiment_for(entry.base, given, targets), given, targets, entry.label,
                                 False, models, run, Model)
        except SpringnetError as err:
            res = _failed_point(given, err)
        row = res["row"]
        runs = int(row["setpoint_runs"]) if isinstance(row.get("setpoint_runs"), (int, float)) \
            and np.isfinite(row["setpoint_runs"]) else 1
        z_c = row.get("z_c") if isinstance(row.get("z_c"), (int, float)) and np.isfinite(row.get("z_c")) else None
        if z_c is not None and isinstance(row.get("setpoint"), (int, float)) and res.get("state"):
            z_c = (float(row["setpoint"]), z_c, res["state"])
        else:
            z_c = None
        if row.get("failed"):
            out.append((i, None, f"{_row_label(entry, i)}: {row.get('error')}", runs, None))
            continue
        target = entry.points[i].get("setpoint")
        if target is not None and not abs(row.get("setpoint", np.nan) - target) <= SETPOINT_MISS * target:
            out.append((i, None, f"{_row_label(entry, i)}: setpoint not reached ({row.get('setpoint')!r})", runs,
                        None))
            continue
        obs = {o: float(row[o]) if isinstance(row.get(o), (int, float)) else np.nan for o in entry.observables}
        note = None
        if row.get("steady_state") is not True:
            note = f"{_row_label(entry, i)}: no steady state"
        out.append((i, obs, note, runs, z_c))
    return out


def _run_from(spec, sweep, entry, given, targets, models, run, guess):
    """A setpoint row as springnet.experiments.sweep._run_point runs it, the z_c search starting at the z_c
    an earlier evaluation found and its first tapping run at that evaluation's orbit."""
    import json
    from ..api import Model, apply_overrides
    from ..experiments.sweep import SUMMARY_COLUMNS, _plain
    from ..experiments.tapping import Tapping, TipRun
    from ..results import _jsonable
    params = {targets[k][1]: v for k, v in given.items() if targets[k][0] == "parameters"}
    mkey = (spec.name, json.dumps(_plain(spec.parameters), sort_keys=True, default=str),
            tuple(sorted((k, str(v)) for k, v in params.items())))
    if mkey not in models:
        models[mkey] = Model(apply_overrides(spec.copy(), params, source="fit data condition")) if params else Model(spec)
    tp = Tapping().parse(sweep._experiment_for(entry.base, given, targets), entry.label)
    if run["tr"] is None:
        run["tr"] = TipRun(models[mkey], tp["cantilever"], tp["tip"], tp["solver"], tp["steady"],
                           tp["samples_per_period"])
        run["tr"].show_status = False
    tr = run["tr"]
    _, z_prev, state = guess
    tr.last_state = (state[0], np.array(state[1], dtype=float))
    found = {}
    z_c, evals = tr.z_c_for_setpoint(given["setpoint"], z_guess=z_prev, warm=True, results=found)
    summary = found[z_c][0]
    row = {k: v for k, v in given.items()}
    row["setpoint_target"] = row.pop("setpoint")
    row.update({k: summary[k] for k in SUMMARY_COLUMNS if k in summary})
    row["setpoint_runs"] = evals
    return {"row": _jsonable(row), "state": [tr.last_state[0], tr.last_state[1].tolist()]}


def _row_label(entry, i):
    return f"{entry.label} row " + ", ".join(f"{k} = {v:.6g}" for k, v in entry.points[i].items())


class SweepEngine(Engine):
    kind = "sweep"
    describe = "tapping runs through springnet's sweep, finite differences (parallel over parameters)"

    def __init__(self, entry, spec):
        self.entry = entry
        self.spec = spec
        self.chains = sweep_chains(entry)

    def assemble(self, results):
        e = self.entry
        pred = {o: np.full(e.n, np.nan) for o in e.observables}
        notes, runs = [], 0
        for i, obs, note, r, _ in results:
            runs += r
            if note:
                notes.append(note)
            if obs is not None:
                for o in e.observables:
                    pred[o][i] = obs[o]
        return pred, notes, runs


# ---------------------------------------------------------------------------- worker processes
_STATE: dict = {}


def _worker_init(spec, entries):
    _STATE["spec"] = spec
    _STATE["entries"] = entries


def _task(kind, index, values, rows, guesses=None):
    entry = _STATE["entries"][index]
    if kind == "sweep":
        return run_sweep_rows(_STATE["spec"], entry, values, rows, guesses)
    try:
        if kind == "ramp":
            pred, est = run_ramp(_STATE["spec"], entry, values)
            return pred, None, est
        return run_experiment(_STATE["spec"], entry, values), None
    except SpringnetError as err:
        return (None, str(err), None) if kind == "ramp" else (None, str(err))


_LINEAR_CACHE: dict = {}


def _linear_network(spec, net, free):
    """The LinearNetwork of ``net`` (None if it is not linear), kept per model and free set: a fit repeated
    on new data (several starts of a script, a Monte-Carlo) derives its coefficient functions once."""
    from ..api import spec_digest
    key = (spec_digest(spec), tuple(free))
    if key not in _LINEAR_CACHE:
        if len(_LINEAR_CACHE) >= 32:
            _LINEAR_CACHE.pop(next(iter(_LINEAR_CACHE)))
        _LINEAR_CACHE[key] = LinearNetwork(net, free) if linear_coefficients(net) is not None else None
    return _LINEAR_CACHE[key]


# ---------------------------------------------------------------------------- the problem
class Problem:
    """Weighted residuals r(x) and their Jacobian dr/dx, x the free parameters in their fit coordinates
    (log of positive ones). Counts evaluations, tracks the best point, enforces the wall-time bound."""

    def __init__(self, fitspec, workers=1, jacobian="auto", deadline=None, status=None):
        self.spec = fitspec
        self.free = fitspec.free
        self.entries = fitspec.data
        from ..parallel import workers as checked
        self.workers = checked(workers, option="workers", default=1)
        self.deadline = deadline
        self.status = status
        self.engines = self._engines(jacobian)
        self.fd_step = fitspec.fd_step
        self.scales = self._scales()
        self.norm = 1.0                   # the optimizer's residuals are the weighted ones / norm (set_norm)
        self.n_residuals = sum(e.residual_count for e in self.entries)
        self.evaluations = 0              # residual vectors computed
        self.jacobians = 0                # Jacobians computed
        self.fd_evaluations = 0           # parameter vectors run for finite differences
        self.model_runs = 0               # experiment runs (tapping runs for sweeps)
        self.notes = []                   # failed rows, missing steady states (first few kept)
        self._cache = {}
        self.best = None                  # (cost, x)
        self._last_jacobian = None
        self.z_guess = {}                 # sweep entry -> {row: z_c found at the last base evaluation}
        self._pool = None

    # -- the scale of the residuals
    def _scales(self):
        """Per file and observable, the s of ``(model - data) / s`` (sigma or the column's rms, over the square
        root of the weight), all divided by the largest of them (``self.top``): the quotients stay finite for
        sigmas anywhere in double precision."""
        scales = []
        for e in self.entries:
            s = {}
            for o in e.observables:
                base = e.sigma[o] if e.sigma[o] is not None else np.full(e.n, rms(e.y[o]))
                with np.errstate(over="ignore"):
                    s[o] = base * (1.0 / math.sqrt(e.weight))
            scales.append(s)
        tops = [float(np.max(v)) for s in scales for v in s.values()]
        self.top = max(tops) if tops else 1.0
        if not math.isfinite(self.top):
            e = next(e for e, s in zip(self.entries, scales) if not all(np.all(np.isfinite(v)) for v in s.values()))
            raise SpringnetError(f"weight = {e.weight:g} times the sigmas of {e.label} is beyond double precision",
                                 file=self.spec.file, line=e.line)
        return [{o: v / self.top for o, v in s.items()} for s in scales]

    def set_norm(self, x0, r0):
        """Divide every residual from now on by the rms of ``r0`` (the weighted residuals at the first start)."""
        g = rms(r0)
        self.norm = g if g > 0 and math.isfinite(g) else 1.0
        r = self._normalised(r0)
        self.best = (0.5 * float(r @ r), np.array(x0, dtype=float))

    def ssr(self, normalised_ssr: float) -> float:
        """A sum of squares of the optimizer's residuals in the scale of ``sqrt(w) (model - data) / s``
        (inf when that is beyond double precision)."""
        if not normalised_ssr > 0:
            return float(normalised_ssr)
        log = math.log(normalised_ssr) + 2 * (math.log(self.norm) - math.log(self.top))
        return math.exp(log) if log < 709.7 else math.inf

    def log_ssr(self, normalised_ssr: float) -> float:
        """ln of :meth:`ssr` (exact where ssr itself would overflow)."""
        return math.log(normalised_ssr) + 2 * (math.log(self.norm) - math.log(self.top))

    @property
    def residual_factor(self) -> float:
        """The optimizer's residuals times this are ``sqrt(w) (model - data) / s`` (inf beyond double precision)."""
        log = math.log(self.norm) - math.log(self.top)
        return math.exp(log) if log < 709.7 else math.inf

    def _normalised(self, r):
        with np.errstate(over="ignore", under="ignore", invalid="ignore"):
            return np.clip(r / self.norm, -RESIDUAL_CAP, RESIDUAL_CAP)

    # -- engines
    def _engines(self, jacobian):
        spec = self.spec.model
        lin = None
        linear_ok = (not spec.is_static) and jacobian in ("auto", "analytic")
        if linear_ok:
            from .spec import _build
            net = _build(spec)
            lin = _linear_network(spec, net, self.spec.model_free_names)
        engines = []
        for e in self.entries:
            if e.kind == "sweep":
                engines.append(SweepEngine(e, spec))
            elif e.kind == "ramp":
                if jacobian == "analytic":
                    raise SpringnetError("fit.jacobian: analytic is not available for ramp data; use auto",
                                         file=self.spec.file)
                engines.append(RampEngine(e, spec))
            elif lin is not None:
                engines.append(LinearEngine(e, lin, [f.name for f in self.free]))
            else:
                if jacobian == "analytic":
                    raise SpringnetError(f"fit.jacobian: analytic needs a linear spring-dashpot network; "
                                         f"model '{spec.name}' is not one (use auto or finite_differences)",
                                         file=self.spec.file)
                engines.append(ExperimentEngine(e, spec))
        if jacobian == "analytic" and any(not g.analytic for g in engines):
            raise SpringnetError("fit.jacobian: analytic is not available for sweep (AFM) data; use auto",
                                 file=self.spec.file)
        return engines

    def default_step(self):
        if self.fd_step is not None:
            return self.fd_step
        return 1e-4 if any(g.kind == "sweep" for g in self.engines) else \
            RAMP_FD_STEP if any(g.kind == "ramp" for g in self.engines) else 1e-6

    # -- coordinates
    def values(self, x):
        return {f.name: f.from_x(float(xi)) for f, xi in zip(self.free, x)}

    def bounds(self):
        lo = np.array([f.to_x(f.lower) for f in self.free])
        hi = np.array([f.to_x(f.upper) for f in self.free])
        return lo, hi

    # -- predictions
    def _check_time(self):
        if self.deadline is not None and time.perf_counter() > self.deadline:
            raise OutOfTime()

    def _note(self, notes):
        for n in notes:
            if n and n not in self.notes and len(self.notes) < 20:
                self.notes.append(n)

    def predict_many(self, xs, sensitivities=False):
        """Predictions at every parameter vector of ``xs``: [(pred per entry, jac per entry or None)]."""
        self._check_time()
        vals = [self.values(x) for x in xs]
        out = [[None] * len(self.entries) for _ in xs]
        jacs = [[None] * len(self.entries) for _ in xs]
        pool_jobs = []
        for k, v in enumerate(vals):
            for i, (e, g) in enumerate(zip(self.entries, self.engines)):
                if g.kind == "linear":
                    try:
                        pred, jac, _ = g.predict(v, sensitivities)
                    except SpringnetError as err:
                        self._note([f"{e.label}: {err.problem}"])
                        pred = {o: np.full(e.n, np.nan) for o in e.observables}
                        jac = None
                    out[k][i], jacs[k][i] = pred, jac
                elif g.kind in ("experiment", "ramp"):
                    pool_jobs.append((g.kind, k, i, None))
                elif i in self.z_guess and "setpoint" in e.points[0]:
                    # z_c known from an earlier evaluation: the rows need no chain; as many groups of rows
                    # per vector as there are workers to spare, of 4 rows at least (a group builds the
                    # vector's scene once, which costs about what a few rows' runs cost)
                    groups = max(1, min(e.n // 4, self.workers // len(xs)))
                    for rows in np.array_split(np.arange(e.n), groups):
                        pool_jobs.append(("sweep", k, i, [int(r) for r in rows]))
                else:
                    for rows in g.chains:
                        pool_jobs.append(("sweep", k, i, rows))
        if pool_jobs:
            self._run_jobs(pool_jobs, vals, out)
        self._check_time()
        return out, jacs

    def _run_jobs(self, jobs, vals, out):
        use_pool = self.workers > 1 and len(jobs) > 1
        if use_pool and self._pool is None:
            self._pool = self._start_pool()
        guesses = {i: self.z_guess.get(i) for _, _, i, _ in jobs}
        if use_pool:
            try:
                futs = [self._pool.submit(_task, kind, i, vals[k], rows, guesses[i]) for kind, k, i, rows in jobs]
                results = [f.result() for f in futs]
            except BaseException as err:
                pool, self._pool = self._pool, None
                out = pool.stopped_by(err)               # stopped at once; a worker that died: a SimulationError
                if out is err:
                    raise
                raise out from None
        else:
            if _STATE.get("entries") is not self.entries:
                _STATE.clear()
                _STATE["spec"], _STATE["entries"] = self.spec.model, self.entries
            results = [_task(kind, i, vals[k], rows, guesses[i]) for kind, k, i, rows in jobs]
        sweep_results = {}
        for (kind, k, i, rows), res in zip(jobs, results):
            if kind in ("experiment", "ramp"):
                pred, err = res[:2]
                if kind == "ramp" and k == 0 and pred is not None:
                    self.engines[i].interpolation_error = res[2]
                self.model_runs += 1
                if pred is None:
                    self._note([f"{self.entries[i].label}: {err}"])
                    pred = {o: np.full(self.entries[i].n, np.nan) for o in self.entries[i].observables}
                out[k][i] = pred
            else:
                sweep_results.setdefault((k, i), []).extend(res)
        for (k, i), res in sweep_results.items():
            if k == 0:                                   # the first vector of a batch (the base point of a step)
                found = {row: z for row, obs, _, _, z in res if obs is not None and z is not None}
                if len(found) == self.entries[i].n:
                    self.z_guess[i] = found
            pred, notes, runs = self.engines[i].assemble(res)
            self.model_runs += runs
            self._note(notes)
            out[k][i] = pred

    def _start_pool(self):
        from ..parallel import Pool
        return Pool(self.workers, "fit", init=_worker_init, args=(self.spec.model, self.entries))

    def close(self):
        if self._pool is not None:
            self._pool.stop()
            self._pool = None

    # -- residuals and Jacobian
    def _residual(self, preds):
        """The weighted residuals (model - data) / s, s in the scale of ``self.top`` (not yet normalised)."""
        parts = []
        with np.errstate(over="ignore", invalid="ignore"):
            for e, s, pred in zip(self.entries, self.scales, preds):
                for o in e.observables:
                    parts.append((pred[o] - e.y[o]) / s[o])
        return np.concatenate(parts)

    def _evaluate(self, x, sensitivities=False):
        key = np.asarray(x, dtype=float).tobytes()
        hit = self._cache.get(key)
        if hit is not None and (hit[2] is not None or not sensitivities):
            return hit
        (preds,), (jacs,) = self.predict_many([np.asarray(x, dtype=float)], sensitivities)
        r = self._residual(preds)
        if hit is None:
            self.evaluations += 1
        if len(self._cache) > 64:
            self._cache.pop(next(iter(self._cache)))
        jac_ok = sensitivities and all(j is not None or g.kind != "linear" for j, g in zip(jacs, self.engines))
        entry = (preds, r, jacs if jac_ok else None)
        self._cache[key] = entry
        if np.all(np.isfinite(r)):
            rn = self._normalised(r)
            cost = 0.5 * float(rn @ rn)
            if self.best is None or cost < self.best[0]:
                self.best = (cost, np.array(x, dtype=float))
        if self.status is not None:
            best = f"{self.ssr(2 * self.best[0]):.4g}" if self.best else "-"
            self.status.update(f"{self.evaluations} evaluations, best sum of squares {best}")
        return entry

    def residuals(self, x):
        """The optimizer's residuals at ``x``: the weighted ones divided by ``norm``."""
        preds, r, _ = self._evaluate(x)
        r = self._normalised(r)
        if not np.all(np.isfinite(r)):
            bad = ~np.isfinite(r)
            big = 1e3 * max(1.0, float(np.max(np.abs(r[~bad]))) if np.any(~bad) else 1.0)
            r = np.where(bad, min(big, RESIDUAL_CAP), r)   # a point the model cannot run: very bad, never taken
        return r

    def predictions(self, x):
        return self._evaluate(x)[0]

    def jacobian(self, x):
        """dr/dx of :meth:`residuals`: analytic where the engine has sensitivities, forward differences
        otherwise (backward at an upper bound); the perturbed vectors run together (in parallel with workers)."""
        x = np.asarray(x, dtype=float)
        key = x.tobytes()
        if self._last_jacobian is not None and self._last_jacobian[0] == key:
            return self._last_jacobian[1].copy()
        self.jacobians += 1
        need_fd = any(not g.analytic for g in self.engines)
        preds, r0, jacs = self._evaluate(x, sensitivities=True)
        p = len(self.free)
        J = np.zeros((r0.size, p))
        vals = self.values(x)
        dxdv = np.array([f.dvalue_dx(vals[f.name]) for f in self.free])
        fd = {}
        if need_fd:
            h = self.default_step()
            lo, hi = self.bounds()
            steps = np.where(x + h <= hi, h, -h)
            xs = []
            for j in range(p):
                xj = x.copy()
                xj[j] += steps[j]
                xs.append(xj)
            outs, _ = self.predict_many(xs)
            self.fd_evaluations += p
            fd = {"steps": steps, "preds": outs}
        row = 0
        with np.errstate(over="ignore", under="ignore", invalid="ignore"):
            for i, (e, g, s) in enumerate(zip(self.entries, self.engines, self.scales)):
                for o in e.observables:
                    n = e.n
                    if g.analytic and jacs is not None and jacs[i] is not None:
                        J[row:row + n] = (jacs[i][o] * dxdv[:, None]).T / s[o][:, None]
                    else:
                        for j in range(p):
                            d = (fd["preds"][j][i][o] - preds[i][o]) / fd["steps"][j]
                            J[row:row + n, j] = np.where(np.isfinite(d), d, 0.0) / s[o]
                    row += n
            J = np.nan_to_num(J / self.norm, nan=0.0, posinf=RESIDUAL_CAP, neginf=-RESIDUAL_CAP)
        J = np.clip(J, -RESIDUAL_CAP, RESIDUAL_CAP)
        self._last_jacobian = (key, J)
        return J.copy()
