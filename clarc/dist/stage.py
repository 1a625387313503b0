"""The simulated patient's devices when they live in the agents' processes.

In a distributed session the recogniser is the Speech agent's, the screens
the Panel's and the Tablet's, the camera the Person's and the Recorder's,
the body tracker the HMC's: each opened by the process of the agent that
needs it. The patient stays in the session's process (it reads the
session's replica of the DSR, as before) and acts through a :class:`Stage`:
the same ``require(role, capability)`` as :class:`hal.profile.Devices`, with
stand-ins that send each act to the processes owning the device
(:mod:`clarc.dist.control` ``act``). The recogniser's script is handed over
when the Speech agent is about to listen (its ``listen`` request): that is
when the patient, in the same process, would have scripted it.
"""

from __future__ import annotations

from typing import Any, Callable, Iterable, Mapping, Sequence

from hal.capabilities import Drawable, Playable, Pressable, ScriptableRecognizer, Staged

Send = Callable[[str, str, dict[str, Any]], None]
"""``send(role, op, args)``: the act, to every process owning a device of ``role``."""


class Stage:
    """Stand-ins for the devices of ``checked`` (the session's profile, opened to check
    the capabilities the patient needs), sending the patient's acts with ``send``."""

    def __init__(self, checked: Any, send: Send, now: Callable[[], float]) -> None:
        self._checked = checked
        self._send = send
        self._now = now
        self._script: list[list[Any]] = []
        self._proxies: dict[str, Any] = {}

    def __contains__(self, role: object) -> bool:
        return role in self._checked

    def has(self, role: str, capability: Any) -> bool:
        return bool(self._checked.has(role, capability))

    def require(self, role: str, capability: Any, needed_by: str | None = None) -> Any:
        """The stand-in of ``role``; raises as ``Devices.require`` does when the device lacks it."""
        self._checked.require(role, capability, needed_by)
        if role not in self._proxies:
            self._proxies[role] = _Stand(role, self)
        return self._proxies[role]

    def script_ops(self) -> list[list[Any]]:
        """What the patient did to the recogniser since the last listen (and forget it)."""
        ops, self._script = self._script, []
        return ops


class _Stand:
    """One device's stand-in: what the patient does to it goes to its owners."""

    def __init__(self, role: str, stage: Stage) -> None:
        self.role = role
        self.stage = stage

    # ScriptableRecognizer
    def clear(self) -> None:
        self.stage._script.append(["clear", None])

    def script(self, responses: Iterable[Mapping[str, Any]]) -> None:
        self.stage._script.append(["script", [dict(r) for r in responses]])

    # Pressable
    def press(self, option: int, at: float | None = None) -> float:
        self.stage._send(self.role, "press", {"option": int(option)})
        return self.stage._now()

    # Staged
    def set_scene(self, **scene: Any) -> None:
        self.stage._send(self.role, "set_scene", scene)

    # Playable
    def play(self, script: Iterable[Sequence[Any]], at: float | None = None, *,
             sway: float = 0.0) -> list[Any]:
        self.stage._send(self.role, "play", {"script": [list(step) for step in script], "sway": float(sway)})
        return []

    # Drawable
    def draw(self, strokes: Iterable[Sequence[Sequence[float]]], at: float | None = None) -> float:
        self.stage._send(self.role, "draw", {"strokes": [[[float(x), float(y)] for x, y in s] for s in strokes]})
        return self.stage._now()


CAPABILITIES = (ScriptableRecognizer, Pressable, Staged, Playable, Drawable)
"""What the stand-ins stand in for."""
