"""The web tablet: what the robot shows is a state a page polls; a press from a web
request's thread is the tablet's event, on the device's clock; the deaf recogniser."""

from __future__ import annotations

import doctest
import threading
import time

import pytest

import hal.asr.deaf
import hal.webtablet
from hal.asr.deaf import DeafASR
from hal.asr.grammar import Kind, QuestionGrammar
from hal.base import Event
from hal.capabilities import Pressable, Recognizer, Screen, ScriptableRecognizer, has
from hal.clock import VirtualClock, WallClock
from hal.profile import load_profile, open_devices
from hal.webtablet import PressRefused, WebTablet

OPTIONS = ["I cannot eat on my own", "I need help", "I eat on my own"]


def make() -> tuple[VirtualClock, WebTablet, list[Event]]:
    clock, events = VirtualClock(), []
    return clock, WebTablet(clock=clock, emit=events.append), events


def touches(events: list[Event]) -> list[Event]:
    return [e for e in events if e.name in ("touched", "ignored_touch")]


def in_thread(fn, *args) -> BaseException | None:
    """Run ``fn(*args)`` in another thread (a web request's); the exception it raised."""
    raised: list[BaseException] = []

    def run() -> None:
        try:
            fn(*args)
        except BaseException as e:  # handed back to the test
            raised.append(e)
    t = threading.Thread(target=run)
    t.start()
    t.join(5)
    return raised[0] if raised else None


def test_what_is_shown_is_a_state_with_a_growing_version() -> None:
    clock, tablet, events = make()
    assert tablet.state() == {"version": 0, "shown": False, "text": "", "title": "", "options": [],
                              "canvas": False, "canvas_size": [1280, 800], "lang": None, "closed": False}
    clock.set(2.0)
    tablet.show("Do you need help to eat?", OPTIONS, title="Feeding")
    s = tablet.state()
    assert (s["version"], s["shown"], s["text"], s["title"], s["options"]) == \
        (1, True, "Do you need help to eat?", "Feeding", OPTIONS)
    tablet.clear()
    assert tablet.state()["version"] == 2 and tablet.state()["shown"] is False
    tablet.show("Write a sentence", canvas=True)
    assert tablet.state()["canvas"] is True and tablet.version == 3
    assert [e.name for e in events] == ["shown", "cleared", "shown"]  # a touch screen's events
    assert isinstance(tablet, Screen) and not has(tablet, Pressable)  # a person presses it, not a script


def test_a_press_from_another_thread_is_the_touch_event_at_the_clocks_time() -> None:
    clock, tablet, events = make()
    clock.set(10.0)
    tablet.show("", OPTIONS)
    assert in_thread(tablet.press, 2) is None
    assert touches(events) == []  # not from the web's thread: on the clock's
    clock.set(10.5)
    assert [(str(e), e.time) for e in touches(events)] == [("tablet.touched(option=2)", 10.0)]


def test_a_press_on_a_wall_clock_is_reported_on_the_clocks_thread() -> None:
    events: list[Event] = []
    got = threading.Event()
    threads: list[int] = []

    def sink(e: Event) -> None:
        events.append(e)
        threads.append(threading.get_ident())
        if e.name == "touched":
            got.set()
    tablet = WebTablet(clock=WallClock(), emit=sink)
    tablet.show("", OPTIONS)
    tablet.press(3)
    assert got.wait(2)
    assert str(events[-1]) == "tablet.touched(option=3)" and threads[-1] != threading.get_ident()


@pytest.mark.parametrize("shown, option, message", [
    (None, 1, "nothing is shown"),
    (OPTIONS, 4, "option 4 is not on the tablet: it shows 3 options"),
    (OPTIONS, 0, "option 0 is not on the tablet"),
    ([], 1, "it shows 0 options"),
])
def test_a_press_on_nothing_shown_or_off_the_buttons_is_refused(shown, option, message) -> None:
    clock, tablet, events = make()
    if shown is not None:
        tablet.show("Text only" if not shown else "", shown)
    error = in_thread(tablet.press, option)
    assert isinstance(error, PressRefused) and isinstance(error, ValueError)
    assert message in str(error)
    clock.advance(1.0)
    assert touches(events) == []
    with pytest.raises(TypeError, match="option number"):
        tablet.press(True)


