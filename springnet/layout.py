"""The drawn layout of a matplotlib figure, read from the artists as drawn (window extents at draw time):
what overlaps what, and where a legend or an inset can go without hiding data.

:func:`problems` lists every defect of a drawn figure (the check the tests apply to every figure of
``springnet figures`` and every plot of ``simulate --plot`` and ``fit --plot``):

* two texts overlap (tick labels, axis labels, titles, legend entries, annotations, schematic labels);
* a text crosses the frame of an axes (it is half inside a panel, half out), or leaves the canvas;
* a legend covers more than ``SHARE`` (3 %) of its own axes' data points, or overlaps another axes;
* an inset (with its tick labels and axis labels) covers more than ``SHARE`` of its host's data points,
  or two insets of one host overlap.

Data points are the drawn lines of an axes (its data lines, not reference lines such as ``axhline``),
resampled to one point every ``STEP`` (2) pixels along each line, inside the axes' frame; markers-only
lines count their markers. Twin axes (``twinx``) count as one panel with their host.

:func:`best_legend` places a legend where it covers the fewest data points and nothing else (inside the
axes if a place covers at most ``SHARE``, else outside it); :func:`covered` measures a candidate box.
matplotlib is imported inside the functions (``import springnet`` does not load it).
"""
from __future__ import annotations

import re
from contextlib import contextmanager

import numpy as np

SHARE = 0.03            # what a legend or an inset may cover of its axes' data points
STEP = 2.0              # pixels between the points a drawn line is resampled to
SLACK = 1.0             # pixels of overlap tolerated (antialiasing, rounding of extents)


# ---------------------------------------------------------------------------------------- recording
@contextmanager
def _recording(texts, lines):
    """Record every Text and Line2D drawn while the block runs (their extents are read at draw time)."""
    from matplotlib.lines import Line2D
    from matplotlib.text import Text
    text_draw, line_draw = Text.draw, Line2D.draw

    def record_text(self, renderer):
        text_draw(self, renderer)
        if self.get_visible() and self.get_text().strip():
            texts.append((self, self.get_window_extent(renderer)))

    def record_line(self, renderer):
        line_draw(self, renderer)
        if self.get_visible():
            lines.append(self)

    Text.draw, Line2D.draw = record_text, record_line
    try:
        yield
    finally:
        Text.draw, Line2D.draw = text_draw, line_draw


def all_axes(fig) -> list:
    """Every axes of ``fig``, insets (child axes) included."""
    out = []

    def walk(ax):
        out.append(ax)
        for child in getattr(ax, "child_axes", []):
            walk(child)
    for ax in fig.axes:
        walk(ax)
    return out


class Drawn:
    """A figure as drawn: its texts (artist, extent), its data points per axes and its panels (axes with
    their twins), insets and legends."""

    def __init__(self, fig):
        self.fig = fig
        texts, lines = [], []
        with _recording(texts, lines):
            fig.canvas.draw()
        self.renderer = fig.canvas.get_renderer()
        self.texts = texts
        self.axes = all_axes(fig)
        self.group = {}                    # axes -> its panel (the first axes at its position)
        for ax in self.axes:
            self.group[ax] = next((g for g in self.group.values() if _same(g.bbox, ax.bbox)), ax)
        self.points = {}                   # panel -> (n, 2) display points of its data lines
        for line in lines:
            ax = line.axes
            if ax is None or line.get_transform() is not ax.transData:
                continue                   # a legend handle, an axhline/axvline, a figure-level line
            p = line_points(line)
            if p.size:
                p = p[_inside(p, ax.bbox)]
                g = self.group[ax]
                self.points[g] = np.vstack([self.points[g], p]) if g in self.points else p
        self.host = {}                     # inset panel -> host panel
        for ax in self.axes:
            g = self.group[ax]
            if g is not ax:
                continue
            hosts = [h for h in self.axes if self.group[h] is h and h is not ax and _within(ax.bbox, h.bbox)]
            if hosts:                      # the smallest panel holding it
                self.host[ax] = min(hosts, key=lambda h: h.bbox.width * h.bbox.height)
        self.legends = [(ax, ax.get_legend()) for ax in self.axes if ax.get_legend() is not None]
        self.legends += [(None, lg) for lg in fig.legends]

    def panel_box(self, panel):
        """The extent of a panel with its tick labels, axis labels and title (twins included)."""
        from matplotlib.transforms import Bbox
        boxes = [ax.get_tightbbox(self.renderer) for ax in self.axes if self.group[ax] is panel]
        return Bbox.union([b for b in boxes if b is not None])

    def ancestors(self, panel):
        out = []
        while panel in self.host:
            panel = self.host[panel]
            out.append(panel)
        return out

    def share(self, panel, box) -> float:
        """The fraction of ``panel``'s data points inside ``box`` (display pixels)."""
        p = self.points.get(panel)
        if p is None or not len(p):
            return 0.0
        return float(np.mean(_inside(p, box)))


