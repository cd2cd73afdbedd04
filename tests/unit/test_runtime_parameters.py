"""The model's parameters as runtime entries of the tip scene's P (springnet/afm/scene.py): the generated
code is the same for every value of a model's parameters (so a sweep or a fit over them compiles one
kernel), and it computes what the code with the values as literals computes. Units: SI throughout
(lengths m, velocities m/s, forces N)."""
import re

import numpy as np
import pytest

import springnet
from springnet.afm.cantilever import Cantilever, Tip
from springnet.afm.scene import Scene
from springnet.errors import SpringnetError

CUBIC = {"name": "cubic", "parameters": {"k": "5 N/m", "k3": "2e17 N/m^3", "k2": "7.5 N/m", "c": "5e-6 N*s/m"},
         "elements": [{"type": "custom", "between": ["surface", "ground"], "force": "k*e + k3*e**3"},
                      {"type": "spring", "between": ["surface", "n1"], "k": "k2"},
                      {"type": "dashpot", "between": ["n1", "ground"], "c": "c"}]}
RATE = {"name": "rate", "parameters": {"k": "7.5 N/m", "c": "5e-6 N*s/m", "a": "1e8 1/m"},
        "elements": [{"type": "custom", "between": ["surface", "ground"], "force": "k*e + c*(1 + a*e)*v"},
                     {"type": "spring", "between": ["surface", "n1"], "k": "k"},
                     {"type": "dashpot", "between": ["n1", "ground"], "c": "c"}]}
# two dashpot-coupled nodes: a 2x2 damping matrix inverted at run time
COUPLED = {"name": "coupled", "parameters": {"k1": "5 N/m", "k2": "3 N/m", "c1": "1e-5 N*s/m", "c2": "2e-5 N*s/m"},
           "elements": [{"type": "spring", "between": ["surface", "a"], "k": "k1"},
                        {"type": "dashpot", "between": ["a", "b"], "c": "c1"},
                        {"type": "dashpot", "between": ["b", "ground"], "c": "c2"},
                        {"type": "spring", "between": ["b", "ground"], "k": "k2"},
                        {"type": "dashpot", "between": ["a", "ground"], "c": "c2"},
                        {"type": "spring", "between": ["surface", "ground"], "k": "k2"}]}


def _model(which, values=None):
    if isinstance(which, dict):
        data = dict(which, parameters=dict(which["parameters"], **(values or {})))
        return springnet.from_dict(data)
    return springnet.load(which, set=values)


OTHER_VALUES = [("snls", {"k": "9 N/m", "E_sample": "1 GPa", "R": "20 nm", "c": "2e-6 N*s/m"}),
                ("dmt_garcia", {"E_sample": "2 GPa", "eta": "300 Pa*s"}),
                ("dmt_gotsmann", {"gamma0": "2e-6 kg/s", "z0": "0.5 nm"}),
                ("sls", {"k_e": "3 N/m", "c": "1e-4 N*s/m"}),
                ("generalized_maxwell", {"k1": "2 N/m"}),
                (CUBIC, {"k3": "5e16 N/m^3", "k2": "2 N/m"}),
                (RATE, {"a": "3e7 1/m"}),
                (COUPLED, {"c1": "4e-5 N*s/m", "k1": "1 N/m"})]


@pytest.mark.parametrize("which, values", OTHER_VALUES, ids=lambda v: v if isinstance(v, str) else v.get("name", ""))
def test_one_source_for_every_value(which, values):
    a, b = Scene(_model(which), 3), Scene(_model(which, values), 3)
    assert a.literal is None and b.literal is None
    assert a.source == b.source and a.key == b.key
    assert a.parameter_names == b.parameter_names and a.derived_source == b.derived_source
    assert not re.search(r"\d\.\d{6,}", a.source)          # no value of the model's as a literal
    # the compiled sample (keyed by its source's hash): the same, compiled once for both, as numba's module and as C
    from springnet.solver.compiled import sample_source
    assert sample_source(a) == sample_source(b) and a.c_source == b.c_source
    # the values are P's: the changed ones where parameter_index says, in SI
    Pa = a.parameters(Cantilever(), Tip(), 50e-9)
    Pb = b.parameters(Cantilever(), Tip(), 50e-9)
    assert len(Pa) == len(a.P) and np.array_equal(Pa[:a.i_params], Pb[:b.i_params])
    changed = {n for n in a.parameter_names if Pa[a.parameter_index[n]] != Pb[b.parameter_index[n]]}
    assert changed and changed <= set(values) | {f"{k}_{i}" for k in values for i in range(9)}
    assert np.all(np.isfinite(Pa)) and np.all(np.isfinite(Pb))


def _random_states(scene, ph, rng):
    n, net = scene.n, ph.n_net
    Y = np.zeros(ph.size(n))
    Y[:n] = rng.uniform(-30e-9, 30e-9, n)
    Y[n:2 * n] = rng.uniform(-0.05, 0.05, n)
    Y[2 * n:2 * n + net] = rng.uniform(-10e-9, 10e-9, net)
    return Y


def _outputs(scene, ph, P, Y, t):
    ZG = np.zeros(max(ph.nz, 1))
    out = {}
    for fn, size in (("rhs", Y.size), ("obs", 8), ("pos", len(ph.node_names))):
        out[fn] = ph.fns[fn](t, Y, P, ZG, np.zeros(size)).copy()
    out["event"] = np.array([ph.fns["event"](t, Y, P, ZG)])
    return out


