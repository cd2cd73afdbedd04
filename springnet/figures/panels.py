"""The registry of the paper's figures (López-Guerra & Solares 2014, Figs. 1-10 and S1-S3).

Each figure says which scenes of examples/figures/ it runs (``jobs``: the full grid, or a coarse one for
``--quick``), what it reads off the results (``derive``: curves and measured numbers), which tables it
writes beside the image (``tables``: SI units, the unit in each column's name), how it is drawn
(``draw``); the paper's statements each figure checks (each with springnet's measured value and a verdict,
the rows of docs/validation.md) are figures.statements.CHECKS, which reads the figures' derived data.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import analysis as an
from . import draw as dr
from ..diagram import _value
from .jobs import Job, scene_experiment, scene_vary

EV = an.EV
kHz = 1e3
MINIMA_APART = 1e-11        # two force minima: contact and release more than 0.01 nm apart


VERDICTS = ("agrees", "partly", "differs")


@dataclass
class Check:
    """One statement of the paper about a figure against springnet's numbers (a row of docs/validation.md).
    ``verdict``: agrees, partly or differs, by ``rule`` (which says when each is given); ``reason``: why a
    row is partly or differs. ``kind`` "consistency": a row that tests the model's own definitions (kept
    out of the count of reproduced statements). ``measure``: the dissipation it measures (E_ts, E_dash;
    both where the paper's "dissipation" is ambiguous); ``grid``: the runs the numbers come from."""
    figure: str
    panel: str
    statement: str          # what the paper says
    measured: str           # springnet's number(s)
    verdict: str            # agrees | partly | differs
    rule: str = ""          # how it was judged
    key: str = ""           # a stable name (tests refer to it)
    reason: str = ""        # why partly / differs
    kind: str = "statement"
    measure: str = ""
    grid: str = ""

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict {self.verdict!r} of {self.key} is not one of {VERDICTS}")

    @property
    def agrees(self) -> bool:
        return self.verdict == "agrees"


@dataclass
class Figure:
    id: str
    title: str
    jobs: object            # quick -> {slot: [Job, ...]}
    derive: object          # (jobs, results) -> data
    draw: object            # data -> matplotlib figure
    tables: object          # data -> {csv name: columns}
    panels: str = ""
    evidence: object = None  # quick -> {slot: [Job]}: reruns with another physics choice (validation only)
    explain: object = None   # (jobs, results) -> {check key: text}: what those reruns show


FIGURES: dict[str, Figure] = {}


def register(fid, title, panels=""):
    def deco(cls):
        FIGURES[fid] = Figure(fid, title, cls.jobs, cls.derive, cls.draw, cls.tables, panels,
                              getattr(cls, "evidence", None), getattr(cls, "explain", None))
        return cls
    return deco


# ---------------------------------------------------------------------------- job helpers
def bench(scene):
    return [Job("bench", scene)]


def taps(scene, quick=False, quick_values=None, name=None):
    """One tapping job per value of a sweep scene's single vary axis (quick: ``quick_values``)."""
    vary = scene_vary(scene)
    name = name or next(iter(vary))
    values = quick_values if (quick and quick_values is not None) else vary[name]
    return [Job("tap", scene, ((name, float(v)),)) for v in values]


def chains(scene, quick=False, quick_f=None, quick_sp=None, reuse=(), variant=(), f0=None, setpoints=None):
    """One setpoint chain per frequency of a sweep scene (quick: the coarse grid given; ``f0``,
    ``setpoints``: another grid). ``reuse``: chains of another scene of the same sample; a frequency they
    run at every setpoint wanted is taken from them. ``variant``: another physics choice."""
    vary = scene_vary(scene)
    f0 = f0 if f0 is not None else quick_f if (quick and quick_f is not None) else vary["f0"]
    sp = setpoints if setpoints is not None else quick_sp if (quick and quick_sp is not None) else vary["setpoint"]
    sp = tuple(float(s) for s in sp)
    have = {dict(j.given)["f0"]: j for j in reuse if set(sp) <= set(j.setpoints) and j.variant == tuple(variant)}
    return [have.get(float(f)) or Job("chain", scene, (("f0", float(f)),), sp, tuple(variant)) for f in f0]


HAMAKER0 = (("tip.hamaker", 0.0),)
ONE_MODE = (("cantilever.Q", (220.0,)),)


def _fpeaks(g):
    """Per setpoint: the frequency of the largest value (kHz)."""
    return [float(g["f0"][int(np.nanargmax(g["E"][:, k]))]) / kHz if np.isfinite(g["E"][:, k]).any() else None
            for k in range(len(g["setpoint"]))]


def grid_setpoints(scene, quick=False, quick_sp=None):
    return quick_sp if (quick and quick_sp is not None) else scene_vary(scene)["setpoint"]


def one(scene):
    return [Job("tap", scene)]


def _fmt(x, unit="", digits=3):
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}g}{(' ' + unit) if unit else ''}"


def _mono(E, increasing=True):
    """Per row: whether E grows (falls) strictly along the row (NaNs dropped)."""
    out = []
    for row in E:
        r = row[np.isfinite(row)]
        d = np.diff(r)
        out.append(bool(r.size > 1 and (np.all(d > 0) if increasing else np.all(d < 0))))
    return out


def _period_cols(P, with_nodes=True):
    cols = {"t [s]": P["t"], "tip [m]": P["tip"], "surface [m]": P["surface"], "force [N]": P["force"],
            "reaction [N]": P["reaction"], "gap [m]": P["gap"], "contact": P["contact"],
            "tip_velocity [m/s]": P["tip_velocity"], "event": P["event"]}
    if with_nodes:
        for k, v in P.items():
            if k.startswith("x_"):
                cols[f"{k} [m]"] = v
    return cols


def _grid_cols(g):
    F, S = np.meshgrid(g["f0"], g["setpoint"], indexing="ij")
    return {"f0 [Hz]": F.ravel(), "setpoint_target": S.ravel(), "setpoint": g["A"].ravel(),
            "dissipated_energy [J]": g["E"].ravel()}


def _step(job):
    """A bench scene's step time and size (s; m or N): ``t_step`` and its ``displacement`` or ``force``."""
    from ..io.units import quantity
    exp = scene_experiment(job.scene)
    size = exp.get("displacement", exp.get("force", 0.0))
    return (quantity(exp.get("t_step", 0.0), "s", what=f"{job.scene} t_step"),
            quantity(size, "m" if "displacement" in exp else "N", what=f"{job.scene} step"))


def _t_rel(P, T):
    """Time of a resolved period in periods, 0 at the deepest tip position."""
    t = np.asarray(P["t"])
    i = int(np.argmin(P["tip"]))
    return (t - t[i]) / T


