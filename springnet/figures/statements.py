"""The paper's statements about its figures, each judged against springnet's numbers (the rows of
docs/validation.md). Every row says what the paper says, what springnet measures (which dissipation,
on which grid), the verdict and the rule it was judged by:

* **agrees**: the numbers meet the statement as the paper words it, on the paper's range, and the
  feature can be seen at the figure's scale;
* **partly**: the trend holds with a qualification the rule names: it rests on a single grid point, it
  holds for part of the setpoints, the paper's stated exception is not reproduced, or the feature is too
  small to be seen at the figure's scale (only in a zoom);
* **differs**: the numbers contradict the statement.

Rows that test the model's own definitions (a jump of c v at impact, dF/dt = k1 dx_A/dt, one fixed
point of a static law) are **consistency checks**: listed apart, never counted as reproduced statements.

Dissipation: E_ts (the energy the tip loses per cycle, -closed integral of F_ts dz_tip, what the paper's
dissipation panels plot), E_dash (what the sample's dashpots dissipate) and W_vdw (the work of the
attraction on the tip over the cycle) are measured in every run: E_ts = E_dash + W_vdw. The attraction
acts on the tip alone, so E_ts and E_dash differ; where the paper's "dissipation" may mean either, a row
shows both and its verdict needs both.
"""
from __future__ import annotations

import numpy as np

from . import analysis as an
from .panels import EV, MINIMA_APART, Check, _fmt, _mono, kHz

CHECKS: dict = {}
VISIBLE = 0.1               # two features apart by less than this share of the drawn range: only in a zoom


def statements(fid):
    def deco(fn):
        CHECKS[fid] = fn
        return fn
    return deco


def verdict(agrees, partly=False) -> str:
    return "agrees" if agrees else "partly" if partly else "differs"


def grid_text(g, what="setpoint chains") -> str:
    """The runs a row's numbers come from: ``9 frequencies 10-200 kHz x 4 setpoints 0.2-0.8``."""
    f, sp = g["f0"] / kHz, g["setpoint"]
    fs = f"{len(f)} frequencies {f[0]:g}–{f[-1]:g} kHz" if len(f) > 1 else f"{f[0]:g} kHz"
    ss = f"{len(sp)} setpoints {sp[0]:g}–{sp[-1]:g}" if len(sp) > 1 else f"setpoint {sp[0]:g}"
    return f"{what}: {fs} × {ss}"




def frequency_maxima(g):
    """Per setpoint: (frequency of the largest dissipation, its index, points on the grid)."""
    out = []
    for k in range(len(g["setpoint"])):
        col = g["E"][:, k]
        if not np.isfinite(col).any():
            out.append((None, None, len(col)))
            continue
        i = int(np.nanargmax(col))
        out.append((float(g["f0"][i]), i, len(col)))
    return out


def inner_maximum(g, statement, fig, panel, key, what=""):
    """'Dissipation rises with frequency to a maximum, then falls (low at both extremes)', per setpoint:
    agrees when every maximum has at least two grid points on either side; partly when a maximum rests on
    a single grid point on one side (the rise or the fall is one step); differs when one is at an edge."""
    mx = frequency_maxima(g)
    f = g["f0"] / kHz
    edge = [sp for sp, (_, i, n) in zip(g["setpoint"], mx) if i is None or i in (0, n - 1)]
    single = [(sp, i, n) for sp, (_, i, n) in zip(g["setpoint"], mx) if i is not None and i in (1, n - 2) and 0 < i < n - 1]
    measured = "frequency of the largest E_ts per setpoint: " + ", ".join(
        f"{sp:g}: {_fmt(fm / kHz if fm else None, 'kHz')}" for sp, (fm, _, _) in zip(g["setpoint"], mx))
    falls = [sp for sp, (_, i, n) in zip(g["setpoint"], mx) if i is not None
             and np.all(np.diff(g["E"][i:, list(g["setpoint"]).index(sp)]) < 0)]
    reason = ""
    if edge:
        reason = f"at setpoint {', '.join(f'{s:g}' for s in edge)} the largest value is at an end of the range"
    elif single:
        sides = {}
        for sp, i, n in single:
            side = ("a single grid point on either side" if i == 1 == n - 2 else
                    f"the single {f[0]:g} kHz point below it" if i == 1 else f"the single {f[-1]:g} kHz point above it")
            sides.setdefault(side, []).append(f"{sp:g}")
        reason = "; ".join(f"the maximum at setpoint{'s' if len(sps) > 1 else ''} {', '.join(sps)} rests on {side}"
                           for side, sps in sides.items())
        if falls:
            reason += (f"; from there E_ts falls at every step to {f[-1]:g} kHz (setpoint "
                       f"{', '.join(f'{s:g}' for s in falls)})")
    return Check(fig, panel, statement, measured, "differs" if edge else "partly" if single else "agrees",
                 f"agrees when every setpoint's maximum has two or more grid points on either side; partly when "
                 f"one rests on a single point; differs when one is at {f[0]:g} or {f[-1]:g} kHz",
                 key=key, reason=reason, measure="E_ts", grid=grid_text(g, what or "setpoint chains"))


