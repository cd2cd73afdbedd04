"""Deliberately bad input files, each asserting its one-line error message.

Contract (docs/format.md, "Bad input"): on bad input the CLI prints
exactly one line to stderr,

    error: <path>:<line>: <context>: <problem>

where <path> is the file path as given on the command line, <line> is the
1-based YAML line of the offending key or list item, and <context> names
the element as ``element N (type a-b)`` when an element is at fault.  It
exits with code 2, prints no traceback, and leaves no ``summary.json`` in
the output directory.

Every element in these files is written on one line in flow style, so the
line of the element's list item and the line of its offending key coincide.
``test_expected_lines_point_at_the_offending_text`` checks the line numbers
of the table against the files themselves (it needs no package).
"""

import re
import subprocess
import sys
from pathlib import Path

import pytest

import helpers

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
# Paths are handed to the CLI relative to the repository root (the working
# directory of every run), so "the path as given" is checkable exactly.
REL = HERE.relative_to(REPO)

PWNED = Path("/tmp/springnet_pwned")
# an error line quotes at most ~80 characters of any user value
MAX_LINE = 400


def case(file, lines, marker, substrings, context=None, show=True):
    """One bad file.

    lines: None (line not asserted beyond being an integer), or a tuple of
        the acceptable 1-based line numbers (first one is the preferred).
    marker: text that the preferred line of the file must contain (checks
        the table's counting).
    substrings: must all appear in the stderr line (case-sensitive).
    context: the full ``element N (type a-b)`` context where unambiguous;
        asserted in a separate test.
    show: whether ``springnet show FILE`` must reject the file too (False
        for failures that live only in the experiment block).
    """
    return pytest.param(file, lines, marker, substrings, context, show, id=file[:-5])


