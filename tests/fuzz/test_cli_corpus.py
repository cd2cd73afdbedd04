"""The fuzzer's corpus of hostile command-line options and environment values (issue 18: "the fuzzer's
corpus covers ... figure options and environment variables"): --workers values on every command that takes
it, --only values, --scheduler addresses and --scheduler-timeout values, SPRINGNET_MAX_WALL_TIME and
SPRINGNET_PROGRESS values, each through springnet.cli.main under the harness of fuzz_helpers.

Every outcome must be a success or one clear error (fuzz_helpers.judge: never a traceback, exit 3 or a
hang); a refused option or variable must be named in its error line. The figures themselves are not
computed (springnet.figures.compute is replaced by a stand-in that returns nothing): these cases are about
the options, which are checked before anything runs."""
from __future__ import annotations

import shutil

import pytest

import fuzz_helpers as fh


def short(value):
    return repr(value)[:24]


pytestmark = pytest.mark.fuzz

REPO = fh.REPO
RELAXATION = "model: sls\nexperiment: {type: relaxation, displacement: -5 nm, duration: 200 us, points: 50}\n"
RAMP_SWEEP = ("model: sls\nexperiment:\n  type: sweep\n  base: {type: ramp, from: 30 nm, to: -5 nm, points: 50}\n"
              "  vary: {velocity: [1 um/s, 2 um/s]}\n")
APPROACH = ("model: sls\nexperiment:\n  type: approach\n  z_c: {from: 100 nm, to: 90 nm, step: 5 nm}\n"
            "  retract: false\n  cantilever: {Q: [100]}\n")

# --workers: refused ones (each command names the option), and a few accepted spellings
BAD_WORKERS = ["0", "-2", "-0", "abc", "2.5", "1e3", "", "   ", "0x10", "nan", "inf", "-inf", "1_000", "²", "½",
               "2 workers", "--", "\x00", "-" + "9" * 40, "1,2", "[2]", "two"]
GOOD_WORKERS = ["1", "+1", " 2 ", "٢", "99999999999999999999999999", "9" * 5000]     # (huge: capped at the cores)
ONLY = ["", ",", ",,", "fig3,", ",fig3", "fig3,,fig3", "FIG3", " fig3 ", "fig99", "fig3;rm -rf /", "../fig3",
        "fig3\x00", "fig3\n", "fig" + "3" * 3000, ",".join(["fig3"] * 2000), "*", "fig*", "figS", "fig3 fig1",
        "\u202efig3", "ﬁg3"]
SCHEDULERS = ["tcp://127.0.0.1:1", "", "tcp://", "tcp://[::1", "tcp://127.0.0.1:99999", "tcp://127.0.0.1:-1",
              "inproc://nothing", "tls://127.0.0.1:1", "ucx://127.0.0.1:1", "tcp://256.256.256.256:1",
              "file:///etc/passwd", "localhost", "127.0.0.1:1", "tcp://" + "a" * 3000 + ":1", "tcp://\x00:1",
              "http://127.0.0.1:1", "tcp://127.0.0.1:1/path?x=1", "ws://127.0.0.1:1"]
SCHEDULER_TIMEOUTS = ["0", "-1", "nan", "inf", "1e400", "abc", "", "1_0", "5 m", "1e-9"]
# SPRINGNET_MAX_WALL_TIME: refused ones (named in the error) and accepted ones (a relaxation then runs);
# digits of other scripts ("５", "٥") and a power of a number ("5**2 s") are refused as in any quantity
BAD_WALL_TIMES = ["abc", "-1", "0", "-0", "nan", "inf", "-inf", "1e400", "1e-400", "0x10", "1_0", "5 m", "5.5.5",
                  "5 ss", "(5)", "1/0 s", "9" * 400, "5 parsecs", "5 Hz", "５", "٥", "5**2 s"]
GOOD_WALL_TIMES = ["5s", "5 s", "10 min", "1e-9", "1e300", "\t5", "5\n", "+5", "5 Gs", "1 week"]
WALL_TIMES = BAD_WALL_TIMES + GOOD_WALL_TIMES
PROGRESS = ["2", "yes", "no", "on", "off", "TRUE", "maybe", "-1", "1.0", " 1 ", "０", "1;rm", "é"]


@pytest.fixture()
def case(tmp_path):
    return tmp_path


@pytest.fixture()
def no_figures(monkeypatch):
    import springnet.figures as figures
    monkeypatch.setattr(figures, "compute", lambda *a, **kw: {})


def _fit_file(tmp_path):
    for name in ("sls.yaml", "relaxation.csv", "creep.csv"):
        shutil.copy(REPO / "examples" / "fit" / name, tmp_path / name)
    return tmp_path / "sls.yaml"


