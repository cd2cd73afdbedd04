"""Source shared by the compiled integrators' step loops (DOP853 and Radau IIA).

After an accepted step both kernels do the same thing with the step's dense output:
locate a sign change of the phase's exit function by the Illinois method, record the
requested samples up to the cut, track the extrema of the peak observables (their
states kept for refinement), and, at an event, restart in the next phase with chatter
detection.  The block is written once here and spliced into each template with that
kernel's names (its interpolant, dense data, exit function, sampler, tracked columns).
"""
from string import Template

MARKER = "        #@EVENT_BLOCK@\n"
START_MARKER = "#@STARTBAND@\n"

# a scene module may define startband_ (a phase start band it knows to be safe, e.g. the quasi-static
# fast modes' surface move at release); otherwise it is zero
_START_BAND = '''try:
    startband_
except NameError:
    @njit(cache=True)
    def startband_(ph, P, ZG):
        return 0.0


@njit(cache=True)
def _evrec(ph, s, Ys, P, ZG, ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, kind):
    """One extra sample (kind 0: near the surface; 1: at an event, in the phase that ends; 2: at an
    event, in the phase that starts) into the extra-sample buffer; ev_ctl[3] counts every sample asked
    for, also those beyond the buffer's capacity (the caller sees the overflow)."""
    k = int(ev_ctl[3])
    ev_ctl[3] += 1.0
    if k >= ev_ph.shape[0]:
        return
    o = np.empty(8)
    obs_ph(ph, s, Ys, P, ZG, o)
    for i in range(8):
        ev_obs[i, k] = o[i]
    ev_obs[8, k] = s
    for i in range(nmode2_(P)):
        ev_Y[i, k] = Ys[i]
    nn = nnodes_(P)
    if nn > 0:
        pp = np.empty(nn)
        pos_ph(ph, s, Ys, P, ZG, pp)
        for i in range(nn):
            ev_pos[i, k] = pp[i]
    ev_ph[k] = ph + 8 * kind
'''

_BLOCK = Template(r'''        t_cut = t_new
        if crossing:
            a, b = t, t_new
            fa, fb = ev_old, ev_new
            side = 0
            for _it in range(200):
                if fa == fb:
                    s = 0.5 * (a + b)
                else:
                    s = b - fb * (b - a) / (fb - fa)
                if not (a < s < b):
                    s = 0.5 * (a + b)
                $INTERP(t, hh, Y, $DENSE, n, s, yev)
                fs = $EXITF(ph, s, yev, P, ZG[ph]) + offset
                if fs <= 0.0:
                    b, fb = s, fs
                    if side == -1:
                        fa *= 0.5
                    side = -1
                else:
                    a, fa = s, fs
                    if side == 1:
                        fb *= 0.5
                    side = 1
                if b - a <= 4.0 * $EPS * max(abs(a), abs(b)) + 1e-300:
                    break
            t_cut = b
            $INTERP(t, hh, Y, $DENSE, n, t_cut, yev)
        while ns < nsamp and samp_t[ns] <= t_cut:
            $INTERP(t, hh, Y, $DENSE, n, samp_t[ns], ytmp)
            $RECORD(ph, samp_t[ns], ytmp, P, ZG[ph], samp_obs, samp_Y, samp_pos, samp_ph, ns, n)
            ns += 1
        if track and have_dense:
            for q in range(6):
                s = t + (t_cut - t) * q / 5.0
                $INTERP(t, hh, Y, $DENSE, n, s, ytmp)
                obs_ph(ph, s, ytmp, P, ZG[ph], o)
                for w in range($NTRACK):
                    v = o[$TRACKED[w]]
                    if $TRACKED[w] == 1 and incontact_(ph, P) == 0:
                        continue
                    if v > best[w]:
                        best[w] = v
                        best_state[w, 0] = t
                        best_state[w, 1] = hh
                        best_state[w, 2] = ph
                        best_state[w, 3] = t_cut
                        for i in range(n):
                            best_state[w, 4 + i] = Y[i]
        if ev_ph.shape[0] > 0 and t_cut > ev_ctl[0] and have_dense:
            # extra samples near the surface (in contact, or the gap below ev_ctl[2] at either end of
            # the step), at most ev_ctl[1] apart and at least 2 per step; from t = ev_ctl[0] on
            e_near = incontact_(ph, P) == 1
            if not e_near:
                obs_ph(ph, t, Y, P, ZG[ph], o)
                e_gap = o[4]
                $INTERP(t, hh, Y, $DENSE, n, t_cut, ytmp)
                obs_ph(ph, t_cut, ytmp, P, ZG[ph], o)
                e_near = min(e_gap, o[4]) < ev_ctl[2]
            if e_near:
                e_a = max(t, ev_ctl[0])
                e_m = int((t_cut - e_a) / ev_ctl[1]) + 1
                if e_m < 2:
                    e_m = 2
                e_last = e_m - 1 if crossing else e_m
                for e_q in range(1, e_last + 1):
                    e_s = e_a + (t_cut - e_a) * e_q / e_m
                    $INTERP(t, hh, Y, $DENSE, n, e_s, ytmp)
                    _evrec(ph, e_s, ytmp, P, ZG[ph], ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, 0)
        if crossing:
            if ev_ph.shape[0] > 0 and t_cut >= ev_ctl[0]:
                _evrec(ph, t_cut, yev, P, ZG[ph], ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, 1)
            for i in range(n):
                Y[i] = yev[i]
            t = t_cut
            if t - t_phase < instant * period:
                stats[4] += 1.0
                if stats[4] > stats[5]:
                    stats[5] = stats[4]
                if stats[4] > chatter_limit:
                    return ph, t, h, ns, 2
            else:
                stats[4] = 0.0
            ph = switch_ph(ph, t, Y, P, ZG)
            if ev_ph.shape[0] > 0 and t >= ev_ctl[0]:
                _evrec(ph, t, Y, P, ZG[ph], ev_obs, ev_Y, ev_pos, ev_ph, ev_ctl, 2)
            stats[3] += 1.0
            t_phase = t
            need_start = True
            h = max(h_next, 1e-6 * period)
''')


def splice(template: str, *, interp: str, dense: str, exitf: str, eps: str, record: str,
           ntrack: str, tracked: str) -> str:
    """``template`` with its marker line replaced by the shared block in these names."""
    if template.count(MARKER) != 1:
        raise ValueError("template must hold the event-block marker exactly once")
    block = _BLOCK.substitute(INTERP=interp, DENSE=dense, EXITF=exitf, EPS=eps, RECORD=record,
                              NTRACK=ntrack, TRACKED=tracked)
    if template.count(START_MARKER) != 1:
        raise ValueError("template must hold the start-band marker exactly once")
    return template.replace(MARKER, block).replace(START_MARKER, _START_BAND)
