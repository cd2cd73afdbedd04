"""The compiled integrators are ordinary Python (issue 21): with NUMBA_DISABLE_JIT=1 the same modules run as
plain Python -- the integrator's ``advance`` a plain function, the sample's functions called through the
layout's registry instead of addresses (solver.kernel_api) -- so a traceback or a coverage report reaches
every line. A short tapping run of sls on the compiled backend, in a process without the JIT and in one
with it: the same steps, the same observables (to 1e-12 relative)."""
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

CHILD = textwrap.dedent("""
    import json
    import types

    import springnet
    from springnet.solver import generic, kernel_api, kernels

    r = springnet.load("sls").tapping(z_c="80 nm", cantilever={"Q": [30]},
                                      steady={"method": "brute", "max_periods": 3, "window": 1},
                                      solver={"backend": "compiled", "method": "DOP853"}, samples_per_period=50)
    s = r.summary
    advance = kernels.integrator("DOP853")["advance"]
    print(json.dumps({
        "disabled": kernel_api.DISABLED,
        "advance_is_plain": isinstance(advance, types.FunctionType),
        "rhs_is_plain": isinstance(generic.rhs_ph, types.FunctionType),
        "registered": any(f is generic.rhs_ph for f in kernel_api._PY),
        "summary": {k: s[k] for k in ("amplitude", "phase_deg", "dissipated_energy", "max_force", "max_indentation",
                                      "events", "periods")},
        "stats": {k: s["solver_stats"][k] for k in ("backend", "kernel", "method", "nfev", "steps")},
    }))
""")


def _run(jit: bool) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_DISABLE_JIT"}
    env["PYTHONPATH"] = str(REPO)
    env["MPLBACKEND"] = "Agg"
    if not jit:
        env["NUMBA_DISABLE_JIT"] = "1"
    proc = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, timeout=240, env=env,
                          cwd=REPO)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_the_integrator_runs_as_plain_python_and_agrees_with_its_compiled_self():
    plain, jitted = _run(jit=False), _run(jit=True)
    # without the JIT: plain functions all the way down, the sample called through the registry
    assert plain["disabled"] and plain["advance_is_plain"] and plain["rhs_is_plain"] and plain["registered"], plain
    # with it: compiled (numba dispatchers), the sample called by address
    assert not jitted["disabled"] and not jitted["advance_is_plain"] and not jitted["rhs_is_plain"], jitted
    assert not jitted["registered"]
    assert plain["stats"]["backend"] == jitted["stats"]["backend"] == "compiled"
    assert plain["stats"]["method"] == jitted["stats"]["method"] == "DOP853"
    assert plain["stats"]["kernel"].startswith("generic")
    # the same steps, the same events, the same observables
    for k in ("nfev", "steps"):
        assert plain["stats"][k] == jitted["stats"][k], (k, plain["stats"][k], jitted["stats"][k])
    for k in ("events", "periods"):
        assert plain["summary"][k] == jitted["summary"][k], k
    for k in ("amplitude", "phase_deg", "dissipated_energy", "max_force", "max_indentation"):
        a, b = plain["summary"][k], jitted["summary"][k]
        assert abs(a - b) <= 1e-12 * abs(b), (k, a, b)
    assert plain["summary"]["events"] > 0           # the run went through contact and release
