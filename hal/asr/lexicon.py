"""Pronunciations the recogniser's dictionary lacks, per model language.

pocketsphinx looks every word of a grammar up in its pronunciation
dictionary (the en-US model's is CMUdict): a word that is not there cannot
be heard at all (the grammar leaves its phrases out), and a word said
another way than the dictionary's is heard badly. :data:`PRONUNCIATIONS`
adds entries, in the model's phone set (ARPAbet for en-US); the first
entry of a word that the dictionary lacks is its pronunciation, the others
(and all of them for a word it has) are variants, which pocketsphinx tries
as well (``word(2)``, ``word(3)``...).

Each variant is here because a speaker said the word that way and the
dictionary's form lost to another phrase of the same grammar; the
recogniser's other options cannot make up for it (see ``tools/bench_asr.py``):

* ``help`` with its /l/ vocalised, [hɛʊp]: a dark coda L, as espeak-ng's
  voices (and many speakers: London, Pennsylvania) say it. In noise the
  /h/ and /p/ are lost, what is left is [ɛʊ], and the dictionary's
  HH EH L P lost to the "no" of "no idea" every time at 20 dB SNR.
* ``four`` as [foɹ], the FORCE vowel of many American speakers, not CMUdict's
  [fɔɹ]: the /f/ is lost in noise, and [oɹ] against AO R lost to "no".
* ``six`` with a raised vowel, [siks] (as in South African English): the
  /s/ and /ks/ are lost in noise, and what is left was taken for the [i] of "three" ("two
  thousand and twenty six" heard as "... twenty three").

What the model heard was found with its phone loop (pocketsphinx's
``allphone`` search) on the noisy recordings; each variant was kept only if
the out-of-grammar phrases ("banana", "what a lovely day") stayed rejected.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

__all__ = ["PRONUNCIATIONS"]

PRONUNCIATIONS: Mapping[str, Mapping[str, tuple[str, ...]]] = MappingProxyType({
    "en": MappingProxyType({
        "help": ("HH EH OW P",),
        "four": ("F OW R",),
        "six": ("S IY K S",),
    }),
})
