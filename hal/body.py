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
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from hal.base import Device, Sink
from hal.capabilities import Playable, Skeleton
from hal.clock import Alarm, Clock

Point = tuple[float, float, float]

JOINTS = ("head", "neck", "torso", "left_hip", "right_hip", "left_knee", "right_knee",
          "left_foot", "right_foot", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
          "left_hand", "right_hand")
"""The joints a tracker reports, as OpenNI/NiTE names them (a hand: the palm's centre)."""

PHASES = ("sitting", "standing_up", "standing", "walking_away", "turning", "walking_back",
          "sitting_down", "absent", "fallen", "pausing", "taking_right", "taking_left", "folding",
          "placing")
"""What a simulated person can do, one phase at a time.

The Get Up & Go: ``sitting``, ``standing`` and ``absent`` (out of view: not
tracked) hold still; ``standing_up`` and ``sitting_down`` change the posture
(sitting down also turns the person to face the camera and brings them back
to the chair); ``walking_away`` walks ``walk_distance`` away from the chair
toward the camera, ``walking_back`` walks back to the chair; ``turning``
turns half a turn on the spot; ``fallen`` lies on the floor where the person
was, head first in the direction they faced (a fall: every joint low).

``pausing`` is a stop in the middle of a walk: the person stands still
where they are. The walk still adds up: the ``walking_away`` phases of one
leg (walking_away phases with only ``pausing`` between them) cover
``walk_distance`` between them, each a share in proportion to its duration,
and the ``walking_back`` phases of a leg share the way back to the chair.
So ``walking_away, pausing, walking_away, turning, walking_back,
sitting_down`` ends at the chair.

The three-stage command of the cognitive screening ("take this paper in
your right hand, fold it in half and put it on the floor"), done seated
(standing works too, less plausibly: the knees do not bend):
``taking_right`` / ``taking_left`` that hand reaches forward to a paper held
out in front at chest height, about 0.4 m ahead, and brings it back to the
chest, where it holds it; ``folding`` both hands come together in front of
the chest (the paper folded) and stay together; ``placing`` the person
leans forward, the hand holding the paper (the right one if neither does)
lowers it to the floor in front of them, and both hands go back to rest.

Arms, in every phase: hands resting on the thighs when seated, hanging at
the sides when standing, swinging opposite to the feet when walking, on the
floor with the rest of the body when fallen; a hand holding the paper keeps
it in front of the chest whatever the person does next, until ``placing``.
"""

SWAY_HZ = 0.5
"""How fast a swaying person (``play(..., sway=...)``) sways from side to side [Hz]."""


class BodyTracker(Device):
    """A skeleton tracker."""

    role = "body"
    capabilities = Device.capabilities + (Skeleton,)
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
    # What each hand does: "rest" (on the thigh, at the side), "chest" (holding the
    # paper in front of the chest) or "together" (both holding the folded paper).
    left: str = "rest"
    right: str = "rest"


_SEATED = _State(0.0, 0.0, 0.0)
_WALKS = ("walking_away", "walking_back")
_COMMAND = ("taking_right", "taking_left", "folding", "placing")
_OTHER = {"left": "right", "right": "left"}
_BEND = ((0.0, 0.0), (0.45, 1.0), (0.6, 1.0), (1.0, 0.0))
"""How far forward the person leans through ``placing`` (fraction of the phase, 0..1)."""
_UPPER = ("head", "neck", "torso", "left_hip", "right_hip", "left_shoulder", "right_shoulder",
          "left_elbow", "right_elbow", "left_hand", "right_hand")
"""The joints that sway (the feet stay on the floor; the knees follow the feet)."""

Blend = tuple[str, str, float]
"""A hand between two of its poses: (from, to, how far along, 0..1)."""


def _smooth(f: float) -> float:
    return f * f * (3 - 2 * f)


def _at(frames: Sequence[tuple[float, Any]], f: float) -> tuple[Any, Any, float]:
    """Where ``f`` is in key frames ``(fraction, value)``: the values either side, how far along."""
    for (f0, a), (f1, b) in zip(frames, frames[1:]):
        if f < f1:
            return a, b, _smooth(max(0.0, (f - f0) / (f1 - f0)))
    return frames[-1][1], frames[-1][1], 0.0


def _hand_frames(name: str, s: _State) -> dict[str, list[tuple[float, str]]]:
    """Each hand's key poses through command phase ``name`` started in ``s``: (fraction, pose).

    The poses: those of :class:`_State` and, on the way, ``paper`` (the paper
    held out in front) and ``floor`` (putting it down in front of the feet).
    """
    frames = {side: [(0.0, str(getattr(s, side)))] for side in ("left", "right")}
    if name in ("taking_right", "taking_left"):
        side = name.removeprefix("taking_")
        frames[side] += [(0.45, "paper"), (0.55, "paper"), (1.0, "chest")]
        if getattr(s, _OTHER[side]) == "together":  # the other hand lets go of the paper
            frames[_OTHER[side]].append((0.45, "rest"))
    elif name == "folding":
        for keys in frames.values():
            keys.append((0.5, "together"))
    elif name == "placing":
        side = "left" if s.right == "rest" and s.left != "rest" else "right"
        frames[side] += [(0.45, "floor"), (0.6, "floor"), (1.0, "rest")]
        frames[_OTHER[side]].append((0.4, "rest"))
    return frames


