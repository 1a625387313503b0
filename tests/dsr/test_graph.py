"""The DSR graph API: edits, queries, views, invariants and atomicity."""

from __future__ import annotations

import numpy as np
import pytest

from clarc.dsr import (DSRError, DSRGraph, InvariantError, NotFoundError, OntologyError,
                       ChangeSet)


def small() -> DSRGraph:
    g = DSRGraph(agent="tester")
    g.insert_node("world", "world")
    g.insert_node("robot", "robot", battery=0.8)
    g.insert_node("person", "person")
    return g


def test_insert_get_update_delete_node():
    g = small()
    assert g.get_node("robot").attrs["battery"] == 0.8
    g.update_node("robot", {"name": "CLARC"}, battery=0.5)
    assert dict(g.get_node("robot").attrs) == {"battery": 0.5, "name": "CLARC"}
    g.remove_node_attrs("robot", "name")
    assert dict(g.get_node("robot").attrs) == {"battery": 0.5}
    g.delete_node("robot")
    assert g.get_node("robot") is None and "robot" not in g


def test_nodes_are_values_and_views_are_read_only():
    g = small()
    before = g.get_node("robot")
    g.update_node("robot", battery=0.1)
    assert before.attrs["battery"] == 0.8  # an old Node never changes under you
    with pytest.raises(TypeError):
        g.nodes["x"] = before  # type: ignore[index]
    with pytest.raises(TypeError):
        before.attrs["battery"] = 1.0  # type: ignore[index]
    assert list(g.nodes) == ["world", "robot", "person"]  # live view, insertion order


def test_values_are_copied_in():
    g = small()
    arr = np.arange(3.0)
    lst = [1, 2]
    g.update_node("robot", pose=arr, path=lst)
    arr[0] = 99.0
    lst.append(3)
    assert g.get_node("robot").attrs["pose"][0] == 0.0
    assert g.get_node("robot").attrs["path"] == [1, 2]
    assert not g.get_node("robot").attrs["pose"].flags.writeable


def test_edges_multi_labelled_and_queries():
    g = small()
    g.insert_or_assign_edge("robot", "person", "is_with")
    g.insert_or_assign_edge("robot", "person", "looks_at", angle=0.3)
    g.insert_or_assign_edge("person", "robot", "looks_at")
    assert {e.label for e in g.get_edges(src="robot", dst="person")} == {"is_with", "looks_at"}
    assert [str(e) for e in g.get_edges(label="looks_at")] == [
        "robot -looks_at-> person", "person -looks_at-> robot"]
    assert g.get_edges(dst="world") == []
    assert g.get_edge("robot", "person", "looks_at").attrs["angle"] == 0.3
    assert g.get_edge("person", "robot", "is_with") is None  # no implied inverse
    assert [n.name for n in g.get_nodes_by_type("person")] == ["person"]


def test_insert_or_assign_replaces_attrs_and_update_edge_merges():
    g = small()
    g.insert_or_assign_edge("robot", "person", "sees", a=1, b=2)
    g.insert_or_assign_edge("robot", "person", "sees", a=3)
    assert dict(g.get_edge("robot", "person", "sees").attrs) == {"a": 3}
    g.update_edge("robot", "person", "sees", b=4)
    assert dict(g.get_edge("robot", "person", "sees").attrs) == {"a": 3, "b": 4}


def test_delete_node_removes_its_edges_in_one_change_set():
    g = small()
    g.insert_or_assign_edge("world", "robot", "RT")
    g.insert_or_assign_edge("robot", "person", "is_with")
    g.insert_or_assign_edge("person", "robot", "sees")
    seen: list[ChangeSet] = []
    g.subscribe(seen.append)
    g.delete_node("robot")
    assert g.get_edges() == []
    assert len(seen) == 1
    assert [op.op for op in seen[0].ops] == ["delete_edge"] * 3 + ["delete_node"]
    assert g.rt_children("world") == []


