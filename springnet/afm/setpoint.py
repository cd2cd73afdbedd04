"""The z_c at which a tapping run reaches a setpoint A_1/A_01: a bracketed search, bounded in runs and
in z_c, that says when it misses (a target between two branches cannot be met)."""
from __future__ import annotations

from ..errors import SpringnetError

SETPOINT_RUNS = 40         # tapping runs a setpoint search may take
Z_SEARCH_LOW, Z_SEARCH_HIGH = -10.0, 2.0   # the z_c searched for a setpoint, in units of A_01
CONTINUE_WITHIN = 0.1      # a run starts from the previous orbit, its modes scaled to the predicted A_1 (a
#                            predictor step, _predicted), if its z_c is this close (in A_01; docs/numerics.md)


def z_c_for_setpoint(run, target, z_guess=None, xtol=None, z_second=None, warm=False, ftol=1e-7,
                 results=None, budget=None):
    """Find z_c with A_1/A_01 = target; returns (z_c, number of tapping runs).

    A_1 grows with z_c, and on the repulsive branch A_1 ~ z_c (the tip reaches the surface at the
    bottom of its swing), so d(setpoint)/dz_c ~ 1/A_01: that slope is the model step wherever the
    secant says nothing (the flat free branch above the surface, a non-increasing pair). Every
    step stays inside the bracket found so far (bisection when it would leave it) and inside
    [Z_SEARCH_LOW A_01, Z_SEARCH_HIGH A_01]; at most SETPOINT_RUNS tapping runs, each warm-started
    from the previous orbit. The result's summary says whether the target was reached
    (``setpoint_reached``; a target inside a jump between branches cannot be)."""
    A01 = run.cant.free_amplitude
    if not 0 < target < 1:
        raise SpringnetError(f"setpoint {target:g} must lie strictly between 0 and 1")
    xtol = xtol or 1e-6 * A01
    budget = budget if budget is not None else run.new_budget()
    z_min, z_max = Z_SEARCH_LOW * A01, Z_SEARCH_HIGH * A01
    cache = {}

    def f(zc):
        zc = float(min(max(zc, z_min), z_max))
        if zc not in cache:
            start = run.last_state if (cache or warm) else None
            last = getattr(run, "last_z_c", None)
            if start is not None and last is not None and abs(zc - last) > CONTINUE_WITHIN * A01:
                start = None        # an orbit that far off is a worse start than the harmonic estimate
            if start is not None and last is not None:
                start = _predicted(run, start, zc, last, cache)
            s, ts = run.tapping(zc, record_samples=results is not None, start=start, budget=budget)
            cache[zc] = s
            if results is not None:
                results[zc] = (s, ts, run.last_state)
        return zc, cache[zc]["setpoint"] - target

    lo = hi = None                      # bracket: f(lo) < 0 < f(hi)

    def note(z, fz):
        nonlocal lo, hi
        if fz < 0:
            lo = z if lo is None or z > lo else lo
        else:
            hi = z if hi is None or z < hi else hi

    z0, f0 = f(z_guess if z_guess is not None else target * A01)
    note(z0, f0)
    z1 = z_second if z_second is not None else z0 - f0 * A01
    if abs(z1 - z0) < xtol:
        z1 = z0 + (0.02 if f0 < 0 else -0.02) * A01
    z1, f1 = f(z1)
    note(z1, f1)
    while len(cache) < SETPOINT_RUNS and abs(f1) >= ftol:
        if lo is not None and hi is not None and hi - lo < xtol:
            break
        slope = (f1 - f0) / (z1 - z0) if z1 != z0 else 0.0
        if not slope > 0.1 / A01:
            slope = 1.0 / A01           # the repulsive-branch model: the secant says nothing here
        z2 = z1 - f1 / slope
        if lo is not None and hi is not None:
            if not lo < z2 < hi:
                z2 = 0.5 * (lo + hi)
        elif hi is not None and z2 >= hi:
            z2 = hi - max(abs(f1) * A01, 0.05 * A01)
        elif lo is not None and z2 <= lo:
            z2 = lo + max(abs(f1) * A01, 0.05 * A01)
        z2 = min(max(z2, z_min), z_max)
        if z2 in cache:                 # at a bound of the search, or no progress
            if lo is not None and hi is not None and 0.5 * (lo + hi) not in cache:
                z2 = 0.5 * (lo + hi)
            else:
                break
        z2, f2 = f(z2)
        note(z2, f2)
        z0, f0, z1, f1 = z1, f1, z2, f2
    best = min(cache, key=lambda z: abs(cache[z]["setpoint"] - target))
    s = cache[best]
    miss = s["setpoint"] - target
    s["setpoint_error"] = miss
    s["setpoint_reached"] = bool(abs(miss) <= 100 * ftol)
    if not s["setpoint_reached"]:
        if lo is not None and hi is not None and hi - lo < 1e-3 * A01:
            why = (f"A_1 jumps between z_c = {lo * 1e9:.6g} nm (setpoint {cache[lo]['setpoint']:.6g}) and "
                   f"{hi * 1e9:.6g} nm ({cache[hi]['setpoint']:.6g}): the target lies between two branches")
        elif hi is None or lo is None:
            why = (f"no z_c in [{z_min * 1e9:.4g} nm, {z_max * 1e9:.4g} nm] brackets it"
                   if len(cache) < SETPOINT_RUNS else f"not bracketed within {SETPOINT_RUNS} runs")
        else:
            why = f"not reached within {len(cache)} tapping runs"
        s.setdefault("warnings", []).append(
            f"setpoint {target:g} not reached: got {s['setpoint']:.7g} at z_c = {best * 1e9:.6g} nm ({why})")
    if results is not None:
        run.last_state, run.last_z_c = results[best][2], best
        run.last_amplitude = s["amplitude"]
    return best, len(cache)


def secant_slope(p0, p1, fallback, accept=None):
    """A continuation's predictor (approach curves, setpoint searches, a sweep's setpoint chains): the slope of
    the secant through two points (x, y) of the curve followed, or ``fallback`` where they share their x or
    ``accept`` refuses the slope (across a jump, or a secant that says nothing)."""
    (x0, y0), (x1, y1) = p0, p1
    if x1 == x0:
        return fallback
    slope = (y1 - y0) / (x1 - x0)
    return slope if accept is None or accept(slope) else fallback


def _predicted(run, start, zc, last, cache):
    """The previous orbit's state as the start at zc, its modes scaled to the predicted A_1 (a predictor
    step, as in approach curves): A_prev + slope (zc - last), the slope the secant of the two runs nearest
    to zc, else 1 (A_1 follows z_c on either branch near the surface); no scaling beyond a factor 1.5."""
    A_prev = getattr(run, "last_amplitude", None)
    if not A_prev or A_prev <= 0 or zc == last:
        return start
    slope = 1.0
    near = sorted(cache, key=lambda z: abs(z - zc))[:2]
    if len(near) == 2:
        slope = secant_slope(*((z, cache[z]["amplitude"]) for z in near), 1.0, lambda s: 0 < s < 3)
    A_pred = A_prev + slope * (zc - last)
    if not (1 / 1.5 < A_pred / A_prev < 1.5):
        return start
    return run.predicted(start, A_prev, A_pred)
