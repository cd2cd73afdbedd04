"""The fuzzer's harness: run one command on one input in-process, under a hard time bound, and judge the
outcome against the bad-input contract.

Contract (docs/format.md, "Bad input"; springnet/cli.py, main):

* success: exit 0 (``simulate``: a ``summary.json`` in the output folder; ``fit``: a ``fit.json`` or
  ``compare.json``), or exit 1 where the command finished with a part it could not do (``EXIT_1``: a
  ``simulate`` sweep whose failed points are named, a ``fit`` that did not converge or a ``--compare``
  candidate that failed, a figure of ``figures`` that could not be made), with ``warning:`` lines only on
  stderr; exit 1 from any other command is a failure;
* one clear error: exit 2, exactly one stderr line starting ``error: `` (possibly preceded by
  ``warning: `` lines), of bounded length, and none of the command's result files (``RESULT_FILES``) left
  in the output folder;
* never a traceback, never exit 3 (an exception that escaped to the CLI's last-resort guard), never
  any other status, never longer than the per-case bound.

``springnet.load`` succeeds (a Model) or raises :class:`springnet.errors.SpringnetError`; anything
else is a failure.

The per-case bound is a SIGALRM timer that raises :class:`CaseTimeout`, a BaseException the CLI's
guards let through (they catch Exception and KeyboardInterrupt). First-time compilation of a
numba kernel (a cache matter, not an input matter: tens of seconds per new kernel on a cold cache, the
table in docs/format.md) is not counted against it: the timer is paused in ``CompiledStepper._warm``.
"""
from __future__ import annotations

import contextlib
import json
import os
import re
import shlex
import signal
import threading
import time
import traceback
import warnings
from collections import Counter, defaultdict
from pathlib import Path

import helpers

REPO = Path(__file__).resolve().parents[2]
CASE_SECONDS = float(os.environ.get("SPRINGNET_FUZZ_CASE_SECONDS", "60"))   # per command and input
WALL_TIME = "20"             # SPRINGNET_MAX_WALL_TIME: the wall-clock budget of one tapping run
MAX_ERROR_LINE = 600         # an error line quotes at most ~80 characters of any user value
PWNED = Path("/tmp/springnet_pwned")

# -- what the session saw (printed by conftest.pytest_terminal_summary) -----------------------------
COUNTS: Counter = Counter()          # (command, outcome) -> n; outcome: success | clean error | FAILURE
DETAIL: Counter = Counter()          # finer outcomes: "simulate exit 1 (failed sweep points)", ...
SLOWEST: dict = {}                   # command -> (seconds, label)
SECONDS: Counter = Counter()         # command -> total seconds
COMPILE = {"seconds": 0.0, "kernels": 0}
NOTES: dict = defaultdict(Counter)   # things noticed that are not failures: category -> message -> n
FAILURES: list = []                  # (label, reproducer path, why)


class CaseTimeout(BaseException):
    """The per-case time bound; not an Exception, so springnet's guards do not swallow it."""


_alarm = threading.local()


