"""Safe YAML loading that keeps line numbers.

Mappings become :class:`LineDict` (a dict with ``.line`` for the mapping and
``.key_lines`` for each key), sequences :class:`LineList` (``.line``,
``.item_lines``). Only YAML's safe types are constructed.

Hostile input is refused before anything is built from it: a file larger than
``MAX_BYTES``, text that is not UTF-8, collections nested more than
``MAX_DEPTH`` deep, and documents that expand (YAML aliases counted as often
as they are used) to more than ``MAX_VALUES`` values.
"""
from __future__ import annotations

from pathlib import Path

import yaml

from ..errors import SpringnetError, unknown_key

MAX_BYTES = 1_000_000     # a model, scene or --set value: at most 1 MB of text
MAX_DEPTH = 32            # mappings and lists nested at most 32 deep (aliases expanded)
MAX_VALUES = 100_000      # scalars, mappings and lists, aliases expanded
SHOWN = 80                # at most this many characters of a user's value in a message


def shorten(text, limit: int = SHOWN) -> str:
    """``text`` cut to ``limit`` characters (ending in '...') for a message."""
    if isinstance(text, int) and abs(text).bit_length() > 4 * limit:     # str() of a huge int is slow or refused
        return f"an integer of about {int(abs(text).bit_length() * 0.30103) + 1} digits"
    text = str(text)
    if not text.isprintable():      # control characters (ESC, NUL, line breaks) are shown escaped, not sent
        text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text[:4 * limit])
    return text if len(text) <= limit else text[:limit - 3] + "..."


def kind_of(value) -> str:
    """How a message names a value: ``a mapping``, ``a list``, ``empty`` or the value (shortened)."""
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, (list, tuple)):
        return "a list"
    if value is None:
        return "empty"
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(shorten(value)) if isinstance(value, str) else shorten(value)


def expect_text(value, what: str, *, file=None, line=None, context=None, written=None) -> str:
    """``value`` as a string; a mapping, list, true/false or nothing where text belongs is an error.
    Numbers are accepted (a node may be called 1). ``written``: the text YAML read as a boolean, if known."""
    huge = isinstance(value, int) and abs(value).bit_length() > 4 * SHOWN
    if isinstance(value, (str, int, float)) and not isinstance(value, bool) and not huge:
        return str(value)
    raise SpringnetError(f"{what} must be a name (text), not {kind_of(value)}" + yaml_bool_note(value, written),
                         file=file, line=line, context=context)


def yaml_bool_note(value, written=None, example=None) -> str:
    """For a boolean where a name belongs: that YAML read the word as true/false, and how to quote it
    (``example``: the quoted form to show, default the word in quotes)."""
    if not isinstance(value, bool):
        return ""
    word = shorten(written, 20) if written else None
    read = f"YAML reads {word} unquoted as {kind_of(value)}" if word else \
        "YAML reads yes, no, on, off, true and false unquoted as booleans"
    return f" ({read}: write the name in quotes, e.g. {example or repr(word or 'yes')})"


def written_bool(container, key):
    """The text YAML read as a boolean at ``key`` (an index of a list) of ``container``, or None."""
    return getattr(container, "yaml_bools", {}).get(key)


class LineDict(dict):
    """A YAML mapping with the line of itself (``line``) and of each key (``key_lines``). A value put in
    from elsewhere than the file (a ``--set`` override) records where in ``origins`` (key -> (file, line));
    a mapping that came whole from elsewhere has that in ``file`` (and no lines)."""
    line: int | None = None
    file: str | None = None

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.key_lines: dict = {}
        self.origins: dict = {}
        self.yaml_bools: dict = {}       # key -> the text YAML read as a boolean (yes, off, ...)

    def line_of(self, key):
        return self.key_lines.get(key, self.line)


class LineList(list):
    line: int | None = None
    file: str | None = None

    def __init__(self, *a):
        super().__init__(*a)
        self.item_lines: list = []
        self.yaml_bools: dict = {}       # index -> the text YAML read as a boolean

    def line_of(self, i):
        if 0 <= i < len(self.item_lines):
            return self.item_lines[i]
        return self.line


class _Loader(yaml.SafeLoader):
    """SafeLoader that refuses collections nested more than MAX_DEPTH deep while composing."""

    def __init__(self, stream):
        super().__init__(stream)
        self.depth = 0

    def compose_node(self, parent, index):
        collection = self.check_event(yaml.SequenceStartEvent, yaml.MappingStartEvent)
        if collection:
            self.depth += 1
            if self.depth > MAX_DEPTH:
                raise SpringnetError(f"lists and mappings nested more than {MAX_DEPTH} deep; springnet refuses it",
                                     line=self.peek_event().start_mark.line + 1)
        try:
            return super().compose_node(parent, index)
        finally:
            if collection:
                self.depth -= 1