CASES = [
    case("unknown_key.yaml", (7,), "elemnts:",
         ["unknown key 'elemnts'", "did you mean 'elements'?"]),
    case("unknown_key_in_element.yaml", (7,), "kk: 7.5 N/m",
         ["unknown key 'kk'", "element 1"],
         context="element 1 (spring surface-ground)"),
    case("unknown_element_type.yaml", (9,), "type: sprung",
         ["unknown element type 'sprung'", "did you mean 'spring'?"],
         context="element 2"),
    case("missing_parameter.yaml", (7,), "between: [surface, ground]}",
         ["missing parameter 'k'", "element 1 (spring surface-ground)"],
         context="element 1 (spring surface-ground)"),
    case("undefined_parameter_name.yaml", (9,), "k: kk",
         ["'kk'", "element", "parameters"],
         context="element 2 (spring surface-n1)"),
    case("wrong_unit.yaml", (7,), "k: 5 nm",
         ["element 1 (spring surface-ground)", "N/m"],
         context="element 1 (spring surface-ground)"),
    # The offending line is the dashpot's (preferred) or the parameter's.
    case("wrong_unit_via_parameter.yaml", (10, 6), "type: dashpot",
         ["element", "(dashpot", "dashpot", "s/m"],
         context="element 3 (dashpot n1-ground)"),
    case("bad_quantity.yaml", (7,), 'k: "7.5 N//m"',
         ["element 1", "k"],
         context="element 1 (spring surface-ground)"),
    # Network-level failures: no single offending key, line not pinned.
    case("disconnected.yaml", None, None,
         ["not connected", "a", "b"]),
    case("no_path_to_ground.yaml", None, None,
         ["no path to ground", "surface"]),
    case("nonlinear_rate.yaml", (7,), 'force: "c*v**2"',
         ["not linear in", "v", "element 1 (custom"],
         context="element 1 (custom surface-ground)"),
    case("code_injection.yaml", (6,), "__import__",
         ["not allowed"],
         context="element 1 (custom surface-ground)"),
    case("code_injection_attribute.yaml", (6,), "e.__class__",
         ["not allowed"],
         context="element 1 (custom surface-ground)"),
    # PyYAML reports the unclosed '[' at line 7 (context mark) and the token
    # that broke it at line 10 (problem mark); either is acceptable.
    case("invalid_yaml.yaml", (7, 10), "elements: [",
         ["invalid YAML"]),
    case("unknown_experiment_type.yaml", (11,), "type: relax,",
         ["unknown experiment type 'relax'", "did you mean 'relaxation'?"],
         show=False),
    case("unknown_experiment_key.yaml", (11,), "displacment:",
         ["unknown key 'displacment'", "did you mean 'displacement'?"],
         show=False),
    case("springpot_alpha_one.yaml", (8,), "alpha: 1}",
         ["alpha = 1 must lie strictly between 0 and 1", "a spring or a dashpot"],
         context="element 2 (springpot n1-ground)"),
    case("springpot_wrong_unit.yaml", (7,), "c_alpha: 2 N*s/m",
         ["c_alpha", "wrong unit", "N*s^0.3/m", "springpot coefficient"],
         context="element 2 (springpot n1-ground)"),
    case("springpot_bad_band.yaml", (7,), "band: [1 MHz, 1 Hz]",
         ["band", "0 < f_lo < f_hi"],
         context="element 2 (springpot n1-ground)"),
    # Issue 23: a material's elements all give moduli; a material's bench step is a strain
    case("material_mixed.yaml", (6,), "k: 3 N/m",
         ["mixes stiffness and modulus elements", "gives k", "element 1 (spring surface-ground) gives a modulus (E)"],
         context="element 2 (spring surface-n1)"),
    case("material_displacement.yaml", (8,), "displacement: -5 nm",
         ["displacement is for networks", "is a material", "give strain"], show=False),
    case("nonpositive_dashpot.yaml", (9,), "c: 0}",
         ["element", "dashpot", "positive"],
         context="element 3 (dashpot n1-ground)"),
    case("self_loop.yaml", (11,), "between: [n1, n1]",
         ["element", "same node"],
         context="element 4 (spring n1-n1)"),
    case("missing_probe.yaml", None, None,
         ["probe", "surface"]),
    case("unknown_preset_scene.yaml", (2,), "model: slss",
         ["unknown model 'slss'", "did you mean 'sls'?"]),
    # A mapping or a list where a name or a number goes (no TypeError: unhashable type).
    case("element_type_mapping.yaml", (6,), "type: {x: 1}",
         ["type must be a name (text), not a mapping"],
         context="element 1"),
    case("element_name_list.yaml", (6,), "name: [1]",
         ["name must be a name (text), not a list"],
         context="element 1 (spring surface-ground)"),
    case("between_mapping.yaml", (6,), "between: [{a: 1}, ground]",
         ["between: must list two node names"],
         context="element 1"),
    case("probe_list.yaml", (3,), "probe: [x]",
         ["probe must be a node name, not a list"]),
    case("probe_is_ground.yaml", (3,), "probe: ground",
         ["probe: 'ground' is the fixed node", "probe: surface"]),
    case("tip_force_list.yaml", (3,), "tip_force: [a]",
         ["tip_force must be a name (text), not a list"]),
    case("parameter_mapping.yaml", (4,), "k: {a: 1}",
         ["parameter 'k' must be a number or a quantity string, not a mapping"]),
    case("custom_force_mapping.yaml", (6,), "force: {a: 1}",
         ["force must be a string expression", "not a mapping"],
         context="element 1 (custom surface-ground)"),
    case("experiment_type_list.yaml", (11,), "type: [1, 2, 3]",
         ["experiment type must be a name (text), not a list"],
         show=False),
    case("scene_model_mapping.yaml", (2,), "model: {a: 1}",
         ["model: must be a preset name or a path, not a mapping"]),
    case("scene_parameter_mapping.yaml", (4,), "k: {a: 1}",
         ["parameter 'k' must be a number or a quantity string, not a mapping"]),
    # Quantities must be finite doubles.
    case("duration_huge_integer.yaml", (11,), "duration: 1111",
         ["duration = an integer of about 400 digits is too large (beyond double precision)"],
         show=False),
    case("parameter_overflow.yaml", (6, 4), "type: spring",
         ["k (parameter 'k')", "is too large (beyond double precision)"],
         context="element 1 (spring surface-ground)"),
    case("duration_nan.yaml", (11,), "duration: .nan",
         ["duration = nan is not a number (NaN)"],
         show=False),
    case("t_step_inf.yaml", (11,), "t_step: .inf",
         ["t_step = inf is not finite"],
         show=False),
    # Force laws whose numbers are no finite real doubles, or that nest too deep.
    case("force_power_tower.yaml", (6,), "((((9**64)**64)**64)**64)**64",
         ["(9**64)**64 overflows double precision"],
         context="element 1 (custom surface-ground)"),
    case("force_overflow.yaml", (7,), 'force: "exp(1e10)*e + c*v"',
         ["exp(1e10) overflows double precision"],
         context="element 1 (custom surface-ground)"),
    case("force_imaginary.yaml", (6,), 'force: "sqrt(-1)*e + k*e"',
         ["sqrt(-1) is not real"],
         context="element 1 (custom surface-ground)"),
    case("force_division_by_zero.yaml", (6,), 'force: "1/0*e + k*e"',
         ["1/0 is a division by zero"],
         context="element 1 (custom surface-ground)"),
    case("force_nested.yaml", (6,), "force: \"-----",
         ["is nested more than 50 levels deep"],
         context="element 1 (custom surface-ground)"),
    # Every additive term of a custom law must be a force.
    case("force_dimension.yaml", (7,), 'force: "k + c*v"',
         ["force 'k + c*v': the term k is N/m but a force law's terms must be forces (N)"],
         context="element 1 (custom surface-ground)"),
    case("force_dimension_inferred.yaml", (6,), 'force: "k*e + k*v"',
         ["the term k*v is N/s", "k, a bare number, taken as N/m"],
         context="element 1 (custom surface-ground)"),
    case("force_dimension_exp.yaml", (7,), 'force: "k*e*exp(e)"',
         ["the argument of exp is m but must be dimensionless"],
         context="element 2 (custom surface-ground)"),
    case("force_dimension_shared.yaml", (7,), 'force: "k"',
         ["the term k is N/m", "k is the k of element 1 (spring surface-ground)"],
         context="element 2 (custom surface-ground)"),
    # Experiments that cannot give a meaningful result.
    case("dynamic_negative_f_min.yaml", (11,), "f_min: -1 Hz",
         ["f_min = -1 Hz must be positive"],
         show=False),
    case("dynamic_f_max_below_f_min.yaml", (11,), "f_max: 1 kHz",
         ["f_max = 1000 Hz must be above f_min"],
         show=False),
    case("dynamic_no_points.yaml", (11,), "points: 0",
         ["points must be at least 1"],
         show=False),
    case("relaxation_short_duration.yaml", (11,), "duration: 10 us",
         ["duration = 1e-05 s must be longer than t_step = 2e-05 s"],
         show=False),
    case("relaxation_one_point.yaml", (11,), "points: 1",
         ["points = 1 must be at least 2"],
         show=False),
    case("creep_zero_duration.yaml", (11,), "duration: 0 s",
         ["duration = 0 s must be positive"],
         show=False),
    case("tapping_tip_nan.yaml", (14,), "tip: {R: .nan",
         ["R = nan is not a number (NaN)"],
         show=False),
    # A static sample law's parameters are checked like a network's elements.
    case("static_law_zero_modulus.yaml", (6,), "E_tip: 0 GPa",
         ["tip_force dmt_gotsmann: parameter 'E_tip' = 0 Pa must be positive"]),
    case("solver_unknown_method.yaml", (12,), "solver: {method: Euler}",
         ["solver.method 'Euler' is unknown (known: RK23, RK45, DOP853, Radau, BDF, LSODA", "ExpDOP853)"],
         show=False),
    case("prescribed_huge_amplitude.yaml", (12,), "amplitude: 1e200 m",
         ["experiment prescribed: amplitude = 1e+200 m is above the 1 m springnet accepts"],
         show=False),
    case("prescribed_too_many_samples.yaml", (12,), "samples_per_period: 1000000000",
         ["cycles x samples_per_period = 3 x 1000000000 must lie between 1 and the 1000000 samples"],
         show=False),
    # A node that one element only joins (a misspelt node name).
    case("dangling_node.yaml", (10,), "between: [n1, grund]",
         ["node 'grund' is joined by one element only", "did you mean 'ground'?"],
         context="element 3 (dashpot n1-grund)"),
    # Hostile files: refused when loaded, quickly and in one line.
    case("alias_bomb.yaml", (7,), "f: &f",
         ["the file expands to more than 100000 values (YAML aliases?); springnet refuses it"]),
    case("deep_nesting.yaml", (11,), "junk: [[[[",
         ["lists and mappings nested more than 32 deep"]),
    case("not_utf8.yaml", (6,), "c: 50",
         ["the file is not UTF-8 text (byte 0xb5 at offset"]),
    case("control_character.yaml", (6,), "c: 5e-5",
         ["invalid YAML: the special character #x0000 is not allowed in YAML text"]),
    case("scene_model_name_too_long.yaml", (2,), "model: aaaa",
         ["model: 'aaaa", "...': cannot use this path (file name too long)"]),
    # A user's value is quoted with its control characters escaped (no terminal escape sequence).
    case("element_type_escape.yaml", (6,), "spr\\e[31ming",
         ["unknown element type 'spr\\x1b[31ming'"],
         context="element 2"),
    # A sweep's base blocks and vary names are checked when the experiment block is read.
    case("sweep_base_cantilever_scalar.yaml", (8,), "cantilever: 12",
         ["experiment sweep: base: cantilever: must be a mapping, not 12"],
         show=False),
    case("sweep_vary_not_a_name.yaml", (7,), '"f0 xxxx',
         ["experiment sweep: vary: 'f0 xxx", "...' is not a name such as setpoint"],
         show=False),
    case("secret_keys.yaml", (2,), "api_token:",
         ["unknown key 'api_token'"]),
    # model: must name a preset or a .yaml/.yml model file; nothing of another file is quoted.
    case("scene_model_passwd.yaml", (2,), "model: /etc/passwd",
         ["model: '/etc/passwd' is not a springnet model file (.yaml or .yml)"]),
    case("scene_model_secret.yaml", (2,), "model: secret_keys.yaml",
         ["model: 'secret_keys.yaml' is not a springnet model file"]),
    # Issue 17: an unknown key inside an element is named, with a suggestion, before between: is read.
    case("element_misspelt_between.yaml", (6,), "betwen: [surface, n1]",
         ["unknown key 'betwen' (did you mean 'between'?)", "(spring takes: k, E)"],
         context="element 2 (spring)"),
    # Issue 17: a scene's override is blamed at the scene's line, the preset's element following.
    case("scene_override_negative_dashpot.yaml", (4,), "c: -1e-5 N*s/m",
         ["parameter 'c' (used by element 3 (dashpot n1-ground) of ", "sls.yaml:11)", "c = -1e-05 N*s/m must be positive"]),
    # Issue 17: the key the user wrote (Q), not modes.
    case("tapping_four_modes.yaml", (7,), "Q: [220, 450, 750, 900]",
         ["experiment cantilever: cantilever.Q lists 4 quality factors (4 modes); 1 to 3 modes are supported"],
         show=False),
    case("dynamic_frequency_negative.yaml", (5,), "frequencies: [1 kHz, -2 kHz]",
         ["experiment dynamic: frequencies: -2000 Hz must be positive"],
         show=False),
    # Issue 18: each with its file and line.
    case("sweep_vary_empty.yaml", (7,), "z_c: []",
         ["experiment sweep: vary: z_c: the list is empty, a grid of no points"],
         show=False),
    case("ramp_starts_in_contact.yaml", (5,), "from: 0 nm",
         ["experiment ramp: the ramp starts in contact: from = 0 nm"],
         show=False),
    case("approach_z_c_scalar.yaml", (5,), "z_c: 10 nm",
         ["experiment approach: z_c = '10 nm' must be a mapping (the z_c grid: {from: 120 nm, to: 10 nm, step: 0.5 nm})"],
         show=False),
    case("approach_tiny_step.yaml", (6,), "step: 1e-200 nm",
         ["the grid has about 1.1e+202 points per direction; springnet runs at most 20000 (make step at least"],
         show=False),
    case("approach_underflowing_step.yaml", (5,), "step: 1e-300 nm",
         ["step = '1e-300 nm' is too small (beyond double precision"],
         show=False),
    case("parameter_underflow.yaml", (6, 3), "k: k}",
         ["k (parameter 'k') = '1e-400 N/m' is too small (beyond double precision: it would be 0"],
         context="element 2 (spring surface-n1)"),
    case("scene_cycle_self.yaml", (2,), "model: scene_cycle_self.yaml",
         ["refers back to a scene that leads here: the scene files form a cycle",
          "scene_cycle_self.yaml -> ", "/scene_cycle_self.yaml)"]),
    case("node_named_yes.yaml", (6,), "between: [surface, yes]",
         ["between: true is not a node name (YAML reads yes unquoted as true: write the name in quotes, e.g. "
          "between: [surface, 'yes'])"],
         context="element 2 (spring)"),
]

