"""Clocks: the runtime's notion of "now", real or simulated.

Everything that waits (``for:`` rules, action durations, HAL timers) asks a
:class:`Clock`, so a whole session can run in virtual time, deterministically.
"""

from __future__ import annotations

import time
from typing import Protocol


class Clock(Protocol):
    def now(self) -> float:
        """Seconds since the clock's epoch."""
        ...


class RealClock:
    """Wall-clock time (monotonic), starting at ``start`` when created (a resumed
    session goes on from where its journal stopped)."""

    def __init__(self, start: float = 0.0) -> None:
        self._t0 = time.monotonic() - start

    def now(self) -> float:
        return time.monotonic() - self._t0


class VirtualClock:
    """Simulated time that moves only when told to."""

    def __init__(self, start: float = 0.0) -> None:
        self._t = float(start)

    def now(self) -> float:
        return self._t

    def advance(self, seconds: float) -> float:
        if seconds < 0:
            raise ValueError("a virtual clock does not go backwards")
        self._t += seconds
        return self._t

    def set(self, t: float) -> None:
        if t < self._t:
            raise ValueError(f"a virtual clock does not go backwards ({t} < {self._t})")
        self._t = float(t)

    def __call__(self) -> float:  # usable as a DSRGraph clock
        return self._t
