"""The simulated base: unicycle kinematics in virtual time, stop, obstacles; it reports on its own."""

from __future__ import annotations

import math

import pytest

from hal.base import Event
from hal.clock import VirtualClock
from hal.drive import MobileBase, SimBase


def make(**options: object) -> tuple[VirtualClock, SimBase, list[Event]]:
    clock, events = VirtualClock(), []
    return clock, SimBase(clock=clock, emit=events.append, **options), events


def run(clock: VirtualClock, events: list[Event], until: float = 1e9) -> list[Event]:
    """Let time pass as a session does, from one wake-up of the base to the next; what it
    reported meanwhile (nobody polls it)."""
    seen = len(events)
    while (t := clock.next_due()) is not None and t <= until:
        clock.set(max(clock.now(), t))
    return events[seen:]


def test_reaches_the_goal_when_the_kinematics_say() -> None:
    clock, base, events = make(max_speed=0.4, max_turn_rate=1.0, progress_interval=1.0)
    assert isinstance(base, MobileBase) and base.role == "base"
    base.go_to(0.0, 2.0, 0.0)  # turn pi/2 left, drive 2 m, turn pi/2 right
    assert base.moving and base.goal == (0.0, 2.0, 0.0)
    expected = math.pi / 2 + 2.0 / 0.4 + math.pi / 2
    assert clock.next_due() == pytest.approx(1.0)  # its first progress, on the clock
    got = run(clock, events)
    assert [e.name for e in got[:-1]] == ["progress"] * 8
    arrived = got[-1]
    assert arrived.name == "arrived" and arrived.time == pytest.approx(expected, abs=1e-9)
    assert (arrived.args["x"], arrived.args["y"], arrived.args["theta"]) == pytest.approx(
        (0.0, 2.0, 0.0), abs=1e-9)
    assert not base.moving and base.pose == pytest.approx((0.0, 2.0, 0.0), abs=1e-9)
    assert events[0].name == "moving" and events[0].args == {"goal": [0.0, 2.0, 0.0]}


def test_progress_counts_down_the_remaining_distance() -> None:
    clock, base, events = make(max_speed=0.5, progress_interval=0.5)
    base.go_to(2.0, 0.0, 0.0)  # already facing it: 4 s straight
    got = run(clock, events)
    progress = [(e.time, e.args["remaining"]) for e in got if e.name == "progress"]
    assert [t for t, _ in progress] == pytest.approx([0.5 * k for k in range(1, 8)])
    assert [m for _, m in progress] == pytest.approx([2.0 - 0.25 * k for k in range(1, 8)])
    assert got[-1].name == "arrived" and got[-1].time == pytest.approx(4.0)


def test_the_pose_is_exact_at_any_time() -> None:
    clock, base, events = make(max_speed=0.4, max_turn_rate=1.0, pose=(1.0, 1.0, 0.0))
    base.go_to(1.0, 3.0, math.pi)
    clock.set(math.pi / 4)  # halfway through the first turn
    assert base.pose == pytest.approx((1.0, 1.0, math.pi / 4))
    clock.set(math.pi / 2 + 2.5)  # 1 m along
    assert base.pose == pytest.approx((1.0, 2.0, math.pi / 2))
    clock.set(math.pi / 2 + 5.0 + math.pi / 4)  # halfway through the last turn
    assert base.pose == pytest.approx((1.0, 3.0, 3 * math.pi / 4))
    assert base.pose_at(0.0) == pytest.approx((1.0, 1.0, 0.0))


def test_turns_the_short_way() -> None:
    clock, base, events = make(max_turn_rate=1.0, pose=(0, 0, 3.0))
    base.go_to(0.0, 0.0, -3.0)  # 0.28 rad across pi, not 6 rad
    (arrived,) = run(clock, events)
    assert arrived.time == pytest.approx(math.tau - 6.0)
    assert arrived.args["theta"] == pytest.approx(-3.0)


def test_a_goal_where_it_stands_arrives_at_once() -> None:
    clock, base, events = make(pose=(1.0, 2.0, 0.5))
    base.go_to(1.0, 2.0, 0.5)
    assert clock.next_due() == 0.0
    assert [e.name for e in run(clock, events)] == ["arrived"] and clock.now() == 0.0


