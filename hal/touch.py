"""Touchscreens: the robot's chest panel and the patient's answer tablet.

A :class:`TouchScreen` shows a text with numbered options and reports which
option the patient touched. Options are numbered from 1 in the order they
were given to :meth:`TouchScreen.show`, which is the protocol's order, so
``touched(option=2)`` means the second option shown. It may also show
pictures (:mod:`hal.pictures`: the objects to name, the figure to copy) and
a canvas: a white area the patient draws on with a finger, and a "Done"
button that hands the drawing in.

Events (``source`` is the device's role, ``panel`` or ``tablet``):

- ``shown(text=..., options=[...], title=...)`` when something is shown, with
  ``pictures=[...]`` when pictures are shown and ``canvas=True`` when a canvas
  is (so a screen of text and options reports just what it did before);
- ``cleared()`` when the screen is blanked;
- ``touched(option=N)`` when a shown option is touched;
- ``ignored_touch(option=N, reason=...)`` when a touch hit nothing: no such
  option on screen, or nothing shown;
- ``drawn(strokes=[[[x, y], ...], ...])`` when the patient hands a drawing in
  (presses Done): its strokes, in the canvas's pixels (:attr:`TouchScreen.canvas_size`,
  x right, y down), rounded to 0.1 pixel;
- ``ignored_drawing(reason=...)`` when a drawing was made with no canvas shown.

The simulated screens (:class:`SimPanel`, :class:`SimTablet`) are driven by
:meth:`SimTouchScreen.press`, which schedules a touch, and
:meth:`SimTouchScreen.draw`, which schedules a drawing; each is reported when
its time comes, on the screen's clock (``clock.call_at``). They never sleep,
so they run on a virtual clock as well as on a real one.
"""

from __future__ import annotations

import bisect
import heapq
import math
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from hal.base import Device, Event, Sink
from hal.capabilities import Drawable, Pressable, Screen
from hal.clock import Alarm, Clock
from hal.drawing import PlainStrokes, Stroke, plain_strokes, thinned
from hal.pictures import PICTURES, draw_pictures

BGR = tuple[int, int, int]


@dataclass(frozen=True)
class Shown:
    """What a screen shows, and since when (clock time).

    Attributes:
        pictures: the names of the pictures shown (:data:`hal.pictures.PICTURES`).
        canvas: whether a canvas to draw on is shown.
    """

    text: str
    options: tuple[str, ...] = ()
    title: str = ""
    since: float = 0.0
    pictures: tuple[str, ...] = ()
    canvas: bool = False

    def has_option(self, option: int) -> bool:
        """Whether ``option`` (1-based) is one of the buttons shown."""
        return 1 <= option <= len(self.options)


