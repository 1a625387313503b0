"""Why a rule does (not) match: its pattern checked element by element.

The left-hand side is walked in a fixed order (each edge after its end
nodes, the nodes no edge reaches, the guard, then the negations), keeping
the partial matches after each element. The first element that leaves none
is *why not*, reported with how many partial matches reached it, as CLIPS's
``(matches rule)`` does, and with what it saw instead (:attr:`Step.saw`):

- a guard: each variable and attribute it reads, with its value, and the
  part of it that is false (``saw $person.posture = 'sitting'``);
- an edge: the edges that exist between (or around) its bound ends
  (``robot -is-> speaking exists instead``), or the attribute that differs;
- a node: that no node has the type, or each candidate's attribute that differs;
- a negation: the element it found.

Values are read through the guard language's own evaluator, never ``eval``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any, Callable

from clarc.dsr.changes import Edge, Node
from clarc.dsr.errors import excerpt
from clarc.dsr.source import Mark
from clarc.errors import ExprError
from clarc.grammar.expr import Attr, Expr, ExprNode, Op, Var as ExprVar
from clarc.grammar.expr.tree import walk
from clarc.grammar.model import Const, EdgePattern, NodeAttrs, NodePattern, NotPattern, Rule, Term, Var
from clarc.rete.naive import (_assign, _attrs_hold, _edges_hold, _exists, _guard, _lhs,
                              _negated_edge_holds, _unify)

LIMIT = 200_000  # partial matches kept per step: an explanation must not eat the machine
SHOWN = 3  # partial matches whose values are shown for the element that stopped them
LINES = 6  # lines of what an element saw, at most

Env = dict[str, Any]
Saw = Callable[[Env, bool], list[str]]  # (partial match, several partials?) -> lines


@dataclass(frozen=True)
class Step:
    """One element of a pattern and how the partial matches fared on it."""

    what: str
    mark: Mark | None
    reached: int  # partial matches that reached this element
    passed: int  # ... and that got through it
    saw: tuple[str, ...] = ()  # for the element that stopped the match: what it saw instead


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


def value_text(v: Any) -> str:
    """A value as the guard language writes it: ``'sitting'``, ``null``, ``true``, ``[1, 2]``."""
    if isinstance(v, Node):
        return f"node {v.name!r}"
    if isinstance(v, Edge):
        return f"edge '{v}'"
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if hasattr(v, "tolist"):
        return value_text(v.tolist())
    if isinstance(v, list):
        inner = [value_text(x) for x in v[:8]]
        return "[" + ", ".join(inner + (["..."] if len(v) > 8 else [])) + "]"
    return excerpt(v)


def _node_desc(p: NodePattern) -> str:
    parts = [f"type {p.type}"] if p.type else ["any type"]
    if p.name:
        parts.append(f"name {p.name}")
    parts += [f"{k}={v}" for k, v in p.attrs.items()]
    return f"node {p.var} ({', '.join(parts)})"


def _bound(env: Env, name: str) -> Any:
    v = env[name]
    return v.name if isinstance(v, Node) else v


def _differences(terms: dict[str, Term], attrs: Any, env: Env) -> list[str]:
    """How ``attrs`` fails the attribute tests ``terms`` (as :func:`_unify` decides)."""
    out = []
    for k, t in terms.items():
        if k not in attrs:
            out.append(f"it has no attribute {k!r}")
        elif isinstance(t, Const) and _unify({k: t}, attrs, env) is None:
            out.append(f"{k} = {value_text(attrs[k])}, not {value_text(t.value)}")
        elif isinstance(t, Var) and t.name in env and _unify({k: t}, attrs, env) is None:
            out.append(f"{k} = {value_text(attrs[k])}, not ${t.name} = {value_text(_bound(env, t.name))}")
    return out


def _edge_text(e: Edge) -> str:
    return f"{e.src} -{e.label}-> {e.dst}"


def _node_saw(g: Any, p: NodePattern) -> Saw:
    def saw(env: Env, many: bool) -> list[str]:
        cands = g.get_nodes_by_type(p.type) if p.type else list(g.nodes.values())
        if not cands:
            return [f"no node of type {p.type!r} in the graph"]
        used = {v.name: k for k, v in env.items() if isinstance(v, Node)}
        if p.name and all(n.name != p.name for n in cands):
            names = ", ".join(repr(n.name) for n in cands[:LINES])
            return [f"no node of type {p.type!r} is named {p.name!r} (there are {names})"]
        out: list[str] = []
        for n in cands:
            if len(out) >= LINES:
                break
            if p.name and n.name != p.name:
                continue
            if n.name in used:
                out.append(f"node {n.name!r} is ${used[n.name]} already (distinct variables bind "
                           "distinct nodes)")
            else:
                diffs = _differences(p.attrs, n.attrs, env)
                out.append(f"node {n.name!r}: " + ("; ".join(diffs) or "its attributes do not fit the pattern"))
        return out
    return saw


def _edge_saw(g: Any, e: EdgePattern) -> Saw:
    def saw(env: Env, many: bool) -> list[str]:
        s, d = env[e.src].name, env[e.dst].name
        edge = g.get_edge(s, d, e.label)
        if edge is not None:
            diffs = _differences(e.attrs, edge.attrs, env)
            return [f"{_edge_text(edge)} exists, but " + ("; ".join(diffs) or "its attributes do not fit the pattern")]
        out = [f"{_edge_text(x)} exists instead" for x in g.get_edges(src=s, dst=d) + g.get_edges(src=d, dst=s)]
        if not out:
            out = ([f"{_edge_text(x)} exists instead (to {x.dst}, not {d})"
                    for x in g.get_edges(src=s, label=e.label)]
                   + [f"{_edge_text(x)} exists instead (from {x.src}, not {s})"
                      for x in g.get_edges(dst=d, label=e.label)])
        return out or [f"no edge between {s} and {d}"]
    return saw


def _guard_saw(guard: Expr) -> Saw:
    reads = sorted((n for n in walk(guard.root) if isinstance(n, (ExprVar, Attr))), key=lambda n: n.start)

    def saw(env: Env, many: bool) -> list[str]:
        seen: dict[str, str] = {}
        for n in reads:
            text = guard.text[n.start:n.end]
            if text not in seen:
                seen[text] = _read(guard, n, env)
        line = "saw " + ", ".join(f"{k} = {v}" for k, v in seen.items())
        if many:
            nodes = sorted({n.var if isinstance(n, Attr) else n.name for n in reads} & set(env))
            who = ", ".join(f"${v} = {value_text(_bound(env, v))}" for v in nodes
                            if isinstance(env[v], Node))
            line = (f"with {who}: " if who else "") + line
        try:
            guard.evaluate(env)
        except ExprError as e:
            return [line, f"the guard cannot be evaluated: {e}"]
        part = _false_part(guard, guard.root, env)
        return [line] + ([f"false: {part}"] if part != guard.text else [])
    return saw


def _read(guard: Expr, n: ExprNode, env: Env) -> str:
    """The value of ``$v`` or ``$v.a`` in ``env``, read by the guard's own evaluator."""
    try:
        return value_text(Expr(guard.text[n.start:n.end], n).evaluate(env))
    except ExprError as e:
        return f"? ({e})"


