"""An in-process network for replicas: the :class:`~clarc.dist.transport.Transport`
protocol for N peers, deterministic with a seed, with faults.

>>> net = Network(seed=1)
>>> a, b = net.peer("a"), net.peer("b")
>>> got = []
>>> _ = b.subscribe("clarc/s/cs/*", lambda key, payload: got.append((key, payload)))
>>> a.publish("clarc/s/cs/a", b"hello")
>>> got                      # nothing is delivered until the network runs
[]
>>> net.run()
1
>>> got
[('clarc/s/cs/a', b'hello')]

Publications are queued and delivered by :meth:`Network.step` (one tick) or
:meth:`Network.run` (until nothing is in flight). Faults, each a
probability drawn from the seeded generator per delivery to another peer:
``drop`` (lost), ``duplicate`` (delivered twice), ``reorder`` (held back
1-3 extra ticks, so later messages overtake it), and ``delay`` (up to that
many ticks for every message). :meth:`Network.partition` splits the peers
into groups that cannot reach each other (messages in flight across the cut
are lost when they would arrive); :meth:`Network.heal` joins them again.
A peer's own subscriptions get its publications too, without faults (as in
Zenoh).

Queries are answered at once by every queryable whose key expression
intersects the query's, the querier's own included, except across a
partition (and each reply is lost with probability ``query_drop``).
Liveliness tokens are seen by the peers that can reach their owner:
a partition makes them disappear on the other side, a heal reappear.
"""

from __future__ import annotations

import heapq
import random
from dataclasses import dataclass, field
from typing import Callable, Iterable

from clarc.dist.transport import Unsubscribe


def intersects(a: str, b: str) -> bool:
    """Whether two key expressions (``*`` one chunk, ``**`` any number) share a key.

    >>> intersects("clarc/s/cs/*", "clarc/s/cs/speech"), intersects("clarc/**", "clarc/s/x")
    (True, True)
    >>> intersects("clarc/s/cs/*", "clarc/s/snapshot")
    False
    """
    return _inter(tuple(a.split("/")), tuple(b.split("/")))


def _inter(a: tuple[str, ...], b: tuple[str, ...]) -> bool:
    if not a or not b:
        return all(c == "**" for c in a + b)
    if a[0] == "**":
        return _inter(a[1:], b) or _inter(a, b[1:])
    if b[0] == "**":
        return _inter(a, b[1:]) or _inter(a[1:], b)
    if a[0] == "*" or b[0] == "*" or a[0] == b[0]:
        return _inter(a[1:], b[1:])
    return False


@dataclass(order=True)
class _Delivery:
    due: int
    order: int
    to: "SimTransport" = field(compare=False)
    sub: int = field(compare=False)
    key: str = field(compare=False)
    payload: bytes = field(compare=False)
    src: str = field(compare=False)


class Network:
    """N simulated peers on one network (see the module docstring).

    Args:
        seed: makes every fault reproducible.
        drop, duplicate, reorder, query_drop: probabilities in [0, 1].
        delay: each message takes 1 to ``1 + delay`` ticks.
    """

    def __init__(self, seed: int = 0, *, drop: float = 0.0, duplicate: float = 0.0,
                 reorder: float = 0.0, delay: int = 0, query_drop: float = 0.0) -> None:
        self.random = random.Random(seed)
        self.drop, self.duplicate, self.reorder = drop, duplicate, reorder
        self.delay, self.query_drop = delay, query_drop
        self.tick = 0
        self.peers: dict[str, SimTransport] = {}
        self._queue: list[_Delivery] = []
        self._order = 0
        self._group: dict[str, int] = {}  # peer -> partition group; absent: group 0
        self.stats = {"sent": 0, "delivered": 0, "dropped": 0, "duplicated": 0, "queries": 0}

    # ------------------------------------------------------------ peers --

    def peer(self, name: str) -> "SimTransport":
        """A new peer (its transport) called ``name``."""
        if name in self.peers:
            raise ValueError(f"a peer named {name!r} is already on the network")
        t = self.peers[name] = SimTransport(self, name)
        self._liveliness_changed()
        return t

    def reachable(self, a: str, b: str) -> bool:
        return a == b or self._group.get(a, 0) == self._group.get(b, 0)

    def partition(self, *groups: Iterable[str]) -> None:
        """Split the network: each group reaches only its members (peers named in no
        group stay together in one more group)."""
        self._group = {p: i + 1 for i, g in enumerate(groups) for p in g}
        self._liveliness_changed()

    def heal(self) -> None:
        """End every partition."""
        self._group = {}
        self._liveliness_changed()

    # ---------------------------------------------------------- running --

    @property
    def in_flight(self) -> int:
        return len(self._queue)

    def step(self) -> int:
        """Advance one tick and deliver what is due; the number delivered."""
        self.tick += 1
        n = 0
        while self._queue and self._queue[0].due <= self.tick:
            d = heapq.heappop(self._queue)
            if d.to.closed or not self.reachable(d.src, d.to.name):
                self.stats["dropped"] += 1
                continue
            callback = d.to._subs.get(d.sub)
            if callback is None:
                continue
            n += 1
            self.stats["delivered"] += 1
            callback[1](d.key, d.payload)
        return n

    def run(self, max_steps: int = 100_000) -> int:
        """Step until nothing is in flight (at most ``max_steps`` ticks); the number delivered."""
        n = 0
        for _ in range(max_steps):
            if not self._queue:
                break
            n += self.step()
        return n

    # -------------------------------------------------------- internals --

    def _send(self, src: "SimTransport", key: str, payload: bytes) -> None:
        self.stats["sent"] += 1
        for peer in self.peers.values():
            if peer.closed:
                continue
            for sub_id, (expr, _cb) in list(peer._subs.items()):
                if not intersects(expr, key):
                    continue
                if peer is src:
                    self._queue_delivery(1, peer, sub_id, key, payload, src.name)
                    continue
                r = self.random
                if r.random() < self.drop:
                    self.stats["dropped"] += 1
                    continue
                copies = 2 if r.random() < self.duplicate else 1
                self.stats["duplicated"] += copies - 1
                for _ in range(copies):
                    due = 1 + (r.randint(0, self.delay) if self.delay else 0)
                    if r.random() < self.reorder:
                        due += r.randint(1, 3)
                    self._queue_delivery(due, peer, sub_id, key, payload, src.name)

    def _queue_delivery(self, after: int, to: "SimTransport", sub: int, key: str,
                        payload: bytes, src: str) -> None:
        self._order += 1
        heapq.heappush(self._queue, _Delivery(self.tick + after, self._order, to, sub, key,
                                              payload, src))

    def _query(self, src: "SimTransport", key_expr: str, payload: bytes) -> list[bytes]:
        self.stats["queries"] += 1
        replies = []
        for peer in list(self.peers.values()):
            if peer.closed or not self.reachable(src.name, peer.name):
                continue
            for expr, handler in list(peer._serves.values()):
                if not intersects(expr, key_expr):
                    continue
                reply = handler(key_expr, payload)
                if reply is None:
                    continue
                if peer is not src and self.query_drop and self.random.random() < self.query_drop:
                    continue
                replies.append(reply)
        return replies

    def _liveliness_changed(self) -> None:
        for peer in list(self.peers.values()):
            for watch in list(peer._watches.values()):
                watch.refresh()

    def _tokens(self) -> list[tuple[str, str]]:
        return [(key, peer.name) for peer in self.peers.values() if not peer.closed
                for key in peer._tokens.values()]


