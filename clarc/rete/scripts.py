"""Edit scripts: the difference between two states of a rule, as DSR edits.

Elements of the first state missing from the second are deleted, elements
new in the second are inserted, elements in both whose attribute values
differ are updated; ``!element`` in the second state deletes it. The
``match`` context holds in every state (it is part of both sides) unless a
state removes one of its edges explicitly with ``!``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from clarc.dsr.changes import DeleteEdge, Node, Op, SetEdge, UpdateEdge, UpdateNode
from clarc.grammar.model import Const, EdgePattern, NodeAttrs, Ref, Rule, State, Term, Var


@dataclass(frozen=True)
class Edit:
    """One step of a script, over variables: delete or set an edge, set node attributes."""

    kind: str  # "delete_edge" | "set_edge" | "set_node"
    src: str  # the node variable for set_node
    dst: str = ""
    label: str = ""
    attrs: tuple[tuple[str, Term], ...] = ()
    element: Any = None  # the grammar element it comes from (for messages)

    def __str__(self) -> str:
        if self.kind == "set_node":
            return f"set {self.src} {dict(self.attrs)}"
        verb = "delete" if self.kind == "delete_edge" else "set"
        return f"{verb} {self.src} -{self.label}-> {self.dst}"


def _terms_differ(a: Mapping[str, Term], b: Mapping[str, Term]) -> dict[str, Term]:
    return {k: t for k, t in b.items() if a.get(k) != t}


def diff(rule: Rule, prev: State | None, nxt: State | None) -> tuple[Edit, ...]:
    """The edits that take the DSR from ``prev`` to ``nxt`` (``None``: no change)."""
    if nxt is None:
        return ()
    prev = prev or State(())
    prev_edges: dict[tuple[str, str, str], EdgePattern] = {e.key: e for e in rule.match.edges}
    next_edges = dict(prev_edges)
    context = set(prev_edges)
    for e in prev.edges():
        if not e.negated:
            prev_edges[e.key] = e
    for e in nxt.edges():
        if not e.negated:
            next_edges[e.key] = e
    edits: list[Edit] = []
    for key, e in prev_edges.items():
        if key not in next_edges and key not in context:
            edits.append(Edit("delete_edge", e.src, e.dst, e.label, (), e))
    for e in nxt.edges():
        if e.negated:  # explicit removal: also of a context edge ("the test moved on")
            edits.append(Edit("delete_edge", e.src, e.dst, e.label, (), e))
            next_edges.pop(e.key, None)
    for key, e in next_edges.items():
        old = prev_edges.get(key)
        if old is None:
            edits.append(Edit("set_edge", e.src, e.dst, e.label, tuple(e.attrs.items()), e))
        elif old is not e:
            changed = _terms_differ(old.attrs, e.attrs)
            if changed:
                edits.append(Edit("set_edge", e.src, e.dst, e.label, tuple(changed.items()), e))
    prev_nodes: dict[str, dict[str, Term]] = {v: dict(p.attrs) for v, p in rule.match.nodes.items()}
    for el in prev.elements:
        if isinstance(el, NodeAttrs) and not el.negated:
            prev_nodes.setdefault(el.var, {}).update(el.attrs)
    for el in nxt.elements:
        if isinstance(el, NodeAttrs) and not el.negated:
            changed = _terms_differ(prev_nodes.get(el.var, {}), el.attrs)
            if changed:
                edits.append(Edit("set_node", el.var, attrs=tuple(changed.items()), element=el))
    return tuple(edits)


@dataclass(frozen=True)
class Scripts:
    """The edit scripts of a rule."""

    start: tuple[Edit, ...]  # before -> during (with an action) or before -> after
    end: tuple[Edit, ...]  # during -> after (with an action)
    fail: tuple[Edit, ...] | None  # during -> on_fail
    cancel: tuple[Edit, ...] | None  # during -> on_cancel

    @classmethod
    def of(cls, rule: Rule) -> "Scripts":
        if rule.action is None:
            return cls(diff(rule, rule.before, rule.after), (), None, None)
        during = rule.during or rule.before
        return cls(diff(rule, rule.before, rule.during),
                   diff(rule, during, rule.after),
                   diff(rule, during, rule.on_fail) if rule.on_fail is not None else None,
                   diff(rule, during, rule.on_cancel) if rule.on_cancel is not None else None)


def term_value(term: Term, bindings: Mapping[str, Any]) -> Any:
    """A term's value under bindings (node variables give their node's name)."""
    if isinstance(term, Const):
        return term.value
    if isinstance(term, Var):
        v = bindings[term.name]
        return v.name if isinstance(v, Node) else v
    assert isinstance(term, Ref)
    base = bindings[term.var]
    if isinstance(base, Node):
        return base.attrs.get(term.attr)
    if isinstance(base, Mapping):
        return base.get(term.attr)
    return getattr(base, term.attr, None)


def instantiate(edits: tuple[Edit, ...], bindings: Mapping[str, Any], graph: Any) -> list[Op]:
    """DSR ops for a script under bindings, against the graph as it is now.

    Deleting an edge that is already gone is a no-op; setting one that exists
    updates only the attributes the state names.
    """
    return [op for op, _ in instantiate_traced(edits, bindings, graph)]


def op_element(op: Op) -> str:
    """How the DSR names the element an op is about (as in DSRError.element)."""
    if isinstance(op, UpdateNode):
        return f"node {op.name!r}"
    return f"edge {op.src} -{op.label}-> {op.dst}"


def instantiate_traced(edits: tuple[Edit, ...], bindings: Mapping[str, Any],
                       graph: Any) -> list[tuple[Op, Edit]]:
    """Like :func:`instantiate`, each op with the edit (and so the grammar line) it comes from."""
    def name(var: str) -> str:
        v = bindings[var]
        return v.name if isinstance(v, Node) else str(v)

    ops: list[tuple[Op, Edit]] = []
    for e in edits:
        attrs = {k: term_value(t, bindings) for k, t in e.attrs}
        if e.kind == "set_node":
            ops.append((UpdateNode(name(e.src), attrs), e))
            continue
        src, dst = name(e.src), name(e.dst)
        exists = graph.get_edge(src, dst, e.label) is not None
        if e.kind == "delete_edge":
            if exists:
                ops.append((DeleteEdge(src, dst, e.label), e))
        elif exists:
            if attrs:
                ops.append((UpdateEdge(src, dst, e.label, attrs), e))
        else:
            ops.append((SetEdge(src, dst, e.label, attrs), e))
    return ops
