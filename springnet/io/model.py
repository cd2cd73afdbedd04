"""Model and scene files -> ModelSpec (raw values, with file and line of everything)."""
from __future__ import annotations

import copy
import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import SpringnetError, did_you_mean, location, unknown_key
from ..network.static import LAWS, PARAMETERS, range_problem
from .loader import (LineDict, LineList, check_keys, expect_text, kind_of, load_yaml_file, load_yaml_text, mark_origin,
                     shorten, where, written_bool, yaml_bool_note)
from .loader import plain as _plain

TOP_KEYS = {     # the keys of a model or scene file, with what the docs and the JSON schema say of each
    "name": "the model's name (default: the file name without .yaml)",
    "description": "one line on what the model is",
    "reference": "where the model comes from (paper, figure)",
    "probe": "the node the tip touches (default surface); ground is fixed",
    "parameters": "named values (numbers are SI, strings carry units) that elements and laws refer to",
    "elements": "the network: springs, dashpots, contact elements and custom laws between nodes",
    "tip_force": "a static sample law instead of a network",
    "experiment": "what to run (a block with a type)",
    "model": "scene file: the preset name or .yaml file of the model, whose parameters this file may override",
    "notes": "free text, ignored",
}
STATIC_LAWS = {name: law.params for name, law in LAWS.items()}     # law -> its parameters (network/static.py)
MAX_ELEMENTS = 200         # deriving the equations (sympy) grows faster than the square of the nodes: a chain
                           # of 200 elements derives in ~20 s, one of 2000 did not in 5 minutes
MODEL_SUFFIXES = (".yaml", ".yml")


@dataclass
class ElementSpec:
    index: int                 # 1-based
    type: str
    a: str
    b: str
    raw: dict                  # the YAML mapping
    line: int | None
    name: str | None = None
    file: str | None = None    # the file that defines the element (a scene's model file)

    @property
    def context(self) -> str:
        return f"element {self.index} ({self.type} {shorten(self.a, 30)}-{shorten(self.b, 30)})"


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
    """The folder of the shipped presets: the checkout's own models/ when springnet runs from a source
    checkout (beside pyproject.toml: an editable install elsewhere maps springnet.models to its own tree),
    else the package data of the install."""
    checkout = Path(__file__).resolve().parents[2]
    if (checkout / "pyproject.toml").is_file() and (checkout / "models" / "__init__.py").is_file():
        return checkout / "models"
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


def _probe(path: Path, test: str, text: str) -> bool:
    """``path.is_file()`` (``is_dir``, ``exists``) where a path the file system refuses (a name too long,
    a NUL byte) is a one-line SpringnetError, not an OSError or ValueError."""
    try:
        return getattr(path, test)()
    except OSError as err:
        cause = os.strerror(err.errno) if err.errno else str(err)
        raise SpringnetError(f"cannot use this path ({cause[:1].lower() + cause[1:]})", file=shorten(text)) from None
    except ValueError:                    # embedded NUL byte
        raise SpringnetError("cannot use this path (it holds a NUL character)", file=shorten(repr(text))) from None


def resolve_path(name_or_path, base_dir: Path | None = None) -> Path:
    """A preset name (file stem in models/) or a path. A plain name that is a preset is the preset even
    when a folder of that name exists (``springnet simulate sls`` writes ./sls/ and must work again)."""
    text = str(name_or_path)
    p = Path(text)
    looks_like_path = ("/" in text) or text.endswith(MODEL_SUFFIXES)
    preset = presets_dir() / f"{p.stem if looks_like_path else text}.yaml"
    candidates = [p]
    if base_dir is not None and not p.is_absolute():
        candidates.insert(0, base_dir / p)
    for c in candidates:
        if _probe(c, "is_file", text):
            return c
    if not looks_like_path and _probe(preset, "is_file", text):
        return preset
    for c in candidates:
        if _probe(c, "is_dir", text):
            raise SpringnetError("is a directory, not a model file", file=text)
        if _probe(c, "exists", text):
            raise SpringnetError("is not a regular file, not a model file", file=text)
    if looks_like_path:
        raise SpringnetError("no such file", file=text)
    raise SpringnetError(f"unknown model '{shorten(text)}'" + did_you_mean(text, preset_names())
                         + " (not a file, and not a preset: see 'springnet presets')")


