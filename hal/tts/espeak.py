"""espeak-ng through pyttsx3: real voices for en, es and fr.

Synthesis goes through pyttsx3's espeak driver (``save_to_file`` then
``runAndWait``; its ``finished-utterance`` callback says when the WAV is
complete). Playback is ours, not the driver's: pyttsx3 2.9x plays by running
``aplay`` inside espeak's callback thread, which cannot be interrupted, fails
silently where aplay is missing and prints to stdout. Here the WAV is played
with sounddevice (PortAudio) or a player command that :meth:`cancel` can
stop mid-sentence.

Without a sound card ``say`` raises :class:`DeviceError`, unless the profile
sets ``playback: none``: then the robot speaks without sound, taking the real
duration of the synthesized audio (useful to time sessions on a server).
"""

from __future__ import annotations

import contextlib
import io
import shutil
import subprocess
import tempfile
import threading
import time
import wave
from pathlib import Path
from typing import Any

from hal.base import BackendUnavailable, Clock, DeviceError
from hal.tts import TTS, is_virtual, wav_duration

__all__ = ["EspeakTTS"]

# espeak-ng is one engine per process (pyttsx3 initialises it once and
# shares it): every use of it goes through this lock.
_ENGINE_LOCK = threading.Lock()

#: Player commands tried by ``playback: auto``, after sounddevice.
PLAYERS: dict[str, list[str]] = {
    "pw-play": ["pw-play"],
    "paplay": ["paplay"],
    "aplay": ["aplay", "-q"],
    "ffplay": ["ffplay", "-nodisp", "-autoexit", "-loglevel", "error"],
    "play": ["play", "-q"],
}

_INSTALL = "apt install espeak-ng"


class EspeakTTS(TTS):
    """espeak-ng voices (``gmw/en-us``, ``roa/es``, ``roa/fr`` by default).

    Options:
        rate: words per minute espeak speaks at (80-450; default 150, slow
            and clear for older listeners). Also the default ``wpm`` of
            :meth:`estimate`.
        volume: 0.0-1.0.
        playback: ``"auto"`` (sounddevice, else a player command on PATH),
            ``"none"`` (no sound: ``say`` takes the audio's duration),
            ``"sounddevice"``, or a player command (``"aplay"``, ``"paplay"``...).
        voices: ``{lang: espeak voice id}`` overrides.

    Raises:
        BackendUnavailable: pyttsx3 or espeak-ng is missing.
        DeviceError: a configured voice does not exist in espeak-ng.
    """

    supports = frozenset({"speak", "synthesize", "estimate", "cancel", "wav"})
    default_voices = {"en": "gmw/en-us", "es": "roa/es", "fr": "roa/fr"}

    def __init__(self, *, clock: Clock | None = None, emit: Any = None, rate: int = 150,
                 volume: float = 1.0, playback: str = "auto", wpm: float | None = None,
                 **options: Any) -> None:
        if not 80 <= int(rate) <= 450:
            raise ValueError(f"espeak rate must be 80-450 words per minute, not {rate}")
        if not 0.0 <= float(volume) <= 1.0:
            raise ValueError(f"volume must be between 0.0 and 1.0, not {volume}")
        super().__init__(clock=clock, emit=emit, wpm=wpm if wpm is not None else rate,
                         **options)
        self.rate = int(rate)
        self.volume = float(volume)
        self.playback = playback
        self._engine = _load_engine()
        with _ENGINE_LOCK:
            known = {v.id.lower() for v in self._engine.getProperty("voices")}
        missing = {lang: v for lang, v in self.voices.items() if v.lower() not in known}
        if missing:
            raise DeviceError(f"espeak-ng has no voice {missing} (see `espeak-ng --voices`; "
                              f"the languages come with espeak-ng-data)")

    # -- hooks ---------------------------------------------------------------

    def _synthesize(self, text: str, voice: str, lang: str,
                    path: Path | None) -> tuple[float, Path | None]:
        if path is not None:
            if not self._render(text, voice, path):
                raise DeviceError(f"synthesis of {text!r} was interrupted")
            return wav_duration(path), path
        with tempfile.TemporaryDirectory(prefix="clarc-tts-") as tmp:
            wav = Path(tmp) / "speech.wav"
            if not self._render(text, voice, wav):
                raise DeviceError(f"synthesis of {text!r} was interrupted")
            return wav_duration(wav), None

    def _check_output(self) -> None:
        if not (is_virtual(self.clock) or self.playback == "none"):
            self._player()

    def _speak(self, text: str, voice: str, lang: str) -> float:
        with tempfile.TemporaryDirectory(prefix="clarc-tts-") as tmp:
            wav = Path(tmp) / "say.wav"
            if not self._render(text, voice, wav) or self._cancel.is_set():
                return 0.0
            seconds = wav_duration(wav)
            if is_virtual(self.clock) or self.playback == "none":
                return self._wait(seconds)
            return self._play(wav, seconds)

    # No _stop hook: the playback loops watch the cancel event, and synthesis
    # (some 50 times faster than speech) is left to finish. pyttsx3's
    # engine.stop() from another thread races with the driver's loop: a stop
    # that lands as an utterance ends leaves the driver "stopping", and the
    # next utterance is cancelled at its start.

    # -- synthesis -----------------------------------------------------------

    def _render(self, text: str, voice: str, path: Path) -> bool:
        """Synthesize into ``path`` (22050 Hz 16-bit mono); False if stopped."""
        if not text.strip():
            with wave.open(str(path), "wb") as w:
                w.setnchannels(1)
                w.setsampwidth(2)
                w.setframerate(22050)
            return True
        done = threading.Event()
        outcome: dict[str, Any] = {}

        def finished(name: Any = None, completed: bool = True, **_: Any) -> None:
            outcome["completed"] = completed
            done.set()

        def failed(name: Any = None, exception: Any = None, **_: Any) -> None:
            outcome["error"] = exception
            done.set()

        engine = self._engine
        with _ENGINE_LOCK:
            tokens = [engine.connect("finished-utterance", finished),
                      engine.connect("error", failed)]
            try:
                _configure(engine, voice, self.rate, self.volume)
                # The driver prints "Audio saved to ..." from espeak's thread.
                with contextlib.redirect_stdout(io.StringIO()):
                    engine.save_to_file(text, str(path))
                    engine.runAndWait()
                    # runAndWait may return before the audio is complete (its
                    # first call does): the callback is the real end.
                    finished_in_time = done.wait(max(10.0, len(text) / 20))
                # The callback runs on espeak's thread, which is still busy when
                # it fires; the next runAndWait would see it "playing" and cancel
                # its own utterance. Let it go idle first.
                _wait_idle()
            finally:
                for token in tokens:
                    engine.disconnect(token)
        if "error" in outcome:
            raise DeviceError(f"espeak-ng failed on {text!r}: {outcome['error']}")
        if not finished_in_time:
            raise DeviceError(f"espeak-ng did not finish synthesizing {text!r}")
        if outcome.get("completed", True) and not path.is_file():
            raise DeviceError(f"espeak-ng wrote no audio to {path}")
        return bool(outcome.get("completed", True))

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
                                  f"playback: none to time speech without sound")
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
                          f"playback: none to time speech without sound")

    def _play_sounddevice(self, wav: Path) -> None:
        import numpy as np
        import sounddevice as sd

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
                              f"playback: none to time speech without sound") from e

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
                              f"option playback: none to time speech without sound")


