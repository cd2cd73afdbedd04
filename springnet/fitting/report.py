"""What a fit says: the terminal summary, fit.json's layout, fitted_model.yaml and the --compare table."""
from __future__ import annotations

import math
import re

import numpy as np
import yaml

from ..io.units import human, prefixed
from ..results import _jsonable

STATUS_WORDS = {"determined": "", "correlated": "correlated", "undetermined": "NOT DETERMINED",
                "at_bound": "AT A BOUND"}


def with_error(value, se, unit, digits=4):
    """'7.4998 ± 0.0012 N/m': the value to the precision of its error (two significant digits of it); an
    error of 100 or more (in the prefixed unit) rounds both to tens, hundreds, ...: '12340 ± 230 N/m'; an
    error above the value itself, or values beyond the fixed-point range: '5 ± 1.2e+06 N/m'."""
    unit = unit or ""
    factor, shown = prefixed(value, unit)
    suffix = f" {shown}" if shown not in ("", "1") else ""
    v = value / factor
    if se is None or not math.isfinite(se) or se <= 0:
        return f"{human(value, unit, digits)}"
    e = se / factor
    decimals = 1 - int(math.floor(math.log10(e)))
    if abs(v) >= 1e6 or (v != 0 and abs(v) < 1e-4) or decimals > 8 or e > abs(v):
        return f"{v:.{max(digits, min(12, decimals + 2))}g} ± {e:.2g}{suffix}"
    if decimals < 0:
        q = 10.0 ** -decimals
        return f"{round(v / q) * q:.0f} ± {round(e / q) * q:.0f}{suffix}"
    return f"{v:.{decimals}f} ± {e:.{decimals}f}{suffix}"


def combination_text(c) -> str:
    """'k1 + k2 + k3 = 7.500 ± 0.002 N/m'."""
    return f"{' + '.join(c['parameters'])} = {with_error(c['value'], c['standard_error'], c['unit'])}"


def shown_unit(unit: str) -> str:
    """A unit as the summary prints it: a fractional exponent to four digits ('Pa*s^0.2919' for c_alpha's unit at
    a fitted alpha of 0.29193515...; fit.json and fitted_model.yaml keep it exact)."""
    return re.sub(r"\^(\d+\.\d{5,})", lambda m: "^" + f"{float(m.group(1)):.4g}", unit)


def parameter_lines(summary, indent="  "):
    params = summary["parameters"]
    width = max([len(n) for n in params] + [9])
    lines = [f"{indent}{'parameter':<{width}}  value ± standard error          relative   95 % interval"]
    for name, p in params.items():
        unit = shown_unit(p["unit"] or "")
        if p["status"] in ("undetermined", "at_bound"):
            why = "; ".join(p["flags"])
            lines.append(f"{indent}{name:<{width}}  {STATUS_WORDS[p['status']]} by the data: {why} "
                         f"(the optimizer stopped at {human(p['value'], unit, 4)})")
            continue
        rse = p["relative_standard_error"]
        iv = p["interval_95"]
        interval = f"[{human(iv[0], unit, 4)}, {human(iv[1], unit, 4)}]" if iv else "-"
        text = f"{indent}{name:<{width}}  {with_error(p['value'], p['standard_error'], unit):<30}  " \
               f"{(f'{100 * rse:.2g} %' if rse is not None else '-'):>8}   {interval}"
        if p["status"] == "correlated":
            text += "   " + "; ".join(p["flags"])
        lines.append(text)
    return lines


