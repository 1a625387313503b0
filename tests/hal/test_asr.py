"""Speech recognition: question grammars in en/es/fr, the scripted recognizer,
vosk without a model, and the real loop: espeak-ng speaks an answer into a
WAV and pocketsphinx, with that question's grammar, recognizes the option."""

from __future__ import annotations

import re
import shutil
import time
import wave
from pathlib import Path

import numpy as np
import pytest

import hal
from hal.asr import (ASR, GrammarError, Kind, QuestionGrammar, Recognition, read_wav, resample,
                     speech_seconds)
from hal.asr.scripted import ScriptedASR, ScriptError
from hal.base import BackendUnavailable, DeviceError, Event
from hal.clock import VirtualClock, WallClock

FEEDING = ["Unable", "Needs help cutting, spreading butter, etc.", "Independent"]
FEEDING_ES = ["Incapaz", "Necesita ayuda para cortar, untar mantequilla, etc.", "Independiente"]
FEEDING_FR = ["Incapable", "A besoin d'aide pour couper, étaler le beurre, etc.", "Autonome"]


def heard(grammar: QuestionGrammar, text: str) -> tuple[str, object] | None:
    """What ``text`` means in ``grammar``: (kind, value), or None."""
    rec = grammar.interpret(text)
    return None if rec is None else (rec.kind.value, rec.value)


def write_wav(path: Path, samples: np.ndarray, rate: int = 16000) -> Path:
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(np.asarray(samples, dtype=np.int16).tobytes())
    return path


# -- grammars --------------------------------------------------------------------

def test_options_their_short_forms_numbers_and_commands_in_english() -> None:
    g = QuestionGrammar(FEEDING)
    assert heard(g, "Unable") == ("answer", 1)
    assert heard(g, "needs help cutting") == ("answer", 2)  # the short form
    assert heard(g, "Needs help cutting, spreading butter, etc.") == ("answer", 2)
    assert heard(g, "independent") == ("answer", 3)
    assert heard(g, "two") == ("answer", 2)
    assert heard(g, "option three") == ("answer", 3)
    assert heard(g, "number one") == ("answer", 1)
    assert heard(g, "four") is None  # there are three options
    assert heard(g, "repeat") == ("command", "repeat")
    assert heard(g, "Say that again?") == ("command", "repeat")
    assert heard(g, "help") == ("command", "help")
    assert heard(g, "I don't know") == ("command", "dont_know")
    assert heard(g, "i dont know") == ("command", "dont_know")  # apostrophes do not matter
    assert heard(g, "I am not sure") == heard(g, "I'm not sure") == ("command", "dont_know")
    assert heard(g, "banana") is None
    assert g.option_text(2) == "needs help cutting spreading butter etc"


def test_spanish_and_french_wordings() -> None:
    es = QuestionGrammar(FEEDING_ES, "es")
    assert heard(es, "dos") == ("answer", 2)
    assert heard(es, "la uno") == ("answer", 1) and heard(es, "una") == ("answer", 1)
    assert heard(es, "opción tres") == ("answer", 3)
    assert heard(es, "necesita ayuda para cortar") == ("answer", 2)
    assert heard(es, "Repita, por favor") == ("command", "repeat")
    assert heard(es, "necesito ayuda") == ("command", "help")
    assert heard(es, "No sé") == ("command", "dont_know")
    assert heard(es, "no se") == ("command", "dont_know")  # without the accent
    fr = QuestionGrammar(FEEDING_FR, "fr")
    assert heard(fr, "deux") == ("answer", 2)
    assert heard(fr, "un") == ("answer", 1) and heard(fr, "numéro trois") == ("answer", 3)
    assert heard(fr, "autonome") == ("answer", 3)
    assert heard(fr, "Répétez, s'il vous plaît") == ("command", "repeat")
    assert heard(fr, "Aidez-moi !") == ("command", "help")
    assert heard(fr, "je ne sais pas") == ("command", "dont_know")
    assert heard(QuestionGrammar(FEEDING, "en-US"), "two") == ("answer", 2)
    with pytest.raises(GrammarError, match="'de'"):
        QuestionGrammar(FEEDING, "de")


