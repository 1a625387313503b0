"""A session's DSR on the network: the session shares it, observers follow it.

:func:`share` attaches a :class:`~clarc.dist.replica.Replica` to a session's
graph (``clarc run --share KEY``): every change set the session commits is
published on ``clarc/KEY/cs/session``, its snapshot and history are served,
and its liveliness token says it runs. :func:`follow` is the other side
(``clarc dsr watch``, ``clarc dsr snapshot``): a replica of its own that
joins late (snapshot first, then the live stream, nothing missed between
them) and shows the session's graph as it changes.
"""

from __future__ import annotations

import os
import threading
from typing import Callable

from clarc.dist import transport as keys
from clarc.dist.replica import Replica
from clarc.dist.transport import Transport, TransportError
from clarc.dist.zenoh_transport import ZenohTransport
from clarc.dsr.graph import DSRGraph
from clarc.dsr.ontology import Ontology

SESSION_AGENT = "session"
"""The session process's stream (and liveliness token)."""


def share(graph: DSRGraph, key: str, transport: Transport, *,
          dispatch: Callable[[Callable[[], None]], None] | None = None,
          on_problem: Callable[[str], None] | None = None) -> Replica:
    """Publish ``graph`` as session ``key`` over ``transport``; returns the replica (close it).

    Observers only read: a change set any other process publishes for this
    session is refused (``on_problem`` says so) and the graph is unchanged.
    """
    return Replica(keys.check_chunk(key, "session key"), SESSION_AGENT, graph, transport,
                   allowed_agents=(), dispatch=dispatch, on_problem=on_problem).join()


def follow(key: str, connect: list[str], ontology: Ontology | None = None, *,
           on_problem: Callable[[str], None] | None = None,
           timeout: float = 5.0) -> tuple[Replica, Transport, threading.Event]:
    """A read-only replica of session ``key`` reached at ``connect``.

    Returns the replica (its ``graph`` is the session's DSR, kept up to
    date), the transport and an event set when the session's process is gone.

    Raises:
        TransportError: the endpoint cannot be reached, or no session ``key`` runs there.
    """
    keys.check_chunk(key, "session key")
    transport = ZenohTransport(listen=[], connect=connect)
    try:
        if not session_alive(transport, key, timeout):
            raise TransportError(f"no session {key!r} runs at {', '.join(connect)} (waited {timeout:g} s); "
                                 "start one with: clarc run --share KEY --listen ENDPOINT")
        graph = DSRGraph(ontology=ontology, agent=f"watch_{os.getpid()}")
        replica = Replica(key, graph.agent, graph, transport, on_problem=on_problem,
                          author_time=True).join()
        ended = threading.Event()
        transport.watch_alive(keys.alive(key, SESSION_AGENT),
                              lambda _key, alive: None if alive else ended.set())
    except BaseException:
        transport.close()
        raise
    return replica, transport, ended


def session_alive(transport: Transport, key: str, timeout: float) -> bool:
    """Whether session ``key``'s process is seen alive within ``timeout`` seconds."""
    seen = threading.Event()
    stop = transport.watch_alive(keys.alive(key, SESSION_AGENT), lambda _k, alive: alive and seen.set())
    try:
        return seen.wait(timeout)
    finally:
        stop()
