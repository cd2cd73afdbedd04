"""Force-distance curves in tapping: one minimum for the static-sample laws, two for SLS-type
samples (the paper, Figs. 1c, 3, 4 and 5).

The paper: the two minima of an SLS/Wiechert FD curve "arise from the fact that the tip encounters
and leaves the sample at different heights (the surface remains depressed when the tip leaves the
sample)", whereas the DMT-García / DMT-Gotsmann FD curves "only show one minimum at the fixed
point where the tapping probe always finds the sample".
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import find_peaks

from tapping_helpers import F_ADHESION, run_cached, tapping_experiment, tip_velocity, report

SPP = 20000          # samples per period: the tip moves ~1e-11 m per sample near the surface
DZ = 2e-11           # height resolution used below (m)


def attractive_wells(z, F, v):
    """Local minima of F_ts(z_tip) on the approach branch (z'_tip < 0) and on the retract branch
    (z'_tip > 0), each branch ordered by height.  Noise is ignored: a minimum needs a prominence of
    at least 1e-3 of the F_ts range.  Only *attractive wells* count: minima at least half as deep as
    the contact adhesion H R / (6 a0^2) (this drops e.g. a tiny dip of the far-field attraction or a
    kink in the repulsive part near the lower turning point).  Returns [(branch, z, F), ...]."""
    rng = F.max() - F.min()
    wells = []
    for branch, sel in (("approach", v < 0), ("retract", v > 0)):
        order = np.argsort(z[sel])
        zz, FF = z[sel][order], F[sel][order]
        peaks, _ = find_peaks(np.concatenate([[-np.inf], -FF, [-np.inf]]), prominence=1e-3 * rng)
        for p in peaks - 1:
            if FF[p] <= -0.5 * F_ADHESION:
                wells.append((branch, float(zz[p]), float(FF[p])))
    return wells


def fd_minima(z, F, v):
    """The minima of the FD curve in the paper's sense: the attractive wells, where a well seen on
    the approach branch and one seen on the retract branch are *one* minimum when the tip stays
    inside the well between them, i.e. when F_ts on the retract branch stays below -H R/(12 a0^2)
    over the whole height interval between the two.

    Static law: the sample surface is fixed at z = 0; the approach well is at z_tip = 0, where the
    tip finds the sample, and a dissipative term can only pull the retract well slightly into the
    sample (García: a few 0.1 nm, the tip still in contact and adhering in between) -> one minimum.
    SLS type: the tip leaves the depressed surface *below* the height at which it met it; between
    the leaving height and the meeting height the retract branch is out of contact and F_ts climbs
    back towards 0 (the gap opens) -> two separate minima, the retract one lower.

    Returns a list of groups (each a list of wells), ordered by height."""
    wells = sorted(attractive_wells(z, F, v), key=lambda w: w[1])
    zr, Fr = z[v > 0], F[v > 0]
    groups = []
    for w in wells:
        if groups:
            lo, hi = groups[-1][-1][1], w[1]
            between = (zr >= lo) & (zr <= hi)
            if not between.any() or Fr[between].max() < -0.5 * F_ADHESION:
                groups[-1].append(w)
                continue
        groups.append([w])
    return groups


def last_period(model):
    r = run_cached(model, tapping_experiment(samples_per_period=SPP, steady={"window": 4}))
    ts = r.timeseries
    n = SPP + 1
    z, F, v = ts["tip"][-n:], ts["force"][-n:], tip_velocity(ts)[-n:]
    con = ts["contact"][-n:] > 0.5
    return r, z, F, v, con


def contact_heights(z, con):
    """Tip heights where the tip meets (first contact sample) and leaves (last contact sample) the sample."""
    meet = z[1:][~con[:-1] & con[1:]]
    leave = z[:-1][con[:-1] & ~con[1:]]
    return meet, leave


@pytest.mark.parametrize("model", ["dmt_garcia", "dmt_gotsmann"])
def test_static_law_fd_curve_has_one_minimum(model):
    r, z, F, v, con = last_period(model)
    groups = fd_minima(z, F, v)
    report(f"FD minima {model}: {[[(b, f'{zz:.3g}', f'{ff:.3g}') for b, zz, ff in g] for g in groups]}")
    assert len(groups) == 1, groups
    branches = {w[0] for w in groups[0]}
    assert branches == {"approach", "retract"}, groups
    # the approach well is at the fixed point where the tip always finds the sample, z_tip = 0
    z_app = [w[1] for w in groups[0] if w[0] == "approach"]
    assert len(z_app) == 1 and abs(z_app[0]) < DZ, z_app
    meet, leave = contact_heights(z, con)
    assert len(meet) == 1 and len(leave) == 1
    assert abs(meet[0]) < DZ and abs(leave[0]) < DZ         # meets and leaves at z_tip = 0


@pytest.mark.parametrize("model", ["sls", "wiechert"])
def test_sls_type_fd_curve_has_two_minima(model):
    r, z, F, v, con = last_period(model)
    groups = fd_minima(z, F, v)
    report(f"FD minima {model}: {[[(b, f'{zz:.3g}', f'{ff:.3g}') for b, zz, ff in g] for g in groups]}")
    assert len(groups) == 2, groups
    (low,), (high,) = groups
    assert low[0] == "retract" and high[0] == "approach", groups
    meet, leave = contact_heights(z, con)
    assert len(meet) == 1 and len(leave) == 1
    # the minima are where the tip meets and where it leaves the sample ...
    assert abs(high[1] - meet[0]) < DZ, (high, meet)
    assert abs(low[1] - leave[0]) < DZ, (low, leave)
    # ... and it leaves the depressed surface lower than where it met it
    assert leave[0] < meet[0] - 5 * DZ
    assert leave[0] < 0
