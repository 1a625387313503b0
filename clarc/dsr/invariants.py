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

The checks read the graph through :class:`~clarc.dsr.view.GraphView`. The
structural rules are also a pure function of a list of edges,
:func:`edge_problems`, for what is not a graph yet (a rule's states, in the
grammar loader); both use :func:`rt_cycle`, the one definition of an RT cycle.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from clarc.dsr import geometry
from clarc.dsr.changes import EdgeKey, edge_name
from clarc.dsr.errors import InvariantError, OntologyError
from clarc.dsr.geometry import RT, RT_ATTRS
from clarc.dsr.view import GraphView

NO_SELF_LOOP = "no-self-loop"
RT_SINGLE_PARENT = "rt-single-parent"
RT_ACYCLIC = "rt-acyclic"


# Names must be writable in an edge string ("src -label-> dst {...}"),
# a snapshot key and a clingo term; labels are identifiers.
# (Also not starting with '?' or ':' nor ending with ':', which YAML reads as
# mapping syntax in an unquoted edge string, and no control characters.)
_BAD = "\\x00-\\x20\\x7f-\\x9f\\u2028\\u2029\\ufeff\\ufffe\\uffff\\ud800-\\udfff"  # controls, non-characters
NAME_RE = re.compile(rf"""^(?![?:])[^\s{_BAD}{{}}\[\],'"#!$&*|>@`%-][^\s{_BAD}{{}}\[\],'"#]*(?<!:)\Z""")
LABEL_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*\Z")


@functools.lru_cache(maxsize=4096)
def _name_matches(value: str) -> bool:
    # Cached: a graph checks the same few names and labels over and over, and a
    # regular expression costs several times a cache hit (bounded: names come from outside).
    return NAME_RE.match(value) is not None


@functools.lru_cache(maxsize=1024)
def _label_matches(value: str) -> bool:
    return LABEL_RE.match(value) is not None


def _name_ok(value: Any) -> bool:
    return isinstance(value, str) and _name_matches(value)


def check_new_node(g: GraphView, name: str, type_: str, agent: str) -> None:
    """The local rules of a node insertion: a valid name and type, a name not taken."""
    if not _name_ok(name):
        raise InvariantError("node names must be non-empty and contain no spaces, quotes, "
                             f"brackets, braces, commas or '#', got {name!r}", element=f"node {name!r}", rule="node-name",
                             agent=agent)
    if not _name_ok(type_):
        raise InvariantError(f"node type must be a non-empty string, got {type_!r}",
                             element=f"node {name!r}", rule="node-type", agent=agent)
    if name in g.nodes:
        raise InvariantError(f"a node named {name!r} already exists "
                             f"(type {g.nodes[name].type!r}); use update_node to change it",
                             element=f"node {name!r}", rule="unique-name", agent=agent)


def check_new_edge(src: str, dst: str, label: str, agent: str) -> None:
    """The local rules of an edge insertion: an identifier for a label, no self-loop."""
    if not isinstance(label, str) or not _label_matches(label):
        raise InvariantError(f"edge labels are identifiers (letters, digits, _), got {label!r}",
                             element=f"edge {src} -{label}-> {dst}", rule="edge-label",
                             agent=agent)
    if src == dst:
        kind = "an RT edge" if label == RT else "a symbolic edge"
        raise InvariantError(f"{kind} cannot go from a node to itself",
                             element=f"edge {src} -{label}-> {dst}", rule=NO_SELF_LOOP,
                             agent=agent)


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


def check_commit(g: GraphView, undo: list[tuple[str, Any, Any]], agent: str) -> None:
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
        names = g.rt_parents(child)
        if len(names) > 1:
            raise InvariantError(
                f"node {child!r} would have {len(names)} RT parents ({', '.join(names)}); "
                "a node has one frame of reference: delete the old RT edge first",
                element=f"edge {names[-1]} -RT-> {child}", rule=RT_SINGLE_PARENT, agent=agent)
    for child in reversed(rt_children):  # the latest edge is the one that closed a cycle
        if rt_cycle(child, g.rt_parent):
            raise InvariantError(
                f"RT edges would form a cycle through {child!r}; RT edges must form a tree",
                element=f"edge {g.rt_parent(child)} -RT-> {child}", rule=RT_ACYCLIC,
                agent=agent)
    if groups is None:
        return
    for key in reversed(symbolic):  # report the latest of two conflicting edges
        if key in g.edges:
            check_exclusive(g, key, agent)


