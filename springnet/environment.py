"""springnet's environment variables: each one's kind, default and meaning in one table, read and
checked by one parser (docs/format.md, Environment).

A variable that is unset or empty has its default; any other value must be one the table accepts, or
it is refused in one line naming the variable, the value and what is valid (``springnet`` checks them
all before it starts; the Python API when a value is first needed).
"""
from __future__ import annotations

import os
from dataclasses import dataclass

from .errors import SpringnetError

PREFIX = "SPRINGNET_"
TRUE = ("1", "true", "yes", "on")
FALSE = ("0", "false", "no", "off")


@dataclass(frozen=True)
class Variable:
    kind: str            # flag | seconds | path
    default: object
    doc: str


VARIABLES = {
    "SPRINGNET_CACHE": Variable("path", None, "the kernel cache folder (default ~/.cache/springnet); its derived/ "
                                              "holds the derived tip scenes"),
    "SPRINGNET_DERIVED_CACHE": Variable("flag", True, "0: no disk cache of derived scenes"),
    "SPRINGNET_PROGRESS": Variable("flag", None, "1: progress output on stderr even when it is no terminal; 0: "
                                                 "none (default: only on a terminal)"),
    "SPRINGNET_MAX_WALL_TIME": Variable("seconds", None, "the default of solver.max_wall_time: the wall time of a "
                                                         "run (a sweep or an approach: the whole run)"),
    "SPRINGNET_CC": Variable("path", None, "the C compiler of a nonlinear network's equations (default: $CC, else cc, gcc or "
                             "clang on the PATH); 0: none, numba compiles them instead"),
    "SPRINGNET_BUILD_KERNELS": Variable("flag", True, "0: pip install does not compile the tapping kernels into the "
                                                      "package (setup.py; they are then compiled on first use)"),
    "SPRINGNET_DEBUG": Variable("flag", False, "1: a traceback instead of the one-line internal error"),
}


def get(name: str):
    """The value of variable ``name`` (a key of VARIABLES): its default when unset or empty; a
    SpringnetError naming the variable when its value is not one the table accepts."""
    from .io.loader import shorten
    var = VARIABLES[name]
    raw = os.environ.get(name)
    if raw is None or not raw.strip():
        return var.default
    text, label = raw.strip(), f"{name}='{shorten(raw)}'"
    if var.kind == "flag":
        if text.lower() in TRUE:
            return True
        if text.lower() in FALSE:
            return False
        raise SpringnetError(f"{label} is not a switch: give 1 or 0 (also true/false, yes/no, on/off)")
    if var.kind == "seconds":
        return seconds(text, label)
    return text          # a path: whether it can be used is for its user to say


SECONDS = "give a positive, finite time: seconds (600) or with a unit (90 s, 10 min, 2 h)"


def seconds(raw, label: str) -> float:
    """A positive, finite time (an environment variable's, an option's): seconds (``600``, ``1.5e3``) or a
    time with its unit (``90 s``, ``5s``, ``10 min``, ``2 h``); else a SpringnetError starting with ``label``
    (e.g. ``SPRINGNET_MAX_WALL_TIME='abc'``)."""
    from .io.units import quantity
    text = str(raw).strip()
    why = None
    if "_" in text or not text:           # float() would read 1_0 as 10
        why = "is not a time"
    else:
        try:
            value = quantity(text, "s", what=label)
        except SpringnetError as err:
            problem = err.problem
            why = ("is not finite" if "not finite" in problem else "is beyond double precision" if "too large" in problem
                   else "is not a number (NaN)" if "NaN" in problem else "is not a time")
        else:
            if not value > 0:
                why = "is not positive"
    if why is not None:
        raise SpringnetError(f"{label} {why}: {SECONDS}")
    return value


def check_all() -> list[str]:
    """Read every variable (a SpringnetError for the first invalid one); returns warnings for SPRINGNET_*
    variables that are none of springnet's but close to one (a typo, e.g. SPRINGNET_MAX_WALLTIME)."""
    for name in VARIABLES:
        get(name)
    import difflib
    notes = []
    ours = {name[len(PREFIX):]: name for name in VARIABLES}
    for name in sorted(os.environ):
        if name.startswith(PREFIX) and name not in VARIABLES:
            close = difflib.get_close_matches(name[len(PREFIX):], list(ours), n=1, cutoff=0.8)
            if close:
                notes.append(f"{name} is not a springnet variable (did you mean {ours[close[0]]}?); it has no effect")
    return notes
