"""Clocks: the runtime's notion of "now", real or simulated.

Everything that waits (``for:`` rules, action durations, HAL timers) asks a
:class:`Clock`, so a whole session can run in virtual time, deterministically.
There is one clock interface, the HAL's (:mod:`hal.clock`): the engine and
the devices share it. :class:`RealClock` is :class:`hal.clock.WallClock`, by
the name the engine has always used.
"""

from __future__ import annotations

from hal.clock import Clock, VirtualClock, WallClock

RealClock = WallClock
"""Wall-clock time (monotonic), from ``start`` (a resumed session goes on from its journal's time)."""

__all__ = ["Clock", "RealClock", "VirtualClock", "WallClock"]