# ============================================================================ Fig. 1
@register("fig1", "Linear Maxwell: stress relaxation and prescribed taps", "b, b inset, c, c inset")
class Fig1:
    def jobs(quick):
        return {"relax": bench("fig1b_maxwell_relaxation"), "log": bench("fig1b_inset_maxwell_relaxation_log"),
                "taps": bench("fig1c_maxwell_prescribed"), "tapping": one("fig1c_maxwell_tapping")}

    @staticmethod
    def split(P, taps_t):
        """The prescribed period cut into its taps (between the release of one and the contact of the next)."""
        bounds = [-np.inf] + [0.5 * (taps_t[i][1] + taps_t[i + 1][0]) for i in range(len(taps_t) - 1)] + [np.inf]
        t = np.asarray(P["t"])
        out = []
        for k in range(len(bounds) - 1):
            sel = (t >= bounds[k]) & (t < bounds[k + 1])
            if sel.any():
                out.append({key: np.asarray(v)[sel] for key, v in P.items()})
        return out

    def derive(J, R):
        relax, log, taps, tapping = (R[J[k][0]] for k in ("relax", "log", "taps", "tapping"))
        p = relax["parameters"]
        tau = p["c"] / p["k"]
        ts = relax["timeseries"]
        P = taps["period"]
        ev = an.events(P)
        contacts, releases = ev["contact"], ev["release"]
        return {"relax": ts, "log": log["timeseries"], "tau": tau, "period": P,
                "initial": relax["summary"]["initial_force"], "final": relax["summary"]["final_force"],
                "inflections": an.log_inflections(log["timeseries"]["t"], log["timeseries"]["force"]),
                "contact_tips": [c["tip"] for c in contacts], "release_tips": [r["tip"] for r in releases],
                "contact_surface": [c["surface"] for c in contacts], "final_surface": taps["summary"]["final_surface"],
                "taps_t": [(c["t"], r["t"]) for c, r in zip(contacts, releases)],
                "loops": [an.loop_energy(x) for x in Fig1.split(P, [(c["t"], r["t"]) for c, r in zip(contacts, releases)])],
                "max_force": float(np.max(P["force"])), "tapping": tapping["summary"], "step": _step(J["relax"][0])}

    def tables(d):
        return {"fig1b_relaxation.csv": {"t [s]": d["relax"]["t"], "force [N]": d["relax"]["force"]},
                "fig1b_inset_relaxation_log.csv": {"t [s]": d["log"]["t"], "force [N]": d["log"]["force"]},
                "fig1c_prescribed_taps.csv": _period_cols(d["period"])}

    def draw(d):
        fig, (s, a, b) = dr.new(3, width=1.0, widths=(1.4, 3.3, 3.5), height=2.9)
        dr.schematic(s, "fig1b_maxwell_relaxation", "Linear Maxwell")
        dr.label_panel(s, "a")
        ts = d["relax"]
        t_step, size = d["step"]
        a.plot(*(v * k for v, k in zip(dr.with_step(ts["t"], ts["force"], t_step), (1e6, 1e9))), color="k")
        a.set(xlabel="time $t$ (µs)", ylabel="holding force $F$ (nN)",
              title=f"stress relaxation, {_value(abs(size), 'm')} at {t_step * 1e6:g} µs")
        dr.make_room(a, top=0.1)
        ia = dr.inset(a, (0.62, 0.6), ("upper right",))
        lg = d["log"]
        m = lg["t"] > 0
        ia.semilogx(lg["t"][m] * 1e6, lg["force"][m] * 1e9, color="k")
        ia.axvline(d["tau"] * 1e6, color="0.5", ls=":", lw=0.8)
        ia.text(d["tau"] * 1e6, 0.55 * lg["force"][m].max() * 1e9, " $c/k$", fontsize=6.5, color="0.4")
        ia.set(xlabel="time after the step (µs)", ylabel="$F$ (nN)")
        dr.label_panel(a, "b")
        P = d["period"]
        styles = ["-", "--", ":"]
        t = np.asarray(P["t"])
        for k, sub in enumerate(Fig1.split(P, d["taps_t"])):
            n0 = len(b.lines)
            dr.fd(b, sub, lw=1.0)
            for line in b.lines[n0:]:
                line.set_linestyle(styles[k % 3])
            b.plot([], [], color="0.3", ls=styles[k % 3], label=f"tap {k + 1}")
        dr.fd_zoom(b, [P], pad=0.1)
        dr.fd_entries(b)
        b.set_title("three prescribed taps")
        dr.make_room(b, top=0.42)
        dr.legend(b, ("upper left", "upper center", "center right"), ncol=2, columnspacing=1.0)
        ib = dr.inset(b, (0.44, 0.5), ("upper right",))
        ib.plot(t * 1e6, np.asarray(P["tip"]) * 1e9, color="0.55", lw=0.8, label="tip")
        ib.plot(t * 1e6, np.asarray(P["surface"]) * 1e9, color="k", lw=1.0, label="surface")
        ib.set_ylim(-24, 14)
        ib.set(xlabel="time $t$ (µs)", ylabel="position (nm)")
        dr.legend(ib, ("lower right", "upper right", "lower left", "upper left"), fontsize=5.5, handlelength=1.2)
        dr.label_panel(b, "c")
        return dr.finish(fig)


