"""The console's pages: Today, Start, Live, Results, Compare, Notifications,
the DSR through time, and their JSON and event-stream endpoints.

Each handler opens the store for its request (SQLite: a connection is
cheap), audits what it shows or changes, and renders a template; bad input
raises a :class:`~clarc.errors.ClarcError`, which the app turns into a
message on the page (or a JSON error), never a stack trace.
"""

from __future__ import annotations

import asyncio
import json
import re
from datetime import datetime
from pathlib import Path
from typing import Any, Callable

from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import (
    FileResponse,
    JSONResponse,
    RedirectResponse,
    Response,
    StreamingResponse,
)
from starlette.routing import Route

from clarc.errors import UsageError
from clarc.resources import load_resources
from clarc.session import accounts
from clarc.session.protocol import list_protocols, load_protocol
from clarc.session.store import Store, UnknownSessionError
from clarc.web import queries
from clarc.web.dsrview import JournalView
from clarc.web.runner import Console, StartRequest, audio_by_item, plain_records
from clarc.web.tablet import TabletSlot

LANGS = {"en": "English", "es": "Español", "fr": "Français"}
ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,39}")
NUMBER = re.compile(r"[0-9]{1,18}")  # a store id ("²".isdigit() is True; int() of it is not)
# Control characters and the bidirectional overrides (a name that displays as another).
UNPRINTABLE = re.compile("[\x00-\x1f\x7f\u202a-\u202e\u2066-\u2069]")
AUDIO = re.compile(r"say_\d{3}\.wav")
ITEM = re.compile(r"[a-z][a-z0-9_]{0,40}")
PAGE = 50


def routes(guard: Callable[[Any], Any]) -> list[Route]:
    return [
        Route("/today", guard(today)),
        Route("/schedule", guard(schedule), methods=["POST"]),
        Route("/start", guard(start_page), methods=["GET"]),
        Route("/start", guard(start), methods=["POST"]),
        Route("/live/{sid:id}", guard(live)),
        Route("/api/live/{sid:id}", guard(live_state)),
        Route("/api/live/{sid:id}/events", guard(live_events)),
        Route("/api/live/{sid:id}/frame.jpg", guard(live_frame)),
        Route("/api/live/{sid:id}/{action:str}", guard(live_action), methods=["POST"]),
        Route("/sessions", guard(sessions)),
        Route("/sessions/{sid:id}", guard(results)),
        Route("/sessions/{sid:id}/review", guard(review), methods=["POST"]),
        Route("/sessions/{sid:id}/signoff", guard(signoff), methods=["POST"]),
        Route("/sessions/{sid:id}/report", guard(report)),
        Route("/sessions/{sid:id}/audio/{name:str}", guard(audio)),
        Route("/sessions/{sid:id}/drawings/{name:str}", guard(drawing)),
        Route("/sessions/{sid:id}/dsr", guard(dsr_page)),
        Route("/api/sessions/{sid:id}/dsr", guard(dsr_api)),
        Route("/patients/{pid:str}", guard(patient)),
        Route("/compare", guard(compare)),
        Route("/notifications", guard(notifications)),
        Route("/notifications/{nid:id}/read", guard(mark_read), methods=["POST"]),
        Route("/api/notifications", guard(notification_count)),
        Route("/audit", guard(audit_page)),
    ]


# ----------------------------------------------------------------- helpers ---


def _store(request: Request) -> Store:
    return Store(request.app.state.db)


def _console(request: Request) -> Console:
    return request.app.state.console


def _render(request: Request, name: str, status: int = 200, **context: Any) -> Response:
    login = request.state.login
    return request.app.state.templates.TemplateResponse(
        request, name, {"login": login, "csrf_token": login.csrf, "langs": LANGS, **context}, status_code=status)


def _who(request: Request) -> str:
    return request.state.login.clinician


def _form(request: Request, key: str, default: str | None = None, limit: int = 200) -> str:
    value = request.state.form.get(key, default)
    if value is None:
        raise UsageError(f"the form has no {key!r}: fill it in")
    return str(value).strip()[:limit]