def test_an_option_worded_like_a_command_is_the_option() -> None:
    g = QuestionGrammar(["I can't do it", "I need help", "I can do it alone"])
    assert heard(g, "i need help") == ("answer", 2)
    assert heard(g, "help") == ("command", "help")


def test_a_phrase_two_options_share_is_dropped_and_wordings_can_be_added() -> None:
    g = QuestionGrammar(["Needs help, a lot", "Needs help, a little", "Independent"])
    assert heard(g, "needs help") is None and "needs help" in g.dropped
    assert heard(g, "she needs help") is None  # not the help command either
    assert heard(g, "needs help a little") == ("answer", 2)
    g = QuestionGrammar([["Unable", "i can't"], "Independent"],
                        commands={"repeat": ["once more"]})
    assert heard(g, "i can't") == ("answer", 1) and g.options == ("Unable", "Independent")
    assert heard(g, "once more") == ("command", "repeat")
    with pytest.raises(GrammarError, match="unknown command"):
        QuestionGrammar(FEEDING, commands={"dance": ["dance"]})


def test_interpret_finds_a_phrase_inside_free_text_unless_exact() -> None:
    g = QuestionGrammar(FEEDING)
    rec = g.interpret("I think two")
    assert rec is not None and (rec.kind, rec.value) == (Kind.ANSWER, 2)
    assert rec.confidence == pytest.approx(1 / 3, abs=1e-3)
    assert g.interpret("I think two", exact=True) is None
    assert g.interpret("two or three") is None  # ambiguous
    assert g.recognition("") == Recognition(Kind.SILENCE)
    assert g.recognition("Banana!") == Recognition(Kind.UNRECOGNISED, None, "banana", 1.0)


@pytest.mark.parametrize("options, lang", [(FEEDING, "en"), (FEEDING_ES, "es"),
                                           (FEEDING_FR, "fr")])
def test_jsgf_and_phrase_list(options: list[str], lang: str) -> None:
    g = QuestionGrammar(options, lang)
    jsgf = g.to_jsgf()
    assert jsgf.startswith("#JSGF V1.0;") and "public <utterance> =" in jsgf
    body = jsgf.split("=", 1)[1].rstrip().rstrip(";")
    alternatives = [a.strip() for a in body.split("|")]
    assert alternatives == g.phrases()
    for phrase in alternatives:  # lowercase words, no punctuation
        assert re.fullmatch(r"[^\W\d_A-Z]+(?:'[^\W\d_]+)?(?: [^\W\d_]+(?:'[^\W\d_]+)?)*",
                            phrase), phrase
        assert phrase == phrase.lower()
    assert len(set(g.phrases())) == len(g.phrases())
    ps = pytest.importorskip("pocketsphinx")
    ps.Decoder(lm=None, loglevel="FATAL").parse_jsgf(jsgf)  # valid for pocketsphinx


def test_jsgf_leaves_out_phrases_with_unknown_words() -> None:
    g = QuestionGrammar(FEEDING)
    jsgf = g.to_jsgf(vocabulary=lambda word: word != "butter")
    assert "spreading butter" not in jsgf and "needs help cutting\n" in jsgf
    with pytest.raises(GrammarError, match="no phrase"):
        g.to_jsgf(vocabulary=lambda word: False)


# -- events and the scripted recognizer ---------------------------------------------

def scripted(*responses: dict, clock: object | None = None,
             **options: object) -> tuple[ScriptedASR, list[Event]]:
    events: list[Event] = []
    asr = hal.create("asr", "scripted", clock=clock or VirtualClock(), emit=events.append,
                     **options)
    assert isinstance(asr, ScriptedASR) and isinstance(asr, ASR)
    asr.script(responses)
    return asr, events


