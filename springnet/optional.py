"""Optional dependencies: one way to say that one is missing (a one-line SpringnetError with the command
that installs it), never a ModuleNotFoundError."""
from __future__ import annotations

import importlib

# an optional module: what it is called, and springnet's extra that installs it (pyproject.toml)
EXTRAS = {"distributed": ("dask.distributed", "distributed"),
          "pandas": ("pandas", "dataframe")}


def require(module: str, needed_for: str):
    """``import module`` (a key of EXTRAS), or a SpringnetError: ``needed_for`` needs it, and the pip
    command that installs it."""
    from .errors import SpringnetError
    name, extra = EXTRAS[module]
    try:
        return importlib.import_module(module)
    except ImportError as err:
        missing = getattr(err, "name", None) or module
        raise SpringnetError(f"{needed_for} needs {name}, which is not installed (no module '{missing}'): "
                             f'pip install "springnet[{extra}]"') from None
