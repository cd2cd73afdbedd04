"""The JSON Schema (draft-07) of model, scene and fit files, made from the tables the loaders check input with.

Nothing here lists a key: the top-level keys are ``io.model.TOP_KEYS``, the element types and their
parameters ``network.elements.REGISTRY``, the static laws ``io.model.STATIC_LAWS``, the experiment blocks
the ``fields`` of ``experiments.base.REGISTRY`` (sub-blocks through ``Field.fields``: cantilever, tip,
steady, solver, a sweep's base), and a sweep's vary names the tables of ``experiments.sweep``. A schema
checks structure only (keys, types, required keys, names of types and methods); dimensions, ranges and
the network's graph are the loader's (docs/format.md, "JSON Schema").

A file with a ``fit:`` key is a fit file (docs/fitting.md): its keys are those of
``fitting.spec`` (``TOP_KEYS``, ``FIT_KEYS`` with the ``OPTIONS`` fields, ``DATA_KEYS``, the fit
experiments with the keys that are not the data's, ``SWEEP_KEYS``); the rest is a model or a scene.

``springnet schema`` prints it; ``springnet/schema/springnet.schema.json`` is the same text, shipped.
"""
from __future__ import annotations

import json

DRAFT = "http://json-schema.org/draft-07/schema#"
QUANTITY = {"type": ["number", "string"], "minLength": 1}
NUMBER_TEXT = r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*$"      # YAML 1.1 reads 5e-5 as text
TEXT = {"type": ["string", "number"]}                                # a name; a number is read as text
YAML_FILE = r"\.[Yy][Aa]?[Mm][Ll]$"


def schema() -> dict:
    """The schema as a dict (draft-07, which editors such as VS Code's YAML extension read)."""
    from ..experiments.base import REGISTRY as EXPERIMENTS
    from ..network.elements import REGISTRY as ELEMENTS
    from ..fitting import spec as fit
    definitions = {f"element_{name}": _element(cls) for name, cls in sorted(ELEMENTS.items())}
    definitions.update({f"experiment_{name}": _experiment(exp) for name, exp in sorted(EXPERIMENTS.items())})
    definitions.update({f"fit_experiment_{name}": _fit_experiment(name, EXPERIMENTS) for name in fit.FIT_EXPERIMENTS})
    properties = _top_level(ELEMENTS, EXPERIMENTS)
    properties["fit"] = _described(_fit_block(), fit.TOP_KEYS["fit"])
    return {
        "$schema": DRAFT,
        "title": "springnet model, scene or fit file",
        "description": "A model (elements: or tip_force:) or a scene (model: and overrides), with an experiment: "
                       "block; or a fit file (model: and fit:, docs/fitting.md). Numbers are SI; strings carry units "
                       "('80 nm'). See docs/format.md.",
        "type": "object",
        "properties": properties,
        "additionalProperties": False,
        "allOf": [{"if": {"required": ["fit"]}, "then": _fit_file(), "else": _model_or_scene()}]
        + _static_law_parameters(),
        "definitions": definitions,
    }


def schema_text() -> str:
    """The schema as ``springnet schema`` prints it and the package ships it."""
    return json.dumps(schema(), indent=2, ensure_ascii=False) + "\n"


def shipped_path():
    """The schema file shipped in the package."""
    from importlib import resources
    return resources.files("springnet.schema") / "springnet.schema.json"


# ---------------------------------------------------------------------------- top level
def _top_level(elements, experiments) -> dict:
    from .model import MAX_ELEMENTS, STATIC_LAWS, TOP_KEYS, preset_names
    kinds = {
        "name": {"type": ["string", "number", "null"]},
        "description": {"type": ["string", "number", "null"]},
        "reference": {"type": ["string", "number", "null"]},
        "probe": {"type": "string", "minLength": 1, "not": {"const": "ground"}, "default": "surface"},
        "parameters": {"type": ["object", "null"], "additionalProperties": _described(QUANTITY, "a number (SI) or a "
                       "quantity string such as '7.5 N/m'"), "propertyNames": {"not": {"enum": ["e", "v"]}}},
        "elements": {"type": "array", "minItems": 1, "maxItems": MAX_ELEMENTS, "items": _element_choice(elements)},
        "tip_force": {"enum": list(STATIC_LAWS)},
        "experiment": _experiment_choice(experiments),
        "model": {"type": "string", "minLength": 1,
                  "anyOf": [{"enum": preset_names()}, {"pattern": YAML_FILE}]},
        "notes": {},
    }
    return {key: _described(kinds[key], doc) for key, doc in TOP_KEYS.items()}


