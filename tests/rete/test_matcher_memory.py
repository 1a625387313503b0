"""The matcher's memory returns to its size when the DSR does, and booleans are not numbers.

A robot runs for hours: every change set retracts and asserts WMEs, so any
bookkeeping a retraction forgets (the tokens registered under a WME, a
negative node's blockers, an index bucket) grows without bound. The size of
everything the network keeps is measured before and after churn that brings
the DSR back to where it was.

``True == 1`` and ``hash(True) == hash(1)`` in Python, but not in the DSR: a
flag set to ``true`` must not join with a count of ``1``, in a join, an
alpha memory's constant test, or a match's identity.
"""

from __future__ import annotations

from typing import Any, Iterator


from clarc.dsr import DSRGraph, loads_snapshot
from clarc.grammar.loader import loads_grammar
from clarc.rete.engine import Engine
from clarc.rete.matcher import Matcher
from clarc.rete.network import AlphaMemory, BetaMemory, Network

# Joins on nodes and on attribute values, a guard, a negation and a negated
# conjunction: every kind of node that keeps per-token state.
GRAMMAR = """
agent: t
rules:
  - name: speaks
    match:
      nodes: {r: robot, s: status, t: test, p: part}
      edges: ["t -is_in-> p {text: $text}"]
      where: "$text != ''"
    before: ["r -is_not-> s"]
  - name: same_level
    match:
      nodes: {a: robot, b: robot}
      edges: ["a -near-> b {level: $l}", "b -near-> a {level: $l}"]
  - name: alone
    match:
      nodes: {r: robot, s: status}
      not: [{nodes: {o: robot}, edges: ["r -near-> o"]}]
    before: ["r -is_not-> s"]
  - name: holds_for_a_neighbour
    match:
      nodes: {a: robot, b: robot, c: status}
      edges: ["a -near-> b", "b -holds-> c"]
  - name: unwatched
    match:
      nodes: {r: robot, s: status}
      not: ["s -sees-> r"]
"""

SCENE = """\
dsr: 1
nodes:
  r1: {type: robot, attrs: {battery: 0.5}}
  r2: {type: robot}
  s:  {type: status}
  t:  {type: test}
  p:  {type: part}
edges:
  - r1 -is_not-> s
  - r2 -holds-> s
  - t -is_in-> p {text: "Hello"}
"""


def _size(x: Any, seen: set[int]) -> int:
    """Entries in ``x`` and in every container or network object below it."""
    if id(x) in seen:
        return 0
    seen.add(id(x))
    if isinstance(x, dict):
        return len(x) + sum(_size(v, seen) for v in x.values())
    if isinstance(x, (list, tuple, set, frozenset)):
        return sum(_size(v, seen) for v in x)
    if hasattr(x, "__dict__") and type(x).__module__.startswith("clarc.rete"):
        return sum(_size(v, seen) for v in vars(x).values())
    return 0


def footprint(m: Matcher) -> dict[str, int]:
    """What the matcher keeps, by part. Tokens of the network are counted in
    the memories that hold them (not followed further: a token's parent and
    children are counted where they are held)."""
    net: Network = m.network
    seen: set[int] = set()
    betas: list[BetaMemory] = []
    stack: list[BetaMemory] = [net.root]
    while stack:
        b = stack.pop()
        if id(b) in seen:
            continue
        seen.add(id(b))
        betas.append(b)
        for child in b.children:
            for v in vars(child).values():
                if isinstance(v, BetaMemory):
                    stack.append(v)
    nodes = [c for b in betas for c in b.children]
    alphas: list[AlphaMemory] = list(net.alpha.values())
    return {
        "wme_tokens": sum(len(v) for v in net.wme_tokens.values()) + len(net.wme_tokens),
        "beta tokens": sum(len(b.tokens) for b in betas),
        "token children": sum(len(t.children) for b in betas for t in b.tokens),
        "beta indexes": sum(len(ix) + sum(len(bk) for bk in ix.values())
                            for b in betas for ix in b.indexes.values()),
        "alpha items": sum(len(a.items) + sum(len(ix) + sum(len(bk) for bk in ix.values())
                                              for ix in a.indexes.values()) for a in alphas),
        "node state": sum(len(v) for n in nodes for v in vars(n).values() if isinstance(v, dict)),
        "matches": sum(len(c) for c in m._current) + sum(len(c) for c in m._running.values()),
        "token keys": sum(len(ms.token_key) for ms in [*m._sets, *m._running_sets.values()])
        + len(m._pending),
    }


def churn(g: DSRGraph, i: int) -> Iterator[None]:
    """Edits a session makes, each undone before the round ends; yields after each."""
    g.update_node("r1", battery=0.1 * i)  # retract + assert a node many tokens stand on
    yield
    g.update_edge("t", "p", "is_in", text=f"question {i}")
    yield
    with g.transaction():
        g.insert_or_assign_edge("r1", "r2", "near", level=i)
        g.insert_or_assign_edge("r2", "r1", "near", level=i)
    yield
    g.update_edge("r2", "r1", "near", level=i + 1)  # the join on $l breaks from one side...
    yield
    g.update_edge("r1", "r2", "near", level=i + 2)  # ... and from the other
    yield
    g.insert_or_assign_edge("s", "r1", "sees")  # blocks a negation
    yield
    g.update_node("r1", battery=0.5)
    yield
    g.delete_edge("s", "r1", "sees")
    yield
    with g.transaction():
        g.delete_edge("r1", "r2", "near")
        g.delete_edge("r2", "r1", "near")
    yield
    g.insert_node("r3", "robot")
    g.insert_or_assign_edge("r3", "s", "is_not")
    yield
    g.update_edge("t", "p", "is_in", text="")  # the guard fails
    yield
    g.delete_node("r3")
    g.update_edge("t", "p", "is_in", text="Hello")
    yield


