"""Every plan clingo returns is valid for the PDDL twin (unified-planning's validator)."""

from __future__ import annotations

import pytest

from tests.pelea.test_planner import barthel, current_silence

pytest.importorskip("unified_planning", reason="unified-planning (a test extra) is not installed")

from clarc.pelea.planner import Plan, Step, plan  # noqa: E402
from clarc.pelea.twin import validate  # noqa: E402


def states(ontology):
    yield "fresh start", barthel(ontology)
    yield "mid-test", barthel(ontology, answered=6, greeted=True, introduced=True)
    g = barthel(ontology, answered=4, greeted=True, introduced=True)
    current_silence(g, "bowels", 1)
    yield "silence once", g
    g = barthel(ontology, answered=4, greeted=True, introduced=True)
    current_silence(g, "bowels", 2)
    yield "silence twice", g
    g = barthel(ontology, answered=2, greeted=True, introduced=True)
    for item in ("grooming", "dressing"):
        g.update_node(item, status="skipped", tries=2)
    yield "two skipped", g
    g = barthel(ontology, answered=3, greeted=True, introduced=True)
    with g.transaction():
        g.delete_edge("robot", "person", "is_with")
        g.insert_or_assign_edge("robot", "person", "lost")
    yield "patient out of view", g


def test_every_plan_validates(ontology):
    for what, g in states(ontology):
        ok, why = validate(g, plan(g))
        assert ok, f"{what}: {why}"


def test_the_validator_rejects_a_wrong_plan(ontology):
    g = barthel(ontology, answered=4, greeted=True, introduced=True)
    current_silence(g, "bowels", 1)
    wrong = Plan((Step(1, "record_answer", ("bowels",)),), 1, 0.0)  # no repeat after a silence
    assert validate(g, wrong)[0] is False
    incomplete = Plan(plan(g).steps[:-1], 0, 0.0)  # stops before the clinician is notified
    assert validate(g, incomplete)[0] is False
