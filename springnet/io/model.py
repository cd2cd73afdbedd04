"""Model and scene files -> ModelSpec (raw values, with file and line of everything)."""
from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import SpringnetError, did_you_mean
from .loader import LineDict, LineList, check_keys, load_yaml_file, load_yaml_text

TOP_KEYS = ("name", "description", "reference", "probe", "parameters", "elements",
            "tip_force", "experiment", "model", "notes")
STATIC_LAWS = {
    "dmt_garcia": ("E_sample", "E_tip", "nu_sample", "nu_tip", "R", "eta"),
    "dmt_gotsmann": ("E_sample", "E_tip", "nu_sample", "nu_tip", "R", "gamma0", "z0"),
}


@dataclass
class ElementSpec:
    index: int                 # 1-based
    type: str
    a: str
    b: str
    raw: dict                  # the YAML mapping
    line: int | None
    name: str | None = None

    @property
    def context(self) -> str:
        return f"element {self.index} ({self.type} {self.a}-{self.b})"


@dataclass
class ModelSpec:
    name: str
    file: str
    description: str = ""
    reference: str = ""
    probe: str = "surface"
    parameters: dict = field(default_factory=dict)     # name -> raw value
    parameter_lines: dict = field(default_factory=dict)
    elements: list = field(default_factory=list)
    tip_force: str | None = None
    experiment: dict | None = None
    experiment_file: str | None = None
    source_dir: Path | None = None

    def copy(self) -> "ModelSpec":
        return copy.deepcopy(self)

    @property
    def is_static(self) -> bool:
        return self.tip_force is not None


def presets_dir() -> Path:
    """The folder of the shipped presets (package data after install, or the repo's models/)."""
    try:
        from importlib import resources
        d = Path(str(resources.files("springnet.models")))
        if d.is_dir() and any(d.glob("*.yaml")):
            return d
    except (ModuleNotFoundError, TypeError):
        pass
    return Path(__file__).resolve().parents[2] / "models"


def preset_names() -> list[str]:
    return sorted(p.stem for p in presets_dir().glob("*.yaml"))


def resolve_path(name_or_path, base_dir: Path | None = None) -> Path:
    """A preset name (file stem in models/) or a path."""
    text = str(name_or_path)
    p = Path(text)
    candidates = [p]
    if base_dir is not None and not p.is_absolute():
        candidates.insert(0, base_dir / p)
    for c in candidates:
        if c.is_file():
            return c
    looks_like_path = ("/" in text) or text.endswith((".yaml", ".yml"))
    preset = presets_dir() / f"{p.stem if looks_like_path else text}.yaml"
    if not looks_like_path and preset.is_file():
        return preset
    if looks_like_path:
        raise SpringnetError("no such file", file=text)
    raise SpringnetError(f"unknown model '{text}'" + did_you_mean(text, preset_names())
                         + " (not a file, and not a preset: see 'springnet presets')")


def load_spec(name_or_path, *, base_dir: Path | None = None, _depth: int = 0) -> ModelSpec:
    path = resolve_path(name_or_path, base_dir)
    data = load_yaml_file(path)
    given = Path(str(name_or_path))
    label = str(name_or_path) if (_depth == 0 and given.is_file()) else str(path)
    return spec_from_data(data, label, path.parent, _depth)


def spec_from_text(text: str, filename: str = "<string>") -> ModelSpec:
    data = load_yaml_text(text, filename)
    if not isinstance(data, dict):
        raise SpringnetError("the top level must be a mapping", file=filename, line=1)
    return spec_from_data(data, filename, Path.cwd())


def spec_from_data(data, file: str, source_dir: Path | None = None, _depth: int = 0) -> ModelSpec:
    if not isinstance(data, LineDict):
        data = _to_linedict(data)
    check_keys(data, TOP_KEYS, file=file)
    if "model" in data:
        return _scene(data, file, source_dir, _depth)
    name = str(data.get("name", Path(file).stem))
    spec = ModelSpec(name=name, file=file, source_dir=source_dir,
                     description=str(data.get("description", "") or ""),
                     reference=str(data.get("reference", "") or ""))
    probe = data.get("probe", "surface")
    if not isinstance(probe, str) or not probe:
        raise SpringnetError("probe must be a node name", file=file, line=data.line_of("probe"))
    spec.probe = probe
    _read_parameters(spec, data, file)
    if "tip_force" in data:
        law = data["tip_force"]
        if law not in STATIC_LAWS:
            raise SpringnetError(f"unknown tip_force '{law}'" + did_you_mean(law, STATIC_LAWS)
                                 + f" (known: {', '.join(STATIC_LAWS)})", file=file, line=data.line_of("tip_force"))
        if "elements" in data:
            raise SpringnetError("a model has either elements: (a network) or tip_force: (a static sample law), not both",
                                 file=file, line=data.line_of("tip_force"))
        spec.tip_force = law
        for pname in STATIC_LAWS[law]:
            if pname not in spec.parameters:
                raise SpringnetError(f"tip_force {law}: missing parameter '{pname}' in parameters:",
                                     file=file, line=data.line_of("parameters"))
    else:
        _read_elements(spec, data, file)
    if "experiment" in data:
        spec.experiment = data["experiment"]
        spec.experiment_file = file
    return spec


