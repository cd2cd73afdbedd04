"""Local worker processes, one way for every pool of springnet (sweeps, figures, fits): how many there may
be, how a worker starts (Ctrl-C is the parent's business; it dies with the parent, also when that is
SIGKILLed), how a pool stops (at once, on an error or a signal), and what a worker that died means (a
one-line SimulationError naming how it died, not an internal error).

``--workers N`` (and ``workers=`` of the Python API) is checked here: a whole number of at least 1; more
than the machine's cores run as many as it has (said once, as a ``warning:`` line on stderr).
"""
from __future__ import annotations

import numbers
import os
import signal
import sys
import threading
import time

from .errors import SimulationError, SpringnetError

_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_START = "fork" if sys.platform.startswith("linux") else "spawn"     # how pool workers start


def cores() -> int:
    """The cores this process may run on (its CPU affinity where the system says, else all of them)."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except (AttributeError, OSError):
        return max(os.cpu_count() or 1, 1)


def workers(value, option="--workers", default=None) -> int:
    """The number of worker processes for ``value`` (None: ``default``, or every core): a whole number of at
    least 1, else a SpringnetError naming ``option``; capped at cores() (a ``warning:`` line says so)."""
    n = cores()
    if value is None:
        value = default if default is not None else n
    from .io.loader import shorten
    count = value
    if isinstance(value, str):
        digits = value.strip().lstrip("+")
        count = (int(digits) if len(digits) <= 18 else n + 1) if digits.isdecimal() else None   # (huge: > n)
    if isinstance(count, bool) or not isinstance(count, numbers.Integral) or count < 1:
        raise SpringnetError(f"{option} {shorten(value)}: give a whole number of worker processes, at least 1 "
                             f"(this machine has {n} core{'s' if n != 1 else ''}; more run as {n})")
    if count > n:
        print(f"warning: {option} {shorten(str(value).strip())}: this machine has {n} core{'s' if n != 1 else ''}; "
              f"running {n} worker process{'es' if n != 1 else ''}", file=sys.stderr)
        return n
    return int(count)


# ---------------------------------------------------------------------------- said once a run
def run_wide_damage_notice(flag=None):
    """The damaged-cache notice (cachedir.damaged: an entry discarded and rebuilt) said once a run:
    a pool's parent and its workers share one flag (cachedir.RUN_DAMAGE_FLAG), so that the first of
    them to find a damaged entry says so and the others (each finding its own) repair theirs quietly.
    Called by the parent when it makes a pool (``flag`` None: a new one, already set if the parent has said
    it) and by each worker with the pool's; returns the flag (the pool clears it when it ends)."""
    from . import cachedir
    if flag is None:
        import multiprocessing as mp
        flag = mp.get_context(_START).Value("b", 1 if cachedir._DAMAGE_SAID else 0)
    cachedir.RUN_DAMAGE_FLAG = flag
    return flag


def worker_init(parent, init=None, args=(), damage_said=None):
    """A pool worker: SIGINT is ignored (the parent stops the pool), SIGTERM ends it quietly, and it dies
    with its parent (Linux: PR_SET_PDEATHSIG; elsewhere a watchdog thread); a damaged cache entry it finds
    is said only if nobody in the run said one (run_wide_damage_notice); then ``init(*args)``."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):         # blocked by the parent while it forked (Pool.submit)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _SIGNALS)
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)     # 1 = PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:          # the parent died before we could ask
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True, name="springnet-parent-watch").start()
    if damage_said is not None:
        run_wide_damage_notice(damage_said)
    if init is not None:
        init(*args)


def _watch_parent(parent):
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(1)


class _Blocked:
    """SIGINT and SIGTERM held back in this thread (and in the processes it forks meanwhile): a worker
    starts with them blocked until worker_init has set its own handlers."""

    def __enter__(self):
        self.old = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS) if hasattr(signal, "pthread_sigmask") else None
        return self

    def __exit__(self, *exc):
        if self.old is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, self.old)   # a signal that came meanwhile is handled now
        return False


# ---------------------------------------------------------------------------- the pool
class Pool:
    """A process pool of ``n`` workers (``what`` names them in messages: "sweep", "figure", "fit"; ``note``
    ends the message of a worker that died). As a context manager: any exception stops it at once
    (workers killed, nothing waited for), and a worker that died becomes a SimulationError; a normal exit
    shuts it down."""

    def __init__(self, n: int, what: str, init=None, args=(), note="try fewer --workers"):
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor
        ctx = mp.get_context(_START)
        self.what = what
        self.note = note
        self.n = int(n)
        said = run_wide_damage_notice()
        self.executor = ProcessPoolExecutor(max_workers=self.n, mp_context=ctx, initializer=worker_init,
                                            initargs=(os.getpid(), init, tuple(args), said))
        self._started = False
        self._processes = {}

    def submit(self, fn, *args):
        if self._started:
            return self.executor.submit(fn, *args)
        with _Blocked():             # the first submit forks the workers (fork: all of them at once)
            fut = self.executor.submit(fn, *args)
            self._started = True
            self._processes = dict(getattr(self.executor, "_processes", None) or {})
        return fut

    def stop(self):
        """Kill the workers and drop what is queued (no waiting for running tasks)."""
        procs = list((getattr(self.executor, "_processes", None) or {}).values()) or list(self._processes.values())
        for proc in procs:
            try:
                proc.kill()
            except (OSError, ValueError, AttributeError):
                pass
        self.executor.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            try:
                proc.join(1.0)
            except (OSError, ValueError, AssertionError, AttributeError):
                pass

    def died(self) -> SimulationError:
        """The error of a worker that died: how (a signal, an exit status), and the likely reason."""
        how = "killed, or out of memory?"
        for proc in self._processes.values():
            code = getattr(proc, "exitcode", None)
            if code is None or code == 0 or code == -signal.SIGTERM:    # (the pool ends the others with SIGTERM)
                continue
            if code < 0:
                try:
                    name = signal.Signals(-code).name
                except ValueError:
                    name = f"signal {-code}"
                how = f"killed by {name}" + (": out of memory, or killed by someone?" if name == "SIGKILL" else "")
            else:
                how = f"exited with status {code}"
            break
        return SimulationError(f"a {self.what} worker process died ({how}); {self.note}")

    def stopped_by(self, err: BaseException) -> BaseException:
        """Stop the pool at once because of ``err``; returns what to raise: a SimulationError for a worker
        that died (BrokenProcessPool), else ``err`` itself."""
        from concurrent.futures.process import BrokenProcessPool
        self.stop()
        return self.died() if isinstance(err, BrokenProcessPool) else err

    def __enter__(self):
        return self

    def __exit__(self, kind, err, tb):
        from . import cachedir
        cachedir.RUN_DAMAGE_FLAG = None          # the run's notice flag ends with its pool
        if kind is None:
            self.executor.shutdown()
            return False
        out = self.stopped_by(err)
        if out is not err:
            raise out from None
        return False
