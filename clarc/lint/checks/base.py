"""The shape of a check."""

from __future__ import annotations

import inspect
from typing import Iterator

from clarc.dsr.source import Mark
from clarc.lint.diagnostics import ERROR, Diagnostic

from clarc.lint.project import GrammarFile, LintContext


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

    def diag(self, mark: Mark | None, file: str, message: str, hint: str = "",
             severity: str | None = None) -> Diagnostic:
        return Diagnostic.at(mark, file, severity or self.severity, self.code, message, hint)

    @classmethod
    def doc(cls) -> str:
        return inspect.cleandoc(cls.__doc__ or "")

    def summary(self) -> str:
        """The first paragraph of the documentation, on one line."""
        return " ".join(self.doc().split("\n\n")[0].split())
