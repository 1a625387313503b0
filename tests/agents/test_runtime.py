"""The runtime: during before the action, after when it ends, failures isolated, pre-emption."""

from __future__ import annotations

from clarc.agents.runtime import After, Agent, InThread, Runtime, Waiting
from clarc.agents.scheduler import Scheduler
from clarc.clock import RealClock, VirtualClock
from clarc.dsr import loads_snapshot
from clarc.grammar.loader import loads_grammar

GRAMMAR = loads_grammar("""
agent: speech
rules:
  - name: start_speaking
    match:
      nodes: {robot: robot, speaking: status, test: test, part: test_part}
      edges: ["test -is_in-> part {text: $text}"]
      where: "$text != ''"
    before: ["robot -is_not-> speaking"]
    during: ["robot -is-> speaking"]
    action: say(text=$text)
    after:  ["robot -finish-> speaking"]
    on_cancel: ["robot -is_not-> speaking"]
    on_fail: ["robot -finish-> speaking", "part {failed: $text}"]
""")

SCENE = """dsr: 1
nodes: {robot: {type: robot}, speaking: {type: status}, test: {type: test}, part: {type: test_part}}
edges: ["robot -is_not-> speaking", "test -is_in-> part {text: 'Hello'}"]
"""


def setup(handler, ontology, clock=None):
    sched = Scheduler(clock or VirtualClock())
    g = loads_snapshot(SCENE, ontology=ontology)
    g.clock = sched.clock.now
    rt = Runtime(g, sched)
    seen = []
    g.subscribe(lambda cs: seen.append((sched.now(), cs.agent,
                                        sorted(e.label for e in g.get_edges(src="robot")))))
    rt.add(Agent("speech", GRAMMAR, {"say": handler}))
    return rt, g, seen


def test_during_is_published_before_the_action_and_after_when_it_ends(ontology):
    calls = []

    def say(ctx, text):
        calls.append((ctx.now(), text, ctx.graph.get_edge("robot", "speaking", "is") is not None))
        return After(seconds=2.5)

    rt, g, seen = setup(say, ontology)
    rt.run()
    assert calls == [(0.0, "Hello", True)]  # the action saw its during-state
    assert seen == [(0.0, "speech", ["is"]), (2.5, "speech", ["finish"])]
    assert [r["phase"] for r in rt.firings()] == ["start", "done"]
    assert rt.firings("done")[0]["action"] == {"name": "say", "args": {"text": "Hello"}}


def test_a_failing_handler_fails_its_firing_only(ontology):
    def say(ctx, text):
        raise RuntimeError("speaker unplugged")

    rt, g, _ = setup(say, ontology)
    rt.run()
    assert g.get_edge("robot", "speaking", "finish") and g.get_node("part").attrs["failed"] == "Hello"
    (failed,) = rt.firings("failed")
    assert "speaker unplugged" in failed["error"] and failed["line"] == 4


def test_preemption_cancels_and_restarts(ontology):
    cancelled = []

    def say(ctx, text):
        return After(seconds=3.0, cancel=lambda: cancelled.append(text))

    rt, g, _ = setup(say, ontology)
    rt.scheduler.at(1.0, lambda: g.update_edge("test", "part", "is_in", text="Goodbye"))
    rt.run()
    assert cancelled == ["Hello"]
    phases = [(r["phase"], r["bindings"]["text"]) for r in rt.firings()]
    assert phases == [("start", "Hello"), ("cancelled", "Hello"), ("start", "Goodbye"),
                      ("done", "Goodbye")]
    assert rt.scheduler.now() == 4.0  # the new sentence took its full 3 s from t=1


def test_waiting_actions_end_when_told(ontology):
    held = []

    def say(ctx, text):
        held.append(ctx)
        return Waiting()

    rt, g, _ = setup(say, ontology)
    rt.run()
    assert g.get_edge("robot", "speaking", "is")
    held[0].complete()
    rt.run()
    assert g.get_edge("robot", "speaking", "finish")


def test_blocking_work_runs_off_the_loop_in_real_time(ontology):
    import threading
    threads = []

    def say(ctx, text):
        return InThread(fn=lambda: threads.append(threading.current_thread().name) or 0.01)

    rt, g, _ = setup(say, ontology, clock=RealClock())
    rt.run()
    assert threads and threads[0] != threading.current_thread().name
    assert g.get_edge("robot", "speaking", "finish")


def test_virtual_time_is_deterministic(ontology):
    def run_once():
        rt, g, seen = setup(lambda ctx, text: After(seconds=1.25), ontology)
        rt.scheduler.at(0.5, lambda: g.update_edge("test", "part", "is_in", text="Again"))
        rt.run()
        return seen, [r["phase"] for r in rt.firings()]
    assert run_once() == run_once()


def test_a_missing_handler_is_a_failure_not_a_crash(ontology):
    rt, g, _ = setup(None, ontology)
    rt.runners["speech"].agent.handlers.clear()
    rt.run()
    assert "no handler" in rt.firings("failed")[0]["error"]
