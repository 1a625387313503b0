"""Running the checks over a lint context."""

from __future__ import annotations

import re
from pathlib import Path

from clarc.lint.checks import REGISTRY
from clarc.lint.checks.base import Check
from clarc.lint.diagnostics import Diagnostic
from clarc.lint.project import LintContext


def selected(select: list[str] | None, ignore: list[str] | None) -> list[Check]:
    def hit(c: Check, names: list[str]) -> bool:
        return any(n in (c.code, c.name) or (len(n) < 4 and c.code.startswith(n)) for n in names)
    checks = [c for c in REGISTRY if not select or hit(c, select)]
    return [c for c in checks if not ignore or not hit(c, ignore)]


_NOQA = re.compile(r"#\s*noqa(?::\s*(?P<codes>[A-Za-z0-9_,\s-]+))?", re.I)


def suppressed(d: Diagnostic, lines: dict[str, list[str]]) -> bool:
    """``# noqa`` (everything) or ``# noqa: C401, C102`` on the diagnostic's line."""
    if d.file not in lines:
        try:
            lines[d.file] = Path(d.file).read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError):
            lines[d.file] = []
    text = lines[d.file]
    if not 0 < d.line <= len(text):
        return False
    m = _NOQA.search(text[d.line - 1])
    if m is None:
        return False
    codes = m.group("codes")
    if not codes:
        return True
    names = {c.strip() for c in re.split(r"[,\s]+", codes) if c.strip()}
    return d.code in names


def lint(ctx: LintContext, checks: list[Check]) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    for check in checks:
        if check.scope == "project":
            out.extend(check.check_project(ctx))
        else:
            for gf in ctx.grammars:
                out.extend(check.check_grammar(ctx, gf))
    lines: dict[str, list[str]] = {}
    return sorted(d for d in set(out) if not suppressed(d, lines))
