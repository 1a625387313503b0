"""PELEA at work: the High Level Executive, which plans, dispatches, advances and replans.

PELEA never commands another agent. The executive takes the next action of
the plan and delivers it to PELEA's own grammar (``grammars/pelea.yaml``) as
the event ``plan(action=..., item=...)``; the rule for that action edits the
DSR (HighToLow, :mod:`clarc.pelea.agent`), and the other agents react to the
DSR as always.

After every relevant change set, Monitoring (:mod:`clarc.pelea.monitor`)
compares the fluents observed with the ones the plan expects. When the step
in flight is done the next one goes out (its preconditions are those of the
state the plan assumed, so they hold); while it is under way the executive
waits, until the step's timeout; on a deviation (or a timeout, or a sentence
that could not be said) it plans again from the observed state, keeping as
much of the old plan as possible, and gives up after a step has failed too
many times in a row.

While the test is paused (``test {paused: true}``: the Safety agent after a
fall, or the clinician from the console) nothing is dispatched; once it is
not, the executive plans again from the observed state. A test the
clinician stops (``test {stopped: true}``) ends there, failed, with the
clinician's reason.

The plan, its current step and its status are written into the DSR (a
``plan`` node, ``test -follows-> plan``, one ``plan_action`` per step linked
by ``step`` and ``next``) and every plan, step and replan is journalled,
with the strings of :class:`PlanStatus` and :class:`StepState`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any, Callable

from clarc.agents.runtime import Agent, AgentRunner
from clarc.dsr.changes import ChangeSet
from clarc.dsr.graph import DSRGraph
from clarc.grammar.model import Grammar
from clarc.pelea.agent import Call, Notify, Store, default_call, default_message, default_total, pelea_agent
from clarc.pelea.lift import vocabulary
from clarc.pelea.monitor import Monitoring, Verdict, deviation, sentence_failed
from clarc.pelea.planner import ASP, Plan, PlanningError, Step, domain_of, observe, plan

log = logging.getLogger("clarc.pelea")

PLAN_AGENT = "pelea.plan"  # the executive's own edits (the plan node), not HighToLow's
# Seconds an action may take before Monitoring calls it a deviation.
TIMEOUTS: dict[str, float] = {
    "greet": 60.0, "introduce": 120.0, "goodbye": 60.0, "call_back": 45.0,
    "instruct": 120.0, "start_walk": 300.0, "wait_walk": 300.0,  # a frail patient walks slowly
    "ask": 120.0, "repeat_options": 120.0, "describe_options": 150.0, "repeat_question": 120.0,
    "record_answer": 10.0, "skip_item": 10.0, "call_clinician": 10.0,
    "store_results": 30.0, "notify_clinician": 30.0,
}
# How many times in a row one step may fail or time out before the plan is
# given up (counted again from zero once any step succeeds).
ATTEMPTS: dict[str, int] = {"call_back": 5}
DEFAULT_ATTEMPTS = 3


class PlanStatus(StrEnum):
    """What the executive is doing; the strings are the ``plan`` node's ``status`` and
    the journal's (a ``str``: ``progress.status == "finished"`` holds)."""

    IDLE = "idle"
    """Not started: no plan yet."""
    RUNNING = "running"
    """A plan is being carried out."""
    FINISHED = "finished"
    """Every step done: the goals hold."""
    FAILED = "failed"
    """Given up: no plan, or a step failed too many times in a row."""


class StepState(StrEnum):
    """The ``state`` of a plan's ``step`` edge in the DSR (and of a journalled step)."""

    PENDING = "pending"
    """Not dispatched yet."""
    RUNNING = "running"
    """In flight: delivered to the grammar, not yet observed done."""
    DONE = "done"
    """The state the plan expects after it was observed."""


@dataclass
class Progress:
    """What the executive is doing: for the session engine, the journal and the tests."""

    status: PlanStatus = PlanStatus.IDLE
    plan: Plan | None = None
    k: int = -1  # index of the step in flight
    replans: int = 0
    reason: str | None = None
    attempts: dict[str, int] = field(default_factory=dict)

    @property
    def step(self) -> Step | None:
        if self.plan is None or not 0 <= self.k < len(self.plan.steps):
            return None
        return self.plan.steps[self.k]


