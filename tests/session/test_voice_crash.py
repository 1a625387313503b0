"""A voice that crashes cannot take a session down, nor change its results.

Whole sessions in virtual time on the sim profile with espeak-ng's real
voice, each with its own cold audio cache: one undisturbed, one whose
worker is killed by a real SIGSEGV inside espeak in the middle of the
third sentence it renders, one whose worker crashes on every sentence
(the voice falls back to silence and says why). The answers, scores and
total are the same in all three.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml

import hal.profile
from clarc.session.engine import SessionConfig, SessionEngine
from clarc.session.scenario import SCENARIOS, load_scenario
from hal.tts import FailureKind, NoticeKind
from hal.tts.espeak import EspeakTTS

pytestmark = pytest.mark.skipif(shutil.which("espeak-ng") is None,
                                reason="espeak-ng is not installed (apt install espeak-ng)")

SCENARIO = "leaves_then_returns"  # voice, touch, tablet, a help request, a mishearing, an absence
#: What a voice must not change: everything but the wall-clock stamps.
SAME = ("items", "total", "max_total", "answered", "skipped", "status", "clinician_called",
        "patient_lost")


def session(tmp: Path, **tts_options: Any) -> tuple[dict[str, Any], Any]:
    """Run the scenario on the sim profile with these TTS options; (results, the TTS device)."""
    base = hal.profile.load_profile("sim")
    assert base.path is not None
    profile = yaml.safe_load(base.path.read_text(encoding="utf-8"))
    profile["roles"]["tts"] = {"backend": "espeak", "options": {"cache": str(tmp / "cache"),
                                                                **tts_options}}
    tmp.mkdir(parents=True, exist_ok=True)
    path = tmp / "profile.yaml"
    path.write_text(yaml.safe_dump(profile), encoding="utf-8")
    opened: list[Any] = []

    def spy(*args: Any, **kwargs: Any) -> Any:  # the real devices, kept to be looked at after
        devices = real(*args, **kwargs)
        opened.append(devices)
        return devices

    real = hal.profile.open_devices
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(hal.profile, "open_devices", spy)
        outcome = SessionEngine(SessionConfig(scenario=load_scenario(SCENARIOS / f"{SCENARIO}.yaml"),
                                              out=tmp / "out", db=tmp / "cga.db",
                                              hal=str(path))).run()
    (devices,) = opened
    return outcome.results, devices["tts"]


@pytest.fixture(scope="module")
def undisturbed(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    pytest.importorskip("pyttsx3")
    results, tts = session(tmp_path_factory.mktemp("undisturbed"))
    assert isinstance(tts, EspeakTTS) and tts.notices == [] and tts.degraded is None
    yield results


def test_a_worker_killed_by_sigsegv_mid_session_changes_no_result(
        tmp_path: Path, undisturbed: dict[str, Any]) -> None:
    results, tts = session(tmp_path, fault="segv@3")
    assert isinstance(tts, EspeakTTS)
    assert [(n.kind, n.failure) for n in tts.notices] == [
        (NoticeKind.FAILURE, FailureKind.CRASH), (NoticeKind.RECOVERED, None)]
    assert "SIGSEGV" in tts.notices[0].message
    assert tts.restarts == 1 and tts.degraded is None
    assert {k: results[k] for k in SAME} == {k: undisturbed[k] for k in SAME}
    assert results["duration_s"] == pytest.approx(undisturbed["duration_s"], abs=1.0)
    # The clinician reads what happened: results.json, the report and the journal say so.
    assert results["voice"] == {"incidents": 2, "degraded": None}
    assert "voice" not in undisturbed
    assert "Voice: 2 incident(s)" in (tmp_path / "out" / "report.html").read_text(encoding="utf-8")
    voice = [r for r in journal(tmp_path) if r["kind"] == "voice"]
    assert [(r["event"], r["failure"]) for r in voice] == [("failure", "crash"), ("recovered", None)]


def test_a_voice_that_always_crashes_goes_silent_and_the_session_ends_the_same(
        tmp_path: Path, undisturbed: dict[str, Any]) -> None:
    results, tts = session(tmp_path, fault="segv@*")
    assert isinstance(tts, EspeakTTS)
    assert tts.degraded is not None and "SIGSEGV" in tts.degraded
    assert [n.kind for n in tts.notices] == [NoticeKind.FAILURE, NoticeKind.FAILURE,
                                            NoticeKind.DEGRADED]
    assert {k: results[k] for k in SAME} == {k: undisturbed[k] for k in SAME}
    assert (tmp_path / "out" / "audio").is_dir()  # silence, where the voice would have been
    assert results["voice"]["degraded"] == tts.degraded
    report = (tmp_path / "out" / "report.html").read_text(encoding="utf-8")
    assert "speech was impossible and the session went on in silence" in report
    assert [r["event"] for r in journal(tmp_path) if r["kind"] == "voice"][-1] == "degraded"


def journal(tmp: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in (tmp / "out" / "journal.jsonl").read_text(encoding="utf-8").splitlines()]
