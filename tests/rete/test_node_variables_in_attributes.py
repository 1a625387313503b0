"""A node variable in an attribute position matches the node's name.

``"r -tracks-> s {who: $p}"`` with ``$p`` a node: the edge's ``who`` must be
the name of the node bound to ``$p`` -- not any value (a join that forgot the
test would match every person).
"""

from __future__ import annotations

from clarc.dsr import loads_snapshot
from clarc.grammar.loader import loads_grammar
from clarc.rete.matcher import Matcher

GRAMMAR = """
agent: t
rules:
  - name: tracks_the_one_it_is_with
    match:
      nodes: {r: robot, p: person, s: status}
      edges: ["r -is_with-> p", "r -tracks-> s {who: $p}"]
  - name: partner_in_view
    match:
      nodes: {p: person, r: {type: robot, attrs: {partner: $p}}}
      edges: ["r -sees-> p"]
"""

SCENE = """\
dsr: 1
nodes:
  robot: {type: robot, attrs: {partner: alice}}
  alice: {type: person}
  bob:   {type: person}
  track: {type: status}
edges:
  - robot -is_with-> alice
  - robot -is_with-> bob
  - robot -tracks-> track {who: bob}
  - robot -sees-> alice
  - robot -sees-> bob
"""


def matches(rule: str) -> list[dict[str, str]]:
    m = Matcher(loads_grammar(GRAMMAR).rules)
    m.attach(loads_snapshot(SCENE))
    return [x.names() for x in m.matches(rule)]


def test_an_edge_attribute_names_the_bound_node() -> None:
    assert matches("tracks_the_one_it_is_with") == [{"r": "robot", "p": "bob", "s": "track"}]


def test_a_node_attribute_names_the_bound_node() -> None:
    assert matches("partner_in_view") == [{"p": "alice", "r": "robot"}]