def _false_part(guard: Expr, node: ExprNode, env: Env) -> str:
    """The smallest conjunct of ``node`` that is false (its text)."""
    if isinstance(node, Op) and node.op == "and":
        for arg in node.args:
            try:
                if not Expr(guard.text[arg.start:arg.end], arg).evaluate(env):
                    return _false_part(guard, arg, env)
            except ExprError:
                return guard.text[arg.start:arg.end]
    return guard.text[node.start:node.end]


def _not_saw(g: Any, np_: NotPattern) -> Saw:
    def saw(env: Env, many: bool) -> list[str]:
        for e1 in _assign(g, list(np_.nodes), np_.nodes, env):
            for e2 in _edges_hold(g, list(np_.edges), e1):
                if np_.where is None or _guard(np_.where, e2):
                    out = [f"{e2[e.src].name} -{e.label}-> {e2[e.dst].name} exists" for e in np_.edges]
                    local = ", ".join(f"${v} = {value_text(_bound(e2, v))}" for v in np_.nodes)
                    return out + ([f"with {local}"] if local else [])
        return []
    return saw


def _negated_saw(g: Any, e: EdgePattern) -> Saw:
    def saw(env: Env, many: bool) -> list[str]:
        edge = g.get_edge(env[e.src].name, env[e.dst].name, e.label)
        if edge is None:
            return []
        attrs = ", ".join(f"{k}: {value_text(edge.attrs[k])}" for k in e.attrs if k in edge.attrs)
        return [f"{_edge_text(edge)}" + (f" {{{attrs}}}" if attrs else "") + " exists"]
    return saw


