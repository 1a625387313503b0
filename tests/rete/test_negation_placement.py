"""A negation waits for every variable it uses, including one a node's attributes bind.

``!r -speaks-> p {lang: $l}`` with ``$l`` bound by another node's
attributes must test the edge's language against that value; placed before
``$l`` is bound it would take any language and block every match.
"""

from __future__ import annotations

import pytest

from clarc.dsr import loads_snapshot
from clarc.grammar.loader import loads_grammar
from clarc.rete.matcher import Matcher

SCENE = """\
dsr: 1
nodes:
  robot: {type: robot}
  tutor: {type: robot, attrs: {lang: es}}
  carlos: {type: person}
edges:
  - robot -speaks-> carlos {lang: en}
"""


@pytest.mark.parametrize("nodes", [
    "{r: {type: robot, name: robot}, p: person, a: {type: robot, name: tutor, attrs: {lang: $l}}}",
    "{a: {type: robot, name: tutor, attrs: {lang: $l}}, r: {type: robot, name: robot}, p: person}",
])
def test_a_negation_uses_a_value_bound_by_a_nodes_attributes(nodes: str) -> None:
    grammar = loads_grammar(f"""
agent: t
rules:
  - name: not_yet_in_the_tutors_language
    match:
      nodes: {nodes}
      not: ["r -speaks-> p {{lang: $l}}"]
""")
    m = Matcher(grammar.rules)
    g = loads_snapshot(SCENE)
    m.attach(g)
    assert [x.names() for x in m.matches(0)] == [{"r": "robot", "p": "carlos", "a": "tutor", "l": "es"}]
    g.update_edge("robot", "carlos", "speaks", lang="es")
    assert m.matches(0) == []