# ============================================================================ Fig. 2 and S1
@register("fig2", "Linear Kelvin-Voigt: creep and the impact jump", "b, b inset, c, c inset")
class Fig2:
    def jobs(quick):
        return {"creep": bench("fig2b_kelvin_voigt_creep"), "inset": bench("fig2b_inset_kelvin_voigt_creep"),
                "tap": one("fig2c_kelvin_voigt_tapping")}

    def derive(J, R):
        creep, inset, tap = (R[J[k][0]] for k in ("creep", "inset", "tap"))
        p = creep["parameters"]
        P = tap["period"]
        ev = an.events(P)
        c = ev["contact"][0]
        rel = ev["release"][-1]
        return {"creep": creep["timeseries"], "inset": inset["timeseries"], "tau": p["c"] / p["k"], "c": p["c"],
                "inflections": an.log_inflections(creep["timeseries"]["t"], creep["timeseries"]["surface"]),
                "period": P, "T": 1 / tap["f0"], "jump": c["force_after"] - c["force_before"],
                "cv": p["c"] * abs(c["tip_velocity"]), "contact_gap": c["gap"], "contact_surface": c["surface"],
                "release_surface": rel["surface"], "max_indentation": -float(np.min(P["surface"])),
                "summary": tap["summary"], "step": _step(J["creep"][0]), "inset_step": _step(J["inset"][0])}

    def tables(d):
        return {"fig2b_creep_log.csv": {"t [s]": d["creep"]["t"], "surface [m]": d["creep"]["surface"]},
                "fig2b_inset_creep.csv": {"t [s]": d["inset"]["t"], "surface [m]": d["inset"]["surface"]},
                "fig2c_tapping_period.csv": _period_cols(d["period"])}

    def draw(d):
        fig, (s, a, b) = dr.new(3, width=1.0, widths=(2.6, 3.3, 3.5), height=2.9)
        dr.schematic(s, "fig2b_kelvin_voigt_creep", "Linear Kelvin–Voigt")
        dr.label_panel(s, "a")
        cr = d["creep"]
        m = cr["t"] > 0
        a.semilogx(cr["t"][m] * 1e6, cr["surface"][m] * 1e9, color="k")
        a.axvline(d["tau"] * 1e6, color="0.5", ls=":", lw=0.8)
        a.text(d["tau"] * 1e6, 0.25 * cr["surface"].min() * 1e9, " $c/k$", fontsize=7, color="0.4")
        a.set(xlabel="time after the load (µs, log scale)", ylabel="surface position $x_s$ (nm)",
              title=f"creep under {_value(d['step'][1], 'N')}")
        dr.make_room(a, top=0.08, bottom=0.05)
        # the inset: linear time around the load, long enough to show that the creep takes time
        ia = dr.inset(a, (0.5, 0.56), ("lower left",))
        ins = d["inset"]
        t_load = d["inset_step"][0]
        t, x = dr.with_step(ins["t"], ins["surface"], t_load)
        w = (t >= t_load - 2 * d["tau"]) & (t <= t_load + 8 * d["tau"])
        ia.plot((t[w] - t_load) * 1e6, x[w] * 1e9, color="k")
        lo = float(np.min(x[w])) * 1e9
        ia.set_ylim(1.12 * lo, -0.18 * lo)
        ia.set(xlabel="time after the load (µs)", ylabel="$x_s$ (nm)")
        dr.label_panel(a, "b")
        P = d["period"]
        dr.fd(b, P)
        dr.fd_zoom(b, [P], pad=0.5)
        dr.fd_entries(b)
        b.set_title("tapping: the impact jump")
        dr.make_room(b, top=0.25)
        # the inset: tip, surface and force around the contact (the force on its own axis)
        ib = dr.inset(b, (0.54, 0.56), ("upper right",))
        tt = _t_rel(P, d["T"])
        tip = np.asarray(P["tip"]) * 1e9
        surf = np.asarray(P["surface"]) * 1e9
        deepest = float(np.min(surf))
        near = tip < -0.9 * deepest                      # the tip within an indentation above the rest surface
        half = float(np.max(np.abs(tt[near]))) if near.any() else 0.05
        w = np.abs(tt) <= half
        ib.plot(tt[w], tip[w], color="0.6", lw=0.8)
        ib.plot(tt[w], surf[w], color="k", lw=1.0)
        ib.set_xlim(-half, half)
        ib.set_ylim(1.15 * deepest, -1.0 * deepest)
        ib.xaxis.set_major_locator(dr.ticks(3))
        ib.set(xlabel="$t/T$ (0: deepest)", ylabel="position (nm)")
        ib2 = ib.twinx()
        ib2.patch.set_visible(False)              # (the twin of an inset is a figure-level axes: see-through)
        f = np.asarray(P["force"])[w] * 1e9
        ib2.plot(tt[w], f, color=dr.INSET_FORCE, lw=0.8)
        span = float(np.ptp(f)) or 1.0
        ib2.set_ylim(f.min() - 0.12 * span, f.max() + 0.08 * span)
        dr.inner_ticks(ib2.yaxis, f.min(), f.max())
        ib2.tick_params(labelsize=6.5, colors=dr.INSET_FORCE, pad=2)
        ib2.set_ylabel("$F_{ts}$ (nN)", fontsize=7, color=dr.INSET_FORCE, labelpad=1.5)
        b.plot([], [], color="0.6", lw=0.8, label="inset: tip")
        b.plot([], [], color="k", lw=1.0, label="inset: surface")
        b.plot([], [], color=dr.INSET_FORCE, lw=0.8, label="inset: $F_{ts}$ (right axis)")
        dr.legend(b, ("lower right", "center right", "upper left"))
        dr.label_panel(b, "c")
        return dr.finish(fig)


@register("figS1", "Kelvin-Voigt surface response against the dashpot constant", "S1")
class FigS1:
    SLS_C = (5e-5, 1e-4, 2e-4)          # the paper's SLS dashpot, and twice and four times as stiff

    def jobs(quick):
        sls = FigS1.SLS_C[::2] if quick else FigS1.SLS_C
        return {"taps": taps("figS1_kelvin_voigt_damping", quick, [1e-6, 3e-5]),
                "sls": [Job("tap", "figS3_sls_tapping", (("c", float(c)),)) for c in sls]}

    def derive(J, R):
        def dissipation(jobs):
            return [{"c": dict(j.given)["c"], "E_ts": R[j]["summary"]["dissipated_energy"],
                     "E_dash": R[j]["summary"]["dashpot_dissipation"]} for j in jobs]
        rows = []
        for j in J["taps"]:
            r = R[j]
            P = r["period"]
            ev = an.events(P)
            rel = ev["release"][-1]
            i_turn = int(np.argmin(P["tip"]))
            rows.append({"c": dict(j.given)["c"], "period": P, "T": 1 / r["f0"],
                         "release_fraction": rel["surface"] / float(np.min(P["surface"])),
                         "release_delay": (rel["t"] - float(P["t"][i_turn])) * r["f0"],
                         "contact_fraction": r["summary"]["contact_fraction"]})
        return {"rows": rows, "kv_c": dissipation(J["taps"]), "sls_c": dissipation(J["sls"])}

    def tables(d):
        out = {}
        for r in d["rows"]:
            out[f"figS1_kelvin_voigt_c{r['c']:g}.csv"] = _period_cols(r["period"])
        return out

    def draw(d):
        fig, axes = dr.new(len(d["rows"]), width=2.6)
        smin = min(float(np.min(r["period"]["surface"])) for r in d["rows"]) * 1e9
        for ax, r in zip(axes, d["rows"]):
            P = r["period"]
            tt = _t_rel(P, r["T"])
            tip, surf = np.asarray(P["tip"]) * 1e9, np.asarray(P["surface"]) * 1e9
            top = -1.5 * smin
            near = tip < top
            span = float(np.max(np.abs(tt[near]))) if near.any() else 0.25
            w = np.abs(tt) < 1.6 * span       # the surface's nanometres, not the tip's 100 nm swing
            ax.plot(tt[w], tip[w], color="0.5", lw=0.9, label="tip")
            ax.plot(tt[w], surf[w], color="k", label="surface")
            c = np.asarray(P["contact"])[w] > 0.5
            ax.fill_between(tt[w], 1.3 * smin, top, where=c, color="0.92", lw=0, label="in contact")
            ax.set_ylim(1.3 * smin, top)
            ax.set(xlabel="time $t/T$ (0: deepest tip position)", ylabel="position (nm)",
                   title=f"$c$ = {_value(r['c'], 'N*s/m')}")
            dr.legend(ax, ("lower right", "lower left", "upper center"), fontsize=6)
        return dr.finish(fig)


