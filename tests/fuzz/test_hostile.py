"""Deterministic hostile inputs (refused quickly, in one line, with bounded memory) and atomic output
files (an interrupted run leaves no summary.json and no partial file under a final name)."""
from __future__ import annotations

import resource
import time
import tracemalloc
from pathlib import Path

import pytest

import fuzz_helpers as fh
from fuzz_mutations import alias_bomb

pytestmark = pytest.mark.fuzz

REPO = fh.REPO
GOOD = (REPO / "tests" / "bad_inputs" / "good_sls.yaml").read_text()
BOMB = alias_bomb(9, 9)                     # 9 levels of 9 aliases: 9^9 = 387 million leaves expanded
EXTRA_MB = 200
SECONDS = 5.0


def _peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0      # Linux: kilobytes


def run_measured(fn, trace=True):
    """``fn()`` with its wall time (measured untraced), the growth of the process's peak RSS and, with
    ``trace``, the peak of Python allocations in a second, traced call (tracemalloc), in MB."""
    rss0 = _peak_rss_mb()
    t0 = time.perf_counter()
    result = fn()
    seconds = time.perf_counter() - t0
    rss = _peak_rss_mb() - rss0
    peak = 0.0
    if trace:
        tracemalloc.start()
        try:
            fn()
            peak = tracemalloc.get_traced_memory()[1] / 2 ** 20
        finally:
            tracemalloc.stop()
    return result, seconds, peak, rss


def assert_one_error(o, *substrings, label=""):
    fh.expect(f"hostile: {label}", o, "clean error")
    line = o.stderr.splitlines()[-1]
    for s in substrings:
        assert s in line, f"missing {s!r} in {line!r}"
    return line


def _write(tmp_path, name, text):
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


# ------------------------------------------------------------------------------------ alias bombs
BOMB_FILES = {
    "name": f"name: {BOMB}\n" + GOOD.split("\n", 1)[1],
    "description": GOOD.replace("\nparameters:", f"\ndescription: {BOMB}\nparameters:", 1),
}


@pytest.mark.parametrize("where", sorted(BOMB_FILES))
@pytest.mark.parametrize("command", ["load", "show", "simulate"])
def test_alias_bomb_in_a_file_is_refused_quickly_with_bounded_memory(where, command, tmp_path):
    path = _write(tmp_path, f"bomb_{where}.yaml", BOMB_FILES[where])
    if command == "load":
        call = lambda: fh.run_load(path, cwd=tmp_path, seconds=30)   # noqa: E731
    else:
        args = [command, path] + (["--out", tmp_path / "out"] if command == "simulate" else [])
        call = lambda: fh.run_cli(args, cwd=tmp_path, seconds=30)    # noqa: E731
    o, seconds, peak, rss = run_measured(call)
    assert_one_error(o, str(path), "expands to more than 100000 values", label=f"alias bomb in {where}")
    assert seconds < SECONDS, f"{seconds:.1f} s"
    assert peak < EXTRA_MB and rss < EXTRA_MB, f"peak {peak:.0f} MB of Python allocations, peak RSS +{rss:.0f} MB"


@pytest.mark.parametrize("command", ["show", "simulate"])
def test_alias_bomb_through_set_is_refused_quickly_with_bounded_memory(command, tmp_path):
    path = _write(tmp_path, "good.yaml", GOOD)
    args = [command, path, "--set", f"k={BOMB}"] + (["--out", tmp_path / "out"] if command == "simulate" else [])
    o, seconds, peak, rss = run_measured(lambda: fh.run_cli(args, cwd=tmp_path, seconds=30))
    line = assert_one_error(o, "--set k", "expands to more than 100000 values", label="alias bomb in --set")
    assert len(line) < 300, line
    assert seconds < SECONDS, f"{seconds:.1f} s"
    assert peak < EXTRA_MB and rss < EXTRA_MB, f"peak {peak:.0f} MB of Python allocations, peak RSS +{rss:.0f} MB"
    assert not (tmp_path / "out" / "summary.json").exists()


def test_alias_bomb_through_the_api_is_refused(tmp_path):
    import springnet
    from springnet.errors import SpringnetError
    t0 = time.perf_counter()
    with pytest.raises(SpringnetError, match="expands to more than 100000 values"):
        springnet.loads(f"name: {BOMB}\n" + GOOD.split("\n", 1)[1], "bomb.yaml")
    assert time.perf_counter() - t0 < SECONDS


# ------------------------------------------------------------------------------- other hostile files
def _elements(n):
    return "".join("  - {type: spring, between: [surface, ground], k: 1}\n" for _ in range(n))


