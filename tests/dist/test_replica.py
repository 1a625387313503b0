"""The replica: the conflict rule on hand-written cases, delivery faults, bad input, late joiners."""

from __future__ import annotations

import json

from clarc.dist import transport as keys
from clarc.dist import wire
from clarc.dist.merge import DELETED_ENDPOINT, EXCLUSIVE_GROUP, LWW, RT_ACYCLIC, RT_SINGLE_PARENT
from clarc.dist.netsim import Network
from clarc.dist.replica import Replica
from clarc.dist.wire import ChangeSetMsg
from clarc.dsr import DSRGraph
from clarc.dsr.changes import InsertNode, SetEdge, UpdateNode
from tests.dist.common import ONTOLOGY, Cluster, check_invariants


def concurrently(c: Cluster, *edits) -> None:
    """Each edit ``(replica index, function of its graph)`` made before any is delivered."""
    c.net.partition(*({f"r{i}"} for i in range(len(c.replicas))))
    for i, fn in edits:
        fn(c.graphs[i])
    c.settle()
    c.assert_converged()


def rules(c: Cluster) -> set[str]:
    return {x.rule for r in c.replicas for x in r.conflicts}


def reparent(child: str, parent: str):
    def fn(g: DSRGraph) -> None:
        with g.transaction():
            g.delete_edge(g.rt_parent(child), child, "RT")
            g.insert_or_assign_edge(parent, child, "RT")
    return fn


def test_a_multi_op_change_set_arrives_as_one_transaction():
    c = Cluster(2)
    seen = []
    c.graphs[1].subscribe(seen.append)
    with c.graphs[0].transaction(agent="speech"):
        c.graphs[0].update_node("t0", x=5)
        c.graphs[0].update_node("t1", s="a")
    c.net.run()
    assert len(seen) == 1 and seen[0].agent == "speech" and len(seen[0].ops) == 2
    c.assert_converged()


def test_concurrent_attribute_writes_last_writer_wins_ties_to_the_higher_agent():
    c = Cluster(3)
    concurrently(c, (0, lambda g: g.update_node("t0", x=1)), (2, lambda g: g.update_node("t0", x=3)),
                 (1, lambda g: g.update_node("t0", x=2)))
    assert c.graphs[0].nodes["t0"].attrs["x"] == 3  # same Lamport clock: r2 > r1 > r0
    lww = [x for x in c.replicas[0].conflicts if x.rule == LWW]
    assert lww and all(x.element == "node 't0' attribute 'x'" for x in lww)
    assert any(x.won.startswith("r2 (lamport") for x in lww)


def test_a_later_clock_wins_over_a_higher_agent():
    c = Cluster(2)
    c.net.partition({"r0"}, {"r1"})
    c.graphs[0].update_node("t0", x=1)
    c.graphs[0].update_node("t0", x=7)  # r0's clock is now ahead
    c.graphs[1].update_node("t0", x=2)
    c.settle()
    c.assert_converged()
    assert c.graphs[1].nodes["t0"].attrs["x"] == 7


def test_two_rt_parents_the_latest_set_wins_and_the_loser_does_not_come_back():
    c = Cluster(2)
    concurrently(c, (0, reparent("t1", "t0")), (1, reparent("t1", "t2")))
    assert c.graphs[0].rt_parent("t1") == "t2"
    assert RT_SINGLE_PARENT in rules(c)
    c.graphs[1].delete_edge("t2", "t1", "RT")
    c.settle()
    c.assert_converged()
    assert c.graphs[0].rt_parent("t1") is None  # t0 -RT-> t1 stays superseded


def test_an_rt_cycle_loses_its_oldest_edge_and_gets_it_back_when_the_cycle_breaks():
    c = Cluster(2)
    concurrently(c, (0, reparent("t1", "t0")), (1, reparent("t0", "t1")))
    g = c.graphs[0]
    # Same clock: r0's t0 -RT-> t1 is the older edge of the cycle and goes.
    assert g.get_edge("t0", "t1", "RT") is None and g.rt_parent("t0") == "t1"
    assert g.rt_parent("t1") is None
    assert RT_ACYCLIC in rules(c)
    c.graphs[1].delete_edge("t1", "t0", "RT")  # the cycle is gone: rule 6 shows t0 -RT-> t1 again
    assert c.graphs[1].rt_parent("t1") == "t0"  # on the replica that deleted, too
    c.settle()
    c.assert_converged()


