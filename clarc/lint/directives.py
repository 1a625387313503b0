"""Comments that turn checks off in a file: ``# clarc: disable=...`` and ``# noqa``.

::

    before: ["robot -lost-> person"]   # clarc: disable=C402          this line
    # clarc: disable-next-line=C401,unused-variable                   the next line
    # clarc: disable-file=C402                                        the whole file
    after: ["robot -found-> person"]   # noqa: C402                   this line (flake8's form)

A directive names checks by code (``C402``), by name (``never-enabled``)
or by a code prefix (``C4``); without ``=...`` it turns off every check
(``# clarc: disable``, ``# clarc: disable-file``, a bare ``# noqa``). A
reason may follow the codes after ``--``. Directives are read from the
file's comments: a ``#`` at the start of a line or after a space, outside
every scalar (a ``#`` in a block scalar or a quoted string is text).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from typing import Iterator

from clarc.dsr.source import quote_element_items
from clarc.lint.scalars import text_spans


KINDS = {"disable": "line", "disable-next-line": "next-line", "disable-file": "file"}

_HASH = re.compile(r"(?:^|(?<=\s))#")
_CANDIDATE = re.compile(r"#\s*(?:clarc\s*:|noqa\b)", re.I)
_CLARC = re.compile(r"#\s*clarc\s*:\s*(?P<kind>[A-Za-z_-]*)")
_EQUALS = re.compile(r"\s*=\s*")
_COMMA = re.compile(r"\s*,\s*")
_TOKEN = re.compile(r"[A-Za-z0-9_-]+")
_NOQA = re.compile(r"#\s*noqa\b(?P<colon>\s*:)?", re.I)
_NOQA_CODE = re.compile(r"[A-Za-z]+[0-9]+")
_NOQA_SEP = re.compile(r"[\s,]+")


@dataclass(frozen=True)
class Directive:
    """One disable comment.

    Attributes:
        kind: ``line``, ``next-line`` or ``file``.
        line: the line the comment is on (1-based).
        column: the column of its ``#``.
        codes: the selectors it names, each with its column; ``None``: every check.
        form: how it was written, ``clarc: disable-file`` or ``noqa``.
        alone: the comment is the whole line (a ``disable`` there covers only itself).
    """

    kind: str
    line: int
    column: int
    codes: tuple[tuple[str, int], ...] | None
    form: str
    alone: bool = False

    def covers(self, line: int) -> bool:
        """Whether the directive applies to a problem reported at ``line``."""
        if self.kind == "file":
            return True
        return line == (self.line + 1 if self.kind == "next-line" else self.line)


@dataclass(frozen=True)
class Malformed:
    """A comment that looks like a directive but cannot be read."""

    line: int
    column: int
    message: str
    hint: str


def parse(text: str) -> tuple[list[Directive], list[Malformed]]:
    """The directives of a file's text, and the comments that are not quite directives."""
    found: list[Directive] = []
    bad: list[Malformed] = []
    for lineno, line, start in comments(text):
        for h in _HASH.finditer(line, start):
            got = _clarc(line, h.start(), lineno, bad)
            if got is None:
                got = _noqa(line, h.start(), lineno)
            if got is not None:
                found.append(replace(got, alone=not line[:h.start()].strip()))
                break
    return found, bad


def comments(text: str) -> Iterator[tuple[int, str, int]]:
    """(line number, line, column of its ``#``) of each line whose comment may be a
    directive: only real YAML comments count, never a ``#`` inside a scalar (a block
    scalar, a quoted one over several lines). Where the YAML cannot be scanned
    (after a syntax error), each line is read on its own (:func:`comment_start`)."""
    lines = text.splitlines()
    candidates = [i for i, line in enumerate(lines) if _CANDIDATE.search(line)]
    if not candidates:
        return
    quoted, changed = quote_element_items(text)  # as the loader reads it: same lines
    spans, broken = text_spans(quoted)
    for i in candidates:
        line = lines[i]
        if i in changed or (broken is not None and i >= broken):
            start = comment_start(line)
        else:
            start = next((h.start() for h in _HASH.finditer(line)
                          if not any(a <= (i, h.start()) < b for a, b in spans)), None)
        if start is not None:
            yield i + 1, line, start