def _leg(phases: Sequence[Phase], i: int) -> tuple[float, float]:
    """Walking phase ``i``'s leg: the time spent on that phase's kind before ``i``, and in all.

    A leg is a run of phases of ``i``'s kind with only ``pausing`` between them.
    """
    name, lo, hi = phases[i].name, i, i
    while lo > 0 and phases[lo - 1].name in (name, "pausing"):
        lo -= 1
    while hi + 1 < len(phases) and phases[hi + 1].name in (name, "pausing"):
        hi += 1
    same = [p.duration if p.name == name else 0.0 for p in phases[lo:hi + 1]]
    return sum(same[:i - lo]), sum(same)


def _elbow(shoulder: tuple[float, float, float], hand: tuple[float, float, float], length: float,
           side: float) -> tuple[float, float, float]:
    """The elbow of an arm from ``shoulder`` to ``hand`` (upper arm and forearm ``length`` long).

    It bends down, back and out (``side``: +1 left, -1 right), in the person's
    (forward, up, left) frame; a stretched arm is straight.
    """
    d = math.dist(shoulder, hand)
    mid = tuple((a + b) / 2 for a, b in zip(shoulder, hand))
    if d >= 2 * length or d < 1e-9:
        return mid[0], mid[1], mid[2]
    u = [(b - a) / d for a, b in zip(shoulder, hand)]
    pole = (-0.4, -1.0, 0.2 * side)
    k = sum(x * y for x, y in zip(pole, u))
    perp = [x - k * y for x, y in zip(pole, u)]
    n = math.hypot(*perp)
    if n < 1e-9:
        return mid[0], mid[1], mid[2]
    h = math.sqrt(length * length - d * d / 4) / n
    return mid[0] + perp[0] * h, mid[1] + perp[1] * h, mid[2] + perp[2] * h


