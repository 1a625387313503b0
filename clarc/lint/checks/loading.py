"""Checks the grammar loader performs while reading a file.

The loader (``clarc.grammar.loader``) finds these problems as it builds the
rule model; each check here reports the loader's findings of its kind.
"""

from __future__ import annotations

import re
from dataclasses import replace
from functools import partial
from typing import Iterator

from clarc.dsr.source import Mark
from clarc.errors import GrammarError
from clarc.grammar import expr as expr_mod
from clarc.lint.checks.base import Check
from clarc.lint.diagnostics import Diagnostic
from clarc.lint.project import GrammarFile, LintContext
from clarc.lint.scalars import SourceText, naive_offset


class _LoaderCheck(Check):
    kind = ""

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        for e in gf.errors:
            if getattr(e, "code", "schema") == self.kind:
                yield Diagnostic(e.file, e.line or 1, e.column or 1, self.severity, self.code,
                                 e.message, e.hint)


class YamlSyntax(_LoaderCheck):
    """The file is not well-formed YAML, or uses a tag that would build objects.

    Passing::

        during: ["robot -is-> speaking"]

    Failing::

        during: ["robot -is-> speaking"    # the list is never closed
        match: !!python/object/apply:os.system ["ls"]
    """

    code, name, kind = "C001", "yaml-syntax", "yaml-syntax"


class Schema(_LoaderCheck):
    """Unknown or missing keys, and values of the wrong kind.

    Unknown keys come with a "did you mean" hint.

    Passing::

        - name: start_speaking
          before: ["robot -is_not-> speaking"]

    Failing::

        - name: start_speaking
          befor: ["robot -is_not-> speaking"]     # did you mean 'before'?
          priority: high                          # must be an integer
    """

    code, name, kind = "C002", "schema", "schema"


class Duplicate(_LoaderCheck):
    """A rule name used twice in a grammar, or an element listed twice.

    Passing::

        before: ["robot -is_not-> speaking"]

    Failing::

        before: ["robot -is_not-> speaking", "robot -is_not-> speaking"]
    """

    code, name, kind = "C003", "duplicate", "duplicate"


class UnboundVariable(_LoaderCheck):
    """A variable used in during/after/on_fail/on_cancel, an action or a guard,
    that no pattern binds (and no action result or event argument).

    Passing::

        edges: ["test -is_in-> part {text: $text}"]
        action: say(text=$text)

    Failing::

        edges: ["test -is_in-> part"]
        action: say(text=$text)         # $text is bound nowhere
    """

    code, name, kind = "C101", "unbound-variable", "unbound-variable"


class BadDuration(_LoaderCheck):
    """A malformed ``for:`` duration.

    Passing::

        for: 1m30s

    Failing::

        for: 8 seconds
    """

    code, name, kind = "C103", "bad-duration", "bad-duration"


class BadExpression(_LoaderCheck):
    """A ``where:`` guard or action argument that is not a valid expression.

    Guards use comparisons, and/or/not, arithmetic, ``in``, ``len`` and
    literals; they never run Python.

    Passing::

        where: "$text != '' and len($text) < 200"

    Failing::

        where: "$text = ''"                  # '=' is not a comparison
        where: "__import__('os').system('x')"
    """

    code, name, kind = "C104", "bad-expression", "bad-expression"

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        source: SourceText | None = None
        for d in super().check_grammar(ctx, gf):
            if source is None:
                source = SourceText(d.file)
            yield _placed(d, source)


class StateInvariant(_LoaderCheck):
    """A state that would break the DSR's invariants: a self-loop, a second RT
    parent, or an RT cycle.

    Passing::

        before: ["world -RT-> robot"]
        after:  ["room -RT-> robot"]          # the old RT edge goes away

    Failing::

        after: ["world -RT-> robot", "room -RT-> robot"]   # two RT parents
        after: ["robot -sees-> robot"]                      # a self-loop
    """

    code, name, kind = "C206", "state-invariant", "state-invariant"


_OPENED_AT = re.compile(r"opened at (\d+):(\d+)")


def _placed(d: Diagnostic, source: SourceText) -> Diagnostic:
    """A guard's syntax error where it is in the file. The grammar's parser lays the guard's
    value out from where it starts, which is right only for a one-line plain or quoted scalar
    without escapes: the error is placed again from the scalar's source."""
    for s in source.scalars:
        start = Mark(d.file, s.line + 1, s.column + (2 if s.style in ("'", '"') else 1))
        offset = naive_offset(start, s.value, d.line, d.column)
        if offset is not None and _fails_here(s.value, start, d):
            at = source.mark(start, s.value, offset)
            hint = _OPENED_AT.sub(partial(_opened_at, source=source, start=start, value=s.value), d.hint)
            return replace(d, line=at.line, column=at.column, hint=hint)
    return d


def _fails_here(value: str, start: Mark, d: Diagnostic) -> bool:
    """Whether ``value``, a guard written at ``start``, is the one the loader reported ``d`` for."""
    try:
        expr_mod.parse_expr(value, file=d.file, line=start.line, column=start.column)
    except GrammarError as e:
        return (e.line, e.column, e.message) == (d.line, d.column, d.message)
    return False


def _opened_at(m: re.Match[str], source: SourceText, start: Mark, value: str) -> str:
    """A bracket's position in a hint ("close the '(' opened at 7:20"), placed again."""
    offset = naive_offset(start, value, int(m.group(1)), int(m.group(2)))
    if offset is None:
        return m.group()
    to = source.mark(start, value, offset)
    return f"opened at {to.line}:{to.column}"