class Executive:
    """The PELEA agent: plans, dispatches, monitors, replans.

    Args:
        grammar: PELEA's HighToLow grammar (``grammars/pelea.yaml``).
        store: ``store(graph, test) -> total``, the ``store`` action (the
            session engine saves to the CGAmed store); by default the total
            of the answered items.
        notify: ``notify(graph, test) -> message``, the ``notify`` action.
        call: ``call(graph, reason) -> message``, the ``call`` action (the
            session engine leaves an urgent message in the store).
        on_end: called once with the final :class:`Progress` (finished or failed).
        asp_dir: the folder of the planning programs (default: the package's ``asp/``).
    """

    def __init__(self, grammar: Grammar, *, test: str = "test",
                 store: Store | None = None,
                 notify: Notify | None = None,
                 call: Call | None = None,
                 on_end: Callable[[Progress], None] | None = None,
                 timeouts: dict[str, float] | None = None, planning_timeout: float = 10.0,
                 asp_dir: Path = ASP) -> None:
        self.grammar = grammar
        self.test = test
        self._store = store or default_total
        self._notify = notify or default_message
        self._call = call or default_call
        self.on_end = on_end
        self.timeouts = {**TIMEOUTS, **(timeouts or {})}
        self.planning_timeout = planning_timeout
        self.progress = Progress()
        self.runner: AgentRunner | None = None
        self._poked = False
        self._token = 0  # bumps at every dispatch: stale timeouts are ignored
        self._paused = False  # the test is paused (test {paused: true}): nothing is dispatched
        self.asp_dir = asp_dir
        self.monitoring = Monitoring(vocabulary(asp_dir / "lift.lp"))
        self.domain = "cga.lp"  # gug.lp for a timed test (set at setup from the test node)

    # --------------------------------------------------------------- agent --

    def agent(self) -> Agent:
        """PELEA's agent for the runtime (:func:`clarc.pelea.agent.pelea_agent`)."""
        return pelea_agent(self.grammar, self._store, self._notify, self._call, setup=self._setup)

    def _setup(self, runner: AgentRunner) -> None:
        self.runner = runner
        self.domain = domain_of(runner.runtime.graph)
        self.monitoring.watch_exclusive(runner.runtime.graph.ontology)
        runner.runtime.graph.subscribe(self._changed)
        self._poke()

    @property
    def graph(self) -> DSRGraph:
        assert self.runner is not None, "the executive is not part of a runtime yet"
        return self.runner.runtime.graph

    # ------------------------------------------- monitoring's wake-ups and verdicts --

    def _changed(self, cs: ChangeSet) -> None:
        if cs.agent != PLAN_AGENT and (self.monitoring.wakes(cs) or self._pause_changed(cs)):
            self._poke()

    def _pause_changed(self, cs: ChangeSet) -> bool:
        for d in cs.deltas:
            if d.kind == "node" and d.key == self.test and d.old is not None and d.new is not None \
                    and (d.old.attrs.get("paused") != d.new.attrs.get("paused")
                         or d.old.attrs.get("stopped") != d.new.attrs.get("stopped")):
                return True
        return False

    def _poke(self) -> None:
        if not self._poked and self.runner is not None:
            self._poked = True
            self.runner.runtime.scheduler.soon(self.monitor)

    def monitor(self) -> None:
        """Compare the observed state with the plan's; advance, wait, or replan."""
        self._poked = False
        p = self.progress
        if p.status in (PlanStatus.FINISHED, PlanStatus.FAILED) or self.test not in self.graph:
            return
        attrs = self.graph.get_node(self.test).attrs
        if attrs.get("stopped") is True:  # the clinician stopped the test (the console's Stop)
            self._end(PlanStatus.FAILED, str(attrs.get("stopped_because") or "stopped by the clinician"))
            return
        if attrs.get("paused") is True:  # nothing more is asked until the clinician has come
            if not self._paused:
                self._paused = True
                self._token += 1  # the step in flight's timeout no longer counts
                self._journal("paused", reason=str(attrs.get("paused_because") or "the test is paused"))
            return
        obs = observe(self.graph, asp_dir=self.asp_dir, domain=self.domain)
        if self._paused:
            self._paused = False
            self._replan(obs, "the clinician acknowledged the call: the test goes on")
            return
        if p.plan is None:
            self._replan(obs, "start")
            return
        prev, exp = p.plan.states[p.k], p.plan.states[p.k + 1]
        failed = sentence_failed(self.graph, self.test)
        if failed:
            self._retry(f"{p.step} failed: {failed}")
            return
        verdict = self.monitoring.compare(obs, prev, exp)
        if verdict is Verdict.DONE:
            self._advance()
        elif verdict is Verdict.DEVIATION:
            self._replan(obs, deviation(obs, prev, exp))
        # UNDER_WAY: wait; the step's timeout is armed

    def _timeout(self, token: int) -> None:
        if token == self._token and self.progress.status == PlanStatus.RUNNING:
            self._retry(f"{self.progress.step} timed out after "
                        f"{self.timeouts.get(self.progress.step.name, 60.0):g} s")  # type: ignore[union-attr]

    def _retry(self, reason: str) -> None:
        p = self.progress
        step = str(p.step)
        p.attempts[step] = p.attempts.get(step, 1) + 1
        limit = ATTEMPTS.get(p.step.name, DEFAULT_ATTEMPTS) if p.step else DEFAULT_ATTEMPTS
        if p.attempts[step] > limit:
            self._end(PlanStatus.FAILED, f"{reason}; gave up after {limit} attempts")
            return
        self._replan(observe(self.graph, asp_dir=self.asp_dir, domain=self.domain), reason)

    # ------------------------------------------------------------ planning --

    def _replan(self, obs: frozenset[str], reason: str) -> None:
        p = self.progress
        first = p.plan is None
        old = _rest(p.plan, p.k) if p.plan is not None else None
        try:
            new = plan(self.graph, old=old, timeout=self.planning_timeout, asp_dir=self.asp_dir,
                       domain=self.domain)
        except PlanningError as e:
            self._journal(PlanStatus.FAILED, reason=f"{reason}: {e}")
            self._end(PlanStatus.FAILED, str(e))
            return
        p.plan, p.k, p.status, p.reason = new, -1, PlanStatus.RUNNING, reason
        if not first:
            p.replans += 1
        self._journal("planned" if first else "replanned", reason=None if first else reason,
                      steps=[s.to_json() for s in new.steps], seconds=round(new.seconds, 4))
        self._write_plan()
        if not new.steps:
            self._end(PlanStatus.FINISHED, None)
        else:
            self._dispatch(0)

    def _advance(self) -> None:
        p = self.progress
        assert p.plan is not None
        self._journal("step", step=p.k + 1, action=str(p.step), state=StepState.DONE.value)
        self._set_step_state(p.k, StepState.DONE)
        p.attempts.clear()  # a later absence gets its own call-backs
        if p.k + 1 >= len(p.plan.steps):
            self._end(PlanStatus.FINISHED, None)
        else:
            self._dispatch(p.k + 1)

    def _dispatch(self, k: int) -> None:
        p = self.progress
        assert p.plan is not None and self.runner is not None
        p.k = k
        step = p.plan.steps[k]
        self.monitoring.start_step()
        self._token += 1
        token = self._token
        self._set_step_state(k, StepState.RUNNING)
        made = self.runner.deliver("plan", {"action": step.name, "item": step.args[0] if step.args else "",
                                            "step": k + 1})
        if made == 0:
            log.warning("pelea: no rule of %s can carry out %s now", self.grammar.file, step)
            self.runner.runtime.scheduler.soon(lambda: self._retry(f"no rule can carry out {step} now")
                                               if token == self._token else None)
            return
        timeout = self.timeouts.get(step.name, 60.0)
        self.runner.runtime.scheduler.after(timeout, lambda: self._timeout(token))

    def _end(self, status: PlanStatus, reason: str | None) -> None:
        p = self.progress
        p.status, p.reason = status, reason
        self._token += 1
        self._journal(status, reason=reason)
        self._write_status()
        if self.on_end is not None:
            self.on_end(p)

    # --------------------------------------------------------- the DSR side --

    def _write_plan(self) -> None:
        g, p = self.graph, self.progress
        assert p.plan is not None
        with g.transaction(agent=PLAN_AGENT):
            for n in [n.name for n in g.get_nodes_by_type("plan_action")]:
                g.delete_node(n)
            if "plan" not in g:
                g.insert_node("plan", "plan")
                g.insert_or_assign_edge(self.test, "plan", "follows")
            g.update_node("plan", status=str(p.status), step=0, steps=len(p.plan.steps), replans=p.replans,
                          reason=p.reason or "")
            names: list[str] = []
            for i, s in enumerate(p.plan.steps, 1):
                name = f"plan_step_{i}"
                g.insert_node(name, "plan_action", action=s.name, args=list(s.args), t=s.t)
                g.insert_or_assign_edge("plan", name, "step", index=i, state=StepState.PENDING.value)
                if names:
                    g.insert_or_assign_edge(names[-1], name, "next")
                names.append(name)

    def _set_step_state(self, k: int, state: StepState) -> None:
        g = self.graph
        with g.transaction(agent=PLAN_AGENT):
            if g.get_edge("plan", f"plan_step_{k + 1}", "step") is not None:
                g.update_edge("plan", f"plan_step_{k + 1}", "step", state=state.value)
            g.update_node("plan", step=k + 1)

    def _write_status(self) -> None:
        g, p = self.graph, self.progress
        if "plan" in g:
            with g.transaction(agent=PLAN_AGENT):
                g.update_node("plan", status=str(p.status), reason=p.reason or "")

    def _journal(self, event: str, **fields: Any) -> None:
        if self.runner is not None:
            self.runner.runtime.note({"kind": "plan", "event": str(event), **fields})


def _rest(p: Plan, k: int) -> Plan:
    """The steps not done yet, renumbered from 1 (the stability term's ``old``)."""
    steps = tuple(Step(s.t - p.steps[max(k, 0)].t + 1, s.name, s.args) for s in p.steps[max(k, 0):])
    return Plan(steps, len(steps), 0.0)
