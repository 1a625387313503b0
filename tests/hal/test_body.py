"""The simulated body tracker: a Get Up & Go test played from a script, reported on its own."""

from __future__ import annotations

import math

import pytest

from hal.base import Event
from hal.body import JOINTS, BodyTracker, Point, SimBodyTracker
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


# The arms, the three-stage command, stops and sway.

COMMAND = [("sitting", 1.0), ("taking_right", 2.5), ("folding", 2.5), ("placing", 3.0),
           ("sitting", 2.0)]


def at(body: SimBodyTracker, t: float) -> dict[str, Point]:
    """The joints at ``t``, someone being tracked."""
    joints = body.joints(t)
    assert joints is not None, f"nobody tracked at t={t}"
    return joints


def same(a: dict, b: dict, tol: float = 1e-9) -> bool:
    """Two skeletons with the same joints, each within ``tol`` [m]."""
    return a.keys() == b.keys() and all(math.dist(a[j], b[j]) <= tol for j in a)


def ahead(joints: dict, name: str) -> float:
    """How far ``name`` is in front of the hips [m], for a person facing the camera (-z)."""
    return (joints["left_hip"][2] + joints["right_hip"][2]) / 2 - joints[name][2]


def test_the_arms_are_reported_in_every_phase() -> None:
    assert JOINTS[:9] == ("head", "neck", "torso", "left_hip", "right_hip", "left_knee",
                          "right_knee", "left_foot", "right_foot")
    assert set(JOINTS[9:]) == {f"{side}_{part}" for side in ("left", "right")
                               for part in ("shoulder", "elbow", "hand")}
    clock, body, events = make(camera_height=1.0)
    body.play(SCRIPT + [("fallen", 2.0)])
    for t in (1.0, 3.0, 6.0, 8.0, 10.0, 12.0, 14.0):
        joints = at(body, t)
        assert list(joints) == list(JOINTS)
        for side in ("left", "right"):
            shoulder, elbow, hand = (joints[f"{side}_{p}"] for p in ("shoulder", "elbow", "hand"))
            # Upper arm and forearm about 0.3 m each, the shoulders near the neck.
            assert 0.25 < math.dist(shoulder, elbow) < 0.35 and 0.25 < math.dist(elbow, hand) < 0.35
            assert math.dist(shoulder, joints["neck"]) < 0.25
    fallen = at(body, 16.0)
    assert all(-1.0 < y < -0.8 for _, y, _ in fallen.values())  # the arms on the floor too


def test_hands_rest_on_the_thighs_seated_and_hang_at_the_sides_standing() -> None:
    clock, body, events = make(chair_x=0.5)
    body.play(SCRIPT)
    seated, standing = at(body, 1.0), at(body, 3.5)
    for side in ("left", "right"):
        hand, hip, knee = (seated[f"{side}_{p}"] for p in ("hand", "hip", "knee"))
        assert 0.1 < ahead(seated, f"{side}_hand") < 0.35  # on the thigh, hip to knee
        assert 0.0 < hand[1] - hip[1] < 0.2 and hand[1] > knee[1]
        assert abs(hand[0] - hip[0]) < 0.1
        hand, hip = standing[f"{side}_hand"], standing[f"{side}_hip"]
        assert -0.2 < hand[1] - hip[1] < 0.0 and abs(ahead(standing, f"{side}_hand")) < 0.05
    # At the sides: outside the hips.
    assert standing["left_hand"][0] < standing["left_hip"][0] < 0.5
    assert standing["right_hand"][0] > standing["right_hip"][0] > 0.5


def test_the_arms_swing_opposite_to_the_feet_when_walking() -> None:
    clock, body, events = make()
    body.play(SCRIPT)
    leads = []
    for k in range(30):
        j = at(body, 4.0 + 0.1 * k)
        leads.append((ahead(j, "left_foot") - ahead(j, "right_foot"),
                      ahead(j, "left_hand") - ahead(j, "right_hand")))
    assert max(hand for _, hand in leads) > 0.15 and min(hand for _, hand in leads) < -0.15
    assert all(foot * hand <= 0 for foot, hand in leads)
    assert sum(foot * hand < -0.01 for foot, hand in leads) > 20


def test_the_command_takes_folds_and_puts_the_paper_on_the_floor() -> None:
    clock, body, events = make(camera_height=1.0)
    body.play(COMMAND)
    seated = at(body, 0.5)
    reaching, holding = at(body, 1.0 + 0.5 * 2.5), at(body, 3.4)
    # The right hand reaches about 0.4 m ahead of the chest at chest height, then holds at the chest.
    assert ahead(reaching, "right_hand") - ahead(reaching, "torso") == pytest.approx(0.4, abs=0.05)
    assert reaching["right_hand"][1] > seated["torso"][1]
    assert holding["right_hand"][1] > seated["torso"][1] and 0.1 < ahead(holding, "right_hand") < 0.35
    assert holding["left_hand"] == pytest.approx(seated["left_hand"])
    folded = at(body, 5.9)
    assert math.dist(folded["left_hand"], folded["right_hand"]) < 0.06
    assert folded["left_hand"][1] > seated["torso"][1] - 0.05
    # Placing: leaning forward, the hand that held the paper goes down to the floor in front.
    down = at(body, 6.0 + 0.5 * 3.0)
    assert down["right_hand"][1] < -1.0 + 0.2 and ahead(down, "right_hand") > 0.4
    assert ahead(down, "neck") > ahead(seated, "neck") + 0.3
    # Back to the seated pose; the legs never moved.
    after = at(body, 10.5)
    assert same(after, seated)
    for t in (2.0, 4.0, 6.5, 7.5, 8.5):
        moving = at(body, t)
        assert all(moving[j] == pytest.approx(seated[j]) for j in JOINTS[3:9])


