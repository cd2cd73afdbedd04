"""A fixed corpus of custom force laws at the edges of their domain, each through ``springnet simulate`` with the
fuzzer's harness (fuzz_helpers: its time bound and judge), where the fuzzer's mutants met them rarely: every
case was an internal error (exit 3) that the fuzzer's list of known bugs used to excuse.

* a law singular at zero extension (``b/e``, ``log(e/g)``, ``sqrt(e/g)``) where a node held by springs only
  needs its stiffness at rest: refused when the equations are derived;
* ``Heaviside`` and ``sign``, whose derivative (DiracDelta, in a Jacobian) reached the code printers: it is 0
  wherever it is defined, and the runs succeed;
* a constant beyond double precision folded by sympy (``k**2`` of k = 1e300) printed as ``inf``, a name the
  generated code did not know: now ``math.inf``, and the run ends with one clear error;
* a law that leaves its domain during a run, on the scipy backend: where CPython's arithmetic raises (``math.log``
  of a negative number, a division by zero) at a phase start, or where an implicit method (Radau) factors a
  Jacobian of inf entries: one clear error;
* a spring-only node whose equation changes sign at a pole of the law, not at a root: no solution, said.

The scipy backend is named where a case is about it; nothing here compiles a numba kernel."""
from __future__ import annotations

import re

import pytest
import yaml

import fuzz_helpers as fh

pytestmark = pytest.mark.fuzz

SCIPY = {"backend": "scipy"}
RELAXATION = {"type": "relaxation", "displacement": "-50 nm", "duration": "100 us", "points": 50}
CREEP = {"type": "creep", "force": "-35 nN", "duration": "30 us", "points": 50}
TAPPING = {"type": "tapping", "z_c": "80 nm", "solver": SCIPY, "steady": {"max_periods": 30}}
RADAU = {**TAPPING, "z_c": "20 nm", "solver": {**SCIPY, "method": "Radau"}}
APPROACH = {"type": "approach", "z_c": {"from": "100 nm", "to": "95 nm", "step": "5 nm"}, "retract": False,
            "cantilever": {"Q": [100]}, "solver": SCIPY}
RAMP = {"type": "ramp", "from": "10 nm", "to": "-3 nm", "points": 50}
SLS = [{"type": "spring", "between": ["surface", "ground"], "k": "k_e"},
       {"type": "spring", "between": ["surface", "n1"], "k": "k"},
       {"type": "dashpot", "between": ["n1", "ground"], "c": "c"}]
PARAMETERS = {"k_e": 7.5, "k": 7.5, "c": 5e-5, "a": 5.0, "b": 1e-18, "g": 1e-9}


def scene(law, experiment, where="surface"):
    """The SLS with a custom element of ``law``: between the surface and ground (``where`` "surface", beside
    the springs), between n1 and ground ("n1": beside the dashpot, a node with a rate), or in place of the
    spring k between the surface and n1 ("series")."""
    if where == "series":
        elements = [SLS[0], {"type": "custom", "between": ["surface", "n1"], "force": law}, SLS[2]]
    else:
        elements = SLS + [{"type": "custom", "between": [where, "ground"], "force": law}]
    return yaml.safe_dump({"name": "law", "parameters": PARAMETERS, "elements": elements,
                           "experiment": experiment}, sort_keys=False)


SINGULAR = "have no finite stiffness at rest"
DOMAIN = "cannot be evaluated at t = "
NON_FINITE = re.escape("the equations give a non-finite value (a force law overflows, or leaves its domain)")
# (label, scene text, --set values, expected kind, what the error line says: a regular expression)
CASES = [
    ("b/e in creep", scene("b/e", CREEP), [], "clean error", SINGULAR),
    ("log(e/g) in tapping", scene("a*g*log(e/g)", TAPPING), [], "clean error", SINGULAR),
    ("sqrt(e/g) in creep", scene("a*g*sqrt(e/g)", CREEP), [], "clean error", SINGULAR),
    ("Heaviside in creep", scene("Heaviside(-e)*a*e", CREEP), [], "success", ""),
    ("sign in creep", scene("sign(e)*a*e", CREEP), [], "success", ""),
    ("Heaviside in tapping", scene("Heaviside(-e)*a*e", TAPPING), [], "success", ""),
    ("sign in tapping", scene("sign(e)*a*e", TAPPING), [], "success", ""),
    ("snls k = 1e300: k**2 beyond double precision", "model: snls\nexperiment: {type: tapping, z_c: 80 nm, "
     "solver: {backend: scipy}, steady: {max_periods: 30}}\n", ["k=1e300"], "clean error", "a non-finite value"),
    ("a division by zero at the start", scene("b*Max(e, 1e-300*g)**-3*g**2", TAPPING), [], "clean error",
     DOMAIN),
    ("log(e/g) beside a dashpot at rest, tapping", scene("a*g*log(e/g)", TAPPING, "n1"), [], "clean error",
     DOMAIN + re.escape("0 s (math domain error)")),
    ("log(e/g) beside a dashpot at rest, approach", scene("a*g*log(e/g)", APPROACH, "n1"), [], "clean error",
     DOMAIN + re.escape("0 s (math domain error)")),
    ("log(e/g) beside a dashpot at rest, ramp (Radau)", scene("a*g*log(e/g)", RAMP, "n1"), [], "clean error",
     NON_FINITE),
    ("b/(e + g) in series, ramp: a sign change at a pole", scene("b/(e + g)", RAMP, "series"), [], "clean error",
     "the algebraic node equations of phase free have no solution|" + NON_FINITE),
    ("log(1 + e/g) beside a dashpot, relaxation (Radau)", scene("a*g*log(1 + e/g)", RELAXATION, "n1"), [],
     "clean error", NON_FINITE),
    ("log(1 + e/g) beside a dashpot, creep (Radau)", scene("a*g*log(1 + e/g)", {**CREEP, "force": "-350 nN"}, "n1"),
     [], "clean error", NON_FINITE),
    ("log(1 + e/g), tapping with Radau", scene("a*g*log(1 + e/g)", RADAU), [], "clean error", NON_FINITE),
]


@pytest.mark.parametrize("label, text, sets, expected, says", CASES, ids=[c[0] for c in CASES])
def test_law(label, text, sets, expected, says, tmp_path):
    path = tmp_path / "law.yaml"
    path.write_text(text)
    out = tmp_path / "out"
    o = fh.run_cli(["simulate", path.name, "--out", out, "--workers", "1", "--quiet",
                    *[a for s in sets for a in ("--set", s)]], cwd=tmp_path, seconds=60)
    # and no Python warning (a real run prints it around the one line); not yet for a ramp, whose functions
    # of the network (afm/ramp.py) are evaluated outside numpy's errstate (a log(0) at rest warns)
    fh.expect(f"law corpus: {label}", o, expected, mutant_text=text, mutant_path=path,
              reproducers=tmp_path / "fuzz-reproducers", strict_warnings="ramp" not in label)
    if expected == "clean error":
        line = o.stderr.splitlines()[-1]
        assert re.search(says, line), line
