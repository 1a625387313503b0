"""Text to speech: the estimate model, the silent backend's timing and events,
cancelling mid-sentence, speaking with or without sound (the ``sound``
option), and espeak-ng's real voices (skipped without it)."""

from __future__ import annotations

import gc
import shutil
import threading
import time
import wave
from pathlib import Path

import numpy as np
import pytest

import hal
from hal.base import DeviceError, Event
from hal.clock import VirtualClock, WallClock
from hal.tts import NO_SOUND, TTS, Speech, wav_duration
from hal.tts.cache import CACHE_ENV, AudioCache, default_cache_dir, wav_problem
from hal.tts.silent import SilentTTS

TEN_WORDS = "Do you need any help to eat your meals every day?"


def names(events: list[Event]) -> list[str]:
    return [e.name for e in events]


def read_samples(path: Path) -> tuple[np.ndarray, int, int, int]:
    with wave.open(str(path), "rb") as w:
        data = np.frombuffer(w.readframes(w.getnframes()), dtype=np.int16)
        return data, w.getframerate(), w.getnchannels(), w.getsampwidth()


# -- the interface: estimate and voices ------------------------------------------

def test_estimate_counts_words_at_wpm_and_pauses_for_punctuation() -> None:
    tts = SilentTTS(wpm=120)
    assert tts.estimate("one two three") == pytest.approx(1.5)
    assert tts.estimate("One, two. Three") == pytest.approx(1.5 + 0.2 + 0.35)
    assert SilentTTS(wpm=240).estimate("one two three") == pytest.approx(0.75)
    assert tts.estimate("") == 0.0
    assert 2.0 < SilentTTS().estimate(TEN_WORDS) < 6.0
    with pytest.raises(ValueError, match="wpm"):
        SilentTTS(wpm=0)


def test_voices_for_en_es_fr_and_a_clear_error_otherwise() -> None:
    tts = SilentTTS(voices={"en": "narrator"})
    assert tts.voice_for("en") == "narrator"
    assert tts.voice_for("es-ES") == "es" and tts.voice_for("FR") == "fr"
    with pytest.raises(DeviceError, match=r"no voice for language 'de'.*en, es, fr"):
        tts.voice_for("de")
    with pytest.raises(DeviceError):
        tts.say("Hallo", "de")


# -- the silent backend ------------------------------------------------------------

def test_silent_say_on_a_virtual_clock_returns_at_once_and_finishes_when_the_clock_gets_there(
        ) -> None:
    events: list[Event] = []
    clock = VirtualClock()
    tts = hal.create("tts", "silent", clock=clock, emit=events.append)
    start = time.monotonic()
    speech = tts.say(TEN_WORDS)
    assert time.monotonic() - start < 0.1
    assert speech == Speech(TEN_WORDS, "en", tts.estimate(TEN_WORDS), None, True)
    assert names(events) == ["started"] and events[0].args == {"text": TEN_WORDS}
    clock.advance(speech.duration - 0.01)
    assert names(events) == ["started"]  # not said to the end yet
    clock.advance(1.0)
    assert names(events) == ["started", "finished"]
    assert events[1].args == {"text": TEN_WORDS, "duration": speech.duration}
    assert events[1].time == pytest.approx(events[0].time + speech.duration)  # when it ended


def test_silent_say_on_a_real_clock_takes_the_estimated_time() -> None:
    tts = SilentTTS(wpm=600)  # 0.1 s a word
    start = time.monotonic()
    speech = tts.say("one two three")
    assert 0.25 <= time.monotonic() - start < 1.0
    assert speech.completed and speech.duration == pytest.approx(0.3)


def test_cancel_stops_say_mid_sentence() -> None:
    events: list[Event] = []
    tts = SilentTTS(emit=events.append)  # real clock: ~4 s for ten words
    threading.Timer(0.2, tts.cancel).start()
    start = time.monotonic()
    speech = tts.say(TEN_WORDS)
    assert time.monotonic() - start < 1.0
    assert not speech.completed and 0.1 < speech.duration < 1.0
    assert names(events) == ["started", "cancelled"]
    assert events[1].args == {"text": TEN_WORDS}
    assert not tts.speaking


