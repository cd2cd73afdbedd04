"""The fit's exact linear engine (springnet/fitting/linear.py) against springnet's own experiments, its
analytic sensitivities against finite differences, and fitted_model.yaml against the fitted curve."""
from __future__ import annotations

import numpy as np
import pytest

import springnet
from springnet.fitting.linear import LinearNetwork
from fit_helpers import noisy, record, sls_relaxation

PRESETS = ["maxwell", "kelvin_voigt", "sls", "wiechert", "nafion", "burgers", "generalized_maxwell"]


@pytest.mark.parametrize("name", PRESETS)
def test_linear_engine_matches_the_experiments(name):
    """Relaxation, creep and K*(w) at perturbed parameter values agree with springnet's experiments to
    round-off, and the sensitivities with central differences."""
    rng = np.random.default_rng(len(name))
    base = springnet.load(name)
    vals = {k: v * float(np.exp(rng.uniform(-0.5, 0.5))) for k, v in base.network.parameters.items()}
    m = springnet.load(name, set=vals)
    lin = LinearNetwork(m.network, list(vals))
    t = np.concatenate([np.linspace(0, 30e-6, 40), np.geomspace(31e-6, 3e-4, 40)])
    f = np.geomspace(1.0, 1e8, 30)
    r = m.relaxation(displacement="-5 nm", duration="300 us", t_step="10 us", times=list(t))
    c = m.creep(force="-35 nN", duration="300 us", t_step="10 us", times=list(t))
    d = m.dynamic(f_min=1.0, f_max=1e8, points=30)
    F, JF = lin.step("held", vals, [-5e-9, 0.0], 10e-6, t)
    X, JX = lin.step("free", vals, [-35e-9], 10e-6, t)
    K, JK = lin.complex_stiffness(vals, 2 * np.pi * f)
    assert np.max(np.abs(F - r.timeseries["force"])) <= 1e-12 * np.max(np.abs(F))
    assert np.max(np.abs(X - c.timeseries["surface"])) <= 1e-12 * np.max(np.abs(X))
    assert np.allclose(K.real, d.spectrum["storage"], rtol=1e-12, atol=0)
    assert np.allclose(K.imag, d.spectrum["loss"], rtol=1e-12, atol=0)
    for j, p in enumerate(vals):
        h = 1e-6 * vals[p]
        up, dn = dict(vals, **{p: vals[p] + h}), dict(vals, **{p: vals[p] - h})
        for fn, J in ((lambda v: lin.step("held", v, [-5e-9, 0.0], 10e-6, t, False)[0], JF),
                      (lambda v: lin.step("free", v, [-35e-9], 10e-6, t, False)[0], JX),
                      (lambda v: lin.complex_stiffness(v, 2 * np.pi * f, False)[0], JK)):
            fd = (fn(up) - fn(dn)) / (2 * h)
            scale = max(np.max(np.abs(J[j])), 1e-300)
            assert np.max(np.abs(fd - J[j])) <= 1e-5 * scale + 1e-14 * np.max(np.abs(fn(vals))) / vals[p], (name, p)


def test_fitted_model_yaml_reproduces_the_fitted_curve(tmp_path):
    """fitted_model.yaml is a model file springnet loads and runs; its experiment is the data's, on the
    data's times, and gives the fitted curve."""
    t = np.linspace(0, 150e-6, 61)
    res = record("sls relaxation for fitted_model.yaml", springnet.fit(
        "sls", data=[{"table": {"t [ms]": t * 1e3, "force [nN]": noisy(sls_relaxation(t, 6.0, 9.0, 4e-5), 0.005, 4) * 1e9},
                      "experiment": {"type": "relaxation", "displacement": "-5 nm", "t_step": "0 s"}}],
        free={"k_e": ["0.1 N/m", "100 N/m"], "k": ["0.1 N/m", "100 N/m"], "c": ["1e-7 N*s/m", "1e-2 N*s/m"]}))
    written = res.save(tmp_path)
    assert [p.name for p in written] == ["fitted_model.yaml", "fit.json"]
    model = springnet.load(str(tmp_path / "fitted_model.yaml"))
    for name, v in res.values.items():
        assert model.network.parameters[name] == v          # written exactly (repr), read exactly
    run = model.run()
    assert np.array_equal(run.timeseries["t"], t)
    assert np.allclose(run.timeseries["force"], res.predictions[0]["force"], rtol=1e-12, atol=1e-24)
    assert res.model().network.parameters == model.network.parameters