def comment_start(line: str) -> int | None:
    """Where the YAML comment of a line read on its own starts: the first ``#`` at the
    start or after a space that is not inside a quoted scalar (one that opens on this line)."""
    quote = ""
    previous = ""
    i = 0
    while i < len(line):
        ch = line[i]
        if quote:
            if ch == "\\" and quote == '"':
                i += 2
                continue
            if ch == quote:
                if quote == "'" and line.startswith("''", i):
                    i += 2
                    continue
                quote = ""
        elif ch in "\"'" and previous in ("", ":", "[", "{", ",", "-", "?"):
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1] in " \t"):
            return i
        if not ch.isspace():
            previous = ch
        i += 1
    return None


def _skip(line: str, pos: int) -> int:
    return len(line) - len(line[pos:].lstrip()) if pos < len(line) else pos


def _clarc(line: str, at: int, lineno: int, bad: list[Malformed]) -> Directive | None:
    m = _CLARC.match(line, at)
    if m is None:
        return None
    kind = m.group("kind")
    if kind not in KINDS:
        bad.append(Malformed(lineno, m.start("kind") + 1,
                             f"unknown directive {kind!r} in '{line[at:].strip()}'",
                             "write # clarc: disable=CODE (this line), disable-next-line=CODE "
                             "(the next) or disable-file=CODE (the whole file)"))
        return None
    form = f"clarc: {kind}"
    eq = _EQUALS.match(line, m.end())
    if eq is None:
        rest = line[m.end():].strip()
        if rest and not rest.startswith(("--", "#")):
            bad.append(Malformed(lineno, _skip(line, m.end()) + 1,
                                 f"unexpected {rest!r} after '# clarc: {kind}'",
                                 f"name the checks after '=': # clarc: {kind}=C401,C102"))
            return None
        return Directive(KINDS[kind], lineno, at + 1, None, form)
    codes = _list(line, eq.end(), _TOKEN)
    pos = codes[-1][2] if codes else eq.end()
    if not codes:
        bad.append(Malformed(lineno, pos + 1, f"'# clarc: {kind}=' names no check",
                             f"name the checks, # clarc: {kind}=C401,C102, or drop '=' to turn "
                             "off every check"))
        return None
    rest = line[pos:].strip()
    if rest and not rest.startswith(("--", "#")):
        bad.append(Malformed(lineno, _skip(line, pos) + 1,
                             f"unexpected {rest!r} after the codes of '# clarc: {kind}'",
                             "separate the codes with commas, and write a reason after ' -- '"))
    return Directive(KINDS[kind], lineno, at + 1, tuple((c, col) for c, col, _ in codes), form)


def _list(line: str, pos: int, token: re.Pattern[str],
          separator: re.Pattern[str] = _COMMA) -> list[tuple[str, int, int]]:
    """Separated tokens from ``pos``: (token, 1-based column, end)."""
    out: list[tuple[str, int, int]] = []
    while True:
        t = token.match(line, _skip(line, pos))
        if t is None:
            return out
        out.append((t.group(), t.start() + 1, t.end()))
        sep = separator.match(line, t.end())
        if sep is None:
            return out
        pos = sep.end()


def _noqa(line: str, at: int, lineno: int) -> Directive | None:
    m = _NOQA.match(line, at)
    if m is None:
        return None
    codes = _list(line, m.end(), _NOQA_CODE, _NOQA_SEP) if m.group("colon") else []
    return Directive("line", lineno, at + 1, tuple((c, col) for c, col, _ in codes) or None, "noqa")
