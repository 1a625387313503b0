"""Speech recognition, one grammar per question (as CLARC did).

One module a concept: :mod:`hal.asr.phrases` (what a patient says, per
language), :mod:`hal.asr.lexicon` (how they say it, where the recogniser's
dictionary does not know), :mod:`hal.asr.grammar` (a question's grammar and what a
recognition means), :mod:`hal.asr.open_grammar` (an open question's), :mod:`hal.asr.base` (the :class:`ASR` device every
backend is) and :mod:`hal.asr.audio` (WAVs and the microphone); the
backends are :mod:`hal.asr.sphinx`, :mod:`hal.asr.vosk_asr`,
:mod:`hal.asr.scripted` and :mod:`hal.asr.spoken` (the scripted patient, said
by espeak-ng in noise and heard by pocketsphinx). Everything is importable from here too.
"""

from hal.asr.audio import open_microphone, read_wav, resample, speech_seconds
from hal.asr.base import ASR
from hal.asr.grammar import GrammarError, Kind, QuestionGrammar, Recognition, normalize
from hal.asr.open_grammar import OpenGrammar
from hal.asr.phrases import (COMMAND_PHRASES, COMMANDS, LANGUAGES, LINK_WORDS, NUMBER_PREFIXES,
                             NUMBERS, ORDINAL_FORMS, ORDINALS)

__all__ = ["ASR", "COMMANDS", "COMMAND_PHRASES", "GrammarError", "Kind", "LANGUAGES", "LINK_WORDS",
           "NUMBERS", "NUMBER_PREFIXES", "ORDINALS", "ORDINAL_FORMS", "OpenGrammar", "QuestionGrammar",
           "Recognition", "normalize", "open_microphone", "read_wav", "resample", "speech_seconds"]