# ============================================================================ Fig. 3, S2
@register("fig3", "Stress relaxation of the SLS, Wiechert and Nafion models", "b, d, f and insets")
class Fig3:
    MODELS = (("b", "sls"), ("d", "wiechert"), ("f", "nafion"))

    def jobs(quick):
        out = {}
        for p, m in Fig3.MODELS:
            out[m] = bench(f"fig3{p}_{m}_relaxation")
            out[m + "_log"] = bench(f"fig3{p}_inset_{m}_relaxation_log")
        return out

    def derive(J, R):
        d = {}
        for p, m in Fig3.MODELS:
            r, lg = R[J[m][0]], R[J[m + "_log"][0]]
            d[m] = {"ts": r["timeseries"], "log": lg["timeseries"], "initial": r["summary"]["initial_force"],
                    "final": r["summary"]["final_force"], "times": r["summary"].get("relaxation_times", []),
                    "inflections": an.log_inflections(lg["timeseries"]["t"], lg["timeseries"]["force"]),
                    "parameters": r["parameters"]}
        d["step"] = _step(J["nafion"][0])
        ts = d["nafion"]["ts"]
        after = ts["t"] > d["step"][0] * (1 + 1e-9)
        dF = np.gradient(ts["force"][after], ts["t"][after])
        dA = np.gradient(ts["x_A"][after], ts["t"][after])
        good = np.abs(dA) > 1e-3 * np.max(np.abs(dA))
        d["nafion_ratio"] = dF[good] / dA[good]
        k2 = ts["force_k2"]
        d["k2_force"] = k2
        return d

    def tables(d):
        out = {}
        for p, m in Fig3.MODELS:
            ts, lg = d[m]["ts"], d[m]["log"]
            cols = {"t [s]": ts["t"], "force [N]": ts["force"]}
            for k, v in ts.items():
                if k.startswith("force_") or k.startswith("x_"):
                    cols[f"{k} [{'N' if k.startswith('force_') else 'm'}]"] = v
            out[f"fig3{p}_{m}_relaxation.csv"] = cols
            out[f"fig3{p}_inset_{m}_relaxation_log.csv"] = {"t [s]": lg["t"], "force [N]": lg["force"]}
        return out

    SCHEMATIC = {"sls": ("a", "Standard linear solid"), "wiechert": ("c", "Wiechert"), "nafion": ("e", "Nafion")}
    TITLES = {"sls": "SLS", "wiechert": "Wiechert", "nafion": "Nafion"}

    def draw(d):
        fig, axes = dr.new(2, nrows=3, width=1.0, widths=(2.7, 3.6), height=2.45)
        for row, (p, m) in enumerate(Fig3.MODELS):
            s, ax = axes[2 * row], axes[2 * row + 1]
            letter, name = Fig3.SCHEMATIC[m]
            dr.schematic(s, f"fig3{p}_{m}_relaxation", name)
            dr.label_panel(s, letter)
            ts = d[m]["ts"]
            t_step, size = d["step"]
            ax.plot(*(v * k for v, k in zip(dr.with_step(ts["t"], ts["force"], t_step), (1e6, 1e9))), color="k",
                    label="total")
            if m == "nafion":
                ax.plot(ts["t"] * 1e6, np.abs(ts["force_k2"]) * 1e9, color="0.5", ls="--", lw=1.0,
                        label="|force| of the arm $k_2$–$c_2$")
            ax.set(xlabel="time $t$ (µs)", ylabel="holding force $F$ (nN)",
                   title=f"{Fig3.TITLES[m]}: {_value(abs(size), 'm')} at {t_step * 1e6:g} µs")
            dr.make_room(ax, top=0.5)
            if m == "nafion":
                dr.legend(ax, ("center right", "lower right"))
            ia = dr.inset(ax, (0.66, 0.5), ("upper right",))
            lg = d[m]["log"]
            w = lg["t"] > 0
            ia.semilogx(lg["t"][w] * 1e6, lg["force"][w] * 1e9, color="k")
            for tau in d[m]["times"]:
                ia.axvline(tau * 1e6, color="0.6", ls=":", lw=0.8)
            ia.set(xlabel="time after the step (µs)", ylabel="$F$ (nN)")
            dr.label_panel(ax, p)
        return dr.finish(fig)


@register("figS2", "Creep: immediate elastic response of the SLS, none for Kelvin-Voigt", "S2")
class FigS2:
    def jobs(quick):
        return {"sls": bench("figS2_sls_creep"), "kv": bench("fig2b_inset_kelvin_voigt_creep")}

    def derive(J, R):
        s, k = R[J["sls"][0]], R[J["kv"][0]]
        p = s["parameters"]
        (t_step, force), (t_kv, _) = _step(J["sls"][0]), _step(J["kv"][0])
        return {"sls": s["timeseries"], "kv": k["timeseries"], "sls_instant": s["summary"]["instant_displacement"],
                "kv_instant": k["summary"]["instant_displacement"], "sls_final": s["summary"]["final_displacement"],
                "expected_instant": force / (p["k_e"] + p["k"]), "expected_final": force / p["k_e"],
                "t_step": {"sls": t_step, "kv": t_kv}, "force": force}

    def tables(d):
        return {"figS2_sls_creep.csv": {"t [s]": d["sls"]["t"], "surface [m]": d["sls"]["surface"]},
                "figS2_kelvin_voigt_creep.csv": {"t [s]": d["kv"]["t"], "surface [m]": d["kv"]["surface"]}}

    def draw(d):
        fig, (a, b) = dr.new(2, width=3.2)
        ts0 = d["t_step"]["sls"]
        t, x = dr.with_step(d["sls"]["t"], d["sls"]["surface"], ts0)
        a.plot(t * 1e6, x * 1e9, color="k")
        a.set(xlabel="time $t$ (µs)", ylabel="surface position $x_s$ (nm)",
              title=f"SLS, {_value(d['force'], 'N')} from {ts0 * 1e6:g} µs")
        for key, lab, c in (("sls", "SLS", "k"), ("kv", "Kelvin–Voigt", dr.RETRACT)):
            ts, t0 = d[key], d["t_step"][key]
            t, x = dr.with_step(ts["t"], ts["surface"], t0)
            w = (t >= t0 - 0.1e-6) & (t <= t0 + 1e-6)
            b.plot((t[w] - t0) * 1e6, x[w] * 1e9, color=c, label=lab)
        b.set(xlabel="time after the load (µs)", ylabel="$x_s$ (nm)", title="the first microsecond")
        dr.legend(b)
        dr.label_panel(a, "a")
        dr.label_panel(b, "b")
        return dr.finish(fig)


@register("figS3", "Force-distance curves of the Wiechert and SLS models", "S3")
class FigS3:
    def jobs(quick):
        return {"wiechert": one("figS3_wiechert_tapping"), "sls": one("figS3_sls_tapping")}

    def derive(J, R):
        d = {}
        for k in ("wiechert", "sls"):
            r = R[J[k][0]]
            P = r["period"]
            d[k] = {"period": P, "minima": an.fd_minima(P), "jump": an.largest_jump(P),
                    "max_force": r["summary"]["max_force"], "E": r["summary"]["dissipated_energy"]}
        return d

    def tables(d):
        return {f"figS3_{k}_period.csv": _period_cols(d[k]["period"]) for k in ("wiechert", "sls")}

    def draw(d):
        fig, (a,) = dr.new(1, width=4.2, height=3.1)
        for k, c in (("wiechert", dr.APPROACH), ("sls", dr.SECOND)):
            dr.fd(a, d[k]["period"], color=c, label=k.title() if k != "sls" else "SLS")
        dr.fd_zoom(a, [d["wiechert"]["period"], d["sls"]["period"]], pad=0.5)
        dr.dir_entries(a)
        dr.make_room(a, top=0.45)
        dr.legend(a, ("center right", "lower right", "upper left"))
        # the two minima of each curve lie a fraction of a nanometre apart: a zoom on them
        ia = dr.inset(a, (0.56, 0.52), ("upper right",))
        lo = min(d[k]["minima"]["release_tip"] for k in ("wiechert", "sls"))
        hi = max(d[k]["minima"]["contact_tip"] for k in ("wiechert", "sls"))
        fmin = min(d[k]["minima"]["min_force"] for k in ("wiechert", "sls"))
        for k, c in (("wiechert", dr.APPROACH), ("sls", dr.SECOND)):
            dr.fd(ia, d[k]["period"], color=c, lw=0.9)
        pad = max(hi - lo, 1e-11) * 1e9
        ia.set_xlim(lo * 1e9 - pad, hi * 1e9 + pad)
        ia.set_ylim(fmin * 1e9 - 0.3, fmin * 1e9 + 2.5)
        ia.xaxis.set_major_locator(dr.ticks(3))
        ia.set_xlabel("$z_{tip}$ (nm)")
        ia.set_ylabel("$F_{ts}$ (nN)")
        ia.set_title("zoom on the two minima", fontsize=6.5, pad=2)
        return dr.finish(fig)


