"""Reading YAML/JSON data files with source positions, safely.

Every file a user writes (snapshots, the ontology, grammars, rule tests,
scenarios) is read through :func:`load_yaml`. It builds plain data only:
mappings become :class:`PosDict`, sequences :class:`PosList`, both remembering
where each key, value and item stood in the file, so later checks can report
``file:line:col``. Tags that would build Python objects (``!!python/...``) are
rejected; the only application tag is ``!array`` (a numpy array, see
``clarc.dsr.values``). Duplicate keys are errors instead of silently keeping
the last one.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from clarc.dsr.errors import YAMLSourceError

ARRAY_TAG = "!array"

_PLAIN_TAGS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
}
_TIMESTAMP = "tag:yaml.org,2002:timestamp"
_MAP = "tag:yaml.org,2002:map"
_SEQ = "tag:yaml.org,2002:seq"


@dataclass(frozen=True, slots=True)
class Mark:
    """A position in a source file; ``line`` and ``column`` are 1-based."""

    file: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


class PosDict(dict):  # type: ignore[type-arg]
    """A mapping read from a file: ``mark`` is where it starts,
    ``key_marks[k]`` / ``value_marks[k]`` where each key / value starts."""

    mark: Mark
    key_marks: dict[Any, Mark]
    value_marks: dict[Any, Mark]

    def mark_of(self, key: Any) -> Mark:
        """Where the value of ``key`` is, falling back to the mapping itself."""
        return self.value_marks.get(key) or self.key_marks.get(key) or self.mark

    def key_mark(self, key: Any) -> Mark:
        """Where ``key`` itself is written (for "unknown key" messages)."""
        return self.key_marks.get(key) or self.mark


class PosList(list):  # type: ignore[type-arg]
    """A sequence read from a file: ``mark`` and ``item_marks[i]``."""

    mark: Mark
    item_marks: list[Mark]

    def mark_of(self, index: int) -> Mark:
        if 0 <= index < len(self.item_marks):
            return self.item_marks[index]
        return self.mark


class TaggedArray:
    """The raw content of an ``!array`` node, turned into numpy by the caller."""

    __slots__ = ("content", "mark")

    def __init__(self, content: Any, mark: Mark) -> None:
        self.content = content
        self.mark = mark


def mark_of(container: Any, key: Any, default: Mark) -> Mark:
    """The position of ``container[key]`` if the container knows it."""
    if isinstance(container, (PosDict, PosList)):
        return container.mark_of(key)
    return default


def key_mark_of(container: Any, key: Any, default: Mark | None) -> Mark | None:
    """The position of the key ``key`` in a mapping, if known."""
    if isinstance(container, PosDict):
        return container.key_mark(key)
    return default


def _mark(node: yaml.Node, file: str) -> Mark:
    return Mark(file, node.start_mark.line + 1, node.start_mark.column + 1)


class _Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 (core schema) scalars, as users expect.

    PyYAML follows YAML 1.1: ``on``/``off``/``yes``/``no`` are booleans (so a
    rule's ``on:`` key would become ``True``) and ``1e-12`` (JSON's float)
    is a string. Here only ``true``/``false`` are booleans, and exponent
    floats are floats.
    """


_Loader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


