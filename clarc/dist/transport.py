"""What replication needs of a network, and where a session's traffic goes.

A :class:`Transport` publishes and subscribes payloads (bytes) under keys,
serves and sends queries (a snapshot, a stretch of history), and tells who
is alive (liveliness tokens). :mod:`clarc.dist.zenoh_transport` implements
it over Zenoh; :mod:`clarc.dist.netsim` in process, with faults.

Key layout of one session (``KEY`` is the session key)::

    clarc/KEY/cs/AGENT         change sets published by AGENT's replica
    clarc/KEY/snapshot         queryable: the whole replicated state
    clarc/KEY/history/AGENT    queryable: AGENT's change sets from a sequence number
    clarc/KEY/alive/AGENT      liveliness token of AGENT's process
"""

from __future__ import annotations

import re
from typing import Callable, Protocol

from clarc.errors import ClarcError

Unsubscribe = Callable[[], None]


class TransportError(ClarcError):
    """The network of a session could not be set up or used (a peer unreachable, Zenoh missing)."""


_KEY = re.compile(r"^[A-Za-z0-9_.-]{1,64}$")
"""A session key or an agent name: one key-expression chunk, no wildcards."""


class Transport(Protocol):
    def publish(self, key: str, payload: bytes) -> None:
        """Send ``payload`` to every subscriber of ``key`` (best effort, in order per publisher)."""
        ...

    def subscribe(self, key_expr: str, callback: Callable[[str, bytes], None]) -> Unsubscribe:
        """``callback(key, payload)`` for every publication matching ``key_expr``
        (``*`` matches one chunk, ``**`` any number)."""
        ...

    def serve(self, key: str, handler: Callable[[str, bytes], bytes | None]) -> Unsubscribe:
        """Answer queries on ``key``: ``handler(key, request) -> reply`` (None: no reply)."""
        ...

    def query(self, key_expr: str, payload: bytes = b"", timeout: float = 2.0) -> list[bytes]:
        """The replies of every queryable matching ``key_expr`` within ``timeout`` seconds."""
        ...

    def declare_alive(self, key: str) -> Unsubscribe:
        """Declare a liveliness token (gone when undeclared, or when the process dies)."""
        ...

    def watch_alive(self, key_expr: str, callback: Callable[[str, bool], None]) -> Unsubscribe:
        """``callback(key, alive)`` when a token matching ``key_expr`` appears or disappears
        (tokens alive when the watch starts are reported too)."""
        ...

    def close(self) -> None: ...


def check_chunk(text: str, what: str) -> str:
    """A session key or agent name usable as one key chunk, or ValueError saying why."""
    if not _KEY.match(text):
        raise ValueError(f"{what} {text[:70]!r} must be 1-64 letters, digits, '_', '.' or '-'")
    return text


def changesets(session: str, agent: str = "*") -> str:
    return f"clarc/{check_chunk(session, 'session key')}/cs/{agent if agent == '*' else check_chunk(agent, 'agent')}"


def snapshot(session: str) -> str:
    return f"clarc/{check_chunk(session, 'session key')}/snapshot"


def history(session: str, agent: str = "*") -> str:
    return f"clarc/{check_chunk(session, 'session key')}/history/{agent if agent == '*' else check_chunk(agent, 'agent')}"


def alive(session: str, agent: str = "*") -> str:
    return f"clarc/{check_chunk(session, 'session key')}/alive/{agent if agent == '*' else check_chunk(agent, 'agent')}"
