"""The Python API a scientist reads: explicit signatures (no **kw entry points, no __getattr__ magic),
a docstring on every public callable, results with units and a pandas DataFrame."""
import inspect
import sys

import numpy as np
import pytest

import springnet
from springnet.api import Model
from springnet.errors import SpringnetError
from springnet.experiments.base import REGISTRY


@pytest.mark.parametrize("etype", sorted(REGISTRY))
def test_every_experiment_has_an_explicit_method(etype):
    """Model.<type>(...) for every registered experiment, its block's keys as named parameters."""
    method = Model.__dict__.get(etype)
    assert method is not None, f"Model has no method {etype}"
    params = inspect.signature(method).parameters
    kinds = {p.kind for p in params.values()}
    assert inspect.Parameter.VAR_KEYWORD not in kinds and inspect.Parameter.VAR_POSITIONAL not in kinds, params
    # a key that is a Python keyword (a ramp's ``from``) is the parameter ``from_`` (PEP 8)
    missing = [key for key in REGISTRY[etype].fields if key not in params and f"{key}_" not in params]
    assert not missing, f"Model.{etype} lacks the block's keys {missing}"


def test_no_getattr_magic():
    assert "__getattr__" not in Model.__dict__
    with pytest.raises(AttributeError):
        springnet.load("sls").no_such_experiment      # noqa: B018


def test_run_takes_no_var_keywords():
    for name in ("run", "simulate"):
        kinds = {p.kind for p in inspect.signature(getattr(Model, name)).parameters.values()}
        assert inspect.Parameter.VAR_KEYWORD not in kinds, name


def _public_members(obj):
    for name, member in vars(obj).items():
        if name.startswith("_"):
            continue
        if isinstance(member, property):
            yield name, member.fget
        elif isinstance(member, (staticmethod, classmethod)):
            yield name, member.__func__
        elif inspect.isfunction(member):
            yield name, member


def test_every_public_callable_has_a_docstring():
    missing = []
    for name in springnet.__all__:
        obj = getattr(springnet, name)
        if not callable(obj):
            continue
        if not (obj.__doc__ or "").strip():
            missing.append(name)
        if inspect.isclass(obj):
            missing += [f"{name}.{m}" for m, fn in _public_members(obj) if not (fn.__doc__ or "").strip()]
    assert not missing, missing


def test_experiment_methods_accept_quantity_strings_and_si_floats():
    m = springnet.load("sls")
    a = m.relaxation("-5 nm", "200 us", "20 us", points=30)
    b = m.relaxation(displacement=-5e-9, duration=200e-6, t_step=20e-6, points=30)
    np.testing.assert_array_equal(a.timeseries["force"], b.timeseries["force"])
    t = np.linspace(0, 200e-6, 11)
    c = m.relaxation(-5e-9, 200e-6, 20e-6, times=t)                  # an array of sample times, as before
    np.testing.assert_array_equal(c.timeseries["t"], t)
    d = m.dynamic(frequencies=["1 kHz", "1 MHz"])
    np.testing.assert_array_equal(d.spectrum["frequency"], [1e3, 1e6])
    with pytest.raises(SpringnetError, match="displacement"):
        m.relaxation("-5 N", "200 us")
    e = m.run(overrides={"duration": "100 us", "points": 5})
    assert e.summary["parameters"]["duration"] == 1e-4 and e.timeseries["t"][-1] == 1e-4
    assert len(e.timeseries["t"]) == 6                      # 5 points and the step instant (20 us)


def test_result_units_and_dataframe():
    pd = pytest.importorskip("pandas")
    r = springnet.load("sls").relaxation("-5 nm", "200 us", "20 us", points=20)
    assert r.units["force"] == "N" and r.units["x_n1"] == "m" and r.units["final_force"] == "N"
    assert r.units["model_parameters.c"] == "N*s/m" and r.summary["units"]["final_force"] == "N"
    df = r.to_dataframe()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == list(r.timeseries)
    np.testing.assert_array_equal(df["force"].to_numpy(), r.timeseries["force"])      # SI, as the arrays
    assert df.attrs["units"]["force"] == "N" and df.attrs["units"]["t"] == "s"
    d = springnet.load("sls").dynamic(points=5)
    assert list(d.to_dataframe("spectrum").columns) == ["frequency", "storage", "loss", "loss_tangent"]
    with pytest.raises(SpringnetError, match="has no table 'sweep'"):
        d.to_dataframe("sweep")


def test_dataframe_without_pandas(monkeypatch):
    r = springnet.load("sls").dynamic(points=3)
    monkeypatch.setitem(sys.modules, "pandas", None)          # import pandas now raises ImportError
    with pytest.raises(SpringnetError, match=r"Result.to_dataframe needs pandas, which is not installed .*: "
                                             r"pip install \"springnet\[dataframe\]\"$"):
        r.to_dataframe()


def test_parameter_units():
    m = springnet.from_dict({"name": "c", "parameters": {"k": "5 N/m", "k3": 2e17, "c": "1e-5 N*s/m", "l": 1e-9},
                             "elements": [{"type": "custom", "between": ["surface", "ground"],
                                           "force": "k*e + k3*e**3 + c*v*exp(-e/l)"}]})
    assert m.parameter_units() == {"k": "N/m", "k3": "N/m^3", "c": "N*s/m", "l": "m"}
    assert springnet.load("dmt_garcia").parameter_units()["E_sample"] == "Pa"
