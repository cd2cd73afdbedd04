"""Units everywhere: the readable formatter, the column/summary unit table, CSV headers ``name [unit]`` and
reading them back, summary.json's ``units`` map (and no Python reprs), the terminal summary and the plot
labels agreeing with the files."""
import contextlib
import io
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

import springnet
from springnet.errors import SpringnetError
from springnet.io.columns import header, read_csv, split_header, unit_of
from springnet.io.units import PREFIXES, human, si_factor
from springnet.cli import main


# ---------------------------------------------------------------------------- human()
@pytest.mark.parametrize("value, unit, text", [
    (8.13e-8, "m", "81.3 nm"), (2.71e-18, "J", "2.71 aJ"), (104.2, "deg", "104 deg"), (4.0, "N/m", "4 N/m"),
    (12.3e-3, "s", "12.3 ms"), (75e3, "Hz", "75 kHz"), (5e-5, "N*s/m", "50 µN*s/m"),
    # prefix boundaries: the value is rounded to 3 digits before the prefix is chosen
    (999.4e-9, "m", "999 nm"), (999.6e-9, "m", "1 µm"), (1e-6, "m", "1 µm"), (1e-3, "s", "1 ms"),
    (0.9996, "N", "1 N"), (1000.0, "Hz", "1 kHz"), (1e-24, "J", "1 yJ"),
    (1e-30, "J", "1e-30 J"), (1e22, "Hz", "1e+22 Hz"),               # beyond yocto..exa
    (0.0, "J", "0 J"), (-2.61e-18, "J", "-2.61 aJ"), (-999.6e-12, "N", "-1 nN"),
    (float("nan"), "m", "nan m"), (float("inf"), "N", "inf N"), (float("-inf"), "N", "-inf N"),
    (0.81439, "1", "0.814"), (0.81439, "", "0.814"), (4000.0, "1", "4000"), (1e-7, "1", "1e-07"),
    (48, "1", "48"), (3, "s", "3 s"), (True, "1", "true"), (None, "m", "none"), (0.5, "%", "0.5 %"),
])
def test_human(value, unit, text):
    assert human(value, unit) == text


def test_human_digits():
    assert human(8.13456e-8, "m", digits=5) == "81.346 nm"
    assert human(1234.5, "1", digits=2) == "1200"


def test_si_factor_is_exact_for_powers_of_ten():
    factor, divide = si_factor("nN", "N")
    assert (factor, divide) == (1e9, True) and 35.0 / factor == 3.5e-08
    assert si_factor("kHz", "Hz") == (1000.0, False)
    assert si_factor("deg", "deg") == (1.0, False) and si_factor("", "1") == (1.0, False)
    assert si_factor("%", "1") == (100.0, True)
    with pytest.raises(SpringnetError, match="wrong unit"):
        si_factor("m", "N")


# ---------------------------------------------------------------------------- the unit table
@pytest.mark.parametrize("name, unit", [
    ("t", "s"), ("force", "N"), ("surface", "m"), ("storage", "N/m"), ("loss", "N/m"), ("frequency", "Hz"),
    ("phase_deg", "deg"), ("dissipated_energy", "J"), ("setpoint", "1"), ("contact", "1"),
    ("x_n1", "m"), ("x_A", "m"), ("v_n1", "m/s"), ("z1", "m"), ("z3", "m"), ("v2", "m/s"),
    ("force_k_e", "N"), ("force_custom_surface_ground", "N"), ("power_c1", "W"),
    ("wall_time_s", "s"), ("budget.max_wall_time_s", "s"), ("solver.atol", "m"), ("runs.amplitude", "m"),
    ("shooting.picard_periods", "1"), ("surface_drift_per_period", "m"), ("error", None), ("k", None),
])
def test_unit_of(name, unit):
    assert unit_of(name) == unit


def test_headers():
    assert header("force", "N") == "force [N]" and header("setpoint", "1") == "setpoint"
    assert header("error", None) == "error"
    assert split_header("force [nN]") == ("force", "nN") and split_header(" t  [ms] ") == ("t", "ms")
    assert split_header("cantilever.k [N/m]") == ("cantilever.k", "N/m")
    assert split_header("setpoint") == ("setpoint", None) and split_header("a [1]") == ("a", "1")


