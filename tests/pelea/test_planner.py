"""PELEA's Decision Support: plans from typical states, and each contingency's repair."""

from __future__ import annotations

from pathlib import Path

import pytest

from clarc.cli import main
from clarc.dsr import DSRGraph, save_snapshot
from clarc.pelea.lift import facts
from clarc.pelea.planner import PlanningError, plan

ROOT = Path(__file__).resolve().parents[2]
ITEMS = ["feeding", "bathing", "grooming", "dressing", "bowels", "bladder", "toilet_use",
         "transfers", "mobility", "stairs"]


def barthel(ontology, answered: int = 0, **test_attrs) -> DSRGraph:
    g = DSRGraph(ontology=ontology)
    with g.transaction():
        for n, t in [("world", "world"), ("robot", "robot"), ("person", "person"),
                     ("answer", "status"), ("clinician", "clinician")]:
            g.insert_node(n, t)
        g.insert_node("test", "test", protocol="barthel", **test_attrs)
        g.insert_or_assign_edge("robot", "person", "is_with")
        for i, name in enumerate(ITEMS, 1):
            done = i <= answered
            g.insert_node(name, "item", id=name, order=i, status="answered" if done else "pending",
                          tries=1 if done else 0)
            g.insert_or_assign_edge("test", name, "has")
    return g


def test_a_fresh_start_plans_the_whole_test(ontology):
    p = plan(barthel(ontology))
    names = p.names()
    assert names[:3] == ["greet", "introduce", "ask(feeding)"]
    assert names[-3:] == ["goodbye", "store_results", "notify_clinician"]
    asked = [s.args[0] for s in p.steps if s.name == "ask"]
    assert asked == ITEMS  # every item, in the protocol's order
    assert len(p) == 2 + 2 * len(ITEMS) + 3


def test_mid_test_plans_only_the_rest_and_keeps_what_was_answered(ontology):
    p = plan(barthel(ontology, answered=6, greeted=True, introduced=True))
    asked = [s.args[0] for s in p.steps if s.name == "ask"]
    assert asked == ITEMS[6:]
    assert "greet" not in p.names() and "introduce" not in p.names()


def current_silence(g: DSRGraph, item: str, tries: int) -> None:
    g.update_node(item, tries=tries)
    g.insert_or_assign_edge("test", item, "current")
    g.insert_or_assign_edge("person", "answer", "none")


def test_a_first_silence_repeats_the_options(ontology):
    g = barthel(ontology, answered=4, greeted=True, introduced=True)
    current_silence(g, "bowels", 1)
    assert plan(g).names()[:2] == ["repeat_options(bowels)", "record_answer(bowels)"]


def test_a_second_silence_skips_the_item(ontology):
    g = barthel(ontology, answered=4, greeted=True, introduced=True)
    current_silence(g, "bowels", 2)
    assert plan(g).names()[:2] == ["skip_item(bowels)", "ask(bladder)"]


def test_two_unanswered_items_call_the_clinician_first(ontology):
    g = barthel(ontology, answered=2, greeted=True, introduced=True)
    for item in ("grooming", "dressing"):
        g.update_node(item, status="skipped", tries=2)
    assert plan(g).names()[0] == "call_clinician"
    g.insert_or_assign_edge("robot", "clinician", "calls")
    assert plan(g).names()[0] == "ask(bowels)"


def test_a_patient_out_of_view_is_called_back_first(ontology):
    g = barthel(ontology, answered=3, greeted=True, introduced=True)
    with g.transaction():
        g.delete_edge("robot", "person", "is_with")
        g.insert_or_assign_edge("robot", "person", "lost")
    assert plan(g).names()[:2] == ["call_back", "ask(dressing)"]


def test_the_end_of_the_test(ontology):
    g = barthel(ontology, answered=10, greeted=True, introduced=True, goodbye=True)
    assert plan(g).names() == ["store_results", "notify_clinician"]


def test_no_plan_is_a_clear_error_not_a_hang(ontology, tmp_path):
    with pytest.raises(PlanningError, match="cannot reach .every item answered or skipped. \\(10 of 10 left"):
        plan(barthel(ontology), max_horizon=5)
    (tmp_path / "lift.lp").write_text("this is not ASP")
    (tmp_path / "cga.lp").write_text("")
    with pytest.raises(PlanningError, match="does not load"):
        plan(barthel(ontology), asp_dir=tmp_path)


def test_lifting_is_plain_facts(ontology):
    lifted = facts(barthel(ontology, answered=1))
    assert 'node("feeding","item").' in lifted and 'attr("feeding","status","answered").' in lifted
    assert 'edge("robot","person","is_with").' in lifted


