"""Body tracking (Kinect-like skeletons) for the Get Up & Go test.

A :class:`BodyTracker` gives the 3-D positions of a person's joints in the
camera frame, in metres, as OpenNI does: x horizontal, y up, z away from
the camera along its optical axis.

Events (``source`` is ``body``):

- ``tracked()`` when a person comes into view and is tracked;
- ``lost()`` when nobody is tracked any more;
- ``phase(name=...)`` when the person's activity changes (simulated
  tracker: the script's phases);
- ``finished()`` when the simulated script has been played to its end (the
  person stays as the last phase left them).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hal.base import Device, Sink
from hal.capabilities import Playable
from hal.clock import Alarm, Clock

Point = tuple[float, float, float]

JOINTS = ("head", "neck", "torso", "left_hip", "right_hip", "left_knee", "right_knee",
          "left_foot", "right_foot")
"""The joints a tracker reports, as OpenNI/NiTE names them."""

PHASES = ("sitting", "standing_up", "standing", "walking_away", "turning", "walking_back",
          "sitting_down", "absent", "fallen")
"""What a simulated person can do, one phase at a time.

``sitting``, ``standing`` and ``absent`` (out of view: not tracked) hold
still; ``standing_up`` and ``sitting_down`` change the posture (sitting
down also turns the person to face the camera and brings them back to the
chair); ``walking_away`` walks ``walk_distance`` away from the chair
toward the camera, ``walking_back`` walks back to the chair; ``turning``
turns half a turn on the spot; ``fallen`` lies on the floor where the person
was, head first in the direction they faced (a fall: every joint low).
"""


class BodyTracker(Device):
    """A skeleton tracker."""

    role = "body"
    supports = frozenset({"joints"})

    def joints(self, now: float | None = None) -> dict[str, Point] | None:
        """The tracked person's joints (:data:`JOINTS`) at ``now``; None when nobody is tracked."""
        raise NotImplementedError


@dataclass(frozen=True)
class Phase:
    """One phase of a script, placed in clock time."""

    name: str
    start: float
    end: float

    @property
    def duration(self) -> float:
        return self.end - self.start


@dataclass(frozen=True)
class _State:
    dist: float  # walked from the chair toward the camera [m]
    heading: float  # 0: facing the camera, pi: facing the chair [rad]
    posture: float  # 0 sitting .. 1 standing


_SEATED = _State(0.0, 0.0, 0.0)


def _smooth(f: float) -> float:
    return f * f * (3 - 2 * f)


