"""Why a rule does (not) match: its pattern checked element by element.

The left-hand side is walked in a fixed order (each edge after its end
nodes, the nodes no edge reaches, the guard, then the negations), keeping
the partial matches after each element. The first element that leaves none
is *why not*, reported with how many partial matches reached it, as CLIPS's
``(matches rule)`` does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from clarc.dsr.changes import Node
from clarc.dsr.source import Mark
from clarc.errors import ExprError
from clarc.grammar.model import EdgePattern, NodePattern, Rule
from clarc.rete.naive import _attrs_hold, _exists, _lhs, _negated_edge_holds, _unify

LIMIT = 200_000  # partial matches kept per step: an explanation must not eat the machine


@dataclass(frozen=True)
class Step:
    """One element of a pattern and how the partial matches fared on it."""

    what: str
    mark: Mark | None
    reached: int  # partial matches that reached this element
    passed: int  # ... and that got through it


@dataclass(frozen=True)
class Explanation:
    rule: Rule
    steps: tuple[Step, ...]
    matches: int
    truncated: bool = False

    @property
    def failed(self) -> Step | None:
        """The first element no partial match got through, if any."""
        return next((s for s in self.steps if s.passed == 0), None)

    def text(self) -> str:
        if self.failed is None:
            return f"rule {self.rule.name!r} matches ({self.matches} match{'es' if self.matches != 1 else ''})"
        s = self.failed
        where = f" ({s.mark.file}:{s.mark.line}:{s.mark.column})" if s.mark else ""
        return (f"rule {self.rule.name!r} does not match: {s.what}{where} failed for all "
                f"{s.reached} partial match{'es' if s.reached != 1 else ''} that reached it")


def _node_desc(p: NodePattern) -> str:
    parts = [f"type {p.type}"] if p.type else ["any type"]
    if p.name:
        parts.append(f"name {p.name}")
    parts += [f"{k}={v}" for k, v in p.attrs.items()]
    return f"node {p.var} ({', '.join(parts)})"


def explain(g: Any, rule: Rule) -> Explanation:
    """Walk ``rule``'s pattern over graph ``g``."""
    nodes, edges, negated, absent = _lhs(rule)
    steps: list[Step] = []
    partial: list[dict[str, Any]] = [{}]
    truncated = False

    def step(what: str, mark: Mark | None, fn: Callable[[dict[str, Any]], list[dict[str, Any]]]) -> None:
        nonlocal partial, truncated
        reached = len(partial)
        out: list[dict[str, Any]] = []
        for env in partial:
            out.extend(fn(env))
            if len(out) > LIMIT:
                truncated = True
                out = out[:LIMIT]
                break
        steps.append(Step(what, mark, reached, len(out)))
        partial = out

    def bind_node(var: str) -> None:
        p = nodes.get(var) or NodePattern(var, None)

        def fn(env: dict[str, Any]) -> list[dict[str, Any]]:
            used = {v.name for v in env.values() if isinstance(v, Node)}
            cands = g.get_nodes_by_type(p.type) if p.type else list(g.nodes.values())
            res = []
            for n in cands:
                if n.name in used or (p.name and n.name != p.name):
                    continue
                e2 = _unify(p.attrs, n.attrs, {**env, var: n})
                if e2 is not None:
                    res.append(e2)
            return res
        step(_node_desc(p), p.mark, fn)

    def edge_step(e: EdgePattern) -> None:
        def fn(env: dict[str, Any]) -> list[dict[str, Any]]:
            edge = g.get_edge(env[e.src].name, env[e.dst].name, e.label)
            if edge is None:
                return []
            e2 = _unify(e.attrs, edge.attrs, env)
            return [e2] if e2 is not None else []
        step(f"edge '{e}'", e.mark, fn)

    bound: set[str] = set()
    for e in edges:
        for var in (e.src, e.dst):
            if var not in bound:
                bind_node(var)
                bound.add(var)
        edge_step(e)
    for var in nodes:
        if var not in bound:
            bind_node(var)
            bound.add(var)
    if rule.match.where is not None:
        guard = rule.match.where

        def check(env: dict[str, Any]) -> list[dict[str, Any]]:
            try:
                return [env] if guard.evaluate(env) else []
            except ExprError:
                return []
        step(f"guard where: {guard.text!r}", rule.match.where_mark or rule.match.mark, check)
    for e in negated:
        step(f"negation '{e}'", e.mark,
             lambda env, e=e: [] if _negated_edge_holds(g, e, env) else [env])
    for a in absent:
        step(f"negation '!{a}'", a.mark, lambda env, a=a: [] if _attrs_hold(a, env) else [env])
    for np_ in rule.match.nots:
        desc = ", ".join(str(e) for e in np_.edges)
        step(f"match.not [{desc}]", np_.mark, lambda env, n=np_: [] if _exists(g, n, env) else [env])
    return Explanation(rule, tuple(steps), len(partial), truncated)
