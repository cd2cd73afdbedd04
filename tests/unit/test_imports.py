"""What a command imports: ``import springnet`` and the command line's start load no sympy, pint,
matplotlib, dask, scipy or numba (the API comes on first use), ``springnet presets`` and ``--help`` none
of them either; quantity strings with a decimal prefix on the unit asked for are read without pint, to
exactly pint's value. (Timings live in benchmarks/goals.py.)"""
import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
HEAVY = ("sympy", "pint", "matplotlib", "dask", "distributed", "scipy", "numba", "networkx")


def _modules_after(code: str, heavy=HEAVY, timeout=120) -> set:
    """The heavy modules in sys.modules after ``code``, in a fresh interpreter."""
    probe = code + f"\nimport json, sys\nprint(json.dumps([m for m in {tuple(heavy)!r} if m in sys.modules]))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=timeout)
    assert out.returncode == 0, out.stderr
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


def _simulate(target, out) -> str:
    """Code that runs ``springnet simulate TARGET --out OUT --force -q`` in the interpreter (exit status 0),
    counting the tip scenes derived (Scene._generate: sympy's code generation) in ``derived``."""
    return ("import contextlib, io, springnet.cli as c\n"
            "import springnet.afm.scene as S\n"
            "derived = []\n"
            "_gen = S.Scene._generate\n"
            "S.Scene._generate = lambda self: (derived.append(1), _gen(self))[1]\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    assert c.main(['simulate', {str(target)!r}, '--out', {str(out)!r}, '--force', '-q']) == 0\n")


def test_import_springnet_and_its_cli_loads_no_heavy_module():
    assert _modules_after("import springnet; import springnet.cli") == set()


def test_presets_and_help_load_no_heavy_module():
    code = ("import contextlib, io, springnet.cli as c\n"
            "with contextlib.redirect_stdout(io.StringIO()) as f:\n"
            "    assert c.main(['presets']) == 0\n"
            "assert 'sls' in f.getvalue()\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n"
            "        c.main(['--help'])\n"
            "    except SystemExit as e:\n"
            "        assert e.code == 0\n")
    assert _modules_after(code) == set()


def test_the_api_still_comes_on_first_use():
    loaded = _modules_after("import springnet\nm = springnet.load('sls')\nassert springnet.fit.__module__ == 'springnet.fitting.api'")
    assert "sympy" in loaded                                # the network's element laws need it
    assert not loaded & {"pint", "matplotlib", "dask"}      # '7.5 N/m' needs no pint, nothing is plotted


def test_a_cached_relaxation_loads_no_networkx_scipy_numba_pint_matplotlib_or_dask(tmp_path):
    code = _simulate("sls", tmp_path / "o")
    _modules_after(code)                                    # its caches filled
    loaded = _modules_after(code)
    assert not loaded & {"networkx", "scipy", "numba", "pint", "matplotlib", "dask", "distributed"}, loaded
    # the other experiment types' modules are not imported (base.REGISTRY imports on use)
    others = ("springnet.experiments.sweep", "springnet.experiments.ramp", "springnet.afm.ramp",
              "springnet.experiments.approach", "springnet.experiments.dynamic", "concurrent.futures.process")
    assert _modules_after(code, others) == set()


def test_a_cached_tapping_run_derives_no_scene_and_loads_no_scipy_integrate(tmp_path):
    """The kernels carry the integrators' coefficients as literals (solver/coefficients.py) and the tip
    scene comes from the disk cache of derived scenes (springnet/cache.py): no sympy code generation."""
    scene = REPO / "examples" / "sls_tapping.yaml"
    code = _simulate(scene, tmp_path / "o")
    _modules_after(code, timeout=900)                       # kernel and scene cached (compiled if need be)
    heavy = ("scipy.integrate", "scipy.optimize", "pint", "matplotlib", "dask", "distributed", "pandas")
    assert _modules_after(code, heavy, timeout=300) == set()
    probe = code + "print(len(derived))\n"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "0"       # no Scene derived: it came from the disk cache


def test_the_kernels_coefficients_are_scipys_bit_for_bit():
    import numpy as np
    from scipy.integrate._ivp import dop853_coefficients as dc, radau as rd
    from springnet.solver import coefficients as co
    for name in ("A", "B", "C", "E3", "E5", "D"):
        ours = np.array(getattr(co, f"DOP853_{name}"), dtype=np.float64)
        assert ours.shape == getattr(dc, name).shape and np.array_equal(ours, getattr(dc, name)), name
    for name in ("C", "E", "T", "TI", "P"):
        ours = np.array(getattr(co, f"RADAU_{name}"), dtype=np.float64)
        assert ours.shape == getattr(rd, name).shape and np.array_equal(ours, getattr(rd, name)), name
    assert co.RADAU_MU_REAL == float(rd.MU_REAL)
    assert co.RADAU_MU_COMPLEX == (float(rd.MU_COMPLEX.real), float(rd.MU_COMPLEX.imag))
    # and the integrators carry them as literals, not an import of scipy (in the module or any function of
    # it): their module arrays are the same numbers
    import ast
    from pathlib import Path
    import springnet.solver.dop853 as dop
    import springnet.solver.radau as rad
    from springnet.solver import generic, kernel_api, stepping
    for mod in (dop, rad, stepping, kernel_api, generic):
        imported = set()
        for node in ast.walk(ast.parse(Path(mod.__file__).read_text())):
            if isinstance(node, ast.Import):
                imported |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                imported.add(node.module.split(".")[0])
        assert "scipy" not in imported, mod.__name__
    for name in ("A", "B", "C", "E3", "E5", "D"):
        assert np.array_equal(getattr(dop, name), getattr(dc, name)), name
    for ours, name in (("RC", "C"), ("RE", "E"), ("RT", "T"), ("RTI", "TI"), ("RPD", "P")):
        assert np.array_equal(getattr(rad, ours), getattr(rd, name)), name
    assert rad.MU_REAL == float(rd.MU_REAL)
    assert (rad.MU_CR, rad.MU_CI) == (float(rd.MU_COMPLEX.real), float(rd.MU_COMPLEX.imag))


def test_the_names_of_the_api_are_the_objects():
    import springnet
    from springnet.api import Model, load
    from springnet.fitting.api import fit
    from springnet.results import Result
    assert springnet.load is load and springnet.Model is Model and springnet.Result is Result
    assert springnet.fit is fit and callable(springnet.fit)
    assert {"load", "fit", "read_csv"} <= set(dir(springnet))
    with pytest.raises(AttributeError):
        springnet.no_such_name  # noqa: B018


@pytest.mark.parametrize("value", ["80", "7.5", "5e-5", "0.2", "2e-19", "-35", "123.456", "3.3e10", "0"])
def test_prefixed_units_read_without_pint_equal_pint(value):
    from springnet.io import units as U
    for (text, unit), _power in U._PREFIXED.items():
        q = f"{value} {text}"
        fast = U._parse_with_pint(q, unit, "x")
        factor = U._unit_factor(U._parse(text, "x", q), unit, "x", q)      # pint's factor, as the slow path
        number = float(value)
        slow = number * factor
        if 0 < abs(factor) < 1 and abs(1 / factor - round(1 / factor)) <= 1e-9 / abs(factor):
            slow = number / round(1 / factor)
        assert fast == slow, (q, unit)
