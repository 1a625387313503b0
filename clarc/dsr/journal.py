"""The journal: every change set of a session, as JSON Lines.

Each line is one record ``{"kind": "changeset", "seq": ..., "agent": ...,
"lamport": ..., "time": ..., "ops": [...]}``. Other kinds of records (rule
firings, plans) may share the file; :func:`read_journal` skips them. A
writer attached to a non-empty graph first writes its current content as
one change set of inserts, so replaying a journal always starts from an
empty graph. Each record is flushed as it is written (crash safety).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, Callable, Iterable, Iterator

from clarc.dsr.changes import ChangeSet, InsertNode, Op, SetEdge
from clarc.dsr.errors import DSRError, JournalError

if TYPE_CHECKING:
    from clarc.dsr.graph import DSRGraph
    from clarc.dsr.ontology import Ontology

CHANGESET = "changeset"


def content_ops(g: "DSRGraph") -> list[Op]:
    """Ops that rebuild ``g`` from an empty graph."""
    ops: list[Op] = [InsertNode(n.name, n.type, dict(n.attrs)) for n in g.nodes.values()]
    ops += [SetEdge(e.src, e.dst, e.label, dict(e.attrs)) for e in g.edges.values()]
    return ops


class JournalWriter:
    """Appends records to a JSON Lines file, flushing each one.

    Args:
        path: the journal file (created, or appended to).
        fsync: also ask the OS to put each record on disk (slower, safer).
    """

    def __init__(self, path: str | Path, *, fsync: bool = False) -> None:
        self.path = Path(path)
        self.fsync = fsync
        self._file: IO[str] | None = self.path.open("a", encoding="utf-8")
        self._unsubscribe: Callable[[], None] | None = None

    def write_record(self, record: dict[str, Any]) -> None:
        if self._file is None:
            raise ValueError(f"journal {self.path} is closed")
        self._file.write(json.dumps(record, ensure_ascii=False, allow_nan=False) + "\n")
        self._file.flush()
        if self.fsync:
            os.fsync(self._file.fileno())

    def write(self, cs: ChangeSet) -> None:
        self.write_record({"kind": CHANGESET, **cs.to_dict()})

    def attach(self, g: "DSRGraph") -> "JournalWriter":
        """Record ``g``'s present content, then every change set it commits."""
        if len(g.nodes):
            self.write(ChangeSet(agent=g.agent, lamport=g.lamport, time=float(g.clock()),
                                 ops=tuple(content_ops(g)), seq=g.seq))
        self._unsubscribe = g.subscribe(self.write)
        return self

    def follow(self, g: "DSRGraph") -> "JournalWriter":
        """Record every change set ``g`` commits from now on (a journal being continued)."""
        self._unsubscribe = g.subscribe(self.write)
        return self

    def close(self) -> None:
        if self._unsubscribe is not None:
            self._unsubscribe()
            self._unsubscribe = None
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self) -> "JournalWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_records(path: str | Path) -> Iterator[tuple[int, dict[str, Any]]]:
    """(line number, record) for every non-empty line.

    Raises:
        JournalError: unreadable file or a line that is not a JSON object.
    """
    try:
        f = Path(path).open(encoding="utf-8")
    except OSError as e:
        raise JournalError(f"cannot read journal: {e.strerror or e}", file=str(path)) from e
    with f:
        for lineno, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                record = json.loads(line)
            except json.JSONDecodeError as e:
                raise JournalError(f"not a JSON record: {e.msg}", file=str(path), line=lineno,
                                   column=e.colno,
                                   hint="a journal has one JSON object per line; a truncated "
                                        "last line means the session was killed mid-write") from e
            if not isinstance(record, dict):
                raise JournalError("a journal record must be a JSON object", file=str(path),
                                   line=lineno, column=1)
            yield lineno, record


def read_journal(path: str | Path) -> Iterator[ChangeSet]:
    """The change sets of a journal, in order."""
    for lineno, record in read_records(path):
        if record.get("kind", CHANGESET) != CHANGESET:
            continue
        try:
            yield ChangeSet.from_dict(record)
        except (KeyError, TypeError, ValueError) as e:
            raise JournalError(f"malformed change set: {e!r}", file=str(path), line=lineno,
                               column=1) from e


def replay(journal: str | Path | Iterable[ChangeSet], until: float | None = None, *,
           ontology: "Ontology | None" = None, agent: str = "replay") -> "DSRGraph":
    """Rebuild the DSR as it was at time ``until`` (the end, if ``None``).

    Change sets stamped later than ``until`` are not applied.

    Raises:
        JournalError: a malformed journal, or a change set the DSR rejects.
    """
    from clarc.dsr.graph import DSRGraph

    g = DSRGraph(agent=agent, ontology=ontology)
    source = str(journal) if isinstance(journal, (str, Path)) else "<journal>"
    change_sets = read_journal(journal) if isinstance(journal, (str, Path)) else journal
    for cs in change_sets:
        if until is not None and cs.time > until:
            break
        try:
            g.apply(cs)
        except DSRError as e:
            raise JournalError(f"change set #{cs.seq} by {cs.agent!r} cannot be replayed: {e}",
                               file=source) from e
    return g