def same_as_fresh(m: Matcher, g: DSRGraph) -> None:
    """``m`` holds exactly what a matcher attached to ``g`` now holds (but for the
    alpha indexes made on first use, a one-off: FoldedJoinNode)."""
    fresh = Matcher(m.rules)
    fresh.attach(g)
    mine, theirs = footprint(m), footprint(fresh)
    mine.pop("alpha items")
    theirs.pop("alpha items")
    assert mine == theirs


def test_the_matchers_memory_is_what_a_fresh_matcher_would_hold() -> None:
    g = loads_snapshot(SCENE)
    m = Matcher(loads_grammar(GRAMMAR).rules)
    m.attach(g)
    before = footprint(m)
    assert before["wme_tokens"] > 0 and before["beta tokens"] > 0  # the scene is matched
    for i in range(3):
        for _ in churn(g, i):
            same_as_fresh(m, g)


def test_the_matchers_memory_shrinks_back_after_retractions() -> None:
    g = loads_snapshot(SCENE)
    m = Matcher(loads_grammar(GRAMMAR).rules)
    m.attach(g)
    before = footprint(m)
    matches = {r.name: len(m.matches(r.name)) for r in m.rules}
    for _ in churn(g, 0):
        pass
    warm = footprint(m)
    # Alpha memories build an index the first time a join asks for it (FoldedJoinNode),
    # a one-off; everything that holds tokens or WMEs is back to its size.
    assert {k: v for k, v in warm.items() if k != "alpha items"} == \
        {k: v for k, v in before.items() if k != "alpha items"}
    for i in range(1, 20):
        for _ in churn(g, i):
            pass
    assert footprint(m) == warm  # no growth with the number of rounds
    assert {r.name: len(m.matches(r.name)) for r in m.rules} == matches


def test_deleting_everything_empties_the_wme_bookkeeping() -> None:
    g = loads_snapshot(SCENE)
    m = Matcher(loads_grammar(GRAMMAR).rules)
    m.attach(g)
    for i in range(3):
        for _ in churn(g, i):
            pass
    with g.transaction():
        for name in list(g.nodes):
            g.delete_node(name)
    f = footprint(m)
    # Nothing is left in the DSR: no WME may still be registered anywhere.
    assert (f["wme_tokens"], f["alpha items"], f["matches"], f["token keys"]) == (0, 0, 0, 0)
    assert f["beta tokens"] == 1  # the root token only


# ---------------------------------------------------------- True is not 1 --

FLAGS = """
agent: t
rules:
  - name: same
    match:
      nodes: {a: robot, b: robot}
      edges: ["a -near-> b {v: $v}", "b -near-> a {v: $v}"]
  - name: is_true
    match:
      nodes: {a: robot, b: robot}
      edges: ["a -near-> b {v: true}"]
  - name: is_one
    match:
      nodes: {a: robot, b: robot}
      edges: ["a -near-> b {v: 1}"]
  - name: seen
    match:
      nodes: {a: robot, b: robot}
      edges: ["a -near-> b {v: $v}"]
"""


def flags(ab: Any, ba: Any) -> tuple[DSRGraph, Matcher]:
    g = DSRGraph(agent="test")
    with g.transaction():
        g.insert_node("a", "robot")
        g.insert_node("b", "robot")
        g.insert_or_assign_edge("a", "b", "near", v=ab)
        g.insert_or_assign_edge("b", "a", "near", v=ba)
    m = Matcher(loads_grammar(FLAGS).rules)
    m.attach(g)
    return g, m


def pairs(m: Matcher, rule: str) -> set[tuple[str, str]]:
    return {(x.value("a"), x.value("b")) for x in m.matches(rule)}


def test_true_does_not_join_with_1() -> None:
    _, m = flags(True, 1)
    assert pairs(m, "same") == set()
    _, m = flags(True, True)
    assert pairs(m, "same") == {("a", "b"), ("b", "a")}
    _, m = flags(1, 1.0)  # numbers compare by value
    assert pairs(m, "same") == {("a", "b"), ("b", "a")}
    _, m = flags(False, 0)
    assert pairs(m, "same") == set()


def test_a_constant_true_and_a_constant_1_are_different_tests() -> None:
    # Two rules whose only difference is true vs 1 must not share one alpha memory.
    _, m = flags(True, 1)
    assert pairs(m, "is_true") == {("a", "b")}
    assert pairs(m, "is_one") == {("b", "a")}


def test_a_value_changing_from_1_to_true_is_a_new_match_that_fires_again() -> None:
    g, _ = flags(1, 2)
    e = Engine(g, [loads_grammar(FLAGS)])
    fired = [(f.rule.name, f.names()["a"], f.names()["v"]) for f in e.run() if f.rule.name == "seen"]
    assert sorted(fired) == [("seen", "a", 1), ("seen", "b", 2)]
    g.update_edge("a", "b", "near", v=True)  # same elements, a different value
    fired = [(f.rule.name, f.names()["a"], f.names()["v"]) for f in e.run() if f.rule.name == "seen"]
    assert fired == [("seen", "a", True)]
    assert type(fired[0][2]) is bool


# In the DSR NaN equals NaN (values.equal, and the guard's ==), so a join on
# an attribute holding NaN must match as a guard comparing the two would.
# Today the hash index keys on the float itself, and NaN != NaN as a dict key.
def test_nan_joins_with_nan() -> None:
    _, m = flags(float("nan"), float("nan"))
    assert pairs(m, "same") == {("a", "b"), ("b", "a")}
    _, m = flags([1.0, float("nan")], [1.0, float("nan")])
    assert pairs(m, "same") == {("a", "b"), ("b", "a")}