def test_an_edge_to_a_concurrently_deleted_node_is_hidden_and_stays_hidden():
    c = Cluster(2)
    concurrently(c, (0, lambda g: g.delete_node("t3")),
                 (1, lambda g: g.insert_or_assign_edge("t3", "t0", "near", d=1.0)))
    assert "t3" not in c.graphs[1] and not c.graphs[1].get_edges(label="near")
    assert DELETED_ENDPOINT in rules(c)

    def again(g):
        with g.transaction():
            g.insert_node("t3", "thing")
            g.insert_or_assign_edge("world", "t3", "RT")
    again(c.graphs[0])
    c.settle()
    c.assert_converged()
    assert "t3" in c.graphs[1] and not c.graphs[1].get_edges(label="near")


def test_an_exclusive_group_keeps_the_latest_edge():
    def status(label):
        def fn(g):
            with g.transaction():
                g.delete_edge("t0", "st", "is_not")
                g.insert_or_assign_edge("t0", "st", label)
        return fn
    c = Cluster(2)
    concurrently(c, (1, status("is")), (0, status("finish")))
    assert [e.label for e in c.graphs[0].get_edges("t0", "st")] == ["is"]
    assert EXCLUSIVE_GROUP in rules(c)


def test_concurrent_update_and_delete_the_delete_wins_when_later():
    c = Cluster(2)
    concurrently(c, (0, lambda g: g.update_node("t2", x=9)), (1, lambda g: g.delete_node("t2")))
    assert "t2" not in c.graphs[0]


def inject(net: Network, m: ChangeSetMsg | bytes, name: str = "intruder") -> None:
    peer = net.peers.get(name) or net.peer(name)
    payload = m if isinstance(m, bytes) else wire.encode_changeset(m)
    peer.publish(keys.changesets("s", name), payload)
    net.run()


def test_what_the_ontology_refuses_is_dropped_not_raised():
    c = Cluster(2)
    bad = ChangeSetMsg("s", "intruder", 1, 99, 0.0, (
        UpdateNode("t0", {"x": "not an int", "s": "ok"}),
        InsertNode("alien", "spaceship"),
        SetEdge("t1", "t1", "near"),
        SetEdge("t1", "st", "near"),
        SetEdge("t1", "t2", "RT", {"matrix": [[2, 0, 0, 0]] * 4}),
    ))
    inject(c.net, bad)
    g = c.graphs[0]
    assert g.nodes["t0"].attrs == {"s": "ok"}  # the latest x is refused; the one before is gone
    assert "alien" not in g and not g.get_edges(label="near")
    assert g.rt_parent("t2") == "world"
    assert all(not r.problems for r in c.replicas)
    assert {"ontology", "invalid"} <= rules(c)
    c.assert_converged()


def test_bad_payloads_and_undeclared_agents_leave_the_replica_unchanged():
    net = Network()
    g = DSRGraph(agent="r0", ontology=ONTOLOGY)
    r = Replica("s", "r0", g, net.peer("r0"), allowed_agents={"r0", "speech"}).join()
    ok = ChangeSetMsg("s", "speech", 1, 1, 0.0, (InsertNode("t0", "thing"),))
    inject(net, wire.encode_changeset(ok).replace(b'"wire":1', b'"wire":2'), "speech")
    inject(net, wire.encode_changeset(ok)[:-5], "speech")
    inject(net, ChangeSetMsg("s", "intruder", 1, 1, 0.0, (InsertNode("t9", "thing"),)))
    inject(net, ChangeSetMsg("s", "speech", 1, 1, 0.0, (InsertNode("t8", "thing"),), author="mole"),
           "speech")
    inject(net, ChangeSetMsg("other", "speech", 2, 1, 0.0, (InsertNode("t7", "thing"),)), "speech")
    assert len(g) == 0
    problems = list(r.problems)
    assert problems[0] == ("change set refused: change set from agent 'speech' uses wire version 2; "
                           "this replica speaks version 1: run the same clarc version on every machine")
    assert "not JSON" in problems[1]
    assert "'intruder' is not an agent of session 's' (declared: r0, speech)" in problems[2]
    assert "made by 'mole', not an agent of session 's'" in problems[3]
    assert "is for session 'other'" in problems[4]
    assert all("\n" not in p for p in problems)


