"""The Deep State Representation: a multi-labelled directed graph.

>>> g = DSRGraph(agent="doc")
>>> _ = g.insert_node("world", "world")
>>> _ = g.insert_node("person", "person")
>>> _ = g.insert_or_assign_edge("world", "person", "RT", translation=[1.2, 0, 0])
>>> (g.transform("world", "person") @ [0, 0, 0, 1]).tolist()
[1.2, 0.0, 0.0, 1.0]

Every edit is an op (``clarc.dsr.changes``). Edits inside ``transaction()``
are applied together or not at all; each committed transaction (a single
edit outside one is its own) becomes one :class:`ChangeSet` for subscribers.
Invariants (see :mod:`clarc.dsr.invariants`) are checked on every change; a
violation rolls the whole change set back and raises a :class:`DSRError`.

The graph owns the elements and their indexes; what is computed from them
lives beside it and reads it through :mod:`clarc.dsr.view`: the invariants,
the kinematic chains (:mod:`clarc.dsr.kinematics`, behind ``transform``) and
the snapshot format (:mod:`clarc.dsr.snapshot_codec`, behind
``to_snapshot``/``from_snapshot``).
"""

from __future__ import annotations

import contextlib
import time
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Callable, Iterable, Iterator, Mapping

import numpy as np

from clarc.dsr import invariants, snapshot_codec, values
from clarc.dsr.changes import (ChangeSet, DeleteEdge, DeleteNode, Delta, Edge, EdgeKey,
                               InsertNode, Node, Op, SetEdge, UpdateEdge, UpdateNode, edge_name)
from clarc.dsr.errors import ClarcError, DSRError, InvariantError, NotFoundError, SubscriberError
from clarc.dsr.geometry import RT
from clarc.dsr.kinematics import Kinematics
from clarc.dsr.ontology import Ontology

if TYPE_CHECKING:
    import networkx as nx

Subscriber = Callable[[ChangeSet], None]


def _merge(attrs: Mapping[str, Any] | None, kw: dict[str, Any]) -> Mapping[str, Any]:
    # Only read (the graph keeps checked copies): no copy when there is one source.
    if not kw:
        return attrs if attrs is not None else kw
    if not attrs:
        return kw
    return {**attrs, **kw}


class _Transaction:
    __slots__ = ("agent", "ops", "undo")

    def __init__(self, agent: str) -> None:
        self.agent = agent
        self.ops: list[Op] = []
        # (kind, key, old value or None), in order of mutation: enough to roll
        # back, and to derive what the change set touched.
        self.undo: list[tuple[str, Any, Any]] = []


