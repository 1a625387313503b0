"""vosk (Kaldi): grammar-constrained recognition with a model you provide.

vosk models are per language and are not bundled: download one (for
example ``vosk-model-small-en-us``, ``-es``, ``-fr``) from the vosk site and set
``model_dir``. Nothing is ever downloaded here. Each question's phrases go to
the recognizer as its grammar, with ``[unk]`` so that speech outside it is
reported as unrecognised rather than forced onto a phrase.
"""

from __future__ import annotations

import json
import re
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from hal.asr.audio import open_microphone, read_wav, speech_seconds
from hal.asr.base import ASR
from hal.asr.grammar import Kind, QuestionGrammar, Recognition
from hal.asr.phrases import LANGUAGES
from hal.base import BackendUnavailable, DeviceError
from hal.capabilities import WavRecognizer
from hal.clock import Clock

__all__ = ["VoskASR"]

RATE = 16000
NEEDS_MODEL = "vosk needs a model directory: download one from the vosk site and set model_dir"


class VoskASR(ASR):
    """Recognition with a vosk model directory.

    Options:
        model_dir: the unpacked model (required).
        lang: the model's language; guessed from the directory name
            (``vosk-model-small-es-0.42`` -> "es") when not given.
        silence_db, min_speech: as for pocketsphinx.
        max_speech: seconds an utterance may last once started (``listen``).

    Raises:
        BackendUnavailable: vosk is not installed, or no usable model_dir.
    """

    capabilities = ASR.capabilities + (WavRecognizer,)
    supports = frozenset({"wav", "listen", "grammar"})

    def __init__(self, *, clock: Clock | None = None, emit: Any = None,
                 model_dir: str | Path | None = None, lang: str | None = None,
                 silence_db: float = -40.0, min_speech: float = 0.1,
                 max_speech: float = 10.0, **options: Any) -> None:
        super().__init__(clock=clock, emit=emit, **options)
        if model_dir is None:
            raise BackendUnavailable(NEEDS_MODEL)
        directory = Path(model_dir).expanduser()
        if not directory.is_dir():
            raise BackendUnavailable(f"{NEEDS_MODEL} (no directory {directory})")
        try:  # when a recogniser is made, not when its class is looked up (its capabilities...)
            import vosk
        except ImportError as e:
            raise BackendUnavailable("asr backend 'vosk' needs vosk: pip install vosk") from e
        vosk.SetLogLevel(-1)
        try:
            self._model = vosk.Model(str(directory))
        except Exception as e:  # vosk raises a bare Exception
            raise BackendUnavailable(f"vosk could not load a model from {directory}: {e}"
                                     ) from e
        self._vosk = vosk
        self.model_dir = directory
        lang = lang or _guess_language(directory.name)
        self.languages = frozenset({lang.split("-")[0].lower()}) if lang else frozenset(
            LANGUAGES)
        self.silence_db = float(silence_db)
        self.min_speech = float(min_speech)
        self.max_speech = float(max_speech)
        self._lock = threading.Lock()

    # -- hooks ---------------------------------------------------------------

    def _recognize_wav(self, path: Path, grammar: QuestionGrammar) -> Recognition:
        samples = read_wav(path, RATE)
        seconds = len(samples) / RATE
        if speech_seconds(samples, RATE, self.silence_db) < self.min_speech:
            return Recognition(Kind.SILENCE, after=round(seconds, 3))
        with self._lock:
            recognizer = self._recognizer(grammar)
            results = []
            for i in range(0, len(samples), 4000):
                if recognizer.AcceptWaveform(samples[i:i + 4000].tobytes()):
                    results.append(recognizer.Result())
            results.append(recognizer.FinalResult())
        return _outcome(grammar, results, seconds)

    def _listen(self, grammar: QuestionGrammar, timeout: float) -> Recognition:
        stream = open_microphone(RATE, 1600)
        start = time.monotonic()
        results: list[str] = []
        with self._lock, stream:
            recognizer = self._recognizer(grammar)
            started = False
            while True:
                buf, _ = stream.read(1600)
                if recognizer.AcceptWaveform(bytes(buf)):
                    results.append(recognizer.Result())
                    if started or _words(results[-1]):
                        break
                elif json.loads(recognizer.PartialResult()).get("partial"):
                    started = True
                elapsed = time.monotonic() - start
                if not started and elapsed >= timeout:
                    return Recognition(Kind.SILENCE, after=round(elapsed, 3))
                if elapsed >= timeout + self.max_speech:
                    results.append(recognizer.FinalResult())
                    break
        return _outcome(grammar, results, time.monotonic() - start)

    def _recognizer(self, grammar: QuestionGrammar) -> Any:
        phrases = json.dumps([*grammar.phrases(), "[unk]"], ensure_ascii=False)
        try:
            recognizer = self._vosk.KaldiRecognizer(self._model, RATE, phrases)
        except Exception as e:
            raise DeviceError(f"vosk rejected the grammar of {grammar!r}: {e}") from e
        recognizer.SetWords(True)
        return recognizer


def _words(result: str) -> list[dict[str, Any]]:
    return list(json.loads(result).get("result", []))


def _outcome(grammar: QuestionGrammar, results: list[str], after: float) -> Recognition:
    """A recognition from vosk's JSON results."""
    words = [w for r in results for w in _words(r)]
    known = [w for w in words if w.get("word") != "[unk]"]
    if not words:
        return Recognition(Kind.SILENCE, after=round(after, 3))
    text = " ".join(str(w["word"]) for w in known)
    confidence = float(np.mean([float(w.get("conf", 0.0)) for w in words]))
    if not known:  # only [unk]: speech outside the grammar
        return Recognition(Kind.UNRECOGNISED, None, "", round(confidence, 3), round(after, 3))
    return grammar.recognition(text, confidence, after=after, exact=len(known) == len(words))


def _guess_language(name: str) -> str | None:
    found = re.search(r"(?:^|-)(en|es|fr)(?:-|$)", name.lower())
    return found.group(1) if found else None