ELEMENT_CASES = [p for p in CASES if p.values[4] is not None]
SHOW_CASES = [p for p in CASES if p.values[5]]


def run_cli_subprocess(*args):
    """The real thing: a new interpreter, as a user runs it."""
    return subprocess.run(
        [sys.executable, "-m", "springnet", *args],
        capture_output=True, text=True, timeout=120, cwd=REPO,
    )


def run_cli(*args):
    """In-process ``springnet.cli.main`` from the repository (helpers.run_cli: fast, one import for the whole
    table); an escaping exception is reported as the traceback a user would have seen."""
    return helpers.run_cli(*args, cwd=REPO)


def simulate(path, out):
    return run_cli("simulate", str(path), "--out", str(out))


def describe(proc):
    return (f"exit code {proc.returncode}\n--- stderr ---\n{proc.stderr}"
            f"--- stdout ---\n{proc.stdout}")


def assert_one_error_line(proc, given_path):
    """Exit 2, exactly one stderr line of the contract's form, no traceback.

    Returns (line_number, line).
    """
    why = describe(proc)
    assert proc.returncode == 2, why
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout, why
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, why
    line = lines[0]
    assert Path(given_path).name in line, why
    # A top-level problem has no element context, so only "<message>" is
    # required after the line; element contexts are checked separately.
    m = re.match(re.escape(f"error: {given_path}:") + r"(\d+): (.+)$", line)
    assert m, f"not of the form 'error: {given_path}:<line>: <message>'\n" + why
    return int(m.group(1)), line


