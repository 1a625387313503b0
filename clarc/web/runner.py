"""Sessions started from the console: each in a thread of its own, through the
same session engine as ``clarc run``; what the live view shows; the
clinician's Pause / Resume / Stop, which edit the DSR like any agent.

One robot per room: a room's robot runs one session at a time, and a
second Start for it is refused while the first runs.
"""

from __future__ import annotations

import asyncio
import json
import logging
import re
import secrets
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import cv2

from clarc.errors import ClarcError, UsageError
from clarc.resources import load_resources
from clarc.session.engine import SessionConfig, SessionEngine
from clarc.session.protocol import load_protocol
from clarc.session.scenario import Scenario, default_scenario, load_scenario
from clarc.session.store import Store, StoreError
from clarc.session.transcript import transcript_lines
from hal.webtablet import WebTablet

log = logging.getLogger("clarc.console")
CLINICIAN_AGENT = "clinician"  # the console's edits of the DSR: one more agent
MAX_SPEED = 200.0
PAIR_WAIT_S = 15 * 60.0  # a web-tablet session waits this long for its tablet to be paired
ITEM_OF = re.compile(r"\w+\((\w+)")  # "ask(feeding)" -> feeding


class ConsoleError(ClarcError):
    """A console request that cannot be done now (a busy robot, a session not running)."""

    status = 409


@dataclass
class StartRequest:
    patient: str
    protocol: str
    lang: str = "en"
    room: str = "room1"
    scenario: str | None = None  # the simulated patient; None: the default one (answers everything)
    tablet: str = "sim"  # or "web": a person answers on /tablet/ROOM, no simulated patient
    distributed: bool = False
    speed: float = 1.0  # virtual time at most this many times the wall clock
    session_id: int | None = None  # a booked session (Today's schedule)


