"""The pictures a screen shows: drawn at the size asked, not blank, each unlike the others."""

from __future__ import annotations

import doctest
import itertools

import cv2
import numpy as np
import pytest

import hal.pictures
from hal.pictures import PICTURES, draw_picture, draw_pictures, pentagon_pair


def ink(img: np.ndarray) -> np.ndarray:
    """The drawn pixels of a picture (anything not near white)."""
    return cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) < 200


def test_the_pictures_are_the_mmse_ones() -> None:
    assert PICTURES == ("pencil", "watch", "pentagons")


@pytest.mark.parametrize("name", PICTURES)
@pytest.mark.parametrize("size", [(320, 240), (240, 320), (801, 97), (40, 30)])
def test_a_picture_is_drawn_on_white_at_the_size_asked(name: str, size: tuple[int, int]) -> None:
    w, h = size
    img = draw_picture(name, w, h)
    assert img.shape == (h, w, 3) and img.dtype == np.uint8
    drawn = ink(img)
    assert 0.01 < drawn.mean() < 0.6, f"{name}: {drawn.mean():.3f} of the picture is ink"
    for corner in (img[0, 0], img[0, -1], img[-1, 0], img[-1, -1]):
        assert tuple(corner) == (255, 255, 255)  # a margin of white all round


def test_the_pictures_are_distinct() -> None:
    masks = {name: ink(draw_picture(name, 300, 300)) for name in PICTURES}
    for a, b in itertools.combinations(PICTURES, 2):
        overlap = (masks[a] & masks[b]).sum() / (masks[a] | masks[b]).sum()
        assert overlap < 0.3, f"{a} and {b} overlap in {overlap:.0%} of their ink"


def test_the_pencil_and_the_watch_have_their_parts() -> None:
    pencil = draw_picture("pencil", 400, 300)
    watch = draw_picture("watch", 300, 400)
    colours = {tuple(int(c) for c in px) for px in pencil.reshape(-1, 3)}
    # the yellow body, the pink eraser, the dark graphite tip
    assert (90, 215, 250) in colours and (180, 160, 245) in colours and (60, 60, 60) in colours
    assert ink(watch)[197:203, 147:153].all()  # the hands' hub, in the middle of the face
    assert ink(watch)[:40].any() and ink(watch)[-40:].any()  # the strap, above and below
    grey = cv2.cvtColor(watch, cv2.COLOR_BGR2GRAY)
    circles = cv2.HoughCircles(grey, cv2.HOUGH_GRADIENT, 1.5, 100, param1=100, param2=40,
                               minRadius=40, maxRadius=140)
    assert circles is not None  # a round face


def test_the_pentagons_overlap_in_a_four_sided_figure() -> None:
    left, right = pentagon_pair()
    assert left.shape == right.shape == (5, 2)
    area, overlap = cv2.intersectConvexConvex(left.astype(np.float32), right.astype(np.float32))
    assert overlap is not None and len(overlap) == 4 and area > 0.1


def test_pictures_side_by_side_are_each_picture_in_its_share() -> None:
    both = draw_pictures(["pencil", "watch"], 600, 200)
    assert both.shape == (200, 600, 3)
    assert np.array_equal(both[:, :300], draw_picture("pencil", 300, 200))
    assert np.array_equal(both[:, 300:], draw_picture("watch", 300, 200))
    assert np.array_equal(draw_pictures("watch", 300, 200), draw_picture("watch", 300, 200))
    assert (draw_pictures([], 50, 40) == 255).all()


def test_an_unknown_picture_or_size_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown picture 'clock'; known: pencil, watch, pent"):
        draw_picture("clock", 100, 100)
    with pytest.raises(ValueError, match="unknown picture"):
        draw_pictures(["pencil", "cup"], 200, 100)
    with pytest.raises(ValueError, match="positive size"):
        draw_picture("pencil", 0, 100)
    with pytest.raises(ValueError, match="do not fit"):
        draw_pictures(["pencil", "watch", "pentagons"], 2, 10)


def test_the_documented_examples_run() -> None:
    assert doctest.testmod(hal.pictures).failed == 0
