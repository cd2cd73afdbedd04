"""docs/format.md and the JSON schema name every key of the loader's tables: a new field, element type,
parameter, solver key or vary name without docs fails here. Where docs/format.md gives a default in a
table, it is the loader's default."""
import math
import re
from pathlib import Path

import pytest

import springnet  # noqa: F401  (registers the experiment types)
from springnet.cli import EXIT_SIGNAL, build_parser
from springnet.experiments.base import REGISTRY as EXPERIMENTS, SOLVER_KEYS, Field
from springnet.experiments.sweep import CANTILEVER_KEYS, EXPERIMENT_KEYS, TIP_KEYS
from springnet.experiments.ramp import INDENTER_FIELDS
from springnet.experiments.tapping import CANTILEVER_FIELDS, STEADY_FIELDS, TIP_FIELDS, Tapping
from springnet.io.model import STATIC_LAWS, TOP_KEYS
from springnet.io.schema import schema
from springnet.io.units import quantity
from springnet.network.elements import REGISTRY as ELEMENTS, modulus_keys

DOC = Path(__file__).resolve().parents[2] / "docs" / "format.md"
ELEMENT_KEYS = ("type", "between", "name")


def sections(text: str) -> dict:
    """Heading (lower case) -> its text up to the next heading of the same or a higher level
    (headings inside code blocks are not headings)."""
    heads, fenced, lines = [], False, text.splitlines()
    for i, line in enumerate(lines):
        fenced ^= line.startswith("```")
        m = None if fenced else re.match(r"(#+) (.+)", line)
        if m:
            heads.append((i, len(m.group(1)), m.group(2).strip().lower()))
    out = {}
    for n, (i, level, title) in enumerate(heads):
        end = next((j for j, lv, _ in heads[n + 1:] if lv <= level), len(lines))
        out[title] = "\n".join(lines[i + 1:end])
    return out


def tables():
    """(section of docs/format.md, {key: Field or None}) for every table the loader checks input with."""
    out = [("model files", dict.fromkeys(TOP_KEYS))]
    for name, cls in ELEMENTS.items():
        out.append(("elements", dict.fromkeys([name, *ELEMENT_KEYS, *cls.params, *modulus_keys(name), *cls.extra_keys, *cls.optional])))
    for law, names in STATIC_LAWS.items():
        out.append(("static sample laws", dict.fromkeys([law, *names])))
    for name, exp in EXPERIMENTS.items():
        out.append((name, dict(exp.fields)))
    out.append(("experiments", dict.fromkeys(EXPERIMENTS)))
    out.append(("solver block", dict(SOLVER_KEYS)))
    for fields in (CANTILEVER_FIELDS, TIP_FIELDS, STEADY_FIELDS):
        out.append(("tapping", dict(fields)))
    out.append(("ramp", dict(INDENTER_FIELDS)))
    out.append(("sweep", dict.fromkeys([*EXPERIMENT_KEYS, *CANTILEVER_KEYS, *TIP_KEYS])))
    return out


def missing_from_doc(text: str) -> list:
    """Every key (and every choice of a Field) not written as `key` in its section of the doc."""
    parts = sections(text)
    missing = []
    for section, keys in tables():
        body = parts.get(section)
        if body is None:
            missing.append(f"section '{section}'")
            continue
        for key, f in keys.items():
            names = [key] + list(getattr(f, "choices", ()) or ())
            missing += [f"{section}: {n}" for n in names if f"`{n}`" not in body]
    return missing


def wrong_defaults(text: str) -> list:
    """Table rows ``| `key` | ... |`` whose default column differs from the Field's default."""
    parts = sections(text)
    wrong = []
    for section, keys in tables():
        rows = _rows(parts.get(section, ""))
        for key, f in keys.items():
            if isinstance(f, Field) and key in rows:
                cell = rows[key]
                if cell is not None and not _same_default(cell, f):
                    wrong.append(f"{section}: {key}: doc says {cell!r}, the loader {f.default!r}")
    return wrong


def _rows(body: str) -> dict:
    """key -> its cell in the 'default' column, for every table of ``body`` that has one."""
    out, column = {}, None
    for line in body.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else None
        if cells is None:
            column = None
        elif "default" in cells:
            column = cells.index("default")
        elif column is not None and re.fullmatch(r"`\w+`", cells[0]) and len(cells) > column:
            out[cells[0].strip("`")] = cells[column] or None
    return out


def _same_default(cell: str, f: Field) -> bool:
    if f.required:
        return cell == "required"
    if f.default is None or f.kind == "mapping":
        return True                      # the loader's default is computed elsewhere (Q, modes, ...)
    if isinstance(f.default, bool):
        return cell == str(f.default).lower()
    if isinstance(f.default, str):
        return cell.strip("`") == f.default
    value = quantity(cell, f.unit if f.unit is not None else "", what=cell)
    return math.isclose(value, f.default, rel_tol=1e-12, abs_tol=0.0)


def test_every_key_of_the_loader_tables_is_in_format_md():
    assert missing_from_doc(DOC.read_text(encoding="utf-8")) == []