def terminal_summary(summary) -> str:
    """The lines `springnet fit` prints."""
    s = summary
    st = s["statistics"]
    files = len(s["data"])
    verdict = "converged" if s["converged"] else "DID NOT CONVERGE"
    out = [f"{s['model']}: fit of {st['free_parameters']} parameter{'s' * (st['free_parameters'] != 1)} to "
           f"{files} data file{'s' * (files != 1)} ({st['residuals']} residuals): {verdict} — {s['reason']}"]
    out += parameter_lines(s)
    und = [n for n, p in s["parameters"].items() if not p["identifiable"]]
    if und:
        many = len(und) > 1
        out.append(f"  the data do not determine {', '.join(und)}: do not use {'these values' if many else 'this value'} "
                   f"(fix {'them' if many else 'it'} in parameters:, or add data that {'see them' if many else 'sees it'})")
    combos = s.get("determined_combinations") or []
    if combos:
        texts = [combination_text(c) for c in combos]
        out.append(f"  the data do determine {' and '.join(texts)}: how {'each sum splits' if len(texts) > 1 else 'it splits'} "
                   "among its terms is what they do not")
    for d in s["data"]:
        rms = ", ".join(f"{o} {human(v, d['units'][o], 3)}" for o, v in d["residual_rms"].items())
        out.append(f"  {d['file']} ({d['experiment']}, {d['points']} points): rms residual {rms}")
    crit = []
    for key in ("residual_variance", "aic", "bic"):
        v = st[key]
        crit.append(f"{ {'residual_variance': 'residual variance', 'aic': 'AIC', 'bic': 'BIC'}[key]} "
                    + (f"{v:.6g}" if isinstance(v, (int, float)) and v is not None and math.isfinite(v) else "-"))
    out.append("  " + ", ".join(crit))
    ev = s["evaluations"]
    starts = s["starts"]
    line = (f"  {ev['residuals']} evaluations, {ev['jacobians']} Jacobians ({s['jacobian']})"
            + (f", {ev['model_runs']} model runs" if ev["model_runs"] else "")
            + f", {s['wall_time_s']:.3g} s")
    if len(starts) > 1:
        conv = sum(1 for r in starts if r["converged"])
        line += f"; {len(starts)} starts ({conv} converged), best: start {s['best_start']}"
    out.append(line)
    return "\n".join(out)


def compare_table(rows) -> str:
    head = f"{'rank':<5} {'model':<22} {'free':>4} {'SSR':>11} {'AIC':>12} {'ΔAIC':>9} {'weight':>7}  converged  determined"
    out = [head]
    for r in rows:
        if r["failed"]:
            out.append(f"{r['rank']:<5} {r['model'][:22]:<22} {r['free_parameters']:>4} FAILED: {r['error']}")
            continue
        aic = f"{r['aic']:.2f}" if r["aic"] is not None else "-"
        daic = f"{r['delta_aic']:.2f}" if r["delta_aic"] is not None else "-"
        w = f"{r['akaike_weight']:.3f}" if r["akaike_weight"] is not None else "-"
        det = "yes" if r["identifiable"] else "no: " + ", ".join(r["undetermined"])
        out.append(f"{r['rank']:<5} {r['model'][:22]:<22} {r['free_parameters']:>4} {r['ssr']:>11.4g} {aic:>12} "
                   f"{daic:>9} {w:>7}  {'yes' if r['converged'] else 'no':<9}  {det}")
    return "\n".join(out)


# ---------------------------------------------------------------------------- fitted_model.yaml
def _quantity(value, unit):
    if unit:
        return f"{float(value)!r} {unit}"
    return float(value)


def _plain(obj):
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return obj


def _flow(obj) -> str:
    """``obj`` in YAML flow style on one line (a scalar, a list or a mapping)."""
    text = yaml.safe_dump([_plain(obj)], default_flow_style=True, width=10 ** 9, sort_keys=False,
                          allow_unicode=True).strip()
    return text[1:-1]


