"""The compiled Radau IIA path (springnet/solver/radau.py): its coefficients, a toy stiff ODE against scipy's
Radau, agreement with the DOP853 path on non-stiff scenes, and a stiff Wiechert network (one arm with
tau = c/k = 1e-12 s) that the explicit path cannot afford."""
import hashlib
import inspect
import math
import time

import numba  # noqa: F401 - a required dependency (pyproject.toml): missing, this module fails, never skips
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import springnet
from springnet.errors import SpringnetError
from springnet.solver import compiled, kernels, radau
from springnet.solver.kernel_api import LAY, SAMPLE_NAMES, entry_points, njit

OBS = ("amplitude", "phase_deg", "dissipated_energy")


def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


# ----------------------------------------------------------------------------- coefficients
def test_radau_tables_are_consistent():
    A, C, T, TI, P = radau.RA, radau.RC, radau.RT, radau.RTI, radau.RPD
    # collocation (simplifying) conditions C(3): sum_j a_ij c_j^(k-1) = c_i^k / k
    for k in (1, 2, 3):
        assert np.allclose(A @ C ** (k - 1), C ** k / k, rtol=0, atol=1e-15)
    # A^-1 = T diag(mu_real, [[a, -b], [b, a]]) TI, which the Newton iteration uses
    a, b = radau.MU_CR, radau.MU_CI
    L = np.array([[radau.MU_REAL, 0, 0], [0, a, -b], [0, b, a]])
    assert np.allclose(np.linalg.inv(A), T @ L @ TI, rtol=1e-12, atol=1e-12)
    # dense output: the polynomial reaches the last stage at x = 1
    assert np.allclose(P.sum(axis=1), [0, 0, 1], atol=1e-13)


def test_unknown_compiled_method_is_refused():
    with pytest.raises(SpringnetError, match="DOP853 or Radau"):
        compiled.CompiledStepper(None, method="RK45")


# ----------------------------------------------------------------------------- toy problem vs scipy
# A sample of its own (solver.kernel_api: six functions by phase index, handed to the integrator as entry
# points in the layout L): one phase of size 12, van der Pol plus 10 quadratures of functions of (t, y),
# which never ends (its exit function is 1).
NQ_TOY = 10


@njit
def rhs_ph(ph, t, Y, P, ZG, out):
    out[0] = Y[1]
    out[1] = P[0] * (1.0 - Y[0] * Y[0]) * Y[1] - Y[0]
    for k in range(NQ_TOY):
        out[2 + k] = Y[0] ** (k % 3 + 1) * math.cos((k + 1) * t) + 0.1 * k * Y[1]
    return out


@njit
def obs_ph(ph, t, Y, P, ZG, out):
    for i in range(8):
        out[i] = 0.0
    out[0] = Y[0]
    out[6] = Y[1]
    return out


@njit
def pos_ph(ph, t, Y, P, ZG, out):
    return out


@njit
def event_ph(ph, t, Y, P, ZG):
    return 1.0


@njit
def switch_ph(ph, t, Y, P, ZG):
    return ph


@njit
def startband_ph(ph, P, ZG):
    return 0.0


TOY = {"rhs_ph": rhs_ph, "obs_ph": obs_ph, "pos_ph": pos_ph, "event_ph": event_ph, "switch_ph": switch_ph,
       "startband_ph": startband_ph}


def toy_layout():
    """The toy's layout L: its entry points (cached under a tag naming the toy's source, so that an edited toy
    is compiled again), one phase of 12 states, one mode's two states, no nodes, 10 quadratures."""
    tag = "toy" + hashlib.sha256("".join(inspect.getsource(TOY[n].py_func) for n in SAMPLE_NAMES).encode()
                                 ).hexdigest()[:12]
    L = np.zeros(LAY.HEADER + LAY.PER_PHASE, dtype=np.int64)
    L[:6] = entry_points(tag, TOY)
    L[LAY.NPH], L[LAY.MAXSIZE], L[LAY.NMODE2], L[LAY.NNODES], L[LAY.NQ], L[LAY.ZCOL] = 1, 12, 2, 0, NQ_TOY, 1
    L[LAY.HEADER:LAY.HEADER + 4] = (12, 0, 0, 1)      # size, exit kind (gap), not in contact, exit direction
    return L


@pytest.fixture(scope="module")
def toy():
    """(the Radau integrator, the toy's layout)."""
    return kernels.integrator("Radau"), toy_layout()


