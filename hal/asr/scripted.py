"""A recognizer that hears what a scenario says the patient says.

Responses are queued with :meth:`ScriptedASR.script` and consumed one per
:meth:`listen`::

    {"answer": 2}                    # option 2, with its text
    {"says": "help"}                 # through the grammar: command help
    {"says": "banana"}               # unrecognised
    {"command": "repeat"}            # a command by name
    {"silent": True}                 # nothing: silence at the timeout
    {"answer": 3, "after": "2s"}     # said 2 s after listening starts
    {"says": "help", "then": {"answer": 2}}   # two listens

A response is due ``after`` seconds (alias ``delay``; a number or "2s",
"500ms", "1m") after the first listen that meets it. If it is not due
within that listen's timeout the listen hears silence and the response
waits for the next one, still due at the same moment: a late answer
arrives during the question's second asking, as it would.

On a real clock ``listen`` sleeps until the response is due; on a virtual
one it returns at once, :attr:`Recognition.after` says when the response is
heard, and the recogniser reports it then, on its clock. With nothing left
to hear, a listen is silence (or, with ``exhausted="error"``, a
:class:`ScriptError`).
"""

from __future__ import annotations

import re
import threading
from collections import deque
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping

from hal.asr.base import ASR
from hal.asr.grammar import Kind, QuestionGrammar, Recognition
from hal.asr.phrases import COMMAND_PHRASES, COMMANDS
from hal.base import HALError
from hal.capabilities import ScriptableRecognizer
from hal.clock import Clock

__all__ = ["ScriptError", "ScriptedASR"]

_KINDS = ("answer", "says", "command", "silent")
_KEYS = frozenset({*_KINDS, "after", "delay", "confidence", "by", "then"})


class ScriptError(HALError, ValueError):
    """A scripted response is malformed, or the script ran out (``exhausted="error"``)."""


@dataclass
class _Response:
    kind: str  # one of _KINDS
    value: Any
    delay: float
    confidence: float
    due: float | None = None  # clock time, set by the first listen that meets it


class ScriptedASR(ASR):
    """Recognitions from a scenario instead of a microphone.

    Options:
        responses: an initial script (see :meth:`script`).
        exhausted: "silence" (default) or "error" when the script runs out.
    """

    capabilities = ASR.capabilities + (ScriptableRecognizer,)
    supports = frozenset({"listen", "script"})

    def __init__(self, *, clock: Clock | None = None, emit: Any = None,
                 responses: Iterable[Mapping[str, Any]] | None = None,
                 exhausted: str = "silence", **options: Any) -> None:
        super().__init__(clock=clock, emit=emit, **options)
        if exhausted not in ("silence", "error"):
            raise ScriptError(f"exhausted must be 'silence' or 'error', not {exhausted!r}")
        self.exhausted = exhausted
        self._queue: deque[_Response] = deque()
        self._closed = threading.Event()
        self.heard = 0  # listens answered so far
        # Called at the start of every listen, before the script is read: a
        # patient simulated in another process hands its script over there.
        self.before_listen: Callable[[], None] | None = None
        if responses:
            self.script(responses)

    def script(self, responses: Iterable[Mapping[str, Any]]) -> None:
        """Queue responses (checked now, so a bad scenario fails before it runs).

        Raises:
            ScriptError: an unknown key, not exactly one of answer / says /
                command / silent, or a bad value.
        """
        parsed: list[_Response] = []
        for response in responses:
            parsed.extend(_parse(response))
        self._queue.extend(parsed)

    def clear(self) -> None:
        """Forget the responses not heard yet."""
        self._queue.clear()

    @property
    def pending(self) -> int:
        """Responses not heard yet."""
        return len(self._queue)

    def close(self) -> None:
        self._closed.set()  # wakes a listen sleeping on a real clock

    def _listen(self, grammar: QuestionGrammar, timeout: float) -> Recognition:
        if self.before_listen is not None:
            self.before_listen()
        now = self.clock.now()
        if not self._queue:
            if self.exhausted == "error":
                raise ScriptError(f"the script has no response left for listen "
                                  f"#{self.heard + 1} ({grammar!r})")
            return self._after(timeout, Recognition(Kind.SILENCE))
        response = self._queue[0]
        if response.kind == "silent":
            self._queue.popleft()
            self.heard += 1
            return self._after(timeout, Recognition(Kind.SILENCE))
        if response.due is None:
            response.due = now + response.delay
        wait = max(0.0, response.due - now)
        if wait > timeout:  # not said in time: silence, the response stays due
            return self._after(timeout, Recognition(Kind.SILENCE))
        rec = _recognize(response, grammar)
        self._queue.popleft()
        self.heard += 1
        return self._after(wait, rec)

    def _after(self, seconds: float, rec: Recognition) -> Recognition:
        """Deliver ``rec`` ``seconds`` after the listen began."""
        if not self.clock.virtual and seconds > 0:
            self._closed.wait(seconds)
        return Recognition(rec.kind, rec.value, rec.text, rec.confidence, round(seconds, 3))


