"""Parameters the data cannot determine are reported as such (fit.json and the terminal), never as a
confident number: two identical Maxwell arms, a dashpot that a relaxation does not see, a bound hit."""
from __future__ import annotations

import math

import numpy as np
import pytest

import springnet
from fit_helpers import kv_storage_loss, noisy, record, sls_relaxation, wiechert_relaxation

K = ["0.1 N/m", "100 N/m"]
C = ["1e-7 N*s/m", "1e-2 N*s/m"]
RELAX = {"type": "relaxation", "displacement": "-5 nm"}
T = np.linspace(0.0, 200e-6, 201)


def test_two_identical_maxwell_arms_are_not_determined():
    """A Wiechert fitted to the relaxation of two identical arms (one relaxation time): the data fix k_e,
    k1 + k2 and the common time, not the arms one by one."""
    F = wiechert_relaxation(T, 20.0, 10.0, 1e-5, 10.0, 1e-5)
    res = record("wiechert, identical arms", springnet.fit(
        "wiechert", data=[{"table": {"t [us]": T * 1e6, "force [nN]": noisy(F, 0.005, 5) * 1e9},
                           "experiment": RELAX}],
        free={"k_e": K, "k1": K, "c1": C, "k2": K, "c2": C},
        start={"k_e": 15.0, "k1": 5.0, "c1": 4e-6, "k2": 14.0, "c2": 2e-5}))
    params = res.summary["parameters"]
    assert params["k_e"]["identifiable"]
    assert params["k_e"]["value"] == pytest.approx(20.0, rel=5e-3)
    arms = [params[n] for n in ("k1", "c1", "k2", "c2")]
    assert not any(p["identifiable"] for p in arms), [p["flags"] for p in arms]
    assert not res.identifiable and set(res.summary["undetermined"]) == {"k1", "c1", "k2", "c2"}
    text = res.text()
    for name in ("k1", "c1", "k2", "c2"):
        line = next(l for l in text.splitlines() if l.strip().startswith(name + " "))
        assert "NOT DETERMINED" in line and "±" not in line, line
    assert "do not use" in text


def test_the_dashpot_of_a_kelvin_voigt_is_invisible_in_relaxation():
    """After the step a Kelvin-Voigt's force is k d whatever c (the impulse is no part of F(t)): c has no
    component in the Jacobian and is reported as not seen by the data; k is fitted."""
    F = np.full(T.size, 5e-9 * 7.5)
    res = record("kelvin-voigt c from relaxation", springnet.fit(
        "kelvin_voigt", data=[{"table": {"t [s]": T, "force [N]": noisy(F, 0.005, 2)}, "experiment": RELAX}],
        free={"k": K, "c": C}))
    c = res.summary["parameters"]["c"]
    assert c["status"] == "undetermined" and c["standard_error"] is None
    assert any("not seen by the data" in f for f in c["flags"])
    assert res.summary["parameters"]["k"]["identifiable"]
    assert res.values["k"] == pytest.approx(7.5, rel=2e-3)


def test_a_bound_hit_is_reported():
    """Bounds that exclude the truth: the parameter ends at its bound and is flagged, not given an error."""
    s, l = kv_storage_loss(np.geomspace(1e3, 1e8, 31), 7.5, 1e-6)
    res = record("kelvin-voigt, bound below the truth", springnet.fit(
        "kelvin_voigt", data=[{"table": {"frequency [Hz]": np.geomspace(1e3, 1e8, 31), "storage": s, "loss": l},
                               "experiment": {"type": "dynamic"}}],
        free={"k": ["0.1 N/m", "5 N/m"], "c": C}))
    k = res.summary["parameters"]["k"]
    assert k["status"] == "at_bound" and not k["identifiable"]
    assert k["value"] == pytest.approx(5.0, rel=1e-6)
    assert "AT A BOUND" in res.text()


