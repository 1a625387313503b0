"""The robot's mobile base (CogniDrive): go to a pose, stop, report where it is.

Poses are ``(x, y, theta)`` in the world frame: metres, and radians in
(-pi, pi] counter-clockwise from the x axis.

Events (``source`` is ``base``):

- ``moving(goal=[x, y, theta])`` when a goal is accepted;
- ``progress(remaining=m)`` while moving: metres left to the goal's position;
- ``arrived(x=, y=, theta=)`` at the goal;
- ``stopped(x=, y=, theta=, reason="requested")`` after :meth:`MobileBase.stop`;
- ``blocked(x=, y=, theta=, obstacle=[cx, cy, r])`` when an obstacle stops
  the base short of its goal (it is then standing still: no ``stopped``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from hal.base import Device, Sink
from hal.capabilities import Drivable, PoseHistory
from hal.clock import Alarm, Clock

Pose = tuple[float, float, float]
Circle = tuple[float, float, float]  # centre x, centre y, radius [m]


def _wrap(angle: float) -> float:
    """``angle`` in (-pi, pi]."""
    a = math.remainder(angle, math.tau)
    return math.pi if a == -math.pi else a


class MobileBase(Device):
    """A base that drives to a pose in the world frame."""

    role = "base"
    capabilities = Device.capabilities + (Drivable,)
    supports = frozenset({"go_to", "stop", "pose"})

    def go_to(self, x: float, y: float, theta: float) -> None:
        """Drive to ``(x, y)`` and turn to ``theta``; a new goal replaces the current one."""
        raise NotImplementedError

    def stop(self) -> None:
        """Stop where the base is now."""
        raise NotImplementedError

    @property
    def pose(self) -> Pose:
        """Where the base is now."""
        raise NotImplementedError

    @property
    def moving(self) -> bool:
        """Whether the base is on its way to a goal."""
        raise NotImplementedError


@dataclass(frozen=True)
class _Plan:
    """A motion from ``start`` at ``t0``: turn toward the goal, drive straight, turn to theta."""

    t0: float
    start: Pose
    goal: Pose
    heading: float  # the direction of the straight part
    turn1: float  # signed angles [rad]
    dist: float
    turn2: float
    speed: float
    turn_rate: float
    block: tuple[float, int] | None = None  # (distance along the straight part, obstacle index)

    @property
    def t1(self) -> float:
        """End of the first turn."""
        return self.t0 + abs(self.turn1) / self.turn_rate

    @property
    def t2(self) -> float:
        """End of the straight part."""
        return self.t1 + self.dist / self.speed

    @property
    def end(self) -> float:
        """When the motion ends: at the goal, or at the obstacle."""
        if self.block is not None:
            return self.t1 + self.block[0] / self.speed
        return self.t2 + abs(self.turn2) / self.turn_rate

    def pose_at(self, t: float) -> Pose:
        t = min(max(t, self.t0), self.end)
        x0, y0, th0 = self.start
        if t <= self.t1:
            return (x0, y0, _wrap(th0 + math.copysign(self.turn_rate * (t - self.t0), self.turn1)))
        if t <= self.t2 or self.block is not None:
            if t >= self.t2:  # land exactly on the goal's position
                return (self.goal[0], self.goal[1], self.heading)
            s = self.speed * (t - self.t1)
            return (x0 + s * math.cos(self.heading), y0 + s * math.sin(self.heading), self.heading)
        if t >= self.end:
            return self.goal
        turned = math.copysign(self.turn_rate * (t - self.t2), self.turn2)
        return (self.goal[0], self.goal[1], _wrap(self.heading + turned))


class SimBase(MobileBase):
    """A simulated differential-drive base with unicycle kinematics.

    To reach a goal it turns in place toward the goal's position at
    ``max_turn_rate``, drives straight at ``max_speed``, and turns in place
    to the goal's theta (no acceleration). Its state is computed from the
    clock: :attr:`pose` is exact at any instant, and it never sleeps. It
    reports ``progress`` every ``progress_interval`` seconds after the goal
    was set, then ``arrived`` (or ``blocked``), waking on its clock at those
    times (``clock.call_at``); :meth:`pose_at` says where it was at an
    event's time.

    The base is a disc of ``radius``; ``obstacles`` are circles it must not
    touch. Driving into one stops it at contact with ``blocked``. Turning in
    place sweeps nothing, so only the straight part can be blocked.

    Args:
        max_speed: forward speed [m/s].
        max_turn_rate: turning speed in place [rad/s].
        progress_interval: seconds between ``progress`` events.
        pose: the starting pose ``[x, y, theta]``.
        radius: the base's radius [m].
        obstacles: circles ``[x, y, r]`` in the world frame.
    """

    capabilities = MobileBase.capabilities + (PoseHistory,)

    def __init__(self, *, clock: Clock | None = None, emit: Sink | None = None,
                 max_speed: float = 0.4, max_turn_rate: float = 1.0,
                 progress_interval: float = 1.0, pose: Sequence[float] = (0.0, 0.0, 0.0),
                 radius: float = 0.25, obstacles: Iterable[Sequence[float]] = ()) -> None:
        super().__init__(clock=clock, emit=emit)
        for name, value in (("max_speed", max_speed), ("max_turn_rate", max_turn_rate),
                            ("progress_interval", progress_interval)):
            if not value > 0:
                raise ValueError(f"{name} must be positive, got {value}")
        if radius < 0:
            raise ValueError(f"radius must not be negative, got {radius}")
        self.max_speed = float(max_speed)
        self.max_turn_rate = float(max_turn_rate)
        self.progress_interval = float(progress_interval)
        self.radius = float(radius)
        self._rest: Pose = _pose(pose)
        self._obstacles: tuple[Circle, ...] = tuple(_circle(c) for c in obstacles)
        self._plan: _Plan | None = None
        self._next_progress = math.inf
        self._alarm = Alarm(self.clock, self._report_due)

    # The interface.

    @property
    def pose(self) -> Pose:
        return self.pose_at(self.clock.now())

    def pose_at(self, t: float) -> Pose:
        """Where the base is (or was) at time ``t``, as far as its current motion goes."""
        return self._plan.pose_at(t) if self._plan is not None else self._rest

    @property
    def moving(self) -> bool:
        return self._plan is not None

    @property
    def goal(self) -> Pose | None:
        """The goal being driven to, or None."""
        return self._plan.goal if self._plan is not None else None

    def go_to(self, x: float, y: float, theta: float) -> None:
        if not all(math.isfinite(float(v)) for v in (x, y, theta)):
            raise ValueError(f"go_to() needs a finite pose, got ({x}, {y}, {theta})")
        goal = (float(x), float(y), _wrap(float(theta)))
        self._report_due()  # what happened before the new goal is reported first
        now = self.clock.now()
        self._plan = self._make_plan(now, self.pose_at(now), goal)
        self._next_progress = now + self.progress_interval
        self.emit("moving", goal=list(goal))
        self._alarm.set(self._next_event_time())

    def stop(self) -> None:
        """Stop now (emits ``stopped``); nothing happens when the base is not moving."""
        self._report_due()
        if self._plan is None:
            return
        now = self.clock.now()
        self._rest = self._plan.pose_at(now)
        self._plan = None
        self._alarm.cancel()
        x, y, th = self._rest
        self.emit("stopped", x=x, y=y, theta=th, reason="requested")

    # Obstacles.

    @property
    def obstacles(self) -> tuple[Circle, ...]:
        return self._obstacles

    @obstacles.setter
    def obstacles(self, circles: Iterable[Sequence[float]]) -> None:
        """Replace the obstacles; a motion under way takes them into account from now on."""
        self._report_due()
        self._obstacles = tuple(_circle(c) for c in circles)
        if self._plan is not None:
            now = self.clock.now()
            self._plan = self._make_plan(now, self._plan.pose_at(now), self._plan.goal)
            self._alarm.cancel()  # the motion ends at another time now
            self._alarm.set(self._next_event_time())

    def add_obstacle(self, x: float, y: float, r: float) -> None:
        """A circle the base must not touch (a person stepping into its way...)."""
        self.obstacles = (*self._obstacles, (x, y, r))

    # Its own events, on the clock.

    def close(self) -> None:
        self._alarm.cancel()
        super().close()

    def _next_event_time(self) -> float | None:
        """When the next ``progress``, ``arrived`` or ``blocked`` is due, or None when idle."""
        if self._plan is None:
            return None
        return min(self._next_progress, self._plan.end)

    def _report_due(self) -> None:
        """Report what is due by the clock's now, in time order; wake for what comes next."""
        now = self.clock.now()
        while self._plan is not None:
            plan = self._plan
            if self._next_progress < plan.end and self._next_progress <= now:
                t = self._next_progress
                x, y, _ = plan.pose_at(t)
                remaining = math.hypot(plan.goal[0] - x, plan.goal[1] - y)
                self.emit_at(t, "progress", remaining=round(remaining, 4))
                self._next_progress += self.progress_interval
            elif plan.end <= now:
                self._rest = plan.pose_at(plan.end)
                self._plan = None
                x, y, th = self._rest
                if plan.block is None:
                    self.emit_at(plan.end, "arrived", x=x, y=y, theta=th)
                else:
                    obstacle = list(self._obstacles[plan.block[1]])
                    self.emit_at(plan.end, "blocked", x=x, y=y, theta=th, obstacle=obstacle)
            else:
                break
        self._alarm.set(self._next_event_time())

    # Planning.

    def _make_plan(self, t0: float, start: Pose, goal: Pose) -> _Plan:
        x0, y0, th0 = start
        dx, dy = goal[0] - x0, goal[1] - y0
        dist = math.hypot(dx, dy)
        heading = math.atan2(dy, dx) if dist > 1e-9 else th0
        if dist <= 1e-9:
            dist = 0.0
        plan = _Plan(t0, start, goal, heading, _wrap(heading - th0), dist,
                     _wrap(goal[2] - heading), self.max_speed, self.max_turn_rate)
        block = self._first_contact(x0, y0, heading, dist)
        if block is not None:
            plan = _Plan(plan.t0, plan.start, plan.goal, plan.heading, plan.turn1, plan.dist,
                         plan.turn2, plan.speed, plan.turn_rate, block)
        return plan

    def _first_contact(self, x0: float, y0: float, heading: float,
                       dist: float) -> tuple[float, int] | None:
        """How far the base drives along ``heading`` before touching an obstacle, and which."""
        if dist == 0.0:
            return None
        ux, uy = math.cos(heading), math.sin(heading)
        first: tuple[float, int] | None = None
        for i, (cx, cy, r) in enumerate(self._obstacles):
            reach = r + self.radius
            px, py = x0 - cx, y0 - cy
            b = ux * px + uy * py  # negative: heading toward the centre
            c = px * px + py * py - reach * reach
            if c <= 0:  # touching already: blocked at once unless driving away
                s = 0.0 if b < 0 else None
            else:
                disc = b * b - c
                s = -b - math.sqrt(disc) if disc > 0 else None
                if s is not None and not 0 <= s <= dist:
                    s = None
            if s is not None and (first is None or s < first[0]):
                first = (s, i)
        return first


def _pose(values: Sequence[float]) -> Pose:
    if len(values) != 3:
        raise ValueError(f"a pose is [x, y, theta], got {list(values)!r}")
    return (float(values[0]), float(values[1]), _wrap(float(values[2])))


def _circle(values: Sequence[float]) -> Circle:
    if len(values) != 3 or not float(values[2]) > 0:
        raise ValueError(f"an obstacle is a circle [x, y, r] with r > 0, got {list(values)!r}")
    return (float(values[0]), float(values[1]), float(values[2]))
