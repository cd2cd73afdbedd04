"""AFM fits: a Kelvin-Voigt sample's k and c from the dissipated energy and the phase vs setpoint at one
drive frequency. There is no closed form of a tapping run: the data are springnet's own tapping runs at
the true values with tighter tolerances (solver.rtol 1e-11, steady.tol 1e-10) than the fit's (1e-9, 1e-7),
stored in data/kv_afm_setpoint.csv (a slow test recomputes them); the tapping engine itself is checked
against independent references in tests/reference."""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import springnet
from fit_helpers import record

EV = 1.602176634e-19
BASE = {"type": "tapping", "cantilever": {"k": "4 N/m", "f0": "75 kHz", "Q": [220], "free_amplitude": "100 nm"}}
SETPOINTS = [0.5, 0.65, 0.8]
TRUE = {"k": 7.5, "c": 1e-6}


DATA = Path(__file__).resolve().parent / "data" / "kv_afm_setpoint.csv"


def afm_rows():
    """The data of DATA, computed: springnet's tapping runs of the Kelvin-Voigt at the true values, with
    tighter tolerances than the fit's."""
    model = springnet.load("kelvin_voigt", set=TRUE)
    base = dict(BASE, solver={"rtol": 1e-11}, steady={"tol": 1e-10})
    s = model.run({"type": "sweep", "base": base, "vary": {"setpoint": SETPOINTS}}, workers=1)
    rows = sorted(s.summary["runs"], key=lambda r: r["setpoint_target"])
    assert all(r["steady_state"] for r in rows)
    return {"setpoint": [r["setpoint_target"] for r in rows],
            "dissipated_energy [eV]": [r["dissipated_energy"] / EV for r in rows],
            "phase_deg [deg]": [r["phase_deg"] for r in rows]}


PROVENANCE = ("Kelvin-Voigt k = 7.5 N/m, c = 1e-6 N*s/m; cantilever 4 N/m, 75 kHz, Q 220, A01 100 nm, one mode\n"
              "springnet tapping runs at solver.rtol 1e-11, steady.tol 1e-10, no noise "
              "(tests/fit/test_afm.py: afm_rows; test_stored_afm_data_is_what_springnet_computes checks it)")


@pytest.mark.slow
def test_stored_afm_data_is_what_springnet_computes(tmp_path):
    """DATA was written by afm_rows (write_csv(DATA, afm_rows(), PROVENANCE)); it still agrees."""
    from springnet.io.columns import read_table
    fresh = afm_rows()
    stored = read_table(DATA)
    assert np.array_equal(stored.column("setpoint", ""), fresh["setpoint"])
    assert np.allclose(stored.column("dissipated_energy", "J"), np.array(fresh["dissipated_energy [eV]"]) * EV,
                       rtol=1e-6, atol=0)
    assert np.allclose(stored.column("phase_deg", "deg"), fresh["phase_deg [deg]"], rtol=1e-6, atol=0)


def test_kelvin_voigt_k_and_c_from_dissipation_and_phase_vs_setpoint(tmp_path):
    """From a start 20 % off, k and c recovered to 1e-5, with finite differences in 2 worker processes; the
    fit file, the CLI and fitted_model.yaml (a sweep over the data's setpoints) as a user runs them."""
    shutil.copy(DATA, tmp_path / "afm.csv")
    (tmp_path / "afm.yaml").write_text(
        "model: kelvin_voigt\n"
        "fit:\n"
        "  free: {k: [1 N/m, 50 N/m], c: [1e-7 N*s/m, 1e-5 N*s/m]}\n"
        "  start: {k: 6 N/m, c: 1.2e-6 N*s/m}\n"
        "  data:\n"
        "    - file: afm.csv\n"
        "      experiment:\n"
        "        type: sweep\n"
        "        base: {type: tapping, cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220], free_amplitude: 100 nm}}\n")
    from springnet.fitting.spec import load_fit_file
    from springnet.fitting.api import run_fit
    spec = load_fit_file(tmp_path / "afm.yaml")
    res = record("AFM: kelvin-voigt k, c from E_ts and phase vs setpoint", run_fit(spec, workers=2))
    assert res.converged, res.summary["reason"]
    for name, v in TRUE.items():
        # noise-free data: k and c come back to the model's own accuracy (its tapping runs converge to
        # steady.tol 1e-7, solver.rtol 1e-9): measured 2e-8 off, standard errors 3e-7 (k) and 4e-7 (c)
        p = res.summary["parameters"][name]
        assert res.values[name] == pytest.approx(v, rel=1e-5), name
        assert p["interval_95"][0] < v < p["interval_95"][1], (name, p)
        assert p["relative_standard_error"] < 1e-5, (name, p)
        assert p["identifiable"]
    assert res.summary["jacobian"].startswith("finite differences")
    assert res.summary["evaluations"]["model_runs"] > 0
    assert res.summary["data"][0]["observables"] == ["dissipated_energy", "phase_deg"]
    assert res.summary["data"][0]["units"]["dissipated_energy"] == "J"
    text = res.model_yaml()
    assert "type: sweep" in text and "setpoint: [0.5, 0.65, 0.8]" in text