def test_cancel_when_idle_does_not_cut_the_next_utterance() -> None:
    tts = SilentTTS(wpm=600)
    tts.cancel()
    assert tts.say("one two").completed


def test_every_voice_says_whether_it_is_degraded() -> None:
    tts = SilentTTS(on_notice=print)
    assert tts.degraded is None and tts.notices == [] and tts.on_notice is print


def test_silent_synthesize_writes_a_wav_of_silence_of_that_length(tmp_path: Path) -> None:
    tts = SilentTTS()
    assert tts.synthesize("one two three").wav is None
    speech = tts.synthesize("one two three", "fr", tmp_path / "out" / "s.wav")
    assert speech.wav == tmp_path / "out" / "s.wav" and speech.lang == "fr"
    samples, rate, channels, width = read_samples(speech.wav)
    assert (channels, width) == (1, 2)
    assert len(samples) / rate == pytest.approx(speech.duration, abs=1e-3)
    assert not samples.any()
    assert speech.wav.stat().st_mode & 0o777 == 0o600  # patient data, whatever the umask
    assert [p.name for p in speech.wav.parent.iterdir()] == ["s.wav"]  # no temporary left


# -- espeak-ng ---------------------------------------------------------------------

@pytest.fixture(autouse=True)
def private_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Each test its own audio cache: never the user's."""
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache"


def espeak_or_skip(**options: object) -> TTS:
    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng is not installed (apt install espeak-ng)")
    pytest.importorskip("pyttsx3")
    from hal.tts.espeak import EspeakTTS
    return EspeakTTS(**options)


def test_espeak_synthesizes_a_sentence_of_plausible_length(tmp_path: Path) -> None:
    tts = espeak_or_skip()
    speech = tts.synthesize(TEN_WORDS, "en", tmp_path / "q.wav")
    assert 1.5 < speech.duration < 6.0
    samples, rate, channels, width = read_samples(tmp_path / "q.wav")
    assert (channels, width) == (1, 2)
    assert len(samples) / rate == pytest.approx(speech.duration, abs=1e-3)
    assert np.abs(samples).max() > 1000  # there is sound in it
    unsaved = tts.synthesize(TEN_WORDS)
    assert unsaved.wav is None and unsaved.duration == pytest.approx(speech.duration, abs=0.1)


@pytest.mark.parametrize("lang, text", [("es", "¿Necesita ayuda para comer?"),
                                        ("fr", "Avez-vous besoin d'aide pour manger ?")])
def test_espeak_speaks_spanish_and_french(tmp_path: Path, lang: str, text: str) -> None:
    speech = espeak_or_skip().synthesize(text, lang, tmp_path / f"{lang}.wav")
    assert speech.lang == lang and 0.8 < speech.duration < 5.0
    samples, *_ = read_samples(tmp_path / f"{lang}.wav")
    assert np.abs(samples).max() > 1000


def test_espeak_rate_changes_the_duration() -> None:
    slow = espeak_or_skip(rate=120, cache=False).synthesize(TEN_WORDS).duration
    fast = espeak_or_skip(rate=240, cache=False).synthesize(TEN_WORDS).duration
    again = espeak_or_skip(rate=120, cache=False).synthesize(TEN_WORDS).duration
    assert fast < 0.75 * slow
    assert again == pytest.approx(slow, abs=0.1)
    with pytest.raises(ValueError, match="80-450"):
        espeak_or_skip(rate=10)


def test_espeak_rate_holds_in_a_new_worker() -> None:
    first = espeak_or_skip(rate=120, cache=False)
    expected = first.synthesize(TEN_WORDS).duration
    del first
    gc.collect()  # its worker stops; the next one starts from pyttsx3's defaults (rate 200)
    assert espeak_or_skip(rate=120, cache=False).synthesize(TEN_WORDS).duration == pytest.approx(
        expected, abs=0.1)


