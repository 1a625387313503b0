"""The spoken patient (asr backend ``spoken``): scripted answers said by espeak-ng, mixed
with noise and heard by pocketsphinx; and the ``hearing`` profile that uses it."""

from __future__ import annotations

import shutil
from collections.abc import Iterator

import numpy as np
import pytest

import hal
from hal.asr.grammar import Kind, QuestionGrammar
from hal.asr.open_grammar import OpenGrammar
from hal.asr.spoken import SpokenPatientASR, _active_power, mix
from hal.base import BackendUnavailable
from hal.capabilities import ScriptableRecognizer, WavRecognizer, has
from hal.clock import VirtualClock
from hal.profile import load_profile, open_devices

FEEDING = ["Unable", "Needs help cutting, spreading butter, etc.", "Independent"]
TRANSFERS = ["Unable, no sitting balance", "Major help (one or two people, physical), can sit",
             "Minor help (verbal or physical)", "Independent"]


def _unavailable() -> str | None:
    if shutil.which("espeak-ng") is None:
        return "espeak-ng is not installed (apt install espeak-ng)"
    for module in ("pocketsphinx",):
        try:
            __import__(module)
        except ImportError:
            return f"{module} is not installed (pip install {module})"
    return None


needs_voice_and_ear = pytest.mark.skipif(_unavailable() is not None, reason=str(_unavailable()))


@pytest.fixture(scope="module")
def patient() -> Iterator[SpokenPatientASR]:
    asr = hal.create("asr", "spoken", clock=VirtualClock(), snr_db=20)
    yield asr
    asr.close()


def listen(asr: SpokenPatientASR, grammar: object, *responses: dict) -> list:
    asr.clear()
    asr.script(responses)
    got = []
    for _ in responses:
        got.append(asr.listen(grammar, 8.0))
        asr.clock.advance(got[-1].after)
    return got


# -- the noise -----------------------------------------------------------------------

def test_the_noise_is_mixed_at_the_snr_asked_and_is_reproducible() -> None:
    t = np.arange(16000) / 16000
    speech = (8000 * np.sin(2 * np.pi * 220 * t) * (t > 0.25)).astype(np.int16)
    for kind in ("white", "pink"):
        mixed = mix(speech, 10.0, np.random.default_rng(3), noise=kind, pad=1600, level_db=-26)
        again = mix(speech, 10.0, np.random.default_rng(3), noise=kind, pad=1600, level_db=-26)
        assert np.array_equal(mixed, again) and len(mixed) == 16000 + 2 * 1600
        clean = mix(speech, float("inf"), np.random.default_rng(3), pad=1600, level_db=-26)
        noise = mixed.astype(float) - clean.astype(float)
        snr = 10 * np.log10(_active_power(clean.astype(float)) / np.mean(noise ** 2))
        assert snr == pytest.approx(10.0, abs=0.2)
        level = 10 * np.log10(_active_power(clean.astype(float)) / 32768 ** 2)
        assert level == pytest.approx(-26.0, abs=0.2)
    loud = mix(speech, -20.0, np.random.default_rng(0), level_db=-6)  # scaled, never clipped
    assert np.abs(loud.astype(int)).max() < 32767


# -- hearing through the script --------------------------------------------------------

@needs_voice_and_ear
def test_it_is_a_scriptable_recognizer_and_reads_wavs(patient: SpokenPatientASR) -> None:
    assert has(patient, ScriptableRecognizer) and has(patient, WavRecognizer)
    assert patient.voices["en"] == "gmw/en-us+f5"  # not the robot's gmw/en-us
    assert patient.languages == frozenset({"en"})


@needs_voice_and_ear
def test_an_option_said_at_20_db_is_heard_as_that_option_after_the_scripted_delay(
        patient: SpokenPatientASR) -> None:
    events: list = []
    patient.connect(events.append)
    start = patient.clock.now()
    said, number = listen(patient, QuestionGrammar(TRANSFERS), {"answer": 2, "after": "2s"},
                          {"says": "three", "after": 1.5})
    patient.connect(lambda e: None)
    assert (said.kind, said.value, said.after) == (Kind.ANSWER, 2, 2.0)
    assert said.text.startswith("major help")
    assert (number.kind, number.value, number.after) == (Kind.ANSWER, 3, 1.5)
    assert [(e.name, e.args["value"], e.time - start) for e in events] == [
        ("answer", 2, 2.0), ("answer", 3, 3.5)]  # when heard, on the virtual clock


@needs_voice_and_ear
def test_a_command_is_heard_as_the_command(patient: SpokenPatientASR) -> None:
    got = listen(patient, QuestionGrammar(FEEDING), {"command": "repeat"}, {"says": "help me"},
                 {"says": "I don't know"})
    assert [(r.kind, r.value) for r in got] == [
        (Kind.COMMAND, "repeat"), (Kind.COMMAND, "help"), (Kind.COMMAND, "dont_know")]


