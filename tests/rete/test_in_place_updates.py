"""An element updated in place gives the matches a retraction and an assertion would.

When a node's or an edge's attributes change and no test of the network looks
at what changed, the network changes the element where it stands
(``Network.update_wme``): the tokens keep their place, only the values the
element binds and the element itself change in them. The reference is the
same matcher with ``network.update_in_place = False``, which retracts the old
element and asserts the new one: after every change set both must hold the
same matches (and the brute-force matcher's), must have published the same
changes, and no token may stand on an element the DSR has replaced.
"""

from __future__ import annotations

from collections import Counter
from typing import Any, Callable

import hypothesis.strategies as st
from hypothesis import HealthCheck, given, note, settings

from clarc.dsr import DSRGraph
from clarc.dsr.errors import DSRError
from clarc.grammar.loader import loads_grammar
from clarc.rete.engine import Engine
from clarc.rete.matcher import MatchChange, Matcher
from clarc.rete.naive import canonical, naive_matches
from clarc.rete.network import BetaMemory, Network, Token
from tests.rete.test_differential import LABELS, NAMES, TYPES, rules, seeded_graph, seeds

VALUES = st.sampled_from([0, 1, 2, 0, 1, 2, "a", True, 1.0, [1, 2]])

# Updates above all: attributes rules read (v, w), one they never read (u), removals.
update = st.one_of(
    st.tuples(st.just("v"), st.sampled_from(NAMES), VALUES),
    st.tuples(st.just("u"), st.sampled_from(NAMES), VALUES),
    st.tuples(st.just("unset_v"), st.sampled_from(NAMES)),
    st.tuples(st.just("w"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS), VALUES),
    st.tuples(st.just("edge_u"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS), VALUES),
    st.tuples(st.just("unset_w"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS)),
    st.tuples(st.just("edge"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS), st.one_of(st.none(), VALUES)),
    st.tuples(st.just("del_edge"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS)),
    st.tuples(st.just("retype"), st.sampled_from(NAMES), st.sampled_from(TYPES)),
)
change = st.one_of(update, update, update,
                   st.tuples(st.just("tx"), st.lists(update, min_size=2, max_size=4)))


def apply(g: DSRGraph, c: tuple) -> None:
    try:
        kind = c[0]
        if kind == "tx":
            with g.transaction():  # one change set of several edits
                for x in c[1]:
                    apply(g, x)
        elif kind == "v":
            g.update_node(c[1], v=c[2])
        elif kind == "u":
            g.update_node(c[1], u=c[2])
        elif kind == "unset_v":
            g.remove_node_attrs(c[1], "v")
        elif kind == "w":
            g.update_edge(c[1], c[2], c[3], w=c[4])
        elif kind == "edge_u":
            g.update_edge(c[1], c[2], c[3], u=c[4])
        elif kind == "unset_w":
            g.remove_edge_attrs(c[1], c[2], c[3], "w")
        elif kind == "edge":
            g.insert_or_assign_edge(c[1], c[2], c[3], **({} if c[4] is None else {"w": c[4]}))
        elif kind == "del_edge":
            g.delete_edge(c[1], c[2], c[3])
        else:  # the same name, another type, in one change set: an update of its key
            with g.transaction():
                old = g.get_node(c[1])
                attrs = dict(old.attrs) if old is not None else {}
                g.delete_node(c[1])
                g.insert_node(c[1], c[2], attrs)
    except DSRError:
        pass  # rejected edits change nothing


def tokens(net: Network) -> list[Token]:
    seen: set[int] = set()
    out: list[Token] = []
    stack: list[BetaMemory] = [net.root]
    while stack:
        b = stack.pop()
        if id(b) in seen:
            continue
        seen.add(id(b))
        out.extend(b.tokens)
        for child in b.children:
            for v in vars(child).values():
                if isinstance(v, BetaMemory):
                    stack.append(v)
    return out


def stands_on_current_elements(m: Matcher, g: DSRGraph) -> None:
    """Every element a token or an alpha memory holds is the graph's, not an older
    version (equal by value: a change set that changes nothing has no delta)."""
    for t in tokens(m.network):
        for w in (*t.wmes, *t.held):
            now = g.nodes.get(w.wkey) if isinstance(w.wkey, str) else g.edges.get(w.wkey)
            assert now is not None and now == w, f"a token holds {w!r}, the DSR {now!r}"
    for am in m.network.alpha.values():
        for k, w in am.items.items():
            now = g.nodes.get(k) if isinstance(k, str) else g.edges.get(k)
            assert now is not None and now == w


def match_set(m: Matcher, i: int) -> list[str]:
    return sorted(repr(sorted(canonical(dict(x.bindings)))) for x in m.matches(i))


def published(m: Matcher) -> list[Counter[tuple[str, int, Any]]]:
    """The changes ``m`` publishes, one counter per change set."""
    log: list[Counter[tuple[str, int, Any]]] = []

    def listen(changes: list[MatchChange], _cs: Any) -> None:
        log.append(Counter((c.kind, c.match.rule_index, c.match.key) for c in changes))
    m.subscribe(listen)
    return log


def counting(net: Network) -> list[bool]:
    """Record what ``net.update_wme`` answers (True: changed in place)."""
    answers: list[bool] = []
    real: Callable[[Any, Any], bool] = net.update_wme

    def update_wme(old: Any, new: Any) -> bool:
        answers.append(real(old, new))
        return answers[-1]
    net.update_wme = update_wme  # type: ignore[method-assign]
    return answers


