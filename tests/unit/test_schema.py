"""The JSON schema (springnet/io/schema.py): valid draft-07, shipped as generated, accepting every preset and
example (fit files included), rejecting the structural bad inputs of tests/bad_inputs and the structural
mistakes the loader refuses too."""
import contextlib
import importlib.util
import io
import json
from pathlib import Path

import jsonschema
import pytest

from springnet.cli import main
from springnet.errors import SpringnetError
from springnet.io.loader import load_yaml_file, load_yaml_text
from springnet.io.schema import schema, schema_text, shipped_path

REPO = Path(__file__).resolve().parents[2]
BAD = REPO / "tests" / "bad_inputs"
VALIDATOR = jsonschema.Draft7Validator(schema())
# every YAML file of models/ and examples/: model and scene files, and fit files (examples/fit/, docs/fitting.md)
FILES = sorted((REPO / "models").glob("*.yaml")) + sorted((REPO / "examples").rglob("*.yaml"))

# bad inputs whose error is structural: the schema rejects each (and why)
REJECTED = {
    "unknown_key.yaml": "unknown top-level key elemnts",
    "secret_keys.yaml": "unknown top-level keys",
    "unknown_key_in_element.yaml": "unknown key kk in a spring",
    "unknown_element_type.yaml": "element type sprung",
    "element_type_escape.yaml": "element type with an escape sequence",
    "element_type_mapping.yaml": "element type is a mapping",
    "element_name_list.yaml": "element name is a list",
    "between_mapping.yaml": "a node name is a mapping",
    "self_loop.yaml": "between names one node twice (uniqueItems)",
    "missing_parameter.yaml": "a spring without k",
    "probe_list.yaml": "probe is a list",
    "probe_is_ground.yaml": "probe is the fixed node ground",
    "tip_force_list.yaml": "tip_force is a list, not a static law's name",
    "parameter_mapping.yaml": "a parameter is a mapping",
    "scene_parameter_mapping.yaml": "a scene's parameter is a mapping",
    "custom_force_mapping.yaml": "force is a mapping",
    "unknown_experiment_type.yaml": "experiment type relax",
    "experiment_type_list.yaml": "experiment type is a list",
    "unknown_experiment_key.yaml": "unknown key displacment (and displacement missing)",
    "solver_unknown_method.yaml": "solver.method Euler is not a method",
    "sweep_base_cantilever_scalar.yaml": "base: cantilever: is a number",
    "sweep_vary_not_a_name.yaml": "a vary name that is not a name",
    "scene_model_mapping.yaml": "model: is a mapping",
    "scene_model_passwd.yaml": "model: is neither a preset nor a .yaml file",
    "scene_model_name_too_long.yaml": "model: is neither a preset nor a .yaml file",
    "unknown_preset_scene.yaml": "model: slss is no preset (and no .yaml file)",
    "element_misspelt_between.yaml": "unknown key betwen (and between missing)",
    "node_named_yes.yaml": "a node name YAML reads as true",
    "approach_z_c_scalar.yaml": "an approach's z_c is a quantity, not a {from, to, step} mapping",
    "sweep_vary_empty.yaml": "a vary list of no values (minItems)",
}
# bad inputs out of a schema's reach: not YAML text at all, or an error of meaning the loader finds
# (dimensions, ranges, the graph, names and expressions) in a file whose structure is right
NOT_YAML = {
    "invalid_yaml.yaml": "YAML syntax", "not_utf8.yaml": "not UTF-8", "control_character.yaml": "a NUL character",
    "alias_bomb.yaml": "expands beyond the loader's limit", "deep_nesting.yaml": "nested beyond the loader's limit",
}
SEMANTIC = {
    "material_mixed.yaml": "stiffness and modulus elements across elements",
    "material_displacement.yaml": "a network's key on a material",
    "wrong_unit.yaml": "dimension", "wrong_unit_via_parameter.yaml": "dimension", "bad_quantity.yaml": "unit syntax",
    "undefined_parameter_name.yaml": "a name not in parameters:", "nonpositive_dashpot.yaml": "range",
    "disconnected.yaml": "graph", "no_path_to_ground.yaml": "graph", "missing_probe.yaml": "graph",
    "dangling_node.yaml": "graph", "nonlinear_rate.yaml": "law not linear in v",
    "springpot_alpha_one.yaml": "range", "springpot_wrong_unit.yaml": "dimension",
    "springpot_bad_band.yaml": "range",
    "code_injection.yaml": "expression syntax", "code_injection_attribute.yaml": "expression syntax",
    "duration_huge_integer.yaml": "beyond double precision", "parameter_overflow.yaml": "beyond double precision",
    "duration_nan.yaml": "NaN", "t_step_inf.yaml": "infinite", "tapping_tip_nan.yaml": "NaN",
    "force_power_tower.yaml": "expression value", "force_overflow.yaml": "expression value",
    "force_imaginary.yaml": "expression value", "force_division_by_zero.yaml": "expression value",
    "force_nested.yaml": "expression depth", "force_dimension.yaml": "dimension",
    "force_dimension_inferred.yaml": "dimension", "force_dimension_exp.yaml": "dimension",
    "force_dimension_shared.yaml": "dimension", "dynamic_negative_f_min.yaml": "range",
    "dynamic_f_max_below_f_min.yaml": "range", "dynamic_no_points.yaml": "range",
    "relaxation_short_duration.yaml": "range", "relaxation_one_point.yaml": "range",
    "creep_zero_duration.yaml": "range", "static_law_zero_modulus.yaml": "range",
    "prescribed_huge_amplitude.yaml": "range", "prescribed_too_many_samples.yaml": "range",
    "scene_model_secret.yaml": "what the named file holds",
    "scene_override_negative_dashpot.yaml": "range", "tapping_four_modes.yaml": "range (modes)",
    "dynamic_frequency_negative.yaml": "range", "ramp_starts_in_contact.yaml": "physics (in contact at from)",
    "approach_tiny_step.yaml": "range (points)", "approach_underflowing_step.yaml": "below double precision",
    "parameter_underflow.yaml": "below double precision", "scene_cycle_self.yaml": "what the named file holds",
}


