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
        if crossing:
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
