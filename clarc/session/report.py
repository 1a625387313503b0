"""The report a clinician reads after a session: one self-contained HTML page.

Built from ``results.json`` (see DESIGN.md, "Session engine") and the
session's journal records: a header, the items' table, the total and its
interpretation band, the contingencies met, a timeline (inline SVG from
:mod:`clarc.session.timeline_svg`, no external assets) and the transcript.
Every string that comes from the session is escaped.
"""

from __future__ import annotations

import re
from datetime import datetime
from html import escape
from pathlib import Path
from typing import Any, Mapping, Sequence

from clarc.session.timeline import Timeline
from clarc.session.timeline_svg import timeline_svg
from clarc.session.transcript import clock, transcript

CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 64em; color: #222; }
h1 { margin-bottom: .2em; } .meta { color: #555; margin-top: 0; }
table { border-collapse: collapse; width: 100%; margin: 1em 0; }
th, td { border: 1px solid #ccc; padding: .3em .6em; text-align: left; }
th { background: #f2f2f2; } td.num { text-align: right; }
tr.pending_review td { background: #eef4ff; }
tr.unseen td { background: #fff3e0; }
tr.skipped td { background: #fff3e0; color: #8a4b00; font-style: italic; }
p.interrupted { background: #ffebee; border-left: 4px solid #c62828; padding: .4em .8em; }
tr.unfinished td { background: #eeeeee; color: #666; }
.total { font-size: 1.3em; } .band { font-weight: bold; }
.timeline svg { width: 100%; height: auto; }
pre { white-space: pre-wrap; background: #fafafa; padding: 1em; border: 1px solid #eee; }
"""

def render_report(results: Mapping[str, Any], records: Sequence[Mapping[str, Any]], *,
                  protocol_name: str | None = None, band: str | None = None,
                  item_texts: Mapping[str, str] | None = None) -> str:
    """The report of one session as an HTML page.

    Args:
        results: the session's ``results.json`` content.
        records: the session's journal records (a journal cut mid-session will do).
        protocol_name: the protocol's title (default: its id from ``results``).
        band: the interpretation of the total (e.g. "moderate dependency").
        item_texts: each item's question, by item id.
    """
    tl = Timeline.from_records(records)
    title = protocol_name or str(results.get("protocol") or "session")
    band = band if band is not None else results.get("band")
    body = [
        _header(results, tl, title),
        _status(results),  # an incomplete session says so before anything else
        *(["<h2>The walk, phase by phase</h2>", _walk_table(results), _gait(results)]
          if results.get("walk_s") is not None or results.get("phases") else []),
        *(["<h2>Items</h2>", _items_table(results, tl, item_texts or {})]
          if results.get("items") or tl.items or (results.get("walk_s") is None and not results.get("phases"))
          else []),
        _total(results, band),
        "<h2>Contingencies</h2>", _contingencies(results, tl),
        "<h2>Timeline</h2>", f'<div class="timeline">{timeline_svg(tl)}</div>',
        "<details><summary>Transcript</summary>",
        f"<pre>{escape(transcript(records))}</pre></details>",
    ]
    return ("<!DOCTYPE html>\n"
            f'<html lang="{_e(results.get("lang") or "en")}"><head><meta charset="utf-8">'
            f"<title>{_e(title)}: {_e(results.get('patient'))}</title>"
            f"<style>{CSS}</style></head>\n<body>\n" + "\n".join(body) + "\n</body></html>\n")


def write_report(path: str | Path, results: Mapping[str, Any], records: Sequence[Mapping[str, Any]],
                 **options: Any) -> Path:
    """Write :func:`render_report`'s page to ``path``; ``options`` go to it. Returns the path."""
    path = Path(path)
    path.write_text(render_report(results, records, **options), encoding="utf-8")
    return path


# --------------------------------------------------------------- sections --

WHO = {"patient": "the patient", "relative": "a relative"}


def _e(value: Any) -> str:
    """Escaped text of a value; an absent value is a dash."""
    return "—" if value is None or value == "" else escape(str(value), quote=True)


def _duration(seconds: float) -> str:
    tenths = round(seconds * 10)  # round once, so 659.96 s is "11 min 0.0 s", not "10 min 60.0 s"
    minutes, rest = divmod(tenths, 600)
    return f"{minutes} min {rest / 10:.1f} s" if minutes else f"{rest / 10:.1f} s"


def _when(stamp: Any) -> Any:
    """An ISO time stamp as "2025-03-01 10:00:00"; anything else as it is."""
    try:
        return datetime.fromisoformat(str(stamp)).strftime("%Y-%m-%d %H:%M:%S")
    except ValueError:
        return stamp


def _header(results: Mapping[str, Any], tl: Timeline, title: str) -> str:
    seconds = results.get("duration_s")
    duration = float(seconds) if isinstance(seconds, (int, float)) else tl.duration
    started, ended = _when(results.get("started")), _when(results.get("ended"))
    when = f"{_e(started)}{f' – {_e(ended)}' if ended else ''}"
    return (f"<h1>{_e(title)}</h1>\n<p class=\"meta\">Patient <strong>{_e(results.get('patient'))}"
            f"</strong> · protocol {_e(results.get('protocol'))} · language {_e(results.get('lang'))}"
            f" · date {when} · duration {_e(_duration(duration))}</p>")


def _items_table(results: Mapping[str, Any], tl: Timeline, texts: Mapping[str, str]) -> str:
    items: dict[str, Mapping[str, Any]] = dict(results.get("items") or {})
    for span in tl.items:  # asked, but missing from results (a session cut short)
        items.setdefault(span.item, {"status": span.outcome})
    head = ("<tr><th>#</th><th>Item</th><th>Question</th><th>Status</th><th>Answer</th>"
            "<th>Score</th><th>By</th><th>Who</th><th>Tries</th></tr>")
    rows = [head]
    for n, (item, r) in enumerate(items.items(), 1):
        status = str(r.get("status") or "")
        rows.append(
            f'<tr class="{_e(status)}"><td class="num">{n}</td><td>{_e(item)}</td>'
            f"<td>{_e(texts.get(item))}</td><td>{_e(status)}</td>"
            f'<td class="num">{_answer(r)}</td><td class="num">{_score(r)}</td>'
            f'<td>{_e(r.get("by"))}</td><td>{_e(WHO.get(str(r.get("who")), r.get("who")))}</td>'
            f'<td class="num">{_e(r.get("tries"))}</td></tr>')
    return "<table>\n" + "\n".join(rows) + "\n</table>"


def _walk_table(results: Mapping[str, Any]) -> str:
    """A timed test: each phase of the walk, when, how long, and how long the camera lost the patient."""
    phases = [p for p in results.get("phases") or [] if isinstance(p, Mapping)]
    if not phases:
        return "<p>The body tracker reported no walk.</p>"
    rows = ["<tr><th>Phase</th><th>From</th><th>To</th><th>Seconds</th><th>Out of the camera's view</th></tr>"]
    for p in phases:
        unseen = p.get("out_of_view_s") or 0
        css = ' class="unseen"' if unseen else ""
        rows.append(f'<tr{css}><td>{_e(str(p.get("phase")).replace("_", " "))}</td>'
                    f'<td class="num">{_e(_clock(p.get("start")))}</td><td class="num">{_e(_clock(p.get("end")))}</td>'
                    f'<td class="num">{_e(p.get("seconds"))}</td>'
                    f'<td class="num">{_e(f"{unseen} s" if unseen else "")}</td></tr>')
    return "<table>\n" + "\n".join(rows) + "\n</table>"


def _clock(t: Any) -> Any:
    return clock(float(t))[1:-1] if isinstance(t, (int, float)) else t


def _gait(results: Mapping[str, Any]) -> str:
    """The observational grade the body tracker's joints gave, why, and whose it is."""
    g = results.get("gait")
    if not isinstance(g, Mapping):
        return ""
    reasons = [str(x) for x in g.get("reasons") or [] if isinstance(x, str)]
    return (f'<p class="total">Gait grade <strong>{_e(g.get("grade"))} / 5</strong> — '
            f'<span class="band">{_e(g.get("label"))}</span>'
            f" <em>(estimated from the body tracker: the clinician confirms or changes it in review)</em>"
            + (f"<br>{_e('; '.join(reasons))}" if reasons else "")
            + f'<br><small>Scale: {_e(g.get("source"))}</small></p>')


_DRAWING = re.compile(r"^drawings/[a-z][a-z0-9_]*\.png$")


def _answer(r: Mapping[str, Any]) -> str:
    """The option chosen; for an open question the words heard ("" for "I don't know"); for an
    observed item what the robot saw, and a drawing's image (beside the report)."""
    shown = r.get("pictures")
    if isinstance(shown, list) and shown and "seen" not in r:  # naming: the pictures on the panel
        return f"{_answer({k: v for k, v in r.items() if k != 'pictures'})}<br><small>shown: {_e(', '.join(map(str, shown)))}</small>"
    if "seen" in r:
        drawing = r.get("drawing")
        img = (f'<br><img src="{_e(drawing)}" alt="what the patient drew" width="320">'
               if isinstance(drawing, str) and _DRAWING.match(drawing) else "")
        return f"{_e(r['seen'])}{img}"
    if "heard" in r:
        return f"“{_e(r['heard'])}”" if r["heard"] else "“I don't know”"
    return _e(r.get("option"))


def _score(r: Mapping[str, Any]) -> str:
    if r.get("status") == "pending_review":
        return f"— of {_e(r.get('max_score'))}, the clinician's"
    return _e(r.get("score"))


def _source(results: Mapping[str, Any]) -> str:
    """Where the band's cut-offs come from, under the total."""
    return f'<br><small>Cut-offs: {_e(results["band_source"])}</small>' if results.get("band_source") else ""


def _threshold(results: Mapping[str, Any]) -> str:
    """Where the total stands against the protocol's screening threshold."""
    t = results.get("threshold")
    if not isinstance(t, Mapping):
        return ""
    verdict = {True: "above it", False: "not above it",
               None: "not decided: items wait for an answer or the clinician's review"}.get(t.get("met"), "?")
    return (f'<br><span class="threshold">Screening threshold: total &gt; {_e(t.get("above"))} '
            f"({_e(t.get('source'))}): {verdict}</span>")


def _total(results: Mapping[str, Any], band: Any) -> str:
    if results.get("walk_s") is not None:  # a timed test: its result is a time
        text = f'<p class="total">Time <strong>{_e(results["walk_s"])} s</strong>'
        return text + (f' — <span class="band">{_e(band)}</span>' if band else "") + _source(results) + "</p>"
    counts = (f"{_e(results.get('answered'))} answered, {_e(results.get('skipped'))} skipped"
              if "answered" in results else "")
    text = (f'<p class="total">Total <strong>{_e(results.get("total"))} / '
            f'{_e(results.get("max_total"))}</strong>')
    if band:
        text += f' — <span class="band">{_e(band)}</span>'
    elif results.get("band_note"):
        text += f' — <em>{_e(results["band_note"])}</em>'
    return text + _threshold(results) + _source(results) + (f"<br><small>{counts}</small>" if counts else "") + "</p>"


def _status(results: Mapping[str, Any]) -> str:
    """A session that did not finish, or whose items are not all answered, says so first."""
    items = results.get("items") if isinstance(results.get("items"), Mapping) else {}
    answered = sum(1 for r in items.values() if isinstance(r, Mapping) and r.get("status") == "answered")
    timed = results.get("walk_s") is not None or results.get("max_total") is None
    partial = (f"{answered} of {len(items)} items answered; {_e(results.get('total'))} points from "
               f"the answered items; not interpreted") if answered < len(items) and not timed else ""
    if results.get("status", "done") == "done":
        return f'<p class="interrupted"><strong>Incomplete: {partial}</strong></p>\n' if partial else ""
    return (f'<p class="interrupted"><strong>Incomplete session: {_e(results.get("status"))}</strong>'
            f' — {_e(results.get("reason") or "no reason recorded")}'
            f'{f"<br>{partial}" if partial else ""}</p>\n')


def _at(times: list[float]) -> str:
    return f" (at {', '.join(clock(t)[1:-1] for t in times)})" if times else ""


def _contingencies(results: Mapping[str, Any], tl: Timeline) -> str:
    def times(kind: str) -> list[float]:
        return [e.time for e in tl.events if e.kind == kind]

    lost = results.get("patient_lost")
    lost_n = int(lost) if isinstance(lost, int) else len(tl.absent)
    entries: list[str] = []
    if times("silence"):
        entries.append(f"Silences: {len(times('silence'))}{_at(times('silence'))}")
    helps = [e for e in tl.events if e.kind == "help"]
    if helps:
        what = ", ".join(sorted({e.detail for e in helps if e.detail}))
        entries.append(f"Help requests: {len(helps)}{f' ({what})' if what else ''}")
    if lost_n:
        entries.append(f"Patient lost {lost_n} time{'s' if lost_n != 1 else ''}"
                       f"{_at([s.start for s in tl.absent])}")
    for fall in results.get("falls") or []:
        if isinstance(fall, Mapping) and isinstance(fall.get("time"), (int, float)):
            ack = fall.get("acknowledged_at")
            entries.append(f"Fall at {_clock(fall['time'])}: the clinician was called at once and "
                           "the test paused; " + (f"the clinician acknowledged at {_clock(ack)} and "
                                                  "the test went on" if isinstance(ack, (int, float)) else
                                                  "never acknowledged"))
    calls = results.get("clinician_calls")
    if isinstance(calls, list) and calls:
        entries.append(f"Clinician called {len(calls)} time{'s' if len(calls) != 1 else ''}: " + "; ".join(
            f"{clock(float(c['time']))[1:-1] if isinstance(c.get('time'), (int, float)) else '?'} "
            f"{c.get('reason') or 'no reason given'} (by {c.get('agent')})"
            for c in calls if isinstance(c, Mapping)))
    elif results.get("clinician_called") or times("clinician"):
        entries.append(f"Clinician called{_at(times('clinician'))}")
    if tl.replans:
        reasons = "; ".join(f"{clock(r.time)[1:-1]} {r.reason}" for r in tl.replans)
        entries.append(f"Replans: {len(tl.replans)} ({reasons})")
    voice = results.get("voice")
    if isinstance(voice, Mapping):
        entries.append(f"Voice: {voice.get('incidents')} incident(s) of the speech synthesis"
                       + (f"; speech was impossible and the session went on in silence "
                          f"({voice['degraded']})" if voice.get("degraded") else
                          "; each sentence was said on a retry"))
    stopped = results.get("agents_stopped")
    if isinstance(stopped, list) and stopped:
        entries.append("Agents stopped, their rules re-enabling themselves: " + "; ".join(
            f"{a.get('agent')} ({a.get('rules')})" for a in stopped if isinstance(a, Mapping)))
    failures = [e for e in tl.events if e.kind == "failure"]
    if failures:
        entries.append(f"Agent failures: {len(failures)} ("
                       + "; ".join(f"{clock(e.time)[1:-1]} {e.detail}" for e in failures) + ")")
    if not entries:
        return "<p>None: the session ran without incident.</p>"
    return "<ul>\n" + "\n".join(f"<li>{escape(x)}</li>" for x in entries) + "\n</ul>"


__all__ = ["render_report", "timeline_svg", "write_report"]