def monotone(g, statement, fig, panel, key, increasing=True):
    """'Dissipation grows (falls) with frequency at every setpoint': agrees when every setpoint does so at
    every step; partly when every setpoint ends higher (lower) than it starts but not at every step."""
    ok = _mono(g["E"].T, increasing)
    ends = [(col[np.isfinite(col)][-1] > col[np.isfinite(col)][0]) == increasing
            for col in g["E"].T if np.isfinite(col).sum() > 1]
    word = "grow" if increasing else "fall"
    measured = (f"{sum(ok)} of {len(ok)} setpoints {word} at every step from {g['f0'][0] / kHz:g} to "
                f"{g['f0'][-1] / kHz:g} kHz; E_ts " + "; ".join(
                    f"{sp:g}: {_fmt(g['E'][0, k] / EV, '', 3)} → {_fmt(g['E'][-1, k] / EV, 'eV', 3)}"
                    for k, sp in enumerate(g["setpoint"])))
    bad = [f"{sp:g}" for sp, o in zip(g["setpoint"], ok) if not o]
    return Check(fig, panel, statement, measured, verdict(all(ok), bool(ends) and all(ends)),
                 f"agrees when every setpoint {word}s at every frequency step; partly when each only ends "
                 f"{'higher' if increasing else 'lower'} than it starts", key=key,
                 reason=f"not at every step at setpoint {', '.join(bad)}" if bad else "", measure="E_ts",
                 grid=grid_text(g))


def left_shift(g, fig, panel, statement, key, what="setpoint chains"):
    return Check(fig, panel, statement, "maximum (zero of the slope) at " + an.maxima_text(g),
                 verdict(an.maxima_shift_left(g)), "agrees when every frequency has a maximum inside the setpoint range and "
                 "it falls from one frequency to the next", key=key, measure="E_ts", grid=grid_text(g, what))


def runs_text(runs) -> str:
    return "one tapping run at each of " + ", ".join(f"{r['f0'] / kHz:g}" for r in runs) + " kHz"


def _tip_span(P):
    """The width of the interaction drawn in a force-distance panel: the lowest tip position to contact."""
    m = an.fd_minima(P)
    hi = m["contact_tip"] if np.isfinite(m.get("contact_tip", np.nan)) else 0.0
    return float(hi - np.min(P["tip"]))


# ============================================================================ Fig. 1
@statements("fig1")
def fig1(d):
    out = []
    ratio = d["final"] / d["initial"]
    t_step, size = d["step"]
    g = f"stress relaxation, a {_fmt(abs(size) * 1e9, 'nm')} step at {_fmt(t_step * 1e6, 'µs')}"
    out.append(Check("fig1", "b", "Linear Maxwell: the stress over the element drops to zero",
                     f"F({_fmt(d['relax']['t'][-1] * 1e6, 'µs')})/F({_fmt(t_step * 1e6, 'µs')}) = {ratio:.2e}",
                     verdict(abs(ratio) < 1e-3), "agrees when below 1e-3", key="maxwell_relaxes_to_zero", grid=g))
    inf = d["inflections"]
    t1 = inf[0][0] if inf else float("nan")
    out.append(Check("fig1", "b inset", "a single relaxation time c_d/k, one inflection point on the log-time axis",
                     f"{len(inf)} inflection point(s), at {_fmt(t1 * 1e6, 'µs')}; c/k = {_fmt(d['tau'] * 1e6, 'µs')}",
                     verdict(len(inf) == 1 and abs(t1 / d["tau"] - 1) < 0.1, len(inf) == 1),
                     "agrees when there is one, within 10% of c/k; partly when there is one elsewhere",
                     key="maxwell_one_inflection", grid=g + ", on log time"))
    cs = d["contact_surface"]
    dec = len(cs) >= 3 and all(b < a for a, b in zip(cs, cs[1:])) and d["final_surface"] < 0
    out.append(Check("fig1", "c inset", "the surface yields further at each consecutive tap and recovers only "
                     "partially, never returning to its original position",
                     "surface at each contact: " + ", ".join(_fmt(x * 1e9, "nm") for x in cs)
                     + f"; after the last tap {_fmt(d['final_surface'] * 1e9, 'nm')}", verdict(dec),
                     "agrees when it falls from tap to tap and stays below 0", key="maxwell_yields_each_tap",
                     grid="three prescribed taps"))
    ct, rt = d["contact_tips"], d["release_tips"]
    gaps = [abs(ct[k + 1] - rt[k]) for k in range(min(len(ct) - 1, len(rt)))]
    shifts = [ct[k] - ct[k + 1] for k in range(len(ct) - 1)]
    okshift = bool(gaps) and max(gaps) < 0.05 * min(shifts) and min(shifts) > 0
    out.append(Check("fig1", "c", "each loop is shifted to the left: the retract point of a tap is the approach "
                     "point of the next", f"shift per tap {', '.join(_fmt(s * 1e9, 'nm') for s in shifts)}; "
                     f"|next contact - last release| at most {_fmt(max(gaps) * 1e9 if gaps else None, 'nm')}",
                     verdict(okshift), "agrees when the mismatch is below 5% of the shift (the free Maxwell surface "
                     "does not move: its spring carries no force once released)", key="maxwell_loops_shift_left",
                     grid="three prescribed taps"))
    sep = [c - r for c, r in zip(ct, rt)]
    span = max(ct) - min(d["period"]["tip"]) if ct else 0.0
    seen = [s / span >= VISIBLE for s in sep] if span > 0 else []
    out.append(Check("fig1", "c", "force-distance curves with two minima: the tip meets and leaves the sample at "
                     "different heights", "contact minus release height per tap: "
                     + ", ".join(_fmt(s * 1e9, "nm") for s in sep) + f" (of a {_fmt(span * 1e9, 'nm')} wide curve)",
                     verdict(bool(sep) and min(sep) > MINIMA_APART and all(seen), bool(sep) and min(sep) > MINIMA_APART),
                     f"agrees when apart by {VISIBLE:.0%} of the drawn curve's width or more; partly when apart "
                     "but by less (seen only in a zoom)", key="maxwell_two_minima", grid="three prescribed taps"))
    loops = d["loops"]
    out.append(Check("fig1", "c", "Linear Maxwell: each tap traces a hysteresis loop (approach and retract differ; "
                     "the loop's area is dissipated)", "loop area per tap: " + ", ".join(_fmt(e / EV, "eV") for e in loops),
                     verdict(bool(loops) and min(loops) > 0), "agrees when every tap's loop encloses a positive area",
                     key="maxwell_hysteresis_loop", measure="loop area (-∮F dz_tip)", grid="three prescribed taps"))
    tap = d["tapping"]
    drift = tap.get("surface_drift_per_period")
    out.append(Check("fig1", "text", "a Maxwell sample never reaches a steady tapping state (the surface keeps "
                     "yielding)", f"steady state: {'yes' if tap.get('steady_state') else 'no'} after {tap.get('periods')} "
                     f"periods; surface drift {_fmt(drift * 1e12 if drift is not None else None, 'pm')} per period",
                     verdict(not tap.get("steady_state") and drift is not None and drift < 0),
                     "agrees when the tapping run finds no steady state and the surface sinks from period to period",
                     key="maxwell_no_steady_tapping", grid="one tapping run at z_c = 80 nm, 75 kHz"))
    return out


