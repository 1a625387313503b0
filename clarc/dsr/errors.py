"""The exception hierarchy of CLARC.

One root, :class:`ClarcError`, split by meaning. It lives in ``clarc.dsr``
because the DSR is the bottom layer and imports nothing else of ``clarc``;
``clarc.errors`` re-exports it for the upper layers.

Errors about a rejected DSR change name the element, the rule broken and the
agent that made the change. Errors about a file name the file, line and
column (1-based), so editors and CI annotations can jump to them.
"""

from __future__ import annotations

import reprlib
from typing import Any

_EXCERPT = reprlib.Repr()
_EXCERPT.maxstring = _EXCERPT.maxother = 60
_EXCERPT.maxlist = _EXCERPT.maxdict = _EXCERPT.maxtuple = 6
_EXCERPT.maxlevel = 3


def excerpt(value: Any) -> str:
    """``repr(value)`` cut short: what an error message may quote of a file.

    A message names the offending token, never more of the file (a path
    pointed at a secret file must not echo it); long values are elided in
    the middle.

    >>> excerpt("x" * 1000)
    "'xxxxxxxxxxxxxxxxxxxxxxxxxxx...xxxxxxxxxxxxxxxxxxxxxxxxxxxx'"
    """
    try:
        return _EXCERPT.repr(value)
    except ValueError:  # an int past Python's 4,300-digit str limit
        return f"<an integer of {value.bit_length()} bits>" if isinstance(value, int) else "<value>"


class ClarcError(Exception):
    """Root of every error CLARC raises on purpose."""


# --------------------------------------------------------------------- DSR ---


class DSRError(ClarcError):
    """A change to the DSR was rejected; nothing of it was applied.

    Attributes:
        element: the element the change was about (``"robot -is-> speaking"``).
        rule: the invariant or ontology rule that was broken (``"rt-single-parent"``).
        agent: the agent that made the change.
    """

    def __init__(self, message: str, *, element: str = "", rule: str = "", agent: str = "") -> None:
        self.element = element
        self.rule = rule
        self.agent = agent
        self.detail = message
        super().__init__(message)

    def __str__(self) -> str:
        who = f"agent {self.agent!r}: " if self.agent else ""
        where = f"{self.element}: " if self.element else ""
        rule = f" [{self.rule}]" if self.rule else ""
        return f"{who}{where}{self.detail}{rule}"


class NotFoundError(DSRError, KeyError):
    """A node or edge named in a change or a query does not exist."""

    __str__ = DSRError.__str__  # KeyError would quote the whole message


class InvariantError(DSRError, ValueError):
    """A change would break a structural invariant (self-loop, RT tree, ...)."""


class OntologyError(DSRError, ValueError):
    """A change uses a type, label or attribute the ontology does not allow."""


class GeometryError(DSRError, ValueError):
    """A geometric query or RT value cannot be computed (no chain, bad matrix)."""


class SubscriberError(ClarcError, RuntimeError):
    """A subscriber raised while being told of a committed change set.

    The change set itself is committed; the original exception is chained.
    """


# ----------------------------------------------------------- source files ---


class SourceError(ClarcError, ValueError):
    """Malformed input read from a file, with its position.

    ``str()`` gives ``file:line:col: message`` followed by the hint, if any.
    ``line`` and ``column`` are 1-based; 0 means "unknown".
    """

    def __init__(self, message: str, *, file: str = "<string>", line: int = 0,
                 column: int = 0, hint: str = "") -> None:
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.hint = hint
        super().__init__(message)

    @property
    def location(self) -> str:
        if self.line:
            return f"{self.file}:{self.line}:{self.column or 1}"
        return self.file

    def __str__(self) -> str:
        text = f"{self.location}: {self.message}"
        if self.hint:
            text += f"\n  hint: {self.hint}"
        return text


class YAMLSourceError(SourceError):
    """A file is not well-formed YAML/JSON, or uses a forbidden tag."""


class SnapshotError(SourceError):
    """A snapshot file does not describe a valid DSR."""


class OntologyFileError(SourceError):
    """The ontology file itself is malformed."""


class JournalError(SourceError):
    """A journal file is malformed or cannot be replayed."""
