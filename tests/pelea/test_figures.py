"""The copy of the intersecting pentagons, scored as Folstein's MMSE scores it."""

from __future__ import annotations

import doctest
import math
from collections.abc import Sequence

import cv2
import numpy as np
import pytest

import clarc.pelea.figures
from clarc.pelea.figures import Figure, score_pentagons, score_strokes
from hal.drawing import Stroke, render_strokes, sim_strokes
from hal.pictures import draw_picture, pentagon_pair

CORRECT = "two five-sided figures intersecting in a four-sided figure"


def check(figure: Figure, score: int, pentagons: int | None = None,
          overlap: int | None | str = "any", reason: str | None = None) -> None:
    """One verdict: its score, and (when given) its pentagons, overlap's sides, reason's words."""
    assert figure.score == score, figure
    if pentagons is not None:
        assert figure.pentagons == pentagons, figure
    if overlap != "any":
        assert figure.intersection_sides == overlap, figure
    if reason is not None:
        assert reason in figure.reason, figure


# -- what the simulated patient draws -------------------------------------------------

@pytest.mark.parametrize("kind", ["pentagons", "tremor"])
def test_a_correct_copy_scores_1_whatever_the_hand(kind: str) -> None:
    for seed in range(30):
        check(score_strokes(sim_strokes(kind, seed=seed)), 1, 2, 4, CORRECT)


@pytest.mark.parametrize("kind, pentagons, overlap, reason", [
    ("one_pentagon", 1, None, "one five-sided figure only"),
    ("apart", 2, None, "two five-sided figures, but they do not intersect"),
    ("squares", 0, 4, "the intersecting figures have 4 and 4 sides, not five each"),
    ("nothing", 0, None, "nothing was drawn"),
])
def test_a_wrong_copy_scores_0_and_says_why(kind: str, pentagons: int, overlap: int | None,
                                            reason: str) -> None:
    for seed in range(10):
        check(score_strokes(sim_strokes(kind, seed=seed)), 0, pentagons, overlap, reason)


def test_a_scribble_scores_0_with_no_pentagon() -> None:
    for seed in range(10):
        check(score_strokes(sim_strokes("scribble", seed=seed)), 0, 0, None)


# -- drawn by hand here: the cases a scorer could get wrong ----------------------------

def regular(n: int, centre: tuple[float, float], first: float, radius: float = 1.0) -> Stroke:
    """A closed regular polygon (model units), a vertex at angle ``first``."""
    cx, cy = centre
    pts = [(cx + radius * math.cos(first + 2 * math.pi * k / n),
            cy + radius * math.sin(first + 2 * math.pi * k / n)) for k in range(n)]
    return pts + pts[:1]


def placed(polygons: Sequence[Stroke], scale: float, degrees: float = 0.0,
           centre: tuple[float, float] = (640, 400)) -> list[Stroke]:
    """Model polygons turned by ``degrees``, scaled to pixels and moved to ``centre``."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return [[(centre[0] + scale * (c * x - s * y), centre[1] + scale * (s * x + c * y))
             for x, y in poly] for poly in polygons]


def mmse_pair() -> list[Stroke]:
    left, right = pentagon_pair()
    return [[tuple(p) for p in poly] + [tuple(poly[0])] for poly in (left, right)]


@pytest.mark.parametrize("degrees", [0, 90, 137, 180, 270])
def test_rotation_is_ignored(degrees: float) -> None:
    check(score_strokes(placed(mmse_pair(), 120, degrees)), 1, 2, 4)


@pytest.mark.parametrize("scale, canvas", [(40, (1280, 800)), (120, (1280, 800)),
                                           (450, (3000, 2000))])
def test_size_is_ignored(scale: float, canvas: tuple[int, int]) -> None:
    centre = (canvas[0] / 2, canvas[1] / 2)
    check(score_strokes(placed(mmse_pair(), scale, 10, centre), canvas), 1, 2, 4)


def test_a_thick_line_or_a_colour_image_is_read_the_same() -> None:
    strokes = placed(mmse_pair(), 120)
    check(score_pentagons(render_strokes(strokes, thickness=12)), 1, 2, 4)
    colour = cv2.cvtColor(render_strokes(strokes), cv2.COLOR_GRAY2BGR)
    check(score_pentagons(colour), 1, 2, 4)


def test_the_picture_shown_to_copy_scores_1() -> None:
    check(score_pentagons(draw_picture("pentagons", 800, 480)), 1, 2, 4, CORRECT)


def test_pentagons_overlapping_in_a_triangle_score_0() -> None:
    # the left one's corner pokes through the right one's side: a three-sided overlap
    pair = [regular(5, (-0.8, 0.0), 0.0), regular(5, (0.8, 0.0), math.pi + math.pi / 5)]
    check(score_strokes(placed(pair, 150, 5)), 0, 2, 3, "intersect in a three-sided figure")


def test_hexagons_score_0() -> None:
    pair = [regular(6, (-0.75, 0.0), 0.0), regular(6, (0.75, -0.1), math.pi)]
    check(score_strokes(placed(pair, 150, 5)), 0, 0, 4, "6 and 6 sides, not five each")


def test_one_pentagon_inside_the_other_does_not_intersect_it() -> None:
    nested = [regular(5, (0.0, 0.0), 0.0), regular(5, (0.0, 0.0), 0.3, radius=0.5)]
    check(score_strokes(placed(nested, 250)), 0, 2, None, "one inside the other")


def with_gap(share: float) -> list[Stroke]:
    """The MMSE pair, the left pentagon's line stopping short of where it began (at the corner
    inside the other pentagon) by ``share`` of the figure's width."""
    strokes = placed(mmse_pair(), 120)
    width = np.ptp([x for s in strokes for x, _ in s])
    left = np.array(strokes[0])
    a, b = left[-2], left[-1]
    end = b - (b - a) / np.linalg.norm(b - a) * share * width
    return [[*strokes[0][:-1], (float(end[0]), float(end[1]))], strokes[1]]


@pytest.mark.parametrize("share", [0.01, 0.02])
def test_a_small_gap_between_stroke_ends_is_closed(share: float) -> None:
    check(score_strokes(with_gap(share)), 1, 2, 4)


def test_a_figure_left_open_is_not_a_pentagon() -> None:
    check(score_strokes(with_gap(0.08)), 0, 1, None, "one five-sided figure only")


def test_a_circle_is_not_a_polygon() -> None:
    circle = [[(640 + 200 * math.cos(t), 400 + 150 * math.sin(t))
               for t in np.linspace(0, 2 * math.pi, 200)]]
    check(score_strokes(circle), 0, 0, None, "no straight sides")


def test_an_image_that_is_not_grey_or_bgr_is_refused() -> None:
    with pytest.raises(ValueError, match="grey or BGR"):
        score_pentagons(np.zeros((4, 4, 2), np.uint8))
    check(score_pentagons(np.full((50, 60, 3), 255, np.uint8)), 0, 0, None, "nothing was drawn")


def test_the_documented_examples_run() -> None:
    assert doctest.testmod(clarc.pelea.figures).failed == 0