def _reset_pwned():
    if PWNED.exists():
        PWNED.unlink()


@pytest.mark.parametrize("file, lines, marker, substrings, context, show", CASES)
def test_expected_lines_point_at_the_offending_text(file, lines, marker, substrings,
                                                    context, show):
    text = (HERE / file).read_text(encoding="utf-8", errors="replace").splitlines()
    if lines is not None:
        assert marker in text[lines[0] - 1], (file, lines[0], text[lines[0] - 1])


@pytest.mark.parametrize("file, lines, marker, substrings, context, show", CASES)
def test_simulate_rejects(file, lines, marker, substrings, context, show, tmp_path):
    path = REL / file
    out = tmp_path / "out"
    _reset_pwned()
    proc = simulate(path, out)
    assert not PWNED.exists(), "the force expression was executed:\n" + describe(proc)
    lineno, line = assert_one_error_line(proc, path)
    for s in substrings:
        assert s in line, f"missing {s!r}\n" + describe(proc)
    assert len(line) < MAX_LINE, f"an error line of {len(line)} characters\n" + describe(proc)[:2000]
    if lines is not None:
        assert lineno in lines, f"line {lineno}, expected one of {lines}\n" + describe(proc)
    assert not (out / "summary.json").exists(), "output presented as complete"


@pytest.mark.parametrize("file, lines, marker, substrings, context, show", ELEMENT_CASES)
def test_element_context(file, lines, marker, substrings, context, show, tmp_path):
    path = REL / file
    proc = simulate(path, tmp_path / "out")
    _, line = assert_one_error_line(proc, path)
    if context.endswith(")"):
        # The full form: "error: <path>:<N>: element N (type a-b): <problem>".
        assert f": {context}: " in line, f"missing ': {context}: '\n" + describe(proc)
    else:
        assert context in line, f"missing context {context!r}\n" + describe(proc)


