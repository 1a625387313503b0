"""Drawings on a tablet: strokes, what a simulated patient draws, and the strokes as an image.

A drawing is a list of strokes, each the points a finger or stylus went
through from touching the screen to lifting off, in the canvas's pixels
(x right, y down; a tablet's canvas is (1280, 800) by default).

:func:`sim_strokes` is what a simulated patient draws when asked to copy the
MMSE's intersecting pentagons, or to write a sentence: hand-drawn (sides a
little bowed, corners a little off, the line wavering), different with each
seed, and the same for the same seed. :func:`render_strokes` draws strokes as
ink on white, for the figure's scorer (``clarc.pelea.figures``) and for the
clinician's report.

>>> strokes = sim_strokes("pentagons", seed=3)
>>> len(strokes) >= 2, all(len(s) > 10 for s in strokes)
(True, True)
>>> render_strokes(strokes).shape
(800, 1280)
>>> sim_strokes("nothing")
[]
"""

from __future__ import annotations

import math
import unicodedata
from collections.abc import Callable, Sequence

import cv2
import numpy as np

from hal.pictures import pentagon_pair

__all__ = ["KINDS", "PlainStrokes", "Stroke", "plain_strokes", "render_strokes", "sim_strokes"]

Stroke = list[tuple[float, float]]
"""One stroke: the points from touch to lift, in the canvas's pixels (x right, y down)."""

PlainStrokes = list[list[list[float]]]
"""Strokes as plain lists (``[[[x, y], ...], ...]``), as an event carries them (JSON)."""

KINDS: tuple[str, ...] = ("pentagons", "tremor", "one_pentagon", "apart", "squares", "scribble",
                          "nothing", "text")
"""What :func:`sim_strokes` can draw: a correct copy of the MMSE's figure (``pentagons``, and
``tremor``: the same with a shaking hand), wrong copies (``one_pentagon``, ``apart``: two
pentagons that do not touch, ``squares``: two overlapping four-sided figures, ``scribble``,
``nothing``: no strokes at all), and handwriting (``text``)."""

_SHIFT = 3  # OpenCV's fixed-point bits for sub-pixel stroke points
Size = tuple[int, int]


def sim_strokes(kind: str, *, size: Size = (1280, 800), seed: int = 0,
                text: str = "") -> list[Stroke]:
    """What a simulated patient draws on a canvas of ``size`` (width, height) pixels.

    Args:
        kind: one of :data:`KINDS`.
        size: the canvas, (width, height) in pixels.
        seed: varies the drawing (its size, place, rotation, the hand's wavering); the same seed
            gives the same strokes.
        text: what is written, for ``kind="text"`` (letters without accents: the stroke font has
            none; lines are wrapped to the canvas).

    Raises:
        ValueError: an unknown kind, a canvas too small, or ``text`` missing for ``"text"``.
    """
    if kind not in _KINDS:
        raise ValueError(f"unknown drawing {kind!r}; known: {', '.join(KINDS)}")
    w, h = size
    if w < 50 or h < 50:
        raise ValueError(f"a canvas of {w} x {h} pixels is too small to draw on")
    if kind == "text" and not text.strip():
        raise ValueError('sim_strokes("text") needs the text to write: text="..."')
    rng = np.random.default_rng([seed, KINDS.index(kind)])
    strokes = _KINDS[kind](_Hand(rng, (w, h)), text)
    return [[(round(float(x), 1), round(float(y), 1)) for x, y in s] for s in strokes]