@pytest.mark.parametrize("edit, rule", [
    (lambda g: g.insert_or_assign_edge("robot", "robot", "sees"), "no-self-loop"),
    (lambda g: g.insert_or_assign_edge("robot", "robot", "RT"), "no-self-loop"),
    (lambda g: g.insert_node("robot", "robot"), "unique-name"),
    (lambda g: g.insert_node("two words", "robot"), "node-name"),
    (lambda g: g.insert_or_assign_edge("robot", "person", "bad label"), "edge-label"),
    (lambda g: g.insert_or_assign_edge("robot", "person", "RT", translation=[1, 2]), "rt-value"),
    (lambda g: g.insert_or_assign_edge("robot", "person", "RT", matrix=np.ones((4, 4))), "rt-value"),
    (lambda g: g.update_node("robot", blob=object()), "attribute-value"),
])
def test_invariant_violations(edit, rule):
    g = small()
    g.insert_or_assign_edge("world", "robot", "RT")
    before = g.to_snapshot()
    with pytest.raises(InvariantError) as e:
        edit(g)
    assert e.value.rule == rule
    assert e.value.agent == "tester" and "tester" in str(e.value)
    assert g.to_snapshot() == before


def test_not_found_errors_name_the_element():
    g = small()
    with pytest.raises(NotFoundError, match="no node 'ghost'") as e:
        g.insert_or_assign_edge("robot", "ghost", "is_with")
    assert "robot -is_with-> ghost" in str(e.value)
    with pytest.raises(NotFoundError):
        g.update_node("ghost", x=1)
    with pytest.raises(NotFoundError):
        g.delete_edge("robot", "person", "is_with")
    with pytest.raises(NotFoundError):
        g.transform("world", "ghost")
    assert isinstance(e.value, KeyError) and isinstance(e.value, DSRError)


def test_second_rt_parent_and_cycle_are_rejected():
    g = small()
    g.insert_or_assign_edge("world", "robot", "RT")
    g.insert_or_assign_edge("robot", "person", "RT")
    with pytest.raises(InvariantError) as e:
        g.insert_or_assign_edge("world", "person", "RT")
    assert e.value.rule == "rt-single-parent" and "person" in str(e.value)
    with pytest.raises(InvariantError) as e:
        g.insert_or_assign_edge("person", "world", "RT")
    assert e.value.rule == "rt-acyclic"
    assert g.rt_parent("person") == "robot" and g.rt_parent("world") is None


def test_reparenting_in_one_transaction_may_pass_a_transient_state():
    g = small()
    g.insert_or_assign_edge("world", "robot", "RT")
    g.insert_or_assign_edge("robot", "person", "RT", translation=[1, 0, 0])
    with g.transaction():
        g.insert_or_assign_edge("world", "person", "RT", translation=[2, 0, 0])  # two parents for now
        g.delete_edge("robot", "person", "RT")
    assert g.rt_parent("person") == "world"
    assert np.allclose(g.transform_point("world", "person", [0, 0, 0]), [2, 0, 0])


def test_transaction_is_atomic_and_publishes_one_change_set():
    g = small()
    seen: list[ChangeSet] = []
    g.subscribe(seen.append)
    before = g.to_snapshot()
    with pytest.raises(InvariantError):
        with g.transaction():
            g.insert_node("speaking", "status")
            g.update_node("robot", battery=0.1)
            g.insert_or_assign_edge("robot", "speaking", "is")
            g.insert_or_assign_edge("speaking", "speaking", "is")  # rejected: whole set undone
    assert g.to_snapshot() == before and seen == []
    with g.transaction(agent="speech"):
        g.insert_node("speaking", "status")
        g.insert_or_assign_edge("robot", "speaking", "is")
    assert len(seen) == 1 and seen[0].agent == "speech" and len(seen[0].ops) == 2


def test_user_exception_in_transaction_rolls_back():
    g = small()
    before = g.to_snapshot()
    with pytest.raises(RuntimeError):
        with g.transaction():
            g.delete_node("person")
            raise RuntimeError("boom")
    assert g.to_snapshot() == before


def test_nested_transaction_failure_undoes_only_the_inner_block():
    g = small()
    seen: list[ChangeSet] = []
    g.subscribe(seen.append)
    with g.transaction():
        g.update_node("robot", battery=0.3)
        try:
            with g.transaction():
                g.update_node("person", {"name": "Carlos"})
                g.insert_or_assign_edge("person", "person", "x")
        except InvariantError:
            pass
    assert g.get_node("robot").attrs["battery"] == 0.3
    assert "name" not in g.get_node("person").attrs
    assert len(seen) == 1 and [op.op for op in seen[0].ops] == ["update_node"]


