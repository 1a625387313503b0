"""A question's grammar: what the patient may say in answer, and what it means.

A :class:`QuestionGrammar` holds what the patient may say to one item: its
options (option *i*, 1-based, answers ``value=i``), the options' numbers
("two", "option two", "dos", "deux"...) and the commands of the session's
language (repeat, help, "I don't know"). Backends compile it (JSGF for
pocketsphinx, a phrase list for vosk) and the grammar maps what they heard
back to a :class:`Recognition`.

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
from dataclasses import dataclass
from enum import StrEnum
from typing import Callable, Iterable, Mapping, Sequence

from hal.asr.phrases import (COMMAND_PHRASES, COMMANDS, LANGUAGES, NUMBER_PREFIXES, NUMBERS,
                             ORDINAL_FORMS, ORDINALS)
from hal.base import HALError

__all__ = ["GrammarError", "Kind", "QuestionGrammar", "Recognition", "normalize"]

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
        return recognition_of(self.interpret(text, confidence, exact=exact), text, confidence, after)


def recognition_of(rec: Recognition | None, text: str, confidence: float, after: float) -> Recognition:
    """``rec`` (a grammar's interpretation of ``text``) as a recognition: unrecognised or
    silence when there is none; ``after`` copied in."""
    if rec is None:
        heard = normalize(text)
        rec = (Recognition(Kind.UNRECOGNISED, None, heard, round(float(confidence), 3))
               if heard else Recognition(Kind.SILENCE))
    if after:
        rec = Recognition(rec.kind, rec.value, rec.text, rec.confidence, round(after, 3))
    return rec
