"""The wire format of the distributed DSR: versioned, compact JSON.

Four kinds of message, each a JSON object with ``"wire": WIRE_VERSION`` and a
``"kind"``:

- ``cs`` -- one change set, published on ``clarc/KEY/cs/AGENT``::

    {"wire":1,"kind":"cs","session":"s1","agent":"speech","seq":12,"lamport":40,
     "time":3.5,"seen":{"hmc":7},"ops":[{"op":"update_node","name":"robot",...}]}

  ``agent`` is the replica that published it (its stream), ``seq`` that
  stream's sequence number (1, 2, 3, ... with no gaps), ``lamport`` the
  change set's Lamport clock, ``time`` its virtual or wall time, ``seen`` the
  last sequence number of every other stream applied at the publisher when
  it made the change set (which says what it had seen: concurrent writes are
  told apart from later ones), ``ops`` the ops as the DSR journal writes
  them (:meth:`clarc.dsr.changes.InsertNode.to_dict` and the others).
  ``author`` is added when the agent that made the change set is not the
  publishing replica's own (a process that runs several agents).
- ``snapshot`` -- the reply of the ``clarc/KEY/snapshot`` queryable: the
  whole replicated state (every element's registers with their versions,
  tombstones included; :mod:`clarc.dist.state`), each stream's last applied
  sequence number, and the replier's Lamport clock.
- ``history?`` / ``history`` -- a request ``{"agent": A, "from": N}`` on
  ``clarc/KEY/history/A`` and its reply: the change sets of stream ``A``
  from ``N`` on that the replier still holds (maybe fewer, maybe starting
  later: then the requester needs the snapshot).

Decoding is bounded like the journal (:mod:`clarc.dsr.limits`): the size
of a payload, the nesting depth, the digits of an integer. A payload that is
malformed, truncated, over a limit or of another wire version raises
:class:`WireError` with a one-line message; decoding raises nothing else.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from clarc.dist.state import AttrReg, NodeReg, State, Version
from clarc.dist.transport import check_chunk
from clarc.dsr import limits, values
from clarc.dsr.changes import Op, op_from_dict
from clarc.dsr.errors import excerpt
from clarc.dsr.snapshot_codec import plain_array_problem
from clarc.errors import ClarcError

WIRE_VERSION = 1
"""The version of this format; a replica refuses every other one."""

MAX_CHANGESET_BYTES = limits.MAX_RECORD_BYTES
"""One change set message (16 MiB; the journal's limit on one record)."""

MAX_REPLY_BYTES = 64 * limits.MAX_RECORD_BYTES
"""One snapshot or history reply (1 GiB; a 50,000-node DSR is about 10 MB)."""

MAX_AUTHOR_CHARS = 200

KINDS = {"cs": "change set", "snapshot": "snapshot reply", "history?": "history request",
         "history": "history reply", "ctl": "control message"}


class WireError(ClarcError, ValueError):
    """A message from the network cannot be read: malformed, truncated, over a
    limit, or of another wire version. The replica that got it is unchanged."""


@dataclass(frozen=True)
class ChangeSetMsg:
    """One change set on the wire (see the module docstring for the fields)."""

    session: str
    agent: str
    seq: int
    lamport: int
    time: float
    ops: tuple[Op, ...]
    seen: Mapping[str, int] = field(default_factory=dict)
    author: str = ""  # "" means ``agent``

    @property
    def by(self) -> str:
        """The agent that made the change set."""
        return self.author or self.agent

    @property
    def version(self) -> Version:
        return (self.lamport, self.agent)


@dataclass
class SnapshotMsg:
    """The whole replicated state, as one replica holds it."""

    session: str
    agent: str
    lamport: int
    streams: dict[str, int]  # stream -> last applied seq
    state: State


@dataclass(frozen=True)
class HistoryRequest:
    session: str
    agent: str
    from_seq: int


@dataclass(frozen=True)
class HistoryReply:
    session: str
    agent: str
    changesets: tuple[ChangeSetMsg, ...]


# ------------------------------------------------------------- encoding ---


def _dumps(obj: Any) -> bytes:
    # ASCII: a string with a lone surrogate (which no UTF-8 can carry) still encodes.
    return _ENCODER.encode(obj).encode("ascii")


def _cs_dict(m: ChangeSetMsg) -> dict[str, Any]:
    d: dict[str, Any] = {"wire": WIRE_VERSION, "kind": "cs", "session": m.session,
                         "agent": m.agent, "seq": m.seq, "lamport": m.lamport, "time": m.time,
                         "seen": dict(m.seen), "ops": [op.to_dict() for op in m.ops]}
    if m.author and m.author != m.agent:
        d["author"] = m.author
    return d


def encode_changeset(m: ChangeSetMsg) -> bytes:
    return _dumps(_cs_dict(m))


def _attrs_out(attrs: dict[str, AttrReg]) -> dict[str, list[Any]]:
    return {k: ([ver[0], ver[1], values.to_plain(v)] if present else [ver[0], ver[1]])
            for k, (ver, present, v) in attrs.items()}


def encode_snapshot(m: SnapshotMsg) -> bytes:
    s = m.state
    nodes = [[name, r.version[0], r.version[1], r.type, _attrs_out(r.attrs)]
             for name, r in s.nodes.items()]
    edges = [[k[0], k[1], k[2], r.version[0], r.version[1], r.alive, r.set_version[0],
              r.set_version[1], _attrs_out(r.attrs)] for k, r in s.edges.items()]
    return _dumps({"wire": WIRE_VERSION, "kind": "snapshot", "session": m.session,
                   "agent": m.agent, "lamport": m.lamport, "streams": m.streams,
                   "nodes": nodes, "edges": edges})


def encode_history_request(m: HistoryRequest) -> bytes:
    return _dumps({"wire": WIRE_VERSION, "kind": "history?", "session": m.session,
                   "agent": m.agent, "from": m.from_seq})


def encode_history_reply(m: HistoryReply) -> bytes:
    return _dumps({"wire": WIRE_VERSION, "kind": "history", "session": m.session,
                   "agent": m.agent, "changesets": [_cs_dict(c) for c in m.changesets]})


# ------------------------------------------------------------- decoding ---


class _BigInt(ValueError):
    pass


class _Constant(ValueError):
    pass


class _Chunk:
    """``_CHUNK.match(text)``: whether ``text`` is a session key or agent name."""

    @staticmethod
    def match(text: Any) -> bool:
        try:
            return isinstance(text, str) and bool(check_chunk(text, "name"))
        except ValueError:
            return False


_CHUNK = _Chunk()


def _bounded_int(digits: str) -> int:
    if len(digits.lstrip("-")) > limits.MAX_INT_DIGITS:
        raise _BigInt(digits)
    return int(digits)


def _no_constant(name: str) -> Any:
    raise _Constant(name)  # NaN / Infinity are not JSON; clarc writes {"__float__": ...}


# One encoder and one decoder for every message (json.dumps/loads with options
# build a new one per call: a few microseconds on every change set).
_ENCODER = json.JSONEncoder(separators=(",", ":"), allow_nan=False)
_DECODER = json.JSONDecoder(parse_int=_bounded_int, parse_constant=_no_constant)


class _Reader:
    """Field checks that fail with one WireError naming the message and the field."""

    def __init__(self, what: str) -> None:
        self.what = what

    def fail(self, message: str) -> WireError:
        return WireError(f"{self.what}: {message}")

    def get(self, d: Mapping[str, Any], key: str, kind: type | tuple[type, ...], label: str) -> Any:
        if key not in d:
            raise self.fail(f"missing field {key!r}")
        v = d[key]
        if not isinstance(v, kind) or (kind is int and isinstance(v, bool)):
            raise self.fail(f"field {key!r} must be {label}, got {excerpt(v)}")
        return v

    def chunk(self, d: Mapping[str, Any], key: str) -> str:
        v = self.get(d, key, str, "a string")
        if not _CHUNK.match(v):
            raise self.fail(f"field {key!r} is not a session key or agent name: {excerpt(v)}")
        return str(v)

    def count(self, d: Mapping[str, Any], key: str, least: int = 0) -> int:
        v = self.get(d, key, int, "an integer")
        if isinstance(v, bool) or v < least:
            raise self.fail(f"field {key!r} must be an integer of at least {least}, got {excerpt(v)}")
        return int(v)

    def version(self, lamport: Any, agent: Any, where: str) -> Version:
        if (not isinstance(lamport, int) or isinstance(lamport, bool) or lamport < 0
                or not isinstance(agent, str)):
            raise self.fail(f"{where}: a version is (lamport >= 0, agent), got "
                            f"{excerpt(lamport)}, {excerpt(agent)}")
        return (lamport, agent)

    def streams(self, v: Any, key: str) -> dict[str, int]:
        if not isinstance(v, dict):
            raise self.fail(f"field {key!r} must map agents to sequence numbers")
        for a, n in v.items():
            if not _CHUNK.match(a) or not isinstance(n, int) or isinstance(n, bool) or n < 0:
                raise self.fail(f"field {key!r}: {excerpt(a)}: {excerpt(n)} is not an agent "
                                "and a sequence number")
        return dict(v)

    def attr_value(self, v: Any, where: str) -> Any:
        try:
            return values.from_plain(v)
        except (TypeError, ValueError, KeyError, AttributeError, OverflowError) as e:
            raise self.fail(f"{where}: bad value ({excerpt(str(e))[1:-1]})") from e


_OP_FIELDS = {"insert_node": ("name", "type"), "update_node": ("name",),
              "delete_node": ("name",), "set_edge": ("src", "dst", "label"),
              "update_edge": ("src", "dst", "label"), "delete_edge": ("src", "dst", "label")}


def _op(r: _Reader, d: Any, i: int) -> Op:
    where = f"op {i}"
    if not isinstance(d, dict):
        raise r.fail(f"{where} must be an object, got {excerpt(d)}")
    kind = d.get("op")
    if not isinstance(kind, str) or kind not in _OP_FIELDS:
        raise r.fail(f"{where}: unknown op {excerpt(kind)}")
    for key in _OP_FIELDS[kind]:
        if not isinstance(d.get(key), str):
            raise r.fail(f"{where} ({kind}): field {key!r} must be a string")
    attrs = d.get("attrs", {})
    if not isinstance(attrs, dict):
        raise r.fail(f"{where} ({kind}): 'attrs' must be an object")
    removed = d.get("removed", [])
    if not isinstance(removed, list) or not all(isinstance(k, str) for k in removed):
        raise r.fail(f"{where} ({kind}): 'removed' must be a list of attribute names")
    try:
        return op_from_dict(d)
    except (KeyError, TypeError, ValueError, AttributeError, IndexError, OverflowError) as e:
        raise r.fail(f"{where} ({kind}): {excerpt(str(e))[1:-1]}") from e


def load(payload: bytes, kind: str, limit: int) -> tuple[dict[str, Any], "_Reader"]:
    """The JSON object of a payload of ``kind`` (one of :data:`KINDS`), checked as every
    message is (size, UTF-8, nesting, integers, wire version), and a field checker.

    Raises:
        WireError: as every decoder here.
    """
    return _load(payload, kind, limit)


def _load(payload: bytes, kind: str, limit: int) -> tuple[dict[str, Any], _Reader]:
    """The JSON object of a payload of ``kind``, its wire version checked."""
    what = KINDS[kind]
    if not isinstance(payload, (bytes, bytearray, memoryview)):
        raise WireError(f"a {what} must be bytes, got {type(payload).__name__}")
    if len(payload) > limit:
        raise WireError(f"a {what} of {len(payload):,} bytes, over the limit of {limit:,}")
    try:
        text = bytes(payload).decode("utf-8")
    except UnicodeDecodeError as e:
        raise WireError(f"a {what} that is not UTF-8 (byte {e.start})") from e
    if limits.too_deep(text) is not None:
        raise WireError(f"a {what} nesting values deeper than {limits.MAX_DEPTH} levels")
    try:
        d = _DECODER.decode(text)
    except json.JSONDecodeError as e:
        raise WireError(f"a {what} that is not JSON ({e.msg} at byte {e.pos}): "
                        "truncated or corrupted on the way") from e
    except _BigInt as e:
        raise WireError(f"a {what} with an integer of more than {limits.MAX_INT_DIGITS} "
                        "digits") from e
    except _Constant as e:
        raise WireError(f"a {what} with {e.args[0]}, which JSON has not (clarc writes "
                        "{\"__float__\": ...})") from e
    except RecursionError as e:  # not reached under MAX_DEPTH; no input gives a traceback
        raise WireError(f"a {what} nesting values too deeply") from e
    if not isinstance(d, dict) or "wire" not in d:
        raise WireError(f"a {what} that is not a clarc message (no 'wire' field)")
    sender = d.get("agent")
    who = f"agent {sender!r}" if isinstance(sender, str) and _CHUNK.match(sender) else "an unnamed peer"
    version = d["wire"]
    if version != WIRE_VERSION or isinstance(version, bool):
        raise WireError(f"{what} from {who} uses wire version {excerpt(version)}; this replica "
                        f"speaks version {WIRE_VERSION}: run the same clarc version on every machine")
    if d.get("kind") != kind:
        raise WireError(f"expected a {what} from {who}, got kind {excerpt(d.get('kind'))}")
    if '"__array__"' in text:
        problem = plain_array_problem(d)
        if problem:
            raise WireError(f"{what} from {who}: an array value: {problem}")
    return d, _Reader(f"{what} from {who}")


def _changeset(r: _Reader, d: Any) -> ChangeSetMsg:
    if not isinstance(d, dict):
        raise r.fail(f"a change set must be an object, got {excerpt(d)}")
    session = r.chunk(d, "session")
    agent = r.chunk(d, "agent")
    seq = r.count(d, "seq", 1)
    lamport = r.count(d, "lamport", 1)
    t = r.get(d, "time", (int, float), "a number")
    if isinstance(t, bool) or not math.isfinite(t):
        raise r.fail(f"field 'time' must be a finite number, got {excerpt(t)}")
    seen = r.streams(d.get("seen", {}), "seen")
    author = d.get("author", "")
    if not isinstance(author, str) or len(author) > MAX_AUTHOR_CHARS:
        raise r.fail(f"field 'author' must be a string of at most {MAX_AUTHOR_CHARS} characters")
    ops = r.get(d, "ops", list, "a list of ops")
    return ChangeSetMsg(session, agent, seq, lamport, float(t),
                        tuple(_op(r, o, i) for i, o in enumerate(ops)), seen, author)


def decode_changeset(payload: bytes) -> ChangeSetMsg:
    """Raises: WireError."""
    d, r = _load(payload, "cs", MAX_CHANGESET_BYTES)
    return _changeset(r, d)


def _attrs_in(r: _Reader, raw: Any, where: str) -> dict[str, AttrReg]:
    if not isinstance(raw, dict):
        raise r.fail(f"{where}: attributes must be an object")
    out: dict[str, AttrReg] = {}
    for k, reg in raw.items():
        if not isinstance(reg, list) or len(reg) not in (2, 3):
            raise r.fail(f"{where}: attribute {excerpt(k)} must be [lamport, agent(, value)]")
        ver = r.version(reg[0], reg[1], f"{where} attribute {excerpt(k)}")
        out[k] = (ver, True, r.attr_value(reg[2], f"{where} attribute {excerpt(k)}")) \
            if len(reg) == 3 else (ver, False, None)
    return out


def _check_row(r: _Reader, row: Any, n: int, what: str) -> list[Any]:
    if not isinstance(row, list) or len(row) != n:
        raise r.fail(f"{what} {excerpt(row)} is not a row of {n} fields")
    return row


def decode_snapshot(payload: bytes) -> SnapshotMsg:
    """Raises: WireError."""
    d, r = _load(payload, "snapshot", MAX_REPLY_BYTES)
    session = r.chunk(d, "session")
    agent = r.chunk(d, "agent")
    lamport = r.count(d, "lamport")
    streams = r.streams(d.get("streams"), "streams")
    state = State()
    for row in r.get(d, "nodes", list, "a list"):
        name, lam, ag, type_, attrs = _check_row(r, row, 5, "node")
        if not isinstance(name, str) or not (type_ is None or isinstance(type_, str)):
            raise r.fail(f"node {excerpt(name)}: name and type must be strings")
        where = f"node {excerpt(name)}"
        state.nodes[name] = NodeReg(r.version(lam, ag, where), type_, _attrs_in(r, attrs, where))
    for row in r.get(d, "edges", list, "a list"):
        src, dst, label, lam, ag, alive, slam, sag, attrs = _check_row(r, row, 9, "edge")
        if not (isinstance(src, str) and isinstance(dst, str) and isinstance(label, str)):
            raise r.fail(f"edge {excerpt(row[:3])}: src, dst and label must be strings")
        if not isinstance(alive, bool):
            raise r.fail(f"edge {src} -{label}-> {dst}: 'alive' must be true or false")
        where = f"edge {src} -{label}-> {dst}"
        reg = state.edge((src, dst, label))
        reg.version = r.version(lam, ag, where)
        reg.alive = alive
        reg.set_version = r.version(slam, sag, where)
        reg.attrs = _attrs_in(r, attrs, where)
    return SnapshotMsg(session, agent, lamport, streams, state)


def decode_history_request(payload: bytes) -> HistoryRequest:
    """Raises: WireError."""
    d, r = _load(payload, "history?", MAX_CHANGESET_BYTES)
    return HistoryRequest(r.chunk(d, "session"), r.chunk(d, "agent"), r.count(d, "from", 1))


def decode_history_reply(payload: bytes) -> HistoryReply:
    """Raises: WireError."""
    d, r = _load(payload, "history", MAX_REPLY_BYTES)
    session = r.chunk(d, "session")
    agent = r.chunk(d, "agent")
    return HistoryReply(session, agent, tuple(_changeset(r, c) for c in
                                              r.get(d, "changesets", list, "a list")))


DECODERS: dict[str, Callable[[bytes], Any]] = {
    "cs": decode_changeset, "snapshot": decode_snapshot,
    "history?": decode_history_request, "history": decode_history_reply}