def load_spec(name_or_path, *, base_dir: Path | None = None, _chain: tuple = ()) -> ModelSpec:
    """The ModelSpec of a preset name or a model or scene file. ``_chain``: the scene files whose ``model:``
    led here, as (name in messages, resolved path), outermost first."""
    path = resolve_path(name_or_path, base_dir)
    data = load_yaml_file(path)
    given = Path(str(name_or_path))
    label = str(name_or_path) if (not _chain and _probe(given, "is_file", str(name_or_path))) else str(path)
    return spec_from_data(data, label, path.parent, _chain=_chain + ((label, path.resolve()),))


def _tail(name, limit: int = 40) -> str:
    """A file name for a list of files in a message: its end, where it is long (``...scenes/a.yaml``)."""
    name = shorten(name, 10 * limit)
    return name if len(name) <= limit else "..." + name[-(limit - 3):]


MAX_SCENE_DEPTH = 4        # a scene's model: may name a scene, whose model: may name one, ... this many times


def _load_reference(ref: str, source_dir, chain, file, line) -> ModelSpec:
    """The model a scene's ``model:`` names: a preset, or a .yaml/.yml file that looks like a model.
    Nothing of a file that is not a model file is quoted (``model: /etc/passwd``). ``chain``: the scene files
    that led here, this one last; a file among them again is a cycle."""
    def refuse(why):
        return SpringnetError(f"model: '{shorten(ref)}' is not a springnet model file ({why})", file=file, line=line)

    def resolve():
        try:
            return resolve_path(ref, source_dir)
        except SpringnetError as err:      # unknown model, no such file, ...: said at the scene's model: line
            problem = err.problem if err.file is None else f"model: '{shorten(ref)}': {err.problem}"
            raise SpringnetError(problem, file=file, line=line) from None

    if len(chain) > MAX_SCENE_DEPTH:
        raise SpringnetError(f"scene files nest more than {MAX_SCENE_DEPTH} deep "
                             f"({' -> '.join(_tail(name) for name, _ in chain)} -> {_tail(ref)}); "
                             "let a scene name the model file itself", file=file, line=line)
    if not ref.lower().endswith(MODEL_SUFFIXES):
        if ref in preset_names():
            return load_spec(presets_dir() / f"{ref}.yaml", _chain=chain)
        resolve()
        raise refuse(".yaml or .yml")
    path = resolve()
    resolved = path.resolve()
    seen = [resolved_path for _, resolved_path in chain]
    if resolved in seen:
        names = [_tail(name) for name, _ in chain[seen.index(resolved):]] + [_tail(chain[seen.index(resolved)][0])]
        raise SpringnetError(f"model: '{shorten(ref)}' refers back to a scene that leads here: the scene files form a "
                             f"cycle ({' -> '.join(names)}); a scene's model: must end at a model file",
                             file=file, line=line)
    data = load_yaml_file(path)
    if not any(key in TOP_KEYS for key in data):
        raise refuse("none of its keys is a model key such as elements:")
    return spec_from_data(data, str(path), path.parent, _chain=chain + ((str(path), resolved),))


def spec_from_text(text: str, filename: str = "<string>") -> ModelSpec:
    data = load_yaml_text(text, filename)
    if not isinstance(data, dict):
        raise SpringnetError("the top level must be a mapping", file=filename, line=1)
    return spec_from_data(data, filename, Path.cwd())