@dataclass
class Run:
    """One session the console started."""

    session_id: int
    room: str
    out: Path
    request: StartRequest
    code: str = field(default_factory=lambda: f"{secrets.randbelow(10**6):06d}")  # the tablet's pairing code
    status: str = "starting"  # starting | pairing | running | done | interrupted | failed | cancelled
    error: str | None = None
    results: dict[str, Any] | None = None
    progress: dict[str, Any] = field(default_factory=dict)
    version: int = 0
    started: float = field(default_factory=time.time)
    graph: Any = None
    scheduler: Any = None
    devices: Any = None
    _journal_at: int = 0
    _records: list[dict[str, Any]] = field(default_factory=list)
    _lock: threading.Lock = field(default_factory=threading.Lock)
    _transcript: tuple[int, list[str]] = (-1, [])
    _watchers: list[tuple[asyncio.AbstractEventLoop, asyncio.Event]] = field(default_factory=list)

    # A web tablet's page before the session's own tablet exists: "waiting for the robot".
    waiting_tablet: WebTablet = field(default_factory=WebTablet)
    cancelled: threading.Event = field(default_factory=threading.Event)
    thread: threading.Thread | None = None

    @property
    def active(self) -> bool:
        return self.status in ("starting", "pairing", "running")

    # --- what the engine tells (its thread) ------------------------------------

    def update(self, snapshot: dict[str, Any]) -> None:
        with self._lock:
            self.progress = dict(snapshot)
            self.version += 1
        self._wake()

    def watch(self) -> asyncio.Event:
        """An event set (on its own loop) at every change: a live stream waits on it without
        holding a worker thread. Give it back with :meth:`unwatch`."""
        event = asyncio.Event()
        with self._lock:
            self._watchers.append((asyncio.get_running_loop(), event))
        return event

    def unwatch(self, event: asyncio.Event) -> None:
        with self._lock:
            self._watchers = [(lp, e) for lp, e in self._watchers if e is not event]

    def _wake(self) -> None:
        with self._lock:
            watchers = list(self._watchers)
        for loop, event in watchers:
            try:
                loop.call_soon_threadsafe(event.set)
            except RuntimeError:  # that loop is closed: its stream is gone
                self.unwatch(event)

    def attach(self, graph: Any, scheduler: Any, devices: Any) -> None:
        self.graph, self.scheduler, self.devices = graph, scheduler, devices
        self.status = "running"
        self.waiting_tablet.show("")  # wakes the tablet page's poll: the session's own tablet now

    def finish(self, status: str, results: dict[str, Any] | None = None, error: str | None = None) -> None:
        with self._lock:
            self.status, self.results, self.error = status, results, error
            self.version += 1
        self._wake()

    # --- the clinician: one more agent -----------------------------------------

    def edit(self, action: str, reason: str = "") -> None:
        """Pause, resume or stop the test by editing the DSR, on the session's own thread."""
        if action == "stop" and self.status == "pairing":  # nothing has run: the booking stays
            self.cancelled.set()
            return
        if not self.active or self.graph is None or self.scheduler is None:
            raise ConsoleError(f"session {self.session_id} is not running ({self.status})")
        g = self.graph
        why = reason.strip()[:200]
        if action == "pause":
            attrs = {"paused": True, "paused_because": why or "paused by the clinician", "acknowledged": False}
        elif action == "resume":
            attrs = {"acknowledged": True}
        elif action == "stop":
            attrs = {"stopped": True, "stopped_because": f"stopped by the clinician{': ' + why if why else ''}"}
        else:
            raise UsageError(f"unknown action {action!r} (pause, resume or stop)")

        # Distributed, the edit goes out on the session process's stream: the agents' replicas
        # take it as the session's (a sub-author), as they take PELEA's ``pelea.plan``.
        agent = f"session.{CLINICIAN_AGENT}" if self.request.distributed else CLINICIAN_AGENT

        def apply() -> None:
            try:
                if "test" in g:
                    with g.transaction(agent=agent):
                        g.update_node("test", **attrs)
            except ClarcError as e:  # refused by the DSR: the session goes on, the console says why
                log.warning("session %s: the clinician's %s was refused: %s", self.session_id, action, e)
                self.error = f"{action} refused: {e}"
        self.scheduler.post(apply)
        self.scheduler.post(lambda: None)  # a real-time scheduler wakes on a post

    # --- what the live view shows (the web's threads) --------------------------

    def records(self) -> list[dict[str, Any]]:
        """The journal's records but the change sets, read on from where the last call stopped."""
        path = self.out / "journal.jsonl"
        with self._lock:
            try:
                with path.open("rb") as f:
                    f.seek(self._journal_at)
                    data = f.read()
            except OSError:
                return list(self._records)
            end = data.rfind(b"\n") + 1  # a line still being written waits for the next call
            self._records += plain_records(data[:end].splitlines())
            self._journal_at += end
            return list(self._records)

    def transcript(self) -> list[str]:
        records = self.records()
        if self._transcript[0] != len(records):  # only when the journal grew
            self._transcript = (len(records), transcript_lines(records))
        return self._transcript[1]

    def frame_jpeg(self) -> bytes | None:
        """The camera's latest frame with the recorder's overlays, as JPEG (None: no frame yet,
        or the camera is in another process)."""
        rec = self.devices.get("recorder") if self.devices is not None and "recorder" in self.devices else None
        image = getattr(rec, "last_frame", None)
        if image is None:
            return None
        ok, buf = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 80])
        return bytes(buf) if ok else None

    def view(self) -> dict[str, Any]:
        """The live view's state: progress, status, the last lines of the transcript."""
        p = self.progress
        return {"session": self.session_id, "room": self.room, "status": self.status, "error": self.error,
                "version": self.version, "time": round(float(p.get("time", 0.0)), 1),
                "item": p.get("item"), "saying": p.get("saying") or "", "speaking": bool(p.get("speaking")),
                "patient": p.get("patient") or "", "waiting": bool(p.get("waiting")),
                "done": p.get("done", 0), "items": p.get("items", 0), "plan": p.get("plan") or "",
                "replans": p.get("replans", 0), "plan_status": str(p.get("status") or ""),
                "paused": self._paused(), "transcript": self.transcript()[-200:],
                "total": (self.results or {}).get("total"), "tablet": self.request.tablet,
                "stamp": p.get("stamp")}  # when the DSR changed (wall clock): the live view's delay

    def _paused(self) -> bool:
        g = self.graph
        try:
            return bool(g is not None and "test" in g and g.get_node("test").attrs.get("paused") is True)
        except Exception:  # read while the session's thread edits: the next view tells
            return False


