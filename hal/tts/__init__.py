"""Text to speech: the interface every TTS backend implements.

A TTS device does two things with a text. :meth:`TTS.synthesize` renders it
(to a WAV file when asked) and reports how long it lasts, which is what
virtual-time sessions use as the speaking time. :meth:`TTS.say` speaks it
aloud now, blocking until it ends or :meth:`TTS.cancel` interrupts it, and
reports ``started`` then ``finished`` or ``cancelled``.

Backends override the hooks ``_synthesize``, ``_speak``, ``_stop`` and
``_output_problem``; the public methods do the checks, the timing, the
events and the choice between sound and silence (the ``sound`` option).

Example (the silent backend, on a simulated clock)::

    >>> from hal.clock import VirtualClock
    >>> from hal.tts.silent import SilentTTS
    >>> tts = SilentTTS(clock=VirtualClock())
    >>> tts.say("Do you need help to eat?").duration
    2.75
"""

from __future__ import annotations

import logging
import re
import threading
import unicodedata
import wave
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import IO, Any, Callable, Mapping

from hal.base import Device, DeviceError
from hal.capabilities import Voice, VoiceIncidents
from hal.clock import Clock
from hal.tts.cache import write_private

__all__ = ["FailureKind", "NO_SOUND", "NoticeKind", "SOUND", "Speech", "TTS", "VoiceNotice",
           "write_silence", "wav_duration"]

LANGUAGES = ("en", "es", "fr")
SOUND = ("auto", "on", "off")
"""The values of a voice's ``sound`` option."""
NO_SOUND = "no audio output here; speaking without sound, with the real durations"
"""The voice's note (in ``notes``) when ``sound: auto`` found no audio output."""

log = logging.getLogger("hal.tts")

_WORD = re.compile(r"\w+(?:['’]\w+)*")
_COMMA = re.compile(r"[,;:—–]")
_SENTENCE_END = re.compile(r"[.!?…]+")


@dataclass(frozen=True)
class Speech:
    """An utterance as rendered or spoken.

    Attributes:
        text: what was said.
        lang: the language it was said in ("en", "es", "fr").
        duration: seconds of audio (for a cancelled ``say``: seconds spoken
            before the cancel).
        wav: the WAV file written, or None.
        completed: False when :meth:`TTS.cancel` cut the utterance short.
    """

    text: str
    lang: str
    duration: float
    wav: Path | None = None
    completed: bool = True


class FailureKind(str, Enum):
    """How a voice's synthesis failed (see :mod:`hal.tts.espeak`)."""

    CRASH = "crash"
    """Its worker died: a signal (SIGSEGV in espeak, SIGKILL from outside) or an exit."""
    TIMEOUT = "timeout"
    """No reply within the deadline: the worker was killed."""
    GARBAGE = "garbage"
    """A reply that is not the protocol's, or a WAV that is not whole."""
    ERROR = "error"
    """The synthesis reported an error, or the worker could not be restarted."""


class NoticeKind(str, Enum):
    """What happened to the voice."""

    FAILURE = "failure"
    """A synthesis failed (see ``failure``); the worker was killed and is restarted."""
    RECOVERED = "recovered"
    """The sentence that failed was said by a new worker on its retry."""
    DEGRADED = "degraded"
    """Speech is impossible: silent from now on, with estimated durations."""


@dataclass(frozen=True)
class VoiceNotice:
    """One incident of the voice, for the session's journal and report.

    Attributes:
        time: when (the device's clock).
        kind: what happened.
        message: one line, for a person.
        failure: how the synthesis failed (FAILURE and DEGRADED), else None.
    """

    time: float
    kind: NoticeKind
    message: str
    failure: FailureKind | None = None


def primary_language(lang: str) -> str:
    """``"en-US"`` / ``"es_ES"`` / ``"FR"`` -> ``"en"`` / ``"es"`` / ``"fr"``."""
    return re.split(r"[-_]", lang.strip(), maxsplit=1)[0].lower()


def wav_duration(path: str | Path) -> float:
    """Seconds of audio in a WAV file."""
    with wave.open(str(path), "rb") as w:
        rate = w.getframerate()
        return w.getnframes() / rate if rate else 0.0


