"""The session's side of a distributed session: agent processes, the clock, the services.

``clarc run --distributed`` keeps in the session's process what only it
owns -- the journal, the store, the clock, the simulated patient -- and
starts every declared agent as ``clarc agent NAME --session KEY --connect
ENDPOINT`` (:mod:`clarc.dist.node`). The :class:`Supervisor`:

- serves ``clarc/KEY/config`` (what an agent needs to start) and a replica
  of the DSR (the session's stream; the journal records every change set
  applied);
- writes the agents' records into the journal and answers their requests
  (store the results, notify or call the clinician, the end of the test,
  the patient's script before a listen), each once it has applied the
  asker's change sets up to the request;
- moves virtual time in lockstep. A *barrier* (``sync``) waits until every
  replica has applied every change set published; then one process that
  has something to do at the current time gets a *turn* and runs it: the
  session first (its patient acts), then the agents first come, first
  served (the one that got something to do first; ties in the order they
  are declared), as the callbacks of one process's scheduler run; the
  barrier again, and so on. Only when nobody has anything to do at that
  time does the clock move, to the earliest timer of all. One process runs
  at a time, in an order that does not depend on the network: a session
  gives the same results every time, and the same as in one process;
- supervises: an agent whose process dies (its liveliness token is gone,
  or the process exited) is started again, rejoins from the snapshot, and
  fails the actions its predecessor left running; the session goes on.
"""

from __future__ import annotations

import logging
import os
import queue
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable

from clarc.agents.scheduler import Scheduler
from clarc.dist import control
from clarc.dist import transport as keys
from clarc.dist.node import SESSION, drain
from clarc.dist.replica import Replica
from clarc.dist.transport import Transport
from clarc.dist.wire import WireError
from clarc.dsr.graph import DSRGraph
from clarc.errors import ClarcError

log = logging.getLogger("clarc.dist")

START_TIMEOUT = 60.0
"""Seconds an agent's process has to join (imports, devices, the snapshot)."""

REPLY_TIMEOUT = 120.0
"""Seconds an agent has to end a turn or pass a barrier before it counts as hung."""

MAX_RESTARTS = 5
"""Restarts of one agent before the session goes on without it."""

REMOTE_TIMEOUT = 300.0
"""Seconds the session waits for an agent started by hand (``--remote``) to join or rejoin."""

RECORDS = frozenset({"firing", "error", "plan", "note", "voice"})
"""The kinds of journal record an agent may send (the session writes the others)."""

Service = Callable[..., Any]


class AgentFailed(ClarcError):
    """An agent's process could not be started, or died too often."""


class _Proc:
    def __init__(self, name: str, remote: bool = False) -> None:
        self.name = name
        self.remote = remote  # started by hand (elsewhere): waited for, never started here
        self.popen: subprocess.Popen[bytes] | None = None
        self.alive = False
        self.joined = False  # said hello, running
        self.absent = False  # said it cannot run in this session
        self.head = 0
        self.next: float | None = None
        self.work = True
        self.restarts = 0
        self.dead = False  # died, not restarted yet
        self.last: dict[str, Any] | None = None  # its last ready, done or bye


