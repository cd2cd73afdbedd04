"""Approach and retract curves (docs/physics.md §11): the experiment block and its outputs.

Tapping at every z_c of a grid, approaching and retracting, each point continued from the previous one
(springnet.afm.approach), so that both branches of a bistable scene appear."""
from __future__ import annotations

import numpy as np

from ..afm.approach import MAX_POINTS, Approach, z_grid
from ..afm.tiprun import TipRun
from ..errors import SimulationError, SpringnetError
from ..io.loader import where
from ..results import Result
from ..solver.budget import whole_budget
from .base import SOLVER_KEYS, Experiment, Field, parse_block, parse_solver, register
from .tapping import (CANTILEVER_FIELDS, STEADY_FIELDS, TAPPING_SOLVER, TIP_FIELDS, parse_cantilever, parse_tip)

Z_FIELDS = {"from": Field("m", required=True, doc="first z_c of the approach, e.g. 120 nm"),
            "to": Field("m", required=True, doc="last z_c of the approach, e.g. 10 nm"),
            "step": Field("m", required=True, doc="spacing of the z_c points, e.g. 0.5 nm")}
# the tapping observables of every point (the columns of approach.csv after z_c and direction)
COLUMNS = ["amplitude", "phase_deg", "setpoint", "dissipated_energy", "dashpot_dissipation", "vdw_work",
           "energy_balance_residual", "cleveland_dissipation", "virial", "virial_estimate", "mode1_tip_work",
           "max_force", "max_reaction", "max_indentation", "contact_fraction", "steady_state", "periods"]


