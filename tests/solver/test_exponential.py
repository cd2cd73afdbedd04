"""ExpDOP853 (springnet/solver/expdop853.py): DOP853 with a linear network's linear states propagated exactly.

Checked: the exact blocks are the kernel's own equations (against the compiled right-hand side at random
states), a defective matrix is refused, the automatic choice for intermediate stiffness (rate x T between
1e3 and 3e6) against Radau IIA at a 100x tighter tolerance, a prescribed tip, agreement with DOP853 on a
non-stiff scene, and the refusals (nonlinear networks, static laws, the scipy backend)."""
import numpy as np
import pytest

import springnet
from springnet.errors import SpringnetError
from springnet.solver import expdop853 as exponential
from springnet.solver import generic
from springnet.solver.compiled import CompiledStepper
from springnet.solver.kernel_api import LAY, entry_points

T75 = 1 / 75e3


def wiechert(tau):
    """k_e 5 N/m; a fast arm k 10 N/m of time tau; a slow arm k 5 N/m, 20 us (tests/hard's tau scan)."""
    return springnet.from_dict({"name": f"wiechert_tau_{tau:g}", "elements": [
        {"type": "spring", "between": ["surface", "ground"], "k": 5.0},
        {"type": "spring", "between": ["surface", "n1"], "k": 10.0},
        {"type": "dashpot", "between": ["n1", "ground"], "c": 10.0 * tau},
        {"type": "spring", "between": ["surface", "n2"], "k": 5.0},
        {"type": "dashpot", "between": ["n2", "ground"], "c": 1e-4}]})


def rel(a, b):
    return abs(a - b) / abs(b)


def tip_run(model, prescribed=None, **solver):
    from springnet.experiments.base import parse_block
    from springnet.experiments.tapping import STEADY_FIELDS, TipRun, parse_cantilever, parse_tip
    return TipRun(model, parse_cantilever({}), parse_tip({}), {"backend": "compiled", "rtol": 1e-9, **solver},
                  parse_block({}, STEADY_FIELDS, allow_type=False), prescribed=prescribed)


@pytest.mark.parametrize("prescribed", [None, {"amplitude": 100e-9, "frequency": 75e3, "cycles": 1}],
                         ids=["cantilever", "prescribed"])
def test_exact_blocks_are_the_kernels_equations(prescribed):
    """x' = M x + u0 + uc cos(w t) + us sin(w t) of each phase's block equals the compiled right-hand side (the
    generic sample's, which ExpDOP853 integrates: solver.generic), the phase sizes the run's layout L's."""
    run = tip_run(wiechert(1e-9), prescribed, method="ExpDOP853")
    machine = run._machine(60e-9)
    st = CompiledStepper(machine, method="ExpDOP853", atol=1e-12)
    assert list(st.L[:6]) == entry_points("generic", generic.SAMPLE)       # the run integrates these functions
    forms = exponential._linear_forms(st.P)
    rng = np.random.default_rng(7)
    w = st.P[0]
    for ph, (lo, m, subs) in enumerate(forms):
        n = int(st.L[LAY.HEADER + LAY.PER_PHASE * ph])
        for t in (0.0, 0.3 * T75, 2.71 * T75):
            Y = np.zeros(st.maxsize)
            Y[:n] = 1e-7 * rng.standard_normal(n)
            Y[machine.n:2 * machine.n] *= 1e6            # velocities ~ 0.1 m/s
            out = np.zeros(st.maxsize)
            generic.rhs_ph(ph, t, Y, st.P, st.ZG[ph], out)
            obs = np.zeros(8)
            generic.obs_ph(ph, t, Y, st.P, st.ZG[ph], obs)
            for idx, M, u0, uc, us, b in subs:
                x = Y[lo + idx]
                want = M @ x + u0 + uc * np.cos(w * t) + us * np.sin(w * t)
                if b is not None:                        # the modes: F_ts enters along b (Lawson)
                    want = want + b * obs[0]
                np.testing.assert_allclose(out[lo + idx], want, rtol=1e-11, atol=1e-11 * np.max(np.abs(want)))
    # the exactly propagated states are outside the error norm, the Lawson modes are not
    for ph, idx in enumerate(exponential.exact_components(st.P, machine.n)):
        assert np.all(np.isinf(st.ATOL[ph, idx]))
        assert np.all(np.isfinite(np.delete(st.ATOL[ph], idx)))


def test_defective_matrix_is_refused():
    """A Jordan block has no eigenvector basis: no exact block (the caller runs Radau IIA instead)."""
    M = np.array([[-1e5, 1e5], [0.0, -1e5]])
    with pytest.raises(exponential.Unavailable, match="eigenvectors|propagator"):
        exponential._modal(M, np.zeros(2), np.zeros(2), np.zeros(2), 2 * np.pi / T75, T75)


