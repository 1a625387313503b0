"""Capabilities: what a caller may rely on a device to do, one typed protocol each.

A backend declares the capabilities it offers in its class attribute
``capabilities`` (a tuple of the protocols below); the test suite checks
every declaration against its protocol, so a declaration cannot lie. A
caller asks for the capability it needs instead of probing the backend::

    asr = devices.require("asr", ScriptableRecognizer,
                          needed_by="the simulated patient needs a scripted recogniser")
    asr.script([{"answer": 2}])       # typed as a ScriptableRecognizer

:func:`require` (and :meth:`hal.profile.Devices.require`) returns the device
typed as the capability, or raises :class:`MissingCapability`, whose message
names the role, the backend, the capability and the backends that have it:

    asr backend 'pocketsphinx' cannot be scripted (ScriptableRecognizer): the
    simulated patient needs a scripted recogniser; use backend 'scripted'

:func:`has` is the question for an optional use. Every device is an
:class:`~hal.base.EventSource` (it reports events); an object that is not a
HAL :class:`~hal.base.Device` (a test's stand-in) declares nothing: it is
judged by its methods alone.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import (TYPE_CHECKING, Any, Callable, Protocol, TypeGuard, TypeVar, cast,
                    runtime_checkable)

from hal.base import REGISTRY, Device, EventSource, HALError, backend_class

if TYPE_CHECKING:  # annotations only: these modules declare their capabilities from here
    import numpy as np

    from hal.asr.grammar import QuestionGrammar, Recognition
    from hal.body import Phase
    from hal.camera import Frame
    from hal.drawing import Stroke
    from hal.drive import Pose
    from hal.touch import Shown
    from hal.tts import Speech, VoiceNotice
    from hal.vision import Detection

__all__ = ["CAPABILITIES", "Asked", "Drawable", "Drivable", "EventSource", "FrameSource",
           "MissingCapability", "PersonDetector", "Playable", "PoseHistory", "Pressable", "Recognizer", "Recorder",
           "Screen", "ScriptableRecognizer", "Skeleton", "Staged", "Voice", "VoiceIncidents",
           "WavRecognizer", "declared", "has", "require"]

C = TypeVar("C")
Asked = Callable[..., C]
"""How a capability is passed to :func:`require` and :func:`has` (the protocol class
itself): typed as a callable, as mypy takes no protocol class for ``type[C]``."""


@runtime_checkable
class Voice(EventSource, Protocol):
    """Says sentences (role ``tts``): see :class:`hal.tts.TTS`."""

    def estimate(self, text: str, lang: str = "en") -> float: ...

    def synthesize(self, text: str, lang: str = "en", path: str | Path | None = None) -> Speech: ...

    def say(self, text: str, lang: str = "en") -> Speech: ...

    def cancel(self) -> None: ...


@runtime_checkable
class VoiceIncidents(Protocol):
    """A voice that tells what went wrong with it: every incident, and whether it gave up sound."""

    notices: list[VoiceNotice]
    degraded: str | None


@runtime_checkable
class Recognizer(EventSource, Protocol):
    """Listens for the answer to one question (role ``asr``): see :class:`hal.asr.ASR`."""

    def listen(self, grammar: QuestionGrammar, timeout: float) -> Recognition: ...


@runtime_checkable
class WavRecognizer(Protocol):
    """Recognises the speech in a WAV file."""

    def recognize_wav(self, path: str | Path, grammar: QuestionGrammar) -> Recognition: ...


@runtime_checkable
class ScriptableRecognizer(Protocol):
    """Hears what a script says the patient says (see :mod:`hal.asr.scripted`)."""

    def script(self, responses: Iterable[Mapping[str, Any]]) -> None: ...

    def clear(self) -> None: ...

    @property
    def pending(self) -> int: ...


@runtime_checkable
class Screen(EventSource, Protocol):
    """Shows a text with numbered options and reports touches (roles ``panel``, ``tablet``);
    may show pictures (:mod:`hal.pictures`) and a canvas to draw on (see
    :class:`hal.touch.TouchScreen`)."""

    def show(self, text: str, options: Sequence[str] = (), title: str = "",
             picture: str | Sequence[str] = (), canvas: bool = False, *,
             pictures: str | Sequence[str] = ()) -> Shown: ...

    def clear(self) -> None: ...


@runtime_checkable
class Pressable(Protocol):
    """A screen a simulated person can touch: :meth:`press` schedules a touch."""

    def press(self, option: int, at: float | None = None) -> float: ...


@runtime_checkable
class Drawable(Protocol):
    """A screen a simulated person can draw on: :meth:`draw` schedules a drawing handed in."""

    def draw(self, strokes: Sequence[Stroke], at: float | None = None) -> float: ...


@runtime_checkable
class FrameSource(Protocol):
    """Gives camera frames (role ``camera``)."""

    def read(self) -> Frame | None: ...

    @property
    def size(self) -> tuple[int, int]: ...


@runtime_checkable
class Staged(Protocol):
    """A camera whose scene a simulation sets: the person in view or not, how far, eyes shut."""

    def set_scene(self, person_visible: bool | None = None, distance: float | None = None,
                  x_offset: float | None = None, eyes_closed: bool | None = None) -> None: ...


@runtime_checkable
class PersonDetector(EventSource, Protocol):
    """Finds the patient in frames, reports ``person_seen`` / ``person_lost`` (role ``vision``)."""

    def observe(self, frame: Frame | np.ndarray) -> Detection | None: ...


@runtime_checkable
class Recorder(Protocol):
    """Records frames with overlays to a video file (role ``recorder``)."""

    @property
    def recording(self) -> bool: ...

    def start(self, path: str | Path, fps: float = 15.0,
              size: tuple[int, int] = (640, 480)) -> None: ...

    def write(self, frame: Frame | np.ndarray, overlay: Sequence[str] = ()) -> None: ...

    def stop(self) -> Path: ...


@runtime_checkable
class Drivable(EventSource, Protocol):
    """A mobile base that drives to a pose in the world frame (role ``base``)."""

    def go_to(self, x: float, y: float, theta: float) -> None: ...

    def stop(self) -> None: ...

    @property
    def pose(self) -> Pose: ...


@runtime_checkable
class PoseHistory(Protocol):
    """A base that can tell where it was at a time (an event's, say), not only now."""

    def pose_at(self, t: float) -> Pose: ...


@runtime_checkable
class Playable(Protocol):
    """A body tracker that plays a simulated person's script of timed phases (a walk)."""

    def play(self, script: Iterable[Sequence[Any]], at: float | None = None, *,
             sway: float = 0.0) -> list[Phase]: ...


@runtime_checkable
class Skeleton(Protocol):
    """A body tracker's joints (role ``body``): see :meth:`hal.body.BodyTracker.joints`."""

    def joints(self, now: float | None = None) -> dict[str, tuple[float, float, float]] | None: ...


CAPABILITIES: tuple[type, ...] = (
    EventSource, Voice, VoiceIncidents, Recognizer, WavRecognizer, ScriptableRecognizer, Screen,
    Pressable, Drawable, FrameSource, Staged, PersonDetector, Recorder, Drivable, PoseHistory, Playable, Skeleton)
"""Every capability, for an object that declares none (it is judged by its methods)."""

_CANNOT: dict[type, str] = {
    EventSource: "report events", Voice: "speak", VoiceIncidents: "report the voice's incidents",
    Recognizer: "listen", WavRecognizer: "recognise WAV files",
    ScriptableRecognizer: "be scripted", Screen: "show a question", Pressable: "be pressed",
    Drawable: "be drawn on",
    FrameSource: "give camera frames", Staged: "have its scene set", PersonDetector: "find people",
    Recorder: "record video", Drivable: "drive", PoseHistory: "tell where it was at a time",
    Playable: "play a script of timed phases", Skeleton: "give a person's joints",
}


class MissingCapability(HALError, TypeError):
    """A device (or a profile) does not offer a capability its caller needs.

    Attributes:
        role: the device's role.
        backend: its backend's name (None: the profile has no device for the role).
        capability: the protocol asked for.
        alternatives: the role's backends that do offer it.
    """

    def __init__(self, role: str, backend: str | None, capability: type,
                 needed_by: str | None = None, alternatives: Sequence[str] = (),
                 profile: str | None = None) -> None:
        self.role, self.backend, self.capability = role, backend, capability
        self.alternatives = tuple(alternatives)
        name = capability.__name__
        ability = _CANNOT.get(capability, f"do what {name} does")
        why = f": {needed_by}" if needed_by else ""
        use = ", ".join(repr(a) for a in self.alternatives)
        if backend is None:
            where = f"profile {profile!r}" if profile else "the profile"
            message = (f"{where} has no {role} device, so nothing can {ability} ({name}){why}; "
                       + (f"add a {role} role with backend {use}" if use else f"add a {role} role"))
        else:
            message = f"{role} backend {backend!r} cannot {ability} ({name}){why}"
            if use:
                message += f"; use backend {use}"
        super().__init__(message)


def declared(device: object) -> tuple[type, ...]:
    """The capabilities ``device`` offers: its class's declaration for a HAL device;
    for any other object, the capabilities whose methods it has."""
    if isinstance(device, Device):
        return type(device).capabilities
    return tuple(c for c in CAPABILITIES if isinstance(device, c))


def has(device: object, capability: Asked[C]) -> TypeGuard[C]:
    """Whether ``device`` offers ``capability`` (for an optional use; see :func:`require`)."""
    protocol = cast(type, capability)
    return protocol in declared(device) and isinstance(device, protocol)


def require(device: object, capability: Asked[C], *, role: str | None = None,
            backend: str | None = None, needed_by: str | None = None) -> C:
    """``device``, typed as ``capability``; or :class:`MissingCapability` saying who needs it.

    Args:
        role: the device's role, for the message (default: the device's own).
        backend: its backend's name (default: the name it is registered under).
        needed_by: who needs the capability, and what for (one clause).
    """
    if has(device, capability):
        return device
    role = role or (device.role if isinstance(device, Device) else "device")
    protocol = cast(type, capability)
    raise MissingCapability(role, backend or backend_name(role, device), protocol, needed_by,
                            offering(role, protocol))


def backend_name(role: str, device: object) -> str:
    """The name ``device``'s class is registered under for ``role`` (else the class's name)."""
    cls = type(device)
    target = f"{cls.__module__}:{cls.__qualname__}"
    return next((name for name, t in REGISTRY.get(role, {}).items() if t == target), cls.__name__)


def offering(role: str, capability: type) -> list[str]:
    """The backends of ``role`` that declare ``capability`` (those that can be imported here)."""
    names = []
    for name in REGISTRY.get(role, {}):
        try:
            cls = backend_class(role, name)
        except HALError:  # its package is missing here: it is no advice
            continue
        if capability in cls.capabilities:
            names.append(name)
    return names
