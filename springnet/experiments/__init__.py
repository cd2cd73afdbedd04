"""Experiment types (one module each), registered by name: ``base.REGISTRY`` imports a type's module
when it first hands that type out (base._Registry.MODULES names them)."""
from .base import REGISTRY

__all__ = ["REGISTRY"]
