"""Command line: ``springnet simulate FILE``, ``springnet presets``, ``springnet show FILE``, ``springnet schema``."""
from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from pathlib import Path

from . import parallel
from .errors import SpringnetError
from .terminal import summary_text


def _parse_set(items):
    """``--set NAME=VALUE`` pairs. VALUE is read exactly as the YAML value after ``key:`` in a file (the
    same safe loader and limits, no rewriting), so ``1e-4``, ``60nm``, ``10 N/m`` and ``[220, 450]`` mean
    what they mean in a model file."""
    from .io.loader import load_yaml_text, shorten
    out = []
    for item in items or []:
        if "=" not in item:
            raise SpringnetError(f"--set {shorten(item)}: expected NAME=VALUE (e.g. --set k=10 or --set experiment.z_c=60nm)")
        name, value = (part.strip() for part in item.split("=", 1))
        context = f"--set {shorten(name)}"
        try:
            parsed = load_yaml_text(f"value: {value}", "--set", what="the value")
        except SpringnetError as err:
            raise SpringnetError(err.problem, context=context) from None
        if not isinstance(parsed, dict) or list(parsed) != ["value"]:
            raise SpringnetError("expected one YAML value after '='", context=context)
        out.append((name, parsed["value"]))
    return out


def cmd_simulate(args) -> int:
    from . import progress
    with progress.quiet(args.quiet):
        return _simulate(args)


def _simulate(args) -> int:
    from .api import Model, apply_overrides, spec_digest
    from .environment import seconds
    from .io.loader import shorten
    from .io.model import check_static_law, load_spec
    from .results import OutputFolder
    if args.scheduler is not None and not args.scheduler.strip():    # the options, before anything is read
        raise SpringnetError("--scheduler '': give the address of a dask scheduler, e.g. tcp://127.0.0.1:8786")
    workers = parallel.workers(args.workers)
    timeout = seconds(args.scheduler_timeout, f"--scheduler-timeout {shorten(args.scheduler_timeout)}")
    spec = load_spec(args.file)
    overrides = _parse_set(args.set)
    spec = apply_overrides(spec, overrides)
    check_static_law(spec)              # a --set value of a static law's parameter (a network: build_network)
    model = Model(spec)
    sweep = isinstance(spec.experiment, dict) and spec.experiment.get("type") == "sweep"
    outdir = Path(args.out) if args.out else Path(Path(args.file).stem)
    store = {}
    if sweep:           # (the sweep module only for a sweep)
        from .experiments.sweep import POINT_FILES
        store = {"store": "points", "store_files": POINT_FILES}
    folder = OutputFolder(outdir, spec_digest(spec, experiment=spec.experiment, set=overrides),
                          **store).open(force=args.force)
    try:
        result = model.run(workers=workers, scheduler=args.scheduler, scheduler_timeout=timeout,
                           store=outdir / "points" if sweep else None)
        written = result.save(outdir, plot=args.plot)
    except KeyboardInterrupt as err:
        raise _stopped(err, folder) from None
    except BaseException:
        _close_quietly(folder, None, "failed")
        raise
    s = result.summary
    failed = s.get("failed_points") or []
    folder.close(written, "failed_points" if failed else "complete")
    print(summary_text(s))
    print(f"wrote {folder.where}{os.sep} ({', '.join(p.name for p in written)})")
    _warn_about(s)
    return 1 if failed else 0


def _warn_about(s):
    """On stderr: the run's warnings (summary.json's ``warnings``: failed sweep points, runs without a steady
    state, the engine's warnings; results.with_warnings)."""
    for w in s.get("warnings") or []:
        warn(str(w))


def warn(text):
    print(f"warning: {text}", file=sys.stderr)