def _absent_saw(a: NodeAttrs) -> Saw:
    def saw(env: Env, many: bool) -> list[str]:
        node = env[a.var]
        found = ", ".join(f"{k} = {value_text(node.attrs.get(k))}" for k in a.attrs)
        return [f"node {node.name!r} has {found}"]
    return saw


def _unless(holds: Callable[[Env], bool]) -> Callable[[Env], list[Env]]:
    """A negation's step: the partial match goes on unless ``holds`` finds the element."""
    def fn(env: Env) -> list[Env]:
        return [] if holds(env) else [env]
    return fn


def explain(g: Any, rule: Rule) -> Explanation:
    """Walk ``rule``'s pattern over graph ``g``."""
    nodes, edges, negated, absent = _lhs(rule)
    steps: list[Step] = []
    partial: list[Env] = [{}]
    truncated = False

    def step(what: str, mark: Mark | None, fn: Callable[[Env], list[Env]], saw: Saw) -> None:
        nonlocal partial, truncated
        reached = len(partial)
        out: list[Env] = []
        for env in partial:
            out.extend(fn(env))
            if len(out) > LIMIT:
                truncated = True
                out = out[:LIMIT]
                break
        lines: list[str] = []
        if reached and not out:  # the element that stopped the match: what did it see?
            for env in partial[:SHOWN]:
                lines += [x for x in saw(env, reached > 1) if x not in lines]
            lines = lines[:LINES]
            if reached > SHOWN:
                lines.append(f"(and {reached - SHOWN} more partial matches)")
        steps.append(Step(what, mark, reached, len(out), tuple(lines)))
        partial = out

    def bind_node(var: str) -> None:
        p = nodes.get(var) or NodePattern(var, None)

        def fn(env: Env) -> list[Env]:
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
        step(_node_desc(p), p.mark, fn, _node_saw(g, p))

    def edge_step(e: EdgePattern) -> None:
        def fn(env: Env) -> list[Env]:
            edge = g.get_edge(env[e.src].name, env[e.dst].name, e.label)
            if edge is None:
                return []
            e2 = _unify(e.attrs, edge.attrs, env)
            return [e2] if e2 is not None else []
        step(f"edge '{e}'", e.mark, fn, _edge_saw(g, e))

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

        def check(env: Env) -> list[Env]:
            try:
                return [env] if guard.evaluate(env) else []
            except ExprError:
                return []
        step(f"guard where: {guard.text!r}", rule.match.where_mark or rule.match.mark, check,
             _guard_saw(guard))
    for e in negated:
        step(f"negation '{e}'", e.mark, _unless(functools.partial(_negated_edge_holds, g, e)),
             _negated_saw(g, e))
    for a in absent:
        step(f"negation '!{a}'", a.mark, _unless(functools.partial(_attrs_hold, a)), _absent_saw(a))
    for np_ in rule.match.nots:
        desc = ", ".join(str(e) for e in np_.edges)
        step(f"match.not [{desc}]", np_.mark, _unless(functools.partial(_exists, g, np_)),
             _not_saw(g, np_))
    return Explanation(rule, tuple(steps), len(partial), truncated)
