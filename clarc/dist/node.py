"""One declared agent in a process of its own: ``clarc agent NAME --session KEY``.

The process asks the session for its settings (``clarc/KEY/config``), finds
the agent among the declared ones (the package's eight, installed packages',
the project's, the run's ``--agent`` files), opens the devices the agent
needs and uses from the session's HAL profile, and joins the session's DSR
with a replica of its own (snapshot first, then the live stream). Its
firings, plans and notes go to the session's journal (``rec`` messages); the
services only the session has (the store, the clinician's messages, the end
of the test) are requests to it (:mod:`clarc.dist.control`).

Time. In virtual time the session is the clock master: this process runs
only in the turns the session gives it (``turn``: run everything due by the
session's time, then say so) and answers its barriers (``sync``: apply
every change set published so far, then say whether anything is to do).
On the wall clock it runs freely.

A restarted agent (its stream has change sets from before: its previous
process died) finds the actions its predecessor left running and fails them
(their rules' ``on_fail``) in its first turn.
"""

from __future__ import annotations

import logging
import os
import queue
import threading
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable

from clarc.agents.actions import AgentEnv
from clarc.agents.declared import declared, resolve
from clarc.agents.robot import LISTENED, make_agent
from clarc.agents.runtime import ActionFailed, Runtime
from clarc.agents.scheduler import Scheduler
from clarc.clock import VirtualClock, WallClock
from clarc.dist import control
from clarc.dist import transport as keys
from clarc.dist.replica import Replica
from clarc.dist.share import SESSION_AGENT as SESSION
from clarc.dist.share import session_alive
from clarc.dist.transport import Transport, TransportError
from clarc.dist.wire import WireError
from clarc.dist.zenoh_transport import ZenohTransport
from clarc.dsr.graph import DSRGraph
from clarc.dsr.ontology import Ontology
from clarc.errors import UsageError
from clarc.resources import load_resources
from clarc.rete.engine import FiringError
from hal import profile as hal_profile
from hal.capabilities import Drawable, Playable, Pressable, ScriptableRecognizer, Staged, VoiceIncidents

log = logging.getLogger("clarc.dist")

ACTS: dict[str, type] = {"press": Pressable, "set_scene": Staged, "play": Playable, "draw": Drawable}
"""What the simulated patient may do to a device, and the capability it needs."""

REQUEST_TIMEOUT = 60.0
"""Seconds a request to the session may take (a store write, a barrier behind it)."""


class SessionGone(TransportError):
    """The session's process stopped answering: this agent's process ends."""


