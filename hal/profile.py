"""Profiles: which backend plays each role on this machine, and opening them.

A profile is a YAML file::

    profile: sim
    description: everything simulated
    roles:
      tts:   {backend: espeak, options: {}, fallback: silent}
      panel: {backend: sim, options: {latency: 0.05}}
      base:  sim                      # short for {backend: sim}

``fallback`` is a backend name (it gets the same options) or
``{backend: name, options: {...}}``; it is used when the chosen backend
raises :class:`~hal.base.BackendUnavailable` (a package, library or device
missing here). :func:`load_profile` checks roles, backends and keys against
the registry without importing any backend, and reports ``file:line``.
:func:`open_devices` creates the devices.

Devices that run on the clock (the simulated ones) schedule their own
events on the clock they are given (``clock.call_at``): nothing polls them.
A caller asks :meth:`Devices.require` for the capability it needs
(:mod:`hal.capabilities`), and :meth:`Devices.has` for an optional one.
"""

from __future__ import annotations

import inspect
from collections.abc import Iterator, Mapping, Sequence
from importlib import resources
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar, cast

import yaml

from hal import catalog as _catalog  # noqa: F401  (fills the registry)
from hal.base import REGISTRY, BackendUnavailable, Device, DeviceError, HALError, Sink, backend_class
from hal.capabilities import Asked, MissingCapability, has, offering, require
from hal.clock import Clock, WallClock

C = TypeVar("C")

# importlib.resources, not the source file's folder: the profiles ship as
# package data and are found wherever hal is installed.
PROFILES = Path(str(resources.files("hal") / "profiles"))
"""Where :func:`load_profile` looks for a profile given by name (after the caller's folders)."""

_TOP_KEYS = ("profile", "description", "roles")
_ROLE_KEYS = ("backend", "options", "fallback")
_FALLBACK_KEYS = ("backend", "options")


class ProfileError(HALError, ValueError):
    """A profile that cannot be read or used; ``str()`` starts with ``file:line:col:`` when known."""

    def __init__(self, message: str, file: str | None = None, line: int | None = None,
                 column: int | None = None) -> None:
        self.message, self.file, self.line, self.column = message, file, line, column
        where = file or ""
        if file and line:
            where += f":{line}:{column or 1}"
        super().__init__(f"{where}: {message}" if where else message)


MAX_PROFILE_BYTES = 256 * 1024
"""A profile's largest size (the shipped ones are under 2 KB): ``--hal /dev/zero``
must not read forever."""


@dataclass(frozen=True)
class Backend:
    """A backend chosen for a role, with its options, and where the profile says so."""

    name: str
    options: dict[str, Any] = field(default_factory=dict)
    file: str | None = None
    line: int | None = None


@dataclass(frozen=True)
class RoleConfig:
    """A role's backend and its fallback."""

    role: str
    backend: Backend
    fallback: Backend | None = None
    where: str = ""


@dataclass(frozen=True)
class Profile:
    """A validated profile: role -> :class:`RoleConfig`, in the file's order."""

    name: str
    roles: dict[str, RoleConfig]
    description: str = ""
    path: Path | None = None

    def __getitem__(self, role: str) -> RoleConfig:
        return self.roles[role]

    def __contains__(self, role: object) -> bool:
        return role in self.roles


def available_profiles(folders: Sequence[Path] = ()) -> list[str]:
    """The names of the profiles in ``folders`` and :data:`PROFILES`."""
    return sorted({p.stem for f in (*folders, PROFILES) for p in f.glob("*.yaml")})