def test_scripted_responses_in_order_with_their_events() -> None:
    asr, events = scripted({"answer": 2}, {"says": "help"}, {"says": "banana"},
                           {"silent": True}, {"command": "repeat"})
    g = QuestionGrammar(FEEDING)
    clock = asr.clock
    got = []
    for _ in range(5):
        got.append(asr.listen(g, 10.0))
        clock.advance(got[-1].after)  # the robot listens again once it heard the last
    assert [(r.kind.value, r.value) for r in got] == [
        ("answer", 2), ("command", "help"), ("unrecognised", None), ("silence", None),
        ("command", "repeat")]
    assert got[0].text == "needs help cutting spreading butter etc"
    assert [str(e) for e in events] == [
        "asr.answer(value=2, text='needs help cutting spreading butter etc', confidence=1.0)",
        "asr.command(name='help')",
        "asr.unrecognised(text='banana')",
        "asr.silence()",
        "asr.command(name='repeat')"]
    assert asr.pending == 0
    assert asr.listen(g, 10.0).kind is Kind.SILENCE  # nothing left: the patient is silent


def test_scripted_delays_are_reported_not_slept_on_a_virtual_clock() -> None:
    clock = VirtualClock()
    asr, _ = scripted({"answer": 3, "after": "2s"}, {"says": "dos", "delay": 0.5},
                      {"silent": True}, clock=clock)
    start = time.monotonic()
    first = asr.listen(QuestionGrammar(FEEDING), 10.0)
    second = asr.listen(QuestionGrammar(FEEDING_ES, "es"), 10.0)
    silence = asr.listen(QuestionGrammar(FEEDING), 8.0)
    assert time.monotonic() - start < 0.1
    assert (first.value, first.after) == (3, 2.0)
    assert (second.kind, second.value, second.after) == (Kind.ANSWER, 2, 0.5)
    assert (silence.kind, silence.after) == (Kind.SILENCE, 8.0)


def test_events_are_reported_when_heard() -> None:
    clock = VirtualClock(100.0)
    asr, events = scripted({"answer": 3, "after": 2.0}, {"silent": True}, clock=clock)
    asr.listen(QuestionGrammar(FEEDING), 8.0)
    asr.listen(QuestionGrammar(FEEDING), 8.0)
    assert events == []  # listen returned at once: the patient has not spoken yet
    heard_at: list[float] = []
    asr.connect(lambda e: (events.append(e), heard_at.append(clock.now())))
    clock.advance(60.0)
    assert [(e.name, e.time) for e in events] == [("answer", 102.0), ("silence", 108.0)]
    assert heard_at == [102.0, 108.0]  # on the clock, when each is heard
    real = WallClock()
    asr, events = scripted({"answer": 1, "after": 0.1}, clock=real)
    asr.listen(QuestionGrammar(FEEDING), 5.0)
    assert events[0].time == pytest.approx(real.now(), abs=0.05)  # not 0.1 s later again


def test_a_late_answer_comes_during_the_second_asking() -> None:
    clock = VirtualClock()
    asr, events = scripted({"answer": 1, "after": 14}, clock=clock)
    g = QuestionGrammar(FEEDING)
    first = asr.listen(g, 10.0)
    assert (first.kind, first.after) == (Kind.SILENCE, 10.0) and asr.pending == 1
    clock.advance(10.0 + 2.5)  # the timeout, then the question asked again
    second = asr.listen(g, 10.0)
    assert (second.kind, second.value, second.after) == (Kind.ANSWER, 1, 1.5)
    clock.advance(1.5)
    assert [(e.name, e.time) for e in events] == [("silence", 10.0), ("answer", 14.0)]


def test_scripted_delays_are_slept_on_a_real_clock() -> None:
    asr, _ = scripted({"answer": 1, "after": "200ms"}, clock=WallClock())
    start = time.monotonic()
    rec = asr.listen(QuestionGrammar(FEEDING), 5.0)
    assert 0.18 <= time.monotonic() - start < 1.0 and rec.after == 0.2


