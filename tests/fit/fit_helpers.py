"""Shared helpers of the fit tests: closed-form data (written without springnet's solvers), and the
session report of every fit the tests ran (evaluations, Jacobians, model runs, wall time), printed by
tests/conftest.py through :func:`terminal_summary`."""
from __future__ import annotations

import math

import numpy as np

# ---------------------------------------------------------------------------- closed forms (SI)
D = -5e-9          # relaxation step (m)
F = -35e-9         # creep force (N)


def sls_relaxation(t, k_e, k, c, d=D):
    """Holding force of an SLS (k_e parallel to a Maxwell arm k-c) after a step d at t = 0."""
    return -d * (k_e + k * np.exp(-t * k / c))


def sls_creep(t, k_e, k, c, f=F):
    """Probe position of an SLS under a force f from t = 0: retardation time c (k_e + k) / (k_e k)."""
    tau = c * (k_e + k) / (k_e * k)
    return f / k_e * (1 - k / (k_e + k) * np.exp(-t / tau))


def burgers_creep(t, k1, c1, k2, c2, f=F):
    """Burgers (Maxwell k1-c1 in series with Kelvin-Voigt k2|c2) under a force f."""
    return f / k1 + f * t / c1 + f / k2 * (1 - np.exp(-k2 * t / c2))


def burgers_relaxation(t, k1, c1, k2, c2, d=D):
    """Burgers relaxation force: the classical modulus
    G(t) = [(q1 - q2 r1) e^(-r1 t) - (q1 - q2 r2) e^(-r2 t)] / sqrt(p1^2 - 4 p2), with p1 = c1/k1 + c1/k2 +
    c2/k2, p2 = c1 c2/(k1 k2), q1 = c1, q2 = c1 c2/k2, r1,2 = (p1 -+ sqrt(p1^2 - 4 p2)) / (2 p2)."""
    p1 = c1 / k1 + c1 / k2 + c2 / k2
    p2 = c1 * c2 / (k1 * k2)
    q1, q2 = c1, c1 * c2 / k2
    A = math.sqrt(p1 * p1 - 4 * p2)
    r1, r2 = (p1 - A) / (2 * p2), (p1 + A) / (2 * p2)
    G = ((q1 - q2 * r1) * np.exp(-r1 * t) - (q1 - q2 * r2) * np.exp(-r2 * t)) / A
    return -d * G


def kv_storage_loss(f, k, c):
    """Kelvin-Voigt K*(w) = k + i w c."""
    return np.full(np.shape(f), float(k)), 2 * np.pi * np.asarray(f) * c


def wiechert_relaxation(t, k_e, k1, c1, k2, c2, d=D):
    return -d * (k_e + k1 * np.exp(-t * k1 / c1) + k2 * np.exp(-t * k2 / c2))


def noisy(y, level, seed, relative=False):
    """y plus Gaussian noise: level x rms(y) (homoscedastic) or level x |y| (relative)."""
    rng = np.random.default_rng(seed)
    scale = level * np.abs(y) if relative else level * math.sqrt(float(np.mean(np.asarray(y) ** 2)))
    return y + scale * rng.standard_normal(np.shape(y))


def write_csv(path, columns: dict, comment=None):
    """A data file: header 'name [unit]' cells, %.17g numbers."""
    names = list(columns)
    rows = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    with open(path, "w") as fh:
        if comment:
            for line in comment.splitlines():
                fh.write(f"# {line}\n")
        fh.write(",".join(names) + "\n")
        for r in rows:
            fh.write(",".join("%.17g" % v for v in r) + "\n")
    return path


# ---------------------------------------------------------------------------- session report
REPORT: list = []
REPORT_STATE = {"REPORT": "extend"}


def record(label, result):
    """Note a fit for the session report."""
    s = result.summary
    ev = s["evaluations"]
    REPORT.append((label, s["model"], len(s["parameters"]), ev["residuals"], ev["jacobians"], ev["model_runs"],
                   s["wall_time_s"], s["converged"], len(s["starts"])))
    return result


def terminal_summary(terminalreporter):
    if not REPORT:
        return
    tr = terminalreporter
    tr.section("fit: evaluations and wall time of every fit in the tests")
    tr.write_line(f"{'fit':<52} {'model':<20} {'p':>2} {'starts':>6} {'evals':>6} {'jacs':>5} {'runs':>5} "
                  f"{'wall (s)':>9}  converged")
    for label, model, p, ev, jac, runs, wall, conv, starts in sorted(REPORT):
        tr.write_line(f"{label[:52]:<52} {model[:20]:<20} {p:>2} {starts:>6} {ev:>6} {jac:>5} {runs:>5} "
                      f"{wall:>9.3f}  {conv}")
