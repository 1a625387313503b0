"""What the body tracker's joints show: the three-stage command and the Get Up & Go's grade.

Pure functions of joint samples (:data:`Sample`: a time and the joints of
:data:`hal.body.JOINTS`, or None when nobody was tracked). Everything is
measured from the person's own body (hips, shoulders, knees, feet), never
from where they are in the camera's view, and every signal is smoothed
over a fraction of a second so that the tracker's jitter (1-2 cm) does not
change a verdict.

The three-stage command (:func:`command_stages`, :func:`command_score`)
--------------------------------------------------------------------------

"Take this paper in your right hand, fold it in half and put it on the
floor": one point per stage done (the MMSE's scoring). A stage is seen when
its pose is held:

========== ============================================================ ========
stage      pose (relative to the hips; ``torso``: hips to neck)          held
========== ============================================================ ========
take_right the right hand raised alone: at least 0.4 torso above the      0.5 s
           hips and 10 cm in front of them, the left hand not raised
take_left  the same with the left hand                                   0.5 s
fold       both hands together (within 12 cm) in front of the body,       0.5 s
           at least 0.2 torso above the hips
floor      a hand 10 cm or more below the knees, within 35 cm of the       0.2 s
           feet's level, 15 cm or more in front of the hips
========== ============================================================ ========

The gait grade (:func:`gait_grade`)
-----------------------------------

Mathias, Nayak & Isaacs (1986) grade the Get Up & Go by eye, from 1
(normal) to 5 (severely abnormal: at risk of falling during the test),
looking for slowness, hesitancy and unsteadiness. CLARC estimates the grade
from five measures of the tracked walk; the clinician confirms or changes
it. The measures:

- *speed*: the course (``2 * walk_distance``) over the time spent walking
  (moving forward at more than half the walk's cruising speed and at least
  0.1 m/s); over the hips' own path instead when that is shorter than 3/4
  of the course (an unfinished walk, said in the reasons);
- *stops*: the times the hips stood still (under 0.1 m/s forward, not
  turning) for 1 s or more between the first and the last step; turning on
  the spot is not a stop, nor is standing still right before or after the
  half turn (a slow turn starts and ends slowly), before the first step or
  before sitting down;
- *sway*: the hips' side-to-side amplitude, across the walking direction of
  each straight leg of the walk (the line walked taken out), as
  ``sqrt(2) * rms`` (a swaying person's amplitude; 1 cm or less for a steady
  one under the tracker's jitter);
- *turn*: the half turn's duration, from the shoulders' and hips' heading:
  from 10 % to 90 % of the heading's change, divided by 0.8 (a steady turn
  reads its own duration);
- *rise*: getting up from the chair, the hips' climb from 10 % to 90 %,
  divided by 0.8 likewise.

Each abnormal measure adds to the grade (grade = 1 + points, at most 5);
some make it 5 outright:

======== ========== ============ =========== ========= =============================
measure  normal     +1           +2          +3        grade 5
======== ========== ============ =========== ========= =============================
speed    >= 0.8 m/s 0.6-0.8      0.4-0.6     < 0.4     < 0.2 m/s
stops    none       one          two                   three or more
sway     < 4 cm     4-8 cm       >= 8 cm               >= 15 cm
turn     < 2.5 s    2.5-4 s      >= 4 s
rise     < 2.5 s    >= 2.5 s
======== ========== ============ =========== ========= =============================

and a fall (the head within 50 cm of the feet's level for 0.5 s), or not
standing up or not walking at all, is grade 5. Why these numbers: 0.8 and
0.4 m/s are the community and household walking limits of Perry et al.
(1995, Stroke 26:982-989), and about 0.8 m/s is where Studenski et al.
(2011, JAMA 305:50-58) find survival at the median for age and sex; 0.6 m/s
splits the limited-community band. A stop of 1 s is a visible hesitation; a steady walk sways
the pelvis by a few centimetres, so 4 cm is the first that an observer would
call unsteady and 15 cm a stagger. A healthy older person turns half a turn
in about 2 s and rises in 1-2 s. The thresholds for stops, sway, turn and
rise are CLARC's estimate, not the paper's: the paper's observer judges by
eye, and so does the clinician who confirms the grade.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from hal.body import Point

__all__ = ["Gait", "SOURCE", "STAGES", "Sample", "command_score", "command_stages", "gait_grade"]

Sample = tuple[float, dict[str, Point] | None]
"""One reading of the tracker: its time and the joints, or None when nobody was tracked."""

STAGES = ("take_right", "take_left", "fold", "floor")
"""The stages :func:`command_stages` may see."""

SOURCE = ("Mathias S, Nayak USL, Isaacs B. Balance in elderly patients: the 'get-up and go' "
          "test. Arch Phys Med Rehabil 1986;67:387-389 (1 normal, 2 very slightly abnormal, "
          "3 mildly abnormal, 4 moderately abnormal, 5 severely abnormal). The grade is CLARC's "
          "estimate from the body tracker (speed, stops, sway, turning, rising; its thresholds "
          "are CLARC's, not the paper's): the clinician confirms or changes it.")
"""Where the grade comes from, as :attr:`Gait.source` says it."""

_SMOOTH_S = 0.25  # half-window [s] of the local fits that smooth the joints
_COMMAND_JOINTS = ("neck", "left_hip", "right_hip", "left_shoulder", "right_shoulder",
                   "left_hand", "right_hand", "left_knee", "right_knee", "left_foot", "right_foot")
_GAIT_JOINTS = ("head", "left_hip", "right_hip", "left_knee", "right_knee", "left_foot",
                "right_foot")

# The command's poses (see the module's table).
_RAISED = 0.4  # a raised hand: this many torso lengths above the hips
_IN_FRONT = 0.10  # [m] in front of the hips
_TOGETHER = 0.12  # [m] between the hands
_FOLD_UP = 0.2  # folding hands: this many torso lengths above the hips
_BELOW_KNEES = 0.10  # [m]
_NEAR_FEET = 0.35  # [m]
_FLOOR_FRONT = 0.15  # [m]
_HOLD_S = {"take_right": 0.5, "take_left": 0.5, "fold": 0.5, "floor": 0.2}

# The gait's measures.
_UPRIGHT = 0.6  # on one's feet: the thighs' slope (0 level, 1 vertical) above this
_SEATED = 0.3  # seated: below this
_FALLEN_HEAD = 0.5  # [m] a head this close to the feet's level: on the floor
_FALLEN_S = 0.5
_TURNING = 0.3  # [rad/s] turning: the heading changes faster than this (17 degrees/s)
_TURNING_S = 0.5  # ... for this long at least
_RATE_S = 0.5  # half-window [s] of the heading's rate (the jitter turns a shorter one into turns)
_SPEED_S = 0.4  # half-window [s] of the hips' speed
_HALF_TURN = math.radians(120)  # the smallest heading change taken for the half turn
_STILL = 0.1  # [m/s] standing still: slower than this
_STOP_S = 1.0  # a stop lasts this long at least
_STEADY_LEG_S = 1.0  # a leg of the walk this long at least measures sway
_WHOLE_COURSE = 0.75  # a walk with a shorter hips' path than this share of the course: unfinished


@dataclass(frozen=True)
class Gait:
    """The Get Up & Go's observational grade, as estimated from the tracker.

    Attributes:
        grade: 1 (normal) to 5 (severely abnormal), Mathias et al. 1986.
        speed_m_s: walking speed [m/s]; None when no walking was seen.
        stops: how many times the person stopped walking (1 s or more).
        sway_m: the side-to-side sway's amplitude [m] (to each side).
        turn_s: how long the half turn took [s]; None when none was seen.
        rise_s: how long rising from the chair took [s]; None when not seen.
        reasons: one sentence per measure, what it was and how it was judged.
        source: the grade's reference, and that CLARC estimated it.
    """

    grade: int
    speed_m_s: float | None
    stops: int
    sway_m: float
    turn_s: float | None
    rise_s: float | None
    reasons: tuple[str, ...]
    source: str = SOURCE

    def __post_init__(self) -> None:
        if self.grade not in (1, 2, 3, 4, 5):
            raise ValueError(f"a Get Up & Go grade is 1 to 5, got {self.grade!r}")


# ------------------------------------------------------------------ signals --

def _tracked(samples: Sequence[Sample], needed: Sequence[str], optional: Sequence[str] = ()
             ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The times of the samples with every ``needed`` joint, in time order, and the joints (n, 3).

    An ``optional`` joint is there too when every one of those samples has it.
    """
    rows = sorted(((float(t), j) for t, j in samples
                   if j is not None and all(n in j for n in needed)), key=lambda r: r[0])
    t = np.array([r[0] for r in rows], dtype=float)
    names = [*needed, *(n for n in optional if all(n in r[1] for r in rows))]
    joints = {n: np.array([r[1][n] for r in rows], dtype=float).reshape(len(rows), 3)
              for n in names}
    return t, joints