def spec_from_data(data, file: str, source_dir: Path | None = None, _chain: tuple = ()) -> ModelSpec:
    if not isinstance(data, LineDict):
        data = _to_linedict(data)
    check_keys(data, TOP_KEYS, file=file)
    if "model" in data:
        return _scene(data, file, source_dir, _chain or ((file, None),))
    spec = ModelSpec(name=_text(data, "name", file, Path(file).stem), file=file, source_dir=source_dir,
                     description=_text(data, "description", file), reference=_text(data, "reference", file))
    probe = data.get("probe", "surface")
    if not isinstance(probe, str) or not probe:
        raise SpringnetError(f"probe must be a node name, not {kind_of(probe)}"
                             + yaml_bool_note(probe, written_bool(data, "probe")), file=file, line=data.line_of("probe"))
    if probe == "ground":
        raise SpringnetError("probe: 'ground' is the fixed node and cannot be probed; name the node the tip touches "
                             "(e.g. probe: surface)", file=file, line=data.line_of("probe"))
    spec.probe = probe
    _read_parameters(spec, data, file)
    if "tip_force" in data:
        law = expect_text(data["tip_force"], "tip_force", file=file, line=data.line_of("tip_force"))
        if law not in STATIC_LAWS:
            raise SpringnetError(f"unknown tip_force '{shorten(law)}'" + did_you_mean(law, STATIC_LAWS)
                                 + f" (known: {', '.join(STATIC_LAWS)})", file=file, line=data.line_of("tip_force"))
        if "elements" in data:
            raise SpringnetError("a model has either elements: (a network) or tip_force: (a static sample law), not both",
                                 file=file, line=data.line_of("tip_force"))
        spec.tip_force = law
        for pname in STATIC_LAWS[law]:
            if pname not in spec.parameters:
                raise SpringnetError(f"tip_force {law}: missing parameter '{pname}' in parameters:",
                                     file=file, line=data.line_of("parameters"))
        check_static_law(spec)
    else:
        _read_elements(spec, data, file)
    if "experiment" in data:
        spec.experiment = data["experiment"]
        spec.experiment_file = file
    return spec


def _text(data, key, file, default=""):
    """A top-level text entry (name:, description:, reference:); empty gives ``default``."""
    value = data.get(key)
    if value is None or value == "":
        return default
    return expect_text(value, f"{key}:", file=file, line=data.line_of(key))


def _scene(data, file, source_dir, chain):
    for key in ("elements", "tip_force", "probe"):
        if key in data:
            raise SpringnetError(f"a scene file (with model:) cannot also define {key}:", file=file, line=data.line_of(key))
    ref = data["model"]
    if not isinstance(ref, str) or not ref:
        raise SpringnetError(f"model: must be a preset name or a path, not {kind_of(ref)}", file=file,
                             line=data.line_of("model"))
    base = _load_reference(ref, source_dir, chain, file, data.line_of("model"))
    for key in ("name", "description", "reference"):
        if key in data:
            setattr(base, key, _text(data, key, file))
    params = data.get("parameters") or {}
    if not isinstance(params, dict):
        raise SpringnetError("parameters: must be a mapping of names to values", file=file, line=data.line_of("parameters"))
    for key, value in params.items():
        line = params.line_of(key) if isinstance(params, LineDict) else None
        if key not in base.parameters:
            raise SpringnetError(f"parameter '{shorten(key)}' is not a parameter of model '{shorten(ref)}'"
                                 + did_you_mean(key, base.parameters)
                                 + f" (its parameters: {', '.join(base.parameters) or 'none'})", file=file, line=line)
        _check_parameter_value(key, value, file, line)
        base.parameters[key] = value
        base.parameter_lines[key] = (file, line)
    if "experiment" in data:
        base.experiment = data["experiment"]
        base.experiment_file = file
    base.file = file
    check_static_law(base)
    return base


def check_static_law(spec: ModelSpec) -> None:
    """A static sample law's parameters: each of its unit and in its range (moduli, radius and decay length
    positive, damping not negative, Poisson ratios in (-1, 0.5]). Nothing for a network (graph.py checks
    its elements). Called on loading and after --set overrides."""
    from .units import quantity
    if spec.tip_force is None:
        return
    for pname in STATIC_LAWS.get(spec.tip_force, ()):
        if pname not in spec.parameters:
            continue
        pfile, pline = spec.parameter_lines.get(pname, (spec.file, None))
        where = {"file": pfile, "line": pline, "context": f"tip_force {spec.tip_force}"}
        unit = PARAMETERS[pname].unit
        try:
            v = quantity(spec.parameters[pname], unit, what=f"parameter '{pname}'")
        except SpringnetError as err:
            raise err.located(**where) from None
        problem = range_problem(f"parameter '{pname}'", v, unit, PARAMETERS[pname].range)
        if problem:
            raise SpringnetError(problem, **where)


