"""The session engine: one CGA test, end to end.

All the agents and PELEA over one DSR; a virtual clock (a 15-minute
session in seconds, deterministically) or the real one; the scenario's
simulated patient acting through the devices; the HAL profile's backends.
It writes, in the output directory:

- ``journal.jsonl``: every change set, rule firing, plan and replan, as
  they happen (flushed per record: a killed session can be resumed);
- ``results.json``, ``transcript.txt``, ``report.html``;
- ``audio/`` (the TTS's WAVs) and ``session.avi`` (the Recorder) where the
  backends produce them;

and stores the results in the CGAmed store (SQLite) when PELEA's plan
reaches ``store_results``, then the clinician's notification.
"""

from __future__ import annotations

import fcntl
import json
import logging
import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import datetime, timedelta, timezone
from pathlib import Path
from typing import Any, Callable

import cv2

from clarc.agents.actions import AgentEnv
from clarc.agents.hmc import gait_record
from clarc.agents.declared import ResolvedAgent, declared, resolve
from clarc.agents.robot import build_robot
from clarc.dist.share import share
from clarc.dist.stage import Stage
from clarc.dist.supervisor import Supervisor
from clarc.dist.transport import check_chunk
from clarc.dist.zenoh_transport import ZenohTransport
from clarc.agents.scheduler import Scheduler
from clarc.clock import Clock, RealClock, VirtualClock
from clarc.dsr.changes import ChangeSet
from clarc.dsr.graph import DSRGraph
from clarc.dsr.journal import JournalWriter, read_records
from clarc.dsr.ontology import Ontology
from clarc.errors import ClarcError, UsageError
from clarc.pelea.executive import Executive, PlanStatus, Progress
from clarc.resources import Resources, load_resources
from clarc.session import resume as resume_mod
from clarc.session.patient import SimulatedPatient, answered_by
from clarc.session.protocol import Instance, UnknownProtocolError, load_protocol
from clarc.session.protocol.open import SITES
from clarc.session.report import render_report
from clarc.pelea.observed import canvas_for
from clarc.session.results import collect, drawings, item_results
from clarc.session.scenario import Scenario, default_scenario
from clarc.session.store import Store
from clarc.session.timeline import Timeline, walk_phases
from clarc.session.transcript import transcript
from clarc.session.world import build_world
from hal import profile as hal_profile  # the module, not its names: tests spy on open_devices
from hal.capabilities import ScriptableRecognizer, VoiceIncidents
from hal.drawing import render_strokes

log = logging.getLogger("clarc.session")
ACK_POLL_S = 2.0  # how often a paused session looks for the clinician's acknowledgement in the store
# The clinician's message for a test with items unanswered, when its protocol has no
# notify_incomplete phrase (a str.format template).
NOTIFY_INCOMPLETE = ("{patient} has finished the {protocol}, incomplete: {answered} of {items} items "
                     "answered; {total} points from the answered items; not interpreted.")
NOTIFY_REVIEW = ("{patient} has finished the {protocol}: {total} points from the items the robot scored; "
                 "{review} item(s) wait for your review before the total is interpreted.")
PLACE = "Madrid"  # where the clinic is (the cognitive test's "which city are we in")
ROOM = "room1"  # the store's room a session runs in (its site: `clarc sessions room room1 --city ...`)


@dataclass
class SessionConfig:
    protocol: str | None = None  # default: the scenario's
    scenario: Scenario | None = None
    lang: str | None = None  # default: the scenario's
    out: Path = Path("runs/session")
    db: Path | None = Path("clarc.db")
    hal: str = "sim"
    realtime: bool = False
    seed: int = 1
    max_duration: float = 3600.0  # seconds of session time before it is cut
    perception_period: float = 1.0
    place: str = PLACE
    site: dict[str, str] | None = None  # country, region, building, floor (default: protocol.open.SITES)
    speed: float | None = None  # virtual time at most this many times the wall clock (to watch it)
    progress: Callable[[dict[str, Any]], None] | None = None
    progress_interval: float = 0.1  # wall seconds between progress calls (0: after every change set)
    resources: Resources | None = None  # default: the package's data, a project's overrides first
    agents: tuple[Path, ...] = ()  # grammar-only agents added for this run (clarc run --agent)
    share: str | None = None  # publish the DSR as this session key (clarc run --share KEY)
    listen: tuple[str, ...] = ()  # where observers connect (default: tcp/127.0.0.1:<free port>)
    announce: Callable[[str], None] | None = None  # told where the shared DSR can be reached
    distributed: bool = False  # every agent in its own process (clarc run --distributed)
    remote: tuple[str, ...] = ()  # distributed: agents started by hand, maybe elsewhere (--remote)
    session_id: int | None = None  # a session booked in the store (scheduled): run it, not a new one
    room: str = ROOM  # the store's room the robot is in (its site; the clinician's call names it)
    # Told the session's DSR, scheduler and devices once they exist (the console's live view
    # and its Pause / Resume / Stop, which edit the DSR through Scheduler.post).
    observer: Callable[[DSRGraph, Scheduler, hal_profile.Devices], None] | None = None
    # Told the session's DSR, scheduler and runtime (its agents, or the distributed Supervisor)
    # before it runs; returns its detach (clarc run --watch: clarc.session.trace.Tracer).
    trace: Callable[[DSRGraph, Scheduler, Any], Callable[[], None]] | None = None


