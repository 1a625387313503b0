"""Which DSR changes wake Monitoring.

Monitoring lifts the DSR only after a change set that can change a fluent:
one touching a type, label or attribute ``asp/lift.lp`` reads. A change it
wrongly ignores leaves the plan waiting on a state that has already changed
(a stalled session); one it wrongly takes costs a lift. The rule, per kind
of op, is checked against lift.lp's own vocabulary.
"""

from __future__ import annotations

import pytest

from clarc.dsr.changes import DeleteEdge, DeleteNode, InsertNode, SetEdge, UpdateEdge, UpdateNode
from clarc.pelea.monitor import relevant
from clarc.pelea.lift import vocabulary
from clarc.pelea.planner import ASP

WORDS = vocabulary(ASP / "lift.lp")


def test_the_vocabulary_is_what_lift_lp_reads() -> None:
    # The fluents come from these; RT edges, poses and the speaking status do not.
    assert {"item", "tries", "answered", "skipped", "is_with", "got", "none", "person"} <= WORDS
    assert not {"RT", "speaking", "is_not", "text"} & WORDS


@pytest.mark.parametrize("op, wakes", [
    (InsertNode("i1", "item", {}), True),  # a type lift.lp reads
    (InsertNode("p1", "plan_action", {}), False),
    (DeleteNode("anything"), True),  # a deleted node may have carried anything
    (SetEdge("person", "answer", "got", {}), True),
    (SetEdge("world", "robot", "RT", {}), False),
    (UpdateEdge("person", "answer", "none", {}), True),
    (UpdateEdge("test", "part", "is_in", {"text": "x"}), False),
    (DeleteEdge("robot", "person", "is_with"), True),
    (DeleteEdge("robot", "speaking", "is_not"), False),
    (UpdateNode("feeding", {"tries": 1}), True),
    (UpdateNode("feeding", {"spoken": "x"}), False),
    (UpdateNode("feeding", {}, ("spoken",)), False),
    (UpdateNode("feeding", {}, ("tries",)), True),  # removing an attribute lift.lp reads
])
def test_a_change_wakes_monitoring_only_if_lift_lp_reads_it(op: object, wakes: bool) -> None:
    assert relevant(op, WORDS) is wakes
