"""Compile the shared tapping kernels once per machine, ahead of the first run:

    springnet warmup              # only needed where pip install did not (an editable install, a new numba)

``pip install .`` compiles them already (setup.py's build step): the integrators (DOP853, ExpDOP853,
Radau IIA) and the generic sample that runs every linear network and both static laws, with one or two
driven modes. This command compiles whatever of them is missing -- in two parallel processes -- into the
package's own cache (solver.numba_cache: its ``__pycache__``, or the kernel cache folder where the package
cannot be written), and says "nothing to compile" when nothing is. A nonlinear network or a custom law
compiles its own equations (not the integrator) on its model's first run. Safe to run while other
springnet processes run. The compiling processes die with this one (SIGINT, SIGTERM: exit 130, 143, as
every command).
"""
from __future__ import annotations

import os
import subprocess
import sys
import time

# two parallel processes of about equal cost (solver.compiled.COMPILE_SECONDS)
GROUPS = {"explicit": ("generic", "DOP853", "ExpDOP853"), "stiff": ("Radau",)}


def todo() -> dict:
    """The groups with something left to compile: group -> its parts not compiled yet."""
    from .generic import SAMPLE
    from .kernels import _make, is_compiled
    out = {}
    for g, parts in GROUPS.items():
        left = [p for p in parts if not is_compiled(SAMPLE["rhs_ph"] if p == "generic" else _make(p)["advance"])]
        if left:
            out[g] = left
    return out


def warm(group: str) -> float:
    """Compile (or load) the parts of ``group`` in this process; returns the seconds it took."""
    from .kernels import compile_all
    return compile_all(GROUPS[group])


def cpu_seconds(parts) -> int:
    """The measured compile cost of ``parts`` (solver.kernels.COMPILE_SECONDS; all of them together cost
    less than their sum: they share code)."""
    from .kernels import BUILT, COMPILE_SECONDS
    if set(BUILT) <= set(parts):
        return int(COMPILE_SECONDS["build"] + 0.5)
    return int(min(sum(COMPILE_SECONDS[p] for p in parts), COMPILE_SECONDS["build"]) + 0.5)


def main(argv=None) -> int:
    """``springnet warmup [--bimodal]``: the groups compiled in parallel child processes, which die with this
    one (SIGINT and SIGTERM stop them: the command line turns the signal into exit 130 or 143)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["--group"]:                 # a child: --group NAME PARENT_PID
        from ..parallel import worker_init
        worker_init(int(argv[2]))               # dies with the parent; Ctrl-C is the parent's to handle
        print(f"  {argv[1]} kernels: {warm(argv[1]):.0f} s", flush=True)
        return 0
    from .numba_cache import PACKAGE, _writable, kernel_folder
    if not _writable(PACKAGE / "solver" / "__pycache__"):
        from ..cachedir import require_cache
        from ..errors import SpringnetError
        try:
            require_cache()            # the kernels go to the kernel cache: one that is not kept is of no use
        except SpringnetError as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
    left = todo()
    where = kernel_folder(os.path.join(os.path.dirname(__file__), "dop853.py"), "advance__DOP853")
    if not left:
        print(f"nothing to compile: the tapping kernels are ready ({where})")
        return 0
    groups = list(left)
    parts = [p for g in groups for p in left[g]]
    print(f"compiling the tapping kernels ({', '.join(parts)}) into {where}: ~{cpu_seconds(parts)} s of "
          f"CPU in {len(groups)} parallel process{'es' if len(groups) > 1 else ''}, once per machine ...", flush=True)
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
    print(f"springnet kernels ready in {time.perf_counter() - t0:.0f} s: a model's first tapping run now only "
          "loads them")
    return 0


if __name__ == "__main__":       # the compiling children (--group); the command is ``springnet warmup``
    sys.exit(main())
