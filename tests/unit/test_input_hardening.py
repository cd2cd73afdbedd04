"""Bad input that is no single file in tests/bad_inputs: --set values, generated hostile files, limits
at their boundaries, quantities, cantilever and tip values, and the shipped files still loading."""
import math
import time
from pathlib import Path

import pytest

import springnet
from springnet.afm.cantilever import MAX_Q, Cantilever, Tip
from springnet.cli import _parse_set
from springnet.errors import SpringnetError
from springnet.io.loader import shorten
from springnet.experiments.base import experiment_for
from springnet.io.loader import MAX_BYTES, MAX_DEPTH, MAX_VALUES, load_yaml_text
from springnet.io.model import MAX_ELEMENTS, load_spec, spec_from_text
from springnet.io.units import quantity
from helpers import run_cli

REPO = Path(__file__).resolve().parents[2]
GOOD = (REPO / "tests" / "bad_inputs" / "good_sls.yaml").read_text()
# A "billion laughs" of nine levels of nine aliases, in flow style (one --set value)
BOMB = "[" + ", ".join(
    [f"&l0 [{', '.join(['lol'] * 9)}]"] + [f"&l{i} [{', '.join([f'*l{i - 1}'] * 9)}]" for i in range(1, 9)]) + "]"


def error_of(fn, *args, **kw) -> str:
    with pytest.raises(SpringnetError) as info:
        fn(*args, **kw)
    return str(info.value)


# ------------------------------------------------------------------ --set (defect 1)
@pytest.mark.parametrize("item, name, unit, value", [
    ("c=1e-4", "c", "N*s/m", 1e-4),
    ("c=1E-4", "c", "N*s/m", 1e-4),
    ("c=1e-4 N*s/m", "c", "N*s/m", 1e-4),
    ("c=1.5e-4 N*s/m", "c", "N*s/m", 1.5e-4),
    ("k=10 N/m", "k", "N/m", 10.0),
    ("k=10", "k", "N/m", 10.0),
    ("experiment.z_c=6e-8", "experiment.z_c", "m", 6e-8),
    ("experiment.z_c=60nm", "experiment.z_c", "m", 6e-8),
    ("experiment.z_c=6E-8 m", "experiment.z_c", "m", 6e-8),
])
def test_set_reads_scientific_notation(item, name, unit, value):
    [(got_name, raw)] = _parse_set([item])
    assert got_name == name
    assert quantity(raw, unit) == pytest.approx(value, rel=1e-15)


def test_set_values_reach_the_model():
    model = springnet.load("snls", set=_parse_set(["c=1e-4 N*s/m", "experiment.z_c=6e-8"]))
    assert model.network.parameters["c"] == pytest.approx(1e-4)
    exp = experiment_for(model.spec.experiment)
    assert exp.parse(model.spec.experiment)["z_c"] == pytest.approx(6e-8)


@pytest.mark.parametrize("value", ["1e-4", "1E-4", "60nm", "10 N/m", "1e-4 N*s/m", "[220, 450]",
                                   "{k: 4 N/m, Q: [100]}", "7.5", "'quoted: text'", "1_000", "0x10", "true",
                                   "null", "", "5 # a comment", "&a [1, *a]"[:6] + "]"])
def test_set_value_is_read_as_in_a_file(value):
    """--set k=VALUE means what 'k: VALUE' means in a model file."""
    [(_, raw)] = _parse_set([f"k={value}"])
    assert raw == load_yaml_text(f"k: {value}")["k"]


def test_set_scientific_notation_on_the_command_line():
    rc, out, err = run_cli("show", "sls", "--numeric", "--set", "c=1e-4 N*s/m", "--set", "k=1E-4")
    assert rc == 0, err
    assert "c = 100 µN*s/m" in out and "k = 100 µN/m" in out


def test_set_alias_bomb_is_refused_in_one_short_line():
    t0 = time.perf_counter()
    rc, out, err = run_cli("show", "sls", "--set", f"k={BOMB}")
    assert time.perf_counter() - t0 < 5
    assert rc == 2
    assert err.splitlines() == [err.strip()] and len(err) < 200, err[:500]
    assert f"--set k: the value expands to more than {MAX_VALUES} values (YAML aliases?)" in err


