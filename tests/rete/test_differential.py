"""Differential tests: the incremental match set equals brute-force matching.

Random rules (1-5 node variables, edges with attribute variables, guards,
negated edges and negated conjunctions with local variables) are matched
against random graphs under random change sequences; after every change
the RETE network's match set must equal the naive matcher's.
"""

from __future__ import annotations

import hypothesis.strategies as st
from hypothesis import HealthCheck, given, settings

from clarc.dsr import DSRGraph
from clarc.dsr.errors import DSRError
from clarc.grammar.loader import loads_grammar
from clarc.rete.matcher import Matcher
from clarc.rete.naive import canonical, naive_matches

TYPES = ["a", "b"]
LABELS = ["p", "q"]
NAMES = [f"x{i}" for i in range(6)]


@st.composite
def rules(draw: st.DrawFn) -> str:
    """A grammar of one random rule, as YAML."""
    k = draw(st.integers(1, 5))
    vars_ = [f"n{i}" for i in range(k)]
    nodes = {}
    for v in vars_:
        t = draw(st.sampled_from(TYPES + [None]))
        if draw(st.booleans()) and draw(st.booleans()):
            nodes[v] = "{type: %s, attrs: {v: %d}}" % (t or "a", draw(st.integers(0, 2)))
        else:
            nodes[v] = t or "{}"
    edges, attr_vars, used = [], [], set()
    for _ in range(draw(st.integers(0, min(4, k * (k - 1))))) if k > 1 else []:
        i, j = draw(st.sampled_from([(i, j) for i in range(k) for j in range(k) if i != j]))
        label = draw(st.sampled_from(LABELS))
        if (i, j, label) in used:
            continue
        used.add((i, j, label))
        attr = ""
        if draw(st.booleans()):
            if attr_vars and draw(st.booleans()):
                attr = " {w: $%s}" % draw(st.sampled_from(attr_vars))
            elif draw(st.booleans()):
                name = f"w{len(attr_vars)}"
                attr_vars.append(name)
                attr = " {w: $%s}" % name
            else:
                attr = " {w: %d}" % draw(st.integers(0, 2))
        edges.append(f"n{i} -{label}-> n{j}{attr}")
    lines = ["agent: t", "rules:", "  - name: r", "    match:",
             "      nodes: {" + ", ".join(f"{v}: {t}" for v, t in nodes.items()) + "}"]
    split = draw(st.integers(0, len(edges)))
    if edges[:split]:
        lines.append("      edges: [" + ", ".join(f'"{e}"' for e in edges[:split]) + "]")
    guard = draw(st.sampled_from(["", "attr", "var"]))
    if guard == "attr":
        lines.append(f"      where: \"$n0.v == {draw(st.integers(0, 2))} or $n{k - 1}.v == null\"")
    elif guard == "var" and attr_vars:
        lines.append(f"      where: \"${attr_vars[0]} > 0\"")
    neg = draw(st.sampled_from(["", "edge", "ncc", "ncc_guard"]))
    before = edges[split:]
    if neg == "edge" and k > 1:
        i, j = draw(st.sampled_from([(i, j) for i in range(k) for j in range(k) if i != j]))
        label = draw(st.sampled_from(LABELS))
        if (i, j, label) not in used:
            before.append(f"!n{i} -{label}-> n{j}")
    if neg.startswith("ncc"):
        where = ', where: "$z.v == 1"' if neg == "ncc_guard" else ""
        lines.append(f'      not: [{{nodes: {{z: {draw(st.sampled_from(TYPES))}}}, '
                     f'edges: ["n0 -{draw(st.sampled_from(LABELS))}-> z"]{where}}}]')
    if before:
        lines.append("    before: [" + ", ".join(f'"{e}"' for e in before) + "]")
    return "\n".join(lines) + "\n"


change = st.one_of(
    st.tuples(st.just("node"), st.sampled_from(NAMES), st.sampled_from(TYPES), st.integers(0, 2)),
    st.tuples(st.just("del_node"), st.sampled_from(NAMES)),
    st.tuples(st.just("edge"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS), st.one_of(st.none(), st.integers(0, 2))),
    st.tuples(st.just("del_edge"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS)),
    st.tuples(st.just("attr"), st.sampled_from(NAMES), st.integers(0, 2)),
)


def apply_change(g: DSRGraph, c: tuple) -> None:
    try:
        if c[0] == "node":
            if c[1] in g:
                g.delete_node(c[1])
            g.insert_node(c[1], c[2], v=c[3])
        elif c[0] == "del_node":
            g.delete_node(c[1])
        elif c[0] == "edge":
            g.insert_or_assign_edge(c[1], c[2], c[3], **({} if c[4] is None else {"w": c[4]}))
        elif c[0] == "del_edge":
            g.delete_edge(c[1], c[2], c[3])
        else:
            g.update_node(c[1], v=c[2])
    except DSRError:
        pass  # missing nodes, self-loops: rejected changes are part of the test too


seeds = st.tuples(st.lists(st.sampled_from(TYPES), min_size=6, max_size=6),
                  st.lists(st.integers(0, 2), min_size=6, max_size=6),
                  st.lists(st.tuples(st.just("edge"), st.sampled_from(NAMES), st.sampled_from(NAMES),
                                     st.sampled_from(LABELS), st.one_of(st.none(), st.integers(0, 2))),
                           max_size=14))


def seeded_graph(seed: tuple) -> DSRGraph:
    """Six nodes and some edges, so random rules often match."""
    types, vs, edges = seed
    g = DSRGraph()
    for name, t, v in zip(NAMES, types, vs):
        g.insert_node(name, t, v=v)
    for c in edges:
        apply_change(g, c)
    return g


def same(m: Matcher, g: DSRGraph) -> None:
    rule = m.rules[0]
    incremental = sorted(map(repr, map(sorted, (canonical(x.bindings) for x in m.matches(0)))))
    brute = sorted(map(repr, map(sorted, (canonical(b) for b in naive_matches(g, rule)))))
    assert incremental == brute


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rules(), st.lists(change, min_size=1, max_size=30), seeds)
def test_incremental_equals_brute_force(grammar: str, changes: list, seed: tuple):
    rule = loads_grammar(grammar).rules[0]
    g = seeded_graph(seed)  # a graph that exists before the matcher attaches
    m = Matcher([rule])
    m.attach(g)
    same(m, g)
    for c in changes:
        apply_change(g, c)
        same(m, g)


@settings(max_examples=60, deadline=None)
@given(st.lists(rules(), min_size=2, max_size=4), st.lists(change, min_size=1, max_size=25), seeds)
def test_shared_network_keeps_each_rule_right(grammars: list, changes: list, seed: tuple):
    """Rules compiled into one network (sharing alpha memories and joins) stay independent."""
    rules_ = []
    for i, text in enumerate(grammars):
        rule = loads_grammar(text.replace("name: r", f"name: r{i}")).rules[0]
        rules_.append(rule)
    g = seeded_graph(seed)
    m = Matcher(rules_)
    m.attach(g)
    for c in changes:
        apply_change(g, c)
        with g.transaction():  # and a change set of several edits
            apply_change(g, c[:1] + tuple(reversed(c[1:])) if c[0] == "attr" else c)
        for i, rule in enumerate(rules_):
            inc = sorted(map(repr, map(sorted, (canonical(x.bindings) for x in m.matches(i)))))
            brute = sorted(map(repr, map(sorted, (canonical(b) for b in naive_matches(g, rule)))))
            assert inc == brute, rule.name
