"""Snapshots: a whole DSR as a YAML (or JSON) document (the format is
:mod:`clarc.dsr.snapshot_codec`'s docstring).

The functions that give or take a :class:`DSRGraph`. The format itself,
which knows no graph, is :mod:`clarc.dsr.snapshot_codec` (its writers and
array checks are re-exported here); this module sits above it and the graph.

Output is deterministic (nodes and edges in the graph's insertion order,
attributes in their order) and loading what was saved gives an equal graph.
Malformed input raises :class:`SnapshotError` with file:line:col; the graph
is built in one transaction, so an invalid snapshot builds nothing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from clarc.dsr import snapshot_codec
from clarc.dsr.graph import DSRGraph
from clarc.dsr.ontology import Ontology
from clarc.dsr.snapshot_codec import (VERSION, array_dtype_problem, dumps_json, dumps_yaml,
                                      plain_array_problem, save_snapshot, to_snapshot)


def from_snapshot(data: Any, *, agent: str = "clarc", ontology: Ontology | str | Path | None = None,
                  source: str = "<snapshot>") -> DSRGraph:
    """Build a graph from snapshot data (as :func:`to_snapshot` or a file gives)."""
    return DSRGraph.from_snapshot(data, agent=agent, ontology=ontology, source=source)


def load_snapshot(path: str | Path, *, ontology: Ontology | None = None,
                  agent: str = "clarc") -> DSRGraph:
    """Read a snapshot file into a new graph.

    Raises:
        SnapshotError: malformed YAML/JSON, bad structure, or an element the
            DSR rejects (unknown node in an edge, a second RT parent, ...).
    """
    data = snapshot_codec.load_data(path)
    return from_snapshot(data, agent=agent, ontology=ontology, source=str(path))


def loads_snapshot(text: str, *, ontology: Ontology | None = None, agent: str = "clarc",
                   source: str = "<snapshot>") -> DSRGraph:
    data = snapshot_codec.loads_data(text, source)
    return from_snapshot(data, agent=agent, ontology=ontology, source=source)


__all__ = ["VERSION", "array_dtype_problem", "dumps_json", "dumps_yaml", "from_snapshot",
           "load_snapshot", "loads_snapshot", "plain_array_problem", "save_snapshot",
           "to_snapshot"]
