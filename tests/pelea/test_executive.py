"""PELEA over the real agents: plans, dispatches through its grammar, monitors, replans.

Three items in virtual time, with the Speech, Panel, Tablet and Person
agents (silent TTS, scripted voice, simulated screens, Haar vision on
synthetic frames). PELEA acts only by editing the DSR through
grammars/pelea.yaml; what happens is read back from the DSR and the journal.
"""

from __future__ import annotations

from types import SimpleNamespace as NS

import pytest

from clarc.agents.robot import GRAMMARS, build_robot
from clarc.agents.scheduler import Scheduler
from clarc.clock import VirtualClock
from clarc.grammar.loader import load_grammar
from clarc.pelea.executive import Executive
from clarc.session.world import build_world

ITEMS = [
    NS(id="feeding", order=1, text="Do you need help to eat?", repeat="One: unable. Two: some help. Three: alone.",
       describe="Think of lunch. One: unable. Two: some help. Three: alone.",
       options=[NS(index=1, text="unable", score=0), NS(index=2, text="some help", score=5),
                NS(index=3, text="alone", score=10)]),
    NS(id="bathing", order=2, text="Can you bathe alone?", repeat="One: no. Two: yes.",
       describe="Think of your shower. One: no. Two: yes.",
       options=[NS(index=1, text="no", score=0), NS(index=2, text="yes", score=5)]),
    NS(id="grooming", order=3, text="Can you comb your hair?", repeat="One: no. Two: yes.",
       describe="Think of the morning. One: no. Two: yes.",
       options=[NS(index=1, text="no", score=0), NS(index=2, text="yes", score=5)]),
]
PHRASES = {"greeting": "Hello Carlos.", "intro": "I will ask you three questions.",
           "call_back": "Carlos, please come back.", "goodbye": "Thank you, goodbye.",
           "notify": "Results ready."}


class Session:
    def __init__(self, ontology, tmp_path):
        from hal.asr.scripted import ScriptedASR
        from hal.camera import SyntheticCamera
        from hal.touch import SimPanel, SimTablet
        from hal.tts.silent import SilentTTS
        from hal.vision import HaarDetector

        self.clock = VirtualClock()
        self.sched = Scheduler(self.clock)
        self.g = build_world(ontology, protocol="barthel", lang="en", items=ITEMS, phrases=PHRASES,
                             patient={"id": "P001", "name": "Carlos"}, clock=self.clock.now)
        self.devices = {"tts": SilentTTS(clock=self.clock), "asr": ScriptedASR(clock=self.clock),
                        "panel": SimPanel(clock=self.clock), "tablet": SimTablet(clock=self.clock),
                        "camera": SyntheticCamera(clock=self.clock,
                                                  scene={"person_visible": True, "distance": 1.2}),
                        "vision": HaarDetector(clock=self.clock, debounce=1)}
        self.rt = build_robot(self.g, self.devices, self.sched, out=tmp_path, perception_period=1.0)
        self.ended = []
        self.pelea = Executive(load_grammar(GRAMMARS / "pelea.yaml"),
                               on_end=lambda p: (self.ended.append(p.status), self.sched.stop()))
        self.rt.add(self.pelea.agent())

    def run(self, until=600.0):
        self.rt.run(until=until)
        return self

    def items(self):
        return {i: {k: self.g.get_node(i).attrs.get(k) for k in ("status", "option", "score", "by", "tries")}
                for i in ("feeding", "bathing", "grooming")}

    def pelea_rules(self):
        return [(r["rule"], r["bindings"].get("item")) for r in self.rt.firings("done", agent="pelea")
                if r["rule"] not in ("greeting_said", "introduction_said", "goodbye_said")]

    def plans(self):
        return [r for r in self.rt.records() if r["kind"] == "plan" and r["event"] in ("planned", "replanned")]


@pytest.fixture
def session(ontology, tmp_path):
    s = Session(ontology, tmp_path)
    yield s
    s.rt.close()


def test_a_cooperative_patient_goes_through_the_whole_plan(session):
    session.devices["asr"].script([{"answer": 3, "after": 1.0}, {"answer": 2, "after": 1.0},
                                   {"answer": 1, "after": 1.0}])
    session.run()
    assert session.ended == ["finished"]
    assert session.items() == {
        "feeding": {"status": "answered", "option": 3, "score": 10, "by": "voice", "tries": 1},
        "bathing": {"status": "answered", "option": 2, "score": 5, "by": "voice", "tries": 1},
        "grooming": {"status": "answered", "option": 1, "score": 0, "by": "voice", "tries": 1}}
    test = session.g.get_node("test").attrs
    assert test["total"] == 15 and test["stored"] and test["notified"]
    assert session.g.get_edge("robot", "clinician", "notified").attrs["message"] == "Results ready."
    assert [r for r in session.rt.records() if r["kind"] == "plan" and r["event"] == "replanned"] == []
    assert session.pelea_rules() == [
        ("greet", None), ("introduce", None), ("ask", "feeding"), ("record_answer", "feeding"),
        ("ask", "bathing"), ("record_answer", "bathing"), ("ask", "grooming"),
        ("record_answer", "grooming"), ("goodbye", None), ("store_results", None),
        ("notify_clinician", None)]
    # Everything the robot said came from the DSR through the Speech agent.
    said = [r["action"]["args"]["text"] for r in session.rt.firings("start", agent="speech")
            if r["rule"] == "start_speaking"]
    # Each question is asked with its options read out.
    assert said == ["Hello Carlos.", "I will ask you three questions.",
                    "Do you need help to eat? One: unable. Two: some help. Three: alone.",
                    "Can you bathe alone? One: no. Two: yes.", "Can you comb your hair? One: no. Two: yes.",
                    "Thank you, goodbye."]
    # The plan is in the DSR, finished, every step done.
    plan = session.g.get_node("plan").attrs
    assert plan["status"] == "finished" and plan["steps"] == 11
    states = {e.attrs["state"] for e in session.g.get_edges("plan", label="step")}
    assert states == {"done"}


