"""An open question's grammar: the answers are not read out, the patient says them.

An :class:`OpenGrammar` holds a vocabulary of phrases (the weekdays, the
words to remember, the numbers 0-100 for serial sevens...) and the commands
of the session's language. The patient may say any sequence of its phrases,
with other words around them ("I think it is Monday"); what was heard is the
sequence of the phrases found (1-based indices into the vocabulary, longest
phrase first), which the protocol scores. Nothing is matched to an option
number: there are no options to pick from. "I don't know" is an answer
here, one with no phrase in it (it scores nothing); "help" and "repeat"
are requests, as for any question.

>>> g = OpenGrammar(["ninety", "ninety three", "eighty six"], lang="en")
>>> g.interpret("ninety three, eighty six").value
[2, 3]
>>> g.interpret("I don't know").value, g.interpret("say that again").value
([], 'repeat')
>>> g.interpret("banana") is None
True
"""

from __future__ import annotations

from typing import Callable, Sequence

from hal.asr.grammar import GrammarError, Kind, Recognition, _key, normalize, recognition_of
from hal.asr.phrases import COMMAND_PHRASES, COMMANDS, LANGUAGES, LINK_WORDS

__all__ = ["OpenGrammar"]


class OpenGrammar:
    """What can be said to an open question: any sequence of ``vocabulary``'s phrases, or a command.

    Raises:
        GrammarError: no vocabulary, or an unknown language.
    """

    open = True

    def __init__(self, vocabulary: Sequence[str], lang: str = "en") -> None:
        if isinstance(vocabulary, str) or not vocabulary:
            raise GrammarError(f"an open question needs a list of phrases, not {vocabulary!r}")
        lang = lang.split("-")[0].split("_")[0].lower()
        if lang not in LANGUAGES:
            raise GrammarError(f"no grammar wordings for language {lang!r} (known: {', '.join(LANGUAGES)})")
        self.lang = lang
        self.options: tuple[str, ...] = tuple(str(v) for v in vocabulary)
        self._phrases: dict[str, int] = {}  # key -> index (1-based); the first wins
        for i, phrase in enumerate(self.options, start=1):
            if _key(phrase):
                self._phrases.setdefault(_key(phrase), i)
        self._longest = max(len(k.split()) for k in self._phrases)
        self._commands = {_key(p): name for name in COMMANDS for p in COMMAND_PHRASES[lang][name]}

    def __repr__(self) -> str:
        return f"OpenGrammar({list(self.options)!r}, lang={self.lang!r})"

    def option_text(self, value: int) -> str:
        if not 1 <= value <= len(self.options):
            raise GrammarError(f"phrase {value} does not exist (the vocabulary has {len(self.options)})")
        return normalize(self.options[value - 1])

    def phrases(self) -> list[str]:
        """Every phrase (vocabulary and commands), e.g. for vosk."""
        return [normalize(p) for p in self.options if normalize(p)] + \
            [normalize(p) for name in COMMANDS for p in COMMAND_PHRASES[self.lang][name]]

    def to_jsgf(self, vocabulary: Callable[[str], bool] | None = None,
                garbage: str | None = None) -> str:
        """JSGF: a command, or one or more of the vocabulary's phrases, each after any
        number of the language's link words ("key and river").

        Args:
            vocabulary: whether the recognizer knows a word; phrases with an
                unknown word are left out.
            garbage: a word of the recognizer's that stands for any speech
                (pocketsphinx: a word made of its "+SPN+" filler phone), allowed where a
                link word is, so a word outside the vocabulary ("a pen and a
                watch") is not forced onto a phrase ("pencil").
        """
        words = self._sentence_words(vocabulary)
        if not words:
            raise GrammarError(f"no phrase of {self!r} can be recognized (unknown words)")
        commands = sorted({normalize(p) for name in COMMANDS for p in COMMAND_PHRASES[self.lang][name]
                           if self._known(normalize(p), vocabulary)})
        links = self._links(vocabulary) + ([garbage] if garbage else [])
        answer = ("<link>* <phrase> ( <link>* <phrase> )*" if links else "<phrase>+")
        return ("#JSGF V1.0;\n\ngrammar question;\n\npublic <utterance> = <answer>"
                + (" | <command>" if commands else "") + ";\n"
                + f"<answer> = {answer};\n"
                + "<phrase> = " + " | ".join(words) + ";\n"
                + ("<link> = " + " | ".join(links) + ";\n" if links else "")
                + ("<command> = " + " | ".join(commands) + ";\n" if commands else ""))

    def is_sentence(self, text: str, vocabulary: Callable[[str], bool] | None = None) -> bool:
        """Whether ``text`` is a whole sentence of :meth:`to_jsgf` (garbage words taken
        out): a command, or link words and phrases ending with a phrase. A decoder's
        best path can stop inside a phrase ("say" of "say that again"), which no one
        can have said.

        >>> g = OpenGrammar(["key", "bread", "river"])
        >>> g.is_sentence("key and river"), g.is_sentence("key and"), g.is_sentence("say")
        (True, False, False)
        """
        words = normalize(text).split()
        if not words:
            return False
        if " ".join(words) in {normalize(p) for name in COMMANDS
                               for p in COMMAND_PHRASES[self.lang][name]}:
            return True
        phrases = set(self._sentence_words(vocabulary))
        links = set(self._links(vocabulary))
        longest = max(len(p.split()) for p in phrases)
        ends = [True] + [False] * len(words)  # ends[i]: words[:i] ends after a phrase (or is empty)
        starts = [True] + [False] * len(words)  # starts[i]: a phrase may start at i
        for i in range(len(words)):
            if not starts[i]:
                continue
            if words[i] in links:
                starts[i + 1] = True
            for j in range(i + 1, min(len(words), i + longest) + 1):
                if " ".join(words[i:j]) in phrases:
                    ends[j] = starts[j] = True
        return ends[-1]

    def _sentence_words(self, vocabulary: Callable[[str], bool] | None) -> list[str]:
        return sorted({normalize(p) for p in self.options if self._known(normalize(p), vocabulary)})

    def _links(self, vocabulary: Callable[[str], bool] | None) -> list[str]:
        """The language's link words the vocabulary does not use itself ("and" is part of
        "two thousand and twenty six": the year's grammar stays as it was)."""
        used = {w for p in self._sentence_words(vocabulary) for w in p.split()}
        return [w for w in LINK_WORDS[self.lang] if w not in used and self._known(w, vocabulary)]

    @staticmethod
    def _known(phrase: str, vocabulary: Callable[[str], bool] | None) -> bool:
        return bool(phrase) and (vocabulary is None or all(vocabulary(w) for w in phrase.split()))

    def interpret(self, text: str, confidence: float = 1.0, *, exact: bool = False) -> Recognition | None:
        """The phrases found in ``text`` (``value``: their indices, in the order said), a
        command said alone, or None when no phrase is there."""
        key = _key(text)
        if not key:
            return None
        heard = normalize(text)
        if key in self._commands:
            if self._commands[key] == "dont_know":  # an answer, and a wrong one
                return Recognition(Kind.ANSWER, [], heard, round(float(confidence), 3))
            return Recognition(Kind.COMMAND, self._commands[key], heard, round(float(confidence), 3))
        words = key.split()
        found: list[int] = []
        covered = 0
        i = 0
        while i < len(words):
            for n in range(min(self._longest, len(words) - i), 0, -1):
                hit = self._phrases.get(" ".join(words[i:i + n]))
                if hit is not None:
                    found.append(hit)
                    covered += n
                    i += n
                    break
            else:
                i += 1  # a word around the answer ("it is", "I think")
        if not found:
            return None
        share = 1.0 if exact else covered / len(words)
        return Recognition(Kind.ANSWER, found, heard, round(float(confidence) * max(share, 0.5), 3))

    def recognition(self, text: str, confidence: float = 1.0, after: float = 0.0, *,
                    exact: bool = False) -> Recognition:
        return recognition_of(self.interpret(text, confidence, exact=exact), text, confidence, after)
