"""Profiles: loading, rejecting bad files with their line, opening devices with fallbacks."""

from __future__ import annotations

import re

from pathlib import Path

import pytest

from hal.base import REGISTRY, BackendUnavailable, register
from hal.body import SimBodyTracker
from hal.clock import VirtualClock
from hal.drive import SimBase
from hal.profile import Devices, ProfileError, load_profile, open_devices, parse_profile
from hal.touch import SimPanel, SimTablet

SIMULATED = """\
profile: robot-sim
roles:
  panel:  {backend: sim, options: {latency: 0.0}}
  tablet: {backend: sim}
  base:   {backend: sim, options: {max_speed: 0.5}}
  body:   sim
"""


@pytest.fixture
def ghost_backend():
    """A panel backend whose module does not exist here (as when a package is missing)."""
    register("panel", "ghost", "hal._no_such_module_for_tests:GhostPanel")
    yield "ghost"
    del REGISTRY["panel"]["ghost"]


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "profile.yaml"
    path.write_text(text)
    return path


def rejects(tmp_path: Path, text: str, line: int, *words: str) -> ProfileError:
    path = write(tmp_path, text)
    with pytest.raises(ProfileError) as info:
        load_profile(path)
    err = info.value
    assert (err.file, err.line) == (str(path), line), str(err)
    assert re.match(rf"{re.escape(str(path))}:{line}:\d+: ", str(err)), str(err)
    for word in words:
        assert word in str(err)
    return err


@pytest.mark.parametrize("name", ["sim", "desktop"])
def test_the_shipped_profiles_load(name: str) -> None:
    profile = load_profile(name)
    assert profile.name == name
    assert set(profile.roles) == {"tts", "asr", "camera", "recorder", "vision", "panel", "tablet",
                                  "base", "body"}
    assert profile["tts"].backend.name == "espeak" and profile["tts"].fallback.name == "silent"
    for role in ("panel", "tablet", "base", "body"):
        assert profile[role].backend.name == "sim"


def test_sim_is_simulated_and_desktop_uses_the_machine() -> None:
    sim, desktop = load_profile("sim"), load_profile("desktop")
    assert (sim["asr"].backend.name, sim["camera"].backend.name) == ("scripted", "synthetic")
    assert (desktop["asr"].backend.name, desktop["camera"].backend.name) == ("pocketsphinx",
                                                                             "opencv")
    assert desktop["camera"].backend.options == {"source": 0}
    assert desktop["camera"].fallback.name == "synthetic"
    assert desktop["camera"].fallback.options == {}


def test_a_profile_by_path_and_its_options(tmp_path: Path) -> None:
    profile = load_profile(write(tmp_path, SIMULATED))
    assert profile.name == "robot-sim"
    assert list(profile.roles) == ["panel", "tablet", "base", "body"]
    assert profile["base"].backend.options == {"max_speed": 0.5}
    assert profile["body"].backend.name == "sim" and profile["body"].fallback is None
    assert profile["base"].where == f"{tmp_path / 'profile.yaml'}:5:3"


def test_an_unknown_profile_name_lists_the_known_ones() -> None:
    with pytest.raises(ProfileError, match="no profile named 'nope'.*sim"):
        load_profile("nope")


def test_unknown_role(tmp_path: Path) -> None:
    rejects(tmp_path, "roles:\n  panel: sim\n  teleporter: {backend: sim}\n", 3,
            "unknown role 'teleporter'", "panel")


def test_unknown_backend(tmp_path: Path) -> None:
    rejects(tmp_path, "roles:\n  base: sim\n  panel:\n    backend: lcd\n", 4,
            "unknown panel backend 'lcd'", "known: sim")


def test_unknown_fallback(tmp_path: Path) -> None:
    rejects(tmp_path, "roles:\n  tts: {backend: espeak,\n        fallback: mute}\n", 3,
            "unknown tts backend 'mute'", "silent")


def test_bad_keys(tmp_path: Path) -> None:
    rejects(tmp_path, "roles:\n  panel:\n    backend: sim\n    option: {latency: 1}\n", 4,
            "unknown key 'option'", "options")
    rejects(tmp_path, "profile: x\nroles: {}\ndevices: {}\n", 3, "unknown key 'devices'")
    rejects(tmp_path, "roles:\n  panel:\n    options: {}\n", 3, "no 'backend'")
    rejects(tmp_path, "roles:\n  panel: sim\n  panel: sim\n", 3, "given twice", "line 2")
    rejects(tmp_path, "roles:\n  panel: {backend: sim, options: [1, 2]}\n", 2, "'options'")
    rejects(tmp_path, "roles:\n  base: {backend: sim,\n     fallback: sim}\n", 3, "itself")


def test_bad_yaml_and_bad_shapes(tmp_path: Path) -> None:
    rejects(tmp_path, "roles:\n  panel: {backend: sim\n  base: sim\n", 3, "not valid YAML")
    rejects(tmp_path, "- panel\n", 1, "must be a mapping")
    rejects(tmp_path, "profile: x\n", 1, "no 'roles'")
    with pytest.raises(ProfileError, match="empty"):
        parse_profile("")


def test_open_devices_creates_each_role_on_the_clock() -> None:
    clock, events = VirtualClock(), []
    with open_devices(parse_profile(SIMULATED), clock, events.append) as devices:
        assert isinstance(devices, Devices)
        assert isinstance(devices["panel"], SimPanel) and isinstance(devices["tablet"], SimTablet)
        assert isinstance(devices["base"], SimBase) and isinstance(devices["body"], SimBodyTracker)
        assert devices["base"].max_speed == 0.5 and devices["panel"].latency == 0.0
        assert devices.backends == {"panel": "sim", "tablet": "sim", "base": "sim", "body": "sim"}
        assert devices.notes == [] and all(d.clock is clock for d in devices.values())
        assert "camera" not in devices
        with pytest.raises(KeyError, match="no 'camera' device"):
            devices["camera"]