def test_duplicates_are_dropped_and_reordered_change_sets_wait_for_the_gap():
    net = Network()
    g = DSRGraph(agent="r0", ontology=ONTOLOGY)
    r = Replica("s", "r0", g, net.peer("r0")).join()
    msgs = [ChangeSetMsg("s", "speech", 1, 1, 0.0, (InsertNode("t0", "thing", {"x": 1}),)),
            ChangeSetMsg("s", "speech", 2, 2, 0.0, (UpdateNode("t0", {"x": 2}),)),
            ChangeSetMsg("s", "speech", 3, 3, 0.0, (UpdateNode("t0", {"x": 3}),))]
    inject(net, msgs[0], "speech")
    inject(net, msgs[2], "speech")  # early: held (nobody serves the history of 'speech')
    assert g.nodes["t0"].attrs["x"] == 1 and r.stats["held"] == 1
    inject(net, msgs[1], "speech")
    inject(net, msgs[1], "speech")
    assert g.nodes["t0"].attrs["x"] == 3 and r.stats["duplicates"] == 1
    assert r.streams == {"speech": 3}


def test_a_gap_is_filled_from_the_history_then_from_the_snapshot():
    c = Cluster(3)
    c.net.partition({"r2"}, {"r0", "r1"})
    for v in range(5):
        c.graphs[0].update_node("t0", x=v)
    c.net.run()  # lost on the way to r2
    c.net.heal()
    c.graphs[0].update_node("t0", x=10)  # r2 sees #n, misses the five before
    c.net.run()
    r2 = c.replicas[2]
    assert c.graphs[2].nodes["t0"].attrs["x"] == 10
    assert r2.stats["history_queries"] >= 1 and r2.stats["snapshot_queries"] == 1  # the join's
    c.assert_converged()
    for r in c.replicas:
        r.history_limit = 2
    c.net.partition({"r2"}, {"r0", "r1"})
    for v in range(5):
        c.graphs[0].update_node("t1", x=v)
    c.net.run()
    c.net.heal()
    c.graphs[0].update_node("t1", x=20)
    c.net.run()
    assert c.graphs[2].nodes["t1"].attrs["x"] == 20 and r2.stats["snapshot_queries"] == 2
    c.assert_converged()


def test_a_lost_last_change_set_is_found_by_sync():
    c = Cluster(2)
    c.net.drop = 1.0
    c.graphs[0].update_node("t0", x=4)
    c.net.run()
    assert c.graphs[1].nodes["t0"].attrs["x"] == 0
    c.net.drop = 0.0
    c.replicas[1].sync()
    assert c.graphs[1].nodes["t0"].attrs["x"] == 4


def test_a_late_joiner_gets_the_snapshot_then_the_live_stream():
    c = Cluster(2, seed=3, drop=0.3, reorder=0.3)
    for v in range(10):
        c.graphs[v % 2].update_node(f"t{v % 4}", x=v)
    c.net.step()
    late = DSRGraph(agent="r2", ontology=ONTOLOGY)
    checked = []
    late.subscribe(lambda cs: checked.append(check_invariants(late)))
    c.graphs.append(late)
    c.replicas.append(Replica("s", "r2", late, c.net.peer("r2")).join())
    assert late.same_as(c.graphs[0]) or c.net.in_flight  # the snapshot, and maybe more in flight
    c.graphs[0].update_node("t0", x=100)
    c.settle()
    c.assert_converged()
    assert late.nodes["t0"].attrs["x"] == 100 and checked


def test_a_restarted_agent_continues_its_stream():
    c = Cluster(2)
    c.graphs[1].update_node("t0", x=1)
    c.net.run()
    c.replicas[1].close()
    c.net.peers["r1"].close()
    del c.net.peers["r1"]
    g = DSRGraph(agent="r1", ontology=ONTOLOGY)
    r = Replica("s", "r1", g, c.net.peer("r1")).join()
    assert g.same_as(c.graphs[0]) and r.streams["r1"] == 1
    g.update_node("t0", x=2)
    c.net.run()
    assert c.graphs[0].nodes["t0"].attrs["x"] == 2


def test_content_made_before_join_is_published():
    net = Network()
    a = DSRGraph(agent="a", ontology=ONTOLOGY)
    a.insert_node("world", "world")
    ra = Replica("s", "a", a, net.peer("a")).join()
    b = DSRGraph(agent="b", ontology=ONTOLOGY)
    b.insert_node("st", "status")
    Replica("s", "b", b, net.peer("b")).join()
    net.run()
    assert set(a.nodes) == set(b.nodes) == {"world", "st"} and not ra.problems


def test_the_snapshot_message_round_trips_through_the_wire():
    c = Cluster(2)
    c.graphs[0].update_node("t0", x=3)
    c.net.run()
    m = c.replicas[0].snapshot_message()
    back = wire.decode_snapshot(wire.encode_snapshot(m))
    assert back.state.same_as(c.replicas[1].state) and back.streams == c.replicas[1].streams
    assert json.loads(wire.encode_snapshot(m))["kind"] == "snapshot"
