"""Known parameters recovered from data written with closed forms (fit_helpers: not springnet's solvers):
noise-free to 1e-6, with 0.5 % noise within 3 standard errors, and the standard errors themselves within
a factor 2 of the spread of the estimates over 20 noise draws."""
from __future__ import annotations

import numpy as np
import pytest

import springnet
from fit_helpers import (burgers_creep, burgers_relaxation, kv_storage_loss, noisy, record, sls_creep,
                         sls_relaxation)

K_BOUNDS = ["0.1 N/m", "100 N/m"]
C_BOUNDS = ["1e-7 N*s/m", "1e-2 N*s/m"]
RELAX = {"type": "relaxation", "displacement": "-5 nm", "t_step": "0 s"}
CREEP = {"type": "creep", "force": "-35 nN", "t_step": "0 s"}
T_LIN = np.linspace(0.0, 200e-6, 301)
T_LOG = np.concatenate([[0.0], np.geomspace(1e-8, 3e-4, 300)])
FREQ = np.geomspace(1e3, 1e8, 61)


def _sls_relax(theta):
    return {"t [us]": T_LIN * 1e6, "force [nN]": sls_relaxation(T_LIN, *theta) * 1e9}


def _sls_creep(theta):
    return {"t [us]": T_LIN * 1e6, "surface [nm]": sls_creep(T_LIN, *theta) * 1e9}


def _burgers_relax(theta):
    return {"t [s]": T_LOG, "force [N]": burgers_relaxation(T_LOG, *theta)}


def _burgers_creep(theta):
    return {"t": T_LOG, "surface": burgers_creep(T_LOG, *theta)}


def _kv_dynamic(theta):
    s, l = kv_storage_loss(FREQ, *theta)
    return {"frequency [kHz]": FREQ / 1e3, "storage [N/m]": s, "loss [mN/m]": l * 1e3}


CASES = {
    # label: model, experiment, data writer, true values (names in the writer's order), free bounds
    "sls relaxation": ("sls", RELAX, _sls_relax, {"k_e": 7.5, "k": 7.5, "c": 5e-5},
                       {"k_e": K_BOUNDS, "k": K_BOUNDS, "c": C_BOUNDS}),
    "sls creep": ("sls", CREEP, _sls_creep, {"k_e": 7.5, "k": 7.5, "c": 5e-5},
                  {"k_e": K_BOUNDS, "k": K_BOUNDS, "c": C_BOUNDS}),
    "burgers relaxation": ("burgers", RELAX, _burgers_relax, {"k1": 7.5, "c1": 1e-4, "k2": 5.0, "c2": 1e-5},
                           {"k1": K_BOUNDS, "c1": C_BOUNDS, "k2": K_BOUNDS, "c2": C_BOUNDS}),
    "burgers creep": ("burgers", CREEP, _burgers_creep, {"k1": 7.5, "c1": 1e-4, "k2": 5.0, "c2": 1e-5},
                      {"k1": K_BOUNDS, "c1": C_BOUNDS, "k2": K_BOUNDS, "c2": C_BOUNDS}),
    "kelvin-voigt K*(w)": ("kelvin_voigt", {"type": "dynamic"}, _kv_dynamic, {"k": 7.5, "c": 1e-6},
                           {"k": K_BOUNDS, "c": C_BOUNDS}),
}


def _fit(label, table, starts=4, **kw):
    model, exp, _, _, free = CASES[label]
    res = springnet.fit(model, data=[{"table": table, "experiment": exp}], free=free, starts=starts, **kw)
    return res


def _noisy_table(table, level, seed):
    out = {}
    for i, (k, v) in enumerate(table.items()):
        out[k] = v if i == 0 or k.startswith("storage") and False else noisy(np.asarray(v), level, seed + i)
    return out


@pytest.mark.parametrize("label", list(CASES))
def test_noise_free_recovery(label):
    model, exp, writer, truth, free = CASES[label]
    res = record(f"noise-free {label}", _fit(label, writer(list(truth.values()))))
    assert res.converged, res.summary["reason"]
    for name, v in truth.items():
        assert res.values[name] == pytest.approx(v, rel=1e-6), name
        assert res.summary["parameters"][name]["status"] in ("determined", "correlated")
    assert res.summary["jacobian"] == "analytic"


