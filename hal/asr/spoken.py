"""A simulated patient the robot hears for real: espeak-ng says, noise, pocketsphinx hears.

:class:`SpokenPatientASR` is scripted exactly as :class:`~hal.asr.scripted.ScriptedASR`
is (it *is* one: the same responses, ``after`` delays, ``then`` chains,
``before_listen`` hook, virtual and real clock), but a response is not turned
into a recognition directly. What the patient says (``{"answer": i}``: the
option's text, or the open question's phrase *i*; ``{"says": text}``: the
text; ``{"command": name}``: the language's first phrase for the command) is

1. synthesised with espeak-ng in the patient's voice (a female variant by
   default, ``gmw/en-us+f5``, not the robot's ``gmw/en-us``), by the
   ``espeak-ng`` command (see :class:`EspeakCommand`: the same words always
   sound the same), and resampled to 16 kHz;
2. scaled to ``level_db`` dBFS (the active speech level; -26 dBFS, the
   nominal level of a telephone or microphone channel, by default) and
   padded with ``pad`` seconds of silence each side;
3. mixed with white or pink noise at ``snr_db``: the speech's power over its
   active part (the 20 ms frames within 30 dB of the loudest) over the
   noise's power, which covers the whole recording, padding included; the
   noise comes from a numpy generator seeded with ``seed``, so a run is
   reproducible (the n-th utterance always gets the same noise);
4. recognised by the recogniser backend (pocketsphinx by default) with the
   question's grammar: ``recognize_wav(path, grammar)``, what a WAV from the
   microphone would go through.

The recognition (its kind, value, text; its confidence, capped by the
scripted one) replaces the scripted one; its ``after`` stays the scripted
delay, so virtual time runs as with the scripted backend. Silence stays
silence: nothing is synthesised for ``{"silent": true}`` or a response not
due yet. Synthesis and decoding take wall time, not virtual time: about
0.1-0.3 s for an option, but seconds for the MMSE's large open grammars
(4-5 s for the year, 6-7 s for the serial sevens at 20 dB; up to half a
minute in heavy noise). On a real clock the listen takes the scripted delay plus that.

pocketsphinx ships an en-US model only: for "es" and "fr" give the
recogniser a model (``recognizer_options: {lang: es, hmm: ..., dict: ...}``)
or use ``recognizer: vosk`` with a ``model_dir``.
"""

from __future__ import annotations

import logging
import re
import shutil
import subprocess
import tempfile
import threading
import wave
import weakref
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from hal.asr.audio import read_wav
from hal.asr.grammar import Kind, QuestionGrammar, Recognition
from hal.asr.scripted import ScriptedASR
from hal.base import BackendUnavailable, DeviceError, backend_class
from hal.capabilities import WavRecognizer
from hal.clock import Clock, WallClock
from hal.tts.espeak import EspeakTTS  # imports no espeak: its worker process loads it

__all__ = ["EspeakCommand", "NOISES", "SpokenPatientASR", "mix", "patient_voices"]

log = logging.getLogger("hal.asr.spoken")

RATE = 16000
NOISES = ("white", "pink")
SYNTHS = ("auto", "command", "worker")
#: The patient's espeak-ng voice per language: the robot's languages, a female variant.
DEFAULT_VOICES = {"en": "gmw/en-us+f5", "es": "roa/es+f5", "fr": "roa/fr+f5"}
_FRAME = 0.02  # seconds a frame, to find the active speech
_ACTIVE_DB = 30.0  # frames within this many dB of the loudest are speech
_PEAK = 0.97 * 32767  # the mix is scaled down (SNR kept) rather than clipped