def write_silence(path: str | Path, seconds: float, rate: int = 16000) -> Path:
    """Write ``seconds`` of digital silence as a 16-bit mono WAV (mode 0600, atomically)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)

    def fill(f: IO[bytes]) -> None:
        with wave.open(f, "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(rate)
            w.writeframes(b"\x00\x00" * int(round(max(seconds, 0.0) * rate)))
    return write_private(path, fill)


class TTS(Device):
    """A voice: renders and speaks texts in en, es and fr.

    Options (keyword arguments, as in a profile):
        voices: ``{lang: voice id}`` overriding the backend's defaults.
        wpm: words per minute of :meth:`estimate`.
        comma_pause, sentence_pause: seconds :meth:`estimate` adds for each
            ``, ; :`` and each sentence end.
        sound: ``"auto"`` (default): aloud where there is an audio output;
            where there is none, :meth:`say` speaks without sound, taking
            the real duration of the speech, and ``notes`` says so. ``"on"``:
            aloud, or :class:`~hal.base.DeviceError` without an output.
            ``"off"``: never aloud, with the real durations (to time a
            session on a server). On a virtual clock nothing is played.
        on_notice: called with each :class:`VoiceNotice` as it happens (from
            the thread that was synthesizing; it must not call the voice).

    Events: ``started(text=...)``, then ``finished(text=..., duration=...)``
    or ``cancelled(text=...)`` when the speech ends (on a virtual clock
    :meth:`say` returns at once and the end is reported when the clock gets
    there).

    Incidents (every backend has these; only a backend with a worker, as
    :mod:`hal.tts.espeak`, has incidents to report):

    Attributes:
        degraded: None while the voice works as configured; once it has
            fallen back to silence (estimated durations), why, in one line.
        notices: every :class:`VoiceNotice`, in order.
    """

    degraded: str | None = None

    role = "tts"
    capabilities = Device.capabilities + (Voice, VoiceIncidents)
    supports: frozenset[str] = frozenset({"speak", "synthesize", "estimate", "cancel"})
    #: Default voice per language; backends replace it with their own ids.
    default_voices: Mapping[str, str] = {lang: lang for lang in LANGUAGES}
    default_wpm = 150.0

    def __init__(self, *, clock: Clock | None = None, emit: Any = None,
                 voices: Mapping[str, str] | None = None, wpm: float | None = None,
                 comma_pause: float = 0.2, sentence_pause: float = 0.35,
                 sound: str = "auto", on_notice: Callable[[VoiceNotice], None] | None = None,
                 **options: Any) -> None:
        super().__init__(clock=clock, emit=emit, **options)
        if sound not in SOUND:
            raise ValueError(f"sound must be one of {', '.join(SOUND)}, not {sound!r}")
        self.sound = sound
        self._muted: bool | None = None if sound == "auto" else sound == "off"  # None: not known yet
        self.on_notice = on_notice
        self.notices: list[VoiceNotice] = []
        self.voices: dict[str, str] = {**self.default_voices, **(voices or {})}
        self.wpm = float(wpm if wpm is not None else self.default_wpm)
        if self.wpm <= 0:
            raise ValueError(f"wpm must be positive, not {wpm}")
        self.comma_pause = float(comma_pause)
        self.sentence_pause = float(sentence_pause)
        self._cancel = threading.Event()
        self._state = threading.Lock()  # guards _speaking against cancel()
        self._speaking = False

    # -- the public driver ---------------------------------------------------

    def voice_for(self, lang: str) -> str:
        """The backend's voice id for a language.

        Raises:
            DeviceError: no voice for that language.
        """
        key = primary_language(lang)
        try:
            return self.voices[key]
        except KeyError:
            known = ", ".join(sorted(self.voices)) or "none"
            raise DeviceError(f"{type(self).__name__} has no voice for language {lang!r} "
                              f"(it speaks: {known}); add one with the 'voices' option"
                              ) from None

    def estimate(self, text: str, lang: str = "en") -> float:
        """Seconds it takes to say ``text``: words at ``wpm`` plus pauses.

        >>> TTS(wpm=120).estimate("One, two. Three")
        2.05
        """
        self.voice_for(lang)
        words = len(_WORD.findall(text))
        if not words:
            return 0.0
        seconds = (words * 60.0 / self.wpm + len(_COMMA.findall(text)) * self.comma_pause
                   + len(_SENTENCE_END.findall(text)) * self.sentence_pause)
        return round(seconds, 3)

    def synthesize(self, text: str, lang: str = "en",
                   path: str | Path | None = None) -> Speech:
        """Render ``text``; write a 16-bit mono WAV to ``path`` if given.

        Returns:
            The speech with the duration of the rendered audio (the speaking
            time a virtual-time session should use) and the WAV written.
        """
        voice = self.voice_for(lang)
        target = Path(path) if path is not None else None
        if target is not None:
            target.parent.mkdir(parents=True, exist_ok=True)
        duration, wav = self._synthesize(_clean(text), voice, lang, target)
        return Speech(text, primary_language(lang), round(duration, 3), wav)

    def say(self, text: str, lang: str = "en") -> Speech:
        """Speak ``text`` now; return when it has been said or was cancelled.

        On a virtual clock this does not wait: the speech's duration is
        what the runtime advances the clock by.

        Raises:
            DeviceError: the voice is unknown or the audio output failed.
        """
        voice = self.voice_for(lang)
        self._check_output()
        with self._state:
            self._cancel.clear()
            self._speaking = True
        start = self.emit("started", text=text).time
        try:
            duration = self._speak(_clean(text), voice, lang)
        except BaseException:
            with self._state:
                self._speaking = False
            raise
        with self._state:
            self._speaking = False
            cancelled = self._cancel.is_set()
        duration = round(duration, 3)
        # On a virtual clock say() returned at once: the end comes when the
        # runtime has advanced time by the duration.
        end = start + duration if self.clock.virtual else self.clock.now()
        if cancelled:
            self.emit_when(end, "cancelled", text=text)
        else:
            self.emit_when(end, "finished", text=text, duration=duration)
        return Speech(text, primary_language(lang), duration, None, not cancelled)

    def cancel(self) -> None:
        """Stop the utterance being said (from any thread); no-op when silent."""
        with self._state:
            if not self._speaking:
                return
            self._cancel.set()
        self._stop()

    @property
    def speaking(self) -> bool:
        """Whether :meth:`say` is in progress."""
        return self._speaking

    # -- hooks ---------------------------------------------------------------

    def _synthesize(self, text: str, voice: str, lang: str,
                    path: Path | None) -> tuple[float, Path | None]:
        """Render; return (seconds, WAV written or None)."""
        raise NotImplementedError

    @property
    def audible(self) -> bool:
        """Whether :meth:`say` plays sound (a backend that makes sound plays it only then).

        Never on a virtual clock or with ``sound: off``; with ``sound: auto``,
        when there is an audio output (looked for once).
        """
        if self.clock.virtual:
            return False
        if self._muted is None:
            self._settle_sound()
        return not self._muted

    def sound_problem(self) -> str | None:
        """Why :meth:`say` cannot produce sound here, or None if it can."""
        return self._output_problem()

    def _settle_sound(self) -> None:
        """``sound: auto``: look for an audio output once; without one, speak silently, and say so."""
        problem = self._output_problem()
        self._muted = problem is not None
        if problem is not None:
            log.info("tts: %s (%s)", NO_SOUND, problem)
            self.notes.append(NO_SOUND)

    def _check_output(self) -> None:
        """Raise :class:`DeviceError` if :meth:`say` must make sound and cannot
        (``sound: on``; called before ``started`` is emitted)."""
        if self.clock.virtual or self.sound != "on":
            return
        problem = self._output_problem()
        if problem is not None:
            raise DeviceError(problem)

    def _output_problem(self) -> str | None:
        """Why this backend cannot make sound here (no output device...), or None.

        The base makes no sound, so it has no problem; a backend that plays
        audio says what is missing and what to do.
        """
        return None

    def _speak(self, text: str, voice: str, lang: str) -> float:
        """Say it aloud; return the seconds spoken. Return early when cancelled."""
        raise NotImplementedError

    def _stop(self) -> None:
        """Interrupt :meth:`_speak` (called from another thread)."""

    # -- helpers for backends ----------------------------------------------------

    def _notice(self, kind: NoticeKind, message: str, failure: FailureKind | None = None) -> None:
        """Record an incident (``notices``), log it and tell ``on_notice``."""
        notice = VoiceNotice(self.clock.now(), kind, message, failure)
        self.notices.append(notice)
        log.warning("tts: %s", message)
        if self.on_notice is not None:
            try:
                self.on_notice(notice)
            except Exception:  # a listener's bug must not fail the sentence; it is in notices
                log.exception("tts: the on_notice callback failed")

    def _wait(self, seconds: float) -> float:
        """Let ``seconds`` of speech pass on the clock; return how many passed.

        Real clock: blocks, returning early on :meth:`cancel`. Virtual clock:
        returns at once (the runtime advances time by the speech's duration).
        """
        if self._cancel.is_set():
            return 0.0
        if self.clock.virtual:
            return seconds
        start = self.clock.now()
        self._cancel.wait(seconds)
        return min(seconds, max(0.0, self.clock.now() - start))


def _clean(text: str) -> str:
    """NFC and single spaces: what backends receive."""
    return " ".join(unicodedata.normalize("NFC", text).split())