# ---------------------------------------------------------------------------- read_csv
def test_read_csv_converts_measured_units(tmp_path):
    f = tmp_path / "measured.csv"
    f.write_text("t [ms],force [nN],phase_deg [deg],setpoint,contact_fraction [%],f0 [kHz],note\n"
                 "0,1.5,90,0.5,10,75,a\n2.5,-35,100.5,,20,80,b\n")
    d = read_csv(f)
    assert list(d) == ["t", "force", "phase_deg", "setpoint", "contact_fraction", "f0", "note"]
    np.testing.assert_array_equal(d["t"], [0.0, 2.5e-3])
    np.testing.assert_array_equal(d["force"], [1.5e-9, -3.5e-8])
    np.testing.assert_array_equal(d["phase_deg"], [90.0, 100.5])       # degrees stay degrees
    assert d["setpoint"][0] == 0.5 and math.isnan(d["setpoint"][1])
    np.testing.assert_allclose(d["contact_fraction"], [0.1, 0.2], rtol=1e-15)
    np.testing.assert_array_equal(d["f0"], [75e3, 80e3])               # an unknown name: SI base units
    assert list(d["note"]) == ["a", "b"]


@pytest.mark.parametrize("text, message", [
    ("force [m]\n1\n", r"bad\.csv:1: the unit \[m\] of column 'force'.*wrong unit"),
    ("t [parsec^^2]\n1\n", r"bad\.csv:1: the unit \[parsec\^\^2\] of column 't'"),
    ("t [s],force [N]\n1,2\n3\n", r"bad\.csv:3: this row has 1 values but the header names 2 columns"),
    ("t [s],t [ms]\n1,2\n", r"bad\.csv:1: column 't' appears twice"),
    ("", r"bad\.csv: the data file is empty"),
    ("# only a comment\n\n", r"bad\.csv: the data file is empty"),
    ("t [s],force [N]\n", r"bad\.csv:1: the data file has a header but no rows"),
])
def test_read_csv_refuses_in_one_line(tmp_path, text, message):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(SpringnetError, match=message):
        read_csv(f)


def test_read_csv_of_a_missing_file(tmp_path):
    with pytest.raises(SpringnetError, match="nothere.csv: no such data file"):
        read_csv(tmp_path / "nothere.csv")


def test_read_csv_reads_the_projects_own_data_comments_and_blank_lines_skipped(tmp_path):
    """Issue 17.1: springnet.read_csv is the reader of `springnet fit` (one reader): '#' lines are comments and
    blank lines are skipped, as docs/fitting.md says; the example data of examples/fit/ read as they are."""
    f = tmp_path / "c.csv"
    f.write_text("# a comment\nt [ms],force [nN]\n0,1\n\n# another\n1,2\n")
    d = springnet.read_csv(f)
    np.testing.assert_array_equal(d["t"], [0.0, 1e-3])
    np.testing.assert_array_equal(d["force"], [1e-9, 2e-9])
    examples = Path(__file__).resolve().parents[2] / "examples" / "fit"
    relax = springnet.read_csv(examples / "relaxation.csv")
    assert list(relax) == ["t", "force"] and relax["t"].size == 201 and relax["t"][1] == 1e-6
    afm = springnet.read_csv(examples / "afm.csv")
    assert afm["setpoint"][0] == 0.5 and afm["dissipated_energy"][0] == pytest.approx(150.8430233 * 1.602176634e-19)


@pytest.mark.parametrize("cell", ["7_5", "1_000.5", "\u0661\u0662"])
def test_a_cell_python_float_would_misread_is_text(tmp_path, cell):
    """Issue 18.17: Python's float() reads '7_5' as 75 (and Arabic-Indic digits as digits); the reader does not:
    read_csv keeps such a column as text, and a fit refuses the cell with its line."""
    from springnet.io.columns import read_table
    f = tmp_path / "u.csv"
    f.write_text(f"t [s],force [N]\n0,1\n1,{cell}\n", encoding="utf-8")
    assert read_csv(f)["force"].dtype.kind == "U"
    with pytest.raises(SpringnetError, match=r"u\.csv:3: column 'force': '.*' is not a number"):
        read_table(f).column("force", "N")


def test_a_fifo_is_refused_at_once(tmp_path):
    """Issue 18.7: a FIFO (or a device) as a data file is refused before it is read (reading one blocks)."""
    import os
    import threading
    fifo = tmp_path / "data.csv"
    os.mkfifo(fifo)
    result = {}

    def read():
        try:
            read_csv(fifo)
        except SpringnetError as err:
            result["error"] = str(err)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    reader.join(10)
    if reader.is_alive():                      # unblock the reader (a writer opens the FIFO and closes it)
        with open(fifo, "w"):
            pass
        reader.join(5)
        pytest.fail("reading a FIFO blocked")
    assert "is not a regular file" in result["error"] and "data.csv" in result["error"]


