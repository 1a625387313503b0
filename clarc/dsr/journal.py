"""The journal: every change set of a session, as JSON Lines.

Each line is one record ``{"kind": "changeset", "seq": ..., "agent": ...,
"lamport": ..., "time": ..., "ops": [...]}``. Other kinds of records (rule
firings, plans) may share the file; :func:`read_journal` skips them. A
writer attached to a non-empty graph first writes its current content as
one change set of inserts, so replaying a journal always starts from an
empty graph. Each record is flushed as it is written (crash safety).

Reading is bounded like every other input (:mod:`clarc.dsr.limits`): a
record is at most ``MAX_RECORD_BYTES`` long, ``MAX_DEPTH`` deep, and its
integers at most ``MAX_INT_DIGITS`` digits; a line that is not UTF-8 or not
JSON is an error at its line and column, never a traceback.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import IO, Any, Callable, Iterable, Iterator

from clarc.dsr import limits
from clarc.dsr.changes import ChangeSet, InsertNode, Op, SetEdge
from clarc.dsr.errors import DSRError, JournalError, YAMLSourceError, excerpt
from clarc.dsr.graph import DSRGraph
from clarc.dsr.ontology import Ontology
from clarc.dsr.snapshot_codec import plain_array_problem
from clarc.dsr.source import decode_utf8
from clarc.dsr.view import Contents

CHANGESET = "changeset"


def content_ops(g: Contents) -> list[Op]:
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

    def attach(self, g: DSRGraph) -> JournalWriter:
        """Record ``g``'s present content, then every change set it commits."""
        if len(g.nodes):
            self.write(ChangeSet(agent=g.agent, lamport=g.lamport, time=float(g.clock()),
                                 ops=tuple(content_ops(g)), seq=g.seq))
        self._unsubscribe = g.subscribe(self.write)
        return self

    def follow(self, g: DSRGraph) -> JournalWriter:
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

    def __enter__(self) -> JournalWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _BigInt(ValueError):
    def __init__(self, digits: str) -> None:
        super().__init__(digits)
        self.digits = digits


def _bounded_int(digits: str) -> int:
    # json's own int() would raise Python's bare 4,300-digit ValueError.
    if len(digits.lstrip("-")) > limits.MAX_INT_DIGITS:
        raise _BigInt(digits)
    return int(digits)


# JSON strings (skipped whole) and brackets: enough to find where nesting goes too deep.
def _parse(raw: bytes, file: str, lineno: int) -> dict[str, Any]:
    """One journal line as a record; every problem is a JournalError at line:col."""
    def fail(message: str, column: int, hint: str = "") -> JournalError:
        return JournalError(message, file=file, line=lineno, column=column, hint=hint)

    try:
        line = decode_utf8(raw, file, lineno)
    except YAMLSourceError as e:
        raise fail(e.message, e.column, "a journal is UTF-8 JSON Lines, as clarc writes it") from e
    deep = limits.too_deep(line)
    if deep is not None:
        raise fail(f"the record nests values deeper than {limits.MAX_DEPTH} levels", deep + 1,
                   "clarc writes no such record: the journal was altered")
    try:
        record = json.loads(line, parse_int=_bounded_int)
    except json.JSONDecodeError as e:
        raise fail(f"not a JSON record: {e.msg}", e.colno,
                   "a journal has one JSON object per line; a truncated last line means the "
                   "session was killed mid-write") from e
    except _BigInt as e:
        raise fail(f"an integer of more than {limits.MAX_INT_DIGITS} digits",
                   line.find(e.digits) + 1, "clarc writes no such record: the journal was altered") from e
    except RecursionError as e:  # not reached under MAX_DEPTH; kept so that no input gives a traceback
        raise fail("the record nests values too deeply", 1) from e
    if not isinstance(record, dict):
        raise fail("a journal record must be a JSON object", 1)
    if '"__array__"' in line:  # only then is the walk needed
        problem = plain_array_problem(record)
        if problem:
            raise fail(f"an array value: {problem}", line.find('"__array__"') + 1,
                       "clarc writes no such record: the journal was altered")
    return record


def read_records(path: str | Path) -> Iterator[tuple[int, dict[str, Any]]]:
    """(line number, record) for every non-empty line.

    Raises:
        JournalError: unreadable file, or a line that is not a JSON object
            within the limits (at its line and column).
    """
    try:
        f = Path(path).open("rb")
    except OSError as e:
        raise JournalError(f"cannot read journal: {e.strerror or type(e).__name__}",
                           file=str(path)) from e
    with f:
        lineno = 0
        while True:
            try:
                raw = f.readline(limits.MAX_RECORD_BYTES + 1)
            except OSError as e:
                raise JournalError(f"cannot read journal: {e.strerror or type(e).__name__}",
                                   file=str(path), line=lineno + 1) from e
            if not raw:
                return
            lineno += 1
            if len(raw) > limits.MAX_RECORD_BYTES:
                raise JournalError(f"a record longer than {limits.MAX_RECORD_BYTES:,} bytes",
                                   file=str(path), line=lineno, column=1,
                                   hint="clarc writes no such record: the journal was altered")
            if not raw.strip():
                continue
            yield lineno, _parse(raw, str(path), lineno)


def read_journal_lines(path: str | Path) -> Iterator[tuple[int, ChangeSet]]:
    """(line number, change set) for every change set of a journal, in order.

    Raises:
        JournalError: a malformed record (see :func:`read_records`) or change set.
    """
    for lineno, record in read_records(path):
        if record.get("kind", CHANGESET) != CHANGESET:
            continue
        try:
            yield lineno, ChangeSet.from_dict(record)
        except (KeyError, TypeError, ValueError, AttributeError, IndexError, OverflowError) as e:
            raise JournalError(f"malformed change set: {_reason(e)}", file=str(path), line=lineno,
                               column=1, hint="clarc writes no such record: the journal was altered") from e


def _reason(e: Exception) -> str:
    if isinstance(e, KeyError):
        return f"missing key {excerpt(e.args[0]) if e.args else ''}"
    return f"{type(e).__name__}: {excerpt(str(e))[1:-1]}"


def read_journal(path: str | Path) -> Iterator[ChangeSet]:
    """The change sets of a journal, in order."""
    for _, cs in read_journal_lines(path):
        yield cs


def replay(journal: str | Path | Iterable[ChangeSet], until: float | None = None, *,
           ontology: Ontology | None = None, agent: str = "replay") -> DSRGraph:
    """Rebuild the DSR as it was at time ``until`` (the end, if ``None``).

    Change sets stamped later than ``until`` are not applied.

    Raises:
        JournalError: a malformed journal, or a change set the DSR rejects.
    """
    g = DSRGraph(agent=agent, ontology=ontology)
    source = str(journal) if isinstance(journal, (str, Path)) else "<journal>"
    numbered: Iterable[tuple[int, ChangeSet]] = (
        read_journal_lines(journal) if isinstance(journal, (str, Path)) else
        ((0, cs) for cs in journal))
    for lineno, cs in numbered:
        if until is not None and cs.time > until:
            break
        try:
            g.apply(cs)
        except DSRError as e:
            raise JournalError(f"change set #{cs.seq} by {excerpt(cs.agent)} cannot be replayed: {e}",
                               file=source, line=lineno, column=1 if lineno else 0) from e
    return g
