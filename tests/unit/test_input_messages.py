"""Input messages and what the loader reads (issues 17 and 18): bare numbers implausible for their key warn,
show prints a static law's force, custom elements take name:, a driven mode too fast to resolve is named as
the cause of a work bound (not the sample)."""
import json
import math
import re
from pathlib import Path

import pytest

import springnet
from springnet.errors import SpringnetError
from helpers import run_cli

DOC = Path(__file__).resolve().parents[2] / "docs" / "format.md"


# ------------------------------------------------------------------ bare numbers (issue 17, 9)
SLS_BARE = """name: bare
parameters: {k_e: 7.5 N/m, k: 2e7, c: 5e-5 N*s/m}
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
experiment: {type: relaxation, displacement: -5 nm, duration: 7200, points: 11}
"""


def test_implausible_bare_numbers_warn_once_each_on_stderr_and_in_the_summary(tmp_path):
    path = tmp_path / "bare.yaml"
    path.write_text(SLS_BARE)
    rc, out, err = run_cli("simulate", path, "--out", tmp_path / "out")
    assert rc == 0, err
    lines = err.splitlines()
    assert len(lines) == 2 and all(line.startswith("warning: ") for line in lines), err
    assert lines[0].startswith(f"warning: {path}:2: k = 2e7 is read as 2e7 N/m (a bare number is SI), beyond 1e6 N/m:")
    assert lines[1].startswith(f"warning: {path}:7: experiment relaxation: duration = 7200 is read as 7200 s "
                               "(a bare number is SI), beyond 1 h: write the unit meant, e.g. '7200 us'")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["warnings"] == [line[len("warning: "):] for line in lines]


def test_numbers_with_units_or_plausible_bare_numbers_do_not_warn(tmp_path):
    path = tmp_path / "fine.yaml"
    path.write_text(SLS_BARE.replace("k: 2e7,", "k: 2e7 N/m,").replace("duration: 7200,", "duration: 7200 s,"))
    rc, out, err = run_cli("simulate", path, "--out", tmp_path / "out")
    assert (rc, err) == (0, "")
    assert json.loads((tmp_path / "out" / "summary.json").read_text()).get("warnings", []) == []


@pytest.mark.parametrize("block, warned", [
    ({"z_c": 80}, "z_c = 80 is read as 80 m (a bare number is SI), beyond 1 mm: write the unit meant, e.g. '80 nm'"),
    ({"z_c": 2e-5}, "beyond 100 x A_01 = 10 µm"),
    ({"z_c": "80 nm", "cantilever": {"free_amplitude": 0.01}}, "free_amplitude = 0.01 is read as 0.01 m"),
    ({"z_c": "80 nm", "cantilever": {"k": 4e6}}, "k = 4000000.0 is read as 4000000.0 N/m"),
    ({"z_c": 8e-8}, None),
    ({"z_c": "80 m"}, None),
])
def test_a_tapping_block_is_checked_against_the_rules(block, warned):
    from springnet.experiments.base import REGISTRY, parse_checked
    from springnet.io.model import _to_linedict
    _, warnings = parse_checked(REGISTRY["tapping"], _to_linedict({"type": "tapping", **block}), "scene.yaml")
    if warned is None:
        assert warnings == []
    else:
        assert len(warnings) == 1 and warned in warnings[0], warnings
        assert warnings[0].startswith("scene.yaml: experiment ")


def test_an_approach_grid_and_a_ramp_are_checked_too():
    from springnet.experiments.base import REGISTRY, parse_checked
    from springnet.io.model import _to_linedict
    _, warned = parse_checked(REGISTRY["approach"], _to_linedict(
        {"type": "approach", "z_c": {"from": 0.002, "to": "10 nm", "step": "1 um"}}), "a.yaml")
    assert len(warned) == 1 and "experiment approach z_c: from = 0.002 is read as 0.002 m" in warned[0]
    _, warned = parse_checked(REGISTRY["ramp"], _to_linedict({"type": "ramp", "from": 0.003, "to": "-5 nm", "velocity": "1 mm/s"}), "r.yaml")
    assert len(warned) == 1 and "from = 0.003 is read as 0.003 m" in warned[0]


def test_the_rules_are_listed_in_format_md():
    """Each rule of io.units.PLAUSIBLE is a row of docs/format.md's table: its keys, its bound and its
    suggested unit."""
    from springnet.io.units import PLAUSIBLE
    text = DOC.read_text(encoding="utf-8")
    section = text[text.index("## Quantities and units"):text.index("## Model files")]
    rows = [line for line in section.splitlines() if line.startswith("| a ") and "implausible" not in line]
    assert len(rows) == len(PLAUSIBLE), rows
    for (unit, keys, _limit, said, per_a01, meant), row in zip(PLAUSIBLE, rows):
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert all(re.search(rf"[`.]{k}`", cells[0]) for k in keys or ()), (keys, row)
        assert (unit in cells[0]) if keys is None else True, row
        assert cells[1] == said and cells[3] == meant, row
        assert (f"{per_a01:g} × A_01" in cells[2]) if per_a01 else cells[2] == "—", row