@contextlib.contextmanager
def time_bound(seconds):
    """Raise CaseTimeout in the main thread after ``seconds`` (wall clock) of the block."""
    def fire(signum, frame):
        raise CaseTimeout(f"still running after {seconds:g} s")

    old = signal.signal(signal.SIGALRM, fire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    _alarm.active = True
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        _alarm.active = False


def _install_compile_pause():
    """Pause the case timer while a numba kernel is compiled or loaded from the cache."""
    from springnet.solver.compiled import CompiledStepper
    if getattr(CompiledStepper._warm, "_fuzz_paused", False):
        return
    original = CompiledStepper._warm

    def _warm(self, scene):
        remaining = signal.getitimer(signal.ITIMER_REAL)[0] if getattr(_alarm, "active", False) else 0.0
        if remaining:
            signal.setitimer(signal.ITIMER_REAL, 0)
        t0 = time.monotonic()
        try:
            return original(self, scene)
        finally:
            spent = time.monotonic() - t0
            COMPILE["seconds"] += spent
            COMPILE["kernels"] += spent > 2.0
            if remaining:
                signal.setitimer(signal.ITIMER_REAL, max(remaining, 1e-3))

    _warm._fuzz_paused = True
    CompiledStepper._warm = _warm


class Outcome:
    def __init__(self, command, rc, stdout, stderr, seconds, exc=None, timed_out=False, py_warnings=(), args=()):
        self.command, self.rc, self.stdout, self.stderr = command, rc, stdout, stderr
        self.args = list(args)
        self.seconds, self.exc, self.timed_out = seconds, exc, timed_out
        self.py_warnings = list(py_warnings)

    @property
    def out(self) -> Path | None:
        """The command's output folder: its ``--out`` argument (None without one)."""
        args = [str(a) for a in self.args]
        return Path(args[args.index("--out") + 1]) if "--out" in args[:-1] else None

    def describe(self):
        head = f"{self.command}: exit {self.rc} after {self.seconds:.2f} s" + (" (TIMED OUT)" if self.timed_out else "")
        return (f"{head}\n--- stderr ---\n{self.stderr[-4000:]}\n--- stdout ---\n{self.stdout[-2000:]}"
                + ("\n--- python warnings ---\n" + "\n".join(self.py_warnings[:5]) if self.py_warnings else ""))


@contextlib.contextmanager
def _environment(wall_time):
    old = {k: os.environ.get(k) for k in ("SPRINGNET_MAX_WALL_TIME", "SPRINGNET_DEBUG", "MPLBACKEND")}
    os.environ["SPRINGNET_MAX_WALL_TIME"] = str(wall_time)
    os.environ.pop("SPRINGNET_DEBUG", None)        # the last-resort guard must be active: exit 3, no raise
    os.environ["MPLBACKEND"] = "Agg"
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def run_cli(args, *, cwd, seconds=CASE_SECONDS, wall_time=WALL_TIME) -> Outcome:
    """``springnet.cli.main(args)`` in-process (helpers.run_cli), stdout and stderr captured, under the time
    bound. An escaping exception is reported as the traceback a user would have seen."""
    _install_compile_pause()
    with _environment(wall_time), time_bound(seconds):
        r = helpers.run_cli(*args, cwd=cwd)
    timed_out = isinstance(r.exception, CaseTimeout)
    return Outcome(args[0], None if timed_out else r.returncode, r.stdout, r.stderr, r.seconds,
                   timed_out=timed_out, py_warnings=r.python_warnings, args=args)


def run_load(path, *, cwd, seconds=CASE_SECONDS) -> Outcome:
    """``springnet.load(path)``: a Model or a SpringnetError."""
    import springnet
    from springnet.errors import SpringnetError
    _install_compile_pause()
    old = os.getcwd()
    t0 = time.perf_counter()
    rc, text, timed_out = None, "", False
    with warnings.catch_warnings(record=True) as caught, _environment(WALL_TIME):
        warnings.simplefilter("default")
        os.chdir(cwd)
        try:
            with time_bound(seconds):
                springnet.load(str(path))
            rc = 0
        except SpringnetError as err:
            rc, text = 2, f"error: {err}\n"
        except CaseTimeout:
            timed_out = True
            text = traceback.format_exc(limit=-12)
        except BaseException:  # noqa: BLE001
            rc, text = "escaped", traceback.format_exc()
        finally:
            os.chdir(old)
    return Outcome("load", rc, "", text, time.perf_counter() - t0, timed_out=timed_out,
                   py_warnings=[helpers.warning_text(w) for w in caught])


# -- judging -----------------------------------------------------------------------------------------
# what each command writes into its --out folder when it finishes (exit 0 or 1); after an error (exit 2)
# none of it may be there, or the output would be presented as complete
RESULT_FILES = {"simulate": ("summary.json",), "fit": ("fit.json", "compare.json")}
# exit 1: the command finished, and some part of it could not be done (stderr: warning lines only)
EXIT_1 = {"simulate": "a sweep with failed points", "fit": "a fit that did not converge, or a --compare candidate "
          "that failed", "figures": "a figure that could not be made"}


def judge(o: Outcome, outdir: Path | None = None, strict_warnings=False):
    """(kind, why): kind is "success", "clean error" or None (a contract violation, ``why`` says which).
    ``outdir``: the command's output folder (default: its ``--out`` argument; False: none to check, e.g. a
    rerun refused in a folder that a run before it completed); ``strict_warnings``: a Python warning (which a
    real run prints on stderr) is a violation too, not only noticed."""
    text = o.stderr + o.stdout
    outdir = o.out if outdir is None else outdir or None
    if o.timed_out:
        return None, f"no outcome within the per-case bound of {CASE_SECONDS:g} s (a hang)"
    if "Traceback (most recent call last)" in text:
        return None, "a Python traceback"
    if o.rc == "escaped":
        return None, "an exception escaped"
    if strict_warnings and o.py_warnings:
        return None, f"Python warnings reached the user: {o.py_warnings[:2]}"
    if o.rc == 3:
        return None, "exit 3: an internal error (an exception reached the CLI's last-resort guard)"
    lines = o.stderr.splitlines()
    results = [outdir / name for name in RESULT_FILES.get(o.command, ())] if outdir is not None else []
    if o.rc in (0, 1):
        if o.rc == 1 and o.command not in EXIT_1:
            return None, f"exit 1 from {o.command}"
        stray = [ln for ln in lines if not ln.startswith("warning: ")]
        if stray:
            return None, f"exit {o.rc} with stderr lines that are not warnings: {stray[:2]}"
        if results and not any(r.is_file() for r in results):
            return None, f"exit {o.rc} but no {' or '.join(r.name for r in results)}"
        if o.rc == 0:
            return "success", ""
        if o.command == "simulate":
            try:
                s = json.loads((outdir / "summary.json").read_text())
            except ValueError:
                return None, "exit 1 with a summary.json that is not JSON"
            if s.get("experiment") != "sweep" or not s.get("failed_points"):
                return None, "exit 1 but not a sweep with failed points"
        elif not lines:
            return None, f"exit 1 from {o.command} without a warning line saying what failed"
        return "success", EXIT_1[o.command]
    if o.rc == 2:
        errors = [ln for ln in lines if ln.startswith("error: ")]
        if len(errors) != 1 or not lines or not lines[-1].startswith("error: "):
            return None, f"exit 2 with {len(errors)} 'error: ' lines (the last line must be the one error)"
        stray = [ln for ln in lines[:-1] if not ln.startswith("warning: ")]
        if stray:
            return None, f"exit 2 with stderr lines other than warnings before the error: {stray[:2]}"
        if len(lines[-1]) > MAX_ERROR_LINE:
            return None, f"an error line of {len(lines[-1])} characters"
        present = [r.name for r in results if r.exists()]
        if present:
            return None, f"exit 2 but {', '.join(present)} present (output presented as complete)"
        return "clean error", ""
    return None, f"exit status {o.rc!r} (expected 0, 1 for {' / '.join(f'{c}: {w}' for c, w in EXIT_1.items())}, or 2)"


_LOCATED = re.compile(r"^error: (?P<file>[^:]+):(?P<line>\d+): ")


def note(o: Outcome, kind: str, mutant_path: Path | None):
    """Not failures, but worth a look: errors that name no file and line, Python warnings (a real CLI
    run would print them on stderr, around the one line of the contract)."""
    if kind == "clean error":
        last = o.stderr.splitlines()[-1]
        if mutant_path is not None and not _LOCATED.match(last):
            NOTES["errors without <file>:<line>"][_shape(last)] += 1
    for w in o.py_warnings:
        NOTES["Python warnings (a CLI run would print them)"][_shape(w)] += 1


def _shape(text):
    """A message with its numbers and quoted values blanked, to group like ones."""
    text = re.sub(r"'[^']*'", "'…'", text)
    text = re.sub(r"\d[\d.e+-]*", "N", text)
    return text[:160]


def record(label, o: Outcome, outdir=None, mutant_text=None, mutant_path=None, reproducers: Path | None = None,
           extra="", strict_warnings=False):
    """Count the outcome in the session report; on a violation write the reproducer (the input text
    ``mutant_text``, if given, and a .txt with the command and the output, into ``reproducers``) and return
    the assertion message (None: no violation)."""
    kind, why = judge(o, outdir, strict_warnings)
    COUNTS[(o.command, kind or "FAILURE")] += 1
    DETAIL[f"{o.command}: exit {o.rc}" + (f" ({why})" if why and kind else "")] += 1
    SECONDS[o.command] += o.seconds
    if o.seconds > SLOWEST.get(o.command, (0.0, ""))[0]:
        SLOWEST[o.command] = (o.seconds, label)
    if kind is not None:
        note(o, kind, mutant_path)
        return None
    command = "springnet " + " ".join(shlex.quote(str(a)) for a in o.args) if o.args else \
        f"python -c 'import springnet; springnet.load(\"{mutant_path}\")'"
    where = ""
    if reproducers is not None:
        reproducers.mkdir(parents=True, exist_ok=True)
        n = len(FAILURES) + 1
        repro = reproducers / f"failure_{n:03d}_{o.command}.yaml"
        if mutant_text is not None:
            if isinstance(mutant_text, bytes):
                repro.write_bytes(mutant_text)
            else:
                repro.write_text(mutant_text, encoding="utf-8", errors="surrogatepass")
            if mutant_path is not None:
                command = command.replace(str(mutant_path), str(repro))
        (repro.with_suffix(".txt")).write_text(f"{why}\n{command}\ncase: {label}\n\n{o.describe()}\n")
        where = str(repro)
    FAILURES.append((label, where, why))
    shown = "" if mutant_text is None else (
        mutant_text if isinstance(mutant_text, str) else mutant_text.decode("utf-8", "backslashreplace"))
    return (f"{why}\ncase: {label}\n" + (f"reproducer: {where}\n" if where else "") + f"run: {command[:3000]}\n{extra}"
            + (f"--- mutant ({len(shown)} characters) ---\n{shown[:6000]}\n" if shown else "") + o.describe())


def expect(label, o: Outcome, *allowed, outdir=None, **kw) -> str:
    """``record`` the outcome (``kw``: record's), fail on a contract violation, and on a kind not in
    ``allowed`` (if given); returns the kind: "success", "clean error", or "exit 1" (a success that exited 1:
    ``EXIT_1``)."""
    message = record(label, o, outdir, **kw)
    assert message is None, message
    kind = judge(o, outdir)[0]
    if kind == "success" and o.rc == 1:
        kind = "exit 1"
    assert not allowed or kind in allowed, f"{kind} (expected {' or '.join(allowed)})\ncase: {label}\n{o.describe()}"
    return kind


# -- the session report (merged across xdist workers by tests/conftest.py) --
REPORT_STATE = {"COUNTS": "add", "DETAIL": "add", "SLOWEST": "max", "SECONDS": "add", "COMPILE": "add",
                "NOTES": "add_nested", "FAILURES": "extend"}


ORDER = ["load", "show", "simulate", "fit", "figures", "warmup", "schema", "presets"]


def terminal_summary(terminalreporter):
    """The session report (tests/conftest.py calls it, after merging xdist workers' state)."""
    if not COUNTS:
        return
    tr = terminalreporter
    tr.section("fuzz: outcomes by command")
    commands = sorted({c for c, _ in COUNTS}, key=lambda c: (ORDER.index(c) if c in ORDER else len(ORDER), c))
    kinds = ("success", "clean error", "FAILURE")
    total = dict.fromkeys(("runs",) + kinds, 0)
    tr.write_line(f"{'command':<10} {'runs':>6} {'success':>8} {'clean error':>12} {'FAILURE':>8} {'seconds':>8}  slowest")
    for c in commands:
        row = {k: COUNTS[(c, k)] for k in kinds}
        runs = sum(row.values())
        total["runs"] += runs
        for k, v in row.items():
            total[k] += v
        secs, label = SLOWEST.get(c, (0.0, ""))
        tr.write_line(f"{c:<10} {runs:>6} {row['success']:>8} {row['clean error']:>12} {row['FAILURE']:>8} "
                      f"{SECONDS[c]:>8.1f}  {secs:.1f} s ({label[:70]})")
    tr.write_line(f"{'all':<10} {total['runs']:>6} {total['success']:>8} {total['clean error']:>12} {total['FAILURE']:>8}")
    tr.write_line("exit statuses: " + ", ".join(f"{k}: {v}" for k, v in sorted(DETAIL.items())))
    if COMPILE["kernels"]:
        tr.write_line(f"kernel compilation (not counted in the per-case bound): {COMPILE['kernels']} kernels, "
                      f"{COMPILE['seconds']:.0f} s")
    for category, messages in NOTES.items():
        tr.write_line(f"noticed, {category}: {sum(messages.values())}")
        for msg, n in messages.most_common(8):
            tr.write_line(f"  {n:>4} x {msg}")
    for label, repro, why in FAILURES:
        tr.write_line(f"FAILURE {why}: {repro or '(no reproducer file)'}  [{label[:100]}]")
