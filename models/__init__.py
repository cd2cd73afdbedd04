"""Shipped preset models (installed as the package springnet.models)."""