def experiment_block(entry, values=None):
    """The experiment of ``entry`` as a block `springnet simulate` runs on the data's grid (the data's own times
    or frequencies), and a note when the grid is too long to list (None otherwise); or (None, None). A ramp:
    its block in the model's frame (``from`` and ``to`` less the fitted contact point), sampled as the fit
    read it."""
    raw = {k: v for k, v in _plain(dict(entry.raw_experiment)).items()}
    if entry.kind == "ramp":
        from .residuals import ramp_sampling
        values = values or {}
        shift = float(values.get("contact_point", 0.0))
        raw["from"] = repr(entry.params["from"] - shift) + " m"
        raw["to"] = repr(entry.params["to"] - shift) + " m"
        if "velocity" in entry.params.get("filled_from_data", ()):
            raw["velocity"] = repr(entry.params["velocity"]) + " m/s"
        raw["points"] = ramp_sampling(entry)[0]
        notes = []
        if shift:
            notes.append(f"from and to are the data's less the fitted contact point {human(shift, 'm', 6)}")
        if values.get("baseline"):
            notes.append(f"the fitted baseline {human(values['baseline'], 'N', 6)} is the data's, not the model's "
                         "(add it to the simulated force)")
        return raw, "; ".join(notes) or None
    if entry.kind in ("relaxation", "creep"):
        raw.setdefault("duration", float(np.max(entry.grid)))
        listed = _listed(entry.grid)
        if listed is not None:
            raw["times"] = listed
            return raw, None
        raw["points"] = int(entry.grid.size)
        return raw, f"the data's {entry.grid.size} times are too many to list in a model file: {entry.grid.size} " \
                    "evenly spaced times instead"
    if entry.kind == "dynamic":
        listed = _listed(entry.grid)
        if listed is not None:
            raw["frequencies"] = listed
            return raw, None
        f = np.sort(entry.grid)
        raw.update(f_min=float(f[0]), f_max=float(f[-1]), points=int(f.size))
        return raw, f"the data's {f.size} frequencies are too many to list in a model file: {f.size} log-spaced " \
                    "frequencies over the same span instead"
    names = list(entry.vary_columns)
    if len(names) == 1:
        vary = {names[0]: [float(p[names[0]]) for p in entry.points]}
    else:
        uniq = {k: sorted({p[k] for p in entry.points}) for k in names}
        grid = 1
        for v in uniq.values():
            grid *= len(v)
        if grid != len(entry.points) or len({tuple(p[k] for k in names) for p in entry.points}) != grid:
            return None, None
        vary = {k: [float(v) for v in uniq[k]] for k in names}
    base = {k: v for k, v in _plain(dict(entry.base)).items() if k != "type"}
    return {"type": "sweep", "base": dict(type="tapping", **base), "vary": vary}, None


def _listed(grid):
    """The data's grid, sorted, every value exact (Python's shortest repr), or None when the list would take
    more than half of what a model file may hold (springnet.io.loader.MAX_BYTES)."""
    from ..io.loader import MAX_BYTES
    values = [float(v) for v in np.sort(grid)]
    return values if sum(len(repr(v)) + 2 for v in values) <= MAX_BYTES // 2 else None


def fitted_model_yaml(result) -> str:
    """A model file with the fitted values, which `springnet simulate` runs as it is."""
    spec = result.spec.model
    fit = result.spec
    units = {name: p["unit"] for name, p in result.summary["parameters"].items()}    # at the fitted values
    params = {}
    for name, raw in spec.parameters.items():
        if name in result.values:
            params[name] = _quantity(result.values[name], units[name])
        else:
            params[name] = _plain(raw)
    files = ", ".join(e.label for e in fit.data)
    lines = [f"# springnet fit {fit.name}: model {spec.name} fitted to {files}",
             "# fitted values (standard errors in fit.json):"]
    for name, p in result.summary["parameters"].items():
        state = "" if p["identifiable"] else f"  <- {STATUS_WORDS[p['status']].lower()} by the data"
        lines.append(f"#   {name} = {with_error(p['value'], p['standard_error'], shown_unit(p['unit'] or ''))}{state}")
    for c in result.summary.get("determined_combinations") or []:
        lines.append(f"#   determined: {combination_text(c)}")
    doc = {"name": f"{spec.name}_fit", "description": f"{spec.name} with parameters fitted by springnet fit to {files}"}
    if spec.reference:
        doc["reference"] = spec.reference
    body = [yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=10 ** 9).strip()]
    if spec.probe != "surface":
        body.append(f"probe: {_flow(spec.probe)}")
    body.append("parameters:")
    for name, v in params.items():
        body.append(f"  {name}: {_flow(v)}")
    if spec.is_static:
        body.append(f"tip_force: {spec.tip_force}")
    else:
        body.append("elements:")
        for es in spec.elements:
            body.append(f"  - {_flow(dict(es.raw))}")
    exp = None
    for entry in fit.data:
        exp, note = experiment_block(entry, result.values)
        if exp is not None:
            if note:
                lines.append(f"# experiment: {entry.label}'s; {note}")
            body.append(f"experiment: {_flow(exp)}")
            break
    if exp is None:
        lines.append("# (no experiment: the data's rows do not form a sweep grid)")
    return "\n".join(lines + body) + "\n"


def json_ready(summary):
    return _jsonable(summary)