def test_espeak_say_on_a_virtual_clock_takes_the_real_audio_duration() -> None:
    events: list[Event] = []
    clock = VirtualClock()
    tts = espeak_or_skip(clock=clock, emit=events.append)
    speech = tts.say(TEN_WORDS)
    assert speech.duration == pytest.approx(tts.synthesize(TEN_WORDS).duration, abs=0.1)
    clock.advance(speech.duration)
    assert names(events) == ["started", "finished"] and tts.notes == []


@pytest.mark.parametrize("options", [{"sound": "off"}, {"playback": "none"}],
                         ids=["sound off", "playback none (older profiles)"])
def test_espeak_say_without_sound_takes_the_real_duration(options: dict[str, str]) -> None:
    events: list[Event] = []
    tts = espeak_or_skip(emit=events.append, **options)
    assert not tts.audible
    real = tts.synthesize("one two three four").duration
    start = time.monotonic()
    speech = tts.say("one two three four")
    took = time.monotonic() - start
    assert speech.completed and speech.duration == pytest.approx(real, abs=0.05)
    assert real - 0.05 <= took < real + 1.0  # on the wall clock, as long as the audio
    assert names(events) == ["started", "finished"]
    assert tts.notes == []  # off as configured: nothing to report


def test_espeak_say_without_sound_can_be_cancelled_mid_sentence() -> None:
    events: list[Event] = []
    tts = espeak_or_skip(sound="off", emit=events.append)
    threading.Timer(0.3, tts.cancel).start()
    start = time.monotonic()
    speech = tts.say(TEN_WORDS)
    assert time.monotonic() - start < 1.5
    assert not speech.completed
    assert names(events) == ["started", "cancelled"]
    assert tts.synthesize("two").duration > 0.2  # the engine still works after a cancel


def test_espeak_sound_on_needs_an_audio_output_or_says_how_to_do_without() -> None:
    events: list[Event] = []
    tts = espeak_or_skip(sound="on", emit=events.append)
    if tts.sound_problem() is not None:
        with pytest.raises(DeviceError, match="sound: off"):
            tts.say("two")
        assert events == []  # nothing was started
        return
    # A machine with a sound device: speak for real.
    speech = tts.say("two")
    assert speech.completed and names(events) == ["started", "finished"]


def test_espeak_sound_auto_speaks_silently_where_there_is_no_output_and_says_so() -> None:
    tts = espeak_or_skip()  # sound: auto, on the wall clock
    if tts.sound_problem() is None:
        assert tts.audible and tts.notes == []
        return
    assert not tts.audible and tts.notes == [NO_SOUND]  # known at open, before a sentence
    speech = tts.say("two")
    assert speech.completed and speech.duration == pytest.approx(
        tts.synthesize("two").duration, abs=0.05)
    assert tts.notes == [NO_SOUND]  # said once


def test_sound_is_auto_on_or_off() -> None:
    assert SilentTTS().sound == "auto" and SilentTTS(sound="off").sound == "off"
    with pytest.raises(ValueError, match="sound must be one of auto, on, off"):
        SilentTTS(sound="loud")


def test_a_voice_with_no_output_notes_it_once() -> None:
    class Mute(SilentTTS):
        def _output_problem(self) -> str | None:
            return "no sound card"

    tts = Mute(clock=WallClock())
    assert not tts.audible and tts.notes == [NO_SOUND]
    assert SilentTTS(clock=VirtualClock()).audible is False  # virtual time plays nothing


def test_wav_duration_reads_the_header(tmp_path: Path) -> None:
    path = SilentTTS().synthesize("one two", path=tmp_path / "a.wav").wav
    assert path is not None and wav_duration(path) == pytest.approx(0.8, abs=1e-3)


# -- the audio cache -----------------------------------------------------------------

def mode(path: Path) -> int:
    return path.stat().st_mode & 0o777


