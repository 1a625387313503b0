"""The simulated touchscreens: touches only on what is shown, only when due."""

from __future__ import annotations

import numpy as np
import pytest

from hal.base import Event
from hal.touch import Shown, SimPanel, SimTablet, TouchScreen


class Clock:
    def __init__(self, t: float = 0.0) -> None:
        self.t = t

    def now(self) -> float:
        return self.t


def make(cls: type = SimPanel, latency: float = 0.0) -> tuple[Clock, object, list[Event]]:
    clock, events = Clock(), []
    return clock, cls(clock=clock, emit=events.append, latency=latency), events


def names(events: list[Event]) -> list[str]:
    return [str(e) for e in events]


def test_show_and_clear_report_what_is_shown() -> None:
    clock, panel, events = make()
    assert panel.role == "panel" and isinstance(panel, TouchScreen)
    assert panel.shown is None
    clock.t = 1.5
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


def test_a_touch_is_delivered_when_its_time_has_come() -> None:
    clock, panel, events = make(latency=0.05)
    panel.show("Feeding?", ["a", "b", "c"])
    events.clear()
    due = panel.press(2, at=3.0)
    assert due == pytest.approx(3.05)
    assert panel.next_event_time() == pytest.approx(3.05)
    clock.t = 3.0
    assert panel.poll() == [] and events == []  # touched, not reported yet
    clock.t = 3.05
    (ev,) = panel.poll()
    assert str(ev) == "panel.touched(option=2)" and ev.time == pytest.approx(3.05)
    assert events == [ev]
    assert panel.next_event_time() is None and panel.poll() == []


def test_touches_come_in_time_order_with_their_own_times() -> None:
    clock, tablet, events = make(SimTablet)
    tablet.show("Bathing?", ["Needs help", "Independent"])
    tablet.press(2, at=5.0)
    tablet.press(1, at=2.0)
    assert tablet.pending == [(2.0, 1), (5.0, 2)]
    clock.t = 10.0  # polled late: each keeps the time it happened
    got = tablet.poll()
    assert [(e.name, e.args["option"], e.time) for e in got] == [("touched", 1, 2.0),
                                                                 ("touched", 2, 5.0)]
    assert all(e.source == "tablet" for e in got)


def test_an_option_not_shown_is_ignored() -> None:
    clock, panel, events = make()
    panel.show("Bathing?", ["Needs help", "Independent"])
    for option in (3, 0, -1):
        panel.press(option)
    got = panel.poll()
    assert [e.name for e in got] == ["ignored_touch"] * 3
    assert [e.args["option"] for e in got] == [3, 0, -1]
    assert "not shown" in got[0].args["reason"]
    panel.show("Only a message")  # no buttons at all
    panel.press(1)
    assert [e.name for e in panel.poll()] == ["ignored_touch"]


def test_a_touch_on_a_blank_screen_is_ignored() -> None:
    clock, panel, events = make()
    panel.press(1)
    (ev,) = panel.poll()
    assert ev.name == "ignored_touch" and ev.args == {"option": 1, "reason": "nothing shown"}


def test_a_touch_is_judged_by_what_was_shown_when_it_happened() -> None:
    clock, panel, events = make()
    panel.press(3, at=2.0)   # the screen will have 2 options by then
    panel.press(1, at=4.0)   # ...and be blank by then
    panel.press(3, at=6.0)   # ...and show 3 options by then
    clock.t = 1.0
    panel.show("Bathing?", ["Needs help", "Independent"])
    clock.t = 3.0
    panel.clear()
    clock.t = 5.0
    panel.show("Feeding?", ["a", "b", "c"])
    clock.t = 7.0  # polled only now: each touch meets the screen of its own time
    assert [(e.name, e.args["option"]) for e in panel.poll()] == [
        ("ignored_touch", 3), ("ignored_touch", 1), ("touched", 3)]


def test_a_press_in_the_past_happens_now() -> None:
    clock, panel, events = make()
    clock.t = 4.0
    panel.show("Feeding?", ["a", "b"])
    assert panel.press(1, at=1.0) == 4.0
    assert str(panel.poll()[0]) == "panel.touched(option=1)"


def test_bad_arguments_are_refused() -> None:
    clock, panel, events = make()
    with pytest.raises(TypeError):
        panel.show("x", "abc")  # a string is not a list of options
    with pytest.raises(TypeError):
        panel.press("1")  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        SimPanel(clock=clock, latency=-1)


def test_default_latencies_differ_by_device() -> None:
    clock = Clock()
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
    screen.poll()
    touched = screen.render()
    assert not np.array_equal(touched, shown)  # the touched button is highlighted
    clock.t += 1.0
    assert np.array_equal(screen.render(), shown)  # ...for a moment only
