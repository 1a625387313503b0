"""Clocks: the one notion of "now" that devices, agents and sessions share.

A :class:`Clock` says what time it is (:meth:`~Clock.now`, seconds from its
epoch), whether that time is simulated (:attr:`~Clock.virtual`: it moves
only when someone advances it, so a 15-minute session runs in seconds and
always the same way), and runs a callback when its time comes
(:meth:`~Clock.call_at`): that is how a simulated device reports what
happens at the moment it happens, without being polled.

Two clocks implement it here: :class:`WallClock` (real time) and
:class:`VirtualClock` (time that moves only when told to). The session's
scheduler (``clarc.agents.scheduler.Scheduler``) is a clock too: devices
given it run their callbacks on the scheduler's thread, in its order.

>>> clock = VirtualClock()
>>> cancel = clock.call_at(2.0, lambda: print("two", clock.now()))
>>> _ = clock.call_at(1.0, lambda: print("one", clock.now()))
>>> clock.advance(5.0)
one 1.0
two 2.0
5.0
"""

from __future__ import annotations

import heapq
import itertools
import threading
import time
from typing import Callable, Protocol, runtime_checkable

__all__ = ["Alarm", "Callback", "Cancel", "Clock", "Pending", "VirtualClock", "WallClock"]

Callback = Callable[[], object]
"""What :meth:`Clock.call_at` runs: no arguments, its result ignored."""
Cancel = Callable[[], None]
"""What :meth:`Clock.call_at` returns: call it to cancel the callback (a no-op once it ran)."""


@runtime_checkable
class Clock(Protocol):
    """What devices, agents and the session ask of time."""

    @property
    def virtual(self) -> bool:
        """True when time is simulated: it moves only when the runtime advances it.

        Every "wait, or not?" decision asks this: on a virtual clock a device
        returns at once and schedules what happens later with :meth:`call_at`;
        on a real one it may block for the time it takes.
        """
        ...

    def now(self) -> float:
        """Seconds since the clock's epoch."""
        ...

    def call_at(self, t: float, callback: Callback) -> Cancel:
        """Run ``callback`` when the clock reaches ``t`` (as soon as it can if ``t`` is past).

        Callbacks due at the same time run in the order they were asked for.
        Returns a function that cancels the callback if it has not run yet.
        """
        ...


class Pending:
    """One callback waiting for its time, in a clock's queue; cancelling drops it (and what
    it holds). ``callback`` is None once it was cancelled or taken to be run."""

    __slots__ = ("callback",)

    def __init__(self, callback: Callback) -> None:
        self.callback: Callback | None = callback

    def cancel(self) -> None:
        self.callback = None


class WallClock:
    """Real time: seconds (monotonic) since the clock was made, from ``start``.

    ``start`` is where it begins counting: a resumed session goes on from the
    time its journal stopped at. :meth:`call_at` runs the callback in a daemon
    thread (:class:`threading.Timer`): callers that need it on their own
    thread hand it over (the scheduler's clock does that for its devices).
    """

    virtual = False

    def __init__(self, start: float = 0.0) -> None:
        self._t0 = time.monotonic() - float(start)

    def now(self) -> float:
        return time.monotonic() - self._t0

    def call_at(self, t: float, callback: Callback) -> Cancel:
        timer = threading.Timer(max(0.0, t - self.now()), callback)
        timer.daemon = True  # a pending callback never keeps the process alive
        timer.start()
        return timer.cancel

    def __repr__(self) -> str:
        return f"WallClock(now={self.now():.3f})"


class VirtualClock:
    """Simulated time that moves only when told to (:meth:`advance`, :meth:`set`), never backwards.

    Callbacks given to :meth:`call_at` wait in a queue and run when the clock
    is moved past their time, in time order (in the order they were asked
    for when due at the same time), each with the clock showing its own time;
    a callback may ask for more, and those run in the same move if they are
    due by its end. A callback that raises stops the move there: the error
    propagates, the clock stays at that callback's time, and the callbacks
    after it run on the next move.

    The clock is callable, returning :meth:`now` (what a ``DSRGraph`` takes
    as its clock).
    """

    virtual = True

    def __init__(self, start: float = 0.0) -> None:
        self._t = float(start)
        self._due: list[tuple[float, int, Pending]] = []
        self._seq = itertools.count()
        self._lock = threading.Lock()  # call_at may come from a device's thread

    def now(self) -> float:
        return self._t

    def __call__(self) -> float:
        return self._t

    def call_at(self, t: float, callback: Callback) -> Cancel:
        call = Pending(callback)
        with self._lock:
            heapq.heappush(self._due, (float(t), next(self._seq), call))
        return call.cancel

    def next_due(self) -> float | None:
        """The time of the earliest callback waiting, or None when none is."""
        with self._lock:
            while self._due and self._due[0][2].callback is None:  # cancelled
                heapq.heappop(self._due)
            return self._due[0][0] if self._due else None

    def advance(self, seconds: float) -> float:
        """Move ``seconds`` forward, running the callbacks due on the way; the new time."""
        if seconds < 0:
            raise ValueError("a virtual clock does not go backwards")
        self.set(self._t + seconds)
        return self._t

    def set(self, t: float) -> None:
        """Move to time ``t``, running the callbacks due by then (``t`` may be now: those
        due now run)."""
        if t < self._t:
            raise ValueError(f"a virtual clock does not go backwards ({t} < {self._t})")
        while True:
            with self._lock:
                if not self._due or self._due[0][0] > t:
                    break
                due, _, call = heapq.heappop(self._due)
            callback, call.callback = call.callback, None
            if callback is None:  # cancelled
                continue
            self._t = max(self._t, due)
            callback()
        self._t = max(self._t, float(t))  # a callback may have moved it further

    def move(self, t: float) -> None:
        """Move the reading to ``t`` without running anything: the callbacks due at ``t``
        run at the next :meth:`set`. For a clock kept in step with another one (a
        distributed session's): nothing may be due before ``t``.

        Raises:
            ValueError: ``t`` is in the past, or a callback is due before it.
        """
        due = self.next_due()
        if t < self._t or (due is not None and due < t):
            raise ValueError(f"cannot move a virtual clock from {self._t} to {t} (next callback due at {due})")
        self._t = float(t)

    def __repr__(self) -> str:
        return f"VirtualClock(now={self._t}, waiting={len(self._due)})"


class Alarm:
    """A device's next wake-up on its clock: one ``call_at`` pending, at the earliest time
    asked for.

    A device with timed events (a touch's delivery, a base's arrival, a
    phase of a walk) keeps one. After anything that changes what is due it
    calls :meth:`set` with the time of its next event: a wake-up pending at
    or before that time serves (the device sets the next one when it wakes),
    an earlier time replaces it, None cancels it. A time already past means
    now.
    """

    def __init__(self, clock: Clock, wake: Callback) -> None:
        self._clock = clock
        self._wake = wake
        self._at: float | None = None
        self._cancel: Cancel | None = None

    @property
    def at(self) -> float | None:
        """When the pending wake-up is due, or None."""
        return self._at

    def set(self, t: float | None) -> None:
        if t is None:
            self.cancel()
            return
        t = max(t, self._clock.now())
        if self._at is not None and self._at <= t:
            return
        self.cancel()
        self._at = t
        self._cancel = self._clock.call_at(t, self._ring)

    def cancel(self) -> None:
        if self._cancel is not None:
            self._cancel()
        self._at = self._cancel = None

    def _ring(self) -> None:
        self._at = self._cancel = None
        self._wake()
