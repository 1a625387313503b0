"""One scheduler for all agents: timed callbacks on a real or virtual clock.

In virtual time the scheduler is a discrete-event simulation: it jumps the
clock to the next due callback, so a 15-minute session runs in seconds and
always the same way. In real time it sleeps until the next callback, and
worker threads (blocking HAL calls: TTS, ASR, camera) hand their results
back with :meth:`Scheduler.post`, so all DSR edits happen on one thread.
"""

from __future__ import annotations

import heapq
import itertools
import queue
import threading
import time
from typing import Any, Callable

from clarc.clock import Clock, RealClock, VirtualClock

Callback = Callable[[], Any]


class Scheduler:
    def __init__(self, clock: Clock | None = None) -> None:
        self.clock = clock or VirtualClock()
        self.virtual = isinstance(self.clock, VirtualClock)
        self._heap: list[tuple[float, int, Callback]] = []
        self._seq = itertools.count()
        self._posted: queue.SimpleQueue[Callback] = queue.SimpleQueue()
        self._busy = 0  # worker threads still running (real time)
        self._lock = threading.Lock()
        self.stopped = False
        self.callbacks = 0  # callbacks run so far (timers, device events, agent pumps)

    def now(self) -> float:
        return self.clock.now()

    def at(self, t: float, callback: Callback) -> None:
        """Run ``callback`` at clock time ``t`` (at once if ``t`` is past)."""
        heapq.heappush(self._heap, (t, next(self._seq), callback))

    def after(self, seconds: float, callback: Callback) -> None:
        self.at(self.now() + max(0.0, seconds), callback)

    def soon(self, callback: Callback) -> None:
        self.at(self.now(), callback)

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

    def _drain_posted(self) -> bool:
        ran = False
        while True:
            try:
                cb = self._posted.get_nowait()
            except queue.Empty:
                return ran
            cb()
            ran = True

    def next_time(self) -> float | None:
        return self._heap[0][0] if self._heap else None

    def step(self) -> bool:
        """Run the callbacks due next (advancing a virtual clock); False when idle."""
        if self._drain_posted():
            return True
        if not self._heap:
            if self._busy and not self.virtual:
                time.sleep(0.005)
                return True
            return False
        t = self._heap[0][0]
        now = self.now()
        if t > now:
            if self.virtual:
                assert isinstance(self.clock, VirtualClock)
                self.clock.set(t)
            else:
                time.sleep(min(t - now, 0.02))
                return True
        while self._heap and self._heap[0][0] <= self.now():
            _, _, cb = heapq.heappop(self._heap)
            self.callbacks += 1
            cb()
            self._drain_posted()
        return True

    def run(self, until: float | None = None, max_steps: int = 10_000_000) -> None:
        """Run until idle, ``stop()``, or the clock reaches ``until``."""
        for _ in range(max_steps):
            if self.stopped:
                return
            nxt = self.next_time()
            if until is not None and (nxt is None or nxt > until) and not self._busy:
                if self.virtual and self.now() < until:
                    assert isinstance(self.clock, VirtualClock)
                    self.clock.set(until)
                self._drain_posted()
                return
            if not self.step():
                return
        raise RuntimeError(f"scheduler did not settle after {max_steps} steps")

    def stop(self) -> None:
        self.stopped = True


__all__ = ["Scheduler", "RealClock", "VirtualClock"]