def _read_parameters(spec, data, file):
    params = data.get("parameters") or {}
    if not isinstance(params, dict):
        raise SpringnetError("parameters: must be a mapping of names to values", file=file, line=data.line_of("parameters"))
    for key, value in params.items():
        line = params.line_of(key) if isinstance(params, LineDict) else None
        if not isinstance(key, str) or not key.isidentifier() or key in ("e", "v"):
            raise SpringnetError(f"parameter name '{shorten(key)}' must be an identifier other than e and v",
                                 file=file, line=line)
        _check_parameter_value(key, value, file, line)
        spec.parameters[key] = value
        spec.parameter_lines[key] = (file, line)


def _check_parameter_value(key, value, file, line):
    if isinstance(value, (dict, list)) or isinstance(value, bool) or value is None:
        raise SpringnetError(f"parameter '{shorten(key)}' must be a number or a quantity string, not {kind_of(value)}",
                             file=file, line=line)


def _read_elements(spec, data, file):
    from ..network.elements import REGISTRY, modulus_keys
    elements = data.get("elements")
    if elements is None:
        raise SpringnetError("missing key 'elements' (a list of springs, dashpots, ...) or 'tip_force'",
                             file=file, line=1)
    if not isinstance(elements, list) or not elements:
        raise SpringnetError("elements: must be a non-empty list", file=file, line=data.line_of("elements"))
    if len(elements) > MAX_ELEMENTS:
        raise SpringnetError(f"elements: lists {len(elements)} elements; springnet takes at most {MAX_ELEMENTS}",
                             file=file, line=data.line_of("elements"))
    for i, item in enumerate(elements):
        line = elements.line_of(i) if isinstance(elements, LineList) else None
        ctx = f"element {i + 1}"
        if not isinstance(item, dict):
            raise SpringnetError("must be a mapping such as {type: spring, between: [surface, ground], k: 7.5 N/m}",
                                 file=file, line=line, context=ctx)
        etype = item.get("type")
        if etype is None:
            raise SpringnetError("missing key 'type'", file=file, line=line, context=ctx)
        etype = expect_text(etype, "type", file=file, line=line, context=ctx)
        if etype not in REGISTRY:
            raise SpringnetError(f"unknown element type '{shorten(etype)}'" + did_you_mean(etype, REGISTRY)
                                 + f" (known: {', '.join(sorted(REGISTRY))})", file=file, line=line, context=ctx)
        cls = REGISTRY[etype]
        allowed = ("type", "between", "name") + tuple(cls.params) + modulus_keys(etype) + cls.extra_keys + tuple(cls.optional)
        unknown = [key for key in item if key not in allowed]

        def refuse_unknown(context):
            raise SpringnetError(unknown_key(shorten(unknown[0]), allowed) + f" ({etype} takes: {', '.join(allowed[3:])})",
                                 file=file, line=line, context=context)
        between = item.get("between")
        if unknown and not (isinstance(between, list) and len(between) == 2
                            and all(isinstance(n, (str, int)) and not isinstance(n, bool) for n in between)):
            refuse_unknown(f"{ctx} ({etype})")      # (a misspelt between: is the unknown key)
        if isinstance(between, list) and len(between) == 2 and any(isinstance(n, bool) for n in between):
            k = next(j for j, n in enumerate(between) if isinstance(n, bool))
            written = written_bool(between, k)
            quoted = [repr(shorten(written or "yes", 20)) if j == k else shorten(n, 30) for j, n in enumerate(between)]
            raise SpringnetError(f"between: {kind_of(between[k])} is not a node name"
                                 + yaml_bool_note(between[k], written, f"between: [{', '.join(quoted)}]"),
                                 file=file, line=line, context=f"{ctx} ({etype})")
        if (not isinstance(between, list) or len(between) != 2
                or not all(isinstance(n, (str, int)) for n in between)):
            raise SpringnetError("between: must list two node names, e.g. [surface, ground]",
                                 file=file, line=line, context=f"{ctx} ({etype})")
        a, b = (expect_text(n, "between:", file=file, line=line, context=f"{ctx} ({etype})") for n in between)
        name = item.get("name")
        if name is not None:
            name = expect_text(name, "name", file=file, line=line, context=f"{ctx} ({etype} {a}-{b})",
                               written=written_bool(item, "name"))
        es = ElementSpec(index=i + 1, type=etype, a=a, b=b, raw=item, line=line, name=name, file=file)
        if unknown:
            refuse_unknown(es.context)
        if a == b:
            raise SpringnetError(f"joins the same node '{shorten(a)}' to itself", file=file, line=line, context=es.context)
        spec.elements.append(es)


