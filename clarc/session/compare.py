"""What keeps a session's total from being read as complete, and sessions side by side.

A total means what its protocol says only when every item has a final score.
:func:`gaps` says what a stored session lacks: items skipped, never asked, cut
short when it stopped, or waiting for the clinician's score; why it stopped;
and, when it can go on, the command that resumes it. :func:`compare` puts one
patient's administrations of one test item by item, with a warning for each
session whose total is incomplete. ``clarc sessions`` and the clinician's
console both read them.

The store keeps the items that have a result (answered, skipped, scored in
review); the items an interrupted session never asked are in the
``results.json`` of its output folder, or else in its protocol.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from clarc.errors import ClarcError, UsageError
from clarc.resources import load_resources
from clarc.session.protocol import load_protocol
from clarc.session.states import ItemStatus, SessionStatus
from clarc.session.store import Store

RESULTS_LIMIT = 16 * 2**20
"""The largest ``results.json`` read back from a session's folder, in bytes."""


@dataclass(frozen=True)
class Gaps:
    """What a session's total lacks (:func:`gaps`). Every list is in the protocol's order."""

    status: str
    items: list[str] = field(default_factory=list)  # every item of the session
    reason: str | None = None  # why it stopped, as the session wrote it
    skipped: list[str] = field(default_factory=list)  # asked, never answered, not scored in review
    unfinished: list[str] = field(default_factory=list)  # being asked when it stopped
    not_asked: list[str] = field(default_factory=list)  # the session stopped before them
    waiting: list[str] = field(default_factory=list)  # the clinician scores them, not yet
    unstored: list[str] = field(default_factory=list)  # answered before it stopped, stored once it ends
    has_results: bool = True
    resume: str | None = None  # the command that continues it, when it can go on

    @property
    def complete(self) -> bool:
        """Every item has a final score, and the session ended."""
        return self.status == SessionStatus.DONE and self.has_results and not (
            self.skipped or self.unfinished or self.not_asked or self.waiting)

    def summary(self) -> str:
        """One line: what is missing (empty when complete)."""
        parts = []
        if self.status != SessionStatus.DONE:
            parts.append(self.status + (f" ({self.reason})" if self.reason else ""))
        if not self.has_results and self.status != SessionStatus.SCHEDULED:
            parts.append("no results stored")
        for items, what in ((self.skipped, "skipped"), (self.unfinished, "cut short when it stopped"),
                            (self.not_asked, "not asked"), (self.waiting, "waiting for the clinician's score")):
            if items:
                parts.append(f"{len(items)} item(s) {what} ({', '.join(items)})")
        return "; ".join(parts)

    def as_dict(self) -> dict[str, Any]:
        return {**asdict(self), "complete": self.complete}


def written_results(s: dict[str, Any]) -> dict[str, Any]:
    """The ``results.json`` the session wrote in its output folder, if it is there and is this session's."""
    out = s.get("out_dir")
    if not out:
        return {}
    path = Path(out) / "results.json"
    try:
        if path.stat().st_size > RESULTS_LIMIT:
            return {}
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):  # moved, deleted, unreadable or half-edited: the store's view only
        return {}
    if not isinstance(data, dict) or data.get("patient") != s.get("patient") \
            or data.get("protocol") != s.get("protocol") or not isinstance(data.get("items"), dict):
        return {}
    return data


def _protocol_items(protocol: str) -> list[str]:
    try:
        spec = load_protocol(protocol, load_resources().folders("protocols"))
    except (ClarcError, OSError, ValueError):  # a protocol this clarc does not have
        return []
    return [i.id for i in spec.items]