def _check_id(value: str, what: str) -> str:
    if not ID.fullmatch(value):
        raise UsageError(f"{what} {value[:40]!r}: 1 to 40 letters, digits, '_', '.' or '-'")
    return value


def _out_dir(store: Store, sid: int) -> Path:
    row = store.query("SELECT out_dir FROM sessions WHERE id = ?", (sid,))
    if not row:
        raise UnknownSessionError(f"no session {sid}")
    if not row[0]["out_dir"]:
        raise UnknownSessionError(f"session {sid} has no output folder (it has not run here)")
    return Path(row[0]["out_dir"])


def tablet_slot(console: Console, robot: str) -> Any:
    """The web tablet of the session a room's robot is running (for /tablet/ROOM)."""
    run = console.by_room(robot)
    if run is None or run.request.tablet != "web":
        return None
    device = run.devices["tablet"] if run.devices is not None and "tablet" in run.devices else run.waiting_tablet
    return TabletSlot(device=device, code=run.code, lang=run.request.lang)


# -------------------------------------------------------------------- today ---


def today(request: Request) -> Response:
    q = request.query_params.get("q", "").strip()[:60]
    with _store(request) as store:
        data = queries.today(store, q)
        accounts.audit(store, _who(request), "viewed today", f"patients matching {q!r}" if q else "")
    runs = {r.room: r for r in _console(request).active()}
    return _render(request, "today.html", q=q, runs=runs, protocols=list_protocols(),
                   now=datetime.now().strftime("%Y-%m-%dT%H:%M"), **data)


def schedule(request: Request) -> Response:
    patient = _check_id(_form(request, "patient"), "patient id")
    name = _form(request, "name", "", 100)
    protocol = _form(request, "protocol")
    lang = _form(request, "lang", "en")
    room = _check_id(_form(request, "room", "room1"), "room")
    at = _form(request, "at", "")
    if protocol not in list_protocols():
        raise UsageError(f"no protocol {protocol[:40]!r} (known: {', '.join(list_protocols())})")
    if lang not in LANGS:
        raise UsageError(f"language {lang[:10]!r}: one of {', '.join(LANGS)}")
    if at:
        try:
            at = datetime.fromisoformat(at).isoformat(timespec="minutes")
        except ValueError:
            raise UsageError(f"when {at[:30]!r}: a date and time, e.g. 2026-12-18T10:30") from None
    if UNPRINTABLE.search(name):
        raise UsageError("a patient's name is one line of printable text (no control or direction characters)")
    with _store(request) as store:
        with store.transaction():
            store.ensure_patient(patient, name or None)
            sid = store.schedule(patient, protocol, clinician=_who(request), room=room, lang=lang, at=at or None)
        accounts.audit(store, _who(request), "scheduled", f"{protocol} ({lang}) in {room} at {at or 'any time'}",
                       session=sid, patient=patient)
    return RedirectResponse("/today", status_code=303)


# -------------------------------------------------------------------- start ---


def _scenarios() -> list[str]:
    """The scenarios a simulated patient may play: a project's first, then the package's."""
    return sorted({p.stem for folder in load_resources().folders("scenarios") for p in folder.glob("*.yaml")})


def start_page(request: Request) -> Response:
    booked = None
    sid = request.query_params.get("session")
    with _store(request) as store:
        if sid:
            if not NUMBER.fullmatch(sid):
                raise UnknownSessionError(f"no session {sid[:20]!r}")
            booked = store.session(int(sid))
        patients = queries.patients(store, limit=500)
        rooms = queries.rooms(store)
        accounts.audit(store, _who(request), "viewed start", "the patients' list")
    return _render(request, "start.html", booked=booked, patients=patients, rooms=rooms or [{"id": "room1"}],
                   protocols=list_protocols(), scenarios=_scenarios())


