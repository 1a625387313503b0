"""Negations that a retraction unblocks must not see the retracted element.

Removing the tokens that hold a retracted WME can unblock a negated
conjunction (NCC) node: its token goes on at once, through the next
negation's sub-network, whose joins read the alpha memories. The WME must
already be gone from them, or a join takes it into a new token that nothing
removes any more: a stale negation result that blocks the match for good.
Found by the CLIPS oracle (test_clips_oracle.py::test_rich_rules_agree_with_clips).
"""

from __future__ import annotations

from typing import Any, Callable

import pytest

from clarc.dsr import DSRGraph
from clarc.grammar.loader import loads_grammar
from clarc.rete.matcher import Matcher
from clarc.rete.naive import naive_matches
from tests.rete.test_differential import apply_change, seeded_graph


def names(m: Matcher) -> list[dict[str, Any]]:
    return sorted((x.names() for x in m.matches(0)), key=repr)


def held_by_tokens(m: Matcher) -> set[Any]:
    """Every element a token registered in the network stands on (its own and its parents')."""
    return {w for holders in m.network.wme_tokens.values() for t in holders
            for w in (*t.held, *t.wmes)}


def check(grammar: str, g: DSRGraph, edits: list[Callable[[], None]]) -> Matcher:
    """After each edit, the incremental matcher agrees with a fresh one and no
    token stands on an element the DSR no longer holds."""
    m = Matcher(loads_grammar(grammar).rules)
    m.attach(g)
    for edit in edits:
        edit()
        fresh = Matcher(m.rules)
        fresh.attach(g)
        assert names(m) == names(fresh)
        present = {*g.nodes.values(), *g.edges.values()}
        assert held_by_tokens(m) <= present, "a token holds a retracted element"
    return m


# The counterexample as hypothesis found it (its rule, seed and changes).
FOUND = """\
agent: t
rules:
  - name: r
    match:
      nodes: {n0: a}
      not: [{nodes: {z0: {type: a, attrs: {v: 0}}}}, {nodes: {z0: a, z1: a}, edges: ["n0 -p-> z1"]}]
"""
FOUND_SEED = (["a", "a", "a", "b", "b", "a"], [0, 1, 0, 0, 0, 0],
              [("edge", "x0", "x0", "p", None), ("edge", "x0", "x0", "p", None),
               ("edge", "x5", "x1", "p", None)])
FOUND_CHANGES = [("del_node", "x0"), ("node", "x2", "b", 0)]


def test_the_counterexample_hypothesis_found() -> None:
    g = seeded_graph(FOUND_SEED)
    # Deleting x2 (the last other a with v = 0) unblocks the first 'not' for n0 = x5;
    # the second 'not' must then not take x2 for z0.
    m = check(FOUND, g, [lambda c=c: apply_change(g, c) for c in FOUND_CHANGES])
    assert names(m) == [{"n0": "x5"}]


def test_the_counterexample_agrees_with_clips() -> None:
    pytest.importorskip("clips", reason="clipspy is not installed: no CLIPS oracle")
    from tests.rete.test_clips_oracle import attach_both, compare

    g = seeded_graph(FOUND_SEED)
    m, oracle = attach_both([loads_grammar(FOUND).rules[0]], g)
    compare(m, oracle, g, [])
    for n, c in enumerate(FOUND_CHANGES):
        apply_change(g, c)
        compare(m, oracle, g, FOUND_CHANGES[:n + 1])
    assert len(m.matches(0)) == 1


TWO_NOTS_ON_NODES = """\
agent: t
rules:
  - name: lowest
    match:
      nodes: {n: a}
      not: [{nodes: {z: {type: a, attrs: {v: 0}}}}, {nodes: {z: a}, where: "$z.v < $n.v"}]
"""


def test_a_deleted_node_does_not_block_the_next_negation() -> None:
    g = DSRGraph()
    g.insert_node("x1", "a", v=1)
    g.insert_node("x2", "a", v=0)  # blocks n = x1 in both negations
    m = check(TWO_NOTS_ON_NODES, g, [lambda: g.delete_node("x2")])
    assert names(m) == [{"n": "x1"}]


def test_a_node_leaving_an_alpha_memory_does_not_block_the_next_negation() -> None:
    g = DSRGraph()
    g.insert_node("x1", "a", v=1)
    g.insert_node("x2", "a", v=0)

    def retype() -> None:  # one change set: the old x2 is retracted, a b is asserted
        with g.transaction():
            g.delete_node("x2")
            g.insert_node("x2", "b", v=0)
    m = check(TWO_NOTS_ON_NODES, g, [retype, lambda: g.update_node("x2", v=1),
                                     lambda: g.update_node("x1", v=0)])
    assert names(m) == [{"n": "x1"}]


TWO_NOTS_ON_EDGES = """\
agent: t
rules:
  - name: leaf
    match:
      nodes: {n: a}
      not: [{nodes: {z: a}, edges: ["n -p-> z"]}, {nodes: {z: {}}, edges: ["n -p-> z"]}]
"""


def test_a_deleted_edge_does_not_block_the_next_negation() -> None:
    g = DSRGraph()
    g.insert_node("x1", "a")
    g.insert_node("x2", "a")
    g.insert_or_assign_edge("x1", "x2", "p")  # blocks n = x1 in both negations
    m = check(TWO_NOTS_ON_EDGES, g, [lambda: g.delete_edge("x1", "x2", "p"),
                                     lambda: g.insert_or_assign_edge("x1", "x2", "p"),
                                     lambda: g.delete_node("x2")])
    assert names(m) == [{"n": "x1"}]


# A variable that only a negated edge uses, twice: the two attributes must
# hold the same value for the edge to block (unification), as the brute-force
# matcher (and so `clarc explain`) reads it. The network used to test only
# that both attributes exist. Found by the review of issue 16.
TWICE = """\
agent: t
rules:
  - name: r
    match:
      nodes: {p: person, a: status}
      edges: ["p -got-> a {value: 1}"]
      not: ["p -got-> a {value: $w, by: $w}"]
"""


@pytest.mark.parametrize("by, blocked", [("x", False), (1, True)])
def test_a_local_variable_twice_in_a_negated_edge_means_one_value(by: Any, blocked: bool) -> None:
    g = DSRGraph(agent="test")
    g.insert_node("p", "person")
    g.insert_node("a", "status")
    g.insert_or_assign_edge("p", "a", "got", value=1, by=by)
    m = Matcher(loads_grammar(TWICE).rules)
    m.attach(g)
    want = [] if blocked else [{"p": "p", "a": "a"}]
    assert names(m) == want
    assert [{k: b[k].name for k in ('p', 'a')} for b in naive_matches(g, m.rules[0])] == want
    g.insert_or_assign_edge("p", "a", "got", value=1, by="x" if blocked else 1)  # and back again
    assert names(m) == ([{"p": "p", "a": "a"}] if blocked else [])
