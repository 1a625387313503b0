"""results.json: what the session found, read from the DSR and the journal (DESIGN.md's format).

The items' outcomes are the DSR's (PELEA's record_answer and skip_item
rules wrote them); the contingencies are counted from the runtime's
records, so the results say what happened, not what was planned.
"""

from __future__ import annotations

from typing import Any, Iterable, Mapping

from clarc.dsr.graph import DSRGraph
from clarc.pelea.observed import describe_seen, strokes_of
from clarc.session.states import RESOLVED, ItemStatus

DRAWN = ("copying", "writing")
"""The observed items drawn on the tablet: their strokes are kept as an image (``drawings/<item>.png``)."""


def item_results(g: DSRGraph, test: str = "test") -> dict[str, dict[str, Any]]:
    """Each item of the test, in the protocol's order, as results.json writes it."""
    items = sorted((g.get_node(e.dst) for e in g.get_edges(test, label="has")
                    if g.get_node(e.dst).type == "item"), key=lambda n: n.attrs.get("order", 0))
    out: dict[str, dict[str, Any]] = {}
    for n in items:
        a = n.attrs
        status = ItemStatus(a["status"]) if a.get("status") in RESOLVED else \
            ItemStatus.UNFINISHED if a.get("tries") else ItemStatus.NOT_ASKED  # asked when it stopped
        answered = status == ItemStatus.ANSWERED
        r: dict[str, Any] = {
            "status": status, "option": a.get("option") if answered else None,
            "score": a.get("score") if answered else None, "by": a.get("by") if answered else None,
            "tries": int(a.get("tries") or 0)}
        if a.get("open") is True and answered:  # an open question: the words the patient said
            hears = list(a.get("hears") or [])
            r["heard"] = " ".join(str(hears[i - 1]) for i in a.get("heard") or []
                                  if isinstance(i, int) and 0 < i <= len(hears))
        if a.get("pictures") and status != ItemStatus.NOT_ASKED:  # what the panel showed (naming, copying)
            r["pictures"] = [str(p) for p in a["pictures"]]
        kind = a.get("observe")
        if kind and status in (ItemStatus.ANSWERED, ItemStatus.PENDING_REVIEW):
            # What the robot saw (the camera, the body tracker, the tablet), in words; a drawing's image.
            r["observed"] = str(kind)
            r["seen"] = describe_seen(str(kind), a.get("seen"))
            if kind in DRAWN and strokes_of(a.get("seen")):
                r["drawing"] = f"drawings/{a.get('id', n.name)}.png"
            if status == ItemStatus.PENDING_REVIEW:
                r["by"] = a.get("by")
        if status == ItemStatus.PENDING_REVIEW:
            r["max_score"] = a.get("max_score")
        out[str(a.get("id", n.name))] = r
    return out


def drawings(g: DSRGraph, test: str = "test") -> dict[str, list[list[tuple[float, float]]]]:
    """The strokes of each item drawn on the tablet (copying, writing), by item id."""
    out = {}
    for e in g.get_edges(test, label="has"):
        a = g.get_node(e.dst).attrs
        if a.get("observe") in DRAWN and (strokes := strokes_of(a.get("seen"))):
            out[str(a.get("id", e.dst))] = strokes
    return out


def count(records: Iterable[Mapping[str, Any]], agent: str, rule: str, phase: str = "done") -> int:
    return sum(1 for r in records if r.get("kind") == "firing" and r.get("agent") == agent
               and r.get("rule") == rule and r.get("phase") == phase)


CALLS = {("pelea", "call"), (None, "call_clinician")}
"""The actions that call the clinician: PELEA's ``call``, and the grammar-only
``call_clinician`` of any agent."""


def clinician_calls(records: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Each time the clinician was called: when, by which agent and rule, and why
    (the session's own calls, ``{"kind": "call"}`` records, have no rule)."""
    out = []
    for r in records:
        if r.get("kind") == "call":
            out.append({"time": r.get("time"), "agent": r.get("agent") or "session", "rule": None,
                        "reason": str(r.get("reason") or "")})
            continue
        action = r.get("action") if r.get("kind") == "firing" and r.get("phase") == "done" else None
        if not isinstance(action, Mapping):
            continue
        if (r.get("agent"), action.get("name")) in CALLS or (None, action.get("name")) in CALLS:
            args = action.get("args") if isinstance(action.get("args"), Mapping) else {}
            out.append({"time": r.get("time"), "agent": r.get("agent"), "rule": r.get("rule"),
                        "reason": str(args.get("reason", ""))})
    return out


def falls(records: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Each fall the Safety agent saw (its ``patient_fell`` rule), and when the clinician
    acknowledged the call (the next ``{"kind": "clinician", "event": "ack"}``)."""
    out: list[dict[str, Any]] = []
    for r in records:
        if r.get("kind") == "firing" and r.get("agent") == "safety" and r.get("rule") == "patient_fell" \
                and r.get("phase") == "done":
            out.append({"time": r.get("time"), "acknowledged": False, "acknowledged_at": None})
        elif r.get("kind") == "clinician" and r.get("event") == "ack" and out and not out[-1]["acknowledged"]:
            out[-1].update(acknowledged=True, acknowledged_at=r.get("time"))
    return out


def collect(g: DSRGraph, records: list[Mapping[str, Any]], *, protocol: str, patient: str, lang: str,
            max_total: int, started: str, ended: str, duration_s: float, band: str | None = None,
            status: str = "done", reason: str | None = None, scenario: str | None = None,
            who: Mapping[str, str] | None = None) -> dict[str, Any]:
    items = item_results(g)
    for item, r in items.items():  # who answered: the patient, or a relative for them (after "by")
        if r["status"] == ItemStatus.ANSWERED:
            tries = r.pop("tries")
            r.update(who=(who or {}).get(item, "patient"), tries=tries)
    total = sum(i["score"] or 0 for i in items.values() if i["status"] == ItemStatus.ANSWERED)
    plans = [r for r in records if r.get("kind") == "plan"]
    failures = [r for r in records if r.get("kind") == "firing" and r.get("phase") == "failed"]
    calls = clinician_calls(records)
    out: dict[str, Any] = {
        "protocol": protocol, "patient": patient, "lang": lang, "items": items,
        "total": total, "max_total": max_total,
        "answered": sum(i["status"] == ItemStatus.ANSWERED for i in items.values()),
        "skipped": sum(i["status"] == ItemStatus.SKIPPED for i in items.values()),
        "pending_review": sum(i["status"] == ItemStatus.PENDING_REVIEW for i in items.values()),
        "clinician_called": g.get_edge("robot", "clinician", "calls") is not None or bool(calls),
        "clinician_calls": calls,
        "patient_lost": count(records, "person", "person_left"),
        "started": started, "ended": ended, "duration_s": round(duration_s, 3),
        "status": status,
        "band": band,
        "contingencies": {
            "silences": count(records, "speech", "no_answer"),
            "misheard": count(records, "speech", "misheard"),
            "help_requests": count(records, "speech", "asks_for_help"),
            "replans": sum(1 for r in plans if r.get("event") == "replanned"),
            "agent_failures": len(failures),
        },
    }
    out["falls"] = falls(records)
    stopped = [r for r in records if r.get("kind") == "error" and r.get("phase") == "runaway"]
    if stopped:  # agents whose rules re-enabled themselves (see clarc.agents.runtime)
        out["agents_stopped"] = [{"agent": r.get("agent"), "time": r.get("time"), "rules": r.get("rule")}
                                 for r in stopped]
    if reason:
        out["reason"] = reason
    if scenario:
        out["scenario"] = scenario
    return out
