"""Benchmark: the cost of the AFM experiments beyond single-frequency tapping (issue 12).

    python benchmarks/afm_experiments.py [--quick] [--json PATH]

* ``approach``: approach-retract curves (``type: approach``) per continued point, with the warm start
  (each point from the previous point's orbit: the contract) against ``warm_start: false`` (each point
  from the free cantilever), same points, same run: periods and wall time per point (the first point of
  a curve starts alone and is left out of the continued figures). Scenes: sls (monostable, A01 100 nm,
  z_c 95 -> 60 nm, 1 nm steps) and dmt_garcia with A01 30 nm (z_c 29 -> 14 nm, 0.5 nm steps).
* ``ramp``: force ramps (``type: ramp``, 30 nm -> -5 nm -> back, 1 um/s, quasi-static lever) on every
  preset, and the dynamic lever (``dynamic: true``) at 1 mm/s on sls and dmt_garcia: wall time of the
  whole ramp, the loop energy balance residual against the hysteresis energy.
* ``bimodal``: a bimodal tapping run (A01 100 nm, A02 2 nm) against the single drive on sls and
  dmt_garcia at z_c 80 nm: wall time and periods (a bimodal run is brute force over windows of 100 periods).

Prints a table per part, writes benchmarks/results/afm_experiments.json. Timings belong here, never in the
tests; medians of --repeat runs (the kernels are loaded, not compiled, in the timed runs).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import _common as C  # noqa: E402

RESULTS = HERE / "results"
PRESETS = ("sls", "kelvin_voigt", "maxwell", "wiechert", "nafion", "snls", "dmt_garcia", "dmt_gotsmann")
APPROACH = [("sls", {}, {"from": "95 nm", "to": "60 nm", "step": "1 nm"}),
            ("dmt_garcia", {"free_amplitude": "30 nm"}, {"from": "29 nm", "to": "14 nm", "step": "0.5 nm"})]


def table(headers, rows):
    widths = [max(len(str(h)), *(len(str(r[i])) for r in rows)) for i, h in enumerate(headers)]
    line = "  ".join(f"{h:>{w}}" for h, w in zip(headers, widths))
    print(line)
    print("  ".join("-" * w for w in widths))
    for r in rows:
        print("  ".join(f"{str(v):>{w}}" for v, w in zip(r, widths)))


def approach(springnet, quick):
    rows, data = [], []
    for name, cant, z in APPROACH:
        m = springnet.load(name)
        if quick:
            z = dict(z, step=str(float(z["step"].split()[0]) * 4) + " nm")
        entry = {"scene": name, "cantilever": cant, "z_c": z}
        for warm in (True, False):
            exp = {"type": "approach", "z_c": z, "retract": True, "warm_start": warm, "cantilever": cant}
            m.tapping(z_c=z["from"], cantilever=cant)              # kernels loaded, untimed
            t0 = time.perf_counter()
            r = m.run(exp)
            wall = time.perf_counter() - t0
            cost = r.summary["cost"]
            entry["warm" if warm else "cold"] = {"wall_s": wall, "points": r.summary["points"],
                                                 "jumps": r.summary["jumps_found"], "cost": cost}
            rows.append([name, "warm start" if warm else "free start", r.summary["points"],
                         f"{cost.get('continued_periods_per_point', float('nan')):.1f}",
                         f"{1e3 * cost.get('continued_time_per_point_s', float('nan')):.0f}",
                         f"{1e3 * cost['median_time_per_point_s']:.0f}", r.summary["jumps_found"], f"{wall:.1f}"])
        w, c = entry["warm"]["cost"], entry["cold"]["cost"]
        entry["speedup_time"] = c["continued_time_per_point_s"] / w["continued_time_per_point_s"]
        entry["speedup_periods"] = c["continued_periods_per_point"] / w["continued_periods_per_point"]
        data.append(entry)
    print("\n== approach-retract curves: cost per continued point")
    table(["scene", "start", "points", "periods/point", "ms/point", "median ms/point", "jumps", "wall s"], rows)
    for e in data:
        print(f"  {e['scene']}: the warm start takes {e['speedup_periods']:.1f}x fewer periods and "
              f"{e['speedup_time']:.1f}x less time per point")
    return data


def ramp(springnet, quick):
    rows, data = [], []
    cases = [(n, False, "1 um/s") for n in PRESETS] + [("sls", True, "1 mm/s"), ("dmt_garcia", True, "1 mm/s")]
    if quick:
        cases = [c for c in cases if c[0] in ("sls", "dmt_garcia")]
    for name, dynamic, v in cases:
        m = springnet.load(name)
        exp = {"type": "ramp", "from": "30 nm", "to": "-5 nm", "velocity": v, "dwell": "0 s", "back": True,
               "dynamic": dynamic}
        m.run(dict(exp, to="29 nm"))                                 # kernels and scenes, untimed
        t0 = time.perf_counter()
        r = m.run(exp)
        wall = time.perf_counter() - t0
        s = r.summary
        resid = s.get("energy_balance_residual")
        hyst = s.get("hysteresis_energy")
        data.append({"scene": name, "dynamic": dynamic, "velocity": v, "wall_s": wall,
                     "max_force": s.get("max_force"), "adhesion_force": s.get("adhesion_force"),
                     "hysteresis_energy": hyst, "energy_balance_residual": resid})
        rows.append([name, "dynamic" if dynamic else "quasi-static", v, f"{wall:.2f}",
                     f"{(s.get('max_force') or 0) * 1e9:.3g}", f"{(hyst or 0):.3g}",
                     f"{abs(resid or 0):.1e}"])
    print("\n== force ramps 30 nm -> -5 nm -> 30 nm")
    table(["scene", "lever", "velocity", "wall s", "F_max nN", "hysteresis J", "|balance residual| J"], rows)
    return data


def bimodal(springnet, quick):
    rows, data = [], []
    for name in ("sls", "dmt_garcia"):
        m = springnet.load(name)
        entry = {"scene": name}
        for label, cant in (("single", {}), ("bimodal", {"free_amplitude": ["100 nm", "2 nm"]})):
            m.tapping(z_c="80 nm", cantilever=cant, steady={"max_periods": 200})     # kernels, untimed
            t0 = time.perf_counter()
            s = m.tapping(z_c="80 nm", cantilever=cant).summary
            wall = time.perf_counter() - t0
            entry[label] = {"wall_s": wall, "periods": s["periods"], "steady": s["steady_state"],
                            "amplitude": s["amplitude"], "amplitude_2": s.get("amplitude_2")}
            rows.append([name, label, s["periods"], f"{wall:.2f}", f"{s['amplitude'] * 1e9:.4g}",
                         "-" if s.get("amplitude_2") is None else f"{s['amplitude_2'] * 1e9:.4g}",
                         s["steady_state"]])
        data.append(entry)
    print("\n== bimodal tapping against the single drive, z_c 80 nm")
    table(["scene", "drive", "periods", "wall s", "A1 nm", "A2 nm", "steady"], rows)
    return data


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="coarser approach steps, ramps on sls and dmt_garcia only")
    ap.add_argument("--json", default=str(RESULTS / "afm_experiments.json"))
    a = ap.parse_args(argv)
    import springnet
    t0 = time.perf_counter()
    print(f"springnet AFM experiments benchmark, load {C.load_average()}")
    out = {"benchmark": "afm_experiments", "machine": C.machine_info() if hasattr(C, "machine_info") else None,
           "approach": approach(springnet, a.quick), "ramp": ramp(springnet, a.quick),
           "bimodal": bimodal(springnet, a.quick)}
    out["total_s"] = time.perf_counter() - t0
    out["load_average_end"] = C.load_average()
    Path(a.json).parent.mkdir(parents=True, exist_ok=True)
    Path(a.json).write_text(json.dumps(out, indent=1, default=str))
    print(f"\ntotal {out['total_s']:.0f} s; wrote {a.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
