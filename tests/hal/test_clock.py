"""The one clock interface: virtual and wall clocks, callbacks at a time, a device's alarm."""

from __future__ import annotations

import threading
import time

import pytest

from hal.clock import Alarm, Clock, VirtualClock, WallClock


def test_both_clocks_are_clocks_and_say_whether_time_is_virtual() -> None:
    assert isinstance(VirtualClock(), Clock) and VirtualClock().virtual is True
    assert isinstance(WallClock(), Clock) and WallClock().virtual is False


def test_the_virtual_clock_runs_callbacks_in_time_order_each_at_its_own_time() -> None:
    clock = VirtualClock()
    ran: list[tuple[str, float]] = []
    clock.call_at(3.0, lambda: ran.append(("c", clock.now())))
    clock.call_at(1.0, lambda: ran.append(("a", clock.now())))
    clock.call_at(2.0, lambda: ran.append(("b", clock.now())))
    clock.advance(1.5)
    assert ran == [("a", 1.0)] and clock.now() == 1.5
    clock.set(10.0)
    assert ran == [("a", 1.0), ("b", 2.0), ("c", 3.0)] and clock.now() == 10.0


def test_callbacks_due_at_the_same_time_run_in_the_order_they_were_asked_for() -> None:
    clock = VirtualClock()
    ran: list[int] = []
    for i in range(5):
        clock.call_at(2.0, lambda i=i: ran.append(i))
    clock.advance(2.0)
    assert ran == [0, 1, 2, 3, 4]


def test_a_cancelled_callback_never_runs() -> None:
    clock = VirtualClock()
    ran: list[str] = []
    cancel = clock.call_at(1.0, lambda: ran.append("cancelled"))
    clock.call_at(2.0, lambda: ran.append("kept"))
    cancel()
    assert clock.next_due() == 2.0
    clock.advance(5.0)
    assert ran == ["kept"]
    cancel()  # again, or after its time: nothing
    assert clock.next_due() is None


def test_a_callback_may_ask_for_more_which_run_in_the_same_move_when_due() -> None:
    clock = VirtualClock()
    ran: list[tuple[str, float]] = []

    def first() -> None:
        ran.append(("first", clock.now()))
        clock.call_at(clock.now(), lambda: ran.append(("now", clock.now())))
        clock.call_at(4.0, lambda: ran.append(("later", clock.now())))
        clock.call_at(9.0, lambda: ran.append(("after the move", clock.now())))

    clock.call_at(1.0, first)
    clock.set(5.0)
    assert ran == [("first", 1.0), ("now", 1.0), ("later", 4.0)]
    assert clock.next_due() == 9.0


def test_a_time_already_past_runs_at_the_next_move_without_going_back() -> None:
    clock = VirtualClock(5.0)
    ran: list[float] = []
    clock.call_at(2.0, lambda: ran.append(clock.now()))
    assert ran == []  # never from inside call_at
    clock.advance(0.0)
    assert ran == [5.0]


def test_the_virtual_clock_never_goes_back() -> None:
    clock = VirtualClock(3.0)
    with pytest.raises(ValueError, match="backwards"):
        clock.set(2.0)
    with pytest.raises(ValueError, match="backwards"):
        clock.advance(-1.0)
    assert clock() == clock.now() == 3.0  # callable, as a DSRGraph's clock


def test_a_callback_that_raises_stops_the_move_there() -> None:
    clock = VirtualClock()
    ran: list[str] = []

    def boom() -> None:
        raise RuntimeError("boom")

    clock.call_at(1.0, boom)
    clock.call_at(2.0, lambda: ran.append("next"))
    with pytest.raises(RuntimeError, match="boom"):
        clock.set(3.0)
    assert clock.now() == 1.0 and ran == []
    clock.set(3.0)
    assert ran == ["next"]


def test_the_wall_clock_counts_from_its_start_and_calls_back_in_a_thread() -> None:
    clock = WallClock(start=100.0)
    assert 100.0 <= clock.now() < 101.0
    called = threading.Event()
    thread: list[threading.Thread] = []

    def callback() -> None:
        thread.append(threading.current_thread())
        called.set()

    t0 = time.monotonic()
    clock.call_at(clock.now() + 0.05, callback)
    assert called.wait(2.0)
    assert time.monotonic() - t0 >= 0.04 and thread[0] is not threading.main_thread()
    cancelled = threading.Event()
    clock.call_at(clock.now() + 0.05, cancelled.set)()  # cancelled at once
    assert not cancelled.wait(0.2)


def test_an_alarm_keeps_one_wake_up_at_the_earliest_time_asked_for() -> None:
    clock = VirtualClock()
    woke: list[float] = []
    alarm = Alarm(clock, lambda: woke.append(clock.now()))
    alarm.set(5.0)
    alarm.set(7.0)  # a later time: the wake-up at 5 serves
    assert alarm.at == 5.0
    alarm.set(2.0)  # an earlier one replaces it
    assert alarm.at == 2.0
    clock.advance(10.0)
    assert woke == [2.0] and alarm.at is None
    alarm.set(1.0)  # past: now
    assert alarm.at == 10.0
    alarm.set(None)  # nothing due: no wake-up
    clock.advance(10.0)
    assert woke == [2.0] and clock.next_due() is None
