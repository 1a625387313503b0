"""Speech recognition, one grammar per question (as CLARC did).

A :class:`QuestionGrammar` holds what the patient may say to one item: its
options (option *i*, 1-based, answers ``value=i``), the options' numbers
("two", "option two", "dos", "deux"...) and the commands of the session's
language (repeat, help, "I don't know"). Backends compile it (JSGF for
pocketsphinx, a phrase list for vosk) and the grammar maps what they heard
back to a :class:`Recognition`.

Every :class:`ASR` reports the outcome as one event: ``answer(value=...,
text=..., confidence=...)``, ``command(name=...)``, ``unrecognised(text=...)``
or ``silence()``.

>>> g = QuestionGrammar(["Unable", "Needs help cutting, spreading butter, etc.",
...                      "Independent"])
>>> g.interpret("needs help cutting")
Recognition(kind=<Kind.ANSWER: 'answer'>, value=2, text='needs help cutting', confidence=1.0, after=0.0)
>>> g.interpret("Say that again?").value
'repeat'
>>> g.interpret("banana") is None
True
"""

from __future__ import annotations

import re
import unicodedata
import wave
from dataclasses import dataclass
from enum import StrEnum
from math import gcd
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from hal.base import BackendUnavailable, Device, DeviceError, HALError
from hal.tts import is_virtual

__all__ = ["ASR", "GrammarError", "Kind", "QuestionGrammar", "Recognition", "normalize",
           "read_wav", "speech_seconds"]

LANGUAGES = ("en", "es", "fr")
COMMANDS = ("repeat", "help", "dont_know")

#: What a patient says to ask for a command, per language (extend per grammar
#: with ``QuestionGrammar(commands=...)``).
COMMAND_PHRASES: Mapping[str, Mapping[str, tuple[str, ...]]] = {
    # Few and distinct: every phrase is a path the decoder can take, and
    # phrases sharing a start ("repeat" / "repeat the question") invite
    # partial hypotheses.
    "en": {
        "repeat": ("repeat", "repeat please", "say that again", "pardon"),
        "help": ("help", "help me", "i need help", "i don't understand"),
        "dont_know": ("i don't know", "don't know", "not sure", "no idea"),
    },
    "es": {
        "repeat": ("repite", "repita", "repita por favor", "otra vez", "cómo", "perdón"),
        "help": ("ayuda", "ayúdeme", "necesito ayuda", "no entiendo"),
        "dont_know": ("no sé", "no lo sé", "ni idea", "no estoy seguro", "no estoy segura"),
    },
    "fr": {
        "repeat": ("répétez", "répétez s'il vous plaît", "encore une fois", "pardon",
                   "comment"),
        "help": ("aide", "aidez moi", "à l'aide", "j'ai besoin d'aide", "je ne comprends pas"),
        "dont_know": ("je ne sais pas", "je sais pas", "aucune idée", "pas sûr", "pas sûre"),
    },
}

#: Spoken option numbers: cardinals (with their variants) and ordinals.
NUMBERS: Mapping[str, tuple[tuple[str, ...], ...]] = {
    "en": (("one",), ("two",), ("three",), ("four",), ("five",), ("six",), ("seven",),
           ("eight",), ("nine",), ("ten",)),
    "es": (("uno", "una"), ("dos",), ("tres",), ("cuatro",), ("cinco",), ("seis",),
           ("siete",), ("ocho",), ("nueve",), ("diez",)),
    "fr": (("un", "une"), ("deux",), ("trois",), ("quatre",), ("cinq",), ("six",),
           ("sept",), ("huit",), ("neuf",), ("dix",)),
}
ORDINALS: Mapping[str, tuple[tuple[str, ...], ...]] = {
    "en": (("first",), ("second",), ("third",), ("fourth",), ("fifth",)),
    "es": (("primera", "primero"), ("segunda", "segundo"), ("tercera", "tercero"),
           ("cuarta", "cuarto"), ("quinta", "quinto")),
    "fr": (("première", "premier"), ("deuxième", "second"), ("troisième",), ("quatrième",),
           ("cinquième",)),
}
#: Words said before a number: "option two", "la dos", "numéro deux".
NUMBER_PREFIXES: Mapping[str, tuple[str, ...]] = {
    "en": ("", "option", "number"),
    "es": ("", "la", "el", "opción", "número"),
    "fr": ("", "option", "numéro"),
}
ORDINAL_FORMS: Mapping[str, tuple[str, ...]] = {
    "en": ("{}", "the {}", "the {} one"),
    "es": ("{}", "la {}", "el {}"),
    "fr": ("{}", "la {}", "le {}"),
}
_ABBREVIATIONS = frozenset({"etc"})


