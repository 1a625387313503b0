"""The body tracker's joints read: the three-stage command's stages and the Get Up & Go's grade,
from the simulated tracker playing scripts in virtual time."""

from __future__ import annotations

import math
from typing import Any

import pytest

from clarc.agents.motion import (SOURCE, Gait, Sample, command_score, command_stages,
                                 gait_grade)
from clarc.session.scenario import WALK
from hal.body import SimBodyTracker
from hal.clock import VirtualClock

SEEDS = [1, 2, 3, 4]


def watch(script: list, *, period: float = 0.1, sway: float = 0.0, **options: Any
          ) -> list[Sample]:
    """The joints every ``period`` s of clock time while the tracker plays ``script``."""
    clock = VirtualClock()
    body = SimBodyTracker(clock=clock, **options)
    end = body.play(script, sway=sway)[-1].end
    samples: list[Sample] = []
    for k in range(int(round(end / period)) + 1):
        clock.set(k * period)
        samples.append((clock.now(), body.joints()))
    return samples


def command(*phases: str) -> list:
    """A seated patient doing ``phases`` of the command, as the simulated patient plays them."""
    seconds = {"taking_right": 2.5, "taking_left": 2.5, "folding": 2.5, "placing": 3.0}
    return [("sitting", 1.0)] + [(p, seconds[p]) for p in phases] + [("sitting", 2.0)]


def walk(total: float) -> list:
    """The scenario's timed walk of ``total`` seconds (its WALK shares), then seated."""
    return [(p, total * f) for p, f in WALK] + [("sitting", 1.0)]


def turned(samples: list[Sample], angle: float, *, mirrored: bool = False) -> list[Sample]:
    """The samples seen from elsewhere: turned about the vertical, moved, maybe mirrored."""
    c, s, m = math.cos(angle), math.sin(angle), -1.0 if mirrored else 1.0
    return [(t, None if j is None else
             {k: (m * (x * c + z * s) + 0.4, y + 0.3, -x * s + z * c + 1.0)
              for k, (x, y, z) in j.items()}) for t, j in samples]


FULL = command("taking_right", "folding", "placing")
BRISK = [("sitting", 1.0), ("standing_up", 1.0), ("walking_away", 3.0), ("turning", 1.0),
         ("walking_back", 3.0), ("sitting_down", 1.5), ("sitting", 1.0)]
SLOW = [("sitting", 1.0), ("standing_up", 3.0), ("walking_away", 4.0), ("pausing", 2.0),
        ("walking_away", 4.0), ("turning", 3.0), ("walking_back", 4.0), ("pausing", 2.0),
        ("walking_back", 4.0), ("sitting_down", 4.0), ("sitting", 1.0)]


# The three-stage command.

@pytest.mark.parametrize("period", [0.1, 0.2])
def test_the_whole_command_is_seen_in_order_and_scores_3(period: float) -> None:
    stages = command_stages(watch(FULL, period=period))
    assert stages == ["take_right", "fold", "floor"]
    assert command_score(stages) == 3


def test_a_left_hand_take_earns_no_point_for_the_first_stage() -> None:
    stages = command_stages(watch(command("taking_left", "folding", "placing")))
    assert stages == ["take_left", "fold", "floor"]
    assert command_score(stages) == 2


@pytest.mark.parametrize("phases, stages, score", [
    (("folding",), ["fold"], 1),
    (("placing",), ["floor"], 1),
    (("taking_right", "placing"), ["take_right", "floor"], 2),
    (("folding", "taking_right"), ["fold", "take_right"], 2),
    ((), [], 0),
])
def test_part_of_the_command(phases: tuple, stages: list, score: int) -> None:
    seen = command_stages(watch(command(*phases)))
    assert seen == stages and command_score(seen) == score


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("noise", [0.015, 0.02])
def test_the_verdicts_hold_under_the_trackers_jitter(seed: int, noise: float) -> None:
    for phases, stages in ((("taking_right", "folding", "placing"), ["take_right", "fold", "floor"]),
                           (("taking_left", "folding", "placing"), ["take_left", "fold", "floor"]),
                           (("folding",), ["fold"]), ((), [])):
        samples = watch(command(*phases), period=0.2, noise=noise, seed=seed)
        assert command_stages(samples) == stages, (phases, seed)


