"""Publication-style drawing helpers (matplotlib, Agg): units on every axis, approach and retract in
the paper's colours (blue, red), insets, log-time axes, the model's schematic as a panel.

Layout is settled when a figure is finished (:func:`finish`), once every panel has its final size:
tight_layout, then each schematic scaled into its panel, each inset moved to the corner of its host
where it (with its tick labels and axis labels) covers the fewest of the host's data points, each
legend placed where it covers none (springnet.layout). The layout check of the tests
(``springnet.layout.problems``) holds every figure to that."""
from __future__ import annotations

import numpy as np

APPROACH, RETRACT = "#1f5fbf", "#d62728"
SECOND = "#e6750d"          # a second model's curves beside a blue one
PNG_DPI = 220               # the PNG beside each SVG
STYLE = {"font.size": 8.5, "axes.titlesize": 9, "axes.labelsize": 8.5, "legend.fontsize": 7,
         "xtick.labelsize": 7.5, "ytick.labelsize": 7.5, "xtick.direction": "in", "ytick.direction": "in",
         "xtick.top": True, "ytick.right": True, "axes.linewidth": 0.8, "lines.linewidth": 1.2,
         "legend.frameon": False, "font.family": "DejaVu Sans", "legend.handlelength": 1.8,
         "svg.fonttype": "none", "figure.dpi": 100}
# frequencies (viridis, dark blue to green) and setpoints (orange to dark red) never share a colour
FREQ_CMAP, FREQ_RANGE = "viridis", (0.0, 0.78)
SETPOINT_CMAP, SETPOINT_RANGE = "YlOrRd", (0.38, 1.0)
NODE_COLORS = ("#2ca02c", "#9467bd", "#8c564b")
INSET_FORCE = "#9467bd"     # a force on an inset's right axis (not the retract red)


def plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as pyplot
    return pyplot


def new(ncols, nrows=1, width=3.3, height=2.7, widths=None):
    """A figure of ``nrows`` x ``ncols`` panels (``widths``: their relative widths), as a flat list."""
    p = plt()
    total = width * ncols if widths is None else width * sum(widths)
    fig, axes = p.subplots(nrows, ncols, figsize=(total, height * nrows), squeeze=False,
                           gridspec_kw={"width_ratios": widths} if widths else None)
    return fig, [ax for row in axes for ax in row]


def ticks(n):
    """A tick locator of at most ``n`` ticks at round values (for small insets)."""
    from matplotlib.ticker import MaxNLocator
    return MaxNLocator(nbins=n, steps=[1, 2, 2.5, 5, 10])


def inner_ticks(axis, lo, hi, n=4):
    """At most ``n`` round ticks on ``axis`` (an Axis), only those within [lo, hi] (none at the frame)."""
    from matplotlib.ticker import FixedLocator
    vals = ticks(n).tick_values(lo, hi)
    axis.set_major_locator(FixedLocator([v for v in vals if lo <= v <= hi]))


def label_panel(ax, letter):
    """The panel's letter, bold, above the top left corner of the panel's cell (its frame; a schematic's
    cell, whatever part of it the drawing takes)."""
    fig = ax.figure

    def cell(renderer):
        return ax.get_position(original=True).transformed(fig.transFigure)
    ax.annotate(f"({letter})", (0.0, 1.0), xycoords=cell, xytext=(-14, 3), textcoords="offset points",
                fontsize=10, fontweight="bold", va="bottom", ha="left", annotation_clip=False)


def make_room(ax, top=0.45, bottom=0.0):
    """Stretch the y limits so the data fill the middle, leaving ``top`` (and ``bottom``) of the height
    free for an inset or a legend."""
    lo, hi = ax.dataLim.y0, ax.dataLim.y1
    if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
        return
    r = hi - lo
    body = 1.0 - top - bottom
    ax.set_ylim(lo - 0.04 * r - bottom / body * r, hi + 0.04 * r + top / body * r)


def colors(n, cmap=FREQ_CMAP, span=FREQ_RANGE):
    p = plt()
    cm = p.get_cmap(cmap)
    a, b = span
    return [cm(a + (b - a) * i / max(n - 1, 1)) for i in range(n)]


FREQ_SCALE = (10e3, 200e3)   # the paper's frequencies: one colour per frequency in every panel and figure


def freq_color(f0):
    """The colour of a drive frequency (Hz), the same in every panel: viridis over 10-200 kHz."""
    lo, hi = FREQ_SCALE
    a, b = FREQ_RANGE
    x = min(max((float(f0) - lo) / (hi - lo), 0.0), 1.0)
    return plt().get_cmap(FREQ_CMAP)(a + (b - a) * x)