def test_set_messages_shorten_long_values():
    rc, out, err = run_cli("show", "sls", "--set", "k=" + "x" * 100_000)
    assert rc == 2 and len(err) < 300, err[:500]
    assert "x" * 78 not in err
    rc, out, err = run_cli("show", "sls", "--set", "y" * 100_000)
    assert rc == 2 and len(err) < 300, err[:500]


def test_set_invalid_yaml_is_an_error_not_a_string():
    rc, out, err = run_cli("show", "sls", "--set", "k=@x")
    assert rc == 2 and err.startswith("error: --set k: invalid YAML"), err


# ------------------------------------------------------------------ hostile files (defect 9)
def test_file_larger_than_the_limit(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_text(GOOD + "# " + "x" * MAX_BYTES + "\n")
    assert f"the file is larger than {MAX_BYTES} bytes (1 MB); springnet refuses it" in error_of(load_spec, path)


def test_file_just_under_the_limit_loads(tmp_path):
    path = tmp_path / "padded.yaml"
    path.write_text(GOOD + "# " + "x" * (MAX_BYTES - len(GOOD) - 10) + "\n")
    assert len(load_spec(path).elements) == 3


def test_nesting_limit_is_exact():
    ok = "a: " + "[" * (MAX_DEPTH - 1) + "]" * (MAX_DEPTH - 1)
    load_yaml_text(ok)
    msg = error_of(load_yaml_text, "a: " + "[" * MAX_DEPTH + "]" * MAX_DEPTH, "deep.yaml")
    assert msg == f"deep.yaml:1: lists and mappings nested more than {MAX_DEPTH} deep; springnet refuses it"


def test_block_nesting_is_refused_without_recursion_error():
    text = "".join("  " * i + f"k{i}:\n" for i in range(300)) + "  " * 300 + "x\n"
    assert f"nested more than {MAX_DEPTH} deep" in error_of(load_yaml_text, text)


def test_nesting_through_aliases_is_refused():
    """Each anchor nests 20 deep and holds the previous one: shallow as written, deep once expanded."""
    lines = ["a0: &a0 " + "[" * 20 + "1" + "]" * 20]
    lines += [f"a{i}: &a{i} " + "[" * 20 + f"*a{i - 1}" + "]" * 20 for i in range(1, 60)]
    msg = error_of(load_yaml_text, "\n".join(lines) + "\n")
    assert f"nested more than {MAX_DEPTH} deep (YAML aliases expanded)" in msg


def test_recursive_alias_is_refused():
    assert "refers to a mapping or list that contains it" in error_of(load_yaml_text, "a: &a [1, *a]\n")


def test_value_limit_is_exact(monkeypatch):
    """At the limit exactly (a smaller limit: counting 100 000 values twice takes PyYAML ~20 s)."""
    from springnet.io import loader
    monkeypatch.setattr(loader, "MAX_VALUES", 2000)
    load_yaml_text("[" + ", ".join(["1"] * 1999) + "]")
    assert "more than 2000 values" in error_of(load_yaml_text, "[" + ", ".join(["1"] * 2000) + "]")
    assert MAX_VALUES == 100_000


def test_aliases_used_sparingly_are_fine():
    """An alias and a merge key that one entry overrides (was refused as a duplicate key)."""
    data = load_yaml_text("base: &b {k: 4 N/m, f0: 75 kHz}\nrun1: *b\nrun2: {<<: *b, f0: 25 kHz}\n")
    assert data["run1"]["k"] == "4 N/m" and data["run2"] == {"k": "4 N/m", "f0": "25 kHz"}
    assert "duplicate key 'f0'" in error_of(load_yaml_text, "run: {<<: {k: 1}, f0: 1, f0: 2}\n")


def test_too_many_elements(tmp_path):
    rows = "\n".join(f"  - {{type: spring, between: [surface, ground], k: 1}}" for _ in range(MAX_ELEMENTS + 1))
    text = f"name: many\nelements:\n{rows}\n"
    assert len(text) < MAX_BYTES
    assert (f"many.yaml:2: elements: lists {MAX_ELEMENTS + 1} elements; springnet takes at most {MAX_ELEMENTS}"
            == error_of(spec_from_text, text, "many.yaml"))


def test_integer_of_thousands_of_digits():
    """Python refuses to convert integers of more than 4300 digits (a ValueError escaped the loader)."""
    msg = error_of(load_yaml_text, "name: x\nduration: " + "1" * 5000 + "\n", "big.yaml")
    assert msg.startswith("big.yaml:2: the number 1111") and msg.endswith("is too large (beyond double precision)")
    assert len(msg) < 200
    assert "is too large (beyond double precision)" in error_of(quantity, 10 ** 5000, "s", what="duration")


def test_not_utf8_names_the_byte(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"name: caf\xe9\n")
    assert error_of(load_spec, path) == f"{path}:1: the file is not UTF-8 text (byte 0xe9 at offset 9)"


def test_directory_is_not_a_model_file(tmp_path):
    assert error_of(load_spec, tmp_path) == f"{tmp_path}: is a directory, not a model file"
    assert error_of(load_spec, str(tmp_path) + "/") == f"{tmp_path}/: is a directory, not a model file"


# ------------------------------------------------------------------ model: references (defect 10)
def test_model_reference_to_a_non_yaml_file(tmp_path):
    secret = tmp_path / "credentials"
    secret.write_text("aws_secret_access_key: wJalrXUtnFEMI\n")
    scene = tmp_path / "scene.yaml"
    scene.write_text(f"model: {secret}\n")
    msg = error_of(load_spec, scene)
    assert msg == f"{scene}:1: model: '{shorten(str(secret))}' is not a springnet model file (.yaml or .yml)"
    assert "wJalrXUtnFEMI" not in msg and "aws_secret" not in msg


def test_model_reference_to_a_missing_file(tmp_path):
    scene = tmp_path / "scene.yaml"
    scene.write_text("model: nothing_here.yaml\n")
    assert error_of(load_spec, scene) == f"{scene}:1: model: 'nothing_here.yaml': no such file"


def test_scene_override_with_a_wrong_unit_points_at_the_scene(tmp_path):
    scene = tmp_path / "scene.yaml"
    scene.write_text("model: sls\nparameters:\n  k: 5 nm\n")
    msg = error_of(springnet.load, scene)
    assert msg.startswith(f"{scene}:3: parameter 'k' (used by element 2 (spring surface-n1) of ")
    assert "sls.yaml:10): k (parameter 'k') = '5 nm' has the wrong unit" in msg


# ------------------------------------------------------------------ quantities (defect 3)
@pytest.mark.parametrize("value, message", [
    (10 ** 400, "is too large (beyond double precision)"),
    (-10 ** 400, "is too large (beyond double precision)"),
    ("1" * 400, "is too large (beyond double precision)"),
    ("1e400", "is too large (beyond double precision)"),
    ("1e308 ks", "is too large (beyond double precision)"),
    (float("inf"), "is not finite"),
    (float("nan"), "is not a number (NaN)"),
    ("nan", "is not a number (NaN)"),
    ("-inf s", "is not a valid quantity"),
    ({"a": 1}, "is a mapping, not a number"),
    ([1], "is a list, not a number"),
    (None, "is empty, not a number"),
    (True, "is true, not a number"),
    ("(9**9**9) s", "is not a valid quantity"),       # pint would compute 9**387420489
    ("2**1000 s", "is not a valid quantity"),         # pint read this as 2 s
    ("1 s**9**9**9", "is not a valid quantity"),
    ("1/0 s", "is not a valid quantity"),
    ("1 s**99", "is not a valid quantity"),
])
def test_quantity_refuses(value, message):
    t0 = time.perf_counter()
    msg = error_of(quantity, value, "s", what="duration")
    assert time.perf_counter() - t0 < 2
    assert message in msg and msg.startswith("duration"), msg
    assert len(msg) < 200, msg


@pytest.mark.parametrize("text, unit, value", [
    ("20 us", "s", 2e-5), ("5e-5 N*s/m", "N*s/m", 5e-5), ("0.5e-5 N s/m", "N*s/m", 5e-6),
    ("2e17 N/m^3", "N/m**3", 2e17), ("3 GPa", "Pa", 3e9), ("60nm", "m", 6e-8), ("nm", "m", 1e-9),
    ("1e5 1/s", "Hz", 1e5), ("1e5 N/m^1.5", "N/m**1.5", 1e5), ("2 m**(-2)", "1/m**2", 2.0),
    ("10 µm", "m", 1e-5), ("1e308", "s", 1e308), (10 ** 300, "s", 1e300),
])
def test_quantity_accepts(text, unit, value):
    assert quantity(text, unit) == pytest.approx(value, rel=1e-12)


# ------------------------------------------------------------------ cantilever and tip (defect 6)
@pytest.mark.parametrize("kw, message", [
    ({"Q": [1e308, 1, 1]}, f"cantilever.Q[0] = 1e+308 is above the {MAX_Q:g} springnet accepts"),
    ({"Q": [220, 0, 1]}, "cantilever.Q[1] = 0 must be positive and finite"),
    ({"Q": [math.nan]}, "cantilever.Q[0] = nan must be positive and finite"),
    ({"ratios": [1, 0, 0]}, "cantilever.frequency_ratios[1] = 0 must be positive and finite"),
    ({"ratios": [1, math.inf, 17]}, "cantilever.frequency_ratios[1] = inf must be positive and finite"),
    ({"k": math.inf}, "cantilever.k = inf must be positive and finite"),
    ({"f0": -1.0}, "cantilever.f0 = -1 must be positive and finite"),
    ({"free_amplitude": math.nan}, "cantilever.free_amplitude = nan must be positive and finite"),
])
def test_cantilever_refuses(kw, message):
    assert message in error_of(Cantilever, **kw)


def test_cantilever_allows_high_q_vacuum():
    c = Cantilever(Q=[1e5, 2e5, 3e5])
    assert c.drive_force > 0 and c.Q == [1e5, 2e5, 3e5]


@pytest.mark.parametrize("kw, message", [
    ({"R": math.inf}, "tip.R = inf must be positive and finite"),
    ({"R": 0.0}, "tip.R = 0 must be positive and finite"),
    ({"a0": math.nan}, "tip.a0 = nan must be positive and finite"),
    ({"hamaker": -1e-19}, "must be positive and finite"),
    ({"hamaker": math.inf}, "must be positive and finite"),
    ({"hamaker": math.nan}, "must be positive and finite"),
])
def test_tip_refuses(kw, message):
    assert message in error_of(Tip, **kw)


def test_tip_without_attraction():
    assert Tip(hamaker=0.0).contact_attraction == 0.0


# ------------------------------------------------------------------ the shipped files (defect 7)
@pytest.mark.parametrize("name", springnet.io.model.preset_names())
def test_presets_load(name):
    springnet.load(name)


@pytest.mark.parametrize("path", sorted(p for p in (REPO / "examples").rglob("*.yaml")      # examples/fit/: fit
                                       if "fit" not in p.relative_to(REPO / "examples").parts[:-1]),  # files (tests/fit)
                         ids=lambda p: p.name)
def test_examples_load(path):
    spec = load_spec(path)
    if not spec.is_static:
        springnet.api.Model(spec)


def test_dangling_node_message():
    spec = {"name": "typo", "elements": [
        {"type": "spring", "between": ["surface", "ground"], "k": 1.0},
        {"type": "spring", "between": ["surface", "n1"], "k": 1.0},
        {"type": "dashpot", "between": ["n1", "ground"], "c": 1e-5},
        {"type": "dashpot", "between": ["n1", "n2"], "c": 1e-5}]}
    msg = error_of(springnet.from_dict, spec)
    assert msg == ("<dict>: element 4 (dashpot n1-n2): node 'n2' is joined by one element only "
                   "(a node other than ground and the probe needs two or more)")
