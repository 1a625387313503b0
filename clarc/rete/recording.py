"""Firings as journal records: a listener on engines, and an in-memory journal.

:class:`FiringRecorder` listens to one or more :class:`~clarc.rete.engine.Engine`
and turns each phase of a firing (``start``, ``done``, ``failed``,
``cancelled``) and each rejected edit into one record, written to a
journal (``write_record``): a :class:`~clarc.dsr.journal.JournalWriter` on
disk, or a :class:`MemoryJournal` when nothing is written to disk. The
journal is the only history of the firings; there is no copy beside it.

Records::

    {"kind": "firing", "time", "agent", "rule", "phase", "file", "line",
     "bindings", "action": {"name", "args"}?, "result"?, "error"?}
    {"kind": "error", "time", "agent", "rule", "file", "line", "phase",
     "message", "bindings"}
"""

from __future__ import annotations

from typing import Any, Callable, Iterator, Mapping, Protocol

from clarc.dsr import values
from clarc.dsr.changes import Node
from clarc.rete.engine import Engine, Firing, FiringError, Status

JOURNALLED = frozenset({"start", "done", "failed", "cancelled"})
"""The phases written (``preempted`` is not: the ``cancelled`` that follows is)."""


class Journal(Protocol):
    def write_record(self, record: dict[str, Any]) -> None: ...


class MemoryJournal:
    """A journal kept in memory (a runtime with no journal file)."""

    def __init__(self) -> None:
        self._records: list[dict[str, Any]] = []

    def write_record(self, record: dict[str, Any]) -> None:
        self._records.append(record)

    def records(self) -> Iterator[dict[str, Any]]:
        return iter(self._records)


class FiringRecorder:
    """Writes the firings and rejected edits of the engines it is attached to.

    Args:
        journal: where records go.
        now: the clock that stamps them.
        on_error: also told of each rejected edit (e.g. to log it).
    """

    def __init__(self, journal: Journal, now: Callable[[], float],
                 on_error: Callable[[dict[str, Any]], None] | None = None) -> None:
        self.journal = journal
        self.now = now
        self.on_error = on_error

    def attach(self, engine: Engine, agent: str) -> Callable[[], None]:
        """Record ``engine``'s firings as ``agent``'s; returns the detach function."""
        off_firing = engine.on_firing(lambda f, phase: self.firing(agent, f, phase))
        off_error = engine.on_error(lambda e, phase, b: self.error(agent, e, phase, b))

        def detach() -> None:
            off_firing()
            off_error()
        return detach

    def firing(self, agent: str, firing: Firing, phase: str) -> None:
        if phase not in JOURNALLED:
            return
        rule = firing.rule
        rec: dict[str, Any] = {"kind": "firing", "time": self.now(), "agent": agent, "rule": rule.name,
                               "phase": phase, "file": rule.mark.file if rule.mark else None,
                               "line": rule.mark.line if rule.mark else None,
                               "bindings": plain_map(firing.bindings)}
        if firing.action:
            rec["action"] = {"name": firing.action, "args": plain_map(firing.action_args)}
        if phase != "start" and firing.action and firing.result is not None:
            rec["result"] = plain(firing.result)
        if firing.status is Status.FAILED and firing.error is not None:
            rec["error"] = str(firing.error)
        self.journal.write_record(rec)

    def error(self, agent: str, e: FiringError, phase: str, bindings: Mapping[str, Any]) -> None:
        rec = {"kind": "error", "time": self.now(), "agent": agent, "rule": e.rule, "file": e.file,
               "line": e.line, "phase": phase, "message": str(e), "bindings": plain_map(bindings)}
        if self.on_error is not None:
            self.on_error(rec)
        self.journal.write_record(rec)


def plain_map(d: Mapping[str, Any]) -> dict[str, Any]:
    return {k: plain(v) for k, v in d.items()}


def plain(v: Any) -> Any:
    """A value as the journal keeps it: a node by its name, a DSR value as plain data."""
    if isinstance(v, Node):
        return v.name
    try:
        return values.to_plain(v)
    except Exception:  # a result that is not a DSR value: journal its text
        return repr(v)
