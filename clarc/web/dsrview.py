"""The DSR viewer's model: a session's journal as the graph at any instant.

:class:`JournalView` reads a session's ``journal.jsonl`` and answers the web
console's time slider: :meth:`~JournalView.graph_at` is the DSR as it was at
a session time, laid out for drawing and ready for JSON, and
:meth:`~JournalView.firings` the rule firings (and plans, speech, errors)
around that instant. A live session keeps appending to its journal;
:meth:`~JournalView.refresh` reads only the lines added since the last call.

Times are session seconds, as ``clarc replay --at`` counts them: a
virtual-time journal from 0, a wall-clock one (stamps past 1e6) from its
first change set.

Rebuilding the graph does not replay the whole journal: a copy of the graph's
content is kept every ``checkpoint_every`` change sets, so a slider move
applies at most that many change sets to the nearest copy (and none at all
when it moves forward a little, the way "play" does).

>>> import tempfile, json, pathlib
>>> path = pathlib.Path(tempfile.mkdtemp()) / "journal.jsonl"
>>> ops = [{"op": "insert_node", "name": "world", "type": "world", "attrs": {}},
...        {"op": "insert_node", "name": "robot", "type": "robot", "attrs": {}},
...        {"op": "set_edge", "src": "world", "dst": "robot", "label": "RT",
...         "attrs": {"translation": [1, 0, 0]}}]
>>> _ = path.write_text(json.dumps({"kind": "changeset", "seq": 1, "agent": "doc",
...                                 "lamport": 1, "time": 0.0, "ops": ops}) + "\\n")
>>> view = JournalView(path)
>>> [(n["id"], n["x"], n["y"]) for n in view.graph_at(0.0)["nodes"]]
[('world', 0.0, 0.0), ('robot', 0.0, 1.0)]
"""

from __future__ import annotations

import bisect
import json
import math
import os
import threading
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from clarc.dsr import limits
from clarc.dsr.changes import ChangeSet, Op
from clarc.dsr.errors import DSRError, JournalError, excerpt
from clarc.dsr.geometry import RT
from clarc.dsr.graph import DSRGraph

# The journal's own bounded line parser: the same limits and messages as read_records.
from clarc.dsr.journal import CHANGESET, content_ops
from clarc.dsr.journal import _parse as parse_line
from clarc.errors import UsageError

WALL_CLOCK = 1e6
"""Journals stamped past this are wall-clock (epoch seconds) and count from their first change set."""

CHECKPOINT_EVERY = 200
"""Change sets between two kept copies of the graph: the most a slider move replays."""

MAX_FIRINGS = 50
"""The most records :meth:`JournalView.firings` returns (the nearest to the instant)."""

ROWS = 12
"""Rows in a column of the nodes outside the RT tree."""

TYPE_ORDER = ("world", "room", "robot", "person", "clinician", "device", "status", "test",
              "test_part", "item", "option", "plan", "plan_action")
"""The order of the type columns beside the tree; other types follow, alphabetically."""

_TEXT_CHARS = 240  # one line of the firings list
_VALUE_CHARS = 60  # one binding's value in it