def test_a_press_on_a_screen_the_robot_replaced_is_refused_or_ignored() -> None:
    clock, tablet, events = make()
    tablet.show("", OPTIONS)
    seen = tablet.version
    tablet.show("", ["Yes", "No"])  # the next question, before the page polled again
    with pytest.raises(PressRefused, match="changed the screen"):
        tablet.press(1, version=seen)
    tablet.press(1, version=tablet.version)
    tablet.show("", ["Other"])  # replaced between the press and its delivery
    clock.advance(0.0)
    assert [(e.name, e.args.get("reason")) for e in touches(events)] == \
        [("ignored_touch", "the screen changed before the touch reached the robot")]


def test_wait_change_wakes_on_show_and_times_out_otherwise() -> None:
    clock, tablet, _ = make()
    t0 = time.perf_counter()
    assert tablet.wait_change(0, 0.05)["version"] == 0  # nothing changed: the timeout
    assert time.perf_counter() - t0 >= 0.04
    woke: list[dict] = []
    waiter = threading.Thread(target=lambda: woke.append(tablet.wait_change(0, 5.0)))
    waiter.start()
    time.sleep(0.05)
    t1 = time.perf_counter()
    tablet.show("", OPTIONS)
    waiter.join(5)
    assert woke and woke[0]["version"] == 1 and woke[0]["options"] == OPTIONS
    assert time.perf_counter() - t1 < 1.0
    assert tablet.wait_change(0, 5.0)["version"] == 1  # already different: at once


def test_closing_wakes_the_long_polls() -> None:
    _, tablet, _ = make()
    woke: list[dict] = []
    waiter = threading.Thread(target=lambda: woke.append(tablet.wait_change(0, 5.0)))
    waiter.start()
    time.sleep(0.02)
    tablet.close()
    waiter.join(5)
    assert woke[0]["closed"] is True and woke[0]["shown"] is False
    with pytest.raises(PressRefused, match="closed"):
        tablet.press(1)


def test_a_drawing_from_the_page_is_the_drawn_event() -> None:
    clock, tablet, events = make()
    tablet.show("", OPTIONS)
    with pytest.raises(PressRefused, match="no canvas"):
        tablet.draw([[[1, 1], [2, 2]]])
    tablet.show("Write a sentence", canvas=True)
    with pytest.raises(ValueError, match="points"):
        tablet.draw([["not", "points"]])
    in_thread(tablet.draw, [[[10, 10], [20, 25.55]], [[5000, -3]]])
    clock.advance(0.0)
    drawn = [e for e in events if e.name == "drawn"]
    assert drawn[0].args["strokes"] == [[[10.0, 10.0], [20.0, 25.6]], [[1280.0, 0.0]]]


def test_the_deaf_recogniser_hears_silence_at_the_timeout_and_is_not_scripted() -> None:
    clock, events = VirtualClock(), []
    asr = DeafASR(clock=clock, emit=events.append)
    assert isinstance(asr, Recognizer) and not has(asr, ScriptableRecognizer)
    rec = asr.listen(QuestionGrammar(["oui", "non"], lang="fr"), timeout=8.0)
    assert rec.kind is Kind.SILENCE and rec.after == 8.0
    clock.advance(7.9)
    assert events == []
    clock.advance(0.1)
    assert [(str(e), e.time) for e in events] == [("asr.silence()", 8.0)]
    real = DeafASR(clock=WallClock())
    t0 = time.perf_counter()
    threading.Timer(0.05, real.close).start()  # closing ends a listen at once
    assert real.listen(QuestionGrammar(["yes", "no"]), timeout=30.0).kind is Kind.SILENCE
    assert time.perf_counter() - t0 < 5.0


def test_the_web_profile_is_sim_with_a_web_tablet_and_no_microphone() -> None:
    web, sim = load_profile("web"), load_profile("sim")
    assert (web["tablet"].backend.name, web["asr"].backend.name) == ("web", "deaf")
    def choice(profile, role: str) -> tuple:
        fallback = profile[role].fallback
        return (profile[role].backend.name, profile[role].backend.options,
                fallback and (fallback.name, fallback.options))
    assert list(web.roles) == list(sim.roles)
    assert {r for r in sim.roles if choice(web, r) != choice(sim, r)} == {"tablet", "asr"}
    with open_devices(web, clock=VirtualClock()) as devices:
        assert isinstance(devices["tablet"], WebTablet)
        assert not devices.has("asr", ScriptableRecognizer)  # so a session starts no simulated patient


@pytest.mark.parametrize("module", [hal.webtablet, hal.asr.deaf], ids=lambda m: m.__name__)
def test_the_documented_examples_run(module) -> None:
    result = doctest.testmod(module)
    assert result.attempted and not result.failed