@dataclass
class SessionOutcome:
    results: dict[str, Any]
    out: Path
    session_id: int | None
    wall_s: float
    events: int
    notes: list[str] = field(default_factory=list)


class SessionEngine:
    """Builds the robot for one session and runs it (``run()``), or continues one (``resume()``)."""

    def __init__(self, config: SessionConfig) -> None:
        self.config = config
        self.scenario = config.scenario or default_scenario(config.protocol or "barthel",
                                                            config.lang or "en")
        self.protocol_id = config.protocol or self.scenario.protocol
        self.lang = config.lang or self.scenario.lang
        self.out = Path(config.out)
        self.session_id: int | None = None
        self.store: Store | None = None
        self._calls: list[int] = []  # the store's notifications of this session's calls for the clinician
        # Local time: "what day is it?" (a scenario may fix the day its answers name).
        self.started_wall = self.scenario.on or datetime.now(timezone.utc).astimezone()
        self.t0 = 0.0
        self.origin = 0.0
        self.protocol_file = ""
        self._wall0 = 0.0  # when run() or resume() began (the session's wall time)
        self.transport: ZenohTransport | None = None  # --share: the network observers use
        self.res = config.resources or load_resources()

    # -------------------------------------------------------------- build --

    def _instance(self) -> Instance:
        try:
            protocol = load_protocol(self.protocol_id, self.res.folders("protocols"))
        except UnknownProtocolError as e:
            if self.config.protocol is None and self.scenario.protocol_mark is not None:
                raise self.scenario.protocol_error(e.message, e.hint) from e  # the scenario's line
            raise
        self.protocol_file = str(Path(protocol.file).resolve())
        self.scenario.protocol = protocol.id  # what check_items names
        place, site = self._site()
        inst = protocol.for_session(self.lang, self.scenario.patient.get("name", ""), self.started_wall,
                                    place, site)
        self.scenario.check_items({i.id: len(i.options) for i in inst.items},
                                  {i.id: i.observe for i in inst.items if i.observe})
        return inst

    def _site(self) -> tuple[str, dict[str, str] | None]:
        """Where the session is, for the place questions: the store's room (``clarc sessions
        room``) over the protocols' defaults; a site the caller gives over both."""
        place, site = self.config.place, self.config.site
        if self.config.db is not None and Path(self.config.db).is_file():
            with Store(self.config.db) as store:
                room = store.site(self.config.room) or {}
            if room.get("city") and place == PLACE:
                place = room["city"]
            if site is None and any(k != "city" for k in room):
                site = {**SITES.get(self.lang, {}), **{k: v for k, v in room.items() if k != "city"}}
        return place, site

    def _clock(self) -> tuple[Clock, Scheduler]:
        clock: Clock = RealClock(self.t0) if self.config.realtime else VirtualClock(self.t0)
        return clock, Scheduler(clock)

    def _devices(self, sched: Scheduler) -> hal_profile.Devices:
        """The profile's devices, on the scheduler's clock: what they schedule runs in its order.

        A voice with no audio output here speaks without sound, with the real
        durations, and says so in ``devices.notes`` (its ``sound: auto``). With
        a scripted recogniser the scenario's patient acts on the devices: those
        it cannot act on are refused now, before the session starts.
        """
        profile = hal_profile.load_profile(self.config.hal, self.res.folders("profiles"))
        # Distributed, each agent's process opens its own devices: these, on a clock
        # that never moves, only say what the session's patient can act on.
        devices = hal_profile.open_devices(profile, clock=VirtualClock() if self.config.distributed else sched)
        try:
            if devices.has("asr", ScriptableRecognizer):
                SimulatedPatient.check(self.scenario, devices)
            if self.config.distributed:
                self._process_agents(devices)  # a bad --remote is refused now
        except BaseException:
            devices.close()
            raise
        return devices

    def run(self) -> SessionOutcome:
        """A new session; refuses an output directory that holds one already."""
        with private_files():
            return self._run()

    def resume(self) -> SessionOutcome:
        """Continue the interrupted session in ``out`` from its journal, as it was started
        (protocol, scenario, language, seed, HAL profile, clock, store)."""
        with private_files():
            return self._resume()

    def _run(self) -> SessionOutcome:
        self._wall0 = time.perf_counter()
        if _has_records(self.out / "journal.jsonl"):
            raise UsageError(f"{self.out} holds a session already: continue it with "
                             f"'clarc run --resume {self.out}', or give another --out")
        try:
            self.out.mkdir(parents=True, exist_ok=True, mode=0o700)
            os.chmod(self.out, 0o700)
        except OSError as e:
            raise UsageError(f"cannot make the output directory {self.out}: {e.strerror or e}") from e
        lock = _lock(self.out)
        devices = None
        try:
            # Everything that can refuse (the protocol, the devices, the store)
            # before the journal: a run that cannot start leaves no session behind.
            inst = self._instance()
            self.agents = self._agents()
            clock, sched = self._clock()
            g = self._world(inst, clock)
            devices = self._devices(sched)
            self._open_store(inst)
            self._open_network()
        except BaseException:
            if devices is not None:
                devices.close()
            if self.transport is not None:
                self.transport.close()
            lock.close()
            raise
        journal = JournalWriter(self.out / "journal.jsonl")
        # The header goes first, before anything can fail: a journal is always resumable.
        journal.write_record({
            "kind": "session", "event": "start", "time": 0.0, "protocol": inst.id,
            "protocol_file": self.protocol_file, "lang": self.lang,
            "patient": self.scenario.patient.get("id"), "scenario": self.scenario.name,
            "scenario_file": _absolute(self.scenario.source), "seed": self.config.seed,
            "session_id": self.session_id,
            "db": str(Path(self.config.db).resolve()) if self.config.db else None,
            "hal": self.config.hal, "started": self.started_wall.isoformat(timespec="seconds"),
            "realtime": self.config.realtime, "place": self.config.place,
            "project": str(self.res.project) if self.res.project else None,
            **({"agents": [_absolute(str(a)) for a in self.config.agents]} if self.config.agents else {})})
        journal.attach(g)
        return self._go(g, inst, clock, sched, devices, journal, None, lock)

    def _open_network(self) -> None:
        """The transport observers (``--share``) and the agents (``--distributed``) reach the
        session's DSR through."""
        if self.config.distributed and self.config.share is None:
            self.config.share = f"session-{os.getpid()}-{os.urandom(3).hex()}"
        if self.config.share is not None:
            check_chunk(self.config.share, "session key")
            self.transport = ZenohTransport(listen=list(self.config.listen) or None)
            if self.config.announce is not None:
                self.config.announce(f"sharing the DSR as session {self.config.share!r}: clarc dsr watch "
                                     f"--session {self.config.share} --connect {self.transport.endpoint}")

    def _agents(self) -> list[ResolvedAgent]:
        """The declared agents (the package's, installed packages', the project's,
        --agent's), every grammar and module checked before the session starts."""
        start = self.res.project.parent if self.res.project else Path.cwd()
        return resolve(declared(start, extra=self.config.agents), self.res.folders("grammars"))

    def _world(self, inst: Instance, clock: Any) -> DSRGraph:
        return build_world(Ontology.load(self.res.ontology), protocol=inst.id, lang=self.lang, items=inst.items,
                           phrases=inst.phrases, patient=self.scenario.patient, kind=inst.kind,
                           clinician=self.scenario.clinician, clock=clock.now)

    def _resume(self) -> SessionOutcome:
        self._wall0 = time.perf_counter()
        if not (self.out / "journal.jsonl").is_file():
            raise UsageError(f"{self.out} holds no session to resume (no journal.jsonl): "
                             "give the --out directory of the interrupted run")
        lock = _lock(self.out)
        try:
            head = resume_mod.header(self.out)
            if self.config.resources is None and head.get("project"):
                # The data the session was started with: the project it was started in.
                self.res = load_resources(Path(head["project"]).parent)
            state = resume_mod.load(self.out, Ontology.load(self.res.ontology))
            self.protocol_id = head.get("protocol_file") or head["protocol"]
            self.lang = head["lang"]
            self.config.seed = head.get("seed", 1)
            self.config.place = head.get("place", PLACE)
            self.config.hal = head.get("hal", self.config.hal)
            self.config.realtime = head.get("realtime", False)
            self.started_wall = datetime.fromisoformat(head["started"])
            if head.get("db") and self.config.db is None:
                self.config.db = Path(head["db"])
            self.session_id = head.get("session_id")
            self.config.agents = tuple(Path(a) for a in head.get("agents", []))
            self.t0 = state.time
            inst = self._instance()
            self.agents = self._agents()
            stored = self._open_store(inst, existing=self.session_id, ended=state.ended)
            rebuild = state.ended or stored
            if rebuild:
                # The results are in the store, or the journal has its end: nothing is
                # left to run, only the outputs (and the notification) a kill may have cut.
                return self._rebuild(state, inst)
        except BaseException:
            rebuild = True
            raise
        finally:
            if rebuild:
                if self.store is not None:
                    self.store.close()
                lock.close()
        clock, sched = self._clock()
        try:
            devices = self._devices(sched)
            self._open_network()
        except BaseException:
            if self.transport is not None:
                self.transport.close()
            if self.store is not None:
                self.store.close()
            lock.close()
            raise
        if len(state.graph.nodes):
            g = state.graph
            g.clock = clock.now
            journal = JournalWriter(self.out / "journal.jsonl").follow(g)
        else:  # killed between the header and the world: the session starts from the beginning
            g = self._world(inst, clock)
            journal = JournalWriter(self.out / "journal.jsonl").attach(g)
        resume_mod.settle(g)  # what was going on when the session died is not going on now
        resumed = {k: v for k, v in head.items() if k != "time"}
        return self._go(g, inst, clock, sched, devices, journal, {**resumed, "event": "resume"}, lock,
                        resumed=state)

    def _open_store(self, inst: Instance, existing: int | None = None, ended: bool = False) -> bool:
        """Open the store; for a resumed session, check it has the session. True
        when that session's results are stored already."""
        if self.config.db is None:
            return False
        self.store = Store(self.config.db)
        p, c = self.scenario.patient, self.scenario.clinician
        self.store.ensure_patient(p.get("id", "P001"), p.get("name"))
        self.store.ensure_clinician(c.get("id", "C001"), c.get("name"))
        self.store.ensure_room(self.config.room, "Room 1" if self.config.room == ROOM else None)
        if existing is not None:
            try:
                row = self.store.session(existing)
            except ClarcError as e:
                raise UsageError(f"the store {self.config.db} has no session {existing} for this "
                                 f"journal ({e}); give the store it was started with: --db PATH") from e
            stored = self.store.has_results(existing)
            if row.get("protocol") != inst.id or not (stored or ended or row.get("status") in
                                                       ("running", "interrupted")):
                raise UsageError(f"session {existing} in {self.config.db} is {row.get('status')} "
                                 f"({row.get('protocol')}): it cannot be continued from this journal")
            return stored
        booked = self.config.session_id
        if booked is not None:
            row = self.store.session(booked)  # UnknownSessionError: a clear message
            if row["status"] != "scheduled" or row["patient"] != p.get("id", "P001") or row["protocol"] != inst.id:
                raise UsageError(f"session {booked} is {row['status']}, {row['protocol']} for {row['patient']}: "
                                 f"it cannot be run as {inst.id} for {p.get('id', 'P001')}")
            self.session_id = booked
        else:
            self.session_id = self.store.schedule(p.get("id", "P001"), inst.id, clinician=c.get("id"),
                                                  room=self.config.room, lang=self.lang)
        self.store.start(self.session_id, self.started_wall.isoformat(timespec="seconds"),
                         out_dir=str(self.out.resolve()))
        return False

    def _rebuild(self, state: Any, inst: Instance) -> SessionOutcome:
        """The outputs of a session that is over, from its journal and the store.

        A kill after the results were stored (or after the journal's end) may
        have left results.json, transcript.txt or report.html unwritten, and
        the clinician unnotified: write what is missing; the session is not run.
        """
        wall0 = time.perf_counter()
        outputs = [self.out / f for f in OUTPUTS]
        if state.ended and all(p.is_file() for p in outputs):
            raise UsageError(f"the session in {self.out} ended already and its outputs are there; "
                             "nothing to resume")
        sched = Scheduler(VirtualClock(state.time))
        end = next((r for r in reversed(state.records)
                    if r.get("kind") == "session" and r.get("event") == "end"), None)
        g = state.graph
        if end is not None:
            finished, reason = end.get("status") == "finished", str(end.get("reason") or "")
        else:  # no end, but the results are stored: as the store has them (done, or interrupted)
            stored = self.store.session(self.session_id) if self.store and self.session_id else {}
            finished = stored.get("status", "done") == "done"
            reason = str(stored.get("reason") or "")
        res = self._results(g, inst, sched, status="done" if finished else "interrupted",
                            reason=None if finished else reason, who=answered_by(state.records))
        self._write_outputs(res, state.records, inst)
        with JournalWriter(self.out / "journal.jsonl") as journal:
            if not _notified(state.records) and self.store is not None and self.session_id is not None:
                if finished:
                    self._notify(g, inst, sched, total=res["total"])
                elif not any(n["session"] == self.session_id and "interrupted" in n["message"]
                             for n in self.store.notifications()):
                    self._notify_interrupted(inst, res, reason, sched)
                journal.write_record({"kind": "session", "event": "notified", "time": state.time})
            if end is None:
                journal.write_record({"kind": "session", "event": "end", "time": state.time,
                                      "status": "finished" if finished else "failed",
                                      "reason": "rebuilt from the journal and the store after a kill"})
        return SessionOutcome(res, self.out, self.session_id, time.perf_counter() - wall0, 0,
                              ["the session was over: its outputs were rebuilt from the journal"])

    # ---------------------------------------------------------------- run --

    def _go(self, g: DSRGraph, inst: Instance, clock: Any, sched: Scheduler, devices: hal_profile.Devices,
            journal: JournalWriter, header: dict[str, Any] | None, lock: Any,
            resumed: Any = None) -> SessionOutcome:
        wall0 = self._wall0
        # Session time: virtual time counts from 0 (and goes on from there on a
        # resume); on the real clock, from now.
        self.origin = 0.0
        # In virtual time the video is a record of the session, not a live feed:
        # a small frame every two seconds keeps a 15-minute session's encoding cheap.
        video = {} if self.config.realtime else {"video_fps": 0.5, "video_size": (320, 240)}
        ended: list[Progress] = []

        def on_end(p: Progress) -> None:
            ended.append(p)
            sched.stop()

        env = AgentEnv(devices, lang=self.lang, out=self.out,
                       options={"perception_period": self.config.perception_period, **video},
                       call=lambda reason: self._call(reason, sched),
                       services={"pelea": dict(
                           on_end=on_end, asp_dir=self.res.folders("asp")[0],
                           store=lambda graph, test: self._store_results(graph, inst, sched),
                           notify=lambda graph, test: self._notify(graph, inst, sched),
                           call=lambda graph, reason: self._call(reason, sched))})
        runtime: Any
        replica = None
        pelea: Executive | None = None
        acted_on: Any = devices
        if self.config.distributed:
            runtime = self._supervisor(g, inst, sched, journal, devices, on_end, video)
            acted_on = Stage(devices, runtime.act, sched.now)
            runtime.services["listen"] = acted_on.script_ops
        else:
            runtime = build_robot(g, devices, sched, journal=journal, agents=self.agents, env=env)
            pelea = env.provided["pelea"]
            replica = share(g, self.config.share, self.transport, dispatch=sched.post,
                            on_problem=lambda m: log.warning("shared DSR: %s", m)) \
                if self.transport is not None and self.config.share is not None else None
        if header is not None:
            runtime.note(header)
        patient = None
        acknowledge = self._await_clinician(g, sched, runtime.note,
                                            comes=lambda: patient.clinician_comes() if patient else None)
        if devices.has("asr", ScriptableRecognizer):  # else a person answers the robot
            patient = SimulatedPatient(self.scenario, g, sched, acted_on, seed=self.config.seed,
                                       acknowledge=acknowledge,
                                       scores=lambda item: [o.score for o in inst.item(item).options],
                                       says=lambda item: _sample_answers(inst, item),
                                       observed=lambda item: inst.item(item).observe, lang=self.lang,
                                       note=runtime.note)
            patient.attach(since=self.t0)
            if resumed is not None:
                patient.recall(resumed.records)
        watch = self._watch(g, sched, inst, pelea) if self.config.progress else None
        untrace = self.config.trace(g, sched, runtime) if self.config.trace is not None else None
        if self.config.observer is not None:
            self.config.observer(g, sched, devices)
        if self.config.speed and not self.config.realtime:
            self._pace(sched, self.config.speed)
        aborted: BaseException | None = None
        try:
            if isinstance(runtime, Supervisor):
                runtime.start()
            runtime.run(until=self.t0 + self.config.max_duration)
        except BaseException as e:  # Ctrl-C, or a bug: the session stays resumable
            aborted = e
        try:
            status = ended[0] if ended else None
            if isinstance(runtime, Supervisor):
                runtime.close()  # the agents' last records (the voice's incidents) come first
            else:
                _journal_voice(devices, runtime)
            if watch:
                watch()
            if untrace:
                untrace()
            if aborted is not None:  # an interrupt may say why (the reader of a --watch went away)
                why = f"interrupted ({aborted.args[0] if aborted.args else 'Ctrl-C'})" \
                    if isinstance(aborted, KeyboardInterrupt) else f"stopped by an error: {aborted!r}"
                runtime.note({"kind": "session", "event": "abort", "reason": why})
                self._report(g, inst, sched, None, patient, why, resumable=True)
            elif status is not None and status.status == "failed" and not _present(g):
                # The patient did not come back: the clinician is called, and the
                # test waits for them (it can be resumed once the patient is back).
                why = f"{self.scenario.patient.get('name') or 'the patient'} did not come back " \
                      f"in front of the robot"
                self._call(f"{why}; the test is interrupted and can be resumed", sched)
                runtime.note({"kind": "call", "agent": "session", "reason": why})
                runtime.note({"kind": "session", "event": "abort", "reason": why})
                self._report(g, inst, sched, None, patient, why, resumable=True)
            else:
                reason = status.reason if status else _time_limit(g)
                self._report(g, inst, sched, status, patient, reason)  # outputs, then the end
                runtime.note({"kind": "session", "event": "end",
                              "status": status.status if status else "timeout", "reason": reason})
        finally:
            runtime.close()
            if replica is not None:
                replica.close()
            if self.transport is not None:
                self.transport.close()
            journal.close()
            devices.close()
            if self.store is not None:
                self.store.close()
            lock.close()
        if aborted is not None:
            raise aborted
        results = json.loads((self.out / "results.json").read_text())
        return SessionOutcome(results, self.out, self.session_id, time.perf_counter() - wall0, sched.callbacks,
                              devices.notes)

    def _supervisor(self, g: DSRGraph, inst: Instance, sched: Scheduler, journal: JournalWriter,
                    devices: hal_profile.Devices, on_end: Callable[[Progress], None],
                    video: dict[str, Any]) -> Supervisor:
        """The agents, each in its own process, around this process's replica of the DSR."""
        assert self.transport is not None and self.config.share is not None
        profile = set(devices)
        names = self._process_agents(devices)
        roles = {r.decl.name: sorted(profile & (set(r.decl.needs) | set(r.decl.uses))) for r in self.agents}
        start = self.res.project.parent if self.res.project else Path.cwd()
        sup: Supervisor

        def end(status: str, reason: str | None) -> None:
            on_end(Progress(status=PlanStatus(status), reason=reason))
            sup.end(status, reason)

        config = {"start": str(start), "agents": [str(a) for a in self.config.agents],
                  "hal": self.config.hal, "lang": self.lang, "out": str(self.out.resolve()),
                  "options": {"perception_period": self.config.perception_period, **video},
                  "patient": devices.has("asr", ScriptableRecognizer), "roles": roles}
        sup = Supervisor(self.config.share, g, sched, self.transport, agents=names, config=config,
                         services={"store": lambda test: self._store_results(g, inst, sched),
                                   "notify": lambda test: self._notify(g, inst, sched),
                                   "call": lambda reason: self._call(reason, sched),
                                   "end": end},
                         journal=journal, out=self.out, endpoint=self.transport.endpoint or "",
                         remote=self.config.remote, announce=self.config.announce)
        return sup

    def _process_agents(self, devices: hal_profile.Devices) -> list[str]:
        """The agents that get a process of their own (their devices are in the profile).

        Raises:
            UsageError: ``--remote`` names none of them.
        """
        names = [r.decl.name for r in self.agents if all(role in devices for role in r.decl.needs)]
        unknown = sorted(set(self.config.remote) - set(names))
        if unknown:
            raise UsageError(f"--remote {unknown[0]}: not an agent of this session (its agents: "
                             f"{', '.join(names)})")
        return names

    def _times(self, sched: Scheduler) -> tuple[str, str, float]:
        duration = sched.now() - self.origin
        start = self.started_wall
        return (start.isoformat(timespec="seconds"),
                (start + timedelta(seconds=duration)).isoformat(timespec="seconds"), duration)

    def _results(self, g: DSRGraph, inst: Instance, sched: Scheduler, status: str = "done",
                 reason: str | None = None, who: dict[str, str] | None = None) -> dict[str, Any]:
        records = [r for _, r in read_records(self.out / "journal.jsonl")]
        started, ended, duration = self._times(sched)
        voice = [r for r in records if r.get("kind") == "voice"]
        self._keep_drawings(g)
        res = collect(g, records, protocol=inst.id, patient=self.scenario.patient.get("id", ""),
                      lang=self.lang, max_total=inst.max_total, started=started, ended=ended,
                      duration_s=duration, status=status, reason=reason, scenario=self.scenario.name,
                      who=who if who is not None else answered_by(records))  # the journal says who
        if voice:  # the voice failed during the session: say so beside the results
            degraded = [r for r in voice if r.get("event") == "degraded"]
            res["voice"] = {"incidents": len(voice),
                            "degraded": degraded[-1].get("message") if degraded else None}
        if inst.kind == "timed":  # the result is the walk's time, in seconds; and the walk phase by phase
            test = g.get_node("test").attrs
            walk_s = test.get("walk_s")
            res.update(total=walk_s, max_total=None, walk_s=walk_s,
                       phases=walk_phases(Timeline.from_records(records)))
            gait = gait_record(test)
            if gait is not None:  # the observational grade, estimated: the clinician confirms it
                grade = gait["grade"]
                res["gait"] = {**gait, "estimated": True,
                               "label": inst.grades.label(grade, self.lang) if inst.grades else f"grade {grade}"}
                # As an item, so the clinician confirms or changes it in review like any score.
                res["items"]["grade"] = {"status": "answered", "option": None, "score": grade, "by": "body",
                                         "who": "patient", "tries": 1, "observed": "gait",
                                         "seen": "; ".join(gait["reasons"]) or "a normal walk"}
                res["answered"] += 1
        # A band says what a total means: only for a complete test (a skipped
        # item would read as a lower score, a worse dependency, than the patient's).
        # A timed test's questions (a walking aid?) are asked before it: they do not score.
        missing = 0 if inst.kind == "timed" else \
            sum(i["status"] not in ("answered", "pending_review") for i in res["items"].values())
        review = [k for k, i in res["items"].items() if i["status"] == "pending_review"]
        res["band"] = None
        if missing:
            res["band_note"] = (f"not interpreted: {missing} of {len(res['items'])} items have no "
                                f"answer; the total counts only the answered ones")
        elif review:
            points = sum(int(res["items"][k].get("max_score") or 0) for k in review)
            res["band_note"] = (f"not interpreted until reviewed: {points} points ({', '.join(review)}) "
                                f"wait for the clinician's score")
        if inst.threshold is not None and res["total"] is not None:
            # Decided when it can be: above it on the points scored, or not even with every
            # point still open (items unanswered, or waiting for the review); else not yet.
            t = inst.threshold
            scored = {k for k, i in res["items"].items() if i["status"] == "answered"}
            still = sum(i.max_score for i in inst.items if i.id not in scored)
            met = True if t.verdict(res["total"]) else False if not t.verdict(res["total"] + still) else None
            res["threshold"] = {"above": t.above, "met": met, "source": t.source}
        if not missing and not review and status == "done" and res["total"] is not None:
            try:
                band = inst.band(res["total"])
                res["band"] = band.label
                if band.source:
                    res["band_source"] = band.source
            except ValueError:
                res["band_note"] = f"the total {res['total']} is outside the protocol's bands"
        return res

    def _keep_drawings(self, g: DSRGraph) -> None:
        """What the patient drew on the tablet, as images beside results.json (drawings/<item>.png)."""
        for item, strokes in drawings(g).items():
            ok, png = cv2.imencode(".png", render_strokes(strokes, canvas_for(strokes)))
            if ok:
                (self.out / "drawings").mkdir(exist_ok=True)
                _write_bytes(self.out / "drawings" / f"{item}.png", png.tobytes())

    def _store_results(self, g: DSRGraph, inst: Instance, sched: Scheduler) -> int:
        res = self._results(g, inst, sched)
        if self.store is not None:
            self.store.save_results(self.session_id, _storable(res), out_dir=str(self.out.resolve()))
        return int(round(res["total"] or 0))

    def _notify(self, g: DSRGraph, inst: Instance, sched: Scheduler, total: Any = None) -> str:
        if total is None:
            total = g.get_node("test").attrs.get("total")
        items = item_results(g)
        answered = sum(r["status"] == "answered" for r in items.values())
        review = sum(r["status"] == "pending_review" for r in items.values())
        # A total of the answered items alone is no result: the clinician reads that first. Items
        # the clinician scores are not a missing answer, but no result yet either.
        template = inst.phrases.get("notify", "") if answered == len(items) else \
            inst.phrases.get("notify_review", NOTIFY_REVIEW) if answered + review == len(items) else \
            inst.phrases.get("notify_incomplete", NOTIFY_INCOMPLETE)
        values = {"total": total, "max_total": inst.max_total, "answered": answered, "items": len(items),
                  "patient": inst.patient, "protocol": inst.name, "review": review}
        message = template.format(**values)  # the protocol's reader allows only these fields
        if self.store is not None and self.session_id is not None:
            self.store.notify(self.session_id, self.scenario.clinician.get("id", "C001"), message,
                              self._times(sched)[1])
        return message

    def _report(self, g: DSRGraph, inst: Instance, sched: Scheduler, status: Progress | None,
                patient: SimulatedPatient | None, reason: str, resumable: bool = False) -> None:
        ok = status is not None and status.status == "finished"
        res = self._results(g, inst, sched, status="done" if ok else "interrupted",
                            reason=None if ok else reason, who=patient.who if patient else None)
        self._write_outputs(res, [r for _, r in read_records(self.out / "journal.jsonl")], inst)
        if ok or self.store is None or self.session_id is None:
            return
        try:
            if resumable:
                self.store.mark_interrupted(self.session_id)  # no results yet: it can go on
            else:
                self.store.save_results(self.session_id, _storable(res), out_dir=str(self.out.resolve()))
            self._notify_interrupted(inst, res, reason, sched)
        except ClarcError as e:  # the outputs are written; the store says why it refused
            log.warning("the store did not take the interrupted session: %s", e)

    def _notify_interrupted(self, inst: Instance, res: dict[str, Any], reason: str, sched: Scheduler) -> None:
        if self.store is None or self.session_id is None:
            return
        answered = sum(i["status"] == "answered" for i in res["items"].values())
        self.store.notify(self.session_id, self.scenario.clinician.get("id", "C001"),
                          f"The {inst.name} session of {self.scenario.patient.get('name', '')} was "
                          f"interrupted ({reason}); {answered} of {len(inst.items)} items answered"
                          + (f", {res['total']} points from the answered items; not interpreted."
                             if inst.items else "."),
                          self._times(sched)[1])

    def _write_outputs(self, res: dict[str, Any], records: list[dict[str, Any]], inst: Instance) -> None:
        _write(self.out / "results.json", json.dumps(res, indent=2, ensure_ascii=False) + "\n")
        _write(self.out / "transcript.txt", transcript(records) + "\n")
        html = render_report(res, records, protocol_name=inst.name, band=res["band"],
                             item_texts={i.id: i.text for i in inst.items})
        _write(self.out / "report.html", html)

    def _call(self, reason: str, sched: Scheduler) -> str:
        """An agent calls the clinician: an urgent message in the store."""
        message = f"CLARC asks for you in {self._room_name()}: {reason}."
        if self.store is not None and self.session_id is not None:
            self._calls.append(self.store.notify(self.session_id, self.scenario.clinician.get("id", "C001"),
                                                 message, self._times(sched)[1]))
        return message

    def _room_name(self) -> str:
        if self.config.room == ROOM:
            return "Room 1"
        return self.config.room

    def _await_clinician(self, g: DSRGraph, sched: Scheduler, note: Callable[[dict[str, Any]], None],
                         comes: Callable[[], None]) -> Callable[[], None]:
        """While the test is paused, the clinician's acknowledgement ends the pause: every call
        marked read in the store (``clarc sessions ack``), polled every ACK_POLL_S of session
        time, or the scenario's ``clinician_ack``; then ``comes()`` (the clinician is with the
        patient: a simulated one who fell is helped up). Returns the acknowledgement, for the latter."""
        polling = [False]

        def paused() -> bool:
            a = g.get_node("test").attrs if "test" in g else {}
            return a.get("paused") is True and a.get("acknowledged") is not True

        def acknowledge() -> None:
            if paused():
                with g.transaction():
                    g.update_node("test", acknowledged=True)
                note({"kind": "clinician", "event": "ack"})
                comes()

        def poll() -> None:
            polling[0] = paused()
            if not polling[0] or self.store is None or self.session_id is None:
                return
            calls = {n["id"]: n for n in self.store.notifications() if n["session"] == self.session_id}
            if self._calls and all(calls.get(i, {}).get("read") for i in self._calls):
                acknowledge()
                polling[0] = False
            else:
                sched.after(ACK_POLL_S, poll)

        def changed(cs: ChangeSet) -> None:
            if not polling[0] and paused() and self.store is not None:
                polling[0] = True
                sched.after(ACK_POLL_S, poll)
        g.subscribe(changed)
        return acknowledge

    def _pace(self, sched: Scheduler, speed: float) -> None:
        """Hold virtual time back to ``speed`` times the wall clock (10 ticks per virtual second)."""
        wall0, v0 = time.perf_counter(), sched.now()

        def tick() -> None:
            ahead = (sched.now() - v0) / speed - (time.perf_counter() - wall0)
            if ahead > 0:
                time.sleep(ahead)
            sched.after(0.1, tick)
        sched.after(0.1, tick)

    def _watch(self, g: DSRGraph, sched: Scheduler, inst: Instance,
               pelea: Executive | None) -> Callable[[], None]:
        """Progress for a live view, at most ~10 times per wall second."""
        assert self.config.progress is not None
        show = self.config.progress
        last = [0.0]

        def snapshot() -> dict[str, Any]:
            cur = next((e.dst for e in g.get_edges("test", label="current")), None)
            part = next(iter(g.get_edges("test", label="is_in")), None)
            items = [g.get_node(i.id).attrs for i in inst.items]
            return {"time": sched.now(), "item": cur, "saying": part.attrs.get("text") if part else "",
                    "speaking": g.get_edge("robot", "speaking", "is") is not None,
                    "patient": ("with the robot" if g.get_edge("robot", "person", "is_with") else "out of view"),
                    "waiting": g.get_edge("person", "answer", "waiting") is not None,
                    "done": sum(a.get("status") in ("answered", "skipped") for a in items),
                    "items": len(items), "stamp": time.time(), **_plan_progress(g, pelea)}

        def changed(cs: Any) -> None:
            now = time.perf_counter()
            if now - last[0] >= self.config.progress_interval:
                last[0] = now
                show(snapshot())
        unsubscribe = g.subscribe(changed)

        def done() -> None:
            unsubscribe()
            show(snapshot())
        return done


