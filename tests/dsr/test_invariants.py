"""The structural invariants as a pure function of edges, and the views the DSR's algorithms read."""

from __future__ import annotations

import doctest
from types import ModuleType

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from clarc.dsr import DSRError, DSRGraph, graph, invariants, snapshot_codec
from clarc.dsr.invariants import (NO_SELF_LOOP, RT_ACYCLIC, RT_SINGLE_PARENT, EdgeProblem,
                                  edge_problems, rt_cycle)
from clarc.dsr.journal import content_ops
from clarc.dsr.kinematics import Kinematics

RT = "RT"


@pytest.mark.parametrize("module", [invariants, snapshot_codec, graph])
def test_module_doctests(module: ModuleType) -> None:
    result = doctest.testmod(module)
    assert result.attempted > 0 and result.failed == 0


def test_a_tree_breaks_nothing() -> None:
    assert edge_problems([("world", "robot", RT), ("robot", "camera", RT),
                          ("robot", "person", "sees"), ("person", "robot", "sees")]) == []


def test_self_loops_of_any_label() -> None:
    assert edge_problems([("a", "a", "sees"), ("a", "b", "is")]) == [EdgeProblem(NO_SELF_LOOP, 0, "a")]
    # An RT self-loop is also the shortest RT cycle.
    assert edge_problems([("a", "a", RT)]) == [EdgeProblem(NO_SELF_LOOP, 0, "a"),
                                              EdgeProblem(RT_ACYCLIC, 0, "a")]


def test_a_second_rt_parent_is_reported_at_the_last_distinct_parent() -> None:
    edges = [("w", "x", RT), ("w", "x", RT), ("v", "x", RT), ("u", "x", RT), ("w", "y", RT)]
    assert edge_problems(edges) == [EdgeProblem(RT_SINGLE_PARENT, 3, "x", first=0)]
    assert edge_problems(edges[:2]) == []  # the same RT edge twice is one parent
    assert edge_problems([("w", "x", RT), ("v", "x", "sees")]) == []  # symbolic edges are no parents


def test_a_cycle_is_reported_once_at_the_first_node_on_it() -> None:
    edges = [("c", "a", RT), ("a", "b", RT), ("b", "c", RT), ("y", "x", RT), ("x", "y", RT)]
    assert edge_problems(edges) == [EdgeProblem(RT_ACYCLIC, 0, "a")]


def test_rt_cycle_climbs_parents() -> None:
    parent = {"a": "b", "b": "c", "c": None, "x": "y", "y": "x", "s": "x"}
    assert not rt_cycle("a", parent.get)
    assert rt_cycle("x", parent.get) and rt_cycle("s", parent.get)
    assert not rt_cycle("unknown", parent.get)


names = st.sampled_from("abcde")
edges_st = st.lists(st.tuples(names, names, st.sampled_from([RT, RT, "sees"])), max_size=8)


@settings(max_examples=300, deadline=None)
@given(edges_st)
def test_the_pure_check_agrees_with_the_graph(edges: list[tuple[str, str, str]]) -> None:
    """edge_problems finds a problem exactly when the DSR refuses the edges as one change set,
    and its first problem is the rule the DSR names."""
    g = DSRGraph()
    with g.transaction():
        for n in "abcde":
            g.insert_node(n, "thing")
    problems = edge_problems(edges)
    try:
        with g.transaction():
            for src, dst, label in edges:
                g.insert_or_assign_edge(src, dst, label)
    except DSRError as e:
        assert problems, f"the DSR refused {edges} ({e.rule}) but edge_problems found nothing"
        assert e.rule == problems[0].rule
    else:
        assert problems == [], f"the DSR took {edges} but edge_problems found {problems}"


class PlainView:
    """A read-only view that is not a DSRGraph: what the protocols ask, and nothing more."""

    def __init__(self, g: DSRGraph) -> None:
        self.nodes = dict(g.nodes)
        self.edges = dict(g.edges)
        self.ontology = None

    def rt_parent(self, name: str) -> str | None:
        parents = self.rt_parents(name)
        return parents[0] if parents else None

    def rt_parents(self, name: str) -> list[str]:
        return [s for (s, d, label) in self.edges if d == name and label == RT]

    def rt_children(self, name: str) -> list[str]:
        return [d for (s, d, label) in self.edges if s == name and label == RT]


def chain() -> DSRGraph:
    g = DSRGraph()
    for n in ("world", "robot", "camera", "person"):
        g.insert_node(n, n)
    g.insert_or_assign_edge("world", "robot", RT, translation=[1, 0, 0], rotation=[0, 0, 1.5])
    g.insert_or_assign_edge("robot", "camera", RT, translation=[0, 0, 1.2])
    g.insert_or_assign_edge("world", "person", RT, translation=[3, 1, 0])
    return g


def test_kinematics_and_the_codec_work_on_any_view() -> None:
    g = chain()
    view = PlainView(g)
    k = Kinematics(view)
    for cached in (True, False):
        assert np.allclose(k.transform("camera", "person", agent="t", cached=cached),
                           g.transform("camera", "person"))
    assert snapshot_codec.dumps_yaml(view) == snapshot_codec.dumps_yaml(g)
    assert content_ops(view) == content_ops(g)


def test_the_commit_checks_read_only_the_view() -> None:
    g = chain()
    view = PlainView(g)
    view.edges[("person", "robot", RT)] = g.edges[("world", "robot", RT)]  # a second parent
    with pytest.raises(DSRError, match="RT parents") as e:
        invariants.check_commit(view, [("edge", ("person", "robot", RT), None)], "t")
    assert e.value.rule == RT_SINGLE_PARENT


def test_snapshot_data_decodes_to_the_ops_that_build_the_graph() -> None:
    g = chain()
    g.insert_or_assign_edge("robot", "person", "sees", distance=2.5)
    assert snapshot_codec.decode(g.to_snapshot()).ops == content_ops(g)
    assert DSRGraph.from_snapshot(g.to_snapshot()).same_as(g)