def _fit(t: np.ndarray, x: np.ndarray, half: float = _SMOOTH_S) -> tuple[np.ndarray, np.ndarray]:
    """A local straight-line fit of ``x`` (n, ...) over ``t +- half``: level and slope at each t.

    Smooths the tracker's jitter and differentiates it, whatever the sampling
    (uneven, with gaps). A window with a single sample keeps its value, slope 0.
    """
    shape = x.shape
    x2 = x.reshape(len(t), -1)
    tt = t - t[0]
    lo = np.searchsorted(tt, tt - half - 1e-9, side="left")
    hi = np.searchsorted(tt, tt + half + 1e-9, side="right")

    def window(v: np.ndarray) -> np.ndarray:
        c = np.concatenate([np.zeros((1,) + v.shape[1:]), np.cumsum(v, axis=0)])
        return c[hi] - c[lo]

    n = (hi - lo).astype(float)
    mt = window(tt) / n
    var = window(tt * tt) / n - mt * mt
    mx = window(x2) / n[:, None]
    cov = window(tt[:, None] * x2) / n[:, None] - mt[:, None] * mx
    ok = var > 1e-9
    slope = np.where(ok[:, None], cov / np.where(ok, var, 1.0)[:, None], 0.0)
    level = mx + slope * (tt - mt)[:, None]
    return level.reshape(shape), slope.reshape(shape)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """The (first, last) indices of each run of True in ``mask``."""
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return list(zip(starts.tolist(), ends.tolist()))