class TouchScreen(Device):
    """A screen that shows a text, numbered options, pictures and a canvas; reports touches
    and drawings.

    Subclasses for real hardware override the hooks :meth:`_on_show` and
    :meth:`_on_clear` (draw on the screen) and call :meth:`_touched` when the
    hardware reports a touch, :meth:`_drawn` when the patient presses Done on a
    canvas (with the strokes in :attr:`canvas_size`'s pixels, as
    :func:`hal.drawing.plain_strokes` gives them). :meth:`render` draws what is
    shown as an image, for the recorder and the session report.
    """

    capabilities = Device.capabilities + (Screen,)
    supports = frozenset({"show", "clear", "touch", "render", "pictures", "canvas"})

    #: Size of :meth:`render`'s image, (width, height) in pixels.
    size: tuple[int, int] = (800, 480)
    #: Buttons per row in :meth:`render`.
    columns: int = 2
    #: Share of the screen's height given to the text (the rest is buttons).
    text_share: float = 0.4
    font_scale: float = 0.8
    button_font_scale: float = 0.9
    #: How long a touched button stays highlighted in :meth:`render` [s].
    highlight_for: float = 0.4

    background: BGR = (40, 30, 25)
    foreground: BGR = (245, 245, 245)
    title_bar: BGR = (120, 70, 30)
    button: BGR = (70, 130, 40)
    button_touched: BGR = (40, 200, 255)
    paper: BGR = (255, 255, 255)
    ink: BGR = (20, 20, 20)
    #: The label of the button that hands a drawing in.
    done_label: str = "Done"

    def __init__(self, *, clock: Clock | None = None, emit: Sink | None = None,
                 **options: Any) -> None:
        super().__init__(clock=clock, emit=emit, **options)
        self._shown: Shown | None = None
        self._last_touch: tuple[int, float] | None = None  # option, time
        self._ink: list[Stroke] = []  # the strokes handed in on the canvas shown

    @property
    def shown(self) -> Shown | None:
        """What the screen shows now, or None when it is blank."""
        return self._shown

    @property
    def canvas_size(self) -> tuple[int, int]:
        """The canvas's (width, height) in pixels: the frame of a drawing's strokes.

        It is the screen's :attr:`size`; the canvas drawn in :meth:`render` is
        that frame scaled to fit below the text.
        """
        return self.size

    def show(self, text: str, options: Sequence[str] = (), title: str = "",
             picture: str | Sequence[str] = (), canvas: bool = False, *,
             pictures: str | Sequence[str] = ()) -> Shown:
        """Show ``text`` with ``options`` as buttons (numbered from 1), replacing what was shown.

        Args:
            picture: a picture's name, or several (:data:`hal.pictures.PICTURES`), drawn side
                by side under the text; ``pictures`` is the same (the name of
                :attr:`Shown.pictures`): give one or the other.
            canvas: show a canvas to draw on, and a Done button; what the patient draws is
                reported as ``drawn(strokes=...)``.

        Emits ``shown(text, options, title)``, with ``pictures`` and ``canvas`` when shown.

        Raises:
            TypeError: a text, title or option that is not a string.
            ValueError: an unknown picture.
        """
        if not isinstance(text, str) or not isinstance(title, str):
            raise TypeError("show() takes a text and a title that are strings")
        if isinstance(options, str) or not all(isinstance(o, str) for o in options):
            raise TypeError(f"show() takes options as a list of strings, not {options!r}")
        if picture and pictures:
            raise TypeError("show() takes picture or pictures, not both")
        names = _picture_names(picture or pictures)
        shown = Shown(text, tuple(options), title, self.clock.now(), names, bool(canvas))
        self._shown = shown
        self._last_touch = None
        self._ink = []
        self._on_show(shown)
        extra: dict[str, Any] = {}
        if names:
            extra["pictures"] = list(names)
        if shown.canvas:
            extra["canvas"] = True
        self.emit("shown", text=text, options=list(shown.options), title=title, **extra)
        return shown

    def clear(self) -> None:
        """Blank the screen; emits ``cleared()`` (nothing when it was blank already)."""
        if self._shown is None:
            return
        self._shown = None
        self._last_touch = None
        self._ink = []
        self._on_clear()
        self.emit("cleared")

    # Hooks for the hardware.

    def _on_show(self, shown: Shown) -> None:
        """Draw ``shown`` on the device."""

    def _on_clear(self) -> None:
        """Blank the device."""

    def _touched(self, option: int, at: float, screen: Shown | None,
                 delivered: float | None = None) -> Event:
        """Judge a touch at time ``at`` against ``screen`` (what was shown then) and report it.

        ``delivered`` is when the device reports it (``at`` plus its latency);
        the event is stamped with that time.
        """
        t = at if delivered is None else delivered
        if screen is None:
            return self.emit_at(t, "ignored_touch", option=option, reason="nothing shown")
        if not screen.has_option(option):
            n = len(screen.options)
            reason = f"option {option} is not shown ({n} option{'s' if n != 1 else ''})"
            return self.emit_at(t, "ignored_touch", option=option, reason=reason)
        if screen is self._shown:
            self._last_touch = (option, at)
        return self.emit_at(t, "touched", option=option)

    def _drawn(self, strokes: PlainStrokes, at: float, screen: Shown | None,
               delivered: float | None = None) -> Event:
        """Judge a drawing handed in at time ``at`` against ``screen`` (what was shown then)
        and report it; ``delivered`` as for :meth:`_touched`. Hardware calls this when the
        patient presses Done."""
        t = at if delivered is None else delivered
        if screen is None:
            return self.emit_at(t, "ignored_drawing", reason="nothing shown")
        if not screen.canvas:
            return self.emit_at(t, "ignored_drawing", reason="no canvas shown to draw on")
        strokes = thinned(strokes)
        if screen is self._shown:
            self._ink.extend([(x, y) for x, y in stroke] for stroke in strokes)
        return self.emit_at(t, "drawn", strokes=strokes)

    def _strokes_shown(self, now: float) -> list[Stroke]:
        """The strokes on the canvas at ``now``, for :meth:`render`."""
        return self._ink

    # Rendering.

    def render(self, now: float | None = None) -> np.ndarray:
        """What the screen shows, as a BGR image of :attr:`size`.

        From the top: the title bar, the text, the pictures (white cards), then the canvas
        with the strokes drawn on it and the Done button, or the option buttons. A button
        touched less than :attr:`highlight_for` seconds before ``now`` (default: the clock's
        now) is drawn highlighted. Text is drawn with OpenCV's Hershey fonts, which have no
        accents: accented letters are drawn without them.
        """
        now = self.clock.now() if now is None else now
        w, h = self.size
        img = np.empty((h, w, 3), np.uint8)
        img[:] = self.background
        shown = self._shown
        if shown is None:
            return img
        margin = int(0.03 * w)
        top = margin
        if shown.title:
            bar = int(0.13 * h)
            cv2.rectangle(img, (0, 0), (w, bar), self.title_bar, -1)
            _put_lines(img, _wrap(_ascii(shown.title), self.font_scale, w - 2 * margin),
                       (margin, 0, w - 2 * margin, bar), self.font_scale, self.foreground,
                       centre=False)
            top = bar + margin
        layout = self._layout(shown, top)
        x, y, bw, bh = layout.text
        if bh > 0:
            _put_lines(img, _wrap(_ascii(shown.text), self.font_scale, bw), layout.text,
                       self.font_scale, self.foreground, centre=False)
        x, y, bw, bh = layout.pictures
        if shown.pictures and bw >= len(shown.pictures) and bh > 0:
            img[y:y + bh, x:x + bw] = draw_pictures(shown.pictures, bw, bh)
        if shown.canvas:
            self._render_canvas(img, layout.canvas, now)
        touched = None
        if self._last_touch is not None and 0 <= now - self._last_touch[1] < self.highlight_for:
            touched = self._last_touch[0]
        labels = [f"{i + 1}. {o}" for i, o in enumerate(shown.options)]
        for i, box in enumerate(layout.buttons):
            colour = self.button_touched if touched == i + 1 else self.button
            self._button(img, box, labels[i] if i < len(labels) else self.done_label, colour)
        return img

    def _button(self, img: np.ndarray, box: tuple[int, int, int, int], label: str,
                colour: BGR) -> None:
        x, y, bw, bh = box
        cv2.rectangle(img, (x, y), (x + bw, y + bh), colour, -1)
        cv2.rectangle(img, (x, y), (x + bw, y + bh), self.foreground, 2)
        _put_lines(img, _wrap(_ascii(label), self.button_font_scale, bw - 20),
                   (x + 10, y, bw - 20, bh), self.button_font_scale, self.foreground, centre=True)

    def _render_canvas(self, img: np.ndarray, box: tuple[int, int, int, int], now: float) -> None:
        """The canvas (the frame of :attr:`canvas_size`, scaled into ``box``) and its strokes."""
        x, y, bw, bh = box
        cv2.rectangle(img, (x, y), (x + bw, y + bh), self.paper, -1)
        cw, ch = self.canvas_size
        scale = bw / cw
        thickness = max(2, round(4 * scale))
        for stroke in self._strokes_shown(now):
            pts = np.asarray(stroke, np.float64).reshape(-1, 2) * scale + (x, y)
            fixed = np.round(pts * 8).astype(np.int32).reshape(-1, 1, 2)
            if len(fixed) == 1:
                cv2.circle(img, (int(fixed[0, 0, 0]), int(fixed[0, 0, 1])), thickness * 4,
                           self.ink, -1, cv2.LINE_AA, 3)
            elif len(fixed) > 1:
                cv2.polylines(img, [fixed], False, self.ink, thickness, cv2.LINE_AA, 3)

    def _layout(self, shown: Shown, top: int) -> _Layout:
        """Where the text, pictures, canvas and buttons of ``shown`` go, below ``top``."""
        w, h = self.size
        margin, gap = int(0.03 * w), int(0.02 * w)
        inner = w - 2 * margin
        if shown.canvas:
            # a line or two of text, the pictures if any, the canvas, and a row of buttons:
            # the options, then Done
            row = max(1, int(0.11 * h))
            text_h = int(0.1 * h) if shown.text else 0
            pictures_h = int(0.22 * h) if shown.pictures else 0
            bottom = h - margin - row - gap
            text = (margin, top, inner, text_h)
            pictures = (margin, top + text_h, inner, pictures_h)
            area_top = top + text_h + pictures_h + (gap if text_h or pictures_h else 0)
            canvas = _fit(self.canvas_size, (margin, area_top, inner, max(1, bottom - area_top)))
            n = len(shown.options) + 1
            bw = (inner - (n - 1) * gap) // n
            buttons = [(margin + i * (bw + gap), h - margin - row, bw, row) for i in range(n)]
            return _Layout(text, pictures, canvas, buttons)
        zone_bottom = h - margin
        if shown.options:
            share = max(self.text_share, 0.6) if shown.pictures else self.text_share
            zone_bottom = max(int(h * share), top + 1)
        zone = zone_bottom - top
        if shown.pictures:
            text_h = int(0.3 * zone) if shown.text else 0
            space = gap if text_h else 0
            text = (margin, top, inner, text_h)
            pictures = (margin, top + text_h + space, inner, max(0, zone - text_h - space))
        else:
            text = (margin, top, inner, max(zone, 1))
            pictures = (margin, zone_bottom, inner, 0)
        buttons = self._button_boxes(len(shown.options), zone_bottom)
        return _Layout(text, pictures, (margin, zone_bottom, inner, 0), buttons)

    def _button_boxes(self, n: int, top: int) -> list[tuple[int, int, int, int]]:
        """Boxes (x, y, width, height) of ``n`` buttons below ``top``, :attr:`columns` a row."""
        if n == 0:
            return []
        w, h = self.size
        margin, gap = int(0.03 * w), int(0.02 * w)
        cols = min(self.columns, n)
        rows = math.ceil(n / cols)
        bw = (w - 2 * margin - (cols - 1) * gap) // cols
        bh = max(1, (h - top - margin - (rows - 1) * gap) // rows)
        return [(margin + (i % cols) * (bw + gap), top + (i // cols) * (bh + gap), bw, bh)
                for i in range(n)]


class SimTouchScreen(TouchScreen):
    """A simulated touchscreen: touches are scheduled with :meth:`press`.

    A touch is judged against what was shown at the instant of the touch
    (an option not on screen, or a blank screen: ``ignored_touch``) and
    reported ``latency`` seconds later, as a touch controller does: the
    screen wakes on its clock then, and the event is stamped with that time.

    Args:
        latency: seconds from the touch to its event (default: the class's
            :attr:`default_latency`).
    """

    capabilities = TouchScreen.capabilities + (Pressable, Drawable)
    supports = TouchScreen.supports | {"draw"}
    default_latency: float = 0.05

    def __init__(self, *, clock: Clock | None = None, emit: Sink | None = None,
                 latency: float | None = None) -> None:
        super().__init__(clock=clock, emit=emit)
        self.latency = self.default_latency if latency is None else float(latency)
        if self.latency < 0:
            raise ValueError(f"latency must not be negative, got {latency}")
        # (due, seq, at, what): a touch's option, or a drawing's strokes
        self._pending: list[tuple[float, int, float, int | PlainStrokes]] = []
        self._seq = 0
        # What was shown since when, kept as far back as a pending touch needs.
        self._screens: list[tuple[float, Shown | None]] = [(-math.inf, None)]
        self._alarm = Alarm(self.clock, self._report_due)

    def press(self, option: int, at: float | None = None) -> float:
        """Schedule a touch on ``option`` (1-based) at clock time ``at`` (default: now).

        A time already past means now. Returns when the touch will be
        reported (``at`` plus the latency), on the clock.
        """
        if isinstance(option, bool) or not isinstance(option, int):
            raise TypeError(f"press() takes an option number, not {option!r}")
        return self._schedule(option, at)

    def draw(self, strokes: Sequence[Stroke], at: float | None = None) -> float:
        """Schedule a drawing handed in (Done pressed) at clock time ``at`` (default: now).

        ``strokes`` are in the canvas's pixels (:attr:`canvas_size`); points off the canvas
        are moved onto its edge, as a touchscreen reports them. The drawing is judged against
        what was shown at ``at``, as a touch is: ``drawn(strokes=...)`` if a canvas was
        shown, else ``ignored_drawing(reason=...)``. A time already past means now. Returns
        when it will be reported (``at`` plus the latency), on the clock.

        Raises:
            ValueError: a stroke that is not a list of (x, y) points.
        """
        return self._schedule(plain_strokes(strokes, self.canvas_size), at)

    def _schedule(self, what: int | PlainStrokes, at: float | None) -> float:
        now = self.clock.now()
        at = now if at is None else max(float(at), now)
        due = at + self.latency
        heapq.heappush(self._pending, (due, self._seq, at, what))
        self._seq += 1
        self._alarm.set(due)
        return due

    @property
    def pending(self) -> list[tuple[float, int]]:
        """Touches not reported yet, as (touch time, option), earliest first."""
        return [(at, what) for _, _, at, what in sorted(self._pending, key=_by_time)
                if isinstance(what, int)]

    def close(self) -> None:
        self._alarm.cancel()  # a touch not reported by now never will be
        super().close()

    def _report_due(self) -> None:
        """Report the touches and drawings due by the clock's now, in time order; wake for
        the next."""
        now = self.clock.now()
        while self._pending and self._pending[0][0] <= now:
            due, _, at, what = heapq.heappop(self._pending)
            if isinstance(what, int):
                self._touched(what, at, self._screen_at(at), delivered=due)
            else:
                self._drawn(what, at, self._screen_at(at), delivered=due)
        self._forget_screens()
        self._alarm.set(self._pending[0][0] if self._pending else None)

    def _on_show(self, shown: Shown) -> None:
        self._screens.append((shown.since, shown))
        self._forget_screens()

    def _on_clear(self) -> None:
        self._screens.append((self.clock.now(), None))
        self._forget_screens()

    def _strokes_shown(self, now: float) -> list[Stroke]:
        """The strokes handed in, and those drawn by ``now`` on this canvas, not reported yet."""
        drawn = [stroke for _, _, at, what in sorted(self._pending, key=_by_time)
                 if not isinstance(what, int) and at <= now and self._screen_at(at) is self._shown
                 for stroke in what]
        return self._ink + [[(x, y) for x, y in stroke] for stroke in drawn]

    def _screen_at(self, t: float) -> Shown | None:
        """What was shown at time ``t`` (the latest change at or before ``t``)."""
        i = bisect.bisect_right([since for since, _ in self._screens], t) - 1
        return self._screens[max(i, 0)][1]

    def _forget_screens(self) -> None:
        oldest = min((at for _, _, at, _ in self._pending), default=math.inf)
        keep = len(self._screens) - 1
        while keep > 0 and self._screens[keep][0] > oldest:
            keep -= 1
        del self._screens[:keep]


class SimPanel(SimTouchScreen):
    """The robot's chest touchscreen (simulated): a 7" panel, options as buttons in two columns."""

    role = "panel"
    size = (800, 480)
    columns = 2
    text_share = 0.45
    default_latency = 0.05


class SimTablet(SimTouchScreen):
    """The patient's answer tablet (simulated): a short text and big buttons, one per row.

    A tablet reports over the network, so its latency is higher than the panel's.
    """

    role = "tablet"
    size = (1280, 800)
    columns = 1
    text_share = 0.3
    font_scale = 1.0
    button_font_scale = 1.6
    default_latency = 0.12


@dataclass(frozen=True)
class _Layout:
    """Where a screen's parts go: boxes (x, y, width, height) in pixels."""

    text: tuple[int, int, int, int]
    pictures: tuple[int, int, int, int]
    canvas: tuple[int, int, int, int]
    buttons: list[tuple[int, int, int, int]]


def _fit(frame: tuple[int, int], box: tuple[int, int, int, int]) -> tuple[int, int, int, int]:
    """The largest box of ``frame``'s proportions centred in ``box``."""
    fw, fh = frame
    x, y, w, h = box
    scale = min(w / fw, h / fh)
    cw, ch = max(1, int(fw * scale)), max(1, int(fh * scale))
    return (x + (w - cw) // 2, y + (h - ch) // 2, cw, ch)


def _picture_names(names: str | Sequence[str]) -> tuple[str, ...]:
    """``names`` (one or several) as a tuple, each a known picture."""
    chosen = (names,) if isinstance(names, str) else tuple(names)
    unknown = [n for n in chosen if n not in PICTURES]
    if unknown:
        raise ValueError(f"unknown picture {unknown[0]!r}; known: {', '.join(PICTURES)}")
    return chosen


def _by_time(entry: tuple[float, int, float, object]) -> tuple[float, int]:
    return entry[0], entry[1]


def _ascii(text: str) -> str:
    """``text`` without accents, which the Hershey fonts cannot draw."""
    plain = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    return plain.replace("\n", " ")


_FONT = cv2.FONT_HERSHEY_SIMPLEX


def _wrap(text: str, scale: float, width: int) -> list[str]:
    """Split ``text`` into lines no wider than ``width`` pixels (a long word stays whole)."""
    lines: list[str] = []
    line = ""
    for word in text.split():
        candidate = f"{line} {word}" if line else word
        if line and cv2.getTextSize(candidate, _FONT, scale, 2)[0][0] > width:
            lines.append(line)
            line = word
        else:
            line = candidate
    if line:
        lines.append(line)
    return lines


def _put_lines(img: np.ndarray, lines: list[str], box: tuple[int, int, int, int], scale: float,
               colour: BGR, *, centre: bool) -> None:
    """Draw ``lines`` in ``box`` (x, y, width, height): vertically centred, shrunk to fit."""
    x, y, w, h = box
    if not lines:
        return
    line_h = cv2.getTextSize("Ag", _FONT, scale, 2)[0][1] * 1.8
    widest = max(cv2.getTextSize(s, _FONT, scale, 2)[0][0] for s in lines)
    fit = min(1.0, h / (line_h * len(lines)), w / widest if widest else 1.0)
    scale, line_h = scale * fit, line_h * fit
    thickness = max(1, round(2 * fit))
    y0 = y + (h - line_h * len(lines)) / 2 + line_h * 0.75
    for i, line in enumerate(lines):
        tw = cv2.getTextSize(line, _FONT, scale, thickness)[0][0]
        tx = x + (w - tw) // 2 if centre else x
        cv2.putText(img, line, (int(tx), int(y0 + i * line_h)), _FONT, scale, colour, thickness,
                    cv2.LINE_AA)