def _model_or_scene() -> dict:
    """A scene (model:) defines no network; a model has elements: or tip_force:, not both."""
    network = ("elements", "tip_force", "probe")
    return {"if": {"required": ["model"]},
            "then": {"not": {"anyOf": [{"required": [key]} for key in network]}},
            "else": {"oneOf": [{"required": ["elements"]}, {"required": ["tip_force"]}]}}


def _static_law_parameters() -> list:
    """A static law's parameters: all of them in parameters: (a model file)."""
    from .model import STATIC_LAWS
    return [{"if": {"properties": {"tip_force": {"const": law}}, "required": ["tip_force"]},
             "then": {"required": ["parameters"], "properties": {"parameters": {"required": list(names)}}}}
            for law, names in STATIC_LAWS.items()]


# ---------------------------------------------------------------------------- fit files
def _fit_file() -> dict:
    """A fit file: model: and fit:, the fit file's top-level keys only."""
    from ..fitting.spec import TOP_KEYS
    return {"required": ["model", "fit"], "propertyNames": {"enum": list(TOP_KEYS)}}


def _fit_block() -> dict:
    from ..fitting.spec import DATA_KEYS, FIT_EXPERIMENTS, FIT_KEYS, OPTIONS
    bounds = {"type": "array", "minItems": 2, "maxItems": 2, "items": QUANTITY}
    data = {"type": "object", "required": ["file", "experiment"], "additionalProperties": False, "properties": {
        "file": _described({"type": "string", "minLength": 1}, DATA_KEYS["file"]),
        "experiment": _described({"type": "object", "required": ["type"],
                                  "properties": {"type": {"enum": list(FIT_EXPERIMENTS)}},
                                  "oneOf": [{"$ref": f"#/definitions/fit_experiment_{name}"} for name in FIT_EXPERIMENTS]},
                                 DATA_KEYS["experiment"]),
        "weight": _described(QUANTITY, DATA_KEYS["weight"]),
        "columns": _described(_names(), DATA_KEYS["columns"])}}
    props = {"free": _described({"type": "object", "minProperties": 1, "additionalProperties": bounds}, FIT_KEYS["free"]),
             "start": _described({"type": "object", "additionalProperties": QUANTITY}, FIT_KEYS["start"]),
             "data": _described({"type": "array", "minItems": 1, "items": data}, FIT_KEYS["data"])}
    props.update({key: _field(key, f) for key, f in OPTIONS.items()})
    return {"type": "object", "required": ["free", "data"], "additionalProperties": False, "properties": props}


def _fit_experiment(name, experiments) -> dict:
    """A fit's experiment: the experiment's block without the keys the data give (duration defaults to the
    data's last time), or a fit's sweep (base: a tapping block, vary: the data's vary columns)."""
    from ..fitting.spec import FROM_DATA, RAMP_FROM_DATA, SWEEP_KEYS
    if name == "sweep":
        from ..experiments.tapping import Tapping
        props = {"type": {"const": "sweep"}, "base": _described(_block(Tapping.fields, "tapping", type_optional=True),
                                                                  SWEEP_KEYS["base"]),
                 "vary": _described(_names(), SWEEP_KEYS["vary"])}
        return {"type": "object", "required": ["type", "base"], "additionalProperties": False, "properties": props}
    exp = experiments[name]
    fields = {key: f for key, f in exp.fields.items() if key not in FROM_DATA.get(name, ())}
    out = _block(fields, type_const=name)
    out["required"] = [key for key in out["required"] if key != "duration" and key not in RAMP_FROM_DATA]
    out["description"] = _first_line(type(exp).__doc__)
    return out