def _hostile_cases():
    from springnet.io.loader import MAX_BYTES
    from springnet.io.model import MAX_ELEMENTS
    padding = "# " + "x" * 98 + "\n"
    big = GOOD + padding * (MAX_BYTES // len(padding) + 1)
    deep = GOOD + "notes: " + "[" * 200 + "1" + "]" * 200 + "\n"
    deep_block = GOOD + "notes:\n" + "".join(" " * (2 * i) + "- \n" for i in range(1, 200)) + " " * 400 + "- 1\n"
    many = f"name: many\nelements:\n{_elements(MAX_ELEMENTS + 1)}"
    minus = GOOD.replace("{type: spring,  between: [surface, ground], k: k_e}",
                         "{type: custom,  between: [surface, ground], force: \"" + "-" * 1000 + "k_e*e\"}")
    not_utf8 = GOOD.replace("7.5 N/m", "7.5 N/m \u00b5").encode("latin-1")
    utf16 = GOOD.encode("utf-16")
    return [
        ("over_size_limit.yaml", big, [f"the file is larger than {MAX_BYTES} bytes"]),
        ("nested_200_flow.yaml", deep, ["lists and mappings nested more than 32 deep"]),
        ("nested_200_block.yaml", deep_block, ["nested more than 32 deep"]),
        ("too_many_elements.yaml", many, [f"elements: lists {MAX_ELEMENTS + 1} elements; springnet takes at most "
                                          f"{MAX_ELEMENTS}"]),
        ("minus_1000.yaml", minus, ["element 1 (custom surface-ground)", "is nested more than 50 levels deep"]),
        ("not_utf8.yaml", not_utf8, ["the file is not UTF-8 text (byte 0xb5"]),
        ("utf16.yaml", utf16, ["the file is not UTF-8 text"]),
        ("nul_byte.yaml", GOOD.replace("k: 7.5 N/m", "k: 7.5\x00 N/m"), ["the special character #x0000"]),
        ("recursive_alias.yaml", GOOD + "notes: &r [1, *r]\n", ["a YAML alias refers to a mapping or list that contains it"]),
        ("python_tag.yaml", GOOD + "notes: !!python/object/apply:os.system ['touch /tmp/springnet_pwned']\n",
         ["invalid YAML"]),
    ]


@pytest.mark.parametrize("case", _hostile_cases(), ids=lambda c: c[0])
@pytest.mark.parametrize("command", ["load", "show", "simulate"])
def test_hostile_file_is_refused_in_one_line(case, command, tmp_path):
    name, text, substrings = case
    path = _write(tmp_path, name, text)
    out = tmp_path / "out"
    if command == "load":
        call = lambda: fh.run_load(path, cwd=tmp_path, seconds=30)   # noqa: E731
    else:
        call = lambda: fh.run_cli([command, path] + (["--out", out] if command == "simulate" else []),  # noqa: E731
                                  cwd=tmp_path, seconds=30)
    o, seconds, peak, rss = run_measured(call, trace=False)
    line = assert_one_error(o, f"{path}:", *substrings, label=name)
    assert seconds < SECONDS, f"{seconds:.1f} s: {line}"
    assert peak < EXTRA_MB and rss < EXTRA_MB, f"peak {peak:.0f} MB, peak RSS +{rss:.0f} MB"
    assert not fh.PWNED.exists(), "a YAML tag was executed"


# ------------------------------------------------------------------------------- atomic output files
def _outputs(folder: Path):
    return sorted(p.name for p in folder.iterdir()) if folder.exists() else []


def _interrupted(o, out):
    """Exit 130, one 'error: interrupted' line, no summary.json, no temporary left."""
    assert o.rc == 130, o.describe()
    assert o.stderr.splitlines()[-1].startswith("error: interrupted (SIGINT)"), o.describe()
    assert "Traceback" not in o.stderr, o.describe()
    names = _outputs(out)
    assert "summary.json" not in names, names
    assert not [n for n in names if n.endswith(".tmp")], names
    return names


EXPERIMENTS = {
    "relaxation": (GOOD, "timeseries.csv"),
    "dynamic": (GOOD.replace("experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}",
                             "experiment: {type: dynamic, f_min: 1 Hz, f_max: 1 MHz, points: 50}"), "spectrum.csv"),
}


@pytest.mark.parametrize("kind", sorted(EXPERIMENTS))
def test_interrupted_while_a_csv_is_written_leaves_no_partial_file(kind, tmp_path, monkeypatch):
    """KeyboardInterrupt in the middle of writing the CSV (half its rows out): no file under its final name."""
    import springnet.results as results
    text, csv_name = EXPERIMENTS[kind]
    path = _write(tmp_path, f"{kind}.yaml", text)
    real = results.np.savetxt

    def half_then_interrupt(fh_, X, *a, **kw):
        real(fh_, X[: max(1, len(X) // 2)], *a, **kw)
        fh_.flush()
        raise KeyboardInterrupt

    monkeypatch.setattr(results.np, "savetxt", half_then_interrupt)
    out = tmp_path / "out"
    o = fh.run_cli(["simulate", path, "--out", out], cwd=tmp_path)
    names = _interrupted(o, out)
    assert csv_name not in names, f"a partial {csv_name} under its final name: {names}"


@pytest.mark.parametrize("kind", sorted(EXPERIMENTS))
def test_interrupted_after_the_first_file_leaves_no_summary(kind, tmp_path, monkeypatch):
    """KeyboardInterrupt in write_csv after the first file is whole: that file is whole, summary.json absent,
    the manifest says the run was interrupted."""
    import json

    import springnet.results as results
    text, csv_name = EXPERIMENTS[kind]
    path = _write(tmp_path, f"{kind}.yaml", text)
    real = results.write_csv
    calls = []

    def write_then_interrupt(p, columns):
        calls.append(p)
        real(p, columns)
        raise KeyboardInterrupt

    monkeypatch.setattr(results, "write_csv", write_then_interrupt)
    out = tmp_path / "out"
    o = fh.run_cli(["simulate", path, "--out", out], cwd=tmp_path)
    names = _interrupted(o, out)
    assert calls, "write_csv was not called"
    assert csv_name in names, names
    lines = (out / csv_name).read_text().splitlines()
    assert len(lines) > 1 and all(ln.count(",") == lines[0].count(",") for ln in lines), "not a whole CSV"
    manifest = json.loads((out / results.MANIFEST).read_text())
    assert manifest["status"] == "interrupted", manifest


def test_interrupted_in_save_before_any_file(tmp_path, monkeypatch):
    """KeyboardInterrupt as Result.save starts: nothing of this run is presented (its new folder goes)."""
    import springnet.results as results
    path = _write(tmp_path, "good.yaml", GOOD)

    def interrupt(self, outdir, plot=False):
        raise KeyboardInterrupt

    monkeypatch.setattr(results.Result, "save", interrupt)
    out = tmp_path / "out"
    o = fh.run_cli(["simulate", path, "--out", out], cwd=tmp_path)
    names = _interrupted(o, out)
    assert not [n for n in names if n.endswith(".csv")], names


def test_interrupted_rerun_replaces_a_previous_summary(tmp_path, monkeypatch):
    """A finished run, then the same run interrupted while writing: the old summary.json does not
    survive to present the new, unfinished output as complete."""
    import springnet.results as results
    path = _write(tmp_path, "good.yaml", GOOD)
    out = tmp_path / "out"
    first = fh.run_cli(["simulate", path, "--out", out], cwd=tmp_path)
    assert first.rc == 0 and (out / "summary.json").is_file(), first.describe()

    def interrupt(p, columns):
        raise KeyboardInterrupt

    monkeypatch.setattr(results, "write_csv", interrupt)
    o = fh.run_cli(["simulate", path, "--out", out], cwd=tmp_path)
    _interrupted(o, out)


@pytest.mark.slow
def test_a_network_at_the_element_limit_is_done_in_bounded_time(tmp_path):
    """The worst shape at MAX_ELEMENTS: a chain (every element a new node), whose equations sympy derives
    in a time that grows faster than the square of the nodes (2000 elements: not done in 5 minutes)."""
    import yaml

    from springnet.io.model import MAX_ELEMENTS
    els = [{"type": "spring", "between": ["surface" if i == 0 else f"n{i - 1}", f"n{i}"], "k": 1.0}
           for i in range(MAX_ELEMENTS - 1)] + [{"type": "dashpot", "between": [f"n{MAX_ELEMENTS - 2}", "ground"], "c": 1e-6}]
    doc = {"name": "chain", "elements": els,
           "experiment": {"type": "relaxation", "displacement": "-5 nm", "t_step": "20 us", "duration": "200 us"}}
    path = _write(tmp_path, "chain.yaml", yaml.safe_dump(doc))
    for args in (["show", path], ["simulate", path, "--out", tmp_path / "out"]):
        o = fh.run_cli(args, cwd=tmp_path, seconds=120)
        fh.expect("a network at the element limit", o, "success")
        assert o.seconds < 60, f"{args[0]}: {o.seconds:.0f} s"
