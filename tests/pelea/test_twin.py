"""The PDDL twin of asp/cga.lp: it accepts every plan clingo returns, goes through the
same states, rejects wrong plans, and PDDL planners solve it."""

from __future__ import annotations

import pytest

from tests.pelea.test_planner import ITEMS, barthel, current_silence

pytest.importorskip("unified_planning", reason="unified-planning (a test extra) is not installed")

from clarc.dsr import DSRGraph  # noqa: E402
from clarc.pelea.planner import Plan, Step, plan  # noqa: E402
from clarc.pelea.twin import twin, validate  # noqa: E402


def check(g: DSRGraph, starts: list[str]) -> Plan:
    """clingo's plan for ``g``: it begins with ``starts``, the twin's validator accepts it,
    and the twin goes through the states clingo expects."""
    p = plan(g)
    assert p.names()[:len(starts)] == starts
    ok, why = validate(g, p)
    assert ok, why
    tw = twin(g)
    assert tw.trace(tw.translate(p.steps)) == list(p.states)
    return p


def mid(ontology, answered: int) -> DSRGraph:
    return barthel(ontology, answered=answered, greeted=True, introduced=True)


def lost(g: DSRGraph) -> DSRGraph:
    with g.transaction():
        g.delete_edge("robot", "person", "is_with")
        g.insert_or_assign_edge("robot", "person", "lost")
    return g


def skipped(g: DSRGraph, *items: str) -> DSRGraph:
    for item in items:
        g.update_node(item, status="skipped", tries=2)
    return g


def test_a_fresh_start(ontology):
    check(barthel(ontology), ["greet", "introduce", "ask(feeding)", "record_answer(feeding)"])


def test_mid_test(ontology):
    check(mid(ontology, 6), ["ask(toilet_use)"])


def test_a_first_silence_repeats_the_options(ontology):
    g = mid(ontology, 4)
    current_silence(g, "bowels", 1)
    check(g, ["repeat_options(bowels)", "record_answer(bowels)", "ask(bladder)"])


def test_a_second_silence_skips_the_item(ontology):
    g = mid(ontology, 4)
    current_silence(g, "bowels", 2)
    check(g, ["skip_item(bowels)", "ask(bladder)"])


def test_help_describes_the_options(ontology):
    g = mid(ontology, 4)
    with g.transaction():
        g.update_node("bowels", tries=1)
        g.insert_or_assign_edge("test", "bowels", "current")
        g.insert_node("help", "status")
        g.insert_or_assign_edge("person", "help", "wants", what="help")
    check(g, ["describe_options(bowels)", "record_answer(bowels)", "ask(bladder)"])


def test_a_patient_lost_is_called_back_and_asked_again(ontology):
    g = mid(ontology, 3)
    with g.transaction():
        g.update_node("dressing", tries=1)
        g.insert_or_assign_edge("test", "dressing", "current")
    check(lost(g), ["call_back", "repeat_question(dressing)", "record_answer(dressing)"])
    check(lost(mid(ontology, 3)), ["call_back", "ask(dressing)"])  # not asked yet: asked


def test_two_skipped_items_call_the_clinician(ontology):
    check(skipped(mid(ontology, 2), "grooming", "dressing"), ["call_clinician", "ask(bowels)"])


@pytest.mark.parametrize("before, called, starts", [
    # the skip that makes two: the clinician next, unless already called
    (["grooming"], False, ["skip_item(bowels)", "call_clinician", "ask(bladder)"]),
    (["grooming"], True, ["skip_item(bowels)", "ask(bladder)"]),
    # a third skip counts no further
    (["grooming", "dressing"], True, ["skip_item(bowels)", "ask(bladder)"]),
])
def test_each_state_of_the_skip_counter(ontology, before, called, starts):
    g = skipped(mid(ontology, 4), *before)
    current_silence(g, "bowels", 2)
    if called:
        g.insert_or_assign_edge("robot", "clinician", "calls")
    check(g, starts)


def test_the_validator_rejects_a_wrong_plan(ontology):
    g = mid(ontology, 4)
    current_silence(g, "bowels", 1)
    steps = plan(g).steps
    wrong = Plan((Step(1, "record_answer", ("bowels",)), *steps[2:]), 0, 0.0)  # no repeat after a silence
    assert validate(g, wrong)[0] is False
    assert validate(g, Plan(steps[:-1], 0, 0.0))[0] is False  # stops before the clinician is notified
    i, j = [k for k, s in enumerate(steps) if s.name == "ask"][:2]  # ask and record, twice
    swapped = list(steps)
    swapped[i:i + 2], swapped[j:j + 2] = steps[j:j + 2], steps[i:i + 2]
    assert validate(g, Plan(tuple(swapped), 0, 0.0))[0] is False  # out of the protocol's order
    ok, why = validate(g, Plan((Step(1, "ask", ("feeding",)), *steps), 0, 0.0))
    assert ok is False and "no action of the twin" in why  # feeding is answered already


def test_talking_before_calling_the_clinician_is_rejected(ontology):
    g = skipped(mid(ontology, 2), "grooming", "dressing")
    steps = plan(g).steps
    assert steps[0].name == "call_clinician"
    assert validate(g, Plan(steps[1:], 0, 0.0))[0] is False


def test_the_twin_needs_no_negative_conditions_nor_disjunctions(ontology):
    g = skipped(mid(ontology, 2), "grooming")
    current_silence(g, "bowels", 2)
    features = twin(g).problem.kind.features
    assert features.isdisjoint({"NEGATIVE_CONDITIONS", "DISJUNCTIVE_CONDITIONS", "CONDITIONAL_EFFECTS",
                                "EXISTENTIAL_CONDITIONS", "UNIVERSAL_CONDITIONS"}), features


def three_items(ontology, answered: int = 0) -> DSRGraph:
    g = barthel(ontology, answered=answered, greeted=bool(answered), introduced=bool(answered))
    for name in ITEMS[3:]:
        g.delete_node(name)
    return g


@pytest.mark.parametrize("engine, module", [("pyperplan", "up_pyperplan"),
                                            ("fast-downward", "up_fast_downward")])
def test_a_pddl_planner_solves_a_small_twin_as_short_as_clingo(ontology, engine, module):
    pytest.importorskip(module, reason=f"{engine} is not installed (pip install {module.replace('_', '-')})")
    from unified_planning.shortcuts import OneshotPlanner
    fresh = three_items(ontology)
    silence = three_items(ontology, answered=1)
    current_silence(silence, "bathing", 1)
    for g, starts in ((fresh, ["greet", "introduce", "ask(feeding)"]),
                      (silence, ["repeat_options(bathing)", "record_answer(bathing)"])):
        tw = twin(g)
        with OneshotPlanner(name=engine) as planner:
            res = planner.solve(tw.problem)
        assert res.plan is not None, res.status
        assert tw.validate(res.plan)[0]
        assert tw.steps(res.plan)[:len(starts)] == starts
        assert len(res.plan.actions) == len(plan(g))
