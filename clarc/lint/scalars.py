"""Where a YAML file's scalars are, and where each character of a scalar's value is written.

A guard is parsed from its scalar's *value*, so the offsets the guard parser
and the checks know are offsets into that value. Folding (``>``, and plain
or quoted scalars over several lines), escapes (``\\"``, ``\\u00e9``,
``''``) and a block scalar's header and indentation make the value differ
from the file's text. :func:`value_mark` maps an offset back to the file by
walking the scalar's source: each character of the value that is not white
space comes from one character, or one escape, of the source, in order;
white space is what folding changes, so it is not counted.

The positions come from PyYAML's scanner (the marks of its scalar tokens).
Comments are not tokens: :func:`text_spans` tells
:mod:`clarc.lint.directives` where a ``#`` is the text of a scalar rather
than a comment.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import yaml

from clarc.dsr.errors import YAMLSourceError
from clarc.dsr.source import Mark, position, quote_element_items, read_source

try:  # libyaml's scanner when PyYAML was built with it; the marks are the same
    _SCANNER: type = yaml.CSafeLoader
except AttributeError:  # pragma: no cover -- PyYAML without libyaml
    _SCANNER = yaml.SafeLoader

_ESCAPES = yaml.scanner.Scanner.ESCAPE_REPLACEMENTS
_HEX_ESCAPES = yaml.scanner.Scanner.ESCAPE_CODES
_BREAKS = "\r\n\x85\u2028\u2029"


@dataclass(frozen=True)
class Scalar:
    """A scalar token: its style (``""`` plain, ``'``, ``"``, ``|``, ``>``), where it
    is (indices into the text, and the 0-based line and column of its start) and its value."""

    style: str
    start: int
    end: int
    line: int
    column: int
    end_line: int
    end_column: int
    value: str

    @property
    def block(self) -> bool:
        return self.style in ("|", ">")


def scalars(text: str) -> tuple[list[Scalar], int | None]:
    """The scalar tokens of ``text``, in order, and the 0-based line from which
    the text could not be scanned (None: all of it was)."""
    out: list[Scalar] = []
    loader = _SCANNER(text)
    try:
        while loader.check_token():
            tok = loader.get_token()
            if isinstance(tok, yaml.ScalarToken):
                s, e = tok.start_mark, tok.end_mark
                out.append(Scalar(tok.style or "", s.index, e.index, s.line, s.column, e.line,
                                  e.column, tok.value))
    except yaml.MarkedYAMLError as err:
        marks = [m.line for m in (err.problem_mark, err.context_mark) if m is not None]
        return out, min(marks, default=0)
    except yaml.YAMLError:
        return out, 0
    finally:
        loader.dispose()
    return out, None


def text_spans(text: str) -> tuple[list[tuple[tuple[int, int], tuple[int, int]]], int | None]:
    """Where a ``#`` would be the text of a scalar, not a comment: ((line, column), (line,
    column)) from the start of a scalar's text to its end, 0-based, for the scalars that
    hold a ``#`` (a block scalar's text starts on the line after its header, which can
    hold a comment); and the line from which the text could not be scanned (None: all)."""
    found, broken = scalars(text)
    spans = []
    for s in found:
        if "#" not in text[s.start:s.end]:
            continue
        start = (s.line + 1, 0) if s.block else (s.line, s.column)
        spans.append((start, (s.end_line, s.end_column)))
    return spans, broken


def _units(text: str, s: Scalar) -> Iterator[tuple[int, int, str]]:
    """(start, end, character made) for each piece of a scalar's source, in order: a
    character, or an escape of a quoted scalar ("" for an escaped line break)."""
    i, end = s.start, s.end
    if s.block:
        while i < end and text[i] not in _BREAKS:  # the header: indicators and a comment
            i += 1
    elif s.style:
        i, end = i + 1, end - 1  # inside the quotes
    while i < end:
        ch = text[i]
        if s.style == "'" and text.startswith("''", i):
            yield i, i + 2, "'"
            i += 2
        elif s.style == '"' and ch == "\\" and i + 1 < end:
            code = text[i + 1]
            if code in _HEX_ESCAPES:
                n = _HEX_ESCAPES[code]
                try:
                    made = chr(int(text[i + 2:i + 2 + n], 16))
                except ValueError:
                    made = "\\"
                yield i, i + 2 + n, made
                i += 2 + n
            elif code in _ESCAPES:
                yield i, i + 2, _ESCAPES[code]
                i += 2
            else:  # an escaped line break: the break and the next line's indentation vanish
                yield i, i + 1, ""
                i += 1
        else:
            yield i, i + 1, ch
            i += 1


def source_index(text: str, s: Scalar, offset: int) -> int | None:
    """The index in ``text`` of character ``offset`` of the scalar's value (for white
    space or the value's end: just past the character before it); None when the source
    does not give the value (then the caller keeps what it had)."""
    source = [(a, b, ch) for a, b, ch in _units(text, s) if ch and not ch.isspace()]
    value = s.value
    kept = [k for k, ch in enumerate(value) if not ch.isspace()]
    if len(source) != len(kept) or any(source[n][2] != value[k] for n, k in enumerate(kept)):
        return None
    if not kept:
        return s.start
    n = sum(1 for k in kept if k < offset)  # the non-blank characters before offset
    if 0 <= offset < len(value) and not value[offset].isspace():
        return source[n][0]
    return source[n - 1][1] if n else source[0][0]


def find_scalar(found: list[Scalar], mark: Mark, value: str) -> Scalar | None:
    """The scalar whose value ``value`` starts at ``mark``: at its first character, or past
    the opening quote of a quoted one (as :class:`clarc.dsr.source.PosDict` marks values)."""
    line, column = mark.line - 1, mark.column - 1
    for s in found:
        if s.line == line and s.value == value and \
                (s.column == column or (s.style in ("'", '"') and s.column == column - 1)):
            return s
    return None


def naive_mark(mark: Mark, value: str, offset: int) -> Mark:
    """Where the grammar's guard parser puts offset ``offset`` of ``value`` written at
    ``mark``: the value's lines laid out from the mark (right for a one-line plain or
    quoted scalar without escapes)."""
    before = value[:offset]
    lines = before.count("\n")
    column = mark.column + offset if not lines else offset - before.rfind("\n")
    return Mark(mark.file, mark.line + lines, column)


def naive_offset(mark: Mark, value: str, line: int, column: int) -> int | None:
    """The offset :func:`naive_mark` puts at ``line:column`` (None: none does)."""
    n = line - mark.line
    if n < 0 or n > value.count("\n"):
        return None
    if n == 0:
        offset = column - mark.column
        first = value.find("\n")
        limit = len(value) if first < 0 else first
    else:
        start = -1
        for _ in range(n):
            start = value.index("\n", start + 1)
        offset = start + column
        nxt = value.find("\n", start + 1)
        limit = len(value) if nxt < 0 else nxt
    return offset if 0 <= offset <= limit else None


class SourceText:
    """A file's text and its scalars, read once, to place offsets of scalar values."""

    def __init__(self, file: str) -> None:
        self.file = file
        try:
            original = read_source(file)
        except YAMLSourceError:
            original = None
        # The text the loader parses (element items quoted: same lines, same marks).
        self.text = quote_element_items(original)[0] if original is not None else None
        self._scalars: list[Scalar] | None = None

    @property
    def scalars(self) -> list[Scalar]:
        if self._scalars is None:
            self._scalars = scalars(self.text)[0] if self.text is not None else []
        return self._scalars

    def mark(self, mark: Mark, value: str, offset: int) -> Mark:
        """The position in the file of character ``offset`` of ``value``, the scalar at ``mark``
        (where the guard parser would put it when the file does not give the scalar)."""
        s = find_scalar(self.scalars, mark, value)
        if self.text is None or s is None:
            return naive_mark(mark, value, offset)
        index = source_index(self.text, s, offset)
        if index is None:
            return naive_mark(mark, value, offset)
        line, column = position(self.text, index)
        return Mark(mark.file, line, column)


def value_mark(mark: Mark | None, value: str, offset: int) -> Mark | None:
    """Where character ``offset`` of ``value`` -- the scalar whose value starts at ``mark``,
    such as a rule's ``where`` -- is written in its file."""
    if mark is None:
        return None
    if not Path(mark.file).is_file():
        return naive_mark(mark, value, offset)
    return SourceText(mark.file).mark(mark, value, offset)