def _recognize(response: _Response, grammar: QuestionGrammar) -> Recognition:
    if response.kind == "answer" and getattr(grammar, "open", False):  # phrase N of an open question
        return grammar.recognition(grammar.option_text(response.value), response.confidence)
    if response.kind == "answer":
        return Recognition(Kind.ANSWER, response.value, grammar.option_text(response.value),
                           response.confidence)
    if response.kind == "command":
        text = COMMAND_PHRASES[grammar.lang][response.value][0]
        return Recognition(Kind.COMMAND, response.value, text, response.confidence)
    return grammar.recognition(str(response.value), response.confidence)


def _parse(response: Mapping[str, Any]) -> list[_Response]:
    """One scenario response (and its ``then`` chain) as queued responses."""
    if not isinstance(response, Mapping):
        raise ScriptError(f"a scripted response is a mapping, not {response!r}")
    unknown = set(response) - _KEYS
    if unknown:
        raise ScriptError(f"unknown key(s) {sorted(unknown)} in {dict(response)!r} "
                          f"(known: {sorted(_KEYS)})")
    kinds = [k for k in _KINDS if k in response]
    if len(kinds) != 1:
        raise ScriptError(f"a response needs exactly one of {', '.join(_KINDS)}: "
                          f"{dict(response)!r}")
    if response.get("by", "voice") != "voice":
        raise ScriptError(f"the scripted ASR only hears voice; route by: {response['by']} "
                          f"answers to that device: {dict(response)!r}")
    kind = kinds[0]
    value = response[kind]
    if kind == "answer" and (isinstance(value, bool) or not isinstance(value, int)
                             or value < 1):
        raise ScriptError(f"answer is an option number from 1: {dict(response)!r}")
    if kind == "command" and value not in COMMANDS:
        raise ScriptError(f"unknown command {value!r} (known: {', '.join(COMMANDS)})")
    if kind == "says" and not isinstance(value, str):
        raise ScriptError(f"says takes a text: {dict(response)!r}")
    if kind == "silent" and value is not True:
        raise ScriptError(f"silent takes true: {dict(response)!r}")
    confidence = float(response.get("confidence", 1.0))
    if not 0.0 <= confidence <= 1.0:
        raise ScriptError(f"confidence must be 0-1: {dict(response)!r}")
    delay = _seconds(response.get("after", response.get("delay", 0.0)))
    parsed = [_Response(kind, value, delay, confidence)]
    if "then" in response:
        parsed.extend(_parse(response["then"]))
    return parsed


def _seconds(value: Any) -> float:
    """2, 2.5, "2s", "500ms", "1m" -> seconds."""
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value >= 0:
        return float(value)
    match = re.fullmatch(r"\s*(\d+(?:\.\d+)?)\s*(ms|s|m|min)?\s*", str(value))
    if not match:
        raise ScriptError(f"a delay is seconds (2, \"2s\", \"500ms\", \"1m\"), not {value!r}")
    number, unit = float(match.group(1)), match.group(2) or "s"
    return number * {"ms": 0.001, "s": 1.0, "m": 60.0, "min": 60.0}[unit]