class AgentNode:
    """Agent ``name`` of session ``session``, over ``transport`` (connected to the session)."""

    def __init__(self, name: str, session: str, transport: Transport, *, wait: float = 10.0) -> None:
        self.name = keys.check_chunk(name, "agent")
        self.session = keys.check_chunk(session, "session key")
        self.transport = transport
        self.wait = wait
        self.ctl: queue.SimpleQueue[dict[str, Any]] = queue.SimpleQueue()
        self.inbox: queue.SimpleQueue[Callable[[], None]] = queue.SimpleQueue()
        self._replies: dict[int, tuple[threading.Event, list[dict[str, Any]]]] = {}
        self._ids = iter(range(1, 1 << 62))
        self._lock = threading.Lock()
        self._session_gone = threading.Event()
        self._orphans = False
        self.virtual = True
        self.sched: Scheduler | None = None
        self.replica: Replica | None = None
        self.devices: Any = None
        self.runtime: Runtime | None = None

    # ------------------------------------------------------------ talking --

    def send(self, type_: str, **fields: Any) -> None:
        self.transport.publish(control.up_key(self.session, self.name),
                               control.encode(type_, self.name, **fields))

    def request(self, service: str, **args: Any) -> Any:
        """Ask the session for ``service``; its answer (or ActionFailed with its error)."""
        assert self.replica is not None
        with self._lock:
            rid = next(self._ids)
            done = threading.Event()
            box: list[dict[str, Any]] = []
            self._replies[rid] = (done, box)
        self.send("req", id=rid, service=service, head=self.replica.head, args=args)
        deadline = time.monotonic() + REQUEST_TIMEOUT
        while not done.wait(0.2):
            if self._session_gone.is_set() or time.monotonic() > deadline:
                self._replies.pop(rid, None)
                raise ActionFailed(f"the session did not answer the {service!r} request")
        self._replies.pop(rid, None)
        rep = box[0]
        if rep.get("error"):
            raise ActionFailed(str(rep["error"]))
        return rep.get("result")

    def _decode(self, payload: bytes, what: str) -> dict[str, Any] | None:
        try:
            return control.decode(payload)
        except WireError as e:
            log.warning("agent %s: %s refused: %s", self.name, what, e)
            return None

    def _on_ctl(self, key: str, payload: bytes) -> None:
        msg = self._decode(payload, "control message")
        if msg is None:
            return
        if msg["type"] == "rep":
            waiting = self._replies.get(msg["id"])
            if waiting is not None:
                waiting[1].append(msg)
                waiting[0].set()
            return
        if self.virtual or self.sched is None:
            self.ctl.put(msg)
        else:
            self.sched.post(lambda: self._handle(msg))

    # ------------------------------------------------------------- start --

    def _config(self) -> dict[str, Any]:
        if not session_alive(self.transport, self.session, self.wait):
            raise TransportError(f"no session {self.session!r} runs there (waited {self.wait:g} s); "
                                 "start one with: clarc run --distributed")
        for payload in self.transport.query(control.config_key(self.session), b"", self.wait):
            msg = self._decode(payload, "configuration")
            if msg is not None and msg["type"] == "config":
                return msg
        raise TransportError(f"session {self.session!r} gave no configuration: is it run with "
                             "--distributed?")

    def start(self) -> bool:
        """Join the session; False when the agent cannot run in it (the session is told why)."""
        cfg = self._config()
        self.virtual = bool(cfg["virtual"])
        if not Path(cfg["start"]).is_dir():  # another machine: the project is where the agent runs
            cfg["start"] = str(Path.cwd())
        res = load_resources(cfg["start"])
        decls = [d for d in declared(cfg["start"], extra=cfg.get("agents", [])) if d.name == self.name]
        if not decls:
            names = ", ".join(sorted(d.name for d in declared(cfg["start"], extra=cfg.get("agents", []))))
            raise UsageError(f"no agent {self.name!r} is declared for session {self.session!r} "
                             f"(declared: {names})")
        r = resolve(decls, res.folders("grammars"))[0]
        clock = VirtualClock(cfg["time"]) if self.virtual else WallClock(cfg["time"])
        self.sched = sched = Scheduler(clock)
        graph = DSRGraph(agent=self.name, ontology=Ontology.load(res.ontology), clock=sched.now)
        self.transport.subscribe(control.ctl_key(self.session, self.name), self._on_ctl)
        self.transport.watch_alive(keys.alive(self.session, SESSION),
                                   lambda _k, alive: None if alive else self._gone())
        self.replica = Replica(self.session, self.name, graph, self.transport,
                               allowed_agents=cfg["allowed"],
                               dispatch=self.inbox.put if self.virtual else sched.post,
                               on_problem=lambda m: log.warning("agent %s: %s", self.name, m)).join()
        restarted = self.replica.streams.get(self.name, 0) > 0
        profile = hal_profile.load_profile(cfg["hal"], res.folders("profiles"))
        roles = set(r.decl.needs) | set(r.decl.uses)
        mine = replace(profile, roles={k: v for k, v in profile.roles.items() if k in roles})
        self.devices = devices = hal_profile.open_devices(mine, clock=sched)
        if cfg.get("patient") and devices.has("asr", ScriptableRecognizer):
            devices["asr"].before_listen = self._script
        options = dict(cfg.get("options", {}))
        if options.get("video_size"):
            options["video_size"] = tuple(options["video_size"])
        env = AgentEnv(devices, lang=cfg["lang"], out=Path(cfg["out"]) if cfg.get("out") else None,
                       options=options, call=lambda reason: self.request("call", reason=reason),
                       services={"pelea": dict(
                           asp_dir=res.folders("asp")[0],
                           on_end=lambda p: self.request("end", status=str(p.status), reason=p.reason),
                           store=lambda g, test: self.request("store", test=test),
                           notify=lambda g, test: self.request("notify", test=test),
                           call=lambda g, reason: self.request("call", reason=reason))})
        agent = make_agent(r, env)
        if agent is None:
            self.send("hello", running=False, pid=os.getpid(),
                      reason=f"agent {self.name!r} cannot run in this session (a device it needs is absent)")
            return False
        self.runtime = runtime = Runtime(graph, sched, journal=_Up(self))
        for role in LISTENED:
            if role in devices:
                runtime.attach_device(role, devices[role])
        runtime.add(agent)
        self._orphans = restarted
        self.send("hello", running=True, pid=os.getpid(), restarted=restarted)
        return True

    # --------------------------------------------------------------- run --

    def run(self) -> int:
        """Serve the session until it stops (0), or is gone (1)."""
        try:
            if not self.start():
                return 0
            return self._lockstep() if self.virtual else self._free()
        except SessionGone as e:
            log.error("agent %s: %s", self.name, e)
            return 1
        finally:
            self.close()

    def _lockstep(self) -> int:
        assert self.sched is not None
        while True:
            msg = self._next_ctl()
            if msg["type"] == "stop":
                self._bye()
                return 0
            self._handle(msg)

    def _free(self) -> int:
        assert self.sched is not None
        sched = self.sched

        def keep_alive() -> None:  # an idle scheduler would return; this one serves until stopped
            if self._session_gone.is_set():
                sched.stop()
            else:
                sched.after(0.2, keep_alive)
        keep_alive()
        if self._orphans:
            sched.soon(self._fail_orphans)
        sched.run()
        return 1 if self._session_gone.is_set() else 0

    def _handle(self, msg: dict[str, Any]) -> None:
        t = msg["type"]
        if self.virtual and t in ("sync", "turn", "act"):
            self._keep_time(float(msg["time"]))
        if t == "sync":
            self._catch_up(msg["heads"])
            self.send("ready", n=msg["n"], work=self._work(float(msg.get("time", 0.0))),
                      next=self.sched.next_time() if self.sched else None)
        elif t == "turn":
            self._turn(msg)
        elif t == "act":
            self._act(msg)
        elif t == "stop":  # wall clock
            self._bye()
            if self.sched is not None:
                self.sched.stop()
        else:
            log.warning("agent %s: unexpected %r message from the session", self.name, t)

    def _turn(self, msg: dict[str, Any]) -> None:
        assert self.sched is not None and self.replica is not None
        self._catch_up(msg["heads"])
        if self._orphans:
            self._fail_orphans()
        self.sched.run(until=float(msg["time"]))
        self.send("done", n=msg["n"], head=self.replica.head, next=self.sched.next_time())

    def _keep_time(self, t: float) -> None:
        """The session's time, before anything is applied: what the matchers time (a
        ``for:``) counts from the session's now."""
        assert self.sched is not None
        clock = self.sched.clock
        if isinstance(clock, VirtualClock) and clock.now() < t:
            try:
                clock.move(t)
            except ValueError as e:  # a timer of ours the session did not know of: run it now
                log.warning("agent %s: %s", self.name, e)
                clock.set(t)

    def _work(self, now: float) -> bool:
        assert self.sched is not None and self.runtime is not None
        for runner in self.runtime.runners.values():
            runner.drop_idle_pump()  # a turn for a look at an empty agenda is a round trip for nothing
        return self._orphans or self.sched.due_by(now)

    def _fail_orphans(self) -> None:
        self._orphans = False
        assert self.runtime is not None
        for runner in self.runtime.runners.values():
            for firing in runner.engine.orphans():
                log.warning("agent %s: %s was running when the agent's process died: it failed",
                            self.name, firing.rule.name)
                try:
                    firing.fail(ActionFailed("the agent's process died during the action"))
                except FiringError:
                    pass  # journalled by the recorder

    def _next_ctl(self) -> dict[str, Any]:
        # Change sets wait in the inbox until the next barrier or turn says what time it
        # is: applied at a stale time, a matcher's ``for:`` would count from the past.
        while True:
            try:
                return self.ctl.get(timeout=0.05)
            except queue.Empty:
                if self._session_gone.is_set():
                    raise SessionGone(f"the process of session {self.session!r} is gone") from None

    def _drain(self) -> None:
        drain(self.inbox)

    def _catch_up(self, heads: dict[str, int]) -> None:
        """Apply every change set of ``heads`` (received, or fetched from the history)."""
        assert self.replica is not None
        start = time.monotonic()
        asked = start
        while True:
            self._drain()
            if self.replica.has(heads):
                return
            if time.monotonic() - asked > 0.5:
                asked = time.monotonic()
                if self.replica.catch_up(heads):
                    return
            if time.monotonic() - start > REQUEST_TIMEOUT or self._session_gone.is_set():
                log.warning("agent %s: could not apply all of %s", self.name, heads)
                return
            try:
                self.inbox.get(timeout=0.02)()
            except queue.Empty:
                pass

    # ------------------------------------------------------ the patient --

    def _script(self) -> None:
        """Before the recogniser listens: what the simulated patient scripted for it."""
        asr = self.devices.require("asr", ScriptableRecognizer)
        for op, args in self.request("listen") or []:
            if op == "clear":
                asr.clear()
            elif op == "script":
                asr.script(args)

    def _act(self, msg: dict[str, Any]) -> None:
        role, op, args = msg["role"], msg["op"], msg.get("args") or {}
        need = ACTS.get(op)
        if need is None or not isinstance(args, dict) or role not in self.devices \
                or not self.devices.has(role, need):
            log.warning("agent %s: the patient's act %r on %r refused", self.name, op, role)
            return
        try:
            getattr(self.devices[role], op)(**args)
        except (TypeError, ValueError) as e:
            log.warning("agent %s: the patient's act %r on %r failed: %s", self.name, op, role, e)

    # -------------------------------------------------------------- end --

    def _bye(self) -> None:
        if self.devices is not None and self.devices.has("tts", VoiceIncidents) and self.runtime:
            for n in self.devices.require("tts", VoiceIncidents).notices:
                self.runtime.note({"kind": "voice", "event": n.kind.value, "at": n.time, "message": n.message,
                                   "failure": n.failure.value if n.failure is not None else None})
        self.send("bye")

    def _gone(self) -> None:
        self._session_gone.set()
        if self.sched is not None and not self.virtual:
            self.sched.post(lambda: None)

    def close(self) -> None:
        if self.runtime is not None:
            self.runtime.close()
        if self.replica is not None:
            self.replica.close()
        if self.devices is not None:
            self.devices.close()


def drain(inbox: "queue.SimpleQueue[Callable[[], None]]") -> None:
    """Run every callable ``inbox`` holds now (change sets to apply, messages), without waiting."""
    while True:
        try:
            fn = inbox.get_nowait()
        except queue.Empty:
            return
        fn()


class _Up:
    """The agent's journal: each record goes to the session's."""

    def __init__(self, node: AgentNode) -> None:
        self.node = node

    def write_record(self, record: dict[str, Any]) -> None:
        self.node.send("rec", record=record)


def run_agent(name: str, session: str, connect: list[str], listen: list[str] | None = None,
              wait: float = 10.0) -> int:
    """``clarc agent``: agent ``name`` of session ``session`` reached at ``connect``."""
    transport = ZenohTransport(listen=listen, connect=connect)
    try:
        return AgentNode(name, session, transport, wait=wait).run()
    finally:
        transport.close()
