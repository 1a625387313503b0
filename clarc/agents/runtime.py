"""The agent runtime: Algorithm 1 of CORTEX, with no executive above the agents.

Each :class:`Agent` has a grammar and action handlers. The
:class:`Runtime` gives every agent its own matcher over the one shared DSR;
after every change set each agent takes its activations, publishes the
during-state *before* its action starts (so every other agent knows what is
going on), runs the action, and publishes the after-state when it ends
(``on_fail`` when it raises or reports failure). When the match of a
running action stops holding, the action is cancelled and ``on_cancel``
published. HAL events go to the agents that use the device and are matched
against the DSR when delivered.

Handlers are plain functions ``handler(ctx, **args) -> Outcome | None``:

- ``None`` or :class:`Done`: the action ended at once;
- :class:`After`: it ends after some (virtual or real) seconds;
- :class:`InThread`: a blocking call (TTS, ASR) run off the scheduler's thread;
- :class:`Waiting`: it ends when someone calls ``ctx.complete()``/``ctx.fail()``
  (e.g. when the base reports ``arrived``).

A handler that raises fails its firing only: it is logged and journalled
with agent, rule and line, and the other agents go on.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from clarc.agents.scheduler import Scheduler
from clarc.dsr.changes import ChangeSet
from clarc.dsr.graph import DSRGraph
from clarc.dsr.journal import JournalWriter, read_records
from clarc.grammar.model import Grammar
from clarc.rete.engine import Engine, Firing, FiringError, Runaway, Status
from clarc.rete.recording import FiringRecorder, Journal, MemoryJournal, plain

log = logging.getLogger("clarc.agents")

RUNAWAY_FIRINGS = 1000
"""Firings of one agent within one second of clock time that make it a runaway:
rules that re-enable themselves, alone or with another agent's. CLARC's own
agents fire at most a few times a second; the runaway is stopped (journalled
as an error) and the session goes on without it, instead of never ending."""


@dataclass
class Outcome:
    """How an action goes on after its handler returned."""

    cancel: Callable[[], None] | None = field(default=None, kw_only=True)


@dataclass
class Done(Outcome):
    result: Any = None


@dataclass
class After(Outcome):
    seconds: float = 0.0
    result: Any = None


@dataclass
class InThread(Outcome):
    fn: Callable[[], Any] = lambda: None


@dataclass
class Waiting(Outcome):
    """Ends when the handler's context is told to complete or fail."""


class ActionFailed(Exception):
    """Raised by (or given to) an action that did not do what it should."""


Handler = Callable[..., Outcome | None]


@dataclass
class Agent:
    """A name, a grammar, the handlers of its actions, and the HAL roles it listens to."""

    name: str
    grammar: Grammar
    handlers: dict[str, Handler] = field(default_factory=dict)
    listens: tuple[str, ...] = ()  # device roles whose events this agent receives
    devices: dict[str, Any] = field(default_factory=dict)  # role -> device, for the handlers
    setup: Callable[["AgentRunner"], None] | None = None  # called once when the runtime starts
    # Perception: sees every event of a listened device before the rules do
    # (e.g. to write a pose into the DSR, or to end a running action).
    on_event: Callable[["AgentRunner", Any], None] | None = None


class ActionContext:
    """What a handler gets: the firing, the agent's devices, the clock, and a way to end."""

    def __init__(self, runner: "AgentRunner", firing: Firing) -> None:
        self.runner = runner
        self.firing = firing
        self.agent = runner.agent
        self.devices = runner.agent.devices
        self.scheduler = runner.runtime.scheduler
        self.graph = runner.runtime.graph
        self.outcome: Outcome | None = None

    def now(self) -> float:
        return self.scheduler.now()

    def complete(self, result: Any = None) -> None:
        self.runner.finish(self, result, None)

    def fail(self, error: BaseException | str) -> None:
        self.runner.finish(self, None, error if isinstance(error, BaseException) else ActionFailed(error))