# ============================================================================ Fig. 4, 5
def _static_split(r):
    """Conservative (DMT + van der Waals) and dissipative parts of a static law's force over its period."""
    P = r["period"]
    p = r["parameters"]
    from ..network.static import hertz, repulsion
    delta = np.asarray(P["indentation"])
    cons = np.asarray(P["F_vdw"]) + repulsion(hertz(p), np.clip(delta, 0, None))
    diss = np.asarray(P["force"]) - cons
    return cons, diss


@register("fig4", "DMT-García and DMT-Gotsmann: conservative, dissipative and total force", "a, b and insets")
class Fig4:
    def jobs(quick):
        return {"garcia": one("fig4a_dmt_garcia_tapping"), "gotsmann": one("fig4b_dmt_gotsmann_tapping")}

    def derive(J, R):
        d = {}
        for k in ("garcia", "gotsmann"):
            r = R[J[k][0]]
            P = r["period"]
            cons, diss = _static_split(r)
            t, keep = an.unique_time(P)
            tip = np.asarray(P["tip"])[keep]
            i = int(np.argmin(tip))
            t_star = t[i]
            f = np.asarray(P["force"])[keep]
            big = np.abs(f) > 0.05 * np.max(np.abs(f))
            half = 1.2 * float(np.max(np.abs(t[big] - t_star))) if big.any() else 0.1 / r["f0"]
            S = {name: an.symmetry(t, v[keep], t_star, half) for name, v in (("cons", cons), ("diss", diss),
                                                                            ("total", np.asarray(P["force"])))}
            vz = np.asarray(P["tip_velocity"])
            dz = np.diff(np.asarray(P["tip"]))
            wd = -0.5 * (diss[1:] + diss[:-1]) * dz
            out_contact = (np.asarray(P["contact"])[1:] < 0.5) & (np.asarray(P["contact"])[:-1] < 0.5)
            d[k] = {"period": P, "cons": cons, "diss": diss, "S": S, "T": 1 / r["f0"], "t_star": t_star, "half": half,
                    "minima": an.fd_minima(P), "diss_out_of_contact": float(np.sum(wd[out_contact]) / np.sum(wd)),
                    "summary": r["summary"], "vz": vz}
        return d

    def tables(d):
        out = {}
        for p, k in (("a", "garcia"), ("b", "gotsmann")):
            cols = _period_cols(d[k]["period"], with_nodes=False)
            cols["conservative [N]"] = d[k]["cons"]
            cols["dissipative [N]"] = d[k]["diss"]
            out[f"fig4{p}_dmt_{k}_forces.csv"] = cols
        return out

    def draw(d):
        fig, axes = dr.new(2, width=3.6, height=3.0)
        for ax, (p, k) in zip(axes, (("a", "garcia"), ("b", "gotsmann"))):
            x = d[k]
            P = x["period"]
            z = np.asarray(P["tip"]) * 1e9
            down = np.asarray(P["tip_velocity"]) < 0
            for vals, name, col in ((x["cons"], "conservative", "0.55"), (x["diss"], "dissipative", "#2ca02c"),
                                    (np.asarray(P["force"]), "total", "k")):
                for sel, ls in ((down, "-"), (~down, "--")):
                    v = np.where(sel, vals, np.nan)
                    ax.plot(z, v * 1e9, color=col, ls=ls, lw=1.1, label=name if ls == "-" else None)
            dr.fd_zoom(ax, [P], pad=0.5)
            ax.set(xlabel="tip position $z_{tip}$ (nm)", ylabel="force (nN)",
                   title="DMT-García" if k == "garcia" else "DMT-Gotsmann")
            dr.make_room(ax, top=0.42)
            ia = dr.inset(ax, (0.58, 0.5), ("upper right",))
            t = (np.asarray(P["t"]) - x["t_star"]) / x["T"]
            w = np.abs(t) < 1.5 * x["half"] / x["T"]
            for vals, col in ((x["cons"], "0.55"), (x["diss"], "#2ca02c"), (np.asarray(P["force"]), "k")):
                ia.plot(t[w], vals[w] * 1e9, color=col, lw=0.9)
            ia.axvline(0, color="0.7", lw=0.6)
            ia.set(xlabel="$t/T$ (0: deepest)", ylabel="force (nN)")
            dr.label_panel(ax, p)
        dr.dir_entries(axes[0])
        axes[0].plot([], [], color="0.7", lw=0.6, label="inset: the turning point")
        dr.shared_legend(fig, axes[0])
        return dr.finish(fig)


@register("fig5", "Standard nonlinear solid: force-distance curve", "b and inset")
class Fig5:
    def jobs(quick):
        return {"tap": one("fig5_snls_tapping")}

    def derive(J, R):
        r = R[J["tap"][0]]
        return {"period": r["period"], "T": 1 / r["f0"], "minima": an.fd_minima(r["period"]), "summary": r["summary"]}

    def tables(d):
        return {"fig5_snls_period.csv": _period_cols(d["period"])}

    def draw(d):
        fig, (s, a) = dr.new(2, width=1.0, widths=(3.4, 4.0), height=3.0)
        dr.schematic(s, "fig5_snls_tapping", "Standard nonlinear solid")
        dr.label_panel(s, "a")
        P = d["period"]
        dr.fd(a, P)
        dr.fd_zoom(a, [P], pad=0.8)
        dr.fd_entries(a)
        dr.make_room(a, top=0.42)
        ia = dr.inset(a, (0.56, 0.52), ("upper right",))
        tt = _t_rel(P, d["T"])
        surf, node = np.asarray(P["surface"]) * 1e9, np.asarray(P["x_n1"]) * 1e9
        t0, t1 = dr.active_window(tt, [surf, node])
        w = (tt >= t0) & (tt <= t1)
        ia.plot(tt[w], surf[w], color="k")
        ia.plot(tt[w], node[w], color=dr.NODE_COLORS[0])
        ia.xaxis.set_major_locator(dr.ticks(3))
        ia.set(xlabel="$t/T$ (0: deepest)", ylabel="position (nm)")
        a.plot([], [], color="k", label="inset: surface")
        a.plot([], [], color=dr.NODE_COLORS[0], label="inset: dashpot node n1")
        dr.shared_legend(fig, a, ncol=4)
        dr.label_panel(a, "b")
        return dr.finish(fig)


# ============================================================================ Figs. 6-10
QUICK_FD = [25e3, 175e3]
QUICK_FREQ_SP = [0.3, 0.7]
QUICK_RANGE = [10e3, 75e3, 200e3]         # the paper's 10-200 kHz, coarsely


