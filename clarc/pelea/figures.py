"""Scoring the MMSE's copying item: the patient's copy of the two intersecting pentagons.

Folstein, Folstein & McHugh (1975): "On a clean piece of paper, draw
intersecting pentagons, each side about 1 in, and ask him to copy it exactly
as it is. All 10 angles must be present and 2 must intersect to score 1
point. Tremor and rotation are ignored." As the item is scored, the two
figures have five sides each and their overlap has four.

:func:`score_pentagons` judges an image of the copy (dark ink on white) with
OpenCV, as a person reading it would:

1. Gaps between stroke ends up to about 2 % of the drawing's size are closed
   (a morphological closing); a larger drawing is shrunk to a working size.
2. The regions the lines enclose (the holes of the ink: ``findContours`` with
   its hierarchy) are the drawing's faces. Two intersecting convex figures
   make three faces or more, one of them, their overlap, inside both.
3. Each way of taking one face as the overlap and sharing the others between
   two figures is tried; a figure is its faces with the lines between them,
   and must be convex and large (a loop in a line is no figure).
4. A figure's sides are counted on its outline (its convex hull, so a shaking
   line's waves do not count): it is simplified corner by corner from
   ``approxPolyDP``'s polygon, and the fewest corners whose sides are straight
   lines fitting the outline are its sides (a corner rounded or cut short by
   a thick line is still a corner; a loop, curved all along, has no sides).

The drawing's size, place and rotation do not matter.

>>> from hal.drawing import sim_strokes
>>> copy = score_strokes(sim_strokes("pentagons", seed=1))
>>> copy.score, copy.pentagons, copy.intersection_sides
(1, 2, 4)
>>> copy.reason
'two five-sided figures intersecting in a four-sided figure'
>>> score_strokes(sim_strokes("apart", seed=1)).reason
'two five-sided figures, but they do not intersect'
>>> score_strokes(sim_strokes("squares", seed=1)).reason
'the intersecting figures have 4 and 4 sides, not five each'
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from hal.drawing import Stroke, render_strokes

__all__ = ["Figure", "score_pentagons", "score_strokes"]

WORK_SIZE = 480
"""The drawing's larger side, in pixels, when it is judged (a larger drawing is shrunk)."""
GAP = 0.025
"""Gaps between stroke ends closed before judging, as a share of the drawing's larger side."""
MIN_FACE = 0.03
"""A region the lines enclose is a face of the drawing when its area is at least this share
of the drawing's larger side, squared (and two line widths, squared)."""
FIGURE = 0.3
"""Each of the two figures spans at least this share of the drawing (a smaller closed region
is a loop in a line, or the overlap)."""
MAX_FACES = 7
"""More closed regions than this are not two figures (a scribble)."""
SOLIDITY = 0.88
"""A figure's area over its convex hull's, at least: the figures are convex (a notch is not)."""
STRAIGHT = 0.03
"""The middle of a side strays from a straight line by at most this share of its length (and
the line's waver): more, and it is a curve."""
BEND = 12.0
"""Degrees the two halves of a side's middle may differ in direction (with its line's waver
added): an arc bends all along (a fifth of a circle's middle, 21 degrees)."""
ON_SIDES = 0.9
"""The share of a figure's outline that lies on its sides (within its line's waver), at
least: a polygon's corners may be rounded or cut short, but a loop is curved all along."""
MAX_SIDES = 10
"""A figure with more sides than this is not a polygon (a curve)."""
CORNER = 35.0
"""Degrees a figure's outline must turn at a vertex for it to be a corner."""


@dataclass(frozen=True)
class Figure:
    """The verdict on a copy of the intersecting pentagons.

    Attributes:
        score: 1 (two five-sided figures intersecting in a four-sided one) or 0.
        pentagons: how many five-sided figures the copy has (of the two taken as the figures).
        intersection_sides: the sides of the figures' overlap; None when they do not
            overlap, fewer than two figures were drawn, or the overlap has no clear sides.
        reason: the verdict in a clinician's words.
    """

    score: int
    pentagons: int
    intersection_sides: int | None
    reason: str


