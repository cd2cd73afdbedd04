"""Network schematics (springnet/diagram.py, ``springnet show FILE --diagram out.png``), checked from the
drawing's geometry as matplotlib renders it, never from stored images: every element drawn exactly
once, its wires ending on the bars of its two nodes, every text inside the canvas, no two glyphs (nor
a glyph and a text, nor two texts) overlapping, no wire through a glyph, a wire that crosses a node bar
only under a hop, the probe, the tip and the ground marked. On every preset and on random networks
(the generator of tests/property/test_random_networks.py)."""
import importlib.util
import itertools
import math
import os
import time
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import springnet
from springnet import diagram
from springnet.cli import main
from springnet.errors import SpringnetError
from springnet.io.model import MAX_ELEMENTS, preset_names
from springnet.io.units import PREFIXED, human, parameter_text

ROOT = Path(__file__).resolve().parents[2]
TOL = 0.5          # pixels


def _random_networks_module():
    spec = importlib.util.spec_from_file_location("_diagram_random_networks",
                                                  ROOT / "tests" / "property" / "test_random_networks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


RN = _random_networks_module()
FAST = settings(max_examples=20, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# ------------------------------------------------------------------------------------ the geometry check
def _overlap(a, b, tol=TOL):
    """Bboxes a and b share more than a sliver of ``tol`` pixels."""
    return min(a.x1, b.x1) - max(a.x0, b.x0) > tol and min(a.y1, b.y1) - max(a.y0, b.y0) > tol


def _pixels(ax, xs, ys):
    import numpy as np
    pts = ax.transData.transform(np.column_stack([xs, ys]))
    return pts[:, 0], pts[:, 1]


def check_drawing(d, model):
    """Every property the schematic promises, from the artists as drawn (display pixels)."""
    fig = d.figure
    fig.draw_without_rendering()
    r = fig.canvas.get_renderer()
    ax = fig.axes[0]
    canvas = fig.bbox
    gids = Counter(a.get_gid() for a in [*ax.patches, *ax.lines, *ax.texts] if a.get_gid())
    spec = model.spec
    if spec.is_static:
        keys = {1: "dmt", 2: "eta" if spec.tip_force == "dmt_garcia" else "gamma0"}
        node_of = {1: ("surface", "ground"), 2: ("surface", "ground")}
        probe = "surface"
    else:
        keys = {el.index: el.label for el in model.network.elements}
        node_of = {el.index: (el.a, el.b) for el in model.network.elements}
        probe = model.network.probe

    # every element drawn exactly once: one glyph, one wire, one label each, nothing else
    glyph_gids = {g for g in gids if g.startswith("element-") and g.endswith("-glyph")}
    assert glyph_gids == {f"element-{i}-glyph" for i in keys}
    for i in keys:
        for part in ("glyph", "wire", "label"):
            assert gids[f"element-{i}-{part}"] == 1, (i, part)
    assert set(d.elements) == set(keys.values())
    glyph = {i: d.elements[k].glyph.get_window_extent(r) for i, k in keys.items()}
    assert all(b.width > 1 and b.height > 1 for b in glyph.values())

    # no two glyphs overlap
    for (i, a), (j, b) in itertools.combinations(glyph.items(), 2):
        assert not _overlap(a, b), f"glyphs of elements {i} and {j} overlap: {a} {b}"

    # every text inside the canvas, none on a glyph (but a custom box's own) or on another text
    texts = {t.get_gid(): t.get_window_extent(r) for t in ax.texts}
    assert len(texts) == len(ax.texts)
    for gid, bb in texts.items():
        assert bb.x0 >= canvas.x0 - TOL and bb.x1 <= canvas.x1 + TOL and bb.y0 >= canvas.y0 - TOL \
            and bb.y1 <= canvas.y1 + TOL, f"{gid} {bb} outside the canvas {canvas}"
        for i, g in glyph.items():
            if gid != f"element-{i}-box":
                assert not _overlap(bb, g), f"text {gid} on the glyph of element {i}"
    for (g1, a), (g2, b) in itertools.combinations(texts.items(), 2):
        assert not _overlap(a, b), f"texts {g1} and {g2} overlap"
    for i, k in keys.items():                       # a custom box holds its text
        inner = d.elements[k].inner
        if inner is not None:
            ib, gb = inner.get_window_extent(r), glyph[i]
            assert gb.x0 <= ib.x0 and ib.x1 <= gb.x1 and gb.y0 <= ib.y0 and ib.y1 <= gb.y1

    # wires: vertical, from the glyph to the bars of the element's two nodes; never through a glyph
    bars = {}
    for node, (bar, _) in d.nodes.items():
        xs, ys = _pixels(ax, bar.get_xdata(), bar.get_ydata())
        bars[node] = (min(xs), max(xs), ys[0], list(zip(xs, ys)))
    for i, (a, b) in node_of.items():
        wire = d.elements[keys[i]].wire
        xs, ys = _pixels(ax, wire.get_xdata(), wire.get_ydata())
        xs = [x for x in xs if math.isfinite(x)]
        ys = [y for y in ys if math.isfinite(y)]
        assert max(xs) - min(xs) < TOL
        x = xs[0]
        assert abs(x - (glyph[i].x0 + glyph[i].x1) / 2) < 1.0
        y_ends = sorted({round(min(ys), 3), round(max(ys), 3)})
        bar_ys = sorted(round(bars[n][2], 3) for n in (a, b))
        assert y_ends == bar_ys, (i, y_ends, bar_ys)
        for n in (a, b):
            assert bars[n][0] - TOL <= x <= bars[n][1] + TOL, f"element {i} misses the bar of {n}"
        assert min(ys) <= glyph[i].y0 + TOL and glyph[i].y1 <= max(ys) + TOL
        for j, g in glyph.items():
            if j != i:
                assert not (g.x0 - TOL < x < g.x1 + TOL and min(ys) < g.y1 and max(ys) > g.y0), \
                    f"the wire of element {i} passes through the glyph of element {j}"
        # a wire that crosses the bar of a node it does not end on passes under a hop
        for node, (x0, x1, yb, path) in bars.items():
            if node in (a, b) or node == "ground":
                continue
            if x0 + TOL < x < x1 - TOL and min(ys) + TOL < yb < max(ys) - TOL:
                assert any(abs(px - x) < 1.0 and py > yb + 2.0 for px, py in path), \
                    f"element {i} crosses the bar of {node} without a hop"
    # bars of one height never touch
    for (n1, b1), (n2, b2) in itertools.combinations(bars.items(), 2):
        if abs(b1[2] - b2[2]) < TOL:
            assert b1[1] < b2[0] - TOL or b2[1] < b1[0] - TOL, f"bars of {n1} and {n2} touch"

    # probe at the top (bold, marked), the tip above it, hatched ground at the bottom
    assert gids["probe"] == 1 and gids["tip"] == 1 and gids["ground"] == 1
    assert d.nodes[probe][0].get_gid() == "probe" and "probe" in d.nodes[probe][1].get_text()
    px0, px1, py, _ = bars[probe]
    assert all(py > b.y1 for b in glyph.values()) and all(py > bars[n][2] for n in bars if n != probe)
    tx, ty = _pixels(ax, *d.tip.get_path().vertices.T)
    apex = min(range(len(ty)), key=lambda k: ty[k])
    assert ty[apex] > py + 2 and px0 <= tx[apex] <= px1, "the tip is not over the probe"
    ground = d.ground
    assert ground.get_hatch() and ground.get_window_extent(r).y1 <= min(b.y0 for b in glyph.values())
    assert all(bars["ground"][2] < bars[n][2] for n in bars if n != "ground")
    return glyph


def check_labels(d, model):
    """Each element's label carries its values with their units (springnet.io.units.human)."""
    for el in model.network.elements:
        text = d.elements[el.label].label.get_text()
        for pname, value in el.values.items():
            unit = el.unit(pname)           # (a springpot's c_alpha: N*s^alpha/m at its alpha, no SI prefix)
            if unit:
                shown = (human(value, unit) if unit in PREFIXED else parameter_text(value, unit)).replace("*", "·")
                assert shown in text, (el.label, shown, text)


# ------------------------------------------------------------------------------------------ presets
@pytest.mark.parametrize("name", preset_names())
def test_every_preset(name):
    model = springnet.load(name)
    d = diagram.draw(model)
    check_drawing(d, model)
    if not model.spec.is_static:
        check_labels(d, model)
        assert d.plan.crossings == []            # the presets are drawn without a crossing


def test_the_check_fails_on_a_broken_drawing():
    """check_drawing is not vacuous: a glyph moved onto another, a label pushed off the canvas, a wire
    that misses its node, and an element drawn twice are each caught."""
    import numpy as np
    from matplotlib.path import Path as MPath
    model = springnet.load("wiechert")

    def broken(how):
        d = diagram.draw(model)
        a, b = d.elements["k1"], d.elements["k2"]
        if how == "overlap":
            shift = np.mean(a.glyph.get_path().vertices, axis=0) - np.mean(b.glyph.get_path().vertices, axis=0)
            path = b.glyph.get_path()
            b.glyph.set_path(MPath(path.vertices + shift * 0.9, path.codes))
        elif how == "outside":
            x, y = a.label.get_position()
            a.label.set_position((x + 50.0, y))
        elif how == "detached":
            a.wire.set_ydata(np.asarray(a.wire.get_ydata()) - 0.2)
        elif how == "twice":
            from matplotlib.patches import PathPatch
            d.figure.axes[0].add_patch(PathPatch(a.glyph.get_path(), gid=a.glyph.get_gid()))
        return d

    check_drawing(broken(None), model)
    for how in ("overlap", "outside", "detached", "twice"):
        with pytest.raises(AssertionError):
            check_drawing(broken(how), model)


def test_series_vertical_parallel_side_by_side():
    """Burgers: k1 - c1 - (k2 || c2) in series: one column down to n2, then k2 and c2 side by side."""
    m = springnet.load("burgers")
    g = diagram.draw(m).glyph_boxes()
    cx = {k: (b.x0 + b.x1) / 2 for k, b in g.items()}
    cy = {k: (b.y0 + b.y1) / 2 for k, b in g.items()}
    assert abs(cx["k1"] - cx["c1"]) < 1 and cy["k1"] > cy["c1"] > cy["k2"]
    assert abs(cy["k2"] - cy["c2"]) < 1 and cx["c2"] - cx["k2"] > g["k2"].width


def test_static_law_is_the_tip_over_a_surface_with_the_law_elements():
    for law, damping in (("dmt_garcia", "hertz_dashpot"), ("dmt_gotsmann", "damper")):
        m = springnet.load(law)
        d = diagram.draw(m)
        assert [a.kind for a in d.elements.values()] == ["dmt", damping]
        text = "\n".join(a.label.get_text() for a in d.elements.values())
        assert "3 GPa" in text and "150 GPa" in text and "10 nm" in text
        assert ("400 Pa·s" if law == "dmt_garcia" else "3e-07 kg/s") in text


# ---------------------------------------------------------------------------------- random networks
@FAST
@given(RN.networks())
def test_random_networks(elements):
    model = springnet.from_dict(RN._to_dict(elements))
    d = diagram.draw(model)
    check_drawing(d, model)
    check_labels(d, model)


@st.composite
def typed_networks(draw):
    """The random networks with every element type: dmt, hertz_dashpot and custom laws among them."""
    elements = draw(RN.networks())
    out = []
    for t, a, b, v in elements:
        kind = draw(st.sampled_from(["spring", "dashpot", "dmt", "hertz_dashpot", "custom"]))
        el = {"type": kind, "between": [a, b]}
        if kind == "spring":
            el["k"] = float(v) if t == "spring" else 5.0
        elif kind == "dashpot":
            el["c"] = float(v) if t == "dashpot" else 1e-5
        elif kind == "dmt":
            el.update(E_sample="3 GPa", E_tip="150 GPa", nu_sample=0.3, nu_tip=0.3, R="10 nm")
        elif kind == "hertz_dashpot":
            el.update(eta="400 Pa*s", R="10 nm")
        else:
            el["force"] = draw(st.sampled_from(["k*e + k3*e**3", "k*e + c*v*exp(-e/l)", "c*v", "k*tanh(e/l)*l"]))
        out.append(el)
    if draw(st.booleans()):
        out[0]["name"] = "a long element name that the label shortens"
    params = {"k": "5 N/m", "k3": "1e20 N/m**3", "c": "1e-5 N*s/m", "l": "2 nm"}
    return {"name": "typed", "parameters": params, "elements": out}


@settings(max_examples=12, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(typed_networks())
def test_random_networks_of_every_element_type(data):
    model = springnet.from_dict(data)
    d = diagram.draw(model)
    check_drawing(d, model)
    kinds = {a.kind for a in d.elements.values()}
    assert kinds <= set(diagram.GLYPH)
    for el in model.network.elements:
        if el.type == "custom":
            art = d.elements[el.label]
            assert art.inner.get_text() in ("f(e)", "f(e, v)") and "f = " in art.label.get_text()


def test_non_planar_network_is_legible():
    """K5 on surface, ground and three inner nodes cannot be drawn without a crossing: every crossing
    is a hop, and nothing else breaks."""
    nodes = ["surface", "ground", "a", "b", "c"]
    els = [{"type": "spring", "between": [u, w], "k": 1.0 + i} for i, (u, w) in
           enumerate(itertools.combinations(nodes, 2))]
    model = springnet.from_dict({"name": "k5", "elements": els})
    d = diagram.draw(model)
    assert d.plan.crossings
    check_drawing(d, model)


def test_odd_topologies():
    """A loop hanging from the probe, one hanging from ground, parallel duplicates, a dashpot-only node,
    and a node name with $ and spaces (no mathtext)."""
    data = {"name": "odd", "elements": [
        {"type": "spring", "between": ["surface", "ground"], "k": 1},
        {"type": "spring", "between": ["surface", "loop"], "k": 2},
        {"type": "dashpot", "between": ["loop", "surface"], "c": 1e-5},
        {"type": "spring", "between": ["ground", "low"], "k": 3},
        {"type": "dashpot", "between": ["low", "ground"], "c": 2e-5},
        {"type": "spring", "between": ["surface", "$x$ node"], "k": 4},
        {"type": "dashpot", "between": ["$x$ node", "m"], "c": 3e-5},
        {"type": "dashpot", "between": ["m", "ground"], "c": 4e-5},
        {"type": "spring", "between": ["m", "ground"], "k": 5}]}
    model = springnet.from_dict(data)
    d = diagram.draw(model)
    check_drawing(d, model)
    assert d.nodes["$x$ node"][1].get_text() == "$x$ node"


def test_an_element_type_without_a_glyph_is_a_labelled_box(monkeypatch):
    """A newly registered element type is drawn as a box named after its type, with its values."""
    from springnet.network import elements

    class Preloaded(elements.ElementType):
        name = "preloaded_spring"
        params = {"k": "N/m", "f0": "N"}
        param_docs = {"k": "stiffness", "f0": "force at rest"}
        primary = "k"

        def law(self, e, v, p):
            return p["k"] * e + p["f0"]
    monkeypatch.setitem(elements.REGISTRY, "preloaded_spring", Preloaded)
    model = springnet.from_dict({"name": "pre", "elements": [
        {"type": "preloaded_spring", "between": ["surface", "ground"], "k": "2 N/m", "f0": "3 nN"},
        {"type": "dashpot", "between": ["surface", "ground"], "c": 1e-5}]})
    d = diagram.draw(model)
    check_drawing(d, model)
    art = next(a for a in d.elements.values() if a.index == 1)
    assert art.kind == "custom" and art.inner.get_text() == "preloaded_spring"
    assert "2 N/m" in art.label.get_text() and "3 nN" in art.label.get_text()


def test_a_probe_at_ground_is_refused():
    """The loader refuses it (the fixed node cannot be probed), before any drawing."""
    with pytest.raises(SpringnetError, match="'ground' is the fixed node"):
        springnet.from_dict({"name": "fixed", "probe": "ground", "elements": [
            {"type": "spring", "between": ["ground", "a"], "k": 1},
            {"type": "dashpot", "between": ["a", "ground"], "c": 1}]})


def test_a_network_at_the_loader_limit_lays_out_in_bounded_time():
    """MAX_ELEMENTS elements, dense and random (hundreds of unavoidable crossings): the layout is a few
    linear passes; drawing stays within Agg's limits."""
    import random
    rng = random.Random(7)
    nodes = ["surface"] + [f"n{i}" for i in range(1, 40)]
    attached, items = ["ground"], []
    for n in nodes:
        items.append((n, rng.choice(attached)))
        attached.append(n)
    while len(items) < MAX_ELEMENTS:
        items.append(tuple(rng.sample(nodes + ["ground"], 2)))
    items = [diagram.Item(i + 1, f"k{i + 1}", "spring", a, b, f"k{i + 1} = 1 N/m") for i, (a, b) in enumerate(items)]
    t = time.perf_counter()
    plan = diagram.plan(items, "surface")
    assert time.perf_counter() - t < 10
    assert sorted(plan.column) == list(range(1, MAX_ELEMENTS + 1))
    d = diagram.draw_items(items, "surface", "big")
    w, h = d.figure.get_size_inches()
    assert max(w, h) * d.figure.dpi <= diagram.MAX_SIDE and w * h * d.figure.dpi ** 2 <= diagram.MAX_PIXELS * 1.01


# --------------------------------------------------------------------------------- files, CLI and API
def test_api_returns_the_figure_and_writes_the_file(tmp_path):
    from matplotlib.figure import Figure
    m = springnet.load("sls")
    fig = m.diagram()
    assert isinstance(fig, Figure)
    out = tmp_path / "sls.svg"
    assert isinstance(m.diagram(out), Figure)
    text = out.read_text()
    assert text.startswith("<?xml") and 'id="element-3-glyph"' in text and 'id="probe"' in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sls.svg"]


def test_cli_writes_png_and_svg(tmp_path, capsys):
    for name in ("nafion.png", "nafion.SVG"):
        out = tmp_path / name
        assert main(["show", "nafion", "--diagram", str(out)]) == 0
        lines = capsys.readouterr().out.strip().splitlines()
        assert lines[0].startswith("model: nafion") and lines[-1] == f"wrote {out}"
    assert (tmp_path / "nafion.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "<svg" in (tmp_path / "nafion.SVG").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["nafion.SVG", "nafion.png"]


@pytest.mark.parametrize("target, message", [
    ("out.pdf", "must end in .png or .svg"), ("out", "must end in .png or .svg"),
    ("missing/out.png", "cannot write"), ("adir.png", "cannot write")])
def test_cli_refuses_a_bad_diagram_path(tmp_path, capsys, target, message):
    (tmp_path / "adir.png").mkdir()
    path = tmp_path / target
    assert main(["show", "sls", "--diagram", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and message in err[0], err
    assert "Traceback" not in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir.png"]     # no temporary file left


def test_save_is_atomic_on_a_write_error(tmp_path, monkeypatch):
    fig = springnet.load("maxwell").diagram()
    out = tmp_path / "m.png"
    out.write_bytes(b"old")

    def boom(*a, **k):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(SpringnetError, match="no space left"):
        diagram.save(fig, out)
    assert out.read_bytes() == b"old" and sorted(p.name for p in tmp_path.iterdir()) == ["m.png"]


def test_importing_springnet_does_not_load_matplotlib():
    import subprocess
    import sys
    code = "import sys, springnet, springnet.diagram; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "False", out.stderr


# --------------------------------------------------------------------------------------------- docs
def test_every_preset_schematic_is_in_the_docs():
    """docs/presets.md shows each preset's drawing (a small PNG) with its parameters as the file has them."""
    from springnet.io.model import load_spec
    gallery = (ROOT / "docs" / "presets.md").read_text(encoding="utf-8")
    sections = {part.split("\n", 1)[0].strip(): part for part in gallery.split("\n## ")[1:]}
    assert sorted(sections) == preset_names()
    for name in preset_names():
        png = ROOT / "docs" / "figures" / "schematics" / f"{name}.png"
        assert png.is_file() and png.stat().st_size <= 60_000, name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        body = sections[name]
        assert f"(figures/schematics/{name}.png)" in body and f"springnet show {name} --diagram" in body
        for key, value in load_spec(name).parameters.items():
            assert f"| `{key}` | {value} |" in body, (name, key)
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "--diagram" in readme and "docs/figures/schematics/" in readme
