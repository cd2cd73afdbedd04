"""docs/validation.md: every statement the paper makes about its figures, with springnet's measured
value and a verdict, written from a ``springnet figures`` run (nothing in it is typed by hand)."""
from __future__ import annotations

from pathlib import Path

from .panels import FIGURES

HEAD = """# Validation: the paper's statements against springnet's numbers

López-Guerra & Solares, *Beilstein J. Nanotechnol.* 2014, 5, 2149–2163, state what their figures show.
Each row below is one such statement, the number springnet measures on the regenerated figure, and the
verdict with the rule it was judged by. This page is written by the run itself:

    {command}

({mode}; {n_agree} of {n} statements agree.) The figures are in the output folder of that command
(`figures/` by default: `figN.png`, `figN.svg` and the data of every panel as CSV); the scenes are in
`examples/figures/`, each saying where a caption was incomplete or inconsistent and what was chosen.
The tests of `tests/figures/` assert the same trends on a coarse grid.
"""


def _cell(text: str) -> str:
    return " ".join(str(text).replace("|", "\\|").split())


def render(ids, checks, quick=False, elapsed=None, workers=None, evidence=None, command=None) -> str:
    """The page; ``command``: the command that ran (default: the full one, into docs/validation.md)."""
    n = sum(len(checks.get(f, [])) for f in ids)
    agree = sum(c.agrees for f in ids for c in checks.get(f, []))
    mode = "coarse grid (`--quick`)" if quick else "full grid"
    if command is None:
        from . import command_line
        command = command_line("figures", quick, ids, None, "docs/validation.md")
    text = HEAD.format(command=command, mode=mode, n_agree=agree, n=n)
    text += "\n| figure | panel | the paper says | springnet measures | verdict | judged by |\n|---|---|---|---|---|---|\n"
    for fid in ids:
        for c in checks.get(fid, []):
            verdict = "agrees" if c.agrees else "**differs**"
            text += (f"| {fid[3:]} | {_cell(c.panel)} | {_cell(c.statement)} | {_cell(c.measured)} | {verdict} | "
                     f"{_cell(c.why)} |\n")
    differ = [(fid, c) for fid in ids for c in checks.get(fid, []) if not c.agrees]
    text += "\n## Where springnet and the paper differ\n\n"
    if not differ:
        text += "Nowhere: every statement above agrees.\n"
    shown = {}
    for fid, c in differ:
        text += f"- **{fid}, {c.panel}** (`{c.key}`): {c.statement}. springnet: {c.measured}.\n"
        note = (evidence or {}).get(c.key)
        if note and note in shown:
            text += f"  (The reruns of `{shown[note]}` above.)\n"
        elif note:
            shown[note] = c.key
            text += f"  {note}\n"
    return text


def write_validation(path, ids, checks, quick=False, elapsed=None, workers=None, evidence=None,
                     command=None) -> Path:
    from ..results import atomic_write
    path = Path(path)
    from ..results import make_folder
    make_folder(path.parent if str(path.parent) else Path("."))
    text = render(ids, checks, quick=quick, elapsed=elapsed, workers=workers, evidence=evidence, command=command)
    atomic_write(path, lambda fh: fh.write(text))
    return path


def figure_title(fid):
    return FIGURES[fid].title
