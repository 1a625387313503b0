"""CogniDrive, Recorder, HMC and Panel with their simulated devices, in virtual time; the
simulated patient's devices."""

from __future__ import annotations

import math
import re
import threading
from pathlib import Path

import cv2
import numpy as np
import pytest

from clarc.agents.robot import GRAMMARS, build_robot
from clarc.agents.runtime import Runtime
from clarc.agents.scheduler import Scheduler
from clarc.agents.screens import make_panel
from clarc.clock import VirtualClock
from clarc.dsr import load_snapshot
from clarc.grammar.loader import load_grammar
from hal.base import HALError

SNAPS = Path(__file__).resolve().parents[2] / "grammars" / "tests" / "snapshots"


def robot_with(ontology, snapshot, devices_fn, tmp_path, **opts):
    clock = VirtualClock()
    g = load_snapshot(SNAPS / snapshot, ontology=ontology)
    g.clock = clock.now
    devices = devices_fn(clock)
    rt = build_robot(g, devices, Scheduler(clock), out=tmp_path, **opts)
    return rt, g, devices, clock


def test_cognidrive_drives_to_the_place_and_keeps_the_robot_pose(ontology, tmp_path):
    from hal.drive import SimBase
    rt, g, devices, clock = robot_with(ontology, "go_to_room.yaml",
                                       lambda c: {"base": SimBase(clock=c, max_speed=0.5)}, tmp_path)
    rt.run(until=60.0)
    assert g.get_edge("robot", "room1", "arrived") and not g.get_edge("robot", "room1", "go_to")
    assert g.get_edge("robot", "moving", "is_not")
    # The robot's RT in the world is where the base stopped: the place's pose.
    assert np.allclose(g.transform_point("world", "robot", [0, 0, 0]), [3.0, 1.0, 0.0], atol=1e-6)
    done = [r for r in rt.firings("done") if r["rule"] == "drive"]
    assert done and done[0]["time"] > math.hypot(3.0, 1.0) / 0.5  # it took the drive's time


def test_recorder_films_while_the_test_runs(ontology, tmp_path):
    from hal.camera import SyntheticCamera
    from hal.recorder import VideoRecorder
    rt, g, devices, clock = robot_with(
        ontology, "item.yaml",
        lambda c: {"camera": SyntheticCamera(clock=c, face="drawn"), "recorder": VideoRecorder(clock=c)},
        tmp_path, video_fps=4.0)
    rt.run(until=5.0)
    assert g.get_edge("robot", "recording", "is")
    g.update_node("test", state="finished")
    rt.run(until=6.0)
    assert g.get_edge("robot", "recording", "finish")
    video = tmp_path / "session.avi"
    cap = cv2.VideoCapture(str(video))
    frames = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    cap.release()
    assert 15 <= frames <= 30  # about 5 s at 4 frames per second


def test_hmc_turns_body_phases_into_the_posture(ontology, tmp_path):
    from hal.body import SimBodyTracker
    body_holder = {}

    def devices(c):
        body_holder["b"] = SimBodyTracker(clock=c)
        return {"body": body_holder["b"]}
    rt, g, devices_, clock = robot_with(ontology, "item.yaml", devices, tmp_path)
    body_holder["b"].play([("sitting", 1.0), ("standing_up", 1.5), ("walking_away", 3.0),
                           ("turning", 1.0), ("walking_back", 3.0), ("sitting_down", 1.5)])
    rt.run(until=2.0)
    assert g.get_node("person").attrs["posture"] == "standing_up"
    rt.run(until=20.0)
    assert g.get_node("person").attrs["posture"] == "sitting_down"
    assert body_holder["b"].elapsed_test_time() == pytest.approx(10.0)


