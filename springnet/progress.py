"""What a waiting user sees on stderr: a first-run compile notice, a tapping run's periods and residual,
a sweep's bar. Shown when stderr is a terminal (never in a pipe or a log file), or when asked
(``SPRINGNET_PROGRESS=1``); ``springnet --quiet`` (or ``SPRINGNET_PROGRESS=0``) silences all of it
(springnet.environment reads the variable).
"""
from __future__ import annotations

import contextlib
import os
import sys
import time

_FORCED = None          # True/False set by the command line (--quiet); None: decide from the environment


def set_enabled(flag):
    """Force progress output on or off (None: back to the default: a terminal, or SPRINGNET_PROGRESS)."""
    global _FORCED
    _FORCED = flag


@contextlib.contextmanager
def quiet(flag: bool):
    """A command's ``--quiet``: progress output off for the block when ``flag``; the default again after it."""
    if flag:
        set_enabled(False)
    try:
        yield
    finally:
        set_enabled(None)


def enabled(asked: bool | None = None) -> bool:
    """Whether progress is shown: ``asked`` (an API call's ``progress=``) when not None, else as forced
    (``--quiet``), else SPRINGNET_PROGRESS, else whether stderr is a terminal."""
    if asked is not None:
        return bool(asked)
    if _FORCED is not None:
        return _FORCED
    from .environment import get
    env = get("SPRINGNET_PROGRESS")         # 1/0 (true/false, yes/no, on/off); another value is refused
    if env is not None:
        return env
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


def say(message: str) -> None:
    """One line on stderr (a notice: 'compiling ...')."""
    if enabled():
        _clear()
        print(message, file=sys.stderr, flush=True)


class Status:
    """A single status line rewritten in place (at most every 0.2 s), cleared when done."""

    def __init__(self, label: str, on: bool | None = None):
        self.label = label
        self.on = enabled(on)
        self._last = 0.0

    def update(self, text: str, force: bool = False) -> None:
        if not self.on:
            return
        now = time.monotonic()
        if not force and now - self._last < 0.2:
            return
        self._last = now
        line = f"{self.label}: {text}"
        global _SHOWN
        _SHOWN = True
        print("\r" + line[:160].ljust(_width()), end="", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.on:
            _clear()


_SHOWN = False


def _width():
    try:
        return min(os.get_terminal_size(sys.stderr.fileno()).columns - 1, 160)
    except (OSError, ValueError, AttributeError):
        return 80


def _clear():
    global _SHOWN
    if _SHOWN:
        print("\r" + " " * _width() + "\r", end="", file=sys.stderr, flush=True)
        _SHOWN = False