def toy_run(toy, mu, t_end, rtol, atol, nsamp=50):
    k, L = toy
    P = np.array([mu])
    Y = np.zeros(12)
    Y[0] = 2.0
    stats = np.zeros(8)
    samp_t = np.linspace(0.0, t_end, nsamp)
    so = np.zeros((8, nsamp))
    best = np.full(3, -np.inf)
    bs = np.zeros((3, 16))
    out = k["advance"](L, 0, 0.0, Y, t_end, P, np.zeros((1, 1)), 1e-4, rtol, np.full((1, 12), atol), np.inf,
                       np.zeros(2), np.zeros(2), np.zeros(2), 1.0, samp_t, so, np.zeros((2, nsamp)),
                       np.zeros((0, nsamp)), np.zeros(nsamp, dtype=np.int64), 0, True, best, bs, stats,
                       1e9, 1e-9, 10**9, np.zeros((9, 0)), np.zeros((2, 0)), np.zeros((0, 0)),
                       np.zeros(0, dtype=np.int64), np.array([np.inf, 1.0, -np.inf, 0.0]))
    return out, Y, stats, samp_t, so, best, bs


@pytest.mark.parametrize("mu, t_end, rtol, atol", [(1.0, 10.0, 1e-8, 1e-10), (1000.0, 100.0, 1e-6, 1e-8)])
def test_toy_matches_scipy_radau(toy, mu, t_end, rtol, atol):
    """Same method, same controller: step counts within a few per cent of scipy's, same accuracy
    (against a compiled run at rtol 1e-12, dense output, quadratures and refined maximum included)."""
    (ph, t, h, ns, status), Y, stats, samp_t, so, best, bs = toy_run(toy, mu, t_end, rtol, atol)
    assert status == 0 and t == t_end and ns == samp_t.size
    _, Yref, _, _, soref, _, _ = toy_run(toy, mu, t_end, 1e-12, 1e-14)
    _, _, _, tfine, sofine, _, _ = toy_run(toy, mu, t_end, 1e-12, 1e-14, nsamp=200001)

    def fun(t, y):
        return rhs_ph(0, t, y, np.array([mu]), np.zeros(1), np.empty(12))

    y0 = np.zeros(12)
    y0[0] = 2.0
    sp = solve_ivp(fun, (0, t_end), y0, method="Radau", rtol=rtol, atol=atol, first_step=1e-4)
    steps = stats[1]
    assert abs(steps - (len(sp.t) - 1)) <= 0.03 * steps, (steps, len(sp.t) - 1)
    err = np.max(np.abs(Y - Yref) / (np.abs(Yref) + 1e-6))
    err_sp = np.max(np.abs(sp.y[:, -1] - Yref) / (np.abs(Yref) + 1e-6))
    assert err <= 10 * err_sp + 10 * rtol, (err, err_sp)
    # samples come from the dense output
    assert np.max(np.abs(so - soref)) <= 100 * rtol
    # the running maximum, refined on its step's collocation polynomial
    t0, hh, pph, tc = bs[0, :4]
    k, L = toy
    peak = k["refine"](L, 0, t0, hh, bs[0, 4:].copy(), np.array([mu]), np.zeros((1, 1)), 0, t0, tc)
    true = sofine[0].max()
    assert abs(peak - true) <= 10 * rtol * abs(true) and peak >= best[0] - 1e-12, (peak, true)


# ----------------------------------------------------------------------------- non-stiff scenes
def test_sls_radau_agrees_with_dop853():
    m = springnet.load("sls")
    kw = dict(z_c="80 nm", cantilever={"Q": [30]}, steady={"method": "brute", "tol": 1e-8})
    out = {}
    for method in ("DOP853", "Radau"):
        s = m.tapping(**kw, solver={"backend": "compiled", "rtol": 1e-10, "method": method}).summary
        assert s["steady_state"] and s["solver_stats"]["backend"] == "compiled"
        out[method] = s
    assert "Radau" in out["Radau"]["solver_stats"]["kernel"]
    assert "Radau" not in out["DOP853"]["solver_stats"]["kernel"]
    for k in OBS + ("max_force", "max_indentation"):
        assert rel(out["Radau"][k], out["DOP853"][k]) < 1e-6, (k, out["Radau"][k], out["DOP853"][k])
    assert out["Radau"]["events"] == out["DOP853"]["events"]


def test_static_law_prescribed_radau():
    """A static contact law under a prescribed tip: no Newton unknowns at all (only quadratures)."""
    m = springnet.load("dmt_gotsmann")
    out = {meth: m.prescribed(z_c="80 nm", amplitude="100 nm", frequency="25 kHz",
                              solver={"backend": "compiled", "method": meth, "rtol": 1e-10}).summary
           for meth in ("DOP853", "Radau")}
    for k in ("dissipated_energy", "max_force", "max_indentation"):
        assert rel(out["Radau"][k], out["DOP853"][k]) < 1e-8, k


