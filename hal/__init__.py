"""Hardware abstraction layer: device interfaces and backends. Knows nothing of the DSR.

Backends are registered by name in :data:`hal.base.REGISTRY` (role ->
name -> ``module:Class``) and imported lazily; a profile
(``hal/profiles/*.yaml``) chooses one per role. Each declares the
capabilities it offers (:mod:`hal.capabilities`); every device runs on one
kind of clock (:mod:`hal.clock`).
"""

from hal import catalog as _catalog  # noqa: F401  (fills the registry)
from hal.base import (REGISTRY, BackendUnavailable, Device, DeviceError, Event, HALError,
                      backend_class, create, register)
from hal.capabilities import MissingCapability, has, require
from hal.clock import Clock, VirtualClock, WallClock

__all__ = ["REGISTRY", "BackendUnavailable", "Clock", "Device", "DeviceError", "Event", "HALError",
           "MissingCapability", "VirtualClock", "WallClock", "backend_class", "create", "has",
           "register", "require"]
