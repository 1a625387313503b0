"""A session's journal as lanes of time intervals: items, speech, waiting, absence, the walk.

:meth:`Timeline.from_records` reads the ``firing``, ``plan`` and ``error``
records of a journal (other kinds are ignored) and pairs the start of each
activity with its end. A journal cut mid-session (a crash, a kill) still
gives a timeline: intervals left open end at the last record's time, and an
item left open has the outcome ``"unfinished"``.

>>> tl = Timeline.from_records([
...     {"kind": "firing", "time": 1.0, "agent": "speech", "rule": "start_speaking",
...      "phase": "start", "action": {"name": "say", "args": {"text": "Hello"}}},
...     {"kind": "firing", "time": 2.5, "agent": "speech", "rule": "start_speaking",
...      "phase": "done"}])
>>> tl.speaking
[Span(start=1.0, end=2.5, label='Hello')]
>>> tl.duration
2.5
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping, NamedTuple

from clarc.dsr.journal import read_records
from clarc.session.states import ItemStatus

#: Rules that end a wait for an answer, and the label of the wait they end.
WAIT_ENDS = {("speech", "got_answer"): "voice", ("speech", "no_answer"): "silence",
             ("panel", "touched_option"): "touch", ("tablet", "pressed_button"): "tablet",
             ("speech", "asks_for_help"): "help"}
#: Journals stamped with wall-clock time (epoch seconds) are shifted to start at 0.
WALL_CLOCK = 1e6


class ItemSpan(NamedTuple):
    """One item of the protocol, from its first question to its answer or skip.

    ``outcome`` is ``"answered"``, ``"skipped"`` or ``"unfinished"`` (the
    journal ends before either).
    """

    item: str
    start: float
    end: float
    outcome: str


class Span(NamedTuple):
    """An interval of one lane; ``label`` says what filled it.

    Speaking: the sentence said. Waiting: how the wait ended (``voice``,
    ``touch``, ``tablet``, ``silence``, ``help``, or ``open`` when the journal
    ends first). Absent: ``"back"``, or ``"open"``.
    """

    start: float
    end: float
    label: str


def walk_phases(tl: Timeline) -> list[dict[str, Any]]:
    """The Get Up & Go walk phase by phase: from the sitting before the first standing up
    to the sitting down after it, each with how long the camera did not see the patient."""
    rise = next((i for i, s in enumerate(tl.walk) if s.label == "standing_up"), None)
    if rise is None:
        return []
    first = rise - 1 if rise > 0 and tl.walk[rise - 1].label == "sitting" else rise
    sit = next((i for i in range(rise, len(tl.walk)) if tl.walk[i].label == "sitting_down"), len(tl.walk) - 1)
    out = []
    for s in tl.walk[first:sit + 1]:
        unseen = sum(max(0.0, min(s.end, a.end) - max(s.start, a.start)) for a in tl.absent)
        out.append({"phase": s.label, "start": round(s.start, 2), "end": round(s.end, 2),
                    "seconds": round(s.end - s.start, 2), "out_of_view_s": round(unseen, 2)})
    return out


class Replan(NamedTuple):
    time: float
    reason: str


class Event(NamedTuple):
    """A point in time worth a clinician's attention.

    ``kind`` is ``"silence"``, ``"help"`` (``detail``: what the patient asked
    for), ``"clinician"`` (the clinician was called) or ``"failure"`` (an
    agent's action or rule failed, or PELEA found no plan; ``detail`` says
    which and why).
    """

    time: float
    kind: str
    detail: str


@dataclass
class Timeline:
    """The lanes of one session; times are seconds since the session started."""

    items: list[ItemSpan] = field(default_factory=list)
    speaking: list[Span] = field(default_factory=list)
    waiting: list[Span] = field(default_factory=list)
    absent: list[Span] = field(default_factory=list)
    walk: list[Span] = field(default_factory=list)  # the body tracker's phases (label: the phase)
    replans: list[Replan] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    duration: float = 0.0

    def count(self, kind: str) -> int:
        """How many events of ``kind`` the session had."""
        return sum(1 for e in self.events if e.kind == kind)

    @classmethod
    def from_journal(cls, path: str | Path) -> "Timeline":
        """The timeline of a journal file (JSON Lines).

        Raises:
            JournalError: an unreadable file or a malformed line.
        """

        return cls.from_records(record for _, record in read_records(path))

    @classmethod
    def from_records(cls, records: Iterable[Mapping[str, Any]]) -> "Timeline":
        """Pair the starts and ends recorded in a journal's records, in journal order."""
        return _Builder().feed(list(records))


