"""One scheduler for all agents: timed callbacks on a real or virtual clock.

In virtual time the scheduler is a discrete-event simulation: it jumps the
clock to the next due callback, so a 15-minute session runs in seconds and
always the same way. Its timers are the virtual clock's own
(:meth:`hal.clock.VirtualClock.call_at`): a device on that clock and the
agents share one queue and one order. In real time it sleeps until the
next callback, and worker threads (blocking HAL calls: TTS, ASR, camera)
hand their results back with :meth:`Scheduler.post`, so all DSR edits
happen on one thread.

The scheduler is a :class:`hal.clock.Clock` itself: a device given it as
its clock schedules its events (:meth:`call_at`) as the scheduler's
callbacks, run on the scheduler's thread in the scheduler's order.
"""

from __future__ import annotations

import heapq
import itertools
import queue
import threading
import time
from typing import Any, Callable

from hal.clock import Cancel, Clock, Pending, VirtualClock

Callback = Callable[[], Any]


class Scheduler:
    """Timed callbacks for one runtime, on ``clock`` (a new :class:`~hal.clock.VirtualClock`
    by default); a virtual clock must be a :class:`~hal.clock.VirtualClock`, which the
    scheduler moves."""

    def __init__(self, clock: Clock | None = None) -> None:
        self.clock: Clock = clock or VirtualClock()
        self._stepped: VirtualClock | None = None  # the virtual clock whose queue is ours
        if self.clock.virtual:
            if not isinstance(self.clock, VirtualClock):
                raise TypeError(f"a scheduler moves virtual time through a hal.clock.VirtualClock, "
                                f"not {type(self.clock).__name__}")
            self._stepped = self.clock
        self._heap: list[tuple[float, int, Pending]] = []  # real time only
        self._seq = itertools.count()
        self._posted: queue.SimpleQueue[Callback] = queue.SimpleQueue()
        self._busy = 0  # worker threads still running (real time)
        self._lock = threading.Lock()
        self._thread = threading.get_ident()  # the thread that runs the callbacks
        self.stopped = False
        self.callbacks = 0  # callbacks run so far (timers, device events, agent pumps)

    # -- the Clock protocol -------------------------------------------------------

    @property
    def virtual(self) -> bool:
        """Whether time is simulated: the clock's own answer."""
        return self.clock.virtual

    def now(self) -> float:
        return self.clock.now()

    def call_at(self, t: float, callback: Callback) -> Cancel:
        """Run ``callback`` on the scheduler's thread at clock time ``t``; callable from any thread.

        A call from another thread on a real clock is handed over with
        :meth:`post` (the queue is the scheduler thread's); a virtual clock's
        queue takes it at once, so callbacks asked for at the same time keep
        the order they were asked in.
        """
        if self._stepped is not None or threading.get_ident() == self._thread:
            return self.at(t, callback)
        timer = Pending(callback)
        self.post(lambda: self._push(t, timer))
        return timer.cancel

    # -- scheduling ---------------------------------------------------------------

    def at(self, t: float, callback: Callback) -> Cancel:
        """Run ``callback`` at clock time ``t`` (at once if ``t`` is past); returns its cancel.

        From the scheduler's thread (see :meth:`call_at` for the others).
        """
        if self._stepped is not None:
            return self._stepped.call_at(t, lambda: self._run(callback))
        timer = Pending(callback)
        self._push(t, timer)
        return timer.cancel

    def after(self, seconds: float, callback: Callback) -> Cancel:
        return self.at(self.now() + max(0.0, seconds), callback)

    def soon(self, callback: Callback) -> Cancel:
        return self.at(self.now(), callback)

    def post(self, callback: Callback) -> None:
        """From any thread: run ``callback`` on the scheduler's thread."""
        self._posted.put(callback)

    def run_in_thread(self, fn: Callable[[], Any], done: Callable[[Any, BaseException | None], None]) -> None:
        """Run a blocking ``fn`` in a worker thread; ``done(result, error)`` comes back here."""
        with self._lock:
            self._busy += 1

        def work() -> None:
            try:
                result, error = fn(), None
            except BaseException as e:  # handed to done(): the firing fails, not the scheduler
                result, error = None, e
            with self._lock:
                self._busy -= 1
            self.post(lambda: done(result, error))
        threading.Thread(target=work, daemon=True).start()

    def _push(self, t: float, timer: Pending) -> None:
        heapq.heappush(self._heap, (t, next(self._seq), timer))

    def _run(self, callback: Callback) -> None:
        """One callback, then what it posted (a device's event reaches its agents at once)."""
        self.callbacks += 1
        callback()
        self._drain_posted()

    def run_posted(self) -> bool:
        """Run, now, what other threads handed over with :meth:`post` (from the thread
        that runs the callbacks, outside :meth:`run`); whether there was any."""
        return self._drain_posted()

    def _drain_posted(self) -> bool:
        ran = False
        while True:
            try:
                cb = self._posted.get_nowait()
            except queue.Empty:
                return ran
            cb()
            ran = True

    # -- running ------------------------------------------------------------------

    def next_time(self) -> float | None:
        if self._stepped is not None:
            return self._stepped.next_due()
        while self._heap and self._heap[0][2].callback is None:  # cancelled
            heapq.heappop(self._heap)
        return self._heap[0][0] if self._heap else None

    def due_by(self, t: float) -> bool:
        """Whether anything would run by clock time ``t``: a callback due, one handed
        over by a thread, or a worker thread still running (a lockstep clock asks)."""
        if not self._posted.empty() or self._busy:
            return True
        nxt = self.next_time()
        return nxt is not None and nxt <= t

    def step(self) -> bool:
        """Run the callbacks due next (advancing a virtual clock); False when idle."""
        if self._drain_posted():
            return True
        t = self.next_time()
        if self._stepped is not None:
            if t is None:
                return False
            self._stepped.set(max(t, self._stepped.now()))  # runs what is due by then, in order
            # A device on the bare clock (not on the scheduler) posts its events
            # from a callback that is not the scheduler's: they reach the agents now.
            self._drain_posted()
            return True
        if t is None:
            if self._busy:
                time.sleep(0.005)
                return True
            return False
        now = self.now()
        if t > now:
            time.sleep(min(t - now, 0.02))
            return True
        while self._heap and self._heap[0][0] <= self.now():
            _, _, timer = heapq.heappop(self._heap)
            if timer.callback is not None:
                self._run(timer.callback)
        return True

    def run(self, until: float | None = None, max_steps: int = 10_000_000) -> None:
        """Run until idle, ``stop()``, or the clock reaches ``until``."""
        self._thread = threading.get_ident()
        for _ in range(max_steps):
            if self.stopped:
                return
            nxt = self.next_time()
            if until is not None and (nxt is None or nxt > until) and not self._busy:
                if self._drain_posted():
                    continue  # what a thread handed over may be due before ``until``
                if self._stepped is not None and self.now() < until:
                    self._stepped.set(until)
                self._drain_posted()
                return
            if not self.step():
                return
        raise RuntimeError(f"scheduler did not settle after {max_steps} steps")

    def stop(self) -> None:
        self.stopped = True


__all__ = ["Scheduler"]