@pytest.mark.parametrize("file, lines, marker, substrings, context, show", SHOW_CASES)
def test_show_rejects(file, lines, marker, substrings, context, show):
    path = REL / file
    _reset_pwned()
    proc = run_cli("show", str(path))
    assert not PWNED.exists(), "the force expression was executed:\n" + describe(proc)
    _, line = assert_one_error_line(proc, path)
    for s in substrings:
        assert s in line, f"missing {s!r}\n" + describe(proc)


def test_code_injection_leaves_no_trace(tmp_path):
    _reset_pwned()
    proc = simulate(REL / "code_injection.yaml", tmp_path / "out")
    assert proc.returncode == 2, describe(proc)
    assert "not allowed" in proc.stderr, describe(proc)
    assert not PWNED.exists(), "the force expression was executed"


def test_set_unknown_name(tmp_path):
    path = REL / "good_sls.yaml"
    out = tmp_path / "out"
    proc = run_cli("simulate", str(path), "--out", str(out), "--set", "nonexistent=3")
    why = describe(proc)
    assert proc.returncode == 2, why
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout, why
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, why
    assert lines[0].startswith("error: "), why
    assert "nonexistent" in lines[0], why
    assert not (out / "summary.json").exists(), "output presented as complete"


def test_missing_file(tmp_path):
    path = REL / "no_such_model.yaml"
    out = tmp_path / "out"
    proc = simulate(path, out)
    why = describe(proc)
    assert proc.returncode == 2, why
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout, why
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, why
    assert lines[0].startswith("error: "), why
    assert "no_such_model.yaml" in lines[0], why
    # Case-insensitive: the OS wording is "No such file or directory".
    assert "no such file" in lines[0].lower(), why
    assert not (out / "summary.json").exists()


