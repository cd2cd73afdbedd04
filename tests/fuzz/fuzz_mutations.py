"""Mutants of the shipped model and scene files, as a hypothesis strategy.

A mutant starts from one preset (``models/*.yaml``) or example (``examples/**/*.yaml``; a scene's
``model:`` names a preset, which resolves by name from any folder). It gets one to four tree
mutations on its parsed YAML (keys deleted or misspelt, values of the wrong type, non-finite,
extreme or of the wrong unit, elements looped, duplicated, dangled or swapped, custom force laws
from a list of hostile expressions, shared subtrees that YAML writes as anchors and aliases, deep
nesting, long strings, raw YAML such as alias bombs, recursive aliases and tags), is capped so
that it stays cheap to simulate (:func:`cap_cost`), is written back as YAML, and then sometimes
gets one text mutation (truncation, byte flips and invalid UTF-8, tabs, a second document, ...).
``--set`` overrides are drawn too.

Values that YAML cannot write (huge integers, bombs, tags) go in as placeholders ``__RAW_n__``
that are replaced by raw text after dumping.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path

import yaml
import random

from hypothesis import strategies as hst


class st:
    """The vocabulary of the mutation functions: ``data.draw(st.sampled_from(xs))``,
    ``data.draw(st.integers(a, b))``, drawn by :class:`Draw` from a random.Random that hypothesis
    seeds (uniform choices: hypothesis's own draws favour the first entries and small numbers)."""

    @staticmethod
    def sampled_from(values):
        return ("choice", list(values))

    @staticmethod
    def integers(lo, hi):
        return ("int", lo, hi)

REPO = Path(__file__).resolve().parents[2]
SOURCE_FILES = sorted((REPO / "models").glob("*.yaml")) + sorted(
    p for p in (REPO / "examples").rglob("*.yaml") if "fit" not in p.relative_to(REPO / "examples").parts[:-1])
# (examples/fit/ holds fit files, not model or scene files: tests/fit checks them)
SOURCES = {p.relative_to(REPO).as_posix(): p.read_text() for p in SOURCE_FILES}
DOCS = {name: yaml.safe_load(text) for name, text in SOURCES.items()}
PRESETS = {Path(n).stem: DOCS[n] for n in DOCS if n.startswith("models/")}
LINEAR_TYPES = {"spring", "dashpot"}

# -- caps: each simulate finishes in seconds ------------------------------------------------------------
MAX_SWEEP_POINTS = 4
WALL_SECONDS = 20                  # SPRINGNET_MAX_WALL_TIME of a single run
WALL_SECONDS_PER_POINT = 5         # ... of each point of a sweep (its budget is per point): a sweep <= ~20 s
MAX_PERIODS = 400                  # steady.max_periods of a tapping run
MAX_PERIODS_SCIPY = 40             # ... of a nonlinear sample integrated by scipy (see cap_cost)
CAPS = {                           # experiment key -> the largest value kept
    "points": 4000, "cycles": 4, "samples_per_period": 1000,
}
STEADY_CAPS = {"max_periods": MAX_PERIODS, "window": 40, "min_periods": 40, "shooting_warmup": 20,
               "shooting_iterations": 40, "confirm_window": 20}
SOLVER_CAPS = {"max_wall_time": 20.0}     # s (a sweep point: WALL_SECONDS_PER_POINT)

# -- hostile values ------------------------------------------------------------------------------------
_BOMB_LEVELS = 9


def alias_bomb(levels=_BOMB_LEVELS, width=9, leaf="lol"):
    """A 'billion laughs' in flow style: ``levels`` levels of ``width`` aliases each."""
    parts = [f"&l0 [{', '.join([leaf] * width)}]"]
    parts += [f"&l{i} [{', '.join([f'*l{i - 1}'] * width)}]" for i in range(1, levels)]
    return "[" + ", ".join(parts) + "]"


def deep_flow(depth, open_="[", close="]", leaf="1"):
    return open_ * depth + leaf + close * depth


RAW_VALUES = [
    alias_bomb(),                                  # 9^9 values
    alias_bomb(5, 10),                             # 10^5: just over the limit
    alias_bomb(4, 10),                             # 10^4: under it (a big list of 'lol')
    "&r [1, *r]",                                  # a recursive alias
    "&m {a: 1, b: *m}",
    "*undefined_alias",
    "&a 5",
    "!!python/object/apply:os.system ['touch /tmp/springnet_pwned']",
    "!!python/name:os.system",
    "!!binary aGVsbG8=",
    "!!timestamp 2001-12-14t21:59:43.10-05:00",
    "2001-12-14",
    "!!set {a, b}",
    "!!omap [a: 1, b: 2]",
    "!!float nan",
    "!!float '1e400'",
    "!!int '0x'",
    "!!str",
    "!<tag:yaml.org,2002:int> 12",
    "!custom 1",
    "? [1, 2]",
    "{[1, 2]: 3}",
    "{{a: 1}: 2}",
    "1" * 401,                                      # a 401-digit integer
    "1" * 5000,                                     # beyond Python's int-string limit
    "-" + "9" * 4400,
    "1" + "0" * 400 + ".5",                         # a float that overflows to inf
    "0." + "0" * 400 + "1",                         # one that underflows to 0
    "1:30:00",                                      # YAML 1.1 sexagesimal
    "0b1010", "0o17", "0x1F", "1_000_000", "+.inf", "-.inf", ".NaN", "~", "Null", "yes", "off", "=",
    deep_flow(31), deep_flow(33), deep_flow(200), deep_flow(40, "{a: ", "}"),
    "<<: {a: 1}",
    "{<<: 5}",
    "{<<: [1, 2]}",
    "'unterminated",
    "[unclosed",
    "a: b: c",
    "|\n  literal",
    "\"\\x00\\u0000 nul\"",
    "\"\\ud800 surrogate\"",
]

NASTY_NUMBERS = [
    float("nan"), float("inf"), float("-inf"), ".nan", ".inf", "-.inf", "nan", "inf", "NaN nm", "inf N/m",
    1e308, -1e308, "1e308", "1e309", "1e-320", 5e-324, "1e-400 s", 0, 0.0, -0.0, "-0", -1, -1e-9, "-5 nm",
    10 ** 30, 10 ** 400, -(10 ** 400), 2 ** 63, -(2 ** 63) - 1, 2 ** 1024, 1e300, "1e308 GN/m", "1e308 kN/m",
    "1e-308 nm", 1, 3, 0.5, 7.5, "1e9", "0x10", "1_000", "1:30", "1e", "e5", ".", "-", "+", "1e-5e-5",
    "5 5 nm", "5nm", "5 nanometer", "5 nm nm", "5 m/m", "5 (nm)", "5 nm**2**64", "5 nm^65", "(9**9**9) m",
    "9**9 m", "1e5 m ** 64", "5 % ", "50 percent", "20 degC", "20 delta_degC", "1 fortnight", "2 * 3 nm",
    "1/0 nm", "5 nm/0", "1 m/s/s/s/s", "1 " + "m*" * 100 + "m", "1 " + "(" * 60 + "m" + ")" * 60,
    "nm 5", "N/m", "", " ", "\t", "5\x00nm", "５ nm", "5 ｎm", "5e-5", "5E-5", "5.e-5", ".5e-5",
]

LONG_STRINGS = ["x" * 100, "x" * 10_000, "é" * 5_000, "k" * 300_000, "a b" * 2000, "\u202e" + "x" * 50]

WRONG_TYPES = [{}, {"a": 1}, [], [1, 2], [[1]], True, False, None, "", "text", 0, 1.5, -1, {"type": "spring"},
               ["surface", "ground"], {"k": "7.5 N/m"}]

UNIT_SUFFIXES = ["nm", "m", "N/m", "N*s/m", "N s/m", "Pa", "GPa", "Pa*s", "s", "us", "Hz", "kHz", "MHz",
                 "J", "N", "nN", "kg/s", "kg", "1/s", "m^-1", "N/m**2", "rad", "deg", "%", "dimensionless",
                 "K", "degC", "mol", "A", "V", "W", "m/s", "N/m^3", "lightyear", "ppm", "dB", "bit"]

NASTY_LAWS = [
    # code injection and syntax the whitelist must refuse
    "e.__class__", "e.__class__.__mro__[1].__subclasses__()", "__import__('os').system('touch /tmp/springnet_pwned')",
    "(lambda: 1)()", "lambda e: e", "[x for x in (1, 2)]", "{x: 1 for x in (1, 2)}", "(x for x in (1,))",
    "getattr(e, '__class__')", "getattr(getattr(e, '__class__'), '__base__')", "exp.__globals__",
    "exp.__self__.__dict__", "__builtins__", "print(1)", "open('/etc/passwd')", "eval('1')", "exec('1')",
    "globals()", "vars()", "type(e)", "Symbol('x')", "sympify('1')", "Integer(1)", "S(1)",
    "k*e; import os", "k*e if e else 0", "k*e and 1", "e[0]", "e(1)", "k(e)", "e.real", "f'{e}'",
    "e @ e", "e // 2", "e % 2", "e << 2", "~e", "not e", "e < 1", "e == e", "(e := 1)", "*e", "**e",
    "'a'", "b'x'", "None", "True*e", "...", "1j*e", "k*e\x00", "k*e\n+c*v", "\tk*e", "", " ", "#", "k*e # c",
    "k*e^2", "exp()", "exp(e, e)", "exp(x=1)", "Max()", "Heaviside(e, 1)", "log(e, 0)", "log(e, 1)",
    "zoo", "oo", "nan", "I", "E", "pi", "exp", "k" * 2001, "k*e" + "+k*e" * 600,
    # numbers that are no finite real doubles
    "9**9**9**9", "exp(1e10)", "((9**64)**64)**64", "(((9**64)**64)**64)**64", "1" * 5000 + "*e",
    "1" * 400 + "*e", "1e309*e", "10**300*e*1e10", "1/0*e", "sqrt(-1)*e", "log(0)*e", "0**-1*e",
    "(-8)**(1/3)*e", "(-1)**e", "e**65", "e**-65", "pi**64**64", "2**64**64*e", "exp(exp(exp(100)))*e",
    "cosh(1e3)*e", "tan(pi/2)*e", "1e-400*e", "0x10*e", "1_000*e",
    # nesting
    "-" * 1000 + "e", "-" * 49 + "e", "+-" * 30 + "e", "(" * 60 + "e" + ")" * 60, "(" * 200 + "e" + ")" * 200,
    "sqrt(" * 60 + "e" + ")" * 60, "e" + "+e" * 999,
    # not linear in the rate v
    "c*v**2", "c*v*v", "exp(v)*k*e", "sin(v)*a", "k*e + c*Abs(v)", "Max(v, 0)*c", "k*e*v/a", "v/e*b",
    "c*v*sign(v)", "c*v + c*v**2*0",
    # valid, or refused only by the dimension check; singular or overflowing when integrated
    "a*e", "a*e**3", "b/e", "a*e*exp(e/g)", "a*g*exp(-e/g)", "a*e + c*v", "k*e + c*v*e/g", "a*e + c*v",
    "a*g*tanh(e/g)", "Heaviside(-e)*a*e", "sign(e)*a*e", "Abs(e)*a", "a*e/(e - g)", "a*g*log(e/g)",
    "a*g*sqrt(e/g)", "b*(e + g)**-2", "b*Max(e, 1e-300*g)**-3*g**2", "a*e*exp(e/g*1e3)", "k*e*exp(e)",
    "k + c*v", "k*e + k*v", "a*e + 0*v", "0", "0*e", "a*e + 1e-300*a*e**2/g",
]
LAW_PARAMETERS = {"a": 5.0, "b": 1e-18, "g": 1e-9}     # bare numbers: their dimension is inferred

SET_NAMES = ["experiment.z_c", "experiment.setpoint", "experiment.tip.R", "experiment.tip.hamaker",
             "experiment.cantilever.Q", "experiment.cantilever.k", "experiment.cantilever.f0",
             "experiment.cantilever", "experiment.type", "experiment.displacement", "experiment.force",
             "experiment.duration", "experiment.t_step", "experiment.f_min", "experiment.base.z_c",
             "experiment.amplitude", "experiment.steady.tol", "experiment.unknown_key",
             "experiment.cantilever.k.deeper", "experiment", "experiment.", "experiment..x", "nonexistent",
             "", " ", "e", "v", "__class__", "k k", ".k", "k.", "experiment.steady", "experiment.solver.method"]
SET_VALUES = ["10", "60nm", "60 nm", "[220]", "[]", "{}", "{a: 1}", "null", "", "true", "1e400", ".nan",
              "-.inf", "1" * 5000, "'", "[", "&a [*a]", "*a", "!!python/object/apply:os.system ['true']",
              alias_bomb(), "x" * 2000, "5 Hz", "-5 nm", "0", "-1", "7.5 N/m", "1e-4 N*s/m", "tapping",
              "sweep", "relaxation", "= =", "a=b", "\x00", "# comment", "---", "...", "? a", "- 1"]


# -- the mutant ------------------------------------------------------------------------------------------
@dataclass
class Mutant:
    source: str
    seed: int = 0
    ops: list = field(default_factory=list)
    text: object = ""            # str, or bytes after a byte-level mutation
    sets: list = field(default_factory=list)
    sweep_points: int = 0        # grid points of a sweep (0: not a sweep)
    show_flags: list = field(default_factory=list)

    @property
    def label(self):
        return f"seed {self.seed}, {self.source}: " + "; ".join(self.ops + [f"--set {s[:60]!r}" for s in self.sets])

    def data(self) -> bytes:
        return self.text if isinstance(self.text, bytes) else self.text.encode("utf-8", "surrogatepass")


class _Raw:
    """Placeholders for raw YAML text, replaced after dumping."""

    def __init__(self):
        self.texts = []

    def put(self, text):
        self.texts.append(text)
        return f"__RAW_{len(self.texts) - 1}__"

    def substitute(self, dumped):
        for i in reversed(range(len(self.texts))):      # __RAW_10__ before __RAW_1__
            dumped = dumped.replace(f"__RAW_{i}__", self.texts[i].replace("\n", " "))
        return dumped


# -- paths into the tree ---------------------------------------------------------------------------------
def walk(node, path=(), seen=None, depth=0):
    """Every (path, value) of the tree, each node once (shared subtrees are not walked twice)."""
    seen = set() if seen is None else seen
    yield path, node
    if depth > 40 or id(node) in seen:
        return
    if isinstance(node, (dict, list)):
        seen.add(id(node))
    if isinstance(node, dict):
        for k in list(node):
            yield from walk(node[k], path + (k,), seen, depth + 1)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from walk(v, path + (i,), seen, depth + 1)


def get(node, path):
    for p in path:
        node = node[p]
    return node


def put(root, path, value):
    if not path:
        return value
    get(root, path[:-1])[path[-1]] = value
    return root


def typo(data, key):
    key = str(key)
    ops = ["drop", "double", "swap", "case", "suffix", "space", "prefix", "hyphen"]
    op = data.draw(st.sampled_from(ops))
    i = data.draw(st.integers(0, max(len(key) - 1, 0)))
    if op == "drop" and len(key) > 1:
        return key[:i] + key[i + 1:]
    if op == "double":
        return key[:i] + key[i:i + 1] * 2 + key[i + 1:]
    if op == "swap" and len(key) > 1:
        i = min(i, len(key) - 2)
        return key[:i] + key[i + 1] + key[i] + key[i + 2:]
    if op == "case":
        return key.swapcase()
    if op == "space":
        return key + " "
    if op == "prefix":
        return "_" + key
    if op == "hyphen":
        return key.replace("_", "-") if "_" in key else key + "-"
    return key + "s"


# -- tree mutations ----------------------------------------------------------------------------------
def _pick(data, doc, want):
    """A path whose value satisfies ``want`` (or None)."""
    paths = [(p, v) for p, v in walk(doc) if want(p, v)]
    if not paths:
        return None
    return data.draw(st.sampled_from(paths))[0]


def _is_mapping_key(p, v):
    return isinstance(v, dict) and v


def _is_scalar(p, v):
    return bool(p) and not isinstance(v, (dict, list))


def _is_quantity(p, v):
    return isinstance(v, str) and " " in v.strip() and (v[:1].isdigit() or v[:1] in "-+.")


def m_delete_key(data, doc, raw):
    path = _pick(data, doc, _is_mapping_key)
    if path is None:
        return None
    node = get(doc, path)
    key = data.draw(st.sampled_from(list(node)))
    del node[key]
    return f"delete {'.'.join(map(str, path + (key,)))}"


def m_rename_key(data, doc, raw):
    path = _pick(data, doc, _is_mapping_key)
    if path is None:
        return None
    node = get(doc, path)
    key = data.draw(st.sampled_from(list(node)))
    new = typo(data, key)
    items = [(new if k == key else k, v) for k, v in node.items()]
    node.clear()
    node.update(items)
    return f"rename {'.'.join(map(str, path + (key,)))} -> {new!r}"


def m_wrong_type(data, doc, raw):
    path = _pick(data, doc, lambda p, v: bool(p))
    if path is None:
        return None
    value = copy.deepcopy(data.draw(st.sampled_from(WRONG_TYPES)))
    put(doc, path, value)
    return f"{'.'.join(map(str, path))} = {value!r}"


def m_nasty_number(data, doc, raw):
    path = _pick(data, doc, _is_scalar)
    if path is None:
        return None
    value = data.draw(st.sampled_from(NASTY_NUMBERS))
    if isinstance(value, int) and abs(value).bit_length() > 10_000:
        value = raw.put(str(value))
    put(doc, path, value)
    return f"{'.'.join(map(str, path))} = {str(value)[:40]!r}"


def m_unit_swap(data, doc, raw):
    path = _pick(data, doc, _is_quantity)
    if path is None:
        return None
    old = get(doc, path)
    number = old.split()[0]
    new = f"{number} {data.draw(st.sampled_from(UNIT_SUFFIXES))}"
    put(doc, path, new)
    return f"{'.'.join(map(str, path))}: {old!r} -> {new!r}"


SCALES = [0.0, 1e-300, 1e-30, 1e-12, 1e-6, 1e-3, 0.1, 0.5, 0.99, 1.01, 2.0, 10.0, 1e3, 1e6, 1e12, 1e30, 1e300,
          -1.0, -1e-6]


def m_scale(data, doc, raw):
    """A number (or the number of a quantity) scaled, its unit kept: extreme but often valid values."""
    def numeric(p, v):
        return (isinstance(v, (int, float)) and not isinstance(v, bool) and p) or _is_quantity(p, v)
    path = _pick(data, doc, numeric)
    if path is None:
        return None
    old = get(doc, path)
    f = data.draw(st.sampled_from(SCALES))
    if isinstance(old, str):
        number, unit = old.split(None, 1)
        try:
            new = f"{float(number) * f:.6g} {unit}"
        except ValueError:
            return None
    else:
        try:
            new = old * f if abs(old * f) < 1e308 else old
        except OverflowError:            # an integer beyond double range
            return None
    put(doc, path, new)
    return f"{'.'.join(map(str, path))}: {old!r} x {f:g}"


def m_raw(data, doc, raw):
    path = _pick(data, doc, lambda p, v: bool(p))
    if path is None:
        return None
    text = data.draw(st.sampled_from(RAW_VALUES))
    put(doc, path, raw.put(text))
    return f"{'.'.join(map(str, path))} = raw {text[:40]!r}"


def m_long_string(data, doc, raw):
    path = _pick(data, doc, lambda p, v: bool(p))
    if path is None:
        return None
    text = data.draw(st.sampled_from(LONG_STRINGS))
    put(doc, path, text)
    return f"{'.'.join(map(str, path))} = {len(text)} characters"


def m_long_key(data, doc, raw):
    path = _pick(data, doc, _is_mapping_key)
    if path is None:
        return None
    node = get(doc, path)
    key = data.draw(st.sampled_from(LONG_STRINGS[:3]))
    node[key] = 1
    return f"{'.'.join(map(str, path))} gets a key of {len(key)} characters"


def m_deep(data, doc, raw):
    path = _pick(data, doc, lambda p, v: bool(p))
    if path is None:
        return None
    depth = data.draw(st.sampled_from([5, 25, 29, 30, 31, 32, 33, 60]))
    kind = data.draw(st.sampled_from(["list", "mapping"]))
    value = "leaf"
    for _ in range(depth):
        value = [value] if kind == "list" else {"a": value}
    put(doc, path, value)
    return f"{'.'.join(map(str, path))} = {kind}s nested {depth} deep"


def m_share(data, doc, raw):
    """Two places refer to one subtree: YAML writes an anchor and an alias."""
    subtrees = [p for p, v in walk(doc) if p and isinstance(v, (dict, list))]
    targets = [p for p, v in walk(doc) if p]
    if not subtrees or not targets:
        return None
    src = data.draw(st.sampled_from(subtrees))
    dst = data.draw(st.sampled_from(targets))
    if dst[:len(src)] == src:                 # not into itself (a recursive alias is a raw value)
        return None
    put(doc, dst, get(doc, src))
    return f"{'.'.join(map(str, dst))} = alias of {'.'.join(map(str, src))}"


def m_merge_key(data, doc, raw):
    path = _pick(data, doc, lambda p, v: isinstance(v, dict))
    if path is None:
        return None
    node = get(doc, path)
    others = [p for p, v in walk(doc) if p and isinstance(v, dict) and p != path and path[:len(p)] != p]
    if others:
        src = data.draw(st.sampled_from(others))
        node[raw.put("<<")] = get(doc, src)
        return f"{'.'.join(map(str, path))} merges {'.'.join(map(str, src))}"
    node[raw.put("<<")] = {"type": "spring"}
    return f"{'.'.join(map(str, path))} merges a mapping"


def _elements(doc):
    els = doc.get("elements") if isinstance(doc, dict) else None
    return els if isinstance(els, list) and els else None


def m_element(data, doc, raw):
    els = _elements(doc)
    if els is None:
        doc["elements"] = [{"type": "spring", "between": ["surface", "ground"], "k": 1}]   # a scene: refused
        return "add elements:"
    i = data.draw(st.integers(0, len(els) - 1))
    el = els[i]
    op = data.draw(st.sampled_from(["self-loop", "duplicate", "dangling", "swap", "remove", "retype",
                                    "between", "extra key", "name", "many", "same name", "new node"]))
    if not isinstance(el, dict):
        return None
    between = el.get("between") if isinstance(el.get("between"), list) else ["surface", "ground"]
    if op == "self-loop":
        el["between"] = [between[0], between[0]]
    elif op == "duplicate":
        els.insert(i, copy.deepcopy(el))
    elif op == "dangling":
        els.append(dict(copy.deepcopy(el), between=[between[0], "dangling_node"]))
    elif op == "swap" and len(between) == 2:
        el["between"] = [between[1], between[0]]
    elif op == "remove":
        del els[i]
    elif op == "retype":
        el["type"] = data.draw(st.sampled_from(["spring", "dashpot", "dmt", "hertz_dashpot", "custom", "Spring",
                                                "sprung", "maxwell", "ground"]))
    elif op == "between":
        el["between"] = copy.deepcopy(data.draw(st.sampled_from([
            ["surface"], ["surface", "ground", "n1"], "surface-ground", {"surface": "ground"}, [None, "ground"],
            [True, "ground"], [1, 2], [1.5, "ground"], ["", "ground"], ["ground", "ground"], [" surface", "ground"],
            ["x" * 10_000, "ground"], [["surface"], "ground"], ["surface", {"a": 1}], [], None, ["Surface", "ground"],
            ["surface", "GROUND"], [0, "ground"]])))
    elif op == "extra key":
        el[data.draw(st.sampled_from(["kk", "k", "c", "force", "R", "between ", "Type", "name", "__class__"]))] = \
            data.draw(st.sampled_from(["1 N/m", 1, None, [1], "k"]))
    elif op == "name":
        el["name"] = data.draw(st.sampled_from(["k", "c", "surface", "ground", "", "x" * 10_000, 1, 1.5, "é",
                                                "spring_surface_ground", "a b", "a/b", "../x", "\x00"]))
    elif op == "many":
        n = data.draw(st.sampled_from([50, 201, 2001, 2500]))
        els.extend(copy.deepcopy({"type": "spring", "between": ["surface", "ground"], "k": 1}) for _ in range(n))
        return f"{n} more springs"
    elif op == "same name":
        for e in els:
            if isinstance(e, dict):
                e["name"] = "same"
    elif op == "new node":
        els.append({"type": "spring", "between": [between[0], "n_new"], "k": 1})
        els.append({"type": "dashpot", "between": ["n_new", "ground"], "c": 1e-6})
    return f"element {i + 1}: {op}"


def m_custom_law(data, doc, raw):
    law = data.draw(st.sampled_from(NASTY_LAWS))
    els = _elements(doc)
    if els is None:
        return None
    if not isinstance(doc.get("parameters"), dict):
        doc["parameters"] = {}
    for name, value in LAW_PARAMETERS.items():
        doc["parameters"].setdefault(name, value)
    where = data.draw(st.sampled_from(["replace", "add"]))
    if where == "replace":
        i = data.draw(st.integers(0, len(els) - 1))
        between = els[i].get("between", ["surface", "ground"]) if isinstance(els[i], dict) else ["surface", "ground"]
        els[i] = {"type": "custom", "between": between, "force": law}
    else:
        els.append({"type": "custom", "between": ["surface", "ground"], "force": law})
    return f"custom law ({where}) {law[:60]!r}"


def m_top(data, doc, raw):
    key = data.draw(st.sampled_from(["model", "name", "description", "reference", "probe", "tip_force",
                                     "notes", "parameters", "experiment"]))
    value = copy.deepcopy(data.draw(st.sampled_from([
        "sls", "slss", "snls", "dmt_garcia", "../models/sls.yaml", "/etc/passwd", "/etc/hostname.yaml",
        "sls.yml", "models", "", ".", "..", "/", "x" * 300, "nul\x00l", "dmt_gotsmann", "n1", "ground",
        None, 1, [1], {"a": 1}, True, "NaN"])))
    doc[key] = value
    return f"{key}: {str(value)[:40]!r}"


def m_experiment(data, doc, raw):
    exp = doc.get("experiment")
    if not isinstance(exp, dict):
        doc["experiment"] = {"type": "relaxation", "displacement": "-5 nm", "t_step": "20 us", "duration": "200 us"}
        return "experiment: relaxation"
    op = data.draw(st.sampled_from(["type", "tapping setpoint", "modes", "solver", "steady", "key"]))
    if op == "type":
        exp["type"] = data.draw(st.sampled_from(["relaxation", "creep", "dynamic", "prescribed", "tapping", "sweep",
                                                 "Relaxation", "relax", "bench"]))
        return f"experiment.type = {exp['type']}"
    target = exp.get("base") if isinstance(exp.get("base"), dict) else exp
    if op == "tapping setpoint":
        target["setpoint"] = data.draw(st.sampled_from([0.5, 0.05, 0.99, 0, 1, 1.5, -0.2, "0.5", "50 %"]))
        return f"setpoint = {target['setpoint']!r}"
    if op == "modes":
        cant = target.setdefault("cantilever", {}) if isinstance(target.get("cantilever", {}), dict) else {}
        key = data.draw(st.sampled_from(["modes", "Q", "frequency_ratios"]))
        cant[key] = copy.deepcopy(data.draw(st.sampled_from([1, 2, 3, 4, 0, [220], [100, 200], [1e9], [0],
                                                              [1, 6.27], [1, 0], [1, -6], [], [220, 450, 750, 900]])))
        return f"cantilever.{key} = {cant[key]!r}"
    if op == "solver":
        target["solver"] = copy.deepcopy(data.draw(st.sampled_from([
            "Radau", "scipy", "compiled", "RK45", "LSODA", "Euler", {"method": "Radau"}, {"rtol": 1e-3},
            {"rtol": 0}, {"rtol": -1}, {"rtol": 1e-14}, {"atol": 1e-30}, {"backend": "gpu"},
            {"fast_modes": "quasi-static"}, {"fast_modes": "integrate"}, {"max_step": "0 s"},
            {"max_steps_per_period": 10}, {"max_wall_time": "1 s"}, {"max_wall_time": 0}, {"method": "BDF"}])))
        return f"solver = {target['solver']!r}"
    if op == "steady":
        target["steady"] = copy.deepcopy(data.draw(st.sampled_from([
            {"method": "brute"}, {"method": "newton"}, {"tol": 1e-3}, {"tol": 0}, {"tol": 1}, {"window": 0},
            {"window": 1}, {"start": "repulsive"}, {"start": "attractive"}, {"start": "free"}, {"start": "x"},
            {"shooting_iterations": 0}, {"min_periods": 1000}, {"max_periods": 0}, {"max_periods": 1}])))
        return f"steady = {target['steady']!r}"
    key = data.draw(st.sampled_from(["z_c", "amplitude", "frequency", "cycles", "points", "f_min", "f_max",
                                     "displacement", "force", "duration", "t_step", "curves", "vary", "base",
                                     "attraction_on_sample", "samples_per_period", "tip"]))
    target[key] = copy.deepcopy(data.draw(st.sampled_from(NASTY_NUMBERS[:40] + WRONG_TYPES)))
    return f"experiment {key} = {str(target[key])[:40]!r}"


MILD_OPS = [m_scale, m_scale, m_scale, m_scale, m_experiment, m_share]
TREE_OPS = [m_scale, m_scale, m_scale, m_delete_key, m_rename_key, m_wrong_type, m_nasty_number, m_unit_swap, m_raw, m_long_string,
            m_long_key, m_deep, m_share, m_merge_key, m_element, m_custom_law, m_top, m_experiment]


# -- text mutations -------------------------------------------------------------------------------------
def t_truncate(data, text):
    cut = data.draw(st.integers(0, max(len(text) - 1, 0)))
    return text[:cut], f"truncated at {cut} of {len(text)} characters"


def t_byte_flip(data, text):
    raw = bytearray(text.encode("utf-8"))
    if not raw:
        return bytes(raw), "empty"
    n = data.draw(st.integers(1, 4))
    done = []
    for _ in range(n):
        i = data.draw(st.integers(0, len(raw) - 1))
        b = data.draw(st.sampled_from([0xFF, 0xFE, 0x80, 0xC3, 0xED, 0x00, 0x09, 0x0D, 0x22, 0x27, 0x7B, 0x5B,
                                       0x3A, 0x26, 0x2A, 0x21, 0x7C, 0x3E, 0x25, 0x40, 0x60, raw[i] ^ 0x20, raw[i] ^ 1]))
        raw[i] = b
        done.append(f"byte {i} -> 0x{b:02x}")
    return bytes(raw), ", ".join(done)


def t_insert_bytes(data, text):
    raw = text.encode("utf-8")
    i = data.draw(st.integers(0, len(raw)))
    junk = data.draw(st.sampled_from([b"\xff", b"\xc3(", b"\xed\xa0\x80", b"\x00", b"\xef\xbb\xbf", b"\xe2\x82",
                                      b"\xf4\x90\x80\x80", b"\xc0\xaf", b"\x1b[31m", b"\r", b"\x85", b"\xe2\x80\xa8",
                                      b"\xef\xbf\xbe", b"\xf0\x9f\x98\x80"]))
    return raw[:i] + junk + raw[i:], f"inserted {junk!r} at byte {i}"


def t_encoding(data, text):
    enc = data.draw(st.sampled_from(["utf-16", "utf-16-le", "utf-32", "latin-1", "utf-8-sig", "cp1252"]))
    return (text + "# µ é\n").encode(enc, "replace"), f"encoded as {enc}"


def t_whitespace(data, text):
    op = data.draw(st.sampled_from(["tabs", "crlf", "cr", "indent", "dedent", "nbsp"]))
    if op == "tabs":
        return text.replace("  ", "\t", 1), "a tab in an indentation"
    if op == "crlf":
        return text.replace("\n", "\r\n"), "CRLF line ends"
    if op == "cr":
        return text.replace("\n", "\r"), "CR line ends"
    if op == "indent":
        lines = text.splitlines(True)
        i = data.draw(st.integers(0, max(len(lines) - 1, 0)))
        lines[i:i + 1] = [" " + ln for ln in lines[i:i + 1]]
        return "".join(lines), f"line {i + 1} indented by one"
    if op == "dedent":
        return "\n".join(ln.lstrip() for ln in text.splitlines()), "no indentation"
    return text.replace(" ", "\u00a0", 3), "no-break spaces"


def t_documents(data, text):
    op = data.draw(st.sampled_from(["second", "empty", "comment", "null", "list", "scalar", "dashes", "dots",
                                    "directive", "bom", "flow"]))
    if op == "second":
        return text + "\n---\nname: other\n", "a second document"
    return {"empty": "", "comment": "# nothing\n", "null": "null\n", "list": "- " + text.replace("\n", "\n  "),
            "scalar": "just text\n", "dashes": "---\n", "dots": "...\n", "directive": "%YAML 1.1\n---\n" + text,
            "bom": "\ufeff" + text, "flow": "{" + text}[op], op


def t_bomb_file(data, text):
    where = data.draw(st.sampled_from(["name", "description", "notes"]))
    return f"{where}: {alias_bomb()}\n" + text, f"an alias bomb in {where}:"


def t_duplicate_key(data, text):
    lines = [ln for ln in text.splitlines() if ln and not ln.startswith((" ", "#", "-"))]
    if not lines:
        return text, "nothing"
    line = data.draw(st.sampled_from(lines))
    return text + "\n" + line + "\n", f"duplicate top-level line {line[:30]!r}"


TEXT_OPS = [t_truncate, t_byte_flip, t_insert_bytes, t_encoding, t_whitespace, t_documents, t_bomb_file,
            t_duplicate_key]


# -- cost caps -------------------------------------------------------------------------------------------
def _number(v):
    if isinstance(v, bool):
        return None
    if isinstance(v, (int, float)):
        return float(v) if abs(v) < 1e300 else float("inf")
    if isinstance(v, str):
        try:
            return float(v.strip())
        except ValueError:
            return None
    return None


def _cap(mapping, caps):
    if not isinstance(mapping, dict):
        return
    for key, limit in caps.items():
        if key in mapping:
            v = _number(mapping[key])
            if v is not None and not v <= limit:      # NaN stays (it is an error, and cheap)
                mapping[key] = limit


def _cap_solver(block, scipy, wall=None):
    solver = block.get("solver")
    if isinstance(solver, str):
        solver = {"backend": solver} if solver in ("scipy", "compiled", "auto") else {"method": solver}
        block["solver"] = solver
    if solver is None and scipy:
        solver = block["solver"] = {}
    if isinstance(solver, dict):
        if scipy:
            solver["backend"] = "scipy"
        wall = wall or SOLVER_CAPS["max_wall_time"]
        _cap(solver, dict(SOLVER_CAPS, max_wall_time=wall))
        v = solver.get("max_wall_time")
        if isinstance(v, str) and v.strip() and v.strip()[0].isdigit() and not _number(v):
            solver["max_wall_time"] = wall      # "1e9 s": a quantity the cap does not parse


def _cap_tapping(block, scipy, wall=None):
    if not isinstance(block, dict):
        return
    _cap(block, CAPS)
    steady = block.get("steady")
    if steady is None or "steady" not in block:
        steady = block["steady"] = {}
    if isinstance(steady, dict):
        _cap(steady, dict(STEADY_CAPS, max_periods=MAX_PERIODS_SCIPY if scipy else MAX_PERIODS))
        if scipy:
            _cap(steady, {"shooting_iterations": 4, "shooting_warmup": 3, "window": 5, "confirm_window": 3})
        steady.setdefault("max_periods", MAX_PERIODS_SCIPY if scipy else MAX_PERIODS)
    _cap_solver(block, scipy, wall)


def nonlinear(doc) -> bool:
    """Whether the (mutated) model may be a nonlinear network, whose compiled kernel has the network's
    values in it (a new kernel, ~50 s to compile, for every new value). When in doubt: True."""
    if not isinstance(doc, dict):
        return True
    if "model" in doc:
        ref = doc["model"]
        base = PRESETS.get(ref) if isinstance(ref, str) else None
        if base is None:
            return True
        if "tip_force" in base:
            return False
        els = base.get("elements")
    else:
        if "tip_force" in doc and "elements" not in doc:
            return False
        els = doc.get("elements")
    if not isinstance(els, list):
        return True
    return any(not isinstance(e, dict) or not (isinstance(e.get("type"), str) and e["type"] in LINEAR_TYPES)
               for e in els)


MODEL_KEYS = ("model", "parameters", "elements", "tip_force", "probe")


def model_changed(doc, original, sets) -> bool:
    """Whether the model part (what goes into a compiled kernel) differs from the source file's."""
    if not isinstance(doc, dict):
        return True
    if any(not s.startswith("experiment") for s in sets):
        return True
    try:
        return any(doc.get(k) != original.get(k) for k in MODEL_KEYS)
    except Exception:  # noqa: BLE001 - e.g. a recursion through shared subtrees
        return True


def cap_cost(doc, original, sets, text_mutated):
    """Keep each simulate to seconds: at most MAX_SWEEP_POINTS sweep points, tapping
    steady.max_periods <= MAX_PERIODS, bounded sample counts, solver.max_wall_time <= 20 s; and a
    nonlinear model whose values changed is integrated by scipy for at most MAX_PERIODS_SCIPY
    periods (a compiled kernel would be a new one for every mutant). Returns the sweep's points."""
    if not isinstance(doc, dict) or not isinstance(doc.get("experiment"), dict):
        return 0
    exp = doc["experiment"]
    scipy = nonlinear(doc) and (text_mutated or model_changed(doc, original, sets))
    etype = exp.get("type")
    _cap(exp, CAPS)
    if etype == "tapping":
        _cap_tapping(exp, scipy)
    elif etype != "sweep":
        _cap_solver(exp, scipy and etype == "prescribed")
    points = 0
    if etype == "sweep" or "base" in exp:
        _cap_tapping(exp.get("base"), scipy, WALL_SECONDS_PER_POINT)
        vary = exp.get("vary")
        points = 1
        if isinstance(vary, dict):
            for key in list(vary):
                values = vary[key]
                room = max(1, MAX_SWEEP_POINTS // points)
                if isinstance(values, list):
                    if len(values) > room:
                        vary[key] = values[:room]
                    points *= max(1, len(vary[key]))
    return points


# -- the strategy ----------------------------------------------------------------------------------------
class Draw:
    """Draws for the mutation functions, from ``random.Random(seed)``."""

    def __init__(self, seed):
        self.rng = random.Random(seed)

    def draw(self, spec):
        if spec[0] == "choice":
            return self.rng.choice(spec[1])
        return self.rng.randint(spec[1], spec[2])


def make_mutant(seed) -> Mutant:
    """The mutant of ``seed`` (the same one on every machine and run)."""
    data = Draw(seed)
    source = data.draw(st.sampled_from(sorted(SOURCES)))
    original = DOCS[source]
    doc = copy.deepcopy(original)
    raw = _Raw()
    m = Mutant(source, seed=seed)
    mild = data.draw(st.integers(0, 3)) == 0          # a quarter: values and structure that may stay valid
    n_ops = data.draw(st.sampled_from([1, 1, 1, 1, 2, 2, 2, 3, 4]))
    for _ in range(n_ops):
        op = data.draw(st.sampled_from(MILD_OPS if mild else TREE_OPS))
        try:
            done = op(data, doc, raw)
        except (KeyError, IndexError, TypeError, AttributeError, ValueError, OverflowError, RecursionError):
            done = None          # the tree changed under the op (an earlier op replaced a mapping by a list, ...)
        if done:
            m.ops.append(done)
    if data.draw(st.integers(0, 5)) == 0:
        name = data.draw(st.sampled_from(SET_NAMES + [k for k in (original.get("parameters") or {})]))
        m.sets.append(f"{name}={data.draw(st.sampled_from(SET_VALUES))}")
    if data.draw(st.integers(0, 11)) == 0:
        m.sets.append(data.draw(st.sampled_from(["k", "=", "==", "k==1", "experiment.z_c"])))
    text_op = data.draw(st.sampled_from(TEXT_OPS)) if not mild and data.draw(st.integers(0, 3)) == 0 else None
    m.sweep_points = cap_cost(doc, original, [s.split("=", 1)[0] for s in m.sets], text_op is not None)
    try:
        text = yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, default_flow_style=None, width=100)
    except (yaml.YAMLError, ValueError, RecursionError) as err:
        text = f"# could not be written as YAML ({type(err).__name__})\n" + SOURCES[source]
    m.text = raw.substitute(text)
    if text_op is not None:
        m.text, what = text_op(data, m.text)
        m.ops.append(what)
    m.show_flags = data.draw(st.sampled_from([[], [], ["--numeric"], ["--latex"]]))
    return m


def mutants(offset=0):
    """Hypothesis draws the seed; the mutant of a seed is fixed (make_mutant). ``offset`` (xor-ed into
    each seed) gives another set of mutants from the same derandomized run."""
    return hst.integers(0, 2 ** 64 - 1).map(lambda seed: make_mutant(seed ^ offset))