class _Builder:
    def __init__(self, file: str, auto_quoted: set[int] | None = None) -> None:
        self.file = file
        self.auto_quoted = auto_quoted or set()
        self.scalars = _Loader("")  # used only for its scalar constructors
        self.memo: dict[int, Any] = {}

    def content_mark(self, node: yaml.Node) -> Mark:
        """Where a value's content starts: past the opening quote of a quoted scalar
        (so a column inside a string can be added to it)."""
        m = _mark(node, self.file)
        if (isinstance(node, yaml.ScalarNode) and node.style in ("'", '"')
                and node.start_mark.line not in self.auto_quoted):
            return Mark(m.file, m.line, m.column + 1)
        return m

    def error(self, node: yaml.Node, message: str, hint: str = "") -> YAMLSourceError:
        m = _mark(node, self.file)
        return YAMLSourceError(message, file=self.file, line=m.line, column=m.column, hint=hint)

    def build(self, node: yaml.Node) -> Any:
        # Aliases share the node object: share the result too, so a
        # "billion laughs" document costs nothing to build.
        key = id(node)
        if key in self.memo:
            return self.memo[key]
        value = self._build(node)
        self.memo[key] = value
        return value

    def _build(self, node: yaml.Node) -> Any:
        tag = node.tag
        if tag == ARRAY_TAG:
            inner = self._untagged(node)
            return TaggedArray(inner, _mark(node, self.file))
        if isinstance(node, yaml.ScalarNode):
            if tag in _PLAIN_TAGS:
                return self.scalars.construct_object(node, deep=True)
            if tag == _TIMESTAMP:
                return node.value  # keep dates as written; never build datetime objects
            raise self._bad_tag(node)
        if isinstance(node, yaml.SequenceNode):
            if tag != _SEQ:
                raise self._bad_tag(node)
            return self._sequence(node)
        if isinstance(node, yaml.MappingNode):
            if tag != _MAP:
                raise self._bad_tag(node)
            return self._mapping(node)
        raise self.error(node, f"unsupported YAML node {type(node).__name__}")

    def _untagged(self, node: yaml.Node) -> Any:
        if isinstance(node, yaml.SequenceNode):
            return self._sequence(node)
        if isinstance(node, yaml.MappingNode):
            return self._mapping(node)
        raise self.error(node, "!array expects a list (or {dtype: ..., data: [...]})")

    def _bad_tag(self, node: yaml.Node) -> YAMLSourceError:
        return self.error(
            node, f"YAML tag {node.tag!r} is not allowed",
            hint="data files hold plain data only (strings, numbers, booleans, null, lists, "
                 "mappings, and !array); remove the tag")

    def _sequence(self, node: yaml.SequenceNode) -> PosList:
        out = PosList(self.build(item) for item in node.value)
        out.mark = _mark(node, self.file)
        out.item_marks = [self.content_mark(item) for item in node.value]
        return out

    def _mapping(self, node: yaml.MappingNode) -> PosDict:
        out = PosDict()
        out.mark = _mark(node, self.file)
        out.key_marks = {}
        out.value_marks = {}
        for knode, vnode in node.value:
            if knode.tag == "tag:yaml.org,2002:merge":
                raise self.error(knode, "YAML merge keys ('<<') are not supported",
                                 hint="write the keys out in full")
            key = self.build(knode)
            if isinstance(key, (PosDict, PosList, TaggedArray)):
                raise self.error(knode, "mapping keys must be plain scalars")
            if key in out:
                first = out.key_marks[key]
                raise self.error(knode, f"duplicate key {key!r} (first at line {first.line})",
                                 hint="each key may appear once in a mapping; merge the two entries")
            out.key_marks[key] = _mark(knode, self.file)
            out.value_marks[key] = self.content_mark(vnode)
            out[key] = self.build(vnode)
        return out


# An unquoted block-list item holding a graph element with attributes, as
# DESIGN.md writes them: "- world -RT-> robot {translation: [0, 0, 0]}" or
# "- part {spoken: $text}". Plain YAML reads "key: value" inside it as a
# mapping and fails; such items are quoted before parsing (the text is the
# same, the line numbers and the item's column are kept).
_ELEMENT_ITEM = re.compile(
    r"""^(?P<lead>\s*-\s+)(?P<item>!?[A-Za-z_$][^\s'"{}\[\]#,]*(?<!:)"""  # "- key: {..}" is YAML
    r"""(?:\s+-[^\s]+->\s+[A-Za-z_$][^\s'"{}\[\]#,]*)?\s*\{.*\})"""
    r"""(?P<tail>\s*(?:#.*)?)$""")


def quote_element_items(text: str) -> tuple[str, set[int]]:
    """Quote unquoted ``- a -label-> b {k: v}`` list items (see above).

    Returns the new text and the (0-based) numbers of the lines changed.
    """
    if "{" not in text:
        return text, set()
    lines = text.split("\n")
    changed = set()
    for i, line in enumerate(lines):
        m = _ELEMENT_ITEM.match(line)
        if m:
            item = m.group("item").replace("'", "''")
            lines[i] = f"{m.group('lead')}'{item}'{m.group('tail')}"
            changed.add(i)
    return "\n".join(lines), changed


def load_yaml_text(text: str, file: str = "<string>") -> Any:
    """Parse YAML (or JSON) text into plain positioned data.

    Unquoted list items holding a graph element with attributes (see
    :func:`quote_element_items`) are read as strings.

    Raises:
        YAMLSourceError: on a syntax error, a forbidden tag or a duplicate key.
    """
    text, auto_quoted = quote_element_items(text)
    try:
        loader = _Loader(text)
        try:
            root = loader.get_single_node()
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line = mark.line + 1 if mark else 0
        col = mark.column + 1 if mark else 0
        problem = e.problem or e.context or "syntax error"
        raise YAMLSourceError(f"YAML syntax error: {problem}", file=file, line=line, column=col,
                              hint="check indentation, quotes and brackets around this position") from e
    except yaml.YAMLError as e:
        raise YAMLSourceError(f"YAML error: {e}", file=file) from e
    if root is None:
        return None
    return _Builder(file, auto_quoted).build(root)


def read_source(path: str | Path) -> str:
    """A source file's text.

    Raises:
        YAMLSourceError: the file cannot be read, or is not UTF-8.
    """
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise YAMLSourceError(f"cannot read file: {e.strerror or e}", file=str(path)) from e
    except UnicodeDecodeError as e:
        raise YAMLSourceError(f"file is not UTF-8 text: {e.reason}", file=str(path)) from e


def load_yaml(path: str | Path) -> Any:
    """Read a YAML/JSON file into positioned data (see :func:`load_yaml_text`).

    Raises:
        YAMLSourceError: the file cannot be read or parsed.
    """
    return load_yaml_text(read_source(path), str(path))