@pytest.mark.slow
def test_nonlinear_network_radau():
    """A nonlinear network's generated sample (its equations compiled for it) integrated by Radau IIA."""
    m = springnet.load("snls")
    out = {meth: m.tapping(z_c="80 nm", solver={"backend": "compiled", "method": meth, "rtol": 1e-10}).summary
           for meth in ("DOP853", "Radau")}
    assert "generated" in out["Radau"]["solver_stats"]["kernel"]
    for k in OBS + ("max_force",):
        assert rel(out["Radau"][k], out["DOP853"][k]) < 1e-6, k


# ----------------------------------------------------------------------------- stiff network
def wiechert(c_fast):
    return springnet.from_dict({"name": "stiff", "elements": [
        {"type": "spring", "between": ["surface", "ground"], "k": 20},
        {"type": "spring", "between": ["surface", "n1"], "k": 10},
        {"type": "dashpot", "between": ["n1", "ground"], "c": c_fast},
        {"type": "spring", "between": ["surface", "n2"], "k": 5},
        {"type": "dashpot", "between": ["n2", "ground"], "c": 1e-4}]})


def stiff_run(c_fast, method, rtol=1e-9, repeat=1):
    """Tapping with the default (3-mode) cantilever, every mode integrated by ``method``; the fastest
    of ``repeat`` runs (timings are noisy)."""
    m = wiechert(c_fast)
    best = None
    for _ in range(repeat):
        s = m.tapping(z_c="80 nm", steady={"tol": 1e-7},
                      solver={"backend": "compiled", "method": method, "rtol": rtol,
                              "fast_modes": "integrate"}).summary
        if best is None or s["solver_stats"]["run_time_s"] < best["solver_stats"]["run_time_s"]:
            best = s
    return best


def per_period(s):
    return s["solver_stats"]["run_time_s"] / s["periods"]


def test_stiff_wiechert_radau():
    # warm the two compiled modules so that run times exclude loading them
    stiff_run(1e-6, "DOP853")
    stiff_run(1e-6, "Radau")
    dop7 = stiff_run(1e-6, "DOP853", repeat=3)          # tau = 1e-7 s: explicit integration is fine
    rad7 = stiff_run(1e-6, "Radau", repeat=3)
    rad12 = stiff_run(1e-11, "Radau", repeat=3)          # tau = 1e-12 s: needs the implicit method
    rad12t = stiff_run(1e-11, "Radau", rtol=1e-10)
    dop9 = stiff_run(1e-8, "DOP853")                     # tau = 1e-9 s, still affordable explicitly
    rows = [("tau=1e-7  DOP853", dop7), ("tau=1e-7  Radau", rad7), ("tau=1e-12 Radau", rad12),
            ("tau=1e-12 Radau rtol 1e-10", rad12t), ("tau=1e-9  DOP853", dop9)]
    print()
    for label, s in rows:
        st = s["solver_stats"]
        print(f"{label:28s} {per_period(s) * 1e3:7.3f} ms/period  {st['steps'] / s['periods']:7.0f} steps/period "
              f"{st['nfev'] / s['periods']:8.0f} nfev/period  periods {s['periods']}  A {s['amplitude']:.10e} "
              f"phi {s['phase_deg']:.9f}  E_ts {s['dissipated_energy']:.6e}")
    for s in (dop7, rad7, rad12, rad12t):
        assert s["steady_state"]
    # the same observables as a 10x tighter run
    assert rel(rad12["amplitude"], rad12t["amplitude"]) < 1e-6
    assert rel(rad12["phase_deg"], rad12t["phase_deg"]) < 1e-6
    assert rel(rad12["dissipated_energy"], rad12t["dissipated_energy"]) < 1e-5
    # the two methods agree where both apply
    for k in OBS:
        assert rel(rad7[k], dop7[k]) < 1e-6, k
    # cost is measured in benchmarks/stiff.py, not asserted here (timings belong in benchmarks); what is
    # asserted is that the stiff arm does not change the implicit method's work per period much
    assert rad12["solver_stats"]["steps"] / rad12["periods"] < 2.0 * rad7["solver_stats"]["steps"] / rad7["periods"]
    # sanity: as c -> 0 the fast arm tends to a bare dashpot c = 1e-11 (a tiny effect on A and phase)
    print(f"tau=1e-12 Radau vs tau=1e-9 DOP853: dA/A {rel(rad12['amplitude'], dop9['amplitude']):.2e}, "
          f"dphi/phi {rel(rad12['phase_deg'], dop9['phase_deg']):.2e}, E_ts {rad12['dissipated_energy']:.4e} vs "
          f"{dop9['dissipated_energy']:.4e} J")
    assert rel(rad12["amplitude"], dop9["amplitude"]) < 1e-3