def test_timeseries_and_spectrum_round_trip(tmp_path):
    m = springnet.load("sls")
    r = m.relaxation("-5 nm", "200 us", "20 us", points=50)
    r.save(tmp_path / "rel")
    back = read_csv(tmp_path / "rel" / "timeseries.csv")
    assert list(back) == list(r.timeseries)                          # the names before the bracket kept
    for k, v in r.timeseries.items():
        np.testing.assert_array_equal(back[k], v)
    first = (tmp_path / "rel" / "timeseries.csv").read_text().splitlines()[0]
    assert first == "t [s],force [N],surface [m],x_n1 [m],force_k_e [N],force_k [N],force_c [N],power_c [W]"
    d = m.dynamic(points=7)
    d.save(tmp_path / "dyn")
    assert (tmp_path / "dyn" / "spectrum.csv").read_text().splitlines()[0] == \
        "frequency [Hz],storage [N/m],loss [N/m],loss_tangent"
    np.testing.assert_array_equal(read_csv(tmp_path / "dyn" / "spectrum.csv")["storage"], d.spectrum["storage"])


# ---------------------------------------------------------------------------- every experiment type, from the CLI
SCENES = {
    "relaxation": "model: sls\nexperiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us, "
                  "points: 40}\n",
    "creep": "name: cubic\nparameters: {k: 5 N/m, k3: 2e17, c: 1e-5 N*s/m}\nelements:\n"
             "  - {type: custom, between: [surface, ground], force: \"k*e + k3*e**3\"}\n"
             "  - {type: dashpot, between: [surface, ground], c: c}\n"
             "experiment: {type: creep, force: -35 nN, duration: 30 us, points: 30}\n",
    "dynamic": "model: wiechert\nexperiment: {type: dynamic, f_min: 1 Hz, f_max: 1 MHz, points: 20}\n",
    "prescribed": "model: maxwell\nexperiment: {type: prescribed, z_c: 80 nm, amplitude: 100 nm, frequency: 25 kHz, "
                  "cycles: 1, samples_per_period: 200}\n",
    "tapping": "model: sls\nexperiment: {type: tapping, setpoint: 0.7, cantilever: {Q: [100]}, "
               "steady: {window: 4}, samples_per_period: 100}\n",
    "sweep": "model: sls\nexperiment:\n  type: sweep\n  base: {type: tapping, z_c: 80 nm, cantilever: {Q: [40]}}\n"
             "  vary: {f0: [60 kHz], c: [5e-5 N*s/m, 2e-5], setpoint: [0.7]}\n",
    "ramp": "model: sls\nexperiment: {type: ramp, from: 10 nm, to: -3 nm, velocity: 5 um/s, points: 100}\n",
    "approach": "model: dmt_garcia\nexperiment: {type: approach, z_c: {from: 3 nm, to: 1 nm, step: 0.5 nm}, "
                "cantilever: {Q: [220], free_amplitude: 2 nm}}\n",
}
REPR = re.compile(r"<|object at|\b[A-Z]\w*\(\w+=")


@pytest.fixture(scope="module")
def runs(tmp_path_factory, simulate_scenes):
    """Every experiment type run by ``springnet simulate``: (summary, folder, stdout)."""
    done = simulate_scenes(SCENES, tmp_path_factory.mktemp("units"))
    return {kind: (s, folder, stdout) for kind, (s, folder, stdout, _) in done.items()}


def _leaves(node, path=""):
    if isinstance(node, dict):
        for k, v in node.items():
            if path or k not in ("units", "files"):
                yield from _leaves(v, f"{path}.{k}" if path else k)
    elif isinstance(node, list):
        for v in node:
            yield from _leaves(v, path)
    else:
        yield path, node


@pytest.mark.parametrize("kind", sorted(SCENES))
def test_summary_has_no_repr_and_a_unit_for_every_number(runs, kind):
    s, _, _ = runs[kind]
    leaves = list(_leaves(s))
    reprs = [(p, v) for p, v in leaves if isinstance(v, str) and REPR.search(v)]
    assert not reprs, reprs
    numbers = {p for p, v in leaves if isinstance(v, (int, float)) and not isinstance(v, bool)}
    assert numbers and not numbers - set(s["units"]), sorted(numbers - set(s["units"]))
    assert all(isinstance(u, str) and u for u in s["units"].values())


