"""Safe YAML loading that keeps line numbers.

Mappings become :class:`LineDict` (a dict with ``.line`` for the mapping and
``.key_lines`` for each key), sequences :class:`LineList` (``.line``,
``.item_lines``). Only YAML's safe types are constructed.
"""
from __future__ import annotations

from pathlib import Path

import yaml

from ..errors import SpringnetError, unknown_key


class LineDict(dict):
    line: int | None = None
    file: str | None = None

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.key_lines: dict = {}

    def line_of(self, key):
        return self.key_lines.get(key, self.line)


class LineList(list):
    line: int | None = None

    def __init__(self, *a):
        super().__init__(*a)
        self.item_lines: list = []

    def line_of(self, i):
        if 0 <= i < len(self.item_lines):
            return self.item_lines[i]
        return self.line


class _Loader(yaml.SafeLoader):
    pass


def _construct_mapping(loader, node, deep=True):
    loader.flatten_mapping(node)
    out = LineDict()
    out.line = node.start_mark.line + 1
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            raise SpringnetError("a mapping key must be a plain value", line=key_node.start_mark.line + 1)
        if key in out:
            raise SpringnetError(f"duplicate key '{key}'", line=key_node.start_mark.line + 1)
        out[key] = loader.construct_object(value_node, deep=True)
        out.key_lines[key] = key_node.start_mark.line + 1
    return out


def _construct_sequence(loader, node, deep=True):
    out = LineList(loader.construct_object(child, deep=True) for child in node.value)
    out.line = node.start_mark.line + 1
    out.item_lines = [child.start_mark.line + 1 for child in node.value]
    return out


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def load_yaml_text(text: str, filename: str = "<string>"):
    try:
        data = yaml.load(text, Loader=_Loader)  # noqa: S506 - _Loader derives from SafeLoader
    except SpringnetError as err:
        raise err.located(file=filename)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = (err.problem or err.context or "syntax error").strip()
        raise SpringnetError(f"invalid YAML: {problem}", file=filename, line=line) from None
    except yaml.YAMLError as err:
        raise SpringnetError(f"invalid YAML: {err}".splitlines()[0], file=filename) from None
    return data


def load_yaml_file(path) -> LineDict:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SpringnetError("no such file", file=str(path)) from None
    except (OSError, UnicodeDecodeError) as err:
        raise SpringnetError(f"cannot read file: {err}", file=str(path)) from None
    data = load_yaml_text(text, str(path))
    if data is None:
        raise SpringnetError("the file is empty", file=str(path))
    if not isinstance(data, dict):
        raise SpringnetError("the top level must be a mapping (keys such as name:, elements:)",
                             file=str(path), line=1)
    return data


def check_keys(mapping, allowed, *, file=None, context=None, required=()):
    """Strict keys: raise on the first unknown key, with its line and a suggestion."""
    for key in mapping:
        if key not in allowed:
            line = mapping.line_of(key) if isinstance(mapping, LineDict) else None
            raise SpringnetError(unknown_key(key, allowed), file=file, line=line, context=context)
    for key in required:
        if key not in mapping:
            line = mapping.line if isinstance(mapping, LineDict) else None
            raise SpringnetError(f"missing key '{key}'", file=file, line=line, context=context)


def line_of(container, key):
    if isinstance(container, (LineDict, LineList)):
        return container.line_of(key)
    return None