def _names() -> dict:
    """One name or a list of names."""
    return {"anyOf": [{"type": "string", "minLength": 1}, {"type": "array", "minItems": 1, "items": {"type": "string"}}]}


# ---------------------------------------------------------------------------- elements
def _element_choice(elements) -> dict:
    return {"type": "object", "required": ["type", "between"],
            "properties": {"type": {"enum": sorted(elements)}},
            "oneOf": [{"$ref": f"#/definitions/element_{name}"} for name in sorted(elements)]}


def _element(cls) -> dict:
    props = {"type": {"const": cls.name},
             "between": {"type": "array", "minItems": 2, "maxItems": 2, "uniqueItems": True,
                         "items": {"type": ["string", "integer"]},
                         "description": "the two nodes the element joins, e.g. [surface, ground]"},
             "name": _described(TEXT, "label in outputs (default: the parameter name of its main value)")}
    for pname, unit in cls.params.items():
        props[pname] = _described(QUANTITY, f"{cls.param_docs.get(pname, pname)}{_unit_text(unit)}: a number (SI), "
                                            "a quantity string or a name from parameters:")
    for key in cls.extra_keys:
        props[key] = _described({"type": "string", "minLength": 1}, cls.param_docs.get(key, ""))
    for key, kind in cls.optional.items():        # optional keys: a band of two frequencies, or one number
        shape = {"type": "array", "minItems": 2, "maxItems": 2, "items": QUANTITY} if kind == "band" else QUANTITY
        props[key] = _described(shape, cls.extra_docs.get(key, ""))
    required = ["type", "between", *cls.params, *cls.extra_keys]
    out = {"type": "object", "description": _first_line(cls.__doc__), "properties": props,
           "required": required, "additionalProperties": False}
    from ..network.elements import MODULUS_DOCS, MODULUS_FORMS
    if cls.name in MODULUS_FORMS and MODULUS_FORMS[cls.name][0] != MODULUS_FORMS[cls.name][1]:
        stiff, mod, unit = MODULUS_FORMS[cls.name]      # a material's element gives its modulus instead
        props[mod] = _described(QUANTITY, f"{MODULUS_DOCS.get(mod, mod)}{_unit_text(unit)}, instead of {stiff}: a "
                                          "number (SI), a quantity string or a name from parameters:")
        required.remove(stiff)
        out["oneOf"] = [{"required": [stiff]}, {"required": [mod]}]
    return out


# ---------------------------------------------------------------------------- experiments
def _experiment_choice(experiments) -> dict:
    return {"type": "object", "required": ["type"],
            "properties": {"type": {"enum": sorted(experiments), "description": "the experiment to run"}},
            "oneOf": [{"$ref": f"#/definitions/experiment_{name}"} for name in sorted(experiments)]}


def _experiment(exp) -> dict:
    out = _block(exp.fields, type_const=exp.name)
    out["description"] = _first_line(type(exp).__doc__)
    if exp.requires_one_of:
        out["anyOf"] = [{"required": [key]} for key in exp.requires_one_of]
    return out


def _block(fields: dict, type_const: str | None = None, type_optional: bool = False) -> dict:
    """An object of ``fields`` (name -> Field); ``type_const``: the block's ``type:``, required unless
    ``type_optional`` (a sweep's base)."""
    props = {"type": {"const": type_const}} if type_const else {}
    props.update({key: _field(key, f) for key, f in fields.items()})
    required = ([] if type_optional or not type_const else ["type"]) + [k for k, f in fields.items() if f.required]
    out = {"type": "object", "properties": props, "additionalProperties": False}
    if required:
        out["required"] = required
    return out


