"""The states a session and its items go through, as the DSR, the journal,
results.json and the store write them (plain strings: a ``StrEnum`` equals
its value, so data written before these types existed reads the same)."""

from __future__ import annotations

from enum import StrEnum


class SessionStatus(StrEnum):
    """Where a session is in its life (the store's ``sessions.status``; results' ``status``)."""

    SCHEDULED = "scheduled"
    """Booked for a patient and a protocol; the robot has not started it."""
    RUNNING = "running"
    """The robot is administering it now."""
    DONE = "done"
    """Finished; its results are stored."""
    INTERRUPTED = "interrupted"
    """Stopped before the end (patient left for good, robot fault); results may be partial."""


class ItemStatus(StrEnum):
    """Where an item is: the DSR's ``item {status}`` while the test runs, then results.json's."""

    PENDING = "pending"
    """Not asked yet (DSR)."""
    ASKING = "asking"
    """Being asked now (DSR)."""
    ANSWERED = "answered"
    """Answered and scored."""
    SKIPPED = "skipped"
    """Given up after its tries."""
    UNFINISHED = "unfinished"
    """Being asked when the session stopped (results, timeline)."""
    NOT_ASKED = "not_asked"
    """Never asked: the session stopped before it (results)."""
    PENDING_REVIEW = "pending_review"
    """Not administered by the robot: the clinician scores it in review (DSR, results, store)."""


RESOLVED = (ItemStatus.ANSWERED, ItemStatus.SKIPPED, ItemStatus.PENDING_REVIEW)
"""The outcomes an item's results are stored with."""