class SpokenPatientASR(ScriptedASR):
    """A scripted patient whose words are synthesised, made noisy and recognised.

    Options (with ScriptedASR's ``responses`` and ``exhausted``):
        snr_db: speech-to-noise ratio in dB (default 20; may be negative).
        noise: "white" (default) or "pink" (1/f, closer to a room's babble).
        seed: the noise generator's seed (default 0).
        voice: the patient's espeak-ng voice: a variant for every language
            ("f3" or "+f3": ``gmw/en-us+f3``...), a voice id used for every
            language ("gmw/en-gb+f2"), or ``{lang: voice id}`` over the defaults
            (``gmw/en-us+f5``, ``roa/es+f5``, ``roa/fr+f5``: of the female
            variants, f5 is the one pocketsphinx hears best, see
            ``tools/bench_asr.py``).
        rate: the patient's speaking rate, words per minute (default 150).
        level_db: the speech's active level in dBFS (default -26). With the
            recogniser's silence threshold (pocketsphinx: -40 dBFS) this sets
            from which SNR the noise alone counts as sound (below 14 dB here).
        pad: seconds of silence (then noise) each side of the speech (default 0.5).
        recognizer: the ASR backend that hears the WAV (default "pocketsphinx");
            it must recognise WAV files.
        recognizer_options: its options (``{min_coverage: 0.5}``, a model...).
        synth: how the words are synthesised: "command" (the ``espeak-ng``
            command, a process an utterance: the same words always give the
            same audio), "worker" (the robot voice's engine,
            :class:`~hal.tts.espeak.EspeakTTS`, through pyttsx3: its audio
            varies from one utterance to the next) or "auto" (default: the
            command if it is on PATH, else the worker, with a note).
        cache: the worker's audio cache (see :class:`hal.tts.espeak.EspeakTTS`).
        keep: a folder to keep every mixed WAV in (``0001-<text>.wav``), to listen to.

    Raises:
        BackendUnavailable: espeak-ng (its command, or its library with pyttsx3)
            or pocketsphinx is missing.
        DeviceError: an unknown voice or variant.
        ValueError: a bad option.
    """

    capabilities = ScriptedASR.capabilities + (WavRecognizer,)
    supports = frozenset({"listen", "script", "wav", "grammar", "noise"})

    def __init__(self, *, clock: Clock | None = None, emit: Any = None,
                 responses: Iterable[Mapping[str, Any]] | None = None,
                 exhausted: str = "silence", snr_db: float = 20.0, noise: str = "white",
                 seed: int = 0, voice: str | Mapping[str, str] | None = None, rate: int = 150,
                 level_db: float = -26.0, pad: float = 0.5, recognizer: str = "pocketsphinx",
                 recognizer_options: Mapping[str, Any] | None = None,
                 synth: str = "auto", cache: str | Path | bool | None = True,
                 keep: str | Path | None = None,
                 **options: Any) -> None:
        if noise not in NOISES:
            raise ValueError(f"noise must be one of {', '.join(NOISES)}, not {noise!r}")
        if isinstance(snr_db, bool) or not isinstance(snr_db, (int, float)):
            raise ValueError(f"snr_db is a number of dB, not {snr_db!r}")
        if synth not in SYNTHS:
            raise ValueError(f"synth must be one of {', '.join(SYNTHS)}, not {synth!r}")
        if not -60.0 <= float(level_db) <= 0.0:
            raise ValueError(f"level_db must be -60 to 0 dBFS, not {level_db}")
        if not 0.0 <= float(pad) <= 5.0:
            raise ValueError(f"pad must be 0-5 seconds, not {pad}")
        super().__init__(clock=clock, emit=emit, responses=responses, exhausted=exhausted,
                         **options)
        self.snr_db = float(snr_db)
        self.noise = noise
        self.seed = int(seed)
        self.level_db = float(level_db)
        self.pad = float(pad)
        self.keep = Path(keep) if keep is not None else None
        self.spoken = 0  # utterances synthesised and recognised so far
        self._rng = np.random.default_rng(self.seed)
        self._lock = threading.Lock()
        self._grammar: QuestionGrammar | None = None  # the grammar of the listen in progress
        self._scratch = Path(tempfile.mkdtemp(prefix="clarc-spoken-"))
        self._remove_scratch = weakref.finalize(self, shutil.rmtree, str(self._scratch), True)
        self._recognizer: Any = None
        self._tts: Any = None
        try:
            self._recognizer = _make_recognizer(recognizer, dict(recognizer_options or {}))
            self._tts, note = _make_voice(self.clock, patient_voices(voice), int(rate), cache,
                                          synth)
        except BaseException:
            self.close()
            raise
        if note:
            self.notes.append(note)
        self.voices: dict[str, str] = dict(self._tts.voices)
        self.languages = frozenset(self._recognizer.languages) & frozenset(self.voices)

    # -- hearing what the patient says -----------------------------------------

    def hear(self, text: str, grammar: QuestionGrammar, *, snr_db: float | None = None,
             noise: str | None = None, seed: Any = None) -> Recognition:
        """Say ``text`` in the patient's voice, add noise, and recognise it with ``grammar``.

        Nothing is reported (``listen`` reports); ``after`` is the recording's
        length. ``snr_db`` and ``noise`` override the device's for this one;
        ``seed`` (anything ``numpy.random.default_rng`` takes) draws its noise
        from a generator of its own instead of the device's (a benchmark's
        phrase gets the same noise however the phrases are split up).

        Raises:
            BackendUnavailable: no model for the grammar's language.
            DeviceError: espeak-ng failed.
        """
        self._check_language(grammar)
        noise = noise or self.noise
        if noise not in NOISES:
            raise ValueError(f"noise must be one of {', '.join(NOISES)}, not {noise!r}")
        snr = self.snr_db if snr_db is None else float(snr_db)
        with self._lock:
            self.spoken += 1
            number = self.spoken
            clean = self._scratch / f"{number}-clean.wav"
            mixed = self._scratch / f"{number}.wav"
            try:
                self._tts.synthesize(text, grammar.lang, path=clean)
                if self._tts.degraded is not None:
                    raise DeviceError(f"the patient's voice failed: {self._tts.degraded}")
                speech = read_wav(clean, RATE)
                if len(speech) == 0 or not np.any(speech):
                    return Recognition(Kind.SILENCE)  # nothing to say ("says": "...")
                rng = self._rng if seed is None else np.random.default_rng(seed)
                _write_wav(mixed, mix(speech, snr, rng, noise=noise,
                                      pad=int(self.pad * RATE), level_db=self.level_db))
                if self.keep is not None:
                    self.keep.mkdir(parents=True, exist_ok=True)
                    shutil.copyfile(mixed, self.keep / f"{number:04d}-{_slug(text)}.wav")
                return self._recognizer.recognize_wav(mixed, grammar)
            finally:
                clean.unlink(missing_ok=True)
                mixed.unlink(missing_ok=True)

    # -- ScriptedASR's hooks ---------------------------------------------------

    def _listen(self, grammar: QuestionGrammar, timeout: float) -> Recognition:
        self._grammar = grammar
        try:
            return super()._listen(grammar, timeout)
        finally:
            self._grammar = None

    def _after(self, seconds: float, rec: Recognition) -> Recognition:
        """ScriptedASR hands every outcome of a listen here, once, before it is
        delivered: a scripted one (not silence) is replaced by what is heard when
        its words are said (its ``text`` is them: the option's text, the command's
        phrase, the ``says`` text normalized)."""
        if rec.kind is not Kind.SILENCE and self._grammar is not None:
            heard = self.hear(rec.text, self._grammar)
            log.debug("said %r, heard %s %r (%r)", rec.text, heard.kind, heard.text, heard.value)
            rec = Recognition(heard.kind, heard.value, heard.text,
                              min(rec.confidence, heard.confidence))
        return super()._after(seconds, rec)  # the scripted delay, nothing else

    def _recognize_wav(self, path: Path, grammar: QuestionGrammar) -> Recognition:
        return self._recognizer.recognize_wav(path, grammar)

    def close(self) -> None:
        super().close()
        for device in (self._tts, self._recognizer):
            if device is not None:
                device.close()
        self._remove_scratch()