def test_good_model_simulates(tmp_path):
    """The harness detects success too: the valid model runs and completes."""
    out = tmp_path / "out"
    proc = simulate(REL / "good_sls.yaml", out)
    why = describe(proc)
    assert proc.returncode == 0, why
    assert "Traceback" not in proc.stderr, why
    assert (out / "summary.json").is_file(), why
    assert (out / "timeseries.csv").is_file(), why


def test_good_model_shows():
    proc = run_cli("show", str(REL / "good_sls.yaml"))
    assert proc.returncode == 0, describe(proc)
    assert "Traceback" not in proc.stderr, describe(proc)


@pytest.mark.parametrize("file", ["unknown_element_type.yaml", "code_injection.yaml", "wrong_unit.yaml"])
def test_real_process_exit_code_and_single_line(file, tmp_path):
    """The same contract through a real interpreter (exit status, stderr, no traceback)."""
    path = REL / file
    _reset_pwned()
    proc = run_cli_subprocess("simulate", str(path), "--out", str(tmp_path / "out"))
    assert not PWNED.exists()
    assert_one_error_line(proc, path)
    assert not (tmp_path / "out" / "summary.json").exists()


def assert_one_error(proc, *substrings):
    """Exit 2, exactly one stderr line starting 'error: ', no traceback, every substring in it."""
    why = describe(proc)
    assert proc.returncode == 2, why
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout, why
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), why
    for s in substrings:
        assert s in lines[0], f"missing {s!r}\n" + why
    assert len(lines[0]) < MAX_LINE, why[:2000]
    return lines[0]