class GrammarError(HALError, ValueError):
    """A question grammar cannot be built (no options, unknown language...)."""


class Kind(StrEnum):
    """What a recognition turned out to be."""

    ANSWER = "answer"
    """The patient chose an option; ``value`` is its number (1-based)."""
    COMMAND = "command"
    """A request: ``value`` is "repeat", "help" or "dont_know"."""
    UNRECOGNISED = "unrecognised"
    """Speech that is not in the question's grammar."""
    SILENCE = "silence"
    """Nothing was said before the timeout (or the audio holds no speech)."""


@dataclass(frozen=True)
class Recognition:
    """The outcome of one recognition.

    Attributes:
        kind: answer, command, unrecognised or silence.
        value: the option number (answer), the command name (command), else None.
        text: the words heard, normalized (lowercase, no punctuation).
        confidence: 0.0-1.0, as the backend estimates it.
        after: seconds from the start of listening to the outcome (for a
            virtual clock: when the runtime should deliver it).
    """

    kind: Kind
    value: int | str | None = None
    text: str = ""
    confidence: float = 0.0
    after: float = 0.0


def normalize(text: str) -> str:
    """Lowercase words, single spaces, no punctuation (apostrophes inside words kept).

    >>> normalize("  Needs help cutting, spreading butter, etc.")
    'needs help cutting spreading butter etc'
    >>> normalize("Aidez-moi ! J’ai besoin d’aide.")
    "aidez moi j'ai besoin d'aide"
    """
    text = unicodedata.normalize("NFC", text).lower().replace("’", "'").replace("`", "'")
    return " ".join(re.findall(r"[^\W_]+(?:'[^\W_]+)*", text))


def _key(text: str) -> str:
    """What phrases are compared by: normalized, without accents or apostrophes."""
    plain = unicodedata.normalize("NFKD", normalize(text))
    return "".join(c for c in plain if not unicodedata.combining(c)).replace("'", "")


def _wordings(text: str) -> list[str]:
    """An option's text and its short form: the words before the first , ; : ( or /."""
    def clean(t: str) -> str:
        return " ".join(w for w in normalize(t).split() if w not in _ABBREVIATIONS)

    full = clean(text)
    first = clean(re.split(r"[,;:(/]", text, maxsplit=1)[0])
    return [full] + ([first] if first and first != full else [])


