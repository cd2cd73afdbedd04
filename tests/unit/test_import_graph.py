"""The package's import graph points one way (issue 21, "no import circle"): the solver imports nothing of
the tip experiments, the experiments, the API or the command line; the disk cache of derived results
(springnet/cache.py) sits below the solver and the tip experiments; the experiments and the tip
experiments sit below the API and the command line (a sweep is handed the model's class, it does not
import the API); and no two modules import each other, directly or round a loop, counting the imports
inside functions (imported when they run) as well.

The graph is read from the source (ast), every ``import`` and ``from ... import`` statement anywhere in a
module: at its top, in a function, a class or a ``try``. ``from package import name`` is an edge to the
submodule ``package.name`` when there is one, else to ``package``. A module's own packages, which Python
imports before it, are not edges of it (a package's ``__init__`` importing its submodules is no loop).
Imports by a computed name are not statements and are not in the graph: ``springnet/__init__.py`` binds
the API on first use (PEP 562) and ``experiments.base.REGISTRY`` imports an experiment's module when that
type is first asked for — a registry and its members, which import its base class, by design.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "springnet"

ABOVE_SOLVER = ("springnet.afm", "springnet.experiments", "springnet.api", "springnet.cli")
ABOVE_CACHE = ("springnet.afm", "springnet.solver", "springnet.experiments", "springnet.api")
ABOVE_EXPERIMENTS = ("springnet.api", "springnet.cli", "springnet.fitting", "springnet.figures")


def sources(root: Path = PACKAGE) -> dict:
    """{module name: (source text, is a package)} of every module under ``root``."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        package = parts[-1] == "__init__"
        out[".".join(parts[:-1] if package else parts)] = (path.read_text(encoding="utf-8"), package)
    return out


def graph(mods: dict) -> dict:
    """{module: {imported module: line of the first such import}} among the modules of ``mods``."""
    def known(name):
        while name and name not in mods:        # springnet.afm.scene.Scene -> springnet.afm.scene
            name = name.rpartition(".")[0]
        return name

    out = {}
    for name, (text, package) in mods.items():
        here = name if package else name.rpartition(".")[0]
        edges = {}
        for node in ast.walk(ast.parse(text, filename=name)):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = here.split(".")[:len(here.split(".")) - node.level + 1]
                    base = ".".join(base + ([node.module] if node.module else []))
                else:
                    base = node.module
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base for a in node.names]
            for t in targets:
                t = known(t)
                if t and t != name:
                    edges.setdefault(t, node.lineno)
        out[name] = edges
    return out


def _inside(module: str, packages) -> bool:
    return any(module == p or module.startswith(p + ".") for p in packages)


def violations(g: dict, below, above) -> list:
    """'a:line imports b' for every module a inside ``below`` that imports a module b inside ``above``."""
    return [f"{a}:{line} imports {b}" for a, edges in sorted(g.items()) if _inside(a, below)
            for b, line in sorted(edges.items()) if _inside(b, above)]


def cycles(g: dict) -> list:
    """The strongly connected components of more than one module (Tarjan), each as the sorted module
    names with the imports inside it ('a:line -> b')."""
    g = {a: {b: line for b, line in edges.items() if b in g} for a, edges in g.items()}
    index, low, stack, on, found, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in g[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                members = sorted(comp)
                found.append((members, [f"{a}:{g[a][b]} -> {b}" for a in members for b in sorted(g[a])
                                        if b in comp]))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return sorted(found)


@pytest.fixture(scope="module")
def package_graph():
    return graph(sources())


def test_the_graph_sees_every_module_and_the_imports_inside_functions(package_graph):
    g = package_graph
    assert {"springnet", "springnet.api", "springnet.cache", "springnet.solver.events",
            "springnet.solver.tables", "springnet.afm.scene", "springnet.experiments.sweep"} <= set(g)
    assert "springnet.solver.tables" in g["springnet.solver.events"]        # at the top
    assert "springnet.afm.scene" in g["springnet.api"]                      # inside Model.scene


def test_the_solver_imports_nothing_above_it(package_graph):
    assert violations(package_graph, ("springnet.solver",), ABOVE_SOLVER) == []


def test_the_cache_imports_nothing_above_it(package_graph):
    assert violations(package_graph, ("springnet.cache",), ABOVE_CACHE) == []


def test_the_experiments_import_nothing_of_the_api_or_its_users(package_graph):
    assert violations(package_graph, ("springnet.experiments", "springnet.afm"), ABOVE_EXPERIMENTS) == []


def test_no_import_cycle(package_graph):
    found = cycles(package_graph)
    assert not found, "import loops:\n" + "\n".join(" <-> ".join(m) + "\n    " + "\n    ".join(e) for m, e in found)


def test_the_checks_find_an_old_import_put_back():
    """The three checks fail on the arrows this layout removed, each put back inside a function."""
    mods = sources()

    def planted(module, line):
        text, package = mods[module]
        return dict(mods, **{module: (text + f"\n\ndef _planted():\n    {line}\n", package)})

    g = graph(planted("springnet.solver.tables", "from ..afm.scene import Scene"))
    assert [v.split(":")[0] + v.split(" imports")[1] for v in violations(g, ("springnet.solver",), ABOVE_SOLVER)] \
        == ["springnet.solver.tables springnet.afm.scene"]
    assert any("springnet.solver.tables" in members and "springnet.afm.scene" in members
               for members, _ in cycles(g))        # afm.scene -> solver.tables
    g = graph(planted("springnet.cache", "from .afm.scene import Scene"))
    assert [v.split(":")[0] for v in violations(g, ("springnet.cache",), ABOVE_CACHE)] == ["springnet.cache"]
    assert any({"springnet.cache", "springnet.afm.scene"} <= set(members) for members, _ in cycles(g))
    g = graph(planted("springnet.experiments.sweep", "from ..api import Model"))
    assert [v.split(":")[0] + v.split(" imports")[1] for v in
            violations(g, ("springnet.experiments", "springnet.afm"), ABOVE_EXPERIMENTS)] \
        == ["springnet.experiments.sweep springnet.api"]
    g = graph(planted("springnet.results", "from .cli import main"))     # the terminal summary, once in cli
    loops = cycles(g)
    assert len(loops) == 1 and {"springnet.results", "springnet.cli", "springnet.api"} <= set(loops[0][0])
    assert any(e.startswith("springnet.results:") and e.endswith("-> springnet.cli") for e in loops[0][1])