@pytest.mark.parametrize("file, substrings", [
    ("tapping_huge_q.yaml", ["cantilever.Q[0] = 1e+308 is above the 1e+08 springnet accepts"]),
    ("tapping_zero_ratio.yaml", ["cantilever.frequency_ratios[1] = 0 must be positive and finite"]),
    ("tapping_huge_amplitude.yaml", ["cantilever.free_amplitude = 1e+293 m is above the 1 m springnet accepts"]),
])
def test_cantilever_rejects(file, substrings, tmp_path):
    """Cantilever values that end in a ZeroDivisionError later. (tapping.parse_cantilever gives these no
    line number, so they are not in CASES.)"""
    path = REL / file
    line = assert_one_error(simulate(path, tmp_path / "out"), str(path), "experiment cantilever", *substrings)
    assert not (tmp_path / "out" / "summary.json").exists(), line


@pytest.mark.parametrize("file, secrets", [
    ("scene_model_passwd.yaml", ["root", "/bin/"]),
    ("scene_model_secret.yaml", ["api_token", "abc123", "password", "hunter2"]),
])
def test_model_reference_quotes_nothing_of_a_foreign_file(file, secrets, tmp_path):
    line = assert_one_error(simulate(REL / file, tmp_path / "out"), "is not a springnet model file")
    for s in secrets:
        assert s not in line, line


def test_error_inside_a_referenced_model_names_that_file(tmp_path):
    """model: of a legitimate .yaml model with a typo: the message points into that model file."""
    scene = tmp_path / "scene.yaml"
    scene.write_text(f"model: {HERE / 'unknown_key.yaml'}\n"
                     "experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}\n")
    assert_one_error(simulate(scene, tmp_path / "out"), f"{HERE / 'unknown_key.yaml'}:7: ",
                     "unknown key 'elemnts'")


def test_directory_is_not_a_model_file(tmp_path):
    line = assert_one_error(simulate(REL, tmp_path / "out"), str(REL), "is a directory, not a model file")
    assert "no such file" not in line.lower()


def test_alias_bomb_is_refused_quickly(tmp_path):
    import time
    t0 = time.perf_counter()
    assert_one_error(run_cli("show", str(REL / "alias_bomb.yaml")), "expands to more than 100000 values")
    assert time.perf_counter() - t0 < 5


# -- issue 17/18: a value that came from elsewhere is reported where it was written --------------------
@pytest.mark.parametrize("setting, substrings", [
    ("experiment.duratio=3us", ["error: --set experiment.duratio=3us: experiment relaxation: unknown key 'duratio' "
                                "(did you mean 'duration'?)"]),
    ("c=-1e-5 N*s/m", ["error: --set c=-1e-5 N*s/m: parameter 'c' (used by element 3 (dashpot n1-ground) of ",
                       "c = -1e-05 N*s/m must be positive"]),
    ("experiment.cantilever.Q=[220, 450, 750, 900]", ["error: --set experiment.cantilever.Q=[220, 450, 750, 900]: "]),
])
def test_an_override_is_named_not_the_preset(setting, substrings, tmp_path):
    """--set on a preset: the message names the --set, not a line of the installed preset."""
    line = assert_one_error(run_cli("simulate", "sls", "--out", str(tmp_path / "out"), "--set", setting), *substrings)
    assert not re.match(r"error: [^ ]*sls\.yaml:\d+", line), line


def test_a_cycle_of_scene_files_names_them(tmp_path):
    (tmp_path / "a.yaml").write_text("model: b.yaml\n")
    (tmp_path / "b.yaml").write_text("model: a.yaml\n")
    line = assert_one_error(simulate(tmp_path / "a.yaml", tmp_path / "out"), "b.yaml:1: model: 'a.yaml'",
                            "the scene files form a cycle (", "a.yaml -> ", "b.yaml -> ")
    assert "nest" not in line, line


def test_scenes_nested_too_deeply_say_where(tmp_path):
    for i in range(1, 7):
        (tmp_path / f"d{i}.yaml").write_text(f"model: d{i + 1}.yaml\n")
    (tmp_path / "d7.yaml").write_text("model: sls\n")
    assert_one_error(simulate(tmp_path / "d1.yaml", tmp_path / "out"), "d5.yaml:1: scene files nest more than 4 deep",
                     "d1.yaml -> ", "-> d6.yaml")
    proc = run_cli("show", str(tmp_path / "d4.yaml"))          # four levels of model: are fine
    assert proc.returncode == 0, describe(proc)