MODELS = ["burgers", "dmt_garcia", "dmt_gotsmann", "generalized_maxwell", "kelvin_voigt", "maxwell", "nafion", "sls",
          "snls", "wiechert", CUBIC, RATE, COUPLED]


@pytest.mark.parametrize("which", MODELS, ids=lambda v: v if isinstance(v, str) else v["name"])
@pytest.mark.parametrize("n_modes, prescribed, bimodal", [(3, False, False), (0, True, False), (2, False, True)])
def test_the_runtime_code_computes_what_the_literal_code_does(which, n_modes, prescribed, bimodal):
    model = _model(which)
    rt = Scene(model, n_modes, prescribed=prescribed, bimodal=bimodal)
    lit = Scene(model, n_modes, prescribed=prescribed, bimodal=bimodal, literal=True)
    assert rt.literal is None and lit.literal and len(lit.P) == lit.i_params
    kw = dict(amplitude=60e-9, frequency=75e3) if prescribed else {}
    cant = Cantilever(Q=[220, 450], free_amplitude_2=5e-9) if bimodal else Cantilever()
    tip = Tip()
    Prt, Plit = rt.parameters(cant, tip, 5e-9, **kw), lit.parameters(cant, tip, 5e-9, **kw)
    assert np.array_equal(Prt[:rt.i_params], Plit)
    rng = np.random.default_rng(7)
    for name, ph in rt.phases.items():
        runs = []
        for _ in range(40):
            Y, t = _random_states(rt, ph, rng), rng.uniform(0, 1e-4)
            runs.append((_outputs(rt, ph, Prt, Y, t), _outputs(lit, lit.phases[name], Plit, Y, t)))
        for fn in runs[0][1]:
            # round-off against each component's size over the samples (a rate that cancels to ~0 in one)
            size = np.max([np.abs(b[fn]) for _, b in runs], axis=0)
            for a, b in runs:
                assert np.all(np.abs(a[fn] - b[fn]) <= 1e-9 * np.abs(b[fn]) + 1e-12 * size), (name, fn, a[fn], b[fn])


def test_values_from_another_model_of_the_structure():
    scene = Scene(_model("snls"), 1)
    other = _model("snls", {"k": "9 N/m", "R": "20 nm"})
    P = scene.parameters(Cantilever(), Tip(), 50e-9, model=other)
    assert np.allclose(P, Scene(other, 1).parameters(Cantilever(), Tip(), 50e-9), rtol=1e-15, atol=0)
    assert P[scene.parameter_index["k"]] == 9.0 and P[scene.parameter_index["R"]] == pytest.approx(20e-9, rel=1e-15)
    with pytest.raises(SpringnetError, match="not of this scene's structure"):
        scene.parameters(Cantilever(), Tip(), 50e-9, model=_model("sls"))


def test_a_rate_coefficient_zero_is_structural():
    """c = 0 makes the custom element's nodes spring-only: that element's values stay literals (the code differs
    from c != 0's, as the structure does), the rest runtime entries."""
    law = dict(RATE, elements=[{"type": "custom", "between": ["surface", "ground"], "force": "k*e + c0*v"}]
               + RATE["elements"][1:], parameters=dict(RATE["parameters"], c0=0))
    zero = Scene(springnet.from_dict(law), 1)
    assert "rate coefficient is zero" in zero.literal and "c0" not in zero.parameter_names
    assert "k" in zero.parameter_names and zero.phases["free"].n_net == 1
    nonzero = Scene(springnet.from_dict(dict(law, parameters=dict(law["parameters"], c0="1e-6 N*s/m"))), 1)
    assert nonzero.literal is None and "c0" in nonzero.parameter_names and nonzero.source != zero.source


def test_values_not_finite_in_double_stay_literals():
    """A derived entry that overflows a double (a*a for a = 1e200) leaves the whole model's values literals,
    as the code before runtime parameters had them (an overflowing coefficient printed as inf)."""
    data = {"name": "overflow", "parameters": {"k": "5 N/m", "a": 1e200, "c": "1e-5 N*s/m"},
            "elements": [{"type": "custom", "between": ["surface", "ground"], "force": "k*a*a*e"},
                         {"type": "dashpot", "between": ["surface", "ground"], "c": "c"}]}
    scene = Scene(springnet.from_dict(data), 1)
    assert "not finite" in scene.literal and scene.parameter_names == [] and len(scene.P) == scene.i_params
    assert "math.inf" in scene.source


def test_the_layout_before_the_models_parameters_is_unchanged():
    from springnet.solver.tables import P_BASE, p_index
    for n_modes, prescribed in ((1, False), (3, False), (0, True)):
        scene = Scene(_model("snls"), n_modes, prescribed=prescribed)
        assert scene.i_omega2 == len(P_BASE) + 3 * max(scene.n, 1) == p_index("k", max(scene.n, 1))
        assert scene.i_params == scene.i_omega2 + 2 and scene.i_derived == scene.i_params + 7
    bimodal = Scene(_model("snls"), 2, bimodal=True)
    cant = Cantilever(Q=[220, 450], free_amplitude_2=5e-9)
    P = bimodal.parameters(cant, Tip(), 50e-9)
    assert P[bimodal.i_omega2] == cant.omega_drive_2 and P[bimodal.i_omega2 + 1] == cant.drive_force_2
