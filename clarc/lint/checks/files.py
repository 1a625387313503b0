"""Checks of the other files a project holds: ontology, snapshots, rule tests."""

from __future__ import annotations

from typing import Iterator

from clarc.dsr.errors import OntologyFileError
from clarc.lint.checks.base import Check
from clarc.lint.diagnostics import Diagnostic

from clarc.lint.project import LintContext


def _from(e, check: Check) -> Diagnostic:  # type: ignore[no-untyped-def]
    return Diagnostic(e.file, e.line or 1, e.column or 1, check.severity, check.code, e.message,
                      e.hint)


class OntologyFile(Check):
    """The ontology file is malformed (unknown keys, attribute types, labels).

    Passing::

        types: {robot: {attrs: {battery: float}}}

    Failing::

        types: {robot: {attrs: {battery: real}}}     # unknown attribute type
    """

    code, name, scope = "C501", "ontology-file", "project"

    def check_project(self, ctx: "LintContext") -> Iterator[Diagnostic]:
        if ctx.ontology_error is not None:
            yield _from(ctx.ontology_error, self)
        for e in ctx.other_errors:
            if isinstance(e, OntologyFileError):
                yield _from(e, self)


class RuleTestFile(Check):
    """A rule-test file (``*.test.yaml``) is malformed.

    Passing::

        cases: [{name: quiet, given: snapshots/idle.yaml, expect: {fires: []}}]

    Failing::

        cases: [{name: quiet, given: snapshots/idle.yaml, expect: {fire: []}}]   # 'fires'
    """

    code, name, scope = "C502", "rule-test-file", "project"

    def check_project(self, ctx: "LintContext") -> Iterator[Diagnostic]:
        for e in ctx.test_errors:
            yield _from(e, self)


class SnapshotFile(Check):
    """A snapshot (or another data file) is malformed or breaks the DSR's rules.

    Passing::

        edges: ["world -RT-> robot {translation: [0, 0, 0]}"]

    Failing::

        edges: ["world -RT-> robot", "room -RT-> robot"]     # two RT parents
    """

    code, name, scope = "C503", "snapshot-file", "project"

    def check_project(self, ctx: "LintContext") -> Iterator[Diagnostic]:
        for s in ctx.snapshots:
            if s.linted and s.error is not None:
                yield _from(s.error, self)
        for e in ctx.other_errors:
            if not isinstance(e, OntologyFileError):
                yield _from(e, self)
        for rt in ctx.rule_tests:  # a case's inline snapshot
            for given in {id(g): g for g in rt.givens if g is not None and g.inline}.values():
                if given.error is not None:
                    yield _from(given.error, self)