@pytest.mark.parametrize("angle, mirrored", [(0.0, False), (1.2, False), (2.5, True)])
def test_the_command_is_judged_from_the_body_not_from_where_it_is(angle: float,
                                                                   mirrored: bool) -> None:
    samples = watch(FULL, chair_x=-0.8, chair_distance=2.5, height=1.5, noise=0.015, seed=7)
    assert command_stages(turned(samples, angle, mirrored=mirrored)) == ["take_right", "fold", "floor"]


def test_the_command_standing_and_the_tracker_losing_the_person() -> None:
    standing = [("sitting", 0.5), ("standing_up", 1.5), ("standing", 1.0), ("taking_left", 2.5),
                ("folding", 2.5), ("placing", 3.0), ("standing", 1.0)]
    assert command_stages(watch(standing, noise=0.015)) == ["take_left", "fold", "floor"]
    lost = [(t, None if 1.5 < t < 4.0 else j) for t, j in watch(FULL)]  # the take unseen
    assert command_stages(lost) == ["fold", "floor"]
    assert command_stages([]) == [] and command_stages([(0.0, None)]) == []


def test_walking_sitting_down_or_falling_is_no_part_of_the_command() -> None:
    assert command_stages(watch(walk(12.0), noise=0.02)) == []
    assert command_stages(watch(SLOW, sway=0.1, noise=0.02)) == []
    assert command_stages(watch([("sitting", 1.0), ("fallen", 4.0)])) == []


def test_a_score_needs_known_stages() -> None:
    assert command_score([]) == 0 and command_score(["take_left", "take_right"]) == 1
    with pytest.raises(ValueError, match="unknown stages"):
        command_score(["take_right", "crumple"])


# The gait's grade.

def test_a_brisk_walk_is_normal() -> None:
    gait = gait_grade(watch(BRISK))
    assert gait.grade == 1
    assert gait.speed_m_s == pytest.approx(1.0, abs=0.05)
    assert gait.stops == 0 and gait.sway_m < 0.01
    assert gait.turn_s == pytest.approx(0.8, abs=0.2) and gait.rise_s == pytest.approx(0.8, abs=0.2)
    assert gait.reasons[0] == "walked at 0.98 m/s (normal)" and "did not stop" in gait.reasons
    assert gait.source == SOURCE and "Mathias" in SOURCE and "clinician" in SOURCE


@pytest.mark.parametrize("seed", [0, *SEEDS])
def test_the_scenarios_default_walk_grades_1_or_2(seed: int) -> None:
    gait = gait_grade(watch(walk(12.0), noise=0.015 if seed else 0.0, seed=seed))
    assert gait.grade <= 2
    assert gait.speed_m_s == pytest.approx(6.0 / (12.0 * (0.30 + 0.28)), rel=0.08)
    assert gait.stops == 0 and gait.sway_m < 0.02


@pytest.mark.parametrize("seed", [0, *SEEDS])
def test_a_slow_walk_with_two_stops_and_sway_is_severely_abnormal(seed: int) -> None:
    gait = gait_grade(watch(SLOW, sway=0.1, noise=0.015 if seed else 0.0, seed=seed))
    assert gait.grade >= 4
    assert gait.stops == 2 and "stopped twice" in gait.reasons
    assert gait.sway_m == pytest.approx(0.1, abs=0.015)
    assert gait.speed_m_s is not None and gait.speed_m_s < 0.4


@pytest.mark.parametrize("seed", [0, *SEEDS])
def test_a_slow_but_steady_walk_is_mildly_to_moderately_abnormal(seed: int) -> None:
    gait = gait_grade(watch(walk(25.0), noise=0.015 if seed else 0.0, seed=seed))
    assert gait.grade in (3, 4)
    assert gait.stops == 0 and gait.sway_m < 0.02
    assert gait.speed_m_s == pytest.approx(6.0 / (25.0 * 0.58), rel=0.08)