def test_change_sets_are_stamped_and_deltas_are_net():
    t = [10.0]
    g = DSRGraph(agent="a", clock=lambda: t[0])
    seen: list[ChangeSet] = []
    g.subscribe(seen.append)
    with g.transaction():
        g.insert_node("x", "thing", v=1)
        g.update_node("x", v=2)
        g.insert_node("y", "thing")
        g.delete_node("y")
    t[0] = 11.0
    g.update_node("x", v=2)  # same value: an op, but no delta
    assert [cs.lamport for cs in seen] == [1, 2] and [cs.time for cs in seen] == [10.0, 11.0]
    (delta,) = seen[0].deltas
    assert delta.kind == "node" and delta.old is None and delta.new.attrs["v"] == 2
    assert seen[1].deltas == ()


def test_subscriber_editing_the_graph_sees_change_sets_in_order():
    g = small()
    order: list[int] = []

    def react(cs: ChangeSet) -> None:
        order.append(cs.seq)
        if g.get_edge("robot", "person", "is_with") and "reacted" not in g.get_node("robot").attrs:
            g.update_node("robot", reacted=True)

    g.subscribe(react)
    g.subscribe(lambda cs: order.append(-cs.seq))
    g.insert_or_assign_edge("robot", "person", "is_with")
    first = g.seq - 1
    assert order == [first, -first, first + 1, -(first + 1)]


def test_ontology_checks(clarc_graph):
    g = clarc_graph
    with pytest.raises(OntologyError, match="unknown node type 'robto'.*did you mean 'robot'"):
        g.insert_node("r2", "robto")
    with pytest.raises(OntologyError, match="unknown edge label"):
        g.insert_or_assign_edge("robot", "person", "hugs")
    with pytest.raises(OntologyError, match="cannot go from a 'person' to a 'robot'") as e:
        g.insert_or_assign_edge("person", "robot", "is_with")
    assert e.value.rule == "ontology-endpoints"
    with pytest.raises(OntologyError, match="battery' must be float") as e:
        g.update_node("robot", battery="full")
    assert e.value.rule == "ontology-attribute-type"
    with pytest.raises(OntologyError, match="unknown attribute 'batery'.*did you mean 'battery'"):
        g.update_node("robot", batery=0.3)
    g.update_node("robot", battery=1)  # an int is a fine float


def test_exclusive_group_checked_on_the_whole_change(clarc_graph):
    g = clarc_graph
    with pytest.raises(OntologyError) as e:
        g.insert_or_assign_edge("robot", "speaking", "is")
    assert e.value.rule == "exclusive-group" and "is_not" in str(e.value)
    assert g.get_edge("robot", "speaking", "is") is None
    with g.transaction(agent="speech"):  # the during-state of start_speaking
        g.insert_or_assign_edge("robot", "speaking", "is")
        g.delete_edge("robot", "speaking", "is_not")
    assert g.get_edge("robot", "speaking", "is") is not None


def test_generic_graph_has_no_ontology_checks():
    g = DSRGraph()
    g.insert_node("a", "anything", whatever=[1, "x"])
    g.insert_node("b", "else")
    g.insert_or_assign_edge("a", "b", "is")
    g.insert_or_assign_edge("a", "b", "is_not")  # no exclusive groups without an ontology
    assert len(g.get_edges(src="a")) == 2


def test_to_networkx():
    g = small()
    g.insert_or_assign_edge("world", "robot", "RT", translation=[1, 0, 0])
    g.insert_or_assign_edge("robot", "person", "is_with")
    nxg = g.to_networkx()
    assert nxg.nodes["robot"]["type"] == "robot" and nxg.nodes["robot"]["battery"] == 0.8
    assert nxg.has_edge("robot", "person", key="is_with")
    assert nxg.edges["world", "robot", "RT"]["translation"] == [1, 0, 0]


def test_the_ontology_may_be_given_as_a_path():
    from pathlib import Path
    onto = Path(__file__).resolve().parents[2] / "rules" / "ontology.yaml"
    g = DSRGraph(ontology=str(onto))
    with pytest.raises(OntologyError, match="robto"):
        g.insert_node("r", "robto")
