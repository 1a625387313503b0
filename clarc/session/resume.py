"""Continuing a session from its journal after a crash (``clarc run --resume DIR``).

The journal holds every change set as it was committed, so replaying it
gives the DSR as it was when the session died: answered items stay
answered. What was under way then is not any more (no sentence is being
said, no recogniser listens), so :func:`settle` puts those tokens back to
rest; PELEA then plans the rest of the test from the observed state, which
asks again the question that was interrupted without counting a try.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from clarc.dsr.graph import DSRGraph
from clarc.dsr.journal import read_records, replay
from clarc.dsr.ontology import Ontology
from clarc.errors import UsageError

RESUME_AGENT = "session.resume"


@dataclass
class Interrupted:
    header: dict[str, Any]  # the session's start record
    graph: DSRGraph
    time: float  # the last moment the journal saw


def load(out: Path, ontology: Ontology) -> Interrupted:
    path = Path(out) / "journal.jsonl"
    if not path.exists():
        raise UsageError(f"{out} holds no session to resume (no journal.jsonl): "
                         "give the --out directory of the interrupted run")
    header: dict[str, Any] | None = None
    last = 0.0
    ended = False
    for _, rec in _records(path):
        if rec.get("kind") == "session" and rec.get("event") == "start" and header is None:
            header = rec
        if rec.get("kind") == "session" and rec.get("event") == "end":
            ended = True
        if isinstance(rec.get("time"), (int, float)):
            last = max(last, float(rec["time"]))
    if header is None:
        raise UsageError(f"{path} has no session start record: it is not a session journal")
    if ended:
        raise UsageError(f"the session in {out} ended already; nothing to resume")
    g = replay(_changesets(path), ontology=ontology, agent="session")
    return Interrupted(header, g, last)


def _records(path: Path) -> Any:
    """The journal's records; a last line cut by the crash is dropped."""
    lines = path.read_text(encoding="utf-8").splitlines()
    if lines and not lines[-1].rstrip().endswith("}"):
        path.write_text("\n".join(lines[:-1]) + ("\n" if len(lines) > 1 else ""), encoding="utf-8")
    return read_records(path)


def _changesets(path: Path) -> Any:
    from clarc.dsr.journal import read_journal
    return read_journal(path)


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
