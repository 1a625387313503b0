"""``[tool.clarc.lint]``: which checks run where, and how severe they are.

Read from the nearest ``pyproject.toml`` with a ``[tool.clarc]`` table above
a linted file (the one that names the ontology)::

    [tool.clarc.lint]
    select = ["C"]                  # codes, names or code prefixes; default: every check
    ignore = ["C102"]               # taken away from select
    severity = {C402 = "error", C1 = "warning"}     # per code or prefix

    [tool.clarc.lint.per-file-ignores]
    "grammars/experimental/*.yaml" = ["C402"]       # globs relative to pyproject.toml
    "legacy" = ["C3", "unused-variable"]            # a folder: every file under it

Every key and value is checked: a mistake is a :class:`LintConfigError`
naming ``pyproject.toml:line:col`` (``clarc lint`` exits 2).
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from clarc.dsr.errors import YAMLSourceError
from clarc.dsr.ontology import did_you_mean
from clarc.dsr.source import decode_utf8
from clarc.errors import SourceError
from clarc.lint.selection import is_known, unknown_message
from clarc.lint.tomlpos import locate

KEYS = ("ignore", "per-file-ignores", "select", "severity")
SEVERITIES = ("error", "warning")
TABLE = ("tool", "clarc", "lint")


class LintConfigError(SourceError):
    """The ``[tool.clarc.lint]`` table (or the ``pyproject.toml`` holding it) is wrong."""


@dataclass(frozen=True)
class PathRule:
    """One ``per-file-ignores`` entry: the files a glob matches and the checks off there."""

    glob: str
    ignore: tuple[str, ...]
    pattern: re.Pattern[str] = field(compare=False, repr=False)

    def matches(self, relative: str) -> bool:
        return self.pattern.fullmatch(relative) is not None


@dataclass(frozen=True)
class LintConfig:
    """The lint settings of one project (empty when it has none).

    Attributes:
        source: the ``pyproject.toml`` they come from, or None.
        select: the selectors of ``select`` (None: every check).
        ignore: the selectors of ``ignore``.
        severity: ``(selector, "error" | "warning")`` pairs.
        per_file: the ``per-file-ignores`` entries.
    """

    source: Path | None = None
    select: tuple[str, ...] | None = None
    ignore: tuple[str, ...] = ()
    severity: tuple[tuple[str, str], ...] = ()
    per_file: tuple[PathRule, ...] = ()

    @property
    def root(self) -> Path | None:
        """The folder the ``per-file-ignores`` globs are relative to."""
        return self.source.parent if self.source is not None else None

    def ignored_here(self, file: str | Path) -> tuple[str, ...]:
        """The selectors ``per-file-ignores`` turns off for ``file``."""
        if not self.per_file:
            return ()
        path = Path(file).resolve()
        try:
            relative = path.relative_to(self.root.resolve()).as_posix() if self.root else path.as_posix()
        except ValueError:
            relative = path.as_posix()
        return tuple(s for rule in self.per_file if rule.matches(relative) for s in rule.ignore)


def glob_pattern(glob: str) -> re.Pattern[str]:
    """A regular expression for a glob over ``/``-separated relative paths.

    ``*`` is any characters but ``/``, ``**`` any folders, ``?`` one
    character, ``[...]`` a class; a glob without ``/`` matches a file's name
    in any folder; a glob matching a folder matches every file under it.

    >>> bool(glob_pattern("grammars/*.yaml").fullmatch("grammars/speech.yaml"))
    True
    >>> bool(glob_pattern("grammars/*.yaml").fullmatch("grammars/old/speech.yaml"))
    False
    >>> bool(glob_pattern("*.test.yaml").fullmatch("grammars/tests/speech.test.yaml"))
    True
    >>> bool(glob_pattern("grammars/**/x.yaml").fullmatch("grammars/a/b/x.yaml"))
    True

    Raises:
        ValueError: a ``[`` that is never closed, or a class such as ``[z-a]``.
    """
    text = glob[2:] if glob.startswith("./") else glob
    text = text.rstrip("/")
    out = [] if "/" in text else ["(?:.*/)?"]
    i = 0
    while i < len(text):
        ch = text[i]
        if text.startswith("**/", i):
            out.append("(?:.*/)?")
            i += 3
            continue
        if text.startswith("**", i):
            out.append(".*")
            i += 2
            continue
        if ch == "*":
            out.append("[^/]*")
        elif ch == "?":
            out.append("[^/]")
        elif ch == "[":
            end = text.find("]", i + 2)  # a ']' right after '[' (or '[!') is in the class
            if text.startswith("[!]", i):
                end = text.find("]", i + 3)
            if end < 0:
                raise ValueError(f"the '[' at character {i + 1} opens a class that is never closed")
            body = text[i + 1:end]
            body = body.replace("\\", "\\\\").replace("[", "\\[")
            out.append("[" + ("^" + body[1:] if body.startswith("!") else body) + "]")
            i = end + 1
            continue
        else:
            out.append(re.escape(ch))
        i += 1
    try:
        return re.compile("".join(out) + "(?:/.*)?")
    except re.error as e:  # a class such as [z-a]
        raise ValueError(f"a class that matches nothing ({e.msg})") from None


def find_pyproject(start: str | Path) -> tuple[Path, str, dict[str, Any]] | None:
    """The nearest ``pyproject.toml`` with ``[tool.clarc]`` above ``start``: its
    path, text and that table (as :func:`clarc.dsr.ontology.project_table`
    finds it, except that a file that mentions ``tool.clarc`` but is not
    valid TOML is an error instead of being passed over)."""
    here = Path(start).resolve()
    if here.is_file() or not here.exists():
        here = here.parent
    for folder in (here, *here.parents):
        candidate = folder / "pyproject.toml"
        if not candidate.is_file():
            continue
        try:
            raw = candidate.read_bytes()
        except OSError:
            continue
        try:
            text = decode_utf8(raw, str(candidate))
        except YAMLSourceError as e:
            if b"tool.clarc" not in raw:
                continue
            # TOML is UTF-8: the file is not TOML, as when it does not parse.
            raise LintConfigError(f"not valid TOML: {e.message}", file=str(candidate), line=e.line,
                                  column=e.column,
                                  hint="save the file as UTF-8: clarc reads its [tool.clarc] table") from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            if "tool.clarc" not in text:
                continue
            line, column = _toml_error_position(str(e), text)
            message = re.sub(r"\s*\(at (line \d+, column \d+|end of document)\)", "", str(e))
            raise LintConfigError(f"not valid TOML: {message}", file=str(candidate), line=line,
                                  column=column,
                                  hint="fix the file: clarc reads its [tool.clarc] table") from e
        tool = data.get("tool")
        table = tool.get("clarc") if isinstance(tool, dict) else None
        if isinstance(table, dict):
            return candidate, text, table
    return None


def _toml_error_position(message: str, text: str) -> tuple[int, int]:
    m = re.search(r"\(at line (\d+), column (\d+)\)", message)
    if m:
        return int(m.group(1)), int(m.group(2))
    lines = text.splitlines() or [""]
    return len(lines), len(lines[-1]) + 1  # "at end of document"


def load_config(start: str | Path) -> LintConfig:
    """The lint settings for a file (or folder) ``start``.

    Raises:
        LintConfigError: an unknown key, an unknown check, a bad severity or a
            value of the wrong kind, with its position in ``pyproject.toml``.
    """
    found = find_pyproject(start)
    if found is None:
        return LintConfig()
    pyproject, text, table = found
    if "lint" not in table:
        return LintConfig(pyproject)
    return _Reader(pyproject, text).read(table["lint"])


class _Reader:
    def __init__(self, path: Path, text: str) -> None:
        self.path = path
        self.text = text

    def error(self, keys: tuple[str, ...], message: str, hint: str = "",
              value: str | None = None) -> LintConfigError:
        line, column = locate(self.text, TABLE + keys, value)
        return LintConfigError(f"[tool.clarc.lint] {message}", file=str(self.path), line=line,
                               column=column, hint=hint)

    def read(self, lint: Any) -> LintConfig:
        if not isinstance(lint, dict):
            line, column = locate(self.text, TABLE)
            raise LintConfigError(f"[tool.clarc] lint must be a table, not {_kind(lint)}",
                                  file=str(self.path), line=line, column=column,
                                  hint='write it as a table: [tool.clarc.lint] with select = ["C"], '
                                       'ignore = [...]')
        for key in lint:
            if key not in KEYS:
                raise self.error((key,), f"unknown key {key!r}{did_you_mean(key, KEYS)}",
                                 f"the keys are: {', '.join(KEYS)}")
        select = self.codes(("select",), lint["select"]) if "select" in lint else None
        ignore = self.codes(("ignore",), lint["ignore"]) if "ignore" in lint else ()
        severity = self.severity(lint["severity"]) if "severity" in lint else ()
        per_file = self.per_file(lint["per-file-ignores"]) if "per-file-ignores" in lint else ()
        return LintConfig(self.path, select, ignore, severity, per_file)

    def codes(self, keys: tuple[str, ...], value: Any) -> tuple[str, ...]:
        """A list of selectors, at ``keys`` (``("select",)``, ``("per-file-ignores", glob)``)."""
        label = keys[0] if len(keys) == 1 else f"{keys[0]} {keys[1]!r}"
        if not isinstance(value, list):
            key = keys[0] if len(keys) == 1 else repr(keys[1])
            raise self.error(keys, f"{label} must be a list of checks, not {_kind(value)}",
                             f'e.g. {key} = ["C102", "C4"]')
        for item in value:
            if not isinstance(item, str):
                raise self.error(keys, f"{label}: {item!r} is not a check (a code, name or code prefix)",
                                 'write the checks as strings: ["C102", "never-enabled", "C4"]')
            if not is_known(item):
                raise self.error(keys, f"{label}: {unknown_message(item)}", "see clarc lint --list",
                                 value=item)
        return tuple(value)

    def severity(self, value: Any) -> tuple[tuple[str, str], ...]:
        if not isinstance(value, dict):
            raise self.error(("severity",),
                             f"severity must be a table of check = severity, not {_kind(value)}",
                             'e.g. severity = {C402 = "error", C102 = "warning"}')
        out = []
        for code, level in value.items():
            if not is_known(code):
                raise self.error(("severity", code), f"severity: {unknown_message(code)}",
                                 "see clarc lint --list")
            if level not in SEVERITIES:
                shown = repr(level) if isinstance(level, str) else _kind(level)
                raise self.error(("severity", code), f"severity of {code}: {shown} is not a severity",
                                 'use "error" or "warning" (or ignore = [...] to turn it off)',
                                 value=level if isinstance(level, str) else None)
            out.append((code, level))
        return tuple(out)

    def per_file(self, value: Any) -> tuple[PathRule, ...]:
        if not isinstance(value, dict):
            raise self.error(("per-file-ignores",),
                             f"per-file-ignores must be a table of glob = [checks], not {_kind(value)}",
                             '[tool.clarc.lint.per-file-ignores]\n"grammars/experimental/*.yaml" = ["C402"]')
        out = []
        for glob, codes in value.items():
            if not glob.strip():
                raise self.error(("per-file-ignores", glob),
                                 "per-file-ignores: an empty glob matches no file",
                                 'e.g. "grammars/experimental/*.yaml" = ["C402"]')
            try:
                pattern = glob_pattern(glob)
            except ValueError as e:
                hint = ("close the class, as in \"grammars/[ab]*.yaml\", or write [[] for a '[' itself"
                        if "never closed" in str(e) else "write a range low to high, as in [a-z]")
                raise self.error(("per-file-ignores", glob), f"per-file-ignores: glob {glob!r}: {e}",
                                 hint) from None
            out.append(PathRule(glob, self.codes(("per-file-ignores", glob), codes), pattern))
        return tuple(out)


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    return {str: "a string", int: "a number", float: "a number", list: "a list",
            dict: "a table"}.get(type(value), type(value).__name__)
