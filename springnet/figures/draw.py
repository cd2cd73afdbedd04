"""Publication-style drawing helpers (matplotlib, Agg): units on every axis, approach and retract in
the paper's colours (blue, red), insets, log-time axes."""
from __future__ import annotations

import numpy as np

APPROACH, RETRACT = "#1f5fbf", "#d62728"
STYLE = {"font.size": 8.5, "axes.titlesize": 9, "axes.labelsize": 8.5, "legend.fontsize": 7,
         "xtick.labelsize": 7.5, "ytick.labelsize": 7.5, "xtick.direction": "in", "ytick.direction": "in",
         "xtick.top": True, "ytick.right": True, "axes.linewidth": 0.8, "lines.linewidth": 1.2,
         "legend.frameon": False, "font.family": "DejaVu Sans",
         "svg.fonttype": "none"}


def plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as pyplot
    return pyplot


def new(ncols, nrows=1, width=3.3, height=2.7):
    p = plt()
    fig, axes = p.subplots(nrows, ncols, figsize=(width * ncols, height * nrows), squeeze=False)
    return fig, [ax for row in axes for ax in row]


def label_panel(ax, letter):
    ax.text(0.0, 1.02, f"({letter})", transform=ax.transAxes, fontsize=10, fontweight="bold", va="bottom",
            ha="left")


def make_room(ax, top=0.45, bottom=0.0):
    """Stretch the y limits so the data fill the middle, leaving ``top`` (and ``bottom``) of the height
    free for an inset or a legend."""
    lo, hi = ax.dataLim.y0, ax.dataLim.y1
    if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
        return
    r = hi - lo
    body = 1.0 - top - bottom
    ax.set_ylim(lo - 0.04 * r - bottom / body * r, hi + 0.04 * r + top / body * r)


def tight(fig):
    """tight_layout, quietly (twin axes inside insets make matplotlib warn that it may be approximate)."""
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        fig.tight_layout()


def colors(n, cmap="viridis"):
    p = plt()
    cm = p.get_cmap(cmap)
    return [cm(0.1 + 0.8 * i / max(n - 1, 1)) for i in range(n)]


def inset(ax, bounds=(0.52, 0.52, 0.44, 0.42)):
    a = ax.inset_axes(bounds)
    a.tick_params(labelsize=6.5)
    a.xaxis.label.set_size(7)
    a.yaxis.label.set_size(7)
    return a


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


def fd_legend(ax, loc="lower right"):
    ax.plot([], [], color=APPROACH, label="approach")
    ax.plot([], [], color=RETRACT, label="retract")
    ax.legend(loc=loc)


def dir_legend(ax, loc="lower right", extra=True):
    """Legend entries for colour-coded curves: approach solid, retract dashed."""
    ax.plot([], [], color="0.3", ls="-", label="approach")
    ax.plot([], [], color="0.3", ls="--", label="retract")
    ax.legend(loc=loc, ncol=1)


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
        ax.set_xlim(lo - 0.05 * span, hi + pad * span + 1.0)


def save(fig, outdir, name):
    """PNG (130 dpi) and SVG, each written under a temporary name and renamed (whole or absent)."""
    from ..results import atomic_write
    paths = []
    for ext, kw in (("png", {"dpi": 130}), ("svg", {})):
        paths.append(atomic_write(outdir / f"{name}.{ext}", lambda fh: fig.savefig(fh, format=ext, **kw),
                                  binary=True))
    plt().close(fig)
    return paths
