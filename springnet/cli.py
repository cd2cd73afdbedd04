"""Command line: ``springnet simulate FILE``, ``springnet presets``, ``springnet show FILE``."""
from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path

from .errors import SpringnetError


def _parse_set(items):
    out = []
    for item in items or []:
        if "=" not in item:
            raise SpringnetError(f"--set {item}: expected NAME=VALUE (e.g. --set k=10 or --set experiment.z_c=60nm)")
        name, value = item.split("=", 1)
        from .io.loader import load_yaml_text
        text = value.strip()
        try:
            parsed = load_yaml_text(text, "--set") if text else text
        except SpringnetError:
            parsed = text
        if isinstance(parsed, str) or parsed is None:
            parsed = text
            # "60nm" -> "60 nm" (pint reads both, but be explicit)
            m = re.fullmatch(r"([-+]?[\d.]+(?:[eE][-+]?\d+)?)([A-Za-zµ].*)", text)
            if m:
                parsed = f"{m.group(1)} {m.group(2)}"
        out.append((name.strip(), parsed))
    return out


def cmd_simulate(args) -> int:
    from .api import Model, apply_overrides
    from .io.model import load_spec
    spec = load_spec(args.file)
    spec = apply_overrides(spec, _parse_set(args.set))
    model = Model(spec)
    outdir = Path(args.out) if args.out else Path(Path(args.file).stem)
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    result = model.run(workers=workers, scheduler=args.scheduler, store=outdir / "points")
    written = result.save(outdir, plot=args.plot)
    s = result.summary
    print(f"{s['model']}: {s['experiment']} in {s['wall_time_s']:.3g} s -> {outdir}/")
    for key in _headline_keys(s):
        v = s[key]
        print(f"  {key:<24} {v:.6g}" if isinstance(v, float) else f"  {key:<24} {v}")
    print("  files: " + ", ".join(p.name for p in written))
    return 0


def _headline_keys(s):
    keys = ["initial_force", "final_force", "instant_displacement", "final_displacement", "static_stiffness",
            "peak_loss_tangent", "peak_loss_tangent_frequency", "amplitude", "phase_deg", "setpoint",
            "dissipated_energy", "dashpot_dissipation", "vdw_work", "max_force", "max_indentation",
            "contact_fraction", "steady_state", "periods", "constraint_residual"]
    return [k for k in keys if k in s and s[k] is not None]


def cmd_presets(args) -> int:
    from .api import presets
    rows = presets()
    width = max(len(r["name"]) for r in rows) if rows else 4
    for r in rows:
        exp = r["experiment"] or "-"
        print(f"{r['name']:<{width}}  {exp:<10}  {r['description']}  [{r['reference']}]")
    return 0


def cmd_show(args) -> int:
    from .api import Model, apply_overrides
    from .io.model import load_spec
    from .equations.show import describe
    spec = apply_overrides(load_spec(args.file), _parse_set(args.set))
    print(describe(Model(spec), latex=args.latex, numeric=args.numeric))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="springnet", description="Spring-dashpot networks probed like an AFM.")
    p.add_argument("--version", action="version", version="springnet " + __import__("springnet").__version__)
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("simulate", help="run the experiment of a model or scene file (or preset name)")
    s.add_argument("file", help="preset name (see 'springnet presets') or path to a YAML file")
    s.add_argument("--out", help="output folder (default: a folder named after the file)")
    s.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="override a parameter (k=10) or experiment key (experiment.z_c=60nm); repeatable")
    s.add_argument("--plot", action="store_true", help="also write PNG figures")
    s.add_argument("--workers", type=int, default=None, help="sweeps: local worker processes (default: all cores)")
    s.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="sweeps: run on a dask.distributed scheduler, e.g. tcp://127.0.0.1:8786")
    s.set_defaults(func=cmd_simulate)
    pr = sub.add_parser("presets", help="list the shipped models")
    pr.set_defaults(func=cmd_presets)
    sh = sub.add_parser("show", help="nodes, elements, states and the derived equations")
    sh.add_argument("file")
    sh.add_argument("--latex", action="store_true", help="print the equations as LaTeX")
    sh.add_argument("--numeric", action="store_true", help="with the parameter values substituted")
    sh.add_argument("--set", action="append", metavar="NAME=VALUE")
    sh.set_defaults(func=cmd_show)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except SpringnetError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:          # e.g. springnet presets | head
        try:
            sys.stdout.close()
        except OSError:
            pass
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
