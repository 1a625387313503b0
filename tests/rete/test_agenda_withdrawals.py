"""The agenda after withdrawals: what is left to fire, and when to wake up.

The agent runtime sleeps until ``next_due()`` and asks ``len()`` /
``ready()`` to know whether anything is left to do; an activation whose
match disappeared must vanish from all three at once, or a robot wakes for a
timer that no longer exists, or believes it still has work to do.
"""

from __future__ import annotations

import pytest

from clarc.clock import VirtualClock
from clarc.dsr import DSRGraph, Ontology, loads_snapshot
from clarc.grammar.loader import loads_grammar
from clarc.rete.engine import Engine

SCENE = """\
dsr: 1
nodes:
  robot:    {type: robot}
  person:   {type: person}
  visitor:  {type: person}
  speaking: {type: status}
  answer:   {type: status}
  help:     {type: status}
edges:
  - robot -is_with-> person
  - robot -is_with-> visitor
"""

# Two timers of different lengths, one plain rule, one event rule.
GRAMMAR = """
agent: t
rules:
  - name: silence
    match: {nodes: {p: person, a: status}}
    before: ["p -waiting-> a"]
    for: 8s
    after: ["p -none-> a"]
  - name: long_silence
    match: {nodes: {p: person, a: status}}
    before: ["p -waiting-> a"]
    for: 20s
    after: ["p -none-> a"]
  - name: greet
    match: {nodes: {r: robot, p: person}}
    before: ["r -is_with-> p"]
    after: ["r -is_with-> p", "p {name: 'greeted'}"]
  - name: answered
    on: answer(value=$v)
    match: {nodes: {p: person, a: status}}
    before: ["p -waiting-> a"]
    after: ["p -got-> a {value: $v}"]
"""


def engine(ontology: Ontology) -> tuple[DSRGraph, Engine, VirtualClock]:
    clock = VirtualClock()
    g = loads_snapshot(SCENE, ontology=ontology)
    return g, Engine(g, [loads_grammar(GRAMMAR)], clock=clock), clock


def ready(e: Engine, now: float | None = None) -> list[tuple[str, str]]:
    """(rule, person) of each ready activation, in firing order."""
    return [(a.rule.name, a.match.value("p")) for a in e.agenda.ready(now)]


def test_withdrawn_ready_activations_leave_len_and_ready(ontology: Ontology) -> None:
    g, e, _ = engine(ontology)
    assert len(e.agenda) == 2 and sorted(ready(e)) == [("greet", "person"), ("greet", "visitor")]
    g.delete_edge("robot", "visitor", "is_with")  # one of the two greetings is gone
    assert len(e.agenda) == 1
    assert ready(e) == [("greet", "person")]
    g.delete_edge("robot", "person", "is_with")
    assert len(e.agenda) == 0 and e.agenda.ready() == [] and e.next_activation() is None


def test_a_withdrawn_timer_is_not_the_next_wake_up(ontology: Ontology) -> None:
    g, e, clock = engine(ontology)
    e.run()  # the greetings
    assert len(e.agenda) == 0 and e.next_due() is None
    g.insert_or_assign_edge("person", "answer", "waiting")
    assert len(e.agenda) == 2 and e.next_due() == pytest.approx(8.0)
    clock.advance(2)
    # The patient answers before either timer: both are withdrawn at once.
    g.delete_edge("person", "answer", "waiting")
    assert e.next_due() is None
    assert len(e.agenda) == 0
    assert e.agenda.ready(now=100.0) == []  # nothing is promoted later either


def test_the_earliest_live_timer_is_reported(ontology: Ontology) -> None:
    g, e, clock = engine(ontology)
    e.run()
    g.insert_or_assign_edge("person", "answer", "waiting")  # due at 8 and 20
    clock.advance(5)
    g.insert_or_assign_edge("visitor", "help", "waiting")  # due at 13 and 25
    assert e.next_due() == pytest.approx(8.0) and len(e.agenda) == 4
    g.delete_edge("person", "answer", "waiting")
    assert e.next_due() == pytest.approx(13.0) and len(e.agenda) == 2
    # Not ready before 13; at 13 exactly the short timer is; at 25 both.
    assert e.agenda.ready(now=12.9) == []
    assert ready(e, now=13.0) == [("silence", "visitor")]
    assert sorted(ready(e, now=25.0)) == [("long_silence", "visitor"), ("silence", "visitor")]
    assert len(e.agenda) == 2  # looking does not take


def test_withdrawn_event_activations_are_not_counted(ontology: Ontology) -> None:
    g, e, _ = engine(ontology)
    e.run()
    g.insert_or_assign_edge("person", "answer", "waiting")
    assert len(e.agenda) == 2  # the two timers
    assert len(e.deliver("answer", {"value": 2})) == 1
    assert len(e.agenda) == 3
    # The wait disappears before the event was handled: its activation goes with it.
    g.delete_edge("person", "answer", "waiting")
    assert len(e.agenda) == 0 and e.agenda.ready(now=100.0) == [] and e.next_activation(100.0) is None


def test_popping_counts_down_to_zero(ontology: Ontology) -> None:
    g, e, _ = engine(ontology)
    assert len(e.agenda) == 2
    first = e.next_activation()
    assert first is not None and len(e.agenda) == 1
    g.delete_edge("robot", "visitor", "is_with")
    g.delete_edge("robot", "person", "is_with")
    # Withdrawing what was already taken, and what is left, never goes below zero.
    assert len(e.agenda) == 0 and e.next_activation() is None
