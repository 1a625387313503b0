"""What the DSR's algorithms read of a graph: read-only views.

The invariants (:mod:`clarc.dsr.invariants`), the kinematic chains
(:mod:`clarc.dsr.kinematics`) and the snapshot format
(:mod:`clarc.dsr.snapshot_codec`) take one of these protocols rather than a
:class:`~clarc.dsr.graph.DSRGraph`: the graph imports them, so they cannot
import it, and they never need its private indexes. ``DSRGraph`` satisfies
both protocols; so would any other read-only view with the same members.
"""

from __future__ import annotations

from typing import Mapping, Protocol, Sequence

from clarc.dsr.changes import Edge, EdgeKey, Node
from clarc.dsr.ontology import Ontology


class Contents(Protocol):
    """Nodes and edges, in insertion order: what a snapshot writes."""

    @property
    def nodes(self) -> Mapping[str, Node]:
        """name -> node."""

    @property
    def edges(self) -> Mapping[EdgeKey, Edge]:
        """(src, dst, label) -> edge."""


class GraphView(Contents, Protocol):
    """Contents plus the RT tree and the ontology: what invariants and geometry read."""

    @property
    def ontology(self) -> Ontology | None:
        """The ontology the graph is checked against, if any."""

    def rt_parent(self, name: str) -> str | None:
        """The RT parent of a node, if any."""

    def rt_parents(self, name: str) -> Sequence[str]:
        """Every RT parent of a node, oldest edge first (more than one only inside an
        open transaction, before the invariants are checked)."""

    def rt_children(self, name: str) -> Sequence[str]:
        """The RT children of a node, oldest edge first."""
