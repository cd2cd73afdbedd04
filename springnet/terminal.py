"""The terminal summary of a run (``springnet simulate`` prints it, ``Result._repr_html_`` shows it in a
notebook): the headline values of summary.json with their units (summary.json's ``units``: SI, energies
also in eV) in readable SI prefixes, the terms of a balance under its total. It sits below the command
line and the results, which both print it.
"""
from __future__ import annotations


# the symbols of docs/physics.md for the headline quantities (the summary.json key is printed beside them)
SYMBOLS = {"amplitude": "A1", "phase_deg": "phase", "setpoint": "A1/A01", "dissipated_energy": "E_ts",
           "dashpot_dissipation": "E_dash", "vdw_work": "W_vdw", "max_force": "F_max", "max_indentation": "delta_max",
           "amplitude_2": "A2", "phase_2_deg": "phase_2", "mode2_tip_work": "E_ts,2", "hertz_modulus": "E_Hertz"}


DIGITS = 4          # significant digits of the terminal summary (more where two values would print alike)
# a balance: its total and every term of it; the terms are printed under the total, so that the printed
# terms add up to the printed total (the residual, the integration's error, is one of them)
BALANCES = {"dissipated_energy": ("dashpot_dissipation", "vdw_work", "energy_balance_residual"),
            "hysteresis_energy": ("dashpot_dissipation", "vdw_work", "cantilever_damping", "jump_losses",
                                  "stored_energy_change", "energy_balance_residual")}


def summary_text(s) -> str:
    """The terminal summary: the headline values with their units (summary.json's ``units``) in readable
    SI prefixes, 4 significant digits (more where two different values would print alike), energies also
    in eV; e.g. ``E_ts = 2.712 aJ (16.93 eV)``; the terms of a balance under its total."""
    from .io.units import ELECTRONVOLT, human
    units = s.get("units") or {}
    keys, indent = _ordered(_headline_keys(s))
    digits = _distinct_digits([(s[k], units.get(k, "")) for k in keys])
    rows = []
    for key, d in zip(keys, digits):
        value, unit = s[key], units.get(key, "")
        text = human(value, unit, d) if value is not None else "—"      # (a phase not resolved)
        if unit == "J" and isinstance(value, float) and value != 0:
            text += f" ({human(value / ELECTRONVOLT, 'eV', d)})"
        note = key if key in SYMBOLS else ""
        if key in BALANCES and any(t in keys for t in BALANCES[key]):
            note = f"{note}, the sum of:" if note else "the sum of:"
        rows.append(("  " * indent[key] + SYMBOLS.get(key, key), text, note))
    lines = [f"{s['model']}: {s['experiment']} in {human(s['wall_time_s'], 's')}"]
    w1 = max((len(r[0]) for r in rows), default=0)
    w2 = max((len(r[1]) for r in rows), default=0)
    lines += [f"  {sym:<{w1}} = {text:<{w2}}  {key}".rstrip() for sym, text, key in rows]
    return "\n".join(lines)


def _ordered(keys):
    """``keys`` with the terms of each balance right after its total; the indent of each (1: a term)."""
    terms = {t for total in keys if total in BALANCES for t in BALANCES[total]}
    out, indent = [], {}
    for k in keys:
        if k in terms:
            continue
        out.append(k)
        indent[k] = 0
        for t in BALANCES.get(k, ()):
            if t in keys:
                out.append(t)
                indent[t] = 1
    return out, indent


def _distinct_digits(values) -> list:
    """Significant digits for each (value, unit): DIGITS, or more for values that differ but would print
    alike at that many (10.500 nN and 10.473 nN at 3 digits), up to 17 (every double distinct)."""
    from .io.units import human
    digits = [DIGITS] * len(values)
    for _ in range(17 - DIGITS):
        texts = [human(v, u, d) if v is not None else "—" for (v, u), d in zip(values, digits)]
        alike = {i for i, (vi, ui) in enumerate(values) for j, (vj, uj) in enumerate(values)
                 if i != j and ui == uj and texts[i] == texts[j] and _number(vi) and _number(vj) and vi != vj}
        if not alike:
            break
        for i in alike:
            digits[i] += 1
    return digits


def _number(v) -> bool:
    return isinstance(v, float) and v == v


# a phase whose amplitude is below the integration's resolution is null (afm.observables.resolved_phase): "—"
UNRESOLVED_PHASES = ("phase_deg", "phase_2_deg")


def _headline_keys(s):
    keys = ["initial_force", "final_force", "instant_displacement", "final_displacement", "static_stiffness",
            "initial_stress", "final_stress", "instant_strain", "final_strain", "static_modulus",   # a material
            "peak_loss_tangent", "peak_loss_tangent_frequency", "amplitude", "phase_deg", "setpoint",
            "amplitude_2", "phase_2_deg", "mode2_tip_work",                            # bimodal
            "dissipated_energy", "dashpot_dissipation", "vdw_work", "max_force", "max_indentation",
            "contact_fraction", "steady_state", "periods", "constraint_residual",
            "adhesion_force", "hysteresis_energy", "cantilever_damping", "jump_losses",  # ramp
            "stored_energy_change", "energy_balance_residual",
            "hertz_modulus", "hertz_depth", "dwell_force_start", "dwell_force_end",        # indentation
            "points", "jumps_found", "time_per_point_s"]                               # approach
    return [k for k in keys if k in s and (s[k] is not None or k in UNRESOLVED_PHASES)]