# -- noise ---------------------------------------------------------------------

def mix(speech: np.ndarray, snr_db: float, rng: np.random.Generator, *, noise: str = "white",
        pad: int = 0, level_db: float | None = None) -> np.ndarray:
    """``speech`` (int16) at ``level_db`` dBFS, padded with ``pad`` samples of silence each
    side, plus noise at ``snr_db``.

    The signal's power is the mean power of its active frames (20 ms, within
    30 dB of the loudest); the noise's, over the whole result, is that over
    10^(snr/10). A mix that would clip is scaled down as a whole (the SNR holds).
    ``level_db`` None keeps the speech's own level.
    """
    x = speech.astype(np.float64)
    power = _active_power(x)
    if power <= 0.0:
        return np.zeros(len(x) + 2 * pad, dtype=np.int16)
    if level_db is not None:
        gain = 32768.0 * 10 ** (level_db / 20) / np.sqrt(power)
        x, power = x * gain, power * gain ** 2
    x = np.concatenate([np.zeros(pad), x, np.zeros(pad)])
    n = _noise(len(x), rng, noise)
    x = x + n * np.sqrt(power / 10 ** (snr_db / 10) / max(float(np.mean(n ** 2)), 1e-12))
    peak = float(np.max(np.abs(x)))
    if peak > _PEAK:
        x *= _PEAK / peak
    return np.round(x).astype(np.int16)