def setpoint_color(sp):
    """The colour of a setpoint A1/A01 (0-1), the same in every panel: orange (low) to dark red (high)."""
    a, b = SETPOINT_RANGE
    return plt().get_cmap(SETPOINT_CMAP)(a + (b - a) * min(max(float(sp), 0.0), 1.0))


# ------------------------------------------------------------------------------------- deferred layout
CORNERS = {"upper right": (1, 1), "upper left": (0, 1), "lower right": (1, 0), "lower left": (0, 0)}


def inset(ax, size=(0.46, 0.46), where=("upper right", "upper left", "lower right", "lower left")):
    """An inset of ``ax``: ``size`` is the share of the host's frame (width, height) it takes with its
    tick labels and axis labels; it goes to the first corner of ``where`` that covers no more of the
    host's data than any other (settled by :func:`finish`)."""
    a = ax.inset_axes((0.5, 0.5, 0.4, 0.4))
    a.tick_params(labelsize=6.5, pad=2)
    a.xaxis.label.set_size(7)
    a.yaxis.label.set_size(7)
    a.xaxis.labelpad = 1.5
    a.yaxis.labelpad = 1.5
    ax.figure.__dict__.setdefault("_springnet_insets", []).append((ax, a, size, tuple(where)))
    return a


def legend(ax, places=None, outside="right", **kw):
    """A legend of ``ax``, placed by :func:`finish` where it covers no data (springnet.layout.best_legend)."""
    from ..layout import LEGEND_PLACES
    ax.figure.__dict__.setdefault("_springnet_legends", []).append((ax, tuple(places or LEGEND_PLACES), outside, kw))


def shared_legend(fig, ax, ncol=6, **kw):
    """One legend for the whole figure, from the entries of ``ax``, in a row below the panels (the
    layout leaves room for it)."""
    handles, labels = ax.get_legend_handles_labels()
    fig._springnet_shared = (handles, labels, dict(kw, ncol=ncol))


def schematic(ax, scene, title=None):
    """The schematic of a scene's model (the ``show --diagram`` drawing) as the panel ``ax``."""
    from .. import diagram
    from .jobs import load
    d = diagram.draw(load(scene), ax=ax, title=title)
    ax.figure.__dict__.setdefault("_springnet_schematics", []).append(d)
    return d


def _tight(fig, rect=(0.0, 0.0, 1.0, 1.0)):
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        fig.tight_layout(rect=rect)


def finish(fig, pad_top=0.0):
    """Settle the layout: tight_layout, schematics scaled into their panels, insets into their corners,
    legends where they cover no data (a legend that finds no room inside goes beside its axes, and the
    layout is settled again, at most three times), end labels apart."""
    from .. import layout
    shared = fig.__dict__.get("_springnet_shared")
    rect = (0.0, 0.0, 1.0, 1.0 - pad_top)
    if shared is not None:
        handles, labels, kw = shared
        lg = fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.005), **kw)
        fig.canvas.draw()
        rect = (0.0, lg.get_window_extent().height / fig.bbox.height + 0.01, 1.0, 1.0 - pad_top)
    insets = fig.__dict__.get("_springnet_insets", [])
    legends = fig.__dict__.get("_springnet_legends", [])
    chosen, outside, placed = None, None, []
    for _ in range(3):
        _tight(fig, rect)                   # with room for the legends placed beside their axes before
        for d in fig.__dict__.get("_springnet_schematics", []):
            d.fit()
        chosen = _place_insets(fig, insets, chosen)
        for lg in placed:
            lg.remove()
        placed = [layout.best_legend(ax, places, outside=where, **kw) for ax, places, where, kw in legends]
        now = [not getattr(lg, "_springnet_inside", False) for lg in placed]
        if now == outside or not any(now):
            break                           # the layout just made had room for the legends outside
        outside = now
    _place_labels(fig)
    return fig


