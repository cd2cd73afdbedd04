"""The compiled path against the reference (solve_ivp) path, shooting against brute force, and
sweeps: resume after an interruption and dask against local workers (issue: fast path)."""
import json

import numpy as np
import pytest

import springnet

PRESETS = ["maxwell", "kelvin_voigt", "sls", "wiechert", "nafion", "snls", "dmt_garcia", "dmt_gotsmann",
           "burgers", "generalized_maxwell"]
KEYS = ["amplitude", "phase_deg", "dissipated_energy", "dashpot_dissipation", "vdw_work", "contact_fraction",
        "max_force", "max_indentation"]


def fixed_window_tapping(model, backend, periods=20, rtol=1e-10, Q=(30.0,), z_c="80 nm"):
    """The same finite run on both paths: brute force from the free oscillation, observables of the
    last 10 periods (no steady-state claim), so the comparison is of integrators, not of criteria."""
    return model.tapping(z_c=z_c, cantilever={"Q": list(Q)},
                         steady={"method": "brute", "window": 10, "max_periods": periods, "tol": 1e-30},
                         solver={"backend": backend, "rtol": rtol}).summary


@pytest.mark.parametrize("name", PRESETS)
def test_compiled_matches_reference_tapping(name):
    m = springnet.load(name)
    ref = fixed_window_tapping(m, "scipy")
    fast = fixed_window_tapping(m, "compiled")
    assert fast["solver_stats"]["backend"] == "compiled" and ref["solver_stats"]["backend"] == "scipy"
    for k in KEYS:
        scale = max(abs(ref[k]), 1e-3 * abs(ref["dissipated_energy"]) if "energy" in k or "work" in k
                    or "dissipation" in k else 1e-30)
        assert abs(fast[k] - ref[k]) <= 1e-6 * scale + 1e-30, (name, k, fast[k], ref[k])


def test_compiled_matches_reference_three_modes():
    m = springnet.load("sls")
    ref = fixed_window_tapping(m, "scipy", periods=10, Q=(220, 450, 750))
    fast = fixed_window_tapping(m, "compiled", periods=10, Q=(220, 450, 750))
    for k in ("amplitude", "phase_deg", "dissipated_energy", "max_force"):
        assert abs(fast[k] - ref[k]) <= 1e-6 * abs(ref[k]), (k, fast[k], ref[k])


@pytest.mark.parametrize("name", ["maxwell", "sls", "kelvin_voigt", "snls"])
def test_compiled_matches_reference_prescribed(name):
    m = springnet.load(name)
    exp = {"type": "prescribed", "z_c": "80 nm", "amplitude": "100 nm", "frequency": "25 kHz", "cycles": 2,
           "solver": {"rtol": 1e-10}}
    ref = m.run(dict(exp, solver={"backend": "scipy", "rtol": 1e-10})).summary
    fast = m.run(dict(exp, solver={"backend": "compiled", "rtol": 1e-10})).summary
    for k in ("dissipated_energy", "dashpot_dissipation", "vdw_work", "max_force", "max_indentation"):
        assert abs(fast[k] - ref[k]) <= 1e-6 * max(abs(ref[k]), 1e-3 * abs(ref["dissipated_energy"])), (k, fast[k], ref[k])
    assert len(fast["taps"]) == len(ref["taps"])


def test_shooting_agrees_with_brute_force():
    m = springnet.load("sls")
    common = {"z_c": "80 nm", "cantilever": {"Q": [60.0]}, "solver": {"rtol": 1e-10}}
    brute = m.tapping(steady={"method": "brute", "tol": 1e-9, "window": 20}, **common).summary
    shot = m.tapping(steady={"method": "shooting", "tol": 1e-9}, **common).summary
    assert brute["steady_state"] and shot["steady_state"]
    assert shot["shooting"]["converged"]
    for k in ("amplitude", "phase_deg"):
        assert abs(shot[k] - brute[k]) <= 1e-7 * abs(brute[k]), (k, shot[k], brute[k])
    for k in ("dissipated_energy", "dashpot_dissipation", "vdw_work"):
        assert abs(shot[k] - brute[k]) <= 1e-6 * abs(brute["dissipated_energy"]), (k, shot[k], brute[k])
    # the point of shooting: far fewer periods than brute force
    assert shot["periods"] * 3 <= brute["periods"], (shot["periods"], brute["periods"])