class QuestionGrammar:
    """What can be said in answer to one question.

    Args:
        options: the item's options in order; each is its text, or a list of
            wordings (the first is its text). Option *i* (1-based) answers
            ``value=i``. A short form is derived from each text (the words
            before the first comma or parenthesis: "needs help cutting").
        lang: the session's language: "en", "es" or "fr".
        numbers: accept option numbers ("two", "option two", "dos", "deux").
        ordinals: also accept "the second", "la segunda"... (off by default:
            with espeak and pocketsphinx "first" is heard as "third").
        commands: extra wordings per command, added to the language's own.

    A phrase two options share is dropped (it would not tell them apart); a
    command phrase that is also an option's wording belongs to the option.

    Raises:
        GrammarError: unknown language or command, or options given as one text.
    """

    def __init__(self, options: Sequence[str | Sequence[str]], lang: str = "en", *,
                 numbers: bool = True, ordinals: bool = False,
                 commands: Mapping[str, Iterable[str]] | None = None) -> None:
        if isinstance(options, str):
            raise GrammarError(f"options is a list of option texts, not one text: {options!r}")
        lang = lang.split("-")[0].split("_")[0].lower()
        if lang not in LANGUAGES:
            raise GrammarError(f"no grammar wordings for language {lang!r} "
                               f"(known: {', '.join(LANGUAGES)})")
        unknown = set(commands or {}) - set(COMMANDS)
        if unknown:
            raise GrammarError(f"unknown command(s) {sorted(unknown)} (known: {COMMANDS})")
        self.lang = lang
        self.options: tuple[str, ...] = tuple(
            o if isinstance(o, str) else next(iter(o), "") for o in options)
        self.dropped: list[str] = []  # ambiguous phrases left out, for diagnostics
        self._table: dict[str, tuple[Kind, int | str, str]] = {}
        self._ambiguous: set[str] = set()

        claims: dict[str, set[int]] = {}
        spoken: dict[str, str] = {}
        for i, option in enumerate(options, start=1):
            texts = [option] if isinstance(option, str) else list(option)
            for text in texts:
                for phrase in _wordings(text):
                    if phrase:
                        claims.setdefault(_key(phrase), set()).add(i)
                        spoken.setdefault(_key(phrase), phrase)
        for key, owners in claims.items():
            if len(owners) == 1:
                self._table[key] = (Kind.ANSWER, owners.pop(), spoken[key])
            else:
                self.dropped.append(spoken[key])
                self._ambiguous.add(key)
        if numbers:
            for phrase, i in self._number_phrases(len(self.options), ordinals):
                self._table.setdefault(_key(phrase), (Kind.ANSWER, i, phrase))
        for name in COMMANDS:
            for phrase in (*COMMAND_PHRASES[lang][name], *(commands or {}).get(name, ())):
                phrase = normalize(phrase)
                if phrase:
                    self._table.setdefault(_key(phrase), (Kind.COMMAND, name, phrase))

    def _number_phrases(self, n: int, ordinals: bool) -> Iterable[tuple[str, int]]:
        lang = self.lang
        for i, words in enumerate(NUMBERS[lang][:n], start=1):
            for word in words:
                for prefix in NUMBER_PREFIXES[lang]:
                    yield f"{prefix} {word}".strip(), i
        for i, words in enumerate(ORDINALS[lang][:n] if ordinals else (), start=1):
            for word in words:
                for form in ORDINAL_FORMS[lang]:
                    yield form.format(word), i

    def __repr__(self) -> str:
        return f"QuestionGrammar({list(self.options)!r}, lang={self.lang!r})"

    def option_text(self, value: int) -> str:
        """The text of option ``value`` (1-based), normalized.

        Raises:
            GrammarError: no such option.
        """
        if not 1 <= value <= len(self.options):
            raise GrammarError(f"option {value} does not exist (the question has "
                               f"{len(self.options)})")
        return normalize(self.options[value - 1])

    def phrases(self) -> list[str]:
        """Every phrase of the grammar (options, numbers, commands), e.g. for vosk."""
        return [phrase for _, _, phrase in self._table.values()]

    def to_jsgf(self, vocabulary: Callable[[str], bool] | None = None) -> str:
        """The grammar as JSGF (lowercase words, no punctuation).

        Args:
            vocabulary: whether the recognizer knows a word; phrases with an
                unknown word are left out (pocketsphinx cannot use them).

        Raises:
            GrammarError: no phrase is left.
        """
        phrases = [p for p in self.phrases()
                   if vocabulary is None or all(vocabulary(w) for w in p.split())]
        if not phrases:
            raise GrammarError(f"no phrase of {self!r} can be recognized (unknown words)")
        body = "\n    | ".join(phrases)
        return f"#JSGF V1.0;\n\ngrammar question;\n\npublic <utterance> =\n      {body};\n"

    def interpret(self, text: str, confidence: float = 1.0, *,
                  exact: bool = False) -> Recognition | None:
        """What recognized ``text`` means here, or None if it is not in the grammar.

        A phrase of the grammar gives ``confidence``. Unless ``exact`` (for
        recognizers that only output the grammar's phrases, where anything
        else is a partial hypothesis), a phrase inside a longer text ("I think
        two") gives ``confidence`` scaled by the share of words it covers, if
        no other phrase as long means something else.
        """
        key = _key(text)
        if not key:
            return None
        heard = normalize(text)
        hit = self._table.get(key)
        if hit is not None:
            return Recognition(hit[0], hit[1], heard, round(float(confidence), 3))
        if exact or key in self._ambiguous:
            return None
        words = key.split()
        for n in range(len(words) - 1, 0, -1):
            windows = [" ".join(words[i:i + n]) for i in range(len(words) - n + 1)]
            if self._ambiguous.intersection(windows):
                return None  # says something two options share
            found = {self._table[k][:2] for k in windows if k in self._table}
            if len(found) == 1:
                kind, value = found.pop()
                return Recognition(kind, value, heard,
                                   round(float(confidence) * n / len(words), 3))
            if found:
                return None  # two meanings as long as each other: ambiguous
        return None

    def recognition(self, text: str, confidence: float = 1.0, after: float = 0.0, *,
                    exact: bool = False) -> Recognition:
        """Like :meth:`interpret`, but never None: silence (no words) or
        unrecognised instead; ``after`` is copied into the result."""
        rec = self.interpret(text, confidence, exact=exact)
        if rec is None:
            heard = normalize(text)
            rec = (Recognition(Kind.UNRECOGNISED, None, heard, round(float(confidence), 3))
                   if heard else Recognition(Kind.SILENCE))
        if after:
            rec = Recognition(rec.kind, rec.value, rec.text, rec.confidence, round(after, 3))
        return rec


