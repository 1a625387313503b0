"""One diagnostic type and its formats (text, json, github)."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from typing import Iterable

from clarc.dsr.source import Mark

ERROR, WARNING = "error", "warning"


@dataclass(frozen=True, order=True)
class Diagnostic:
    file: str
    line: int
    column: int
    severity: str
    code: str
    message: str
    hint: str = ""

    @classmethod
    def at(cls, mark: Mark | None, file: str, severity: str, code: str, message: str,
           hint: str = "") -> "Diagnostic":
        return cls(mark.file if mark else file, mark.line if mark else 1,
                   mark.column if mark else 1, severity, code, message, hint)


def format_text(diags: Iterable[Diagnostic]) -> str:
    lines = []
    for d in diags:
        lines.append(f"{d.file}:{d.line}:{d.column}: {d.code} {d.severity}: {d.message}")
        if d.hint:
            lines.append(f"    hint: {d.hint}")
    return "\n".join(lines) + ("\n" if lines else "")


def format_json(diags: Iterable[Diagnostic]) -> str:
    return json.dumps([asdict(d) for d in diags], indent=2, ensure_ascii=False) + "\n"


def _gh_escape(text: str, prop: bool = False) -> str:
    text = text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")
    if prop:
        text = text.replace(":", "%3A").replace(",", "%2C")
    return text


def format_github(diags: Iterable[Diagnostic]) -> str:
    """GitHub Actions workflow commands (annotations on the pull request)."""
    lines = []
    for d in diags:
        level = "error" if d.severity == ERROR else "warning"
        message = d.message + (f" (hint: {d.hint})" if d.hint else "")
        lines.append(f"::{level} file={_gh_escape(d.file, True)},line={d.line},col={d.column},"
                     f"title={_gh_escape(d.code, True)}::{_gh_escape(message)}")
    return "\n".join(lines) + ("\n" if lines else "")


FORMATS = {"text": format_text, "json": format_json, "github": format_github}
