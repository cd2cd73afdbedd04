"""``springnet fit FILE [--out DIR] [--workers N] [--plot] [--compare M1,M2,...] [--force]``."""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

from .. import parallel
from ..errors import SpringnetError


def add_arguments(f):
    f.add_argument("file", help="a fit file (YAML): model, fit: {free, data, ...} (docs/fitting.md)")
    f.add_argument("--out", help="output folder (default: FILE's name with _fit, or with _compare for --compare, in "
                                 "the current folder)")
    f.add_argument("--workers", default=None, metavar="N",
                   help="processes for the finite differences of AFM (sweep) data (default: all cores)")
    f.add_argument("--plot", action="store_true", help="also write PNG figures: data vs fit and residuals")
    f.add_argument("--compare", default=None, metavar="MODELS",
                   help="fit each of these models (comma-separated presets or files) to the data and rank "
                        "them by AIC, e.g. maxwell,kelvin_voigt,sls,wiechert")
    f.add_argument("--force", action="store_true",
                   help="use DIR even if it holds another run or files springnet did not write")
    f.add_argument("-q", "--quiet", action="store_true", help="no progress line")


def _digest(spec, compare):
    from .. import __version__
    h = hashlib.sha256()
    h.update(f"springnet {__version__}\nfit\n{compare or ''}\n".encode())
    h.update(spec.source_text.encode())
    for e in spec.data:
        h.update(e.label.encode())
        for name in e.table.names:
            h.update(name.encode() + b"[" + e.table.units[name].encode() + b"]")
            h.update(",".join(e.table.cells[name]).encode())
    return h.hexdigest()


def run(args) -> int:
    from .. import progress
    with progress.quiet(args.quiet):
        return _run(args)


def _run(args) -> int:
    from ..io.loader import load_yaml_file
    from ..results import OutputFolder
    from .api import compare, run_fit
    from .spec import load_fit_file
    spec = load_fit_file(args.file)
    candidates = None
    if args.compare is not None:
        candidates = [c.strip() for c in args.compare.split(",") if c.strip()]
        if not candidates:
            raise SpringnetError("--compare: give model names, e.g. --compare maxwell,kelvin_voigt,sls,wiechert")
        if len(candidates) > 20:
            raise SpringnetError(f"--compare: {len(candidates)} models; springnet compares at most 20 at once")
    workers = parallel.workers(args.workers)
    # not simulate's folder, and a comparison not the plain fit's
    outdir = Path(args.out) if args.out else Path(Path(args.file).stem + ("_compare" if candidates else "_fit"))
    folder = OutputFolder(outdir, _digest(spec, args.compare)).open(force=args.force)
    try:
        if candidates:
            raw = load_yaml_file(args.file)
            result = compare(raw, spec, candidates, workers=workers)
        else:
            result = run_fit(spec, workers=workers)
        written = result.save(outdir, plot=args.plot)
    except BaseException as err:
        try:
            folder.close(None, "interrupted" if isinstance(err, KeyboardInterrupt) else "failed")
        except SpringnetError:
            pass
        raise
    folder.close(written, "complete")
    where = f"{folder.where}{os.sep}"
    if candidates:
        print(f"{len(candidates)} models fitted to {', '.join(e.label for e in spec.data)}, ranked by AIC:")
        print(result.text())
        for row in result.rows:
            if row["failed"]:
                _warn(f"{row['model']}: the fit failed: {row['error']}")
                continue
            for w in result.results[row["model"]].summary["warnings"]:
                _warn(f"{row['model']}: {w}")
        print(f"wrote {where} (compare.json, "
              + ", ".join(f"{r['folder']}{os.sep}" for r in result.rows if not r["failed"]) + ")")
        ok = all(r["converged"] for r in result.rows)
        if not ok:
            _warn("some fits failed or did not converge (compare.json: converged, error)")
        return 0 if ok else 1
    print(result.text())
    for w in result.summary["warnings"]:
        _warn(w)
    for n in result.summary["notes"][:5]:
        _warn(n)
    print(f"wrote {where} ({', '.join(p.name for p in written)})")
    if not result.converged:
        _warn(f"the fit did not converge: {result.summary['reason']}")
        return 1
    return 0


def _warn(text):
    import sys
    print(f"warning: {text}", file=sys.stderr)
