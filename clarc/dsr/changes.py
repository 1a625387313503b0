"""Graph elements, edit operations and change sets.

Every edit of the DSR is a small serialisable operation. The ops of one
transaction form a :class:`ChangeSet`, stamped with the author agent, a
Lamport clock and a time (wall or simulated). Applying the same ops in the
same order to any replica gives the same graph, which is what journals,
replay and (later) replicas in other processes rely on.

Besides its ops, a change set delivered to subscribers carries ``deltas``:
the net effect per element (old and new value), which is what a matcher
needs. Deltas are not serialised; applying the ops recomputes them.
"""

from __future__ import annotations

import operator
from types import MappingProxyType
from typing import Any, Iterator, Mapping, Union

import numpy as np

from clarc.dsr import values

EdgeKey = tuple[str, str, str]  # (src, dst, label)
_EMPTY: Mapping[str, Any] = MappingProxyType({})


def _frozen(attrs: dict[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(attrs) if attrs else _EMPTY


class Node:
    """A DSR node: unique ``name``, a ``type``, read-only ``attrs``.

    Nodes are immutable values: an update makes a new ``Node``.
    """

    __slots__ = ("name", "type", "attrs", "seq", "wkey")

    def __init__(self, name: str, type: str, attrs: dict[str, Any]) -> None:
        self.name = name
        self.type = type
        self.attrs: Mapping[str, Any] = _frozen(attrs)
        self.seq = 0  # the graph's insertion order (set by the graph; not part of equality)
        # Identity among all elements, the matcher's WME key: a node's name (a str)
        # never equals an edge's key (a tuple).
        self.wkey = name

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, Node) and self.name == other.name and self.type == other.type
                and values.attrs_equal(dict(self.attrs), dict(other.attrs)))

    def __hash__(self) -> int:
        return hash(self.name)

    def __repr__(self) -> str:
        return f"Node({self.name!r}, {self.type!r}, {dict(self.attrs)!r})"


class Edge:
    """A DSR edge keyed by ``(src, dst, label)`` with read-only ``attrs``.

    For ``RT`` edges, ``transform`` is the 4x4 pose of ``dst`` in the frame
    of ``src`` (read-only); it is ``None`` for symbolic edges.
    """

    __slots__ = ("src", "dst", "label", "attrs", "transform", "seq", "key", "wkey")

    def __init__(self, src: str, dst: str, label: str, attrs: dict[str, Any],
                 transform: np.ndarray | None = None) -> None:
        self.src = src
        self.dst = dst
        self.label = label
        self.attrs: Mapping[str, Any] = _frozen(attrs)
        if transform is not None:
            transform.setflags(write=False)
        self.transform = transform
        self.seq = 0
        self.key: EdgeKey = (src, dst, label)
        self.wkey = self.key

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, Edge) and self.key == other.key
                and values.attrs_equal(dict(self.attrs), dict(other.attrs)))

    def __hash__(self) -> int:
        return hash(self.key)

    def __str__(self) -> str:
        return f"{self.src} -{self.label}-> {self.dst}"

    def __repr__(self) -> str:
        return f"Edge({self.src!r}, {self.dst!r}, {self.label!r}, {dict(self.attrs)!r})"


def edge_name(key: EdgeKey) -> str:
    src, dst, label = key
    return f"{src} -{label}-> {dst}"


# ---------------------------------------------------------------- ops ---


def _plain_attrs(attrs: Mapping[str, Any]) -> dict[str, Any]:
    return {k: values.to_plain(v) for k, v in attrs.items()}


def _attrs_from(d: Mapping[str, Any]) -> dict[str, Any]:
    return {k: values.from_plain(v) for k, v in d.items()}


_tuple_new = tuple.__new__


