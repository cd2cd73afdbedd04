"""What the package declares is what it does (issue 20, "Dead code and declarations", and the leftovers of
issue 17-18): its dependencies are the packages it imports, its public API has no test hooks, a bare
number is checked in a sweep too, a quantity string is read as written or refused, a bound that ends a
run is named as it is, and a damaged cache is said once a run."""
import ast
import inspect
import math
import re
import sys
import time
from pathlib import Path

import pytest

import springnet
from springnet.errors import SpringnetError

REPO = Path(__file__).resolve().parents[2]
IMPORT_NAMES = {"pyyaml": "yaml"}          # a distribution whose module has another name


def _requirements(block):
    text = (REPO / "pyproject.toml").read_text()
    body = re.search(rf"^{block}\s*=\s*\[(.*?)\]\s*(?:#.*)?$", text, flags=re.M | re.S).group(1)
    return [re.match(r"[A-Za-z0-9_.-]+", r).group(0).lower() for r in re.findall(r'"([^"]+)"', body)]


def _imported_packages():
    out = set()
    for path in (REPO / "springnet").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                out |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                out.add(node.module.split(".")[0])
    return {m for m in out if m not in sys.stdlib_module_names and m != "springnet"}


def test_the_dependencies_are_what_the_package_imports():
    """main: networkx was a dependency that nothing in springnet imported (benchmarks/derive.py did)."""
    declared = {IMPORT_NAMES.get(d, d) for d in _requirements("dependencies")}
    from springnet.optional import EXTRAS
    optional = {module.split(".")[0] for module in EXTRAS} | {name.split(".")[0] for name, _ in EXTRAS.values()}
    imported = _imported_packages()
    assert declared - imported == set(), "declared, never imported"
    assert imported - declared - optional == set(), "imported, not declared"


def test_every_floor_is_one_the_floor_check_installs():
    """.ci/floors pins each >= floor to its release series: a requirement without one is refused there."""
    import subprocess
    out = subprocess.run([sys.executable, str(REPO / ".ci" / "floors.py")], capture_output=True, text=True,
                         timeout=60, check=True).stdout.split()
    pinned = [re.match(r"[A-Za-z0-9_.-]+", p).group(0).lower() for p in out]
    assert pinned == _requirements("dependencies") + _requirements("test")
    assert "numpy==1.23.*" in out and all(p.endswith(".*") for p in out)


def test_the_public_api_has_no_test_hooks():
    """main: Model.sweep(_interrupt_after=) (a test hook in the public signature)."""
    hooks = [f"Model.{name}({p})" for name, fn in inspect.getmembers(springnet.Model, inspect.isfunction)
             if not name.startswith("_") for p in inspect.signature(fn).parameters if p.startswith("_")]
    assert hooks == []


# ------------------------------------------------------------------ 8a: a sweep's bare numbers
def test_a_sweep_s_implausible_bare_numbers_are_said_at_their_line(tmp_path):
    """main: the PLAUSIBLE rules did not look at a sweep's base nor its vary values (z_c: 80 ran at 80 m)."""
    from springnet.experiments.base import REGISTRY, parse_checked
    from springnet.io.model import load_spec
    f = tmp_path / "s.yaml"
    f.write_text("name: s\nmodel: sls\nexperiment:\n  type: sweep\n"
                 "  base: {z_c: 80, cantilever: {free_amplitude: 0.01}}\n"
                 "  vary: {setpoint: [0.5]}\n")
    spec = load_spec(str(f))
    _, warnings = parse_checked(REGISTRY["sweep"], spec.experiment, str(f))
    assert warnings == [
        f"{f}:5: experiment sweep: base: z_c = 80 is read as 80 m (a bare number is SI), beyond 1 mm: write the "
        "unit meant, e.g. '80 nm' ('80 m' keeps it and silences this warning)",
        f"{f}:5: experiment sweep: base: cantilever: free_amplitude = 0.01 is read as 0.01 m (a bare number is SI), "
        "beyond 1 mm: write the unit meant, e.g. '0.01 nm' ('0.01 m' keeps it and silences this warning)"]


