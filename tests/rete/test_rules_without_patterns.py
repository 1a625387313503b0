"""A rule with no positive pattern (only a negation) matches the empty graph.

Such a rule ("nobody is here") matches from the moment it is compiled,
before any WME arrives: that match must be there once a graph is attached,
go when its negation is violated, and come back when it is not.
"""

from __future__ import annotations

from clarc.dsr import DSRGraph
from clarc.grammar.loader import loads_grammar
from clarc.rete.engine import Engine
from clarc.rete.matcher import Matcher

GRAMMAR = """
agent: t
rules:
  - name: nobody_here
    match:
      not: [{nodes: {p: person}}]
  - name: someone_here
    match:
      nodes: {p: person}
"""


def counts(m: Matcher) -> tuple[int, int]:
    return len(m.matches("nobody_here")), len(m.matches("someone_here"))


def test_the_match_of_a_rule_without_patterns_comes_and_goes() -> None:
    g = DSRGraph()
    m = Matcher(loads_grammar(GRAMMAR).rules)
    m.attach(g)
    assert counts(m) == (1, 0)
    g.insert_node("p1", "person")
    assert counts(m) == (0, 1)
    g.insert_node("p2", "person")
    g.delete_node("p1")
    assert counts(m) == (0, 1)
    g.delete_node("p2")
    assert counts(m) == (1, 0)


def test_it_is_on_the_agenda_of_an_engine_over_an_empty_graph() -> None:
    e = Engine(DSRGraph(), [loads_grammar(GRAMMAR)])
    assert [a.rule.name for a in e.agenda.ready()] == ["nobody_here"]
