"""The patient's tablet as a web page: what the robot shows is a state a browser polls.

A :class:`WebTablet` is the tablet role's ``web`` backend. It shows nothing
itself: :meth:`~hal.touch.TouchScreen.show` and
:meth:`~hal.touch.TouchScreen.clear` keep what is shown as a :meth:`~WebTablet.state`
(a dict, with a ``version`` that grows on every change), which a page reads
from another thread (a web server's), long-polling with
:meth:`~WebTablet.wait_change`. A button pressed on the page comes back as
:meth:`~WebTablet.press` and a drawing handed in as :meth:`~WebTablet.draw`,
from that thread too: each is checked against what is shown now (refused with
:class:`PressRefused` when it cannot be on the screen), then handed to the
device's clock (``clock.call_at(clock.now(), ...)``), so its event
(``touched``, ``drawn``, or ``ignored_touch`` when the robot changed the
screen in between) is reported on the scheduler's thread, in its order, as
a touch on the real tablet is.

The web page itself is ``clarc.web.tablet``'s; the HAL knows nothing of it.

>>> from hal.clock import VirtualClock
>>> clock, events = VirtualClock(), []
>>> tablet = WebTablet(clock=clock, emit=events.append)
>>> tablet.show("", ["Independent", "Needs help"]).options
('Independent', 'Needs help')
>>> tablet.state()["options"], tablet.state()["version"]
(['Independent', 'Needs help'], 1)
>>> tablet.press(2)              # from a web request's thread
>>> clock.advance(0.0)           # the scheduler's next step
0.0
>>> str(events[-1])
'tablet.touched(option=2)'
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import Any

from hal.base import HALError, Sink
from hal.clock import Clock
from hal.drawing import PlainStrokes, plain_strokes
from hal.touch import Shown, TouchScreen

__all__ = ["PressRefused", "WebTablet"]


class PressRefused(HALError, ValueError):
    """A press or a drawing from the page that cannot be on the screen: nothing is shown,
    the option is not one of the buttons, no canvas is shown, or the page showed an older
    screen than the robot does now."""


class WebTablet(TouchScreen):
    """The answer tablet as a web page: big buttons, one per row, in a browser.

    Thread-safe where it meets the web: :meth:`state`, :meth:`wait_change`,
    :meth:`press` and :meth:`draw` may be called from any thread; ``show`` and
    ``clear`` come from the agents, on the scheduler's thread.

    Args:
        lang: the session's language, when the profile knows it; the session may set
            :attr:`lang` later. The page falls back to its own.
    """

    role = "tablet"
    supports = TouchScreen.supports | {"web", "draw"}
    # As the simulated tablet: render() draws what the page shows for the recorder and the report.
    size = (1280, 800)
    columns = 1
    text_share = 0.3
    font_scale = 1.0
    button_font_scale = 1.6

    def __init__(self, *, clock: Clock | None = None, emit: Sink | None = None,
                 lang: str | None = None) -> None:
        super().__init__(clock=clock, emit=emit)
        if lang is not None and not isinstance(lang, str):
            raise TypeError(f"lang is a language code such as 'en', not {lang!r}")
        self.lang = lang
        self._changed = threading.Condition()
        self._page: Shown | None = None  # what the page shows: written under _changed
        self._version = 0
        self._closed = False

    # -- the web side (any thread) ----------------------------------------------

    @property
    def version(self) -> int:
        """The number of changes to what is shown so far (0: nothing was ever shown)."""
        with self._changed:
            return self._version

    def state(self) -> dict[str, Any]:
        """What the page shows now, as plain data (JSON-ready).

        Keys: ``version`` (grows on every show and clear), ``shown`` (whether anything is),
        ``text``, ``title``, ``options`` (the buttons' labels, option 1 first), ``canvas``
        (whether a canvas to draw on is shown), ``canvas_size`` ([width, height], the
        frame of :meth:`draw`'s points), ``lang`` (the session's language, None when not
        known) and ``closed`` (the device was closed: the session is over).
        """
        with self._changed:
            return self._state()

    def wait_change(self, version: int, timeout: float) -> dict[str, Any]:
        """Block until the state's version is not ``version`` (or the device is closed), at
        most ``timeout`` seconds; the state then (the same version when it timed out)."""
        with self._changed:
            self._changed.wait_for(lambda: self._version != version or self._closed,
                                   max(0.0, float(timeout)))
            return self._state()

    def press(self, option: int, version: int | None = None) -> None:
        """The patient pressed button ``option`` (1-based) on the page.

        Args:
            version: the state's version the page showed when pressed; a press on a screen
                the robot has replaced since is refused (the finger was on another question).

        The touch is reported as ``touched(option=N)`` on the device's clock (the
        scheduler's thread, its next step), stamped with that time; if the robot changed
        the screen before then, as ``ignored_touch``.

        Raises:
            TypeError: ``option`` is not an int.
            PressRefused: nothing is shown, ``option`` is not one of the buttons, or
                ``version`` is not the screen's.
        """
        if isinstance(option, bool) or not isinstance(option, int):
            raise TypeError(f"press() takes an option number, not {option!r}")
        with self._changed:
            screen = self._check(version)
            if not screen.has_option(option):
                n = len(screen.options)
                raise PressRefused(f"option {option} is not on the tablet: it shows "
                                   f"{n} option{'s' if n != 1 else ''}"
                                   + (f" (1 to {n})" if n > 1 else ""))
        self.clock.call_at(self.clock.now(), lambda: self._deliver_touch(option, screen))

    def draw(self, strokes: Sequence[Sequence[Sequence[float]]], version: int | None = None) -> None:
        """The patient drew ``strokes`` on the page's canvas and pressed Done.

        ``strokes`` are lists of ``[x, y]`` points in :attr:`canvas_size`'s pixels; points
        off the canvas are moved onto its edge. Reported as ``drawn(strokes=...)`` on the
        device's clock, as :meth:`press` is.

        Raises:
            PressRefused: no canvas is shown, or ``version`` is not the screen's.
            ValueError: a stroke that is not a list of (x, y) points.
        """
        plain = plain_strokes(strokes, self.canvas_size)  # a bad drawing fails in the caller's thread
        with self._changed:
            screen = self._check(version)
            if not screen.canvas:
                raise PressRefused("the tablet shows no canvas to draw on")
        self.clock.call_at(self.clock.now(), lambda: self._deliver_drawing(plain, screen))

    def close(self) -> None:
        """Wake every long poll (they return the state, ``closed``); nothing more is shown."""
        with self._changed:
            self._closed = True
            self._page = None
            self._version += 1
            self._changed.notify_all()
        super().close()

    # -- the robot's side (the scheduler's thread) ----------------------------------

    def _on_show(self, shown: Shown) -> None:
        self._set_page(shown)

    def _on_clear(self) -> None:
        self._set_page(None)

    def _set_page(self, page: Shown | None) -> None:
        with self._changed:
            if self._closed:
                return
            self._page = page
            self._version += 1
            self._changed.notify_all()

    def _deliver_touch(self, option: int, screen: Shown) -> None:
        now = self.clock.now()
        if self._page is not screen:  # the robot moved on between the press and now
            self.emit_at(now, "ignored_touch", option=option,
                         reason="the screen changed before the touch reached the robot")
            return
        self._touched(option, now, screen)

    def _deliver_drawing(self, strokes: PlainStrokes, screen: Shown) -> None:
        now = self.clock.now()
        if self._page is not screen:
            self.emit_at(now, "ignored_drawing",
                         reason="the screen changed before the drawing reached the robot")
            return
        self._drawn(strokes, now, screen)

    # -- helpers (under _changed) ---------------------------------------------------------

    def _check(self, version: int | None) -> Shown:
        """What is shown, if the page may act on it."""
        if self._closed:
            raise PressRefused("the tablet is closed: the session is over")
        if self._page is None:
            raise PressRefused("nothing is shown on the tablet: there is nothing to press")
        if version is not None and version != self._version:
            raise PressRefused(f"the robot changed the screen (the page showed version {version}, "
                               f"the tablet shows {self._version}): look at the new screen")
        return self._page

    def _state(self) -> dict[str, Any]:
        page = self._page
        return {"version": self._version, "shown": page is not None,
                "text": page.text if page else "", "title": page.title if page else "",
                "options": list(page.options) if page else [],
                "canvas": bool(page and page.canvas), "canvas_size": list(self.canvas_size),
                "lang": self.lang, "closed": self._closed}
