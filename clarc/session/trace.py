"""Live tracing of a session, like CLIPS' ``watch``: ``clarc run --watch KINDS``.

Each event is one line (:mod:`clarc.session.trace_format`), prefixed with
the session's time, written as it happens::

    [   1.27s] ==> activation speech.start_speaking {robot: robot, text: 'Hi Carlos.'}
    [   1.27s] FIRE 3 speech.start_speaking (grammars/speech.yaml:7) {robot: robot, ...} -> say(text: 'Hi Carlos.')
    [   1.27s] CHANGE speech.start_speaking #12: + robot -is-> speaking; - robot -is_not-> speaking
    [   2.40s] DONE 3 speech.start_speaking
    [   0.00s] PLAN pelea: 7 steps: greet, introduce, ask(walks), ...

Kinds (:data:`KINDS`): ``rules`` (each firing with its bindings, how its
action ended, an edit the DSR refused), ``activations`` (``==>`` added to an
agenda, ``<==`` withdrawn before it fired), ``changes`` (each change set,
with old and new values), ``plan`` (PELEA's plans, replans, steps and end).

Where the events come from: in one process, the agents' engines
(:attr:`Engine.before_state`, :meth:`Engine.on_firing`, :meth:`Engine.on_error`,
:attr:`Agenda.listener`) and the DSR's change sets; the plan from the
``plan`` node PELEA keeps in the DSR. Distributed, each agent's engine is in
its own process: firings come from the records the agents send the session
(its journal), change sets and the plan from the session's replica of the
DSR; activations are not reachable there.

When the trace's reader goes away (``clarc run --watch rules | head``), the
session is stopped as Ctrl-C stops it (:class:`TraceClosed`: interrupted,
resumable; the store and journal say so), between two callbacks of its
scheduler, never in the middle of a change set.
"""

from __future__ import annotations

import difflib
import fnmatch
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping, Sequence, TextIO

from clarc.agents.runtime import Runtime
from clarc.agents.scheduler import Scheduler
from clarc.dsr.changes import ChangeSet, Node, UpdateNode
from clarc.dsr.graph import DSRGraph
from clarc.errors import UsageError
from clarc.grammar.model import Grammar
from clarc.pelea.executive import PLAN_AGENT
from clarc.rete.agenda import Activation
from clarc.rete.engine import Engine, Firing, FiringError
from clarc.session.trace_format import (bindings_text, change_line, end_line, fire_line, reject_line, short,
                                        stamp)

KINDS = ("rules", "activations", "changes", "plan")
"""What ``--watch`` can trace (``all``: every one)."""

PLAN_STEPS = 12  # steps of a plan shown on its line


class TraceClosed(KeyboardInterrupt):
    """The trace's reader went away: the session stops as on Ctrl-C (interrupted, resumable).

    A :class:`KeyboardInterrupt`, so that the session engine's handling of
    Ctrl-C is the one used; its message says why.
    """


def parse_kinds(values: Iterable[str]) -> frozenset[str]:
    """The kinds of ``--watch`` values (repeatable, comma lists; ``all``).

    >>> sorted(parse_kinds(["rules,changes", "plan"]))
    ['changes', 'plan', 'rules']

    Raises:
        UsageError: an unknown kind (the message lists the valid ones).
    """
    out: set[str] = set()
    for value in values:
        for kind in (k.strip() for k in value.split(",")):
            if kind == "all":
                out |= set(KINDS)
            elif kind in KINDS:
                out.add(kind)
            else:
                raise UsageError(f"--watch {kind or value!r}: not something to watch; give one or more "
                                 f"of {', '.join(KINDS)}, all (e.g. --watch rules,changes)")
    return frozenset(out)