@pytest.mark.parametrize("label", list(CASES))
def test_noisy_recovery_within_three_standard_errors(label):
    model, exp, writer, truth, free = CASES[label]
    table = _noisy_table(writer(list(truth.values())), 0.005, seed=11)
    res = record(f"0.5 % noise {label}", _fit(label, table))
    assert res.converged
    for name, v in truth.items():
        p = res.summary["parameters"][name]
        assert p["identifiable"], (name, p["flags"])
        assert abs(p["value"] - v) <= 3 * p["standard_error"], (name, p["value"], v, p["standard_error"])
        lo, hi = p["interval_95"]
        assert lo < p["value"] < hi


def _monte_carlo(label, draws, relative=False):
    model, exp, writer, truth, free = CASES[label]
    clean = writer(list(truth.values()))
    estimates, errors = [], []
    for seed in range(draws):
        table = {}
        for i, (k, v) in enumerate(clean.items()):
            if i == 0:
                table[k] = v
            else:
                table[k] = noisy(np.asarray(v), 0.005, 1000 + 97 * seed + i, relative=relative)
                if relative:
                    table[f"sigma_{k.split(' ')[0]} {k.split(' ', 1)[1]}" if " " in k else f"sigma_{k}"] = \
                        0.005 * np.abs(np.asarray(v))
        res = _fit(label, table, starts=1, start=truth)
        assert res.converged
        estimates.append([res.values[n] for n in truth])
        errors.append([res.summary["parameters"][n]["standard_error"] for n in truth])
    record(f"Monte-Carlo {draws} draws {label} (last draw)", res)
    est, err = np.array(estimates), np.array(errors)
    spread = est.std(axis=0, ddof=1)
    return dict(zip(truth, spread)), dict(zip(truth, err.mean(axis=0))), dict(zip(truth, est.mean(axis=0)))


@pytest.mark.parametrize("label", ["sls relaxation", "burgers creep", "kelvin-voigt K*(w)"])
def test_standard_errors_are_honest(label):
    """Over 20 noise draws the reported standard error matches the spread of the estimates (factor 2)."""
    spread, reported, mean = _monte_carlo(label, 20)
    for name in spread:
        ratio = reported[name] / spread[name]
        assert 0.5 <= ratio <= 2.0, (name, reported[name], spread[name])


def test_standard_errors_with_sigma_columns():
    """Relative noise (0.5 % of each value) with its sigma_force column: still honest."""
    spread, reported, _ = _monte_carlo("sls relaxation", 20, relative=True)
    for name in spread:
        assert 0.5 <= reported[name] / spread[name] <= 2.0, (name, reported[name], spread[name])


def test_relaxation_and_creep_together():
    """Two files of different units fitted at once (each weighed by its own scale)."""
    truth = {"k_e": 5.0, "k": 12.0, "c": 3e-5}
    th = list(truth.values())
    res = record("sls relaxation + creep", springnet.fit(
        "sls", data=[{"table": _sls_relax(th), "experiment": RELAX},
                     {"table": _sls_creep(th), "experiment": CREEP, "weight": 2}],
        free=CASES["sls relaxation"][4]))
    for name, v in truth.items():
        assert res.values[name] == pytest.approx(v, rel=1e-6)
    assert [d["experiment"] for d in res.summary["data"]] == ["relaxation", "creep"]


def test_finite_differences_through_the_experiments_agree_with_the_analytic_path():
    """jacobian: finite_differences runs springnet's own relaxation experiment per evaluation (the model
    rebuilt); it reaches the same parameters and standard errors as the analytic path."""
    t = np.linspace(0, 200e-6, 41)
    table = {"t [us]": t * 1e6, "force [nN]": noisy(sls_relaxation(t, 7.5, 7.5, 5e-5), 0.005, 3) * 1e9}
    kw = dict(data=[{"table": table, "experiment": RELAX}], free={"k": K_BOUNDS, "c": C_BOUNDS},
              parameters={"k_e": "7.5 N/m"}, start={"k": 9.0, "c": 4e-5})
    a = springnet.fit("sls", **kw)
    f = record("sls relaxation, finite differences", springnet.fit("sls", jacobian="finite_differences", **kw))
    assert a.summary["jacobian"] == "analytic"
    assert f.summary["jacobian"].startswith("finite differences")
    assert f.summary["evaluations"]["model_runs"] > 0
    for name in a.values:
        assert f.values[name] == pytest.approx(a.values[name], rel=1e-5)
        assert f.standard_errors[name] == pytest.approx(a.standard_errors[name], rel=1e-2)
