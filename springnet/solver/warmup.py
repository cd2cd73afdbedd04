"""Compile the shared tapping kernels once per machine, ahead of the first run:

    springnet warmup [--bimodal]               # after pip install (also: python -m springnet.solver.warmup)

The generic kernel serves every linear network and both static laws (DOP853 and Radau IIA in one module),
the ExpDOP853 kernel the stiff linear networks (solver.expdop853); both are compiled into the kernel
cache ($SPRINGNET_CACHE, default ~/.cache/springnet), the two modules in parallel processes. A model's
first tapping run then only loads them (its sympy derivation remains); a nonlinear network or a custom
law still compiles its own kernel on its first run. Safe to run while other springnet processes run: the
cache's compile lock makes every kernel compile once. The compiling processes die with this one (SIGINT,
SIGTERM: exit 130, 143, as every command).
"""
from __future__ import annotations

import os
import subprocess
import sys
import time

# each group is one kernel module (one compile lock): the groups run in parallel processes
GROUPS = {"generic": ("DOP853", "Radau"), "exp": ("ExpDOP853",), "bimodal": ("DOP853",)}
DEFAULT_GROUPS = ("generic", "exp")          # bimodal (a second drive on mode 2) with --bimodal


def machine(bimodal: bool = False, model: str = "sls"):
    """The phase machine of a tapping run of ``model`` at z_c = 80 nm (the default cantilever; mode 2
    driven too with ``bimodal``): what a kernel is compiled for."""
    import springnet
    from ..experiments.base import parse_block
    from ..experiments.tapping import STEADY_FIELDS, TipRun, parse_cantilever, parse_tip
    cantilever = parse_cantilever({"free_amplitude_2": 2e-9} if bimodal else {})
    run = TipRun(springnet.load(model), cantilever, parse_tip({}), {"backend": "compiled"},
                 parse_block({}, STEADY_FIELDS, allow_type=False))
    return run._machine(80e-9)


def warm(group: str) -> float:
    """Compile (or load) the kernels of ``group`` in this process; returns the seconds it took."""
    from .compiled import CompiledStepper
    t0 = time.perf_counter()
    m = machine(bimodal=group == "bimodal")
    for method in GROUPS[group]:
        CompiledStepper(m, method=method, atol=1e-12)
    return time.perf_counter() - t0


def cpu_seconds(groups) -> int:
    """The measured compile cost of ``groups`` (solver.compiled.COMPILE_SECONDS: a group is a kernel kind)."""
    from .compiled import COMPILE_SECONDS
    return int(sum(COMPILE_SECONDS[(g, m)] for g in groups for m in GROUPS[g]) + 0.5)


def main(argv=None) -> int:
    """``springnet warmup [--bimodal]``: the groups compiled in parallel child processes, which die with this
    one (SIGINT and SIGTERM stop them: the command line turns the signal into exit 130 or 143)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["--group"]:                 # a child: --group NAME PARENT_PID
        from ..parallel import worker_init
        worker_init(int(argv[2]))               # dies with the parent; Ctrl-C is the parent's to handle
        print(f"  {argv[1]} kernels: {warm(argv[1]):.0f} s", flush=True)
        return 0
    groups = list(DEFAULT_GROUPS) + (["bimodal"] if "--bimodal" in argv else [])
    from ..errors import SpringnetError
    from ..cachedir import require_cache
    try:
        where = require_cache()         # a cache that is not kept: nothing to warm up
    except SpringnetError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"compiling the shared tapping kernels ({', '.join(groups)}) into {where}: ~{cpu_seconds(groups)} s of "
          f"CPU in {len(groups)} parallel processes, once per machine ...", flush=True)
    t0 = time.perf_counter()
    procs = []
    try:
        for g in groups:
            # a session of their own: a Ctrl-C at the terminal reaches this process only, which stops them
            procs.append(subprocess.Popen([sys.executable, "-m", "springnet.solver.warmup", "--group", g,
                                           str(os.getpid())], start_new_session=True))
        rc = 0
        for p in procs:
            rc = max(rc, p.wait())
    finally:
        for p in procs:                         # stopped (a signal, an error): the children go too
            if p.poll() is None:
                p.kill()
                p.wait()
    if rc:
        print(f"error: compiling the kernels failed (exit {rc}); springnet still runs and compiles them on first use",
              file=sys.stderr)
        return 2
    print(f"springnet kernels ready in {time.perf_counter() - t0:.0f} s: a new linear network's or static law's "
          "first tapping run now only loads them")
    return 0


if __name__ == "__main__":
    if sys.argv[1:2] == ["--group"]:
        sys.exit(main())
    from ..cli import main as cli                # the command's signal handling and exit statuses
    sys.exit(cli(["warmup"] + sys.argv[1:]))