class SimBodyTracker(BodyTracker):
    """A simulated person doing a Get Up & Go test, from a script of timed phases.

    ``play([("sitting", 2.0), ("standing_up", 1.5), ("walking_away", 4.0),
    ("turning", 1.5), ("walking_back", 4.0), ("sitting_down", 2.0)])`` starts
    the script now; a slower patient has longer phases (walking speed is the
    distance over the phase's duration). Joint positions are computed
    continuously from the clock: hips rise when standing up, the body moves
    along z when walking, feet alternate with the gait. Each event is
    reported when its time comes, on the tracker's clock (``clock.call_at``).
    It never sleeps.

    The chair faces the camera at ``chair_distance`` along z; the floor is
    ``camera_height`` below the camera.

    Args:
        height: the person's height [m].
        chair_distance: the chair's distance from the camera [m].
        chair_x: the chair's lateral offset [m].
        walk_distance: how far ``walking_away`` goes [m] (3 m in the test).
        camera_height: the camera's height above the floor [m].
        cadence: steps per second when walking.
        noise: standard deviation of the joints' noise [m] (deterministic
            for a given ``seed`` and time).
        seed: the noise's seed.
    """

    capabilities = BodyTracker.capabilities + (Playable,)

    def __init__(self, *, clock: Clock | None = None, emit: Sink | None = None,
                 height: float = 1.65, chair_distance: float = 4.5, chair_x: float = 0.0,
                 walk_distance: float = 3.0, camera_height: float = 1.0, cadence: float = 1.6,
                 noise: float = 0.0, seed: int = 0) -> None:
        super().__init__(clock=clock, emit=emit)
        if not (height > 0 and walk_distance > 0 and cadence > 0 and noise >= 0):
            raise ValueError(f"height, walk_distance and cadence must be positive and noise not "
                             f"negative, got {height}, {walk_distance}, {cadence}, {noise}")
        self.height = float(height)
        self.chair = (float(chair_x), float(chair_distance))
        self.walk_distance = float(walk_distance)
        self.camera_height = float(camera_height)
        self.cadence = float(cadence)
        self.noise = float(noise)
        self.seed = int(seed)
        self._phases: list[Phase] = []
        self._starts: list[_State] = []  # the state at each phase's start
        self._events: list[tuple[float, str, dict[str, Any]]] = []
        self._next = 0  # index in _events of the next one to deliver
        self._tracked = False  # as last reported
        self._alarm = Alarm(self.clock, self._report_due)

    # The script.

    def play(self, script: Iterable[Sequence[Any]], at: float | None = None) -> list[Phase]:
        """Play ``script``, a list of ``(phase, seconds)``, from ``at`` (default: now).

        Replaces a script being played. Returns the phases in clock time.
        The events (``tracked``, ``phase``, ``lost``, ``finished``) are
        reported at their times.
        """
        self._report_due()
        now = self.clock.now()
        t = now if at is None else max(float(at), now)
        phases = []
        for item in script:
            if len(item) != 2:
                raise ValueError(f"a script step is (phase, seconds), got {item!r}")
            name, seconds = item[0], float(item[1])
            if name not in PHASES:
                raise ValueError(f"unknown phase {name!r} (known: {', '.join(PHASES)})")
            if not seconds > 0:
                raise ValueError(f"phase {name!r} must last more than 0 s, got {seconds}")
            phases.append(Phase(name, t, t + seconds))
            t += seconds
        if not phases:
            raise ValueError("a script needs at least one phase")
        self._stop_events(now)
        self._phases = phases
        self._starts = []
        state = _SEATED
        for p in phases:
            self._starts.append(state)
            state = self._advance(p.name, state, 1.0)
        events = self._events[:self._next]
        tracked = self._tracked
        if tracked and phases[0].start > now:  # nobody in view until the script starts
            events.append((now, "lost", {}))
            tracked = False
        for p in phases:
            visible = p.name != "absent"
            events.append((p.start, "phase", {"name": p.name}))
            if visible != tracked:
                events.append((p.start, "tracked" if visible else "lost", {}))
                tracked = visible
        events.append((phases[-1].end, "finished", {}))
        self._events = events
        self._alarm.set(self._next_event_time())
        return list(phases)

    def stop(self) -> None:
        """End the script now: nobody is tracked (``lost()`` if someone was)."""
        self._report_due()
        now = self.clock.now()
        self._stop_events(now)
        if self._tracked:
            self._events.append((now, "lost", {}))
        self._phases, self._starts = [], []
        self._alarm.cancel()
        self._report_due()

    def _stop_events(self, now: float) -> None:
        del self._events[self._next:]
        self._phases = [p for p in self._phases if p.start <= now]

    @property
    def phases(self) -> list[Phase]:
        """The script being played, in clock time."""
        return list(self._phases)

    def phase_at(self, t: float | None = None) -> str | None:
        """The phase at ``t`` (default now): the last one after the script's end, None before it."""
        i = self._index(self.clock.now() if t is None else t)
        return self._phases[i].name if i is not None else None

    def elapsed_test_time(self) -> float | None:
        """The Get Up & Go time: from leaving the chair to sitting back.

        From the start of the first ``standing_up`` to the end of the first
        ``sitting_down`` after it; None when the script has no such pair.
        """
        rise = next((p for p in self._phases if p.name == "standing_up"), None)
        if rise is None:
            return None
        sit = next((p for p in self._phases if p.name == "sitting_down" and p.start >= rise.end),
                   None)
        return None if sit is None else sit.end - rise.start

    # Its own events, on the clock.

    def close(self) -> None:
        self._alarm.cancel()
        super().close()

    def _next_event_time(self) -> float | None:
        """When the next event is due, or None."""
        return self._events[self._next][0] if self._next < len(self._events) else None

    def _report_due(self) -> None:
        """Report the events due by the clock's now, in time order; wake for the next."""
        now = self.clock.now()
        while self._next < len(self._events) and self._events[self._next][0] <= now:
            t, name, args = self._events[self._next]
            self._next += 1
            if name in ("tracked", "lost"):
                self._tracked = name == "tracked"
            self.emit_at(t, name, **args)
        self._alarm.set(self._next_event_time())

    # Joints.

    def joints(self, now: float | None = None) -> dict[str, Point] | None:
        t = self.clock.now() if now is None else now
        i = self._index(t)
        if i is None or self._phases[i].name == "absent":
            return None
        p = self._phases[i]
        f = min(1.0, (t - p.start) / p.duration)
        state = self._advance(p.name, self._starts[i], f)
        gait, step = 0.0, 0.0
        if p.name in ("walking_away", "walking_back"):
            # Whole strides, the feet together at both ends of the walk.
            strides = max(1, round(p.duration * self.cadence / 2))
            gait = math.tau * strides * f
            envelope = _smooth(min(1.0, f / 0.1, (1 - f) / 0.1))
            step = envelope * min(0.8, self.walk_distance / p.duration / self.cadence)
        points = self._skeleton(state, gait, step)
        if p.name == "fallen":
            points = self._lying(state)
        if self.noise > 0:
            rng = np.random.default_rng([self.seed, int(round(t * 1e6)) & 0xFFFFFFFF])
            jitter = rng.normal(0.0, self.noise, (len(points), 3))
            points = {k: (v[0] + jitter[j, 0], v[1] + jitter[j, 1], v[2] + jitter[j, 2])
                      for j, (k, v) in enumerate(points.items())}
        return points

    def _index(self, t: float) -> int | None:
        if not self._phases or t < self._phases[0].start:
            return None
        for i, p in enumerate(self._phases):
            if t < p.end:
                return i
        return len(self._phases) - 1

    def _advance(self, name: str, s: _State, f: float) -> _State:
        """The state a fraction ``f`` through phase ``name`` started in ``s``."""
        if name == "standing_up":
            return _State(s.dist, s.heading, s.posture + (1 - s.posture) * _smooth(f))
        if name == "sitting_down":
            # Turn to face the camera first, sit while walking the last steps back.
            target = round(s.heading / math.tau) * math.tau
            turn = _smooth(min(1.0, f / 0.6))
            return _State(s.dist * (1 - _smooth(f)), s.heading + (target - s.heading) * turn,
                          s.posture * (1 - _smooth(f)))
        if name == "walking_away":
            return _State(s.dist + self.walk_distance * f, s.heading, s.posture)
        if name == "walking_back":
            return _State(s.dist * (1 - f), s.heading, s.posture)
        if name == "turning":
            return _State(s.dist, s.heading + math.pi * _smooth(f), s.posture)
        return s  # sitting, standing, absent

    def _lying(self, s: _State) -> dict[str, Point]:
        """On the floor: the standing skeleton tipped forward about the feet."""
        upright = self._skeleton(_State(s.dist, s.heading, 1.0), 0.0, 0.0)
        fx, fz = math.sin(s.heading), -math.cos(s.heading)
        floor = -self.camera_height
        # Each joint as far along the floor as it was high (about 0.1 m up: the body's thickness).
        return {name: (x + (y - floor) * fx, floor + 0.1, z + (y - floor) * fz)
                for name, (x, y, z) in upright.items()}

    def _skeleton(self, s: _State, gait: float, step: float) -> dict[str, Point]:
        """Joints in the camera frame for state ``s``; ``gait`` the stride's phase [rad]."""
        H, p = self.height, s.posture
        seat, thigh = 0.46, 0.245 * H
        # The hips move forward over the feet when standing up.
        cx = self.chair[0]
        cz = self.chair[1] - (s.dist + thigh * p)
        fx, fz = math.sin(s.heading), -math.cos(s.heading)  # facing direction
        lx, lz = fz, -fx  # the person's left

        def mix(sitting: float, standing: float) -> float:
            return sitting + (standing - sitting) * p

        lean = 0.3 * math.sin(math.pi * p)  # bending forward to rise or sit
        hip_y = mix(seat, 0.53 * H)
        swing = step / 2 * math.sin(gait)  # the left foot's lead
        lift = step / 4 * math.cos(gait)  # > 0: the left foot swings forward, off the floor
        bob = step / 10 * math.cos(2 * gait)
        # (forward, up, left) in the person's frame.
        local: dict[str, tuple[float, float, float]] = {
            "head": (mix(-0.02, 0.0) + lean, hip_y + 0.40 * H - 0.5 * lean + bob, 0.0),
            "neck": (mix(-0.03, 0.0) + 0.85 * lean, hip_y + 0.31 * H - 0.4 * lean + bob, 0.0),
            "torso": (mix(-0.02, 0.0) + 0.45 * lean, hip_y + 0.15 * H - 0.1 * lean + bob, 0.0),
            "left_hip": (0.0, hip_y + bob, 0.09),
            "right_hip": (0.0, hip_y + bob, -0.09),
            "left_knee": (mix(thigh, 0.0) + swing / 2, 0.285 * H + max(lift, 0.0), 0.09),
            "right_knee": (mix(thigh, 0.0) - swing / 2, 0.285 * H + max(-lift, 0.0), -0.09),
            "left_foot": (mix(thigh, 0.0) + swing, 0.05 + max(lift, 0.0), 0.1),
            "right_foot": (mix(thigh, 0.0) - swing, 0.05 + max(-lift, 0.0), -0.1),
        }
        return {name: (cx + a * fx + c * lx, b - self.camera_height, cz + a * fz + c * lz)
                for name, (a, b, c) in local.items()}