def test_a_vary_value_beyond_plausible_is_said():
    r = springnet.load("sls").sweep(base={"z_c": "80 nm", "cantilever": {"Q": [40]}}, vary={"z_c": [0.002]})
    assert r.summary["warnings"][0] == (
        "<api>: experiment sweep: vary: z_c = 0.002 is read as 0.002 m (a bare number is SI), beyond 1 mm: write "
        "the unit meant, e.g. '0.002 nm' ('0.002 m' keeps it and silences this warning)")


# ------------------------------------------------------------------ 8b: numbers as written
@pytest.mark.parametrize("text, said", [
    ("5**2 s", "a power must follow a unit"),
    ("5 ^2 s", "a power must follow a unit"),
    ("5 m/**2", "a power must follow a unit"),
    ("7_5 N/m", "'_' between digits is not part of a number springnet reads (write '75 N/m' if that is meant)"),
    ("7_5", "'_' between digits"),
    ("1e3_0 m", "'_' between digits"),
    ("\u0661\u0662 nm", "write its digits as 0-9"),
])
def test_a_number_springnet_would_misread_is_refused(text, said):
    """main: '5**2 s' read 5 s (the power silently dropped), '7_5' 75 and '١٢' 12 through float()."""
    from springnet.io.units import quantity
    with pytest.raises(SpringnetError) as err:
        quantity(text, None, what="t")
    assert said in str(err.value) and str(err.value).startswith(f"t = '{text}': ")


@pytest.mark.parametrize("text, si", [("2 m**2", 2.0), ("5 N/m^3", 5.0), ("3 (m)**-2", 3.0), ("7.5 N/m", 7.5),
                                      ("1e-9 m", 1e-9), ("20 us", 2e-5)])
def test_powers_of_units_still_read(text, si):
    from springnet.io.units import quantity
    assert quantity(text, None, what="t") == si


# ------------------------------------------------------------------ 8c: the budget that bit
def test_a_point_s_budget_is_named_as_the_point_s():
    """main: the steady-state note named solver.max_wall_time even where the point's own budget
    (solver.max_point_wall_time) ended the run."""
    from springnet.afm.tiprun import TipRun
    from springnet.experiments.base import REGISTRY
    from springnet.io.model import _to_linedict
    from springnet.solver.budget import whole_budget
    p = REGISTRY["tapping"].parse(_to_linedict({"type": "tapping", "z_c": "80 nm",
                                                "steady": {"method": "brute", "tol": 1e-15, "window": 2, "max_periods": 10 ** 6},
                                                "solver": {"backend": "scipy"}}))
    run = TipRun(springnet.load("sls"), p["cantilever"], p["tip"], p["solver"], p["steady"], 20)
    whole = whole_budget({"max_point_wall_time": 1.0}, 4, "sweep")
    s, _ = run.tapping(80e-9, budget=whole.part())
    assert not s["steady_state"]
    assert s["steady_state_note"].startswith(
        "no steady state within the point's wall-time budget of 1 s (solver.max_point_wall_time) (relative changes")


# ------------------------------------------------------------------ 8e: a damaged cache, said once a run
def _find_damage(path):
    from springnet import cachedir
    import os
    time.sleep(0.4)                  # (long enough for every worker to take a task)
    cachedir.damaged(Path(path), "test")
    return os.getpid()


def test_a_damaged_cache_is_said_once_a_run_not_once_a_worker(tmp_path, capfd, monkeypatch):
    """Each worker finding a damaged entry of its own: one warning line for the run. main: one per worker."""
    from springnet.parallel import Pool
    from springnet import cachedir
    monkeypatch.setattr(cachedir, "_DAMAGE_SAID", [])        # (nothing said yet in this process)
    files = [tmp_path / f"entry{i}.pkl" for i in range(4)]
    for f in files:
        f.write_text("damaged")
    with Pool(2, "test") as pool:
        pids = {fut.result() for fut in [pool.submit(_find_damage, str(f)) for f in files]}
    assert len(pids) == 2, "the tasks did not reach both workers"
    assert not any(f.exists() for f in files)                     # every one discarded all the same
    lines = [ln for ln in capfd.readouterr().err.splitlines() if "damaged kernel cache entry" in ln]
    assert len(lines) == 1 and lines[0].startswith("warning: discarded a damaged kernel cache entry"), lines
