"""Capabilities: every backend's declaration holds, ``require`` says who lacks what, and
clarc asks for capabilities instead of probing devices."""

from __future__ import annotations

import ast
import re
import shutil
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import pytest

import hal
from hal.base import REGISTRY, BackendUnavailable, Device, EventSource, HALError, backend_class
from hal.body import SimBodyTracker
from hal.capabilities import (CAPABILITIES, Drawable, Drivable, MissingCapability, Playable, PoseHistory,
                              Pressable, ScriptableRecognizer, Screen, Voice, declared, has,
                              require)
from hal.clock import VirtualClock
from hal.drive import SimBase
from hal.profile import open_devices, parse_profile
from hal.touch import SimPanel
from hal.tts.silent import SilentTTS

ROOT = Path(__file__).resolve().parents[2]
BACKENDS = sorted((role, name) for role, names in REGISTRY.items() for name in names)


def members(capability: type) -> tuple[set[str], set[str]]:
    """A protocol's (methods and properties, data attributes), its bases' included."""
    methods: set[str] = set()
    data: set[str] = set()
    for k in capability.__mro__:
        if k in (object, Protocol) or not vars(k).get("_is_protocol", False):
            continue
        methods |= {n for n in vars(k) if not n.startswith("_")}
        data |= set(vars(k).get("__annotations__", {}))
    return methods - data, data


def make(role: str, name: str, tmp_path: Path) -> Device:
    """An instance of a backend, on a virtual clock; skips where this machine cannot make one."""
    options: dict[str, Any] = {}
    if (role, name) == ("camera", "opencv"):
        video = tmp_path / "tiny.avi"
        with hal.create("recorder", "opencv", clock=VirtualClock()) as rec:
            rec.start(video, fps=5.0, size=(64, 48))
            for _ in range(3):
                rec.write(np.zeros((48, 64, 3), np.uint8))
        options = {"source": str(video)}
    elif (role, name) == ("camera", "synthetic"):
        options = {"face": "drawn"}
    elif (role, name) == ("tts", "espeak"):
        if shutil.which("espeak-ng") is None:
            pytest.skip("espeak-ng is not installed (apt install espeak-ng)")
        options = {"cache": False}
    try:
        return hal.create(role, name, clock=VirtualClock(), **options)
    except BackendUnavailable as e:
        pytest.skip(f"{role} backend {name!r} cannot run here: {e}")


@pytest.mark.parametrize("role, name", BACKENDS, ids=[f"{r}-{n}" for r, n in BACKENDS])
def test_a_backends_declared_capabilities_hold(role: str, name: str, tmp_path: Path) -> None:
    cls = backend_class(role, name)
    assert cls.capabilities[0] is EventSource
    assert len(set(cls.capabilities)) == len(cls.capabilities)
    assert all(c in CAPABILITIES for c in cls.capabilities), cls.capabilities
    for capability in cls.capabilities:  # on the class: what needs no instance
        methods, _ = members(capability)
        missing = sorted(m for m in methods if not callable(getattr(cls, m, None))
                         and not isinstance(getattr(cls, m, None), property))
        assert not missing, f"{name} declares {capability.__name__} but has no {missing}"
    device = make(role, name, tmp_path)
    try:
        for capability in cls.capabilities:
            assert isinstance(device, capability), f"{name} declares {capability.__name__}"
            assert has(device, capability) and require(device, capability) is device
    finally:
        device.close()


def test_every_capability_is_offered_by_some_backend() -> None:
    offered = {c for role, name in BACKENDS for c in backend_class(role, name).capabilities}
    assert offered == set(CAPABILITIES)


def test_what_a_backend_does_not_declare_it_does_not_offer() -> None:
    panel = SimPanel(clock=VirtualClock())
    assert declared(panel) == (EventSource, Screen, Pressable, Drawable)
    assert not has(panel, Playable) and not has(SilentTTS(), Pressable)