def load_profile(path_or_name: str | Path, folders: Sequence[Path] = ()) -> Profile:
    """Read and check a profile: a file, or a name (``"sim"``) looked up in
    ``folders``, then in :data:`PROFILES`.

    Raises:
        ProfileError: no such profile, bad YAML, unknown role, backend or key.
    """
    path = Path(path_or_name)
    if isinstance(path_or_name, str) and path.suffix == "" and len(path.parts) == 1:
        found = [f / f"{path_or_name}.yaml" for f in (*folders, PROFILES) if (f / f"{path_or_name}.yaml").is_file()]
        if not found:
            raise ProfileError(f"no profile named {path_or_name!r} "
                               f"(known: {', '.join(available_profiles(folders)) or 'none'})")
        path = found[0]
    try:
        with path.open("rb") as f:
            data = f.read(MAX_PROFILE_BYTES + 1)
    except OSError as e:
        raise ProfileError(f"cannot read the profile: {e.strerror or e}", str(path)) from e
    if len(data) > MAX_PROFILE_BYTES:
        raise ProfileError(f"the profile is larger than {MAX_PROFILE_BYTES} bytes: is it a profile?",
                           str(path), 1, 1)
    if b"\0" in data:
        line = data.count(b"\n", 0, data.index(b"\0")) + 1
        raise ProfileError("a NUL byte: the profile is not text", str(path), line,
                           data.index(b"\0") - data.rfind(b"\n", 0, data.index(b"\0")))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise ProfileError("the profile is not UTF-8 text", str(path), line,
                           e.start - data.rfind(b"\n", 0, e.start)) from None
    return parse_profile(text, str(path), path=path)


def parse_profile(text: str, source: str = "<profile>", *, path: Path | None = None) -> Profile:
    """Check a profile given as YAML text; ``source`` names it in errors."""
    return _Parser(source).profile(text, path)