def _construct_mapping(loader, node, deep=True):
    explicit = sum(key.tag != "tag:yaml.org,2002:merge" for key, _ in node.value)
    loader.flatten_mapping(node)           # merged entries (<<: *base) first, then the mapping's own
    merged = len(node.value) - explicit
    out = LineDict()
    out.line = node.start_mark.line + 1
    own = set()
    for i, (key_node, value_node) in enumerate(node.value):
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            raise SpringnetError("a mapping key must be a plain value", line=key_node.start_mark.line + 1)
        if i >= merged:                    # the mapping's own keys override merged ones, once each
            if key in own:
                raise SpringnetError(f"duplicate key '{shorten(key)}'", line=key_node.start_mark.line + 1)
            own.add(key)
        out[key] = loader.construct_object(value_node, deep=True)
        out.key_lines[key] = key_node.start_mark.line + 1
        if value_node.tag == _BOOL_TAG:
            out.yaml_bools[key] = value_node.value
    return out


def _construct_int(loader, node):
    try:
        return loader.construct_yaml_int(node)
    except ValueError:       # Python refuses to convert integers of more than 4300 digits
        raise SpringnetError(f"the number {shorten(node.value)} is too large (beyond double precision)",
                             line=node.start_mark.line + 1) from None


def _construct_float(loader, node):
    """A YAML float; one that is not zero as written but underflows to 0 (``1.0e-400``) is refused."""
    value = loader.construct_yaml_float(node)
    mantissa = node.value.lower().replace("_", "").split("e")[0]
    if value == 0 and any(c in "123456789" for c in mantissa):
        raise SpringnetError(f"the number {shorten(node.value)} is too small (beyond double precision: it would be 0)",
                             line=node.start_mark.line + 1)
    return value


def _construct_sequence(loader, node, deep=True):
    out = LineList(loader.construct_object(child, deep=True) for child in node.value)
    out.line = node.start_mark.line + 1
    out.item_lines = [child.start_mark.line + 1 for child in node.value]
    out.yaml_bools = {i: child.value for i, child in enumerate(node.value) if child.tag == _BOOL_TAG}
    return out


_BOOL_TAG = "tag:yaml.org,2002:bool"


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)
_Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
_Loader.add_constructor("tag:yaml.org,2002:float", _construct_float)


def _children(node):
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return node.value
    return ()


def _check_expansion(root, what: str = "the file") -> None:
    """Refuse a node graph that, with every alias expanded, holds more than MAX_VALUES values or nests
    more than MAX_DEPTH deep. Counted per node and memoised, so nothing is expanded to count it."""
    seen = {}                                   # id(node) -> (values, depth); None while being counted

    def count(node):
        key = id(node)
        if key in seen:
            if seen[key] is None:
                raise SpringnetError("a YAML alias refers to a mapping or list that contains it; springnet refuses it",
                                     line=node.start_mark.line + 1)
            return seen[key]
        seen[key] = None
        values, depth = 1, 0
        for child in _children(node):
            v, d = count(child)
            values, depth = values + v, max(depth, d)
            if values > MAX_VALUES:
                raise SpringnetError(f"{what} expands to more than {MAX_VALUES} values (YAML aliases?); "
                                     "springnet refuses it", line=node.start_mark.line + 1)
        if isinstance(node, yaml.CollectionNode):
            depth += 1
            if depth > MAX_DEPTH:
                raise SpringnetError(f"lists and mappings nested more than {MAX_DEPTH} deep (YAML aliases "
                                     "expanded); springnet refuses it", line=node.start_mark.line + 1)
        seen[key] = (values, depth)
        return seen[key]

    count(root)