@pytest.mark.parametrize("kind", sorted(SCENES))
def test_every_summary_carries_its_warnings(runs, kind):
    """Issue 17.6: every summary.json has ``warnings``, a list (empty when there are none), and so has every
    row of a sweep's ``runs``."""
    s, _, _ = runs[kind]
    assert isinstance(s["warnings"], list) and all(isinstance(w, str) for w in s["warnings"]), s.get("warnings")
    for row in s.get("runs") or []:
        assert isinstance(row["warnings"], list), row


def test_printed_warnings_are_the_summary_warnings(tmp_path):
    """Issue 17.6: a tapping run over a lone dashpot (no recovery: no steady state) prints a ``warning:`` line;
    summary.json's ``warnings`` holds that line, and every other printed one."""
    scene = tmp_path / "dashpot.yaml"
    scene.write_text("name: lone_dashpot\nparameters: {c: 1e-6 N*s/m}\n"
                     "elements:\n  - {type: dashpot, between: [surface, ground], c: c}\n"
                     "experiment: {type: tapping, z_c: 80 nm, cantilever: {Q: [220]}, steady: {window: 4}}\n")
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        rc = main(["simulate", str(scene), "--out", str(tmp_path / "out"), "--quiet"])
    assert rc == 0
    printed = [ln[len("warning: "):] for ln in err.getvalue().splitlines() if ln.startswith("warning: ")]
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert printed and s["steady_state"] is False
    assert s["warnings"] == printed


def test_summary_units_of_the_parts(runs):
    tap = runs["tapping"][0]
    assert tap["parameters"]["cantilever"]["Q"] == [100.0] and tap["cantilever"]["f0"] == 75e3
    assert tap["tip"] == {"R": 1e-8, "hamaker": 2e-19, "a0": 2e-10}
    u = tap["units"]
    assert (u["dissipated_energy"], u["amplitude"], u["phase_deg"], u["setpoint"]) == ("J", "m", "deg", "1")
    assert (u["cantilever.k"], u["cantilever.f0"], u["tip.hamaker"], u["parameters.cantilever.free_amplitude"]) \
        == ("N/m", "Hz", "J", "m")
    assert u["model_parameters.c"] == "N*s/m" and u["history.dissipated_energy"] == "J"
    assert runs["creep"][0]["units"]["model_parameters.k3"] == "N/m^3"        # a bare number, by its use
    sweep = runs["sweep"][0]
    assert sweep["parameters"]["base"] == {"type": "tapping", "z_c": 8e-08, "cantilever": {"Q": [40.0]}}
    assert sweep["parameters"]["vary"] == sweep["vary"] == {"f0": [60e3], "c": [5e-5, 2e-5], "setpoint": [0.7]}
    assert (sweep["units"]["runs.f0"], sweep["units"]["runs.c"], sweep["units"]["parameters.base.z_c"]) == \
        ("Hz", "N*s/m", "m")


CSV_FILES = {"relaxation": "timeseries.csv", "creep": "timeseries.csv", "dynamic": "spectrum.csv",
             "prescribed": "timeseries.csv", "tapping": "timeseries.csv", "sweep": "sweep.csv",
             "ramp": "timeseries.csv", "approach": "approach.csv"}


@pytest.mark.parametrize("kind", sorted(SCENES))
def test_csv_headers_agree_with_summary_units(runs, kind):
    s, folder, _ = runs[kind]
    heads = (folder / CSV_FILES[kind]).read_text().splitlines()[0].split(",")
    prefix = "runs." if kind == "sweep" else ""
    for h in heads:
        name, unit = split_header(h)
        want = (s["units"].get(prefix + name) if kind == "sweep" else None) or unit_of(name)
        assert want is not None or name in ("error",), (kind, h)
        assert h == header(name, want), (kind, h, want)
    assert "t [s]" in heads or "frequency [Hz]" in heads or "f0 [Hz]" in heads or "z_c [m]" in heads


def _prefixed_forms(unit):
    return {p + unit for p in PREFIXES.values()}