class _Parser:
    def __init__(self, source: str) -> None:
        self.source = source
        self._loader = yaml.SafeLoader("")

    def error(self, message: str, node: yaml.Node | None) -> ProfileError:
        if node is None:
            return ProfileError(message, self.source)
        return ProfileError(message, self.source, node.start_mark.line + 1, node.start_mark.column + 1)

    def where(self, node: yaml.Node) -> str:
        return f"{self.source}:{node.start_mark.line + 1}:{node.start_mark.column + 1}"

    def value(self, node: yaml.Node) -> Any:
        return self._loader.construct_object(node, deep=True)

    def mapping(self, node: yaml.Node, what: str, keys: tuple[str, ...] | None
                ) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        """A mapping node's entries (key -> (key node, value node)), checked."""
        if not isinstance(node, yaml.MappingNode):
            raise self.error(f"{what} must be a mapping", node)
        out: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        for k, v in node.value:
            key = self.value(k)
            if not isinstance(key, str):
                raise self.error(f"{what}: keys must be strings, not {key!r}", k)
            if key in out:
                raise self.error(f"{what}: {key!r} given twice "
                                 f"(first on line {out[key][0].start_mark.line + 1})", k)
            if keys is not None and key not in keys:
                raise self.error(f"{what}: unknown key {key!r} (expected: {', '.join(keys)})", k)
            out[key] = (k, v)
        return out

    def string(self, node: yaml.Node, what: str) -> str:
        value = self.value(node)
        if not isinstance(value, str) or not value:
            raise self.error(f"{what} must be a non-empty string, not {value!r}", node)
        return value

    def profile(self, text: str, path: Path | None) -> Profile:
        try:
            # A profile is a few hand-written lines: anchors and aliases have no
            # use there, and refusing them makes an alias bomb impossible.
            for token in yaml.scan(text, Loader=yaml.SafeLoader):
                if isinstance(token, (yaml.AliasToken, yaml.AnchorToken)):
                    m = token.start_mark
                    raise ProfileError("YAML anchors and aliases are not allowed in a profile",
                                       self.source, m.line + 1, m.column + 1)
            root = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.MarkedYAMLError as e:
            mark = e.problem_mark or e.context_mark
            raise ProfileError(f"not valid YAML: {e.problem or 'syntax error'}", self.source,
                               mark.line + 1 if mark else None, mark.column + 1 if mark else None) from e
        except RecursionError:
            raise ProfileError("the profile nests too deep", self.source, 1, 1) from None
        if root is None:
            raise ProfileError("the profile is empty (it needs a 'roles' mapping)", self.source, 1, 1)
        top = self.mapping(root, "the profile", _TOP_KEYS)
        if "roles" not in top:
            raise self.error("the profile has no 'roles' mapping", root)
        name = self.string(top["profile"][1], "'profile'") if "profile" in top else (
            path.stem if path is not None else self.source)
        description = self.value(top["description"][1]) if "description" in top else ""
        if not isinstance(description, str):
            raise self.error("'description' must be a string", top["description"][1])
        roles: dict[str, RoleConfig] = {}
        for role, (knode, vnode) in self.mapping(top["roles"][1], "roles", None).items():
            if role not in REGISTRY:
                raise self.error(f"unknown role {role!r} (known: {', '.join(sorted(REGISTRY))})",
                                 knode)
            roles[role] = self.role(role, knode, vnode)
        return Profile(name, roles, description, path)

    def role(self, role: str, knode: yaml.Node, node: yaml.Node) -> RoleConfig:
        if isinstance(node, yaml.ScalarNode):  # `base: sim`
            return RoleConfig(role, self.backend(role, node, None), None, self.where(knode))
        entries = self.mapping(node, f"role {role!r}", _ROLE_KEYS)
        if "backend" not in entries:
            raise self.error(f"role {role!r} has no 'backend'", node)
        options_node = entries["options"][1] if "options" in entries else None
        backend = self.backend(role, entries["backend"][1], options_node)
        fallback = None
        if "fallback" in entries:
            fnode = entries["fallback"][1]
            if isinstance(fnode, yaml.ScalarNode):  # the same options as the backend
                fallback = self.backend(role, fnode, options_node)
            else:
                fentries = self.mapping(fnode, f"role {role!r}: 'fallback'", _FALLBACK_KEYS)
                if "backend" not in fentries:
                    raise self.error(f"role {role!r}: the fallback has no 'backend'", fnode)
                fallback = self.backend(role, fentries["backend"][1],
                                        fentries["options"][1] if "options" in fentries else None)
            if fallback.name == backend.name:
                raise self.error(f"role {role!r}: the fallback is the backend itself", fnode)
        return RoleConfig(role, backend, fallback, self.where(knode))

    def backend(self, role: str, node: yaml.Node, options: yaml.Node | None) -> Backend:
        name = self.string(node, f"role {role!r}: the backend")
        if name not in REGISTRY.get(role, {}):
            known = ", ".join(sorted(REGISTRY.get(role, {}))) or "none"
            raise self.error(f"unknown {role} backend {name!r} (known: {known})", node)
        opts: dict[str, Any] = {}
        if options is not None:
            value = self.value(options)
            if value is not None:
                if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
                    raise self.error(f"role {role!r}: 'options' must be a mapping of names "
                                     f"to values", options)
                if {"clock", "emit"} & value.keys():
                    raise self.error(f"role {role!r}: 'clock' and 'emit' are not options "
                                     f"(the session gives them)", options)
                opts = value
        at = options if options is not None else node
        return Backend(name, opts, self.source, at.start_mark.line + 1)


