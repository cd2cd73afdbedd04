"""The shipped presets, listed from their files alone: ``springnet presets`` reads each preset's YAML
(name, description, reference, the type of its default experiment) and imports nothing heavier than
the YAML loader (no element laws, no units: the test suite runs every preset as shipped)."""
from __future__ import annotations

from ..errors import SpringnetError
from .loader import load_yaml_file
from .model import _text, preset_names, presets_dir


def presets() -> list[dict]:
    """The shipped presets: name, description, reference, default experiment type."""
    out = []
    for name in preset_names():
        path = presets_dir() / f"{name}.yaml"
        try:
            data = load_yaml_file(path)
            experiment = data.get("experiment")
            exp = experiment.get("type") if isinstance(experiment, dict) else None
            out.append({"name": name, "description": _text(data, "description", str(path)),
                        "reference": _text(data, "reference", str(path)), "experiment": exp, "path": str(path)})
        except SpringnetError as err:
            out.append({"name": name, "description": f"(invalid: {err})", "reference": "", "experiment": None,
                        "path": str(path)})
    return out
