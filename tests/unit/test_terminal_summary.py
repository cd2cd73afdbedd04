"""Issues 17.14 and 17.15: the terminal summary prints 4 significant digits, more where two different values
would print alike, and every term of a balance, so that the printed terms add up to the printed total within
the printed digits."""
from __future__ import annotations

import json
import re

import pytest

from springnet.io.units import PREFIXES
from helpers import run_cli

BRIDGE = """name: bridge
parameters: {{k1: 2 N/m, k2: 1 N/m, k3: 1 N/m, k4: 2 N/m, c: 1e-7 N*s/m, k5: {k5}}}
elements:
  - {{type: spring, between: [surface, a], k: k1}}
  - {{type: spring, between: [surface, b], k: k2}}
  - {{type: spring, between: [a, ground], k: k3}}
  - {{type: spring, between: [b, ground], k: k4}}
  - {{type: spring, between: [a, b], k: k5}}
  - {{type: dashpot, between: [a, b], c: c}}
experiment: {{type: relaxation, displacement: -7.5 nm, t_step: 20 us, duration: 2 ms, points: 201}}
"""
FACTOR = {p: 10.0 ** k for k, p in PREFIXES.items() if p}
NUMBER = re.compile(r"^(-?\d+(?:\.(\d+))?)(?:e([-+]\d+))? ?(\S*)")


def run(tmp_path, name, text):
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    r = run_cli("simulate", path, "--out", tmp_path / name, "-q")
    assert r.returncode == 0, r
    return r.stdout, json.loads((tmp_path / name / "summary.json").read_text())


def printed(stdout):
    """{symbol or key: (value in SI, half a unit of its last printed digit, significant digits)}"""
    rows = {}
    for line in stdout.splitlines()[1:]:
        m = re.fullmatch(r"  +(\S+) += (.+?)(?:  +(\w+)(?:, the sum of:)?|  +the sum of:)?", line)
        if not m:
            continue
        n = NUMBER.match(m.group(2))
        if not n:
            continue
        mantissa, decimals, exponent, unit = n.groups()
        scale = 10.0 ** int(exponent or 0)
        prefix = unit[0] if len(unit) > 1 and unit[0] in FACTOR and unit[1:] in ("N", "J", "m", "s") else ""
        scale *= FACTOR.get(prefix, 1.0)
        digits = len(mantissa.lstrip("-").replace(".", "").lstrip("0"))
        rows[m.group(3) or m.group(1)] = (float(mantissa) * scale, 0.5 * 10.0 ** -len(decimals or "") * scale, digits)
    return rows


@pytest.mark.parametrize("k5", ["30 N/m", "3000 N/m"])
def test_values_that_differ_never_print_alike(tmp_path, k5):
    """30 N/m: 11.25 nN and 11.19 nN (main printed 11.2 nN twice); 3000 N/m: they agree to 4 digits and
    are printed with more."""
    stdout, s = run(tmp_path, "bridge", BRIDGE.format(k5=k5))
    rows = printed(stdout)
    (a, da, na), (b, db, nb) = rows["initial_force"], rows["final_force"]
    assert s["initial_force"] != s["final_force"]
    assert a != b, stdout
    assert abs(a - s["initial_force"]) <= da * (1 + 1e-9) and abs(b - s["final_force"]) <= db * (1 + 1e-9), stdout
    assert max(na, nb) >= 4, stdout


def test_the_ramp_prints_every_term_of_its_balance_and_they_add_up(tmp_path):
    stdout, s = run(tmp_path, "ramp", "model: sls\nexperiment: {type: ramp, from: 30 nm, to: -5 nm, "
                                      "velocity: 1 um/s}\n")
    rows = printed(stdout)
    terms = {"dashpot_dissipation", "vdw_work", "cantilever_damping", "jump_losses", "stored_energy_change",
             "energy_balance_residual"}
    assert terms <= set(rows), stdout
    total, dtotal, digits = rows["hysteresis_energy"]
    assert digits >= 4
    assert abs(sum(rows[t][0] for t in terms) - total) <= dtotal + sum(rows[t][1] for t in terms), stdout
    lines = stdout.splitlines()
    first = next(i for i, ln in enumerate(lines) if "hysteresis_energy" in ln)
    assert lines[first].endswith("the sum of:")
    assert all(lines[i].startswith("    ") for i in range(first + 1, first + 1 + len(terms))), stdout