class ASR(Device):
    """A speech recognizer constrained by one :class:`QuestionGrammar` at a time.

    Backends override ``_recognize_wav`` and ``_listen``; the public methods
    check the grammar's language and emit the outcome.
    """

    role = "asr"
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

        The event is stamped with when it is heard. On a virtual clock that
        is ``rec.after`` seconds from now (``listen`` returned at once: a
        scripted patient answers later); on a real clock ``listen`` has
        already taken that time, so it is now.
        """
        t = self.clock.now() + (float(rec.after or 0.0) if is_virtual(self.clock) else 0.0)
        if rec.kind is Kind.ANSWER:
            self.emit_at(t, "answer", value=rec.value, text=rec.text, confidence=rec.confidence)
        elif rec.kind is Kind.COMMAND:
            self.emit_at(t, "command", name=rec.value)
        elif rec.kind is Kind.UNRECOGNISED:
            self.emit_at(t, "unrecognised", text=rec.text)
        else:
            self.emit_at(t, "silence")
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


# -- audio helpers shared by the backends ---------------------------------------

def read_wav(path: str | Path, rate: int = 16000) -> np.ndarray:
    """A WAV file's samples as mono int16 at ``rate`` Hz.

    Raises:
        DeviceError: missing, unreadable or not 16-bit PCM.
    """
    try:
        with wave.open(str(path), "rb") as w:
            width, channels, src = w.getsampwidth(), w.getnchannels(), w.getframerate()
            data = w.readframes(w.getnframes())
    except (OSError, EOFError, wave.Error) as e:
        raise DeviceError(f"cannot read WAV {path}: {e}") from e
    if width != 2:
        raise DeviceError(f"{path}: {8 * width}-bit audio; the recognizers read 16-bit PCM")
    samples = np.frombuffer(data, dtype="<i2").astype(np.float64)
    if channels > 1:
        samples = samples.reshape(-1, channels).mean(axis=1)
    samples = resample(samples, src, rate)
    return np.clip(np.round(samples), -32768, 32767).astype(np.int16)


def resample(samples: np.ndarray, src: int, dst: int) -> np.ndarray:
    """Change the sampling rate: polyphase filtering (scipy), else linear interpolation."""
    if src == dst or len(samples) == 0:
        return samples
    try:
        from scipy.signal import resample_poly
    except ImportError:
        n = int(round(len(samples) * dst / src))
        return np.interp(np.arange(n) * (src / dst), np.arange(len(samples)), samples)
    g = gcd(src, dst)
    return resample_poly(samples, dst // g, src // g)


def speech_seconds(samples: np.ndarray, rate: int = 16000, threshold_db: float = -40.0,
                   frame: float = 0.03) -> float:
    """Seconds of frames louder than ``threshold_db`` dBFS (RMS): 0 means silence."""
    n = max(1, int(rate * frame))
    count = len(samples) // n
    if count == 0:
        return 0.0
    frames = samples[: count * n].astype(np.float64).reshape(count, n) / 32768.0
    rms = np.sqrt(np.mean(frames ** 2, axis=1))
    loud = rms > 10 ** (threshold_db / 20)
    return float(np.count_nonzero(loud)) * n / rate


def open_microphone(rate: int, blocksize: int) -> Any:
    """A sounddevice input stream (16-bit mono), or DeviceError saying why not."""
    try:
        import sounddevice as sd
    except (ImportError, OSError) as e:  # OSError: the PortAudio library is missing
        raise DeviceError(f"no microphone: {e} (pip install sounddevice; "
                          f"apt install libportaudio2)") from e
    try:
        sd.check_input_settings(samplerate=rate, channels=1, dtype="int16")
        return sd.RawInputStream(samplerate=rate, blocksize=blocksize, channels=1,
                                 dtype="int16")
    except Exception as e:  # PortAudioError, ValueError: no input device
        raise DeviceError(f"no microphone: no audio input device ({e})") from e
