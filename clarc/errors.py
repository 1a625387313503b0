"""CLARC's exception hierarchy, for the layers above the DSR.

The root and the DSR's errors are defined in :mod:`clarc.dsr.errors` (the
DSR imports nothing else of ``clarc``); they are re-exported here beside the
errors of the upper layers.
"""

from clarc.dsr.errors import (ClarcError, DSRError, GeometryError, InvariantError,
                              JournalError, NotFoundError, OntologyError, OntologyFileError,
                              SnapshotError, SourceError, SubscriberError, YAMLSourceError)


class UsageError(ClarcError, ValueError):
    """A command was called wrongly (bad option, missing file): exit code 2."""


__all__ = ["ClarcError", "DSRError", "ExprError", "GeometryError", "GrammarError", "InvariantError", "JournalError",
           "NotFoundError", "OntologyError", "OntologyFileError", "SnapshotError",
           "SourceError", "SubscriberError", "UsageError", "YAMLSourceError"]


class GrammarError(SourceError):
    """A grammar (or a guard expression in it) is malformed: file:line:col.

    ``code`` names the kind of problem (the linter's check ids:
    ``yaml-syntax``, ``schema``, ``unbound-variable``, ``bad-duration``,
    ``bad-expression``, ``state-invariant``, ``duplicate``).
    """

    code = "schema"


class ExprError(ClarcError, ValueError):
    """A guard expression failed while being evaluated (e.g. 'a' < 1)."""
