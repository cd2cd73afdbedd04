"""What a command imports: ``import springnet`` and the command line's start load no sympy, pint,
matplotlib, dask, scipy or numba (the API comes on first use), ``springnet presets`` and ``--help`` none
of them either; quantity strings with a decimal prefix on the unit asked for are read without pint, to
exactly pint's value. (Timings live in benchmarks/goals.py.)"""
import json
import subprocess
import sys

import pytest

HEAVY = ("sympy", "pint", "matplotlib", "dask", "distributed", "scipy", "numba", "networkx")


def _modules_after(code: str) -> set:
    """The heavy modules in sys.modules after ``code``, in a fresh interpreter."""
    probe = code + f"\nimport json, sys\nprint(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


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
