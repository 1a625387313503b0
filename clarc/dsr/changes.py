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

from dataclasses import dataclass, field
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
        self.wkey = ("n", name)  # identity among all elements (the matcher's WME key)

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
        self.wkey = ("e", self.key)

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


@dataclass(frozen=True, slots=True)
class InsertNode:
    name: str
    type: str
    attrs: Mapping[str, Any] = field(default_factory=dict)
    op = "insert_node"

    def to_dict(self) -> dict[str, Any]:
        return {"op": self.op, "name": self.name, "type": self.type,
                "attrs": _plain_attrs(self.attrs)}


@dataclass(frozen=True, slots=True)
class UpdateNode:
    """Set ``attrs`` and remove the keys in ``removed``."""

    name: str
    attrs: Mapping[str, Any] = field(default_factory=dict)
    removed: tuple[str, ...] = ()
    op = "update_node"

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"op": self.op, "name": self.name, "attrs": _plain_attrs(self.attrs)}
        if self.removed:
            d["removed"] = list(self.removed)
        return d


@dataclass(frozen=True, slots=True)
class DeleteNode:
    """Delete a node. Its edges are deleted by explicit DeleteEdge ops before it."""

    name: str
    op = "delete_node"

    def to_dict(self) -> dict[str, Any]:
        return {"op": self.op, "name": self.name}


@dataclass(frozen=True, slots=True)
class SetEdge:
    """Insert an edge, or replace all attributes of an existing one."""

    src: str
    dst: str
    label: str
    attrs: Mapping[str, Any] = field(default_factory=dict)
    op = "set_edge"

    def to_dict(self) -> dict[str, Any]:
        return {"op": self.op, "src": self.src, "dst": self.dst, "label": self.label,
                "attrs": _plain_attrs(self.attrs)}


@dataclass(frozen=True, slots=True)
class UpdateEdge:
    """Set ``attrs`` of an existing edge and remove the keys in ``removed``."""

    src: str
    dst: str
    label: str
    attrs: Mapping[str, Any] = field(default_factory=dict)
    removed: tuple[str, ...] = ()
    op = "update_edge"

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"op": self.op, "src": self.src, "dst": self.dst,
                             "label": self.label, "attrs": _plain_attrs(self.attrs)}
        if self.removed:
            d["removed"] = list(self.removed)
        return d


@dataclass(frozen=True, slots=True)
class DeleteEdge:
    src: str
    dst: str
    label: str
    op = "delete_edge"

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


@dataclass(frozen=True, slots=True)
class Delta:
    """The net change of one element in a change set.

    ``old`` is ``None`` for an insertion, ``new`` is ``None`` for a deletion.
    """

    kind: str  # "node" or "edge"
    key: Any  # node name or EdgeKey
    old: Node | Edge | None
    new: Node | Edge | None


@dataclass(frozen=True, slots=True)
class ChangeSet:
    """The atomic unit of change: ops made together by one agent."""

    agent: str
    lamport: int
    time: float
    ops: tuple[Op, ...]
    deltas: tuple[Delta, ...] = ()
    seq: int = 0  # position in the producing graph's history (1-based)

    def __iter__(self) -> Iterator[Op]:
        return iter(self.ops)

    def __len__(self) -> int:
        return len(self.ops)

    def to_dict(self) -> dict[str, Any]:
        return {"seq": self.seq, "agent": self.agent, "lamport": self.lamport,
                "time": self.time, "ops": [op.to_dict() for op in self.ops]}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ChangeSet":
        return cls(agent=str(d["agent"]), lamport=int(d["lamport"]), time=float(d["time"]),
                   ops=tuple(op_from_dict(o) for o in d["ops"]), seq=int(d.get("seq", 0)))