class _Watch:
    def __init__(self, peer: "SimTransport", expr: str, callback: Callable[[str, bool], None]) -> None:
        self.peer, self.expr, self.callback = peer, expr, callback
        self.visible: set[str] = set()

    def refresh(self) -> None:
        net = self.peer.net
        now = {key for key, owner in net._tokens()
               if intersects(self.expr, key) and net.reachable(owner, self.peer.name)}
        for key in sorted(self.visible - now):
            self.callback(key, False)
        for key in sorted(now - self.visible):
            self.callback(key, True)
        self.visible = now


class SimTransport:
    """One peer's :class:`~clarc.dist.transport.Transport` on a :class:`Network`."""

    def __init__(self, net: Network, name: str) -> None:
        self.net = net
        self.name = name
        self.closed = False
        self._ids = 0
        self._subs: dict[int, tuple[str, Callable[[str, bytes], None]]] = {}
        self._serves: dict[int, tuple[str, Callable[[str, bytes], bytes | None]]] = {}
        self._tokens: dict[int, str] = {}
        self._watches: dict[int, _Watch] = {}

    def __repr__(self) -> str:
        return f"<SimTransport {self.name!r}{' closed' if self.closed else ''}>"

    def _id(self) -> int:
        self._ids += 1
        return self._ids

    def _check_open(self) -> None:
        if self.closed:
            raise RuntimeError(f"the transport of peer {self.name!r} is closed")

    def publish(self, key: str, payload: bytes) -> None:
        self._check_open()
        self.net._send(self, key, bytes(payload))

    def subscribe(self, key_expr: str, callback: Callable[[str, bytes], None]) -> Unsubscribe:
        self._check_open()
        i = self._id()
        self._subs[i] = (key_expr, callback)
        return lambda: self._subs.pop(i, None) and None

    def serve(self, key: str, handler: Callable[[str, bytes], bytes | None]) -> Unsubscribe:
        self._check_open()
        i = self._id()
        self._serves[i] = (key, handler)
        return lambda: self._serves.pop(i, None) and None

    def query(self, key_expr: str, payload: bytes = b"", timeout: float = 2.0) -> list[bytes]:
        self._check_open()
        return self.net._query(self, key_expr, bytes(payload))

    def declare_alive(self, key: str) -> Unsubscribe:
        self._check_open()
        i = self._id()
        self._tokens[i] = key
        self.net._liveliness_changed()

        def undeclare() -> None:
            if self._tokens.pop(i, None) is not None:
                self.net._liveliness_changed()
        return undeclare

    def watch_alive(self, key_expr: str, callback: Callable[[str, bool], None]) -> Unsubscribe:
        self._check_open()
        i = self._id()
        w = self._watches[i] = _Watch(self, key_expr, callback)
        w.refresh()
        return lambda: self._watches.pop(i, None) and None

    def close(self) -> None:
        """Leave the network: subscriptions, queryables and tokens go (a process that dies)."""
        if self.closed:
            return
        self.closed = True
        self._subs.clear()
        self._serves.clear()
        self._watches.clear()
        self._tokens.clear()
        self.net._liveliness_changed()