@pytest.mark.parametrize("kind", sorted(SCENES))
def test_terminal_values_carry_the_summary_units(runs, kind):
    s, _, stdout = runs[kind]
    lines = stdout.splitlines()
    assert re.fullmatch(rf"{s['model']}: {kind} in [\d.]+ [mµ]?s", lines[0]), lines[0]
    checked = 0
    for line in lines[1:]:
        if line.startswith("wrote "):
            break
        # a term of a balance is indented under its total, which says "the sum of:"
        m = re.fullmatch(r"  (?:  )?(\S+) += (.+?)(?:  +(\w+)(?:, the sum of:)?|  +the sum of:)?", line)
        assert m, line
        key = m.group(3) or m.group(1)
        value = m.group(2)
        unit = s["units"].get(key)
        if unit in ("J",):
            number = r"-?[\d.]+(e[-+]\d+)?"
            assert (re.fullmatch(rf"{number} \w?J \({number} \w?eV\)", value)
                    or s[key] == 0 and value == "0 J"), line
        if unit not in (None, "1") and isinstance(s[key], float):
            assert value.split(" (")[0].split(" ")[-1] in _prefixed_forms(unit), (line, unit)
            checked += 1
    assert checked or kind in ("sweep",), stdout


def test_terminal_example(runs):
    s, _, stdout = runs["tapping"]
    E = s["dissipated_energy"]
    line = next(ln for ln in stdout.splitlines() if ln.strip().startswith("E_ts"))
    assert f"= {human(E, 'J', 4)} ({human(E / 1.602176634e-19, 'eV', 4)})" in line
    assert line.endswith("dissipated_energy, the sum of:")
    assert any(ln.strip().startswith("A1 ") and human(s["amplitude"], "m", 4) in ln for ln in stdout.splitlines())


# ---------------------------------------------------------------------------- plots
LABEL = re.compile(r"^(.+?) \[([^\]]+)\]")


def _labels(result, monkeypatch, tmp_path):
    """The axis labels of every plot of ``result`` (and each plot's layout checked: springnet.layout)."""
    from matplotlib.figure import Figure
    from springnet import layout
    seen = []
    real = Figure.savefig

    def record(fig, *a, **kw):
        for ax in fig.axes:
            seen.extend([ax.get_xlabel(), ax.get_ylabel()])
        return real(fig, *a, **kw)

    monkeypatch.setattr(Figure, "savefig", record)
    with layout.watch() as found:
        assert result.plot(tmp_path)
    assert found and not any(found.values()), found
    return [s for s in seen if s]


def _check_label(result, label):
    m = LABEL.match(label)
    if not m:
        return 0
    names, shown = m.group(1), m.group(2)
    for name in names.replace("|", "").split(", "):
        name = name.split(" - ")[0].strip()
        unit = result.column_unit(name)
        assert unit is not None, (label, name)
        assert shown in _prefixed_forms(unit) or (unit == "J" and shown == "eV"), (label, unit)
    return 1


@pytest.mark.parametrize("kind", ["relaxation", "dynamic", "prescribed", "tapping", "sweep", "ramp", "approach"])
def test_plot_labels_use_the_csv_names_and_units(kind, monkeypatch, tmp_path):
    m = springnet.load("sls")
    result = {
        "relaxation": lambda: m.relaxation("-5 nm", "200 us", "20 us", points=50),
        "dynamic": lambda: m.dynamic(points=10),
        "prescribed": lambda: m.prescribed("80 nm", "100 nm", "25 kHz", cycles=1, samples_per_period=200),
        "tapping": lambda: m.tapping(z_c="60 nm", cantilever={"Q": [100]}, steady={"window": 4}),
        "sweep": lambda: m.sweep({"z_c": "80 nm", "cantilever": {"Q": [40]}},
                                 {"f0": ["60 kHz", "90 kHz"], "setpoint": [0.7]}, workers=1),
        "ramp": lambda: m.ramp("10 nm", "-3 nm", velocity="5 um/s", points=100),
        "approach": lambda: m.approach({"from": "90 nm", "to": "70 nm", "step": "10 nm"}, cantilever={"Q": [100]}),
    }[kind]()
    labels = _labels(result, monkeypatch, tmp_path)
    assert sum(_check_label(result, lab) for lab in labels) >= 2, labels


def test_every_unit_table_name_is_in_the_output_files_section():
    """docs/format.md's "Output files" names every column and summary quantity of io.columns' table."""
    from pathlib import Path
    from springnet.io.columns import UNITS
    text = (Path(__file__).resolve().parents[2] / "docs" / "format.md").read_text()
    section = text[text.index("## Output files"):]
    section = section[:section.find("\n## ", 5)] if "\n## " in section[5:] else section
    named = set(re.findall(r"`([^`]+)`", section))
    missing = [n for n in UNITS if n.split(".")[-1] not in named]
    assert not missing, missing
    for rule in ("x_<node>", "force_<label>", "power_<label>", "z1", "v1", "wall_time_s"):
        assert rule in named, rule