def test_require_names_the_role_the_backend_the_capability_and_who_has_it() -> None:
    pytest.importorskip("pocketsphinx")
    try:
        devices = open_devices(parse_profile("roles:\n  asr: pocketsphinx\n  panel: sim\n"),
                               VirtualClock())
    except BackendUnavailable as e:
        pytest.skip(f"pocketsphinx cannot run here: {e}")
    with devices, pytest.raises(MissingCapability) as info:
        devices.require("asr", ScriptableRecognizer,
                        "the simulated patient needs a scripted recogniser")
    assert str(info.value) == (
        "asr backend 'pocketsphinx' cannot be scripted (ScriptableRecognizer): the simulated "
        "patient needs a scripted recogniser; use backend 'scripted', 'spoken'")
    err = info.value
    assert (err.role, err.backend, err.capability, err.alternatives) == (
        "asr", "pocketsphinx", ScriptableRecognizer, ("scripted", "spoken"))
    assert isinstance(err, HALError) and isinstance(err, TypeError)


def test_require_on_a_profile_without_the_role_says_what_to_add() -> None:
    devices = open_devices(parse_profile("profile: kiosk\nroles:\n  panel: sim\n"), VirtualClock())
    assert devices.require("panel", Pressable) is devices["panel"]
    assert devices.has("panel", Screen) and not devices.has("tablet", Pressable)
    with pytest.raises(MissingCapability, match=re.escape(
            "profile 'kiosk' has no tablet device, so nothing can be pressed (Pressable): the "
            "scenario answers on it; add a tablet role with backend 'sim'")):
        devices.require("tablet", Pressable, "the scenario answers on it")


def test_require_on_a_bare_device_names_its_registered_backend() -> None:
    base = SimBase(clock=VirtualClock())
    assert require(base, Drivable) is base and has(base, PoseHistory)
    with pytest.raises(MissingCapability, match=re.escape(
            "body backend 'sim' cannot be pressed (Pressable): a test presses it")) as info:
        require(SimBodyTracker(clock=VirtualClock()), Pressable, needed_by="a test presses it")
    assert info.value.alternatives == ()  # no body backend can


def test_an_object_that_is_not_a_device_is_judged_by_its_methods() -> None:
    class Fake:
        def press(self, option: int, at: float | None = None) -> float:
            return 0.0

    fake = Fake()
    assert has(fake, Pressable) and require(fake, Pressable) is fake
    assert declared(fake) == (Pressable,)
    with pytest.raises(MissingCapability, match=r"^device backend 'Fake' cannot speak \(Voice\)"):
        require(fake, Voice)


# -- clarc asks for capabilities, never probes a device ---------------------------------

DEVICE = re.compile(r"(?:^|_)(?:devices?|tts|asr|voice|recogni[sz]er|panel|tablet|screens?|"
                    r"camera|vision|recorder|base|body|hal)(?:$|_)")
CALLERS = [ROOT / "clarc" / "agents", ROOT / "clarc" / "session"]


def probes(source: str) -> list[str]:
    """The ``hasattr(`` / ``getattr(`` calls of ``source`` whose object is a device."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id in ("hasattr", "getattr") and node.args):
            continue
        obj = node.args[0]
        while isinstance(obj, ast.Subscript):  # devices["asr"]
            obj = obj.value
        name = obj.id if isinstance(obj, ast.Name) else obj.attr if isinstance(obj, ast.Attribute) \
            else ""
        if DEVICE.search(name):
            found.append(f"{node.lineno}: {ast.unparse(node)}")
    return found


def test_the_check_finds_a_probed_device() -> None:
    assert probes("if hasattr(devices['asr'], 'script'): pass") != []
    assert probes("x = getattr(self.tts, 'notices', ())") != []
    assert probes("x = base.pose_at(t) if hasattr(base, 'pose_at') else base.pose") != []
    assert probes("handlers = getattr(module, 'HANDLERS', None)") == []


def test_no_agent_or_session_code_probes_a_device() -> None:
    files = [f for folder in CALLERS for f in sorted(folder.rglob("*.py"))]
    problems = [f"{f.relative_to(ROOT)}:{p}" for f in files
                for p in probes(f.read_text(encoding="utf-8"))]
    assert problems == [], "ask hal.capabilities (require / has) instead:\n" + "\n".join(problems)