class Devices(Mapping[str, Device]):
    """The devices of a session, by role (``devices["panel"]``), as opened by :func:`open_devices`.

    Attributes:
        profile: the profile they come from.
        backends: role -> the backend actually used (the fallback's name if it was used).
    """

    def __init__(self, profile: Profile, devices: dict[str, Device], backends: dict[str, str],
                 notes: list[str]) -> None:
        self.profile = profile
        self.backends = backends
        self._fallbacks = notes
        self._devices = devices
        self._closed = False

    @property
    def notes(self) -> list[str]:
        """One line per fallback taken, saying why; then what each device says of how
        it runs here (``"tts: no audio output here; ..."``)."""
        return [*self._fallbacks,
                *(f"{role}: {note}" for role, d in self._devices.items() for note in d.notes)]

    def require(self, role: str, capability: Asked[C], needed_by: str | None = None) -> C:
        """The device of ``role``, typed as ``capability``.

        Args:
            needed_by: who needs it and what for, for the message (one clause).

        Raises:
            MissingCapability: the profile has no such device, or its backend does not
                offer the capability; the message names the role, the backend, the
                capability and the backends that offer it.
        """
        if role not in self._devices:
            protocol = cast(type, capability)
            raise MissingCapability(role, None, protocol, needed_by, offering(role, protocol),
                                    profile=self.profile.name)
        return require(self._devices[role], capability, role=role, backend=self.backends[role],
                       needed_by=needed_by)

    def has(self, role: str, capability: Asked[Any]) -> bool:
        """Whether there is a device of ``role`` that offers ``capability`` (an optional use)."""
        return role in self._devices and has(self._devices[role], capability)

    def __getitem__(self, role: str) -> Device:
        try:
            return self._devices[role]
        except KeyError:
            raise KeyError(f"profile {self.profile.name!r} has no {role!r} device "
                           f"(it has: {', '.join(self._devices) or 'none'})") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._devices)

    def __len__(self) -> int:
        return len(self._devices)

    def close(self) -> None:
        """Close every device, the last opened first; closing twice does nothing."""
        if self._closed:
            return
        self._closed = True
        _close_all(list(self._devices.values()))

    def __enter__(self) -> "Devices":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_devices(profile: Profile | str | Path, clock: Clock | None = None,
                 emit: Sink | None = None, *,
                 overrides: Mapping[str, Mapping[str, Any]] | None = None) -> Devices:
    """Create the devices of ``profile``, each on ``clock`` and reporting to ``emit``.

    A backend that raises :class:`~hal.base.BackendUnavailable` (when its
    module is imported or when it is created) is replaced by the role's
    fallback, and ``devices.notes`` says why. ``overrides`` adds or replaces
    options per role (for the backend and its fallback), e.g. a scenario's
    answers for a scripted recogniser.

    Raises:
        BackendUnavailable: a backend is unavailable and has no (usable) fallback.
        ProfileError: options the backend does not take.
    """
    if not isinstance(profile, Profile):
        profile = load_profile(profile)
    clock = clock or WallClock()
    overrides = overrides or {}
    unknown = set(overrides) - set(profile.roles)
    if unknown:
        raise ProfileError(f"overrides for roles the profile does not have: "
                           f"{', '.join(sorted(unknown))}", str(profile.path or profile.name))
    devices: dict[str, Device] = {}
    backends: dict[str, str] = {}
    notes: list[str] = []
    try:
        for role, config in profile.roles.items():
            extra = dict(overrides.get(role, {}))
            try:
                device = _create(role, config.backend, clock, emit, extra)
                backends[role] = config.backend.name
            except (BackendUnavailable, DeviceError) as e:  # a device that cannot open is not here
                if config.fallback is None:
                    raise BackendUnavailable(f"{config.where}: {e} (no fallback for {role!r} "
                                             f"in profile {profile.name!r})") from e
                try:
                    device = _create(role, config.fallback, clock, emit, extra)
                except BackendUnavailable as e2:
                    raise BackendUnavailable(f"{config.where}: {e}; and its fallback: {e2}") from e2
                backends[role] = config.fallback.name
                notes.append(f"{role}: {config.backend.name} unavailable ({e}); "
                             f"using {config.fallback.name}")
            devices[role] = device
    except BaseException:
        _close_all(list(devices.values()))
        raise
    return Devices(profile, devices, backends, notes)


def _create(role: str, backend: Backend, clock: Clock, emit: Sink | None,
            extra: dict[str, Any]) -> Device:
    cls = backend_class(role, backend.name)
    options = {**backend.options, **extra}
    try:
        inspect.signature(cls).bind(clock=clock, emit=emit, **options)
    except TypeError as e:
        raise ProfileError(f"{role} backend {backend.name!r} does not take these options: {e}",
                           backend.file, backend.line) from e
    return cls(clock=clock, emit=emit, **options)


def _close_all(devices: list[Device]) -> None:
    """Close ``devices`` in reverse order; the first error is raised after trying them all."""
    first: BaseException | None = None
    for device in reversed(devices):
        try:
            device.close()
        except Exception as e:  # one device failing to close must not leak the others
            first = first or e
    if first is not None:
        raise first