SWEEP = {"type": "sweep", "base": {"type": "tapping", "z_c": "80 nm", "cantilever": {"Q": [40.0]}},
         "vary": {"f0": ["60 kHz", "90 kHz"], "setpoint": [0.5, 0.7, 0.85]}}


def _csv(path):
    return path.read_text()


class _StopAfterTwo:
    """A sweep's progress bar that interrupts it (as SIGINT would) once two points are done."""
    done = 0

    def update(self, n):
        self.done += n
        if self.done >= 2:
            raise KeyboardInterrupt("sweep interrupted (test)")

    def close(self):
        pass


def test_interrupted_sweep_resumes_to_the_same_csv(tmp_path, monkeypatch):
    from springnet.experiments import sweep
    m = springnet.load("sls")
    whole = m.run(SWEEP, store=tmp_path / "whole")
    whole.save(tmp_path / "whole_out")
    with monkeypatch.context() as patch, pytest.raises(KeyboardInterrupt):
        patch.setattr(sweep, "_progress", lambda total, done, progress: _StopAfterTwo())
        springnet.load("sls").sweep(base=SWEEP["base"], vary=SWEEP["vary"], store=tmp_path / "part")
    stored = list((tmp_path / "part").glob("point-*.json"))
    assert len(stored) == 2
    resumed = springnet.load("sls").run(SWEEP, store=tmp_path / "part")
    assert resumed.summary["resumed_points"] == 2 and resumed.summary["computed_points"] == 4
    resumed.save(tmp_path / "part_out")
    assert _csv(tmp_path / "part_out" / "sweep.csv") == _csv(tmp_path / "whole_out" / "sweep.csv")
    rows = whole.summary["runs"]
    assert max(abs(r["setpoint"] - r["setpoint_target"]) for r in rows) < 1e-5


def test_dask_gives_the_same_results_as_local_workers():
    distributed = pytest.importorskip("distributed")
    m = springnet.load("sls")
    local = m.run(SWEEP, workers=2)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        remote = m.run(SWEEP, scheduler=client)
    assert "dask" in remote.summary["parallel"] and "local processes" in local.summary["parallel"]
    a = json.dumps(local.summary["runs"], sort_keys=True)
    b = json.dumps(remote.summary["runs"], sort_keys=True)
    assert a == b


def test_a_new_dask_worker_compiles_nothing(tmp_path):
    """Issue 21, goal 6: a dask worker that has never run springnet, with a kernel cache of its own (empty),
    runs its first tapping point on the package's compiled kernels: nothing is compiled (no compile notice),
    and its kernel cache holds no kernel afterwards, only the derived scene."""
    distributed = pytest.importorskip("distributed")

    def first_point():
        from springnet import progress
        said = []
        progress.say = said.append
        import springnet
        r = springnet.load("sls").tapping(z_c="80 nm", steady={"method": "brute", "max_periods": 5, "min_periods": 5})
        return said, r.summary["solver_stats"]["kernel"]

    cache = tmp_path / "worker-cache"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                                  env={"SPRINGNET_CACHE": str(cache)}) as cluster, distributed.Client(cluster) as client:
        said, kernel = client.submit(first_point, pure=False).result(timeout=600)
    assert kernel.startswith("generic")
    assert not [s for s in said if "compiling" in s], said
    kept = sorted(p.relative_to(cache).as_posix() for p in cache.rglob("*") if p.is_file())
    assert kept and all(k.startswith("derived/") or k == ".last-prune" for k in kept), kept
