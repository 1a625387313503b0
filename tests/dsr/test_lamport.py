"""The exact Lamport stamps of change sets applied from another graph.

Replicas and journal replays order concurrent edits by (Lamport clock,
agent): a replica applying another graph's change set must stamp it with
the same clock value the author gave it when it is behind, move past its
own clock when it is ahead, and every later local edit must come after
everything it has seen. ``>=`` is not enough to catch an off-by-one, so
these tests compare exact values.
"""

from __future__ import annotations

from clarc.dsr import ChangeSet, DSRGraph


def _edits(g: DSRGraph, n: int, prefix: str) -> list[ChangeSet]:
    """``n`` one-op change sets on ``g``, as committed."""
    out: list[ChangeSet] = []
    unsubscribe = g.subscribe(out.append)
    for i in range(n):
        g.insert_node(f"{prefix}{i}", "thing")
    unsubscribe()
    return out


def test_a_replica_behind_keeps_the_authors_stamps() -> None:
    a, b = DSRGraph(agent="a"), DSRGraph(agent="b")
    sent = _edits(a, 3, "x")
    got = [b.apply(cs) for cs in sent]
    assert [cs.lamport for cs in sent] == [1, 2, 3]
    assert [cs.lamport for cs in got if cs is not None] == [1, 2, 3]
    assert [cs.agent for cs in got if cs is not None] == ["a", "a", "a"]  # the author is kept
    assert b.lamport == 3


def test_a_replica_jumps_to_a_stamp_far_ahead_then_counts_on() -> None:
    a, b = DSRGraph(agent="a"), DSRGraph(agent="b")
    _edits(b, 2, "own")  # b at 2
    sent = _edits(a, 7, "x")[-1]  # a at 7
    got = b.apply(sent)
    assert got is not None and got.lamport == 7 and b.lamport == 7
    # The next local edit happens after what b has seen: 8, not 3.
    (mine,) = _edits(b, 1, "after")
    assert mine.lamport == 8


def test_a_replica_ahead_stamps_past_its_own_clock() -> None:
    a, b = DSRGraph(agent="a"), DSRGraph(agent="b")
    _edits(b, 10, "own")  # b at 10
    (sent,) = _edits(a, 1, "x")  # a at 1
    got = b.apply(sent)
    # Applying is an event of b: it must not reuse (or go below) b's own stamps.
    assert got is not None and got.lamport == 11 and b.lamport == 11


def test_plain_ops_are_stamped_with_the_local_clock() -> None:
    a, b = DSRGraph(agent="a"), DSRGraph(agent="b")
    _edits(b, 4, "own")
    sent = _edits(a, 9, "x")[-1]
    got = b.apply(list(sent.ops), agent="replayer")  # ops, not a change set: no clock to follow
    assert got is not None and got.lamport == 5 and got.agent == "replayer"


def test_two_graphs_that_talk_both_ways_never_reuse_a_stamp() -> None:
    a, b = DSRGraph(agent="a"), DSRGraph(agent="b")
    seen_a: list[ChangeSet] = []
    seen_b: list[ChangeSet] = []
    a.subscribe(seen_a.append)
    b.subscribe(seen_b.append)
    for i in range(3):
        (x,) = _edits(a, 1, f"a{i}-")
        b.apply(x)
        (y,) = _edits(b, 1, f"b{i}-")
        a.apply(y)
    # Each graph's journal is strictly increasing, and the two agree exactly.
    assert [cs.lamport for cs in seen_a] == [1, 2, 3, 4, 5, 6]
    assert [cs.lamport for cs in seen_b] == [1, 2, 3, 4, 5, 6]
    assert a.same_as(b)