@pytest.mark.parametrize("tau", [1e-9, 1e-10])
def test_intermediate_stiffness_against_radau_100x_tighter(tau):
    """tau = 1e-9, 1e-10 s (rate x T 1e4, 1e5): the automatic choice is ExpDOP853, and its steady orbit agrees
    with Radau IIA (every mode integrated) at a 100x tighter tolerance: E_ts within 1e-5 (the goal), A_1,
    E_dash and W_vdw too, the same two events (contact, release) in every period."""
    m = wiechert(tau)
    s = m.tapping(z_c="75 nm").summary
    r = m.tapping(z_c="75 nm", solver={"method": "Radau", "rtol": 1e-11}, steady={"tol": 1e-9}).summary
    assert s["solver"]["method"].startswith("ExpDOP853") and "Radau" in r["solver"]["method"]
    assert 1e3 < s["solver"]["stiffness_rate_x_period"] < 3e6
    assert s["steady_state"] and r["steady_state"]
    assert rel(s["dissipated_energy"], r["dissipated_energy"]) < 1e-5
    assert rel(s["amplitude"], r["amplitude"]) < 1e-7
    for k in ("dashpot_dissipation", "vdw_work"):
        assert rel(s[k], r[k]) < 1e-5, k
    # one contact and one release in every period, from the first (2.0 exactly: 104 events in 52 periods at
    # tau = 1e-9 s, 140 in 70 at 1e-10 s; Radau 106 in 53, 142 in 71)
    assert s["events"] == 2 * s["periods"] and r["events"] == 2 * r["periods"], (s["events"], s["periods"])
    assert abs(s["energy_balance_residual"]) < 1e-6 * s["dissipated_energy"]


def test_prescribed_tip_over_a_stiff_arm():
    """A prescribed tip over the tau = 1e-9 s arm: ExpDOP853 (contact: the network alone, forced by the known
    tip motion) against Radau IIA at rtol 1e-11."""
    m = wiechert(1e-9)
    kw = dict(z_c="60 nm", amplitude="100 nm", frequency="75 kHz", cycles=3)
    a = m.prescribed(**kw, solver={"backend": "compiled"}).summary
    b = m.prescribed(**kw, solver={"backend": "compiled", "method": "Radau", "rtol": 1e-11}).summary
    assert "Radau" in b["solver"]["method"] and len(a["taps"]) == len(b["taps"]) == 3
    assert a["solver"]["method"].startswith("ExpDOP853")
    for k in ("max_force", "dissipated_energy", "dashpot_dissipation"):
        assert rel(a[k], b[k]) < 1e-6, (k, a[k], b[k])


@pytest.mark.parametrize("name", ["sls", "dmt_garcia", "dmt_gotsmann"])
def test_agrees_with_dop853_on_non_stiff_scenes(name):
    """A linear network and the static laws (their cantilever modes in Lawson form, the contact force through
    DOP853): the same steady orbit as DOP853 at a 100x tighter tolerance."""
    m = springnet.load(name)
    a = m.tapping(z_c="80 nm", solver={"rtol": 1e-11}, steady={"tol": 1e-9}).summary
    b = m.tapping(z_c="80 nm", solver={"method": "ExpDOP853"}).summary
    assert a["solver"]["method"].startswith("DOP853") and b["solver"]["method"].startswith("ExpDOP853")
    assert rel(b["amplitude"], a["amplitude"]) < 1e-8
    assert rel(b["dissipated_energy"], a["dissipated_energy"]) < 1e-6
    assert abs(b["energy_balance_residual"]) < 1e-6 * abs(b["dissipated_energy"])


def test_refusals():
    with pytest.raises(SpringnetError, match="linear network"):
        springnet.load("snls").tapping(z_c="80 nm", solver={"method": "ExpDOP853"})
    with pytest.raises(SpringnetError, match="compiled backend"):
        springnet.load("sls").tapping(z_c="80 nm", solver={"method": "ExpDOP853", "backend": "scipy"})
    snls = tip_run(springnet.load("snls"))
    with pytest.raises(exponential.Unavailable):
        exponential.check(snls.model, snls._machine(80e-9))


def test_the_blocks_of_a_scene_are_built_once(monkeypatch):
    """A scene's eigen-decompositions and propagator checks (expm) are made once: the method check before the
    stepper and every later run of the same scene reuse them; each caller gets its own copy (the kernel
    writes its scratch into P), and another parameter value builds its own."""
    calls = []
    real = exponential.blocks
    monkeypatch.setattr(exponential, "blocks", lambda P, period: calls.append(1) or real(P, period))
    exponential._PACKED.clear()
    model = wiechert(1e-9)
    run = tip_run(model)
    s1, _ = run.tapping(8e-8, record_samples=False)
    s2, _ = run.tapping(8e-8, record_samples=False)
    assert s1["solver_stats"]["method"] == "ExpDOP853"
    assert len(calls) == 1
    assert s2["dissipated_energy"] == s1["dissipated_energy"]
    P = np.arange(60.0)
    a = exponential._PACKED.setdefault((P.tobytes(), 1.0), np.zeros(3))
    b = exponential.pack(P, 1.0)
    b[0] = 1.0
    assert a[0] == 0.0 and exponential.pack(P, 1.0)[0] == 0.0
    tip_run(wiechert(2e-9)).tapping(8e-8, record_samples=False)
    assert len(calls) == 2