class Record(tuple):  # type: ignore[type-arg]
    """An immutable record with named fields: ops, deltas and change sets.

    A tuple underneath, because the DSR makes several per edit and a tuple
    is the cheapest immutable object Python builds (a frozen dataclass costs
    five times as much). Two records are equal when they are of the same
    class with equal fields; ``repr`` is the dataclass one.
    """

    __slots__ = ()
    _fields: tuple[str, ...] = ()

    def __eq__(self, other: object) -> bool:
        return type(self) is type(other) and tuple.__eq__(self, other)  # type: ignore[operator]

    def __ne__(self, other: object) -> bool:
        return not self.__eq__(other)

    __hash__ = tuple.__hash__

    def __repr__(self) -> str:
        fields = ", ".join(f"{f}={v!r}" for f, v in zip(self._fields, self[:]))
        return f"{type(self).__name__}({fields})"

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), self[:])


def _field(i: int, doc: str = "") -> Any:
    return property(operator.itemgetter(i), doc=doc)


class InsertNode(Record):
    __slots__ = ()
    _fields = ("name", "type", "attrs")
    op = "insert_node"
    name: str = _field(0)
    type: str = _field(1)
    attrs: Mapping[str, Any] = _field(2)

    def __new__(cls, name: str, type: str, attrs: Mapping[str, Any] | None = None) -> "InsertNode":
        return _tuple_new(cls, (name, type, {} if attrs is None else attrs))

    def to_dict(self) -> dict[str, Any]:
        return {"op": self.op, "name": self.name, "type": self.type,
                "attrs": _plain_attrs(self.attrs)}


class UpdateNode(Record):
    """Set ``attrs`` and remove the keys in ``removed``."""

    __slots__ = ()
    _fields = ("name", "attrs", "removed")
    op = "update_node"
    name: str = _field(0)
    attrs: Mapping[str, Any] = _field(1)
    removed: tuple[str, ...] = _field(2)

    def __new__(cls, name: str, attrs: Mapping[str, Any] | None = None,
                removed: tuple[str, ...] = ()) -> "UpdateNode":
        return _tuple_new(cls, (name, {} if attrs is None else attrs, removed))

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"op": self.op, "name": self.name, "attrs": _plain_attrs(self.attrs)}
        if self.removed:
            d["removed"] = list(self.removed)
        return d


class DeleteNode(Record):
    """Delete a node. Its edges are deleted by explicit DeleteEdge ops before it."""

    __slots__ = ()
    _fields = ("name",)
    op = "delete_node"
    name: str = _field(0)

    def __new__(cls, name: str) -> "DeleteNode":
        return _tuple_new(cls, (name,))

    def to_dict(self) -> dict[str, Any]:
        return {"op": self.op, "name": self.name}


class SetEdge(Record):
    """Insert an edge, or replace all attributes of an existing one."""

    __slots__ = ()
    _fields = ("src", "dst", "label", "attrs")
    op = "set_edge"
    src: str = _field(0)
    dst: str = _field(1)
    label: str = _field(2)
    attrs: Mapping[str, Any] = _field(3)

    def __new__(cls, src: str, dst: str, label: str,
                attrs: Mapping[str, Any] | None = None) -> "SetEdge":
        return _tuple_new(cls, (src, dst, label, {} if attrs is None else attrs))

    def to_dict(self) -> dict[str, Any]:
        return {"op": self.op, "src": self.src, "dst": self.dst, "label": self.label,
                "attrs": _plain_attrs(self.attrs)}


class UpdateEdge(Record):
    """Set ``attrs`` of an existing edge and remove the keys in ``removed``."""

    __slots__ = ()
    _fields = ("src", "dst", "label", "attrs", "removed")
    op = "update_edge"
    src: str = _field(0)
    dst: str = _field(1)
    label: str = _field(2)
    attrs: Mapping[str, Any] = _field(3)
    removed: tuple[str, ...] = _field(4)

    def __new__(cls, src: str, dst: str, label: str, attrs: Mapping[str, Any] | None = None,
                removed: tuple[str, ...] = ()) -> "UpdateEdge":
        return _tuple_new(cls, (src, dst, label, {} if attrs is None else attrs, removed))

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"op": self.op, "src": self.src, "dst": self.dst,
                             "label": self.label, "attrs": _plain_attrs(self.attrs)}
        if self.removed:
            d["removed"] = list(self.removed)
        return d