# ============================================================================ Fig. 2, S1, S2
@statements("fig2")
def fig2(d):
    inf = d["inflections"]
    t1 = inf[0][0] if inf else float("nan")
    out = [Check("fig2", "b", "Kelvin-Voigt creep has a single retardation time: one inflection point of strain "
                 "against log time", f"{len(inf)} inflection point(s), at {_fmt(t1 * 1e6, 'µs')}; "
                 f"c/k = {_fmt(d['tau'] * 1e6, 'µs')}", verdict(len(inf) == 1 and abs(t1 / d["tau"] - 1) < 0.1,
                                                                 len(inf) == 1),
                 "agrees when there is one, within 10% of c/k; partly when there is one elsewhere",
                 key="kv_one_inflection", grid="creep under -35 nN on log time")]
    rel = abs(d["jump"] - d["cv"]) / d["cv"]
    out.append(Check("fig2", "c", "a sudden step in the force upon impact, of magnitude c_d × v (the tip's "
                     "velocity when it hits the sample)", f"jump {_fmt(d['jump'] * 1e9, 'nN')}, c·|dz_tip/dt| = "
                     f"{_fmt(d['cv'] * 1e9, 'nN')} (relative difference {rel:.1e})", verdict(rel < 1e-6),
                     "agrees when within 1e-6 (the jump is two samples at the contact instant)", key="kv_impact_jump",
                     kind="consistency", grid="one tapping run"))
    out.append(Check("fig2", "c inset", "the discontinuous increment of the force occurs at the moment when the "
                     "probe encounters the surface", f"gap at the jump {_fmt(d['contact_gap'] * 1e9, 'nm', 2)}",
                     verdict(abs(d["contact_gap"]) < 1e-6 * d["max_indentation"] + 1e-15),
                     "agrees when the gap is 0 to the event tolerance", key="kv_jump_at_contact", kind="consistency",
                     grid="one tapping run"))
    frac = d["contact_surface"] / d["max_indentation"]
    out.append(Check("fig2", "c inset", "the surface creeps back up to its original unperturbed position "
                     "(recovery, unlike Maxwell)", f"surface at the next contact {_fmt(d['contact_surface'] * 1e9, 'nm')} "
                     f"= {frac:.1e} of the indentation {_fmt(d['max_indentation'] * 1e9, 'nm')}", verdict(abs(frac) < 0.01),
                     "agrees when below 1% of the indentation", key="kv_recovers", grid="one tapping run"))
    fr = d["release_surface"] / -d["max_indentation"]
    out.append(Check("fig2", "c inset", "during retract the surface first seems elastic and creeps only once "
                     "contact is lost (it would creep faster than the tip moves, but may not overtake it)",
                     f"surface at release {_fmt(d['release_surface'] * 1e9, 'nm')} = {fr:.2f} of the deepest",
                     verdict(fr < 0.5), "agrees when the surface follows the tip in contact for more than half of its "
                     "recovery (and creeps the rest on its own)", key="kv_follows_tip_up", grid="one tapping run"))
    return out


