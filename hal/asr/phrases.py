"""What a patient says, per language: commands, option numbers and ordinals.

The wordings a :class:`hal.asr.grammar.QuestionGrammar` is built from, for
each language a session can run in ("en", "es", "fr"); a grammar adds its
own with ``QuestionGrammar(commands=...)``.
"""

from __future__ import annotations

from typing import Mapping

__all__ = ["COMMANDS", "COMMAND_PHRASES", "LANGUAGES", "LINK_WORDS", "NUMBERS", "NUMBER_PREFIXES",
           "ORDINALS", "ORDINAL_FORMS"]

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
        "dont_know": ("i don't know", "don't know", "i am not sure", "i'm not sure", "not sure",
                      "no idea"),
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

#: Words said before or between the answers to an open question ("key and river", "a
#: pencil and a watch"), which a recogniser must hear as words, not as answers: only the
#: joining word, since every one is a path the decoder can take instead of an answer
#: ("the", "is", "a" were taken for "thursday" or "spring" at 20 dB SNR).
LINK_WORDS: Mapping[str, tuple[str, ...]] = {
    "en": ("and",),
    "es": ("y",),
    "fr": ("et",),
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