@pytest.mark.parametrize("pauses, sway", [(1, 0.0), (2, 0.05), (3, 0.0), (0, 0.06)])
def test_stops_and_sway_are_counted(pauses: int, sway: float) -> None:
    script = [("sitting", 1.0), ("standing_up", 1.5)]
    for k in range(pauses + 1):  # the walk out cut by the pauses, 1.5 s each
        script += [("walking_away", 4.0 / (pauses + 1))] + ([("pausing", 1.5)] if k < pauses else [])
    script += [("turning", 1.5), ("walking_back", 4.0), ("sitting_down", 2.0), ("sitting", 1.0)]
    gait = gait_grade(watch(script, sway=sway, noise=0.015, seed=5))
    assert gait.stops == pauses
    assert gait.sway_m == pytest.approx(sway, abs=0.012)
    if pauses >= 3:
        assert gait.grade == 5 and "stopped 3 times" in gait.reasons
    if sway:
        assert f"swayed {100 * gait.sway_m:.0f} cm to each side (unsteady)" in gait.reasons


def test_a_stop_is_not_the_turn_nor_the_hesitation_before_walking() -> None:
    slow_turn = [("sitting", 1.0), ("standing_up", 1.5), ("standing", 2.0), ("walking_away", 4.0),
                 ("turning", 8.0), ("walking_back", 4.0), ("sitting_down", 2.0), ("sitting", 1.0)]
    gait = gait_grade(watch(slow_turn, noise=0.015, seed=2))
    assert gait.stops == 0
    assert gait.turn_s is not None and gait.turn_s >= 3.5
    assert next(r for r in gait.reasons if r.startswith("turned in")).endswith(
        ("(slow)", "(very slow)"))
    assert gait.grade >= 2


def test_a_slow_rise_adds_to_the_grade() -> None:
    script = [("sitting", 1.0), ("standing_up", 5.0)] + BRISK[2:]
    gait = gait_grade(watch(script))
    assert gait.rise_s is not None and gait.rise_s > 3.0
    assert gait.grade == 2 and any(r.startswith("rose in") and r.endswith("(slow)")
                                   for r in gait.reasons)


def test_the_gait_is_judged_from_the_body_not_from_where_it_is() -> None:
    samples = watch(SLOW, sway=0.1, noise=0.015, seed=3, chair_x=0.6, chair_distance=5.0)
    here = gait_grade(samples)
    for angle, mirrored in ((1.0, False), (2.2, True)):
        there = gait_grade(turned(samples, angle, mirrored=mirrored))
        assert (there.grade, there.stops) == (here.grade, here.stops)
        assert there.speed_m_s == pytest.approx(here.speed_m_s, rel=0.02)
        assert there.sway_m == pytest.approx(here.sway_m, abs=0.005)


def test_a_fall_or_not_standing_up_is_grade_5() -> None:
    fall = gait_grade(watch([("sitting", 1.0), ("standing_up", 1.5), ("walking_away", 2.0),
                             ("fallen", 5.0)]))
    assert fall.grade == 5 and fall.reasons[0] == "lay on the floor: a fall"
    assert any("of the 6 m course" in r for r in fall.reasons)  # the walk was not finished
    seated = gait_grade(watch([("sitting", 10.0)]))
    assert seated.grade == 5 and seated.reasons == ("did not stand up",) and seated.speed_m_s is None


def test_tracking_gaps_and_unsorted_samples() -> None:
    samples = watch(walk(25.0), noise=0.015)
    whole = gait_grade(samples)
    gappy = gait_grade(list(reversed([(t, None if 3.5 < t < 7.0 else j) for t, j in samples])))
    assert (gappy.grade, gappy.stops) == (whole.grade, whole.stops)
    assert gappy.speed_m_s == pytest.approx(whole.speed_m_s, rel=0.05)
    with pytest.raises(ValueError, match="too few"):
        gait_grade(samples[:2])
    with pytest.raises(ValueError, match="walk_distance"):
        gait_grade(samples, walk_distance=0.0)


def test_a_grade_is_1_to_5() -> None:
    with pytest.raises(ValueError, match="1 to 5"):
        Gait(6, None, 0, 0.0, None, None, ())