def test_then_chains_and_bad_scripts() -> None:
    asr, _ = scripted({"says": "help", "then": {"answer": 2, "by": "voice"}})
    assert asr.pending == 2
    for bad, message in [({"answer": 2, "says": "two"}, "exactly one"),
                         ({"answer": 0}, "option number"),
                         ({"answer": 2, "by": "tablet"}, "only hears voice"),
                         ({"answer": 2, "loud": True}, "unknown key"),
                         ({"command": "dance"}, "unknown command"),
                         ({"says": "two", "after": "soon"}, "a delay")]:
        with pytest.raises(ScriptError, match=message):
            asr.script([bad])
    asr.clear()
    asr.script([{"answer": 5}])
    with pytest.raises(ValueError, match="option 5"):
        asr.listen(QuestionGrammar(FEEDING), 10.0)
    strict, _ = scripted(exhausted="error")
    with pytest.raises(ScriptError, match="no response left"):
        strict.listen(QuestionGrammar(FEEDING), 10.0)


# -- vosk ---------------------------------------------------------------------------

def test_vosk_without_a_model_is_unavailable_and_says_what_to_do(tmp_path: Path) -> None:
    message = "vosk needs a model directory: download one from the vosk site and set model_dir"
    with pytest.raises(BackendUnavailable, match=re.escape(message)):
        hal.create("asr", "vosk")
    with pytest.raises(BackendUnavailable, match=re.escape(message)):
        hal.create("asr", "vosk", model_dir=tmp_path / "no-such-model")


# -- audio helpers --------------------------------------------------------------------

def test_resampling_keeps_the_pitch_and_the_length(tmp_path: Path) -> None:
    t = np.arange(22050) / 22050
    tone = (8000 * np.sin(2 * np.pi * 440 * t)).astype(np.int16)
    samples = read_wav(write_wav(tmp_path / "tone.wav", tone, 22050))
    assert samples.dtype == np.int16 and len(samples) == 16000
    spectrum = np.abs(np.fft.rfft(samples.astype(float)))
    assert np.argmax(spectrum) * 16000 / len(samples) == pytest.approx(440, abs=2)
    assert len(resample(np.zeros(441), 44100, 16000)) == 160
    assert speech_seconds(samples) == pytest.approx(0.99, abs=0.03)
    assert speech_seconds(np.zeros(16000, dtype=np.int16)) == 0.0


