"""The Deep State Representation (DSR): CLARC's shared world model.

This package is the bottom layer: it imports nothing else of ``clarc``.
"""

from clarc.dsr.changes import ChangeSet, Delta, Edge, EdgeKey, Node, op_from_dict
from clarc.dsr.errors import (ClarcError, DSRError, GeometryError, InvariantError,
                              JournalError, NotFoundError, OntologyError, SnapshotError,
                              SourceError)
from clarc.dsr.graph import DSRGraph
from clarc.dsr.journal import JournalWriter, read_journal, replay
from clarc.dsr.ontology import Ontology, find_ontology
from clarc.dsr.snapshot import (dumps_yaml, load_snapshot, loads_snapshot, save_snapshot,
                                to_snapshot)

__all__ = [
    "ChangeSet", "ClarcError", "DSRError", "DSRGraph", "Delta", "Edge", "EdgeKey",
    "GeometryError", "InvariantError", "JournalError", "JournalWriter", "Node",
    "NotFoundError", "Ontology", "OntologyError", "SnapshotError", "SourceError",
    "dumps_yaml", "find_ontology", "load_snapshot", "loads_snapshot", "op_from_dict",
    "read_journal", "replay", "save_snapshot", "to_snapshot",
]
