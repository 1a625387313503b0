"""Where a report goes: standard output, or a file written whole or not at
all (:func:`clarc.files.write_atomic`)."""

from __future__ import annotations

from typing import Callable, Iterable

from clarc.files import write_atomic
from clarc.lint.diagnostics import FORMATS as _PLAIN, Diagnostic
from clarc.lint.sarif import format_sarif

Formatter = Callable[[Iterable[Diagnostic]], str]

FORMATS: dict[str, Formatter] = {**_PLAIN, "sarif": format_sarif}
"""``clarc lint --format``: text, json, github (workflow annotations), sarif."""

__all__ = ["FORMATS", "Formatter", "write_atomic"]