def check(o, names=()):
    """The contract (fuzz_helpers.judge; counted in the session report), and a refusal that names what it
    refuses."""
    kind = fh.expect("cli corpus: " + " ".join(repr(str(a))[1:-1][:40] for a in o.args[1:]), o)
    if kind == "clean error" and names:
        line = o.stderr.splitlines()[-1]
        assert any(n in line for n in names), f"the error does not name {names}: {line}"
    return kind


@pytest.mark.parametrize("value", BAD_WORKERS + GOOD_WORKERS, ids=short)
@pytest.mark.parametrize("command", ["simulate", "figures", "fit"])
def test_workers_values(case, command, value, no_figures):
    out = case / "out"
    if command == "simulate":
        scene = case / "s.yaml"
        scene.write_text(RAMP_SWEEP if value in GOOD_WORKERS else RELAXATION)
        args = ["simulate", scene, "--out", out]
    elif command == "figures":
        args = ["figures", "--quick", "--only", "fig3", "--out", out, "-q"]
    else:
        args = ["fit", _fit_file(case), "--out", out, "-q"]
    o = fh.run_cli([*args, "--workers", value], cwd=case)
    kind = check(o, names=("--workers",))
    assert (kind == "success") == (value in GOOD_WORKERS), o.describe()


@pytest.mark.parametrize("value", ONLY, ids=short)
def test_only_values(case, value, no_figures):
    o = fh.run_cli(["figures", "--quick", "--only", value, "--out", case / "out", "--workers", "1", "-q"], cwd=case)
    check(o, names=("--only", "figure"))


def _scheduler(case, address, timeout):
    """A sweep on ``address``: nothing listens there, so one clear error whatever the options."""
    pytest.importorskip("distributed")
    scene = case / "s.yaml"
    scene.write_text(RAMP_SWEEP)
    out = case / "out"
    o = fh.run_cli(["simulate", scene, "--out", out, "--scheduler", address, "--scheduler-timeout", timeout],
                   cwd=case, seconds=30)
    assert check(o, names=("--scheduler-timeout", "scheduler")) == "clean error", o.describe()


@pytest.mark.parametrize("address", SCHEDULERS, ids=short)
def test_scheduler_addresses(case, address):
    _scheduler(case, address, "1")


@pytest.mark.parametrize("value", SCHEDULER_TIMEOUTS, ids=short)
def test_scheduler_timeouts(case, value):
    _scheduler(case, "tcp://127.0.0.1:1", value)


@pytest.mark.parametrize("value", WALL_TIMES, ids=short)
@pytest.mark.parametrize("scene", ["relaxation", "approach"])
def test_max_wall_time_values(case, scene, value):
    path = case / "s.yaml"
    path.write_text(RELAXATION if scene == "relaxation" else APPROACH)
    out = case / "out"
    o = fh.run_cli(["simulate", path, "--out", out, "-q"], cwd=case, wall_time=value)
    kind = check(o, names=("SPRINGNET_MAX_WALL_TIME", "wall-time budget"))
    if value in BAD_WALL_TIMES:
        assert kind == "clean error" and o.stderr.splitlines()[-1].startswith("error: SPRINGNET_MAX_WALL_TIME="), \
            o.describe()
    elif value in GOOD_WALL_TIMES and scene == "relaxation":     # (a tiny budget may end an approach: it says so)
        assert kind == "success", o.describe()


@pytest.mark.parametrize("value", PROGRESS, ids=short)
def test_progress_values(case, value, monkeypatch):
    path = case / "s.yaml"
    path.write_text(RELAXATION)
    monkeypatch.setenv("SPRINGNET_PROGRESS", value)
    o = fh.run_cli(["simulate", path, "--out", case / "out"], cwd=case)
    kind = check(o, names=("SPRINGNET_PROGRESS",))
    assert (kind == "success") == (value.strip().lower() in ("yes", "no", "on", "off", "true", "1")), o.describe()


@pytest.mark.parametrize("args, expected", [(["schema"], "success"), (["presets"], "success"),
                                            (["schema", "extra"], "clean error"), (["presets", "--all"], "clean error"),
                                            (["warmup", "--bimodal", "x"], "clean error")], ids=" ".join)
def test_other_commands(case, args, expected):
    """The commands without an input file: their output, or one clear error for an argument they do not take."""
    o = fh.run_cli(args, cwd=case)
    assert fh.expect("cli corpus: " + " ".join(args), o, expected) == expected
    if expected == "success":
        assert o.stdout.strip(), o.describe()