def session_origin(records: list[Mapping[str, Any]]) -> float:
    """The time that counts as 0: the session's start in a wall-clock journal, else 0."""
    times = [float(r["time"]) for r in records if isinstance(r.get("time"), (int, float))]
    if not times or min(times) < WALL_CLOCK:
        return 0.0
    starts = [float(r["time"]) for r in records
              if r.get("kind") == "session" and r.get("event") == "start" and "time" in r]
    return starts[0] if starts else min(times)


class _Builder:
    """The state of one pass over the records: what is open, and since when."""

    def __init__(self) -> None:
        self.tl = Timeline()
        self.now = 0.0
        self.items: dict[str, float] = {}        # item -> start, in order of asking
        self.speaking: tuple[float, str] | None = None
        self.waiting: float | None = None
        self.absent: float | None = None
        self.phase: tuple[float, str] | None = None  # the body tracker's phase, since when

    def feed(self, records: list[Mapping[str, Any]]) -> Timeline:
        origin = session_origin(records)
        for r in records:
            t = r.get("time")
            if isinstance(t, (int, float)):
                self.now = max(self.now, float(t) - origin)
            kind = r.get("kind")
            if kind == "firing":
                self._firing(r)
            elif kind == "plan":
                self._plan(r)
            elif kind == "error":
                self._event("failure", f"{r.get('agent')}.{r.get('rule')}: {r.get('message', '')}")
        return self._close()

    # ------------------------------------------------------------ records --

    def _firing(self, r: Mapping[str, Any]) -> None:
        agent, rule, phase = str(r.get("agent")), str(r.get("rule")), r.get("phase")
        bindings = r.get("bindings") or {}
        if phase == "failed":
            self._event("failure", f"{agent}.{rule}: {r.get('error') or 'failed'}")
        if (agent, rule) == ("speech", "start_speaking"):
            if phase == "start":
                self._end_speaking()
                args = (r.get("action") or {}).get("args") or {}
                self.speaking = (self.now, str(args.get("text", "")))
            else:
                self._end_speaking()
            return
        if phase != "done":
            return
        if (agent, rule) == ("speech", "await_answer"):
            if self.waiting is None:
                self.waiting = self.now
        elif (agent, rule) in WAIT_ENDS:
            label = WAIT_ENDS[(agent, rule)]
            if self.waiting is not None:
                self.tl.waiting.append(Span(self.waiting, self.now, label))
                self.waiting = None
            if label == "silence":
                self._event("silence", "")
            elif label == "help":
                self._event("help", str(bindings.get("what", "") or ""))
        elif agent == "person" and rule == "person_left":
            if self.absent is None:
                self.absent = self.now
        elif agent == "person" and rule in ("person_found", "person_spotted"):
            if self.absent is not None:
                self.tl.absent.append(Span(self.absent, self.now, "back"))
                self.absent = None
        elif (agent, rule) == ("hmc", "body_phase") and bindings.get("phase"):
            self._end_phase()
            self.phase = (self.now, str(bindings["phase"]))
        elif agent == "pelea":
            self._pelea(rule, bindings)

    def _pelea(self, rule: str, bindings: Mapping[str, Any]) -> None:
        item = bindings.get("item")
        if rule == "call_clinician":
            self._event("clinician", str(item or ""))
        if item is None:
            return
        item = str(item)
        if rule == "ask":
            self.items.setdefault(item, self.now)
        elif rule in ("record_answer", "skip_item"):
            start = self.items.pop(item, self.now)
            self.tl.items.append(ItemSpan(item, start, self.now,
                                          ItemStatus.ANSWERED if rule == "record_answer" else ItemStatus.SKIPPED))

    def _plan(self, r: Mapping[str, Any]) -> None:
        if r.get("event") == "replanned":
            self.tl.replans.append(Replan(self.now, str(r.get("reason") or "")))
        elif r.get("event") == "failed":
            self._event("failure", f"PELEA found no plan: {r.get('reason') or 'no reason given'}")

    # ------------------------------------------------------------ helpers --

    def _event(self, kind: str, detail: str) -> None:
        self.tl.events.append(Event(self.now, kind, detail))

    def _end_phase(self) -> None:
        if self.phase is not None:
            self.tl.walk.append(Span(self.phase[0], self.now, self.phase[1]))
            self.phase = None

    def _end_speaking(self) -> None:
        if self.speaking is not None:
            self.tl.speaking.append(Span(self.speaking[0], self.now, self.speaking[1]))
            self.speaking = None

    def _close(self) -> Timeline:
        """End what the journal left open at its last record's time."""
        tl = self.tl
        tl.duration = self.now
        self._end_speaking()
        self._end_phase()
        if self.waiting is not None:
            tl.waiting.append(Span(self.waiting, self.now, "open"))
        if self.absent is not None:
            tl.absent.append(Span(self.absent, self.now, "open"))
        tl.items += [ItemSpan(item, start, self.now, ItemStatus.UNFINISHED) for item, start in self.items.items()]
        tl.items.sort(key=lambda s: s.start)
        return tl