def _place_insets(fig, insets, chosen=None):
    """Each inset at a corner of its host (``chosen``: the corners found before), its frame inset by the
    room its labels take, so that frame and labels fill ``size`` of the host's frame."""
    from .. import layout
    if not insets:
        return {}
    d = layout.Drawn(fig)
    out = {}
    for host, a, size, where in insets:
        frame = a.get_window_extent(d.renderer)
        tight = d.panel_box(d.group[a])
        hb = host.get_window_extent(d.renderer)
        W, H = hb.width, hb.height
        pad = 3.0
        ml, mb = frame.x0 - tight.x0, frame.y0 - tight.y0
        mr, mt = tight.x1 - frame.x1, tight.y1 - frame.y1
        w, h = size[0] * W, size[1] * H

        def bounds(corner):
            cx, cy = CORNERS[corner]
            x0 = hb.x0 + pad + (W - 2 * pad - w) * cx
            y0 = hb.y0 + pad + (H - 2 * pad - h) * cy
            return (x0 + ml, y0 + mb, x0 + w - mr, y0 + h - mt), (x0, y0, x0 + w, y0 + h)

        if chosen and a in chosen:
            best = chosen[a]
        else:
            from matplotlib.transforms import Bbox
            shares = [(d.share(d.group[host], Bbox.from_extents(*bounds(c)[1])), k, c) for k, c in enumerate(where)]
            best = min(shares)[2]
        (x0, y0, x1, y1), _ = bounds(best)
        a.set_axes_locator(_Locator(host, ((x0 - hb.x0) / W, (y0 - hb.y0) / H, (x1 - x0) / W, (y1 - y0) / H)))
        _clear_corner(a, (x1 - x0) / d.renderer.points_to_pixels(1.0), (y1 - y0) / d.renderer.points_to_pixels(1.0))
        out[a] = best
    return out


def _clear_corner(a, width, height, room=0.08):
    """An inset's linear y axes (its frame ``width`` x ``height`` points) with round ticks about 14
    points apart, none within ``room`` of the bottom (where the first x tick label sits); its twin's
    right axis likewise. (Its x axis keeps matplotlib's ticks.)"""
    from matplotlib.ticker import FixedLocator
    ny = max(2, min(5, int(height / 14)))
    axes = [(a.yaxis, a.get_ylim(), a.get_yscale())]
    for tw in a.figure.axes:
        if tw is not a and tw.get_shared_x_axes().joined(tw, a):
            axes.append((tw.yaxis, tw.get_ylim(), tw.get_yscale()))
    for axis, (lo, hi), scale in axes:
        if scale != "linear" or isinstance(axis.get_major_locator(), FixedLocator):
            continue
        vals = ticks(ny).tick_values(lo, hi)
        axis.set_major_locator(FixedLocator([v for v in vals if lo + room * (hi - lo) <= v <= hi]))


class _Locator:
    """An inset's place: bounds in its host's axes fraction (as inset_axes takes them)."""

    def __init__(self, host, bounds):
        self.host, self.bounds = host, bounds

    def __call__(self, ax, renderer):
        from matplotlib.transforms import Bbox, TransformedBbox
        return TransformedBbox(Bbox.from_bounds(*self.bounds), self.host.transAxes - ax.figure.transSubfigure)


def end_labels(ax, items, fontsize=6):
    """Labels at the right ends of curves, ``items`` = [(x, y, text, colour)], set by :func:`finish` once
    the panel has its size: moved apart vertically so that no two overlap."""
    ax.figure.__dict__.setdefault("_springnet_labels", []).append((ax, list(items), fontsize))


def _place_labels(fig):
    from matplotlib.transforms import offset_copy
    todo = fig.__dict__.get("_springnet_labels", [])
    if not todo:
        return
    fig.canvas.draw()
    for ax, items, fontsize in todo:
        for t in ax.__dict__.pop("_springnet_label_texts", []):
            t.remove()
        pts = ax.transData.transform([(x, y) for x, y, _, _ in items])
        order = np.argsort(pts[:, 1], kind="stable")
        step = fontsize * 1.2 * fig.dpi / 72.0
        ys = np.clip(pts[order, 1].astype(float), ax.bbox.y0 + 0.6 * step, None)
        for i in range(1, len(ys)):                      # apart, upwards
            ys[i] = max(ys[i], ys[i - 1] + step)
        top = ax.bbox.y1 - 0.6 * step
        if len(ys) and ys[-1] > top:                     # and down again from the top
            ys[-1] = top
            for i in range(len(ys) - 2, -1, -1):
                ys[i] = min(ys[i], ys[i + 1] - step)
        texts = []
        inv = ax.transData.inverted()
        for k, i in enumerate(order):
            x, _, text, color = items[i]
            _, y = inv.transform((pts[i, 0], ys[k]))
            texts.append(ax.text(x, y, text, fontsize=fontsize, color=color, va="center", ha="left",
                                 transform=offset_copy(ax.transData, fig=fig, x=2.5, y=0, units="points")))
        ax._springnet_label_texts = texts
        # room on the right for the widest: the x limit moved out until every label ends inside the frame
        r = fig.canvas.get_renderer()
        lo, hi = ax.get_xlim()
        W = ax.bbox.width
        need = max(t.get_window_extent(r).x1 - ax.bbox.x0 for t in texts) + 2.0
        if need > W and ax.get_xscale() == "linear":
            right = max((t.get_window_extent(r).x1 - t.get_window_extent(r).x0) for t in texts) + 6.0
            xs = max(x for x, _, _, _ in items)
            ax.set_xlim(lo, lo + (xs - lo) * W / max(W - right, 0.25 * W))


