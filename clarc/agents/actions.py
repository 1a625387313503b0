"""The actions any agent has without Python: call the clinician, a journal note, a wait.

A grammar-only agent (``clarc run --agent FILE.yaml``, or a declaration
without ``module``) acts with these alone; an agent with a module has them
too, beside its own. Their firings are journalled like any other.

- ``call_clinician(reason='...')``: an urgent message to the clinician in
  the store; results.json (``clinician_calls``) and the report keep the
  reason and who called. The action's result is the message sent.
- ``note(text='...')``: a ``{"kind": "note", "agent", "text"}`` journal record.
- ``wait(seconds=N)``: ends after N seconds (virtual or real).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

from clarc.agents.catalog import GRAMMAR_ONLY
from clarc.agents.runtime import ActionFailed, After, Done, Handler

__all__ = ["GRAMMAR_ONLY", "AgentEnv", "grammar_only_handlers"]

MAX_WAIT_S = 24 * 3600.0


@dataclass
class AgentEnv:
    """What an agent's factory may use: the devices, the session's settings and services.

    Attributes:
        devices: role -> device (a missing role leaves out the agents that need it).
        lang: the session's language.
        out: the session's output folder (None: nothing is written).
        options: per-agent settings (``perception_period``, ``video_fps``, ``video_size``).
        call: sends the clinician an urgent message, returns it (None: no store).
        services: what the session gives particular agents (PELEA's store, notify, ...).
        provided: what factories hand back to the session (e.g. PELEA's executive).
    """

    devices: Mapping[str, Any]
    lang: str = "en"
    out: Path | None = None
    options: dict[str, Any] = field(default_factory=dict)
    call: Callable[[str], str] | None = None
    services: dict[str, Any] = field(default_factory=dict)
    provided: dict[str, Any] = field(default_factory=dict)


def grammar_only_handlers(agent: str, env: AgentEnv) -> dict[str, Handler]:
    """The grammar-only actions' handlers for ``agent``."""

    def call_clinician(ctx: Any, reason: str) -> Done:
        text = str(reason).strip()
        if not text:
            raise ActionFailed("call_clinician needs a reason")
        message = env.call(text) if env.call is not None else f"{agent} calls the clinician: {text}"
        return Done(message)

    def note(ctx: Any, text: str) -> None:
        ctx.runner.runtime.note({"kind": "note", "agent": agent, "text": str(text)})

    def wait(ctx: Any, seconds: Any) -> After:
        if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) \
                or not math.isfinite(seconds) or not 0 <= seconds <= MAX_WAIT_S:
            raise ActionFailed(f"wait needs seconds between 0 and {MAX_WAIT_S:g}, not {seconds!r}")
        return After(float(seconds))

    return {"call_clinician": call_clinician, "note": note, "wait": wait}