def _load_engine() -> Any:
    """pyttsx3's shared espeak engine, or BackendUnavailable."""
    try:
        import pyttsx3
    except ImportError as e:
        raise BackendUnavailable("tts backend 'espeak' needs pyttsx3: pip install pyttsx3"
                                 ) from e
    try:
        with _ENGINE_LOCK:
            return pyttsx3.init("espeak")
    except (ImportError, RuntimeError, OSError, AttributeError) as e:
        raise BackendUnavailable(f"tts backend 'espeak' needs espeak-ng (libespeak-ng.so.1 "
                                 f"not loadable): {_INSTALL}") from e


def _wait_idle(timeout: float = 2.0) -> None:
    """Until espeak's command thread is idle (its last callback has returned)."""
    from pyttsx3.drivers import _espeak

    deadline = time.monotonic() + timeout
    while _espeak.IsPlaying() and time.monotonic() < deadline:
        time.sleep(0.002)


def _configure(engine: Any, voice: str, rate: int, volume: float,
               timeout: float = 2.0) -> None:
    """Set the voice, rate and volume; return once espeak uses them and is idle.

    espeak runs parameter changes on its own thread, in order, and every
    ``runAndWait`` begins with a ``stop()`` that cancels whatever is still
    queued or running there (a change, and with it the next utterance).
    Changes left over from elsewhere (a new pyttsx3 engine queues rate 200)
    could also land after ours. So: queue the volume, then a rate one off
    the target as a barrier, wait until espeak reports it (everything before
    has run), set the rate itself, wait for it, then until espeak is idle.
    Through the driver, not the engine, which queues properties while busy.
    """
    from pyttsx3.drivers import _espeak

    driver = engine.proxy._driver
    # pyttsx3's GetParameter binding drops the "current" argument: call the
    # library (current=1: the value in effect, not the default).
    current = _espeak.dll.espeak_GetParameter
    deadline = time.monotonic() + timeout

    def settle(value: int) -> None:
        while current(_espeak.RATE, 1) != value and time.monotonic() < deadline:
            time.sleep(0.001)

    driver.setProperty("voice", voice)  # synchronous in espeak
    driver.setProperty("volume", volume)
    barrier = rate + 1 if rate < 450 else rate - 1
    driver.setProperty("rate", barrier)
    settle(barrier)
    driver.setProperty("rate", rate)
    settle(rate)
    _wait_idle(max(0.0, deadline - time.monotonic()) + 0.5)


def _sounddevice_problem() -> str | None:
    """Why sounddevice cannot play here, or None if it can."""
    try:
        import sounddevice as sd
    except (ImportError, OSError) as e:  # OSError: the PortAudio library is missing
        return str(e)
    try:
        sd.query_devices(kind="output")
    except Exception as e:  # PortAudioError or ValueError: no output device
        return f"no output device ({e})"
    return None