class SimBodyTracker(BodyTracker):
    """A simulated person doing a Get Up & Go test, from a script of timed phases.

    ``play([("sitting", 2.0), ("standing_up", 1.5), ("walking_away", 4.0),
    ("turning", 1.5), ("walking_back", 4.0), ("sitting_down", 2.0)])`` starts
    the script now; a slower patient has longer phases (walking speed is the
    distance over the phase's duration). Joint positions are computed
    continuously from the clock: hips rise when standing up, the body moves
    along z when walking, feet alternate with the gait and the arms swing
    opposite to them; the hands do the three-stage command (see
    :data:`PHASES`). Each event is reported when its time comes, on the
    tracker's clock (``clock.call_at``). It never sleeps.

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
        self._covers: list[float] = []  # the distance each walking phase covers [m]
        self._sway = 0.0
        self._events: list[tuple[float, str, dict[str, Any]]] = []
        self._next = 0  # index in _events of the next one to deliver
        self._tracked = False  # as last reported
        self._alarm = Alarm(self.clock, self._report_due)

    # The script.

    def play(self, script: Iterable[Sequence[Any]], at: float | None = None, *,
             sway: float = 0.0) -> list[Phase]:
        """Play ``script``, a list of ``(phase, seconds)``, from ``at`` (default: now).

        Replaces a script being played. Returns the phases in clock time.
        The events (``tracked``, ``phase``, ``lost``, ``finished``) are
        reported at their times.

        Args:
            script: the phases (:data:`PHASES`) and how long each lasts.
            at: when the script starts (default: now; never before now).
            sway: how far [m] the body sways to each side while on its feet
                (standing, walking, turning): a slow side-to-side oscillation
                (:data:`SWAY_HZ`) of the hips and everything above them; 0
                for a steady person.
        """
        if not (math.isfinite(sway) and sway >= 0):
            raise ValueError(f"sway is a distance in metres, 0 or more, got {sway!r}")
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
        self._starts, self._covers = [], []
        self._sway = float(sway)
        state = _SEATED
        for i, p in enumerate(phases):
            cover = 0.0
            if p.name in _WALKS:
                before, total = _leg(phases, i)
                # Away: its share of the walk; back: its share of the way left to the chair.
                cover = (self.walk_distance * (p.duration / total) if p.name == "walking_away"
                         else state.dist * (p.duration / (total - before)))
            self._starts.append(state)
            self._covers.append(cover)
            state = self._advance(p.name, state, 1.0, cover)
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
        self._phases, self._starts, self._covers = [], [], []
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
        start, cover = self._starts[i], self._covers[i]
        state = self._advance(p.name, start, f, cover)
        gait, step = 0.0, 0.0
        if p.name in _WALKS:
            # Whole strides, the feet together at both ends of the walk.
            strides = max(1, round(p.duration * self.cadence / 2))
            gait = math.tau * strides * f
            envelope = _smooth(min(1.0, f / 0.1, (1 - f) / 0.1))
            step = envelope * min(0.8, cover / p.duration / self.cadence)
        if p.name == "fallen":
            points = self._lying(state)
        else:
            hands = None
            if p.name in _COMMAND:
                hands = {side: _at(keys, f) for side, keys in _hand_frames(p.name, start).items()}
            low, high, w = _at(_BEND, f) if p.name == "placing" else (0.0, 0.0, 0.0)
            sway = self._sway * math.sin(math.tau * SWAY_HZ * t)
            points = self._skeleton(state, gait, step, hands=hands, bend=low + (high - low) * w,
                                    sway=sway)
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

    def _advance(self, name: str, s: _State, f: float, cover: float = 0.0) -> _State:
        """The state a fraction ``f`` through phase ``name`` started in ``s``.

        ``cover`` is how far a walking phase goes [m]. The hands' poses change
        at a command phase's end (:meth:`joints` moves them meanwhile).
        """
        if name == "standing_up":
            return replace(s, posture=s.posture + (1 - s.posture) * _smooth(f))
        if name == "sitting_down":
            # Turn to face the camera first, sit while walking the last steps back.
            target = round(s.heading / math.tau) * math.tau
            turn = _smooth(min(1.0, f / 0.6))
            return replace(s, dist=s.dist * (1 - _smooth(f)),
                           heading=s.heading + (target - s.heading) * turn,
                           posture=s.posture * (1 - _smooth(f)))
        if name == "walking_away":
            return replace(s, dist=s.dist + cover * f)
        if name == "walking_back":
            return replace(s, dist=s.dist - cover * f)
        if name == "turning":
            return replace(s, heading=s.heading + math.pi * _smooth(f))
        if name in _COMMAND and f >= 1.0:
            keys = _hand_frames(name, s)
            return replace(s, left=keys["left"][-1][1], right=keys["right"][-1][1])
        return s  # sitting, standing, pausing, absent, fallen; a command phase under way

    def _lying(self, s: _State) -> dict[str, Point]:
        """On the floor: the standing skeleton tipped forward about the feet."""
        upright = self._skeleton(replace(s, posture=1.0), 0.0, 0.0)
        fx, fz = math.sin(s.heading), -math.cos(s.heading)
        floor = -self.camera_height
        # Each joint as far along the floor as it was high (about 0.1 m up: the body's thickness).
        return {name: (x + (y - floor) * fx, floor + 0.1, z + (y - floor) * fz)
                for name, (x, y, z) in upright.items()}

    def _skeleton(self, s: _State, gait: float, step: float, *,
                  hands: dict[str, Blend] | None = None, bend: float = 0.0,
                  sway: float = 0.0) -> dict[str, Point]:
        """Joints in the camera frame for state ``s``; ``gait`` the stride's phase [rad].

        ``hands`` moves a hand between two poses (default: the poses of ``s``);
        ``bend`` leans the upper body forward (0 upright .. 1 reaching for the
        floor); ``sway`` shifts the hips and above to the person's left [m]
        (on their feet only: it fades out with the posture).
        """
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
        # Leaning forward turns the upper body about the hips.
        angle = bend * math.radians(mix(60.0, 90.0))
        cos, sin, pivot = math.cos(angle), math.sin(angle), hip_y + bob

        def upper(a: float, b: float, c: float) -> tuple[float, float, float]:
            return a * cos + (b - pivot) * sin, pivot + (b - pivot) * cos - a * sin, c

        (ta, tb, _), (na, nb, _) = local["torso"], local["neck"]
        arm = 0.186 * H  # the upper arm; the forearm to the palm as long
        for side, sign in (("left", 1.0), ("right", -1.0)):
            lead = -sign * swing / 2  # the arms swing opposite to the feet
            poses = {
                "rest": (mix(0.6 * thigh, lead),
                         mix(hip_y + 0.10, hip_y - 0.052 * H + bob + lead * lead / (4 * arm)),
                         sign * mix(0.13, 0.20)),
                "chest": upper(ta + 0.22, tb + 0.07 * H, sign * 0.10),
                "together": upper(ta + 0.28, tb + 0.05 * H, sign * 0.02),
                "paper": upper(ta + 0.40, tb + 0.07 * H, sign * 0.05),
                "floor": (mix(0.50, 0.55), mix(0.15, 0.30), sign * 0.12),
            }
            start, end, w = (hands or {}).get(side) or (getattr(s, side), getattr(s, side), 0.0)
            hand = tuple(a + (b - a) * w for a, b in zip(poses[start], poses[end]))
            shoulder = upper(na, nb - 0.012 * H, sign * 0.105 * H)
            local[f"{side}_shoulder"] = shoulder
            local[f"{side}_elbow"] = _elbow(shoulder, (hand[0], hand[1], hand[2]), arm, sign)
            local[f"{side}_hand"] = (hand[0], hand[1], hand[2])
        if bend:
            for name in ("head", "neck", "torso"):
                local[name] = upper(*local[name])
        if sway:
            for name in _UPPER:
                a, b, c = local[name]
                local[name] = (a, b, c + sway * p)
        return {name: (cx + a * fx + c * lx, b - self.camera_height, cz + a * fz + c * lz)
                for name, (a, b, c) in ((n, local[n]) for n in JOINTS)}
