"""Shared helpers of the benchmark scripts: timing statistics, aligned tables, machine info, JSON.

Nothing here imports numpy at module level, so a script can still set BLAS thread
variables (OPENBLAS_NUM_THREADS, ...) after importing this module and before numpy.
"""
from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import statistics
import subprocess
import sys
from pathlib import Path

BLAS_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS",
            "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")

REPO = Path(__file__).resolve().parents[1]


def set_blas_threads(n: int | None) -> None:
    """Pin the BLAS/OpenMP thread pools; must run before numpy is first imported."""
    if n is None:
        return
    if "numpy" in sys.modules:
        raise RuntimeError("set_blas_threads() must run before numpy is imported")
    for var in BLAS_ENV:
        os.environ[var] = str(int(n))


# -- statistics -------------------------------------------------------------
def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def stats(xs) -> dict:
    """median, min, max and the samples themselves (seconds)."""
    xs = [float(x) for x in xs if x is not None]
    if not xs:
        return {"n": 0, "median": None, "min": None, "max": None, "samples": []}
    return {"n": len(xs), "median": statistics.median(xs), "min": min(xs), "max": max(xs), "samples": xs}


def exponent(t1, t0, n1, n0):
    """Local power law t ~ N^p between two points (None if undefined)."""
    if not t1 or not t0 or n1 == n0 or t1 <= 0 or t0 <= 0:
        return None
    return math.log(t1 / t0) / math.log(n1 / n0)


# -- formatting -------------------------------------------------------------
def fmt_s(x, digits=3) -> str:
    """Seconds, with a precision that suits the magnitude."""
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if x >= 100:
        return f"{x:.0f}"
    if x >= 10:
        return f"{x:.1f}"
    if x >= 0.001:
        return f"{x:.{digits}f}"
    return f"{x:.1e}"


def table(headers, rows, align=None, title=None) -> str:
    """A plain aligned text table. ``align``: a string of 'l'/'r' per column (default: first l, rest r)."""
    rows = [["-" if c is None else str(c) for c in r] for r in rows]
    headers = [str(h) for h in headers]
    ncol = len(headers)
    align = align or ("l" + "r" * (ncol - 1))
    widths = [max([len(headers[i])] + [len(r[i]) for r in rows]) for i in range(ncol)]

    def line(cells):
        out = []
        for i, c in enumerate(cells):
            out.append(c.ljust(widths[i]) if align[i] == "l" else c.rjust(widths[i]))
        return "  ".join(out).rstrip()

    sep = "  ".join("-" * w for w in widths)
    parts = []
    if title:
        parts.append(title)
    parts += [line(headers), sep] + [line(r) for r in rows]
    return "\n".join(parts)


# -- machine info -----------------------------------------------------------
def _version(mod):
    try:
        m = __import__(mod)
        return getattr(m, "__version__", "?")
    except Exception:  # pragma: no cover - optional module
        return None


def _git(*args):
    try:
        return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True, timeout=10).stdout.strip()
    except Exception:  # pragma: no cover
        return None


def machine_info() -> dict:
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        affinity = None
    cpu = None
    try:
        for ln in Path("/proc/cpuinfo").read_text().splitlines():
            if ln.startswith("model name"):
                cpu = ln.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    info = {
        "python": sys.version.split()[0],
        "implementation": platform.python_implementation(),
        "platform": platform.platform(),
        "cpu": cpu,
        "nproc": affinity or os.cpu_count(),
        "cpu_count": os.cpu_count(),
        "numpy": _version("numpy"),
        "scipy": _version("scipy"),
        "sympy": _version("sympy"),
        "springnet": _version("springnet"),
        "blas_env": {v: os.environ.get(v) for v in BLAS_ENV if os.environ.get(v) is not None},
        "git_commit": _git("rev-parse", "HEAD"),
        "git_dirty": bool(_git("status", "--porcelain", "--untracked-files=no")),
    }
    try:
        import numpy as np
        cfg = np.show_config(mode="dicts") if "mode" in np.show_config.__code__.co_varnames else None
        if cfg:
            blas = cfg.get("Build Dependencies", {}).get("blas", {})
            info["blas"] = {k: blas.get(k) for k in ("name", "version", "openblas configuration") if k in blas}
    except Exception:  # pragma: no cover
        pass
    return info


def load_average():
    try:
        return list(os.getloadavg())
    except OSError:  # pragma: no cover
        return None


def now_iso() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


# -- JSON -------------------------------------------------------------------
def _default(o):
    try:
        import numpy as np
        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(o, Path):
        return str(o)
    return str(o)


def _clean(o):
    """NaN/inf -> None (strict JSON), recursively."""
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, dict):
        return {str(k): _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    return o


def write_json(path, data) -> Path:
    data = _clean(data)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, default=_default, allow_nan=False) + "\n")
    tmp.replace(path)
    return path
