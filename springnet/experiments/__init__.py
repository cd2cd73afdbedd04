"""Experiment types (one module each), registered by name."""
from . import relaxation, creep, dynamic, tapping, prescribed, sweep, ramp, approach  # noqa: F401
from .base import REGISTRY  # noqa: F401
