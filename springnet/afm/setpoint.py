"""The z_c at which a tapping run reaches a setpoint A_1/A_01: a bracketed search, bounded in runs and
in z_c, that says when it misses (a target between two branches cannot be met)."""
from __future__ import annotations

import math

from ..errors import SpringnetError

SETPOINT_RUNS = 40         # tapping runs a setpoint search may take
Z_SEARCH_LOW, Z_SEARCH_HIGH = -10.0, 2.0   # the z_c searched for a setpoint, in units of A_01
CONFIRM_BELOW = 1e-3      # a run is confirmed (its window) when the run it steps from missed by less than this:
#                            a Newton step from there lands within ftol (docs/numerics.md); farther ones are not
CONTINUE_WITHIN = 0.1      # a run starts from the previous orbit, its modes scaled to the predicted A_1 (a
#                            predictor step, _predicted), if its z_c is this close (in A_01; docs/numerics.md)


def z_c_for_setpoint(run, target, z_guess=None, xtol=None, z_second=None, warm=False, ftol=1e-7,
                     results=None, budget=None, neighbours=None):
    """Find z_c with A_1/A_01 = target; returns (z_c, number of tapping runs).

    Newton's method on z_c (docs/numerics.md): every step is z_c - (setpoint - target) / slope, the slope
    d(setpoint)/dz_c that of the parabola through the run just done and the two nearest orbits of a
    continuation (``neighbours``: (z_c, setpoint) of a sweep's previous points on the same branch), else the
    secant of the search's last two runs. A_1 grows with z_c, and on the repulsive branch A_1 ~ z_c (the
    tip reaches the surface at the bottom of its swing), so d(setpoint)/dz_c ~ 1/A_01: that slope is the
    model step wherever nothing better is known or the secant says nothing (the flat free branch above
    the surface, a non-increasing pair). Every step stays inside the bracket found so far (bisection when
    it would leave it) and inside [Z_SEARCH_LOW A_01, Z_SEARCH_HIGH A_01]; at most SETPOINT_RUNS tapping
    runs, each warm-started from the previous orbit. Runs far from the target (the first, and any after a
    miss above CONFIRM_BELOW) are unconfirmed: shooting's orbit alone, no confirmation window; the point's
    result is always a confirmed run (one more at the best z_c when the best was unconfirmed). The
    result's summary says whether the target was reached (``setpoint_reached``, |miss| <= 100 ftol; a
    target inside a jump between branches cannot be)."""
    A01 = run.cant.free_amplitude
    if not 0 < target < 1:
        raise SpringnetError(f"setpoint {target:g} must lie strictly between 0 and 1")
    xtol = xtol or 1e-6 * A01
    budget = budget if budget is not None else run.new_budget()
    z_min, z_max = Z_SEARCH_LOW * A01, Z_SEARCH_HIGH * A01
    cache, states, confirmed = {}, {}, set()
    runs = [0]
    near = sorted((p[:2] for p in neighbours or []), key=lambda p: p[0])
    phases = [(p[0], p[2]) for p in neighbours or [] if len(p) > 2]      # (z_c, phi_1 in deg)

    def f(zc, confirm=True):
        zc = float(min(max(zc, z_min), z_max))
        if zc not in cache or (confirm and zc not in confirmed):
            if zc in states:
                start = states[zc]          # confirming an unconfirmed run: from its own orbit
            else:
                start = run.last_state if (cache or warm) else None
                last = getattr(run, "last_z_c", None)
                if start is not None and last is not None and abs(zc - last) > CONTINUE_WITHIN * A01:
                    start = None        # an orbit that far off is a worse start than the harmonic estimate
                if start is not None and last is not None:
                    start = _predicted(run, start, zc, last, cache,
                                       [(z, cache[z].get("phase_deg")) for z in cache] + phases)
            s, ts = run.tapping(zc, record_samples=results is not None and confirm, start=start, budget=budget,
                                confirm=confirm)
            runs[0] += 1
            cache[zc] = s
            states[zc] = run.last_state
            if getattr(run, "last_confirmed", True):
                confirmed.add(zc)
            if results is not None:
                results[zc] = (s, ts, run.last_state)
        return zc, cache[zc]["setpoint"] - target

    lo = hi = None                      # bracket: f(lo) < 0 < f(hi)

    def confirm_after(f_prev):
        """Whether the next run is confirmed: the one it steps from was near the target, or it is the last
        run the search may take."""
        return abs(f_prev) < CONFIRM_BELOW or runs[0] >= SETPOINT_RUNS - 1

    def note(z, fz):
        nonlocal lo, hi
        if fz < 0:
            lo = z if lo is None or z > lo else lo
        else:
            hi = z if hi is None or z < hi else hi

    def first_slope(z0, f0):
        """d(setpoint)/dz_c at z0 from the continuation's neighbours: the parabola through the two nearest
        and (z0, setpoint there), else their secant with z0; None where they give no plausible slope."""
        pts = sorted((p for p in near if abs(p[0] - z0) > xtol), key=lambda p: abs(p[0] - z0))[:2]
        if not pts:
            return None
        x = [z0] + [p[0] for p in pts]
        y = [f0 + target] + [p[1] for p in pts]
        if len(x) == 3 and len({round(v / xtol) for v in x}) == 3:
            # derivative at x0 of the Lagrange parabola through the three points
            d = ((y[1] - y[0]) / (x[1] - x[0]) * (x[0] - x[2]) / (x[1] - x[2])
                 + (y[2] - y[0]) / (x[2] - x[0]) * (x[0] - x[1]) / (x[2] - x[1]))
        else:
            d = (y[1] - y[0]) / (x[1] - x[0])
        return d if 0.1 / A01 < d < 3.0 / A01 else None

    z0, f0 = f(z_guess if z_guess is not None else target * A01, confirm=False)
    note(z0, f0)
    if z_second is not None:
        z1 = z_second
    else:
        slope0 = first_slope(z0, f0) or 1.0 / A01
        z1 = z0 - f0 / slope0
    if abs(z1 - z0) < xtol and abs(f0) >= ftol:
        z1 = z0 + (0.02 if f0 < 0 else -0.02) * A01
    if abs(f0) < ftol:
        z1 = z0                         # already there: confirm it
    z1, f1 = f(z1, confirm=confirm_after(f0))
    note(z1, f1)
    while runs[0] < SETPOINT_RUNS:
        if abs(f1) < ftol:
            if z1 in confirmed:
                break
            z1, f1 = f(z1)                  # on target, unconfirmed: its confirmation window
            note(z1, f1)
            continue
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
        z2, f2 = f(z2, confirm=confirm_after(f1))
        note(z2, f2)
        z0, f0, z1, f1 = z1, f1, z2, f2
    miss = lambda z: abs(cache[z]["setpoint"] - target)
    best = min(cache, key=miss)
    if best not in confirmed:
        # the result is a confirmed run: the best z_c's, confirmed (the last run the budget allows), unless
        # a confirmed run is as close
        done = [z for z in confirmed if miss(z) <= max(miss(best), ftol)]
        if done or runs[0] >= SETPOINT_RUNS:
            best = min(done or confirmed, key=miss)
        else:
            f(best)
            best = min(confirmed, key=miss)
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
                   if runs[0] < SETPOINT_RUNS else f"not bracketed within {SETPOINT_RUNS} runs")
        else:
            why = f"not reached within {runs[0]} tapping runs"
        s.setdefault("warnings", []).append(
            f"setpoint {target:g} not reached: got {s['setpoint']:.7g} at z_c = {best * 1e9:.6g} nm ({why})")
    if results is not None:
        run.last_state, run.last_z_c = results[best][2], best
        run.last_amplitude = s["amplitude"]
    return best, runs[0]


def secant_slope(p0, p1, fallback, accept=None):
    """A continuation's predictor (approach curves, setpoint searches, a sweep's setpoint chains): the slope of
    the secant through two points (x, y) of the curve followed, or ``fallback`` where they share their x or
    ``accept`` refuses the slope (across a jump, or a secant that says nothing)."""
    (x0, y0), (x1, y1) = p0, p1
    if x1 == x0:
        return fallback
    slope = (y1 - y0) / (x1 - x0)
    return slope if accept is None or accept(slope) else fallback


def _predicted(run, start, zc, last, cache, phases=()):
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
    turn = 0.0
    if len(phases) >= 2:            # phi_1 along the secant of the two orbits nearest to zc
        (za, pa), (zb, pb) = sorted(phases, key=lambda p: abs(p[0] - zc))[:2]
        if za != zb and pa is not None and pb is not None and abs(pa - pb) < 30:
            p_last = next((p for z, p in phases if z == last), None)
            if p_last is not None:
                turn = math.radians(pa + (pb - pa) * (zc - za) / (zb - za) - p_last)
    return run.predicted(start, A_prev, A_pred, turn)

