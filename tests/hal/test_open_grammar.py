"""An open question's grammar: the patient says the answer; what is heard is the
phrases found, in order. And the real loop: espeak-ng says an answer,
pocketsphinx hears it with the open grammar's JSGF."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import hal
from hal.asr import GrammarError, Kind, OpenGrammar

SEVENS = [str(n) for n in range(101)]  # stand-in words; the real ones are spelled (num2words)
WORDS = ["key", "bread", "river"]


def test_the_phrases_said_are_found_in_order_among_other_words() -> None:
    g = OpenGrammar(WORDS)
    rec = g.interpret("um, river... and the key, I think")
    assert (rec.kind, rec.value) == (Kind.ANSWER, [3, 1])
    assert rec.confidence < 1  # words around the answer
    assert g.interpret("key bread river", exact=True).confidence == 1


def test_the_longest_phrase_wins_and_numbers_in_words_are_phrases() -> None:
    g = OpenGrammar(["ninety", "ninety three", "eighty", "eighty six", "three"])
    assert g.interpret("ninety three eighty six").value == [2, 4]
    assert g.interpret("ninety, three").value == [2]  # punctuation is not a pause the grammar sees


def test_i_dont_know_is_an_answer_with_nothing_in_it_and_help_is_a_request() -> None:
    g = OpenGrammar(WORDS, lang="es")
    assert (g.interpret("no lo sé").kind, g.interpret("no lo sé").value) == (Kind.ANSWER, [])
    assert g.interpret("ayuda").kind is Kind.COMMAND
    assert g.interpret("banana") is None
    assert g.recognition("banana").kind is Kind.UNRECOGNISED and g.recognition("").kind is Kind.SILENCE


def test_bad_vocabularies_are_refused() -> None:
    with pytest.raises(GrammarError):
        OpenGrammar("key bread river")
    with pytest.raises(GrammarError):
        OpenGrammar([])
    with pytest.raises(GrammarError):
        OpenGrammar(WORDS, lang="de")


def test_the_jsgf_is_valid_for_pocketsphinx() -> None:
    ps = pytest.importorskip("pocketsphinx")
    jsgf = OpenGrammar(WORDS).to_jsgf()
    assert "<phrase> = bread | key | river;" in jsgf
    assert "<answer> = <link>* <phrase> ( <link>* <phrase> )*;" in jsgf and "<link> = and;" in jsgf
    ps.Decoder(lm=None, loglevel="FATAL").parse_jsgf(jsgf)
    with_garbage = OpenGrammar(WORDS).to_jsgf(garbage="speech_filler_")
    assert "<link> = and | speech_filler_;" in with_garbage
    ps.Decoder(lm=None, loglevel="FATAL").parse_jsgf(with_garbage)


def test_a_link_word_the_vocabulary_says_itself_is_not_a_link() -> None:
    year = OpenGrammar(["two thousand and twenty six", "twenty twenty six"])
    assert "<link>" not in year.to_jsgf() and "<answer> = <phrase>+;" in year.to_jsgf()
    assert OpenGrammar(WORDS, lang="es").to_jsgf().count("<link> = y;") == 1


def test_a_sentence_is_a_command_or_phrases_after_link_words() -> None:
    g = OpenGrammar(["ninety three", "eighty six", "key"])
    assert g.is_sentence("ninety three eighty six") and g.is_sentence("and key and ninety three")
    assert g.is_sentence("say that again") and g.is_sentence("I don't know")
    assert not g.is_sentence("ninety")  # a path that stops inside a phrase
    assert not g.is_sentence("key and")  # nor after a link word
    assert not g.is_sentence("say that") and not g.is_sentence("")
    assert not g.is_sentence("key", vocabulary=lambda w: w != "key")  # unknown to the recogniser


@pytest.mark.parametrize("said, value", [("key bread river", [1, 2, 3]), ("river key", [3, 1]),
                                         ("key and river", [1, 3])])
def test_espeak_says_the_words_and_pocketsphinx_hears_them(tmp_path: Path, said: str, value: list[int]) -> None:
    pytest.importorskip("pocketsphinx", reason="pocketsphinx is not installed")
    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng is not installed (apt install espeak-ng)")
    voice = hal.create("tts", "espeak")
    wav = voice.synthesize(said, "en", tmp_path / "said.wav").wav
    rec = hal.create("asr", "pocketsphinx").recognize_wav(wav, OpenGrammar(WORDS))
    assert (rec.kind, rec.value) == (Kind.ANSWER, value), rec


def test_any_text_is_heard_as_phrases_of_the_vocabulary_or_not_at_all() -> None:
    from hypothesis import given, settings
    from hypothesis import strategies as st

    g = OpenGrammar(["ninety three", "ninety", "key", "la rivière", "<script>"], lang="fr")

    @settings(max_examples=300, deadline=None)
    @given(st.text(max_size=80))
    def check(text: str) -> None:
        rec = g.recognition(text)
        assert rec.kind in (Kind.ANSWER, Kind.COMMAND, Kind.UNRECOGNISED, Kind.SILENCE)
        if rec.kind is Kind.ANSWER:
            assert all(1 <= i <= len(g.options) for i in rec.value) and 0 < rec.confidence <= 1
    check()