def score_strokes(strokes: Sequence[Stroke], size: tuple[int, int] = (1280, 800)) -> Figure:
    """:func:`score_pentagons` on ``strokes`` drawn on a canvas of ``size`` (width, height)."""
    return score_pentagons(render_strokes(strokes, size))


def score_pentagons(image: np.ndarray) -> Figure:
    """Score a copy of the intersecting pentagons: an image of dark ink on a light background.

    Args:
        image: grey (H x W) or BGR (H x W x 3) with values 0-255, as
            :func:`hal.drawing.render_strokes` draws it (a copy smaller than about 100 pixels
            across is too small for its sides to be told apart from its lines').

    Raises:
        ValueError: an image that is neither grey nor BGR.
    """
    ink = _ink(image)
    if not ink.any():
        return Figure(0, 0, None, "nothing was drawn")
    ink, closed, gap, thickness = _prepared(ink)
    faces = _faces(ink, closed, gap, thickness)
    if not faces:
        return Figure(0, 0, None, "no closed figure was drawn")
    if len(faces) > MAX_FACES:
        return Figure(0, 0, None, f"not two figures: the lines enclose {len(faces)} regions")
    return _Judge(ink, faces, thickness).verdict()


def _ink(image: np.ndarray) -> np.ndarray:
    """The ink (dark pixels) of a grey or BGR image, as a 0/255 mask."""
    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] in (3, 4):
        img = cv2.cvtColor(img[:, :, :3].astype(np.uint8), cv2.COLOR_BGR2GRAY)
    elif img.ndim != 2:
        raise ValueError(f"score_pentagons takes a grey or BGR image, not an array of shape "
                         f"{img.shape}")
    return np.where(img.astype(np.float32) < 128, 255, 0).astype(np.uint8)


def _prepared(ink: np.ndarray) -> tuple[np.ndarray, np.ndarray, int, float]:
    """The ink cropped to the drawing (with a margin) and shrunk to :data:`WORK_SIZE` when
    larger; the same with its gaps closed; the closing's size; and the width of the band a
    line takes (a shaking line's waves included), in pixels of the shrunk drawing."""
    ys, xs = np.nonzero(ink)
    crop = ink[ys.min():ys.max() + 1, xs.min():xs.max() + 1]
    side = max(crop.shape)
    if side > WORK_SIZE:
        f = WORK_SIZE / side
        small = cv2.resize(crop.astype(np.float32), (max(1, round(crop.shape[1] * f)),
                                                     max(1, round(crop.shape[0] * f))),
                           interpolation=cv2.INTER_AREA)
        crop = np.where(small > 64, 255, 0).astype(np.uint8)  # thin lines stay unbroken
        side = max(crop.shape)
    gap = max(3, round(GAP * side)) | 1
    pad = gap + 4
    crop = cv2.copyMakeBorder(crop, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=0)
    closed = cv2.morphologyEx(crop, cv2.MORPH_CLOSE, _disc(gap))
    return crop, closed, gap, _width(closed)


