"""A session's transcript: one line per utterance or act, from its journal.

>>> print(transcript([
...     {"kind": "firing", "time": 3.0, "agent": "speech", "rule": "start_speaking",
...      "phase": "start", "action": {"name": "say", "args": {"text": "Do you need help to eat?"}}},
...     {"kind": "firing", "time": 71.25, "agent": "speech", "rule": "got_answer",
...      "phase": "done", "bindings": {"value": 2}}]))
[00:03.0] CLARC: Do you need help to eat?
[01:11.2] Patient (voice): option 2
"""

from __future__ import annotations

from typing import Any, Iterable, Mapping

from clarc.session.timeline import session_origin

#: Rules whose completion is the patient answering: (agent, rule) -> (channel, binding).
ANSWERS = {("speech", "got_answer"): ("voice", "value"),
           ("panel", "touched_option"): ("touch", "option"),
           ("tablet", "pressed_button"): ("tablet", "option")}


def clock(t: float) -> str:
    """``[mm:ss.s]`` for ``t`` seconds.

    >>> clock(59.96), clock(754.5)
    ('[01:00.0]', '[12:34.5]')
    """
    tenths = round(max(t, 0.0) * 10)
    minutes, tenths = divmod(tenths, 600)
    return f"[{minutes:02d}:{tenths // 10:02d}.{tenths % 10}]"


def transcript(records: Iterable[Mapping[str, Any]]) -> str:
    """The transcript of a session's journal records, one line each, in journal order."""
    return "\n".join(transcript_lines(records))


def transcript_lines(records: Iterable[Mapping[str, Any]]) -> list[str]:
    """The transcript's lines; records that say nothing to a reader give none."""
    records = list(records)
    origin = session_origin(records)
    lines: list[str] = []
    now = 0.0
    for r in records:
        t = r.get("time")
        if isinstance(t, (int, float)):
            now = max(now, float(t) - origin)
        text = describe(r)
        if text:
            lines.append(f"{clock(now)} {text}")
    return lines


def describe(r: Mapping[str, Any]) -> str | None:
    """What one record tells a reader of the transcript, or ``None``."""
    kind = r.get("kind")
    if kind == "firing":
        return _firing(r)
    if kind == "plan":
        if r.get("event") == "replanned":
            return f"PELEA replanned: {r.get('reason') or 'no reason given'}"
        if r.get("event") == "failed":
            return f"PELEA found no plan: {r.get('reason') or 'no reason given'}"
        return None
    if kind == "patient":
        detail = r.get("detail") or r.get("event")
        item = r.get("item")
        return f"(patient{f', {item}' if item else ''}) {detail}" if detail else None
    if kind == "session":
        event = r.get("event")
        if event == "start":
            return (f"Session started: protocol {r.get('protocol')}, patient {r.get('patient')}, "
                    f"language {r.get('lang')}")
        return {"end": "Session ended", "resume": "Session resumed"}.get(str(event))
    if kind == "error":
        return f"Failure in {r.get('agent')}.{r.get('rule')}: {r.get('message', '')}"
    return None


def _firing(r: Mapping[str, Any]) -> str | None:
    agent, rule, phase = str(r.get("agent")), str(r.get("rule")), r.get("phase")
    bindings = r.get("bindings") or {}
    if phase == "failed":
        return f"Failure in {agent}.{rule}: {r.get('error') or 'failed'}"
    if (agent, rule) == ("speech", "start_speaking"):
        if phase != "start":
            return None
        text = ((r.get("action") or {}).get("args") or {}).get("text", "")
        return f"CLARC: {text}"
    if phase != "done":
        return None
    if (agent, rule) in ANSWERS:
        channel, var = ANSWERS[(agent, rule)]
        return f"Patient ({channel}): option {bindings.get(var, '?')}"
    if (agent, rule) == ("speech", "no_answer"):
        return "Patient: silence"
    if (agent, rule) == ("speech", "misheard"):
        return f"Patient (voice, not understood): {bindings.get('heard', '')!r}"
    if (agent, rule) == ("speech", "asks_for_help"):
        what = bindings.get("what")
        return f"Patient asks for help: {what}" if what else "Patient asks for help"
    if agent == "person" and rule == "person_left":
        return "Patient left the view"
    if agent == "person" and rule in ("person_found", "person_spotted"):
        return "Patient came back"
    if agent == "pelea":
        item = bindings.get("item")
        if rule == "call_clinician":
            return "Clinician called"
        if rule == "skip_item" and item is not None:
            return f"Item {item} skipped"
        if rule == "notify_clinician":
            return "Clinician notified of the results"
    return None