def line_points(line) -> np.ndarray:
    """The display points of a drawn line: its path resampled to one point every STEP pixels (markers
    only: its markers), pieces between non-finite values apart."""
    xy = line.get_transform().transform(np.asarray(line.get_xydata(), dtype=float))
    ok = np.all(np.isfinite(xy), axis=1)
    if str(line.get_linestyle()) in ("None", "none", " ", ""):
        return xy[ok]
    out = []
    # runs of finite points
    edges = np.flatnonzero(np.diff(np.concatenate([[0], ok.astype(np.int8), [0]])))
    for a, b in zip(edges[0::2], edges[1::2]):
        seg = xy[a:b]
        if len(seg) == 1:
            out.append(seg)
            continue
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(seg, axis=0).T))])
        at = np.arange(0.0, s[-1] + 1e-9, STEP) if s[-1] > 0 else np.zeros(1)
        out.append(np.column_stack([np.interp(at, s, seg[:, 0]), np.interp(at, s, seg[:, 1])]))
    return np.vstack(out) if out else np.zeros((0, 2))


def _inside(p, box):
    return (p[:, 0] >= box.x0) & (p[:, 0] <= box.x1) & (p[:, 1] >= box.y0) & (p[:, 1] <= box.y1)


def _same(a, b, tol=1.0):
    return all(abs(u - v) <= tol for u, v in zip(a.extents, b.extents))


def _within(inner, outer, tol=1.0):
    return (inner.x0 >= outer.x0 - tol and inner.x1 <= outer.x1 + tol and inner.y0 >= outer.y0 - tol
            and inner.y1 <= outer.y1 + tol and not _same(inner, outer, tol))


def _overlap(a, b, slack=SLACK) -> bool:
    return min(a.x1, b.x1) - max(a.x0, b.x0) > slack and min(a.y1, b.y1) - max(a.y0, b.y0) > slack


def _crosses(text, frame, slack=SLACK) -> bool:
    """Whether the box ``text`` lies partly inside ``frame`` and partly outside it."""
    return _overlap(text, frame, slack) and not (text.x0 >= frame.x0 - slack and text.x1 <= frame.x1 + slack
                                                   and text.y0 >= frame.y0 - slack and text.y1 <= frame.y1 + slack)


# ------------------------------------------------------------------------------------------ problems
def _name(artist) -> str:
    text = " ".join(artist.get_text().split())
    return repr(text if len(text) <= 40 else text[:39] + "…")


def _panel_name(drawn, ax) -> str:
    if ax is None:
        return "the figure"
    i = drawn.axes.index(ax)
    what = ax.get_title() or ax.get_ylabel() or ax.get_xlabel() or ax.get_label()
    kind = "inset" if ax in drawn.host else "axes"
    return f"{kind} {i}" + (f" ({' '.join(what.split())[:30]})" if what else "")


def problems(fig) -> list[str]:
    """Every layout defect of ``fig`` as drawn, one sentence each (empty: none)."""
    d = Drawn(fig)
    out = []
    canvas = fig.bbox
    texts = d.texts
    # texts against texts
    boxes = np.array([b.extents for _, b in texts]) if texts else np.zeros((0, 4))
    for i in range(len(texts)):
        w = np.minimum(boxes[i, 2], boxes[i + 1:, 2]) - np.maximum(boxes[i, 0], boxes[i + 1:, 0])
        h = np.minimum(boxes[i, 3], boxes[i + 1:, 3]) - np.maximum(boxes[i, 1], boxes[i + 1:, 1])
        for j in np.flatnonzero((w > SLACK) & (h > SLACK)):
            a, b = texts[i][0], texts[i + 1 + j][0]
            if a is not b:
                out.append(f"text {_name(a)} overlaps text {_name(b)}")
    # texts against frames and the canvas
    frames = [ax for ax in d.axes if ax.axison and ax.get_frame_on()]
    for t, box in texts:
        if not (box.x0 >= canvas.x0 - SLACK and box.x1 <= canvas.x1 + SLACK and box.y0 >= canvas.y0 - SLACK
                and box.y1 <= canvas.y1 + SLACK):
            out.append(f"text {_name(t)} runs off the figure")
        for ax in frames:
            if _crosses(box, ax.bbox):
                out.append(f"text {_name(t)} crosses the frame of {_panel_name(d, ax)}")
    # legends
    for ax, lg in d.legends:
        box = lg.get_window_extent(d.renderer)
        own = d.group[ax] if ax is not None else None
        if own is not None:
            s = d.share(own, box)
            if s > SHARE:
                out.append(f"the legend of {_panel_name(d, own)} covers {s:.0%} of its data points")
        skip = {own, *d.ancestors(own)} if own is not None else set()
        for panel in {d.group[a] for a in d.axes}:
            if panel in skip:
                continue
            if _overlap(box, d.panel_box(panel)):
                out.append(f"the legend of {_panel_name(d, own)} overlaps {_panel_name(d, panel)}")
    # insets
    by_host = {}
    for inset, host in d.host.items():
        box = d.panel_box(inset)
        by_host.setdefault(host, []).append((inset, box))
        s = d.share(host, box)
        if s > SHARE:
            out.append(f"{_panel_name(d, inset)} covers {s:.0%} of the data points of {_panel_name(d, host)}")
    for host, insets in by_host.items():
        for k, (a, ba) in enumerate(insets):
            for b, bb in insets[k + 1:]:
                if _overlap(ba, bb):
                    out.append(f"{_panel_name(d, a)} overlaps {_panel_name(d, b)}")
    return out


