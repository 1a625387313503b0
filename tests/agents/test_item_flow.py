"""One Barthel item, driven purely by DSR edits and HAL events (no planner yet).

The Speech, Panel, Tablet and Person agents run over one DSR in virtual time
with real backends where this machine has them (espeak-ng for the TTS when
installed, OpenCV's Haar cascades on synthetic camera frames) and simulated
ones where it has no hardware (the touch panel, the tablet, a scripted
recogniser standing in for the patient's voice).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from clarc.agents.robot import build_robot
from clarc.agents.scheduler import Scheduler
from clarc.clock import VirtualClock
from clarc.dsr import load_snapshot

ROOT = Path(__file__).resolve().parents[2]
ITEM = ROOT / "grammars" / "tests" / "snapshots" / "item.yaml"


def make_tts(clock):
    if shutil.which("espeak-ng"):
        from hal.tts.espeak import EspeakTTS
        return EspeakTTS(clock=clock)
    from hal.tts.silent import SilentTTS
    return SilentTTS(clock=clock)


@pytest.fixture
def robot(ontology, tmp_path):
    from hal.asr.scripted import ScriptedASR
    from hal.camera import SyntheticCamera
    from hal.touch import SimPanel, SimTablet
    from hal.vision import HaarDetector

    clock = VirtualClock()
    sched = Scheduler(clock)
    g = load_snapshot(ITEM, ontology=ontology)
    g.clock = clock.now
    devices = {"tts": make_tts(clock), "asr": ScriptedASR(clock=clock),
               "panel": SimPanel(clock=clock), "tablet": SimTablet(clock=clock),
               "camera": SyntheticCamera(clock=clock, scene={"person_visible": True, "distance": 1.2}),
               "vision": HaarDetector(clock=clock, debounce=1)}
    rt = build_robot(g, devices, sched, out=tmp_path, perception_period=0.5)

    class Robot:
        pass
    r = Robot()
    r.rt, r.g, r.sched, r.devices, r.clock = rt, g, sched, devices, clock
    yield r
    rt.close()


def said(rt):
    return [r["action"]["args"]["text"] for r in rt.firings("start") if r["rule"] == "start_speaking"]


def test_sentence_speaking_finish_waiting_then_a_voice_answer(robot):
    robot.devices["asr"].script([{"answer": 3, "after": 2.0}])
    robot.rt.run(until=30.0)
    g = robot.g
    assert said(robot.rt) == ["Do you need help to eat?"]
    assert g.get_edge("robot", "speaking", "finish")
    got = g.get_edge("person", "answer", "got")
    assert got is not None and got.attrs["value"] == 3 and got.attrs["by"] == "voice"
    assert g.get_edge("panel", "part", "shows").attrs["text"] == "Do you need help to eat?"
    phases = [(r["agent"], r["rule"], r["phase"]) for r in robot.rt.firings()]
    assert phases.index(("speech", "start_speaking", "done")) < phases.index(("speech", "await_answer", "start"))
    # The answer arrives as the patient says it: 2 s after the robot began to listen.
    (listen,) = [r for r in robot.rt.firings("start") if r["rule"] == "listen"]
    (answer,) = [r for r in robot.rt.firings("done") if r["rule"] == "got_answer"]
    assert answer["time"] - listen["time"] == pytest.approx(2.0)
    assert [r["rule"] for r in robot.rt.firings("cancelled")] == []


def test_an_answer_by_touch(robot):
    robot.devices["asr"].script([{"silent": True}])
    robot.sched.at(3.0, lambda: robot.devices["panel"].press(2))  # reported 0.05 s later, on its own
    robot.rt.run(until=30.0)
    got = robot.g.get_edge("person", "answer", "got")
    assert got is not None and got.attrs == {"value": 2, "by": "touch"}


def test_silence_is_no_answer(robot):
    robot.devices["asr"].script([{"silent": True}])
    robot.rt.run(until=40.0)
    assert robot.g.get_edge("person", "answer", "none")
    waited = [r for r in robot.rt.firings("done") if r["rule"] == "no_answer"]
    awaited = [r for r in robot.rt.firings("done") if r["rule"] == "await_answer"]
    assert waited and waited[0]["time"] - awaited[0]["time"] == pytest.approx(8.0)


def test_a_sentence_changed_mid_way_is_cancelled_and_said_anew(robot):
    robot.devices["asr"].script([{"answer": 1, "after": 1.0}])
    robot.sched.at(0.3, lambda: robot.g.update_edge("test", "part", "is_in", text="Can you bathe alone?",
                                                    options=["Dependent", "Independent"]))
    robot.rt.run(until=30.0)
    assert said(robot.rt) == ["Do you need help to eat?", "Can you bathe alone?"]
    assert [r["rule"] for r in robot.rt.firings("cancelled")] == ["start_speaking"]
    assert robot.g.get_node("part").attrs["spoken"] == "Can you bathe alone?"
    assert robot.g.get_edge("panel", "part", "shows").attrs["text"] == "Can you bathe alone?"


def test_the_person_leaving_is_in_the_dsr_within_one_perception_cycle(robot):
    robot.devices["asr"].script([{"silent": True}])
    robot.rt.run(until=5.0)
    assert robot.g.get_edge("robot", "person", "is_with")
    robot.devices["camera"].set_scene(person_visible=False)
    left_at = robot.clock.now()
    robot.rt.run(until=left_at + 0.5)  # one perception cycle
    assert robot.g.get_edge("robot", "person", "lost")
    assert robot.g.get_node("person").attrs["visible"] is False
    robot.devices["camera"].set_scene(person_visible=True, distance=1.5)
    robot.rt.run(until=left_at + 1.0)
    assert robot.g.get_edge("robot", "person", "is_with")
    assert robot.g.get_node("person").attrs["distance"] == pytest.approx(1.5, rel=0.15)
