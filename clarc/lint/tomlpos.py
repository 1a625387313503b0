"""Where a key or a value stands in a TOML file.

:mod:`tomllib` gives the data but no positions, so a message about a setting
in ``pyproject.toml`` finds its line and column in the text: table headers
(``[tool.clarc.lint]``), dotted keys (``lint.select = ...``) and one-line
inline tables (``severity = {C401 = "error"}``) are followed; a multi-line
array is searched for the value asked about.

>>> text = '[tool.clarc.lint]\\nselect = ["C1", "C9"]\\nseverity = {C401 = "fatal"}\\n'
>>> locate(text, ("tool", "clarc", "lint", "select"), value="C9")
(2, 17)
>>> locate(text, ("tool", "clarc", "lint", "severity", "C401"))
(3, 13)
"""

from __future__ import annotations

import re
import tomllib
from typing import Sequence

_KEY = re.compile(r"""[A-Za-z0-9_-]+|"(?:[^"\\\n]|\\.)*"|'[^'\n]*'""")
_SPACE = re.compile(r"[ \t]*")
_HEADER = re.compile(r"^\s*\[\[?\s*[A-Za-z0-9_\"'-][^\]]*\]\]?\s*(#.*)?$")


def _unquote(token: str) -> str:
    if token[:1] in ("'", '"'):
        try:
            return str(tomllib.loads(f"k = {token}")["k"])
        except tomllib.TOMLDecodeError:
            return token[1:-1]
    return token


def _dotted(line: str, pos: int) -> tuple[list[tuple[str, int]], int] | None:
    """The dotted key at ``pos``: its parts with their 0-based columns, and the end."""
    parts: list[tuple[str, int]] = []
    while True:
        pos = _SPACE.match(line, pos).end()  # type: ignore[union-attr]
        m = _KEY.match(line, pos)
        if m is None:
            return None
        parts.append((_unquote(m.group()), m.start()))
        pos = _SPACE.match(line, m.end()).end()  # type: ignore[union-attr]
        if not line.startswith(".", pos):
            return parts, pos
        pos += 1


def _skip_value(line: str, pos: int) -> int:
    """The end of the inline value at ``pos`` (a string, an array or a scalar)."""
    depth = 0
    while pos < len(line):
        ch = line[pos]
        if ch in "\"'":
            end = line.find(ch, pos + 1)
            while ch == '"' and end > 0 and line[end - 1] == "\\":
                end = line.find(ch, end + 1)
            pos = len(line) if end < 0 else end + 1
            continue
        if ch in "[{":
            depth += 1
        elif ch in "]}":
            if depth == 0:
                return pos
            depth -= 1
        elif ch == "," and depth == 0:
            return pos
        pos += 1
    return pos


class _Finder:
    def __init__(self, text: str) -> None:
        self.lines = text.splitlines()
        self.found: dict[tuple[str, ...], tuple[int, int]] = {}

    def see(self, path: tuple[str, ...], line: int, column: int) -> None:
        self.found.setdefault(path, (line, column + 1))

    def inline_table(self, line: str, pos: int, prefix: tuple[str, ...], lineno: int) -> int:
        """Record the keys of the inline table opened just before ``pos``; the end of it."""
        while pos < len(line):
            pos = _SPACE.match(line, pos).end()  # type: ignore[union-attr]
            if line.startswith("}", pos):
                return pos + 1
            if line.startswith(",", pos):
                pos += 1
                continue
            key = _dotted(line, pos)
            if key is None or not line.startswith("=", key[1]):
                return len(line)
            parts, pos = key
            for i, (_, col) in enumerate(parts):
                self.see(prefix + tuple(p for p, _ in parts[:i + 1]), lineno, col)
            pos = _SPACE.match(line, pos + 1).end()  # type: ignore[union-attr]
            if line.startswith("{", pos):
                pos = self.inline_table(line, pos + 1, prefix + tuple(p for p, _ in parts), lineno)
            else:
                pos = _skip_value(line, pos)
        return pos

    def scan(self) -> None:
        table: tuple[str, ...] = ()
        for lineno, line in enumerate(self.lines, 1):
            start = _SPACE.match(line).end()  # type: ignore[union-attr]
            if line.startswith("[", start):
                opening = 2 if line.startswith("[[", start) else 1
                key = _dotted(line, start + opening)
                if key is not None:
                    table = tuple(p for p, _ in key[0])
                    for i, (_, col) in enumerate(key[0]):
                        self.see(table[:i + 1], lineno, col)
                continue
            key = _dotted(line, start)
            if key is None or not line.startswith("=", key[1]):
                continue
            parts, pos = key
            path = table + tuple(p for p, _ in parts)
            for i, (_, col) in enumerate(parts):
                self.see(table + tuple(p for p, _ in parts[:i + 1]), lineno, col)
            pos = _SPACE.match(line, pos + 1).end()  # type: ignore[union-attr]
            if line.startswith("{", pos):
                self.inline_table(line, pos + 1, path, lineno)


def locate(text: str, keys: Sequence[str], value: str | None = None) -> tuple[int, int]:
    """1-based ``(line, column)`` of the key ``keys`` (its path from the top of
    the document), or of the string ``value`` written after it; the nearest
    enclosing key or table when that is not found, ``(1, 1)`` at worst."""
    finder = _Finder(text)
    finder.scan()
    path = tuple(keys)
    while path and path not in finder.found:
        path = path[:-1]
    if not path:
        return (1, 1)
    line, column = finder.found[path]
    if value is not None and path == tuple(keys):
        quoted = re.compile("|".join(re.escape(q + value + q) for q in ('"', "'")))
        first = finder.lines[line - 1]
        m = quoted.search(first, column)
        if m is not None:
            return (line, m.start() + 1)
        for i, later in enumerate(finder.lines[line:], line + 1):
            if _HEADER.match(later) or (_KEY.match(later.strip()) and "=" in later.split("#")[0]):
                break  # the next key or table: the value is not written out as a string
            m = quoted.search(later)
            if m is not None:
                return (i, m.start() + 1)
    return (line, column)