class _Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM, raised in the main thread by the handler that cli.main installs."""

    def __init__(self, signame="SIGINT"):
        super().__init__(signame)
        self.signame = signame


class _Stop(Exception):
    """End the command: ``message`` on stderr, exit ``status``."""

    def __init__(self, message, status):
        super().__init__(message)
        self.status = status


EXIT_SIGNAL = {"SIGINT": 130, "SIGTERM": 143}


def _quiet_shutdown():
    """An interrupted process is about to exit: objects a signal left half-built (numba/llvmlite's, when it
    arrives during a compilation) may fail in their finalizers at shutdown; Python would print those as
    "Exception ignored in ..." tracebacks. The one line saying why the run stopped is the whole message."""
    sys.unraisablehook = lambda unraisable: None


def _stopped(err, folder) -> _Stop:
    """An interrupted run: a sweep keeps its finished points and writes sweep.csv with them and a
    summary.json marked incomplete; a single run leaves no summary.json."""
    signame = getattr(err, "signame", "SIGINT")
    previous = {sig: signal.signal(sig, signal.SIG_IGN) for sig in _SIGNALS} if _in_main_thread() else {}
    try:
        partial = getattr(err, "partial", None)
        message = f"interrupted ({signame})"
        if partial is not None:
            s = partial.summary
            s["interrupted"] = signame
            try:
                written = partial.save(folder.path)
            except SpringnetError as exc:
                written = None
                message += f"; {exc}"
            _close_quietly(folder, written, "interrupted")
            kept = sum(1 for r in s["runs"] if not r.get("failed"))       # failed points are not stored
            message += (f"; {kept} of {s['points_total']} points kept in {folder.where}{os.sep}points "
                        "— rerun the same command to finish")
        else:
            _close_quietly(folder, None, "interrupted")
        return _Stop(message, EXIT_SIGNAL.get(signame, 130))
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler if handler is not None else signal.SIG_DFL)


def _close_quietly(folder, written, status):
    try:
        folder.close(written, status)
    except SpringnetError:
        pass        # the error that ended the run is the one to report


def cmd_presets(args) -> int:
    from .io.presets import presets
    rows = presets()
    width = max(len(r["name"]) for r in rows) if rows else 4
    for r in rows:
        exp = r["experiment"] or "-"
        print(f"{r['name']:<{width}}  {exp:<10}  {r['description']}  [{r['reference']}]")
    return 0


def cmd_show(args) -> int:
    from .api import Model, apply_overrides
    from .io.model import check_static_law, load_spec
    from .equations.show import describe
    if args.diagram:
        from .diagram import check_path
        check_path(args.diagram)          # a wrong suffix is refused before anything is derived
    spec = apply_overrides(load_spec(args.file), _parse_set(args.set))
    check_static_law(spec)
    model = Model(spec)
    if args.diagram:
        model.diagram(args.diagram)
    print(describe(model, latex=args.latex, numeric=args.numeric))
    if args.diagram:
        print(f"wrote {os.path.abspath(args.diagram)}")
    return 0


def cmd_schema(args) -> int:
    """The JSON Schema of model, scene and fit files on stdout (made from the loaders' tables)."""
    from .io.schema import schema_text
    sys.stdout.write(schema_text())
    return 0


def cmd_fit(args) -> int:
    """Fit a model's parameters to measured data (springnet/fitting/cli.py; docs/fitting.md)."""
    from .fitting.cli import run
    return run(args)


def cmd_figures(args) -> int:
    """The paper's figures regenerated (springnet/figures): PNG, SVG and CSV into --out."""
    from . import progress
    from .figures import generate
    with progress.quiet(args.quiet):
        return generate(out=args.out, quick=args.quick, only=args.only, workers=parallel.workers(args.workers),
                        validation=args.validation)


def cmd_warmup(args) -> int:
    """Compile whatever of the tapping kernels pip install did not (springnet/solver/warmup.py)."""
    from .solver.warmup import main as warm
    return warm([])


def cmd_cache(args) -> int:
    """``springnet cache``: where the kernel cache is, how much it holds, by kind; ``clear``: empty it
    (springnet/cache_admin.py)."""
    from . import cache_admin
    if args.action == "clear":
        from .io.units import human
        removed, freed, kept = cache_admin.clear()
        print(f"removed {removed} entr{'y' if removed == 1 else 'ies'} ({human(float(freed), 'B')}) from "
              f"{cache_admin.root()}" + (f"; {kept} in use by another process kept" if kept else ""))
        return 0
    print(cache_admin.report())
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse, its refusals in one line (``error: springnet simulate: argument --workers: expected one
    argument (see springnet simulate --help)``, exit 2) instead of the usage and the error."""

    def error(self, message):
        self.exit(2, f"error: {self.prog}: {' '.join(str(message).split())} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="springnet", description="Spring-dashpot networks probed like an AFM.")
    p.add_argument("--version", action="version", version="springnet " + __import__("springnet").__version__)
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("simulate", help="run the experiment of a model or scene file (or preset name)")
    s.add_argument("file", help="preset name (see 'springnet presets') or path to a YAML file")
    s.add_argument("--out", help="output folder (default: a folder named after the file)")
    s.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="override a parameter (k=10) or experiment key (experiment.z_c=60nm); repeatable")
    s.add_argument("--plot", action="store_true", help="also write PNG figures")
    s.add_argument("--workers", default=None, metavar="N",
                   help="sweeps: local worker processes, at least 1 (default and at most: all cores)")
    s.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="sweeps: run on a dask.distributed scheduler, e.g. tcp://127.0.0.1:8786")
    s.add_argument("--scheduler-timeout", default=10.0, metavar="SECONDS",
                   help="sweeps: how long to try to reach the scheduler (default: 10 s; also e.g. 2min)")
    s.add_argument("--force", action="store_true",
                   help="use DIR even if it holds another run or files springnet did not write: first remove "
                        "the files its manifest lists (and the points of points/), nothing else")
    s.add_argument("-q", "--quiet", action="store_true",
                   help="no progress output (compile notice, status line, sweep bar); these are shown only on a "
                        "terminal anyway, or with SPRINGNET_PROGRESS=1")
    s.set_defaults(func=cmd_simulate)
    pr = sub.add_parser("presets", help="list the shipped models")
    pr.set_defaults(func=cmd_presets)
    sh = sub.add_parser("show", help="nodes, elements, states and the derived equations")
    sh.add_argument("file", help="preset name or path to a YAML file")
    sh.add_argument("--latex", action="store_true", help="print the formulas as LaTeX")
    sh.add_argument("--numeric", action="store_true",
                    help="with the parameter values substituted (in the element laws and the equations)")
    sh.add_argument("--set", action="append", metavar="NAME=VALUE", help="override a parameter, as for simulate")
    sh.add_argument("--diagram", metavar="OUT", help="also draw the network's schematic into OUT (.png or .svg)")
    sh.set_defaults(func=cmd_show)
    sc = sub.add_parser("schema", help="print the JSON Schema of model, scene and fit files (for editors)")
    sc.set_defaults(func=cmd_schema)
    from .fitting.cli import add_arguments as fit_arguments
    ft = sub.add_parser("fit", help="fit a model's parameters to measured data (a fit file; --compare models)")
    fit_arguments(ft)
    ft.set_defaults(func=cmd_fit)
    fg = sub.add_parser("figures", help="regenerate the paper's figures (PNG, SVG and the data as CSV)")
    fg.add_argument("--out", default="figures", help="output folder (default: ./figures)")
    fg.add_argument("--quick", action="store_true", help="a coarse grid (every panel, fewer points: for CI)")
    fg.add_argument("--only", metavar="FIGS", help="some figures only, e.g. fig7 or fig1,fig3,figS1")
    fg.add_argument("--workers", default=None, metavar="N",
                    help="local worker processes, at least 1 (default and at most: all cores)")
    fg.add_argument("--validation", metavar="FILE",
                    help="also write the paper's statements against the measured values (docs/validation.md)")
    fg.add_argument("-q", "--quiet", action="store_true", help="no progress output on stderr")
    fg.set_defaults(func=cmd_figures)
    wu = sub.add_parser("warmup", help="compile the tapping kernels where pip install did not (an editable "
                                       "install); 'nothing to compile' when they are ready")
    wu.add_argument("--bimodal", action="store_true",
                    help="accepted for older scripts: a bimodal drive runs on the same kernels")
    wu.set_defaults(func=cmd_warmup)
    ca = sub.add_parser("cache", help="where the kernel cache is and what it holds; 'clear' empties it")
    ca.add_argument("action", nargs="?", choices=["clear"], help="clear: remove every entry of the cache")
    ca.set_defaults(func=cmd_cache)
    return p


_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _in_main_thread():
    return threading.current_thread() is threading.main_thread()


def _on_signal(signum, frame):
    raise _Interrupted(signal.Signals(signum).name)


def _debug() -> bool:
    """SPRINGNET_DEBUG=1: the traceback of an internal error (an invalid value was refused at the start)."""
    from .environment import get
    try:
        return bool(get("SPRINGNET_DEBUG"))
    except SpringnetError:
        return False


PRUNED_AFTER = ("simulate", "figures", "fit", "warmup")      # commands after which the cache may be pruned


def main(argv=None) -> int:
    """Exit status: 0 success, 1 finished with failed sweep points, 2 error (bad input, file system, ...),
    3 internal error, 130 SIGINT, 143 SIGTERM."""
    parser = build_parser()
    args = parser.parse_args(argv)
    # SIGINT and SIGTERM stop the run cleanly (also when SIGINT came ignored, as in a background job of a
    # non-interactive shell); the previous handlers come back on return
    previous = {sig: signal.signal(sig, _on_signal) for sig in _SIGNALS} if _in_main_thread() else {}
    try:
        from .environment import check_all
        for note in check_all():             # every SPRINGNET_* variable, before anything runs
            warn(note)
        status = args.func(args)
        if args.command in PRUNED_AFTER:
            from .cache_admin import prune_now_and_then
            prune_now_and_then()             # the kernel cache's unused entries, at most once a day
        return status
    except SpringnetError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except _Stop as stop:
        if stop.status in EXIT_SIGNAL.values():
            _quiet_shutdown()
        print(f"error: {stop}", file=sys.stderr)
        return stop.status
    except KeyboardInterrupt as err:
        _quiet_shutdown()
        signame = getattr(err, "signame", "SIGINT")
        print(f"error: interrupted ({signame})", file=sys.stderr)
        return EXIT_SIGNAL.get(signame, 130)
    except BrokenPipeError:          # e.g. springnet presets | head
        try:
            sys.stdout.close()
        except OSError:
            pass
        return 0
    except OSError as err:           # a backstop: file-system faults are reported where they happen
        from .results import os_cause
        where = f"{err.filename}: " if err.filename else ""
        print(f"error: {where}{os_cause(err)}", file=sys.stderr)
        return 2
    except MemoryError:
        print("error: out of memory (try fewer --workers, fewer points or a coarser samples_per_period)",
              file=sys.stderr)
        return 2
    except Exception as err:         # noqa: BLE001 - the last resort: one line, never a traceback
        if _debug():
            raise
        text = " ".join(str(err).split())[:200]
        print(f"error: internal error ({type(err).__name__}: {text}); please report it with the input file "
              "— set SPRINGNET_DEBUG=1 for the traceback", file=sys.stderr)
        return 3
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler if handler is not None else signal.SIG_DFL)
        if argv is None:
            # the command (``springnet ...``, ``python -m springnet``) ends the process: the objects it made
            # (sympy's, numba's: a large heap) are left to the exit rather than traversed by the collector
            # once more at the interpreter's shutdown, which would cost ~0.4 s after a tapping run
            import gc
            gc.freeze()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