def QUICK_FLAG(J):
    """Whether the jobs ``J`` are the quick grid (the registry marks it)."""
    return bool(J.get("_quick"))


def _fd_draw(ax, runs, title=None):
    """Force-distance curves at several frequencies (each frequency its colour, approach solid, retract
    dashed), zoomed on the interaction, the top of the panel left free for the frequency inset. The
    legend is the figure's (:func:`_shared_entries`)."""
    for r in runs:
        dr.fd(ax, r["period"], color=dr.freq_color(r["f0"]), lw=1.0)
    dr.fd_zoom(ax, [r["period"] for r in runs], pad=0.25)
    dr.make_room(ax, top=0.5)
    if title:
        ax.set_title(title)


def _shared_entries(fig, ax, freqs=(), setpoints=(), directions=True, ncol=None):
    """One legend below the figure: the frequencies' colours, the setpoints' colours, approach and retract."""
    for f in sorted(set(freqs)):
        ax.plot([], [], color=dr.freq_color(f), lw=1.5, label=f"{f / kHz:g} kHz")
    for sp in sorted(set(setpoints)):
        ax.plot([], [], color=dr.setpoint_color(sp), lw=1.5, marker="o", ms=2.5, label=f"$A_1/A_{{01}}$ = {sp:g}")
    if directions:
        dr.dir_entries(ax)
    n = len(set(freqs)) + len(set(setpoints)) + 2 * bool(directions)
    dr.shared_legend(fig, ax, ncol=ncol or min(n, 8))


def _freq_inset(ax, g, size=(0.55, 0.47)):
    """The inset of dissipation against frequency, one curve per setpoint, each labelled at its end."""
    ia = dr.inset(ax, size, ("upper right", "upper left"))
    cols = [dr.setpoint_color(sp) for sp in g["setpoint"]]
    ends = []
    for k, sp in enumerate(g["setpoint"]):
        ia.plot(g["f0"] / kHz, g["E"][:, k] / EV, "o-", ms=2, lw=0.9, color=cols[k])
        ok = np.isfinite(g["E"][:, k])
        if ok.any():
            i = int(np.nonzero(ok)[0][-1])
            ends.append((g["f0"][i] / kHz, g["E"][i, k] / EV, f"{sp:g}", cols[k]))
    dr.end_labels(ia, ends, fontsize=5.5)
    ia.set(xlabel="$f_0$ (kHz)", ylabel="$E_{ts}$ (eV)")
    ia.set_title("$E_{ts}$ per setpoint $A_1/A_{01}$", fontsize=6, pad=2)
    lo, hi = g["f0"][0] / kHz, g["f0"][-1] / kHz
    ia.set_xlim(lo - 0.04 * (hi - lo), hi + 0.2 * (hi - lo))
    return ia


def _setpoint_panel(ax, g):
    """Dissipation against setpoint, one curve per frequency, with the inset of its slope."""
    cols = [dr.freq_color(f) for f in g["f0"]]
    for i, f in enumerate(g["f0"]):
        x = np.where(np.isfinite(g["A"][i]), g["A"][i], g["setpoint"])
        ax.plot(x, g["E"][i] / EV, "o-", ms=2.5, color=cols[i])
    ax.set(xlabel="setpoint $A_1/A_{01}$", ylabel="$E_{ts}$ (eV per cycle)")
    dr.make_room(ax, top=0.55)
    ia = dr.inset(ax, (0.62, 0.5), ("upper right", "upper left"))
    lo, hi = np.inf, -np.inf
    for i, f in enumerate(g["f0"]):
        s = an.slope(g["setpoint"], g["E"][i]) / EV
        ia.plot(g["setpoint"], s, "o-", ms=2, lw=0.8, color=cols[i])
        peak = an.argmax_setpoint(g["setpoint"], g["E"][i])
        if peak is not None:
            lo, hi = min(lo, peak), max(hi, peak)
    ia.axhline(0, color="0.6", lw=0.6)
    if np.isfinite(lo):
        ia.set_xlim(max(lo - 0.2, g["setpoint"][0]), min(hi + 0.2, g["setpoint"][-1]))
        inside = (g["setpoint"] >= lo - 0.2) & (g["setpoint"] <= hi + 0.2)
        vals = np.array([an.slope(g["setpoint"], g["E"][i])[inside] / EV for i in range(len(g["f0"]))])
        if vals.size and np.isfinite(vals).any():
            m = np.nanmax(np.abs(vals))
            ia.set_ylim(-1.1 * m, 1.1 * m)
    ia.set(xlabel="$A_1/A_{01}$", ylabel="slope (eV)")
    ia.set_title("$dE_{ts}/d(A_1/A_{01})$: 0 at the maximum", fontsize=6, pad=2)
    return ia


def _responses(ax, runs, nodes, title=None):
    """Surface and dashpot nodes over a period at two frequencies (solid, dashed), zoomed in time on
    where they move."""
    styles = ["-", "--"]
    for r, ls in zip(runs, styles):
        P = r["period"]
        tt = _t_rel(P, 1 / r["f0"])
        ax.plot(tt, np.asarray(P["surface"]) * 1e9, color="k", ls=ls)
        for nd, c in zip(nodes, dr.NODE_COLORS):
            ax.plot(tt, np.asarray(P[f"x_{nd}"]) * 1e9, color=c, ls=ls)
    lo, hi = np.inf, -np.inf
    for r in runs:                   # each frequency's window on its own t/T axis, the union of them
        P = r["period"]
        a, b = dr.active_window(_t_rel(P, 1 / r["f0"]), [P["surface"]] + [P[f"x_{nd}"] for nd in nodes],
                                share=0.1, margin=0.3)
        lo, hi = min(lo, a), max(hi, b)
    ax.set_xlim(lo, hi)
    ax.plot([], [], color="k", label="surface")
    for nd, c in zip(nodes, dr.NODE_COLORS):
        ax.plot([], [], color=c, label=f"dashpot node {nd}")
    for r, ls in zip(runs, styles):
        ax.plot([], [], color="0.4", ls=ls, label=f"{r['f0'] / kHz:g} kHz")
    ax.set(xlabel="time $t/T$ (0: deepest tip position)", ylabel="position (nm)")
    dr.make_room(ax, top=0.0, bottom=0.3)
    dr.legend(ax, ("lower right", "lower left", "center right"), fontsize=6, ncol=2, columnspacing=1.0)
    if title:
        ax.set_title(title)


def _fd_rows(J, R, slot):
    return [dict(R[j], f0=dict(j.given)["f0"]) for j in J[slot]]


@register("fig6", "Kelvin-Voigt, DMT-García, DMT-Gotsmann: force-distance curves and dissipation vs frequency",
          "a, b, c and insets")
