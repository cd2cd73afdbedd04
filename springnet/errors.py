"""The one exception type that reaches users: a clear, one-line message."""
from __future__ import annotations

import difflib


class SpringnetError(Exception):
    """Bad input or an impossible model.

    ``str(err)`` is one line naming the file, the line, the element and the problem:
    ``models/x.yaml:7: element 2 (spring surface-n1): missing parameter 'k'``.
    """

    def __init__(self, problem: str, *, file: str | None = None, line: int | None = None,
                 context: str | None = None, key: str | None = None):
        self.problem = problem
        self.file = file
        self.line = line
        self.context = context
        self.key = key            # the block key the problem is about (``from``, ``cantilever.Q``), where the
        super().__init__(self.format())   # code that raises it does not know the file: io.loader.locate

    def format(self) -> str:
        """The one-line message: ``file:line: context: problem`` (the parts that are known)."""
        parts = []
        loc = location(self.file, self.line)
        if loc:
            parts.append(loc)
        if self.context:
            parts.append(self.context)
        parts.append(self.problem)
        return ": ".join(p.replace("\n", " ") for p in parts)

    def located(self, file=None, line=None, context=None) -> "SpringnetError":
        """Fill in location details that were unknown where the error was raised."""
        if self.file is None and file is not None:
            self.file = file
        if self.line is None and line is not None:
            self.line = line
        if self.context is None and context is not None:
            self.context = context
        self.args = (self.format(),)
        return self


def location(file=None, line=None) -> str:
    """``file:line`` as messages write it (``file``, ``line N``, or nothing, for what is known)."""
    if file:
        return f"{file}:{line}" if line else str(file)
    return f"line {line}" if line else ""


class SimulationError(SpringnetError):
    """A simulation could not be completed (integrator failure, chattering, ...)."""


def did_you_mean(word: str, choices) -> str:
    """`` (did you mean 'x'?)`` or an empty string."""
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def unknown_key(key, allowed, what: str = "key") -> str:
    return f"unknown {what} '{key}'" + did_you_mean(key, allowed)