# ----------------------------------------------------------------------------------------- placement
LEGEND_PLACES = ("upper right", "upper left", "lower right", "lower left", "center right", "center left",
                 "upper center", "lower center", "center")


def best_legend(ax, places=LEGEND_PLACES, outside="right", **kw):
    """``ax.legend(**kw)`` where it covers the fewest of the panel's data points (at most SHARE) and
    overlaps no inset, annotation or other axes: the first of ``places`` that does, else a spot of a grid
    over the axes (nearest its edges first); else beside the axes (``outside``: "right" or "below").
    Call it once the data, the limits and the insets are drawn. Returns the legend."""
    fig = ax.figure
    lg = ax.legend(loc=places[0], **kw)
    d = Drawn(fig)
    panel = d.group[ax]
    others = [d.panel_box(p) for p in {d.group[a] for a in d.axes} if p is not panel and p not in d.ancestors(panel)]
    texts = [b for t, b in d.texts if t not in lg.get_texts() and t.axes is not None
             and d.group.get(t.axes) is panel and not _tick_or_label(t)]

    def score(box):
        if not _within(box, ax.bbox, tol=0.5) and not _same(box, ax.bbox):
            return None
        if any(_overlap(box, o) for o in others) or any(_overlap(box, t) for t in texts):
            return None
        s = d.share(panel, box)
        return s if s <= SHARE else None

    best = None
    for place in places:
        lg.set_loc(place)
        s = score(lg.get_window_extent(d.renderer))
        if s is not None and (best is None or s < best[0]):
            best = (s, ("loc", place))
            if s == 0:
                break
    if best is None or best[0] > 0:
        grid = [(x, y) for x in np.linspace(0.1, 0.9, 9) for y in np.linspace(0.08, 0.92, 13)]
        grid.sort(key=lambda p: min(p[0], 1 - p[0], p[1], 1 - p[1]))
        lg.set_loc("center")
        for x, y in grid:
            lg.set_bbox_to_anchor((x, y), transform=ax.transAxes)
            s = score(lg.get_window_extent(d.renderer))
            if s is not None and (best is None or s < best[0]):
                best = (s, ("at", (x, y)))
                if s == 0:
                    break
    if best is not None:
        how, where = best[1]
        if how == "loc":
            lg.set_bbox_to_anchor(None)
            lg.set_loc(where)
        else:
            lg.set_loc("center")
            lg.set_bbox_to_anchor(where, transform=ax.transAxes)
        lg._springnet_inside = True
        return lg
    lg.remove()
    if outside == "below":
        return ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.18), borderaxespad=0.0,
                         ncol=kw.pop("ncol", 3), **kw)
    return ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, **kw)


def _tick_or_label(t) -> bool:
    ax = t.axes
    return t in (ax.xaxis.label, ax.yaxis.label, ax.title) or t in ax.get_xticklabels() + ax.get_yticklabels()


class Watched(dict):
    """{file name: problems} of the figures saved under :func:`watch`; ``figures``: {file name: Figure}."""

    def __init__(self):
        super().__init__()
        self.figures = {}


@contextmanager
def watch():
    """Check every figure saved while the block runs (``Figure.savefig``): yields a :class:`Watched`
    {file name: problems}, filled as each figure is saved (for tests of the plotting functions)."""
    from pathlib import Path
    from matplotlib.figure import Figure
    found = Watched()
    real = Figure.savefig

    def save(fig, fname, *args, **kwargs):
        name = Path(str(getattr(fname, "name", fname))).name      # a path, or a file object (results.atomic_write)
        tmp = re.match(r"^\.(.+?)\.\d+(\.\w+)?\.tmp$", name)       # a file written under a temporary name
        key = (tmp.group(1) + (tmp.group(2) or "")) if tmp else name
        found[key] = problems(fig)
        found.figures[key] = fig
        return real(fig, fname, *args, **kwargs)

    Figure.savefig = save
    try:
        yield found
    finally:
        Figure.savefig = real