def _active_power(x: np.ndarray) -> float:
    n = int(_FRAME * RATE)
    count = len(x) // n
    if count == 0:
        return float(np.mean(x ** 2)) if len(x) else 0.0
    frames = np.mean(x[: count * n].reshape(count, n) ** 2, axis=1)
    loudest = float(frames.max())
    if loudest <= 0.0:
        return 0.0
    return float(frames[frames >= loudest * 10 ** (-_ACTIVE_DB / 10)].mean())


def _noise(n: int, rng: np.random.Generator, kind: str) -> np.ndarray:
    white = rng.standard_normal(n)
    if kind == "white" or n < 2:
        return white
    spectrum = np.fft.rfft(white)
    f = np.fft.rfftfreq(n, 1.0 / RATE)
    f[0] = f[1]
    pink = np.fft.irfft(spectrum / np.sqrt(f), n)  # power falls 3 dB an octave
    return pink / np.sqrt(np.mean(pink ** 2))


def _write_wav(path: Path, samples: np.ndarray) -> None:
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(RATE)
        w.writeframes(samples.astype("<i2").tobytes())


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in text)[:40] or "_"


# -- the devices it is made of -------------------------------------------------------

def patient_voices(voice: str | Mapping[str, str] | None) -> dict[str, str]:
    """The ``voice`` option as ``{lang: espeak voice id}``."""
    if voice is None:
        return dict(DEFAULT_VOICES)
    if isinstance(voice, Mapping):
        return {**DEFAULT_VOICES, **{str(k): str(v) for k, v in voice.items()}}
    if not isinstance(voice, str) or not voice.strip("+ "):
        raise ValueError(f"voice is a variant ('f3'), a voice id or {{lang: voice id}}, "
                         f"not {voice!r}")
    if "/" in voice:  # a whole voice id, for every language
        return {lang: voice for lang in DEFAULT_VOICES}
    variant = voice.strip().lstrip("+")
    return {lang: v.split("+")[0] + "+" + variant for lang, v in DEFAULT_VOICES.items()}