def load_yaml_text(text: str, filename: str = "<string>", what: str = "the file"):
    """Parse ``text`` (at most MAX_BYTES characters); ``what`` names it in messages."""
    if len(text) > MAX_BYTES:
        raise SpringnetError(f"{what} is longer than {MAX_BYTES} characters; springnet refuses it", file=filename)
    try:
        loader = _Loader(text)          # the reader refuses control characters (NUL, ESC, ...) here
    except yaml.reader.ReaderError as err:
        line = text.count("\n", 0, err.position) + 1
        what_char = f"#x{err.character:04x}" if isinstance(err.character, int) else repr(err.character)
        raise SpringnetError(f"invalid YAML: the special character {what_char} is not allowed in YAML text",
                             file=filename, line=line) from None
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_expansion(node, what)
        return loader.construct_document(node)
    except SpringnetError as err:
        raise err.located(file=filename)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = (err.problem or err.context or "syntax error").strip()
        raise SpringnetError(f"invalid YAML: {shorten(problem)}", file=filename, line=line) from None
    except yaml.YAMLError as err:
        raise SpringnetError(shorten(f"invalid YAML: {err}".splitlines()[0]), file=filename) from None
    except (RecursionError, MemoryError):       # a last resort: the limits above should come first
        raise SpringnetError(f"{what} is too large or too deeply nested to load; springnet refuses it",
                             file=filename) from None
    finally:
        loader.dispose()


def read_text(path: Path) -> str:
    """The UTF-8 text of a file of at most MAX_BYTES bytes."""
    try:
        with path.open("rb") as fh:
            raw = fh.read(MAX_BYTES + 1)
    except FileNotFoundError:
        raise SpringnetError("no such file", file=str(path)) from None
    except IsADirectoryError:
        raise SpringnetError("is a directory, not a model file", file=str(path)) from None
    except OSError as err:
        raise SpringnetError(f"cannot read file: {err.strerror or err}", file=str(path)) from None
    if len(raw) > MAX_BYTES:
        raise SpringnetError(f"the file is larger than {MAX_BYTES} bytes (1 MB); springnet refuses it",
                             file=str(path), line=1)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise SpringnetError(f"the file is not UTF-8 text (byte 0x{raw[err.start]:02x} at offset {err.start})",
                             file=str(path), line=raw.count(b"\n", 0, err.start) + 1) from None


def load_yaml_file(path) -> LineDict:
    path = Path(path)
    data = load_yaml_text(read_text(path), str(path))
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
            raise SpringnetError(unknown_key(shorten(key), allowed), file=file, line=line, context=context)
    for key in required:
        if key not in mapping:
            line = mapping.line if isinstance(mapping, LineDict) else None
            raise SpringnetError(f"missing key '{key}'", file=file, line=line, context=context)


def plain(obj):
    """Mappings (LineDict too) as dicts with string keys, tuples as lists, all the way down: a form json.dumps
    keys and caches can rely on (sweep point keys, the derived-scene and figure caches)."""
    if isinstance(obj, dict):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    return obj


def line_of(container, key):
    if isinstance(container, (LineDict, LineList)):
        return container.line_of(key)
    return None


def where(container, key=None, file=None) -> dict:
    """Where a key of a mapping (``key`` None: the mapping itself) was written, as ``file=``, ``line=`` of a
    SpringnetError: its override's label (``--set experiment.z_c=80``) if it was put in from elsewhere, else
    ``file`` (the file being read) and the line of the key."""
    origins = getattr(container, "origins", None)
    if key is not None and origins and key in origins:
        ofile, oline = origins[key]
        return {"file": ofile, "line": oline}
    own = getattr(container, "file", None)
    if own is not None:                       # the whole mapping came from an override: it has no lines
        return {"file": own, "line": None}
    line = line_of(container, key) if key is not None else getattr(container, "line", None)
    return {"file": file, "line": line}


def locate(err: SpringnetError, raw, file=None, context=None) -> SpringnetError:
    """``err`` located where the user wrote what it is about: the key of the block ``raw`` it names
    (``err.key``; dotted for a sub-block, ``cantilever.Q``), else ``raw`` itself. An error that already names
    its file is left as it is."""
    node, parts = raw, err.key.split(".") if err.key else []
    for i, part in enumerate(parts):
        if i < len(parts) - 1 and isinstance(node, dict) and isinstance(node.get(part), dict):
            node = node[part]
            continue
        if not (isinstance(node, dict) and part in node):
            part = None          # not written (a default): the block the key would be in
        return err.located(context=context, **where(node, part, file))
    return err.located(context=context, **where(node, None, file))


def mark_origin(value, label: str):
    """``value`` (put into a block from elsewhere than its file, e.g. by ``--set``) with every mapping and list
    in it located at ``label`` (and no line: its lines were those of the override's own text)."""
    if isinstance(value, (LineDict, LineList)):
        value.file = label
        value.line = None
        if isinstance(value, LineDict):
            value.key_lines = {}
            value.origins = {}
        else:
            value.item_lines = []
    if isinstance(value, dict):
        for v in value.values():
            mark_origin(v, label)
    elif isinstance(value, list):
        for v in value:
            mark_origin(v, label)
    return value
