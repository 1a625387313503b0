"""The semantics of DESIGN.md's "Grammars" section, through the firing API."""

from __future__ import annotations

from pathlib import Path

import pytest

from clarc.clock import VirtualClock
from clarc.dsr import DSRGraph, loads_snapshot
from clarc.grammar.loader import load_grammar, loads_grammar
from clarc.rete.engine import Engine, FiringError, Status

ROOT = Path(__file__).resolve().parents[2]
DESIGN = ROOT / "tests" / "data" / "design"  # DESIGN.md's examples, verbatim
SPEECH = load_grammar(DESIGN / "speech.yaml")

SCENE = """\
dsr: 1
nodes:
  world:    {type: world}
  robot:    {type: robot}
  person:   {type: person}
  speaking: {type: status}
  answer:   {type: status}
  test:     {type: test, attrs: {protocol: barthel}}
  part:     {type: test_part}
edges:
  - world -RT-> robot   {translation: [0, 0, 0]}
  - robot -is_with-> person
  - robot -is_not-> speaking
  - test -is_in-> part  {text: "Do you need help to eat?"}
"""


def scene(ontology, text: str = SCENE) -> DSRGraph:
    return loads_snapshot(text, ontology=ontology)


def test_start_speaking_publishes_during_then_after(ontology):
    g = scene(ontology)
    e = Engine(g, [SPEECH])
    act = e.next_activation()
    assert act.rule.name == "start_speaking" and act.match.value("text") == "Do you need help to eat?"
    f = e.fire(act)
    assert f.action == "say" and f.action_args == {"text": "Do you need help to eat?"}
    assert g.get_edge("robot", "speaking", "is") and not g.get_edge("robot", "speaking", "is_not")
    f.complete()
    assert g.get_edge("robot", "speaking", "finish") and not g.get_edge("robot", "speaking", "is")
    assert f.status is Status.DONE and e.next_activation() is None


def test_stays_quiet_with_nothing_to_say(ontology):
    g = scene(ontology, SCENE.replace("Do you need help to eat?", ""))
    assert Engine(g, [SPEECH]).run() == []


def test_refraction_and_refire_on_a_new_sentence(ontology):
    g = scene(ontology)
    e = Engine(g, [SPEECH])
    assert [f.rule.name for f in e.run()] == ["start_speaking"]
    # Back to "not speaking" with the same sentence: the match is new (it had
    # disappeared), so it fires again -- refraction is per match instance.
    with g.transaction():
        g.delete_edge("robot", "speaking", "finish")
        g.insert_or_assign_edge("robot", "speaking", "is_not")
    assert [f.action_args["text"] for f in e.run()] == ["Do you need help to eat?"]
    # An unrelated change does not re-enable a match that already fired.
    g.update_node("test", protocol="barthel-2")
    assert e.run() == []


def test_a_match_fires_once_until_it_disappears(ontology):
    rule = loads_grammar("""
agent: t
rules:
  - name: greet
    match: {nodes: {r: robot, p: person}}
    before: ["r -is_with-> p"]
    after: ["r -is_with-> p", "p {name: 'hello'}"]
""").rules[0]
    g = scene(ontology)
    e = Engine(g, [rule])
    assert len(e.run()) == 1
    g.update_node("robot", battery=0.5)  # the match is updated, not new
    assert e.run() == []
    g.delete_edge("robot", "person", "is_with")
    g.insert_or_assign_edge("robot", "person", "is_with")
    assert len(e.run()) == 1


def test_event_rule_binds_the_event_value(ontology):
    g = scene(ontology)
    g.insert_or_assign_edge("person", "answer", "waiting")
    e = Engine(g, [SPEECH])
    e.run()  # start_speaking
    assert e.deliver("answer", {"value": 2})
    (f,) = e.run()
    assert f.rule.name == "got_answer"
    assert g.get_edge("person", "answer", "got").attrs["value"] == 2
    assert not g.get_edge("person", "answer", "waiting")
    assert e.deliver("answer", {"value": 3}) == []  # nobody waits any more


def test_for_rule_waits_on_the_clock_and_is_withdrawn(ontology):
    clock = VirtualClock()
    g = scene(ontology)
    e = Engine(g, [SPEECH], clock=clock)
    e.run()
    g.insert_or_assign_edge("person", "answer", "waiting")
    clock.advance(7.9)
    assert e.run() == [] and e.next_due() == pytest.approx(8.0)
    clock.advance(0.1)
    assert [f.rule.name for f in e.run()] == ["no_answer"]
    assert g.get_edge("person", "answer", "none")
    # A new wait, answered before the 8 s: the timer is withdrawn.
    with g.transaction():
        g.delete_edge("person", "answer", "none")
        g.insert_or_assign_edge("person", "answer", "waiting")
    clock.advance(3)
    e.deliver("answer", {"value": 1})
    assert [f.rule.name for f in e.run()] == ["got_answer"]
    clock.advance(10)
    assert e.run() == [] and e.next_due() is None