@dataclass(frozen=True)
class RuleFilter:
    """``--watch-rule`` patterns: ``agent.rule`` or ``rule``, shell wildcards allowed
    (``speech.*``); no pattern watches every rule.

    >>> f = RuleFilter(("speech.start_*", "patient_fell"))
    >>> f.watches("speech", "start_speaking"), f.watches("safety", "patient_fell"), f.watches("tablet", "x")
    (True, True, False)
    """

    patterns: tuple[str, ...] = ()

    def watches(self, agent: str, rule: str) -> bool:
        if not self.patterns:
            return True
        full = f"{agent}.{rule}"
        return any(fnmatch.fnmatchcase(full, p) if "." in p else fnmatch.fnmatchcase(rule, p)
                   for p in self.patterns)

    def check(self, grammars: Iterable[Grammar]) -> None:
        """Every pattern names a rule of these grammars.

        Raises:
            UsageError: one names none (with the closest rule names).
        """
        names = [(g.agent, r.name) for g in grammars for r in g.rules]
        for p in self.patterns:
            if not any(RuleFilter((p,)).watches(a, r) for a, r in names):
                close = difflib.get_close_matches(p, [f"{a}.{r}" for a, r in names] + [r for _, r in names], 3)
                hint = f"; did you mean {', '.join(close)}?" if close else \
                    "; give agent.rule or rule (wildcards allowed: speech.*)"
                raise UsageError(f"--watch-rule {p!r}: no rule of this session's agents is called so{hint}")


@dataclass
class _Numbers:
    """Firing numbers (FIRE 3 ... DONE 3), as CLIPS counts its firings."""

    count: int = 0
    running: dict[Any, int] = field(default_factory=dict)

    def start(self, key: Any, keep: bool) -> int:
        self.count += 1
        if keep:
            self.running[key] = self.count
        return self.count

    def end(self, key: Any) -> int | None:
        return self.running.pop(key, None)


