"""The simulated touchscreens: touches only on what is shown, reported when due, on their own."""

from __future__ import annotations

import numpy as np
import pytest

from hal.base import Event
from hal.clock import VirtualClock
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