PRIORITIES = """
agent: t
rules:
  - name: low
    match: {nodes: {r: robot, p: person}}
    before: ["r -is_with-> p"]
  - name: high
    priority: 5
    match: {nodes: {r: robot, p: person}}
    before: ["r -is_with-> p"]
  - name: also_low
    match: {nodes: {r: robot, p: person}}
    before: ["r -is_with-> p"]
  - name: recent
    match: {nodes: {r: robot, s: status}}
    before: ["r -finish-> s"]
"""


def test_conflict_resolution_priority_recency_then_file_order(ontology):
    g = scene(ontology)
    e = Engine(g, [loads_grammar(PRIORITIES)])
    with g.transaction():
        g.delete_edge("robot", "speaking", "is_not")
        g.insert_or_assign_edge("robot", "speaking", "finish")
    assert [a.rule.name for a in e.agenda.ready()] == ["high", "recent", "low", "also_low"]


def test_negation_in_match_not_and_before(ontology):
    grammar = loads_grammar("""
agent: t
rules:
  - name: alone
    match:
      nodes: {r: robot}
      not: [{nodes: {p: person}, edges: ["r -is_with-> p"]}]
  - name: quiet
    match: {nodes: {r: robot, s: status}}
    before: ["!r -is-> s", "!r -finish-> s"]
""")
    g = scene(ontology)
    e = Engine(g, [grammar])
    assert [m.names() for m in e.matcher.matches("alone")] == []
    assert {m.value("s") for m in e.matcher.matches("quiet")} == {"speaking", "answer"}
    g.delete_edge("robot", "person", "is_with")
    assert [m.value("r") for m in e.matcher.matches("alone")] == ["robot"]
    with g.transaction():
        g.delete_edge("robot", "speaking", "is_not")
        g.insert_or_assign_edge("robot", "speaking", "is")
    assert {m.value("s") for m in e.matcher.matches("quiet")} == {"answer"}


def test_guard_on_node_attribute(ontology):
    grammar = loads_grammar("""
agent: t
rules:
  - name: barthel
    match:
      nodes: {t: test, p: test_part}
      edges: ["t -is_in-> p"]
      where: "$t.protocol == 'barthel' and len($t.protocol) > 3"
""")
    g = scene(ontology)
    e = Engine(g, [grammar])
    assert len(e.matcher.matches("barthel")) == 1
    g.update_node("test", protocol="mmse")
    assert e.matcher.matches("barthel") == []


def test_rejected_edit_fails_the_firing_and_changes_nothing(ontology):
    grammar = loads_grammar("""
agent: t
rules:
  - name: talk_twice
    match: {nodes: {r: robot, s: status}}
    before: ["r -is_not-> s"]
    after: ["r -is_not-> s", "r -is-> s"]
""", source="bad_rules.yaml")
    g = scene(ontology)
    before = g.to_snapshot()
    e = Engine(g, [grammar])
    with pytest.raises(FiringError) as err:
        e.fire(e.next_activation())
    assert err.value.rule == "talk_twice" and err.value.code == "exclusive-group"
    assert "bad_rules.yaml:7" in str(err.value)  # the element that broke it
    assert g.to_snapshot() == before


def test_preemption_when_the_sentence_changes_mid_action(ontology):
    grammar = loads_grammar(
        (DESIGN / "speech.yaml").read_text().replace(
            '    after:  ["robot -finish-> speaking"]',
            '    after:  ["robot -finish-> speaking"]\n    on_cancel: ["robot -is_not-> speaking"]', 1))
    g = scene(ontology)
    e = Engine(g, [grammar])
    preempted = []
    e.on_preempt(preempted.append)
    f = e.fire(e.next_activation())
    g.update_edge("test", "part", "is_in", text="Can you bathe alone?")
    assert preempted == [f] and f.preempted
    f.cancel()
    assert g.get_edge("robot", "speaking", "is_not") and f.status is Status.CANCELLED
    (again,) = e.run()
    assert again.action_args == {"text": "Can you bathe alone?"}


def test_action_result_is_bound_into_after_and_failure_applies_on_fail(ontology):
    grammar = loads_grammar("""
agent: t
rules:
  - name: measure
    match: {nodes: {r: robot, p: person}}
    before: ["r -is_with-> p"]
    action: distance(to=$p) -> $d
    after: ["r -is_with-> p", "p {distance: $d}"]
    on_fail: ["r -lost-> p"]
""")
    g = scene(ontology)
    e = Engine(g, [grammar])
    (f,) = e.run(handler=lambda firing: 1.25)
    assert f.action_args == {"to": "person"}
    assert g.get_node("person").attrs["distance"] == 1.25
    g.delete_edge("robot", "person", "is_with")
    g.insert_or_assign_edge("robot", "person", "is_with")

    def broken(firing):
        raise RuntimeError("sensor unplugged")
    (f,) = e.run(handler=broken)
    assert f.status is Status.FAILED and isinstance(f.error, RuntimeError)
    assert g.get_edge("robot", "person", "lost") and not g.get_edge("robot", "person", "is_with")


def test_firings_are_reported_to_listeners(ontology):
    g = scene(ontology)
    e = Engine(g, [SPEECH])
    seen = []
    e.on_firing(lambda f, phase: seen.append((f.rule.name, phase)))
    e.run()
    assert seen == [("start_speaking", "start"), ("start_speaking", "done")]
