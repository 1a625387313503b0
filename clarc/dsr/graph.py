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


def _merge(attrs: Mapping[str, Any] | None, kw: dict[str, Any]) -> dict[str, Any]:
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
        self._subscribers: list[Subscriber] = []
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

    def insert_node(self, name: str, type: str, attrs: Mapping[str, Any] | None = None,
                    **kw: Any) -> Node:
        """Insert a new node. Raises :class:`InvariantError` if the name is taken."""
        self._submit(InsertNode(name, type, _merge(attrs, kw)))
        return self._nodes[name]

    def update_node(self, name: str, attrs: Mapping[str, Any] | None = None, **kw: Any) -> Node:
        """Set attributes of a node (others are kept)."""
        self._submit(UpdateNode(name, _merge(attrs, kw)))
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
        self._submit(SetEdge(src, dst, label, _merge(attrs, kw)))
        return self._edges[(src, dst, label)]

    def update_edge(self, src: str, dst: str, label: str, attrs: Mapping[str, Any] | None = None,
                    **kw: Any) -> Edge:
        """Set attributes of an existing edge (others are kept)."""
        self._submit(UpdateEdge(src, dst, label, _merge(attrs, kw)))
        return self._edges[(src, dst, label)]

    def remove_edge_attrs(self, src: str, dst: str, label: str, *keys: str) -> Edge:
        self._submit(UpdateEdge(src, dst, label, {}, tuple(keys)))
        return self._edges[(src, dst, label)]

    def delete_edge(self, src: str, dst: str, label: str) -> None:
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
        self._subscribers.append(callback)

        def unsubscribe() -> None:
            if callback in self._subscribers:
                self._subscribers.remove(callback)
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
            # One edit outside a transaction: the same steps as transaction(),
            # without the generator machinery (the common case of a single edit).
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
            invariants.check_new_node(self, op, agent)
            attrs = self._attrs(op.attrs, f"node {op.name!r}", agent)
            if self.ontology is not None:
                self.ontology.check_node(op.name, op.type, attrs, agent)
            self._put_node(Node(op.name, op.type, attrs), tx)
            op = InsertNode(op.name, op.type, attrs)  # journal the checked copies
        elif isinstance(op, UpdateNode):
            old = self._need_node(op.name, agent)
            changes = self._attrs(op.attrs, f"node {op.name!r}", agent)
            if self.ontology is not None:
                self.ontology.check_node(op.name, old.type, changes, agent)
            attrs = dict(old.attrs)
            for k in op.removed:
                attrs.pop(k, None)
            attrs.update(changes)
            self._put_node(Node(op.name, old.type, attrs), tx)
            op = UpdateNode(op.name, changes, tuple(op.removed))
        elif isinstance(op, DeleteNode):
            self._need_node(op.name, agent)
            incident = list(self._out.get(op.name, ())) + [
                k for k in self._in.get(op.name, ()) if k[0] != op.name]
            for key in incident:
                self._drop_edge(key, tx)
                tx.ops.append(DeleteEdge(*key))
            self._drop_node(op.name, tx)
        elif isinstance(op, (SetEdge, UpdateEdge)):
            key = (op.src, op.dst, op.label)
            element = f"edge {edge_name(key)}"
            if isinstance(op, SetEdge):
                src = self._need_node(op.src, agent, element)
                dst = self._need_node(op.dst, agent, element)
                invariants.check_new_edge(self, op, agent)
                attrs = self._attrs(op.attrs, element, agent)
                op = SetEdge(op.src, op.dst, op.label, attrs)
            else:
                old_edge = self._edges.get(key)
                if old_edge is None:
                    raise NotFoundError(f"no edge {edge_name(key)}", element=element,
                                        rule="exists", agent=agent)
                src, dst = self._nodes[op.src], self._nodes[op.dst]
                attrs = dict(old_edge.attrs)
                for k in op.removed:
                    attrs.pop(k, None)
                changes = self._attrs(op.attrs, element, agent)
                attrs.update(changes)
                op = UpdateEdge(op.src, op.dst, op.label, changes, tuple(op.removed))
            if self.ontology is not None:
                self.ontology.check_edge(op.src, src.type, op.dst, dst.type, op.label, attrs, agent)
            transform = invariants.rt_transform(op.label, attrs, element, agent)
            self._put_edge(Edge(op.src, op.dst, op.label, attrs, transform), tx)
        elif isinstance(op, DeleteEdge):
            key = (op.src, op.dst, op.label)
            if key not in self._edges:
                raise NotFoundError(f"no edge {edge_name(key)}", element=f"edge {edge_name(key)}",
                                    rule="exists", agent=agent)
            self._drop_edge(key, tx)
        else:
            raise InvariantError(f"not an op: {op!r}", rule="op", agent=agent)
        tx.ops.append(op)

    def _attrs(self, attrs: Mapping[str, Any], element: str, agent: str) -> dict[str, Any]:
        out = {}
        for k, v in attrs.items():
            if not isinstance(k, str) or not k:
                raise InvariantError(f"attribute names must be non-empty strings, got {k!r}",
                                     element=element, rule="attribute-name", agent=agent)
            try:
                out[k] = values.normalise(v)
            except TypeError as e:
                raise InvariantError(f"attribute {k!r}: {e}", element=element,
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
            self._out.setdefault(edge.src, {})[key] = None
            self._in.setdefault(edge.dst, {})[key] = None
            self._by_label.setdefault(edge.label, {})[key] = None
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
        index: dict[Any, dict[Any, None]]  # the indexes differ in their key types only
        d: dict[Any, None]
        for index, k in ((self._out, src), (self._in, dst), (self._by_label, label)):
            d = index[k]
            del d[key]
            if not d:
                del index[k]
        if label == RT:
            for index, a, b in ((self._rt_parents, dst, src), (self._rt_children, src, dst)):
                d = index[a]
                del d[b]
                if not d:
                    del index[a]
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
            deltas.append(Delta(kind, key, old, new))
        self.lamport += 1
        self.seq += 1
        cs = ChangeSet(agent=tx.agent, lamport=self.lamport, time=float(self.clock()),
                       ops=tuple(tx.ops), deltas=tuple(deltas), seq=self.seq)
        self._last_committed = cs
        self._notify(cs)

    def _notify(self, cs: ChangeSet) -> None:
        # A subscriber may edit the graph while being told: its change set is
        # queued, so every subscriber sees change sets in commit order.
        self._pending.append(cs)
        if self._notifying:
            return
        self._notifying = True
        errors: list[BaseException] = []
        try:
            while self._pending:
                current = self._pending.pop(0)
                for callback in list(self._subscribers):
                    try:
                        callback(current)
                    except Exception as e:  # one bad subscriber must not starve the others
                        errors.append(e)
        finally:
            self._notifying = False
        if errors:
            raise SubscriberError(f"{len(errors)} subscriber(s) failed on change set "
                                  f"#{cs.seq} by {cs.agent!r}: {errors[0]}") from errors[0]


__all__ = ["DSRGraph", "Node", "Edge", "ChangeSet", "DSRError", "ClarcError"]
