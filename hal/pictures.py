"""Pictures the robot shows on a screen: the MMSE's objects to name and figure to copy.

Each picture is a line drawing on white, drawn with OpenCV from a small
geometric model, so it scales to any screen without image files:

- ``pencil``: a sharpened pencil (graphite tip, wood, body, metal ferrule, eraser);
- ``watch``: a wristwatch (face with ticks and hands at ten past ten, crown, strap
  and buckle);
- ``pentagons``: the MMSE's two intersecting pentagons, whose overlap is a
  four-sided figure (:func:`pentagon_pair`).

>>> img = draw_picture("pencil", 320, 240)
>>> img.shape, img.dtype.name
((240, 320, 3), 'uint8')
>>> draw_pictures(["pencil", "watch"], 640, 240).shape
(240, 640, 3)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import cv2
import numpy as np

__all__ = ["PICTURES", "draw_picture", "draw_pictures", "pentagon_pair"]

PICTURES: tuple[str, ...] = ("pencil", "watch", "pentagons")
"""The names :func:`draw_picture` knows."""

BGR = tuple[int, int, int]
INK: BGR = (30, 30, 30)
WHITE: BGR = (255, 255, 255)
_SHIFT = 4  # OpenCV's fixed-point bits: sub-pixel coordinates for smooth lines
_ONE = 1 << _SHIFT


def pentagon_pair() -> tuple[np.ndarray, np.ndarray]:
    """The vertices of the MMSE's two pentagons, as two (5, 2) float arrays (x right, y down).

    Two regular pentagons of circumradius 1: the left one has a vertex
    pointing right, the right one a vertex pointing left, a little higher;
    each of those vertices lies inside the other pentagon, so the overlap is
    a four-sided figure (the two vertices and two crossings of their sides).
    The pair spans about x in [-2.6, 2.6], y in [-1.1, 1.1].
    """
    d = 0.75  # each centre's distance from the middle: the tips overlap by 2 * (1 - d)
    left = [(-d + math.cos(a), math.sin(a)) for a in _angles(0.0)]
    right = [(d + math.cos(a), -0.12 + math.sin(a)) for a in _angles(math.pi)]
    return np.array(left), np.array(right)


def _angles(first: float) -> list[float]:
    return [first + k * 2 * math.pi / 5 for k in range(5)]


def draw_picture(name: str, width: int, height: int) -> np.ndarray:
    """The picture ``name`` (one of :data:`PICTURES`), as a BGR image ``width`` x ``height``.

    The drawing is centred and as large as fits, with a margin.

    Raises:
        ValueError: an unknown name, or a size that is not positive.
    """
    if name not in _DRAWERS:
        raise ValueError(f"unknown picture {name!r}; known: {', '.join(PICTURES)}")
    if width < 1 or height < 1:
        raise ValueError(f"a picture needs a positive size, not {width} x {height}")
    img = np.full((height, width, 3), 255, np.uint8)
    _DRAWERS[name](img)
    return img


def draw_pictures(names: Sequence[str], width: int, height: int) -> np.ndarray:
    """Several pictures side by side, in the order given, in one BGR image ``width`` x ``height``.

    Each takes an equal share of the width; no names give a white image.

    Raises:
        ValueError: an unknown name, or a size too small for the pictures.
    """
    if isinstance(names, str):
        names = [names]
    img = np.full((max(height, 1), max(width, 1), 3), 255, np.uint8)
    if not names:
        return img
    cell = width // len(names)
    if cell < 1 or height < 1:
        raise ValueError(f"{len(names)} pictures do not fit in {width} x {height} pixels")
    for i, name in enumerate(names):
        img[:, i * cell:(i + 1) * cell] = draw_picture(name, cell, height)
    return img


class _Sketch:
    """Draws a model (its own units, x right, y down) centred and scaled to fit an image."""

    def __init__(self, img: np.ndarray, bounds: tuple[float, float, float, float],
                 margin: float = 0.08) -> None:
        x0, y0, x1, y1 = bounds
        h, w = img.shape[:2]
        self.img = img
        self.scale = min(w * (1 - 2 * margin) / (x1 - x0), h * (1 - 2 * margin) / (y1 - y0))
        self.ox = w / 2 - self.scale * (x0 + x1) / 2
        self.oy = h / 2 - self.scale * (y0 + y1) / 2
        self.thickness = max(1, round(min(w, h) / 110))

    def _pts(self, points: Sequence[tuple[float, float]] | np.ndarray) -> np.ndarray:
        p = np.asarray(points, np.float64)
        xy = np.stack([self.ox + self.scale * p[:, 0], self.oy + self.scale * p[:, 1]], axis=1)
        return np.round(xy * _ONE).astype(np.int32).reshape(-1, 1, 2)

    def polygon(self, points: Sequence[tuple[float, float]] | np.ndarray,
                fill: BGR | None = None, outline: BGR | None = INK, thickness: float = 1.0) -> None:
        pts = self._pts(points)
        if fill is not None:
            cv2.fillPoly(self.img, [pts], fill, cv2.LINE_AA, _SHIFT)
        if outline is not None:
            cv2.polylines(self.img, [pts], True, outline, max(1, round(self.thickness * thickness)),
                          cv2.LINE_AA, _SHIFT)

    def line(self, a: tuple[float, float], b: tuple[float, float], colour: BGR = INK,
             thickness: float = 1.0) -> None:
        pa, pb = self._pts([a, b]).reshape(2, 2)
        cv2.line(self.img, tuple(int(v) for v in pa), tuple(int(v) for v in pb), colour,
                 max(1, round(self.thickness * thickness)), cv2.LINE_AA, _SHIFT)

    def circle(self, centre: tuple[float, float], radius: float, fill: BGR | None = None,
               outline: BGR | None = INK) -> None:
        (c,) = self._pts([centre]).reshape(1, 2)
        centre_px = (int(c[0]), int(c[1]))
        r = max(1, round(radius * self.scale * _ONE))
        if fill is not None:
            cv2.circle(self.img, centre_px, r, fill, -1, cv2.LINE_AA, _SHIFT)
        if outline is not None:
            cv2.circle(self.img, centre_px, r, outline, self.thickness, cv2.LINE_AA, _SHIFT)


def _rotated(points: Sequence[tuple[float, float]], degrees: float) -> list[tuple[float, float]]:
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    return [(c * x - s * y, s * x + c * y) for x, y in points]


def _arc(cx: float, cy: float, rx: float, ry: float, start: float, end: float,
         n: int = 12) -> list[tuple[float, float]]:
    return [(cx + rx * math.cos(t), cy + ry * math.sin(t))
            for t in np.linspace(math.radians(start), math.radians(end), n)]


def _pencil(img: np.ndarray) -> None:
    """A pencil lying at a slant, tip to the lower right: eraser, ferrule, body, wood, graphite."""
    tilt = -28.0  # degrees; the model is drawn along +x, then turned
    half = 0.5
    eraser = _arc(0.9, 0.0, 0.45, half, 90, 270) + [(0.9, -half), (1.0, -half), (1.0, half)]
    ferrule = [(1.0, -half), (1.9, -half), (1.9, half), (1.0, half)]
    body = [(1.9, -half), (8.0, -half), (8.0, half), (1.9, half)]
    wood = [(8.0, -half), (10.3, 0.0), (8.0, half)]
    lead = 0.62  # the graphite's share of the cone's length
    graphite = [(10.3 - 2.3 * lead / 2.5, -half * lead / 2.5), (10.3, 0.0),
                (10.3 - 2.3 * lead / 2.5, half * lead / 2.5)]
    parts = [eraser, ferrule, body, wood, graphite]
    corners = [p for part in parts for p in _rotated(part, tilt)]
    xs, ys = [p[0] for p in corners], [p[1] for p in corners]
    sk = _Sketch(img, (min(xs), min(ys), max(xs), max(ys)))
    sk.polygon(_rotated(eraser, tilt), fill=(180, 160, 245))
    sk.polygon(_rotated(ferrule, tilt), fill=(200, 200, 200))
    for x in (1.2, 1.45, 1.7):  # the ferrule's crimped rings
        a, b = _rotated([(x, -half), (x, half)], tilt)
        sk.line(a, b, thickness=0.6)
    sk.polygon(_rotated(body, tilt), fill=(90, 215, 250))
    for y in (-half / 3, half / 3):  # the hexagonal body's facet edges
        a, b = _rotated([(1.9, y), (8.0, y)], tilt)
        sk.line(a, b, thickness=0.6)
    scallop = [(8.0, -half)] + [(8.0 + 0.35 * abs(math.sin(math.pi * k / 4)), -half + k * half / 4)
                                for k in range(1, 8)] + [(8.0, half)]
    sk.polygon(_rotated(wood, tilt), fill=(170, 205, 235))
    sk.polygon(_rotated(scallop + [(8.0, half)], tilt), fill=(90, 215, 250), outline=None)
    for a, b in zip(scallop, scallop[1:]):  # where the paint was sharpened off the wood
        pa, pb = _rotated([a, b], tilt)
        sk.line(pa, pb, thickness=0.8)
    sk.polygon(_rotated(graphite, tilt), fill=(60, 60, 60))


def _watch(img: np.ndarray) -> None:
    """A wristwatch: round face with ticks and hands at ten past ten, crown, strap and buckle."""
    sk = _Sketch(img, (-1.45, -2.75, 1.45, 2.75), margin=0.05)
    leather = (70, 110, 160)
    top = [(-0.55, -0.9), (0.55, -0.9), (0.5, -2.5), (-0.5, -2.5)]
    bottom = [(-0.55, 0.9), (0.55, 0.9), (0.5, 2.6), (-0.5, 2.6)]
    sk.polygon(top, fill=leather)
    sk.polygon(bottom, fill=leather)
    for y in (1.6, 1.9, 2.2):  # the strap's holes
        sk.circle((0.0, y), 0.07, fill=(40, 40, 40), outline=None)
    frame = [(-0.7, -2.72), (0.7, -2.72), (0.7, -2.3), (-0.7, -2.3)]
    sk.polygon(frame, outline=(150, 150, 150), thickness=2.0)  # the buckle: a metal frame...
    sk.line((0.0, -2.3), (0.0, -2.72), thickness=1.3)  # ...and its tongue
    sk.polygon([(1.1, -0.14), (1.3, -0.14), (1.3, 0.14), (1.1, 0.14)], fill=(190, 190, 190))
    sk.circle((0.0, 0.0), 1.15, fill=(190, 190, 190))  # the case
    sk.circle((0.0, 0.0), 0.98, fill=(255, 255, 255))  # the face
    for k in range(12):
        a = k * math.pi / 6
        inner = 0.72 if k % 3 == 0 else 0.82
        sk.line((inner * math.sin(a), -inner * math.cos(a)),
                (0.9 * math.sin(a), -0.9 * math.cos(a)), thickness=1.4 if k % 3 == 0 else 0.8)
    hour, minute = math.radians(305), math.radians(60)  # ten past ten
    sk.line((0.0, 0.0), (0.5 * math.sin(hour), -0.5 * math.cos(hour)), thickness=2.0)
    sk.line((0.0, 0.0), (0.78 * math.sin(minute), -0.78 * math.cos(minute)), thickness=1.3)
    sk.circle((0.0, 0.0), 0.06, fill=INK)


def _pentagons(img: np.ndarray) -> None:
    """The MMSE's two intersecting pentagons, outlines only (as the patient is to copy them)."""
    left, right = pentagon_pair()
    pts = np.vstack([left, right])
    (x0, y0), (x1, y1) = pts.min(axis=0), pts.max(axis=0)
    sk = _Sketch(img, (x0, y0, x1, y1))
    sk.polygon(left)
    sk.polygon(right)


_DRAWERS: dict[str, Callable[[np.ndarray], None]] = {
    "pencil": _pencil, "watch": _watch, "pentagons": _pentagons}
