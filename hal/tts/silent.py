"""A TTS that makes no sound: durations come from :meth:`TTS.estimate`.

For machines without espeak-ng and for simulated sessions. ``say`` takes
the estimated time on a real clock (so a real-time session keeps its pace)
and none on a virtual one; ``synthesize`` can write a WAV of silence of
that length, so the pipeline that stores audio still has a file.
"""

from __future__ import annotations

from pathlib import Path

from hal.tts import TTS, write_silence


class SilentTTS(TTS):
    """Speaks nothing, in any of en, es, fr; timing from the words-per-minute model.

    It makes no sound whatever the ``sound`` option says: ``say`` always takes
    the estimated time (none on a virtual clock).
    """

    supports = frozenset({"speak", "synthesize", "estimate", "cancel", "wav"})

    def _synthesize(self, text: str, voice: str, lang: str,
                    path: Path | None) -> tuple[float, Path | None]:
        seconds = self.estimate(text, lang)
        if path is None:
            return seconds, None
        return seconds, write_silence(path, seconds)

    def _speak(self, text: str, voice: str, lang: str) -> float:
        return self._wait(self.estimate(text, lang))
