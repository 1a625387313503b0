"""Reading YAML/JSON data files with source positions, safely.

Every file a user writes (snapshots, the ontology, grammars, rule tests,
scenarios) is read through :func:`load_yaml`. It builds plain data only:
mappings become :class:`PosDict`, sequences :class:`PosList`, both remembering
where each key, value and item stood in the file, so later checks can report
``file:line:col``. Tags that would build Python objects (``!!python/...``) are
rejected; the only application tag is ``!array`` (a numpy array, see
``clarc.dsr.values``). Duplicate keys are errors instead of silently keeping
the last one.

Every limit of :mod:`clarc.dsr.limits` is checked here, with the position of
the offending token: file size, nesting depth, values per document (aliases
expanded), string length and integer size. Bytes that are not UTF-8 and
characters YAML forbids (NUL, other control characters) are reported at
their ``line:col`` too, and an error message never quotes more of the file
than the offending token.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from clarc.dsr import limits
from clarc.dsr.errors import YAMLSourceError, excerpt

ARRAY_TAG = "!array"

_PLAIN_TAGS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
}
_INT = "tag:yaml.org,2002:int"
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


class _LimitError(yaml.MarkedYAMLError):
    """A limit of :mod:`clarc.dsr.limits` was passed while composing the document."""

    def __init__(self, mark: yaml.Mark, message: str, hint: str) -> None:
        super().__init__(problem=message, problem_mark=mark)
        self.hint = hint


class _BoundedComposer(yaml.composer.Composer):
    """PyYAML's composer, counting what aliases expand to.

    Aliases are allowed but bounded, not refused: an anchor is the YAML way
    to write a block once and use it twice (a scenario's common answers, a
    snapshot's repeated pose), and refusing it would break valid files users
    copy from elsewhere. What makes aliases dangerous is their expansion --
    the builder shares what an alias points to, but every consumer (snapshot
    values, rule tests, JSON output) walks it expanded. So each node's
    expanded size and height are counted as it is composed, and an alias
    that would take the document past :data:`~clarc.dsr.limits.MAX_VALUES`
    values or :data:`~clarc.dsr.limits.MAX_DEPTH` levels, or that points
    into the node it is in (a cycle), is an error at the alias.
    """

    def __init__(self) -> None:
        super().__init__()
        self._depth = 0                       # nesting of the node being composed
        self._values = 0                      # values so far, aliases expanded
        self._size: dict[int, int] = {}       # id(node) -> values in it, expanded
        self._height: dict[int, int] = {}     # id(node) -> levels in it, expanded
        self._open: set[str] = set()          # anchors of the nodes being composed

    def _count(self, mark: yaml.Mark, values: int) -> None:
        self._values += values
        if self._values > limits.MAX_VALUES:
            raise _LimitError(mark, f"the document holds more than {limits.MAX_VALUES:,} values"
                              " (aliases counted expanded)",
                              "split the file, or write repeated blocks out instead of nesting aliases")

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            target = self.anchors.get(event.anchor)
            if event.anchor in self._open:
                raise _LimitError(event.start_mark, f"alias *{event.anchor} is inside the node "
                                  f"&{event.anchor} it refers to (a recursive alias)",
                                  "a value cannot contain itself; write the nested value out")
            if target is not None:
                if self._depth + self._height[id(target)] > limits.MAX_DEPTH:
                    raise _LimitError(event.start_mark, f"alias *{event.anchor} nests values deeper "
                                      f"than {limits.MAX_DEPTH} levels", "flatten the data")
                self._count(event.start_mark, self._size[id(target)])
            return super().compose_node(parent, index)  # an undefined alias is its error
        event = self.peek_event()
        if self._depth >= limits.MAX_DEPTH:
            raise _LimitError(event.start_mark, f"values nested deeper than {limits.MAX_DEPTH} levels",
                              "flatten the data: close some '[' or '{', or indent less")
        self._count(event.start_mark, 1)
        anchor = getattr(event, "anchor", None)
        if anchor is not None:
            self._open.add(anchor)
        self._depth += 1
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
            self._open.discard(anchor)
        if isinstance(node, yaml.ScalarNode):
            self._size[id(node)], self._height[id(node)] = 1, 1
        else:
            children = ([c for pair in node.value for c in pair] if isinstance(node, yaml.MappingNode)
                        else node.value)
            self._size[id(node)] = 1 + sum(self._size[id(c)] for c in children)
            self._height[id(node)] = 1 + max((self._height[id(c)] for c in children), default=0)
        return node


class _YAML12Resolver(yaml.resolver.Resolver):
    """YAML 1.2 (core schema) scalars, as users expect.

    PyYAML follows YAML 1.1: ``on``/``off``/``yes``/``no`` are booleans (so a
    rule's ``on:`` key would become ``True``) and ``1e-12`` (JSON's float)
    is a string. Here only ``true``/``false`` are booleans, and exponent
    floats are floats.
    """


_YAML12Resolver.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in yaml.resolver.Resolver.yaml_implicit_resolvers.items()}
_YAML12Resolver.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
_YAML12Resolver.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))

try:  # libyaml's scanner and parser, when PyYAML was built with it: 10-20 times faster
    from yaml._yaml import CParser as _EventSource
except ImportError:  # pragma: no cover -- PyYAML without libyaml
    _EventSource = None


class _PyLoader(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser, _BoundedComposer,
                yaml.constructor.SafeConstructor, _YAML12Resolver):
    """The loader in pure Python (PyYAML's SafeLoader, bounded and YAML 1.2)."""

    def __init__(self, stream: str) -> None:
        yaml.reader.Reader.__init__(self, stream)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)
        _BoundedComposer.__init__(self)
        yaml.constructor.SafeConstructor.__init__(self)
        _YAML12Resolver.__init__(self)


if _EventSource is not None:
    class _CLoader(_BoundedComposer, _EventSource, yaml.constructor.SafeConstructor,  # type: ignore[misc, valid-type]
                   _YAML12Resolver):
        """Events from libyaml, composed in Python by the bounded composer (which comes
        first in the MRO, so libyaml's own unbounded composer is never used)."""

        def __init__(self, stream: str) -> None:
            _EventSource.__init__(self, stream)
            _BoundedComposer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            _YAML12Resolver.__init__(self)

    _Loader: type = _CLoader
else:  # pragma: no cover
    _Loader = _PyLoader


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
            if len(node.value) > limits.MAX_STRING_CHARS:
                raise self.error(node, f"a value of {len(node.value):,} characters (at most "
                                 f"{limits.MAX_STRING_CHARS:,})", hint="shorten it, or keep long "
                                 "texts in a file of their own")
            if tag == _INT and sum(c.isalnum() for c in node.value) > limits.MAX_INT_DIGITS:
                raise self.error(node, f"an integer of more than {limits.MAX_INT_DIGITS} digits",
                                 hint="write it as a float (1e120) or as a string (quote it)")
            if tag in _PLAIN_TAGS:
                value = self.scalars.construct_object(node, deep=True)
                if tag == _INT and abs(value) >= limits.INT_BOUND:  # 0x... or 1:2:3 (base 60)
                    raise self.error(node, f"an integer of more than {limits.MAX_INT_DIGITS} digits",
                                     hint="write it as a float (1e120) or as a string (quote it)")
                return value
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
                raise self.error(knode, f"duplicate key {excerpt(key)} (first at line {first.line})",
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


def _compose(text: str) -> yaml.Node | None:
    """The document's node tree (libyaml's events when available, else pure Python).

    libyaml's syntax errors are terser than PyYAML's ("did not find expected
    key" where PyYAML names the token found), so a text libyaml rejects is
    parsed again in Python for its message: the cost of an error only.
    """
    try:
        return _parse_with(_Loader, text)
    except _LimitError:
        raise
    except yaml.MarkedYAMLError:
        if _Loader is _PyLoader:
            raise
        _parse_with(_PyLoader, text)  # raises the clearer error, in all but odd cases
        raise


def _parse_with(loader_class: type, text: str) -> yaml.Node | None:
    loader = loader_class(text)
    try:
        return loader.get_single_node()  # type: ignore[no-any-return]
    finally:
        loader.dispose()


# The characters YAML forbids in a stream (PyYAML's Reader.NON_PRINTABLE): found
# here first, so the error says line:col instead of PyYAML's "position 980".
_NON_PRINTABLE = re.compile("[^\x09\x0A\x0D\x20-\x7E\x85\xA0-\uD7FF\uE000-\uFFFD\U00010000-\U0010ffff]")


def position(text: str, offset: int) -> tuple[int, int]:
    """The 1-based (line, column) of character ``offset`` of ``text``."""
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


def load_yaml_text(text: str, file: str = "<string>", *, empty_ok: bool = True) -> Any:
    """Parse YAML (or JSON) text into plain positioned data.

    Unquoted list items holding a graph element with attributes (see
    :func:`quote_element_items`) are read as strings.

    Args:
        text: the YAML text.
        file: the name errors give.
        empty_ok: whether a text with no document (empty, or only comments)
            gives ``None``; if not, it is an error.

    Raises:
        YAMLSourceError: on a syntax error, a forbidden tag or character, a
            duplicate key, a recursive alias, or a limit of
            :mod:`clarc.dsr.limits` passed.
    """
    bad = _NON_PRINTABLE.search(text)
    if bad:
        line, col = position(text, bad.start())
        raise YAMLSourceError(f"character U+{ord(bad.group()):04X} is not allowed in a YAML file",
                              file=file, line=line, column=col,
                              hint="remove it; control characters (NUL, ...) cannot appear even in "
                                   "quoted strings: write \"\\x00\" escapes in a double-quoted string")
    text, auto_quoted = quote_element_items(text)
    try:
        root = _compose(text)
    except _LimitError as e:
        mark = e.problem_mark
        raise YAMLSourceError(str(e.problem), file=file, line=mark.line + 1 if mark else 0,
                              column=mark.column + 1 if mark else 0, hint=e.hint) from e
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line = mark.line + 1 if mark else 0
        col = mark.column + 1 if mark else 0
        # PyYAML's problem and context name the token only; str(e) would quote the line.
        problem = e.problem or e.context or "syntax error"
        raise YAMLSourceError(f"YAML syntax error: {problem}", file=file, line=line, column=col,
                              hint="check indentation, quotes and brackets around this position") from e
    except yaml.YAMLError as e:
        raise YAMLSourceError(f"YAML error: {type(e).__name__}", file=file) from e
    except RecursionError:  # cannot happen under MAX_DEPTH; kept so that no input gives a traceback
        raise YAMLSourceError("values nested too deeply", file=file,
                              hint=f"at most {limits.MAX_DEPTH} levels") from None
    if root is None:
        if not empty_ok:
            raise YAMLSourceError("the file is empty (no YAML document in it)", file=file, line=1,
                                  column=1, hint="write the document, e.g. a mapping 'key: value'")
        return None
    return _Builder(file, auto_quoted).build(root)


def read_source(path: str | Path) -> str:
    """A source file's text, at most :data:`~clarc.dsr.limits.MAX_FILE_BYTES` of UTF-8.

    Raises:
        YAMLSourceError: the file cannot be read, is too large, or is not UTF-8
            (at the line and column of the first bad byte).
    """
    try:
        with Path(path).open("rb") as f:
            # Read one byte past the limit: never more, whatever the file
            # (a pipe or /dev/zero has no size to ask for beforehand).
            data = f.read(limits.MAX_FILE_BYTES + 1)
    except OSError as e:
        raise YAMLSourceError(f"cannot read file: {e.strerror or type(e).__name__}",
                              file=str(path)) from None
    if len(data) > limits.MAX_FILE_BYTES:
        raise YAMLSourceError(f"the file is larger than {limits.MAX_FILE_BYTES:,} bytes",
                              file=str(path), hint="data files are hand-written; split this one")
    return decode_utf8(data, str(path))


def decode_utf8(data: bytes, file: str, first_line: int = 1) -> str:
    """``data`` as text, or an error at the line and column of its first bad byte.

    Raises:
        YAMLSourceError: ``data`` is not UTF-8.
    """
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        good = data[:e.start].decode("utf-8")
        line, col = position(good, len(good))
        raise YAMLSourceError(f"invalid UTF-8 (byte 0x{data[e.start]:02x})",
                              file=file, line=line + first_line - 1, column=col,
                              hint="save the file as UTF-8") from None


def load_yaml(path: str | Path) -> Any:
    """Read a YAML/JSON file into positioned data (see :func:`load_yaml_text`).

    Raises:
        YAMLSourceError: the file cannot be read or parsed, or is empty.
    """
    return load_yaml_text(read_source(path), str(path), empty_ok=False)
