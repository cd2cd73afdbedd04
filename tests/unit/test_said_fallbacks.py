"""What a run chose in place of what it could not do is said (issue 20, "Say what happens"): a warning in
summary.json (and a ``warning:`` line), or one clear error — never a silent default.

The sample of most cases has a square-root spring, f = k sqrt(L |e|): its slope at rest is infinite, so no
state matrix, relaxation time or K* slope exists there."""
import math

import numpy as np
import pytest

import springnet
from springnet.errors import SimulationError, SpringnetError

PARAMS = {"k": "5 N/m", "L": "1 nm", "c": "1e-5 N*s/m"}
SQRT = "k*sqrt(L)*Abs(e)**0.5"
# the square-root spring on a node with a dashpot (a dynamic node): the network runs, its rates at rest do not exist
SQRT_DYNAMIC = {"name": "sqrt_dynamic", "parameters": PARAMS, "elements": [
    {"type": "custom", "between": ["n1", "ground"], "force": SQRT},
    {"type": "spring", "between": ["surface", "n1"], "k": "k"},
    {"type": "dashpot", "between": ["surface", "ground"], "c": "c"},
    {"type": "dashpot", "between": ["n1", "ground"], "c": "c"}]}
NO_MATRIX = "has no finite real state matrix at rest"


def _model(spec):
    return springnet.from_dict(spec)


def test_relaxation_times_that_do_not_exist_are_said():
    """main: an internal error (LinAlgError: Array must not contain infs or NaNs), exit 3."""
    r = _model(SQRT_DYNAMIC).relaxation(displacement="-5 nm", duration="1 us", points=50)
    assert r.summary["relaxation_times"] == []
    assert any(w.startswith("no relaxation_times: the held phase " + NO_MATRIX) for w in r.summary["warnings"])


def test_a_slope_that_does_not_exist_is_not_a_huge_stiffness():
    """main: the square-root law's slope 'at rest' read 1e-30 m into compression, -7.9e10 N/m, silently."""
    r = _model(SQRT_DYNAMIC).dynamic(points=3)
    said = [w for w in r.summary["warnings"] if w.startswith("element 1 (custom n1-ground)")]
    assert len(said) == 1 and "slope at rest is infinite or not real" in said[0]
    # what K* is then made of is said: the spring in series with the dashpot, without the square-root law
    assert abs(r.summary["static_stiffness"]) < 10


def test_the_slope_at_a_kink_is_the_one_sided_one():
    from springnet.experiments.dynamic import _slope
    from springnet.network.elements import E_SYM
    import sympy as sp
    assert _slope(5 * sp.Abs(E_SYM)) == 0.0                      # sign(0) = 0: defined
    assert _slope(5 * E_SYM * sp.Heaviside(-E_SYM, 0)) == 0.0
    assert _slope(5 * E_SYM + 2e17 * E_SYM ** 3) == 5.0
    assert _slope(sp.sqrt(sp.Abs(E_SYM))) is None               # infinite: no one-sided limit stands in


def test_tapping_says_the_rates_that_choose_its_integrator_are_unknown():
    """main: tiprun._rates caught every exception and read stiffness 0 (DOP853), saying nothing."""
    r = _model(SQRT_DYNAMIC).tapping(z_c="80 nm", steady={"max_periods": 20, "method": "brute"},
                                     solver={"backend": "scipy"})
    said = [w for w in r.summary["warnings"] if NO_MATRIX in w]
    assert len(said) == 2 and all(w.endswith("the rates that choose the integrator leave that phase out")
                                  for w in said)
    assert r.summary["solver"]["stiffness_rate_x_period"] == 0.0


def test_the_rates_of_a_nonlinear_algebraic_node_come_from_the_implicit_function():
    """A cubic spring in series with a linear one, a dashpot on the probe: the free phase keeps the inner node
    as a residual. main: its state matrix at rest raised TypeError, caught; the stiffness was 0.
    Linearised at rest the two springs (k each) are in series: rate k/2 / c."""
    spec = {"name": "cubic_series", "parameters": {"k": "5 N/m", "k3": "2e17 N/m^3", "c": "1e-5 N*s/m"},
            "elements": [{"type": "custom", "between": ["surface", "n1"], "force": "k*e + k3*e**3"},
                         {"type": "spring", "between": ["n1", "ground"], "k": "k"},
                         {"type": "dashpot", "between": ["surface", "ground"], "c": "c"}]}
    r = _model(spec).tapping(z_c="80 nm", steady={"max_periods": 10, "method": "brute"},
                             solver={"backend": "scipy"})
    T = 1 / r.summary["cantilever"]["drive_frequency"]
    assert r.summary["solver"]["stiffness_rate_x_period"] == pytest.approx(2.5 / 1e-5 * T, rel=1e-12)
    assert not any(NO_MATRIX in w for w in r.summary["warnings"])