def _step(t: np.ndarray) -> float:
    """The typical time between two samples [s]."""
    return float(np.median(np.diff(t))) if len(t) > 1 else 0.0


def _stretches(t: np.ndarray, mask: np.ndarray) -> list[tuple[int, int, float]]:
    """The runs of True in ``mask`` as (first, last, seconds), each sample standing for its interval.

    A gap in the samples (more than twice the usual interval: nobody
    tracked) ends a run: what was not seen did not hold.
    """
    dt = _step(t)
    gaps = np.flatnonzero(np.diff(t) > 2 * dt + 1e-9)
    out = []
    for i, k in _runs(mask):
        for g in gaps[(gaps >= i) & (gaps < k)].tolist() + [k]:
            out.append((i, g, float(t[g] - t[i] + dt)))
            i = g + 1
    return out


def _held(t: np.ndarray, mask: np.ndarray, seconds: float) -> float | None:
    """When ``mask`` first holds for ``seconds``, or None."""
    return next((float(t[i]) for i, _, s in _stretches(t, mask) if s >= seconds - 1e-9), None)


def _crossings(t: np.ndarray, x: np.ndarray, level: float, up: bool) -> np.ndarray:
    """The times ``x`` crosses ``level`` (upward or downward), interpolated between samples."""
    a, b = x[:-1], x[1:]
    k = np.flatnonzero((a <= level) & (b > level) if up else (a >= level) & (b < level))
    return t[k] + (level - a[k]) / (b[k] - a[k]) * (t[k + 1] - t[k])


def _sustained(t: np.ndarray, mask: np.ndarray, seconds: float) -> np.ndarray:
    """``mask`` without its runs shorter than ``seconds``."""
    out = np.zeros(len(t), dtype=bool)
    for i, k, s in _stretches(t, mask):
        out[i:k + 1] = s >= seconds - 1e-9
    return out


def _horizontal(v: np.ndarray) -> np.ndarray:
    """Unit vectors of ``v`` (n, 3) in the floor's plane (x, z)."""
    h = np.stack([v[:, 0], v[:, 2]], axis=1)
    return h / np.maximum(np.linalg.norm(h, axis=1, keepdims=True), 1e-9)


# ------------------------------------------------------ the three-stage command --