class Supervisor:
    """Agents ``agents`` (names, in order) of session ``key`` around ``graph``.

    Args:
        graph: the session's DSR (its journal attached).
        sched: the session's scheduler (its clock is the session's).
        transport: the session's network (agents connect to its endpoint).
        config: what ``clarc/KEY/config`` serves (see :mod:`clarc.dist.node`).
        services: name -> function of the request's arguments (``store``, ...).
        journal: the session's journal (``write_record``).
        out: where the agents' logs go (``agents/NAME.log``).
    """

    def __init__(self, key: str, graph: DSRGraph, sched: Scheduler, transport: Transport, *,
                 agents: list[str], config: dict[str, Any], services: dict[str, Service],
                 journal: Any, out: Path | None, endpoint: str,
                 command: list[str] | None = None, remote: tuple[str, ...] = (),
                 announce: Callable[[str], None] | None = None) -> None:
        self.key = keys.check_chunk(key, "session key")
        self.graph = graph
        self.sched = sched
        self.transport = transport
        self.virtual = sched.virtual
        self.procs = {a: _Proc(a, remote=a in remote) for a in agents}
        self.announce = announce or (lambda text: log.warning("%s", text))
        self.order = list(agents)
        self.config = {**config, "virtual": self.virtual, "allowed": [SESSION, *agents]}
        self.services = services
        self.journal = journal
        self.out = out
        self.endpoint = endpoint
        self.command = command or [sys.executable, "-m", "clarc", "agent"]
        self.inbox: queue.SimpleQueue[Callable[[], None]] = queue.SimpleQueue()
        self.ended = False
        self._deferred: list[dict[str, Any]] = []
        self._n = 0
        self._unsubs: list[Callable[[], None]] = []
        self.replica: Replica | None = None
        self._closed = False
        self.stats = {"turns": 0, "barriers": 0, "restarts": 0}

    # ------------------------------------------------------------ journal --

    def note(self, rec: dict[str, Any]) -> None:
        self.journal.write_record({"kind": rec.get("kind", "note"), "time": self.sched.now(),
                                   **{k: v for k, v in rec.items() if k != "kind"}})

    # -------------------------------------------------------------- start --

    def start(self) -> None:
        """Serve, start every agent's process, wait until each has joined (or said it cannot run).

        Raises:
            AgentFailed: an agent's process did not join in time.
        """
        t = self.transport
        post = self.inbox.put if self.virtual else self.sched.post
        self._unsubs.append(t.serve(control.config_key(self.key), self._serve_config))
        self._unsubs.append(t.subscribe(control.up_key(self.key), lambda _k, p: post(lambda: self._up(p))))
        self.replica = Replica(self.key, SESSION, self.graph, t, allowed_agents=self.order,
                               dispatch=post, on_problem=lambda m: log.warning("distributed DSR: %s", m)).join()
        self._unsubs.append(t.watch_alive(keys.alive(self.key),
                                          lambda k, alive: post(lambda: self._alive(k, alive))))
        self._unsubs.append(self.graph.subscribe(lambda cs: self._kick()))
        for p in self.procs.values():
            self._spawn(p)
        remote = any(p.remote for p in self.procs.values())
        self._wait(lambda: all(self._joined(p) for p in self.procs.values()),
                   REMOTE_TIMEOUT if remote else START_TIMEOUT, "the agents' processes to join")
        for p in list(self.procs.values()):
            if p.absent:
                self.order.remove(p.name)

    def _spawn(self, p: _Proc) -> None:
        argv = [*self.command, p.name, "--session", self.key, "--connect", self.endpoint]
        if p.remote:
            p.popen = None
            p.joined = p.absent = p.dead = False
            p.work = True
            self.announce(f"waiting for agent {p.name!r}: start it with: clarc agent {p.name} --session "
                          f"{self.key} --connect {self.endpoint}")
            return
        logf = None
        if self.out is not None:
            (self.out / "agents").mkdir(exist_ok=True, mode=0o700)
            logf = open(self.out / "agents" / f"{p.name}.log", "ab")
        try:
            p.popen = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=logf or subprocess.DEVNULL,
                                       stderr=subprocess.STDOUT, env={**os.environ, "PYTHONUNBUFFERED": "1"})
        except OSError as e:
            raise AgentFailed(f"cannot start agent {p.name!r} ({' '.join(argv)}): {e}") from e
        finally:
            if logf is not None:
                logf.close()
        p.joined = p.absent = p.dead = False
        p.work = True

    def _joined(self, p: _Proc) -> bool:
        """Whether ``p`` has joined (or said it cannot run). A process killed by a signal
        before it joined is started again; AgentFailed if one ended by itself (an error)."""
        if p.joined or p.absent:
            return True
        code = p.popen.poll() if p.popen is not None else None
        if code is not None and code < 0 and p.restarts < MAX_RESTARTS:
            p.restarts += 1
            self.stats["restarts"] += 1
            log.warning("agent %s was killed (signal %d) before it joined: starting it again", p.name, -code)
            self._spawn(p)
            return False
        if code is not None:
            raise AgentFailed(f"agent {p.name!r} ended (exit {code}) before joining the session: "
                              f"{self._last_words(p)}")
        return False

    def _last_words(self, p: _Proc) -> str:
        """The last line its process wrote (its log), to say why it stopped."""
        if self.out is None:
            return "(no log)"
        try:
            lines = (self.out / "agents" / f"{p.name}.log").read_text(errors="replace").strip().splitlines()
        except OSError:
            return "(no log)"
        return lines[-1][:300] if lines else "(it wrote nothing)"

    def _serve_config(self, key: str, request: bytes) -> bytes:
        return control.encode("config", SESSION, time=self.sched.now(), **self.config)

    # ----------------------------------------------------------- messages --

    def _up(self, payload: bytes) -> None:
        try:
            msg = control.decode(payload)
        except WireError as e:
            log.warning("distributed session: %s", e)
            return
        p = self.procs.get(msg["agent"])
        if p is None:
            log.warning("distributed session: a message from %r, not an agent of this session", msg["agent"])
            return
        t = msg["type"]
        if t == "rec":
            if msg["record"]["kind"] in RECORDS:
                self.journal.write_record(msg["record"])
            else:
                log.warning("agent %s: a %r record refused (agents send: %s)", p.name,
                            msg["record"]["kind"], ", ".join(sorted(RECORDS)))
        elif t == "hello":
            p.joined, p.absent = bool(msg["running"]), not msg["running"]
            if p.absent:
                log.info("agent %s: %s", p.name, msg.get("reason", "not running"))
        elif t == "req":
            self._deferred.append(msg)
            self._serve_deferred()
        elif t in ("ready", "done", "bye"):
            p.last = msg
        else:
            log.warning("agent %s: unexpected %r message", p.name, t)

    def _kick(self) -> None:
        if not self.virtual and self._deferred:
            self.sched.soon(self._serve_deferred)

    def _serve_deferred(self) -> None:
        """Answer the requests whose asker's change sets are all applied here."""
        assert self.replica is not None
        ready = [m for m in self._deferred if self.replica.has({m["agent"]: m["head"]})]
        for m in ready:
            self._deferred.remove(m)
            result, error = None, None
            fn = self.services.get(m["service"])
            try:
                if fn is None:
                    raise ClarcError(f"the session has no service {m['service']!r}")
                result = fn(**(m.get("args") or {}))
            except Exception as e:  # the asker's action fails, the session goes on
                log.warning("agent %s: %s failed: %s", m["agent"], m["service"], e)
                error = f"{type(e).__name__}: {e}"
            self._send(m["agent"], "rep", id=m["id"], result=result, error=error)

    def _send(self, agent: str, type_: str, **fields: Any) -> None:
        self.transport.publish(control.ctl_key(self.key, agent), control.encode(type_, agent, **fields))

    def act(self, role: str, op: str, args: dict[str, Any]) -> None:
        """The simulated patient acts on ``role``: told to every agent that opened it."""
        for name in self.order:
            if role in self.config["roles"].get(name, ()):
                self._send(name, "act", role=role, op=op, args=args, time=self.sched.now())
                self.procs[name].work = True

    def _alive(self, key: str, alive: bool) -> None:
        name = key.rsplit("/", 1)[-1]
        p = self.procs.get(name)
        if p is None:
            return
        p.alive = alive
        if not alive and p.joined and not self.ended:
            p.dead = True

    # ------------------------------------------------------------ waiting --

    def _step(self, timeout: float) -> None:
        if not self.virtual and not self.sched.run_posted():  # on the wall clock, posted there
            time.sleep(timeout)
        try:
            fn = self.inbox.get(timeout=timeout if self.virtual else 0)
        except queue.Empty:
            fn = None
        if fn is not None:
            fn()
        self._drain()
        self._serve_deferred()
        for p in self.procs.values():
            if p.popen is not None and p.popen.poll() is not None and (p.joined or not p.absent) \
                    and not self.ended:
                p.dead = True

    def _drain(self) -> None:
        drain(self.inbox)

    def _wait(self, cond: Callable[[], bool], timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while not cond():
            if time.monotonic() > deadline:
                raise AgentFailed(f"gave up waiting {timeout:g} s for {what}")
            self._step(0.02)
            if any(p.dead for p in self.procs.values()) and self.joined_once:
                return

    joined_once = False

    # ------------------------------------------------------------ lockstep --

    def heads(self) -> dict[str, int]:
        assert self.replica is not None
        applied = self.replica.streams
        out = {SESSION: self.replica.head}
        for name in self.order:
            out[name] = max(self.procs[name].head, applied.get(name, 0))
        return out

    def _exchange(self, names: list[str], type_: str, reply: str, **fields: Any) -> None:
        """Send ``type_`` to ``names`` and wait for each one's ``reply`` (or its death)."""
        self._n += 1
        n = self._n
        for name in names:
            self.procs[name].last = None
            self._send(name, type_, n=n, **fields)

        def answered(a: str) -> bool:
            last = self.procs[a].last or {}
            return self.procs[a].dead or (last.get("type") == reply and last.get("n") == n)
        try:
            self._wait(lambda: all(answered(a) for a in names), REPLY_TIMEOUT,
                       f"{', '.join(names)} to answer {type_!r}")
        except AgentFailed:
            for a in names:  # hung: ended and started again, as if it had died
                if not answered(a):
                    log.warning("agent %s did not answer %r in %g s: it is restarted", a, type_,
                                REPLY_TIMEOUT)
                    self.procs[a].dead = True

    def _barrier(self, now: float) -> None:
        """Every replica applies every change set published; each agent says what it has to do."""
        assert self.replica is not None
        self.stats["barriers"] += 1
        heads = self.heads()
        live = [a for a in self.order if not self.procs[a].dead]
        self._exchange(live, "sync", "ready", time=now, heads=heads)
        deadline = time.monotonic() + REPLY_TIMEOUT
        while not self.replica.has(heads) and time.monotonic() < deadline:
            self._step(0.01)
            if not self.replica.has(heads):
                self.replica.catch_up(heads)
        for a in live:
            p = self.procs[a]
            last = p.last
            if last is not None and last.get("type") == "ready":
                p.work, p.next = bool(last["work"]), last.get("next")

    def _turn(self, name: str, now: float) -> None:
        self.stats["turns"] += 1
        p = self.procs[name]
        self._exchange([name], "turn", "done", time=now, heads=self.heads())
        last = p.last
        p.work = False
        if last is not None and last.get("type") == "done":
            p.head, p.next = int(last["head"]), last.get("next")

    def run(self, until: float) -> None:
        """Run the session until the test ends, ``until`` (clock time), or nothing is left to do."""
        self.joined_once = True
        if not self.virtual:
            self._run_free(until)
            return
        now = self.sched.now()
        synced: dict[str, int] | None = None
        waiting: list[str] = []  # the agents with something to do, in the order they got it
        while not self.ended:
            self._restart_dead()
            heads = self.heads()
            if heads != synced:
                self._barrier(now)
                synced = self.heads()
                if any(p.dead for p in self.procs.values()):
                    continue
            if self.sched.due_by(now):
                self.sched.run(until=now)
                self._drain()  # what the patient's acts or a device posted
                continue
            # First come, first served: an agent that had something to do first has its
            # turn first (as the callbacks of one process's scheduler run in order).
            waiting = [a for a in waiting if a in self.order]
            waiting += [a for a in self.order if self.procs[a].work and a not in waiting]
            who = next((a for a in waiting if self.procs[a].work and not self.procs[a].dead), None)
            if who is not None:
                waiting.remove(who)
                self._turn(who, now)
                continue
            times = [t for t in (self.sched.next_time(), *(self.procs[a].next for a in self.order))
                     if t is not None]
            if not times or min(times) > until:
                self.sched.run(until=until)
                return
            now = max(now, min(times))
            self.sched.run(until=now)  # the session's clock first: its callbacks due now run now
            for a in self.order:
                p = self.procs[a]
                p.work = p.work or (p.next is not None and p.next <= now)

    def _run_free(self, until: float) -> None:
        def watch() -> None:
            self._restart_dead()
            for p in self.procs.values():
                if p.popen is not None and p.popen.poll() is not None and not self.ended:
                    p.dead = True
            if not self.ended:
                self.sched.after(0.25, watch)
        watch()
        self.sched.run(until=until)

    def _restart_dead(self) -> None:
        for p in self.procs.values():
            if not p.dead or self.ended:
                continue
            if p.popen is not None and p.popen.poll() is None:
                p.popen.kill()  # liveliness lost but the process hangs on: end it
                p.popen.wait(5)
            if p.restarts >= MAX_RESTARTS:
                self.note({"kind": "error", "agent": p.name, "phase": "process",
                           "message": f"agent {p.name!r} died {p.restarts + 1} times: the session goes on "
                                      "without it"})
                p.dead = False
                self.order.remove(p.name)
                continue
            p.restarts += 1
            self.stats["restarts"] += 1
            code = p.popen.returncode if p.popen is not None else None
            self.note({"kind": "agent", "event": "restart", "agent": p.name, "exit": code,
                       "message": f"agent {p.name!r} died (exit {code}); started again"})
            log.warning("agent %s died (exit %s): starting it again", p.name, code)
            self._spawn(p)
            if self.virtual:
                self._wait(lambda: self._joined(p), REMOTE_TIMEOUT if p.remote else START_TIMEOUT,
                           f"agent {p.name!r} to rejoin")

    # -------------------------------------------------------------- end --

    def end(self, status: str, reason: str | None) -> None:
        """The test is over (PELEA said so): the lockstep stops after this turn."""
        self.ended = True
        if not self.virtual:
            self.sched.stop()

    def close(self) -> None:
        """Stop the agents (each says goodbye, with its last records), then leave."""
        if self._closed:
            return
        self._closed = True
        self.ended = True
        if self.virtual:
            self.note({"kind": "agent", "event": "lockstep", **self.stats})
        live = [a for a in self.order if self.procs[a].joined and not self.procs[a].dead
                and (self.procs[a].popen is None or self.procs[a].popen.poll() is None)]
        for a in live:
            self.procs[a].last = None
            self._send(a, "stop")

        def gone(p: _Proc) -> bool:
            return (p.last or {}).get("type") == "bye" or p.popen is None or p.popen.poll() is not None
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and not all(gone(self.procs[a]) for a in live):
            self._step(0.02)
        for p in self.procs.values():
            if p.popen is None:
                continue
            try:
                p.popen.wait(5)
            except subprocess.TimeoutExpired:
                p.popen.kill()
                p.popen.wait(5)
        self._drain()
        for u in reversed(self._unsubs):
            u()
        if self.replica is not None:
            self.replica.close()