def start(request: Request) -> Response:
    sid = _form(request, "session", "")
    try:
        speed = float(_form(request, "speed", "1"))
    except ValueError:
        raise UsageError("speed: a number, e.g. 1 (real time) or 20") from None
    req = StartRequest(patient=_check_id(_form(request, "patient"), "patient id"),
                       protocol=_form(request, "protocol"), lang=_form(request, "lang", "en"),
                       room=_check_id(_form(request, "room", "room1"), "room"),
                       scenario=_form(request, "scenario", "") or None,
                       tablet=_form(request, "tablet", "sim"),
                       distributed=_form(request, "mode", "in-process") == "distributed",
                       speed=speed, session_id=int(sid) if NUMBER.fullmatch(sid) else None)
    if req.protocol not in list_protocols():
        raise UsageError(f"no protocol {req.protocol[:40]!r}")
    if req.lang not in LANGS:
        raise UsageError(f"language {req.lang[:10]!r}: one of {', '.join(LANGS)}")
    if req.scenario is not None and req.scenario not in _scenarios():
        raise UsageError(f"no scenario {req.scenario[:40]!r}")
    run = _console(request).start(req, _who(request))
    with _store(request) as store:
        accounts.audit(store, _who(request), "started", f"{req.protocol} in {req.room}"
                       + (f", scenario {req.scenario}" if req.scenario else "") + f", tablet {req.tablet}",
                       session=run.session_id, patient=req.patient)
    return RedirectResponse(f"/live/{run.session_id}", status_code=303)


# --------------------------------------------------------------------- live ---


def _run(request: Request, sid: int) -> Any:
    run = _console(request).runs.get(sid)
    if run is None:
        raise UnknownSessionError(f"session {sid} was not started from this console (see its results)")
    return run


def live(request: Request) -> Response:
    sid = request.path_params["sid"]
    run = _console(request).runs.get(sid)
    if run is None:
        return RedirectResponse(f"/sessions/{sid}", status_code=303)
    with _store(request) as store:
        s = store.session(sid)
        accounts.audit(store, _who(request), "watched live", session=sid, patient=s["patient"])
    return _render(request, "live.html", run=run, session=s)


def live_state(request: Request) -> Response:
    return JSONResponse(_run(request, request.path_params["sid"]).view())


async def live_events(request: Request) -> Response:
    run = _run(request, request.path_params["sid"])

    async def stream() -> Any:
        changed = run.watch()  # no worker thread is held while the stream waits
        try:
            while True:
                changed.clear()
                view = await run_in_threadpool(run.view)
                yield f"data: {json.dumps(view)}\n\n"
                if not run.active or await request.is_disconnected():
                    return
                await asyncio.sleep(0.01)  # changes closer together than this go out as one
                try:
                    await asyncio.wait_for(changed.wait(), timeout=10.0)
                except asyncio.TimeoutError:
                    yield ": still here\n\n"  # a comment keeps proxies from closing the stream
        finally:
            run.unwatch(changed)
    return StreamingResponse(stream(), media_type="text/event-stream",
                             headers={"cache-control": "no-store", "x-accel-buffering": "no"})


def live_frame(request: Request) -> Response:
    data = _run(request, request.path_params["sid"]).frame_jpeg()
    if data is None:
        return Response(status_code=204)
    return Response(data, media_type="image/jpeg")


def live_action(request: Request) -> Response:
    sid, action = request.path_params["sid"], request.path_params["action"]
    if action not in ("pause", "resume", "stop"):
        return JSONResponse({"error": f"unknown action {action[:20]!r}: pause, resume or stop"}, status_code=404)
    run = _run(request, sid)
    reason = ""
    try:
        body = request.state.form or {}
        reason = str(body.get("reason", ""))[:200]
    except Exception:
        reason = ""
    run.edit(action, reason)
    with _store(request) as store:
        accounts.audit(store, _who(request), action, reason, session=sid, patient=run.request.patient)
    return JSONResponse({"ok": True, "action": action})


# ------------------------------------------------------------------ results ---


