"""The replicated state of a distributed DSR: versioned registers, a join-semilattice.

Every write carries a :data:`Version` ``(lamport, agent)``; versions are
totally ordered (higher Lamport first, then the higher agent id: ``(5,
"speech") > (5, "hmc")``). The state holds, per element, the write with the
highest version (last-writer-wins registers), deletions included (tombstones):

- a node: its existence (``version`` of its last insert or delete, ``type``
  or ``None`` for a tombstone) and one register per attribute;
- an edge ``(src, dst, label)``: its existence (``version`` of its last
  ``set_edge`` or ``delete_edge``, ``alive``), ``set_version`` (the version of
  its last ``set_edge``, kept after a delete) and one register per attribute.

An insert (of a node) or a set (of an edge) replaces all attributes, and a
delete removes them: attribute registers older than the element's existence
version are dropped. So an update that loses to a concurrent delete or
re-insert leaves nothing behind, and a node inserted again does not get its
previous incarnation's attributes back.

:meth:`State.apply` applies one op at one version; applying the ops of
change sets in any order, or joining two states (:meth:`State.join`), gives
the same state as long as each change set is applied whole (the ops of one
change set share a version and apply in their order). Which graph a state
shows is the conflict rule's business: :mod:`clarc.dist.merge`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable

from clarc.dsr import values
from clarc.dsr.changes import (DeleteEdge, DeleteNode, EdgeKey, InsertNode, Op, SetEdge,
                               UpdateEdge, UpdateNode)
from clarc.dsr.geometry import RT

Version = tuple[int, str]
"""``(lamport, agent)``: the stamp of one change set, compared as a tuple."""

BOTTOM: Version = (0, "")
"""Older than every write: the version of an element nothing has been written to."""

AttrReg = tuple[Version, bool, Any]
"""One attribute: ``(version, present, value)``; ``present`` False is a removal."""


@dataclass
class NodeReg:
    """A node's registers. ``type`` is ``None`` while the node is deleted (or not yet inserted)."""

    version: Version = BOTTOM
    type: str | None = None
    attrs: dict[str, AttrReg] = field(default_factory=dict)

    def present_attrs(self) -> dict[str, Any]:
        return {k: v for k, (_ver, present, v) in self.attrs.items() if present}


@dataclass
class EdgeReg:
    """An edge's registers: ``alive`` at ``version``; ``set_version`` of its last set."""

    version: Version = BOTTOM
    alive: bool = False
    set_version: Version = BOTTOM
    attrs: dict[str, AttrReg] = field(default_factory=dict)
    cache: Any = field(default=None, compare=False, repr=False)  # the rule's, see merge.View

    def present_attrs(self) -> dict[str, Any]:
        return {k: v for k, (_ver, present, v) in self.attrs.items() if present}


@dataclass(frozen=True)
class Lost:
    """A write that lost to a newer version already held (for the conflict records)."""

    element: str
    version: Version  # the winning version
    what: str  # "insert", "update", "delete", "set"


def _prune(attrs: dict[str, AttrReg], version: Version) -> None:
    for k in [k for k, reg in attrs.items() if reg[0] < version]:
        del attrs[k]


def _set_attrs(attrs: dict[str, AttrReg], version: Version, values: Any,
               removed: Iterable[str] = ()) -> None:
    for k in removed:
        old = attrs.get(k)
        if old is None or version >= old[0]:
            attrs[k] = (version, False, None)
    for k, v in values.items():
        old = attrs.get(k)
        if old is None or version >= old[0]:
            attrs[k] = (version, True, v)