def _field(key, f) -> dict:
    """One Field as a schema: its kind, its table (a sub-block), its text and default."""
    from ..experiments.base import SOLVER_KEYS
    if f.fields is SOLVER_KEYS:
        names = [c for key in ("backend", "method") for c in SOLVER_KEYS[key].choices]
        return {"anyOf": [_block(SOLVER_KEYS), {"enum": names}], "description": f"{f.doc}; or a backend or method name"}
    if key == "vary":
        return _described(_vary(), f.doc)
    if f.fields is not None:
        from ..experiments.tapping import Tapping
        if f.fields is Tapping.fields:          # a sweep's base: a tapping block, or a ramp block
            from ..experiments.base import REGISTRY
            sub = {"anyOf": [_block(f.fields, type_const="tapping", type_optional=True),
                             _block(REGISTRY["ramp"].fields, type_const="ramp")]}
        else:
            sub = _block(f.fields)
        return _described(sub, f.doc)
    kind = _kind(f)
    if f.default is not None and f.kind != "mapping":
        kind["default"] = f.default
    return _described(kind, _field_text(f))


def _kind(f) -> dict:
    if f.kind == "quantity" and f.as_list:
        return {"anyOf": [dict(QUANTITY), {"type": "array", "minItems": f.as_list, "maxItems": f.as_list,
                                          "items": QUANTITY}]}
    if f.kind == "quantity":
        return dict(QUANTITY)
    if f.kind == "int":
        out = {"type": ["integer", "string"], "minimum": 0, "pattern": NUMBER_TEXT}
        if f.maximum is not None:
            out["maximum"] = f.maximum
        return out
    if f.kind == "str":
        return {"enum": list(f.choices)} if f.choices else dict(TEXT)
    if f.kind == "bool":
        return {"type": "boolean"}
    if f.kind == "list":
        return {"type": ["array", "number", "string"], "items": QUANTITY, "minLength": 1, "minItems": 1}
    if f.kind == "mapping":
        return {"type": ["object", "null"]}
    return {}


def _vary() -> dict:
    """A sweep's vary: names as the sweep reads them (sweep.VARY_NAME), each to a value or a list of values."""
    from ..experiments.sweep import CANTILEVER_KEYS, EXPERIMENT_KEYS, TIP_KEYS, VARY_NAME
    from ..experiments.base import REGISTRY
    from ..experiments.tapping import CANTILEVER_FIELDS, TIP_FIELDS, Tapping
    values = {"type": ["array", "number", "string"], "items": QUANTITY, "minLength": 1, "minItems": 1}
    docs = {"Q1": "quality factor of mode 1 (the first entry of cantilever.Q)"}
    props = {}
    for table, fields, prefixes in ((EXPERIMENT_KEYS, {**Tapping.fields, **REGISTRY["ramp"].fields}, ("",)),
                                    (CANTILEVER_KEYS, CANTILEVER_FIELDS, ("", "cantilever.")),
                                    (TIP_KEYS, TIP_FIELDS, ("", "tip."))):
        for name, unit in table.items():
            doc = fields[name].doc if name in fields else docs[name]
            for prefix in prefixes:
                props[prefix + name] = _described(values, f"{doc}{_unit_text(unit)}: values to sweep")
    return {"type": "object", "minProperties": 1, "propertyNames": {"pattern": f"^{VARY_NAME.pattern}$"},
            "properties": props,
            "additionalProperties": _described(values, "a model parameter (NAME or parameters.NAME): values to sweep")}


# ---------------------------------------------------------------------------- text
def _described(kind: dict, text: str) -> dict:
    return {**kind, "description": text} if text else dict(kind)


def _field_text(f) -> str:
    """'resonance frequency of mode 1 [Hz]; default 75 kHz'."""
    text = f.doc + _unit_text(f.unit)
    if f.required:
        return text + "; required"
    return text + (f"; default {_value_text(f.default, f.unit)}" if f.default is not None else "")


def _unit_text(unit) -> str:
    """' [N/m]' (the unit as in CSV headers); nothing for a dimensionless number or text."""
    return f" [{unit}]" if unit else ""


def _value_text(value, unit) -> str:
    """A default as a reader writes it: '75 kHz', '100 nm', 'true', 'linear'."""
    from .units import human
    if isinstance(value, (bool, str)):
        return str(value).lower() if isinstance(value, bool) else value
    return human(value, unit or "", digits=6)


def _first_line(doc) -> str:
    return (doc or "").strip().split("\n")[0]
