"""The reference scenes of tests/reference/ (computed independently of springnet at rtol 1e-12; see
tests/reference/README.md): amplitude and phase within 1e-5 relative, energies within 1e-4."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from tapping_helpers import rel, report, run_cached, with_backend
import springnet

REF = Path(__file__).resolve().parents[1] / "reference"
CASES = ["tap_public_sls_fig3b", "tap_public_snls_z70"]
# springnet summary name -> reference outputs name
TIGHT = {"amplitude": "amplitude", "phase_deg": "phase_deg", "setpoint": "setpoint"}
ENERGIES = {"dissipated_energy": "dissipated_energy", "dashpot_dissipation": "dashpot_dissipation",
            "vdw_work": "vdw_surface_work", "cleveland_dissipation": "cleveland_dissipation",
            "virial": "virial", "virial_estimate": "virial_obs"}
OTHERS = {"contact_fraction": "contact_fraction", "max_force": "max_force", "max_reaction": "max_reaction",
          "max_indentation": "max_indentation"}


def _run(case):
    path = REF / f"{case}.yaml"
    exp = springnet.load(str(path)).spec.experiment
    return run_cached(str(path), with_backend(dict(exp))).summary, json.loads((REF / f"{case}.json").read_text())["outputs"]


@pytest.mark.parametrize("case", CASES)
def test_reference_amplitude_phase_energies(case):
    s, ref = _run(case)
    assert s["steady_state"] is True
    lines = []
    bad = []
    for group, tol in ((TIGHT, 1e-5), (ENERGIES, 1e-4)):
        for mine, theirs in group.items():
            d = rel(s[mine], ref[theirs])
            lines.append(f"{mine} {d:.1e}")
            if not d < tol:
                bad.append(f"{mine}: springnet {s[mine]!r} reference {ref[theirs]!r} rel {d:.3g} > {tol:g}")
    report(f"reference {case}: " + ", ".join(lines) + f" (periods {s['periods']})")
    assert not bad, "; ".join(bad)


@pytest.mark.parametrize("case", CASES)
def test_reference_contact_observables(case):
    """Contact fraction and the peaks (the reference's sampled/refined values), to 1e-4."""
    s, ref = _run(case)
    bad = [f"{mine}: springnet {s[mine]!r} reference {ref[theirs]!r} rel {rel(s[mine], ref[theirs]):.3g}"
           for mine, theirs in OTHERS.items() if not rel(s[mine], ref[theirs]) < 1e-4]
    report(f"reference {case} peaks: " + ", ".join(f"{m} {rel(s[m], ref[t]):.1e}" for m, t in OTHERS.items()))
    assert not bad, "; ".join(bad)
