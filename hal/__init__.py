"""Hardware abstraction layer: device interfaces and backends. Knows nothing of the DSR.

Backends are registered by name in :data:`hal.base.REGISTRY` (role ->
name -> ``module:Class``) and imported lazily; a profile
(``hal/profiles/*.yaml``) chooses one per role.
"""

from hal import catalog as _catalog  # noqa: F401  (fills the registry)
from hal.base import (REGISTRY, BackendUnavailable, Device, DeviceError, Event, HALError,
                      backend_class, create, register)

__all__ = ["REGISTRY", "BackendUnavailable", "Device", "DeviceError", "Event", "HALError",
           "backend_class", "create", "register"]