# ------------------------------------------------------------------------------------- curves
def fd(ax, period, color=None, label=None, lw=1.2):
    """A force-distance curve, nm and nN: approach (tip moving down) blue and retract red, or, with
    ``color``, that colour with approach solid and retract dashed. Event pairs (a force jump at one
    instant) are drawn as the vertical segments they are."""
    z = np.asarray(period["tip"]) * 1e9
    f = np.asarray(period["force"]) * 1e9
    down = np.asarray(period["tip_velocity"]) < 0
    start = 0
    first = {True: True, False: True}
    for i in range(1, z.size + 1):
        if i == z.size or down[i] != down[start]:
            seg = slice(max(start - 1, 0), i)
            c = color or (APPROACH if down[start] else RETRACT)
            ls = "-" if (color is None or down[start]) else "--"
            lab = None
            if label is not None and first[bool(down[start])] and down[start]:
                lab = label
            first[bool(down[start])] = False
            ax.plot(z[seg], f[seg], color=c, ls=ls, lw=lw, label=lab)
            start = i
    ax.set_xlabel("tip position $z_{tip}$ (nm)")
    ax.set_ylabel("tip–sample force $F_{ts}$ (nN)")


def fd_entries(ax):
    """Legend entries for the approach (blue) and retract (red) branches."""
    ax.plot([], [], color=APPROACH, label="approach")
    ax.plot([], [], color=RETRACT, label="retract")


def dir_entries(ax):
    """Legend entries for colour-coded curves: approach solid, retract dashed."""
    ax.plot([], [], color="0.3", ls="-", label="approach")
    ax.plot([], [], color="0.3", ls="--", label="retract")


def fd_zoom(ax, periods, pad=0.25):
    """x limits on the interaction: from the lowest tip position to a little above where the force is
    still 2% of its largest magnitude."""
    lo, hi = np.inf, -np.inf
    for p in periods:
        z = np.asarray(p["tip"]) * 1e9
        f = np.abs(np.asarray(p["force"]))
        big = f > 0.02 * f.max() if f.size and f.max() > 0 else np.zeros(z.size, bool)
        if big.any():
            lo, hi = min(lo, z[big].min(), z.min()), max(hi, z[big].max())
    if np.isfinite(lo) and np.isfinite(hi):
        span = max(hi - lo, 1.0)
        ax.set_xlim(lo - 0.05 * span, hi + pad * span + 0.3)


def with_step(t, y, t_step):
    """A step response (at rest before ``t_step``) as drawn: the value held up to ``t_step`` and joined
    vertically to the first sample at or after it (a line from the last sample before the step to the
    first after it would show a response before the load)."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    i = int(np.searchsorted(t, t_step))
    if 0 < i < t.size and t[i - 1] < t_step:
        return np.insert(t, i, t_step), np.insert(y, i, y[i - 1])
    return t, y


def active_window(t, traces, share=0.02, margin=0.25):
    """The time window where ``traces`` move: where one differs from its rest value (where it is at the
    first time, far from the event) by more than ``share`` of the largest range among them, widened by
    ``margin`` of the window on either side (a slow drift much smaller than the largest motion does not
    widen it)."""
    t = np.asarray(t, dtype=float)
    ys = [np.asarray(y, dtype=float) for y in traces]
    scale = max((float(np.ptp(y)) for y in ys if y.size), default=0.0)
    lo, hi = np.inf, -np.inf
    for y in ys:
        moving = np.abs(y - y[int(np.argmin(t))]) > share * scale
        if scale > 0 and moving.any():
            lo, hi = min(lo, t[moving].min()), max(hi, t[moving].max())
    if not np.isfinite(lo):
        return float(t.min()), float(t.max())
    w = hi - lo
    return max(float(t.min()), lo - margin * w), min(float(t.max()), hi + margin * w)


def save(fig, outdir, name):
    """PNG (PNG_DPI) and SVG, each written under a temporary name and renamed (whole or absent)."""
    from ..results import atomic_write
    paths = []
    for ext, kw in (("png", {"dpi": PNG_DPI}), ("svg", {})):
        paths.append(atomic_write(outdir / f"{name}.{ext}", lambda fh: fig.savefig(fh, format=ext, **kw),
                                  binary=True))
    plt().close(fig)
    return paths