def test_espeak_says_a_sentence_once_and_then_takes_it_from_the_cache(
        tmp_path: Path, private_cache: Path) -> None:
    first = espeak_or_skip()
    said = first.synthesize(TEN_WORDS, path=tmp_path / "a" / "1.wav")
    assert first.cache is not None and (first.cache.hits, first.cache.misses) == (0, 1)
    entries = list(private_cache.rglob("*.wav"))
    assert len(entries) == 1 and entries[0].read_bytes() == said.wav.read_bytes()
    assert mode(entries[0]) == 0o600 and mode(entries[0].parent) == mode(private_cache) == 0o700
    # A voice whose every render would crash its worker: it speaks from the cache.
    second = espeak_or_skip(fault="segv@*")
    again = second.synthesize(TEN_WORDS, path=tmp_path / "b" / "1.wav")
    assert second.cache is not None and (second.cache.hits, second.cache.misses) == (1, 0)
    assert second.degraded is None and second.notices == []
    assert again.duration == said.duration
    assert again.wav.read_bytes() == said.wav.read_bytes()  # the session's own copy
    assert mode(again.wav) == 0o600


def test_the_cache_key_holds_the_rate_and_the_voice(private_cache: Path) -> None:
    normal = espeak_or_skip().synthesize(TEN_WORDS).duration
    faster = espeak_or_skip(rate=200)
    assert faster.synthesize(TEN_WORDS).duration < 0.9 * normal
    assert faster.cache is not None and faster.cache.misses == 1
    other = espeak_or_skip(voices={"en": "gmw/en"})
    other.synthesize(TEN_WORDS)
    assert other.cache is not None and other.cache.misses == 1
    assert len(list(private_cache.rglob("*.wav"))) == 3
    key = AudioCache.key(text="a", voice="v", rate=150, volume=1.0, engine="espeak-ng 1.51")
    assert key != AudioCache.key(text="a", voice="v", rate=150, volume=1.0,
                                 engine="espeak-ng 1.52")


def test_a_truncated_cache_entry_is_found_and_rendered_again(private_cache: Path,
                                                              tmp_path: Path) -> None:
    said = espeak_or_skip().synthesize(TEN_WORDS, path=tmp_path / "1.wav")
    (entry,) = private_cache.rglob("*.wav")
    whole = entry.read_bytes()
    entry.write_bytes(whole[: len(whole) // 2])
    assert wav_problem(entry) is not None and "truncated" in str(wav_problem(entry))
    tts = espeak_or_skip()
    again = tts.synthesize(TEN_WORDS, path=tmp_path / "2.wav")
    assert tts.cache is not None and (tts.cache.corrupt, tts.cache.misses, tts.cache.hits) == (1, 1, 0)
    assert entry.read_bytes() == whole and again.duration == said.duration


def test_the_cache_goes_where_it_is_told(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(CACHE_ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_cache_dir() == tmp_path / "xdg" / "clarc" / "tts"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert default_cache_dir() == tmp_path / "home" / ".cache" / "clarc" / "tts"
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "env"))
    assert default_cache_dir() == tmp_path / "env"
    chosen = espeak_or_skip(cache=str(tmp_path / "chosen"))
    chosen.synthesize("two")
    assert len(list((tmp_path / "chosen").rglob("*.wav"))) == 1
    none = espeak_or_skip(cache=False)
    assert none.cache is None and none.synthesize("two").duration > 0.2
    assert not (tmp_path / "env").exists() and not (tmp_path / "home" / ".cache").exists()


def test_wav_problem_names_what_is_wrong(tmp_path: Path) -> None:
    good = SilentTTS().synthesize("one two", path=tmp_path / "g.wav").wav
    assert good is not None and wav_problem(good) is None
    assert wav_problem(good, frames=3) is not None
    assert wav_problem(tmp_path / "missing.wav") == "no such file"
    (tmp_path / "junk.wav").write_bytes(b"Segmentation fault")
    assert "not a WAV" in str(wav_problem(tmp_path / "junk.wav"))
