"""Touchscreens: the robot's chest panel and the patient's answer tablet.

A :class:`TouchScreen` shows a text with numbered options and reports which
option the patient touched. Options are numbered from 1 in the order they
were given to :meth:`TouchScreen.show`, which is the protocol's order, so
``touched(option=2)`` means the second option shown.

Events (``source`` is the device's role, ``panel`` or ``tablet``):

- ``shown(text=..., options=[...], title=...)`` when something is shown;
- ``cleared()`` when the screen is blanked;
- ``touched(option=N)`` when a shown option is touched;
- ``ignored_touch(option=N, reason=...)`` when a touch hit nothing: no such
  option on screen, or nothing shown.

The simulated screens (:class:`SimPanel`, :class:`SimTablet`) are driven by
:meth:`SimTouchScreen.press`, which schedules a touch; each is reported when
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
from hal.capabilities import Pressable, Screen
from hal.clock import Alarm, Clock

BGR = tuple[int, int, int]


@dataclass(frozen=True)
class Shown:
    """What a screen shows, and since when (clock time)."""

    text: str
    options: tuple[str, ...] = ()
    title: str = ""
    since: float = 0.0

    def has_option(self, option: int) -> bool:
        """Whether ``option`` (1-based) is one of the buttons shown."""
        return 1 <= option <= len(self.options)


class TouchScreen(Device):
    """A screen that shows a text and numbered options and reports touches.

    Subclasses for real hardware override the hooks :meth:`_on_show` and
    :meth:`_on_clear` (draw on the screen) and call :meth:`_touched` when the
    hardware reports a touch. :meth:`render` draws what is shown as an image,
    for the recorder and the session report.
    """

    capabilities = Device.capabilities + (Screen,)
    supports = frozenset({"show", "clear", "touch", "render"})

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

    def __init__(self, *, clock: Clock | None = None, emit: Sink | None = None,
                 **options: Any) -> None:
        super().__init__(clock=clock, emit=emit, **options)
        self._shown: Shown | None = None
        self._last_touch: tuple[int, float] | None = None  # option, time

    @property
    def shown(self) -> Shown | None:
        """What the screen shows now, or None when it is blank."""
        return self._shown

    def show(self, text: str, options: Sequence[str] = (), title: str = "") -> Shown:
        """Show ``text`` with ``options`` as buttons (numbered from 1), replacing what was shown.

        Emits ``shown(text, options, title)``.
        """
        if not isinstance(text, str) or not isinstance(title, str):
            raise TypeError("show() takes a text and a title that are strings")
        if isinstance(options, str) or not all(isinstance(o, str) for o in options):
            raise TypeError(f"show() takes options as a list of strings, not {options!r}")
        shown = Shown(text, tuple(options), title, self.clock.now())
        self._shown = shown
        self._last_touch = None
        self._on_show(shown)
        self.emit("shown", text=text, options=list(shown.options), title=title)
        return shown

    def clear(self) -> None:
        """Blank the screen; emits ``cleared()`` (nothing when it was blank already)."""
        if self._shown is None:
            return
        self._shown = None
        self._last_touch = None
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

    # Rendering.

    def render(self, now: float | None = None) -> np.ndarray:
        """What the screen shows, as a BGR image of :attr:`size`.

        A button touched less than :attr:`highlight_for` seconds before
        ``now`` (default: the clock's now) is drawn highlighted. Text is
        drawn with OpenCV's Hershey fonts, which have no accents: accented
        letters are drawn without them.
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
        text_bottom = int(h * self.text_share) if shown.options else h - margin
        text_bottom = max(text_bottom, top + 1)
        _put_lines(img, _wrap(_ascii(shown.text), self.font_scale, w - 2 * margin),
                   (margin, top, w - 2 * margin, text_bottom - top), self.font_scale,
                   self.foreground, centre=False)
        touched = None
        if self._last_touch is not None and 0 <= now - self._last_touch[1] < self.highlight_for:
            touched = self._last_touch[0]
        for i, (x, y, bw, bh) in enumerate(self._button_boxes(len(shown.options), text_bottom)):
            colour = self.button_touched if touched == i + 1 else self.button
            cv2.rectangle(img, (x, y), (x + bw, y + bh), colour, -1)
            cv2.rectangle(img, (x, y), (x + bw, y + bh), self.foreground, 2)
            label = _ascii(f"{i + 1}. {shown.options[i]}")
            _put_lines(img, _wrap(label, self.button_font_scale, bw - 20), (x + 10, y, bw - 20, bh),
                       self.button_font_scale, self.foreground, centre=True)
        return img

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

    capabilities = TouchScreen.capabilities + (Pressable,)
    default_latency: float = 0.05

    def __init__(self, *, clock: Clock | None = None, emit: Sink | None = None,
                 latency: float | None = None) -> None:
        super().__init__(clock=clock, emit=emit)
        self.latency = self.default_latency if latency is None else float(latency)
        if self.latency < 0:
            raise ValueError(f"latency must not be negative, got {latency}")
        self._pending: list[tuple[float, int, float, int]] = []  # (due, seq, at, option)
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
        now = self.clock.now()
        at = now if at is None else max(float(at), now)
        due = at + self.latency
        heapq.heappush(self._pending, (due, self._seq, at, option))
        self._seq += 1
        self._alarm.set(due)
        return due

    @property
    def pending(self) -> list[tuple[float, int]]:
        """Touches not reported yet, as (touch time, option), earliest first."""
        return [(at, option) for _, _, at, option in sorted(self._pending)]

    def close(self) -> None:
        self._alarm.cancel()  # a touch not reported by now never will be
        super().close()

    def _report_due(self) -> None:
        """Report the touches due by the clock's now, in time order; wake for the next."""
        now = self.clock.now()
        while self._pending and self._pending[0][0] <= now:
            due, _, at, option = heapq.heappop(self._pending)
            self._touched(option, at, self._screen_at(at), delivered=due)
        self._forget_screens()
        self._alarm.set(self._pending[0][0] if self._pending else None)

    def _on_show(self, shown: Shown) -> None:
        self._screens.append((shown.since, shown))
        self._forget_screens()

    def _on_clear(self) -> None:
        self._screens.append((self.clock.now(), None))
        self._forget_screens()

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
