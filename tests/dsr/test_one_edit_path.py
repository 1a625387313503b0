"""An edit outside a transaction is the same edit as one inside a transaction of its own.

The graph applies a single edit on a path of its own (checked whole before
anything changes, no undo log, the delta made directly; ``DSRGraph._one``).
Whatever it does must be what the transaction's path does with the same edit:
the same graph after it, the same change set (ops, deltas, Lamport clock,
sequence number), and for an edit the DSR refuses, the same error (class,
rule, element, message) with nothing changed. Checked on random edits against
the project's ontology (exclusive groups, attribute types) and with RT edges.
"""

from __future__ import annotations

from typing import Any, Callable

import hypothesis.strategies as st
from hypothesis import HealthCheck, given, settings

from clarc.dsr import DSRGraph
from clarc.dsr.changes import ChangeSet
from clarc.dsr.errors import DSRError
from clarc.dsr.ontology import Ontology
from tests.conftest import ROOT

ONTOLOGY = Ontology.load(ROOT / "rules" / "ontology.yaml")
NODES = {"world": "world", "robot": "robot", "person": "person", "speaking": "status",
         "answer": "status"}
NAMES = [*NODES, "ghost"]
LABELS = ["is", "is_not", "finish", "is_with", "waiting", "got", "RT", "no such label"]
VALUES = st.sampled_from([0, 1, 0.5, "a", "", True, None, [1, 2], {"bad": 1}, float("nan")])
ATTRS = st.dictionaries(st.sampled_from(["battery", "text", "value", "translation", "x", ""]),
                        VALUES, max_size=2)

edit = st.one_of(
    st.tuples(st.just("update_node"), st.sampled_from(NAMES), ATTRS),
    st.tuples(st.just("insert_node"), st.sampled_from([*NAMES, "new", "bad name"]),
              st.sampled_from(["robot", "status", "nope"]), ATTRS),
    st.tuples(st.just("set_edge"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS), ATTRS),
    st.tuples(st.just("rt"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.lists(st.floats(-2, 2), min_size=3, max_size=3)),
    st.tuples(st.just("update_edge"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS), ATTRS),
    st.tuples(st.just("delete_edge"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS)),
)
# Edges the ontology allows, in exclusive groups: accepted or refused by their group.
grouped = st.one_of(
    st.tuples(st.just("robot"), st.sampled_from(["speaking", "answer"]),
              st.sampled_from(["is", "is_not", "finish"])),
    st.tuples(st.just("robot"), st.just("person"), st.sampled_from(["is_with", "lost"])),
    st.tuples(st.just("person"), st.sampled_from(["answer", "speaking"]),
              st.sampled_from(["waiting", "got", "none"])),
).flatmap(lambda k: st.sampled_from([("set_edge", *k, {}), ("delete_edge", *k),
                                     ("update_edge", *k, {})]))
edit = st.one_of(edit, grouped, grouped)


def scene() -> DSRGraph:
    g = DSRGraph(agent="test", ontology=ONTOLOGY, clock=lambda: 42.0)
    with g.transaction():
        for name, type_ in NODES.items():
            g.insert_node(name, type_)
        g.insert_or_assign_edge("world", "robot", "RT", translation=[0.0, 0.0, 0.0])
        g.insert_or_assign_edge("robot", "speaking", "is_not")
    return g


def call(g: DSRGraph, e: tuple) -> Callable[[], Any]:
    kind = e[0]
    if kind == "update_node":
        return lambda: g.update_node(e[1], e[2])
    if kind == "insert_node":
        return lambda: g.insert_node(e[1], e[2], e[3])
    if kind == "set_edge":
        return lambda: g.insert_or_assign_edge(e[1], e[2], e[3], e[4])
    if kind == "rt":
        return lambda: g.insert_or_assign_edge(e[1], e[2], "RT", translation=e[3])
    if kind == "update_edge":
        return lambda: g.update_edge(e[1], e[2], e[3], e[4])
    return lambda: g.delete_edge(e[1], e[2], e[3])


def outcome(fn: Callable[[], Any]) -> tuple[str, ...] | None:
    try:
        fn()
    except DSRError as err:
        return (type(err).__name__, err.rule, err.element, str(err))
    return None


def deltas(cs: ChangeSet) -> list[tuple[Any, ...]]:
    return [(d.kind, d.key, d.old, d.new) for d in cs.deltas]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(edit, min_size=1, max_size=20))
def test_one_edit_is_a_transaction_of_one_edit(edits: list[tuple]) -> None:
    alone, boxed = scene(), scene()
    heard: dict[str, list[ChangeSet]] = {"alone": [], "boxed": []}
    alone.subscribe(heard["alone"].append)
    boxed.subscribe(heard["boxed"].append)
    for e in edits:
        before = alone.to_snapshot()

        def in_transaction() -> None:
            with boxed.transaction():
                call(boxed, e)()
        got, want = outcome(call(alone, e)), outcome(in_transaction)
        assert got == want, e
        if got is not None:
            assert alone.to_snapshot() == before, f"{e} was refused but changed the graph"
        assert alone.same_as(boxed)
        assert (alone.lamport, alone.seq) == (boxed.lamport, boxed.seq)
        assert len(heard["alone"]) == len(heard["boxed"])
        if heard["alone"]:
            a, b = heard["alone"][-1], heard["boxed"][-1]
            assert a.to_dict() == b.to_dict()
            assert deltas(a) == deltas(b)


def test_an_update_to_the_values_it_has_publishes_no_delta_and_keeps_the_element() -> None:
    g = scene()
    seen: list[ChangeSet] = []
    g.subscribe(seen.append)
    robot = g.update_node("robot", battery=0.5)
    again = g.update_node("robot", battery=0.5)
    assert again is robot  # the same object: nothing changed
    assert [len(cs.deltas) for cs in seen] == [1, 0] and [len(cs) for cs in seen] == [1, 1]