def test_implausible_only_judges_bare_numbers():
    from springnet.io.units import implausible
    assert implausible("z_c", "80 m", "m", 80.0) is None
    assert implausible("z_c", True, "m", 1.0) is None
    assert "beyond 1 mm" in implausible("z_c", "80", "m", 80.0)
    assert implausible("R", 80, "m", 80.0) is None               # no rule for a tip radius


# ------------------------------------------------------------------ custom takes name: (issue 17, docs)
def test_a_custom_element_takes_a_name_and_nothing_else():
    m = springnet.loads("parameters: {k: 5 N/m}\nelements:\n"
                        "  - {type: custom, name: cubic, between: [surface, ground], force: 'k*e'}\n")
    assert m.network.elements[0].label == "cubic"
    with pytest.raises(SpringnetError) as err:
        springnet.loads("parameters: {k: 5 N/m}\nelements:\n"
                        "  - {type: custom, between: [surface, ground], force: 'k*e', k: k}\n")
    assert "unknown key 'k'" in str(err.value) and "(custom takes: force)" in str(err.value)
    doc = DOC.read_text(encoding="utf-8")
    assert "takes `force`\nand no other key" not in doc and "`custom` takes `force`\nand, as every element" in doc


# ------------------------------------------------------------------ show prints a static law (issue 17, docs)
def test_show_prints_a_static_law_with_its_values():
    from springnet.io.units import quantity
    rc, out, err = run_cli("show", "dmt_garcia")
    assert rc == 0, err
    law = out[out.index("law ("):]
    assert "contact (g < 0): F = 4*E_star*sqrt(R)*delta**(3/2)/3 - sqrt(R)*sqrt(delta)*eta*v" in law
    assert "free (g > 0):    F = 0" in law
    p = {k: quantity(v, None) for k, v in springnet.load("dmt_garcia").spec.parameters.items()}
    Es = 1 / ((1 - p["nu_tip"] ** 2) / p["E_tip"] + (1 - p["nu_sample"] ** 2) / p["E_sample"])
    coefficient = float(re.search(r"\+ ([0-9.e+]+)\*delta\*\*1\.5", law).group(1))
    assert math.isclose(coefficient, 4 / 3 * Es * math.sqrt(p["R"]), rel_tol=1e-5)
    damping = float(re.search(r"= -([0-9.e+-]+)\*delta\*\*0\.5\*v", law).group(1))
    assert math.isclose(damping, p["eta"] * math.sqrt(p["R"]), rel_tol=1e-5)
    assert f"= {Es / 1e9:.6g} GPa" in law
    rc, out, err = run_cli("show", "dmt_gotsmann")
    assert "free (g > 0):    F = -gamma0*v*exp((-a0 - g)/z0)" in out


# ------------------------------------------------------------------ a work bound names its cause (issue 18)
def _machine(cantilever):
    from springnet.afm.tiprun import TipRun
    from springnet.experiments.base import REGISTRY
    from springnet.io.model import _to_linedict
    p = REGISTRY["tapping"].parse(_to_linedict({"type": "tapping", "z_c": "200 nm", "cantilever": cantilever}))
    run = TipRun(springnet.load("sls"), p["cantilever"], p["tip"], p["solver"], p["steady"], p["samples_per_period"])
    return run._machine(200e-9)


def test_a_fast_driven_mode_is_the_cause_not_the_sample():
    m = _machine({"frequency_ratios": [1, 1e4], "Q": [100, 200], "free_amplitude": ["100 nm", "2 nm"]})
    cause, advice, key = m.why_stiff("free")
    assert "mode 2 is driven at 7.5e+08 Hz, 1e+04 oscillations per drive period" in cause
    assert "does not touch the sample" in cause and "sample is too stiff" not in cause
    assert key == "cantilever.frequency_ratios" and "frequency_ratios[1]" in advice
    plain = _machine({"Q": [100, 200]})
    assert plain.why_stiff("contact")[0] == "the sample is too stiff there for this method"
    assert "the tip is not in contact" in plain.why_stiff("free")[0]


def test_the_work_bound_of_a_fast_driven_mode_says_so_at_its_line(tmp_path):
    scene = tmp_path / "bimodal.yaml"
    scene.write_text("model: sls\nexperiment:\n  type: tapping\n  z_c: 200 nm\n"
                     "  cantilever:\n    Q: [100, 200]\n    frequency_ratios: [1, 1e4]\n"
                     "    free_amplitude: [100 nm, 2 nm]\n  solver: {max_steps_per_period: 2000}\n")
    rc, out, err = run_cli("simulate", scene, "--out", tmp_path / "out", "--quiet")
    assert rc == 2, err
    assert err.startswith(f"error: {scene}:7: experiment tapping: "), err
    assert "mode 2 is driven at 7.5e+08 Hz" in err and "sample is too stiff" not in err
