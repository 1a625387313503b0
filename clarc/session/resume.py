"""Continuing a session from its journal after a crash (``clarc run --resume DIR``).

The journal holds every change set as it was committed, so replaying it
gives the DSR as it was when the session died: answered items stay
answered. What was under way then is not any more (no sentence is being
said, no recogniser listens), so :func:`settle` puts those tokens back to
rest; PELEA then plans the rest of the test from the observed state, which
asks again the question that was interrupted without counting a try.

A journal is checked before anything is built from it: the start record's
fields have the types the engine wrote, and every record's time is a
finite number of seconds, never earlier than the one before and at most
:data:`MAX_TIME` (a journal edited by hand, or corrupted, is refused with
its ``file:line:col`` instead of running a session at time ``1e308``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from clarc.dsr.graph import DSRGraph
from clarc.dsr.journal import read_journal, read_records, replay
from clarc.dsr.ontology import Ontology
from clarc.errors import JournalError, UsageError
from clarc.session.states import ItemStatus

RESUME_AGENT = "session.resume"
MAX_TIME = 7 * 24 * 3600.0
"""The latest session time a journal may hold, in seconds (a week: a session
is cut after an hour by default, and may be resumed many times)."""

# The start record's fields: the types the engine writes (None allowed where
# the engine writes None). Checked before any of them is used.
_HEADER: dict[str, tuple[type, ...]] = {
    "protocol": (str,), "protocol_file": (str, type(None)), "lang": (str,),
    "patient": (str, type(None)), "scenario": (str, type(None)),
    "scenario_file": (str, type(None)), "seed": (int,), "session_id": (int, type(None)),
    "db": (str, type(None)), "hal": (str,), "started": (str,), "realtime": (bool,),
    "place": (str,), "project": (str, type(None)), "agents": (list,),
}
_REQUIRED = ("protocol", "lang", "started")


@dataclass
class Interrupted:
    header: dict[str, Any]  # the session's start record
    graph: DSRGraph
    time: float  # the last moment the journal saw
    records: list[dict[str, Any]]  # everything journalled before
    ended: bool = False  # the journal's last session record is its end


def _journal(out: Path) -> Path:
    path = Path(out) / "journal.jsonl"
    if not path.is_file():
        raise UsageError(f"{out} holds no session to resume (no journal.jsonl): "
                         "give the --out directory of the interrupted run")
    return path


def _bad(path: Path, line: int, message: str, hint: str = "") -> JournalError:
    return JournalError(message, file=str(path), line=line, column=1,
                        hint=hint or "this journal was not written by clarc run as it is; "
                                     "restore it from a copy, or start a new session")


def header(out: Path) -> dict[str, Any]:
    """The session's start record, checked field by field.

    Raises:
        UsageError: no journal in ``out``.
        JournalError: no start record, or one with a field of the wrong type.
    """
    path = _journal(out)
    for line, rec in _records(path):
        if rec.get("kind") == "session" and rec.get("event") == "start":
            return _checked_header(path, line, rec)
    raise _bad(path, 1, "no session start record: this is not a session journal",
               hint="give the --out directory of a clarc run")


def _checked_header(path: Path, line: int, rec: dict[str, Any]) -> dict[str, Any]:
    for key in _REQUIRED:
        if key not in rec:
            raise _bad(path, line, f"the session start record has no {key!r}")
    for key, types in _HEADER.items():
        if key not in rec:
            continue
        value = rec[key]
        # JSON's true is no integer here, and 1 is no boolean.
        if not isinstance(value, types) or isinstance(value, bool) != (bool in types):
            want = " or ".join("null" if t is type(None) else t.__name__ for t in types)
            raise _bad(path, line, f"the session start record's {key!r} must be {want}, "
                                   f"not {type(rec[key]).__name__}")
    if not all(isinstance(a, str) for a in rec.get("agents", [])):
        raise _bad(path, line, "the session start record's 'agents' must be a list of grammar files")
    if rec["lang"] not in ("en", "es", "fr"):
        raise _bad(path, line, "the session start record's lang must be en, es or fr")
    if not -2**63 <= rec.get("seed", 1) < 2**63 or not 0 < (rec.get("session_id") or 1) < 2**63:
        raise _bad(path, line, "the session start record's seed or session_id is out of range")
    try:
        datetime.fromisoformat(rec["started"])
    except ValueError:
        raise _bad(path, line, "the session start record's 'started' is not an ISO date and time") from None
    return rec


def load(out: Path, ontology: Ontology) -> Interrupted:
    """The session in ``out`` as its journal left it: the DSR replayed, the records read.

    Raises:
        UsageError: no journal in ``out``.
        JournalError: a malformed journal, a record's time that is not a
            finite number of seconds, goes back, or is beyond :data:`MAX_TIME`.
    """
    path = _journal(out)
    head: dict[str, Any] | None = None
    last = 0.0
    ended = False
    records = []
    for line, rec in _records(path):
        records.append(rec)
        if rec.get("kind") == "session":
            if rec.get("event") == "start" and head is None:
                head = _checked_header(path, line, rec)
            ended = rec.get("event") == "end"  # an abort (Ctrl-C) or a resume after it is not an end
        if "time" in rec:
            t = rec["time"]
            if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t) \
                    or not 0 <= t <= MAX_TIME:
                raise _bad(path, line, f"a record's time must be a number of seconds from 0 to "
                                       f"{MAX_TIME:.0f}, not {str(t)[:30]}")
            if t < last:
                raise _bad(path, line, f"a record's time goes back ({t} after {last})")
            last = float(t)
    if head is None:
        raise _bad(path, 1, "no session start record: this is not a session journal",
                   hint="give the --out directory of a clarc run")
    g = replay(read_journal(path), ontology=ontology, agent="session")
    return Interrupted(head, g, last, records, ended)


def _records(path: Path) -> Any:
    """The journal's records; a last record cut by the crash is dropped (the
    file is cut back to its last whole line, which then ends in a newline)."""
    data = path.read_bytes()
    end = len(data)
    if data and not data.endswith(b"\n"):
        last_nl = data.rfind(b"\n")
        tail = data[last_nl + 1:]
        try:
            json.loads(tail)
            whole = True
        except ValueError:
            whole = False
        end = len(data) if whole else last_nl + 1
        with path.open("r+b") as f:
            f.truncate(end)
            if whole:
                f.seek(0, 2)
                f.write(b"\n")
    return read_records(path)


def settle(g: DSRGraph) -> None:
    """Nothing is being said or awaited any more; the last sentence will be said again.

    A try the kill cut short (asked, but neither answered, nor met with a
    silence or a request for help) is not counted: the patient gets it again
    whole, with the time to answer counted from the question asked again.
    """
    with g.transaction(agent=RESUME_AGENT):
        _uncount_interrupted_try(g)
        for s in ("speaking", "recording", "moving"):
            if s in g and "robot" in g and g.get_edge("robot", s, "is") is not None:
                g.delete_edge("robot", s, "is")
                g.insert_or_assign_edge("robot", s, "is_not")
        if g.get_edge("person", "answer", "waiting") is not None:
            g.delete_edge("person", "answer", "waiting")
        for e in list(g.get_edges("test", label="is_in")):
            g.update_node(e.dst, spoken="", failed="")
        for d in ("panel", "tablet"):
            for e in list(g.get_edges(d, label="shows")):
                g.delete_edge(e.src, e.dst, "shows")
        # A walk that was being timed is timed again, from a new "go".
        if "test" in g and g.get_node("test").attrs.get("walking") and \
                not g.get_node("test").attrs.get("walked"):
            g.update_node("test", walking=False)


def _uncount_interrupted_try(g: DSRGraph) -> None:
    if "test" not in g or "person" not in g or "answer" not in g:
        return
    current = next((e.dst for e in g.get_edges("test", label="current")), None)
    if current is None:
        return
    item = g.get_node(current).attrs
    tries = item.get("tries")
    if item.get("status") != ItemStatus.ASKING or not isinstance(tries, int) or tries < 2:
        return  # a first try is asked again without counting one (PELEA's repeat_question)
    if any(g.get_edge("person", "answer", label) is not None for label in ("got", "none")) \
            or any(e.dst == "help" for e in g.get_edges("person", label="wants")):
        return  # the try had its outcome before the kill: it counts
    g.update_node(current, tries=tries - 1)