def test_several_starts_are_all_reported_and_the_best_kept():
    F = sls_relaxation(T, 7.5, 7.5, 5e-5)
    res = record("sls relaxation, 8 starts", springnet.fit(
        "sls", data=[{"table": {"t [s]": T, "force [N]": noisy(F, 0.005, 9)}, "experiment": RELAX}],
        free={"k_e": K, "k": K, "c": C}, starts=8, seed=3))
    starts = res.summary["starts"]
    assert len(starts) == 8
    assert len({tuple(round(v, 12) for v in s["start_values"].values()) for s in starts}) == 8
    best = min(starts, key=lambda s: s["ssr"])
    assert res.summary["best_start"] == best["start"]
    assert res.summary["statistics"]["ssr"] == pytest.approx(best["ssr"], rel=1e-9)
    again = springnet.fit("sls", data=[{"table": {"t [s]": T, "force [N]": noisy(F, 0.005, 9)},
                                        "experiment": RELAX}],
                          free={"k_e": K, "k": K, "c": C}, starts=8, seed=3)
    assert [s["start_values"] for s in again.summary["starts"]] == [s["start_values"] for s in starts]


def test_three_identical_arms_report_what_is_determined():
    """Issue 17 (docs): three identical arms fitted to SLS data: each arm is not seen, but the sums are (they
    are the SLS's k and c): the report names them with their errors, as a 3-parameter SLS fit gives them."""
    F = noisy(sls_relaxation(T, 7.5, 7.5, 5e-5), 0.005, 1)
    data = [{"table": {"t [us]": T * 1e6, "force [nN]": F * 1e9}, "experiment": RELAX}]
    free = {"k_e": K, **{f"{p}{i}": (K if p == "k" else C) for i in (1, 2, 3) for p in ("k", "c")}}
    res = record("generalized maxwell, three identical arms", springnet.fit("generalized_maxwell", data=data,
                                                                            free=free))
    sls = springnet.fit("sls", data=data, free={"k_e": K, "k": K, "c": C})
    combos = {tuple(c["parameters"]): c for c in res.summary["determined_combinations"]}
    assert set(combos) == {("k1", "k2", "k3"), ("c1", "c2", "c3")}, combos
    for names, name in ((("k1", "k2", "k3"), "k"), (("c1", "c2", "c3"), "c")):
        c = combos[names]
        assert c["unit"] == sls.summary["parameters"][name]["unit"]
        assert c["value"] == pytest.approx(sls.values[name], rel=1e-6)
        dof = res.summary["statistics"]["degrees_of_freedom"] / sls.summary["statistics"]["degrees_of_freedom"]
        # the same error as the SLS's (its residual variance has 4 fewer degrees of freedom)
        assert c["standard_error"] == pytest.approx(sls.standard_errors[name] / math.sqrt(dof), rel=0.02)
    text = res.text()
    assert "the data do determine k1 + k2 + k3 = 7.5" in text and "N/m and c1 + c2 + c3 = 50." in text, text
    assert "how each sum splits among its terms is what they do not" in text
    assert "#   determined: k1 + k2 + k3 = " in res.model_yaml()


def test_interchangeable_arms_are_reported_in_one_order():
    """Issue 18 (messages): a Wiechert of two distinct arms fitted from 12 starts: starts that swapped the
    arms' labels reach the same optimum; the arms are put in one order (arm 1 the faster), so the starts agree,
    no 'starts disagree' warning, and arm 1 is the 1 us arm."""
    F = noisy(wiechert_relaxation(T, 20.0, 10.0, 1e-5, 5.0, 1e-4), 0.005, 5)
    res = record("wiechert, two arms, 12 starts", springnet.fit(
        "wiechert", data=[{"table": {"t [s]": T, "force [N]": F}, "experiment": RELAX}],
        free={"k_e": ["1 N/m", "100 N/m"], "k1": ["1 N/m", "100 N/m"], "c1": C, "k2": ["1 N/m", "100 N/m"], "c2": C},
        starts=12))
    assert res.identifiable and res.summary["warnings"] == [], res.summary["warnings"]
    assert res.values["k1"] == pytest.approx(10.0, rel=0.05) and res.values["k2"] == pytest.approx(5.0, rel=0.05)
    best = res.summary["starts"][res.summary["best_start"] - 1]["ssr"]
    at_best = [s for s in res.summary["starts"] if s["converged"] and s["ssr"] <= best * (1 + 1e-6)]
    assert len(at_best) >= 4
    for s in at_best:
        tau = [s["values"][f"c{i}"] / s["values"][f"k{i}"] for i in (1, 2)]
        assert tau[0] < tau[1], s["values"]
        assert s["values"]["k1"] == pytest.approx(res.values["k1"], rel=1e-4)