class Fig6:
    MODELS = (("a", "kelvin_voigt", "Kelvin–Voigt"), ("b", "dmt_garcia", "DMT-García"), ("c", "dmt_gotsmann", "DMT-Gotsmann"))

    def jobs(quick):
        out = {}
        for p, m, _ in Fig6.MODELS:
            out[m + "_fd"] = taps(f"fig6{p}_{m}_force_distance", quick, QUICK_FD)
            out[m] = chains(f"fig6{p}_{m}_sweep", quick, QUICK_RANGE, [0.3, 0.7])
        return out

    def derive(J, R):
        return {m: {"fd": _fd_rows(J, R, m + "_fd"), "grid": an.grid_of(J[m], R)} for _, m, _ in Fig6.MODELS}

    def tables(d):
        out = {}
        for p, m, _ in Fig6.MODELS:
            out[f"fig6{p}_inset_{m}_dissipation_vs_frequency.csv"] = _grid_cols(d[m]["grid"])
            for r in d[m]["fd"]:
                out[f"fig6{p}_{m}_force_distance_{r['f0'] / kHz:g}kHz.csv"] = _period_cols(r["period"], False)
        return out

    def draw(d):
        fig, axes = dr.new(3, width=3.3, height=3.1)
        for ax, (p, m, name) in zip(axes, Fig6.MODELS):
            _fd_draw(ax, d[m]["fd"], name)
            _freq_inset(ax, d[m]["grid"])
            dr.label_panel(ax, p)
        _shared_entries(fig, axes[0], [r["f0"] for m in d for r in d[m]["fd"]])
        return dr.finish(fig)


class _Dissipation:
    """Figs. 7, 8 and 10: force-distance curves (a) with dissipation against frequency (inset), dissipation
    against setpoint (b) with its slope (inset), surface and dashpot responses at two frequencies (c)."""
    fig = ""
    model = ""
    name = ""
    nodes = ()

    @classmethod
    def scenes(cls):
        f, m = cls.fig, cls.model
        return (f"fig{f}a_{m}_force_distance", f"fig{f}a_inset_{m}_frequency_sweep", f"fig{f}b_{m}_sweep",
                f"fig{f}c_{m}_responses")

    @classmethod
    def jobs(cls, quick):
        a, ai, b, c = cls.scenes()
        sp = chains(b, quick, cls.quick_f, cls.quick_sp)
        return {"fd": taps(a, quick, QUICK_FD), "freq": chains(ai, quick, QUICK_RANGE, QUICK_FREQ_SP, reuse=sp),
                "sp": sp, "resp": taps(c, quick, QUICK_FD)}

    quick_f = [25e3, 175e3]
    quick_sp = [0.3, 0.4, 0.5, 0.6, 0.7]

    @classmethod
    def derive(cls, J, R):
        g = an.grid_of(J["sp"], R)
        peaks = an.setpoint_maxima(g)
        fd = _fd_rows(J, R, "fd")
        freq = an.grid_of(J["freq"], R, setpoints=grid_setpoints(cls.scenes()[1], QUICK_FLAG(J), QUICK_FREQ_SP))
        return {"fd": fd, "freq": freq, "sp": g, "peaks": peaks, "resp": _fd_rows(J, R, "resp"),
                "fd_minima": [an.fd_minima(r["period"]) for r in fd]}

    @classmethod
    def tables(cls, d):
        f, m = cls.fig, cls.model
        out = {f"fig{f}a_inset_{m}_dissipation_vs_frequency.csv": _grid_cols(d["freq"]),
               f"fig{f}b_{m}_dissipation_vs_setpoint.csv": _grid_cols(d["sp"])}
        g = d["sp"]
        sl = np.array([an.slope(g["setpoint"], g["E"][i]) for i in range(len(g["f0"]))])
        out[f"fig{f}b_inset_{m}_slope.csv"] = {"f0 [Hz]": np.repeat(g["f0"], len(g["setpoint"])),
                                              "setpoint_target": np.tile(g["setpoint"], len(g["f0"])),
                                              "dE_dsetpoint [J]": sl.ravel()}
        for r in d["fd"]:
            out[f"fig{f}a_{m}_force_distance_{r['f0'] / kHz:g}kHz.csv"] = _period_cols(r["period"])
        for r in d["resp"]:
            out[f"fig{f}c_{m}_responses_{r['f0'] / kHz:g}kHz.csv"] = _period_cols(r["period"])
        return out

    @classmethod
    def draw(cls, d):
        fig, (a, b, c) = dr.new(3, width=3.4, height=3.1)
        _fd_draw(a, d["fd"], "force–distance")
        _freq_inset(a, d["freq"])
        _setpoint_panel(b, d["sp"])
        b.set_title("dissipation against setpoint")
        _responses(c, d["resp"], cls.nodes, "surface and dashpots")
        for ax, p in zip((a, b, c), "abc"):
            dr.label_panel(ax, p)
        _shared_entries(fig, a, [r["f0"] for r in d["fd"]] + list(d["sp"]["f0"]))
        fig.suptitle(cls.name, fontsize=9.5)
        return dr.finish(fig, pad_top=0.04)


@register("fig7", "Nafion, c1 = c2: dissipation falls with frequency", "a, b, c and insets")
class Fig7(_Dissipation):
    fig, model, name, nodes = "7", "nafion", "Nafion, $c_1 = c_2 = 10^{-5}$ N s/m", ("A", "B")

    def evidence(quick):
        f = [25e3, 175e3]
        return {"ev_h0": chains("fig7b_nafion_sweep", quick, f, Fig7.quick_sp, variant=HAMAKER0, f0=f)}

    def explain(J, R):
        base = an.grid_of(J["sp"], R)
        variants = {"the dashpots' dissipation E_dash instead of E_ts": an.grid_of(J["sp"], R, key="dashpot_dissipation"),
                    "the Cleveland estimate from amplitude and phase": an.grid_of(J["sp"], R, key="cleveland_dissipation"),
                    "a rerun without the attraction (tip.hamaker 0)": an.grid_of(J["ev_h0"], R)}

        def inside(g):
            return all(x is not None and 0.4 <= x <= 0.5 for x in an.setpoint_maxima(g))
        parts = [f"{name}: {an.maxima_text(g)}" for name, g in variants.items()]
        good = [name for name, g in variants.items() if inside(g)]
        lefts = sum(an.maxima_shift_left(g) for g in variants.values())
        pb = [x for x in an.setpoint_maxima(base) if x is not None]
        text = ("Maxima with other choices: " + "; ".join(parts) + ". "
                + (f"They lie in [0.4, 0.5] with {', '.join(good)}. " if good else
                   "None of them brings every maximum into [0.4, 0.5] (E_ts: from "
                   f"{min(pb):.2f} to {max(pb):.2f}): the positions are the sample's, not a matter of how "
                   "dissipation is measured, and the attraction moves them only part of the way. ")
                + f"The maxima move left with frequency in {lefts} of {len(variants)} variants, as the paper says.")
        return {"nafion7_peak_range": text}