def sessions(request: Request) -> Response:
    raw = request.query_params.get("page", "1")
    page = max(1, int(raw)) if re.fullmatch(r"[0-9]{1,6}", raw) else 1
    with _store(request) as store:
        rows, total = queries.session_page(store, page, PAGE)
        accounts.audit(store, _who(request), "viewed sessions", f"page {page}")
    return _render(request, "sessions.html", rows=rows, page=page, pages=max(1, -(-total // PAGE)), total=total)


def results(request: Request, status: int = 200, message: str = "") -> Response:
    sid = request.path_params["sid"]
    with _store(request) as store:
        s = store.session(sid)
        scores = {n: _possible(store, s, n, it) for n, it in s["items"].items()}
        signed = accounts.signoffs(store, sid)
        accounts.audit(store, _who(request), "viewed results", session=sid, patient=s["patient"])
    records: list[dict[str, Any]] = []
    out = Path(s["out_dir"]) if s.get("out_dir") else None
    if out is not None and (out / "journal.jsonl").is_file():
        run = _console(request).runs.get(sid)
        records = run.records() if run is not None else _records(out / "journal.jsonl")
    audio = {k: [f for f in v if out is not None and (out / "audio" / f).is_file()]
             for k, v in audio_by_item(records).items()}
    if not s["has_results"] and out is not None and (out / "results.json").is_file():
        try:  # an interrupted session the store keeps resumable: why it stopped, from its outputs
            written = json.loads((out / "results.json").read_text(encoding="utf-8"))
            s = {**s, "reason": written.get("reason"), "band_note": written.get("band_note"), "resumable": True}
        except (OSError, ValueError):
            pass
    return _render(request, "results.html", status=status, s=s, scores=scores, signed=signed, audio=audio,
                   message=message, running=sid in {r.session_id for r in _console(request).active()})


def _records(path: Path) -> list[dict[str, Any]]:
    with path.open("rb") as f:
        return plain_records(f)


def _possible(store: Store, s: dict[str, Any], item: str, it: dict[str, Any]) -> list[int]:
    known = store.possible_scores(s["protocol"], item)
    if known is not None:
        return sorted(known)
    top = it.get("max_score")
    if top is None:
        try:
            spec = load_protocol(s["protocol"])
            top = max((getattr(o, "score", 0) for i in getattr(spec, "items", ()) if getattr(i, "id", "") == item
                       for o in getattr(i, "options", ())), default=None)
        except Exception:
            top = None
    return list(range(0, int(top if top is not None else 1) + 1))


def review(request: Request) -> Response:
    sid = request.path_params["sid"]
    item = _form(request, "item", limit=60)
    reason = _form(request, "reason", "", 500)
    raw = _form(request, "score", "", 10)
    if not reason:
        raise UsageError("say why the score changes (the reason is kept beside the robot's score)")
    if not re.fullmatch(r"\d{1,4}", raw):
        raise UsageError(f"score {raw!r}: a whole number among the item's scores")
    with _store(request) as store:
        s = store.session(sid)
        store.review(sid, item, int(raw), clinician=_who(request), note=reason)
        accounts.audit(store, _who(request), "reviewed", f"{item}: {raw} ({reason})", session=sid,
                       patient=s["patient"])
    return RedirectResponse(f"/sessions/{sid}#item-{item}", status_code=303)


def signoff(request: Request) -> Response:
    sid = request.path_params["sid"]
    note = _form(request, "note", "", 500)
    with _store(request) as store:
        s = store.session(sid)
        accounts.sign_off(store, sid, _who(request), note)
        accounts.audit(store, _who(request), "signed off", note, session=sid, patient=s["patient"])
    return RedirectResponse(f"/sessions/{sid}", status_code=303)


def report(request: Request) -> Response:
    sid = request.path_params["sid"]
    with _store(request) as store:
        out = _out_dir(store, sid)
        s = store.session(sid)
        accounts.audit(store, _who(request), "viewed report", session=sid, patient=s["patient"])
    path = out / "report.html"
    if not path.is_file():
        raise UnknownSessionError(f"session {sid} has no report yet")
    # The report is the engine's own (escaped) HTML; sandboxed all the same: no script runs in it.
    return FileResponse(path, media_type="text/html", headers={
        "content-security-policy": "sandbox; default-src 'none'; img-src 'self' data:; style-src 'unsafe-inline'"})


def _session_file(request: Request, folder: str, pattern: re.Pattern[str], media: str) -> Response:
    sid, name = request.path_params["sid"], request.path_params["name"]
    if not pattern.fullmatch(name):
        raise UnknownSessionError(f"no such file {name[:40]!r}")
    with _store(request) as store:
        path = _out_dir(store, sid) / folder / name
    if not path.is_file():
        raise UnknownSessionError(f"session {sid} has no {folder}/{name}")
    return FileResponse(path, media_type=media)


def audio(request: Request) -> Response:
    return _session_file(request, "audio", AUDIO, "audio/wav")


def drawing(request: Request) -> Response:
    return _session_file(request, "drawings", re.compile(r"[a-z][a-z0-9_]{0,40}\.png"), "image/png")


# ---------------------------------------------------------------------- DSR ---


def _journal_view(request: Request, sid: int) -> Any:
    cache: dict[int, Any] = request.app.state.__dict__.setdefault("journals", {})
    view = cache.get(sid)
    if view is None:
        with _store(request) as store:
            path = _out_dir(store, sid) / "journal.jsonl"
        if not path.is_file():
            raise UnknownSessionError(f"session {sid} has no journal here")
        view = cache[sid] = JournalView(path)
        while len(cache) > 8:  # the views of a few sessions stay in memory
            cache.pop(next(iter(cache)))
    return view


def dsr_page(request: Request) -> Response:
    sid = request.path_params["sid"]
    with _store(request) as store:
        s = store.session(sid)
        accounts.audit(store, _who(request), "viewed DSR", session=sid, patient=s["patient"])
    view = _journal_view(request, sid)
    view.refresh()
    return _render(request, "dsr.html", session=s, span=view.span())


def dsr_api(request: Request) -> Response:
    sid = request.path_params["sid"]
    raw = request.query_params.get("t")
    try:
        t = None if raw in (None, "", "end") else float(raw)
    except ValueError:
        raise UsageError(f"t={raw[:20]!r}: seconds of session time") from None
    if t is not None and not (t == t and abs(t) < 1e9):
        raise UsageError("t: seconds of session time")
    view = _journal_view(request, sid)
    view.refresh()
    data = view.graph_at(t)
    data["firings"] = view.firings(data["time"])
    return JSONResponse(data)


# ------------------------------------------------------------------ compare ---


def patient(request: Request) -> Response:
    pid = _check_id(request.path_params["pid"], "patient id")
    with _store(request) as store:
        info = queries.patient(store, pid)
        accounts.audit(store, _who(request), "viewed patient", patient=pid)
    return _render(request, "patient.html", p=info)


def compare(request: Request) -> Response:
    ids = request.query_params.getlist("s")
    if len(ids) < 2 or not all(NUMBER.fullmatch(i) for i in ids) or len(ids) > 20:
        raise UsageError("pick two to twenty sessions of one patient to compare")
    with _store(request) as store:
        data = queries.compare(store, [int(i) for i in ids])
        accounts.audit(store, _who(request), "compared", ", ".join(ids), patient=data["patient"])
    return _render(request, "compare.html", c=data)


# ------------------------------------------------------------ notifications ---


def notifications(request: Request) -> Response:
    with _store(request) as store:
        rows = queries.notifications(store, limit=200)
        accounts.audit(store, _who(request), "viewed notifications")
    return _render(request, "notifications.html", rows=rows)


def mark_read(request: Request) -> Response:
    nid = request.path_params["nid"]
    with _store(request) as store:
        if not store.query("SELECT id FROM notifications WHERE id = ?", (nid,)):
            raise UnknownSessionError(f"no message {nid}")
        store.mark_read(nid)
        accounts.audit(store, _who(request), "read message", f"message {nid}")
    return RedirectResponse("/notifications", status_code=303)


def notification_count(request: Request) -> Response:
    with _store(request) as store:
        n = store.query("SELECT COUNT(*) AS n FROM notifications WHERE read = 0")[0]["n"]
    return JSONResponse({"unread": n})


def audit_page(request: Request) -> Response:
    with _store(request) as store:
        rows = accounts.audit_log(store, limit=300)
        accounts.audit(store, _who(request), "viewed audit log")
    return _render(request, "audit.html", rows=rows)
