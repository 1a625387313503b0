"""The journal: JSON Lines of change sets, and replay to any instant."""

from __future__ import annotations

import json

import numpy as np
import pytest

from clarc.dsr import DSRGraph, JournalError, JournalWriter, read_journal, replay


def test_replay_rebuilds_the_graph_at_any_instant(tmp_path):
    t = [0.0]
    g = DSRGraph(agent="speech", clock=lambda: t[0])
    g.insert_node("world", "world")
    path = tmp_path / "journal.jsonl"
    with JournalWriter(path).attach(g):  # writes the present content first
        t[0] = 1.0
        g.insert_node("robot", "robot", pose=np.eye(2))
        g.insert_or_assign_edge("world", "robot", "RT", translation=[1, 0, 0])
        t[0] = 2.0
        with g.transaction():
            g.update_node("robot", battery=0.5)
            g.insert_node("speaking", "status")
        t[0] = 3.0
        g.delete_node("speaking")
    assert replay(path).same_as(g)
    at2 = replay(path, until=2.0)
    assert "speaking" in at2 and at2.get_node("robot").attrs["battery"] == 0.5
    at1 = replay(path, until=1.0)
    assert "battery" not in at1.get_node("robot").attrs
    assert np.allclose(at1.transform_point("world", "robot", [0, 0, 0]), [1, 0, 0])
    records = [json.loads(line) for line in path.read_text().splitlines()]
    assert records[1]["agent"] == "speech" and records[1]["kind"] == "changeset"
    assert [r["lamport"] for r in records[1:]] == sorted(r["lamport"] for r in records[1:])


def test_other_record_kinds_are_skipped(tmp_path):
    g = DSRGraph()
    path = tmp_path / "j.jsonl"
    w = JournalWriter(path).attach(g)
    g.insert_node("a", "x")
    w.write_record({"kind": "firing", "rule": "start_speaking"})
    g.insert_node("b", "x")
    w.close()
    assert len(list(read_journal(path))) == 2 and replay(path).same_as(g)


def test_truncated_journal_is_reported_with_its_line(tmp_path):
    path = tmp_path / "j.jsonl"
    path.write_text('{"kind": "changeset", "agent": "a", "lamport": 1, "time": 0, "ops": []}\n'
                    '{"kind": "changeset", "agent": "a", "lam')
    with pytest.raises(JournalError) as e:
        replay(path)
    assert e.value.line == 2 and "truncated" in str(e.value)


def test_change_set_from_another_graph_converges():
    a = DSRGraph(agent="a")
    b = DSRGraph(agent="b")
    a.subscribe(b.apply)
    a.insert_node("x", "t", v=1)
    with a.transaction():
        a.insert_node("y", "t")
        a.insert_or_assign_edge("x", "y", "is")
    a.delete_node("y")
    assert a.same_as(b) and b.lamport >= a.lamport