@statements("figS1")
def figS1(d):
    lo, hi = d["rows"][0], d["rows"][-1]
    early = hi["release_fraction"] > 0.8 and hi["release_delay"] < lo["release_delay"]
    out = [Check("figS1", "S1", "for higher c_d (a less yielding dashpot) the creep can be seen from the "
                 "beginning of the tip retraction: the surface leaves the tip soon after the turning point",
                 f"c = {lo['c']:g}: released {lo['release_delay']:.3f} T after the turning point, at "
                 f"{lo['release_fraction']:.2f} of the deepest surface position; c = {hi['c']:g}: "
                 f"{hi['release_delay']:.3f} T, at {hi['release_fraction']:.2f}",
                 verdict(early and lo["release_fraction"] < 0.5, early),
                 "agrees when the stiff dashpot releases earlier, near the deepest point (above 80% of it), and "
                 "the paper's follows the tip for more than half of its recovery; partly when only the first",
                 key="kv_stiff_dashpot_releases_early", grid=f"{len(d['rows'])} tapping runs, one per c")]

    def trend(rows, key):
        v = [r[key] for r in rows]
        return v, all(b > a for a, b in zip(v, v[1:])), all(b < a for a, b in zip(v, v[1:]))

    kv, sls = d["kv_c"], d["sls_c"]
    kv_ts, kv_up, _ = trend(kv, "E_ts")
    kv_d, kv_dup, _ = trend(kv, "E_dash")
    sls_ts, _, sls_down = trend(sls, "E_ts")
    sls_d, _, sls_ddown = trend(sls, "E_dash")

    def show(rows, vals):
        return ", ".join(f"c = {r['c']:g}: {_fmt(v / EV, 'eV')}" for r, v in zip(rows, vals))
    both = kv_up and kv_dup and sls_down and sls_ddown
    half = (kv_up and kv_dup) or (sls_down and sls_ddown)
    reason = "; ".join(f"{name}: E_ts and E_dash do not {word} with c at every step" for name, ok, word in
                       (("Kelvin–Voigt", kv_up and kv_dup, "grow"), ("the SLS", sls_down and sls_ddown, "fall"))
                       if not ok)
    out.append(Check("figS1", "text", "Kelvin–Voigt dissipation grows with the dashpot constant, while in models "
                     "whose springs take the initial load (the SLS) a larger dashpot constant lowers it",
                     f"Kelvin–Voigt E_ts {show(kv, kv_ts)}; E_dash {show(kv, kv_d)}. SLS E_ts {show(sls, sls_ts)}; "
                     f"E_dash {show(sls, sls_d)}", verdict(both, half),
                     "agrees when both measures grow with c for Kelvin–Voigt and fall with c for the SLS; partly "
                     "when only one of the two models does", key="dashpot_constant_dependence", reason=reason,
                     measure="E_ts and E_dash",
                     grid="tapping runs at z_c = 80 nm, 75 kHz: Kelvin–Voigt at the c of S1, the SLS of Fig. 3 at "
                          "its c and 2, 4 times it"))
    return out


# ============================================================================ Fig. 3, S2, S3
@statements("fig3")
def fig3(d):
    s = d["sls"]
    t_step, size = d["step"]
    end = _fmt(s["ts"]["t"][-1] * 1e6, "µs")
    g = f"stress relaxation, a {_fmt(abs(size) * 1e9, 'nm')} step at {_fmt(t_step * 1e6, 'µs')}"
    out = [Check("fig3", "b", "SLS: a restoring force of 75 nN is obtained immediately when the surface is "
                 "displaced by 5 nm", f"{_fmt(s['initial'] * 1e9, 'nN', 6)}", verdict(abs(s["initial"] - 75e-9) < 1e-13),
                 "agrees within 1e-4 nN", key="sls_75nN", grid=g),
           Check("fig3", "b", "SLS: the stress does not relax to zero; 37.5 nN remain, stored in k_inf",
                 f"{_fmt(s['final'] * 1e9, 'nN', 6)} at {end}", verdict(abs(s["final"] - 37.5e-9) < 1e-12),
                 "agrees within 1e-3 nN", key="sls_37_5nN", grid=g),
           Check("fig3", "b inset", "SLS: one relaxation time (it does not reproduce multiple relaxation times)",
                 f"{len(s['inflections'])} inflection point(s)", verdict(len(s["inflections"]) == 1),
                 "agrees when there is one", key="sls_one_inflection", grid=g + " on log time")]
    for m, p in (("wiechert", "d"), ("nafion", "f")):
        inf = d[m]["inflections"]
        out.append(Check("fig3", f"{p} inset", f"{m.title()}: two relaxation times, two inflection points in the "
                         "force-log time curve", f"{len(inf)} inflection points, at "
                         + ", ".join(_fmt(t * 1e6, "µs") for t, _ in inf) + "; relaxation times "
                         + ", ".join(_fmt(t * 1e6, "µs") for t in d[m]["times"]), verdict(len(inf) == 2),
                         "agrees when there are two", key=f"{m}_two_inflections", grid=g + " on log time"))
    n = d["nafion"]
    k1 = n["parameters"]["k1"]
    ratio = d["nafion_ratio"]
    spread = float(np.max(np.abs(ratio / k1 - 1))) if ratio.size else float("nan")
    out.append(Check("fig3", "f", "Nafion: the rate at which the force drops is proportional to the rate of motion "
                     "of dashpot c1", f"dF/dt ÷ dx_A/dt = k1 to {spread:.1e} (k1 = {k1:g} N/m) over the run",
                     verdict(spread < 1e-3), "agrees when the ratio is constant to 1e-3 (x_A: the node of c1)",
                     key="nafion_rate_follows_c1", kind="consistency", grid=g))
    k2 = d["k2_force"]
    t = n["ts"]["t"]
    after = t >= t_step
    i = int(np.argmax(np.abs(k2)))
    rises = t[i] > t_step * (1 + 1e-6) and abs(k2[-1]) < 0.5 * abs(k2[i]) and abs(k2[after][0]) < 0.5 * abs(k2[i])
    out.append(Check("fig3", "f", "Nafion: the Linear Maxwell arm initially experiences an increase in force, after "
                     "which the force starts to drop", f"force in k2: {_fmt(abs(k2[after][0]) * 1e9, 'nN')} at the "
                     f"step, {_fmt(abs(k2[i]) * 1e9, 'nN')} at {_fmt((t[i] - t_step) * 1e6, 'µs')} after it, "
                     f"{_fmt(abs(k2[-1]) * 1e9, 'nN')} at {end}", verdict(bool(rises)),
                     "agrees when its peak comes after the step and it then falls below half",
                     key="nafion_arm_rises_then_falls", grid=g))
    ke = n["parameters"]["k_e"]
    out.append(Check("fig3", "f", "Nafion: the force does not fall to zero but to the force stored in the "
                     "equilibrium spring k_e", f"{_fmt(n['final'] * 1e9, 'nN', 5)} at the end; k_e × "
                     f"{_fmt(abs(size) * 1e9, 'nm')} = {_fmt(ke * abs(size) * 1e9, 'nN', 5)}",
                     verdict(abs(n["final"] / (ke * abs(size)) - 1) < 0.01),
                     "agrees within 1% (still relaxing slowly at the end)", key="nafion_keeps_ke_force", grid=g))
    return out


