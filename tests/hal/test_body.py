"""The simulated body tracker: a Get Up & Go test played from a script, reported on its own."""

from __future__ import annotations

import pytest

from hal.base import Event
from hal.body import JOINTS, BodyTracker, SimBodyTracker
from hal.clock import VirtualClock

SCRIPT = [("sitting", 2.0), ("standing_up", 1.5), ("walking_away", 4.0), ("turning", 1.5),
          ("walking_back", 4.0), ("sitting_down", 2.0)]


def make(**options: object) -> tuple[VirtualClock, SimBodyTracker, list[Event]]:
    clock, events = VirtualClock(), []
    return clock, SimBodyTracker(clock=clock, emit=events.append, **options), events


def run(clock: VirtualClock, events: list[Event]) -> list[Event]:
    """Let time pass from one wake-up of the tracker to the next; what it reported meanwhile."""
    seen = len(events)
    while (t := clock.next_due()) is not None:
        clock.set(max(clock.now(), t))
    return events[seen:]


def hip_height(joints: dict) -> float:
    return (joints["left_hip"][1] + joints["right_hip"][1]) / 2


def test_phases_come_at_the_scripts_times() -> None:
    clock, body, events = make()
    assert isinstance(body, BodyTracker) and body.role == "body"
    clock.set(10.0)
    phases = body.play(SCRIPT)
    assert [(p.name, p.start, p.end) for p in phases][:2] == [("sitting", 10.0, 12.0),
                                                              ("standing_up", 12.0, 13.5)]
    got = run(clock, events)
    assert [(e.name, e.args.get("name"), e.time) for e in got] == [
        ("phase", "sitting", 10.0), ("tracked", None, 10.0),
        ("phase", "standing_up", 12.0), ("phase", "walking_away", 13.5),
        ("phase", "turning", 17.5), ("phase", "walking_back", 19.0),
        ("phase", "sitting_down", 23.0), ("finished", None, 25.0)]
    assert events == got and all(e.source == "body" for e in got)


def test_nothing_is_reported_before_its_time() -> None:
    clock, body, events = make()
    body.play(SCRIPT)
    clock.advance(0.0)
    assert [e.name for e in events] == ["phase", "tracked"]
    assert clock.next_due() == 2.0
    clock.set(1.999)
    assert len(events) == 2
    assert body.phase_at() == "sitting"


@pytest.mark.parametrize("slowdown", [1.0, 2.5])
def test_elapsed_test_time_is_from_rising_to_sitting_back(slowdown: float) -> None:
    clock, body, events = make()
    script = [(name, seconds * slowdown) for name, seconds in SCRIPT]
    assert body.elapsed_test_time() is None
    body.play(script)
    assert body.elapsed_test_time() == pytest.approx(13.0 * slowdown)


def test_no_test_time_without_rising_and_sitting_back() -> None:
    clock, body, events = make()
    body.play([("sitting", 3.0), ("standing_up", 1.0), ("standing", 2.0)])
    assert body.elapsed_test_time() is None


def test_joints_follow_the_test() -> None:
    clock, body, events = make(chair_distance=4.5, walk_distance=3.0, camera_height=1.0)
    assert body.joints() is None  # nobody in view yet
    body.play(SCRIPT)
    seated = body.joints(1.0)
    assert set(seated) == set(JOINTS)
    standing = body.joints(3.5)  # at the end of standing_up
    far = body.joints(7.5)  # at the end of walking_away
    back = body.joints(15.0)
    # Hips rise when standing up, by the seat's height relative to the hips' standing height.
    assert hip_height(standing) - hip_height(seated) > 0.3
    assert hip_height(seated) == pytest.approx(0.46 - 1.0, abs=0.01)
    # Walking moves the torso along z, 3 m toward the camera and back.
    assert seated["torso"][2] == pytest.approx(4.5, abs=0.05)
    assert standing["torso"][2] - far["torso"][2] == pytest.approx(3.0, abs=0.05)
    assert back["torso"][2] == pytest.approx(seated["torso"][2], abs=0.05)
    assert hip_height(back) == pytest.approx(hip_height(seated), abs=0.01)
    # The head is above the feet, standing at about the person's height.
    assert far["head"][1] - far["left_foot"][1] == pytest.approx(1.65 * 0.93 - 0.05, abs=0.05)
    # Walking back, the person faces the chair: their left is the camera's other side.
    walking_back = body.joints(11.0)
    assert (walking_back["left_hip"][0] - walking_back["right_hip"][0]) * (
        far["left_hip"][0] - far["right_hip"][0]) < 0


def test_joints_move_continuously() -> None:
    clock, body, events = make()
    body.play(SCRIPT)
    previous = body.joints(0.0)
    t = 0.0
    while t < 26.0:
        t += 0.05
        now = body.joints(t)
        jump = max(abs(a - b) for j in JOINTS for a, b in zip(now[j], previous[j]))
        assert jump < 0.15, f"joints jump by {jump:.2f} m at t={t:.2f}"
        previous = now


def test_feet_alternate_when_walking() -> None:
    clock, body, events = make()
    body.play(SCRIPT)
    zs = [body.joints(t)["left_foot"][2] - body.joints(t)["right_foot"][2]
          for t in (4.5, 4.6, 4.7, 4.8, 4.9, 5.0, 5.1, 5.2, 5.3, 5.4, 5.5)]
    assert max(zs) > 0.1 and min(zs) < -0.1


def test_absent_means_lost_then_tracked_again() -> None:
    clock, body, events = make()
    body.play([("sitting", 1.0), ("absent", 5.0), ("sitting", 1.0)])
    got = run(clock, events)
    assert [(e.name, e.time) for e in got if e.name in ("tracked", "lost")] == [
        ("tracked", 0.0), ("lost", 1.0), ("tracked", 6.0)]
    assert body.joints(3.0) is None and body.joints(6.5) is not None


def test_stop_loses_the_person() -> None:
    clock, body, events = make()
    body.play(SCRIPT)
    clock.set(5.0)
    body.stop()
    assert [e.name for e in events][-1] == "lost" and events[-1].time == 5.0
    assert body.joints() is None and clock.next_due() is None


def test_noise_is_deterministic() -> None:
    a = make(noise=0.01, seed=3)[1]
    b = make(noise=0.01, seed=3)[1]
    a.play(SCRIPT)
    b.play(SCRIPT)
    assert a.joints(4.2) == b.joints(4.2)
    exact = make()[1]
    exact.play(SCRIPT)
    assert a.joints(4.2) != exact.joints(4.2)
    assert a.joints(4.2)["head"] == pytest.approx(exact.joints(4.2)["head"], abs=0.06)


def test_bad_scripts_are_refused() -> None:
    clock, body, events = make()
    with pytest.raises(ValueError, match="unknown phase 'dancing'"):
        body.play([("dancing", 2.0)])
    with pytest.raises(ValueError):
        body.play([("sitting", 0.0)])
    with pytest.raises(ValueError):
        body.play([])