def _plan_progress(g: DSRGraph, pelea: Executive | None) -> dict[str, Any]:
    """PELEA's step, replans and status: from the executive in this process, else
    (distributed) from the plan it keeps in the DSR."""
    if pelea is not None:
        return {"plan": str(pelea.progress.step or ""), "replans": pelea.progress.replans,
                "status": pelea.progress.status}
    plan = g.nodes.get("plan")
    if plan is None:
        return {"plan": "", "replans": 0, "status": PlanStatus.IDLE}
    step = g.nodes.get(f"plan_step_{plan.attrs.get('step')}")
    action = f"{step.attrs.get('action')}({', '.join(map(str, step.attrs.get('args') or []))})" if step else ""
    return {"plan": action, "replans": plan.attrs.get("replans", 0), "status": plan.attrs.get("status", "")}


def _journal_voice(devices: hal_profile.Devices, runtime: Any) -> None:
    """The voice's incidents (a crashed or hung synthesis worker, speech given
    up for silence) into the journal, with the time each happened."""
    if not devices.has("tts", VoiceIncidents):
        return
    for n in devices.require("tts", VoiceIncidents).notices:
        runtime.note({"kind": "voice", "event": n.kind.value, "at": n.time, "message": n.message,
                      "failure": n.failure.value if n.failure is not None else None})


