"""One replica of a distributed DSR: a full copy of the graph, kept in step over a transport.

A :class:`Replica` wraps this process's :class:`~clarc.dsr.graph.DSRGraph`.
It watches the graph (``graph.subscribe``): each change set the process's
agents commit is stamped (the replica's Lamport clock, the next number of
its stream) and published on ``clarc/KEY/cs/AGENT``
(:mod:`clarc.dist.transport`, :mod:`clarc.dist.wire`). It receives the
other replicas' change sets and applies each one to the graph as **one**
transaction, stamped with the agent that made it, so the graph's
subscribers (the RETE matchers) see one change set, and every invariant
holds after it.

Delivery: each stream's change sets are applied in sequence order.
Duplicates are dropped; a change set that comes early is held until the
gap before it fills; a gap (a lost message, seen from a later one or from
another replica's ``seen`` vector) is filled from the history queryable
``clarc/KEY/history/AGENT``, which every replica serves from the change sets
it holds (the last ``history_limit`` per stream), or, when no history has
them any more, from the snapshot ``clarc/KEY/snapshot`` (the whole
replicated state, joined into this one). :meth:`Replica.sync` asks for what
may have been lost at the tail of each stream (call it now and then, and
after a partition heals).

The merge: the replicated state is per element the write with the highest
version (:mod:`clarc.dist.state`), and the graph shown is a function of it
that satisfies every invariant -- the conflict rule, written out in
:mod:`clarc.dist.merge`: last writer wins by ``(lamport, agent)``, ties to
the higher agent id; one RT parent, the latest set; one edge per exclusive
group, the latest set; an edge whose endpoint was deleted concurrently is
hidden; an RT cycle loses its oldest edge; what the ontology refuses is
dropped. Each conflict settled is a :class:`~clarc.dist.merge.Conflict`
(``on_conflict``, and :attr:`Replica.conflicts`).

Cost: a change set's ops update the state in O(its size); the graph is then
re-derived only where they may change what is shown (the elements written,
a node's edges when it is inserted or deleted, the RT edges into a node
whose parent changes and the RT cycle through it, the exclusive group of an
edge). A snapshot re-derives everything.

Threads: the replica is not thread-safe with respect to the graph. Give
``dispatch`` a function that runs a callable on the graph's thread, outside
any transaction (a scheduler's thread-safe ``call_soon``) when the
transport calls back from its own threads, as Zenoh does; queryables are
answered on the transport's thread, under the replica's lock.
"""

from __future__ import annotations

import collections
import threading
from typing import Any, Callable, Iterable

from clarc.dist import transport as keys
from clarc.dist import wire
from clarc.dist.merge import LWW, Conflict, Hidden, View, describe
from clarc.dist.state import Lost, State, Version
from clarc.dist.transport import Transport, Unsubscribe
from clarc.dist.wire import ChangeSetMsg, HistoryReply, HistoryRequest, SnapshotMsg, WireError
from clarc.dsr import values
from clarc.dsr.changes import (ChangeSet, DeleteEdge, DeleteNode, EdgeKey, InsertNode, Op, SetEdge,
                               UpdateNode, edge_name)
from clarc.dsr.errors import DSRError
from clarc.dsr.geometry import RT
from clarc.dsr.graph import DSRGraph
from clarc.dsr.journal import content_ops

MAX_HISTORY_REPLY = 1000
"""Change sets in one history reply (the requester asks again for the rest)."""

MAX_RECORDS = 10_000
"""Conflicts and problems kept on the replica (the callbacks get every one)."""


def _inline(fn: Callable[[], None]) -> None:
    fn()