def test_a_panel_press_at_3_s_reaches_the_agents_at_3_s_with_no_polling(ontology, tmp_path):
    from hal.touch import SimPanel
    clock = VirtualClock()
    sched = Scheduler(clock)
    g = load_snapshot(SNAPS / "item.yaml", ontology=ontology)
    g.clock = clock.now
    panel = SimPanel(clock=sched, latency=0.0)  # as a session does: the scheduler is its clock
    rt = Runtime(g, sched)
    rt.attach_device("panel", panel)
    agent = make_panel(load_grammar(GRAMMARS / "panel.yaml"), panel)
    heard = []
    agent.on_event = lambda runner, event: heard.append((event.name, event.time, sched.now()))
    rt.add(agent)
    sched.at(3.0, lambda: panel.press(2))
    rt.run(until=10.0)
    assert [h for h in heard if h[0] != "shown"] == [("touched", 3.0, 3.0)]


def test_the_simulated_patient_needs_a_scripted_recogniser(ontology):
    pytest.importorskip("pocketsphinx")
    from hal.capabilities import MissingCapability
    from hal.profile import open_devices, parse_profile

    from clarc.session.patient import SimulatedPatient
    from clarc.session.scenario import default_scenario
    try:
        devices = open_devices(parse_profile("roles:\n  asr: pocketsphinx\n"), VirtualClock())
    except HALError as e:
        pytest.skip(f"pocketsphinx cannot run here: {e}")
    g = load_snapshot(SNAPS / "item.yaml", ontology=ontology)
    with devices, pytest.raises(MissingCapability, match=re.escape(
            "asr backend 'pocketsphinx' cannot be scripted (ScriptableRecognizer): the simulated "
            "patient needs a scripted recogniser; use backend 'scripted'")):
        SimulatedPatient(default_scenario(), g, Scheduler(VirtualClock()), devices,
                         scores=lambda item: [0, 5, 10])


def test_the_scheduler_is_the_devices_clock():
    from hal.clock import Clock, WallClock

    sched = Scheduler(VirtualClock())
    assert isinstance(sched, Clock) and sched.virtual
    ran = []
    sched.call_at(2.0, lambda: ran.append(("second", sched.now())))
    cancel = sched.call_at(1.0, lambda: ran.append(("cancelled", sched.now())))
    sched.call_at(1.0, lambda: ran.append(("first", sched.now())))
    cancel()
    sched.run()
    assert ran == [("first", 1.0), ("second", 2.0)]

    class Pretend:  # virtual, but not a clock the scheduler can move
        virtual = True

        def now(self):
            return 0.0

    with pytest.raises(TypeError, match="VirtualClock"):
        Scheduler(Pretend())

    real = Scheduler(WallClock())
    assert not real.virtual
    me, where = threading.current_thread(), []
    device = threading.Thread(target=lambda: real.call_at(
        real.now() + 0.05, lambda: where.append(threading.current_thread())))
    device.start()
    device.join()
    real.run(until=real.now() + 0.5)
    assert where == [me]  # asked from a device's thread, run on the scheduler's


def test_a_session_whose_patient_cannot_act_on_a_device_does_not_start(tmp_path):
    from hal.capabilities import MissingCapability

    from clarc.session.engine import SessionConfig, SessionEngine
    from clarc.session.scenario import loads_scenario
    profile = tmp_path / "no_tablet.yaml"
    profile.write_text("profile: no-tablet\nroles:\n  tts: silent\n  asr: scripted\n  panel: sim\n")
    scenario = loads_scenario("scenario: by-tablet\ndefault: {answer: 2, by: tablet}\n")
    engine = SessionEngine(SessionConfig(scenario=scenario, out=tmp_path / "out",
                                         db=tmp_path / "cga.db", hal=str(profile)))
    with pytest.raises(MissingCapability, match=re.escape(
            "profile 'no-tablet' has no tablet device, so nothing can be pressed (Pressable): "
            "the scenario's patient answers by tablet on it; add a tablet role with backend 'sim'")):
        engine.run()
    assert not (tmp_path / "out" / "journal.jsonl").exists()  # refused before it began