class State:
    """Every element's registers, with the indexes the conflict rule reads.

    Indexes only grow (a key once written stays, as a tombstone), so they are
    the same on every replica that has seen the same writes.
    """

    def __init__(self) -> None:
        self.nodes: dict[str, NodeReg] = {}
        self.edges: dict[EdgeKey, EdgeReg] = {}
        self.incident: dict[str, dict[EdgeKey, None]] = {}  # node -> its edge keys
        self.rt_in: dict[str, dict[str, None]] = {}  # child -> RT sources ever written
        self.rt_out: dict[str, dict[str, None]] = {}  # parent -> RT children ever written
        self.pairs: dict[tuple[str, str], dict[str, None]] = {}  # (src, dst) -> labels

    # ------------------------------------------------------------ access --

    def node(self, name: str) -> NodeReg:
        reg = self.nodes.get(name)
        if reg is None:
            reg = self.nodes[name] = NodeReg()
        return reg

    def edge(self, key: EdgeKey) -> EdgeReg:
        reg = self.edges.get(key)
        if reg is None:
            reg = self.edges[key] = EdgeReg()
            src, dst, label = key
            self.incident.setdefault(src, {})[key] = None
            self.incident.setdefault(dst, {})[key] = None
            self.pairs.setdefault((src, dst), {})[label] = None
            if label == RT:
                self.rt_in.setdefault(dst, {})[src] = None
                self.rt_out.setdefault(src, {})[dst] = None
        return reg

    # ------------------------------------------------------------ writes --

    def apply(self, op: Op, version: Version,
              overwritten: list[tuple[str, Version]] | None = None) -> Lost | None:
        """Apply one op at ``version``; what of it lost to a newer write, if anything.

        An equal version overwrites: it is the same change set's later op.
        ``overwritten`` collects ``(element, version)`` of the older writes of other
        change sets that this op replaces (for the conflict records).
        """
        ow = overwritten
        if isinstance(op, InsertNode):
            reg = self.node(op.name)
            if version < reg.version:
                return Lost(f"node {op.name!r}", reg.version, "insert")
            if ow is not None and BOTTOM < reg.version < version:
                ow.append((f"node {op.name!r}", reg.version))
            reg.version, reg.type = version, op.type
            _prune(reg.attrs, version)
            _set_attrs(reg.attrs, version, op.attrs)
        elif isinstance(op, UpdateNode):
            reg = self.node(op.name)
            if version < reg.version:
                return Lost(f"node {op.name!r}", reg.version, "update")
            newer = [k for k in (*op.attrs, *op.removed)
                     if k in reg.attrs and reg.attrs[k][0] > version]
            if ow is not None:
                ow.extend((f"node {op.name!r} attribute {k!r}", reg.attrs[k][0])
                          for k in (*op.attrs, *op.removed)
                          if k in reg.attrs and reg.attrs[k][0] < version)
            _set_attrs(reg.attrs, version, op.attrs, op.removed)
            if newer:
                return Lost(f"node {op.name!r} attribute {newer[0]!r}",
                            reg.attrs[newer[0]][0], "update")
        elif isinstance(op, DeleteNode):
            reg = self.node(op.name)
            if version < reg.version:
                return Lost(f"node {op.name!r}", reg.version, "delete")
            if ow is not None and BOTTOM < reg.version < version and reg.type is not None:
                ow.append((f"node {op.name!r}", reg.version))
            reg.version, reg.type = version, None
            _prune(reg.attrs, version)
        elif isinstance(op, SetEdge):
            key = (op.src, op.dst, op.label)
            ereg = self.edge(key)
            if version > ereg.set_version:
                ereg.set_version = version
            if version < ereg.version:
                return Lost(f"edge {op.src} -{op.label}-> {op.dst}", ereg.version, "set")
            if ow is not None and BOTTOM < ereg.version < version:
                ow.append((f"edge {op.src} -{op.label}-> {op.dst}", ereg.version))
            ereg.version, ereg.alive, ereg.set_version = version, True, version
            _prune(ereg.attrs, version)
            _set_attrs(ereg.attrs, version, op.attrs)
        elif isinstance(op, UpdateEdge):
            key = (op.src, op.dst, op.label)
            ereg = self.edge(key)
            if version < ereg.version:
                return Lost(f"edge {op.src} -{op.label}-> {op.dst}", ereg.version, "update")
            if ow is not None:
                ow.extend((f"edge {op.src} -{op.label}-> {op.dst} attribute {k!r}", ereg.attrs[k][0])
                          for k in (*op.attrs, *op.removed)
                          if k in ereg.attrs and ereg.attrs[k][0] < version)
            _set_attrs(ereg.attrs, version, op.attrs, op.removed)
        elif isinstance(op, DeleteEdge):
            key = (op.src, op.dst, op.label)
            ereg = self.edge(key)
            if version < ereg.version:
                return Lost(f"edge {op.src} -{op.label}-> {op.dst}", ereg.version, "delete")
            if ow is not None and BOTTOM < ereg.version < version and ereg.alive:
                ow.append((f"edge {op.src} -{op.label}-> {op.dst}", ereg.version))
            ereg.version, ereg.alive = version, False
            _prune(ereg.attrs, version)
        return None

    def join(self, other: "State") -> None:
        """Merge ``other`` into this state (per register, the higher version)."""
        for name, theirs in other.nodes.items():
            mine = self.node(name)
            if theirs.version > mine.version:
                mine.version, mine.type = theirs.version, theirs.type
            _join_attrs(mine.attrs, mine.version, theirs.attrs)
        for key, e in other.edges.items():
            m = self.edge(key)
            if e.set_version > m.set_version:
                m.set_version = e.set_version
            if e.version > m.version:
                m.version, m.alive = e.version, e.alive
            _join_attrs(m.attrs, m.version, e.attrs)

    def same_as(self, other: "State") -> bool:
        """The same registers (for tests: replicas that have seen the same writes)."""
        def plain(s: State) -> tuple[Any, Any]:
            nodes = {n: (r.version, r.type, {k: (a[0], a[1], values.to_plain(a[2]))
                                             for k, a in r.attrs.items()})
                     for n, r in s.nodes.items() if r.version != BOTTOM or r.attrs}
            edges = {k: (r.version, r.alive, r.set_version,
                         {a: (x[0], x[1], values.to_plain(x[2])) for a, x in r.attrs.items()})
                     for k, r in s.edges.items()}
            return nodes, edges
        return plain(self) == plain(other)


def _join_attrs(mine: dict[str, AttrReg], version: Version, theirs: dict[str, AttrReg]) -> None:
    """Join an element's attribute registers: drop those older than its
    (insert, set or delete) ``version``, then keep per attribute the higher write."""
    _prune(mine, version)
    for k, reg in theirs.items():
        old = mine.get(k)
        if reg[0] >= version and (old is None or reg[0] > old[0]):
            mine[k] = reg
