"""Sample times of relaxation and creep: spacing: log resolves the fast part of a response (the paper's
log-time insets), times: takes them as given; the values are the exact step response at those times."""
import math

import numpy as np
import pytest

import springnet


def sls_relax(t, t_step=20e-6, u=-5e-9, ke=7.5, k=7.5, c=5e-5):
    tau = c / k
    return np.where(t < t_step, 0.0, -u * (ke + k * np.exp(-(t - t_step) / tau)))


def test_log_spacing_resolves_the_first_microsecond():
    m = springnet.load("sls")
    r = m.run({"type": "relaxation", "displacement": "-5 nm", "t_step": "20 us", "duration": "200 us",
               "points": 400, "spacing": "log"})
    t, F = r.timeseries["t"], r.timeseries["force"]
    after = t[t >= 20e-6] - 20e-6
    assert after[0] == 0.0 and after[1] == pytest.approx(180e-6 * 1e-6, rel=1e-9)
    # evenly spaced in log time after the step: constant ratio between neighbours
    ratios = after[2:] / after[1:-1]
    assert np.ptp(ratios) < 1e-9 * ratios.mean()
    assert np.sum((after > 0) & (after < 1e-6)) > 100          # a linear grid of 400 points has 0 there
    np.testing.assert_allclose(F, sls_relax(t), rtol=1e-10, atol=1e-22)


def test_times_as_given():
    m = springnet.load("kelvin_voigt")
    times = ["0 s", "100 ns", "1 us", "10 us", "50 us"]
    r = m.run({"type": "creep", "force": "-35 nN", "duration": "50 us", "times": times})
    t = r.timeseries["t"]
    np.testing.assert_allclose(t, [0, 1e-7, 1e-6, 1e-5, 5e-5], rtol=1e-15)
    k, c, F = 7.5, 1e-6, -35e-9
    np.testing.assert_allclose(r.timeseries["surface"], F / k * (1 - np.exp(-k * t / c)), rtol=1e-10, atol=1e-24)


@pytest.mark.parametrize("extra, message", [
    ({"spacing": "logarithmic"}, "spacing = 'logarithmic' must be linear or log"),
    ({"times": ["1 us"]}, "at least two sample times"),
    ({"times": ["0 s", "1 ms"]}, "times must lie in [0, duration"),
])
def test_bad_sampling_is_refused(extra, message):
    m = springnet.load("sls")
    with pytest.raises(springnet.SpringnetError, match=None) as err:
        m.run({"type": "relaxation", "displacement": "-5 nm", "duration": "200 us", **extra})
    assert message in str(err.value)
