"""The computations behind the paper's figures: scene files (examples/figures/), jobs, and a bounded,
interrupt-safe process pool that runs them.

A job is one of: ``bench`` (a scene's own relaxation, creep or prescribed experiment), ``tap`` (one tapping
run of a scene's tapping block, with given values: a frequency, a model parameter, a tip key) or ``chain``
(a setpoint chain at given values, run by the sweep machinery: each point starts from its neighbour's
z_c and orbit). A job is hashable; the same job asked for by two panels runs once. Results are plain
data (numbers, lists, numpy arrays), so they cross process boundaries.
"""
from __future__ import annotations

import copy
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import SimulationError, SpringnetError
from ..io.loader import plain as _plain

SCENE_PACKAGE = "springnet.figure_scenes"
TAP_KEYS = ("amplitude", "phase_deg", "setpoint", "dissipated_energy", "dashpot_dissipation", "vdw_work",
            "cleveland_dissipation", "virial", "max_force", "max_reaction", "max_indentation", "contact_fraction",
            "z_c", "steady_state", "periods", "energy_balance_residual", "regime", "steady_state_note",
            "surface_drift_per_period")
BENCH_KEYS = ("initial_force", "final_force", "relaxed_fraction", "relaxation_times", "instant_displacement",
              "final_displacement", "static_stiffness", "taps", "final_surface", "dissipated_energy",
              "dashpot_dissipation", "vdw_work")
ROW_KEYS = ("setpoint_target", "setpoint", "dissipated_energy", "dashpot_dissipation", "vdw_work",
            "cleveland_dissipation", "amplitude", "phase_deg", "z_c", "max_indentation", "contact_fraction",
            "steady_state", "failed", "error")


def scenes_dir() -> Path:
    """The figure scenes: package data after install, or the repository's examples/figures/."""
    try:
        from importlib import resources
        d = Path(str(resources.files(SCENE_PACKAGE)))
        if d.is_dir() and any(d.glob("*.yaml")):
            return d
    except (ModuleNotFoundError, TypeError):
        pass
    return Path(__file__).resolve().parents[2] / "examples" / "figures"


def scene_path(stem: str) -> Path:
    path = scenes_dir() / f"{stem}.yaml"
    if not path.is_file():
        raise SpringnetError(f"figure scene '{stem}' is missing from {scenes_dir()} (a broken install?)")
    return path


@dataclass(frozen=True)
class Job:
    kind: str                  # bench | tap | chain
    scene: str                 # file stem in examples/figures/
    given: tuple = ()          # ((name, value), ...): f0, cantilever.KEY, tip.KEY, a model parameter
    setpoints: tuple = ()      # chain: the setpoints, run in decreasing order
    variant: tuple = ()        # the same spelling: an alternative physics choice (validation evidence)

    def label(self) -> str:
        parts = [self.scene] + [f"{k}={_show(v)}" for k, v in self.given + self.variant]
        if self.setpoints:
            parts.append(f"{len(self.setpoints)} setpoints")
        return " ".join(parts)

    def cost(self) -> float:
        """A rough relative cost (the pool starts the long jobs first)."""
        base = {"chain": 1.0, "tap": 0.5, "bench": 0.05}[self.kind]
        model = self.scene.split("_", 1)[1] if "_" in self.scene else self.scene
        factor = 3.0 if "snls" in model or "gotsmann" in model else 1.0
        return base * factor * max(len(self.setpoints), 1)


def _show(v):
    return f"{v:g}" if isinstance(v, float) else str(v)


_MODELS: dict = {}
_SPECS: dict = {}


def scene_spec(stem: str):
    """The scene's ModelSpec (read once per process; a copy each call)."""
    from ..io.model import load_spec
    if stem not in _SPECS:
        _SPECS[stem] = load_spec(scene_path(stem))
    return _SPECS[stem].copy()


def load(stem: str, parameters: dict | None = None):
    """The scene's model (cached in this process) with model-parameter overrides."""
    from ..api import Model, apply_overrides
    spec = apply_overrides(scene_spec(stem), parameters or {}, source=f"figure scene {stem}:")
    # one model per sample (scenes of several panels share it: derived once, its kernels loaded once)
    key = json.dumps([spec.name, spec.tip_force, spec.parameters, [(e.type, e.a, e.b, _plain(e.raw))
                                                                    for e in spec.elements]],
                     sort_keys=True, default=str)
    if key not in _MODELS:
        _MODELS[key] = Model(spec)
    return _MODELS[key]


def scene_experiment(stem: str) -> dict:
    exp = scene_spec(stem).experiment
    if not isinstance(exp, dict):
        raise SpringnetError(f"figure scene '{stem}' has no experiment: block", file=str(scene_path(stem)))
    return _plain(exp)


def scene_vary(stem: str) -> dict:
    """A sweep scene's vary block in SI (f0 in Hz, setpoints, model parameters)."""
    from ..io.units import quantity
    exp = scene_experiment(stem)
    units = {"f0": "Hz", "setpoint": ""}
    return {k: [quantity(v, units.get(k), what=f"{stem} vary {k}") for v in vals] for k, vals in exp["vary"].items()}


def tapping_block(stem: str, items) -> tuple[dict, dict]:
    """The tapping block of a scene (its own, or a sweep's base) with ``items`` applied, and the
    model-parameter overrides among them."""
    exp = scene_experiment(stem)
    block = copy.deepcopy(exp["base"] if exp.get("type") == "sweep" else exp)
    block["type"] = "tapping"
    params = {}
    model = load(stem)
    for name, value in items:
        value = list(value) if isinstance(value, tuple) else value      # (a Job holds lists as tuples)
        head, dot, rest = name.partition(".")
        if name == "f0" or head == "cantilever":
            block.setdefault("cantilever", {})[rest if dot else name] = value
        elif head == "tip":
            block.setdefault("tip", {})[rest] = value
        elif head == "experiment":
            block[rest] = value
        elif name in model.spec.parameters:
            params[name] = value
        else:
            raise SpringnetError(f"figure job {stem}: unknown name '{name}'")
    return block, params


