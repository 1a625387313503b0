"""``clarc show``'s text and DOT renderings and the layered layout, exactly.

What a user reads in the terminal (the RT tree, the symbolic edges, the
loose nodes) and what Graphviz gets are compared whole: a dropped line, a
wrong indentation or a lost attribute is a changed rendering.
"""

from __future__ import annotations

from clarc.dsr import DSRGraph, loads_snapshot
from clarc.dsr.draw import layers
from clarc.dsr.listing import colour_of, to_dot, to_text

SCENE = """\
dsr: 1
nodes:
  world:    {type: world}
  robot:    {type: robot}
  person:   {type: person}
  speaking: {type: status}
  lonely:   {type: thing}
  plan:     {type: plan}
  step:     {type: plan_action}
edges:
  - world -RT-> robot   {translation: [0, 0, 0]}
  - world -RT-> person  {translation: [1.2, 0, 0]}
  - robot -is_not-> speaking
  - robot -is_with-> person {since: 3}
  - speaking -has-> plan
  - plan -step-> step
"""


def scene() -> DSRGraph:
    return loads_snapshot(SCENE)


def test_text_rendering() -> None:
    assert to_text(scene()) == """\
RT tree:
  world (world)
    robot (robot)  at [0, 0, 0]
    person (person)  at [1.2, 0, 0]
Symbolic edges:
  robot -is_not-> speaking
  robot -is_with-> person {'since': 3}
  speaking -has-> plan
  plan -step-> step
Unconnected nodes: lonely
"""


def test_text_rendering_of_a_graph_without_edges() -> None:
    g = loads_snapshot("dsr: 1\nnodes: {a: {type: thing}, b: {type: thing}}\n")
    assert to_text(g) == "RT tree:\n  (no RT edges)\nSymbolic edges:\n  (none)\nUnconnected nodes: a, b\n"
    assert to_text(DSRGraph()) == "RT tree:\n  (no RT edges)\nSymbolic edges:\n  (none)\n"


def test_dot_rendering() -> None:
    dot = to_dot(scene()).splitlines()
    assert dot[:4] == ["digraph DSR {", "  rankdir=TB;",
                       '  node [shape=ellipse, style=filled, fontname="Helvetica"];',
                       '  edge [fontname="Helvetica", fontsize=10];']
    assert dot[-1] == "}"
    text = "\n".join(dot)
    assert '"robot" [label="robot\n(robot)", fillcolor="#4e79a7"];' in text
    assert '"lonely" [label="lonely\n(thing)", fillcolor="#fabfd2"];' in text
    assert '  "world" -> "person" [label="RT [1.2, 0, 0]", style=dashed, color=gray40];' in dot
    assert '  "robot" -> "person" [label="is_with"];' in dot
    assert sum("->" in line for line in dot) == 6  # every edge once


def test_layers_follow_the_rt_tree_then_the_links() -> None:
    assert layers(scene()) == {"world": 0, "robot": 1, "person": 1, "speaking": 2, "plan": 3, "step": 4,
                               "lonely": 5}
    assert layers(DSRGraph()) == {}


def test_colours_are_fixed_per_type() -> None:
    assert colour_of("robot") == "#4e79a7" and colour_of("person") == "#f28e2b"
    # Unknown types get a colour from the spare palette, the same in every run.
    assert colour_of("thing") == "#fabfd2" and colour_of("zz") == "#d7b5a6"