def command_stages(samples: Sequence[Sample]) -> list[str]:
    """The stages of the three-stage command seen in ``samples``, in the order done.

    Each of :data:`STAGES` at most once, when its pose (the module's table)
    has been held long enough; ordered by when it began. Samples without the
    hands (nobody tracked, or a tracker without arms) are left out.

    Args:
        samples: the joints while the person does the command (seated or standing).

    Returns:
        The stages seen: ``[]`` for a person who did nothing.
    """
    t, j = _tracked(samples, _COMMAND_JOINTS)
    if len(t) == 0:
        return []
    hips = (j["left_hip"] + j["right_hip"]) / 2
    left = _horizontal(j["left_shoulder"] - j["right_shoulder"] + j["left_hip"] - j["right_hip"])
    forward = np.stack([-left[:, 1], left[:, 0]], axis=1)
    # Seated, the knees are in front: they tell forward whatever the tracker's handedness.
    knees = _plane((j["left_knee"] + j["right_knee"]) / 2 - hips, forward)
    clear = knees[np.abs(knees) > 0.15]
    if len(clear) and np.median(clear) < 0:
        forward = -forward
    torso = float(np.median(np.linalg.norm(j["neck"] - hips, axis=1)))
    hand = {side: _fit(t, j[f"{side}_hand"])[0] for side in ("left", "right")}
    front = {side: _fit(t, _plane(j[f"{side}_hand"] - hips, forward))[0] for side in hand}
    up = {side: _fit(t, j[f"{side}_hand"][:, 1] - hips[:, 1])[0] for side in hand}
    knee_y = _fit(t, np.minimum(j["left_knee"][:, 1], j["right_knee"][:, 1]))[0]
    feet_y = _fit(t, np.minimum(j["left_foot"][:, 1], j["right_foot"][:, 1]))[0]

    raised = {s: (up[s] >= _RAISED * torso) & (front[s] >= _IN_FRONT) for s in hand}
    apart = np.linalg.norm(hand["left"] - hand["right"], axis=1)
    poses = {
        "take_right": raised["right"] & ~raised["left"],
        "take_left": raised["left"] & ~raised["right"],
        "fold": (apart < _TOGETHER) & (np.minimum(up["left"], up["right"]) >= _FOLD_UP * torso)
        & (np.minimum(front["left"], front["right"]) >= _IN_FRONT),
        "floor": np.zeros(len(t), dtype=bool),
    }
    for s in hand:
        y = hand[s][:, 1]
        poses["floor"] |= ((y <= knee_y - _BELOW_KNEES) & (y - feet_y <= _NEAR_FEET)
                           & (front[s] >= _FLOOR_FRONT))
    seen = [(when, stage) for stage in STAGES
            if (when := _held(t, poses[stage], _HOLD_S[stage])) is not None]
    return [stage for _, stage in sorted(seen, key=lambda w: w[0])]


