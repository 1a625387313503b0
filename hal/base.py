"""What every device of the hardware abstraction layer shares.

A device is created from a profile entry (``backend`` plus options), knows
the clock it runs on (real or simulated: any object with ``now()``), and
reports what happens as :class:`Event` values to the sink it is given
(``emit``). The HAL knows nothing of the DSR: agents turn events into DSR
edits and DSR states into device calls.
"""

from __future__ import annotations

import importlib
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol


class HALError(Exception):
    """Root of the HAL's errors."""


class BackendUnavailable(HALError):
    """A backend cannot run here (a missing package, library or device).

    The message says in one line what is missing and how to get it.
    """


class DeviceError(HALError):
    """A device failed while doing something (the action fails, not the agent)."""


class Clock(Protocol):
    def now(self) -> float: ...


class WallClock:
    """Seconds since creation (the default when no clock is given)."""

    def __init__(self) -> None:
        self._t0 = time.monotonic()

    def now(self) -> float:
        return time.monotonic() - self._t0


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


class Device:
    """Base of every backend.

    Subclasses set ``role`` and ``supports`` (the capabilities they offer,
    e.g. ``{"speak", "wav"}``) and may override :meth:`close`.
    """

    role = "device"
    supports: frozenset[str] = frozenset()

    def __init__(self, *, clock: Clock | None = None, emit: Sink | None = None,
                 **options: Any) -> None:
        self.clock: Clock = clock or WallClock()
        self._emit = emit
        self.options = options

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