def bad_input_cases():
    """The file names of the CASES table of tests/bad_inputs/test_bad_inputs.py."""
    spec = importlib.util.spec_from_file_location("bad_inputs_table", BAD / "test_bad_inputs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return [p.values[0] for p in module.CASES]


def errors(data):
    return list(VALIDATOR.iter_errors(data))


def test_schema_is_valid_draft_07():
    jsonschema.Draft7Validator.check_schema(schema())


def test_shipped_schema_is_the_generated_one():
    """springnet/schema/springnet.schema.json is regenerated with `springnet schema > ...` (docs/format.md)."""
    assert shipped_path().read_text(encoding="utf-8") == schema_text()


def test_springnet_schema_prints_it():
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["schema"]) == 0
    assert out.getvalue() == schema_text()
    assert json.loads(out.getvalue())["properties"]["experiment"]["properties"]["type"]["enum"]


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(REPO)))
def test_every_preset_and_example_is_valid(path):
    assert [e.message for e in errors(load_yaml_file(path))] == []


def test_there_are_presets_and_examples():
    assert len([f for f in FILES if "models" in f.parts]) >= 10 and len(FILES) >= 30
    assert {"sls.yaml", "kv_afm.yaml"} <= {f.name for f in FILES if "fit" in f.parts}     # the fit files too


def test_every_bad_input_case_is_classified():
    """Each file of the CASES table is here, as structural (rejected) or out of a schema's reach."""
    cases = bad_input_cases()
    assert sorted(cases) == sorted({**REJECTED, **NOT_YAML, **SEMANTIC}), "classify the new bad input here"
    assert not set(REJECTED) & (set(NOT_YAML) | set(SEMANTIC))


@pytest.mark.parametrize("name", sorted(REJECTED))
def test_structural_bad_inputs_are_rejected(name):
    assert errors(load_yaml_file(BAD / name)), f"{name}: {REJECTED[name]}"


@pytest.mark.parametrize("name", sorted(NOT_YAML))
def test_files_that_are_not_yaml_never_reach_a_schema(name):
    with pytest.raises(SpringnetError):
        load_yaml_file(BAD / name)


@pytest.mark.parametrize("name", sorted(SEMANTIC))
def test_semantic_bad_inputs_are_structurally_valid(name):
    """What is wrong here is beyond a schema (the loader finds it): the structure itself is right."""
    assert [e.message for e in errors(load_yaml_file(BAD / name))] == [], SEMANTIC[name]


MODEL = "parameters: {k: 7.5 N/m}\nelements:\n  - {type: spring, between: [surface, ground], k: k}\n"


@pytest.mark.parametrize("text", [
    MODEL + "experiment: {type: tapping, setpoint: 0.5, solver: Radau}",
    MODEL + "experiment: {type: tapping, z_c: 80 nm, solver: {backend: scipy}, steady: {start: free}}",
    MODEL + "experiment: {type: relaxation, displacement: -5 nm, duration: 1 ms, points: 2e3, spacing: log}",
    MODEL + "experiment: {type: creep, force: -35 nN, duration: 1 ms, times: [0 s, 1 us, 1 ms]}",
    MODEL + "experiment: {type: sweep, base: {z_c: 80 nm}, vary: {parameters.k: [1, 2], cantilever.Q1: 300}}",
    "model: sls\nparameters: {c: 1e-4 N*s/m}\nexperiment: {type: dynamic}",
    "model: scenes/other.yml\n",
    "tip_force: dmt_gotsmann\nparameters: {E_sample: 3 GPa, E_tip: 150 GPa, nu_sample: 0.3, nu_tip: 0.3, R: 10 nm,"
    " gamma0: 3e-7 kg/s, z0: 0.75 nm}",
    # issue 17.2: the documented bimodal drive, free_amplitude as [A_01, A_02]
    "model: sls\nexperiment: {type: tapping, z_c: 80 nm, cantilever: {Q: [220, 450, 750], free_amplitude: [100 nm, 2 nm]}}",
    MODEL + "experiment: {type: dynamic, frequencies: [1 kHz, 12 kHz, 23 kHz]}",
])
def test_valid_structures_are_accepted(text):
    assert [e.message for e in errors(load_yaml_text(text))] == []


