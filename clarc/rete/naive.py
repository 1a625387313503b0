"""A brute-force matcher: the reference the RETE network is tested against.

It enumerates, by backtracking, every injective assignment of a rule's node
variables to DSR nodes that satisfies the rule's left-hand side (``match`` +
``before``), exactly as DESIGN.md defines it. It re-matches from scratch on
every call: correct, simple and slow (the benchmarks' "naive" baseline).
"""

from __future__ import annotations

from typing import Any, Iterator

from clarc.dsr import values
from clarc.dsr.changes import Node
from clarc.errors import ExprError
from clarc.grammar.model import Const, EdgePattern, NodeAttrs, NodePattern, NotPattern, Rule, Term, Var
from clarc.rete.network import freeze


def _lhs(rule: Rule) -> tuple[dict[str, NodePattern], list[EdgePattern], list[EdgePattern],
                              list[NodeAttrs]]:
    nodes = dict(rule.match.nodes)
    edges = {e.key: e for e in rule.match.edges}
    negated, absent = [], []
    for el in rule.before.elements:
        if isinstance(el, EdgePattern):
            if el.negated:
                negated.append(el)
            else:
                edges[el.key] = el
        elif el.negated:
            absent.append(el)
        else:
            base = nodes.get(el.var) or NodePattern(el.var, None)
            nodes[el.var] = NodePattern(base.var, base.type, base.name, {**base.attrs, **el.attrs})
    return nodes, list(edges.values()), negated, absent


def _unify(terms: dict[str, Term], attrs: Any, env: dict[str, Any]) -> dict[str, Any] | None:
    out = dict(env)
    for k, t in terms.items():
        if k not in attrs:
            return None
        v = attrs[k]
        if isinstance(t, Const):
            if not values.equal(v, t.value):
                return None
        elif isinstance(t, Var):
            if t.name in out:
                bound = out[t.name]
                bound = bound.name if isinstance(bound, Node) else bound
                if not values.equal(v, bound):
                    return None
            else:
                out[t.name] = v
    return out


def _assign(g: Any, order: list[str], nodes: dict[str, NodePattern], env: dict[str, Any]
            ) -> Iterator[dict[str, Any]]:
    if not order:
        yield env
        return
    var, rest = order[0], order[1:]
    p = nodes[var]
    used = {v.name for v in env.values() if isinstance(v, Node)}
    candidates = g.get_nodes_by_type(p.type) if p.type is not None else list(g.nodes.values())
    for n in candidates:
        if n.name in used or (p.name is not None and n.name != p.name):
            continue
        e2 = _unify(p.attrs, n.attrs, {**env, var: n})
        if e2 is not None:
            yield from _assign(g, rest, nodes, e2)


def _edges_hold(g: Any, edges: list[EdgePattern], env: dict[str, Any]) -> Iterator[dict[str, Any]]:
    if not edges:
        yield env
        return
    e, rest = edges[0], edges[1:]
    edge = g.get_edge(env[e.src].name, env[e.dst].name, e.label)
    if edge is None:
        return
    e2 = _unify(e.attrs, edge.attrs, env)
    if e2 is not None:
        yield from _edges_hold(g, rest, e2)


def _guard(expr: Any, env: dict[str, Any]) -> bool:
    try:
        return bool(expr.evaluate(env))
    except ExprError:
        return False


def _exists(g: Any, np_: NotPattern, env: dict[str, Any]) -> bool:
    for e1 in _assign(g, list(np_.nodes), np_.nodes, env):
        for e2 in _edges_hold(g, list(np_.edges), e1):
            if np_.where is None or _guard(np_.where, e2):
                return True
    return False


def naive_matches(g: Any, rule: Rule) -> list[dict[str, Any]]:
    """Every match of ``rule`` in ``g``: {var: Node or value}."""
    nodes, edges, negated, absent = _lhs(rule)
    out = []
    for env in _assign(g, list(nodes), nodes, {}):
        for full in _edges_hold(g, edges, env):
            if rule.match.where is not None and not _guard(rule.match.where, full):
                continue
            if any(_negated_edge_holds(g, e, full) for e in negated):
                continue
            if any(_attrs_hold(a, full) for a in absent):
                continue
            if any(_exists(g, np_, full) for np_ in rule.match.nots):
                continue
            out.append(full)
    return out


def _negated_edge_holds(g: Any, e: EdgePattern, env: dict[str, Any]) -> bool:
    edge = g.get_edge(env[e.src].name, env[e.dst].name, e.label)
    if edge is None:
        return False
    for k, t in e.attrs.items():
        if k not in edge.attrs:
            return False
        if isinstance(t, Const) and not values.equal(edge.attrs[k], t.value):
            return False
        if isinstance(t, Var) and t.name in env:
            bound = env[t.name]
            bound = bound.name if isinstance(bound, Node) else bound
            if not values.equal(edge.attrs[k], bound):
                return False
    return True


def _attrs_hold(a: NodeAttrs, env: dict[str, Any]) -> bool:
    attrs = env[a.var].attrs
    for k, t in a.attrs.items():
        if k not in attrs:
            return False
        want = t.value if isinstance(t, Const) else env.get(t.name) if isinstance(t, Var) else None
        if not values.equal(attrs[k], want):
            return False
    return True


def canonical(bindings: dict[str, Any]) -> frozenset[tuple[str, Any]]:
    """Bindings as a comparable set: nodes by name, values frozen."""
    return frozenset((k, v.name if isinstance(v, Node) else freeze(v)) for k, v in bindings.items())
