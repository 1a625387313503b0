"""The shape of a check."""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import Iterator

from clarc.dsr.source import Mark
from clarc.lint.diagnostics import ERROR, Diagnostic

from clarc.lint.project import GrammarFile, LintContext, RuleTests


def file_line(mark: Mark | None) -> str:
    """``file:line`` of a mark, the file relative to the working folder when inside it."""
    if mark is None:
        return "?"
    path = Path(mark.file)
    try:
        shown = str(path.resolve().relative_to(Path.cwd().resolve())) if path.is_absolute() else mark.file
    except ValueError:
        shown = mark.file
    return f"{shown}:{mark.line}"


class Check:
    """A lint check. Its docstring is its documentation (``--explain``)."""

    code = "C000"
    name = "check"
    severity = ERROR
    scope = "grammar"  # "grammar": once per linted grammar; "project": once per run

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        return iter(())

    def check_project(self, ctx: "LintContext") -> Iterator[Diagnostic]:
        return iter(())

    def check_tests(self, ctx: "LintContext", rt: "RuleTests") -> Iterator[Diagnostic]:
        """What the check finds in a rule-test file: its expectations and inline snapshots."""
        return iter(())

    def diag(self, mark: Mark | None, file: str, message: str, hint: str = "",
             severity: str | None = None) -> Diagnostic:
        return Diagnostic.at(mark, file, severity or self.severity, self.code, message, hint)

    @classmethod
    def doc(cls) -> str:
        return inspect.cleandoc(cls.__doc__ or "")

    def summary(self) -> str:
        """The first paragraph of the documentation, on one line."""
        return " ".join(self.doc().split("\n\n")[0].split())


class GrammarAndTestsCheck(Check):
    """A check of grammars that also looks at the rule-test files being linted:
    :meth:`check_rules` on a grammar, :meth:`check_tests` on a ``*.test.yaml``."""

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        if gf.tests is not None:
            return self.check_tests(ctx, gf.tests)
        return self.check_rules(ctx, gf)

    def check_rules(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        return iter(())