def plain_records(lines: Any) -> list[dict[str, Any]]:
    """The journal lines' records but the change sets (what a transcript and the audio need);
    a line that is not JSON is passed over."""
    out = []
    for line in lines:
        if b'"kind": "changeset"' in line[:40]:
            continue
        try:
            out.append(json.loads(line))
        except ValueError:
            continue
    return out


def audio_by_item(records: list[dict[str, Any]]) -> dict[str, list[str]]:
    """The robot's sentences on each item, as its ``audio/say_NNN.wav`` files: the n-th
    sentence said is say_n; it belongs to the item of the next step done that names one."""
    out: dict[str, list[str]] = {}
    pending: list[str] = []
    n = 0
    for r in records:
        if r.get("kind") == "firing" and r.get("agent") == "speech" and r.get("phase") == "start" \
                and (r.get("action") or {}).get("name") == "say":
            n += 1
            pending.append(f"say_{n:03d}.wav")
        elif r.get("kind") == "plan" and r.get("event") == "step" and r.get("state") == "done":
            m = ITEM_OF.match(str(r.get("action") or ""))
            if m:
                out.setdefault(m.group(1), []).extend(pending)
            pending = []
    return out


class Console:
    """The runs of one console: at most one active per room."""

    def __init__(self, db: Path, runs: Path, *, paired: Callable[[str, str], bool] | None = None) -> None:
        """``paired(room, code)``: whether the room's web tablet is paired (a web-tablet
        session starts once it is; None: at once)."""
        self.db, self.runs_dir = db, runs
        self.paired = paired
        self.runs: dict[int, Run] = {}
        self._lock = threading.Lock()

    def by_room(self, room: str) -> Run | None:
        with self._lock:
            return next((r for r in self.runs.values() if r.room == room and r.active), None)

    def active(self) -> list[Run]:
        with self._lock:
            return [r for r in self.runs.values() if r.active]

    def start(self, req: StartRequest, clinician: str) -> Run:
        """Book (or take the booked) session and start it in the background.

        Raises:
            ConsoleError: the room's robot is busy.
            UsageError, StoreError, ScenarioError: a bad request (nothing is written).
        """
        if not 0.1 <= req.speed <= MAX_SPEED:
            raise UsageError(f"speed {req.speed:g}: give 0.1 to {MAX_SPEED:g} (times the wall clock)")
        if req.tablet not in ("sim", "web"):
            raise UsageError(f"tablet {req.tablet!r}: sim or web")
        scenario = self._scenario(req)
        load_protocol(req.protocol)  # an unknown protocol is refused before anything is booked
        with self._lock:
            busy = next((r for r in self.runs.values() if r.room == req.room and r.active), None)
            if busy is not None:
                raise ConsoleError(f"the robot in {req.room} is running session {busy.session_id}: "
                                   "stop it, or wait until it ends")
            with Store(self.db) as store:
                name = (store.query("SELECT name FROM patients WHERE id = ?", (req.patient,)) or [None])[0]
                if name is None:
                    raise UsageError(f"no patient {req.patient!r}: schedule a test for them first")
                scenario.patient = {"id": req.patient, "name": name["name"] or req.patient}
                known = store.query("SELECT name FROM clinicians WHERE id = ?", (clinician,))
                scenario.clinician = {"id": clinician, "name": (known[0]["name"] if known else None) or clinician}
                if req.session_id is None:
                    sid = store.schedule(req.patient, req.protocol, clinician=clinician, room=req.room,
                                         lang=req.lang)
                else:
                    row = store.session(req.session_id)
                    if row["status"] != "scheduled":
                        raise ConsoleError(f"session {req.session_id} is {row['status']}: only a scheduled "
                                           "test can be started")
                    if (row["patient"], row["protocol"]) != (req.patient, req.protocol):
                        raise UsageError(f"session {req.session_id} is booked as {row['protocol']} for "
                                         f"{row['patient']}, not {req.protocol} for {req.patient}: start it as "
                                         "booked, or start a new test")
                    sid = req.session_id
            run = Run(session_id=sid, room=req.room, out=self._out(sid), request=req)
            self.runs[sid] = run
        # A person on the web tablet at speed 1 hears the robot: the wall clock, the voice on the
        # speakers; faster, the session is paced virtual time (the sentences are written, not played).
        realtime = req.tablet == "web" and req.speed == 1.0
        config = SessionConfig(protocol=req.protocol, scenario=scenario, lang=req.lang, out=run.out, db=self.db,
                               hal="web" if req.tablet == "web" else "sim", realtime=realtime,
                               speed=None if realtime else req.speed,
                               distributed=req.distributed, progress=run.update, progress_interval=0.0,
                               session_id=sid,
                               room=req.room, observer=run.attach)
        run.thread = threading.Thread(target=self._run, args=(run, config, SessionEngine), daemon=True,
                                      name=f"session-{sid}")
        run.thread.start()
        return run

    def _out(self, sid: int) -> Path:
        """A fresh folder for the session's outputs (another store's session of that id may have one)."""
        out, n = self.runs_dir / f"session-{sid}", 1
        while out.exists():
            n += 1
            out = self.runs_dir / f"session-{sid}-{n}"
        return out

    def _scenario(self, req: StartRequest) -> Scenario:
        if req.tablet == "web" or not req.scenario:
            return default_scenario(req.protocol, req.lang)
        scenario = load_scenario(req.scenario, load_resources().folders("scenarios"))
        if scenario.protocol != req.protocol:
            raise UsageError(f"scenario {req.scenario} is a {scenario.protocol} patient, not {req.protocol}: "
                             "pick another scenario or protocol")
        return scenario

    def _run(self, run: Run, config: Any, engine_class: Any) -> None:
        if run.request.tablet == "web" and self.paired is not None:
            run.status = "pairing"  # the robot waits for the patient's tablet before it starts
            deadline = time.monotonic() + PAIR_WAIT_S
            while not self.paired(run.room, run.code):
                if run.cancelled.wait(0.2) or time.monotonic() > deadline:
                    self._unbook(run)
                    run.finish("cancelled", error="stopped before the tablet was paired" if run.cancelled.is_set()
                               else f"the tablet was not paired within {PAIR_WAIT_S / 60:g} minutes")
                    return
            run.status = "starting"
        try:
            outcome = engine_class(config).run()
        except ClarcError as e:
            log.warning("session %s could not run: %s", run.session_id, e)
            run.finish("failed", error=str(e))
            return
        except Exception as e:  # a bug: logged whole, shown in one line
            log.exception("session %s stopped by an error", run.session_id)
            run.finish("failed", error=f"stopped by an error ({type(e).__name__}); see the console's log")
            return
        run.finish(str(outcome.results.get("status", "done")), results=outcome.results)

    def _unbook(self, run: Run) -> None:
        """A test booked by Start that never ran leaves no session behind (a booking from
        Today's schedule stays booked)."""
        if run.request.session_id is not None:
            return
        try:
            with Store(self.db) as store, store.transaction() as db:
                db.execute("DELETE FROM sessions WHERE id = ? AND status = 'scheduled'", (run.session_id,))
        except StoreError as e:
            log.warning("session %s: its booking stays (%s)", run.session_id, e)

    def stop_all(self, wait: float = 0.0) -> None:
        """Stop every running session (the console is shutting down); wait up to ``wait``
        seconds for them to end."""
        runs = self.active()
        for run in runs:
            try:
                run.edit("stop", "the console is shutting down")
            except ClarcError:
                pass
        deadline = time.monotonic() + wait
        for run in runs:
            if run.thread is not None:
                run.thread.join(max(0.0, deadline - time.monotonic()))