def _scene(data, file, source_dir, depth):
    if depth > 4:
        raise SpringnetError("scene files nest too deeply (model: refers to another scene)", file=file)
    for key in ("elements", "tip_force", "probe"):
        if key in data:
            raise SpringnetError(f"a scene file (with model:) cannot also define {key}:", file=file, line=data.line_of(key))
    ref = data["model"]
    if not isinstance(ref, str):
        raise SpringnetError("model: must be a preset name or a path", file=file, line=data.line_of("model"))
    try:
        base = load_spec(ref, base_dir=source_dir, _depth=depth + 1)
    except SpringnetError as err:
        if err.file in (ref, None) or err.file.endswith(ref):
            err.file, err.line = file, data.line_of("model")
            err.args = (err.format(),)
        raise
    if "name" in data:
        base.name = str(data["name"])
    if "description" in data:
        base.description = str(data["description"])
    if "reference" in data:
        base.reference = str(data["reference"])
    params = data.get("parameters") or {}
    if not isinstance(params, dict):
        raise SpringnetError("parameters: must be a mapping of names to values", file=file, line=data.line_of("parameters"))
    for key, value in params.items():
        if key not in base.parameters:
            line = params.line_of(key) if isinstance(params, LineDict) else None
            raise SpringnetError(f"parameter '{key}' is not a parameter of model '{ref}'"
                                 + did_you_mean(key, base.parameters)
                                 + f" (its parameters: {', '.join(base.parameters) or 'none'})", file=file, line=line)
        base.parameters[key] = value
        base.parameter_lines[key] = (file, params.line_of(key) if isinstance(params, LineDict) else None)
    if "experiment" in data:
        base.experiment = data["experiment"]
        base.experiment_file = file
    base.file = file
    return base


def _read_parameters(spec, data, file):
    params = data.get("parameters") or {}
    if not isinstance(params, dict):
        raise SpringnetError("parameters: must be a mapping of names to values", file=file, line=data.line_of("parameters"))
    for key, value in params.items():
        line = params.line_of(key) if isinstance(params, LineDict) else None
        if not isinstance(key, str) or not key.isidentifier() or key in ("e", "v"):
            raise SpringnetError(f"parameter name '{key}' must be an identifier other than e and v", file=file, line=line)
        if isinstance(value, (dict, list)) or isinstance(value, bool) or value is None:
            raise SpringnetError(f"parameter '{key}' must be a number or a quantity string", file=file, line=line)
        spec.parameters[key] = value
        spec.parameter_lines[key] = (file, line)


def _read_elements(spec, data, file):
    from ..network.elements import REGISTRY
    elements = data.get("elements")
    if elements is None:
        raise SpringnetError("missing key 'elements' (a list of springs, dashpots, ...) or 'tip_force'",
                             file=file, line=1)
    if not isinstance(elements, list) or not elements:
        raise SpringnetError("elements: must be a non-empty list", file=file, line=data.line_of("elements"))
    for i, item in enumerate(elements):
        line = elements.line_of(i) if isinstance(elements, LineList) else None
        ctx = f"element {i + 1}"
        if not isinstance(item, dict):
            raise SpringnetError("must be a mapping such as {type: spring, between: [surface, ground], k: 7.5 N/m}",
                                 file=file, line=line, context=ctx)
        etype = item.get("type")
        if etype is None:
            raise SpringnetError("missing key 'type'", file=file, line=line, context=ctx)
        if etype not in REGISTRY:
            raise SpringnetError(f"unknown element type '{etype}'" + did_you_mean(etype, REGISTRY)
                                 + f" (known: {', '.join(sorted(REGISTRY))})", file=file, line=line, context=ctx)
        between = item.get("between")
        if (not isinstance(between, list) or len(between) != 2
                or not all(isinstance(n, (str, int)) and not isinstance(n, bool) for n in between)):
            raise SpringnetError("between: must list two node names, e.g. [surface, ground]",
                                 file=file, line=line, context=f"{ctx} ({etype})")
        a, b = str(between[0]), str(between[1])
        es = ElementSpec(index=i + 1, type=etype, a=a, b=b, raw=item, line=line, name=item.get("name"))
        if a == b:
            raise SpringnetError(f"joins the same node '{a}' to itself", file=file, line=line, context=es.context)
        spec.elements.append(es)


def _to_linedict(obj):
    if isinstance(obj, dict):
        out = LineDict({k: _to_linedict(v) for k, v in obj.items()})
        return out
    if isinstance(obj, (list, tuple)):
        return LineList(_to_linedict(v) for v in obj)
    return obj