def test_unreadable_audio_is_a_device_error(tmp_path: Path) -> None:
    with pytest.raises(DeviceError, match="cannot read WAV"):
        read_wav(tmp_path / "missing.wav")
    with wave.open(str(tmp_path / "8bit.wav"), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(1)
        w.setframerate(8000)
        w.writeframes(b"\x80" * 800)
    with pytest.raises(DeviceError, match="16-bit"):
        read_wav(tmp_path / "8bit.wav")


# -- the real loop: espeak-ng -> WAV -> pocketsphinx ---------------------------------------

@pytest.fixture(scope="module")
def sphinx() -> ASR:
    pytest.importorskip("pocketsphinx", reason="pocketsphinx is not installed")
    return hal.create("asr", "pocketsphinx")


@pytest.fixture(scope="module")
def voice() -> object:
    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng is not installed (apt install espeak-ng)")
    pytest.importorskip("pyttsx3", reason="pyttsx3 is not installed")
    return hal.create("tts", "espeak")


@pytest.mark.parametrize("said, kind, value", [
    ("two", "answer", 2),
    ("unable", "answer", 1),
    ("needs help cutting", "answer", 2),
    ("independent", "answer", 3),
    ("option three", "answer", 3),
    ("I don't know", "command", "dont_know"),
    ("say that again", "command", "repeat"),
])
def test_espeak_speaks_and_pocketsphinx_recognizes_the_option(
        sphinx: ASR, voice: object, tmp_path: Path, said: str, kind: str, value: object) -> None:
    wav = voice.synthesize(said, "en", tmp_path / "said.wav").wav
    events: list[Event] = []
    sphinx.connect(events.append)
    rec = sphinx.recognize_wav(wav, QuestionGrammar(FEEDING))
    assert (rec.kind.value, rec.value) == (kind, value), rec
    assert rec.confidence > 0.6 and rec.after == pytest.approx(wav_seconds(wav), abs=0.01)
    assert [e.name for e in events] == [kind]


def test_an_option_worded_i_need_help_is_recognized_as_that_option(
        sphinx: ASR, voice: object, tmp_path: Path) -> None:
    g = QuestionGrammar(["I can't do it", "I need help", "I can do it alone"])
    rec = sphinx.recognize_wav(voice.synthesize("I need help", "en", tmp_path / "h.wav").wav, g)
    assert (rec.kind, rec.value) == (Kind.ANSWER, 2)


def test_long_speech_outside_the_grammar_is_unrecognised(
        sphinx: ASR, voice: object, tmp_path: Path) -> None:
    wav = voice.synthesize("What is the weather like today?", "en", tmp_path / "w.wav").wav
    assert sphinx.recognize_wav(wav, QuestionGrammar(FEEDING)).kind is Kind.UNRECOGNISED


def test_silence_is_silence(sphinx: ASR, tmp_path: Path) -> None:
    events: list[Event] = []
    sphinx.connect(events.append)
    g = QuestionGrammar(FEEDING)
    zeros = hal.create("tts", "silent").synthesize("one two three", path=tmp_path / "z.wav").wav
    assert sphinx.recognize_wav(zeros, g).kind is Kind.SILENCE
    hiss = np.random.default_rng(1).normal(0, 30, 16000)  # a quiet room, -60 dBFS
    assert sphinx.recognize_wav(write_wav(tmp_path / "hiss.wav", hiss), g).kind is Kind.SILENCE
    assert [e.name for e in events] == ["silence", "silence"]


def test_the_lexicon_adds_pronunciations_and_variants(sphinx: ASR) -> None:
    from hal.asr.lexicon import PRONUNCIATIONS

    d = sphinx._decoder
    for word, variants in PRONUNCIATIONS["en"].items():
        said = {d.lookup_word(word if n == 1 else f"{word}({n})") for n in range(1, 6)}
        assert set(variants) <= said, word
    extra = hal.create("asr", "pocketsphinx", words={"zorbly": "Z AO R B L IY",
                                                     "help": ["HH EH L P", "EH L P"]})
    assert extra.knows("zorbly") and extra._decoder.lookup_word("help(3)") == "EH L P"
    assert extra._decoder.lookup_word("help(4)") is None  # HH EH L P was there already
    with pytest.raises(ValueError, match="cannot add 'x'"):
        hal.create("asr", "pocketsphinx", words={"x": "QQ"})


def test_a_recording_is_padded_with_its_own_background() -> None:
    from hal.asr.sphinx import _condition

    rng = np.random.default_rng(2)
    speech = np.concatenate([np.zeros(8000), 3000 * np.sin(np.arange(8000) / 3), np.zeros(8000)])
    pad = int(0.3 * 16000)
    for noise in (0.0, 300.0):
        padded = _condition(speech + rng.normal(0, noise, len(speech)) if noise else speech)
        assert len(padded) == len(speech) + 2 * pad
        assert np.std(padded[:pad]) == pytest.approx(np.hypot(noise, 20.0), rel=0.1)  # + dither


def test_pocketsphinx_has_only_english(sphinx: ASR, tmp_path: Path) -> None:
    wav = write_wav(tmp_path / "z.wav", np.zeros(1600))
    with pytest.raises(BackendUnavailable, match="no model for 'es'"):
        sphinx.recognize_wav(wav, QuestionGrammar(FEEDING_ES, "es"))
    with pytest.raises(BackendUnavailable, match="only an en-US model"):
        hal.create("asr", "pocketsphinx", lang="fr")


def test_pocketsphinx_listen_without_a_microphone_says_so(sphinx: ASR) -> None:
    from hal.asr import open_microphone
    try:
        open_microphone(16000, 480).close()
    except DeviceError:
        with pytest.raises(DeviceError, match="no microphone"):
            sphinx.listen(QuestionGrammar(FEEDING), 0.5)
    else:
        pytest.skip("a microphone is present: listen() would wait for speech")


def wav_seconds(path: Path) -> float:
    with wave.open(str(path), "rb") as w:
        return w.getnframes() / w.getframerate()