def test_the_left_hand_takes_and_places_when_it_holds_the_paper() -> None:
    clock, body, events = make()
    body.play([("sitting", 1.0), ("taking_left", 2.0), ("placing", 3.0)])
    seated, held, down = at(body, 0.5), at(body, 3.0), at(body, 4.5)
    assert held["left_hand"][1] > seated["torso"][1] and held["right_hand"] == pytest.approx(
        seated["right_hand"])
    assert down["left_hand"][1] < -0.8 and down["right_hand"][1] > -0.6


def test_the_command_can_be_done_standing() -> None:
    clock, body, events = make()
    body.play([("sitting", 0.5), ("standing_up", 1.5), ("standing", 1.0), ("taking_right", 2.0),
               ("folding", 2.0), ("placing", 3.0)])
    standing, folded, down = at(body, 2.5), at(body, 6.9), at(body, 8.5)
    assert hip_height(folded) == pytest.approx(hip_height(standing))
    assert math.dist(folded["left_hand"], folded["right_hand"]) < 0.06
    assert down["right_hand"][1] < down["right_knee"][1] - 0.1


@pytest.mark.parametrize("script", [
    COMMAND,
    [("sitting", 1.0), ("folding", 1.0), ("taking_right", 1.0), ("taking_left", 1.0),
     ("placing", 1.5), ("standing_up", 1.0), ("walking_away", 4.0), ("fallen", 1.0)],
    [("sitting", 1.0), ("standing_up", 1.5), ("walking_away", 2.0), ("pausing", 1.5),
     ("walking_away", 2.0), ("turning", 1.5), ("walking_back", 4.0), ("sitting_down", 2.0)],
])
def test_the_command_and_stops_move_continuously(script: list) -> None:
    clock, body, events = make()
    body.play(script, sway=0.1)
    end = sum(seconds for _, seconds in script)
    previous, t = at(body, 0.0), 0.0
    while t < end - 1.1:  # up to a fall, which is sudden
        t += 0.05
        now = at(body, t)
        jump = max(abs(a - b) for j in JOINTS for a, b in zip(now[j], previous[j]))
        assert jump < 0.15, f"joints jump by {jump:.2f} m at t={t:.2f}"
        previous = now


@pytest.mark.parametrize("script", [
    [("sitting", 1.0), ("standing_up", 1.5), ("walking_away", 2.0), ("pausing", 2.0),
     ("walking_away", 2.0), ("turning", 1.5), ("walking_back", 4.0), ("sitting_down", 2.0)],
    [("sitting", 1.0), ("standing_up", 1.5), ("walking_away", 1.0), ("pausing", 1.0),
     ("walking_away", 3.0), ("turning", 1.5), ("walking_back", 2.0), ("pausing", 1.5),
     ("walking_back", 1.0), ("pausing", 1.5), ("walking_back", 1.0), ("sitting_down", 2.0)],
])
def test_a_walk_with_stops_still_goes_the_distance_and_back_to_the_chair(script: list) -> None:
    clock, body, events = make(walk_distance=3.0)
    phases = body.play(script)
    seated = at(body, 0.5)
    turning = next(p for p in phases if p.name == "turning")
    standing = at(body, phases[1].end)
    assert standing["torso"][2] - at(body, turning.start)["torso"][2] == pytest.approx(3.0)
    # Each walking_away covers its share of the distance; pausing stays put.
    away = [p for p in phases if p.name == "walking_away"]
    total = sum(p.duration for p in away)
    for p in away:
        covered = at(body, p.start)["torso"][2] - at(body, p.end)["torso"][2]
        assert covered == pytest.approx(3.0 * p.duration / total)
    for p in (p for p in phases if p.name == "pausing"):
        assert at(body, p.start + 0.1)["left_hip"] == pytest.approx(at(body, p.end - 0.1)["left_hip"])
    assert same(at(body, phases[-1].end), seated)


def test_sway_moves_the_body_side_to_side_on_its_feet() -> None:
    clock, body, events = make(chair_x=0.2)
    body.play([("sitting", 2.0), ("standing_up", 1.5), ("standing", 4.0)], sway=0.08)
    seated = [at(body, 0.1 * k) for k in range(20)]
    assert max(abs(j["torso"][0] - 0.2) for j in seated) < 1e-9  # no sway seated
    standing = [at(body, 3.5 + 0.1 * k) for k in range(40)]
    for name in ("torso", "head", "left_hip", "left_hand"):
        xs = [j[name][0] for j in standing]
        assert (max(xs) - min(xs)) / 2 == pytest.approx(0.08, abs=0.005)
    feet = [j["left_foot"][0] for j in standing]
    assert max(feet) - min(feet) < 1e-9
    # Sway is across the way the person faces: it does not move them along it.
    assert max(j["torso"][2] for j in standing) - min(j["torso"][2] for j in standing) < 1e-9


def test_no_sway_by_default_and_no_negative_sway() -> None:
    clock, body, events = make()
    body.play(SCRIPT)
    steady = at(body, 10.0)
    body.play(SCRIPT, at=0.0, sway=0.0)
    assert at(body, 10.0) == steady
    with pytest.raises(ValueError, match="sway"):
        body.play(SCRIPT, sway=-0.1)
