"""springnet show: values with units, aligned columns, one meaning per symbol, --numeric in the element laws."""
import re

import pytest
import sympy as sp

import springnet
from springnet.equations.derive import derive
from springnet.equations.show import REACTION, _Names, describe
from springnet.io.model import load_spec, preset_names
from helpers import run_cli

NETWORK_PRESETS = [name for name in preset_names() if not load_spec(name).is_static]

CLASH = """
name: clash
parameters: {k_1: 3 N/m, F: 2 N/m, u: 1e-5 N*s/m, F_R: 4 N/m}
elements:
  - {type: spring, between: [surface, ground], k: 7 N/m}
  - {type: spring, between: [surface, n1], k: k_1}
  - {type: spring, between: [n1, n2], k: F}
  - {type: spring, between: [n2, ground], k: F_R}
  - {type: dashpot, between: [n2, ground], c: u}
"""


def show(*args):
    r = run_cli("show", *args)
    assert r.returncode == 0, r
    return r.stdout


def block(text, head):
    """The lines after the line starting with ``head`` up to the next line that is not indented."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(head)) + 1
    end = next((i for i in range(start, len(lines)) if not lines[i].startswith("  ")), len(lines))
    return lines[start:end]


def test_element_values_carry_units():
    text = show("sls")
    rows = block(text, "elements:")
    assert "k = k_e = 7.5 N/m" in rows[0] and "k = 7.5 N/m" in rows[1] and "c = 50 µN*s/m" in rows[2]
    snls = show("snls")
    assert "E_sample = 3 GPa, E_tip = 150 GPa, nu_sample = 0.3, nu_tip = 0.3, R = 10 nm" in snls


def test_custom_law_parameters_carry_the_units_the_law_implies():
    text = show("examples/custom_cubic_creep.yaml")
    assert re.search(r"k = 5 N/m, k3 = 2e\+17 N/m\^3", text), text     # (no SI prefix on N/m^3: io.units.PREFIXED)


def test_static_law_values_carry_units_and_align():
    rows = block(show("dmt_gotsmann"), "static sample law:")
    assert [r.split("=")[0].strip() for r in rows] == ["E_sample", "E_tip", "nu_sample", "nu_tip", "R", "gamma0", "z0"]
    assert len({r.index("=") for r in rows}) == 1, rows
    values = {r.split("=")[0].strip(): r.split("=", 1)[1].strip() for r in rows}
    assert values["E_tip"] == "150 GPa" and values["R"] == "10 nm" and values["z0"] == "750 pm"
    assert values["gamma0"] == "3e-07 kg/s"         # no prefix before a kilogram


@pytest.mark.parametrize("name", ["sls", "snls", "wiechert", "burgers"])
def test_columns_align(name):
    model = springnet.load(name)
    text = describe(model)
    rows = block(text, "elements:")
    for i, el in enumerate(model.network.elements):
        assert rows[i].startswith(f"  {el.index}.")
    for column in [lambda el: f" {el.label} ", lambda el: f" {el.type} ", lambda el: f" {el.a}-{el.b} "]:
        starts = {rows[i].index(column(el)) for i, el in enumerate(model.network.elements)}
        assert len(starts) == 1, rows
    for phase in ("phase free", "phase held"):
        eqs = [r for r in block(text, phase) if " = " in r and not r.startswith("  states")]
        assert len({r.index(" = ") for r in eqs}) == 1, eqs


def test_snls_reaction_is_not_the_tip_radius():
    """snls has a parameter R (the DMT tip radius); the reaction on the probe is F_R."""
    text = show("snls")
    for phase in ("phase free", "phase held"):
        eqs = block(text, phase)
        assert any(r.lstrip().startswith(f"{REACTION} ") for r in eqs), eqs
        assert not any(r.lstrip().startswith("R ") for r in eqs), eqs
    assert "R = 10 nm" in text


def _display_names(model):
    """Every symbol of the shown equations and laws -> its displayed name (and the reaction's name)."""
    net = model.network
    # (springpots: no phase equations, and no law f(e, v): show prints their K*)
    systems = [] if net.springpots else [derive(net, phase, numeric=False) for phase in ("free", "held")]
    names = _Names(net, systems)
    symbols = set()
    for el in net.elements:
        if not el.is_fractional:
            symbols |= sp.sympify(el.f0_sym + el.f1_sym).free_symbols
    for sysm in systems:
        for expr in list(sysm.rhs) + list(sysm.residual) + list(sysm.outputs.values()):
            symbols |= sp.sympify(expr).free_symbols
    return {s: names.fmt(s, False) for s in symbols}, names.reaction


@pytest.mark.parametrize("name", NETWORK_PRESETS)
def test_no_symbol_stands_for_two_things_in_presets(name):
    model = springnet.load(name)
    shown, reaction = _display_names(model)
    assert len(set(shown.values())) == len(shown), shown
    assert reaction not in shown.values()


def test_clashing_names_are_told_apart():
    """Parameters named like the inputs (F, u), like the reaction (F_R) and like an element's own value (k_1)."""
    model = springnet.loads(CLASH, "clash.yaml")
    shown, reaction = _display_names(model)
    assert len(set(shown.values())) == len(shown), shown
    assert reaction == "F_R'" and {"F'", "u'"} <= set(shown.values())
    text = describe(model)
    assert "k = k_el1 = 7 N/m" in text and "f = e*k_el1" in text and "k = k_1 = 3 N/m" in text
    assert "external force F' on it" in text and "probe held at u'(t)" in text


def test_an_element_s_own_value_is_named_by_its_index():
    model = springnet.loads("elements:\n  - {type: spring, between: [surface, ground], k: 2 N/m}\n"
                            "  - {type: spring, between: [surface, n1], k: 5}\n"
                            "  - {type: dashpot, between: [n1, ground], c: 1e-6 N*s/m}\n")
    text = describe(model)
    assert "k = k_1 = 2 N/m" in text and "f = e*k_1" in text and "k = k_2 = 5 N/m" in text
    assert "c = c_3 = 1 µN*s/m" in text and "f = c_3*v" in text


@pytest.mark.parametrize("latex", [False, True])
def test_numeric_substitutes_the_element_laws(latex):
    flags = ["--latex"] * latex
    symbolic = block(show("sls", *flags), "laws f(e, v)")
    numeric = block(show("sls", *flags, "--numeric"), "laws f(e, v)")
    k_e = "k_{e}" if latex else "k_e"
    assert k_e in symbolic[0] and k_e not in numeric[0].split("f =")[1]
    assert "7.5" in numeric[0] and ("5.0 \\cdot 10^{-5} v" if latex else "5.0e-5*v") in numeric[2]


def test_numeric_snls_laws_and_equations_have_no_parameter_symbols():
    text = show("snls", "--numeric")
    params = ["E_sample", "E_tip", "nu_sample", "nu_tip", "k", "c", "R"]
    laws = [r.split("f =")[1] for r in block(text, "laws f(e, v)")]
    equations = [r.split(" = ", 1)[1] for p in ("phase free", "phase held") for r in block(text, p) if " = " in r
                 and not r.lstrip().startswith(("states", "algebraic"))]
    for expr in laws + equations:
        assert not set(re.findall(r"[A-Za-z_]\w*", expr)) & set(params), expr