@needs_voice_and_ear
def test_an_open_question_hears_the_phrases_said(patient: SpokenPatientASR) -> None:
    rec, = listen(patient, OpenGrammar(["pencil", "watch", "key"]), {"says": "pencil watch"})
    assert (rec.kind, rec.value) == (Kind.ANSWER, [1, 2])


@needs_voice_and_ear
@pytest.mark.parametrize("seed", range(3))
def test_short_words_are_heard_at_20_db(patient: SpokenPatientASR, seed: int) -> None:
    # "help" was heard as the "no" of "no idea" and "four" as "no", every time. (Whether
    # words outside the grammar are rejected depends on the grammar's phrases: with these
    # short ones, "potato" is heard as "unable"; tools/bench_asr.py measures it with the
    # Barthel's own, and scenarios/misheard.yaml relies on it.)
    grammar = QuestionGrammar(TRANSFERS)
    said = {"help": (Kind.COMMAND, "help"), "four": (Kind.ANSWER, 4),
            "I am not sure": (Kind.COMMAND, "dont_know"), "repeat": (Kind.COMMAND, "repeat")}
    heard = {text: patient.hear(text, grammar, seed=[seed, n]) for n, text in enumerate(said)}
    assert {text: (r.kind, r.value) for text, r in heard.items()} == said


@needs_voice_and_ear
@pytest.mark.parametrize("vocabulary, said, value", [
    (["pencil", "watch"], "a pen and a watch", [2]),  # "pen" is not forced onto "pencil"
    (["key", "bread", "river"], "key and river", [1, 3]),
    (["Spain", "France", "Portugal"], "Spain", [1]),  # not the "say" of "say that again"
])
def test_an_open_question_hears_its_phrases_among_other_words_at_20_db(
        patient: SpokenPatientASR, vocabulary: list[str], said: str, value: list[int]) -> None:
    grammar = OpenGrammar(vocabulary)
    for seed in range(3):
        rec = patient.hear(said, grammar, seed=[seed, 7])
        assert (rec.kind, rec.value) == (Kind.ANSWER, value), (seed, rec)


@needs_voice_and_ear
def test_silence_is_silence_and_nothing_is_said(patient: SpokenPatientASR) -> None:
    before = patient.spoken
    silent, late = listen(patient, QuestionGrammar(FEEDING), {"silent": True},
                          {"answer": 1, "after": 20})
    assert (silent.kind, silent.after) == (Kind.SILENCE, 8.0)
    assert (late.kind, late.after) == (Kind.SILENCE, 8.0) and patient.pending == 1  # not yet due
    assert patient.spoken == before  # nothing was synthesised or recognised
    patient.clear()


@needs_voice_and_ear
def test_at_minus_10_db_the_answers_are_not_reliably_heard(patient: SpokenPatientASR) -> None:
    grammar = QuestionGrammar(TRANSFERS)
    said = [(grammar.option_text(i), i) for i in range(1, 5)] + [("two", 2), ("three", 3)]
    right = [patient.hear(text, grammar, snr_db=-10, seed=n).value == value
             for n, (text, value) in enumerate(said)]
    assert not all(right), "the noise at -10 dB should hide some answers"
    clean = [patient.hear(text, grammar, snr_db=30, seed=n).value == value
             for n, (text, value) in enumerate(said)]
    assert sum(clean) > sum(right)


# -- the profile and what is missing ---------------------------------------------------------

def test_the_hearing_profile_declares_the_spoken_backend() -> None:
    profile = load_profile("hearing")
    assert profile["asr"].backend.name == "spoken"
    assert profile["asr"].backend.options == {"snr_db": 20}
    assert profile["asr"].fallback is None  # it hears for real, or it does not open


@needs_voice_and_ear
def test_the_hearing_profile_opens_with_the_spoken_patient() -> None:
    with open_devices("hearing", VirtualClock()) as devices:
        assert devices.backends["asr"] == "spoken"
        asr = devices.require("asr", ScriptableRecognizer, "the test's patient")
        assert isinstance(asr, SpokenPatientASR) and asr.snr_db == 20.0


def test_a_missing_recogniser_is_a_backend_unavailable_that_names_the_backend() -> None:
    with pytest.raises(BackendUnavailable, match="backend 'spoken' hears the patient with vosk"):
        SpokenPatientASR(clock=VirtualClock(), recognizer="vosk")  # vosk: no model here
    with pytest.raises(ValueError, match="noise must be"):
        SpokenPatientASR(clock=VirtualClock(), noise="brown")