@register("fig8", "Nafion, c2 ≫ c1: a dissipation maximum in frequency", "a, b, c and insets")
class Fig8(_Dissipation):
    fig, model, name, nodes = "8", "nafion", "Nafion, $c_1 = 0.5\\times10^{-5}$, $c_2 = 10^{-3}$ N s/m", ("A", "B")
    quick_f = [25e3, 75e3, 175e3]

    EV_F = [25e3, 50e3, 75e3, 100e3, 125e3, 175e3]
    EV_SP = [0.2, 0.4, 0.6, 0.8]

    def evidence(quick):
        f = [25e3, 75e3, 175e3] if quick else Fig8.EV_F
        sp = [0.4] if quick else Fig8.EV_SP
        sc = "fig8a_inset_nafion_frequency_sweep"
        return {"ev_h0": chains(sc, variant=HAMAKER0, f0=f, setpoints=sp),
                "ev_1mode": chains(sc, variant=ONE_MODE, f0=f, setpoints=sp),
                "ev_swap": chains(sc, variant=(("c1", 100e-5), ("c2", 0.5e-5)), f0=f, setpoints=sp)}

    def explain(J, R):
        sp = sorted(J["ev_h0"][0].setpoints)
        variants = {"E_dash instead of E_ts": an.grid_of(J["freq"], R, key="dashpot_dissipation", setpoints=sp),
                    "the Cleveland estimate": an.grid_of(J["freq"], R, key="cleveland_dissipation", setpoints=sp),
                    "without the attraction (tip.hamaker 0)": an.grid_of(J["ev_h0"], R),
                    "one cantilever mode (Q = 220)": an.grid_of(J["ev_1mode"], R)}
        swap = an.grid_of(J["ev_swap"], R)

        def show(grid):
            return ", ".join(f"{s:g}: {_fmt(f, 'kHz')}" for s, f in zip(grid["setpoint"], _fpeaks(grid)))

        def near75(grid):
            return all(f is not None and 50 < f <= 100 for f in _fpeaks(grid))
        moved = [name for name, g in variants.items() if near75(g)]
        inner = [f for f, k in zip(_fpeaks(swap), range(len(swap["setpoint"])))
                 if f is not None and swap["f0"][0] / kHz < f < swap["f0"][-1] / kHz]
        from .jobs import load
        p = load("fig8b_nafion_sweep").parameters
        tau = p["c1"] / (p["k1"] + p["k2"])
        at75 = [R[j] for j in J["fd"] if dict(j.given)["f0"] == 75e3]
        contact = at75[0]["summary"]["contact_fraction"] / 75e3 if at75 else None
        g = an.grid_of(J["sp"], R)
        f = list(g["f0"])
        text = ("Frequency of the largest dissipation per setpoint with other choices: "
                + "; ".join(f"{name}: {show(gr)}" for name, gr in variants.items()) + ". "
                + (f"{', '.join(moved)} move it to 75 kHz. " if moved else
                   "None moves it to 75 kHz: it is set by the sample. ")
                + "The other reading of the Nafion drawing, the stiff dashpot as the lone one (c1 = 100e-5, "
                f"c2 = 0.5e-5 N s/m), gives {show(swap)}: "
                + ("a maximum inside the range. " if inner else "no maximum inside the range. ")
                + f"With the arm k2-c2 nearly rigid, the sample relaxes through the lone dashpot c1 in c1/(k1 + k2) = "
                f"{tau * 1e6:.2g} us" + (f"; the tip stays in contact {contact * 1e6:.2g} us per tap at 75 kHz (z_c = 80 nm)"
                                          if contact else "") + ".")
        if 25e3 in f and 75e3 in f:
            up = g["E"][f.index(75e3)] > g["E"][f.index(25e3)]
            lo = [s for s, u in zip(g["setpoint"], up) if u]
            hi = [s for s, u in zip(g["setpoint"], up) if not u]
            text += (" On the paper's four frequencies (25, 75, 125, 175 kHz) E_ts grows from 25 to 75 kHz at setpoints "
                     + (", ".join(f"{x:g}" for x in lo) or "none") + " and falls at "
                     + (", ".join(f"{x:g}" for x in hi) or "none") + ".")
        return {"nafion8_peak_near_75kHz": text, "nafion8_up_25_75": text}


@register("fig9", "Wiechert and SLS: dissipation against setpoint and frequency", "a, b, c, d and insets")
class Fig9:
    def jobs(quick):
        w = chains("fig9a_wiechert_sweep", quick, [25e3, 175e3], [0.3, 0.5, 0.7])
        s = chains("fig9c_sls_sweep", quick, [25e3, 175e3], [0.3, 0.5, 0.7])
        return {"w_sp": w, "w_f": chains("fig9b_wiechert_frequency_sweep", quick, QUICK_RANGE, QUICK_FREQ_SP, reuse=w),
                "s_sp": s, "s_f": chains("fig9d_sls_frequency_sweep", quick, QUICK_RANGE, QUICK_FREQ_SP, reuse=s)}

    def derive(J, R):
        q = QUICK_FLAG(J)
        out = {k: an.grid_of(J[k], R) for k in ("w_sp", "s_sp")}
        out["w_f"] = an.grid_of(J["w_f"], R, setpoints=grid_setpoints("fig9b_wiechert_frequency_sweep", q, QUICK_FREQ_SP))
        out["s_f"] = an.grid_of(J["s_f"], R, setpoints=grid_setpoints("fig9d_sls_frequency_sweep", q, QUICK_FREQ_SP))
        return out

    def tables(d):
        return {"fig9a_wiechert_dissipation_vs_setpoint.csv": _grid_cols(d["w_sp"]),
                "fig9b_wiechert_dissipation_vs_frequency.csv": _grid_cols(d["w_f"]),
                "fig9c_sls_dissipation_vs_setpoint.csv": _grid_cols(d["s_sp"]),
                "fig9d_sls_dissipation_vs_frequency.csv": _grid_cols(d["s_f"])}

    def draw(d):
        fig, axes = dr.new(2, nrows=2, width=3.7, height=3.0)
        for ax, key, p, name in ((axes[0], "w_sp", "a", "Wiechert"), (axes[2], "s_sp", "c", "SLS")):
            _setpoint_panel(ax, d[key])
            ax.set_title(f"{name}: dissipation against setpoint")
            dr.label_panel(ax, p)
        for ax, key, p, name in ((axes[1], "w_f", "b", "Wiechert"), (axes[3], "s_f", "d", "SLS")):
            g = d[key]
            for k, sp in enumerate(g["setpoint"]):
                ax.plot(g["f0"] / kHz, g["E"][:, k] / EV, "o-", ms=2.5, color=dr.setpoint_color(sp))
            ax.set(xlabel="cantilever frequency $f_0$ (kHz)", ylabel="$E_{ts}$ (eV per cycle)",
                   title=f"{name}: dissipation against frequency")
            dr.label_panel(ax, p)
        _shared_entries(fig, axes[0], list(d["w_sp"]["f0"]) + list(d["s_sp"]["f0"]),
                        list(d["w_f"]["setpoint"]) + list(d["s_f"]["setpoint"]), directions=False)
        return dr.finish(fig)


@register("fig10", "Standard nonlinear solid: dissipation against frequency and setpoint", "a, b, c and insets")
class Fig10(_Dissipation):
    fig, model, name, nodes = "10", "snls", "Standard nonlinear solid", ("n1",)

    @classmethod
    def jobs(cls, quick):
        # with the SLS of Fig. 9c on the same grid: panel b is "similar to the SLS"
        return dict(super().jobs(quick), sls=chains("fig9c_sls_sweep", quick, cls.quick_f, cls.quick_sp))

    @classmethod
    def derive(cls, J, R):
        return dict(super().derive(J, R), sls=an.grid_of(J["sls"], R))


ORDER = ["fig1", "fig2", "figS1", "fig3", "figS2", "figS3", "fig4", "fig5", "fig6", "fig7", "fig8", "fig9", "fig10"]
assert sorted(ORDER) == sorted(FIGURES)
FIGURES = {k: FIGURES[k] for k in ORDER}
