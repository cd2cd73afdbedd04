"""The input fuzzer: mutants of every preset and example through springnet.load, springnet show and
springnet simulate (tests/fuzz/fuzz_mutations.py makes them, tests/fuzz/fuzz_helpers.py judges them).

Every outcome must be a success or one clear error, never a traceback, exit 3 or a hang (the
contract in fuzz_helpers). The default run is a fixed, derandomized set of examples (CI, ~1 minute
with warm kernel caches); ``SPRINGNET_FUZZ_EXAMPLES=2000`` runs more. A violation fails the test
with the mutant written under the pytest tmp dir (its path and text in the message).
``SPRINGNET_FUZZ_SEED=N`` draws another set of mutants; ``SPRINGNET_FUZZ_KEEP_GOING=1`` runs every
example and lists all violations at the end (a campaign).
``SPRINGNET_FUZZ_SHRINK=1`` lets hypothesis shrink a failure to a smaller mutant (slow).
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings

import fuzz_helpers as fh
from fuzz_mutations import SOURCES, WALL_SECONDS, WALL_SECONDS_PER_POINT, mutants

pytestmark = pytest.mark.fuzz

EXAMPLES = int(os.environ.get("SPRINGNET_FUZZ_EXAMPLES", "0") or 0) or 70
OFFSET = int(os.environ.get("SPRINGNET_FUZZ_SEED", "0") or 0)      # another set of mutants (a campaign)
KEEP_GOING = os.environ.get("SPRINGNET_FUZZ_KEEP_GOING", "") not in ("", "0")
PHASES = [Phase.explicit, Phase.generate] + ([Phase.shrink] if os.environ.get("SPRINGNET_FUZZ_SHRINK") else [])


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """Cases are run from here (never from the repository: nothing lands in it)."""
    return tmp_path_factory.mktemp("fuzz")


_case = [0]


def run_mutant(m, workdir: Path):
    """load, show and simulate one mutant; a list of assertion messages (empty: all clean)."""
    _case[0] += 1
    case = workdir / f"case{_case[0]:05d}"
    case.mkdir()
    path = case / "mutant.yaml"
    path.write_bytes(m.data())
    sets = [a for s in m.sets for a in ("--set", s)]
    out = case / "out"
    budget, wall = fh.CASE_SECONDS + WALL_SECONDS_PER_POINT * max(m.sweep_points - 1, 0), WALL_SECONDS
    if m.sweep_points:
        wall = WALL_SECONDS_PER_POINT
    problems = []
    fh.PWNED.unlink(missing_ok=True)
    runs = [
        (fh.run_load(path, cwd=case), None),
        (fh.run_cli(["show", path, *m.show_flags, *sets], cwd=case), None),
        (fh.run_cli(["simulate", path, "--out", out, "--workers", "1", *sets], cwd=case, seconds=budget,
                    wall_time=wall), out),
    ]
    if fh.PWNED.exists():                   # a force law or a YAML tag was executed
        fh.PWNED.unlink()
        problems.append(f"code was executed: {fh.PWNED} was created\ncase: {m.label}\n--- mutant ---\n{m.text!r:.4000}")
    for o, outdir in runs:
        message = fh.record(m.label, o, outdir, m.text, path, workdir.parent / "fuzz-reproducers")
        if message:
            problems.append(message)
    return problems


def test_mutants_fail_cleanly(workdir):
    """EXAMPLES mutants; with SPRINGNET_FUZZ_KEEP_GOING=1 all of them run and every violation is
    listed at the end (a campaign), else the first one fails the test."""
    @settings(max_examples=EXAMPLES, derandomize=True, deadline=None, database=None, phases=PHASES,
              print_blob=False, suppress_health_check=list(HealthCheck))
    @given(m=mutants(OFFSET))
    def check(m):
        problems = run_mutant(m, workdir)
        if KEEP_GOING:
            return
        assert not problems, "\n\n".join(problems)

    check()
    assert not fh.FAILURES, "contract violations:\n" + "\n".join(
        f"{why}: {repro}  [{label[:200]}]" for label, repro, why in fh.FAILURES)


@pytest.mark.parametrize("source", sorted(SOURCES))
def test_capped_sources_still_load(source, workdir):
    """The caps keep a shipped file valid: each one, capped but not mutated, loads (and, with
    SPRINGNET_FUZZ_EXAMPLES set, also shows and simulates as a success)."""
    import copy

    import yaml

    from fuzz_mutations import DOCS, Mutant, cap_cost
    doc = copy.deepcopy(DOCS[source])
    m = Mutant(source, ops=["capped only"])
    m.sweep_points = cap_cost(doc, DOCS[source], [], False)
    m.text = yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)
    case = workdir / f"capped_{Path(source).stem}"
    case.mkdir()
    path = case / "capped.yaml"
    path.write_text(m.text)
    fh.expect(f"capped {source}", fh.run_load(path, cwd=case), "success", mutant_text=m.text, mutant_path=path,
              reproducers=workdir.parent / "fuzz-reproducers")
    if not os.environ.get("SPRINGNET_FUZZ_EXAMPLES"):
        return
    for args, outdir in ((["show", path], None), (["simulate", path, "--out", case / "out", "--workers", "1"], case / "out")):
        o = fh.run_cli(args, cwd=case, seconds=fh.CASE_SECONDS + WALL_SECONDS_PER_POINT * max(m.sweep_points - 1, 0),
                       wall_time=WALL_SECONDS_PER_POINT if m.sweep_points else WALL_SECONDS)
        fh.expect(f"capped {source}", o, "success", outdir=outdir, mutant_text=m.text, mutant_path=path,
                  reproducers=workdir.parent / "fuzz-reproducers")