OUTPUTS = ("results.json", "transcript.txt", "report.html")
"""The files a session writes at its end (the journal, audio and video as it goes)."""


def _notified(records: list[dict[str, Any]]) -> bool:
    """The clinician was told the session is over (PELEA's notify, or a rebuild's)."""
    return any((r.get("kind") == "firing" and r.get("rule") == "notify_clinician"
                and r.get("phase") == "done") or (r.get("kind") == "session" and r.get("event") == "notified")
               for r in records)


def _sample_answers(inst: Instance, item: str) -> tuple[str, str] | None:
    """What a simulated patient says to an open item: the right answer, a wrong one."""
    opened = inst.item(item).open
    return (opened.best, opened.worst) if opened is not None else None


def _time_limit(g: DSRGraph) -> str:
    """Why a session ran out of time: paused for the clinician, or just the limit."""
    a = g.get_node("test").attrs if "test" in g else {}
    if a.get("paused") is True:
        return (f"the test was paused for the clinician ({a.get('paused_because') or 'a call'}), who did not "
                "acknowledge the call before the session's time limit")
    return "session time limit reached"


def _present(g: DSRGraph) -> bool:
    """The patient is with the robot (PELEA's ``present`` fluent)."""
    return g.get_edge("robot", "person", "is_with") is not None


