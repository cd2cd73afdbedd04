"""``springnet figures``: every figure of López-Guerra & Solares 2014 regenerated from the scenes of
examples/figures/, with the data behind each (CSV beside the PNG and SVG) and the paper's statements
held against springnet's numbers (docs/validation.md).

>>> from springnet import figures
>>> data = figures.compute(["fig3"], quick=True)      # {figure id: derived data}
>>> [c.agrees for c in figures.checks("fig3", data["fig3"])]
"""
from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

from ..errors import SpringnetError, did_you_mean
from .jobs import Job, run_job, run_jobs, run_tasks, tapping_block, warm  # noqa: F401
from .panels import FIGURES, Check  # noqa: F401


def select(only) -> list[str]:
    """Figure ids from ``--only`` (comma-separated: fig7, 7, fig07, figS1, S1), in the registry's order as
    given; all of them when None."""
    if not only:
        return list(FIGURES)
    out = []
    for item in str(only).replace(" ", ",").split(","):
        if not item:
            continue
        name = item.strip().lower()
        name = name[3:] if name.startswith("fig") else name
        name = "fig" + (name.upper() if name.startswith("s") else name.lstrip("0"))
        if name not in FIGURES:
            raise SpringnetError(f"--only: no figure '{item}'" + did_you_mean(name, FIGURES)
                                 + f" (figures: {', '.join(FIGURES)})")
        if name not in out:
            out.append(name)
    return out


def _content_key(job: Job) -> str:
    """What a job computes (model, parameters, experiment block, setpoints): two panels' jobs that compute
    the same thing run once."""
    if job.kind == "bench":
        from .jobs import load, scene_experiment
        m = load(job.scene)
        return json.dumps(["bench", m.spec.name, m.spec.parameters, scene_experiment(job.scene)], sort_keys=True,
                          default=str)
    block, params = tapping_block(job.scene, job.given + job.variant)
    from .jobs import load
    m = load(job.scene, params)
    return json.dumps([job.kind, m.spec.name, m.spec.tip_force, m.spec.parameters, block, list(job.setpoints)],
                      sort_keys=True, default=str)


def job_lists(slots):
    """The job lists of a figure's slots (the entry "_quick" says which grid they are)."""
    return [jobs for name, jobs in slots.items() if not name.startswith("_")]


def plan(ids, quick=False, evidence=False):
    """{figure id: {slot: [Job]}} and the distinct jobs to run (one per content); ``evidence``: also the
    reruns with other physics choices that docs/validation.md reports where springnet and the paper differ."""
    per = {}
    for fid in ids:
        per[fid] = dict(FIGURES[fid].jobs(quick), _quick=quick)
        if evidence and FIGURES[fid].evidence is not None:
            per[fid].update(FIGURES[fid].evidence(quick))
    canon = {}
    for slots in per.values():
        for jobs in job_lists(slots):
            for j in jobs:
                canon.setdefault(_content_key(j), j)
    return per, canon


def compute(ids, quick=False, workers=1, on_figure=None, status=None, outdir=None, evidence=False):
    """Run the figures ``ids``; returns {id: derived data}. ``on_figure(id, data)`` is called as soon as a
    figure's runs are done (the others may still run); with ``outdir`` the figure is then drawn there on
    the same pool (``on_figure(id, paths)`` when it is written). A failed run makes its figure's entry a
    SpringnetError naming the run and the error. ``evidence``: also the reruns of plan(); each figure's data
    then holds ``_evidence``, {check key: what they show}."""
    per, canon = plan(ids, quick, evidence)
    key_of = {}
    for slots in per.values():
        for jobs in job_lists(slots):
            for j in jobs:
                key_of[j] = _content_key(j)
    canon_key = {j: k for k, j in canon.items()}
    results, done, pending = {}, {}, set(ids)
    total = len(canon)

    def finished(key, res):
        kind, what = key
        if kind == "draw":
            if on_figure is not None:
                on_figure(what, res)
            return []
        results[canon_key[what]] = res
        if status is not None:
            status.update(f"{len(results)} of {total} runs done ({what.label()})")
        more = []
        for fid in [f for f in ids if f in pending]:
            needed = [key_of[j] for jobs in job_lists(per[fid]) for j in jobs]
            if not all(k in results for k in needed):
                continue
            pending.discard(fid)
            R = {j: results[key_of[j]] for jobs in job_lists(per[fid]) for j in jobs}
            bad = [f"{j.label()}: {R[j]['error']}" for j in R if "error" in R[j]]
            data = (SpringnetError(f"{fid}: {len(bad)} run(s) failed; first: {bad[0]}") if bad
                    else FIGURES[fid].derive(per[fid], R))
            if evidence and not bad and FIGURES[fid].explain is not None:
                data["_evidence"] = FIGURES[fid].explain(per[fid], R)
            done[fid] = data
            if outdir is not None and not bad:
                more.append((("draw", fid), write_figure, (fid, data, outdir)))
            elif on_figure is not None:
                on_figure(fid, data)
        return more

    ordered = sorted(canon.values(), key=lambda j: -j.cost())
    if workers > 1 and len(ordered) > 1:
        warm(ordered)
    run_tasks([(("job", j), run_job, (j,)) for j in ordered], workers, finished)
    return {fid: done[fid] for fid in ids if fid in done}


