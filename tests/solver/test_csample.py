"""A nonlinear network's equations compiled as C (springnet/solver/csample.py, equations/ccodegen.py).

The C sample is printed from the same sympy expressions as the numba sample: the two must give the same
tapping run (the same numbers to round-off), on a network with two algebraic nonlinear nodes (its
Newton iteration solves a 2x2 system) and on the snls. Without a usable compiler (SPRINGNET_CC=0, or a
compiler that fails) the run still works, on numba, said once.
"""
from __future__ import annotations

import pytest

import springnet
from springnet.solver import csample

TWO_NODES = """
name: two_nonlinear_nodes
parameters: {k: 5 N/m, k3: 2e17 N/m^3, k2: 8 N/m, c: 1e-5 N*s/m, ke: 3 N/m}
elements:
  - {type: custom, between: [surface, a1], force: "k*e + k3*e**3"}
  - {type: custom, between: [a1, a2], force: "k2*e + k3*e**3"}
  - {type: spring, between: [a2, ground], k: ke}
  - {type: dashpot, between: [surface, ground], c: c}
"""
TAP = dict(z_c="80 nm", cantilever={"k": "4 N/m", "f0": "75 kHz", "Q": [220, 450, 750], "free_amplitude": "100 nm"},
           tip={"R": "10 nm", "hamaker": "2e-19 J", "a0": "0.2 nm"},
           steady={"method": "brute", "max_periods": 6, "min_periods": 6})
KEYS = ("amplitude", "phase_deg", "dissipated_energy", "max_force", "virial")


def _run(model, monkeypatch, cc):
    if cc is None:
        monkeypatch.delenv("SPRINGNET_CC", raising=False)
    else:
        monkeypatch.setenv("SPRINGNET_CC", cc)
    r = model.tapping(**TAP)
    return r.summary


def _model(name):
    """A model loaded afresh (a run leaves its Newton guesses with the model's machine)."""
    return springnet.loads(TWO_NODES) if name == "two_nodes" else springnet.load(name)


def test_the_network_has_two_algebraic_nonlinear_nodes():
    sc = _model("two_nodes").scene(3, False)
    assert [len(sc._exprs[n]["z"]) for n in ("free", "contact")] == [2, 2] and "_solve(" in sc.c_source


@pytest.mark.skipif(csample.compiler() is None, reason="no C compiler on this machine: the numba path runs")
@pytest.mark.parametrize("model", ["two_nodes", "snls"])
def test_the_c_sample_is_the_numba_sample(model, monkeypatch):
    c = _run(_model(model), monkeypatch, None)
    nb = _run(_model(model), monkeypatch, "0")
    assert c["solver_stats"]["kernel"].startswith("generated (nonlinear network, C)")
    assert nb["solver_stats"]["kernel"].startswith("generated (nonlinear network)")
    assert "C" not in nb["solver_stats"]["kernel"].split("(")[1]
    # the same expressions; only round-off differs (the C Newton step's 2x2 elimination is not LAPACK's):
    # the step sequence may differ by a few steps, the results by round-off
    assert abs(c["solver_stats"]["nfev"] - nb["solver_stats"]["nfev"]) <= 1e-3 * nb["solver_stats"]["nfev"]
    for k in KEYS:
        assert c[k] == pytest.approx(nb[k], rel=1e-11), k
    assert abs(c["energy_balance_residual"] - nb["energy_balance_residual"]) <= 1e-12 * abs(nb["dissipated_energy"])


def test_a_failing_compiler_falls_back_to_numba_and_says_so(monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(csample, "_SAID", [])
    monkeypatch.setattr(csample, "_LOADED", {})
    broken = tmp_path / "cc"
    broken.write_text("#!/bin/sh\necho 'cc: internal error' >&2\nexit 1\n")
    broken.chmod(0o755)
    monkeypatch.setenv("SPRINGNET_CACHE", str(tmp_path / "cache"))
    s = _run(_model("two_nodes"), monkeypatch, str(broken))
    err = capsys.readouterr().err
    assert err.count("warning: the C compiler") == 1 and "cc: internal error" in err and "numba" in err
    assert s["solver_stats"]["kernel"] == "generated (nonlinear network)"
    assert s["steady_state"] is not None and s["amplitude"] > 0


def test_no_compiler_is_none():
    import os
    old = os.environ.get("SPRINGNET_CC")
    try:
        os.environ["SPRINGNET_CC"] = "0"
        assert csample.compiler() is None
        os.environ["SPRINGNET_CC"] = "no-such-compiler-anywhere"
        assert csample.compiler() is None
    finally:
        if old is None:
            os.environ.pop("SPRINGNET_CC", None)
        else:
            os.environ["SPRINGNET_CC"] = old


def test_a_compiler_that_is_not_there_is_said(monkeypatch, capsys):
    monkeypatch.setattr(csample, "_SAID", [])
    monkeypatch.setenv("SPRINGNET_CC", "no-such-compiler-anywhere")
    assert csample.entry_points("int x;") is None
    err = capsys.readouterr().err
    assert err.count("warning: SPRINGNET_CC='no-such-compiler-anywhere' is no command") == 1 and "numba" in err
    monkeypatch.setenv("SPRINGNET_CC", "0")                  # asked for no compiler: nothing to say
    monkeypatch.setattr(csample, "_SAID", [])
    assert csample.entry_points("int x;") is None and capsys.readouterr().err == ""