def test_a_dynamic_ramp_says_it_too():
    r = _model(SQRT_DYNAMIC).ramp(from_="5 nm", to="-2 nm", velocity="10 um/s", dynamic=True)
    said = [w for w in r.summary["warnings"] if NO_MATRIX in w]
    assert len(said) == 2 and all("the rates that choose the integrator" in w for w in said)


def test_a_spring_only_node_without_a_stiffness_at_rest_is_refused():
    """main: an internal error (LinAlgError: SVD did not converge), exit 3."""
    spec = {"name": "sqrt_algebraic", "parameters": PARAMS, "elements": [
        {"type": "custom", "between": ["surface", "n1"], "force": SQRT},
        {"type": "spring", "between": ["n1", "ground"], "k": "k"},
        {"type": "dashpot", "between": ["surface", "ground"], "c": "c"}]}
    with pytest.raises(SpringnetError, match="the spring-only nodes x_n1 have no finite stiffness at rest"):
        _model(spec).phase("free")


def test_a_jump_that_cannot_be_integrated_is_an_error_naming_its_cause():
    """log(1 + e/L) is undefined beyond e = -L: the states' jump at a -5 nm step cannot be integrated.
    main: the failed jump's last state was taken as the start (an internal error followed, exit 3)."""
    spec = {"name": "log_law", "parameters": PARAMS, "elements": [
        {"type": "custom", "between": ["surface", "n1"], "force": "k*L*log(1 + e/L)"},
        {"type": "dashpot", "between": ["n1", "ground"], "c": "c"}]}
    with pytest.raises(SimulationError) as err:
        _model(spec).relaxation(displacement="-5 nm", duration="1 us", points=20)
    text = str(err.value)
    assert "the states' jump at the step (-5e-09 m) could not be integrated" in text
    assert "the equations were undefined at a trial state: a non-finite value at u = " in text


def test_a_domain_error_in_the_equations_is_named_when_the_integration_fails():
    """scipy_path.Guarded: a domain error is a rejected trial step (inf), and the failure names it."""
    from scipy.integrate import solve_ivp
    from springnet.solver.budget import Budget
    from springnet.solver.scipy_path import Guarded

    def f(t, y):
        return np.array([1.0 / math.sqrt(1.0 - t)])        # undefined beyond t = 1
    rhs = Guarded(f, [0], 10_000, Budget())
    with np.errstate(invalid="ignore"):
        sol = solve_ivp(rhs, (0.0, 2.0), [0.0], method="RK45")
    assert not sol.success
    assert rhs.failed(sol.message).endswith("(the equations were undefined at a trial state: math domain error at "
                                            f"t = {rhs.undefined.split('t = ')[1]})")
    assert rhs.undefined.startswith("math domain error at t = 1")


def test_no_numba_is_said(monkeypatch):
    """The compiled backend replaced by scipy when numba cannot be imported: said, not silent."""
    from springnet.afm.tiprun import TipRun
    from springnet.experiments.base import REGISTRY
    from springnet.io.model import _to_linedict
    from springnet.solver import compiled
    monkeypatch.setattr(compiled, "available", lambda: False)
    p = REGISTRY["tapping"].parse(_to_linedict({"type": "tapping", "z_c": "80 nm"}))
    run = TipRun(springnet.load("sls"), p["cantilever"], p["tip"], p["solver"], p["steady"], 50)
    stepper = run._stepper(run._machine(80e-9))
    assert stepper.name == "scipy"
    assert run.notes == ["the compiled backend is unavailable (numba cannot be imported): solver.backend auto runs "
                         "on scipy's solve_ivp instead, far slower (pip install numba)"]
    summary = run.with_notes({})
    assert summary["warnings"] == run.notes


def test_the_automatic_dop853_on_scipy_hands_over_at_its_own_bound(monkeypatch):
    """solver/auto.py: an automatic DOP853 runs under AUTO_DOP853_STEPS_PER_PERIOD (5000) steps per period.
    main: the scipy backend ignored it (make(steps_per_period) dropped), bounding it by 50,000."""
    from springnet.afm.tiprun import TipRun
    from springnet.experiments.base import REGISTRY
    from springnet.io.model import _to_linedict
    from springnet.solver.budget import AUTO_DOP853_STEPS_PER_PERIOD, Budget
    bounds = []
    real = Budget.max_work

    def spy(self, duration, period, steps_per_period=None):
        bounds.append(real(self, duration, period, steps_per_period))
        return bounds[-1]
    monkeypatch.setattr(Budget, "max_work", spy)
    p = REGISTRY["tapping"].parse(_to_linedict({"type": "tapping", "z_c": "80 nm", "solver": {"backend": "scipy"}}))
    run = TipRun(springnet.load("sls"), p["cantilever"], p["tip"], p["solver"], p["steady"], 50)
    machine = run._machine(80e-9)
    stepper = run._stepper(machine)
    assert type(stepper).__name__ == "AutoStepper" and stepper.method == "DOP853"
    name, Y = run.initial(machine)
    stepper.advance_window(name, 0.0, Y, run.period)
    assert bounds and max(bounds) == AUTO_DOP853_STEPS_PER_PERIOD + 100