class AgentRunner:
    """One agent at work: its engine, and the executor of its actions.

    The engine owns the firing loop (:meth:`Engine.run`); the runner is its
    :class:`~clarc.rete.engine.Executor`: it runs each action's handler on
    the scheduler and ends the firing when the handler's outcome says.
    """

    def __init__(self, runtime: "Runtime", agent: Agent) -> None:
        self.runtime = runtime
        self.agent = agent
        self.engine = Engine(runtime.graph, [agent.grammar], clock=runtime.scheduler.clock,
                             agent=agent.name)
        self.running: dict[int, ActionContext] = {}
        self._pump_scheduled = False
        self._pump_cancel: Callable[[], None] | None = None
        self._timer_at: float | None = None
        self._pumping = False
        self.stopped = False  # a runaway, stopped for the rest of the run
        self._window = (float("-inf"), 0)  # (start, firings) of the current second
        self.engine.on_preempt(self._preempted)
        self._unrecord = runtime.recorder.attach(self.engine, agent.name)

    # ------------------------------------------------------------ pumping --

    def wake(self) -> None:
        """Look at the agenda soon (after the current change set is told to everyone)."""
        if not self._pump_scheduled:
            self._pump_scheduled = True
            self._pump_cancel = self.runtime.scheduler.soon(self.pump)

    def drop_idle_pump(self) -> None:
        """Cancel the pending look at the agenda if it would fire nothing now (arming the
        ``for:`` timer it would have armed). A lockstep clock asks, so that an agent with
        nothing to do does not take a turn for nothing."""
        now = self.runtime.scheduler.now()
        if not self._pump_scheduled or self._pumping or self.engine.agenda.any_ready(now):
            return
        if self._pump_cancel is not None:
            self._pump_cancel()
        self._pump_scheduled = False
        self._arm_timer()

    def pump(self) -> None:
        self._pump_scheduled = False
        if self._pumping or self.stopped:
            return
        now = self.runtime.scheduler.now()
        start, fired = self._window if now - self._window[0] < 1.0 else (now, 0)
        self._pumping = True
        try:
            fired += len(self.engine.run(self, max_firings=RUNAWAY_FIRINGS - fired))
        except Runaway as e:
            self._stop(e)
            return
        finally:
            self._pumping = False
        self._window = (start, fired)
        self._arm_timer()

    def _arm_timer(self) -> None:
        due = self.engine.next_due()
        if due is not None and due != self._timer_at:
            self._timer_at = due
            self.runtime.scheduler.at(due, self._timer)

    def _timer(self) -> None:
        self._timer_at = None
        self.pump()

    def _stop(self, e: Runaway) -> None:
        """Stop a runaway agent: journalled, matched no more; the others go on."""
        self.stopped = True
        self.engine.matcher.detach()
        rules = ", ".join(e.rules)
        message = (f"agent {self.agent.name!r} fired {RUNAWAY_FIRINGS} times within one second "
                   f"({rules}): its rules re-enable themselves; it is stopped for the rest of "
                   f"the run")
        log.error(message)
        self.runtime.note({"kind": "error", "agent": self.agent.name, "rule": rules,
                           "phase": "runaway", "message": message})

    # ------------------------------------------------------------ actions --

    def start(self, firing: Firing) -> None:
        """Run the action's handler (the engine's executor)."""
        ctx = ActionContext(self, firing)
        self.running[id(firing)] = ctx
        handler = self.agent.handlers.get(firing.action or "")
        if handler is None:
            self.finish(ctx, None, ActionFailed(f"agent {self.agent.name!r} has no handler for "
                                                f"action {firing.action!r}"))
            return
        try:
            outcome = handler(ctx, **firing.action_args)
        except Exception as e:  # the action fails, the agent goes on
            self.finish(ctx, None, e)
            return
        if outcome is None:
            outcome = Done()
        ctx.outcome = outcome
        sched = self.runtime.scheduler
        if isinstance(outcome, Done):
            sched.soon(lambda: self.finish(ctx, outcome.result, None))
        elif isinstance(outcome, After):
            sched.after(outcome.seconds, lambda: self.finish(ctx, outcome.result, None))
        elif isinstance(outcome, InThread):
            sched.run_in_thread(outcome.fn, lambda r, e: self.finish(ctx, r, e))
        # Waiting: the handler (or a device event) ends it through ctx

    def finish(self, ctx: ActionContext, result: Any, error: BaseException | None) -> None:
        firing = ctx.firing
        if firing.status is not Status.RUNNING or self.running.pop(id(firing), None) is None:
            return  # cancelled meanwhile: a late completion is dropped
        try:
            if error is None:
                firing.complete(result)
            else:
                rule = firing.rule
                log.warning("agent %s, rule %s (%s:%s): action %s failed: %s", self.agent.name,
                            rule.name, rule.mark.file if rule.mark else "?",
                            rule.mark.line if rule.mark else 0, firing.action, error)
                firing.fail(error)
        except FiringError:
            return  # journalled by the recorder

    def _preempted(self, firing: Firing) -> None:
        # Told inside a DSR notification: act once the change set is everywhere.
        self.runtime.scheduler.soon(lambda: self.cancel(firing))

    def cancel(self, firing: Firing) -> None:
        ctx = self.running.pop(id(firing), None)
        if ctx is None or firing.status is not Status.RUNNING:
            return
        if ctx.outcome is not None and ctx.outcome.cancel is not None:
            try:
                ctx.outcome.cancel()
            except Exception as e:  # a device that cannot stop must not stop the agent
                log.warning("agent %s: cancelling %s failed: %s", self.agent.name, firing.action, e)
        try:
            firing.cancel()
        except FiringError:
            return  # journalled by the recorder

    # ------------------------------------------------------------- events --

    def deliver(self, name: str, args: Mapping[str, Any]) -> int:
        made = self.engine.deliver(name, args)
        self.wake()
        return len(made)

    def perceive(self, event: Any) -> None:
        """A device event: the agent's perception first, then its ``on:`` rules."""
        if self.agent.on_event is not None:
            try:
                self.agent.on_event(self, event)
            except Exception as e:  # perception must not take the agent down
                log.warning("agent %s: perceiving %s failed: %s", self.agent.name, event, e)
        self.deliver(event.name, event.args)

    def running_actions(self, name: str) -> list[ActionContext]:
        return [c for c in self.running.values() if c.firing.action == name]


