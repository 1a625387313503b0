"""pocketsphinx 5: offline, grammar-constrained recognition with its en-US model.

Each question's grammar becomes a JSGF search (compiled once, then reused).
Audio is brought to 16 kHz mono, checked for speech by energy (too little is
``silence``), padded with 0.3 s of the recording's own background (its
quietest frames' level: a noisy recording padded with digital silence starts
with a step the decoder hears as a "p") and dithered: the acoustic model's
normalization breaks down on digital silence, which synthesized speech
(espeak-ng) is full of, and short words are then misheard.

The dictionary is CMUdict plus :data:`hal.asr.lexicon.PRONUNCIATIONS` (and
the ``words`` option): words it lacks, and variants of how a speaker says a
word it has.

A JSGF search always finds *some* path through the grammar: speech outside
it ("what is the weather like today") often comes out as one of its phrases
("one"), padded with long "silences". So the confidence is the *coverage*:
the time the recognized words take over the time the recording is loud
(about 1.0 for a phrase of the grammar); below ``min_coverage`` the result
is unrecognised. It catches long out-of-grammar speech, not a short word
that sounds like a phrase ("yes" heard as "two"). The search may also end
inside a phrase (no final state reached: "banana" heard as "say that" of
"say that again"): for an option question, the only out-of-grammar
rejection pocketsphinx has, and such a result is unrecognised. An open
question (:class:`~hal.asr.open_grammar.OpenGrammar`) is not a closed choice:
there the best whole sentence of the lattice's n-best is taken ("Spain",
not the "say" of "say that again"), and a word outside its vocabulary may
be heard as the model's speech filler (``+SPN+``) rather than as a phrase.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from itertools import islice
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from hal.asr.audio import open_microphone, read_wav, speech_seconds
from hal.asr.base import ASR
from hal.asr.grammar import Kind, QuestionGrammar, Recognition
from hal.asr.lexicon import PRONUNCIATIONS
from hal.asr.open_grammar import OpenGrammar
from hal.base import BackendUnavailable, DeviceError
from hal.capabilities import WavRecognizer
from hal.clock import Clock

__all__ = ["PocketSphinxASR"]

RATE = 16000
_PAD = 0.3  # seconds of background around a recording
_DITHER = 20.0  # noise std in 16-bit units (about -64 dBFS)
_FLOOR_FRAME = 0.03  # seconds a frame, to find the recording's background level
_SEARCHES = 32  # compiled grammars kept
_NBEST = 50  # n-best entries looked through for an open question's whole sentence
_GARBAGE = "speech_filler_"  # the dictionary word for any speech: the model's +SPN+ filler


class PocketSphinxASR(ASR):
    """Grammar-constrained recognition with pocketsphinx's bundled en-US model.

    Options:
        lang: the model's language; only "en" unless ``hmm`` and ``dict``
            point to another CMU Sphinx model.
        hmm, dict: acoustic model directory and pronunciation dictionary.
        words: pronunciations to add, ``{word: "PH O N E S"}`` or a list of them,
            in the model's phone set: a word the dictionary lacks, or variants
            of one it has. With the bundled model, :data:`hal.asr.lexicon.PRONUNCIATIONS`
            are added first.
        silence_db: frames quieter than this (dBFS RMS) are not speech.
        min_speech: seconds of speech below which a recording is silence.
        min_coverage: share of the loud time the words must cover (0 disables).
        max_speech: seconds an utterance may last once started (``listen``).

    Raises:
        BackendUnavailable: pocketsphinx is not installed, or no model for ``lang``.
    """

    capabilities = ASR.capabilities + (WavRecognizer,)
    supports = frozenset({"wav", "listen", "grammar"})

    def __init__(self, *, clock: Clock | None = None, emit: Any = None, lang: str = "en",
                 hmm: str | None = None, dict: str | None = None, silence_db: float = -40.0,
                 min_speech: float = 0.1, min_coverage: float = 0.6,
                 max_speech: float = 10.0,
                 words: Mapping[str, str | Sequence[str]] | None = None, **options: Any) -> None:
        super().__init__(clock=clock, emit=emit, **options)
        try:  # when a recogniser is made, not when its class is looked up (its capabilities...)
            import pocketsphinx
        except ImportError as e:
            raise BackendUnavailable("asr backend 'pocketsphinx' needs pocketsphinx: "
                                     "pip install pocketsphinx") from e
        lang = lang.split("-")[0].lower()
        if lang != "en" and (hmm is None or dict is None):
            raise BackendUnavailable(
                f"pocketsphinx ships only an en-US model: for {lang!r} download a CMU Sphinx "
                f"acoustic model and dictionary and set hmm and dict, or use the vosk backend")
        self.languages = frozenset({lang})
        self.silence_db = float(silence_db)
        self.min_speech = float(min_speech)
        self.min_coverage = float(min_coverage)
        self.max_speech = float(max_speech)
        self._ps = pocketsphinx
        try:
            # Batch CMN (the mean over each whole utterance, which is always
            # at hand): results depend on the recording alone, not on what
            # was decoded before.
            self._decoder = pocketsphinx.Decoder(
                hmm=hmm or pocketsphinx.get_model_path("en-us/en-us"),
                dict=dict or pocketsphinx.get_model_path("en-us/cmudict-en-us.dict"),
                lm=None, samprate=RATE, cmn="batch", loglevel="FATAL")
        except (RuntimeError, ValueError) as e:
            raise BackendUnavailable(f"pocketsphinx could not load its model "
                                     f"(hmm={hmm}, dict={dict}): {e}") from e
        if hmm is None:
            self._add_words(PRONUNCIATIONS.get(lang, {}))
        self._add_words(words or {})
        self._garbage: str | None = _GARBAGE
        try:  # a model without the +SPN+ filler phone: open questions have no garbage word
            self._decoder.add_word(_GARBAGE, "+SPN+", False)
        except RuntimeError:
            self._garbage = None
        self._searches: OrderedDict[str, str] = OrderedDict()  # jsgf -> search name
        self._count = 0
        self._lock = threading.Lock()  # one utterance at a time per decoder

    def knows(self, word: str) -> bool:
        """Whether the pronunciation dictionary has ``word``."""
        return self._decoder.lookup_word(word) is not None

    def _add_words(self, words: Mapping[str, str | Sequence[str]]) -> None:
        """Add each word's pronunciations the dictionary does not have yet (the
        first as the word, if it is new; then as its variants ``word(2)``...).

        Raises:
            ValueError: a pronunciation with a phone the model does not have.
        """
        d = self._decoder
        for word, phones in words.items():
            word = word.lower()
            known = []
            name = word
            while d.lookup_word(name) is not None:
                known.append(" ".join(d.lookup_word(name).split()))
                name = f"{word}({len(known) + 1})"
            for pron in [phones] if isinstance(phones, str) else list(phones):
                pron = " ".join(str(pron).upper().split())
                if pron in known:
                    continue
                try:
                    d.add_word(name, pron, False)
                except RuntimeError as e:
                    raise ValueError(f"pocketsphinx cannot add {word!r} as {pron!r}: a phone "
                                     f"its model does not have?") from e
                known.append(pron)
                name = f"{word}({len(known) + 1})"

    # -- hooks ---------------------------------------------------------------

    def _recognize_wav(self, path: Path, grammar: QuestionGrammar) -> Recognition:
        samples = read_wav(path, RATE)
        seconds = len(samples) / RATE
        loud = speech_seconds(samples, RATE, self.silence_db)
        if loud < self.min_speech:
            return Recognition(Kind.SILENCE, after=round(seconds, 3))
        with self._lock:
            self._activate(grammar)
            text, spoken = self._decode(_condition(samples), grammar)
        return self._outcome(grammar, text, spoken / loud, seconds)

    def _listen(self, grammar: QuestionGrammar, timeout: float) -> Recognition:
        endpointer = self._ps.Endpointer(sample_rate=RATE)
        block = endpointer.frame_bytes // 2
        stream = open_microphone(RATE, block)
        start = time.monotonic()
        heard = bytearray()
        with self._lock, stream:
            self._activate(grammar)
            while True:
                buf, _ = stream.read(block)
                speech = endpointer.process(bytes(buf))
                elapsed = time.monotonic() - start
                if speech is not None:
                    heard += speech
                    if not endpointer.in_speech:  # the utterance has ended
                        break
                if not heard and elapsed >= timeout:
                    return Recognition(Kind.SILENCE, after=round(elapsed, 3))
                if heard and elapsed >= timeout + self.max_speech:
                    break
            samples = np.frombuffer(bytes(heard), dtype=np.int16)
            loud = max(speech_seconds(samples, RATE, self.silence_db), 1e-3)
            text, spoken = self._decode(_condition(samples), grammar)
        return self._outcome(grammar, text, spoken / loud, time.monotonic() - start)

    # -- decoding ------------------------------------------------------------

    def _activate(self, grammar: QuestionGrammar | OpenGrammar) -> None:
        """Make the grammar's JSGF search current (compiled on first use)."""
        jsgf = (grammar.to_jsgf(vocabulary=self.knows, garbage=self._garbage)
                if isinstance(grammar, OpenGrammar) else grammar.to_jsgf(vocabulary=self.knows))
        name = self._searches.get(jsgf)
        if name is None:
            self._count += 1
            name = f"q{self._count}"
            try:
                self._decoder.add_jsgf_string(name, jsgf)
            except (ValueError, RuntimeError) as e:
                raise DeviceError(f"pocketsphinx rejected the grammar of {grammar!r}: {e}"
                                  ) from e
            self._searches[jsgf] = name
            if len(self._searches) > _SEARCHES:
                _, old = self._searches.popitem(last=False)
                self._decoder.remove_search(old)
        else:
            self._searches.move_to_end(jsgf)
        self._decoder.activate_search(name)

    def _decode(self, samples: np.ndarray, grammar: QuestionGrammar | OpenGrammar
                ) -> tuple[str, float]:
        """The hypothesis (garbage words taken out) and the seconds its words (not
        fillers) take; for an open question, the best whole sentence."""
        d = self._decoder
        try:
            d.start_utt()
            d.process_raw(samples.tobytes(), full_utt=True)
            d.end_utt()
        except RuntimeError as e:
            raise DeviceError(f"pocketsphinx failed to decode: {e}") from e
        hyp = d.hyp()
        if hyp is None or not hyp.hypstr.strip():
            return "", 0.0
        frames = sum(seg.end_frame - seg.start_frame + 1 for seg in (d.seg() or ())
                     if not seg.word.startswith(("<", "[", "+")))
        text = self._words(hyp.hypstr)
        if isinstance(grammar, OpenGrammar) and not grammar.is_sentence(text, self.knows):
            # The n-best has no segmentation: the best path's time stands for the
            # sentence's (both explain the same speech).
            text = next((t for t in (self._words(h.hypstr) for h in islice(d.nbest(), _NBEST))
                         if grammar.is_sentence(t, self.knows)), text)
        return text, frames / 100.0  # 100 frames per second

    def _words(self, hypothesis: str) -> str:
        return " ".join(w for w in hypothesis.split() if w != self._garbage)

    def _outcome(self, grammar: QuestionGrammar, text: str, coverage: float,
                 after: float) -> Recognition:
        """No hypothesis, or words that explain too little of the speech, is
        speech the grammar cannot match: unrecognised (silence is decided
        before, by energy)."""
        confidence = round(min(1.0, coverage), 3)
        if not text or coverage < self.min_coverage:
            return Recognition(Kind.UNRECOGNISED, None, text, confidence, round(after, 3))
        return grammar.recognition(text, confidence, after=after, exact=True)


def _condition(samples: np.ndarray) -> np.ndarray:
    """Pad with the recording's background and add a faint, reproducible noise floor.

    The background is noise at the level of the recording's quietest frames
    (its 10th percentile): nothing for a clean recording, the room's noise
    for a noisy one, so the padding does not start or end with a step.
    """
    x = np.asarray(samples, dtype=np.float64)
    n = int(_FLOOR_FRAME * RATE)
    count = len(x) // n
    floor = (float(np.percentile(np.sqrt(np.mean(x[:count * n].reshape(count, n) ** 2, axis=1)),
                                 10)) if count else 0.0)
    rng = np.random.default_rng(0)
    pad = int(_PAD * RATE)
    x = np.concatenate([rng.normal(0.0, 1.0, pad) * floor, x, rng.normal(0.0, 1.0, pad) * floor])
    x += rng.normal(0.0, _DITHER, len(x))
    return np.clip(np.round(x), -32768, 32767).astype(np.int16)