@statements("figS2")
def figS2(d):
    g = "creep under -35 nN"
    return [Check("figS2", "S2", "SLS creep: an immediate response of the surface (the elastic part) right when "
                  "the force is applied, before noticeable creep", f"{_fmt(d['sls_instant'] * 1e9, 'nm', 4)} at once "
                  f"(F/(k_e + k) = {_fmt(d['expected_instant'] * 1e9, 'nm', 4)}), then "
                  f"{_fmt(d['sls_final'] * 1e9, 'nm', 4)} (F/k_e = {_fmt(d['expected_final'] * 1e9, 'nm', 4)})",
                  verdict(abs(d["sls_instant"] / d["expected_instant"] - 1) < 1e-6), "agrees within 1e-6",
                  key="sls_immediate_creep_response", grid=g),
            Check("figS2", "S2", "Kelvin-Voigt creep shows no immediate elastic response",
                  f"{_fmt(d['kv_instant'] * 1e9, 'nm')} at the instant of the load", verdict(abs(d["kv_instant"]) < 1e-15),
                  "agrees when 0", key="kv_no_immediate_response", grid=g)]


@statements("figS3")
def figS3(d):
    w, s = d["wiechert"], d["sls"]
    spans = [_tip_span(x["period"]) for x in (w, s)]
    span = max(spans)
    two = all(x["minima"]["separation"] > MINIMA_APART and x["E"] > 0 for x in (w, s))
    seen = all(x["minima"]["separation"] / span >= VISIBLE for x in (w, s))
    rel = max(w["jump"] / w["max_force"], s["jump"] / s["max_force"])
    return [Check("figS3", "S3", "the Wiechert force-distance curve looks like the SLS one: two minima and a "
                  "dissipation loop", f"minima {_fmt(w['minima']['separation'] * 1e9, 'nm')} (Wiechert) and "
                  f"{_fmt(s['minima']['separation'] * 1e9, 'nm')} (SLS) apart, in curves {_fmt(span * 1e9, 'nm')} "
                  f"wide; loops {_fmt(w['E'] / EV, 'eV')} and {_fmt(s['E'] / EV, 'eV')}", verdict(two and seen, two),
                  f"agrees when both have two minima apart by {VISIBLE:.0%} of the drawn width or more and dissipate; "
                  "partly when the minima are apart but by less", key="wiechert_like_sls",
                  reason="" if seen or not two else "the minima lie less than 0.1 nm apart, invisible at the "
                  "figure's scale: only the zoom of the inset shows them", measure="loop area = E_ts",
                  grid="one tapping run of each"),
            Check("figS3", "S3", "both curves are smooth, with no discontinuity artifacts as for Kelvin-Voigt",
                  f"largest force jump at a contact or release: {rel:.1e} of the peak force", verdict(rel < 1e-6),
                  "agrees below 1e-6 of the peak", key="wiechert_sls_no_jump", grid="one tapping run of each")]


# ============================================================================ Fig. 4, 5
@statements("fig4")
def fig4(d):
    out = []
    for k, p in (("garcia", "a"), ("gotsmann", "b")):
        S = d[k]["S"]
        parts = [S["cons"][0] < 0.05, S["diss"][1] < 0.05, S["total"][0] > 0.1 and S["total"][1] > 0.1]
        name = "DMT-García" if k == "garcia" else "DMT-Gotsmann"
        out.append(Check("fig4", f"{p} inset", f"{name}: the conservative part is symmetric, the dissipative part "
                         "antisymmetric and the total force lacks symmetry (about the turning point)",
                         f"asymmetry of the conservative part {S['cons'][0]:.3f}; symmetry of the dissipative part "
                         f"{S['diss'][1]:.3f}; total: {S['total'][0]:.2f} and {S['total'][1]:.2f}",
                         verdict(all(parts), sum(parts) == 2),
                         "agrees when the first two are below 0.05 and both of the total above 0.1 (RMS measures "
                         "over the interaction; 0 is perfect); partly when two of the three hold", key=f"{k}_symmetry",
                         grid="one tapping run"))
    sep = [abs(d[k]["minima"]["separation"]) for k in ("garcia", "gotsmann")]
    out.append(Check("fig4", "a, b", "the static models always find the sample at the same fixed point: the "
                     "force-distance curves have one minimum", f"contact and release heights differ by "
                     f"{_fmt(sep[0] * 1e9, 'nm', 2)} (García) and {_fmt(sep[1] * 1e9, 'nm', 2)} (Gotsmann)",
                     verdict(max(sep) < 1e-12), "agrees when they coincide (to 1e-3 nm)", key="static_one_minimum",
                     kind="consistency", grid="one tapping run of each"))
    g, s = d["garcia"]["diss_out_of_contact"], d["gotsmann"]["diss_out_of_contact"]
    out.append(Check("fig4", "b", "DMT-Gotsmann dissipates also in the attractive, non-contact part of the "
                     "interaction; DMT-García only in contact", f"share of the dissipated energy out of contact: "
                     f"{g:.3f} (García), {s:.3f} (Gotsmann)", verdict(g < 1e-6 and s > 0.01),
                     "agrees when García's share is 0 and Gotsmann's above 1%", key="gotsmann_noncontact_dissipation",
                     measure="E_ts (the work of the dissipative part of F_ts)", grid="one tapping run of each"))
    return out


