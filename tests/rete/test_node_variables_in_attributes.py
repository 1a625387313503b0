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


# An attribute may have the name of one of an element's own fields: it is still an
# attribute (the join code tells "src", the edge's source, from "@src", its attribute).
FIELDS = """
agent: t
rules:
  - name: named_like_fields
    match:
      nodes: {a: robot, b: robot}
      edges: ["a -near-> b {src: $s, dst: $d, label: $l, name: $n}"]
"""


def test_attributes_named_like_the_elements_fields_are_attributes() -> None:
    g = loads_snapshot("dsr: 1\nnodes: {a: {type: robot}, b: {type: robot}}\n"
                       'edges: [\'a -near-> b {src: "s", dst: "d", label: "l", name: "n"}\']\n')
    m = Matcher(loads_grammar(FIELDS).rules)
    m.attach(g)
    (match,) = m.matches("named_like_fields")
    assert {v: match.value(v) for v in "abs dln".replace(" ", "")} == {
        "a": "a", "b": "b", "s": "s", "d": "d", "l": "l", "n": "n"}
    g.update_edge("a", "b", "near", {"src": "s2"})  # bound, changed in place
    assert [x.value("s") for x in m.matches("named_like_fields")] == ["s2"]