def checks(fid, data) -> list:
    return FIGURES[fid].checks(data)


def write_figure(fid, data, outdir: Path) -> list[Path]:
    """PNG, SVG and the CSV tables of one figure into ``outdir``."""
    from ..results import write_csv
    from .draw import STYLE, plt, save
    paths = []
    for name, cols in FIGURES[fid].tables(data).items():
        paths.append(write_csv(outdir / name, cols))
    with plt().rc_context(STYLE):
        fig = FIGURES[fid].draw(data)
        paths += save(fig, outdir, fid)
    return paths


def generate(out="figures", quick=False, only=None, workers=None, validation=None, echo=print) -> int:
    """The ``springnet figures`` command: returns the exit status (0, or 1 if a figure could not be made)."""
    from .. import progress
    from ..results import make_folder
    ids = select(only)
    outdir = make_folder(Path(out))
    workers = workers if workers is not None else (os.cpu_count() or 1)
    if workers < 1:
        raise SpringnetError(f"--workers must be at least 1, not {workers}")
    t0 = time.perf_counter()
    status = progress.Status("figures")
    written, failed, all_checks = {}, {}, {}

    def on_figure(fid, paths):
        if isinstance(paths, SpringnetError):
            failed[fid] = str(paths)
            return
        written[fid] = paths
        progress.say(f"{fid}: wrote {', '.join(p.name for p in paths[-2:])} and {len(paths) - 2} CSV files "
                     f"({time.perf_counter() - t0:.1f} s)")

    try:
        data = compute(ids, quick=quick, workers=workers, on_figure=on_figure, status=status, outdir=outdir,
                       evidence=bool(validation))
    finally:
        status.close()
    for fid, d in data.items():
        if not isinstance(d, SpringnetError):
            all_checks[fid] = checks(fid, d)
    elapsed = time.perf_counter() - t0
    n_files = sum(len(v) for v in written.values())
    from .validation import count_text, counts
    echo(f"figures: {len(written)} of {len(ids)} figures ({'quick grid' if quick else 'full grid'}) in "
         f"{elapsed:.1f} s on {workers} worker{'s' if workers != 1 else ''}; the paper's "
         + count_text(counts(all_checks, ids)))
    for fid in ids:
        if fid in all_checks:
            notes = [f"{v}: {', '.join(c.key for c in all_checks[fid] if c.verdict == v and c.kind == 'statement')}"
                     for v in ("partly", "differs") if any(c.verdict == v and c.kind == "statement"
                                                          for c in all_checks[fid])]
            echo(f"  {fid:<6} {FIGURES[fid].title}" + (f"  [{'; '.join(notes)}]" if notes else ""))
    if validation:
        from .validation import write_validation
        notes = {k: v for d in data.values() if isinstance(d, dict) for k, v in d.get("_evidence", {}).items()}
        path = write_validation(validation, ids, all_checks, quick=quick, elapsed=elapsed, workers=workers,
                                evidence=notes)
        echo(f"wrote {os.path.abspath(path)}")
    echo(f"wrote {os.path.abspath(outdir)}{os.sep} ({n_files} files)")
    for fid, why in failed.items():
        print(f"warning: {why}", file=sys.stderr)
    return 1 if failed else 0