def _plane(v: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """The component of ``v`` (n, 3) along the floor-plane ``direction`` (n, 2)."""
    return v[:, 0] * direction[:, 0] + v[:, 2] * direction[:, 1]


def command_score(stages: Sequence[str]) -> int:
    """The three-stage command's score: 1 point each for a right-hand take, a fold, the floor.

    Taking the paper with the left hand earns no point for the first stage;
    folding and putting it on the floor count whichever hand did them.

    >>> command_score(["take_right", "fold", "floor"])
    3
    >>> command_score(["take_left", "fold", "floor"]), command_score(["fold"]), command_score([])
    (2, 1, 0)
    """
    unknown = set(stages) - set(STAGES)
    if unknown:
        raise ValueError(f"unknown stages {sorted(unknown)} (known: {', '.join(STAGES)})")
    return sum(stage in stages for stage in ("take_right", "fold", "floor"))


# ---------------------------------------------------------------- the gait --

def gait_grade(samples: Sequence[Sample], *, walk_distance: float = 3.0) -> Gait:
    """Estimate the Get Up & Go's 1-5 grade (Mathias et al. 1986) from the whole test's joints.

    The samples should cover the test: seated, up, the walk out, the half
    turn, the walk back, seated again (the measures and thresholds are in
    the module's docstring).

    Args:
        samples: the joints through the test, 10 per second or so.
        walk_distance: how far the person walks before turning [m].

    Returns:
        The grade, its measures and the reasons, for the clinician to confirm.

    Raises:
        ValueError: when fewer than 3 samples have the joints needed, or
            ``walk_distance`` is not positive.
    """
    if not walk_distance > 0:
        raise ValueError(f"walk_distance is how far the course goes out [m], more than 0; "
                         f"got {walk_distance}")
    t, j = _tracked(samples, _GAIT_JOINTS, ("left_shoulder", "right_shoulder"))
    if len(t) < 3:
        raise ValueError(f"{len(t)} samples with the hips, knees, feet and head tracked: too "
                         f"few to grade a walk (give the whole test, about 10 samples a second)")
    hips = (j["left_hip"] + j["right_hip"]) / 2
    feet_y = np.minimum(j["left_foot"][:, 1], j["right_foot"][:, 1])
    knees = (j["left_knee"] + j["right_knee"]) / 2
    thigh = hips - knees
    upright = _fit(t, thigh[:, 1] / np.maximum(np.linalg.norm(thigh, axis=1), 1e-9))[0]
    height = _fit(t, hips[:, 1] - feet_y)[0]
    fallen = _held(t, _fit(t, j["head"][:, 1] - feet_y)[0] < _FALLEN_HEAD, _FALLEN_S) is not None

    up = _runs(upright > _UPRIGHT)
    if not up:
        reasons = ("lay on the floor: a fall",) if fallen else ("did not stand up",)
        return Gait(5, None, 0, 0.0, None, None, reasons)
    first, last = max(up, key=lambda r: t[r[1]] - t[r[0]])

    rise_s, walk_from, walk_to = _rise(t, height, upright, first, last)
    heading, turn_rate = _heading(t, j)
    turning = _sustained(t, np.abs(turn_rate) >= _TURNING, _TURNING_S)
    turn = _half_turn(t, heading, turning, first, last)
    turn_s = None if turn is None else turn[2]

    # Speed along the way the person faces: their sway across it is not walking.
    velocity = _fit(t, hips, half=_SPEED_S)[1]
    facing = np.stack([-np.sin(heading), np.cos(heading)], axis=1)
    speed_fwd = np.abs(velocity[:, 0] * facing[:, 0] + velocity[:, 2] * facing[:, 1])
    up_now = (t >= walk_from) & (t <= walk_to)
    speed, stops, path = _walking(t, hips, speed_fwd, up_now, turning, turn, walk_distance)
    walk = up_now & ~turning
    sway = _sway(t, hips, heading, walk, turn)
    gait = _graded(speed, stops, sway, turn_s, rise_s, fallen)
    if speed is not None and path < _WHOLE_COURSE * 2 * walk_distance:
        return replace(gait, reasons=gait.reasons + (
            f"walked {path:.1f} m of the {2 * walk_distance:g} m course",))
    return gait


def _rise(t: np.ndarray, height: np.ndarray, upright: np.ndarray, first: int, last: int
          ) -> tuple[float | None, float, float]:
    """Rising's duration [s], and when the person was up: from the end of rising to starting to sit.

    ``first..last`` is the stretch on their feet; ``height`` the hips' above
    the feet. The seat's height is the median of the seated samples before
    the stretch (or else after it), the standing one the stretch's median.
    Up: above 90 % of the way from the one to the other.
    """
    standing = float(np.median(height[first:last + 1]))
    before = np.flatnonzero(upright[:first] < _SEATED)
    after = last + 1 + np.flatnonzero(upright[last + 1:] < _SEATED)
    seated = before if len(before) else after
    seat = float(np.median(height[seated])) if len(seated) else standing
    if standing - seat < 0.1:
        return None, float(t[first]), float(t[last])
    low, high = seat + 0.1 * (standing - seat), seat + 0.9 * (standing - seat)
    rise_s, walk_from, walk_to = None, float(t[first]), float(t[last])
    below = np.flatnonzero(height[:first] <= low)
    if len(below):  # the rise: from the last sample seated low to the first one up high
        s = int(below[-1])
        ups = _crossings(t[s:last + 1], height[s:last + 1], high, up=True)
        starts = _crossings(t[s:s + 2], height[s:s + 2], low, up=True)
        if len(ups) and len(starts):
            walk_from = float(ups[0])
            rise_s = (walk_from - float(starts[0])) / 0.8
    low_after = last + 1 + np.flatnonzero(height[last + 1:] <= low)
    if len(low_after):  # sitting down: the last time the hips were high before the seat
        e = int(low_after[0])
        downs = _crossings(t[first:e + 1], height[first:e + 1], high, up=False)
        if len(downs):
            walk_to = float(downs[-1])
    return rise_s, walk_from, walk_to


def _heading(t: np.ndarray, j: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Which way the person faces [rad, unwrapped] and how fast that changes [rad/s], smoothed.

    The angle of the person's left in the floor's plane, from the hips'
    left-right line and the shoulders' when the samples have them.
    """
    across = j["left_hip"] - j["right_hip"]
    if "left_shoulder" in j and "right_shoulder" in j:
        across = across + j["left_shoulder"] - j["right_shoulder"]
    left = _horizontal(across)
    angle = np.unwrap(np.arctan2(left[:, 1], left[:, 0]))
    return _fit(t, angle)[0], _fit(t, angle, half=_RATE_S)[1]


def _half_turn(t: np.ndarray, heading: np.ndarray, turning: np.ndarray, first: int, last: int
               ) -> tuple[float, float, float] | None:
    """The half turn on one's feet: (start, end, duration [s]) or None.

    The first stretch of turning (pauses under 0.3 s joined) whose heading
    changes by 120 degrees or more; its duration from 10 % to 90 % of the
    change, over 0.8.
    """
    dt = _step(t)
    blocks: list[list[int]] = []
    for i, k in _runs(turning[first:last + 1]):
        i, k = i + first, k + first
        if blocks and t[i] - t[blocks[-1][1]] <= 0.3 + dt:
            blocks[-1][1] = k
        else:
            blocks.append([i, k])
    for i, k in blocks:
        lo = int(np.searchsorted(t, t[i] - 0.5))
        hi = min(int(np.searchsorted(t, t[k] + 0.5, side="right")) - 1, len(t) - 1)
        change = heading[hi] - heading[lo]
        if abs(change) < _HALF_TURN:
            continue
        sign = 1.0 if change > 0 else -1.0
        h = sign * (heading[lo:hi + 1] - heading[lo])
        start = _crossings(t[lo:hi + 1], h, 0.1 * abs(change), up=True)
        end = _crossings(t[lo:hi + 1], h, 0.9 * abs(change), up=True)
        if len(start) and len(end) and end[0] > start[0]:
            return float(t[i]), float(t[k]), float(end[0] - start[0]) / 0.8
    return None


def _walking(t: np.ndarray, hips: np.ndarray, speed: np.ndarray, up: np.ndarray,
             turning: np.ndarray, turn: tuple[float, float, float] | None, walk_distance: float
             ) -> tuple[float | None, int, float]:
    """The walking speed [m/s], the number of stops and the hips' path [m], from the forward speed.

    ``up``: the samples on one's feet. Walking: faster than half the cruising
    speed (the median of the samples faster than :data:`_STILL`, not
    turning): the smoothing blurs starts and stops symmetrically about that
    level, so it does not stretch the walking time (turning on the spot is
    slow: not walking). The speed is the course (``2 * walk_distance``) over
    the walking time, or the hips' path over it when that path is shorter
    than :data:`_WHOLE_COURSE` of the course (the walk was not finished).
    Where the person reappears after a gap in the tracking says whether they
    walked meanwhile (the hips moved at walking speed across it). A
    stop: a stretch between the first and the last step, neither walking
    nor turning, lasting :data:`_STOP_S` or more, in which the hips stood
    still; one that runs into the half ``turn`` is part of it (a slow turn
    starts and ends turning slowly).
    """
    walk = up & ~turning
    moving_any = walk & (speed >= _STILL)
    if not moving_any.any():
        return None, 0, 0.0
    cruise = float(np.median(speed[moving_any]))
    walking = max(_STILL, cruise / 2)
    moving = up & (speed >= walking)
    interval = np.diff(t, append=t[-1] + _step(t))  # a sample stands for the time to the next
    gap = interval > 2 * _step(t) + 1e-9
    share = np.where(gap, 0.0, interval)
    walking_s = float(share[moving].sum())
    path = float((speed * share)[moving].sum())
    for i in np.flatnonzero(gap & up & np.roll(up, -1)).tolist():
        across = math.dist(hips[i, [0, 2]], hips[i + 1, [0, 2]])
        if across >= walking * interval[i]:
            walking_s, path = walking_s + float(interval[i]), path + across
    idx = np.flatnonzero(moving)
    between = np.zeros(len(t), dtype=bool)
    between[idx[0]:idx[-1] + 1] = True
    near = 1.5 * _step(t)

    def into_turn(i: int, k: int) -> bool:
        return turn is not None and t[i] <= turn[1] + near and t[k] >= turn[0] - near

    stops = sum(1 for i, k, s in _stretches(t, between & walk & ~moving)
                if s >= _STOP_S - 1e-9 and speed[i:k + 1].min() < _STILL
                and not into_turn(i, k))
    course = 2 * walk_distance if path >= _WHOLE_COURSE * 2 * walk_distance else path
    return (course / walking_s if walking_s > 0 else None), stops, path


def _sway(t: np.ndarray, hips: np.ndarray, heading: np.ndarray, walk: np.ndarray,
          turn: tuple[float, float, float] | None) -> float:
    """The hips' side-to-side amplitude [m] across the walking direction, the line walked taken out.

    Each straight leg (before and after the half turn, turning left out) is
    fitted with a line; the amplitude is ``sqrt(2)`` times the residuals' rms.
    """
    pos = _fit(t, hips, half=0.15)[0]
    legs = [walk] if turn is None else [walk & (t < turn[0] - 0.3), walk & (t > turn[1] + 0.3)]
    residuals: list[np.ndarray] = []
    for leg in legs:
        if not leg.any():
            continue
        straight = leg & (np.abs(heading - np.median(heading[leg])) < math.radians(20))
        if t[straight].size < 3 or t[straight][-1] - t[straight][0] < _STEADY_LEG_S:
            continue
        a = float(np.median(heading[straight]))
        left, ahead = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
        plane = pos[straight][:, [0, 2]]
        across, along = plane @ left, plane @ ahead
        if np.ptp(along) > 0.3:  # walking: take the line walked out
            coef = np.polyfit(along, across, 1)
            across = across - np.polyval(coef, along)
        else:
            across = across - across.mean()
        residuals.append(across)
    if not residuals:
        return 0.0
    r = np.concatenate(residuals)
    return float(math.sqrt(2 * np.mean(r * r)))


def _graded(speed: float | None, stops: int, sway: float, turn_s: float | None,
            rise_s: float | None, fallen: bool) -> Gait:
    """The grade from the measures (the module's table), with a sentence for each."""
    points, severe, reasons = 0, fallen, []
    if speed is None:
        reasons.append("no walking seen")
        severe = True
    else:
        extra, word = ((0, "normal") if speed >= 0.8 else (1, "slightly slow") if speed >= 0.6
                       else (2, "slow") if speed >= 0.4 else (3, "very slow"))
        points += extra
        severe |= speed < 0.2
        reasons.append(f"walked at {speed:.2f} m/s ({word})")
    points += min(stops, 2)
    severe |= stops >= 3
    reasons.append({0: "did not stop", 1: "stopped once", 2: "stopped twice"}.get(
        stops, f"stopped {stops} times"))
    extra, word = ((0, "steady") if sway < 0.04 else (1, "unsteady") if sway < 0.08
                   else (2, "very unsteady"))
    points += extra
    severe |= sway >= 0.15
    reasons.append(f"swayed {100 * sway:.0f} cm to each side ({word})")
    if turn_s is None:
        reasons.append("no half turn seen")
    else:
        extra, word = ((0, "normal") if turn_s < 2.5 else (1, "slow") if turn_s < 4.0
                       else (2, "very slow"))
        points += extra
        reasons.append(f"turned in {turn_s:.1f} s ({word})")
    if rise_s is None:
        reasons.append("rising from the chair not seen")
    else:
        extra, word = (0, "normal") if rise_s < 2.5 else (1, "slow")
        points += extra
        reasons.append(f"rose in {rise_s:.1f} s ({word})")
    if fallen:
        reasons.insert(0, "lay on the floor: a fall")
    grade = 5 if severe else min(5, 1 + points)
    return Gait(grade, speed, stops, sway, turn_s, rise_s, tuple(reasons))