class DSRGraph:
    """The shared world model.

    Args:
        agent: the author stamped on change sets made through this handle.
        ontology: checked on every change (an :class:`Ontology` or the path of an
            ontology file); ``None`` runs the graph generic.
        clock: the time stamped on change sets (wall or simulated seconds).
        cache_transforms: keep computed transforms until an RT edge changes.
    """

    def __init__(self, agent: str = "clarc", ontology: Ontology | str | Path | None = None,
                 clock: Callable[[], float] = time.time, cache_transforms: bool = True) -> None:
        self.agent = agent
        # An ontology object, or the path of an ontology file.
        self.ontology = Ontology.load(ontology) if isinstance(ontology, (str, Path)) else ontology
        self.clock = clock
        self.cache_transforms = cache_transforms
        self._nodes: dict[str, Node] = {}
        self._edges: dict[EdgeKey, Edge] = {}
        self._out: dict[str, dict[EdgeKey, None]] = {}
        self._in: dict[str, dict[EdgeKey, None]] = {}
        self._by_type: dict[str, dict[str, None]] = {}
        self._by_label: dict[str, dict[EdgeKey, None]] = {}
        # RT parents are a set while a transaction is open (a re-parenting may
        # add the new parent before deleting the old); single at commit.
        self._rt_parents: dict[str, dict[str, None]] = {}
        self._rt_children: dict[str, dict[str, None]] = {}
        self._kinematics = Kinematics(self)  # transforms and their caches
        self._tx: _Transaction | None = None
        self._subscribers: tuple[Subscriber, ...] = ()  # a tuple: replaced, never changed
        self._pending: list[ChangeSet] = []
        self._notifying = False
        self.lamport = 0
        self.seq = 0
        self._order = 0  # insertion counter: keeps iteration order across rollbacks

    # ---------------------------------------------------------- views ---

    @property
    def nodes(self) -> Mapping[str, Node]:
        """Live read-only view: name -> :class:`Node`."""
        return MappingProxyType(self._nodes)

    @property
    def edges(self) -> Mapping[EdgeKey, Edge]:
        """Live read-only view: (src, dst, label) -> :class:`Edge`."""
        return MappingProxyType(self._edges)

    def __contains__(self, name: object) -> bool:
        return name in self._nodes

    def __len__(self) -> int:
        return len(self._nodes)

    def __repr__(self) -> str:
        return f"<DSRGraph agent={self.agent!r} nodes={len(self._nodes)} edges={len(self._edges)}>"

    def same_as(self, other: "DSRGraph") -> bool:
        """Same nodes and edges with equal attributes (order does not matter)."""
        return (self._nodes.keys() == other._nodes.keys()
                and self._edges.keys() == other._edges.keys()
                and all(n == other._nodes[k] for k, n in self._nodes.items())
                and all(e == other._edges[k] for k, e in self._edges.items()))

    # -------------------------------------------------------- queries ---

    def get_node(self, name: str) -> Node | None:
        """The node called ``name``, or ``None``."""
        return self._nodes.get(name)

    def get_edge(self, src: str, dst: str, label: str) -> Edge | None:
        """The edge ``src -label-> dst``, or ``None``."""
        return self._edges.get((src, dst, label))

    def get_nodes_by_type(self, type: str) -> list[Node]:
        """All nodes of a type, in insertion order."""
        return [self._nodes[n] for n in self._by_type.get(type, ())]

    def get_edges(self, src: str | None = None, dst: str | None = None,
                  label: str | None = None) -> list[Edge]:
        """Edges filtered by any of source, destination and label."""
        if src is None and dst is None and label is None:
            return list(self._edges.values())
        candidates: list[Iterable[EdgeKey]] = []
        if src is not None:
            candidates.append(self._out.get(src, {}))
        if dst is not None:
            candidates.append(self._in.get(dst, {}))
        if label is not None:
            candidates.append(self._by_label.get(label, {}))
        smallest = min(candidates, key=len)  # type: ignore[arg-type]
        return [self._edges[k] for k in smallest
                if (src is None or k[0] == src) and (dst is None or k[1] == dst)
                and (label is None or k[2] == label)]

    def rt_parent(self, name: str) -> str | None:
        """The RT parent of a node (its frame of reference), if any."""
        parents = self._rt_parents.get(name)
        return next(iter(parents)) if parents else None

    def rt_parents(self, name: str) -> list[str]:
        """Every RT parent of a node: at most one, except inside a transaction
        that re-parents it (the invariants check there is one at commit)."""
        return list(self._rt_parents.get(name, ()))

    def rt_children(self, name: str) -> list[str]:
        return list(self._rt_children.get(name, ()))

    # ---------------------------------------------------------- edits ---

    # Attributes are keyword arguments; ``attrs={...}`` also takes them, for
    # names that collide with the parameters (a person's ``name``).
    #
    # An edit outside a transaction takes the one-edit path (``_one``): it is
    # checked whole before anything changes, applied, and published as its
    # change set, without an undo log. The edits that can break a rule checked
    # at commit (a new RT edge: one parent, no cycle; deleting a node with its
    # edges) take the transaction's path instead; an exclusive group is
    # checked before the new edge is put in.

    def insert_node(self, name: str, type: str, attrs: Mapping[str, Any] | None = None,
                    **kw: Any) -> Node:
        """Insert a new node. Raises :class:`InvariantError` if the name is taken."""
        attrs = _merge(attrs, kw)
        if self._tx is None:
            self._one(*self._insert_node(name, type, attrs, self.agent, None))
        else:
            self._submit(InsertNode(name, type, attrs))
        return self._nodes[name]

    def update_node(self, name: str, attrs: Mapping[str, Any] | None = None, **kw: Any) -> Node:
        """Set attributes of a node (others are kept)."""
        attrs = _merge(attrs, kw)
        if self._tx is None:
            self._one(*self._update_node(name, attrs, (), self.agent, None))
        else:
            self._submit(UpdateNode(name, attrs))
        return self._nodes[name]

    def remove_node_attrs(self, name: str, *keys: str) -> Node:
        """Remove attributes of a node."""
        self._submit(UpdateNode(name, {}, tuple(keys)))
        return self._nodes[name]

    def delete_node(self, name: str) -> None:
        """Delete a node and all its edges (one change set)."""
        self._submit(DeleteNode(name))

    def insert_or_assign_edge(self, src: str, dst: str, label: str,
                              attrs: Mapping[str, Any] | None = None, **kw: Any) -> Edge:
        """Insert ``src -label-> dst``, or replace all its attributes."""
        attrs = _merge(attrs, kw)
        key = (src, dst, label)
        if self._tx is None and (label != RT or key in self._edges):
            self._one(*self._set_edge(key, attrs, self.agent, None))
        else:
            self._submit(SetEdge(src, dst, label, attrs))
        return self._edges[key]

    def update_edge(self, src: str, dst: str, label: str, attrs: Mapping[str, Any] | None = None,
                    **kw: Any) -> Edge:
        """Set attributes of an existing edge (others are kept)."""
        attrs = _merge(attrs, kw)
        key = (src, dst, label)
        if self._tx is None:
            self._one(*self._update_edge(key, attrs, (), self.agent, None))
        else:
            self._submit(UpdateEdge(src, dst, label, attrs))
        return self._edges[key]

    def remove_edge_attrs(self, src: str, dst: str, label: str, *keys: str) -> Edge:
        self._submit(UpdateEdge(src, dst, label, {}, tuple(keys)))
        return self._edges[(src, dst, label)]

    def delete_edge(self, src: str, dst: str, label: str) -> None:
        if self._tx is None:
            self._one(*self._delete_edge((src, dst, label), self.agent, None))
        else:
            self._submit(DeleteEdge(src, dst, label))

    def apply(self, ops: Iterable[Op] | ChangeSet, agent: str | None = None) -> ChangeSet | None:
        """Apply ops (or another graph's change set) atomically.

        A :class:`ChangeSet` keeps its author, and this graph's Lamport clock
        moves past its stamp. Returns the committed change set, or ``None``
        if nothing changed.
        """
        if isinstance(ops, ChangeSet):
            self.lamport = max(self.lamport, ops.lamport - 1)
            agent = agent or ops.agent
        with self.transaction(agent=agent):
            for op in ops:
                self._submit(op)
        return self._last_committed

    @contextlib.contextmanager
    def transaction(self, agent: str | None = None) -> Iterator["DSRGraph"]:
        """Group edits into one atomic change set.

        Nested transactions join the outer one; an exception leaving a nested
        block undoes that block's edits only, and leaving the outer block
        undoes everything.
        """
        if self._tx is not None:
            tx = self._tx
            mark = (len(tx.ops), len(tx.undo))
            try:
                yield self
            except BaseException:
                self._rollback(tx, *mark)
                raise
            return
        tx = self._open(agent or self.agent)
        try:
            yield self
        except BaseException:
            self._abort(tx)
            raise
        self._close(tx)

    # ------------------------------------------------------- geometry ---

    def transform(self, dst: str, src: str) -> np.ndarray:
        """The 4x4 transform mapping coordinates in ``src``'s frame to ``dst``'s.

        Equivalently, the pose of ``src`` in the frame of ``dst``. Computed
        along the kinematic chain through the closest common ancestor
        (:mod:`clarc.dsr.kinematics`), cached unless ``cache_transforms`` is off.

        Raises:
            NotFoundError: a node does not exist.
            GeometryError: the two nodes are not in the same RT tree.
        """
        return self._kinematics.transform(dst, src, agent=self.agent,
                                          cached=self.cache_transforms)

    def transform_point(self, dst: str, src: str, xyz: Iterable[float]) -> np.ndarray:
        """A point given in ``src``'s frame, expressed in ``dst``'s frame."""
        return self._kinematics.transform_point(dst, src, xyz, agent=self.agent,
                                                cached=self.cache_transforms)

    # -------------------------------------------------------- subscribe ---

    def subscribe(self, callback: Subscriber) -> Callable[[], None]:
        """Call ``callback(change_set)`` after every commit; returns an unsubscribe."""
        self._subscribers = self._subscribers + (callback,)

        def unsubscribe() -> None:
            subs = list(self._subscribers)
            if callback in subs:
                subs.remove(callback)
                self._subscribers = tuple(subs)
        return unsubscribe

    # ------------------------------------------------------ conversion ---

    def to_networkx(self) -> "nx.MultiDiGraph":
        """A networkx copy: node attrs plus ``type``; edges keyed by label."""
        # Imported here, not above: networkx takes a quarter of a second to import, and
        # every process of a distributed session (and every CLI call) would pay it.
        import networkx as nx
        out = nx.MultiDiGraph()
        for n in self._nodes.values():
            out.add_node(n.name, type=n.type, **dict(n.attrs))
        for e in self._edges.values():
            out.add_edge(e.src, e.dst, key=e.label, label=e.label, **dict(e.attrs))
        return out

    def to_snapshot(self) -> dict[str, Any]:
        """The graph as snapshot data (:func:`clarc.dsr.snapshot_codec.to_snapshot`)."""
        return snapshot_codec.to_snapshot(self)

    @classmethod
    def from_snapshot(cls, data: Any, *, agent: str = "clarc",
                      ontology: Ontology | str | Path | None = None,
                      source: str = "<snapshot>") -> "DSRGraph":
        """A new graph built from snapshot data in one transaction.

        Raises:
            SnapshotError: bad structure or values, or an element the DSR
                rejects, at the line of the element.
        """
        g = cls(agent=agent, ontology=ontology)  # the ontology is read before the data
        decoded = snapshot_codec.decode(data, source)
        try:
            g.apply(decoded.ops)
        except DSRError as e:
            raise decoded.rejected(e) from e
        return g

    # ------------------------------------------------------- internals ---

    def _submit(self, op: Op) -> None:
        if self._tx is None:
            # One edit outside a transaction that needs the transaction's checks:
            # the same steps as transaction(), without the generator machinery.
            tx = self._open(self.agent)
            try:
                self._apply_op(op, tx)
            except BaseException:
                self._abort(tx)
                raise
            self._close(tx)
            return
        tx = self._tx
        mark = (len(tx.ops), len(tx.undo))
        try:
            self._apply_op(op, tx)
        except DSRError:
            self._rollback(tx, *mark)
            raise

    def _apply_op(self, op: Op, tx: _Transaction) -> None:
        agent = tx.agent
        if isinstance(op, InsertNode):
            done = self._insert_node(op.name, op.type, op.attrs, agent, tx)[0]
        elif isinstance(op, UpdateNode):
            done = self._update_node(op.name, op.attrs, op.removed, agent, tx)[0]
        elif isinstance(op, DeleteNode):
            self._need_node(op.name, agent)
            incident = list(self._out.get(op.name, ())) + [
                k for k in self._in.get(op.name, ()) if k[0] != op.name]
            for key in incident:
                self._drop_edge(key, tx)
                tx.ops.append(DeleteEdge(*key))
            self._drop_node(op.name, tx)
            done = op
        elif isinstance(op, SetEdge):
            done = self._set_edge((op.src, op.dst, op.label), op.attrs, agent, tx)[0]
        elif isinstance(op, UpdateEdge):
            done = self._update_edge((op.src, op.dst, op.label), op.attrs, op.removed, agent,
                                     tx)[0]
        elif isinstance(op, DeleteEdge):
            done = self._delete_edge((op.src, op.dst, op.label), agent, tx)[0]
        else:
            raise InvariantError(f"not an op: {op!r}", rule="op", agent=agent)
        tx.ops.append(done)

    # One method per edit: every check first, then the change (through the four
    # primitive mutators, with ``tx``'s undo log, or none for the one-edit path).
    # Each returns the op to journal (the checked copy) and, for the one-edit
    # path, the delta (None when nothing changed: an update to the values an
    # element has leaves it as it is; the transaction's commit computes its net
    # deltas itself).

    def _insert_node(self, name: str, type_: str, attrs: Mapping[str, Any], agent: str,
                     tx: _Transaction | None) -> tuple[Op, Delta | None]:
        invariants.check_new_node(self, name, type_, agent)
        attrs = self._attrs(attrs, agent, "node", name)
        if self.ontology is not None:
            self.ontology.check_node(name, type_, attrs, agent)
        node = Node(name, type_, attrs)
        self._put_node(node, tx)
        op = _new(InsertNode, (name, type_, attrs))
        return op, (None if tx is not None else _new(Delta, ("node", name, None, node)))

    def _update_node(self, name: str, attrs: Mapping[str, Any], removed: Iterable[str],
                     agent: str, tx: _Transaction | None) -> tuple[Op, Delta | None]:
        old = self._need_node(name, agent)
        changes = self._attrs(attrs, agent, "node", name)
        if self.ontology is not None:
            self.ontology.check_node(name, old.type, changes, agent)
        removed = tuple(removed)
        op = _new(UpdateNode, (name, changes, removed))
        if _unchanged(old.attrs, changes, removed):
            return op, None  # the node stays as it is (the same object)
        node = Node(name, old.type, _updated(old.attrs, changes, removed))
        self._put_node(node, tx)
        return op, _new(Delta, ("node", name, old, node))

    def _set_edge(self, key: EdgeKey, attrs: Mapping[str, Any], agent: str,
                  tx: _Transaction | None) -> tuple[Op, Delta | None]:
        src, dst, label = key
        nodes = self._nodes
        s = nodes.get(src)
        if s is None:
            raise NotFoundError(f"no node {src!r}", element=f"edge {edge_name(key)}",
                                rule="exists", agent=agent)
        d = nodes.get(dst)
        if d is None:
            raise NotFoundError(f"no node {dst!r}", element=f"edge {edge_name(key)}",
                                rule="exists", agent=agent)
        invariants.check_new_edge(src, dst, label, agent)
        attrs = self._attrs(attrs, agent, "edge", key)
        if self.ontology is not None:
            self.ontology.check_edge(src, s.type, dst, d.type, label, attrs, agent)
        transform = None
        if label == RT:
            transform = invariants.rt_transform(label, attrs, f"edge {edge_name(key)}", agent)
        if tx is None and self.ontology is not None:
            invariants.check_exclusive(self, key, agent)  # the commit's check, done first
        old = self._edges.get(key)
        op = _new(SetEdge, (src, dst, label, attrs))
        if old is not None and values.attrs_equal(old.attrs, attrs):
            return op, None  # the edge stays as it is (the same object)
        edge = Edge(src, dst, label, attrs, transform)
        self._put_edge(edge, tx)
        return op, _new(Delta, ("edge", key, old, edge))

    def _update_edge(self, key: EdgeKey, attrs: Mapping[str, Any], removed: Iterable[str],
                     agent: str, tx: _Transaction | None) -> tuple[Op, Delta | None]:
        old = self._edges.get(key)
        if old is None:
            raise NotFoundError(f"no edge {edge_name(key)}", element=f"edge {edge_name(key)}",
                                rule="exists", agent=agent)
        src, dst, label = key
        removed = tuple(removed)
        changes = self._attrs(attrs, agent, "edge", key)
        new_attrs = _updated(old.attrs, changes, removed)
        if self.ontology is not None:
            nodes = self._nodes
            self.ontology.check_edge(src, nodes[src].type, dst, nodes[dst].type, label,
                                     new_attrs, agent)
        transform = None
        if label == RT:
            transform = invariants.rt_transform(label, new_attrs, f"edge {edge_name(key)}",
                                                agent)
        if tx is None and self.ontology is not None:
            invariants.check_exclusive(self, key, agent)
        op = _new(UpdateEdge, (src, dst, label, changes, removed))
        if _unchanged(old.attrs, changes, removed):
            return op, None  # the edge stays as it is (the same object)
        edge = Edge(src, dst, label, new_attrs, transform)
        self._put_edge(edge, tx)
        return op, _new(Delta, ("edge", key, old, edge))

    def _delete_edge(self, key: EdgeKey, agent: str,
                     tx: _Transaction | None) -> tuple[Op, Delta | None]:
        old = self._edges.get(key)
        if old is None:
            raise NotFoundError(f"no edge {edge_name(key)}", element=f"edge {edge_name(key)}",
                                rule="exists", agent=agent)
        self._drop_edge(key, tx)
        return _new(DeleteEdge, key), _new(Delta, ("edge", key, old, None))

    def _one(self, op: Op, delta: Delta | None) -> None:
        """Publish a one-edit change set (the edit is applied)."""
        self.lamport += 1
        self.seq += 1
        cs = _new(ChangeSet, (self.agent, self.lamport, float(self.clock()), (op,),
                              () if delta is None else (delta,), self.seq))
        self._last_committed = cs
        if self._subscribers:
            self._notify(cs)

    def _attrs(self, attrs: Mapping[str, Any], agent: str, kind: str, key: Any) -> dict[str, Any]:
        """Checked private copies of attribute values (``kind``/``key`` name the element)."""
        out = {}
        for k, v in attrs.items():
            if not isinstance(k, str) or not k:
                raise InvariantError(f"attribute names must be non-empty strings, got {k!r}",
                                     element=_element(kind, key), rule="attribute-name",
                                     agent=agent)
            t = type(v)
            if t is str or t is float or t is int or t is bool or v is None:
                out[k] = v  # immutable already: what normalise would return
                continue
            try:
                out[k] = values.normalise(v)
            except TypeError as e:
                raise InvariantError(f"attribute {k!r}: {e}", element=_element(kind, key),
                                     rule="attribute-value", agent=agent) from e
        return out

    def _need_node(self, name: str, agent: str, element: str = "") -> Node:
        node = self._nodes.get(name)
        if node is None:
            raise NotFoundError(f"no node {name!r}", element=element or f"node {name!r}",
                                rule="exists", agent=agent)
        return node

    # The four primitive mutators keep every index right and log the undo.

    def _put_node(self, node: Node, tx: _Transaction | None) -> None:
        old = self._nodes.get(node.name)
        if tx is not None:
            tx.undo.append(("node", node.name, old))
        self._nodes[node.name] = node
        if old is None:
            if not node.seq:
                self._order += 1
                node.seq = self._order
            self._by_type.setdefault(node.type, {})[node.name] = None
        else:
            node.seq = old.seq

    def _drop_node(self, name: str, tx: _Transaction | None) -> None:
        old = self._nodes.pop(name)
        if tx is not None:
            tx.undo.append(("node", name, old))
        by_type = self._by_type[old.type]
        del by_type[name]
        if not by_type:
            del self._by_type[old.type]
        self._out.pop(name, None)
        self._in.pop(name, None)

    def _put_edge(self, edge: Edge, tx: _Transaction | None) -> None:
        key = edge.key
        old = self._edges.get(key)
        if tx is not None:
            tx.undo.append(("edge", key, old))
        self._edges[key] = edge
        if old is not None:
            edge.seq = old.seq
        elif not edge.seq:
            self._order += 1
            edge.seq = self._order
        if old is None:
            _index_add(self._out, edge.src, key)
            _index_add(self._in, edge.dst, key)
            _index_add(self._by_label, edge.label, key)
            if edge.label == RT:
                self._rt_parents.setdefault(edge.dst, {})[edge.src] = None
                self._rt_children.setdefault(edge.src, {})[edge.dst] = None
        if edge.label == RT:
            self._kinematics.invalidate(edge.dst)

    def _drop_edge(self, key: EdgeKey, tx: _Transaction | None) -> None:
        old = self._edges.pop(key)
        if tx is not None:
            tx.undo.append(("edge", key, old))
        src, dst, label = key
        _index_drop(self._out, src, key)
        _index_drop(self._in, dst, key)
        _index_drop(self._by_label, label, key)
        if label == RT:
            _index_drop(self._rt_parents, dst, src)
            _index_drop(self._rt_children, src, dst)
            self._kinematics.invalidate(dst)

    def _open(self, agent: str) -> _Transaction:
        """Begin the outer transaction (see :meth:`transaction`)."""
        tx = self._tx = _Transaction(agent)
        self._last_committed: ChangeSet | None = None
        return tx

    def _close(self, tx: _Transaction) -> None:
        """End the outer transaction: check what it can break, then commit, or undo it all."""
        try:
            invariants.check_commit(self, tx.undo, tx.agent)
        except BaseException:
            self._abort(tx)
            raise
        self._tx = None
        self._commit(tx)

    def _abort(self, tx: _Transaction) -> None:
        self._rollback(tx, 0, 0)
        self._tx = None

    def _rollback(self, tx: _Transaction, n_ops: int, n_undo: int) -> None:
        restored = False  # a deleted element came back: put it back in its place
        while len(tx.undo) > n_undo:
            kind, key, old = tx.undo.pop()
            if kind == "node":
                if key in self._nodes:
                    if old is None:
                        self._drop_node(key, None)
                    else:
                        self._nodes[key] = old
                elif old is not None:
                    self._put_node(old, None)
                    restored = True
            else:
                if key in self._edges:
                    if old is None:
                        self._drop_edge(key, None)
                    else:  # an update: same key, same indexes
                        self._edges[key] = old
                        if key[2] == RT:
                            self._kinematics.invalidate(key[1])
                elif old is not None:
                    self._put_edge(old, None)
                    restored = True
        del tx.ops[n_ops:]
        if restored:
            self._restore_order()

    def _restore_order(self) -> None:
        """Re-sort every container by insertion order (rare: an undone delete)."""
        def resort(d: dict[Any, Any], seq: Callable[[Any], int]) -> None:
            items = sorted(d.items(), key=lambda kv: seq(kv[0]))
            d.clear()  # the same dict object: live views stay valid
            d.update(items)

        d: dict[Any, None]
        resort(self._nodes, lambda n: self._nodes[n].seq)
        resort(self._edges, lambda k: self._edges[k].seq)
        for d in self._by_type.values():
            resort(d, lambda n: self._nodes[n].seq)
        for index in (self._out, self._in, self._by_label):
            for d in index.values():
                resort(d, lambda k: self._edges[k].seq)
        # resort calls seq at once: the lambdas may close over the loop variable.
        for child, parents in self._rt_parents.items():
            resort(parents, lambda p: self._edges[(p, child, RT)].seq)
        for parent, children in self._rt_children.items():
            resort(children, lambda c: self._edges[(parent, c, RT)].seq)

    def _commit(self, tx: _Transaction) -> None:
        if not tx.ops:
            return
        first: dict[tuple[str, Any], Any] = {}
        for kind, key, old in tx.undo:
            first.setdefault((kind, key), old)
        deltas = []
        for (kind, key), old in first.items():
            new = self._nodes.get(key) if kind == "node" else self._edges.get(key)
            if old is None and new is None:
                continue
            if old is not None and new is not None and old == new:
                continue
            deltas.append(_new(Delta, (kind, key, old, new)))
        self.lamport += 1
        self.seq += 1
        cs = _new(ChangeSet, (tx.agent, self.lamport, float(self.clock()), tuple(tx.ops),
                              tuple(deltas), self.seq))
        self._last_committed = cs
        self._notify(cs)

    def _notify(self, cs: ChangeSet) -> None:
        # A subscriber may edit the graph while being told: its change set is
        # queued, so every subscriber sees change sets in commit order.
        if self._notifying:
            self._pending.append(cs)
            return
        self._notifying = True
        errors: list[BaseException] | None = None
        current = cs
        try:
            while True:
                # The tuple of the moment: a subscriber (un)subscribing replaces it.
                for callback in self._subscribers:
                    try:
                        callback(current)
                    except Exception as e:  # one bad subscriber must not starve the others
                        if errors is None:
                            errors = []
                        errors.append(e)
                if not self._pending:
                    break
                current = self._pending.pop(0)
        finally:
            self._notifying = False
        if errors:
            raise SubscriberError(f"{len(errors)} subscriber(s) failed on change set "
                                  f"#{cs.seq} by {cs.agent!r}: {errors[0]}") from errors[0]