class Tracer:
    """Writes a session's events to ``out`` as they happen (``SessionConfig.trace``).

    Args:
        kinds: what to trace (:data:`KINDS`).
        out: where the lines go (flushed each one).
        rules: ``--watch-rule`` patterns; they narrow firings, activations and
            the change sets made by those rules.
    """

    def __init__(self, kinds: Iterable[str], out: TextIO, rules: Sequence[str] = ()) -> None:
        self.kinds = frozenset(kinds)
        self.out = out
        self.filter = RuleFilter(tuple(rules))
        self.lines = 0
        self.closed: str | None = None  # why the trace stopped (its reader went away)
        self._sched: Scheduler | None = None
        self._graph: DSRGraph | None = None
        self._numbers = _Numbers()
        self._cause: tuple[str, Firing] | None = None  # (agent, firing) whose state is being published
        self._tied = False  # change sets can be tied to the rule that made them (the engines are here)
        self._held: list[tuple[float, str]] = []  # activations a change set made, until its line

    # ------------------------------------------------------------ attaching --

    def __call__(self, graph: DSRGraph, sched: Scheduler, runtime: Any) -> Callable[[], None]:
        """Attach to a session (its DSR, scheduler and runtime); returns the detach."""
        self._sched, self._graph = sched, graph
        undo: list[Callable[[], None]] = []
        if self.kinds & {"changes", "plan", "activations"}:
            undo.append(graph.subscribe(self._changed))
        if isinstance(runtime, Runtime):
            self._tied = True
            for name, runner in runtime.runners.items():
                undo += self._attach_engine(name, runner.engine)
        elif hasattr(runtime, "journal"):  # distributed: the records the agents send
            journal = runtime.journal
            runtime.journal = _Tee(journal, self._record)

            def untap() -> None:
                runtime.journal = journal
            undo.append(untap)

        def detach() -> None:
            for u in reversed(undo):
                u()
            self._release()
        return detach

    def _attach_engine(self, agent: str, engine: Engine) -> list[Callable[[], None]]:
        undo: list[Callable[[], None]] = []
        if self.kinds & {"rules", "changes"}:
            engine.before_state = lambda firing, phase: self._before(agent, firing, phase)
            undo.append(lambda: setattr(engine, "before_state", None))
            undo.append(engine.on_firing(lambda firing, phase: self._after(agent, firing, phase)))
            undo.append(engine.on_error(lambda e, phase, bindings: self._error(agent, e, bindings)))
        if "activations" in self.kinds:
            for act in engine.agenda.ready(self._now()):  # matched before the trace began
                self._activation(agent, "added", act)
            self._release()
            engine.agenda.listener = lambda event, act: self._activation(agent, event, act)
            undo.append(lambda: setattr(engine.agenda, "listener", None))
        return undo

    # --------------------------------------------------------------- writing --

    def _now(self) -> float:
        return self._sched.now() if self._sched is not None else 0.0

    def _write(self, t: float, text: str) -> None:
        if self.closed is not None:
            return
        try:
            self.out.write(f"{stamp(t)} {text}\n")
            self.out.flush()
        except (OSError, ValueError) as e:  # EPIPE (| head), a closed file, a full disk
            self.closed = f"the trace's reader went away: {_reason(e)}"
            if self._sched is not None:
                # Never raised here (inside a DSR notification): at the scheduler's next callback.
                self._sched.soon(self._stop)
            return
        self.lines += 1

    def _stop(self) -> None:
        raise TraceClosed(self.closed)

    # ------------------------------------------------------ rules (in process) --

    def _before(self, agent: str, firing: Firing, phase: str) -> None:
        self._cause = (agent, firing)
        who, rule = f"{agent}.{firing.rule.name}", firing.rule
        shown = "rules" in self.kinds and self.filter.watches(agent, rule.name)
        starts = phase in ("during", "after")  # Engine.fire; else its action ended
        if starts:  # every firing counts, shown or not: its number is the same whatever is watched
            n = self._numbers.start(id(firing), keep=shown and firing.action is not None)
        if not shown:
            return
        if starts:
            self._write(self._now(), fire_line(n, who, rule.mark.file if rule.mark else None,
                                               rule.mark.line if rule.mark else None, firing.bindings,
                                               firing.action, firing.action_args))
        else:
            self._write(self._now(), end_line(self._numbers.end(id(firing)), who, phase, result=firing.result,
                                              error=str(firing.error) if firing.error else None,
                                              preempted=firing.preempted))

    def _after(self, agent: str, firing: Firing, phase: str) -> None:
        if self._cause is not None and self._cause[1] is firing and phase != "preempted":
            self._cause = None  # its state is published

    def _error(self, agent: str, e: FiringError, bindings: Mapping[str, Any]) -> None:
        self._cause = None
        if "rules" in self.kinds and self.filter.watches(agent, e.rule):
            self._write(self._now(), reject_line(f"{agent}.{e.rule}", e.file, e.line, str(e.cause)))

    # ------------------------------------------------------------ activations --

    def _activation(self, agent: str, event: str, act: Activation) -> None:
        if not self.filter.watches(agent, act.rule.name):
            return
        arrow = "==>" if event == "added" else "<=="
        extra = ""
        if event == "added" and act.due is not None:
            extra = f" (for {short(act.rule.for_)}s: fires at {act.due:.2f}s if it holds)"
        elif event == "added" and act.event is not None:
            extra = f" (on {act.rule.on.name if act.rule.on else 'event'})"
        line = (self._now(), f"{arrow} activation {agent}.{act.rule.name} {bindings_text(act.bindings)}{extra}")
        if act.event is not None and event == "added":
            self._write(*line)  # a device's event, delivered now
        else:
            # Made by a change set, which the engines are told before the trace is:
            # the line waits for the change set's, as CLIPS prints the fact first.
            self._held.append(line)

    def _release(self) -> None:
        held, self._held = self._held, []
        for t, text in held:
            self._write(t, text)

    # ------------------------------------------------------ rules (distributed) --

    def _record(self, rec: Mapping[str, Any]) -> None:
        """A journal record an agent's process sent: its firings and rejected edits."""
        kind, agent, rule = rec.get("kind"), str(rec.get("agent", "?")), str(rec.get("rule", "?"))
        if "rules" not in self.kinds or kind not in ("firing", "error"):
            return
        shown = self.filter.watches(agent, rule)
        action = rec.get("action") or {}
        key = (agent, rule, repr(rec.get("bindings")))
        phase = rec.get("phase")
        if kind == "firing" and phase == "start":
            n = self._numbers.start(key, keep=shown and bool(action))
        if not shown:
            return
        t = float(rec.get("time") or 0.0)
        who = f"{agent}.{rule}"
        if kind == "error":
            self._write(t, reject_line(who, rec.get("file"), rec.get("line"), str(rec.get("message", ""))))
        elif phase == "start":
            self._write(t, fire_line(n, who, rec.get("file"), rec.get("line"), self._nodes(rec.get("bindings")),
                                     action.get("name"), action.get("args")))
        elif action:  # a rule without an action is done as it starts
            self._write(t, end_line(self._numbers.end(key), who, str(phase), result=rec.get("result"),
                                    error=rec.get("error"), preempted=False))

    def _nodes(self, bindings: Any) -> dict[str, Any]:
        """A record's bindings with the names of the DSR's nodes as nodes (a journal
        keeps a node by its name): shown as they are in one process."""
        nodes = self._graph.nodes if self._graph is not None else {}
        return {k: nodes.get(v, v) if isinstance(v, str) else v for k, v in dict(bindings or {}).items()}

    # ---------------------------------------------------- changes and the plan --

    def _changed(self, cs: ChangeSet) -> None:
        if "plan" in self.kinds and cs.agent == PLAN_AGENT:
            self._plan(cs)
        if "changes" in self.kinds:
            cause = self._cause if self._cause is not None and self._cause[0] == cs.agent else None
            rule = cause[1].rule.name if cause is not None else None
            if not (self._tied and self.filter.patterns) or (rule is not None
                                                              and self.filter.watches(cs.agent, rule)):
                self._write(cs.time, change_line(cs, f"{cs.agent}.{rule}" if rule else None))
        self._release()  # the activations it made

    def _plan(self, cs: ChangeSet) -> None:
        """PELEA's plan as it keeps it in the DSR: a new plan, a step dispatched, its end."""
        plan = next((d for d in cs.deltas if d.kind == "node" and d.key == "plan"), None)
        if plan is None or not isinstance(plan.new, Node):
            return
        new = plan.new
        old = plan.old.attrs if isinstance(plan.old, Node) else {}
        a = new.attrs
        written = any(isinstance(op, UpdateNode) and op.name == "plan" and "steps" in op.attrs for op in cs.ops) \
            or (a.get("step") == 0 and (old.get("step") != 0 or old.get("replans") != a.get("replans")))
        graph_steps = _steps(self._graph, int(a.get("steps") or 0))
        if written:
            replan = f"replan {a.get('replans')} ({a.get('reason') or 'no reason given'}): " \
                if a.get("replans") else ""
            shown = graph_steps[:PLAN_STEPS]
            more = f", … {len(graph_steps) - len(shown)} more" if len(graph_steps) > len(shown) else ""
            self._write(cs.time, f"PLAN pelea: {replan}{len(graph_steps)} steps: {', '.join(shown)}{more}"
                        if graph_steps else f"PLAN pelea: {replan}nothing left to do")
        elif a.get("step") != old.get("step") and isinstance(a.get("step"), int) and a["step"] >= 1:
            k = int(a["step"])
            name = graph_steps[k - 1] if k <= len(graph_steps) else "?"
            self._write(cs.time, f"PLAN pelea: step {k}/{a.get('steps')} {name}")
        if a.get("status") != old.get("status") and a.get("status") in ("finished", "failed"):
            why = f": {a.get('reason')}" if a.get("status") == "failed" and a.get("reason") else ""
            self._write(cs.time, f"PLAN pelea: {a.get('status')}{why}")


def _steps(graph: DSRGraph | None, n: int) -> list[str]:
    """The plan's steps as ``ask(walks)``, read from the ``plan_action`` nodes of the DSR."""
    out = []
    for i in range(1, n + 1):
        node = graph.nodes.get(f"plan_step_{i}") if graph is not None else None
        if node is None:
            out.append("?")
            continue
        args = [str(x) for x in node.attrs.get("args") or []]
        action = str(node.attrs.get("action"))
        out.append(f"{action}({', '.join(args)})" if args else action)
    return out


def _reason(e: Exception) -> str:
    why = getattr(e, "strerror", None) or str(e)
    return why[:1].lower() + why[1:]


class _Tee:
    """A journal that also hands each record to the tracer (a distributed session's agents' records)."""

    def __init__(self, journal: Any, also: Callable[[Mapping[str, Any]], None]) -> None:
        self.journal = journal
        self.also = also

    def write_record(self, record: dict[str, Any]) -> None:
        self.journal.write_record(record)  # the journal first: the trace never costs a record
        self.also(record)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.journal, name)