def test_stop_holds_the_pose_of_that_instant() -> None:
    clock, base, events = make(max_speed=0.4)
    base.go_to(4.0, 0.0, 0.0)
    clock.set(2.5)
    base.stop()
    assert not base.moving and clock.next_due() is None
    assert base.pose == pytest.approx((1.0, 0.0, 0.0))
    clock.set(20.0)
    assert base.pose == pytest.approx((1.0, 0.0, 0.0))
    assert [e.name for e in events] == ["moving", "progress", "progress", "stopped"]
    assert events[-1].args["reason"] == "requested" and events[-1].args["x"] == pytest.approx(1.0)
    base.stop()  # standing still: nothing
    assert len(events) == 4


def test_a_new_goal_replaces_the_old_one_from_where_the_base_is() -> None:
    clock, base, events = make(max_speed=0.5)
    base.go_to(4.0, 0.0, 0.0)
    clock.set(2.0)
    base.go_to(0.0, 0.0, 0.0)  # from x=1: turn around, drive 1 m back, turn around
    got = run(clock, events)
    assert got[-1].name == "arrived"
    assert got[-1].time == pytest.approx(2.0 + math.pi + 1.0 / 0.5 + math.pi)
    assert [e.name for e in events].count("moving") == 2
    assert "arrived" not in [e.name for e in events[:-1]]


def test_an_obstacle_blocks_the_way() -> None:
    clock, base, events = make(max_speed=0.5, radius=0.25, obstacles=[(2.0, 0.0, 0.25)])
    base.go_to(4.0, 0.0, 0.0)
    got = run(clock, events)
    blocked = got[-1]
    assert blocked.name == "blocked" and blocked.time == pytest.approx(1.5 / 0.5)
    assert blocked.args["x"] == pytest.approx(1.5) and blocked.args["obstacle"] == [2.0, 0.0, 0.25]
    assert "arrived" not in [e.name for e in got] and not base.moving
    assert base.pose == pytest.approx((1.5, 0.0, 0.0))


def test_an_obstacle_off_the_path_does_not_block() -> None:
    clock, base, events = make(max_speed=0.5, radius=0.25, obstacles=[(2.0, 0.6, 0.3)])
    base.go_to(4.0, 0.0, 0.0)
    assert run(clock, events)[-1].name == "arrived"


def test_an_obstacle_appearing_on_the_way_blocks_from_then_on() -> None:
    clock, base, events = make(max_speed=0.5, radius=0.25)
    base.go_to(4.0, 0.0, 0.0)
    run(clock, events, until=2.0)
    base.add_obstacle(0.5, 0.0, 0.2)  # behind it now: no matter
    base.add_obstacle(3.0, 0.0, 0.25)
    got = run(clock, events)
    assert got[-1].name == "blocked" and got[-1].time == pytest.approx(2.5 / 0.5)
    assert got[-1].args["obstacle"] == [3.0, 0.0, 0.25]


def test_a_base_touching_an_obstacle_may_drive_away_from_it() -> None:
    clock, base, events = make(radius=0.25, obstacles=[(0.4, 0.0, 0.2)])
    base.go_to(-2.0, 0.0, math.pi)
    arrived = run(clock, events)[-1]
    assert arrived.name == "arrived"
    base.obstacles = [(-2.4, 0.0, 0.2)]
    base.go_to(-4.0, 0.0, math.pi)  # straight into it
    got = run(clock, events)
    assert got[-1].name == "blocked" and got[-1].time == pytest.approx(arrived.time)


def test_bad_options_are_refused() -> None:
    with pytest.raises(ValueError):
        SimBase(clock=VirtualClock(), max_speed=0)
    with pytest.raises(ValueError):
        SimBase(clock=VirtualClock(), obstacles=[(1.0, 2.0)])
    with pytest.raises(TypeError):
        SimBase(clock=VirtualClock(), top_speed=1.0)  # type: ignore[call-arg]
    with pytest.raises(ValueError, match="finite"):
        SimBase(clock=VirtualClock()).go_to(1.0, float("nan"), 0.0)
