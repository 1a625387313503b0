"""Continuing a session from its journal after a crash (``clarc run --resume DIR``).

The journal holds every change set as it was committed, so replaying it
gives the DSR as it was when the session died: answered items stay
answered. What was under way then is not any more (no sentence is being
said, no recogniser listens), so :func:`settle` puts those tokens back to
rest; PELEA then plans the rest of the test from the observed state, which
asks again the question that was interrupted without counting a try.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from clarc.dsr.graph import DSRGraph
from clarc.dsr.journal import read_journal, read_records, replay
from clarc.dsr.ontology import Ontology
from clarc.errors import UsageError

RESUME_AGENT = "session.resume"


@dataclass
class Interrupted:
    header: dict[str, Any]  # the session's start record
    graph: DSRGraph
    time: float  # the last moment the journal saw
    records: list[dict[str, Any]]  # everything journalled before


def load(out: Path, ontology: Ontology) -> Interrupted:
    path = Path(out) / "journal.jsonl"
    if not path.exists():
        raise UsageError(f"{out} holds no session to resume (no journal.jsonl): "
                         "give the --out directory of the interrupted run")
    header: dict[str, Any] | None = None
    last = 0.0
    ended = False
    records = []
    for _, rec in _records(path):
        records.append(rec)
        if rec.get("kind") == "session":
            if rec.get("event") == "start" and header is None:
                header = rec
            ended = rec.get("event") == "end"  # an abort (Ctrl-C) or a resume after it is not an end
        if isinstance(rec.get("time"), (int, float)):
            last = max(last, float(rec["time"]))
    if header is None:
        raise UsageError(f"{path} has no session start record: it is not a session journal")
    if ended:
        raise UsageError(f"the session in {out} ended already; nothing to resume")
    g = replay(read_journal(path), ontology=ontology, agent="session")
    return Interrupted(header, g, last, records)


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
    """Nothing is being said or awaited any more; the last sentence will be said again."""
    with g.transaction(agent=RESUME_AGENT):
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