def test_clarc_plan_on_a_snapshot(ontology, tmp_path, capsys):
    snap = tmp_path / "mid.yaml"
    save_snapshot(barthel(ontology, answered=8, greeted=True, introduced=True), snap)
    onto = str(ROOT / "rules" / "ontology.yaml")
    assert main(["plan", str(snap), "--ontology", onto]) == 0
    out = capsys.readouterr().out
    assert "ask(mobility)" in out and "notify_clinician" in out
    assert main(["plan", str(snap), "--ontology", onto, "--json"]) == 0
    import json
    doc = json.loads(capsys.readouterr().out)
    assert doc["steps"][0] == {"t": 1, "action": "ask", "args": ["mobility"]}


def test_help_requested_describes_the_options_and_keeps_the_try(ontology):
    g = barthel(ontology, answered=3, greeted=True, introduced=True)
    with g.transaction():
        g.update_node("dressing", tries=1)
        g.insert_or_assign_edge("test", "dressing", "current")
        g.insert_node("help", "status")
        g.insert_or_assign_edge("person", "help", "wants")
    assert plan(g).names()[:3] == ["describe_options(dressing)", "record_answer(dressing)", "ask(bowels)"]


def test_a_patient_lost_mid_question_is_called_back_and_asked_again(ontology):
    g = barthel(ontology, answered=3, greeted=True, introduced=True)
    with g.transaction():
        g.update_node("dressing", tries=1)
        g.insert_or_assign_edge("test", "dressing", "current")
        g.delete_edge("robot", "person", "is_with")
        g.insert_or_assign_edge("robot", "person", "lost")
    assert plan(g).names()[:3] == ["call_back", "repeat_question(dressing)", "record_answer(dressing)"]


def test_an_answer_waiting_to_be_recorded_is_recorded_first(ontology):
    g = barthel(ontology, answered=5, greeted=True, introduced=True)
    with g.transaction():
        g.update_node("bladder", tries=2)
        g.insert_or_assign_edge("test", "bladder", "current")
        g.insert_or_assign_edge("person", "answer", "got", value=2)
    p = plan(g)
    assert p.names()[0] == "record_answer(bladder)"
    # What was answered stays answered: no step touches those items.
    assert not {s.args[0] for s in p.steps if s.args} & set(ITEMS[:5])


def test_the_plan_states_are_what_monitoring_compares(ontology):
    p = plan(barthel(ontology, answered=8, greeted=True, introduced=True))
    assert len(p.states) == len(p.steps) + 1
    assert 'tries("mobility",0)' in p.states[0]
    assert {'tries("mobility",1)', 'heard("mobility")'} <= p.states[1]  # optimistic: an answer is expected
    assert 'done("mobility")' in p.states[2] and 'heard("mobility")' not in p.states[2]
    assert "notified" in p.states[-1]


def test_windows_too_narrow_are_widened(ontology, monkeypatch):
    # Horizons lb .. lb + slack are tried; when none holds a plan, the planner
    # widens the item windows and tries again. Force it: start below the bound.
    import clarc.pelea.planner as planner
    exact = planner._lower_bound
    monkeypatch.setattr(planner, "SLACK", 1)
    monkeypatch.setattr(planner, "_lower_bound", lambda ctl: exact(ctl) - 3)
    p = plan(barthel(ontology, answered=8, greeted=True, introduced=True))
    assert p.stats["slack"] == 4 and len(p) == 7
    assert p.names()[-1] == "notify_clinician"


def test_a_timed_test_plans_with_its_own_domain(capsys):
    # grammars/tests/snapshots/pelea_gug_introduced.yaml: a Get Up & Go, introduced.
    snap = ROOT / "grammars" / "tests" / "snapshots" / "pelea_gug_introduced.yaml"
    assert main(["plan", str(snap), "--json"]) == 0
    import json
    steps = [s["action"] for s in json.loads(capsys.readouterr().out)["steps"]]
    assert steps == ["instruct", "start_walk", "goodbye", "store_results", "notify_clinician"]


def test_items_sharing_an_order_are_asked_one_after_the_other_by_name(ontology):
    g = barthel(ontology, answered=8, greeted=True, introduced=True)
    g.update_node("stairs", order=9)  # mobility is 9 too
    p = plan(g)
    assert p.names()[:4] == ["ask(mobility)", "record_answer(mobility)", "ask(stairs)", "record_answer(stairs)"]
    assert p.names()[4] == "goodbye"
    from clarc.pelea.twin import validate
    assert validate(g, p)[0]


def test_an_item_is_explained_once(ontology):
    g = barthel(ontology, answered=3, greeted=True, introduced=True)
    with g.transaction():
        g.update_node("dressing", tries=1, helped=True)  # explained already
        g.insert_or_assign_edge("test", "dressing", "current")
        g.insert_node("help", "status")
        g.insert_or_assign_edge("person", "help", "wants")
    assert "describe_options(dressing)" not in plan(g).names()
