"""A sweep over a nonlinear model's own parameters compiles nothing after its first point (issue 21, goal 2):
every point's tip scene has the same generated code, the parameters being runtime entries of P
(springnet/afm/scene.py), so every point loads the one kernel module; and its results are those of the
same model loaded with the point's values. Units: SI (k in N/m, E_sample in Pa)."""
from __future__ import annotations

import pytest

import springnet
from tapping_helpers import run_cached, tapping_experiment

VALUES = {"parameters.k": ["6 N/m", "9 N/m"], "parameters.E_sample": ["2 GPa", "3 GPa"]}


def _base():
    return tapping_experiment(Q=[10], samples_per_period=50, steady={"window": 5, "min_periods": 10, "tol": 1e-6})


@pytest.fixture(scope="module")
def kernels(request):
    """The sweep's result and the sources of the compiled kernel modules its points asked for."""
    from springnet.solver import compiled
    asked = []
    original = compiled.load_module

    def recording(scene=None, source=None, fresh=False):
        asked.append(source)
        return original(scene=scene, source=source, fresh=fresh)

    mp = pytest.MonkeyPatch()
    mp.setattr(compiled, "load_module", recording)
    try:
        r = springnet.load("snls").sweep(base=_base(), vary=VALUES, workers=1)
    finally:
        mp.undo()
    return r, asked


def test_every_point_runs_on_one_kernel(kernels):
    r, asked = kernels
    runs = r.summary["runs"]
    assert len(runs) == 4 and all(row["steady_state"] for row in runs)
    if not asked:
        pytest.skip("the compiled backend is not in use (numba missing or the scipy backend pinned)")
    assert len(asked) >= 4 and len(set(asked)) == 1


def test_a_points_result_is_the_models_own(kernels):
    """The point k = 9 N/m, E_sample = 2 GPa against a tapping run of snls loaded with these values."""
    r, _ = kernels
    row = next(x for x in r.summary["runs"] if x["parameters.k"] == 9.0 and x["parameters.E_sample"] == 2e9)
    own = run_cached("snls", _base(), set={"k": "9 N/m", "E_sample": "2 GPa"}).summary
    for key in ("amplitude", "phase_deg", "dissipated_energy", "max_force"):
        assert row[key] == pytest.approx(own[key], rel=1e-9), key
