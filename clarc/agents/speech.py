"""The Speech agent's actions: say a sentence (TTS), listen for the answer (ASR).

In virtual time ``say`` synthesises the sentence to a WAV with the real TTS
(when it is there) and the action lasts as long as that audio; in real
time it speaks aloud in a worker thread and can be cancelled mid-sentence.
``listen`` asks the recogniser for an answer with the question's grammar;
its answer comes back as an event (``answer``, ``command``,
``unrecognised``, ``silence``) that the grammar's ``on:`` rules match.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any, Callable

from clarc.agents.runtime import ActionContext, After, Agent, AgentRunner, InThread, Outcome, Waiting
from clarc.grammar.model import Grammar
from hal.asr import OpenGrammar, QuestionGrammar
from hal.capabilities import Recognizer, Voice, require


def make_speech(grammar: Grammar, tts: Voice, asr: Recognizer | None = None, *, lang: str = "en",
                audio_dir: str | Path | None = None) -> Agent:
    """The Speech agent over a voice (and optionally a recogniser)."""
    counter = itertools.count(1)
    audio = Path(audio_dir) if audio_dir is not None else None

    def say(ctx: ActionContext, text: str, lang_: str | None = None, **_: Any) -> Outcome:
        language = lang_ or lang
        if ctx.scheduler.virtual:
            wav = None
            if audio is not None:
                audio.mkdir(parents=True, exist_ok=True)
                wav = audio / f"say_{next(counter):03d}.wav"
            speech = tts.synthesize(text, language, path=wav)
            tts.emit("started", text=text)
            return After(seconds=speech.duration, result=speech.duration)
        return InThread(fn=lambda: tts.say(text, language).duration, cancel=tts.cancel)

    def heard(runner: AgentRunner, event: Any) -> None:
        if event.name in ("answer", "command", "unrecognised", "silence"):
            for running in runner.running_actions("listen"):
                running.complete(event.name)

    def setup(runner: AgentRunner) -> None:
        require(tts, Voice, role="tts", needed_by="the Speech agent says its sentences with it")
        if asr is not None:
            require(asr, Recognizer, role="asr", needed_by="the Speech agent listens with it")

    handlers: dict[str, Any] = {"say": lambda ctx, text, lang=None: say(ctx, text, lang)}
    if asr is not None:
        handlers["listen"] = _listen(asr, lang)
    devices: dict[str, Any] = {"tts": tts} | ({"asr": asr} if asr is not None else {})
    return Agent("speech", grammar, handlers, listens=("asr",), devices=devices, setup=setup,
                 on_event=heard)


def _listen(asr: Recognizer, lang: str) -> Callable[..., Outcome]:
    """The ``listen`` action: ask the recogniser, with the question's grammar."""
    def listen(ctx: ActionContext, options: list[Any] | None = None, hears: list[Any] | None = None,
               **_: Any) -> Outcome:
        # The action ends when the recogniser reports (see heard() above), so
        # the answer's rules see a finished listen, not a pre-empted one.
        # An open question (no options read out) hears what the patient says.
        grammar: Any = OpenGrammar([str(h) for h in hears], lang=lang) if hears else \
            QuestionGrammar([str(o) for o in (options or [])], lang=lang)
        if ctx.scheduler.virtual:
            asr.listen(grammar, timeout=8.0)  # it reports what it hears when it is heard
            return Waiting()
        return InThread(fn=lambda: str(asr.listen(grammar, timeout=8.0).kind))
    return listen