# ``_new(Record subclass, fields)``: a record made without its ``__new__``'s call.
_new: Callable[[type, tuple[Any, ...]], Any] = tuple.__new__  # type: ignore[assignment]


def _index_add(index: dict[Any, dict[Any, None]], k: Any, item: Any) -> None:
    d = index.get(k)
    if d is None:
        index[k] = {item: None}
    else:
        d[item] = None


def _index_drop(index: dict[Any, dict[Any, None]], k: Any, item: Any) -> None:
    d = index[k]
    del d[item]
    if not d:
        del index[k]


def _element(kind: str, key: Any) -> str:
    return f"node {key!r}" if kind == "node" else f"edge {edge_name(key)}"


def _updated(attrs: Mapping[str, Any], changes: dict[str, Any], removed: tuple[str, ...]
             ) -> dict[str, Any]:
    out = dict(attrs)
    for k in removed:
        out.pop(k, None)
    out.update(changes)
    return out


def _unchanged(attrs: Mapping[str, Any], changes: dict[str, Any], removed: tuple[str, ...]) -> bool:
    """Whether setting ``changes`` and removing ``removed`` leaves ``attrs`` as they are."""
    for k in removed:
        if k in attrs and k not in changes:
            return False
    for k, v in changes.items():
        old = attrs.get(k, _MISSING)
        if old is v:
            continue
        t = type(v)
        if old is _MISSING or type(old) is not t:
            if old is _MISSING or not values.equal(old, v):  # 1 == 1.0 in the DSR
                return False
        elif t is str or t is int:
            if old != v:
                return False
        elif not values.equal(old, v):
            return False
    return True


_MISSING = object()


__all__ = ["DSRGraph", "Node", "Edge", "ChangeSet", "DSRError", "ClarcError"]
