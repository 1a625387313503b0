"""espeak-ng through pyttsx3, in a supervised worker process: real voices for en, es and fr.

Synthesis runs in a worker process (:mod:`hal.tts.worker`, pyttsx3 on
libespeak-ng there), never in the robot's: a crash of espeak through
ctypes once took a whole session down. The backend supervises it (through
:class:`hal.tts.supervisor.Worker`): a crash (SIGSEGV, SIGKILL), a hang
(no reply within ``timeout`` seconds plus 0.02 s a character) or a garbage
answer (no protocol reply, a WAV that is not whole, audio far too short
for its words) fails that one synthesis; the worker is killed, reaped and
started anew, and the sentence is tried once more. If the retry fails too,
or the worker cannot be restarted, speech is impossible here: for the rest
of the session the backend behaves as :class:`hal.tts.silent.SilentTTS`
(durations estimated from the text, WAVs of silence), and says so.

What a session reads to say so (in its journal and its report); the names
are :class:`hal.tts.TTS`'s, so every TTS backend has them (only this one
ever has incidents to report):

- ``tts.degraded: str | None`` -- None while the voice is real; once it has
  fallen back to silence, one line saying why.
- ``tts.notices: list[hal.tts.VoiceNotice]`` -- every incident in order,
  each with its clock ``time``, its ``kind`` (:class:`hal.tts.NoticeKind`:
  ``FAILURE``, ``RECOVERED``, ``DEGRADED``), its ``failure``
  (:class:`hal.tts.FailureKind`: ``CRASH``, ``TIMEOUT``, ``GARBAGE``,
  ``ERROR``, or None) and a ``message``; each is also logged (``hal.tts``).
- ``tts.on_notice``: a callable (constructor option or attribute) called
  with each notice as it happens, from the thread that was synthesizing.
- ``tts.restarts`` (workers started after the first), ``tts.worker_pid``
  (the worker's pid, None when there is none), ``tts.cache``
  (:class:`hal.tts.cache.AudioCache` with its hit/miss/corrupt counts).

Synthesized audio is cached on disk (see :mod:`hal.tts.cache`), keyed by
the text, voice, rate, volume and the engine's versions; a session's own
WAV (``synthesize(path=...)``) is a private copy (mode 0600) of the entry.

Playback is ours, not the driver's: pyttsx3 2.9x plays by running
``aplay`` inside espeak's callback thread, which cannot be interrupted, fails
silently where aplay is missing and prints to stdout. Here the WAV is played
with sounddevice (PortAudio) or a player command that :meth:`cancel` can
stop mid-sentence.

Without a sound card the voice speaks without sound, taking the real
duration of the synthesized audio, and its ``notes`` say so (the TTS option
``sound: auto``, the default); ``sound: off`` (or the older ``playback:
none``) always does, which is useful to time sessions on a server, and
``sound: on`` makes ``say`` raise :class:`DeviceError` instead.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import tempfile
import threading
import wave
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hal.base import BackendUnavailable, DeviceError
from hal.clock import Clock
from hal.tts import _WORD, TTS, FailureKind, NoticeKind, VoiceNotice, wav_duration, write_silence
from hal.tts.cache import AudioCache, copy_private, default_cache_dir
from hal.tts.supervisor import FaultPlan, Worker, WorkerFailure

__all__ = ["EspeakTTS", "FailureKind", "NoticeKind", "VoiceNotice"]

#: Player commands tried by ``playback: auto``, after sounddevice.
PLAYERS: dict[str, list[str]] = {
    "pw-play": ["pw-play"],
    "paplay": ["paplay"],
    "aplay": ["aplay", "-q"],
    "ffplay": ["ffplay", "-nodisp", "-autoexit", "-loglevel", "error"],
    "play": ["play", "-q"],
}

#: Seconds of render deadline per character, on top of ``timeout``: espeak
#: renders some 50 times faster than speech (~1.5 ms a character), so this
#: is a wide margin that still catches a hang within seconds.
_PER_CHAR = 0.02


@dataclass(frozen=True)
class _Audio:
    """A whole WAV of a sentence; ``owned``: a scratch file to delete after use."""

    path: Path
    seconds: float
    owned: bool

    def release(self) -> None:
        if self.owned:
            self.path.unlink(missing_ok=True)


class _Slot:
    """The current worker and the scratch folder, closable without the backend
    (the backend's finalizer must not hold the backend)."""

    def __init__(self) -> None:
        self.worker: Worker | None = None
        self.scratch = Path(tempfile.mkdtemp(prefix="clarc-tts-"))  # mode 0700
        self.pid = os.getpid()

    def drop(self) -> None:
        if self.worker is not None:
            worker, self.worker = self.worker, None
            worker.stop()

    def close(self) -> None:
        if os.getpid() != self.pid:  # in a forked copy: the worker and folder are the parent's
            return
        self.drop()
        shutil.rmtree(self.scratch, ignore_errors=True)


class EspeakTTS(TTS):
    """espeak-ng voices (``gmw/en-us``, ``roa/es``, ``roa/fr`` by default).

    Options:
        rate: words per minute espeak speaks at (80-450; default 150, slow
            and clear for older listeners). Also the default ``wpm`` of
            :meth:`estimate`.
        volume: 0.0-1.0.
        playback: how sound is played: ``"auto"`` (sounddevice, else a player
            command on PATH), ``"sounddevice"``, or a player command
            (``"aplay"``, ``"paplay"``...); ``"none"`` is ``sound: off``.
        sound: ``"auto"``, ``"on"`` or ``"off"`` (see :class:`hal.tts.TTS`).
        voices: ``{lang: espeak voice id}`` overrides.
        cache: the audio cache's folder; True (default): the user's cache
            folder (see :func:`hal.tts.cache.default_cache_dir`); False: none.
        timeout: seconds a render may take, plus 0.02 s a character of its
            text; a worker's start may take three times as long.
        python: the interpreter that runs the worker (default: this one), a
            path or a command with options.
        fault: faults to inject into the worker, for tests only (see
            :class:`hal.tts.supervisor.FaultPlan`): ``"segv@3"`` crashes the
            worker with SIGSEGV in the middle of the third sentence it renders.

    Raises:
        BackendUnavailable: pyttsx3 or espeak-ng is missing, or the worker
            cannot start (twice).
        DeviceError: a configured voice does not exist in espeak-ng.
    """

    supports = frozenset({"speak", "synthesize", "estimate", "cancel", "wav"})
    default_voices = {"en": "gmw/en-us", "es": "roa/es", "fr": "roa/fr"}

    def __init__(self, *, clock: Clock | None = None, emit: Any = None, rate: int = 150,
                 volume: float = 1.0, playback: str = "auto", wpm: float | None = None,
                 cache: str | Path | bool | None = True, timeout: float = 5.0,
                 python: str | Sequence[str] | None = None, fault: str | None = None,
                 **options: Any) -> None:
        if not 80 <= int(rate) <= 450:
            raise ValueError(f"espeak rate must be 80-450 words per minute, not {rate}")
        if not 0.0 <= float(volume) <= 1.0:
            raise ValueError(f"volume must be between 0.0 and 1.0, not {volume}")
        if not float(timeout) > 0:
            raise ValueError(f"timeout must be positive, not {timeout}")
        if playback == "none":  # what profiles said before the ``sound`` option
            options["sound"] = "off"
        super().__init__(clock=clock, emit=emit, wpm=wpm if wpm is not None else rate,
                         **options)
        self.rate = int(rate)
        self.volume = float(volume)
        self.playback = "auto" if playback == "none" else playback
        self.timeout = float(timeout)
        self.python = python
        self.restarts = 0
        self.cache: AudioCache | None = None
        if cache is not False:
            self.cache = AudioCache(default_cache_dir() if cache in (True, None) else
                                    Path(str(cache)))
        self._faults = FaultPlan.parse(fault)
        self._lock = threading.RLock()  # one request at a time; restarts are not raced
        self._renders = 0
        self._starts = 0
        self._closed = False
        self._slot = _Slot()
        weakref.finalize(self, self._slot.close)  # also at exit: no worker outlives us
        try:
            worker = self._first_worker()
        except BaseException:
            self._slot.close()
            raise
        self.engine = worker.hello.engine
        known = worker.hello.voices
        missing = {lang: v for lang, v in self.voices.items() if v.lower() not in known}
        if missing:
            self._slot.close()
            raise DeviceError(f"espeak-ng has no voice {missing} (see `espeak-ng --voices`; "
                              f"the languages come with espeak-ng-data)")
        if self.sound == "auto" and not self.clock.virtual:
            self._settle_sound()  # look for the audio output now, not in the first sentence

    @property
    def worker_pid(self) -> int | None:
        """The pid of the worker process, or None when none is running."""
        worker = self._slot.worker
        return worker.pid if worker is not None else None

    def close(self) -> None:
        """Stop the worker (and reap it) and remove the scratch files; idempotent."""
        with self._lock:
            self._closed = True
            self._slot.close()

    # -- hooks ---------------------------------------------------------------

    def _synthesize(self, text: str, voice: str, lang: str,
                    path: Path | None) -> tuple[float, Path | None]:
        if not text.strip():
            return 0.0, (write_silence(path, 0.0, 22050) if path is not None else None)
        audio = self._audio(text, voice)
        if audio is None:  # degraded: the silent backend's behaviour
            seconds = self.estimate(text, lang)
            return seconds, (write_silence(path, seconds) if path is not None else None)
        try:
            if path is not None:
                copy_private(audio.path, path)
            return audio.seconds, path
        finally:
            audio.release()

    def _output_problem(self) -> str | None:
        try:
            self._player()
        except DeviceError as e:
            return str(e)
        return None

    def _speak(self, text: str, voice: str, lang: str) -> float:
        audio = self._audio(text, voice) if text.strip() else None
        if audio is None:  # nothing to say, or degraded: silent, on the estimated time
            return self._wait(self.estimate(text, lang))
        try:
            if self._cancel.is_set():
                return 0.0
            if not self.audible:
                return self._wait(audio.seconds)
            return self._play(audio.path, audio.seconds)
        finally:
            audio.release()

    # No _stop hook: the playback loops watch the cancel event, and synthesis
    # (some 50 times faster than speech) is left to finish.

    # -- synthesis, supervised -------------------------------------------------

    def _audio(self, text: str, voice: str) -> _Audio | None:
        """A whole WAV of ``text``: from the cache, else from the worker (then cached).

        None once the voice is degraded.
        """
        key = None
        if self.cache is not None and self.degraded is None:
            key = self.cache.key(text=text, voice=voice, rate=self.rate, volume=self.volume,
                                 engine=self.engine)
            hit = self.cache.get(key)
            if hit is not None:
                return _Audio(hit, wav_duration(hit), owned=False)
        with self._lock:
            rendered = self._render(text, voice) if self.degraded is None else None
            if rendered is None or self.cache is None or key is None:
                return rendered
            try:
                entry = self.cache.put(key, rendered.path)
            except OSError:  # a full or read-only cache does not silence the robot
                return rendered
            rendered.release()
            return _Audio(entry, rendered.seconds, owned=False)

    def _render(self, text: str, voice: str) -> _Audio | None:
        """Render through the worker: a failure restarts it and retries once; a
        second failure degrades the voice (None)."""
        if self._closed:
            raise DeviceError("the espeak voice is closed")
        if self._slot.pid != os.getpid():  # a forked copy: the worker is the parent's, not ours
            self._slot = _Slot()
            weakref.finalize(self, self._slot.close)
        self._renders += 1
        number = self._renders
        failure: WorkerFailure | None = None
        for attempt in (1, 2):
            path = self._slot.scratch / f"{number}-{attempt}.wav"
            try:
                worker = self._slot.worker or self._restart()
                seconds = worker.render(number, text, voice, self.rate, self.volume, path,
                                        self.timeout + _PER_CHAR * len(text),
                                        self._faults.render(number, attempt))
                self._check_length(text, seconds)
            except WorkerFailure as e:
                failure = e
                self._slot.drop()
                path.unlink(missing_ok=True)
                self._notice(NoticeKind.FAILURE, f"speech synthesis of {_quote(text)} failed "
                             f"(try {attempt} of 2): {e}", e.kind)
                continue
            except BaseException:  # interrupted (Ctrl-C): the next sentence gets a fresh worker
                self._slot.drop()
                path.unlink(missing_ok=True)
                raise
            if failure is not None:
                self._notice(NoticeKind.RECOVERED, f"{_quote(text)} said on its retry by a new "
                             f"worker (pid {self.worker_pid})")
            return _Audio(path, seconds, owned=True)
        kind = failure.kind if failure is not None else None
        self._degrade(f"speech synthesis failed twice ({failure}); speaking silently from "
                      f"now on, with estimated durations", kind)
        return None

    def _first_worker(self) -> Worker:
        """The first worker; a start that fails is tried once more, as a sentence is."""
        try:
            return self._start()
        except WorkerFailure as e:
            self._notice(NoticeKind.FAILURE, f"the voice's worker failed to start: {e}", e.kind)
        try:
            return self._restart()
        except WorkerFailure as e:
            raise BackendUnavailable(f"tts backend 'espeak': its worker process cannot start "
                                     f"({e})") from e

    def _start(self) -> Worker:
        self._starts += 1
        worker = Worker(python=self.python, timeout=3 * self.timeout,
                        fault=self._faults.start(self._starts))
        self._slot.worker = worker
        return worker

    def _restart(self) -> Worker:
        self.restarts += 1
        try:
            return self._start()
        except BackendUnavailable as e:  # espeak-ng went away meanwhile
            raise WorkerFailure(FailureKind.ERROR, f"cannot restart the worker: {e}") from e

    def _check_length(self, text: str, seconds: float) -> None:
        """Garbage if the audio is far too short for its words (a tenth of their time)."""
        words = len(_WORD.findall(text))
        if words and seconds < words * 6.0 / self.rate:
            raise WorkerFailure(FailureKind.GARBAGE, f"{seconds:.3f} s of audio for {words} "
                                                     f"words")

    def _degrade(self, reason: str, kind: FailureKind | None) -> None:
        self.degraded = reason
        self._slot.drop()
        self._notice(NoticeKind.DEGRADED, reason, kind)

    # -- playback ------------------------------------------------------------

    def _play(self, wav: Path, seconds: float) -> float:
        player = self._player()
        start = self.clock.now()
        if player == ["sounddevice"]:
            self._play_sounddevice(wav)
        else:
            self._play_command(player, wav)
        return seconds if not self._cancel.is_set() else max(0.0, self.clock.now() - start)

    def _player(self) -> list[str]:
        """The output to use, per the ``playback`` option."""
        choice = self.playback
        reasons = []
        if choice in ("auto", "sounddevice"):
            problem = _sounddevice_problem()
            if problem is None:
                return ["sounddevice"]
            reasons.append(f"sounddevice: {problem}")
            if choice == "sounddevice":
                raise DeviceError(f"no audio output: {problem}; set the tts option "
                                  f"sound: off to time speech without sound")
        if choice != "auto":
            command = PLAYERS.get(choice, [choice])
            if shutil.which(command[0]) is None:
                raise DeviceError(f"audio player {command[0]!r} is not on PATH")
            return command
        for command in PLAYERS.values():
            if shutil.which(command[0]):
                return command
        reasons.append(f"none of {', '.join(PLAYERS)} on PATH")
        raise DeviceError(f"no audio output here ({'; '.join(reasons)}): install "
                          f"libportaudio2 and connect a sound device, or set the tts option "
                          f"sound: off to time speech without sound")

    def _play_sounddevice(self, wav: Path) -> None:
        import sounddevice as sd  # optional: _player() chose it because it imports here

        with wave.open(str(wav), "rb") as w:
            rate = w.getframerate()
            data = np.frombuffer(w.readframes(w.getnframes()), dtype=np.int16)
        try:
            sd.play(data, rate)
            while sd.get_stream().active:
                if self._cancel.wait(0.02):
                    sd.stop()
                    break
        except sd.PortAudioError as e:
            raise DeviceError(f"the sound device failed: {e}; set the tts option "
                              f"sound: off to time speech without sound") from e

    def _play_command(self, command: list[str], wav: Path) -> None:
        proc = subprocess.Popen([*command, str(wav)], stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE)
        while proc.poll() is None:
            if self._cancel.wait(0.02):
                proc.terminate()
                with contextlib.suppress(subprocess.TimeoutExpired):
                    proc.wait(1.0)
                if proc.poll() is None:
                    proc.kill()
                proc.wait()
                return
        err = proc.stderr.read().decode(errors="replace").strip() if proc.stderr else ""
        if proc.returncode != 0:
            last = err.splitlines()[-1] if err else f"exit status {proc.returncode}"
            raise DeviceError(f"{command[0]} could not play audio ({last}); set the tts "
                              f"option sound: off to time speech without sound")




def _quote(text: str, limit: int = 60) -> str:
    return repr(text if len(text) <= limit else text[:limit] + "...")


def _sounddevice_problem() -> str | None:
    """Why sounddevice cannot play here, or None if it can."""
    try:  # optional: only a machine that plays sound needs it
        import sounddevice as sd
    except (ImportError, OSError) as e:  # OSError: the PortAudio library is missing
        return str(e)
    try:
        sd.query_devices(kind="output")
    except Exception as e:  # PortAudioError or ValueError: no output device
        return f"no output device ({e})"
    return None