@register
class ApproachCurve(Experiment):
    """Amplitude, phase and dissipation against z_c, approaching and retracting (continuation)."""
    name = "approach"
    fields = {
        "z_c": Field(None, None, kind="mapping", required=True, fields=Z_FIELDS,
                     doc="the z_c grid: {from: 120 nm, to: 10 nm, step: 0.5 nm}"),
        "retract": Field(None, True, kind="bool", doc="also retract, from 'to' back to 'from'"),
        "warm_start": Field(None, True, kind="bool",
                            doc="each point from the previous point's steady state (false: every point from "
                                "the start of a lone tapping run, no branches followed; to compare the cost)"),
        "jump_ratio": Field("", 2.0, doc="a jump between branches: A_1 changes by more than this times the step"),
        "cantilever": Field(None, None, kind="mapping", fields=CANTILEVER_FIELDS, doc="the cantilever's modes and drive"),
        "tip": Field(None, None, kind="mapping", fields=TIP_FIELDS, doc="tip radius and van der Waals attraction"),
        "steady": Field(None, None, kind="mapping", fields=STEADY_FIELDS,
                        doc="how each point's steady state is found and confirmed"),
        "solver": Field(None, None, kind="mapping", fields=SOLVER_KEYS, doc="integrator and work bounds"),
        "samples_per_period": Field("", 100, kind="int",
                                    doc="samples per period of each point's last window (its peak force, indentation)"),
    }
    needs_network = False

    def parse(self, raw, file=None):
        p = super().parse(raw, file)
        ctx = "experiment approach"
        p["z_c"] = parse_block(p["z_c"], Z_FIELDS, file=file, context="experiment approach z_c", allow_type=False)
        p["cantilever"] = parse_cantilever(p["cantilever"], file)
        p["tip"] = parse_tip(p["tip"], file)
        p["steady"] = parse_block(p["steady"], STEADY_FIELDS, file=file, context="experiment steady", allow_type=False)
        p["solver"] = parse_solver(p["solver"], file, TAPPING_SOLVER)
        z = p["z_c"]

        def refuse(key, problem, block=raw):
            raise SpringnetError(problem, context=ctx, **where(block, key, file))
        grid = raw.get("z_c")
        if not z["step"] > 0:
            refuse("step", f"z_c.step = {z['step']:g} m must be positive", grid)
        if z["from"] == z["to"]:
            refuse("to", "z_c.from and z_c.to are the same: give a range", grid)
        n = abs(z["from"] - z["to"]) / z["step"] + 1
        directions = 2 if p["retract"] else 1
        if n * directions > MAX_POINTS:
            count = f"{int(n)}" if n < 1e15 else f"about {n:.3g}"
            smallest = abs(z["from"] - z["to"]) / (MAX_POINTS // directions - 1)
            refuse("step", f"the grid has {count} points per direction; springnet runs at most {MAX_POINTS} "
                           f"(make step at least {smallest:.3g} m)", grid)
        if not p["jump_ratio"] > 0:
            refuse("jump_ratio", f"jump_ratio = {p['jump_ratio']:g} must be positive")
        if p["samples_per_period"] < 1:
            refuse("samples_per_period", "samples_per_period must be at least 1")
        return p

    def run(self, model, p):
        run = TipRun(model, p["cantilever"], p["tip"], p["solver"], p["steady"], p["samples_per_period"])
        z = p["z_c"]
        zs = z_grid(z["from"], z["to"], z["step"])
        cont = Approach(run, warm_start=p["warm_start"], jump_ratio=p["jump_ratio"])
        from .. import progress
        status = progress.Status(f"{model.name}: approach, {len(zs)} points") if progress.enabled() else None

        def on_point(k, total):
            if status is not None:
                status.update(f"point {k + 1} of {total}")
        budget = whole_budget(p["solver"], 2 * len(zs) - 1 if p["retract"] else len(zs), "approach")
        try:
            rows, states, jumps = cont.curve(zs, retract=p["retract"], on_point=on_point, budget=budget)
        finally:
            if status is not None:
                status.close()
        if not rows:                    # the budget was spent before the first point
            raise SimulationError(budget.hit)
        table = {"z_c": np.array([r["z_c"] for r in rows]),
                 "direction": np.array([0.0 if r["direction"] == "approach" else 1.0 for r in rows])}
        from .sweep import BIMODAL_COLUMNS
        bimodal = [c for c in BIMODAL_COLUMNS if rows and c in rows[0]["summary"]]    # a bimodal drive's
        for c in COLUMNS + bimodal:
            table[c] = np.array([_num(r["summary"].get(c)) for r in rows])
        table["repulsive"] = np.array([1.0 if r["summary"]["regime"] == "repulsive" else 0.0 for r in rows])
        table["time_s"] = np.array([r["time_s"] for r in rows])
        cost = _cost(rows)
        summary = {"points": len(rows), "jumps_found": len(jumps), "time_per_point_s": cost.get("time_per_point_s"),
                   "jumps": jumps, "rejected_jump_candidates": cont.rejected,
                   "bistable_z_c": _bistable(rows, run.cant.free_amplitude),
                   "warm_start": p["warm_start"], "cost": cost,
                   "all_steady": all(bool(r["summary"]["steady_state"]) for r in rows),
                   "non_steady_points": sum(1 for r in rows if not r["summary"]["steady_state"]),
                   "jump_rule": cont.rule,
                   "steady_window": {"criterion": "A_1 and E_ts change by less than steady.tol between windows",
                                     "tol": p["steady"]["tol"]},
                   "compile_time_s": run.compile_time, "cantilever": p["cantilever"].as_dict(),
                   "tip": p["tip"].as_dict(), "points_total": cont.total, "complete": cont.stopped is None,
                   "budget": budget.as_dict()}
        warn = [f"{r['direction']} z_c = {r['z_c'] * 1e9:.6g} nm: {r['summary'].get('steady_state_note')}"
                for r in rows if not r["summary"]["steady_state"]]
        warn = warn[:20] + ([f"... and {len(warn) - 20} more"] if len(warn) > 20 else [])
        if budget.hit:
            warn.insert(0, budget.hit)
        warn += [w for w in run.notes if w not in warn]
        if warn:
            summary["warnings"] = warn
        result = Result("approach", model.name, {}, summary, extra_csv={"approach.csv": table})
        result.states = states          # each point's final state (phase, Y): a branch point to start from
        result.runs = [r["summary"] for r in rows]
        info = {"method": "tapping runs by continuation in z_c (springnet.afm.approach)",
                "steady_method": rows[0]["summary"]["steady_method"] if rows else None,
                "states": [], "rtol": p["solver"].get("rtol")}
        return result, info


def _num(v):
    if v is None:
        return np.nan
    return float(v)


def _bistable(rows, A01):
    """The z_c where the approach and the retract end on different orbits (A_1 differs by more than
    1e-3 A_01): [lowest, highest], or null."""
    app = {round(r["z_c"], 15): r["summary"]["amplitude"] for r in rows if r["direction"] == "approach"}
    diff = [r["z_c"] for r in rows if r["direction"] == "retract" and round(r["z_c"], 15) in app
            and abs(app[round(r["z_c"], 15)] - r["summary"]["amplitude"]) > 1e-3 * A01]
    return [min(diff), max(diff)] if diff else None


def _cost(rows):
    """The steady-state cost per point: periods and wall time, per direction and overall."""
    def part(sel):
        if not sel:
            return {"points": 0}
        return {"points": len(sel), "periods_per_point": float(np.mean([r["periods"] for r in sel])),
                "time_per_point_s": float(np.mean([r["time_s"] for r in sel])),
                "median_time_per_point_s": float(np.median([r["time_s"] for r in sel])),
                "max_periods": int(max(r["periods"] for r in sel))}
    out = part(rows)
    rest = rows[1:]             # the first point starts as a lone tapping run, the others are continued
    if rest:
        out["continued_periods_per_point"] = float(np.mean([r["periods"] for r in rest]))
        out["continued_time_per_point_s"] = float(np.mean([r["time_s"] for r in rest]))
    out["approach"] = part([r for r in rows if r["direction"] == "approach"])
    out["retract"] = part([r for r in rows if r["direction"] == "retract"])
    return out
