"""The structural invariants of the DSR, checked on every change.

Local rules are checked as each op is applied: names and labels are
non-empty strings, a node name is unique, no edge is a self-loop, RT edges
hold a valid rigid transform. Rules about the whole change set are checked
at commit, over the elements it touched only (so a transaction may pass
through a transient state, e.g. re-parent a node by adding the new RT edge
before deleting the old one):

- ``rt-single-parent``: a node has at most one RT parent;
- ``rt-acyclic``: RT edges form a tree (no cycles);
- ``exclusive-group``: at most one label of an ontology exclusive group
  between the same two nodes.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

import numpy as np

from clarc.dsr import geometry
from clarc.dsr.changes import EdgeKey, InsertNode, SetEdge, edge_name
from clarc.dsr.errors import InvariantError, OntologyError
from clarc.dsr.geometry import RT, RT_ATTRS

if TYPE_CHECKING:
    from clarc.dsr.graph import DSRGraph


# Names must be writable in an edge string ("src -label-> dst {...}"),
# a snapshot key and a clingo term; labels are identifiers.
# (Also not starting with '?' or ':' nor ending with ':', which YAML reads as
# mapping syntax in an unquoted edge string, and no control characters.)
_BAD = "\\x00-\\x20\\x7f-\\x9f\\u2028\\u2029\\ufeff\\ufffe\\uffff\\ud800-\\udfff"  # controls, non-characters
NAME_RE = re.compile(rf"""^(?![?:])[^\s{_BAD}{{}}\[\],'"#!$&*|>@`%-][^\s{_BAD}{{}}\[\],'"#]*(?<!:)\Z""")
LABEL_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*\Z")


def _name_ok(value: Any) -> bool:
    return isinstance(value, str) and NAME_RE.match(value) is not None


def check_new_node(g: "DSRGraph", op: InsertNode, agent: str) -> None:
    if not _name_ok(op.name):
        raise InvariantError("node names must be non-empty and contain no spaces, quotes, "
                             f"brackets, braces, commas or '#', got {op.name!r}", element=f"node {op.name!r}", rule="node-name",
                             agent=agent)
    if not _name_ok(op.type):
        raise InvariantError(f"node type must be a non-empty string, got {op.type!r}",
                             element=f"node {op.name!r}", rule="node-type", agent=agent)
    if op.name in g.nodes:
        raise InvariantError(f"a node named {op.name!r} already exists "
                             f"(type {g.nodes[op.name].type!r}); use update_node to change it",
                             element=f"node {op.name!r}", rule="unique-name", agent=agent)


def check_new_edge(g: "DSRGraph", op: SetEdge, agent: str) -> None:
    element = f"edge {op.src} -{op.label}-> {op.dst}"
    if not isinstance(op.label, str) or LABEL_RE.match(op.label) is None:
        raise InvariantError(f"edge labels are identifiers (letters, digits, _), got {op.label!r}",
                             element=element, rule="edge-label", agent=agent)
    if op.src == op.dst:
        kind = "an RT edge" if op.label == RT else "a symbolic edge"
        raise InvariantError(f"{kind} cannot go from a node to itself",
                             element=element, rule="no-self-loop", agent=agent)


def rt_transform(label: str, attrs: dict[str, Any], element: str, agent: str) -> np.ndarray | None:
    """The 4x4 matrix of an RT edge (``None`` for other labels)."""
    if label != RT:
        return None
    extra = sorted(set(attrs) - set(RT_ATTRS))
    if extra:
        raise InvariantError(f"RT edges hold only {', '.join(RT_ATTRS)}; unexpected {extra}",
                             element=element, rule="rt-value", agent=agent)
    try:
        return geometry.matrix_from_attrs(attrs)
    except ValueError as e:
        raise InvariantError(str(e), element=element, rule="rt-value", agent=agent) from e


def check_commit(g: "DSRGraph", undo: list[tuple[str, Any, Any]], agent: str) -> None:
    """Check the whole-change-set invariants over what ``undo`` says was touched."""
    rt_children: dict[str, None] = {}
    symbolic: dict[EdgeKey, None] = {}
    groups = g.ontology.groups_of if g.ontology is not None else None
    for kind, key, _old in undo:
        if kind != "edge":
            continue
        if key[2] == RT:
            rt_children[key[1]] = None
        elif groups is not None and groups(key[2]):
            symbolic[key] = None
    for child in rt_children:
        parents = g._rt_parents.get(child)
        if parents and len(parents) > 1:
            names = list(parents)
            raise InvariantError(
                f"node {child!r} would have {len(names)} RT parents ({', '.join(names)}); "
                "a node has one frame of reference: delete the old RT edge first",
                element=f"edge {names[-1]} -RT-> {child}", rule="rt-single-parent", agent=agent)
    for child in reversed(rt_children):  # the latest edge is the one that closed a cycle
        seen = {child}
        node = g.rt_parent(child)
        while node is not None:
            if node in seen:
                raise InvariantError(
                    f"RT edges would form a cycle through {child!r}; RT edges must form a tree",
                    element=f"edge {g.rt_parent(child)} -RT-> {child}", rule="rt-acyclic",
                    agent=agent)
            seen.add(node)
            node = g.rt_parent(node)
    if groups is None:
        return
    edges = g.edges
    nodes = g.nodes
    for key in reversed(symbolic):  # report the latest of two conflicting edges
        if key not in edges:
            continue
        src, dst, label = key
        for group in groups(label):
            if not group.applies(nodes[src].type, nodes[dst].type):
                continue
            for other in group.labels:
                if other != label and (src, dst, other) in edges:
                    raise OntologyError(
                        f"{edge_name(key)} and {edge_name((src, dst, other))} cannot hold "
                        f"together (exclusive group {group.name}: {group}); remove one in the "
                        "same change", element=f"edge {edge_name(key)}", rule="exclusive-group",
                        agent=agent)
