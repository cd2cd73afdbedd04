"""Benchmark: what `springnet fit` recovers, how honest its standard errors are, and what a fit costs.

    python benchmarks/fit.py [--draws 20] [--afm] [--json PATH]

For each closed-form case of tests/fit (SLS relaxation and creep, Burgers relaxation and creep,
Kelvin-Voigt K*(w); the data written by tests/fit/fit_helpers.py, not by springnet's solvers):

  * noise-free: the largest relative error of the recovered parameters (4 starts from the default);
  * 0.5 % noise (of the curve's rms), --draws noise draws, each fitted from the true values: per
    parameter the mean reported standard error over the spread (standard deviation) of the estimates
    (1 is honest), and the largest |estimate - truth| / reported error;
  * evaluations and wall time of one noisy fit.

--afm also fits the Kelvin-Voigt k and c to the stored AFM data of tests/fit (E_ts and phase vs setpoint,
finite differences in 2 processes). Writes benchmarks/results/fit.json.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402

sys.path.insert(0, str(C.REPO / "tests" / "fit"))
RESULTS = Path(__file__).resolve().parent / "results"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--draws", type=int, default=20)
    ap.add_argument("--afm", action="store_true")
    ap.add_argument("--json", default=str(RESULTS / "fit.json"))
    args = ap.parse_args(argv)
    import numpy as np
    import springnet
    from fit_helpers import noisy
    from test_recovery import CASES

    rows, out = [], {"machine": C.machine_info(), "date": C.now_iso(), "draws": args.draws, "cases": {}}
    springnet.fit("kelvin_voigt", data=[{"table": CASES["kelvin-voigt K*(w)"][2]([7.5, 1e-6]),
                                         "experiment": {"type": "dynamic"}}],
                  free=CASES["kelvin-voigt K*(w)"][4])                 # warm-up: imports, unit registry
    for label, (model, exp, writer, truth, free) in CASES.items():
        clean = writer(list(truth.values()))
        res = springnet.fit(model, data=[{"table": clean, "experiment": exp}], free=free, starts=4)
        err_free = max(abs(res.values[n] / v - 1) for n, v in truth.items())
        est, se = [], []
        t_one = ev_one = None
        for seed in range(args.draws):
            table = {k: (v if i == 0 else noisy(np.asarray(v), 0.005, 1000 + 97 * seed + i))
                     for i, (k, v) in enumerate(clean.items())}
            t0 = time.perf_counter()
            r = springnet.fit(model, data=[{"table": table, "experiment": exp}], free=free, start=truth)
            if seed == 0:
                t_one, ev_one = time.perf_counter() - t0, r.summary["evaluations"]["residuals"]
            est.append([r.values[n] for n in truth])
            se.append([r.standard_errors[n] for n in truth])
        est, se = np.array(est), np.array(se)
        ratio = se.mean(axis=0) / est.std(axis=0, ddof=1)
        z = np.max(np.abs(est - np.array(list(truth.values()))) / se)
        out["cases"][label] = {"noise_free_max_relative_error": err_free, "noise_free_wall_time_s": res.summary["wall_time_s"],
                               "noise_free_evaluations": res.summary["evaluations"]["residuals"],
                               "se_over_spread": dict(zip(truth, ratio.tolist())), "max_abs_z": float(z),
                               "noisy_fit_wall_time_s": t_one, "noisy_fit_evaluations": ev_one}
        rows.append([label, f"{err_free:.1e}", " ".join(f"{n} {q:.2f}" for n, q in zip(truth, ratio)), f"{z:.2f}",
                     f"{res.summary['evaluations']['residuals']} / {C.fmt_s(res.summary['wall_time_s'])}",
                     f"{ev_one} / {C.fmt_s(t_one)}"])
    print(C.table(["case", "noise-free err", f"SE / spread ({args.draws} draws)", "max |z|",
                   "evals / s (4 starts)", "evals / s (1 noisy)"], rows,
                  title=f"springnet fit on closed-form data (load {C.load_average()})"))
    if args.afm:
        from springnet.fitting.api import run_fit
        from springnet.fitting.spec import parse_fit
        data = C.REPO / "tests" / "fit" / "data" / "kv_afm_setpoint.csv"
        base = {"type": "tapping", "cantilever": {"k": "4 N/m", "f0": "75 kHz", "Q": [220], "free_amplitude": "100 nm"}}
        raw = {"model": "kelvin_voigt", "fit": {"free": {"k": ["1 N/m", "50 N/m"], "c": ["1e-7 N*s/m", "1e-5 N*s/m"]},
                                                "start": {"k": 6.0, "c": 1.2e-6},
                                                "data": [{"file": str(data), "experiment": {"type": "sweep", "base": base}}]}}
        r = run_fit(parse_fit(raw, "<benchmark>", None), workers=2)
        s = r.summary
        out["afm"] = {"values": r.values, "wall_time_s": s["wall_time_s"], "evaluations": s["evaluations"]}
        print(f"AFM Kelvin-Voigt k, c (3 setpoints, 2 workers): k {r.values['k']:.6g} N/m, c {r.values['c']:.6g} "
              f"N s/m; {s['evaluations']['residuals']} evaluations, {s['evaluations']['jacobians']} Jacobians, "
              f"{s['evaluations']['model_runs']} tapping runs, {s['wall_time_s']:.1f} s")
    print(f"wrote {C.write_json(args.json, out)}")


if __name__ == "__main__":
    main()