def gaps(s: dict[str, Any]) -> Gaps:
    """What the session ``s`` (a :meth:`Store.session` dict) lacks, and why it stopped."""
    written = written_results(s)
    stored = s.get("items") or {}
    statuses = {n: (r.get("status") if isinstance(r, dict) else None) for n, r in written.get("items", {}).items()}
    order = list(statuses) or _protocol_items(s["protocol"])
    order += [n for n in stored if n not in order]
    if s.get("walk_s") is not None:  # a timed test: its result is the time; its items are extra
        order = list(stored)

    def outcome(n: str) -> str:
        if n in stored:
            return str(stored[n]["status"])
        return str(statuses.get(n) or ItemStatus.NOT_ASKED)

    status = str(s["status"])
    resume = None
    out = s.get("out_dir")
    journal = bool(out) and (Path(out) / "journal.jsonl").is_file()
    if journal and not s["has_results"] and status in (SessionStatus.INTERRUPTED, SessionStatus.RUNNING):
        resume = f"clarc run --resume {out}"
    stopped = status != SessionStatus.DONE and status != SessionStatus.SCHEDULED
    # A running session (or one killed while running) has written nothing yet: what it asked is not known.
    known = stopped and (bool(written) or status != SessionStatus.RUNNING)
    unasked = [n for n in order if n not in stored] if known else []
    resolved = (ItemStatus.ANSWERED, ItemStatus.SKIPPED, ItemStatus.PENDING_REVIEW)
    return Gaps(
        status=status,
        items=order,
        reason=(s.get("reason") or written.get("reason")) if stopped else None,
        skipped=[n for n in order if n in stored and outcome(n) == ItemStatus.SKIPPED
                 and stored[n].get("final_score") is None],  # a clinician's score fills it in
        unfinished=[n for n in unasked if outcome(n) == ItemStatus.UNFINISHED],
        not_asked=[n for n in unasked if outcome(n) not in (ItemStatus.UNFINISHED, *resolved)],
        waiting=[n for n in order if n in stored and stored[n].get("final_score") is None
                 and outcome(n) == ItemStatus.PENDING_REVIEW],
        unstored=[n for n in unasked if outcome(n) in resolved],
        has_results=bool(s["has_results"]),
        resume=resume)


def compare(store: Store, ids: list[int]) -> dict[str, Any]:
    """Sessions of one patient and protocol, item by item on their final scores, oldest first.

    Returns ``patient``, ``patient_name``, ``protocol``, ``max``, ``sessions``
    (the :meth:`Store.session` dicts), ``items`` (``{"item", "cells": [{"final",
    "robot", "status"}, ...]}`` one cell per session), ``totals`` (final totals,
    None without results), ``gaps`` (:class:`Gaps` per session) and ``notes``
    (a warning per session whose total is incomplete).

    Raises:
        UsageError: fewer than two different sessions, or of different patients or protocols.
        UnknownSessionError: an id not in the store.
    """
    sessions = [store.session(i) for i in dict.fromkeys(ids)]
    if len(sessions) < 2:
        raise UsageError("pick two or more different sessions to compare")
    first = sessions[0]
    for s in sessions[1:]:
        if s["patient"] != first["patient"] or s["protocol"] != first["protocol"]:
            raise UsageError(f"session {s['id']} is {s['protocol']} of {s['patient']}, session {first['id']} "
                             f"{first['protocol']} of {first['patient']}: compare one patient's administrations "
                             "of one test")
    sessions.sort(key=lambda s: (s.get("started") or "", s["id"]))
    found = [gaps(s) for s in sessions]
    names = list(dict.fromkeys(n for s, g in zip(sessions, found)
                               for n in [*s["items"], *g.unfinished, *g.not_asked]))
    items = []
    for n in names:
        cells = []
        for s, g in zip(sessions, found):
            c = s["items"].get(n, {})
            status = c.get("status") or ("unfinished" if n in g.unfinished else "not_asked" if n in g.not_asked
                                         else "not_stored" if n in g.unstored else
                                         "no_results" if not g.has_results else "missing")
            cells.append({"final": c.get("final_score"), "robot": c.get("score"), "status": status,
                          "reviewed": bool(c.get("reviews"))})
        items.append({"item": n, "cells": cells})
    totals = [s["final_total"] if s["has_results"] else None for s in sessions]
    notes = [f"session {s['id']}: {g.summary()}: its total is not comparable with a complete one"
             for s, g in zip(sessions, found) if not g.complete]
    return {"patient": first["patient"], "patient_name": first.get("patient_name"), "protocol": first["protocol"],
            "sessions": sessions, "items": items, "totals": totals, "gaps": found, "notes": notes,
            "max": first.get("max_total")}