def _width(ink: np.ndarray) -> float:
    """The typical width of the lines of ``ink``, in pixels: a line w wide and L long has an
    area of w L and edges 2 L long."""
    contours, _ = cv2.findContours(ink, cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    edges = sum(cv2.arcLength(c, True) for c in contours)
    return max(1.0, 2.0 * cv2.countNonZero(ink) / max(edges, 1.0))


def _disc(diameter: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (diameter, diameter))


@dataclass(frozen=True)
class _Face:
    """A region the lines enclose.

    Attributes:
        hole: the region inside the lines with their gaps closed (a 0/255 mask): a shaking
            line's waves and the corners the closing filled are left out.
        outline: the points of the region's edge, grown back up to the lines as drawn.
        roughness: how far, on average, that edge wavers beyond the hole's (a shaking
            line's waves), in pixels.
    """

    hole: np.ndarray
    outline: np.ndarray
    roughness: float


def _faces(ink: np.ndarray, closed: np.ndarray, gap: int, band: float) -> list[_Face]:
    """The regions the lines enclose (the holes of the ``closed`` ink); those too small for
    their sides to be told apart from lines ``band`` pixels wide are dropped."""
    contours, hierarchy = cv2.findContours(closed, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_NONE)
    if hierarchy is None:
        return []
    smallest = max(MIN_FACE * max(ink.shape), 2 * band) ** 2
    paper = np.asarray(cv2.bitwise_not(ink), np.uint8)
    faces = []
    for contour, (_, _, _, parent) in zip(contours, hierarchy[0]):
        if parent < 0 or cv2.contourArea(contour) < smallest:
            continue  # an outer outline, or a loop too small to tell its sides in its line
        hole = np.zeros(ink.shape, np.uint8)
        cv2.drawContours(hole, [contour], -1, 255, -1)
        # grown back into the corners the closing filled, not out through a gap it closed
        reach = np.asarray(cv2.dilate(hole, _disc(gap)), np.uint8) & paper & (closed | hole)
        _, labels = cv2.connectedComponents(reach)
        mine = np.unique(labels[(hole > 0) & (paper > 0)])
        grown = np.where(np.isin(labels, mine[mine > 0]), 255, 0).astype(np.uint8) | hole
        edges, _ = cv2.findContours(grown, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        waves = (cv2.countNonZero(grown) - cv2.countNonZero(hole)) / cv2.arcLength(contour, True)
        faces.append(_Face(hole, np.vstack([e.reshape(-1, 2) for e in edges]), waves))
    return faces


class _Judge:
    """Tries each way of taking the faces as two figures and their overlap; says what it found."""

    def __init__(self, ink: np.ndarray, faces: list[_Face], thickness: float) -> None:
        self.shape, self.faces = ink.shape, faces
        self.kernel = _disc(2 * (math.ceil(thickness / 2) + 2) + 1)  # bridges a line between faces
        self._sides: dict[frozenset[int], int | None] = {}
        ys, xs = np.nonzero(ink)
        self.extent = max(int(np.ptp(xs)), int(np.ptp(ys))) + 1  # the drawing's larger side

    def sides(self, members: frozenset[int]) -> int | None:
        """The sides of the figure the faces ``members`` make together (with the lines between
        them); None when they do not make one convex figure with straight sides."""
        if members not in self._sides:
            self._sides[members] = self._count(members)
        return self._sides[members]

    def _count(self, members: frozenset[int]) -> int | None:
        inside = np.zeros(self.shape[:2], np.uint8)
        for i in members:
            inside |= self.faces[i].hole
        if len(members) > 1:
            inside = np.asarray(cv2.morphologyEx(inside, cv2.MORPH_CLOSE, self.kernel), np.uint8)
        contours, _ = cv2.findContours(inside, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        if len(contours) != 1 or not _convex(contours[0]):
            return None  # not one figure, or one with a notch: faces that do not go together
        hull = cv2.convexHull(np.vstack([self.faces[i].outline for i in members]).astype(np.int32))
        slack = 1.5 + max(self.faces[i].roughness for i in members)  # a side's waver in its line
        return _polygon_sides(hull.reshape(-1, 2).astype(np.float64), slack)

    def large(self, members: frozenset[int]) -> bool:
        """Whether the faces ``members`` make a figure of the drawing, not a loop in a line
        (at least :data:`FIGURE` of the drawing's larger side)."""
        pts = np.vstack([self.faces[i].outline for i in members])
        return max(int(np.ptp(pts[:, 0])), int(np.ptp(pts[:, 1]))) >= FIGURE * self.extent

    def verdict(self) -> Figure:
        n = len(self.faces)
        readings = []  # (sides of one figure, of the other, of their overlap)
        for overlap in range(n):
            others = [i for i in range(n) if i != overlap]
            for k in range(1, len(others)):
                for first in itertools.combinations(others, k):
                    if others[0] not in first:
                        continue  # each split once, not also with the figures swapped
                    second = frozenset(others) - set(first)
                    if not (self.large(frozenset(first)) and self.large(second)):
                        continue
                    a = self.sides(frozenset(first) | {overlap})
                    b = self.sides(second | {overlap})
                    if a is not None and b is not None:
                        readings.append((a, b, self.sides(frozenset({overlap}))))
        if readings:  # the reading closest to the copy asked for
            a, b, i = min(readings, key=lambda r: (abs(r[0] - 5) + abs(r[1] - 5), r[2] is None,
                                                   abs((r[2] or 0) - 4)))
            return _intersecting(a, b, i)
        return self._apart([i for i in range(n) if self.large(frozenset({i}))])

    def _apart(self, figures: list[int]) -> Figure:
        """The verdict on the faces ``figures`` taken as figures that do not overlap."""
        if not figures:
            return Figure(0, 0, None, "no closed figure was drawn, only small loops")
        sides = [self.sides(frozenset({i})) for i in figures]
        polygons = [s for s in sides if s is not None]
        fives = [i for i, s in zip(figures, sides) if s == 5]
        if len(fives) >= 2:
            a, b = self.faces[fives[0]].hole, self.faces[fives[1]].hole
            if cv2.countNonZero(a & b) > 0:
                return Figure(0, 2, None, "two five-sided figures, one inside the other: "
                                          "they do not intersect")
            if cv2.countNonZero(cv2.dilate(a, self.kernel) & b) > 0:  # a line apart
                return Figure(0, 2, None, "two five-sided figures that touch, but do not "
                                          "overlap in a four-sided figure")
            return Figure(0, 2, None, "two five-sided figures, but they do not intersect")
        if len(figures) == 1:
            if fives:
                return Figure(0, 1, None, "one five-sided figure only")
            if polygons:
                return Figure(0, 0, None, f"one {_sided(polygons[0])} figure only")
            return Figure(0, 0, None, "one closed shape, with no straight sides")
        if fives:
            return Figure(0, 1, None, "one five-sided figure only (the other is not five-sided, "
                                      "not closed, or does not intersect it)")
        if polygons:
            listed = " and ".join(str(s) for s in sorted(polygons))
            return Figure(0, 0, None, f"no five-sided figure: the figures have {listed} sides")
        return Figure(0, 0, None, "no figure with straight sides (curved or scribbled lines)")


def _intersecting(a: int, b: int, overlap: int | None) -> Figure:
    """The verdict on two figures of ``a`` and ``b`` sides overlapping in an ``overlap``-sided
    one (None: an overlap with no clear sides)."""
    fives = (a == 5) + (b == 5)
    if overlap is None:
        shapes = "two five-sided figures" if fives == 2 else f"figures of {a} and {b} sides"
        return Figure(0, fives, None,
                      f"{shapes} intersecting, but their overlap has no clear sides")
    if fives == 2 and overlap == 4:
        return Figure(1, 2, 4, "two five-sided figures intersecting in a four-sided figure")
    if fives == 2:
        return Figure(0, 2, overlap, f"two five-sided figures, but they intersect in a "
                                     f"{_sided(overlap)} figure, not a four-sided one")
    return Figure(0, fives, overlap, f"the intersecting figures have {a} and {b} sides, "
                                     f"not five each")


def _sided(n: int) -> str:
    words = {3: "three", 4: "four", 5: "five", 6: "six", 7: "seven", 8: "eight"}
    return f"{words.get(n, str(n))}-sided"


def _convex(contour: np.ndarray) -> bool:
    """Whether an outline is convex enough to be a figure (:data:`SOLIDITY`)."""
    hull_area = cv2.contourArea(cv2.convexHull(contour))
    return hull_area > 16 and cv2.contourArea(contour) / hull_area >= SOLIDITY


def _polygon_sides(hull: np.ndarray, slack: float) -> int | None:
    """The number of straight sides of a convex outline (its points, in order); None when
    it is not a polygon with straight sides (a curve, a loop).

    The outline is simplified down to three corners, one corner at a time (the one whose
    neighbours' straight line strays least from the outline between them goes first); the
    answer is the fewest corners whose polygon fits: see :func:`_fits`. ``slack`` is how
    far, in pixels, the line's own waver takes the outline off a straight side.
    """
    outline = _resampled(hull.astype(np.float64))
    if len(outline) < 12:
        return None
    perimeter = float(np.sum(np.hypot(*(np.roll(outline, -1, axis=0) - outline).T)))
    approx = cv2.approxPolyDP(outline.astype(np.float32).reshape(-1, 1, 2),
                              max(0.005 * perimeter, 1.0), True).reshape(-1, 2)
    index = sorted({int(np.argmin(np.hypot(*(outline - p).T))) for p in approx})
    polygons = {len(index): list(index)}
    while len(index) > 3:
        k = len(index)
        errors = [_stray(outline, index[i - 1], index[(i + 1) % k]) for i in range(k)]
        del index[int(np.argmin(errors))]
        polygons[len(index)] = list(index)
    for k in sorted(polygons):
        if k <= MAX_SIDES and _fits(outline, polygons[k], slack):
            return k
    return None


def _stray(outline: np.ndarray, a: int, b: int) -> float:
    """How far the closed ``outline`` strays, from its point ``a`` to its point ``b``, from
    the straight line between them."""
    run = outline[a:b + 1] if b > a else np.vstack([outline[a:], outline[:b + 1]])
    chord = run[-1] - run[0]
    length = float(np.hypot(*chord))
    if length < 1e-9:
        return float(np.max(np.hypot(*(run - run[0]).T)))
    return float(np.max(np.abs(_cross(run - run[0], chord)))) / length


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The cross product of 2-D vectors (rows of ``a`` with rows of ``b``, or single ones)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _line(points: np.ndarray, way: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The straight line best fitting ``points``: a point on it, and its unit direction,
    pointing ``way`` rather than back."""
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    return centre, (vt[0] if float(np.dot(vt[0], way)) >= 0 else -vt[0])


def _resampled(points: np.ndarray) -> np.ndarray:
    """A closed outline's points, about a pixel apart along it."""
    ends = np.roll(points, -1, axis=0)
    out = []
    for a, b in zip(points, ends):
        n = max(1, int(np.hypot(*(b - a))))
        out.append(a + np.outer(np.arange(n) / n, b - a))
    return np.vstack(out)


def _fits(outline: np.ndarray, index: list[int], slack: float) -> bool:
    """Whether the polygon with a corner at each of ``outline[index]`` fits the outline.

    Each side is a straight line fitted to the middle of its stretch of outline, which must
    keep close to it (:data:`STRAIGHT`); the corners are where the sides' lines meet (so a
    corner the line rounded or cut short is still a corner), each turning at least
    :data:`CORNER` degrees and no farther from the outline than half its shorter side; and
    most of the outline (:data:`ON_SIDES`) lies on the sides.
    """
    k, n = len(index), len(outline)
    lines = []  # (a point, the direction along the outline, the stretch's length)
    for i in range(k):
        a, b = index[i], index[(i + 1) % k]
        run = outline[a:b + 1] if b > a else np.vstack([outline[a:], outline[:b + 1]])
        trim = len(run) // 5
        middle = run[trim:len(run) - trim] if len(run) - 2 * trim >= 3 else run
        centre, direction = _line(middle, run[-1] - run[0])
        off = np.abs(_cross(middle - centre, direction))
        length = float(np.ptp((middle - centre) @ direction))
        if float(off.max()) > STRAIGHT * length + slack:
            return False
        half = len(middle) // 2
        if length >= 20:  # its two halves go the same way: it does not bend (an arc does)
            _, first = _line(middle[:half], direction)
            _, second = _line(middle[half:], direction)
            bend = math.degrees(math.atan2(abs(float(_cross(first, second))),
                                           float(np.dot(first, second))))
            if bend > BEND + math.degrees(math.atan2(2 * slack, length / 2)):
                return False
        lines.append((centre, direction, float(np.hypot(*(run[-1] - run[0])))))
    corners = []
    for i in range(k):
        (p, u, before), (q, v, after) = lines[i - 1], lines[i]
        det = float(_cross(u, v))
        turn = math.degrees(math.atan2(abs(det), float(np.dot(u, v))))
        if turn < CORNER or det == 0:
            return False
        corner = p + u * float(_cross(q - p, v)) / det
        if np.hypot(*(corner - outline[index[i]])) > 0.5 * min(before, after) + slack:
            return False
        corners.append(corner)
    polygon = np.array(corners)
    sides = np.roll(polygon, -1, axis=0) - polygon
    near = np.full(n, np.inf)
    for start, side in zip(polygon, sides):
        t = np.clip((outline - start) @ side / max(float(side @ side), 1e-9), 0.0, 1.0)
        near = np.minimum(near, np.hypot(*(outline - start - np.outer(t, side)).T))
    mean_side = float(np.mean(np.hypot(*sides.T)))
    return float(np.mean(near <= slack + 0.03 * mean_side)) >= ON_SIDES
