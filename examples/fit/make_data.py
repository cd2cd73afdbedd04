"""Writes the example data sets of examples/fit/ (run from anywhere: python examples/fit/make_data.py).

relaxation.csv, creep.csv: a standard linear solid (k_e = 7.5 N/m, k = 7.5 N/m, c = 5e-5 N*s/m; the
    paper's Fig. 3 values) from its closed forms, not from springnet: the holding force after a -5 nm step,
    F(t) = 5 nm (k_e + k exp(-t k / c)), and the position under -35 nN, x(t) = F/k_e (1 - k/(k_e + k)
    exp(-t/tau)), tau = c (k_e + k)/(k_e k); both with Gaussian noise of 0.5 % of the curve's rms
    (numpy default_rng, seeds 1 and 2).
afm.csv: dissipated energy and phase vs setpoint of a Kelvin-Voigt sample (k = 7.5 N/m, c = 1e-6 N*s/m)
    under a one-mode cantilever (4 N/m, 75 kHz, Q 220, A01 100 nm). A tapping run has no closed form: these
    are springnet's own tapping runs at tight tolerances (solver.rtol 1e-11, steady.tol 1e-10), with 0.5 %
    noise on each value (seed 3) and the matching sigma columns.
ramp.csv: a force curve of the same SLS as an instrument gives it: springnet's own ramp (the base from 5 nm
    to -10 nm and back at 1 mm/s, the default 4 N/m lever, no attraction: tip.hamaker 0, 101 samples), the
    force against the base position with a leg column, the base axis's zero 2 nm below the surface (the
    contact point at base = 2 nm), a 0.15 nN baseline offset and Gaussian noise of 1 % of the curve's rms
    (seed 4).
indentation.csv: a force curve of a soft material: springnet's own indentation ramp over the hydrogel SLS of
    examples/hydrogel_indentation.yaml (E_inf = 10 kPa, E_arm = 20 kPa, eta = 200 Pa*s; a 5 um sphere, nu 0.5,
    on a 0.5 N/m lever: the base from 1 um to -2 um at 10 um/s, a 0.1 s dwell, back; 101 samples), t, base,
    force and leg, the base axis's zero 0.3 um below the surface (the contact point at base = 0.3 um), a 1 nN
    baseline offset and Gaussian noise of 1 % of the curve's rms (seed 5).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
EV = 1.602176634e-19


def write(path, columns, comment):
    names = list(columns)
    with open(path, "w") as fh:
        for line in comment.strip().splitlines():
            fh.write(f"# {line}\n")
        fh.write(",".join(names) + "\n")
        for row in zip(*(columns[n] for n in names)):
            fh.write(",".join(f"{v:.10g}" for v in row) + "\n")


def sls():
    k_e, k, c = 7.5, 7.5, 5e-5
    t = np.linspace(0.0, 200e-6, 201)
    force = 5e-9 * (k_e + k * np.exp(-t * k / c))
    force = force + 0.005 * np.sqrt(np.mean(force ** 2)) * np.random.default_rng(1).standard_normal(t.size)
    write(HERE / "relaxation.csv", {"t [us]": t * 1e6, "force [nN]": force * 1e9},
          "SLS k_e = 7.5 N/m, k = 7.5 N/m, c = 5e-5 N*s/m; relaxation after a -5 nm step at t = 0\n"
          "closed form F = 5 nm (k_e + k exp(-t k/c)) + 0.5 % rms Gaussian noise (seed 1); make_data.py")
    tau = c * (k_e + k) / (k_e * k)
    t = np.linspace(0.0, 100e-6, 201)
    x = -35e-9 / k_e * (1 - k / (k_e + k) * np.exp(-t / tau))
    x = x + 0.005 * np.sqrt(np.mean(x ** 2)) * np.random.default_rng(2).standard_normal(t.size)
    write(HERE / "creep.csv", {"t [us]": t * 1e6, "surface [nm]": x * 1e9},
          "SLS k_e = 7.5 N/m, k = 7.5 N/m, c = 5e-5 N*s/m; creep under -35 nN from t = 0\n"
          "closed form x = F/k_e (1 - k/(k_e + k) exp(-t/tau)), tau = c (k_e + k)/(k_e k), + 0.5 % rms noise "
          "(seed 2); make_data.py")


def afm():
    import springnet
    setpoints = [0.5, 0.6, 0.7, 0.8]
    model = springnet.load("kelvin_voigt", set={"k": 7.5, "c": 1e-6})
    base = {"type": "tapping", "cantilever": {"k": "4 N/m", "f0": "75 kHz", "Q": [220], "free_amplitude": "100 nm"},
            "solver": {"rtol": 1e-11}, "steady": {"tol": 1e-10}}
    s = model.run({"type": "sweep", "base": base, "vary": {"setpoint": setpoints}}, workers=1)
    rows = sorted(s.summary["runs"], key=lambda r: r["setpoint_target"])
    rng = np.random.default_rng(3)
    E = np.array([r["dissipated_energy"] for r in rows]) / EV
    P = np.array([r["phase_deg"] for r in rows])
    write(HERE / "afm.csv", {"setpoint": [r["setpoint_target"] for r in rows],
                             "dissipated_energy [eV]": E * (1 + 0.005 * rng.standard_normal(E.size)),
                             "sigma_dissipated_energy [eV]": 0.005 * E,
                             "phase_deg [deg]": P * (1 + 0.005 * rng.standard_normal(P.size)),
                             "sigma_phase_deg [deg]": 0.005 * P},
          "Kelvin-Voigt k = 7.5 N/m, c = 1e-6 N*s/m tapped by a 4 N/m, 75 kHz, Q 220 cantilever, A01 = 100 nm\n"
          "springnet tapping runs (rtol 1e-11, steady.tol 1e-10; no closed form exists) + 0.5 % noise per value "
          "(seed 3); make_data.py")


def ramp():
    import springnet
    shift, baseline = 2e-9, 0.15e-9
    r = springnet.load("sls").ramp("5 nm", "-10 nm", velocity="1 mm/s", points=101, tip={"hamaker": 0})
    ts = r.timeseries
    keep = ts["event"] == 0              # the rows springnet adds at contact and release: not a measurement's
    force = ts["force"] + 0.01 * np.sqrt(np.mean(ts["force"] ** 2)) * np.random.default_rng(4).standard_normal(
        ts["force"].size) + baseline
    write(HERE / "ramp.csv", {"base [nm]": (ts["base"][keep] + shift) * 1e9, "force [nN]": force[keep] * 1e9,
                              "leg": ts["leg"][keep]},
          "SLS k_e = 7.5 N/m, k = 7.5 N/m, c = 5e-5 N*s/m; force ramp from 5 nm to -10 nm and back at 1 mm/s,\n"
          "cantilever 4 N/m, no attraction; springnet's ramp (101 samples), base axis shifted by +2 nm (contact\n"
          "point at base = 2 nm), baseline +0.15 nN, 1 % rms Gaussian noise (seed 4); make_data.py")


def indentation():
    import springnet
    shift, baseline, points = 0.3e-6, 1e-9, 101
    model = springnet.load(str(HERE.parent / "hydrogel_indentation.yaml"))
    ts = model.run(overrides={"points": points}).timeseries
    keep = np.isin(ts["t"], np.linspace(0.0, ts["t"][-1], points))    # not the row added at the contact
    force = ts["force"][keep]
    force = force + 0.01 * np.sqrt(np.mean(force ** 2)) * np.random.default_rng(5).standard_normal(force.size) + baseline
    write(HERE / "indentation.csv", {"t [ms]": ts["t"][keep] * 1e3, "base [um]": (ts["base"][keep] + shift) * 1e6,
                                     "force [nN]": force * 1e9, "leg": ts["leg"][keep]},
          "hydrogel SLS material E_inf = 10 kPa, E_arm = 20 kPa, eta = 200 Pa*s (examples/hydrogel_indentation.yaml)\n"
          "indented by a 5 um sphere (nu 0.5) on a 0.5 N/m lever: base from 1 um to -2 um at 10 um/s, dwell 0.1 s,\n"
          "back; springnet's indentation ramp (101 samples), base axis shifted by +0.3 um (contact point at base =\n"
          "0.3 um), baseline +1 nN, 1 % rms Gaussian noise (seed 5); make_data.py")


if __name__ == "__main__":
    import sys
    which = sys.argv[1:] or ["sls", "afm", "ramp", "indentation"]
    for name in which:
        {"sls": sls, "afm": afm, "ramp": ramp, "indentation": indentation}[name]()
    print(f"wrote the data of {', '.join(which)} into {HERE}")