def _storable(res: dict[str, Any]) -> dict[str, Any]:
    """The store keeps answered and skipped items; items never asked are not results.
    A timed test has no items: its time stays in the stored results.json."""
    out = dict(res)
    if res.get("walk_s") is not None or res.get("max_total") is None:
        out.pop("total", None)
    out["items"] = {k: v for k, v in res["items"].items()
                    if v["status"] in ("answered", "skipped", "pending_review")}
    return out


def _absolute(source: str) -> str:
    """A scenario's file as an absolute path (a resume may run from elsewhere)."""
    return source if source.startswith("<") else str(Path(source).resolve())


def _write(path: Path, text: str) -> None:
    """Write through a temporary file and a rename: a kill never leaves half a file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def _write_bytes(path: Path, data: bytes) -> None:
    """As :func:`_write`, for an image."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _has_records(journal: Path) -> bool:
    """The journal holds a whole record (a kill while its first line was being
    written leaves none: that session never began)."""
    try:
        with journal.open("rb") as f:
            return b"\n" in f.read(1 << 16)
    except FileNotFoundError:
        return False


@contextmanager
def private_files() -> Iterator[None]:
    """Everything a session creates is its owner's only: files 0600, folders
    0700, whatever the umask (the store, the journal, the transcript, the
    audio, the video and the results are patient data). The umask is the
    process's, so devices' own writers (OpenCV's video, the voice's worker)
    follow it too."""
    old = os.umask(0o077)
    try:
        yield
    finally:
        os.umask(old)


def _lock(out: Path) -> Any:
    """Hold an exclusive lock on the session directory while it runs."""
    f = open(out / ".lock", "w")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.close()
        raise UsageError(f"a session is running in {out} (another clarc run holds it)") from None
    return f