def check_exclusive(g: GraphView, key: EdgeKey, agent: str) -> None:
    """``exclusive-group``: no other label of the groups of ``key``'s label between its nodes.

    Whether ``key`` itself is in the graph does not matter, so a single new
    edge is checked before it is put in (the DSR's one-edit path).
    """
    if g.ontology is None:
        return
    src, dst, label = key
    edges, nodes = g.edges, g.nodes
    for group in g.ontology.groups_of(label):
        if not group.applies(nodes[src].type, nodes[dst].type):
            continue
        for other in group.labels:
            if other != label and (src, dst, other) in edges:
                raise OntologyError(
                    f"{edge_name(key)} and {edge_name((src, dst, other))} cannot hold "
                    f"together (exclusive group {group.name}: {group}); remove one in the "
                    "same change", element=f"edge {edge_name(key)}", rule="exclusive-group",
                    agent=agent)


def rt_cycle(start: str, parent_of: Callable[[str], str | None]) -> bool:
    """Whether climbing RT parents from ``start`` comes back to a node already passed.

    >>> rt_cycle("a", {"a": "b", "b": "a"}.get), rt_cycle("a", {"a": "b"}.get)
    (True, False)
    """
    seen = {start}
    node = parent_of(start)
    while node is not None:
        if node in seen:
            return True
        seen.add(node)
        node = parent_of(node)
    return False


@dataclass(frozen=True)
class EdgeProblem:
    """A structural invariant broken by a list of edges, found by :func:`edge_problems`."""

    rule: str
    """:data:`NO_SELF_LOOP`, :data:`RT_SINGLE_PARENT` or :data:`RT_ACYCLIC`, as the DSR names them."""
    index: int
    """The edge at fault, by its position in the list."""
    node: str
    """The self-loop's node, the node with two RT parents, or the node whose chain of RT
    parents loops."""
    first: int = -1
    """For :data:`RT_SINGLE_PARENT`: the position of the node's first RT parent edge."""


def edge_problems(edges: Sequence[tuple[str, str, str]]) -> list[EdgeProblem]:
    """The structural invariants broken by ``(src, dst, label)`` edges taken together.

    What the DSR would refuse if the edges were one change set (ontology
    aside), for lists that are not a graph: a rule's state, say. In order:

    - each edge from a node to itself (:data:`NO_SELF_LOOP`, any label);
    - each node with more than one RT parent (:data:`RT_SINGLE_PARENT`), at
      the edge of its last distinct parent, ``first`` at its first one (an RT
      edge listed twice is one parent), nodes in the order of their first RT
      edge;
    - the first node, in that order, whose chain of first RT parents comes
      back on itself (:data:`RT_ACYCLIC`, at most one: a cycle is reported
      once, not at each of its nodes), at the node's first RT edge.

    >>> [(p.rule, p.index, p.node) for p in edge_problems(
    ...     [("a", "b", "RT"), ("c", "b", "RT"), ("b", "a", "RT"), ("a", "a", "sees")])]
    [('no-self-loop', 3, 'a'), ('rt-single-parent', 1, 'b'), ('rt-acyclic', 0, 'b')]
    """
    problems = [EdgeProblem(NO_SELF_LOOP, i, src)
                for i, (src, dst, _label) in enumerate(edges) if src == dst]
    parents: dict[str, list[int]] = {}  # child -> its RT edges, one per distinct parent
    for i, (src, dst, label) in enumerate(edges):
        if label == RT:
            lst = parents.setdefault(dst, [])
            if all(edges[j][0] != src for j in lst):
                lst.append(i)
    for child, lst in parents.items():
        if len(lst) > 1:
            problems.append(EdgeProblem(RT_SINGLE_PARENT, lst[-1], child, first=lst[0]))
    first_parent = {child: edges[lst[0]][0] for child, lst in parents.items()}
    for child, lst in parents.items():
        if rt_cycle(child, first_parent.get):
            problems.append(EdgeProblem(RT_ACYCLIC, lst[0], child))
            break
    return problems