class DeleteEdge(Record):
    __slots__ = ()
    _fields = ("src", "dst", "label")
    op = "delete_edge"
    src: str = _field(0)
    dst: str = _field(1)
    label: str = _field(2)

    def __new__(cls, src: str, dst: str, label: str) -> "DeleteEdge":
        return _tuple_new(cls, (src, dst, label))

    def to_dict(self) -> dict[str, Any]:
        return {"op": self.op, "src": self.src, "dst": self.dst, "label": self.label}


Op = Union[InsertNode, UpdateNode, DeleteNode, SetEdge, UpdateEdge, DeleteEdge]


def op_from_dict(d: Mapping[str, Any]) -> Op:
    """Inverse of ``op.to_dict()``.

    Raises:
        KeyError, TypeError, ValueError: the mapping is not an op.
    """
    kind = d["op"]
    if kind == "insert_node":
        return InsertNode(str(d["name"]), str(d["type"]), _attrs_from(d.get("attrs", {})))
    if kind == "update_node":
        return UpdateNode(str(d["name"]), _attrs_from(d.get("attrs", {})),
                          tuple(d.get("removed", ())))
    if kind == "delete_node":
        return DeleteNode(str(d["name"]))
    if kind == "set_edge":
        return SetEdge(str(d["src"]), str(d["dst"]), str(d["label"]),
                       _attrs_from(d.get("attrs", {})))
    if kind == "update_edge":
        return UpdateEdge(str(d["src"]), str(d["dst"]), str(d["label"]),
                          _attrs_from(d.get("attrs", {})), tuple(d.get("removed", ())))
    if kind == "delete_edge":
        return DeleteEdge(str(d["src"]), str(d["dst"]), str(d["label"]))
    raise ValueError(f"unknown op {kind!r}")


# --------------------------------------------------------- change sets ---


class Delta(Record):
    """The net change of one element in a change set.

    ``old`` is ``None`` for an insertion, ``new`` is ``None`` for a deletion.
    """

    __slots__ = ()
    _fields = ("kind", "key", "old", "new")
    kind: str = _field(0, "``node`` or ``edge``")
    key: Any = _field(1, "node name or EdgeKey")
    old: Node | Edge | None = _field(2)
    new: Node | Edge | None = _field(3)

    def __new__(cls, kind: str, key: Any, old: Node | Edge | None,
                new: Node | Edge | None) -> "Delta":
        return _tuple_new(cls, (kind, key, old, new))


class ChangeSet(Record):
    """The atomic unit of change: ops made together by one agent.

    Iterating a change set gives its ops, and ``len`` counts them.
    """

    __slots__ = ()
    _fields = ("agent", "lamport", "time", "ops", "deltas", "seq")
    agent: str = _field(0)
    lamport: int = _field(1)
    time: float = _field(2)
    ops: tuple[Op, ...] = _field(3)
    deltas: tuple[Delta, ...] = _field(4)
    seq: int = _field(5, "position in the producing graph's history (1-based)")

    def __new__(cls, agent: str, lamport: int, time: float, ops: tuple[Op, ...],
                deltas: tuple[Delta, ...] = (), seq: int = 0) -> "ChangeSet":
        return _tuple_new(cls, (agent, lamport, time, ops, deltas, seq))

    def __iter__(self) -> Iterator[Op]:
        return iter(self[3])

    def __len__(self) -> int:
        return len(self[3])

    def to_dict(self) -> dict[str, Any]:
        return {"seq": self.seq, "agent": self.agent, "lamport": self.lamport,
                "time": self.time, "ops": [op.to_dict() for op in self.ops]}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ChangeSet":
        return cls(agent=str(d["agent"]), lamport=int(d["lamport"]), time=float(d["time"]),
                   ops=tuple(op_from_dict(o) for o in d["ops"]), seq=int(d.get("seq", 0)))
