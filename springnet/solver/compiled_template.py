"""Source of the compiled integrator (DOP853 with dense output, events, phase restarts).

It is appended to every scene's generated module and compiled with numba
together with that scene's functions (``rhs_ph``, ``event_ph``, ``obs_ph``,
``pos_ph``, ``switch_ph``), so that a whole window of drive periods runs with
no Python call per step. The method, its error norm, step-size control and
dense output are those of scipy's DOP853 (Hairer's DOP853 coefficients), so
the compiled and the reference path agree step for step in spirit; events
are located on the dense output by the Illinois method.
"""

TEMPLATE = r'''
#@STARTBAND@
try:                 # a module may define an inlinable right-hand side for the hot loops
    rhs_fast
except NameError:
    rhs_fast = rhs_ph
@DOP853@
_NS = 12
_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_ERR_EXP = -1.0 / 8.0
_BETA = 0.0
_EPS = 2.220446049250313e-16
# The last _NQ entries of every phase's state are quadratures (observables' integrals): no
# right-hand side reads them, so the intermediate stages skip them (only the step's result and
# its error estimate need them).
_NQ = @NQ@
TRACKED = np.array([0, 1, 6], dtype=np.int64)   # F_ts, R_c, indentation
NTRACK = 3


@njit(cache=True)
def _exitf(ph, t, Y, P, ZG):
    return exitdir_(ph, P) * event_ph(ph, t, Y, P, ZG)


@njit(cache=True)
def _step(ph, t, y, f, h, P, ZG, K, n, ynew, tmp):
    # one call site for the right-hand side (rhs_fast may be inlined: one copy of it here)
    for i in range(n):
        K[0, i] = f[i]
    nd = n - _NQ
    for s in range(1, _NS + 1):
        if s < _NS:
            for i in range(nd):
                acc = 0.0
                for j in range(s):
                    acc += K[j, i] * _A[s, j]
                tmp[i] = y[i] + h * acc
            ts = t + _C[s] * h
            arg = tmp
        else:
            for i in range(n):
                acc = 0.0
                for j in range(_NS):
                    acc += K[j, i] * _B[j]
                ynew[i] = y[i] + h * acc
            ts = t + h
            arg = ynew
        rhs_fast(ph, ts, arg, P, ZG, K[s])


@njit(cache=True)
def _error_norm(K, h, y, ynew, n, rtol, atol):
    # quadratures: absolute tolerance only (atol = rtol x their per-period scale), so that their
    # accuracy does not loosen as they accumulate over a long window
    e5 = 0.0
    e3 = 0.0
    nd = n - _NQ
    for i in range(n):
        sc = atol[i] + max(abs(y[i]), abs(ynew[i])) * rtol if i < nd else atol[i]
        a5 = 0.0
        a3 = 0.0
        for j in range(_NS + 1):
            a5 += K[j, i] * _E5[j]
            a3 += K[j, i] * _E3[j]
        a5 /= sc
        a3 /= sc
        e5 += a5 * a5
        e3 += a3 * a3
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)


@njit(cache=True)
def _dense(ph, t, y, ynew, h, P, ZG, K, n, F, tmp):
    nd = n - _NQ
    for s in range(_NS + 1, 16):
        for i in range(nd):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * _A[s, j]
            tmp[i] = y[i] + h * acc
        rhs_ph(ph, t + _C[s] * h, tmp, P, ZG, K[s])
    for i in range(n):
        dy = ynew[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[_NS, i] + K[0, i])
        for r in range(4):
            acc = 0.0
            for j in range(16):
                acc += _D[r, j] * K[j, i]
            F[3 + r, i] = h * acc


@njit(cache=True)
def _interp(t0, h, y0, F, n, s, out):
    x = (s - t0) / h
    for i in range(n):
        v = 0.0
        for k in range(7):
            v += F[6 - k, i]
            if k % 2 == 0:
                v *= x
            else:
                v *= 1.0 - x
        out[i] = v + y0[i]


@njit(cache=True)
def _record(ph, s, Ys, P, ZG, samp_obs, samp_Y, samp_pos, samp_ph, k, n):
    o = np.empty(8)
    obs_ph(ph, s, Ys, P, ZG, o)
    for i in range(8):
        samp_obs[i, k] = o[i]
    for i in range(nmode2_(P)):
        samp_Y[i, k] = Ys[i]
    nn = nnodes_(P)
    if nn > 0:
        pp = np.empty(nn)
        pos_ph(ph, s, Ys, P, ZG, pp)
        for i in range(nn):
            samp_pos[i, k] = pp[i]
    samp_ph[k] = ph


@njit(cache=True)
def advance(ph, t, Y, t_end, P, ZG, h, rtol, ATOL, max_step, TOL, NUDGE, RATETOL, period,
            samp_t, samp_obs, samp_Y, samp_pos, samp_ph, ns, track, best, best_state, stats,
            chatter_limit, instant, max_work, ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl):
    """Integrate from t to t_end through any number of phase changes.

    Returns (ph, t, h, ns, status): status 0 done, 2 chattering, 3 step size underflow, 4 work bound:
    more than ``max_work`` attempted steps and phase starts in this call (the state is where it stopped).
    best[w] / best_state[w]: running maxima of observables TRACKED[w] with the start of their step
    (t0, h, ph in best_state[w, :3], the state after that) for refinement.
    Extra samples (a buffer of ev_ph.shape[0] columns; none when 0): at every phase change from
    t = ev_ctl[0] on, one in the phase that ends and one in the phase that starts (the force may jump),
    and near the surface (in contact, or the gap below ev_ctl[2]) at most ev_ctl[1] apart; ev_obs rows
    0-7 the observables and row 8 the time, ev_ph phase + 8 x kind (0 near, 1 ending, 2 starting);
    ev_ctl[3] counts the samples asked for. They never change the steps taken.
    """
    ms = maxsize_(P)
    K = np.zeros((16, ms))
    F = np.zeros((7, ms))
    ynew = np.empty(ms)
    f = np.empty(ms)
    ytmp = np.empty(ms)
    yev = np.empty(ms)
    work = np.empty(ms)
    o = np.empty(8)
    nsamp = samp_t.shape[0]
    need_start = True
    offset = 0.0
    ev_old = 0.0
    err_old = 1e-4
    h_cap = max_step
    h_acc = 0.0
    t_phase = t
    nwork = 0
    while t < t_end:
        n = size_(ph, P)
        if need_start:
            # a phase that starts on its own exit boundary may end at once (grazing)
            nwork += 1
            if nwork > max_work:
                return ph, t, h, ns, 4
            kind = kind_(ph, P)
            h0 = _exitf(ph, t, Y, P, ZG[ph])
            exit_now = False
            offset = 0.0
            rhs_ph(ph, t, Y, P, ZG[ph], f)
            dt = 1e-7 * period
            for i in range(n):
                ytmp[i] = Y[i] + dt * f[i]
            hp = _exitf(ph, t + dt, ytmp, P, ZG[ph])
            for i in range(n):
                ytmp[i] = Y[i] - dt * f[i]
            hm = _exitf(ph, t - dt, ytmp, P, ZG[ph])
            slope = (hp - hm) / (2.0 * dt)
            band = TOL[kind] + abs(slope) * (1e-15 + 64.0 * _EPS * abs(t)) + startband_(ph, P, ZG[ph])
            if h0 < -band:
                exit_now = True
            elif h0 <= band:
                if slope < -RATETOL[kind]:
                    exit_now = True
                else:
                    offset = max(0.0, -h0) + NUDGE[kind]
            if exit_now:
                stats[4] += 1.0
                if stats[4] > stats[5]:
                    stats[5] = stats[4]
                if stats[4] > chatter_limit:
                    return ph, t, h, ns, 2
                if ev_ph.shape[0] > 0 and t >= ev_ctl[0]:
                    _evrec(ph, t, Y, P, ZG[ph], ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, 1)
                ph = switch_ph(ph, t, Y, P, ZG)
                if ev_ph.shape[0] > 0 and t >= ev_ctl[0]:
                    _evrec(ph, t, Y, P, ZG[ph], ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, 2)
                stats[3] += 1.0
                t_phase = t
                continue
            need_start = False
            rhs_ph(ph, t, Y, P, ZG[ph], f)
            stats[0] += 1.0
            ev_old = _exitf(ph, t, Y, P, ZG[ph]) + offset
            n = size_(ph, P)
        while ns < nsamp and samp_t[ns] <= t:
            _record(ph, samp_t[ns], Y, P, ZG[ph], samp_obs, samp_Y, samp_pos, samp_ph, ns, n)
            ns += 1
        # ---- one accepted step
        # (at t ~ 0 ten ulps of t would allow steps of 1e-300 s: a floor of 1e-14 periods)
        min_step = max(10.0 * abs(np.nextafter(t, np.inf) - t), 1e-14 * period)
        h_abs = min(max(h, min_step), max_step, h_cap)
        rejected = False
        while True:
            if h_abs < min_step:
                return ph, t, h_abs, ns, 3
            nwork += 1
            if nwork > max_work:
                return ph, t, h_abs, ns, 4
            t_new = t + h_abs
            if t_new > t_end:
                t_new = t_end
            hh = t_new - t
            _step(ph, t, Y, f, hh, P, ZG[ph], K, n, ynew, work)
            stats[0] += 12.0
            err = _error_norm(K, hh, Y, ynew, n, rtol, ATOL[ph])
            if err < 1.0:
                if err == 0.0:
                    factor = _MAX_FACTOR
                else:
                    # PI step-size control (Gustafsson; Hairer's DOPRI "beta"): damps accept/reject cycles
                    factor = min(_MAX_FACTOR, _SAFETY * err ** (_ERR_EXP + 0.75 * _BETA) * err_old ** (-_BETA))
                if rejected:
                    factor = min(1.0, factor)
                h_next = hh * factor if t_new < t_end else max(h_abs * factor, hh * factor)
                break
            if not rejected and hh <= 1.5 * h_acc:
                # a step that grew a little into a rejection: remember the size (a lightly damped high mode
                # makes the controller alternate accept/reject just above it); the cap relaxes 0.5% a step
                h_cap = max(0.9 * hh, min_step)
            h_abs = hh * max(_MIN_FACTOR, _SAFETY * err ** _ERR_EXP)
            rejected = True
            stats[2] += 1.0
            stats[6 + ph] += 1.0
        stats[1] += 1.0
        err_old = max(err, 1e-4)
        h_cap = min(h_cap * 1.005, max_step)
        h_acc = hh
        ev_new = _exitf(ph, t_new, ynew, P, ZG[ph]) + offset
        crossing = ev_old >= 0.0 and ev_new <= 0.0 and not (ev_old == 0.0 and ev_new == 0.0)
        want_samples = ns < nsamp and samp_t[ns] <= t_new
        have_dense = False
        want_extra = ev_ph.shape[0] > 0 and t_new > ev_ctl[0]
        if crossing or want_samples or track or want_extra:
            _dense(ph, t, Y, ynew, hh, P, ZG[ph], K, n, F, work)
            stats[0] += 3.0
            have_dense = True
        #@EVENT_BLOCK@
            h_cap = max_step
        else:
            for i in range(n):
                Y[i] = ynew[i]
                f[i] = K[_NS, i]
            t = t_new
            ev_old = ev_new
            h = h_next
            if offset > 0.0 and ev_new - offset > offset:
                # clear of its start band: the phase's event is its plain boundary again
                ev_old = ev_new - offset
                offset = 0.0
    while ns < nsamp and samp_t[ns] <= t:
        _record(ph, samp_t[ns], Y, P, ZG[ph], samp_obs, samp_Y, samp_pos, samp_ph, ns, size_(ph, P))
        ns += 1
    return ph, t, h, ns, 0


@njit(cache=True)
def _golden(ph, t0, hh, Y0, F, n, P, ZG, which, a, b):
    """(max, argmax) of observable ``which`` on [a, b] inside one step's dense output."""
    o = np.empty(8)
    y = np.empty(maxsize_(P))
    g = 0.6180339887498949
    c = b - g * (b - a)
    d = a + g * (b - a)
    _interp(t0, hh, Y0, F, n, c, y)
    obs_ph(ph, c, y, P, ZG[ph], o)
    fc = o[which]
    _interp(t0, hh, Y0, F, n, d, y)
    obs_ph(ph, d, y, P, ZG[ph], o)
    fd = o[which]
    for _it in range(200):
        if b - a <= 1e-13 * (abs(b) + abs(a)):
            break
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            _interp(t0, hh, Y0, F, n, c, y)
            obs_ph(ph, c, y, P, ZG[ph], o)
            fc = o[which]
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            _interp(t0, hh, Y0, F, n, d, y)
            obs_ph(ph, d, y, P, ZG[ph], o)
            fd = o[which]
    if fc > fd:
        return fc, c
    return fd, d


@njit(cache=True)
def refine(ph, t0, hh, Y0, P, ZG, which, ta, tb):
    """Maximum of observable ``which`` within one step [t0, t0+hh] (golden section on the dense output);
    a maximum on the step's right end is followed into one more step of the same size (same phase)."""
    n = size_(ph, P)
    ms = maxsize_(P)
    K = np.zeros((16, ms))
    F = np.zeros((7, ms))
    ynew = np.empty(ms)
    f = np.empty(ms)
    y = np.empty(ms)
    o = np.empty(8)
    work = np.empty(ms)
    rhs_ph(ph, t0, Y0, P, ZG[ph], f)
    _step(ph, t0, Y0, f, hh, P, ZG[ph], K, n, ynew, work)
    _dense(ph, t0, Y0, ynew, hh, P, ZG[ph], K, n, F, work)
    best, tbest = _golden(ph, t0, hh, Y0, F, n, P, ZG, which, ta, tb)
    for s in (ta, tb):
        _interp(t0, hh, Y0, F, n, s, y)
        obs_ph(ph, s, y, P, ZG[ph], o)
        if o[which] >= best:
            best, tbest = o[which], s
    full = abs((tb - t0) - hh) <= 1e-12 * abs(hh)
    if full and tbest >= tb - 1e-9 * (tb - ta):
        y1 = ynew.copy()
        rhs_ph(ph, tb, y1, P, ZG[ph], f)
        _step(ph, tb, y1, f, hh, P, ZG[ph], K, n, ynew, work)
        _dense(ph, tb, y1, ynew, hh, P, ZG[ph], K, n, F, work)
        b2, t2 = _golden(ph, tb, hh, y1, F, n, P, ZG, which, tb, tb + hh)
        if b2 > best:
            best = b2
    return best
'''

from .event_block import splice as _splice  # noqa: E402
from .coefficients import block as _block  # noqa: E402

# scipy's DOP853 coefficients as literals (solver/coefficients.py): a kernel module imports no scipy
TEMPLATE = TEMPLATE.replace("@DOP853@\n", _block("_", ["DOP853_A", "DOP853_B", "DOP853_C", "DOP853_E3", "DOP853_E5",
                                                        "DOP853_D"]))

from ..afm.scene import QUADRATURES as _Q  # noqa: E402

TEMPLATE = _splice(TEMPLATE.replace("@NQ@", str(len(_Q))), interp="_interp", dense="F", exitf="_exitf", eps="_EPS",
                   record="_record", ntrack="NTRACK", tracked="TRACKED")
