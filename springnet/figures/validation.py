"""docs/validation.md: every statement the paper makes about its figures, with springnet's measured
value and a verdict (agrees, partly, differs) by a stated rule; the rows that only test the model's own
definitions in a table of their own; written from a ``springnet figures`` run (nothing in it is typed by
hand)."""
from __future__ import annotations

from pathlib import Path

from .panels import VERDICTS

HEAD = """# Validation: the paper's statements against springnet's numbers

López-Guerra & Solares, *Beilstein J. Nanotechnol.* 2014, 5, 2149–2163, state what their figures show.
Each row below is one such statement, what springnet measures on the regenerated figure (which
dissipation, on which runs), and the verdict with the rule it was judged by. This page and the figures
of [docs/figures/](figures/) (`figN.png`, `figN.svg` and the data of every panel as CSV) are written by
one run:

    {command}

({mode}; {counts}.) The scenes are in `examples/figures/`, each saying where a caption was incomplete
or inconsistent and what was chosen. The tests of `tests/figures/` assert the same trends on a coarse
grid.
"""

RULES = """
## How the rows are judged

- **agrees**: the numbers meet the statement as the paper words it, on the paper's range, and the
  feature can be seen at the figure's scale.
- **partly**: the trend holds with a qualification the row names: it rests on a single grid point, it
  holds for part of the setpoints, the paper's stated exception is not reproduced, or the feature is too
  small to be seen at the figure's scale (only in a zoom: below {visible:.0%} of the drawn range).
- **differs**: the numbers contradict the statement.

Each row's last column gives its rule: when it agrees, when partly. Rows that test the model's own
definitions (the impact jump c·v of a Kelvin–Voigt dashpot, dF/dt = k1 dx_A/dt in the Nafion model, one
fixed point of a static law) are [consistency checks](#consistency-checks): they pass by construction
of a correct solver, so they are listed apart and not counted as reproduced statements.

**Dissipation.** Every tapping run measures three energies per drive cycle: E_ts, the energy the tip
loses to the sample (−∮F_ts dz_tip, what the paper's dissipation panels and insets plot), E_dash, what
the sample's dashpots dissipate, and W_vdw, the work of the van der Waals attraction over the cycle;
E_ts = E_dash + W_vdw. The attraction acts on the tip alone (the surface it carries recovers while the
tip is away), so E_ts and E_dash differ (Fig. 10c at 25 kHz: {example}). The column "measured on" names
the one each row uses: E_ts for every panel and inset, both side by side where the paper's
"dissipation" may mean the sample's (Fig. 10c, the dashpot-constant dependence), and the verdict then
needs both.

**The tip.** The paper never gives a0, the intermolecular distance of its DMT law: a0 = 0.2 nm is
springnet's choice, said in the description of every scene with a tip. It sets the adhesion
H R/(6 a0²) felt in contact, the minimum of every force–distance curve: {adhesion}.

**Grids.** The column "measured on" names the runs behind each number: a panel's own frequencies, or the
inset's 10–200 kHz chains (Fig. 8b's "maximum near 75 kHz" is read on the latter: panel b has only
four frequencies).
"""


def _cell(text: str) -> str:
    return " ".join(str(text).replace("|", "\\|").split())


def counts(checks, ids) -> dict:
    """{verdict: number} of the statements (the consistency checks apart, under "consistency")."""
    rows = [c for f in ids for c in checks.get(f, [])]
    out = {v: sum(c.verdict == v for c in rows if c.kind == "statement") for v in VERDICTS}
    out["consistency"] = sum(c.kind == "consistency" for c in rows)
    out["consistency_pass"] = sum(c.kind == "consistency" and c.agrees for c in rows)
    return out


def count_text(n) -> str:
    total = sum(n[v] for v in VERDICTS)
    return (f"{total} statements: {n['agrees']} agree, {n['partly']} partly, {n['differs']} differ; "
            f"{n['consistency']} consistency checks apart, {n['consistency_pass']} of them pass")


def _on(c) -> str:
    parts = [p for p in (c.measure, c.grid) if p]
    return "; ".join(parts)


def _verdict(c) -> str:
    return c.verdict if c.verdict == "agrees" else f"**{c.verdict}**"


def _rule(c) -> str:
    return c.rule + (f" — here: {c.reason}" if c.reason else "")


def command_line(out, quick, ids, only, validation) -> str:
    """The ``springnet figures`` command that ran, with what decides its files (--out, --quick, --only)."""
    import shlex
    words = ["springnet", "figures", "--validation", str(validation)]
    if quick:
        words.append("--quick")
    if only is not None:
        words += ["--only", ",".join(ids)]
    if Path(out) != Path("figures"):
        words += ["--out", str(out)]
    return " ".join(shlex.quote(w) for w in words)


