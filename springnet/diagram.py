"""Network schematics: any model drawn as the paper draws its models (its Figs. 1a, 2a, 3a/c/e, 5a).

Zigzag springs, dashpot pistons, the DMT element as a bed of springs, nonlinear dashpots with an
arrow, a springpot as a diamond marked α, a custom element as a labelled box; hatched ground at the bottom, the probe node at the top with
the tip above it; every element labelled with its values and units. A static sample law
(``tip_force:``) is drawn as the tip over a surface held by the law's elements.

Layout (from the graph alone, in bounded time): every node is a horizontal bar, every element a
vertical segment between the bars of its two nodes, its glyph between two consecutive levels.

* Levels: the nodes are ordered by their potential in the network of unit conductances with ground at
  0 and the probe at 1 (so a series chain descends step by step and the junctions of parallel arms
  share a level), ties broken by hop distance; each node's level is the longest chain below it.
* Columns: a depth-first walk down from the probe gives each element under a node its own column,
  side by side (parallel branches), and the first element under a new node the column of the element
  above it (series chains vertical). A few orders of the walk are tried; the one with the fewest wires
  crossing a node bar wins, and if nodes of one level would overlap, every node gets its own level.
* A wire that still crosses a node bar (a bridging element of a non-planar or awkward network) passes
  under a hop drawn in the bar, never through a glyph or a label.

matplotlib (and numpy) are imported inside the functions: ``import springnet`` does not load them.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from .errors import SpringnetError

GROUND = "ground"
SUFFIXES = (".png", ".svg")
PNG_DPI = 150
FIT_FONTS = (1.0, 1.2, 1.4, 1.6)    # font multipliers tried when a schematic is fitted into a panel
MAX_PIXELS = 3.0e7          # a huge network is drawn at a lower resolution, never past Agg's limits
MAX_SIDE = 30000            # pixels on one side

# sizes in inches (the axes map one data unit to one inch)
GLYPH = {"spring": (0.26, 0.56), "dashpot": (0.30, 0.56), "hertz_dashpot": (0.40, 0.56),
         "damper": (0.40, 0.56), "dmt": (0.50, 0.56), "springpot": (0.34, 0.56), "custom": (None, 0.56)}
BOX_H = 0.34                # the custom box (the rest of its glyph height is leads)
LABEL_GAP = 0.08            # glyph to its label
COLUMN_PAD = 0.14           # between a column's label and the next column's glyph
NODE_PAD = 0.06             # a node's name beside the wire it starts at
OVERHANG = 0.14             # a node bar beyond its outermost wire
HOP = 0.065                 # radius of a hop where a wire passes under a node bar
MARGIN = 0.24               # level line to the nearest glyph (room for node names and hops)
EDGE = 0.12                 # canvas border
FLOOR_HATCH = 0.13
TIP_GAP = 0.25              # probe bar to the apex of the tip
TIP_W, TIP_H, BEAM = 0.24, 0.30, 0.85
FONT, NODE_FONT, TITLE_FONT, BOX_FONT = 8.0, 7.5, 9.0, 7.5
PROBE_COLOR = "#1f5fbf"
MAX_LABEL = 44              # characters of one label line
MAX_NAME = 18               # characters of a node name


@dataclass
class Item:
    """One element to draw: its 1-based index, key (the element's label), glyph kind and nodes."""
    index: int
    key: str
    kind: str
    a: str
    b: str
    text: str
    box: str = ""


@dataclass
class Plan:
    """The layout: a level per node, a column per element (by index), the crossings left."""
    order: list
    level: dict
    column: dict
    lower: dict               # element index -> its lower node
    upper: dict
    crossings: list           # (node, element index): the element's wire passes under the node's bar
    compact: bool = True


@dataclass
class ElementArtists:
    index: int
    kind: str
    glyph: object             # one PathPatch: the spring, dashpot, bed of springs or box
    wire: object              # one Line2D: the leads from the glyph to the two node bars
    label: object             # the Text beside the glyph (values and units)
    inner: object = None      # the Text inside a custom box


@dataclass
class Diagram:
    """A drawn schematic: the matplotlib ``figure`` and the artists of every part, for inspection
    (``glyph_boxes``, ``text_boxes``) and tests. ``elements`` is keyed by element label."""
    figure: object
    model: str
    probe: str
    elements: dict = field(default_factory=dict)
    nodes: dict = field(default_factory=dict)      # node -> (bar Line2D, name Text); ground: the floor line
    tip: object = None                             # one PathPatch: the tip and its cantilever beam
    tip_label: object = None
    ground: object = None                          # the hatched patch under the floor
    title: object = None
    plan: Plan | None = None
    ax: object = None
    size: tuple = (0.0, 0.0)                       # inches at its own scale (width, height)
    base: list = field(default_factory=list)       # (artist, font size or line width) at that scale
    fonts: float = 1.0                             # the font sizes' multiplier it was laid out for
    redraw: object = None                          # fonts -> the Diagram drawn again into the same axes

    def fit(self) -> float:
        """Scale a schematic drawn into a panel (``draw(model, ax)``) to the panel's size as it is now.
        The drawing is laid out again for larger fonts (FIT_FONTS) where that makes its text larger once
        scaled into the panel (a tall network is limited by its height, not by its labels' widths); fonts
        and line widths are then scaled by the ratio of the panel to the drawing's size, at most 1.
        Returns the font size of the element labels as drawn (points)."""
        fig, ax = self.figure, self.ax
        pos = ax.get_position(original=True)
        w, h = fig.get_size_inches()
        aw, ah = pos.width * w, pos.height * h

        def scale(d):
            return min(aw / d.size[0], ah / d.size[1])

        best = None
        for m in FIT_FONTS:
            d = self if m == self.fonts else self._again(m)
            s = scale(d)
            shown = min(m * s, 1.0)
            if best is None or shown > best[0] + 1e-9:
                best = (shown, m)
        if best[1] != self.fonts:
            self._again(best[1])
        s = min(scale(self), 1.0 / self.fonts)
        for artist, value in self.base:
            if hasattr(artist, "set_fontsize"):
                artist.set_fontsize(value * s)
            else:
                artist.set_linewidth(value * s)
        return FONT * self.fonts * s

    def _again(self, fonts):
        """Lay the drawing out again in its axes with fonts ``fonts`` times their size (this object updated)."""
        for artist, _ in self.base:
            artist.remove()
        new = self.redraw(fonts)
        self.__dict__.update({k: v for k, v in new.__dict__.items()})
        return self

    def renderer(self):
        return self.figure.canvas.get_renderer()

    def glyph_boxes(self) -> dict:
        """Element label -> the display-space Bbox (pixels) of its glyph as drawn."""
        r = self.renderer()
        return {key: art.glyph.get_window_extent(r) for key, art in self.elements.items()}

    def text_boxes(self) -> dict:
        """Every text drawn -> its display-space Bbox: ('element', label), ('inner', label),
        ('node', name), ('title', name)."""
        r = self.renderer()
        out = {}
        for key, art in self.elements.items():
            out[("element", key)] = art.label.get_window_extent(r)
            if art.inner is not None:
                out[("inner", key)] = art.inner.get_window_extent(r)
        for name, (_, text) in self.nodes.items():
            if text is not None:
                out[("node", name)] = text.get_window_extent(r)
        if self.title is not None:
            out[("title", self.model)] = self.title.get_window_extent(r)
        return out


# ---------------------------------------------------------------------------------------------- items
def items_of(model) -> tuple[list, str, str]:
    """(items, probe, title) of a Model (its network, or its static law as two elements)."""
    spec = model.spec
    if spec.is_static:
        law = "" if spec.name == spec.tip_force else f" {spec.tip_force}"
        return _static_items(spec), "surface", f"{spec.name}: static sample law{law}"
    net = model.network
    if net.probe == GROUND:
        raise SpringnetError(f"cannot draw model '{_short(spec.name)}': its probe is ground, the fixed node "
                             "(set probe: to the node the tip touches)", file=spec.file)
    units = {}
    if any(el.type == "custom" for el in net.elements):
        from .network.dimensions import parameter_units
        units = parameter_units(net, spec)
    names = {es.index: es.name for es in spec.elements}
    items = []
    for el in net.elements:
        kind = el.type if el.type in GLYPH else "custom"
        lines = [_plain(names[el.index], MAX_LABEL)] if names.get(el.index) else []
        box = ""
        if el.type == "custom":
            box = "f(e, v)" if el.is_rate else "f(e)"
            lines.append(_short(f"f = {el.kind.spec.get('force', '')}"))
        elif kind == "custom":                 # an element type without a glyph of its own: a box
            box = _short(el.type, MAX_NAME)
        elif kind == "springpot":              # a diamond with its order inside
            box = "\u03b1"
        lines += _value_lines(spec, el, units)
        items.append(Item(el.index, el.label, kind, el.a, el.b, "\n".join(lines), box))
    return items, net.probe, spec.name


def _value_lines(spec, el, units) -> list:
    from .network.graph import own_symbol
    parts = []
    for pname, value in el.values.items():
        ref = el.refs.get(pname)
        unit = el.unit(pname)
        if unit is None:
            unit = units.get(ref) if ref else None
        symbol = ref or own_symbol(pname, el.index, spec.parameters)
        parts.append(f"{_plain(symbol)} = {_value(value, unit)}")
    if el.type == "dmt":
        byname = dict(zip(el.values, parts))
        return [f"DMT (Hertz), {byname['R']}", f"{byname['E_sample']}, {byname['nu_sample']}",
                f"{byname['E_tip']}, {byname['nu_tip']}"]
    return _wrap(parts)


def _static_items(spec) -> list:
    from .network.static import LAWS, UNITS
    values = LAWS[spec.tip_force].values(spec.parameters)

    def text(name):
        return f"{name} = {_value(values[name], UNITS[name])}"
    dmt = Item(1, "dmt", "dmt", "surface", GROUND,
               "\n".join([f"DMT (Hertz), {text('R')}", f"{text('E_sample')}, {text('nu_sample')}",
                          f"{text('E_tip')}, {text('nu_tip')}"]))
    if spec.tip_force == "dmt_garcia":
        damping = Item(2, "eta", "hertz_dashpot", "surface", GROUND,
                       "\n".join([text("eta"), "F = −eta·√(R·δ)·dz_tip/dt while δ > 0 (García)"]))
    else:
        damping = Item(2, "gamma0", "damper", "surface", GROUND,
                       "\n".join([f"{text('gamma0')}, {text('z0')}", "F = −gamma0·exp(−(g + a0)/z0)·dz_tip/dt",
                                  "(Gotsmann; in contact and out of it)"]))
    return [dmt, damping]


SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _value(value, unit) -> str:
    """``7.5 N/m``, ``50 µN·s/m``, ``0.3`` (io.units.parameter_text, its units written with · and superscripts)."""
    from .io.units import parameter_text
    return _pretty_unit(parameter_text(value, unit))


def _pretty_unit(text: str) -> str:
    # (a fractional power, a springpot's s^0.3, stays written as a power: no superscript decimal point)
    text = re.sub(r"(?:\*\*|\^)(-?\d+)(?![\d.])", lambda m: m.group(1).translate(SUPERSCRIPT), text)
    return text.replace("*", "·")


def _wrap(parts, width=MAX_LABEL, lines=4) -> list:
    out = []
    for part in parts:
        part = _short(part)
        if out and len(out[-1]) + 2 + len(part) <= width:
            out[-1] += ", " + part
        else:
            out.append(part)
    if len(out) > lines:
        out = out[:lines - 1] + ["…"]
    return out


def _short(text, n=MAX_LABEL) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= n else text[:n - 1] + "…"


def _plain(name, n=MAX_NAME) -> str:
    return _short(name, n)


# --------------------------------------------------------------------------------------------- layout
def plan(items, probe) -> Plan:
    """Levels and columns for ``items`` (see the module docstring). Work: a dense solve over the nodes
    and a few linear passes over the elements (a network at the loader's limit lays out in well under
    a second)."""
    nodes = _nodes(items, probe)
    key = _node_keys(items, nodes, probe)
    order = sorted(nodes, key=key.get)
    rank = {v: i for i, v in enumerate(order)}
    upper = {it.index: (it.a if rank[it.a] > rank[it.b] else it.b) for it in items}
    lower = {it.index: (it.b if upper[it.index] == it.a else it.a) for it in items}
    compact = _levels(order, items, upper, lower, probe)
    unique = {v: i for i, v in enumerate(order)}
    best = None
    for strategy in range(len(STRATEGIES)):
        column = _columns(order, items, upper, lower, probe, strategy, rank)
        overlaps, crossings = _conflicts(items, nodes, compact, column, upper, lower)
        if overlaps == 0:
            cand = (len(crossings), 0, strategy, compact, column, crossings)
        else:
            _, crossings = _conflicts(items, nodes, unique, column, upper, lower)
            cand = (len(crossings), 1, strategy, unique, column, crossings)
        if best is None or cand[:3] < best[:3]:
            best = cand
    _, fallback, _, level, column, crossings = best
    return Plan(order, level, column, lower, upper, crossings, compact=not fallback)


def _nodes(items, probe) -> list:
    seen = [probe, GROUND]
    for it in items:
        for n in (it.a, it.b):
            if n not in seen:
                seen.append(n)
    return seen


def _node_keys(items, nodes, probe) -> dict:
    """A total order of the nodes, ground first and the probe last: the potential of each node in the
    network of unit conductances (ground 0, probe 1), then its hop distance from the nearer end."""
    import numpy as np
    inner = [v for v in nodes if v not in (GROUND, probe)]
    idx = {v: i for i, v in enumerate(inner)}
    phi = {GROUND: 0.0, probe: 1.0}
    if inner:
        L = np.zeros((len(inner), len(inner)))
        rhs = np.zeros(len(inner))
        for it in items:
            for u, w in ((it.a, it.b), (it.b, it.a)):
                if u in idx:
                    L[idx[u], idx[u]] += 1.0
                    if w in idx:
                        L[idx[u], idx[w]] -= 1.0
                    elif w == probe:
                        rhs[idx[u]] += 1.0
        try:
            x = np.linalg.solve(L, rhs)
        except np.linalg.LinAlgError:       # a part joined to neither end (a validated network has none)
            x = np.linalg.lstsq(L, rhs, rcond=None)[0]
        phi.update({v: float(x[idx[v]]) for v in inner})
    dg, dp = _hops(items, GROUND), _hops(items, probe)
    first = {v: i for i, v in enumerate(nodes)}
    key = {}
    for v in inner:
        p = round(min(max(phi[v], 0.0), 1.0), 9)
        second = -dp.get(v, 0) if p >= 0.5 else dg.get(v, 0)
        key[v] = (p, second, first[v])
    key[GROUND] = (-1.0, 0, 0)
    key[probe] = (2.0, 0, 0)
    return key


def _hops(items, start) -> dict:
    adj = {}
    for it in items:
        adj.setdefault(it.a, set()).add(it.b)
        adj.setdefault(it.b, set()).add(it.a)
    dist, frontier = {start: 0}, [start]
    while frontier:
        nxt = []
        for u in frontier:
            for w in adj.get(u, ()):
                if w not in dist:
                    dist[w] = dist[u] + 1
                    nxt.append(w)
        frontier = nxt
    return dist


def _levels(order, items, upper, lower, probe) -> dict:
    """Longest chain below each node; nodes with nothing below them (a loop hanging from a node) just
    under their lowest neighbour above; the probe alone at the top, ground alone at 0."""
    below = {v: set() for v in order}
    above = {v: set() for v in order}
    for it in items:
        below[upper[it.index]].add(lower[it.index])
        above[lower[it.index]].add(upper[it.index])
    level = {}
    for v in order:
        level[v] = 0 if v == GROUND else (1 + max(level[u] for u in below[v]) if below[v] else 1)
    level[probe] = max([level[probe]] + [level[v] + 1 for v in order if v != probe])
    for v in reversed(order):
        if v not in (GROUND, probe) and not below[v]:
            level[v] = min(level[u] for u in above[v]) - 1
    return level


# orders of the elements under a node, tried in turn: as in the file, ground ones first, ground ones
# last, reversed, and grouped by the node below (from the highest, or from ground up)
STRATEGIES = ("file", "ground first", "ground last", "reversed", "grouped down", "grouped up")


def _columns(order, items, upper, lower, probe, strategy, rank) -> dict:
    """Walk down from the probe: the elements under a node side by side, the first one under a new
    node in the column of the element above it. ``strategy`` (an index of STRATEGIES) orders the
    elements under each node."""
    down = {v: [] for v in order}
    for it in items:
        down[upper[it.index]].append(it)
    sort = [lambda it: it.index, lambda it: (lower[it.index] != GROUND, it.index),
            lambda it: (lower[it.index] == GROUND, it.index), lambda it: -it.index,
            lambda it: (-rank[lower[it.index]], it.index), lambda it: (rank[lower[it.index]], it.index)][strategy]
    for v in down:
        down[v].sort(key=sort)
    visited = {probe, GROUND}
    column = {}

    def walk(v, x0):          # depth <= number of nodes (at most the loader's element limit + 1)
        cur = x0
        for it in down[v]:
            w = lower[it.index]
            column[it.index] = cur
            if w not in visited:
                visited.add(w)
                cur += max(1, walk(w, cur))
            else:
                cur += 1
        return cur - x0

    nxt = max(1, walk(probe, 0))
    for v in reversed(order):            # parts no downward walk from the probe reaches
        if v not in visited:
            visited.add(v)
            nxt += max(1, walk(v, nxt))
    return column


def _spans(items, column):
    span = {}
    for it in items:
        for n in (it.a, it.b):
            if n != GROUND:
                lo, hi = span.get(n, (column[it.index], column[it.index]))
                span[n] = (min(lo, column[it.index]), max(hi, column[it.index]))
    return span


def _conflicts(items, nodes, level, column, upper, lower):
    """(overlaps, crossings): node bars of one level that touch, and (node, element) pairs where the
    element's wire passes a node bar it does not end on."""
    span = _spans(items, column)
    overlaps = 0
    by_level = {}
    for n, (lo, hi) in span.items():
        by_level.setdefault(level[n], []).append((lo, hi))
    for bars in by_level.values():
        bars.sort()
        overlaps += sum(1 for (_, h1), (l2, _) in zip(bars, bars[1:]) if l2 <= h1)
    crossings = []
    for it in items:
        c, ylo, yhi = column[it.index], level[lower[it.index]], level[upper[it.index]]
        for n, (lo, hi) in span.items():
            if n in (it.a, it.b) or not lo <= c <= hi:
                continue
            if ylo < level[n] < yhi:
                crossings.append((n, it.index))
            elif level[n] in (ylo, yhi):
                overlaps += 1
    return overlaps, crossings


# -------------------------------------------------------------------------------------------- drawing
def draw(model, ax=None, title=None) -> Diagram:
    """The schematic of a :class:`~springnet.Model` (a network or a static sample law): a figure of its
    own, sized to it; or, with ``ax``, drawn into that axes (a panel of a larger figure: call
    :meth:`Diagram.fit` once the panel has its final size). ``title``: instead of the model's name."""
    items, probe, name = items_of(model)
    return draw_items(items, probe, title or name, model.name, ax=ax)


def draw_items(items, probe, title, name="model", ax=None, fonts=1.0) -> Diagram:
    """The schematic of ``items`` (see :class:`Item`) whose probe node is ``probe`` (``ax``: see draw;
    ``fonts``: every font size multiplied by it, the layout made for them)."""
    from matplotlib.figure import Figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    p = plan(items, probe)
    if ax is None:
        fig = Figure(figsize=(2.0, 2.0), dpi=100)
        FigureCanvasAgg(fig)
    else:
        fig = ax.figure
    measure = _Measure(fig, fonts)
    fs = fonts
    glyph = {it.index: _glyph_size(it, measure) for it in items}
    label = {it.index: measure(it.text, FONT) for it in items}
    node_names = {v: (f"{_plain(v)} (probe)" if v == probe else _plain(v)) for v in p.order if v != GROUND}
    node_size = {v: measure(t, NODE_FONT) for v, t in node_names.items()}

    # columns: left half (glyph) and right part (glyph, gap, label; or a node's name) of each
    ncol = max(p.column.values()) + 1
    left, right = [0.15] * ncol, [0.3] * ncol
    for it in items:
        c, (gw, _) = p.column[it.index], glyph[it.index]
        left[c] = max(left[c], gw / 2 + 0.04)
        right[c] = max(right[c], gw / 2 + LABEL_GAP + label[it.index][0])
    span = _spans(items, p.column)
    for v, (lo, _) in span.items():
        right[lo] = max(right[lo], NODE_PAD + node_size[v][0])
    right = [r + COLUMN_PAD for r in right]
    xc, x = [], 0.0
    for c in range(ncol):
        xc.append(x + left[c])
        x += left[c] + right[c]
    width = x

    band = max([h for _, h in glyph.values()] + [h for _, h in label.values()])
    margin = max(MARGIN, max((h for _, h in node_size.values()), default=0.0) + 0.1)
    pitch = band + 2 * margin
    top_level = p.level[probe]

    def y(level):
        return level * pitch

    own = ax is None
    if own:
        ax = fig.add_axes((0, 0, 1, 1))
    before = set(ax.texts) | set(ax.lines) | set(ax.patches)
    ax.set_axis_off()
    d = Diagram(fig, name, probe, plan=p, ax=ax)
    boxes = []                                     # extents (x0, y0, x1, y1) of everything, inches

    # ground: a floor under every column, hatched below
    fx0, fx1 = -0.05, width - COLUMN_PAD + 0.05
    floor, = ax.plot([fx0, fx1], [0, 0], color="black", lw=2.0, solid_capstyle="butt", gid="ground-floor")
    hatch = _patch(ax, _rect(fx0, -FLOOR_HATCH, fx1, 0), gid="ground", lw=0.0, hatch="////",
                   edgecolor="0.35", facecolor="none")
    gname = ax.text(fx0, -FLOOR_HATCH - 0.04, "ground", fontsize=NODE_FONT * fs, ha="left", va="top",
                    style="italic", parse_math=False, gid="node-label-ground")
    gw_, gh_ = measure("ground", NODE_FONT)
    boxes += [(fx0, -FLOOR_HATCH - 0.04 - gh_, max(fx1, fx0 + gw_), 0)]
    d.ground = hatch
    d.nodes[GROUND] = (floor, gname)

    # elements: glyph in the gap under the upper node, wires to both bars
    hops = {}
    for n, idx in p.crossings:
        hops.setdefault(n, []).append(xc[p.column[idx]])
    for it in items:
        c = p.column[it.index]
        gw, gh = glyph[it.index]
        ylo, yhi = y(p.level[p.lower[it.index]]), y(p.level[p.upper[it.index]])
        gy = yhi - pitch / 2
        art = _draw_glyph(ax, it, xc[c], gy, gw, gh, measure)
        wire, = ax.plot([xc[c], xc[c], math.nan, xc[c], xc[c]], [ylo, gy - gh / 2, math.nan, gy + gh / 2, yhi],
                        color="black", lw=1.1, gid=f"element-{it.index}-wire")
        lw_, lh_ = label[it.index]
        lx = xc[c] + gw / 2 + LABEL_GAP
        text = ax.text(lx, gy, it.text, fontsize=FONT * fs, ha="left", va="center", parse_math=False,
                       linespacing=1.25, gid=f"element-{it.index}-label")
        boxes += [(xc[c] - gw / 2, gy - band / 2, lx + lw_, gy + band / 2)]
        art.wire, art.label = wire, text
        d.elements[it.key] = art

    # node bars (the probe's bold) with their names
    for v in p.order:
        if v == GROUND:
            continue
        lo, hi = span[v]
        yv = y(p.level[v])
        xs, ys = _bar_path(xc[lo] - OVERHANG, xc[hi] + OVERHANG, yv, sorted(hops.get(v, [])))
        is_probe = v == probe
        bar, = ax.plot(xs, ys, color=PROBE_COLOR if is_probe else "black", lw=3.0 if is_probe else 2.0,
                       solid_capstyle="butt", gid="probe" if is_probe else f"node-{p.order.index(v)}")
        tx = xc[lo] + NODE_PAD
        text = ax.text(tx, yv + 0.04, node_names[v], fontsize=NODE_FONT * fs, ha="left", va="bottom",
                       style="italic", color=PROBE_COLOR if is_probe else "0.25", parse_math=False,
                       gid="probe-label" if is_probe else f"node-{p.order.index(v)}-label")
        nw, nh = node_size[v]
        boxes += [(xc[lo] - OVERHANG, yv - 0.02, max(xc[hi] + OVERHANG, tx + nw), yv + 0.04 + nh)]
        d.nodes[v] = (bar, text)

    # the tip over the probe
    plo, phi_ = span[probe]
    tx = (xc[plo] + xc[phi_]) / 2
    ty = y(top_level) + max(TIP_GAP, margin)
    d.tip = _patch(ax, _tip_path(tx, ty), gid="tip", facecolor="0.8", edgecolor="black", lw=1.0)
    d.tip_label = ax.text(tx + TIP_W / 2 + 0.06, ty + 0.02, "tip", fontsize=NODE_FONT * fs, ha="left", va="bottom",
                          style="italic", parse_math=False, gid="tip-label")
    tw, th = measure("tip", NODE_FONT)
    boxes += [(tx - TIP_W / 2 - 0.05, ty, tx + BEAM, ty + TIP_H + 0.07),
              (tx, ty, tx + TIP_W / 2 + 0.06 + tw, ty + 0.02 + th)]
    top = ty + TIP_H + 0.07 + 0.08
    ttw, tth = measure(_short(title, 70), TITLE_FONT, weight="bold")
    d.title = ax.text(0.0, top, _short(title, 70), fontsize=TITLE_FONT * fs, weight="bold", ha="left", va="bottom",
                      parse_math=False, gid="title")
    boxes += [(0.0, top, ttw, top + tth)]

    x0 = min(b[0] for b in boxes) - EDGE
    x1 = max(b[2] for b in boxes) + EDGE
    y0 = min(b[1] for b in boxes) - EDGE
    y1 = max(b[3] for b in boxes) + EDGE
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    d.size = (x1 - x0, y1 - y0)
    if own:
        fig.set_size_inches(x1 - x0, y1 - y0)
        fig.set_dpi(_dpi(x1 - x0, y1 - y0, 100))
    else:
        ax.set_aspect("equal", adjustable="box", anchor="C")
        d.fonts = fonts
        d.redraw = lambda m: draw_items(items, probe, title, name, ax=ax, fonts=m)
        d.base = [(a, a.get_fontsize() if hasattr(a, "get_fontsize") else a.get_linewidth())
                  for a in ax.texts + ax.lines + ax.patches if a not in before]
    return d


class _Measure:
    """Width and height (inches) of a text as drawn, with a small safety pad."""

    def __init__(self, fig, scale=1.0):
        self.fig = fig
        self.scale = scale          # font sizes are multiplied by it
        self.renderer = fig.canvas.get_renderer()
        self.cache = {}

    def __call__(self, text, size, weight="normal"):
        k = (text, size, weight)
        if k not in self.cache:
            t = self.fig.text(0, 0, text, fontsize=size * self.scale, weight=weight, linespacing=1.25,
                              parse_math=False)
            bb = t.get_window_extent(self.renderer)
            t.remove()
            dpi = self.fig.dpi
            self.cache[k] = (bb.width / dpi * 1.03 + 0.03, bb.height / dpi * 1.03 + 0.03)
        return self.cache[k]


def _glyph_size(it, measure):
    w, h = GLYPH[it.kind]
    if it.kind == "custom":
        w = max(0.40, measure(it.box, BOX_FONT)[0] + 0.14)
    return w, h


def _dpi(w, h, wanted):
    return max(1.0, min(wanted, MAX_SIDE / max(w, h), math.sqrt(MAX_PIXELS / (w * h))))


def _patch(ax, verts_codes, gid, **kw):
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MPath
    verts, codes = verts_codes
    p = PathPatch(MPath(verts, codes), gid=gid, **kw)
    ax.add_patch(p)
    return p


class _Pen:
    """A compound path: move_to and line_to in inches."""

    def __init__(self):
        self.verts, self.codes = [], []

    def move(self, x, y):
        from matplotlib.path import Path as MPath
        self.verts.append((x, y))
        self.codes.append(MPath.MOVETO)
        return self

    def line(self, *points):
        from matplotlib.path import Path as MPath
        for x, y in points:
            self.verts.append((x, y))
            self.codes.append(MPath.LINETO)
        return self

    def close(self):
        from matplotlib.path import Path as MPath
        self.verts.append(self.verts[-1])
        self.codes.append(MPath.CLOSEPOLY)
        return self

    def done(self):
        return self.verts, self.codes


def _rect(x0, y0, x1, y1):
    return _Pen().move(x0, y0).line((x1, y0), (x1, y1), (x0, y1)).close().done()


def _tip_path(x, y):
    """The tip: a triangle, apex down at (x, y), under its cantilever beam."""
    pen = _Pen().move(x, y).line((x + TIP_W / 2, y + TIP_H), (x - TIP_W / 2, y + TIP_H)).close()
    pen.move(x - TIP_W / 2 - 0.05, y + TIP_H).line((x + BEAM, y + TIP_H), (x + BEAM, y + TIP_H + 0.07),
                                                    (x - TIP_W / 2 - 0.05, y + TIP_H + 0.07)).close()
    return pen.done()


def _bar_path(x0, x1, y, hops):
    """A node bar from x0 to x1 at height y, hopping over the wires at ``hops``."""
    xs, ys = [x0], [y]
    for h in hops:
        for k in range(9):
            a = math.pi * (1 - k / 8)
            xs.append(h + HOP * math.cos(a))
            ys.append(y + HOP * math.sin(a))
    xs.append(x1)
    ys.append(y)
    return xs, ys


def _draw_glyph(ax, it, x, y, w, h, measure) -> ElementArtists:
    top, bot = y + h / 2, y - h / 2
    pen = _Pen()
    inner = None
    face = "none"
    if it.kind == "spring":
        lead, m = 0.12 * h, 6
        zt, zb = top - lead, bot + lead
        d = (zt - zb) / m
        pen.move(x, top).line((x, zt))
        pen.line(*[(x + (w / 2 if k % 2 == 0 else -w / 2), zt - (k + 0.5) * d) for k in range(m)])
        pen.line((x, zb), (x, bot))
    elif it.kind in ("dashpot", "hertz_dashpot", "damper"):
        cw = w if it.kind == "dashpot" else 0.30
        c_top, c_bot, plate = y + 0.18 * h, y - 0.30 * h, y - 0.04 * h
        pen.move(x - cw / 2, c_top).line((x - cw / 2, c_bot), (x + cw / 2, c_bot), (x + cw / 2, c_top))
        pen.move(x, c_bot).line((x, bot))
        pen.move(x - 0.38 * cw, plate).line((x + 0.38 * cw, plate))
        pen.move(x, plate).line((x, top))
        if it.kind != "dashpot":           # a nonlinear dashpot: an arrow across it
            ax0, ay0, ax1, ay1 = x - w / 2, y - 0.36 * h, x + w / 2, y + 0.30 * h
            pen.move(ax0, ay0).line((ax1, ay1))
            ang = math.atan2(ay1 - ay0, ax1 - ax0)
            for s in (1, -1):
                pen.move(ax1, ay1).line((ax1 - 0.07 * math.cos(ang + s * 0.45), ay1 - 0.07 * math.sin(ang + s * 0.45)))
    elif it.kind == "dmt":                 # a bed of springs between two plates (the paper's Fig. 5a)
        pt, pb = top - 0.08 * h, bot + 0.08 * h
        pen.move(x, top).line((x, pt))
        pen.move(x - w / 2, pt).line((x + w / 2, pt))
        pen.move(x - w / 2, pb).line((x + w / 2, pb))
        pen.move(x, pb).line((x, bot))
        m, zw = 4, 0.07
        for j in range(4):
            sx = x - w / 2 + w * (j + 0.5) / 4
            d = (pt - pb) / (m + 1)
            pen.move(sx, pt).line(*[(sx + (zw / 2 if k % 2 == 0 else -zw / 2), pt - (k + 1) * d) for k in range(m)])
            pen.line((sx, pb))
    elif it.kind == "springpot":           # a diamond (between spring and dashpot) with alpha inside
        half = 0.21 * h
        face = "white"
        pen.move(x, top).line((x, y + half))
        pen.move(x, y - half).line((x, bot))
        pen.move(x, y + half).line((x + w / 2, y), (x, y - half), (x - w / 2, y)).close()
        inner = ax.text(x, y, it.box, fontsize=BOX_FONT * measure.scale, ha="center", va="center", parse_math=False,
                        gid=f"element-{it.index}-box")
    else:                                   # custom: a box with its law's signature inside
        face = "white"
        pen.move(x, top).line((x, y + BOX_H / 2))
        pen.move(x, y - BOX_H / 2).line((x, bot))
        pen.move(x - w / 2, y - BOX_H / 2).line((x + w / 2, y - BOX_H / 2), (x + w / 2, y + BOX_H / 2),
                                                 (x - w / 2, y + BOX_H / 2)).close()
        inner = ax.text(x, y, it.box, fontsize=BOX_FONT * measure.scale, ha="center", va="center", parse_math=False,
                        gid=f"element-{it.index}-box")
    patch = _patch(ax, pen.done(), gid=f"element-{it.index}-glyph", facecolor=face, edgecolor="black",
                   lw=1.3, capstyle="round", joinstyle="round")
    return ElementArtists(it.index, it.kind, patch, None, None, inner)


# ---------------------------------------------------------------------------------------------- files
def check_path(path) -> Path:
    """The output path of a diagram: a .png or .svg name (SpringnetError otherwise)."""
    p = Path(str(path))
    if p.suffix.lower() not in SUFFIXES:
        raise SpringnetError(f"cannot write the diagram to {p}: the file name must end in .png or .svg "
                             f"(the format is chosen by the suffix), not '{p.suffix or 'no suffix'}'")
    return p


def save(figure, path) -> Path:
    """Write ``figure`` to ``path`` (.png at 150 dpi, or .svg), under a temporary name, then renamed:
    the file is whole or absent."""
    from .results import atomic_write
    p = check_path(path)
    fmt = p.suffix.lower()[1:]
    w, h = figure.get_size_inches()
    kw = {"dpi": _dpi(w, h, PNG_DPI), "metadata": {"Software": None}} if fmt == "png" else \
        {"metadata": {"Date": None}}
    try:
        atomic_write(p, lambda fh: figure.savefig(fh, format=fmt, **kw), binary=True)
    except ValueError as err:          # a NUL byte in the name
        raise SpringnetError(f"cannot write the diagram to {p!r}: {err}") from None
    return p