def test_devices_on_one_clock_report_in_time_order_on_their_own() -> None:
    clock, events = VirtualClock(), []
    devices = open_devices(parse_profile(SIMULATED), clock, events.append)
    panel, base, body = devices["panel"], devices["base"], devices["body"]
    assert clock.next_due() is None
    panel.show("Feeding?", ["a", "b", "c"])
    panel.press(3, at=2.5)
    base.go_to(1.0, 0.0, 0.0)  # 2 s at 0.5 m/s, progress at 1 s
    body.play([("sitting", 1.5), ("standing_up", 1.5)])
    events.clear()
    heard_at: list[float] = []
    for d in devices.values():
        d.connect(lambda e: (events.append(e), heard_at.append(clock.now())))
    clock.advance(60.0)  # one move: each device wakes at its events' times
    assert [(e.source, e.name, e.time) for e in events] == [
        ("body", "phase", 0.0), ("body", "tracked", 0.0), ("base", "progress", 1.0),
        ("body", "phase", 1.5), ("base", "arrived", 2.0), ("panel", "touched", 2.5),
        ("body", "finished", 3.0)]
    assert heard_at == [e.time for e in events]  # reported when they happened
    devices.close()
    devices.close()


def test_devices_notes_say_how_a_device_runs_here() -> None:
    devices = open_devices(parse_profile("roles:\n  tts: silent\n  panel: sim\n"), VirtualClock())
    assert devices.notes == []
    devices["tts"].notes.append("no audio output here; speaking without sound, with the real durations")
    assert devices.notes == ["tts: no audio output here; speaking without sound, with the real durations"]


def test_an_unavailable_backend_falls_back(tmp_path: Path, ghost_backend: str) -> None:
    path = write(tmp_path, "roles:\n  panel: {backend: ghost, options: {latency: 0.2},"
                           " fallback: sim}\n")
    devices = open_devices(load_profile(path), VirtualClock())
    assert isinstance(devices["panel"], SimPanel)
    assert devices["panel"].latency == 0.2  # a fallback named alone gets the same options
    assert devices.backends == {"panel": "sim"}
    (note,) = devices.notes
    assert note.startswith("panel: ghost unavailable") and "_no_such_module_for_tests" in note
    assert note.endswith("using sim")


def test_a_fallback_with_its_own_options(ghost_backend: str) -> None:
    profile = parse_profile("roles:\n  panel:\n    backend: ghost\n    options: {colour: red}\n"
                            "    fallback: {backend: sim, options: {latency: 0.3}}\n")
    assert open_devices(profile, VirtualClock())["panel"].latency == 0.3


def test_an_unavailable_backend_without_fallback_fails_with_its_line(ghost_backend: str) -> None:
    profile = parse_profile("roles:\n  base: sim\n  panel: ghost\n", "p.yaml")
    with pytest.raises(BackendUnavailable, match=r"^p\.yaml:3:\d+: .*ghost.*no fallback"):
        open_devices(profile, VirtualClock())


def test_options_a_backend_does_not_take_are_reported_with_their_line() -> None:
    profile = parse_profile("roles:\n  base:\n    backend: sim\n    options: {top_speed: 2}\n",
                            "p.yaml")
    with pytest.raises(ProfileError, match=r"^p\.yaml:4:\d+: base backend 'sim' .*top_speed"):
        open_devices(profile, VirtualClock())


def test_overrides_add_options() -> None:
    devices = open_devices(parse_profile(SIMULATED), VirtualClock(),
                           overrides={"base": {"max_speed": 0.2}})
    assert devices["base"].max_speed == 0.2
    with pytest.raises(ProfileError, match="camera"):
        open_devices(parse_profile(SIMULATED), VirtualClock(), overrides={"camera": {}})


def test_hal_does_not_import_clarc() -> None:
    import subprocess
    import sys

    code = ("import sys, hal.profile, hal.touch, hal.drive, hal.body; "
            "hal.profile.load_profile('sim'); "
            "sys.exit(any(m == 'clarc' or m.startswith('clarc.') for m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


def test_the_desktop_profile_opens_here_falling_back_where_a_device_is_missing() -> None:
    """A camera that cannot be opened is a missing device: the profile's fallback is used."""
    from hal.profile import open_devices
    devices = open_devices("desktop")
    try:
        assert set(devices.backends) >= {"tts", "asr", "camera", "vision", "panel"}
        if devices.backends["camera"] == "synthetic":  # no camera on this machine
            assert any(n.startswith("camera: opencv unavailable") for n in devices.notes)
        else:
            assert devices.backends["camera"] == "opencv"
    finally:
        devices.close()


@pytest.mark.parametrize("content, line, words", [
    (b"roles:\n  tts: {backend: x\xff}\n", 2, ("not UTF-8",)),
    (b"roles:\n  tts: {backend: \x00}\n", 2, ("NUL byte",)),
    (b"a: &x [1]\nb: *x\n", 1, ("anchors and aliases",)),
    (b"", 1, ("empty",)),
    (b"x" * (300 * 1024), 1, ("larger than",)),
])
def test_hostile_profile_files_are_one_clear_line(tmp_path: Path, content: bytes, line: int, words):
    path = tmp_path / "p.yaml"
    path.write_bytes(content)
    with pytest.raises(ProfileError) as info:
        load_profile(path)
    assert re.match(rf"{re.escape(str(path))}:{line}:\d+: ", str(info.value)), str(info.value)
    assert all(w in str(info.value) for w in words)