class JournalView:
    """A session's journal, readable at any instant while it grows.

    Args:
        path: the session's ``journal.jsonl``.
        checkpoint_every: change sets between two kept copies of the graph.

    Raises:
        UsageError: no journal at ``path``.
        JournalError: the journal cannot be read, has a malformed line, or a
            change set the DSR rejects (at its line).

    The view is safe to share between the threads of a web server.
    """

    def __init__(self, path: str | Path, *, checkpoint_every: int = CHECKPOINT_EVERY) -> None:
        self.path = Path(path)
        if checkpoint_every < 1:
            raise UsageError(f"checkpoint_every must be at least 1, got {checkpoint_every}")
        if not self.path.is_file():
            raise UsageError(f"no such journal: {self.path} (has the session started?)")
        self.checkpoint_every = checkpoint_every
        self._lock = threading.RLock()
        self._reset()
        self.refresh()

    def _reset(self) -> None:
        self._file_id: tuple[int, int] | None = None  # which file the offset is in
        self._offset = 0  # bytes of the file read, up to the end of the last complete line
        self._lineno = 0
        self._changesets: list[ChangeSet] = []
        self._ends: list[float] = []  # running maximum of their times: replay stops at the first later one
        self._head = DSRGraph(agent="dsrview")  # the graph after every change set read
        # _checkpoints[i]: the content after i * checkpoint_every change sets.
        self._checkpoints: list[tuple[Op, ...]] = [()]
        self._cursor: tuple[int, DSRGraph] | None = None  # the last graph rebuilt, after k change sets
        self._times: list[float] = []  # the entries' journal times, in order
        self._entries: list[dict[str, Any]] = []

    # ----------------------------------------------------------- reading ---

    def refresh(self) -> int:
        """Read the lines appended since the last call; return how many records they held.

        A last line without its newline is being written: it is read next time.
        A journal that shrank, or is another file now, was replaced: it is read
        again from its start.

        Raises:
            JournalError: as for the constructor, at the new line.
        """
        with self._lock:
            data = self._read_new()
            end = data.rfind(b"\n") + 1
            if len(data) - end > limits.MAX_RECORD_BYTES:
                raise self._error(f"a record longer than {limits.MAX_RECORD_BYTES:,} bytes",
                                  self._lineno + data.count(b"\n", 0, end) + 1)
            count, start = 0, 0
            while start < end:
                stop = data.index(b"\n", start) + 1
                raw, lineno = data[start:stop], self._lineno + 1
                if len(raw) > limits.MAX_RECORD_BYTES:
                    raise self._error(f"a record longer than {limits.MAX_RECORD_BYTES:,} bytes", lineno)
                if raw.strip():
                    self._ingest(parse_line(raw, str(self.path), lineno), lineno)
                    count += 1
                self._lineno, self._offset, start = lineno, self._offset + len(raw), stop
            return count

    def _read_new(self) -> bytes:
        try:
            with self.path.open("rb") as f:
                st = os.fstat(f.fileno())
                if st.st_size < self._offset or (st.st_dev, st.st_ino) != self._file_id:
                    self._reset()
                    self._file_id = (st.st_dev, st.st_ino)
                f.seek(self._offset)
                return f.read()
        except OSError as e:
            raise JournalError(f"cannot read journal: {e.strerror or type(e).__name__}",
                               file=str(self.path)) from e

    def _error(self, message: str, lineno: int) -> JournalError:
        return JournalError(message, file=str(self.path), line=lineno, column=1,
                            hint="clarc writes no such record: the journal was altered")

    def _ingest(self, record: dict[str, Any], lineno: int) -> None:
        if record.get("kind", CHANGESET) != CHANGESET:
            entry = describe(record)
            if entry is not None:
                at = bisect.bisect_right(self._times, entry["time"])
                self._times.insert(at, entry["time"])
                self._entries.insert(at, entry)
            return
        try:
            cs = ChangeSet.from_dict(record)
        except (KeyError, TypeError, ValueError, AttributeError, IndexError, OverflowError) as e:
            raise self._error(f"malformed change set: {excerpt(str(e))}", lineno) from e
        try:
            self._head.apply(cs)
        except DSRError as e:
            raise JournalError(f"change set #{cs.seq} by {excerpt(cs.agent)} cannot be replayed: {e}",
                               file=str(self.path), line=lineno, column=1) from e
        self._changesets.append(cs)
        self._ends.append(max(self._ends[-1], cs.time) if self._ends else cs.time)
        if len(self._changesets) % self.checkpoint_every == 0:
            self._checkpoints.append(tuple(content_ops(self._head)))

    # ----------------------------------------------------------- queries ---

    @property
    def origin(self) -> float:
        """The journal time that counts as session time 0."""
        first = (self._changesets[0].time if self._changesets
                 else self._times[0] if self._times else 0.0)
        return first if first > WALL_CLOCK else 0.0

    def span(self) -> tuple[float, float]:
        """The first change set's and the last record's session times (0, 0 while empty)."""
        with self._lock:
            if not self._changesets and not self._times:
                return (0.0, 0.0)
            first = self._changesets[0].time if self._changesets else self._times[0]
            last = max(self._ends[-1] if self._ends else first, self._times[-1] if self._times else first)
            return (round(first - self.origin, 3), round(last - self.origin, 3))

    def graph_at(self, t: float | None = None) -> dict[str, Any]:
        """The DSR as it was at session time ``t`` (the latest, if ``None``), laid out.

        Returns:
            ``{"time", "span": [t0, t1], "changesets": applied, "nodes": [{"id",
            "type", "attrs", "x", "y"}], "edges": [{"src", "dst", "label",
            "attrs", "rt"}], "groups": [{"type", "x", "y"}]}``; values are
            JSON-ready (arrays as lists, floats to 3 decimals). Positions are
            in abstract units: one per tree level or row, one per column.
        """
        with self._lock:
            span = self.span()
            if t is None or not math.isfinite(t):
                t = span[1]
            k = bisect.bisect_right(self._ends, t + self.origin)
            g = self._graph_after(k)
            pos, groups = layout(g)
            nodes = [{"id": n.name, "type": n.type, "attrs": plain_attrs(n.attrs),
                      "x": pos[n.name][0], "y": pos[n.name][1]} for n in g.nodes.values()]
            edges = [{"src": e.src, "dst": e.dst, "label": e.label, "attrs": plain_attrs(e.attrs),
                      "rt": e.label == RT} for e in g.edges.values()]
            return {"time": round(t, 3), "span": list(span), "changesets": k,
                    "nodes": nodes, "edges": edges, "groups": groups}

    def _graph_after(self, k: int) -> DSRGraph:
        """The graph after the first ``k`` change sets (not to be edited)."""
        if k == len(self._changesets):
            return self._head
        every = self.checkpoint_every
        if self._cursor is not None and self._cursor[0] <= k <= self._cursor[0] + every:
            start, g = self._cursor
        else:
            start = k // every * every
            g = DSRGraph(agent="dsrview")
            if self._checkpoints[k // every]:
                g.apply(self._checkpoints[k // every])
        for cs in self._changesets[start:k]:
            g.apply(cs)
        self._cursor = (k, g)
        return g

    def firings(self, t: float, window: float = 5.0, *, limit: int = MAX_FIRINGS) -> list[dict[str, Any]]:
        """The rule firings, plans, speech and errors within ``window`` seconds of ``t``.

        Returns:
            ``[{"time", "agent", "rule", "text", "kind"}]`` sorted by time: the
            ``limit`` records nearest to ``t``. ``kind`` is ``firing``, ``say``,
            ``plan``, ``error``, ``note``, ``patient``, ``voice`` or ``session``.
            A firing is shown once, when it starts (and again if it fails).
        """
        with self._lock:
            lo = bisect.bisect_left(self._times, t + self.origin - window)
            hi = bisect.bisect_right(self._times, t + self.origin + window)
            near = sorted(range(lo, hi), key=lambda i: abs(self._times[i] - self.origin - t))[:limit]
            return [{**self._entries[i], "time": round(self._times[i] - self.origin, 3)}
                    for i in sorted(near)]


# ------------------------------------------------------------------ layout ---


def layout(g: DSRGraph) -> tuple[dict[str, tuple[float, float]], list[dict[str, Any]]]:
    """Positions of every node, and the headers of the type columns.

    The RT tree (or trees) is drawn top-down: a root at ``y = 0``, each child
    one level below its parent, leaves one unit apart in the order of their
    RT edges, each parent centred over its children. The other nodes stand
    in columns to the right, one or more columns per type (at most
    :data:`ROWS` rows each), in :data:`TYPE_ORDER`. The result depends only
    on the graph.
    """
    pos: dict[str, tuple[float, float]] = {}
    x = 0
    for root in g.nodes:
        if g.rt_parent(root) is None and g.rt_children(root):
            x = _place_tree(g, root, x, pos) + 1
    loose: dict[str, list[str]] = {}
    for n in g.nodes.values():
        if n.name not in pos:
            loose.setdefault(n.type, []).append(n.name)
    groups = []
    for type_ in sorted(loose, key=_type_rank):
        names = loose[type_]
        groups.append({"type": type_, "x": float(x), "y": -0.7})
        for i, name in enumerate(names):
            pos[name] = (float(x + i // ROWS), float(i % ROWS))
        x += -(-len(names) // ROWS)
    return pos, groups


def _place_tree(g: DSRGraph, root: str, x: int, pos: dict[str, tuple[float, float]]) -> int:
    """Place the RT tree under ``root``, leaves from column ``x``; return the next free column.

    Iterative (an RT chain may be thousands of nodes deep): children are
    placed before their parent, which then sits midway between its first and
    last child.
    """
    stack: list[tuple[str, int, bool]] = [(root, 0, False)]
    while stack:
        name, depth, children_placed = stack.pop()
        children = g.rt_children(name)
        if not children:
            pos[name] = (float(x), float(depth))
            x += 1
        elif children_placed:
            pos[name] = ((pos[children[0]][0] + pos[children[-1]][0]) / 2, float(depth))
        else:
            stack.append((name, depth, True))
            stack.extend((c, depth + 1, False) for c in reversed(children))
    return x


def _type_rank(type_: str) -> tuple[int, str]:
    return (TYPE_ORDER.index(type_) if type_ in TYPE_ORDER else len(TYPE_ORDER), type_)


# ------------------------------------------------------------------ values ---


def plain(value: Any) -> Any:
    """A JSON-ready copy of an attribute value: arrays as lists, floats to 3 decimals.

    >>> plain([np.eye(2), 1 / 3, float("nan"), True])
    [[[1.0, 0.0], [0.0, 1.0]], 0.333, 'nan', True]
    """
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        return plain(value.item())
    if isinstance(value, float):
        return round(value, 3) if math.isfinite(value) else repr(value)
    if value is None or isinstance(value, (str, int)):
        return value
    return str(value)


def plain_attrs(attrs: Mapping[str, Any]) -> dict[str, Any]:
    return {k: plain(v) for k, v in attrs.items()}


# ----------------------------------------------------------------- records ---


def describe(record: Mapping[str, Any]) -> dict[str, Any] | None:
    """A journal record (not a change set) as one line of the firings list, or ``None``.

    Returns ``{"time", "agent", "rule", "text", "kind"}`` with the record's own
    time. A firing's ``done`` phase is left out: its ``start`` already shows it.

    >>> describe({"kind": "firing", "time": 3.0, "agent": "speech", "rule": "start_speaking",
    ...           "phase": "start", "bindings": {"robot": "robot"},
    ...           "action": {"name": "say", "args": {"text": "Hello"}}})["text"]
    'says "Hello" (robot=robot)'
    """
    t = record.get("time")
    if not isinstance(t, (int, float)) or isinstance(t, bool) or not math.isfinite(t):
        return None
    kind = str(record.get("kind"))
    agent, rule = str(record.get("agent", kind)), str(record.get("rule", record.get("event", "")))
    if kind == "firing":
        phase = record.get("phase")
        if phase == "done":
            return None
        raw = record.get("bindings")
        bindings = _args(raw)
        action = record.get("action") if isinstance(record.get("action"), Mapping) else {}
        args = action.get("args") if isinstance(action.get("args"), Mapping) else {}
        if phase == "start" and action.get("name") == "say":
            said = str(args.get("text", ""))
            if isinstance(raw, Mapping):  # the sentence is often bound too: say it once
                bindings = _args({k: v for k, v in raw.items() if v != said})
            kind, text = "say", f"says {json.dumps(_cut(said, _TEXT_CHARS), ensure_ascii=False)} ({bindings})"
        elif phase == "start":
            text = bindings + (f" → {action.get('name')}({_args(args)})" if action else "")
        else:
            text = f"{phase}: {record.get('error') or ''} ({bindings})"
    elif kind == "plan":
        agent = "pelea"
        text = _plan_text(record)
    elif kind == "error":
        text = f"{record.get('phase') or 'error'}: {record.get('message', '')}"
    elif kind == "note":
        rule, text = "note", str(record.get("text", ""))
    elif kind == "patient":
        text = f"{record.get('item') or ''}: {record.get('detail', '')}"
    elif kind == "voice":
        text = str(record.get("message", ""))
    elif kind == "session":
        extra = {k: record.get(k) for k in ("protocol", "patient", "status", "reason") if record.get(k)}
        text = f"session {rule} {_args(extra)}"
    else:
        return None
    return {"time": float(t), "agent": agent, "rule": rule, "text": _cut(text, _TEXT_CHARS), "kind": kind}


def _plan_text(r: Mapping[str, Any]) -> str:
    event = r.get("event")
    if event == "step":
        return f"step {r.get('step')} {r.get('action')}: {r.get('state')}"
    steps = r.get("steps") if isinstance(r.get("steps"), list) else []
    actions = [f"{s.get('action')}({', '.join(map(str, s.get('args') or []))})"
               for s in steps if isinstance(s, Mapping)]
    reason = f" ({r.get('reason')})" if r.get("reason") else ""
    return f"{event}{reason}" + (f": {len(actions)} steps: {', '.join(actions)}" if actions else "")


def _args(values: Any) -> str:
    if not isinstance(values, Mapping):
        return ""
    return ", ".join(f"{k}={_short(v, _VALUE_CHARS)}" for k, v in values.items())


def _short(value: Any, chars: int) -> str:
    if isinstance(value, str) and value.isidentifier():
        return _cut(value, chars)
    try:
        text = json.dumps(plain(value), ensure_ascii=False)
    except (TypeError, ValueError):
        text = excerpt(value)
    return _cut(text, chars)


def _cut(text: str, chars: int) -> str:
    text = " ".join(text.split())  # one line
    return text if len(text) <= chars else text[:chars - 1] + "…"


__all__ = ["JournalView", "describe", "layout", "plain"]
