"""``twin.problem(g)``: the PDDL problem a user exports for another planner."""

from __future__ import annotations

import pytest

from clarc.dsr import Ontology
from tests.pelea.test_planner import barthel

pytest.importorskip("unified_planning", reason="unified-planning (a test extra) is not installed")

from clarc.pelea.twin import problem, twin  # noqa: E402


def test_the_problem_is_the_twins_with_every_action_and_goal(ontology: Ontology) -> None:
    g = barthel(ontology, answered=0, greeted=False, introduced=False)
    p = problem(g)
    assert p is not None and p.name == twin(g).problem.name == "cga"
    names = {a.name for a in p.actions}
    assert {"greet", "introduce", "goodbye", "store_results", "notify_clinician", "call_back",
            "call_clinician", "ask_feeding", "record_answer_stairs"} <= names
    assert len(p.goals) == 12  # the session's goals, for the ten Barthel items