def test_silence_repeats_the_options_then_skips(session):
    session.devices["asr"].script([{"answer": 3}, {"silent": True}, {"answer": 2, "after": 1.0},
                                   {"silent": True}, {"silent": True}])
    session.run()
    items = session.items()
    assert items["bathing"] == {"status": "answered", "option": 2, "score": 5, "by": "voice", "tries": 2}
    assert items["grooming"] == {"status": "skipped", "option": None, "score": None, "by": None, "tries": 2}
    rules = session.pelea_rules()
    assert ("repeat_options", "bathing") in rules and ("skip_item", "grooming") in rules
    reasons = [p["reason"] for p in session.plans() if p["event"] == "replanned"]
    assert reasons == ['observed silenced("bathing")', 'observed silenced("grooming")',
                       'observed silenced("grooming")']
    assert session.ended == ["finished"]


def test_help_describes_the_options_without_losing_a_try(session):
    session.devices["asr"].script([{"says": "help", "after": 1.0}, {"answer": 2, "after": 1.0},
                                   {"answer": 2}, {"answer": 2}])
    session.run()
    assert session.pelea_rules()[2:5] == [("ask", "feeding"), ("describe_options", "feeding"),
                                          ("record_answer", "feeding")]
    assert session.items()["feeding"] == {"status": "answered", "option": 2, "score": 5, "by": "voice",
                                          "tries": 1}


def test_the_patient_leaving_is_called_back_and_the_question_asked_again(session):
    session.devices["asr"].script([{"answer": 3, "after": 1.0}, {"answer": 2, "after": 1.0},
                                   {"answer": 1, "after": 1.0}])
    session.rt.run(until=1.0)

    def leave():
        session.devices["camera"].set_scene(person_visible=False)
        session.sched.after(12.0, lambda: session.devices["camera"].set_scene(person_visible=True,
                                                                             distance=1.3))
    # Leaves as the second question is being asked.
    session.sched.at(_time_of(session, "ask", "bathing") + 0.5, leave)
    session.run()
    rules = session.pelea_rules()
    i = rules.index(("ask", "bathing"))
    assert rules[i:i + 3] == [("ask", "bathing"), ("call_back", None), ("repeat_question", "bathing")]
    assert session.items()["bathing"]["tries"] == 1  # the question the patient missed is not a try
    assert session.ended == ["finished"]


def _time_of(session, rule, item):
    # Run until PELEA asks the item, then report when.
    for _ in range(200):
        for r in session.rt.firings("done", agent="pelea"):
            if r["rule"] == rule and r["bindings"].get("item") == item:
                return r["time"]
        session.rt.run(until=session.clock.now() + 1.0)
    raise AssertionError(f"{rule}({item}) never happened")


def test_a_speech_failure_is_retried_then_given_up(session):
    calls = []

    def broken(text, lang=None, path=None):
        calls.append(text)
        raise RuntimeError("audio device gone")
    session.devices["tts"].synthesize = broken
    session.run()
    assert calls == ["Hello Carlos."] * 3
    assert session.ended == ["failed"]
    assert "could not say 'Hello Carlos.'" in session.pelea.progress.reason
    assert session.g.get_node("plan").attrs["status"] == "failed"


def test_an_answer_that_is_no_option_is_asked_again_not_recorded(session):
    # A recogniser (or a relative) gives a number the item does not have.
    session.devices["asr"].script([{"silent": True}, {"answer": 2, "after": 1.0},
                                   {"answer": 2}, {"answer": 2}])

    def bogus():
        if session.g.get_edge("person", "answer", "waiting") is not None:
            with session.g.transaction(agent="speech"):
                session.g.delete_edge("person", "answer", "waiting")
                session.g.insert_or_assign_edge("person", "answer", "got", value=9, by="voice")
    session.sched.at(_time_of(session, "ask", "feeding") + 8.5, bogus)
    session.run()
    rules = session.pelea_rules()
    assert ("answer_not_an_option", "feeding") in rules
    assert session.items()["feeding"] == {"status": "answered", "option": 2, "score": 5, "by": "voice",
                                          "tries": 2}
    assert session.ended == ["finished"]
