"""The naive matcher (the oracle of the differential tests and of ``clarc explain``)
applies guards, in the match and inside a negation, as the RETE network does."""

from __future__ import annotations

from clarc.dsr import loads_snapshot
from clarc.grammar.loader import loads_grammar
from clarc.rete.matcher import Matcher
from clarc.rete.naive import canonical, naive_matches

GRAMMAR = """
agent: t
rules:
  - name: low_battery
    match:
      nodes: {r: robot}
      where: "$r.battery < 0.2"
  - name: nobody_near
    match:
      nodes: {r: robot}
      not: [{nodes: {p: person}, edges: ["r -is_with-> p"], where: "$p.distance < 2"}]
"""

SCENE = """\
dsr: 1
nodes:
  r1: {type: robot, attrs: {battery: 0.1}}
  r2: {type: robot, attrs: {battery: 0.9}}
  p:  {type: person, attrs: {distance: 1.0}}
  q:  {type: person, attrs: {distance: 5.0}}
edges:
  - r1 -is_with-> p
  - r2 -is_with-> q
"""


def test_guards_agree_with_the_network() -> None:
    g = loads_snapshot(SCENE)
    rules = loads_grammar(GRAMMAR).rules
    m = Matcher(rules)
    m.attach(g)
    for rule in rules:
        naive = {canonical(b) for b in naive_matches(g, rule)}
        assert naive == {canonical(dict(x.bindings)) for x in m.matches(rule.name)}, rule.name
    assert [b["r"].name for b in naive_matches(g, rules[0])] == ["r1"]
    assert [b["r"].name for b in naive_matches(g, rules[1])] == ["r2"]