def both(rules_: list[Any], g: DSRGraph) -> tuple[Matcher, Matcher]:
    fast = Matcher(rules_)
    ref = Matcher(rules_)
    ref.network.update_in_place = False
    fast.attach(g)
    ref.attach(g)
    return fast, ref


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(rules(), min_size=1, max_size=3), st.lists(change, min_size=1, max_size=25),
       seeds)
def test_updates_in_place_give_the_matches_retract_and_assert_give(
        grammars: list[str], changes: list[tuple], seed: tuple) -> None:
    rules_ = [loads_grammar(text.replace("name: r", f"name: r{i}")).rules[0]
              for i, text in enumerate(grammars)]
    for text in grammars:
        note(text)
    g = seeded_graph(seed)
    fast, ref = both(rules_, g)
    fast_log, ref_log = published(fast), published(ref)
    for c in changes:
        apply(g, c)
        assert fast_log == ref_log, f"after {c}"
        for i, rule in enumerate(rules_):
            assert match_set(fast, i) == match_set(ref, i)
            brute = sorted(repr(sorted(canonical(b))) for b in naive_matches(g, rule))
            assert match_set(fast, i) == brute
        stands_on_current_elements(fast, g)
        stands_on_current_elements(ref, g)


# ------------------------------------------------------------ by example --

TWO_HOP = """\
agent: t
rules:
  - name: two_hop
    match:
      nodes: {x: item, y: item, z: item}
      edges: ["x -p-> y {w: $w}", "y -q-> z"]
"""


def two_hop() -> tuple[DSRGraph, Matcher, list[bool]]:
    g = DSRGraph(agent="t")
    with g.transaction():
        for n in "abc":
            g.insert_node(n, "item", level=1)
        g.insert_or_assign_edge("a", "b", "p", w=1, note="x")
        g.insert_or_assign_edge("b", "c", "q")
    m = Matcher(loads_grammar(TWO_HOP).rules)
    answers = counting(m.network)
    m.attach(g)
    return g, m, answers


def production_tokens(m: Matcher) -> set[Token]:
    return set(m.chains[0].production.parent.tokens)


def test_a_bound_value_changes_the_match_but_not_the_tokens() -> None:
    g, m, answers = two_hop()
    log = published(m)
    before = production_tokens(m)
    g.update_edge("a", "b", "p", w=2)
    assert answers == [True]
    assert production_tokens(m) == before  # the same token, changed where it stands
    (match,) = m.matches("two_hop")
    assert match.value("w") == 2 and match.elements[0] is g.get_edge("a", "b", "p")
    # Another value of $w is another match instance: the old one goes, a new one comes.
    assert sorted(kind for kind, _, _ in log[-1]) == ["appeared", "disappeared"]


def test_an_attribute_no_rule_reads_updates_the_match() -> None:
    g, m, answers = two_hop()
    log = published(m)
    g.update_edge("a", "b", "p", note="y")
    g.update_node("c", level=2)
    assert answers == [True, True]
    assert [sorted(kind for kind, _, _ in c) for c in log] == [["updated"], ["updated"]]
    (match,) = m.matches("two_hop")
    assert match.bindings["z"] is g.get_node("c") and match.bindings["z"].attrs["level"] == 2


def test_a_bound_attribute_that_goes_is_a_retraction() -> None:
    g, m, answers = two_hop()
    g.remove_edge_attrs("a", "b", "p", "w")
    assert answers == [False] and m.matches("two_hop") == []
    g.update_edge("a", "b", "p", w=3)  # and one that comes back, an assertion
    assert answers == [False, False] and [x.value("w") for x in m.matches("two_hop")] == [3]


def test_an_attribute_a_join_tests_is_a_retraction_and_an_assertion() -> None:
    g = DSRGraph(agent="t")
    with g.transaction():
        g.insert_node("s1", "seat", number=1)
        g.insert_node("p", "party", count=0)
    m = Matcher(loads_grammar("""\
agent: t
rules:
  - name: current
    match:
      nodes: {s: seat, p: party}
    before: ["s {number: $n}", "p {count: $n}"]
""").rules)
    answers = counting(m.network)
    m.attach(g)
    g.update_node("p", count=1)
    assert answers == [False] and [x.value("s") for x in m.matches("current")] == ["s1"]


def test_only_what_a_guard_guards_is_made_again() -> None:
    g = DSRGraph(agent="t")
    with g.transaction():
        g.insert_node("r", "robot", battery=0.9)
        g.insert_node("s", "status")
        g.insert_or_assign_edge("r", "s", "is_not")
    m = Matcher(loads_grammar("""\
agent: t
rules:
  - name: low
    match:
      nodes: {r: robot, s: status}
      edges: ["r -is_not-> s"]
      where: "$r.battery < 0.2"
""").rules)
    answers = counting(m.network)
    m.attach(g)
    join = m.chains[0].production.parent.source.parent.source  # the join under the guard
    (above,) = join.output.tokens
    g.update_node("r", battery=0.1)
    assert answers == [True] and len(m.matches("low")) == 1
    assert set(join.output.tokens) == {above}  # the join's token kept its place...
    assert above.wmes[1] is g.get_node("r")  # ... holding the new node
    g.update_node("r", battery=0.5)
    assert m.matches("low") == [] and set(join.output.tokens) == {above}


def test_refraction_holds_across_an_update_in_place() -> None:
    g, _, _ = two_hop()
    e = Engine(g, [loads_grammar(TWO_HOP)])
    assert [f.names()["w"] for f in e.run()] == [1]
    g.update_edge("a", "b", "p", note="z")  # the same match instance: it does not fire again
    assert e.run() == []
    g.update_edge("a", "b", "p", w=5)  # another instance: it fires
    assert [f.names()["w"] for f in e.run()] == [5]
