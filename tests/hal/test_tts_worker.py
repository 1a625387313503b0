"""The espeak voice's worker process and its supervision: real espeak-ng, real crashes.

A worker killed by SIGSEGV or SIGKILL mid-sentence (from outside, or from
inside espeak's synthesis callback), one that hangs, one that answers
garbage: each fails one try, a new worker says the sentence on the retry.
A worker that always fails, or cannot be restarted, leaves a silent voice
that says why. No worker outlives its backend or its parent process.
Every test has its own cache folder (never the user's).
"""

from __future__ import annotations

import gc
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import threading
import time
import wave
from pathlib import Path

import pytest

from hal.base import BackendUnavailable
from hal.profile import open_devices, parse_profile
from hal.tts import FailureKind, NoticeKind, wav_duration
from hal.tts.cache import CACHE_ENV
from hal.tts.espeak import EspeakTTS
from hal.tts.silent import SilentTTS
from hal.tts.supervisor import FaultPlan

pytestmark = pytest.mark.skipif(shutil.which("espeak-ng") is None,
                                reason="espeak-ng is not installed (apt install espeak-ng)")

SENTENCE = "Do you need any help to eat your meals every day?"
LONG = " ".join([SENTENCE] * 20)  # some 0.4 s to render: time to kill the worker in the middle


@pytest.fixture(autouse=True)
def private_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    cache = tmp_path / "cache"
    monkeypatch.setenv(CACHE_ENV, str(cache))
    return cache


def voice(**options: object) -> EspeakTTS:
    pytest.importorskip("pyttsx3")
    return EspeakTTS(playback="none", **options)  # type: ignore[arg-type]


def kinds(tts: EspeakTTS) -> list[tuple[NoticeKind, FailureKind | None]]:
    return [(n.kind, n.failure) for n in tts.notices]


def gone(pid: int) -> bool:
    """Whether a process is gone and reaped (a zombie still has its /proc entry)."""
    return not Path(f"/proc/{pid}").exists()


