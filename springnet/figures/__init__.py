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

from .. import parallel
from ..errors import SpringnetError, did_you_mean
from .jobs import Job, run_job, run_tasks, tapping_block, warm
from .panels import FIGURES
from .statements import CHECKS


def select(only) -> list[str]:
    """Figure ids from ``--only`` (comma-separated: fig7, 7, fig07, figS1, S1), in the registry's order as
    given; all of them when None. An ``--only`` that names no figure ('', ',') is refused."""
    if only is None:
        return list(FIGURES)
    out = []
    items = [item for item in str(only).replace(" ", ",").split(",") if item]
    if not items:
        raise SpringnetError(f"--only {str(only)!r} names no figure: give one or more of {', '.join(FIGURES)} "
                             "(comma-separated), or leave --only out for all of them")
    for item in items:
        name = item.strip().lower()
        name = name[3:] if name.startswith("fig") else name
        name = "fig" + (name.upper() if name.startswith("s") else name.lstrip("0"))
        if name not in FIGURES:
            from ..io.loader import shorten
            raise SpringnetError(f"--only: no figure '{shorten(item)}'" + did_you_mean(name[:100], FIGURES)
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

    stages = {}             # figure id -> its Staging: drawn on the pool, published here (all files or none)

    def finished(key, res):
        kind, what = key
        if kind == "draw":
            paths = stages[what].publish(res)
            stages.pop(what).discard()
            if on_figure is not None:
                on_figure(what, paths)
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
                from ..results import Staging
                stages[fid] = Staging(outdir, fid).open()
                more.append((("draw", fid), draw_figure, (fid, data, stages[fid].folder)))
            elif on_figure is not None:
                on_figure(fid, data)
        return more

    ordered = sorted(canon.values(), key=lambda j: -j.cost())
    if workers > 1 and len(ordered) > 1:
        warm(ordered)
    try:
        run_tasks([(("job", j), run_job, (j,)) for j in ordered], workers, finished)
    finally:
        for stage in stages.values():       # stopped, or failed, while drawn: none of its files
            stage.discard()
    return {fid: done[fid] for fid in ids if fid in done}


def checks(fid, data) -> list:
    """The paper's statements about figure ``fid`` judged against its derived ``data`` (figures.statements)."""
    return CHECKS[fid](data)


def draw_figure(fid, data, folder: Path) -> list[Path]:
    """PNG, SVG and the CSV tables of one figure into ``folder``: compute()'s staging folder of the figure
    (results.Staging), whose files are moved into the output folder together once all are drawn."""
    from ..results import write_csv
    from .draw import STYLE, plt, save
    paths = [write_csv(folder / name, cols) for name, cols in FIGURES[fid].tables(data).items()]
    with plt().rc_context(STYLE):
        fig = FIGURES[fid].draw(data)
        paths += save(fig, folder, fid)
    return paths


def is_output(name: str, ids) -> bool:
    """Whether a file name is one the figures ``ids`` write: ``<id>.png``, ``<id>.svg`` or a table
    ``<id>....csv`` (each table's name starts with its figure's id: fig3b_sls_relaxation.csv)."""
    return any(name in (f"{fid}.png", f"{fid}.svg")
               or (name.endswith(".csv") and name.startswith(fid) and not name[len(fid):][:1].isdigit())
               for fid in ids)


def _check_validation_path(validation, outdir: Path, ids):
    """Refuse a --validation FILE that the run itself writes (a figure's file), that is a folder or that
    cannot be made (a file where a folder of its path should be), before the run."""
    from ..results import not_a_folder
    path = Path(validation)
    if path.is_dir():
        raise SpringnetError(f"--validation {validation}: a folder; give a file name (e.g. docs/validation.md)")
    blocked = not_a_folder(path.parent)
    if blocked:
        raise SpringnetError(f"--validation {validation}: cannot be written ({blocked})")
    if path.resolve().parent == outdir.resolve() and is_output(path.name, ids):
        raise SpringnetError(f"--validation {validation}: that file is one of this run's figure files in --out "
                             f"{outdir}; give another name (e.g. {outdir / 'validation.md'})")


def generate(out="figures", quick=False, only=None, workers=None, validation=None, echo=print) -> int:
    """The ``springnet figures`` command: returns the exit status (0, or 1 if a figure could not be made)."""
    from .. import progress
    from ..results import make_folder
    ids = select(only)
    if validation:
        _check_validation_path(validation, Path(out), ids)
    outdir = make_folder(Path(out))
    workers = parallel.workers(workers)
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
    from .validation import command_line, count_text, counts, write_validation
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
        notes = {k: v for d in data.values() if isinstance(d, dict) for k, v in d.get("_evidence", {}).items()}
        path = write_validation(validation, ids, all_checks, quick=quick, evidence=notes,
                                command=command_line(out, quick, ids, only, validation))
        echo(f"wrote {os.path.abspath(path)}")
    echo(f"wrote {os.path.abspath(outdir)}{os.sep} ({n_files} files)")
    for fid, why in failed.items():
        print(f"warning: {why}", file=sys.stderr)
    return 1 if failed else 0