@statements("fig5")
def fig5(d):
    m = d["minima"]
    span = _tip_span(d["period"])
    apart, seen = m["separation"] > MINIMA_APART, m["separation"] / span >= VISIBLE if span > 0 else False
    return [Check("fig5", "b", "SNLS: a nonlinear contact region and two force minima, as in the spring-dashpot "
                  "models", f"contact at {_fmt(m['contact_tip'] * 1e9, 'nm')}, release at "
                  f"{_fmt(m['release_tip'] * 1e9, 'nm')} (of a {_fmt(span * 1e9, 'nm')} wide curve)",
                  verdict(apart and seen, apart), f"agrees when the minima lie apart by {VISIBLE:.0%} of the drawn "
                  "width or more; partly when apart but by less", key="snls_two_minima", grid="one tapping run")]


# ============================================================================ Figs. 6-10
@statements("fig6")
def fig6(d):
    from .panels import Fig6
    return [monotone(d[m]["grid"], f"{name}: regardless of the setpoint, dissipation grows monotonically over the "
                     "entire range of frequencies studied (10-200 kHz)", "fig6", f"{p} inset", f"{m}_grows_with_frequency")
            for p, m, name in Fig6.MODELS]


@statements("fig7")
def fig7(d):
    gf, g = d["freq"], d["sp"]
    out = [monotone(gf, "dissipation decreases when the frequency increases, for every setpoint (range studied "
                    "10-200 kHz)", "fig7", "a inset", "nafion7_falls_with_frequency", increasing=False)]
    order = np.all(np.diff(g["E"], axis=0) < 0, axis=0)
    out.append(Check("fig7", "b", "no overlap of the dissipation vs setpoint curves: dissipation is higher at lower "
                     "frequency at every setpoint", f"{int(order.sum())} of {order.size} setpoints ordered by frequency",
                     verdict(bool(order.all()), order.mean() >= 0.8), "agrees when every setpoint is ordered; partly "
                     "when 80% are", key="nafion7_no_overlap", measure="E_ts", grid=grid_text(g)))
    p = [x for x in d["peaks"] if x is not None]
    whole = bool(p) and len(p) == len(d["peaks"])
    steps = np.diff(g["setpoint"])
    half = 0.5 * float(np.min(steps[(g["setpoint"][1:] >= 0.4) & (g["setpoint"][:-1] <= 0.5)])) if steps.size else 0.0
    inside = whole and all(0.4 <= x <= 0.5 for x in p)
    near = whole and all(0.4 - half <= x <= 0.5 + half for x in p)
    out_of = [f"{f / kHz:g} kHz: {x:.3f}" for f, x in zip(g["f0"], d["peaks"]) if x is not None and not 0.4 <= x <= 0.5]
    out.append(Check("fig7", "b inset", "the maxima of the dissipation vs setpoint curves lie within 0.4 to 0.5 of "
                     "A1/A01", "maximum (zero of the slope) at " + an.maxima_text(g), verdict(inside, near),
                     f"agrees when every maximum lies in [0.4, 0.5]; partly when every one lies within half a setpoint "
                     f"step ({half:g}) of it", key="nafion7_peak_range",
                     reason=(f"outside [0.4, 0.5]: {', '.join(out_of)}" + (f", within {half:g} of it" if near else ""))
                     if out_of else "", measure="E_ts", grid=grid_text(g)))
    out.append(left_shift(g, "fig7", "b inset", "the maxima shift slightly to the left as the frequency increases",
                          "nafion7_peak_shifts_left"))
    return out