@pytest.mark.parametrize("text, why", [
    (MODEL + "experiment: {type: tapping}", "neither z_c nor setpoint"),
    (MODEL + "experiment: {type: tapping, z_c: 80 nm, steady: {method: newton}}", "no such steady method"),
    (MODEL + "experiment: {type: tapping, z_c: 80 nm, steady: {start: x}}", "no such start"),
    (MODEL + "experiment: {type: relaxation, displacement: -5 nm, duration: 1 ms, spacing: logarithmic}",
     "no such spacing"),
    (MODEL + "experiment: {type: sweep, base: {type: dynamic}, vary: {z_c: [1]}}", "a sweep's base is tapping"),
    (MODEL + "experiment: {type: sweep, base: {z_c: 80 nm}, vary: {}}", "nothing to vary"),
    (MODEL + "experiment: {type: dynamic, points: -3}", "a negative count"),
    (MODEL + "experiment: {type: tapping, z_c: 80 nm, cantilever: {Q: {a: 1}}}", "Q is a mapping"),
    (MODEL + "tip_force: dmt_garcia", "elements and tip_force"),
    ("model: sls\nelements: []", "a scene defines no network"),
    ("name: x\n", "neither elements nor tip_force nor model"),
    ("tip_force: dmt_garcia\nparameters: {E_sample: 3 GPa}", "a static law's parameters missing"),
    ("parameters: {e: 1}\nelements:\n  - {type: spring, between: [surface, ground], k: 1}", "e is the extension"),
    ("elements:\n  - {type: custom, between: [surface, ground]}", "custom without force"),
    ("elements:\n  - {type: spring, between: [surface], k: 1}", "one node"),
])
def test_structural_mistakes_are_rejected_by_the_schema_and_the_loader(text, why):
    import springnet
    assert errors(load_yaml_text(text)), why
    with pytest.raises(SpringnetError):         # the loader refuses it too: the schema is not stricter
        model = springnet.loads(text)
        model.run() if model.spec.experiment is not None else None


FIT = ("model: sls\nfit:\n  free: {k: [0.1 N/m, 100 N/m], c: [1e-7 N*s/m, 1e-2 N*s/m]}\n  starts: 4\n"
       "  tolerance: 1e-8\n  data:\n    - {file: r.csv, experiment: {type: relaxation, displacement: -5 nm}}\n")


@pytest.mark.parametrize("text", [
    FIT,
    FIT.replace("model: sls", "model: models/x.yaml\nparameters: {k_e: 7.5 N/m}\nname: x"),
    FIT + "    - {file: c.csv, weight: 2, experiment: {type: creep, force: -35 nN, t_step: 0 s}}\n"
          "    - {file: s.csv, columns: [storage], experiment: {type: dynamic}}\n"
          "    - {file: a.csv, experiment: {type: sweep, base: {type: tapping, cantilever: {k: 4 N/m}}, vary: [setpoint]}}\n",
])
def test_fit_files_are_accepted(text):
    """Issue 17.2: a fit file is told apart by its fit: key and checked against the fit file's tables."""
    assert [e.message for e in errors(load_yaml_text(text))] == []


@pytest.mark.parametrize("text, why", [
    (FIT.replace("  starts: 4", "  startz: 4"), "unknown fit key"),
    (FIT.replace("model: sls\n", ""), "no model"),
    (FIT + "elements:\n  - {type: spring, between: [surface, ground], k: 1}\n", "a fit file defines no network"),
    (FIT + "experiment: {type: dynamic}\n", "a fit file has no experiment: (its data have theirs)"),
    (FIT.replace("displacement: -5 nm}", "displacement: -5 nm, times: [0, 1 us]}"), "times are the data's"),
    (FIT.replace("type: relaxation", "type: tapping"), "tapping is not a fit experiment"),
    (FIT.replace("[0.1 N/m, 100 N/m]", "7.5 N/m"), "bounds are a pair"),
    (FIT.replace("{file: r.csv, ", "{file: r.csv, wieght: 2, "), "unknown data key"),
    (FIT.replace("  starts: 4", "  jacobian: numerical"), "no such jacobian"),
])
def test_fit_file_mistakes_are_rejected_by_the_schema_and_the_loader(tmp_path, text, why):
    from springnet.fitting.spec import load_fit_file
    (tmp_path / "r.csv").write_text("t [us],force [nN]\n0,75\n1,70\n2,66\n")
    assert errors(load_yaml_text(text)), why
    path = tmp_path / "f.yaml"
    path.write_text(text)
    with pytest.raises(SpringnetError):
        load_fit_file(path)