def render(ids, checks, quick=False, evidence=None, command=None) -> str:
    """The page; ``command``: the command that ran (default: the full one, into docs/validation.md). It
    holds no wall time nor worker count: the committed page changes only when a result does."""
    if command is None:
        command = command_line("figures", quick, ids, None, "docs/validation.md")
    mode = "coarse grid (`--quick`)" if quick else "full grid"
    n = counts(checks, ids)
    text = HEAD.format(command=command, mode=mode, counts=count_text(n))
    text += RULES.format(visible=_visible(), example=_example(ids, checks), adhesion=adhesion_text())
    text += ("\n## The statements\n\n| figure | panel | the paper says | measured on | springnet measures | verdict | "
             "rule |\n|---|---|---|---|---|---|---|\n")
    rows = [(fid, c) for fid in ids for c in checks.get(fid, [])]
    for fid, c in rows:
        if c.kind == "statement":
            text += (f"| {fid[3:]} | {_cell(c.panel)} | {_cell(c.statement)} | {_cell(_on(c))} | {_cell(c.measured)} | "
                     f"{_verdict(c)} | {_cell(_rule(c))} |\n")
    text += ("\n## Consistency checks\n\nThe model's own definitions, as the solver must reproduce them (not counted "
             "above).\n\n| figure | panel | the paper says | measured on | springnet measures | result | rule |\n"
             "|---|---|---|---|---|---|---|\n")
    for fid, c in rows:
        if c.kind == "consistency":
            text += (f"| {fid[3:]} | {_cell(c.panel)} | {_cell(c.statement)} | {_cell(_on(c))} | {_cell(c.measured)} | "
                     f"{'passes' if c.agrees else '**fails**'} | {_cell(c.rule)} |\n")
    other = [(fid, c) for fid, c in rows if c.kind == "statement" and not c.agrees]
    text += "\n## Where springnet and the paper differ, or agree only in part\n\n"
    if not other:
        text += "Nowhere: every statement above agrees.\n"
    shown = {}
    for fid, c in other:
        text += (f"- **{fid}, {c.panel}** (`{c.key}`, {c.verdict}): {c.statement}. springnet: {c.measured}."
                 + (f" {c.reason[:1].upper()}{c.reason[1:]}." if c.reason else "") + "\n")
        note = (evidence or {}).get(c.key)
        if note and note in shown:
            text += f"  (The reruns of `{shown[note]}` above.)\n"
        elif note:
            shown[note] = c.key
            text += f"  {note}\n"
    return text


def _visible():
    from .statements import VISIBLE
    return VISIBLE


def _example(ids, checks) -> str:
    """The E_ts / E_dash / W_vdw of Fig. 10c's lowest frequency, as its row measured them."""
    for c in checks.get("fig10", []) if "fig10" in ids else []:
        if c.key == "snls_more_dissipation_at_low_f":
            return c.measured
    return "the rows of Fig. 10c"


def adhesion_text() -> str:
    """H R/(6 a0²) of the tip of every figure scene that has one, computed from the scenes."""
    from ..errors import SpringnetError
    from ..experiments.tapping import parse_tip
    from ..io.units import human
    from .jobs import scene_experiment, scenes_dir
    seen = {}
    for path in sorted(scenes_dir().glob("*.yaml")):
        exp = scene_experiment(path.stem)
        block = exp.get("base", {}) if exp.get("type") == "sweep" else exp
        if block.get("type") not in ("tapping", "prescribed", "approach"):
            continue
        try:
            tip = parse_tip(block.get("tip") or {}, str(path))
        except SpringnetError:
            continue
        key = (tip.hamaker, tip.R, tip.a0)
        seen.setdefault(key, []).append(path.stem)
    parts = [f"H = {human(h, 'J')}, R = {human(r, 'm')}, a0 = {human(a, 'm')}: −H R/(6 a0²) = "
             f"{human(-h * r / (6 * a * a), 'N')} ({len(stems)} scene{'s' if len(stems) != 1 else ''})"
             for (h, r, a), stems in seen.items()]
    return "; ".join(parts) if parts else "no scene has a tip"


def write_validation(path, ids, checks, quick=False, evidence=None, command=None) -> Path:
    from ..results import atomic_write
    path = Path(path)
    from ..results import make_folder
    make_folder(path.parent if str(path.parent) else Path("."))
    text = render(ids, checks, quick=quick, evidence=evidence, command=command)
    atomic_write(path, lambda fh: fh.write(text))
    return path