def test_defaults_in_format_md_are_the_loader_defaults():
    assert wrong_defaults(DOC.read_text(encoding="utf-8")) == []


def test_a_new_field_without_docs_is_caught(monkeypatch):
    """The check can fail: a field added to a table and not documented is reported."""
    monkeypatch.setitem(EXPERIMENTS["creep"].fields, "ramp_time", Field("s", 0.0, doc="a new key"))
    monkeypatch.setitem(STEADY_FIELDS, "method", Field(None, "shooting", kind="str", choices=("shooting", "brute",
                                                                                                 "anneal")))
    missing = missing_from_doc(DOC.read_text(encoding="utf-8"))
    assert missing == ["creep: ramp_time", "tapping: anneal"]


def test_a_wrong_default_in_the_doc_is_caught():
    text = DOC.read_text(encoding="utf-8").replace("| `points` | whole number | — | 200 |",
                                                   "| `points` | whole number | — | 300 |")
    assert wrong_defaults(text) == ["dynamic: points: doc says '300', the loader 200"]


def test_the_command_line_is_in_format_md():
    """Every subcommand, every option and every exit status of ``springnet`` is documented."""
    body = sections(DOC.read_text(encoding="utf-8"))
    cli, exits = body["command line"], body["exit statuses"]
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, subparser in sub.choices.items():
        assert f"**`{name}`**" in cli, name
        for action in subparser._actions:
            for option in action.option_strings:
                if option not in ("-h", "--help"):
                    assert f"`{option}" in cli, f"{name} {option}"
    for status in (0, 1, 2, 3, *EXIT_SIGNAL.values()):
        assert f"| {status} |" in exits, status


def _schema_keys():
    """(what, keys the schema has there, keys the loader's table has)."""
    s = schema()
    d = s["definitions"]
    tap = d["experiment_tapping"]["properties"]
    vary = d["experiment_sweep"]["properties"]["vary"]["properties"]
    from springnet.fitting import spec as fit
    out = [("top level", s["properties"], {**TOP_KEYS, **fit.TOP_KEYS}),
           ("fit", s["properties"]["fit"]["properties"], fit.FIT_KEYS),
           ("tip_force", s["properties"]["tip_force"]["enum"], STATIC_LAWS),
           ("element types", s["properties"]["elements"]["items"]["properties"]["type"]["enum"], ELEMENTS),
           ("experiment types", s["properties"]["experiment"]["properties"]["type"]["enum"], EXPERIMENTS),
           ("solver", tap["solver"]["anyOf"][0]["properties"], SOLVER_KEYS),
           ("cantilever", tap["cantilever"]["properties"], CANTILEVER_FIELDS),
           ("tip", tap["tip"]["properties"], TIP_FIELDS), ("steady", tap["steady"]["properties"], STEADY_FIELDS),
           ("sweep base", d["experiment_sweep"]["properties"]["base"]["anyOf"][0]["properties"], Tapping.fields),
           ("sweep base (ramp)", d["experiment_sweep"]["properties"]["base"]["anyOf"][1]["properties"],
            EXPERIMENTS["ramp"].fields),
           ("vary", vary, [*EXPERIMENT_KEYS, *CANTILEVER_KEYS, *TIP_KEYS, *(f"cantilever.{k}" for k in CANTILEVER_KEYS),
                           *(f"tip.{k}" for k in TIP_KEYS)])]
    for name, cls in ELEMENTS.items():
        out.append((f"element {name}", d[f"element_{name}"]["properties"], [*ELEMENT_KEYS, *cls.params,
                                                                             *modulus_keys(name), *cls.extra_keys, *cls.optional]))
    for name, exp in EXPERIMENTS.items():
        out.append((f"experiment {name}", d[f"experiment_{name}"]["properties"], exp.fields))
    for law, names in STATIC_LAWS.items():
        rule = next(r for r in s["allOf"] if r.get("if", {}).get("properties", {}).get("tip_force") == {"const": law})
        out.append((f"tip_force {law}", rule["then"]["properties"]["parameters"]["required"], names))
    return out


@pytest.mark.parametrize("what, has, table", _schema_keys(), ids=lambda v: v if isinstance(v, str) else "")
def test_every_key_of_the_loader_tables_is_in_the_schema(what, has, table):
    assert sorted(set(table) - set(has)) == [], what
    if isinstance(has, dict):        # and nothing the loader does not read (besides an experiment's type)
        assert sorted(set(has) - set(table) - {"type"}) == [], what


@pytest.mark.parametrize("fields", [SOLVER_KEYS, CANTILEVER_FIELDS, TIP_FIELDS, STEADY_FIELDS]
                         + [exp.fields for exp in EXPERIMENTS.values()], ids=lambda f: ",".join(list(f)[:2]))
def test_every_field_has_a_doc_text_for_editors(fields):
    assert [key for key, f in fields.items() if not f.doc] == []


def test_every_element_parameter_has_a_doc_text():
    assert [(name, p) for name, cls in ELEMENTS.items() for p in [*cls.params, *cls.extra_keys]
            if not cls.param_docs.get(p)] == []
