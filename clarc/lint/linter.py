"""Running the checks over a lint context."""

from __future__ import annotations

from clarc.lint.checks import REGISTRY
from clarc.lint.checks.base import Check
from clarc.lint.diagnostics import Diagnostic
from clarc.lint.project import LintContext


def selected(select: list[str] | None, ignore: list[str] | None) -> list[Check]:
    def hit(c: Check, names: list[str]) -> bool:
        return any(n in (c.code, c.name) or (len(n) < 4 and c.code.startswith(n)) for n in names)
    checks = [c for c in REGISTRY if not select or hit(c, select)]
    return [c for c in checks if not ignore or not hit(c, ignore)]


def lint(ctx: LintContext, checks: list[Check]) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    for check in checks:
        if check.scope == "project":
            out.extend(check.check_project(ctx))
        else:
            for gf in ctx.grammars:
                out.extend(check.check_grammar(ctx, gf))
    return sorted(set(out))
