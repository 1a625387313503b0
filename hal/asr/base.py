"""The recogniser: the device every ASR backend is.

Every :class:`ASR` reports the outcome of a recognition as one event, stamped
with the time it is heard: ``answer(value=..., text=..., confidence=...)``,
``command(name=...)``, ``unrecognised(text=...)`` or ``silence()``.
"""

from __future__ import annotations

from pathlib import Path

from hal.asr.grammar import Kind, QuestionGrammar, Recognition
from hal.asr.phrases import LANGUAGES
from hal.base import BackendUnavailable, Device, DeviceError
from hal.capabilities import Recognizer

__all__ = ["ASR"]


class ASR(Device):
    """A speech recognizer constrained by one :class:`QuestionGrammar` at a time.

    Backends override ``_recognize_wav`` and ``_listen``; the public methods
    check the grammar's language and emit the outcome.
    """

    role = "asr"
    capabilities = Device.capabilities + (Recognizer,)
    supports: frozenset[str] = frozenset({"wav", "listen"})
    #: Languages the backend can recognize as configured.
    languages: frozenset[str] = frozenset(LANGUAGES)

    def recognize_wav(self, path: str | Path, grammar: QuestionGrammar) -> Recognition:
        """Recognize the speech in a WAV file (any rate; 16-bit PCM).

        Raises:
            DeviceError: the file cannot be read.
            BackendUnavailable: the backend has no model for the grammar's language.
        """
        self._check_language(grammar)
        return self.report(self._recognize_wav(Path(path), grammar))

    def listen(self, grammar: QuestionGrammar, timeout: float) -> Recognition:
        """Wait up to ``timeout`` seconds for the patient to say something.

        Raises:
            DeviceError: no microphone (real backends).
        """
        if timeout <= 0:
            raise ValueError(f"timeout must be positive, not {timeout}")
        self._check_language(grammar)
        return self.report(self._listen(grammar, float(timeout)))

    def report(self, rec: Recognition) -> Recognition:
        """Emit the event for a recognition and return it.

        The event is reported when it is heard. On a virtual clock that is
        ``rec.after`` seconds from now (``listen`` returned at once: a
        scripted patient answers later), when the clock gets there; on a
        real clock ``listen`` has already taken that time, so it is now.
        """
        t = self.clock.now() + (float(rec.after or 0.0) if self.clock.virtual else 0.0)
        if rec.kind is Kind.ANSWER:
            self.emit_when(t, "answer", value=rec.value, text=rec.text, confidence=rec.confidence)
        elif rec.kind is Kind.COMMAND:
            self.emit_when(t, "command", name=rec.value)
        elif rec.kind is Kind.UNRECOGNISED:
            self.emit_when(t, "unrecognised", text=rec.text)
        else:
            self.emit_when(t, "silence")
        return rec

    # -- hooks ---------------------------------------------------------------

    def _check_language(self, grammar: QuestionGrammar) -> None:
        if grammar.lang not in self.languages:
            raise BackendUnavailable(
                f"{type(self).__name__} has no model for {grammar.lang!r} here (it "
                f"recognizes {', '.join(sorted(self.languages))}); configure a model for it")

    def _recognize_wav(self, path: Path, grammar: QuestionGrammar) -> Recognition:
        raise DeviceError(f"{type(self).__name__} does not read audio files")

    def _listen(self, grammar: QuestionGrammar, timeout: float) -> Recognition:
        raise DeviceError(f"{type(self).__name__} has no microphone")