class Runtime:
    """The agents of a robot over one DSR, one scheduler, one journal.

    ``journal``: where firings, errors and notes are written (a
    :class:`~clarc.dsr.journal.JournalWriter`; default: a
    :class:`~clarc.rete.recording.MemoryJournal`).
    """

    def __init__(self, graph: DSRGraph, scheduler: Scheduler | None = None,
                 journal: Journal | None = None) -> None:
        self.graph = graph
        self.scheduler = scheduler or Scheduler()
        self.journal: Journal = journal if journal is not None else MemoryJournal()
        self.recorder = FiringRecorder(self.journal, self.scheduler.now, on_error=_log_error)
        self.runners: dict[str, AgentRunner] = {}
        self._unsubscribe = graph.subscribe(self._changed)

    def add(self, agent: Agent) -> AgentRunner:
        runner = AgentRunner(self, agent)
        self.runners[agent.name] = runner
        if agent.setup is not None:
            agent.setup(runner)
        runner.wake()
        return runner

    def _changed(self, cs: ChangeSet) -> None:
        for runner in self.runners.values():
            runner.wake()

    def deliver(self, agent: str, name: str, args: Mapping[str, Any] | None = None) -> int:
        """A HAL event for one agent, matched now."""
        return self.runners[agent].deliver(name, dict(args or {}))

    def emit_to(self, role: str) -> Callable[[Any], None]:
        """An event sink for a device of ``role``: its events reach the agents that listen.

        Callable from any thread: the agents perceive the event on the
        scheduler's thread, right after the callback that reported it.
        """
        def sink(event: Any) -> None:
            def deliver() -> None:
                for runner in self.runners.values():
                    if role in runner.agent.listens:
                        runner.perceive(event)
            self.scheduler.post(deliver)
        return sink

    def attach_device(self, role: str, device: Any) -> None:
        """Route the events of ``device`` (a :class:`hal.capabilities.EventSource`) to the
        agents listening to ``role``.

        A simulated device reports each event when it happens, on its clock
        (``clock.call_at``): nothing polls it.
        """
        device.connect(self.emit_to(role))

    def run(self, until: float | None = None) -> None:
        self.scheduler.run(until)

    # ---------------------------------------------------------- recording --

    def note(self, rec: dict[str, Any]) -> None:
        """Journal a record of another kind (a plan, a session event), stamped now."""
        self.journal.write_record({"kind": rec.get("kind", "note"), "time": self.scheduler.now(),
                                   **{k: plain(v) for k, v in rec.items() if k != "kind"}})

    def records(self) -> list[dict[str, Any]]:
        """What the journal holds (read back from its file, for a journal on disk)."""
        if isinstance(self.journal, MemoryJournal):
            return list(self.journal.records())
        if isinstance(self.journal, JournalWriter):
            return [rec for _, rec in read_records(self.journal.path)]
        return []

    def firings(self, phase: str | None = None, agent: str | None = None) -> list[dict[str, Any]]:
        return [r for r in self.records() if r["kind"] == "firing"
                and (phase is None or r["phase"] == phase) and (agent is None or r["agent"] == agent)]

    def close(self) -> None:
        self._unsubscribe()
        for runner in self.runners.values():
            runner.engine.matcher.detach()


def _log_error(rec: dict[str, Any]) -> None:
    log.error("agent %s, rule %s (%s:%s), %s: %s", rec["agent"], rec["rule"], rec["file"], rec["line"],
              rec["phase"], rec["message"])