def exited(pid: int) -> bool:
    """Whether a process has ended (reaping an orphan is init's business, not ours)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return True
    return stat.rsplit(")", 1)[1].split()[0] in ("Z", "X")


def frames(path: Path) -> bytes:
    with wave.open(str(path), "rb") as w:
        return w.readframes(w.getnframes())


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> dict[str, bytes]:
    """The audio of SENTENCE and LONG, each the first sentence of a fresh worker.

    espeak's output depends a little on what it said before (a few hundredths
    of a second of a long text), and a retry is the first sentence of its
    new worker: so is each reference.
    """
    out = tmp_path_factory.mktemp("reference")
    audio = {}
    for text in (SENTENCE, LONG):
        tts = voice(cache=False)
        audio[text] = frames(tts.synthesize(text, path=out / f"{len(text)}.wav").wav)
        tts.close()
    return audio


# -- crashes -----------------------------------------------------------------------

@pytest.mark.parametrize("sig", [signal.SIGSEGV, signal.SIGKILL], ids=["SIGSEGV", "SIGKILL"])
def test_a_worker_killed_from_outside_mid_sentence_is_replaced_and_the_sentence_retried(
        sig: signal.Signals, tmp_path: Path, reference: dict[str, bytes]) -> None:
    tts = voice(cache=False)
    first = tts.worker_pid
    assert first is not None
    threading.Timer(0.1, os.kill, (first, sig)).start()
    speech = tts.synthesize(LONG, path=tmp_path / "long.wav")
    assert kinds(tts) == [(NoticeKind.FAILURE, FailureKind.CRASH), (NoticeKind.RECOVERED, None)]
    assert sig.name in tts.notices[0].message
    assert tts.restarts == 1 and tts.degraded is None
    assert tts.worker_pid not in (None, first) and gone(first)
    assert frames(tmp_path / "long.wav") == reference[LONG]  # the same audio, all of it
    assert speech.duration == pytest.approx(wav_duration(tmp_path / "long.wav"), abs=1e-3)
    tts.close()


@pytest.mark.parametrize("fault, sig", [("segv", "SIGSEGV"), ("kill", "SIGKILL")])
def test_a_worker_crashing_inside_espeak_is_replaced_and_the_sentence_retried(
        fault: str, sig: str, reference: dict[str, bytes], tmp_path: Path) -> None:
    tts = voice(cache=False, fault=f"{fault}@2")  # the second sentence, half-way through it
    tts.synthesize("One.")
    crashed = tts.worker_pid
    speech = tts.synthesize(SENTENCE, path=tmp_path / "s.wav")
    assert kinds(tts) == [(NoticeKind.FAILURE, FailureKind.CRASH), (NoticeKind.RECOVERED, None)]
    assert f"killed by {sig}" in tts.notices[0].message
    assert crashed is not None and gone(crashed) and tts.worker_pid != crashed
    assert frames(speech.wav) == reference[SENTENCE]
    assert tts.synthesize("Two.").duration > 0.2 and tts.restarts == 1  # the new worker stays
    tts.close()


def test_a_hung_worker_times_out_and_a_new_one_says_the_sentence(
        reference: dict[str, bytes], tmp_path: Path) -> None:
    tts = voice(cache=False, fault="hang@1", timeout=1.0)
    hung = tts.worker_pid
    start = time.monotonic()
    speech = tts.synthesize(SENTENCE, path=tmp_path / "s.wav")
    # The deadline is 1 s plus 0.02 s a character: about 2 s for this sentence.
    assert 1.9 < time.monotonic() - start < 10.0
    assert kinds(tts) == [(NoticeKind.FAILURE, FailureKind.TIMEOUT), (NoticeKind.RECOVERED, None)]
    assert hung is not None and gone(hung)
    assert frames(speech.wav) == reference[SENTENCE]
    tts.close()


@pytest.mark.parametrize("fault, failure", [("garbage", FailureKind.GARBAGE),
                                            ("short", FailureKind.GARBAGE),
                                            ("error", FailureKind.ERROR)])
def test_a_garbage_answer_or_a_truncated_wav_fails_the_try_and_the_retry_succeeds(
        fault: str, failure: FailureKind, reference: dict[str, bytes], tmp_path: Path) -> None:
    tts = voice(cache=False, fault=f"{fault}@1")
    speech = tts.synthesize(SENTENCE, path=tmp_path / "s.wav")
    assert kinds(tts) == [(NoticeKind.FAILURE, failure), (NoticeKind.RECOVERED, None)]
    assert frames(speech.wav) == reference[SENTENCE]
    tts.close()


# -- speech impossible: the silent backend's behaviour ------------------------------

def test_a_worker_that_always_crashes_leaves_a_silent_voice_that_says_why(tmp_path: Path) -> None:
    seen: list[object] = []
    tts = voice(fault="segv@*", on_notice=seen.append)
    speech = tts.synthesize(SENTENCE, path=tmp_path / "s.wav")
    assert kinds(tts) == [(NoticeKind.FAILURE, FailureKind.CRASH),
                          (NoticeKind.FAILURE, FailureKind.CRASH),
                          (NoticeKind.DEGRADED, FailureKind.CRASH)]
    assert seen == tts.notices
    assert tts.degraded is not None and "SIGSEGV" in tts.degraded and "silently" in tts.degraded
    assert tts.worker_pid is None
    silent = SilentTTS()
    assert speech.duration == silent.estimate(SENTENCE)  # as the silent backend
    assert wav_duration(speech.wav) == pytest.approx(speech.duration, abs=1e-3)
    assert not any(frames(speech.wav))
    # For the rest of the session: no more workers, no more notices.
    assert tts.say("Thank you.").duration == silent.estimate("Thank you.")
    assert tts.restarts == 1 and len(tts.notices) == 3 and tts.worker_pid is None
    tts.close()


def test_a_listener_that_raises_does_not_fail_the_sentence(reference: dict[str, bytes],
                                                           tmp_path: Path) -> None:
    def broken(notice: object) -> None:
        raise RuntimeError("a bug in the listener")

    tts = voice(cache=False, fault="segv@1", on_notice=broken)
    assert frames(tts.synthesize(SENTENCE, path=tmp_path / "s.wav").wav) == reference[SENTENCE]
    assert [k for k, _ in kinds(tts)] == [NoticeKind.FAILURE, NoticeKind.RECOVERED]
    tts.close()


def test_a_worker_that_cannot_be_restarted_leaves_a_silent_voice() -> None:
    tts = voice(fault="segv@1,exit@restart")
    assert tts.synthesize(SENTENCE).duration == SilentTTS().estimate(SENTENCE)
    assert tts.degraded is not None and "exited with status 1" in tts.degraded
    assert [k for k, _ in kinds(tts)] == [NoticeKind.FAILURE, NoticeKind.FAILURE,
                                         NoticeKind.DEGRADED]
    tts.close()


def test_a_worker_that_cannot_start_makes_the_backend_unavailable_and_the_profile_falls_back(
        ) -> None:
    with pytest.raises(BackendUnavailable, match="worker process cannot start.*status 1"):
        voice(fault="exit@start")
    profile = parse_profile(textwrap.dedent("""\
        profile: t
        roles:
          tts: {backend: espeak, options: {fault: "segv@start"}, fallback: silent}
        """))
    with open_devices(profile) as devices:
        assert isinstance(devices["tts"], SilentTTS)
        assert "SIGSEGV" in devices.notes[0] and "using silent" in devices.notes[0]


def test_without_pyttsx3_where_the_worker_runs_the_backend_is_unavailable() -> None:
    # python -S: no site-packages, so no pyttsx3 (the worker's real import fails).
    with pytest.raises(BackendUnavailable, match="pip install pyttsx3") as e:
        voice(python=[sys.executable, "-S"])
    assert "\n" not in str(e.value)


def test_the_fault_option_is_checked() -> None:
    assert FaultPlan.parse("segv@3").render(3, 1) == "segv"
    for bad in ("segv", "boom@2", "short@start", "segv@0"):
        with pytest.raises(ValueError, match="fault"):
            FaultPlan.parse(bad)


# -- no process left behind ----------------------------------------------------------

def test_no_worker_is_left_after_close_or_when_the_backend_is_dropped() -> None:
    tts = voice(cache=False, fault="kill@1")
    pids = [tts.worker_pid]
    tts.synthesize(SENTENCE)
    pids.append(tts.worker_pid)
    tts.close()
    tts.close()  # twice is fine
    assert tts.worker_pid is None
    dropped = voice(cache=False)
    pids.append(dropped.worker_pid)
    del dropped  # the finalizer stops it
    gc.collect()
    assert all(pid is not None and gone(pid) for pid in pids), pids


@pytest.mark.parametrize("end", ["exit", "kill"])
def test_the_worker_dies_with_its_parent(end: str) -> None:
    script = textwrap.dedent(f"""\
        import sys
        sys.path.insert(0, {str(Path(__file__).resolve().parents[2])!r})
        from hal.tts.espeak import EspeakTTS
        tts = EspeakTTS(cache=False)
        print(tts.worker_pid, flush=True)
        sys.stdin.readline()
        """)  # never closed: at "exit" the finalizer stops it
    with subprocess.Popen([sys.executable, "-c", script], stdin=subprocess.PIPE,
                          stdout=subprocess.PIPE, text=True) as parent:
        assert parent.stdin is not None and parent.stdout is not None
        pid = int(parent.stdout.readline())
        if end == "exit":
            parent.stdin.close()
            assert parent.wait(timeout=10) == 0
            assert gone(pid)  # stopped and reaped by its parent before it exited
            return
        parent.kill()  # no close(), no atexit: only the closed pipe tells the worker
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline and not exited(pid):
        time.sleep(0.05)
    assert exited(pid)
