"""The control messages between a distributed session and its agent processes.

Besides the change sets (:mod:`clarc.dist.wire`), a session run with
``clarc run --distributed`` and its ``clarc agent`` processes talk on::

    clarc/KEY/config         queryable (the session): what an agent needs to start
    clarc/KEY/ctl/AGENT      the session -> AGENT: turns, barriers, replies, the patient's acts
    clarc/KEY/up/AGENT       AGENT -> the session: its records, turn ends, requests

Every message is a JSON object ``{"wire": 1, "kind": "ctl", "agent": A,
"type": T, ...}`` (``agent``: the agent it is from or for). Types:

- ``config`` (the config queryable's reply): the session's settings.
- ``hello`` (up): the agent runs (``running``: false when it cannot run in
  this session, with a ``reason``).
- ``sync`` (ctl) / ``ready`` (up): the barrier. ``heads`` is the last
  sequence number of every stream; the agent answers once its replica has
  applied all of them, with ``work`` (whether it has something to do at the
  session's time) and ``next`` (its next timer).
- ``turn`` (ctl) / ``done`` (up): the agent runs everything due by ``time``
  and answers with its stream's ``head`` and its ``next`` timer.
- ``rec`` (up): a journal record (a firing, a plan, a note).
- ``req`` (up) / ``rep`` (ctl): a service of the session (``store``,
  ``notify``, ``call``, ``end``, ``listen``), asked once the session has
  applied the asker's stream up to ``head``.
- ``act`` (ctl): the simulated patient acts on a device the agent owns
  (``role``, ``op``, ``args``), at the session's ``time``.
- ``stop`` (ctl) / ``bye`` (up): the session is over.

Decoding is bounded and checked like the change sets' (:func:`decode`
raises :class:`clarc.dist.wire.WireError` only).
"""

from __future__ import annotations

import json
from typing import Any

from clarc.dist import wire
from clarc.dist.transport import check_chunk
from clarc.dsr.errors import excerpt

TYPES = {
    "config": (), "hello": ("running",), "sync": ("n", "heads"), "ready": ("n", "work"),
    "turn": ("n", "time", "heads"), "done": ("n", "head"), "rec": ("record",),
    "req": ("id", "service", "head"), "rep": ("id",), "act": ("role", "op", "time"), "stop": (), "bye": (),
}
"""Each message type and the fields it must have."""

MAX_CONTROL_BYTES = wire.MAX_CHANGESET_BYTES


def config_key(session: str) -> str:
    return f"clarc/{check_chunk(session, 'session key')}/config"


def ctl_key(session: str, agent: str) -> str:
    return f"clarc/{check_chunk(session, 'session key')}/ctl/{check_chunk(agent, 'agent')}"


def up_key(session: str, agent: str = "*") -> str:
    who = agent if agent == "*" else check_chunk(agent, "agent")
    return f"clarc/{check_chunk(session, 'session key')}/up/{who}"


def encode(type_: str, agent: str, **fields: Any) -> bytes:
    if type_ not in TYPES:
        raise ValueError(f"unknown control message type {type_!r}")
    body = {"wire": wire.WIRE_VERSION, "kind": "ctl", "agent": agent, "type": type_, **fields}
    return json.dumps(body, separators=(",", ":"), ensure_ascii=False,
                      default=_plain).encode("utf-8")


def decode(payload: bytes) -> dict[str, Any]:
    """A control message, its type and fields checked.

    Raises:
        WireError: malformed, truncated, of another wire version, an unknown type.
    """
    d, r = wire.load(payload, "ctl", MAX_CONTROL_BYTES)
    r.chunk(d, "agent")
    t = d.get("type")
    if t not in TYPES:
        raise r.fail(f"unknown type {excerpt(t)} (known: {', '.join(TYPES)})")
    missing = [f for f in TYPES[t] if f not in d]
    if missing:
        raise r.fail(f"a {t!r} message without {', '.join(missing)}")
    if "heads" in d:
        d["heads"] = r.streams(d["heads"], "heads")
    for key in ("n", "id", "head"):
        if key in d:
            r.count(d, key)
    if "time" in d and (isinstance(d["time"], bool) or not isinstance(d["time"], (int, float))):
        raise r.fail("'time' must be a number")
    if t == "rec" and not (isinstance(d["record"], dict) and isinstance(d["record"].get("kind"), str)):
        raise r.fail("a record must be an object with a 'kind'")
    return d


def _plain(v: Any) -> Any:
    """What json cannot write as it is: a node (its name), a set, anything else as text."""
    name = getattr(v, "name", None)
    if isinstance(name, str):
        return name
    if isinstance(v, (set, frozenset, tuple)):
        return list(v)
    return str(v)