def _variants() -> set[str] | None:
    """espeak-ng's voice variants ("f3", "klatt"...), or None when the command is not here."""
    if shutil.which("espeak-ng") is None:
        return None
    try:
        out = subprocess.run(["espeak-ng", "--voices=variant"], capture_output=True, text=True,
                             timeout=10, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return set(re.findall(r"!v/(\S+)", out))


class EspeakCommand:
    """The ``espeak-ng`` command: a process of its own for each utterance.

    The voice's long-lived worker (:class:`hal.tts.espeak.EspeakTTS`, libespeak-ng
    through pyttsx3) renders the same sentence a little differently each time
    (three renderings, three different WAVs, even in the robot's plain
    ``gmw/en-us``: espeak-ng keeps state from one utterance to the next); the
    command renders it the same, byte for byte. So the patient says a phrase
    the same way whatever was said before it, and a run can be repeated.
    About 25 ms an utterance.

    Raises:
        DeviceError: a voice espeak-ng does not have.
    """

    degraded: str | None = None  # what a TTS says once it has failed (this never degrades)

    def __init__(self, voices: Mapping[str, str], rate: int, command: str = "espeak-ng") -> None:
        if not 80 <= int(rate) <= 450:
            raise ValueError(f"espeak rate must be 80-450 words per minute, not {rate}")
        self.voices = dict(voices)
        self.rate = int(rate)
        self.command = command
        for lang, voice in self.voices.items():  # fails now on a voice it does not have
            self._run(voice, "a", None)

    def synthesize(self, text: str, lang: str, path: str | Path) -> Path:
        """Say ``text`` in ``lang``'s voice into the WAV ``path`` (22050 Hz, 16-bit mono)."""
        try:
            voice = self.voices[lang]
        except KeyError:
            raise DeviceError(f"the patient has no voice for {lang!r}") from None
        self._run(voice, text, Path(path))
        return Path(path)

    def _run(self, voice: str, text: str, path: Path | None) -> None:
        argv = [self.command, "-v", voice, "-s", str(self.rate), "--stdin"]
        argv += ["-w", str(path)] if path is not None else ["-q"]
        try:
            done = subprocess.run(argv, input=" ".join(text.split()).encode("utf-8"),
                                  capture_output=True, timeout=30)
        except (OSError, subprocess.SubprocessError) as e:
            raise DeviceError(f"{self.command} failed to say {text[:40]!r}: {e}") from e
        problem = done.stderr.decode(errors="replace").strip()
        if done.returncode != 0 or (path is not None and not path.is_file()):
            raise DeviceError(f"{self.command} -v {voice}: {problem or f'exit {done.returncode}'} "
                              f"(see `espeak-ng --voices`)")
        if problem:
            log.debug("%s -v %s: %s", self.command, voice, problem)

    def close(self) -> None:
        pass


def _make_voice(clock: Clock, voices: dict[str, str], rate: int, cache: Any,
                synth: str) -> tuple[Any, str | None]:
    """The patient's voice (the command, or the TTS worker), and a note if it is not reproducible.

    espeak-ng lists no variants, but takes "voice+variant": the variants are
    checked against ``espeak-ng --voices=variant``, and the worker is made with
    the base voices (which it checks) and then given the variants.
    """
    command = shutil.which("espeak-ng")
    if synth == "command" and command is None:
        raise BackendUnavailable("asr backend 'spoken' says the patient's words with the "
                                 "espeak-ng command, which is not on PATH: apt install espeak-ng")
    variants = _variants()
    for lang, v in voices.items():
        variant = v.partition("+")[2]
        if variant and variants is not None and variant not in variants:
            raise DeviceError(f"espeak-ng has no voice variant {variant!r} (voice {v!r} for "
                              f"{lang}); see `espeak-ng --voices=variant`")
    if command is not None and synth in ("auto", "command"):
        return EspeakCommand(voices, rate, command), None
    try:
        tts = EspeakTTS(clock=clock, sound="off", rate=rate, cache=cache,
                        voices={lang: v.partition("+")[0] for lang, v in voices.items()})
    except BackendUnavailable as e:
        raise BackendUnavailable(f"asr backend 'spoken' says the patient's words with "
                                 f"espeak-ng, which cannot run here: {e}") from e
    tts.voices.update(voices)
    return tts, ("the patient's words are said by espeak-ng's library (no espeak-ng command "
                 "here), whose audio differs a little from one utterance to the next: runs are "
                 "not exactly reproducible" if synth == "auto" else None)


def _make_recognizer(name: str, options: dict[str, Any]) -> Any:
    """The backend that hears the mixed WAVs, on a clock of its own (it reports nothing)."""
    if name == "spoken":
        raise ValueError("the spoken patient's recognizer cannot be 'spoken' itself")
    try:
        cls = backend_class("asr", name)
        if WavRecognizer not in cls.capabilities:
            raise ValueError(f"asr backend {name!r} cannot recognise WAV files; use "
                             f"pocketsphinx or vosk as the spoken patient's recognizer")
        return cls(clock=WallClock(), emit=None, **options)
    except BackendUnavailable as e:
        raise BackendUnavailable(f"asr backend 'spoken' hears the patient with {name}: {e}"
                                 ) from e
