"""What every device of the hardware abstraction layer shares.

A device is created from a profile entry (``backend`` plus options), knows
the clock it runs on (a :class:`hal.clock.Clock`, real or virtual), and
reports what happens as :class:`Event` values to the sink it is given
(``emit``), each stamped with the time it happened. A simulated device
schedules its own events on that clock (``clock.call_at``), so nobody polls
it. What a device can do for its callers is declared as typed capabilities
(:mod:`hal.capabilities`). The HAL knows nothing of the DSR: agents turn
events into DSR edits and DSR states into device calls.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol, runtime_checkable

from hal.clock import Clock, WallClock

__all__ = ["REGISTRY", "BackendUnavailable", "Clock", "Device", "DeviceError", "Event",
           "EventSource", "HALError", "Sink", "WallClock", "backend_class", "create", "register"]


class HALError(Exception):
    """Root of the HAL's errors."""


class BackendUnavailable(HALError):
    """A backend cannot run here (a missing package, library or device).

    The message says in one line what is missing and how to get it.
    """


class DeviceError(HALError):
    """A device failed while doing something (the action fails, not the agent)."""


@dataclass(frozen=True)
class Event:
    """Something a device reports: ``answer(value=2)``, ``touched(option=1)``..."""

    source: str  # the device's role: "asr", "panel", ...
    name: str
    args: dict[str, Any] = field(default_factory=dict)
    time: float = 0.0

    def __str__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.args.items())
        return f"{self.source}.{self.name}({args})"


Sink = Callable[[Event], None]


@runtime_checkable
class EventSource(Protocol):
    """The capability every device has: it reports what happens as events, to the sink
    it is connected to (see :mod:`hal.capabilities` for the others)."""

    role: str

    def connect(self, emit: Sink) -> None: ...

    def emit(self, name: str, /, **args: Any) -> Event: ...


class Device:
    """Base of every backend.

    Subclasses set ``role``, ``capabilities`` (the protocols of
    :mod:`hal.capabilities` their callers may rely on: the whole tuple, a
    base's included, as ``Device.capabilities + (Screen,)``) and ``supports`` (finer features, as strings, for
    diagnostics: ``{"photo_face"}``), and may override :meth:`close`.

    Attributes:
        clock: the clock the device runs on (a :class:`~hal.clock.WallClock` when none is given).
        notes: lines saying how the device runs here when that is not as
            configured (a voice without a sound card speaking silently...);
            a session reports them.
    """

    role = "device"
    capabilities: tuple[type, ...] = (EventSource,)
    supports: frozenset[str] = frozenset()

    def __init__(self, *, clock: Clock | None = None, emit: Sink | None = None,
                 **options: Any) -> None:
        self.clock: Clock = clock or WallClock()
        self._emit = emit
        self.options = options
        self.notes: list[str] = []

    def connect(self, emit: Sink) -> None:
        """Where to report events (the agent's queue)."""
        self._emit = emit

    def emit(self, name: str, /, **args: Any) -> Event:
        """Report ``name(**args)`` now (``name`` is positional: an event may have a ``name`` argument)."""
        return self.emit_at(self.clock.now(), name, **args)

    def emit_at(self, t: float, name: str, /, **args: Any) -> Event:
        """Report an event stamped with the time it happened (``t``), not when it is sent."""
        ev = Event(self.role, name, args, t)
        if self._emit is not None:
            self._emit(ev)
        return ev

    def emit_when(self, t: float, name: str, /, **args: Any) -> None:
        """Report ``name(**args)`` at clock time ``t``: now if ``t`` is not later, else when
        the clock gets there (a virtual clock's call returned at once, its outcome comes later)."""
        if t <= self.clock.now():
            self.emit_at(t, name, **args)
        else:
            self.clock.call_at(t, lambda: self.emit_at(t, name, **args))

    def close(self) -> None:
        """Release the device (files, windows, engines)."""

    def __enter__(self) -> "Device":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# role -> backend name -> "module:Class". Imported only when chosen, so a
# missing optional package only matters to the profile that asks for it.
REGISTRY: dict[str, dict[str, str]] = {}


def register(role: str, name: str, target: str) -> None:
    REGISTRY.setdefault(role, {})[name] = target


def backend_class(role: str, name: str) -> type[Device]:
    """The class of a backend, imported now.

    Raises:
        HALError: unknown role or backend.
        BackendUnavailable: the backend's module cannot be imported here.
    """
    try:
        target = REGISTRY[role][name]
    except KeyError:
        known = ", ".join(sorted(REGISTRY.get(role, {}))) or "none"
        raise HALError(f"no {role} backend {name!r} (known: {known})") from None
    module, _, cls = target.partition(":")
    try:
        mod = importlib.import_module(module)
    except ImportError as e:
        missing = e.name or str(e)
        if missing.startswith("hal"):  # our own module: a bug or a partial checkout, not a package
            raise BackendUnavailable(f"{role} backend {name!r}: cannot import {missing} ({e})") from e
        raise BackendUnavailable(f"{role} backend {name!r} needs {missing}: "
                                 f"pip install it, or choose another backend") from e
    return getattr(mod, cls)


def create(role: str, name: str, **options: Any) -> Device:
    """Instantiate a backend by role and name."""
    return backend_class(role, name)(**options)