def render_strokes(strokes: Sequence[Stroke], size: Size = (1280, 800),
                   thickness: int = 4) -> np.ndarray:
    """``strokes`` as black ink on white: a grey (uint8) image of ``size`` (width, height).

    A stroke of one point is a dot.

    Raises:
        ValueError: a stroke that is not a list of (x, y) points.
    """
    w, h = size
    img = np.full((h, w), 255, np.uint8)
    thickness = max(1, int(thickness))
    for stroke in strokes:
        pts = _points(stroke)
        if len(pts) == 0:
            continue
        fixed = np.round(pts * (1 << _SHIFT)).astype(np.int32).reshape(-1, 1, 2)
        if len(pts) == 1:
            centre = (int(fixed[0, 0, 0]), int(fixed[0, 0, 1]))
            cv2.circle(img, centre, max(1, thickness // 2) << _SHIFT, 0, -1, cv2.LINE_AA, _SHIFT)
        else:
            cv2.polylines(img, [fixed], False, 0, thickness, cv2.LINE_AA, _SHIFT)
    return img


MAX_POINTS = 20_000
"""The most points a drawing keeps (a finger sampled at 60 Hz for 90 s gives about 5,400):
a device that reports more is thinned evenly, so one drawing cannot flood the DSR."""


def thinned(strokes: PlainStrokes, max_points: int = MAX_POINTS) -> PlainStrokes:
    """``strokes`` with at most ``max_points`` points, every stroke keeping its ends.

    >>> [len(s) for s in thinned([[[float(i), 0.0] for i in range(10)]] * 3, 12)]
    [4, 4, 4]
    """
    total = sum(len(s) for s in strokes)
    if total <= max_points:
        return strokes
    step = -(-total // max_points)  # ceiling
    out = [s[::step] + ([s[-1]] if (len(s) - 1) % step else []) for s in strokes]
    while sum(len(s) for s in out) > max_points and any(len(s) > 2 for s in out):
        out = [s[::2] + ([s[-1]] if (len(s) - 1) % 2 else []) if len(s) > 2 else s for s in out]
    return out[:max_points]  # more strokes than points allowed: the first ones


def plain_strokes(strokes: Sequence[Sequence[Sequence[float]]],
                  size: Size | None = None) -> PlainStrokes:
    """``strokes`` as plain lists of ``[x, y]`` floats rounded to 0.1 pixel (JSON-friendly).

    Args:
        size: the canvas (width, height): points off it are moved onto its edge, as a
            touchscreen reports them (default: left as they are).

    Raises:
        ValueError: a stroke that is not a list of (x, y) points, or strokes given as one
            string.
    """
    if isinstance(strokes, (str, bytes)):
        raise ValueError(f"strokes are lists of (x, y) points, not {strokes!r:.60}")
    out = []
    for stroke in strokes:
        pts = _points(stroke)
        if size is not None:
            pts = np.clip(pts, 0.0, [float(size[0]), float(size[1])])
        out.append([[round(float(x), 1), round(float(y), 1)] for x, y in pts])
    return out


def _points(stroke: Sequence[Sequence[float]]) -> np.ndarray:
    try:
        pts = np.asarray(stroke, np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"a stroke is a list of (x, y) points, not {stroke!r:.60}") from e
    if pts.size == 0:
        return pts.reshape(0, 2)
    if pts.ndim != 2 or pts.shape[1] != 2 or not np.isfinite(pts).all():
        raise ValueError(f"a stroke is a list of (x, y) points, not {stroke!r:.60}")
    return pts


class _Hand:
    """A patient's hand: it draws straight lines a little bowed and wavering, corners a little off.

    Attributes:
        rng: the drawing's randomness (from its seed).
        size: the canvas (width, height).
        tremor: the amplitude of a shaking hand's oscillation, as a share of the figure's size.
    """

    step = 3.0  # pixels between a stroke's points

    def __init__(self, rng: np.random.Generator, size: Size) -> None:
        self.rng, self.size = rng, size
        self.tremor = 0.0
        self.figure_size = min(size) / 2  # set by placement()

    def placement(self, width_units: float, height_units: float,
                  rotate: float = 25.0) -> Callable[[np.ndarray], np.ndarray]:
        """Where a figure of the model's size goes: scale (a random share of the canvas),
        rotation (up to ``rotate`` degrees either way) and place, as a function of model points."""
        w, h = self.size
        share = self.rng.uniform(0.35, 0.8)
        scale = min(share * w / width_units, share * h / height_units)
        angle = math.radians(self.rng.uniform(-rotate, rotate))
        c, s = math.cos(angle), math.sin(angle)
        half = 0.5 * scale * math.hypot(width_units, height_units)  # room the figure may need
        cx = w / 2 + self.rng.uniform(-1, 1) * max(0.0, w / 2 - half) * 0.5
        cy = h / 2 + self.rng.uniform(-1, 1) * max(0.0, h / 2 - half) * 0.5
        self.figure_size = scale * max(width_units, height_units)

        def place(p: np.ndarray) -> np.ndarray:
            x, y = p[..., 0] * scale, p[..., 1] * scale
            return np.stack([cx + c * x - s * y, cy + s * x + c * y], axis=-1)

        return place

    def irregular(self, vertices: np.ndarray, amount: float = 0.05) -> np.ndarray:
        """``vertices`` (model units, radius about 1) each moved a little, as a hand places them."""
        moves = self.rng.normal(0, amount, vertices.shape)
        return vertices + np.clip(moves, -2 * amount, 2 * amount)

    def polygon(self, vertices: np.ndarray) -> list[np.ndarray]:
        """A closed polygon through ``vertices`` (pixels), drawn as a hand does: in one stroke,
        sometimes two, starting at a corner, the end meeting the start."""
        n = len(vertices)
        start = int(self.rng.integers(n))
        order = np.roll(vertices, -start, axis=0)
        sides = [self.line(order[i], order[(i + 1) % n])[1 if i else 0:] for i in range(n)]
        sides[-1][-1] += self.rng.normal(0, 0.003 * self.figure_size, 2)  # not quite at the start
        if self.rng.random() < 0.3:  # lifted the finger at a corner, went on from there
            cut = int(self.rng.integers(1, n))
            return [np.vstack(sides[:cut]), np.vstack(sides[cut:])]
        return [np.vstack(sides)]

    def line(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """A hand-drawn line from ``a`` to ``b`` (pixels): bowed, wavering, with a tremor if any."""
        length = float(np.hypot(*(b - a)))
        n = max(2, int(length / self.step) + 1)
        t = np.linspace(0.0, 1.0, n)
        along = (b - a) / max(length, 1e-9)
        normal = np.array([-along[1], along[0]])
        bow = self.rng.normal(0, 0.012) * length * np.sin(math.pi * t)
        waver = sum(self.rng.normal(0, 0.0025) * self.figure_size * np.sin(math.pi * t)
                    * np.sin(math.pi * k * t + self.rng.uniform(0, 2 * math.pi)) for k in (2, 3))
        pts = a + np.outer(t, b - a) + np.outer(bow + waver, normal)
        if self.tremor:
            s = t * length
            wavelength = self.rng.uniform(18, 30)  # pixels: a 4-6 Hz shake at a drawing pace
            swell = 1 + 0.3 * np.sin(s / 40 + self.rng.uniform(0, 6))  # the shake comes and goes
            amp = self.tremor * self.figure_size * swell
            phase = self.rng.uniform(0, 2 * math.pi, 2)
            pts += np.stack([amp * np.sin(2 * math.pi * s / wavelength + phase[0]),
                             amp * np.sin(2 * math.pi * s / (1.3 * wavelength) + phase[1])], axis=1)
        return pts


def _pair(hand: _Hand, left: np.ndarray, right: np.ndarray) -> list[np.ndarray]:
    """Two polygons (model units), irregular, placed together on the canvas, each drawn by hand."""
    both = np.vstack([left, right])
    span = both.max(axis=0) - both.min(axis=0)
    middle = (both.max(axis=0) + both.min(axis=0)) / 2
    place = hand.placement(float(span[0]), float(span[1]))
    return [s for poly in (left, right) for s in hand.polygon(place(hand.irregular(poly) - middle))]


def _pentagons(hand: _Hand, text: str) -> list[np.ndarray]:
    left, right = pentagon_pair()
    return _pair(hand, left, right)


def _tremor(hand: _Hand, text: str) -> list[np.ndarray]:
    hand.tremor = hand.rng.uniform(0.0025, 0.0045)
    return _pentagons(hand, text)


def _one_pentagon(hand: _Hand, text: str) -> list[np.ndarray]:
    left, _ = pentagon_pair()
    left = left - left.mean(axis=0)
    place = hand.placement(2.0, 2.0, rotate=180.0)
    return hand.polygon(place(hand.irregular(left)))


def _apart(hand: _Hand, text: str) -> list[np.ndarray]:
    left, right = pentagon_pair()
    gap = hand.rng.uniform(0.4, 1.2)  # the tips end 0.9 to 1.7 model units apart
    return _pair(hand, left - [gap / 2 + 0.5, 0.0], right + [gap / 2 + 0.5, 0.0])


def _squares(hand: _Hand, text: str) -> list[np.ndarray]:
    """Two squares standing on a corner, each corner inside the other: the pentagons' layout
    with four sides each (the overlap is four-sided too)."""
    d = 0.7
    left = np.array([(-d + math.cos(a), math.sin(a)) for a in np.arange(4) * math.pi / 2])
    right = np.array([(d + math.cos(a), -0.1 + math.sin(a))
                      for a in math.pi + np.arange(4) * math.pi / 2])
    return _pair(hand, left, right)


def _scribble(hand: _Hand, text: str) -> list[np.ndarray]:
    """Curling lines that wander and loop, as a hand scribbles: no straight sides."""
    w, h = hand.size
    centre = np.array([w / 2, h / 2])
    strokes = []
    for _ in range(int(hand.rng.integers(1, 4))):
        p = centre + hand.rng.uniform(-0.2, 0.2, 2) * [w, h]
        heading = hand.rng.uniform(0, 2 * math.pi)
        radius = hand.rng.uniform(0.03, 0.08) * min(w, h)  # how tight the curls are
        pts = [p.copy()]
        for i in range(int(hand.rng.integers(200, 500))):
            heading += hand.step / radius * (1.2 + math.sin(i / 25)) * (1 if (i // 90) % 2 else -1)
            heading += hand.rng.normal(0, 0.05)
            to_centre = centre - p
            if np.hypot(*to_centre) > 0.3 * min(w, h):  # turn back toward the middle
                heading += 0.15 * math.sin(math.atan2(to_centre[1], to_centre[0]) - heading)
            p = p + hand.step * np.array([math.cos(heading), math.sin(heading)])
            pts.append(p.copy())
        strokes.append(np.array(pts))
    return strokes


def _nothing(hand: _Hand, text: str) -> list[np.ndarray]:
    return []


def _text(hand: _Hand, text: str) -> list[np.ndarray]:
    """``text`` in a handwriting (OpenCV's single-stroke script font), lines wrapped to the
    canvas, a little slanted and uneven; each stroke traced from the font's lines."""
    w, h = hand.size
    plain = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    font, margin = cv2.FONT_HERSHEY_SCRIPT_SIMPLEX, 0.06 * w
    scale = hand.rng.uniform(0.08, 0.11) * h / 22  # the letters' height: a share of the canvas
    while True:
        lines = _wrap(plain.split(), font, scale, w - 2 * margin)
        line_h = 2.0 * 22 * scale
        if len(lines) * line_h <= h - 2 * margin or scale < 0.3:
            break
        scale *= 0.85
    strokes = []
    top = (h - len(lines) * line_h) / 2 + 0.7 * line_h
    for i, line in enumerate(lines):
        slope = math.tan(math.radians(hand.rng.uniform(-2.5, 2.5)))
        origin = np.array([margin + hand.rng.uniform(0, 0.03) * w, top + i * line_h])
        for stroke in _trace_text(line, font, scale):
            pts = stroke + origin
            pts[:, 1] += slope * (pts[:, 0] - margin)
            strokes.append(pts)
    return strokes


def _wrap(words: list[str], font: int, scale: float, width: float) -> list[str]:
    lines: list[str] = []
    for word in words:
        candidate = f"{lines[-1]} {word}" if lines else word
        if lines and cv2.getTextSize(candidate, font, scale, 1)[0][0] <= width:
            lines[-1] = candidate
        else:
            lines.append(word)
    return lines


def _trace_text(line: str, font: int, scale: float) -> list[np.ndarray]:
    """The strokes of ``line`` in a stroke font, traced from its one-pixel-wide lines drawn at
    twice the size; points relative to the line's origin (the left of its baseline)."""
    zoom = 2
    (tw, th), base = cv2.getTextSize(line, font, scale * zoom, 1)
    pad = 4
    img = np.zeros((th + base + 2 * pad, tw + 2 * pad), np.uint8)
    cv2.putText(img, line, (pad, pad + th), font, scale * zoom, 255, 1, cv2.LINE_8)
    paths = _trace(img > 0)
    return [(p[:, ::-1].astype(np.float64) - [pad, pad + th]) / zoom for p in paths]


_STEPS = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]


def _trace(mask: np.ndarray) -> list[np.ndarray]:
    """One-pixel-wide lines (a boolean mask) as paths of (row, col) points.

    Neighbouring pixels are linked (a diagonal only where no straight link goes round it);
    each path starts at an end or a fork and goes straight on through forks, and every link
    is in one path.
    """
    on = {(int(r), int(c)) for r, c in zip(*np.nonzero(mask))}
    links: dict[tuple[int, int], set[tuple[int, int]]] = {p: set() for p in on}
    for r, c in on:
        for dr, dc in _STEPS:
            q = (r + dr, c + dc)
            if q not in on:
                continue
            if dr and dc and ((r + dr, c) in on or (r, c + dc) in on):
                continue  # a corner already joined through a straight neighbour
            links[(r, c)].add(q)
    paths = []
    ends_first = sorted(links, key=lambda p: (len(links[p]) % 2 == 0, p))
    for start in ends_first:
        while links[start]:
            paths.append(_walk(links, start))
    return paths


def _walk(links: dict[tuple[int, int], set[tuple[int, int]]], p: tuple[int, int]) -> np.ndarray:
    """The path from ``p`` along links not walked yet, straight on where it can; removes them."""
    path, (dr, dc) = [p], (0, 0)
    while links[p]:
        r, c = p
        q = max(sorted(links[p]), key=lambda q: (q[0] - r) * dr + (q[1] - c) * dc)
        links[p].discard(q)
        links[q].discard(p)
        dr, dc = q[0] - r, q[1] - c
        path.append(q)
        p = q
    simple = cv2.approxPolyDP(np.array(path, np.int32).reshape(-1, 1, 2), 0.7, False)
    return simple.reshape(-1, 2)


_KINDS: dict[str, Callable[[_Hand, str], list[np.ndarray]]] = {
    "pentagons": _pentagons, "tremor": _tremor, "one_pentagon": _one_pentagon, "apart": _apart,
    "squares": _squares, "scribble": _scribble, "nothing": _nothing, "text": _text}
