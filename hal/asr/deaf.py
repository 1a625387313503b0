"""A recogniser with no microphone: every listen hears silence at its timeout.

For a robot whose patient answers on a screen only (the web tablet, the
chest panel): the Speech agent listens as it always does, and the listen
ends as a real recogniser's would in a quiet room, with ``silence()`` when
its timeout is up. On a real clock :meth:`~hal.asr.ASR.listen` blocks for
the timeout (closing the device ends it at once); on a virtual one it
returns at once and the silence is reported when the clock gets there.

It is not scripted (no :class:`~hal.capabilities.ScriptableRecognizer`): a
session with it starts no simulated patient, a person answers.

>>> from hal.asr.grammar import QuestionGrammar
>>> from hal.clock import VirtualClock
>>> clock, events = VirtualClock(), []
>>> asr = DeafASR(clock=clock, emit=events.append)
>>> asr.listen(QuestionGrammar(["yes", "no"]), timeout=8.0).kind.value
'silence'
>>> clock.advance(8.0), [(str(e), e.time) for e in events]
(8.0, [('asr.silence()', 8.0)])
"""

from __future__ import annotations

import threading
from typing import Any

from hal.asr.base import ASR
from hal.asr.grammar import Kind, QuestionGrammar, Recognition
from hal.base import Sink
from hal.clock import Clock

__all__ = ["DeafASR"]


class DeafASR(ASR):
    """Listens, hears nothing, reports ``silence()`` at the timeout, in any language."""

    supports = frozenset({"listen"})

    def __init__(self, *, clock: Clock | None = None, emit: Sink | None = None, **options: Any) -> None:
        super().__init__(clock=clock, emit=emit, **options)
        self._closed = threading.Event()

    def close(self) -> None:
        self._closed.set()  # wakes a listen waiting on a real clock
        super().close()

    def _listen(self, grammar: QuestionGrammar, timeout: float) -> Recognition:
        if not self.clock.virtual:
            self._closed.wait(timeout)
        return Recognition(Kind.SILENCE, after=round(timeout, 3))
