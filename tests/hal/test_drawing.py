"""Drawings: what a simulated patient draws, and strokes as ink on white."""

from __future__ import annotations

import doctest
import json

import cv2
import numpy as np
import pytest

import hal.drawing
from hal.drawing import KINDS, _trace_text, plain_strokes, render_strokes, sim_strokes

SIZE = (1280, 800)


def test_the_kinds() -> None:
    assert KINDS == ("pentagons", "tremor", "one_pentagon", "apart", "squares", "scribble",
                     "nothing", "text")


@pytest.mark.parametrize("kind", [k for k in KINDS if k != "nothing"])
def test_a_drawing_stays_on_the_canvas_and_depends_on_its_seed(kind: str) -> None:
    text = "The sun shines on the quiet village."
    strokes = sim_strokes(kind, seed=1, text=text)
    assert strokes and all(len(s) >= 2 for s in strokes)
    pts = np.array([p for s in strokes for p in s])
    assert (pts >= 0).all() and (pts[:, 0] <= SIZE[0]).all() and (pts[:, 1] <= SIZE[1]).all()
    assert sim_strokes(kind, seed=1, text=text) == strokes  # the same seed, the same drawing
    assert sim_strokes(kind, seed=2, text=text) != strokes
    small = sim_strokes(kind, seed=1, text=text, size=(400, 300))
    assert np.array([p for s in small for p in s]).max(axis=0).tolist() <= [400, 300]


def test_nothing_is_no_stroke() -> None:
    assert sim_strokes("nothing", seed=5) == []


def test_a_copy_of_the_pentagons_varies_in_size_and_place_with_the_seed() -> None:
    boxes = [cv2.boundingRect(np.array([p for s in sim_strokes("pentagons", seed=k) for p in s],
                                       np.float32)) for k in range(8)]
    widths = [w for _, _, w, _ in boxes]
    assert max(widths) > 1.3 * min(widths)
    assert len({(x // 20, y // 20) for x, y, _, _ in boxes}) > 3


def waver(strokes: list[list[tuple[float, float]]]) -> float:
    """How far, on average, a drawing's points stray from their neighbours' mean (its tremor)."""
    off = []
    for s in strokes:
        pts = np.array(s)
        smooth = cv2.blur(pts.reshape(-1, 1, 2), (1, 15), borderType=cv2.BORDER_REPLICATE)
        off.append(np.hypot(*(pts - smooth.reshape(-1, 2))[7:-7].T))
    return float(np.mean(np.concatenate(off)))


def test_a_tremor_shows_in_the_line() -> None:
    steady = [waver(sim_strokes("pentagons", seed=k)) for k in range(5)]
    shaking = [waver(sim_strokes("tremor", seed=k)) for k in range(5)]
    assert min(shaking) > 3 * max(steady), (steady, shaking)


def test_handwriting_is_the_font_s_lines_traced() -> None:
    font, scale = cv2.FONT_HERSHEY_SCRIPT_SIMPLEX, 2.0
    (w, h), base = cv2.getTextSize("Bread and milk", font, scale, 1)
    printed = np.zeros((h + base + 20, w + 20), np.uint8)
    cv2.putText(printed, "Bread and milk", (10, 10 + h), font, scale, 255, 1, cv2.LINE_8)
    traced = np.zeros_like(printed)
    for stroke in _trace_text("Bread and milk", font, scale):
        pts = np.round(stroke + [10, 10 + h]).astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(traced, [pts], False, 255, 1)
    near = cv2.dilate(traced, np.ones((5, 5), np.uint8))
    assert (near[printed > 0] > 0).mean() > 0.97  # every letter's line is traced...
    assert (cv2.dilate(printed, np.ones((5, 5), np.uint8))[traced > 0] > 0).mean() > 0.97  # ...only


def test_a_long_sentence_is_written_on_several_lines() -> None:
    short = sim_strokes("text", seed=0, text="I am well.")
    long = sim_strokes("text", seed=0, text="I went to the market this morning and bought "
                                            "bread, cheese and apples for my grandchildren.")
    rows = lambda strokes: np.ptp([y for s in strokes for _, y in s])  # noqa: E731
    assert rows(long) > 1.8 * rows(short)
    assert len(long) > 2 * len(short)
    accented = sim_strokes("text", seed=0, text="El sol brilla sobre el pueblo tranquilo, río.")
    assert accented  # written without the accents the stroke font lacks


def test_unknown_kinds_and_missing_text_are_refused() -> None:
    with pytest.raises(ValueError, match="unknown drawing 'circle'; known: pentagons, tremor"):
        sim_strokes("circle")
    with pytest.raises(ValueError, match="needs the text"):
        sim_strokes("text")
    with pytest.raises(ValueError, match="too small"):
        sim_strokes("pentagons", size=(20, 20))


def test_strokes_render_as_black_ink_on_white() -> None:
    strokes = [[(100.0, 100.0), (300.0, 100.0)], [(640.0, 400.0)]]
    img = render_strokes(strokes)
    assert img.shape == (800, 1280) and img.dtype == np.uint8
    assert img[100, 200] == 0 and img[400, 640] == 0  # on the line, and the dot
    assert img[110, 200] == 255 and img[0, 0] == 255
    assert (img < 128).sum() == pytest.approx(200 * 4 + 16, rel=0.3)
    thick = render_strokes(strokes, size=(700, 500), thickness=12)
    assert thick.shape == (500, 700) and (thick < 128).sum() > 2.5 * (img < 128).sum()
    assert (render_strokes([]) == 255).all()


def test_a_stroke_that_is_not_points_is_refused() -> None:
    for bad in ([[1.0, 2.0, 3.0]], [[(1.0, float("nan"))]], [["ab"]]):
        with pytest.raises(ValueError, match=r"list of \(x, y\) points"):
            render_strokes(bad)  # type: ignore[arg-type]


def test_plain_strokes_are_rounded_lists_on_the_canvas() -> None:
    plain = plain_strokes([[(1.234, 5.678), (2000.0, -3.0)]], size=(1280, 800))
    assert plain == [[[1.2, 5.7], [1280.0, 0.0]]]
    assert json.loads(json.dumps(plain)) == plain
    assert plain_strokes([[(2000.0, -3.0)]]) == [[[2000.0, -3.0]]]  # no canvas: as given
    with pytest.raises(ValueError):
        plain_strokes("1,2")  # type: ignore[arg-type]


def test_the_documented_examples_run() -> None:
    assert doctest.testmod(hal.drawing).failed == 0
