"""The simulated touchscreens: touches only on what is shown, reported when due, on their own."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hal.base import Event
from hal.capabilities import Drawable, has
from hal.clock import VirtualClock
from hal.drawing import MAX_POINTS
from hal.touch import Shown, SimPanel, SimTablet, TouchScreen


def make(cls: type = SimPanel, latency: float = 0.0) -> tuple[VirtualClock, object, list[Event]]:
    clock, events = VirtualClock(), []
    return clock, cls(clock=clock, emit=events.append, latency=latency), events


def names(events: list[Event]) -> list[str]:
    return [str(e) for e in events]


def test_show_and_clear_report_what_is_shown() -> None:
    clock, panel, events = make()
    assert panel.role == "panel" and isinstance(panel, TouchScreen)
    assert panel.shown is None
    clock.set(1.5)
    panel.show("Do you need help to eat?", ["Unable", "Needs help", "Independent"], title="Feeding")
    assert panel.shown == Shown("Do you need help to eat?", ("Unable", "Needs help", "Independent"),
                                "Feeding", 1.5)
    panel.clear()
    panel.clear()  # already blank: nothing more
    assert panel.shown is None
    assert names(events) == [
        "panel.shown(text='Do you need help to eat?', options=['Unable', 'Needs help', "
        "'Independent'], title='Feeding')",
        "panel.cleared()"]
    assert [e.time for e in events] == [1.5, 1.5]


def touches(events: list[Event]) -> list[Event]:
    return [e for e in events if e.name in ("touched", "ignored_touch")]


def test_a_press_at_3_s_is_reported_at_exactly_3_s_with_no_polling() -> None:
    clock, panel, events = make(latency=0.0)
    panel.show("Feeding?", ["a", "b", "c"])
    panel.press(2, at=3.0)
    clock.advance(2.999)
    assert touches(events) == []  # not yet
    heard_at: list[float] = []

    def sink(event: Event) -> None:
        events.append(event)
        heard_at.append(clock.now())

    panel.connect(sink)
    clock.advance(10.0)  # one move past it: the panel wakes at 3 s on its own
    (ev,) = touches(events)
    assert str(ev) == "panel.touched(option=2)" and ev.time == 3.0 and heard_at == [3.0]


def test_a_touch_is_reported_after_the_latency() -> None:
    clock, panel, events = make(latency=0.05)
    panel.show("Feeding?", ["a", "b", "c"])
    events.clear()
    due = panel.press(2, at=3.0)
    assert due == pytest.approx(3.05)
    clock.set(3.0)
    assert events == [] and panel.pending == [(3.0, 2)]  # touched, not reported yet
    clock.set(3.05)
    (ev,) = events
    assert str(ev) == "panel.touched(option=2)" and ev.time == pytest.approx(3.05)
    assert panel.pending == [] and clock.next_due() is None  # nothing left to wake for


def test_touches_come_in_time_order_with_their_own_times() -> None:
    clock, tablet, events = make(SimTablet)
    tablet.show("Bathing?", ["Needs help", "Independent"])
    events.clear()
    tablet.press(2, at=5.0)
    tablet.press(1, at=2.0)
    assert tablet.pending == [(2.0, 1), (5.0, 2)]
    clock.set(10.0)  # one move: each is reported at the time it happened
    assert [(e.name, e.args["option"], e.time) for e in events] == [("touched", 1, 2.0),
                                                                    ("touched", 2, 5.0)]
    assert all(e.source == "tablet" for e in events)


def test_an_option_not_shown_is_ignored() -> None:
    clock, panel, events = make()
    panel.show("Bathing?", ["Needs help", "Independent"])
    for option in (3, 0, -1):
        panel.press(option)
    clock.advance(0.0)  # due now: reported when the clock next moves
    got = touches(events)
    assert [e.name for e in got] == ["ignored_touch"] * 3
    assert [e.args["option"] for e in got] == [3, 0, -1]
    assert "not shown" in got[0].args["reason"]
    panel.show("Only a message")  # no buttons at all
    panel.press(1)
    clock.advance(0.0)
    assert [e.name for e in touches(events)] == ["ignored_touch"] * 4


def test_a_touch_on_a_blank_screen_is_ignored() -> None:
    clock, panel, events = make()
    panel.press(1)
    clock.advance(1.0)
    (ev,) = events
    assert ev.name == "ignored_touch" and ev.args == {"option": 1, "reason": "nothing shown"}


def test_a_touch_is_judged_by_what_was_shown_when_it_happened() -> None:
    clock, panel, events = make(latency=1.5)  # each is reported after the screen changed again
    panel.press(3, at=2.0)   # the screen will have 2 options then
    panel.press(1, at=4.0)   # ...and be blank then
    panel.press(3, at=6.0)   # ...and show 3 options then
    clock.call_at(1.0, lambda: panel.show("Bathing?", ["Needs help", "Independent"]))
    clock.call_at(3.0, panel.clear)
    clock.call_at(5.0, lambda: panel.show("Feeding?", ["a", "b", "c"]))
    clock.set(10.0)
    assert [(e.name, e.args["option"], e.time) for e in touches(events)] == [
        ("ignored_touch", 3, 3.5), ("ignored_touch", 1, 5.5), ("touched", 3, 7.5)]


def test_a_press_in_the_past_happens_now() -> None:
    clock, panel, events = make()
    clock.set(4.0)
    panel.show("Feeding?", ["a", "b"])
    assert panel.press(1, at=1.0) == 4.0
    clock.advance(0.0)
    assert str(touches(events)[0]) == "panel.touched(option=1)" and events[-1].time == 4.0


def test_a_closed_screen_reports_nothing_more() -> None:
    clock, panel, events = make()
    panel.show("Feeding?", ["a", "b"])
    panel.press(1, at=2.0)
    panel.close()
    clock.set(5.0)
    assert touches(events) == [] and clock.next_due() is None


def test_bad_arguments_are_refused() -> None:
    clock, panel, events = make()
    with pytest.raises(TypeError):
        panel.show("x", "abc")  # a string is not a list of options
    with pytest.raises(TypeError):
        panel.press("1")  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        SimPanel(clock=clock, latency=-1)


def test_default_latencies_differ_by_device() -> None:
    clock = VirtualClock()
    assert SimPanel(clock=clock).latency < SimTablet(clock=clock).latency


@pytest.mark.parametrize("cls", [SimPanel, SimTablet])
def test_render_draws_what_is_shown(cls: type) -> None:
    clock, screen, events = make(cls)
    blank = screen.render()
    w, h = screen.size
    assert blank.shape == (h, w, 3) and blank.dtype == np.uint8
    assert (blank == blank[0, 0]).all()  # nothing drawn
    screen.show("¿Necesita ayuda para comer? " * 4,
                ["Dependiente", "Necesita ayuda", "Independiente"], title="Alimentación")
    shown = screen.render()
    assert shown.shape == blank.shape and not np.array_equal(shown, blank)
    screen.press(2)
    clock.advance(0.0)
    touched = screen.render()
    assert not np.array_equal(touched, shown)  # the touched button is highlighted
    clock.advance(1.0)
    assert np.array_equal(screen.render(), shown)  # ...for a moment only


# -- pictures and drawing ---------------------------------------------------------------

def test_pictures_and_a_canvas_are_shown_and_reported() -> None:
    clock, panel, events = make()
    panel.show("What is this called?", picture="pencil")
    panel.show("Copy this drawing.", pictures=["pentagons"], title="Copying")
    panel.show("Draw here.", canvas=True)
    panel.show("Feeding?", ["a", "b"])
    assert panel.shown == Shown("Feeding?", ("a", "b"))
    assert names(events) == [
        "panel.shown(text='What is this called?', options=[], title='', pictures=['pencil'])",
        "panel.shown(text='Copy this drawing.', options=[], title='Copying', "
        "pictures=['pentagons'])",
        "panel.shown(text='Draw here.', options=[], title='', canvas=True)",
        "panel.shown(text='Feeding?', options=['a', 'b'], title='')"]
    shown = panel.show("Name them.", (), "", ("pencil", "watch"), True)
    assert (shown.pictures, shown.canvas) == (("pencil", "watch"), True)


def test_an_unknown_picture_is_refused() -> None:
    clock, panel, events = make()
    with pytest.raises(ValueError, match="unknown picture 'cup'; known: pencil, watch"):
        panel.show("x", picture=["pencil", "cup"])
    with pytest.raises(TypeError, match="picture or pictures"):
        panel.show("x", picture="pencil", pictures="watch")
    assert events == [] and panel.shown is None


def drawings(events: list[Event]) -> list[Event]:
    return [e for e in events if e.name in ("drawn", "ignored_drawing")]


LINE = [[(100.0, 200.0), (400.25, 200.0), (400.0, 500.04)]]


def test_a_drawing_is_reported_after_the_latency_with_its_strokes() -> None:
    clock, tablet, events = make(SimTablet, latency=0.12)
    assert has(tablet, Drawable) and has(SimPanel(clock=clock), Drawable)
    tablet.show("Copy the drawing, then press Done.", canvas=True)
    due = tablet.draw(LINE + [[(640.0, 400.0)]], at=5.0)
    assert due == pytest.approx(5.12)
    clock.set(5.1)
    assert drawings(events) == []  # drawn, not reported yet
    clock.advance(10.0)  # one move past it: the tablet wakes at 5.12 on its own
    (ev,) = drawings(events)
    assert ev.source == "tablet" and ev.time == pytest.approx(5.12)
    assert ev.args == {"strokes": [[[100.0, 200.0], [400.2, 200.0], [400.0, 500.0]],
                                   [[640.0, 400.0]]]}
    assert json.loads(json.dumps(ev.args)) == ev.args
    assert clock.next_due() is None


def test_a_drawing_too_long_for_the_dsr_arrives_thinned_with_its_strokes_ends() -> None:
    clock, tablet, events = make(SimTablet)
    tablet.show("Write a sentence.", canvas=True)
    scrawl = [[(float(i % 1200), float(j)) for i in range(6000)] for j in range(10, 110, 10)]  # 60,000 points
    tablet.draw(scrawl, at=1.0)
    clock.set(2.0)
    (ev,) = drawings(events)
    strokes = ev.args["strokes"]
    assert len(strokes) == 10 and sum(len(s) for s in strokes) <= MAX_POINTS
    assert all(s[0] == [0.0, y] and s[-1] == [float(5999 % 1200), y]
               for s, y in zip(strokes, range(10, 110, 10)))


def test_a_drawing_with_no_canvas_shown_is_ignored() -> None:
    clock, tablet, events = make(SimTablet)
    tablet.draw(LINE, at=1.0)  # nothing shown
    clock.call_at(2.0, lambda: tablet.show("Bathing?", ["Needs help", "Independent"]))
    tablet.draw(LINE, at=3.0)  # options, no canvas
    clock.set(5.0)
    assert [(e.name, e.args, e.time) for e in drawings(events)] == [
        ("ignored_drawing", {"reason": "nothing shown"}, 1.0),
        ("ignored_drawing", {"reason": "no canvas shown to draw on"}, 3.0)]


def test_a_drawing_is_judged_by_what_was_shown_when_it_was_made() -> None:
    clock, tablet, events = make(SimTablet, latency=1.5)  # reported after the screen changed
    tablet.draw(LINE, at=2.0)  # on the canvas shown at 1 s...
    tablet.draw(LINE, at=4.0)  # ...and on the question shown at 3 s
    clock.call_at(1.0, lambda: tablet.show("Write a sentence.", canvas=True))
    clock.call_at(3.0, lambda: tablet.show("Feeding?", ["a", "b"]))
    clock.set(10.0)
    assert [(e.name, e.time) for e in drawings(events)] == [("drawn", 3.5),
                                                           ("ignored_drawing", 5.5)]


def test_a_drawing_that_is_not_strokes_is_refused() -> None:
    clock, tablet, events = make(SimTablet)
    with pytest.raises(ValueError):
        tablet.draw([[(1.0, 2.0, 3.0)]])  # type: ignore[list-item]
    assert clock.next_due() is None


def paper(img: np.ndarray) -> tuple[int, int, int, int]:
    """The white canvas's box (x, y, width, height) in a render."""
    ys, xs = np.nonzero((img == 255).all(axis=2))
    return int(xs.min()), int(ys.min()), int(np.ptp(xs)) + 1, int(np.ptp(ys)) + 1