class Replica:
    """A full replica of the DSR of ``session`` for this process's agent ``agent``.

    Args:
        session: the session key (one key chunk).
        agent: this replica's agent (its stream and liveliness token; the
            tie-breaker of equal Lamport clocks).
        graph: the process's graph (with the session's ontology); change sets
            its agents commit are published.
        transport: the network (:class:`~clarc.dist.netsim.SimTransport`, Zenoh).
        allowed_agents: if given, change sets from other agents are refused.
        history_limit: change sets kept per stream for the history queryable.
        on_conflict: called with each :class:`~clarc.dist.merge.Conflict` settled.
        on_problem: called with a one-line message for each message refused
            (malformed, another wire version, an undeclared agent, ...).
        dispatch: runs the handling of a received message (see "Threads").
        query_timeout: seconds to wait for snapshot and history replies.

    Call :meth:`join` to start, :meth:`close` to leave.
    """

    def __init__(self, session: str, agent: str, graph: DSRGraph, transport: Transport, *,
                 allowed_agents: Iterable[str] | None = None, history_limit: int = 10_000,
                 on_conflict: Callable[[Conflict], None] | None = None,
                 on_problem: Callable[[str], None] | None = None,
                 dispatch: Callable[[Callable[[], None]], None] | None = None,
                 query_timeout: float = 2.0, author_time: bool = False) -> None:
        self.session = keys.check_chunk(session, "session key")
        self.agent = keys.check_chunk(agent, "agent")
        self.graph = graph
        self.transport = transport
        self.allowed = frozenset(allowed_agents) if allowed_agents is not None else None
        self.history_limit = history_limit
        self.on_conflict = on_conflict
        self.on_problem = on_problem
        self.dispatch = dispatch or _inline
        self.query_timeout = query_timeout
        # A follower (clarc dsr watch) stamps a remote change set with its author's time,
        # so what it shows is on the session's clock, not the watcher's.
        self.author_time = author_time
        self.state = State()
        self.lamport = 0
        self.conflicts: collections.deque[Conflict] = collections.deque(maxlen=MAX_RECORDS)
        self.problems: collections.deque[str] = collections.deque(maxlen=MAX_RECORDS)
        self.stats = collections.Counter[str]()
        self._next: dict[str, int] = {}  # stream -> next seq to apply
        self._known: dict[str, int] = {}  # stream -> highest seq known to exist
        self._buffer: dict[str, dict[int, ChangeSetMsg]] = {}
        self._history: dict[str, collections.deque[ChangeSetMsg]] = {}
        self._by_version: dict[Version, ChangeSetMsg] = {}
        self._own: set[int] = set()  # graph seqs of the transactions this replica made
        self._lock = threading.RLock()
        self._unsubs: list[Unsubscribe] = []
        self._joined = False
        self._pending: list[ChangeSetMsg] = []  # received before join() finished
        self._deferred = False  # while joining: the state only; the graph is shown at the end
        # The graph shows the state as it is, nothing hidden or dropped by the conflict
        # rule: what the fast paths rely on (False from the first change set that was
        # not in step, or a merged graph the DSR refused, until a snapshot shows all).
        self._clean = True
        self._own_key = "/" + self.agent
        self._publish_key = keys.changesets(self.session, self.agent)

    def __repr__(self) -> str:
        return f"<Replica {self.session}/{self.agent} lamport={self.lamport}>"

    # ------------------------------------------------------------ public --

    @property
    def lock(self) -> threading.RLock:
        """Held while the replica changes the graph: hold it to read the graph
        from another thread (a watcher printing, a snapshot being saved)."""
        return self._lock

    @property
    def streams(self) -> dict[str, int]:
        """Stream -> last sequence number applied (this replica's own included)."""
        return {s: n - 1 for s, n in self._next.items() if n > 1}

    def join(self) -> "Replica":
        """Start: subscribe, fetch the snapshot, apply what came meanwhile, serve, go live.

        The subscription comes first and the snapshot second, so nothing
        published between them is missed. Content the graph already has is
        published as this replica's first change set (it wins over the snapshot).
        """
        with self._lock:
            t, s = self.transport, self.session
            self._unsubs.append(t.subscribe(keys.changesets(s), self._on_payload))
            self._fetch_snapshot(show=False)
            self._unsubs.append(t.serve(keys.snapshot(s), self._serve_snapshot))
            self._unsubs.append(t.serve(keys.history(s), self._serve_history))
            self._unsubs.append(self.graph.subscribe(self._on_local))
            self._joined = True
            if len(self.graph.nodes) or len(self.graph.edges):
                self._stamp_local(ChangeSet(agent=self.graph.agent, lamport=0,
                                            time=float(self.graph.clock()),
                                            ops=tuple(content_ops(self.graph))), integrate=False)
            pending, self._pending = self._pending, []
            self._deferred = True
            try:
                for m in pending:
                    self._offer(m, settle=False)
            finally:
                self._deferred = False
            self._show_all(self.agent)
            self._settle()
            self._unsubs.append(t.declare_alive(keys.alive(s, self.agent)))
            self._unsubs.append(t.watch_alive(keys.alive(s), self._on_alive))
        return self

    def sync(self) -> None:
        """Ask every known stream's history for what this replica may have missed."""
        with self._lock:
            for stream in sorted(set(self._next) | set(self._known)):
                if stream != self.agent:
                    self._recover(stream, force=True)
            self._settle()

    def catch_up(self, heads: dict[str, int]) -> bool:
        """Fetch what this replica lacks of ``heads`` (stream -> its last sequence number,
        as the streams' owners say); True when it has applied them all."""
        with self._lock:
            for stream, last in heads.items():
                self._note_known(stream, last)
            self._settle()
            return self.has(heads)

    def has(self, heads: dict[str, int]) -> bool:
        """Whether every stream of ``heads`` is applied up to its sequence number."""
        return all(self._next.get(s, 1) > n for s, n in heads.items() if s != self.agent)

    @property
    def head(self) -> int:
        """The last sequence number this replica published."""
        return self._next.get(self.agent, 1) - 1

    def close(self) -> None:
        """Leave the session: unsubscribe, stop serving, drop the liveliness token."""
        with self._lock:
            for u in reversed(self._unsubs):
                u()
            self._unsubs.clear()
            self._joined = False

    def snapshot_message(self) -> SnapshotMsg:
        """The whole replicated state, as the snapshot queryable serves it."""
        return SnapshotMsg(self.session, self.agent, self.lamport, self.streams, self.state)

    # ------------------------------------------------------- reporting --

    def _problem(self, text: str) -> None:
        self.stats["problems"] += 1
        self.problems.append(text)
        if self.on_problem is not None:
            self.on_problem(text)

    def _conflict(self, c: Conflict) -> None:
        self.stats["conflicts"] += 1
        self.conflicts.append(c)
        if self.on_conflict is not None:
            self.on_conflict(c)

    # --------------------------------------------------------- serving --

    def _serve_snapshot(self, key: str, request: bytes) -> bytes | None:
        with self._lock:
            if not self._joined:
                return None
            return wire.encode_snapshot(self.snapshot_message())

    def _serve_history(self, key: str, request: bytes) -> bytes | None:
        try:
            req = wire.decode_history_request(request)
        except WireError as e:
            self._problem(f"history query refused: {e}")
            return None
        with self._lock:
            if req.session != self.session:
                return None
            held = self._history.get(req.agent)
            if not held or held[-1].seq < req.from_seq:
                return None
            start = max(0, req.from_seq - held[0].seq)
            out = [held[i] for i in range(start, min(len(held), start + MAX_HISTORY_REPLY))]
            return wire.encode_history_reply(HistoryReply(self.session, req.agent, tuple(out)))

    # ------------------------------------------------------- receiving --

    def _on_payload(self, key: str, payload: bytes) -> None:
        if key.endswith(self._own_key):
            return  # our own publication, back from the network: not even decoded
        self.dispatch(lambda: self._receive(payload))

    def _receive(self, payload: bytes) -> None:
        with self._lock:
            try:
                m = wire.decode_changeset(payload)
            except WireError as e:
                self._problem(f"change set refused: {e}")
                return
            if not self._admit(m):
                return
            if not self._joined:
                self._pending.append(m)
                return
            self._offer(m)

    def _admit(self, m: ChangeSetMsg) -> bool:
        if m.session != self.session:
            self._problem(f"change set #{m.seq} from agent {m.agent!r} is for session "
                          f"{m.session!r}, not {self.session!r}: refused")
            return False
        if m.agent == self.agent:
            return False  # our own publication, back from the network
        if self.allowed is not None and m.agent not in self.allowed:
            self._problem(f"change set #{m.seq} from agent {m.agent!r} refused: {m.agent!r} is "
                          f"not an agent of session {self.session!r} (declared: "
                          f"{', '.join(sorted(self.allowed))})")
            return False
        return True

    def _offer(self, m: ChangeSetMsg, settle: bool = True) -> None:
        stream = m.agent
        nxt = self._next.get(stream, 1)
        self._note_known(stream, m.seq)
        for s, n in m.seen.items():
            self._note_known(s, n)
        if m.seq < nxt or m.seq in self._buffer.get(stream, {}):
            self.stats["duplicates"] += 1
            return
        self._buffer.setdefault(stream, {})[m.seq] = m
        self._drain(stream)
        if settle:
            self._settle()

    def _note_known(self, stream: str, seq: int) -> None:
        if stream != self.agent and seq > self._known.get(stream, 0):
            self._known[stream] = seq

    def _drain(self, stream: str) -> None:
        buf = self._buffer.get(stream)
        if not buf:
            return
        nxt = self._next.get(stream, 1)
        for seq in [s for s in buf if s < nxt]:
            del buf[seq]
        while nxt in buf:
            m = buf.pop(nxt)
            self._next[stream] = nxt + 1
            self._apply_remote(m)
            nxt += 1
        if buf:
            self.stats["held"] = sum(len(b) for b in self._buffer.values())

    def _gaps(self) -> list[str]:
        return sorted(s for s, n in self._known.items() if s != self.agent
                      and n >= self._next.get(s, 1))

    def _settle(self) -> None:
        """Fill every gap known: from the history, else from a snapshot."""
        for _ in range(8):  # each round fills what the previous one learnt of
            gaps = self._gaps()
            if not gaps:
                return
            progress = {s: self._next.get(s, 1) for s in gaps}
            for stream in gaps:
                self._recover(stream)
            if self._gaps():
                self._fetch_snapshot(show=True)
            if all(self._next.get(s, 1) == n for s, n in progress.items()):
                return  # nobody reachable has them (a partition): later, or at sync()

    def _recover(self, stream: str, force: bool = False) -> None:
        nxt = self._next.get(stream, 1)
        if not force and self._known.get(stream, 0) < nxt:
            return
        self.stats["history_queries"] += 1
        request = wire.encode_history_request(HistoryRequest(self.session, stream, nxt))
        for _ in range(1000):  # long gaps come in replies of MAX_HISTORY_REPLY
            got = 0
            for reply in self.transport.query(keys.history(self.session, stream), request,
                                              self.query_timeout):
                try:
                    rep = wire.decode_history_reply(reply)
                except WireError as e:
                    self._problem(f"history reply refused: {e}")
                    continue
                for m in rep.changesets:
                    if m.agent == stream and m.session == self.session and self._admit(m):
                        self._note_known(stream, m.seq)
                        if m.seq >= self._next.get(stream, 1):
                            self._buffer.setdefault(stream, {})[m.seq] = m
                            got += 1
            before = self._next.get(stream, 1)
            self._drain(stream)
            after = self._next.get(stream, 1)
            if after == before or got < MAX_HISTORY_REPLY:
                return
            request = wire.encode_history_request(HistoryRequest(self.session, stream, after))

    def _fetch_snapshot(self, show: bool) -> None:
        self.stats["snapshot_queries"] += 1
        joined = False
        for reply in self.transport.query(keys.snapshot(self.session), b"", self.query_timeout):
            try:
                snap = wire.decode_snapshot(reply)
            except WireError as e:
                self._problem(f"snapshot refused: {e}")
                continue
            if snap.session != self.session or snap.agent == self.agent:
                continue
            if self.allowed is not None and snap.agent not in self.allowed:
                self._problem(f"snapshot from agent {snap.agent!r} refused: not an agent of "
                              f"session {self.session!r}")
                continue
            self.state.join(snap.state)
            self.lamport = max(self.lamport, snap.lamport)
            for stream, last in snap.streams.items():
                if last + 1 > self._next.get(stream, 1):
                    self._next[stream] = last + 1
                    # What came before is in the state but not in this history: start it anew.
                    held = self._history.get(stream)
                    if held and held[-1].seq < last:
                        self._forget(stream)
                self._note_known(stream, last)
            joined = True
        if not joined:
            return
        for stream in list(self._buffer):
            self._drain(stream)
        if show:
            self._show_all(self.agent)

    # ------------------------------------------------------- history --

    def _remember(self, m: ChangeSetMsg) -> None:
        held = self._history.setdefault(m.agent, collections.deque())
        if held and held[-1].seq + 1 != m.seq:
            self._forget(m.agent)
            held = self._history.setdefault(m.agent, collections.deque())
        held.append(m)
        self._by_version[m.version] = m
        while len(held) > self.history_limit:
            old = held.popleft()
            self._by_version.pop(old.version, None)

    def _forget(self, stream: str) -> None:
        for m in self._history.pop(stream, ()):
            self._by_version.pop(m.version, None)

    # ---------------------------------------------------------- local --

    def _on_local(self, cs: ChangeSet) -> None:
        if cs.seq in self._own:
            self._own.discard(cs.seq)
            return
        with self._lock:
            try:
                self._stamp_local(cs, integrate=True)
            except Exception as e:  # never into the agent's edit: the change is committed locally
                self._problem(f"change set #{cs.seq} by {cs.agent!r} not replicated: "
                              f"{type(e).__name__}: {e}")

    def _stamp_local(self, cs: ChangeSet, integrate: bool) -> None:
        self.lamport += 1
        seq = self._next.get(self.agent, 1)
        self._next[self.agent] = seq + 1
        seen = {s: n - 1 for s, n in self._next.items() if s != self.agent and n > 1}
        author = cs.agent if cs.agent != self.agent else ""
        m = ChangeSetMsg(self.session, self.agent, seq, self.lamport, float(cs.time), cs.ops,
                         seen, author)
        self._remember(m)
        # Out first, then into this replica's state: what the message says is fixed
        # already, and the others need not wait for our bookkeeping.
        self.stats["published"] += 1
        self.transport.publish(self._publish_key, wire.encode_changeset(m))
        if integrate and (self._deferred or not self._clean):
            self._integrate(m)
        else:
            # The graph showed this state and took the change: no change set of
            # another is concurrent with one made here (its seen vector has them
            # all), so the state's view is the graph as it is now.
            for op in m.ops:
                self.state.apply(op, m.version)

    # ---------------------------------------------------------- merge --

    def _apply_remote(self, m: ChangeSetMsg) -> None:
        self.lamport = max(self.lamport, m.lamport)
        self._remember(m)
        # A process's own sub-authors (``pelea.plan``) publish on its stream.
        if self.allowed is not None and m.by not in self.allowed and m.by.split(".")[0] != m.agent:
            self._problem(f"change set #{m.seq} from agent {m.agent!r} refused: it was made by "
                          f"{m.by!r}, not an agent of session {self.session!r}")
            return
        self.stats["applied"] += 1
        if not self._deferred and self._clean:
            if self._in_step(m):
                if self._apply_direct(m):
                    return
            self._clean = False  # concurrent, or refused as it is: the merge decides from now on
        self._integrate(m)

    def _in_step(self, m: ChangeSetMsg) -> bool:
        """Whether ``m``'s sender had applied exactly the change sets this replica has: no
        change set is concurrent with ``m``, either way (a lockstep session's are all so)."""
        nxt = self._next
        if any(m.seen.get(s, 0) != n - 1 for s, n in nxt.items() if s != m.agent):
            return False
        return all(nxt.get(s, 1) - 1 == n for s, n in m.seen.items() if s != m.agent)

    def _apply_direct(self, m: ChangeSetMsg) -> bool:
        """A change set in step: this graph is the sender's before it, so its ops apply here
        as they did there (one transaction), and no conflict can arise; the state takes
        their versions. False (nothing changed) when the graph refuses them -- another
        ontology than the sender's: the merge decides then."""
        g = self.graph
        seq = g.seq + 1
        self._own.add(seq)
        clock = g.clock
        if self.author_time:
            g.clock = lambda: m.time
        try:
            g.apply(m.ops, agent=m.by)
        except DSRError:
            return False
        finally:
            g.clock = clock
            if g.seq < seq:
                self._own.discard(seq)
        self.stats["direct"] += 1
        for op in m.ops:
            self.state.apply(op, m.version)
        return True

    def _integrate(self, m: ChangeSetMsg) -> None:
        """Apply a change set's ops to the state, then show what they may change."""
        state = self.state
        nodes: dict[str, None] = {}
        existence: dict[str, None] = {}  # inserted or deleted: their edges may change
        edges: dict[EdgeKey, None] = {}
        for op in m.ops:
            if isinstance(op, (InsertNode, DeleteNode)):
                nodes[op.name] = existence[op.name] = None
            elif isinstance(op, UpdateNode):
                nodes[op.name] = None
            else:
                edges[(op.src, op.dst, op.label)] = None
        # RT children whose candidate parent may change, and the cycles through them.
        children = {k[1] for k in edges if k[2] == RT}
        for n in existence:
            children.add(n)
            children.update(state.rt_out.get(n, ()))
        before = View(state, self.graph.ontology)
        on_cycles = set()
        for c in children:
            on_cycles.update(before.cycle(c) or ())
        # The ops, with what they lost or overwrote.
        overwritten: list[tuple[str, Version]] = []
        for op in m.ops:
            lost = state.apply(op, m.version, overwritten)
            if lost is not None:
                self._lww(m, lost)
        for element, old in overwritten:
            self._lww_overwrite(m, element, old)
        if self._deferred:
            return
        view = View(state, self.graph.ontology)
        for c in children:
            on_cycles.update(view.cycle(c) or ())
        affected: dict[EdgeKey, None] = dict(edges)
        for n in existence:
            affected.update(state.incident.get(n, {}))
        for c in children | on_cycles:
            for src in state.rt_in.get(c, ()):
                affected[(src, c, RT)] = None
        ontology = self.graph.ontology
        if ontology is not None:
            for key in list(affected):
                src, dst, label = key
                for group in ontology.groups_of(label):
                    for other in group.labels:
                        if other in state.pairs.get((src, dst), {}):
                            affected[(src, dst, other)] = None
        self._show(view, nodes, affected, m.by, set(edges) | set(nodes), m.time)

    def _show_all(self, author: str) -> None:
        nodes = dict.fromkeys([*self.state.nodes, *self.graph.nodes])
        edges = dict.fromkeys([*self.state.edges, *self.graph.edges])
        self._clean = True
        self._show(View(self.state, self.graph.ontology), nodes, edges, author, set())
        self._clean = self._clean and self._shows_all()

    def _shows_all(self) -> bool:
        """Whether the graph shows every element of the state, with every attribute."""
        g = self.graph
        for name, reg in self.state.nodes.items():
            n = g.nodes.get(name)
            if reg.type is not None and (n is None or n.type != reg.type
                                         or len(n.attrs) != len(reg.present_attrs())):
                return False
        for key, ereg in self.state.edges.items():
            e = g.edges.get(key)
            if ereg.alive and (e is None or len(e.attrs) != len(ereg.present_attrs())):
                return False
        return True

    def _show(self, view: View, nodes: Iterable[str], edges: Iterable[EdgeKey], author: str,
              written: set[Any], time: float | None = None) -> None:
        """Make the graph show ``view`` for these elements, in one transaction."""
        g = self.graph
        drop_edges: list[Op] = []
        drop_nodes: list[Op] = []
        put_nodes: list[Op] = []
        put_edges: list[Op] = []
        renewed: set[str] = set()  # nodes deleted and inserted again: their edges go with them
        for name in nodes:
            want = view.node(name)
            have = g.nodes.get(name)
            if name in written:
                self._report_node(view, name, author)
            if want is None:
                if have is not None:
                    drop_nodes.append(DeleteNode(name))
                    renewed.add(name)
            elif have is None or have.type != want.type:
                if have is not None:
                    drop_nodes.append(DeleteNode(name))
                    renewed.add(name)
                put_nodes.append(InsertNode(name, want.type, want.attrs))
            elif not values.attrs_equal(dict(have.attrs), want.attrs):
                changed = {k: v for k, v in want.attrs.items()
                           if k not in have.attrs or not values.equal(have.attrs[k], v)}
                removed = tuple(k for k in have.attrs if k not in want.attrs)
                put_nodes.append(UpdateNode(name, changed, removed))
        for key in edges:
            want_attrs, why = view.edge(key)
            have_edge = g.edges.get(key)
            if why is not None and (key in written or have_edge is not None):
                self._report_hidden(view, key, why, author)
            elif key in written and want_attrs is not None:
                dropped = view.dropped_edge_attrs(key)
                if dropped:
                    self._conflict(Conflict("ontology", f"edge {edge_name(key)}",
                                            "the ontology", f"attributes {', '.join(dropped)}",
                                            author))
            if want_attrs is None:
                if have_edge is not None and key[0] not in renewed and key[1] not in renewed:
                    drop_edges.append(DeleteEdge(*key))
            elif (have_edge is None or key[0] in renewed or key[1] in renewed
                  or not values.attrs_equal(dict(have_edge.attrs), want_attrs)):
                put_edges.append(SetEdge(*key, want_attrs))
        ops = drop_edges + drop_nodes + put_nodes + put_edges
        if not ops:
            return
        seq = g.seq + 1
        self._own.add(seq)
        clock = g.clock
        if self.author_time and time is not None:
            g.clock = lambda: time
        try:
            g.apply(ops, agent=author)
        except DSRError as e:
            self._clean = False
            self._problem(f"the merged graph was refused by the DSR (a bug of the conflict "
                          f"rule; the replica shows the state before): {e}")
        finally:
            g.clock = clock
            if g.seq < seq:
                self._own.discard(seq)

    # ------------------------------------------------------ conflicts --

    def _concurrent(self, a: ChangeSetMsg, b_version: Version) -> bool:
        """Whether change set ``a`` and the one of ``b_version`` were made without
        either having seen the other (from their ``seen`` vectors)."""
        b = self._by_version.get(b_version)
        if b is None or b.agent == a.agent:
            return False
        return a.seen.get(b.agent, 0) < b.seq and b.seen.get(a.agent, 0) < a.seq

    def _lww(self, m: ChangeSetMsg, lost: Lost) -> None:
        if self._concurrent(m, lost.version):
            self._conflict(Conflict(LWW, lost.element, describe(lost.version),
                                    f"{lost.what} by {describe(m.version)}", m.by))

    def _lww_overwrite(self, m: ChangeSetMsg, element: str, old: Version) -> None:
        if self._concurrent(m, old):
            self._conflict(Conflict(LWW, element, describe(m.version), describe(old), m.by))

    def _report_node(self, view: View, name: str, author: str) -> None:
        hidden = view.node_hidden(name)
        if hidden is not None:
            self._conflict(Conflict(hidden.rule, f"node {name!r}", hidden.won, "the node", author))
            return
        shown = view.node(name)
        if shown is not None and shown.dropped:
            self._conflict(Conflict("ontology", f"node {name!r}", "the ontology",
                                    f"attributes {', '.join(shown.dropped)}", author))

    def _report_hidden(self, view: View, key: EdgeKey, why: Hidden, author: str) -> None:
        reg = self.state.edges.get(key)
        loser = describe(reg.set_version) if reg is not None else "?"
        self._conflict(Conflict(why.rule, f"edge {edge_name(key)}", why.won,
                                f"the edge set by {loser}", author))

    # ------------------------------------------------------- presence --

    def _on_alive(self, key: str, alive: bool) -> None:
        agent = key.rsplit("/", 1)[-1]
        if alive and agent != self.agent and agent not in self._next:
            with self._lock:
                self._known.setdefault(agent, 0)


class _Offline:
    """A transport that reaches nobody (for :func:`graph_of`)."""

    def publish(self, key: str, payload: bytes) -> None: ...

    def query(self, key_expr: str, payload: bytes = b"", timeout: float = 2.0) -> list[bytes]:
        return []


def graph_of(state: State, ontology: Any = None, agent: str = "replica") -> DSRGraph:
    """A new graph showing ``state`` under the conflict rule, derived from scratch.

    What every replica holding ``state`` must show (the tests compare them).
    """
    g = DSRGraph(agent=agent, ontology=ontology)
    r = Replica("offline", agent, g, _Offline())  # type: ignore[arg-type]
    r.state = state
    r._show_all(agent)
    if r.problems:
        raise DSRError(r.problems[0])
    return g


__all__ = ["Replica", "Conflict", "WireError", "graph_of"]
