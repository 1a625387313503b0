"""Snapshots: the DESIGN.md format, round trips, and errors with positions."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from clarc.dsr import DSRGraph, SnapshotError, dumps_yaml, load_snapshot, loads_snapshot, save_snapshot
from clarc.dsr.snapshot import dumps_json

DESIGN_SNAPSHOT = """\
dsr: 1
nodes:
  world:    {type: world}
  robot:    {type: robot, attrs: {battery: 0.8}}
  person:   {type: person}
  speaking: {type: status}
  test:     {type: test, attrs: {protocol: barthel}}
  part:     {type: test_part}
edges:
  - world -RT-> robot   {translation: [0, 0, 0], rotation: [0, 0, 0]}
  - world -RT-> person  {translation: [1.2, 0, 0], rotation: [0, 0, 3.1416]}
  - robot -is_with-> person
  - robot -is_not-> speaking
  - test -is_in-> part  {text: "Do you need help to eat?"}
"""


def test_design_md_snapshot_loads_as_written(ontology):
    g = loads_snapshot(DESIGN_SNAPSHOT, ontology=ontology)
    assert g.get_node("robot").attrs["battery"] == 0.8
    assert g.get_edge("test", "part", "is_in").attrs["text"] == "Do you need help to eat?"
    assert np.allclose(g.transform("world", "person") @ [0, 0, 0, 1], [1.2, 0, 0, 1])


def test_round_trip_is_exact_and_deterministic(tmp_path: Path):
    g = loads_snapshot(DESIGN_SNAPSHOT)
    g.update_node("robot", pose=np.arange(6, dtype=np.int32).reshape(2, 3),
                  tags=["a", 'say "hi"', "x: y", "{}"], none=None, tiny=1e-12, flag=True)
    text = dumps_yaml(g)
    again = loads_snapshot(text)
    assert again.same_as(g) and dumps_yaml(again) == text
    for name in ("s.yaml", "s.json"):
        save_snapshot(g, tmp_path / name)
        assert load_snapshot(tmp_path / name).same_as(g)
    assert json.loads((tmp_path / "s.json").read_text())["dsr"] == 1
    assert dumps_json(load_snapshot(tmp_path / "s.json")) == (tmp_path / "s.json").read_text()


def test_examples_load_against_the_ontology(ontology):
    examples = sorted((Path(__file__).parents[2] / "examples").glob("*.yaml"))
    assert len(examples) >= 3
    for path in examples:
        g = load_snapshot(path, ontology=ontology)
        assert g.get_node("robot") is not None, path


@pytest.mark.parametrize("text, line, col, message", [
    ("dsr: 1\nnodes:\n  a: {type: x\n", 4, 1, "YAML syntax error"),
    ("dsr: 2\nnodes: {}\n", 1, 6, "unsupported snapshot version"),
    ("dsr: 1\nnodes:\n  a: {typ: x}\n", 3, 7, "unknown key 'typ'"),
    ("dsr: 1\nnodes:\n  a: {type: x}\nedges:\n  - a -is-> ghost\n", 5, 5, "no node 'ghost'"),
    ("dsr: 1\nnodes:\n  a: {type: x}\nedges:\n  - a -is-> a\n", 5, 5, "itself"),
    ("dsr: 1\nnodes:\n  a: {type: x}\n  b: {type: x}\nedges:\n  - a -RT-> b\n  - b -RT-> a\n",
     7, 5, "cycle"),
    ("dsr: 1\nnodes:\n  a: {type: x}\n  b: {type: x}\n  c: {type: x}\nedges:\n"
     "  - a -RT-> c\n  - b -RT-> c\n", 8, 5, "2 RT parents"),
    ("dsr: 1\nnodes:\n  a: !!python/object:os.system {type: x}\n", 3, 6, "tag"),
    ("dsr: 1\nnodes:\n  a: {type: x}\n  a: {type: y}\n", 4, 3, "duplicate key 'a'"),
    ("dsr: 1\nnodes:\n  a: {type: x}\nedges:\n  - a is b\n", 5, 5, "cannot read edge"),
    ("dsr: 1\nnodes:\n  a: {type: x, attrs: {v: {deep: 1}}}\n", 3, 27, "mappings are not"),
])
def test_malformed_snapshots_say_where_and_what(text, line, col, message):
    with pytest.raises(SnapshotError) as e:
        loads_snapshot(text, source="bad.yaml")
    err = e.value
    assert message in str(err)
    assert (err.file, err.line, err.column) == ("bad.yaml", line, col), str(err)
    assert str(err).startswith(f"bad.yaml:{line}:{col}: ")


def test_ontology_errors_in_snapshots_point_at_the_element(ontology):
    text = DESIGN_SNAPSHOT.replace("battery: 0.8", 'battery: "full"')
    with pytest.raises(SnapshotError, match="battery' must be float") as e:
        loads_snapshot(text, ontology=ontology, source="s.yaml")
    assert e.value.line == 4
    text = DESIGN_SNAPSHOT + "  - robot -is-> speaking\n"
    with pytest.raises(SnapshotError, match="exclusive group") as e:
        loads_snapshot(text, ontology=ontology, source="s.yaml")
    assert e.value.line == 15


def test_a_python_tag_never_runs(tmp_path):
    marker = tmp_path / "ran"
    text = f"dsr: 1\nnodes: !!python/object/apply:os.system ['touch {marker}']\n"
    with pytest.raises(SnapshotError):
        loads_snapshot(text)
    assert not marker.exists()


def test_empty_graph_round_trip():
    g = DSRGraph()
    assert loads_snapshot(dumps_yaml(g)).same_as(g)