def test_render_shows_the_ink_where_the_strokes_are() -> None:
    clock, tablet, events = make(SimTablet, latency=0.5)
    tablet.show("Copy the drawing.", canvas=True, title="Copying")
    empty = tablet.render()
    x, y, w, h = paper(empty)
    cw, ch = tablet.canvas_size
    assert w / h == pytest.approx(cw / ch, rel=0.02)
    stroke = [(0.2 * cw, 0.25 * ch), (0.4 * cw, 0.25 * ch)]  # a line in the upper left
    tablet.draw([stroke], at=1.0)
    clock.set(1.2)  # drawn on the canvas, not reported yet: it shows all the same
    drawn = tablet.render()
    ink = (drawn.astype(int) - empty.astype(int)).any(axis=2)
    ys, xs = np.nonzero(ink)
    assert ink.sum() > 50
    assert (xs.min() - x) / w == pytest.approx(0.2, abs=0.02)
    assert (xs.max() - x) / w == pytest.approx(0.4, abs=0.02)
    assert (ys.mean() - y) / h == pytest.approx(0.25, abs=0.02)
    assert (drawn[round(y + 0.25 * h), round(x + 0.3 * w)] < 60).all()  # dark ink on white
    clock.set(2.0)
    assert np.array_equal(tablet.render(), drawn)  # reported: still there
    tablet.show("Copy the drawing.", canvas=True, title="Copying")
    assert np.array_equal(tablet.render(), empty)  # a new canvas is blank


@pytest.mark.parametrize("cls", [SimPanel, SimTablet])
def test_render_draws_the_pictures_under_the_text(cls: type) -> None:
    clock, screen, events = make(cls)
    screen.show("What are these called?")
    text_only = screen.render()
    screen.show("What are these called?", picture=["pencil", "watch"])
    pictures = screen.render()
    screen.show("What are these called?", ["a pencil", "a watch"], picture=["pencil", "watch"])
    with_buttons = screen.render()
    h = screen.size[1]
    white = (pictures == 255).all(axis=2)
    rows = np.nonzero(white.any(axis=1))[0]
    assert not (text_only == 255).all(axis=2).any()  # no white card without pictures
    assert h * 0.2 < rows.min() and rows.max() > h * 0.6  # the card, under the text
    card_rows = np.nonzero((with_buttons == 255).all(axis=2).any(axis=1))[0]
    assert card_rows.max() < h * 0.65  # above the buttons
    assert not np.array_equal(with_buttons[int(h * 0.7):], pictures[int(h * 0.7):])