@statements("fig8")
def fig8(d):
    gf, g = d["freq"], d["sp"]
    out = [inner_maximum(gf, "for every setpoint, dissipation increases with frequency until a maximum, then "
                         "decreases", "fig8", "a inset", "nafion8_peak_in_frequency")]
    mx = [f for f, _, _ in frequency_maxima(gf) if f is not None]
    near = [50e3 <= f <= 100e3 for f in mx]
    out.append(Check("fig8", "b", "the maximum lies near 75 kHz (from 25 to 75 kHz dissipation increases, from 75 to "
                     "175 kHz it decreases)", "frequency of the largest E_ts per setpoint: " + ", ".join(
                         f"{sp:g}: {_fmt(f / kHz, 'kHz')}" for sp, f in zip(gf["setpoint"], mx)),
                     verdict(bool(near) and all(near), bool(near) and np.mean(near) >= 0.5),
                     "agrees when every maximum lies within 50-100 kHz (the inset grid's neighbours of 75 kHz); "
                     "partly when half of them or more do", key="nafion8_peak_near_75kHz",
                     reason=", ".join(f"setpoint {sp:g} peaks at {f / kHz:g} kHz" for sp, f, n in zip(gf["setpoint"], mx, near)
                                      if not n), measure="E_ts",
                     grid=grid_text(gf, "the a inset's chains (not panel b's four frequencies)")))
    f = list(g["f0"])
    if 25e3 in f and 75e3 in f and 175e3 in f:
        i25, i75, i175 = f.index(25e3), f.index(75e3), f.index(175e3)
        up = g["E"][i75] > g["E"][i25]
        down = g["E"][i175] < g["E"][i75]
        sp = g["setpoint"]
        exc_up = [s for s, u in zip(sp, up) if not u]
        exc_down = [s for s, u in zip(sp, down) if not u]
        high = all(s > 0.5 for s in exc_up)
        out.append(Check("fig8", "b", "from 25 to 75 kHz dissipation increases almost for all setpoints (except high "
                         "setpoints)", f"increases at {int(up.sum())} of {up.size} setpoints"
                         + (f"; not at {', '.join(f'{s:g}' for s in exc_up)}" if exc_up else ""),
                         verdict(up.mean() >= 0.7 and high, high),
                         "agrees when it increases at 70% of the setpoints or more and the exceptions are above 0.5; "
                         "partly when the exceptions are all above 0.5 but more than 30%", key="nafion8_up_25_75",
                         reason=f"the exceptions are the high setpoints, but {len(exc_up)} of {up.size}"
                         if high and up.mean() < 0.7 else "", measure="E_ts", grid=grid_text(g)))
        low = [s for s in sp if s < 0.15]
        reproduced = bool(low) and all(s in exc_down for s in low)
        mostly = down.mean() >= 0.7 and all(s < 0.15 for s in exc_down)
        out.append(Check("fig8", "b", "from 75 to 175 kHz it decreases almost for all setpoints (except setpoints "
                         "below 0.15)", f"decreases at {int(down.sum())} of {down.size} setpoints"
                         + (f"; not at {', '.join(f'{s:g}' for s in exc_down)}" if exc_down else ""),
                         verdict(mostly and reproduced, mostly),
                         "agrees when it decreases at 70% of the setpoints or more and not below 0.15 (the exception); "
                         "partly when it decreases but the exception is not reproduced", key="nafion8_down_75_175",
                         reason="" if reproduced or not mostly else
                         f"it decreases at the setpoints below 0.15 too ({', '.join(f'{s:g}' for s in low)}): the "
                         "paper's exception is not reproduced" if low else "the grid has no setpoint below 0.15",
                         measure="E_ts", grid=grid_text(g)))
    out.append(left_shift(g, "fig8", "b inset", "the maximum of the dissipation vs setpoint curve shifts to the left "
                          "as the frequency increases", "nafion8_peak_shifts_left"))
    return out


@statements("fig9")
def fig9(d):
    out = []
    rel, higher = [], []
    for a, b in (("w_sp", "s_sp"), ("w_f", "s_f")):
        W, S = d[a]["E"], d[b]["E"]
        m = np.isfinite(W) & np.isfinite(S)
        rel.append(np.abs(W[m] - S[m]) / np.abs(S[m]))
        higher.append(W[m] > S[m])
    rel = np.concatenate(rel)
    higher = np.concatenate(higher)
    both = f"{grid_text(d['w_sp'])}, and {grid_text(d['w_f'])}"
    out.append(Check("fig9", "a-d", "Wiechert and SLS show very similar trends and a close quantitative agreement",
                     f"relative difference of E_ts over the {rel.size} common points: median {np.median(rel):.3f}, "
                     f"largest {rel.max():.3f}", verdict(float(rel.max()) < 0.15, float(np.median(rel)) < 0.15),
                     "agrees when below 15% everywhere; partly when the median is", key="wiechert_close_to_sls",
                     measure="E_ts", grid=both))
    out.append(Check("fig9", "b, d", "the dissipation is slightly higher for the Wiechert model (the modest relaxation "
                     "through c2)", f"Wiechert higher at {int(higher.sum())} of {higher.size} points",
                     verdict(bool(higher.mean() >= 0.9), bool(higher.mean() >= 0.5)),
                     "agrees when higher at 90% of the points or more; partly when at half", key="wiechert_slightly_higher",
                     measure="E_ts", grid=both))
    for key, p, name in (("w_f", "b", "Wiechert"), ("s_f", "d", "SLS")):
        out.append(inner_maximum(d[key], f"{name}: the dissipation is low at both extremes of frequency (a maximum "
                                 "inside 10-200 kHz; the Fig. 10 text: as the SLS)", "fig9", p,
                                 f"{'wiechert' if key == 'w_f' else 'sls'}_low_at_extremes"))
    for key, p, name in (("w_sp", "a inset", "Wiechert"), ("s_sp", "c inset", "SLS")):
        out.append(left_shift(d[key], "fig9", p, f"{name}: the slope crosses zero at a maximum of the dissipation "
                              "against setpoint, which moves to the left as the frequency increases",
                              f"{'wiechert' if key == 'w_sp' else 'sls'}_peak_shifts_left"))
    return out


