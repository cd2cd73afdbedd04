"""A fixed corpus of hostile experiment blocks (approach and ramp) and of each message class of issues 17 and 18,
run through ``springnet simulate`` with the fuzzer's harness (fuzz_helpers: its time bound and judge).

Every case must be a success or one clear error (never a traceback, exit 3 or a hang); an error must name
the file and line (``error: FILE:LINE: ...``), or the ``--set`` it came from, and say what the case is about.
The cases are cheap (errors found when the block is read, or at the start of a ramp; a few short runs), so the
file runs in well under a minute."""
from __future__ import annotations

import re

import pytest

import fuzz_helpers as fh

pytestmark = pytest.mark.fuzz

SLS = "model: sls\n"


def approach(block: str) -> str:
    return SLS + "experiment:\n  type: approach\n" + block


def ramp(block: str) -> str:
    return SLS + "experiment:\n  type: ramp\n" + block


# (label, files {name: text} (the first is simulated), --set values, expected outcome, substrings of the last
# stderr line); "error" cases must name a file and line, or the --set
GRID = "  z_c: {from: 120 nm, to: 10 nm, step: 5 nm}\n"
CASES = [
    # -- approach blocks
    ("approach z_c scalar", {"s.yaml": approach("  z_c: 10 nm\n")}, [], "error",
     ["z_c = '10 nm' must be a mapping", "{from: 120 nm, to: 10 nm, step: 0.5 nm}"]),
    ("approach z_c list", {"s.yaml": approach("  z_c: [120 nm, 10 nm]\n")}, [], "error", ["z_c = a list must be a mapping"]),
    ("approach z_c without step", {"s.yaml": approach("  z_c: {from: 120 nm, to: 10 nm}\n")}, [], "error",
     ["missing key 'step'"]),
    ("approach z_c misspelt key", {"s.yaml": approach("  z_c: {from: 120 nm, to: 10 nm, stp: 1 nm}\n")}, [], "error",
     ["unknown key 'stp' (did you mean 'step'?)"]),
    ("approach step zero", {"s.yaml": approach("  z_c: {from: 120 nm, to: 10 nm, step: 0 nm}\n")}, [], "error",
     ["z_c.step = 0 m must be positive"]),
    ("approach step negative", {"s.yaml": approach("  z_c: {from: 120 nm, to: 10 nm, step: -1 nm}\n")}, [], "error",
     ["must be positive"]),
    ("approach step nan", {"s.yaml": approach("  z_c: {from: 120 nm, to: 10 nm, step: .nan}\n")}, [], "error",
     ["is not a number (NaN)"]),
    ("approach step underflows", {"s.yaml": approach("  z_c: {from: 120 nm, to: 10 nm, step: 1e-300 nm}\n")}, [],
     "error", ["is too small (beyond double precision"]),
    ("approach step tiny", {"s.yaml": approach("  z_c: {from: 120 nm, to: 10 nm, step: 1e-200 nm}\n")}, [], "error",
     ["the grid has about 1.1e+202 points per direction"]),
    ("approach huge span", {"s.yaml": approach("  z_c: {from: 1e308, to: -1e308, step: 1 nm}\n")}, [], "error",
     ["points per direction"]),
    ("approach from equals to", {"s.yaml": approach("  z_c: {from: 10 nm, to: 10 nm, step: 1 nm}\n")}, [], "error",
     ["z_c.from and z_c.to are the same"]),
    ("approach step as text", {"s.yaml": approach("  z_c: {from: 120 nm, to: 10 nm, step: small}\n")}, [], "error",
     ["step = 'small': unknown unit"]),
    ("approach retract not boolean", {"s.yaml": approach(GRID + "  retract: 5\n")}, [], "error",
     ["retract = 5 must be true or false"]),
    ("approach jump_ratio negative", {"s.yaml": approach(GRID + "  jump_ratio: -1\n")}, [], "error",
     ["jump_ratio = -1 must be positive"]),
    ("approach samples_per_period zero", {"s.yaml": approach(GRID + "  samples_per_period: 0\n")}, [], "error",
     ["samples_per_period must be at least 1"]),
    ("approach cantilever scalar", {"s.yaml": approach(GRID + "  cantilever: 12\n")}, [], "error",
     ["cantilever = 12 must be a mapping"]),
    ("approach four modes", {"s.yaml": approach(GRID + "  cantilever: {Q: [220, 450, 750, 900]}\n")}, [], "error",
     ["cantilever.Q lists 4 quality factors (4 modes); 1 to 3 modes are supported"]),
    ("approach three amplitudes", {"s.yaml": approach(GRID + "  cantilever: {free_amplitude: [1 nm, 2 nm, 3 nm]}\n")},
     [], "error", ["free_amplitude lists 3 amplitudes"]),
    ("approach ratio too high", {"s.yaml": approach(GRID + "  cantilever: {Q: [220, 450], frequency_ratios: [1, 1e5]}\n")}, [],
     "error", ["frequency_ratios", "above the 10000 springnet accepts"]),
    ("approach steady method", {"s.yaml": approach(GRID + "  steady: {method: anneal}\n")}, [], "error",
     ["method = 'anneal' must be shooting or brute"]),
    ("approach tip radius negative", {"s.yaml": approach(GRID + "  tip: {R: -1 nm}\n")}, [], "error",
     ["tip.R = -1e-09 must be positive"]),
    ("approach unknown key", {"s.yaml": approach(GRID + "  warmstart: true\n")}, [], "error",
     ["unknown key 'warmstart' (did you mean 'warm_start'?)"]),
    ("approach --set step", {"s.yaml": approach(GRID)}, ["experiment.z_c.step=0nm"], "error",
     ["error: --set experiment.z_c.step=0nm: ", "must be positive"]),
    # -- ramp blocks
    ("ramp starts in contact", {"s.yaml": ramp("  from: 0 nm\n  to: -5 nm\n")}, [], "error",
     ["the ramp starts in contact: from = 0 nm"]),
    ("ramp from underflows", {"s.yaml": ramp("  from: 1e-320 nm\n  to: -5 nm\n")}, [], "error",
     ["is too small (beyond double precision"]),
    ("ramp from below to", {"s.yaml": ramp("  from: 5 nm\n  to: 10 nm\n")}, [], "error", ["must lie below from"]),
    ("ramp bare from", {"s.yaml": ramp("  from: 30\n  to: -5 nm\n")}, [], "error", ["the ramp spans 30 m"]),
    ("ramp without to", {"s.yaml": ramp("  from: 30 nm\n")}, [], "error", ["missing key 'to'"]),
    ("ramp velocity zero", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  velocity: 0 um/s\n")}, [], "error",
     ["velocity = 0 m/s must be positive"]),
    ("ramp velocity faster than light", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  velocity: 1e308\n")}, [],
     "error", ["velocity = 1e+308 m/s is faster than light"]),
    ("ramp velocity crawling", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  velocity: 1e-300\n")}, [], "error",
     ["the ramp would last"]),
    ("ramp velocity a length", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  velocity: 5 nm\n")}, [], "error",
     ["has the wrong unit: expected m/s"]),
    ("ramp dwell negative", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  dwell: -1 s\n")}, [], "error",
     ["dwell = -1 s must not be negative"]),
    ("ramp dwell too long", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  dwell: 1e5 s\n")}, [], "error",
     ["the ramp would last"]),
    ("ramp one point", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  points: 1\n")}, [], "error",
     ["points = 1 must lie between 2 and"]),
    ("ramp back not boolean", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  back: maybe\n")}, [], "error",
     ["back = 'maybe' must be true or false"]),
    ("ramp solver method", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  solver: {method: Euler}\n")}, [], "error",
     ["solver.method 'Euler' is unknown"]),
    ("ramp lever of no stiffness", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  cantilever: {k: 0}\n")}, [],
     "error", ["cantilever.k = 0 must be positive and finite"]),
    ("ramp unknown key", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  velocty: 1 um/s\n")}, [], "error",
     ["unknown key 'velocty' (did you mean 'velocity'?)"]),
    ("ramp --set from in contact", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n")}, ["experiment.from=0nm"], "error",
     ["error: --set experiment.from=0nm: experiment ramp: the ramp starts in contact"]),
    ("ramp runs", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  points: 50\n")}, [], "success", []),
    # -- --set into what is not a mapping, and an unknown --set name among many long parameter names
    ("--set into a list experiment", {"s.yaml": SLS + "experiment: [1, 2]\n"}, ["experiment.z_c=1"], "error",
     ["error: --set experiment.z_c=1: the experiment: of s.yaml is not a mapping"]),
    ("--set below a list", {"s.yaml": ramp("  from: 10 nm\n  to: -3 nm\n  tip: [1]\n")}, ["experiment.tip.R=1"],
     "error", ["'tip' is not a mapping"]),
    ("--set an unknown name", {"s.yaml": "parameters: {" + ", ".join(f"k{'x' * 300}{i}: 1" for i in range(5)) + "}\n"
                               "elements:\n  - {type: spring, between: [surface, ground], k: 1}\n"},
     ["nonexistent=3"], "error", ["--set nonexistent=3: unknown parameter 'nonexistent'"]),
    # -- the message classes of issues 17 and 18
    ("scene override blamed at the scene", {"s.yaml": SLS + "parameters:\n  c: -1e-5 N*s/m\n"}, [], "error",
     ["s.yaml:3: parameter 'c' (used by element 3 (dashpot n1-ground) of ", "must be positive"]),
    ("--set experiment key", {"s.yaml": SLS}, ["experiment.duratio=3us"], "error",
     ["error: --set experiment.duratio=3us: experiment relaxation: unknown key 'duratio'"]),
    ("unknown key inside an element", {"s.yaml": "elements:\n  - {type: spring, betwen: [surface, ground], k: 1}\n"},
     [], "error", ["unknown key 'betwen' (did you mean 'between'?)"]),
    ("stiffness underflows", {"s.yaml": SLS + "parameters: {k_e: '1e-400 N/m'}\n"}, [], "error",
     ["= '1e-400 N/m' is too small (beyond double precision: it would be 0"]),
    ("a node named yes", {"s.yaml": "elements:\n  - {type: spring, between: [surface, yes], k: 1}\n"
                                    "  - {type: dashpot, between: [yes, ground], c: 1}\n"}, [], "error",
     ["YAML reads yes unquoted as true", "between: [surface, 'yes']"]),
    ("a scene of itself", {"s.yaml": "model: s.yaml\n"}, [], "error", ["the scene files form a cycle (s.yaml -> "]),
    ("a cycle of two scenes", {"s.yaml": "model: t.yaml\n", "t.yaml": "model: s.yaml\n"}, [], "error",
     ["the scene files form a cycle (", "t.yaml -> "]),
    ("vary an empty list", {"s.yaml": SLS + "experiment:\n  type: sweep\n  base: {z_c: 80 nm}\n  vary:\n    z_c: []\n"},
     [], "error", ["vary: z_c: the list is empty"]),
    ("four quality factors", {"s.yaml": SLS + "experiment:\n  type: tapping\n  z_c: 80 nm\n"
                                              "  cantilever: {Q: [220, 450, 750, 900]}\n"}, [], "error",
     ["cantilever.Q lists 4 quality factors"]),
    ("spectrum at given frequencies", {"s.yaml": SLS + "experiment: {type: dynamic, frequencies: [1 kHz, 2 kHz]}\n"},
     [], "success", []),
    ("spectrum at no frequencies", {"s.yaml": SLS + "experiment: {type: dynamic, frequencies: []}\n"}, [], "error",
     ["frequencies: give 1 to 1000000 frequencies, not 0"]),
    ("a bare duration warns", {"s.yaml": SLS + "experiment: {type: relaxation, displacement: -5 nm, duration: 7200, "
                                               "points: 11}\n"}, [], "success", []),
]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("corpus")


@pytest.mark.parametrize("label, files, sets, expected, substrings", CASES, ids=[c[0] for c in CASES])
def test_block(label, files, sets, expected, substrings, workdir):
    case = workdir / re.sub(r"\W+", "_", label)
    case.mkdir()
    for name, text in files.items():
        (case / name).write_text(text)
    path = case / next(iter(files))
    out = case / "out"
    o = fh.run_cli(["simulate", path.name, "--out", out, "--workers", "1", "--quiet",
                    *[a for s in sets for a in ("--set", s)]], cwd=case, seconds=30)
    fh.expect(f"block corpus: {label}", o, "clean error" if expected == "error" else "success",
              mutant_text=files[path.name], mutant_path=path, reproducers=workdir.parent / "corpus-reproducers")
    last = o.stderr.splitlines()[-1] if o.stderr.strip() else ""
    for s in substrings:
        assert s in last, f"missing {s!r}\n{o.describe()}"
    if expected == "error":
        assert fh._LOCATED.match(last) or last.startswith("error: --set "), f"no file:line\n{o.describe()}"
    if label == "a bare duration warns":
        assert last.startswith("warning: s.yaml:2: experiment relaxation: duration = 7200 is read as 7200 s"), last