def run_job(job: Job) -> dict:
    """Run one job; its result as plain data. A failed run is {"error": message}. (The runs' own status
    lines stay off: the figures command shows its own progress.)"""
    from ..afm.tiprun import TipRun
    shown = TipRun.show_status
    TipRun.show_status = False
    try:
        if job.kind == "bench":
            return _bench(job)
        if job.kind == "tap":
            return _tap(job)
        if job.kind == "chain":
            return _chain(job)
    except (SpringnetError, SimulationError) as err:
        return {"error": str(err)}
    finally:
        TipRun.show_status = shown
    raise ValueError(f"unknown job kind {job.kind!r}")


def _bench(job):
    model = load(job.scene)
    r = model.run(scene_experiment(job.scene))
    return {"summary": {k: r.summary[k] for k in BENCH_KEYS if k in r.summary},
            "timeseries": {k: np.asarray(v) for k, v in r.timeseries.items()},
            "period": getattr(r, "period", None), "parameters": dict(model.network.parameters)}


def _tap(job):
    block, params = tapping_block(job.scene, job.given + job.variant)
    model = load(job.scene, params)
    r = model.run(block)
    s = r.summary
    out = {"summary": {k: s[k] for k in TAP_KEYS if k in s}, "period": getattr(r, "period", None),
           "f0": s["cantilever"]["f0"], "k": s["cantilever"]["k"], "free_amplitude": s["cantilever"]["free_amplitude"],
           "tip": dict(s["tip"]), "parameters": model.parameters,
           "probe": model.network.probe if model.network is not None else None,
           "nodes": [n for n in model.network.nodes if n != model.network.probe] if model.network is not None else []}
    out["summary"]["warnings"] = list(s.get("warnings") or [])
    return out


def _chain(job):
    """A setpoint chain through the sweep machinery (springnet.experiments.sweep.run_chain: decreasing
    setpoints, each from its neighbour's z_c and orbit), on this process's model of the scene."""
    from ..experiments.sweep import run_chain
    block, params = tapping_block(job.scene, job.given + job.variant)
    model = load(job.scene, params)
    spec = model.spec
    base = {k: v for k, v in block.items() if k != "type"}
    targets = {"setpoint": ("experiment", "setpoint", "")}
    # the sweep's model cache, seeded with the model derived here (run_chain would derive its own)
    cache = {(spec.name, json.dumps(_plain(spec.parameters), sort_keys=True, default=str), ()): model}
    chain = [(i, {"setpoint": sp}, "", f"setpoint = {sp:g}", None)
             for i, sp in enumerate(sorted(job.setpoints, reverse=True))]
    out = run_chain((spec, base, str(scene_path(job.scene)), False, None, targets, type(model)), chain, cache)
    rows = [{k: res["row"].get(k) for k in ROW_KEYS if k in res["row"]} for _i, _k, res in out]
    rows.sort(key=lambda row: row.get("setpoint_target", 0.0))
    return {"rows": rows, "f0": dict(job.given).get("f0")}


# ---------------------------------------------------------------------------- the pool
def run_jobs(jobs, workers: int, on_done) -> None:
    """Run ``jobs`` (longest first) on ``workers`` local processes (1: here), calling ``on_done(job, result)``
    in this process as each finishes."""
    ordered = sorted(set(jobs), key=lambda j: -j.cost())
    run_tasks([(job, run_job, (job,)) for job in ordered], workers, lambda key, res: on_done(key, res))


def run_tasks(tasks, workers: int, on_done) -> None:
    """Run ``tasks`` [(key, function, args)] on ``workers`` local processes (1: here). ``on_done(key,
    result)`` runs in this process as each finishes and may return more tasks (a figure to draw once its
    runs are done); they run on the same pool. The workers die with this process; Ctrl-C / SIGTERM
    (raised here as KeyboardInterrupt by the command line) stops them at once."""
    queue = list(tasks)
    if min(workers, len(queue)) <= 1:
        while queue:
            key, fn, args = queue.pop(0)
            queue += on_done(key, fn(*args)) or []
        return
    from concurrent.futures import FIRST_COMPLETED, wait
    from ..parallel import Pool
    with Pool(min(workers, len(queue)), "figure") as pool:
        running = {pool.submit(fn, *args): key for key, fn, args in queue}
        while running:
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in done:
                key = running.pop(fut)
                for k, fn, args in on_done(key, fut.result()) or []:
                    running[pool.submit(fn, *args)] = k


def warm(jobs) -> None:
    """Derive each model and load its compiled kernels here, before the pool forks (the workers inherit
    them instead of each deriving and loading its own)."""
    seen = set()
    for job in jobs:
        if job.kind == "bench" or job.scene in seen:
            continue
        seen.add(job.scene)
        try:
            block, params = tapping_block(job.scene, job.given + job.variant)
            model = load(job.scene, params)
            from ..experiments.tapping import Tapping, TipRun
            p = Tapping().parse(dict(block), str(scene_path(job.scene)))
            run = TipRun(model, p["cantilever"], p["tip"], p["solver"], p["steady"], p["samples_per_period"])
            run._stepper(run._machine(0.8 * p["cantilever"].free_amplitude))
        except (SpringnetError, SimulationError):
            pass            # the job itself reports it