def _to_linedict(obj):
    if isinstance(obj, dict):
        out = LineDict({k: _to_linedict(v) for k, v in obj.items()})
        return out
    if isinstance(obj, (list, tuple)):
        return LineList(_to_linedict(v) for v in obj)
    return obj


# -- what a run changes and depends on (the API, the command line, sweeps, fits and figures) ---------------
def spec_digest(spec: ModelSpec, **extra) -> str:
    """A digest of what a run's results depend on: the model (name, probe, parameters, elements, static
    law), the springnet version and ``extra`` (e.g. the experiment block and the --set overrides)."""
    from .. import __version__
    data = {"springnet": __version__, "model": spec.name, "probe": spec.probe, "parameters": spec.parameters,
            "elements": [(e.type, e.a, e.b, e.raw) for e in spec.elements], "tip_force": spec.tip_force, **extra}
    return hashlib.sha256(json.dumps(_plain(data), sort_keys=True, default=str).encode()).hexdigest()


def apply_overrides(spec: ModelSpec, overrides, source: str = "--set") -> ModelSpec:
    """``--set`` style overrides: a parameter name, or ``experiment.key[.sub]``. Each value keeps where it came
    from (``--set NAME=VALUE``, ``source`` naming the option), so that a message about it names that, not the
    model file."""
    if not overrides:
        return spec
    items = overrides.items() if isinstance(overrides, dict) else overrides
    for name, value in items:
        name = str(name).strip()
        label = override_label(source, name, value)
        if name.startswith("experiment."):
            path = name.split(".")[1:]
            if spec.experiment is None:
                raise SpringnetError(f"the model {shorten(spec.file, 60)} has no experiment: block", file=label)
            if not isinstance(spec.experiment, dict):
                raise SpringnetError(f"the experiment: of {shorten(spec.experiment_file, 60)} is not a mapping",
                                     file=label)
            spec.experiment = copy.deepcopy(spec.experiment)
            node = spec.experiment
            for key in path[:-1]:
                if key not in node or node[key] is None:
                    node[key] = mark_origin(LineDict(), label)
                    if isinstance(node, LineDict):
                        node.origins[key] = (label, None)
                if not isinstance(node[key], dict):
                    at = location(**where(node, key, spec.experiment_file))
                    raise SpringnetError(f"'{shorten(key)}' is not a mapping (at {at})", file=label)
                node = node[key]
            node[path[-1]] = mark_origin(value, label)
            if isinstance(node, LineDict):
                node.origins[path[-1]] = (label, None)
        elif name in spec.parameters:
            spec.parameters[name] = value
            spec.parameter_lines[name] = (label, None)
        else:
            raise SpringnetError(f"unknown parameter '{shorten(name)}'" + did_you_mean(name, spec.parameters)
                                 + f" (the parameters of {shorten(spec.file, 60)}: "
                                 f"{shorten(', '.join(spec.parameters) or 'none')}; experiment keys as experiment.KEY)",
                                 file=label)
    return spec


def override_label(source: str, name: str, value) -> str:
    """How a message names an override: ``--set experiment.duration=3us`` (the value as YAML text, shortened)."""
    def text(v):
        if isinstance(v, dict):
            return "{" + ", ".join(f"{k}: {text(x)}" for k, x in v.items()) + "}"
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(text(x) for x in v) + "]"
        if isinstance(v, bool):
            return "true" if v else "false"
        return "" if v is None else shorten(v, 40)
    return f"{source} {shorten(name, 40)}={shorten(text(value), 40)}"