@statements("fig10")
def fig10(d):
    fd = sorted(d["fd"], key=lambda r: r["f0"])
    loops = [an.loop_energy(r["period"]) for r in fd]
    tips = [float(np.min(r["period"]["tip"])) for r in fd]
    rel = [an.fd_minima(r["period"])["release_tip"] for r in fd]
    fds = runs_text(fd)
    out = [Check("fig10", "a", "at low frequencies the dissipation loop is larger", "loop area per frequency: " +
                 ", ".join(f"{r['f0'] / kHz:g} kHz: {_fmt(e / EV, 'eV')}" for r, e in zip(fd, loops)),
                 verdict(all(b < a for a, b in zip(loops, loops[1:]))), "agrees when it falls from one frequency to "
                 "the next", key="snls_loop_larger_at_low_f", measure="loop area = E_ts", grid=fds),
           Check("fig10", "a", "at low frequencies the tip reaches lower positions (a greater indentation)",
                 "lowest tip position: " + ", ".join(f"{r['f0'] / kHz:g} kHz: {_fmt(z * 1e9, 'nm')}" for r, z in zip(fd, tips)),
                 verdict(all(b > a for a, b in zip(tips, tips[1:]))), "agrees when it rises from one frequency to the next",
                 key="snls_deeper_at_low_f", grid=fds),
           Check("fig10", "a", "the minimum where the tip leaves the sample (the left-most one) is also lower",
                 "release height: " + ", ".join(f"{r['f0'] / kHz:g} kHz: {_fmt(z * 1e9, 'nm')}" for r, z in zip(fd, rel)),
                 verdict(all(b > a for a, b in zip(rel, rel[1:]))), "agrees when it rises from one frequency to the next",
                 key="snls_release_lower_at_low_f", grid=fds)]
    out.append(inner_maximum(d["freq"], "the two extremes of frequency show low dissipation (as the SLS; amorphous "
                             "polymers are highly elastic at both extremes)", "fig10", "a inset", "snls_low_at_extremes"))
    out.append(left_shift(d["sp"], "fig10", "b inset", "the maxima (vs setpoint) shift to the left for larger "
                          "frequencies", "snls_peak_shifts_left"))
    out.append(similar_to_sls(d["sp"], d["sls"]))
    resp = sorted(d["resp"], key=lambda r: r["f0"])
    travel = [float(np.ptp(r["period"]["x_n1"])) for r in resp]
    rg = runs_text(resp)
    out.append(Check("fig10", "c", "at 25 kHz the dashpot responds significantly, at 175 kHz much less",
                     "dashpot travel over a period: " + ", ".join(f"{r['f0'] / kHz:g} kHz: {_fmt(x * 1e9, 'nm')}"
                                                                  for r, x in zip(resp, travel)),
                     verdict(travel[0] > 2 * travel[-1], travel[0] > travel[-1]),
                     "agrees when the lowest frequency's is more than twice the highest's; partly when only larger",
                     key="snls_dashpot_moves_more_at_low_f", grid=rg))
    E = {k: [r["summary"][k] for r in resp] for k in ("dissipated_energy", "dashpot_dissipation", "vdw_work")}
    ts_ok, dash_ok = E["dissipated_energy"][0] > E["dissipated_energy"][-1], E["dashpot_dissipation"][0] > E["dashpot_dissipation"][-1]

    def show(k):
        return ", ".join(f"{r['f0'] / kHz:g} kHz: {_fmt(e / EV, 'eV')}" for r, e in zip(resp, E[k]))
    out.append(Check("fig10", "c", "so the surface relaxes more, and dissipates more, at 25 kHz",
                     f"E_ts {show('dissipated_energy')}; E_dash {show('dashpot_dissipation')} "
                     f"(W_vdw {show('vdw_work')}: E_ts = E_dash + W_vdw)", verdict(ts_ok and dash_ok, ts_ok or dash_ok),
                     "agrees when both E_ts and E_dash are larger at the lowest frequency; partly when one is",
                     key="snls_more_dissipation_at_low_f", measure="E_ts and E_dash", grid=rg))
    return out


def similar_to_sls(g, s):
    """Fig. 10b 'similar to the SLS': at every common frequency both dissipation-setpoint curves have their
    maximum inside the setpoint range, both maxima move left with frequency, and they lie close (within
    0.1 of A1/A01)."""
    common = [f for f in g["f0"] if f in list(s["f0"])]
    pg = {f: p for f, p in zip(g["f0"], an.setpoint_maxima(g))}
    ps = {f: p for f, p in zip(s["f0"], an.setpoint_maxima(s))}
    both = [f for f in common if pg[f] is not None and ps[f] is not None]
    close = [f for f in both if abs(pg[f] - ps[f]) <= 0.1]
    same_shape = bool(common) and len(both) == len(common)
    measured = "maximum against setpoint, SNLS / SLS: " + ", ".join(
        f"{f / kHz:g} kHz: {_fmt(pg[f], '', 3)} / {_fmt(ps[f], '', 3)}" for f in common)
    moves = an.maxima_shift_left(g) and an.maxima_shift_left(s)
    return Check("fig10", "b", "the dissipation against setpoint is similar to the SLS (Fig. 9c): a maximum that "
                 "moves to the left with frequency", measured,
                 verdict(same_shape and moves and len(close) == len(both), same_shape),
                 "agrees when at every common frequency both curves peak inside the setpoint range, within 0.1 of each "
                 "other, and both maxima move left; partly when both peak inside but farther apart or not both moving",
                 key="snls_similar_to_sls", reason="" if len(close) == len(both) else
                 "maxima more than 0.1 apart at " + ", ".join(f"{f / kHz:g} kHz" for f in both if f not in close),
                 measure="E_ts", grid=grid_text(g, "SNLS and SLS chains"))
