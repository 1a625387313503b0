"""The registry of lint checks: every check, in one place, in code order."""

from __future__ import annotations

from clarc.lint.checks.base import Check
from clarc.lint.checks.comments import DisableComment
from clarc.lint.checks.effects import NoChange, SelfReenabling
from clarc.lint.checks.files import OntologyFile, RuleTestFile, SnapshotFile
from clarc.lint.checks.loading import (BadDuration, BadExpression, Duplicate, Schema,
                                       StateInvariant, UnboundVariable, YamlSyntax)
from clarc.lint.checks.ontology import (EndpointTypes, ExclusiveGroup, UnknownAttribute,
                                        UnknownLabel, UnknownType)
from clarc.lint.checks.project import NeverEnabled, WriteConflict
from clarc.lint.checks.reasoning import (DoubleDelete, ImpossibleGuard, ImpossiblePattern,
                                         TimerRestarts)
from clarc.lint.checks.rules import (GuardType, UnknownAction, UnknownAgent, UnknownEvent,
                                     UnusedVariable, WrongArguments)
from clarc.lint.checks.testfiles import BadExpectation

REGISTRY: tuple[Check, ...] = tuple(sorted((
    YamlSyntax(), Schema(), Duplicate(),
    UnboundVariable(), UnusedVariable(), BadDuration(), BadExpression(), GuardType(),
    ImpossibleGuard(),
    UnknownType(), UnknownLabel(), UnknownAttribute(), EndpointTypes(), ExclusiveGroup(),
    StateInvariant(),
    NoChange(), SelfReenabling(), UnknownAction(), UnknownAgent(), UnknownEvent(), WrongArguments(),
    ImpossiblePattern(), DoubleDelete(), TimerRestarts(),
    WriteConflict(), NeverEnabled(),
    OntologyFile(), RuleTestFile(), SnapshotFile(), BadExpectation(), DisableComment(),
), key=lambda c: c.code))


def find(code_or_name: str) -> Check | None:
    for c in REGISTRY:
        if code_or_name in (c.code, c.name):
            return c
    return None
