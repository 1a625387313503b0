"""The firing API: activations from the matcher, applied to the DSR through rule scripts.

An :class:`Engine` matches a set of rules against one graph. The runtime (or a
rule test) takes the next :class:`Activation`, calls :meth:`Engine.fire`,
which applies the rule's *during* state in one DSR transaction and returns
a :class:`Firing`; when the action ends it calls :meth:`Firing.complete`
(the *after* state), :meth:`Firing.fail` (``on_fail``) or
:meth:`Firing.cancel` (``on_cancel``). A rule without an action goes from
*before* to *after* in :meth:`Engine.fire` itself.

The one firing loop is :meth:`Engine.run`: next activation, fire, hand a
running action to an :class:`Executor` (the agent runtime's runs handlers
on the scheduler, the rule-test runner's records the action and ends it at
once), and repeat until nothing is ready. Listeners hear every phase
(:meth:`Engine.on_firing`) and every rejected edit (:meth:`Engine.on_error`):
the journal is one of them. A tracer (``clarc run --watch``) may also be told
each firing just before its state is published (:attr:`Engine.before_state`).

Refraction: a match instance fires once, and again only after it
disappeared and matched anew. Pre-emption: while an action runs, the
pattern ``match`` + ``during`` must keep holding for its bindings; when it
stops, the firing is marked ``preempted`` and the engine's pre-emption
listeners are told, so the runtime can cancel the action.
"""

from __future__ import annotations

import itertools
from enum import Enum
from typing import Any, Callable, Iterable, Mapping, Protocol, Sequence

from clarc.clock import Clock, VirtualClock
from clarc.dsr.changes import ChangeSet, Node
from clarc.dsr.errors import ClarcError, DSRError
from clarc.dsr.graph import DSRGraph
from clarc.dsr.source import Mark
from clarc.errors import ExprError
from clarc.grammar.model import Const, Grammar, Rule, Var
from clarc.rete.agenda import Activation, Agenda
from clarc.rete.matcher import APPEARED, DISAPPEARED, UPDATED, Matcher, MatchChange, MatchInstance
from clarc.rete.scripts import Edit, Scripts, instantiate_traced, op_element


class FiringError(ClarcError, RuntimeError):
    """A firing's edits were rejected by the DSR; nothing of them was applied.

    Attributes: ``rule`` (name; ``source_rule`` the rule itself), ``file``, ``line``, ``phase`` and ``cause``
    (the :class:`DSRError`), ``code`` (the broken rule's id, e.g. ``exclusive-group``).
    """

    def __init__(self, rule: Rule, phase: str, cause: Exception, mark: Mark | None = None) -> None:
        mark = mark or rule.mark
        self.source_rule = rule
        self.rule = rule.name
        self.file = mark.file if mark else "<grammar>"
        self.line = mark.line if mark else 0
        self.phase = phase
        self.cause = cause
        self.code = getattr(cause, "rule", "") or type(cause).__name__
        super().__init__(f"{self.file}:{self.line}: rule {rule.name!r} ({phase}): {cause}")

    @property
    def codes(self) -> set[str]:
        """Every name the rejection answers to: the broken rule's id
        (``exclusive-group``), the error class (``OntologyError``) and its kind
        (``ontology``, ``invariant``, ``not-found``, ``geometry``)."""
        kinds = {"OntologyError": "ontology", "InvariantError": "invariant",
                 "NotFoundError": "not-found", "GeometryError": "geometry"}
        names = {self.code, type(self.cause).__name__}
        for klass in type(self.cause).__mro__:
            if klass.__name__ in kinds:
                names |= {klass.__name__, kinds[klass.__name__]}
        return names


class Status(Enum):
    """Where a firing is in its life."""

    RUNNING = "running"
    """The during-state is published and the action runs."""
    DONE = "done"
    """The after-state is published."""
    FAILED = "failed"
    """The action failed; on_fail (if any) is published."""
    CANCELLED = "cancelled"
    """The action was cancelled; on_cancel (if any) is published."""


class Firing:
    """One firing of a rule: its bindings, its action, and how it ended."""

    def __init__(self, engine: "Engine", act: Activation) -> None:
        self.engine = engine
        self.activation = act
        self.rule = act.rule
        self.bindings = act.bindings
        self.status = Status.RUNNING
        self.preempted = False
        self.result: Any = None
        self.error: BaseException | None = None
        self.running_key: tuple[Any, ...] | None = None
        self.action_args: dict[str, Any] = {}
        if self.rule.action is not None:
            self.action_args = engine.action_args(self.rule, self.bindings)

    @property
    def action(self) -> str | None:
        return self.rule.action.name if self.rule.action else None

    def names(self) -> dict[str, Any]:
        return {k: (v.name if isinstance(v, Node) else v) for k, v in self.bindings.items()}

    def complete(self, result: Any = None) -> None:
        """The action ended well: publish the after-state (``result`` bound to ``-> $var``)."""
        self._end(Status.DONE, self.engine.scripts[self.activation.rule_id].end, result)

    def fail(self, error: BaseException | None = None) -> None:
        """The action failed: publish ``on_fail`` (nothing, if the rule has none)."""
        self.error = error
        self._end(Status.FAILED, self.engine.scripts[self.activation.rule_id].fail or (), None)

    def cancel(self) -> None:
        """The action was stopped: publish ``on_cancel`` (nothing, if the rule has none)."""
        self._end(Status.CANCELLED, self.engine.scripts[self.activation.rule_id].cancel or (), None)

    def _end(self, status: Status, script: tuple[Edit, ...], result: Any) -> None:
        if self.status is not Status.RUNNING:
            raise ClarcError(f"firing of {self.rule.name!r} already ended ({self.status.value})")
        bindings = dict(self.bindings)
        if self.rule.action is not None and self.rule.action.result:
            bindings[self.rule.action.result] = result
        self.result = result
        self.engine._running.pop(id(self), None)
        self.status = status
        if self.engine.before_state is not None:
            self.engine.before_state(self, status.value)
        try:
            self.engine._apply(self.rule, status.value, script, bindings)
        except FiringError as e:
            self.engine._tell_error(e, "cancel" if status is Status.CANCELLED else "end", self.bindings)
            raise
        self.engine._record(self, status.value)

    def __repr__(self) -> str:
        return f"Firing({self.rule.name}, {self.names()}, {self.status.value})"


FiringListener = Callable[[Firing, str], None]
ErrorListener = Callable[[FiringError, str, Mapping[str, Any]], None]
"""``listener(error, phase, bindings)``: phase ``firing`` (the during- or
after-state of :meth:`Engine.fire`), ``end`` (complete/fail) or ``cancel``."""


class Executor(Protocol):
    """Runs the action of a firing that :meth:`Engine.run` started.

    ``start`` begins the action; the executor (or whatever it hands the
    action to) ends it, now or later, with :meth:`Firing.complete` or
    :meth:`Firing.fail`; a pre-empted action is ended with :meth:`Firing.cancel`.
    """

    def start(self, firing: Firing) -> None: ...


class Immediately:
    """An executor that runs ``handler(firing)`` and ends the action at once with
    its result (without a handler: ``None``); a handler that raises fails it."""

    def __init__(self, handler: Callable[[Firing], Any] | None = None) -> None:
        self.handler = handler

    def start(self, firing: Firing) -> None:
        try:
            result = self.handler(firing) if self.handler is not None else None
        except Exception as e:  # an action's failure is the firing's, not ours
            firing.fail(e)
        else:
            if firing.status is Status.RUNNING:
                firing.complete(result)


class Runaway(ClarcError):
    """:meth:`Engine.run` fired ``limit`` times without rest: a rule re-enables itself."""

    def __init__(self, limit: int, rules: list[str]) -> None:
        self.limit = limit
        self.rules = rules
        super().__init__(f"more than {limit} firings without rest: a rule re-enables itself? "
                         f"({', '.join(rules)})")


class Engine:
    """Rules matched against one DSR graph, with an agenda and the firing API.

    Args:
        graph: the DSR.
        rules: rules, or grammars whose rules are taken in order.
        clock: decides when ``for:`` activations are due (a virtual clock by default).
        agent: the author of the edits (default: each rule's grammar agent).
    """

    def __init__(self, graph: DSRGraph, rules: Iterable[Rule | Grammar],
                 clock: Clock | None = None, agent: str | None = None) -> None:
        flat: list[Rule] = []
        for r in rules:
            flat.extend(r.rules if isinstance(r, Grammar) else [r])
        self.graph = graph
        self.clock = clock or VirtualClock()
        self.agent = agent
        self.matcher = Matcher(flat)
        self.rules = self.matcher.rules
        self.scripts = [Scripts.of(r) for r in self.rules]
        self.agenda = Agenda()
        self.fired: set[tuple[int, Any]] = set()
        self._stamps = itertools.count(1)
        self._running: dict[int, Firing] = {}
        self._firing_listeners: list[FiringListener] = []
        self._error_listeners: list[ErrorListener] = []
        self._preempt_listeners: list[Callable[[Firing], None]] = []
        # Told (firing, phase) just before a state is published (phase during/after from fire,
        # done/failed/cancelled when it ends): clarc run --watch ties the change set to the rule.
        self.before_state: FiringListener | None = None
        self.matcher.subscribe(self._on_changes)
        self.matcher.attach(graph)

    # ---------------------------------------------------------- matching --

    def _on_changes(self, changes: Sequence[MatchChange], cs: ChangeSet | None) -> None:
        stamp = next(self._stamps)
        if not changes:  # most change sets change no match of this engine's rules
            if self._running:
                self._check_running()
            return
        now = self.clock.now()
        for ch in changes:
            rid = self.matcher.rule_id_of(ch.match)
            rule = self.rules[rid]
            key = ch.match.key
            if ch.kind == DISAPPEARED:
                self.agenda.withdraw(rid, key)
                if rule.on is not None:
                    self.agenda.withdraw_rule_events(rid, key)
                self.fired.discard((rid, key))
            elif ch.kind == APPEARED:
                if rule.on is not None or (rid, key) in self.fired:
                    continue
                due = now + rule.for_ if rule.for_ is not None else None
                self.agenda.add(Activation(rule, rid, ch.match, stamp, rid, due))
            elif ch.kind == UPDATED:
                act = self.agenda.get(rid, key)
                if act is not None:
                    act.match = ch.match
        self._check_running()

    def _check_running(self) -> None:
        for firing in list(self._running.values()):
            if firing.preempted or firing.running_key is None:
                continue
            if firing.running_key not in self.matcher.running_matches(firing.activation.rule_id):
                firing.preempted = True
                self._record(firing, "preempted")
                for cb in list(self._preempt_listeners):
                    cb(firing)

    # ------------------------------------------------------------ events --

    def deliver(self, name: str, args: Mapping[str, Any]) -> list[Activation]:
        """A HAL event: activate every ``on: name(...)`` rule whose match agrees with it."""
        made = []
        stamp = next(self._stamps)
        for rid, rule in enumerate(self.rules):
            if rule.on is None or rule.on.name != name:
                continue
            for m in self.matcher.matches(rid):
                extra = self._event_bindings(rule, m, args)
                if extra is not None:
                    act = Activation(rule, rid, m, stamp, rid, None, extra)
                    self.agenda.add(act)
                    made.append(act)
        return made

    @staticmethod
    def _event_bindings(rule: Rule, m: MatchInstance, args: Mapping[str, Any]) -> dict[str, Any] | None:
        assert rule.on is not None
        out: dict[str, Any] = {}
        for k, term in rule.on.args.items():
            if k not in args:
                return None
            v = args[k]
            if isinstance(term, Const):
                if term.value != v:
                    return None
            elif isinstance(term, Var):
                if term.name in m.bindings:
                    if m.value(term.name) != v:
                        return None
                else:
                    out[term.name] = v
        return out

    # ------------------------------------------------------------ firing --

    def next_activation(self, now: float | None = None) -> Activation | None:
        """Take the next activation ready at ``now`` (default: the clock's now)."""
        return self.agenda.pop(self.clock.now() if now is None else now)

    def next_due(self) -> float | None:
        return self.agenda.next_due()

    def fire(self, act: Activation) -> Firing:
        """Start a firing: publish its during-state (or after-state, without an action).

        Listeners hear ``start`` once the state is published (then ``done``,
        for a rule without an action).

        Raises:
            FiringError: the DSR rejected the edits (or the action's arguments
                could not be evaluated); the graph is unchanged.
        """
        if act.event is None:
            self.fired.add((act.rule_id, act.match.key))
        try:
            firing = Firing(self, act)
        except FiringError as e:
            self._tell_error(e, "firing", act.bindings)
            raise
        scripts = self.scripts[act.rule_id]
        phase = "during" if act.rule.action is not None else "after"
        if act.rule.action is not None:
            self._running[id(firing)] = firing
        if self.before_state is not None:
            self.before_state(firing, phase)
        try:
            self._apply(act.rule, phase, scripts.start, firing.bindings)
        except FiringError as e:
            self._running.pop(id(firing), None)
            firing.status = Status.FAILED
            self._tell_error(e, "firing", act.bindings)
            raise
        self._record(firing, "start")
        if act.rule.action is None:
            firing.status = Status.DONE
            self._record(firing, "done")
        else:
            firing.running_key = self._running_key(firing)
        return firing

    def orphans(self) -> list[Firing]:
        """Firings found running in the DSR that this engine never started.

        The during-state of a rule with an action holds (its ``match`` with its
        ``during``), left there by a predecessor: an agent's process that died
        and was restarted. Each becomes a running firing of this engine, to be
        ended by the caller (``fail()``: its action counts as failed, and its
        ``on_fail`` is published). Rules whose ``during`` is empty are not
        looked at: their running pattern is their match, which proves nothing.
        """
        out = []
        for rid, rule in enumerate(self.rules):
            if rule.action is None or rule.during is None or not rule.during.elements:
                continue
            for key, inst in list(self.matcher.running_matches(rid).items()):
                act = Activation(rule, rid, inst, next(self._stamps), rid)
                try:
                    firing = Firing(self, act)
                except FiringError as e:
                    self._tell_error(e, "firing", act.bindings)
                    continue
                firing.running_key = key
                self._running[id(firing)] = firing
                out.append(firing)
        return out

    def _running_key(self, firing: Firing) -> tuple[Any, ...] | None:
        running = self.matcher.running_matches(firing.activation.rule_id)
        for key, inst in running.items():
            if all(inst.value(v) == (b.name if isinstance(b, Node) else b)
                   for v, b in firing.bindings.items() if v in inst.bindings):
                return key
        return None

    def action_args(self, rule: Rule, bindings: Mapping[str, Any]) -> dict[str, Any]:
        assert rule.action is not None
        out = {}
        for k, e in rule.action.args.items():
            try:
                v = e.evaluate(bindings)
            except ExprError as err:
                raise FiringError(rule, "action arguments", err) from err
            out[k] = v.name if isinstance(v, Node) else v
        return out

    def _apply(self, rule: Rule, phase: str, script: tuple[Edit, ...], bindings: Mapping[str, Any]) -> None:
        if not script:
            return
        traced: list[tuple[Any, Edit]] = []
        try:
            with self.graph.transaction(agent=self.agent or rule.agent or None):
                traced = instantiate_traced(script, bindings, self.graph)
                self.graph.apply(op for op, _ in traced)
        except DSRError as e:
            # Point at the state element whose edit the DSR rejected.
            mark = next((edit.element.mark for op, edit in reversed(traced)
                         if op_element(op) == e.element and edit.element is not None), None)
            raise FiringError(rule, phase, e, mark) from e

    # ---------------------------------------------------------- listeners --

    def on_firing(self, listener: FiringListener) -> Callable[[], None]:
        """``listener(firing, phase)`` for start/done/failed/cancelled/preempted."""
        self._firing_listeners.append(listener)
        return lambda: self._firing_listeners.remove(listener)

    def on_preempt(self, listener: Callable[[Firing], None]) -> Callable[[], None]:
        self._preempt_listeners.append(listener)
        return lambda: self._preempt_listeners.remove(listener)

    def on_error(self, listener: ErrorListener) -> Callable[[], None]:
        """``listener(error, phase, bindings)`` for every edit the DSR rejected.

        With one attached, :meth:`run` goes on after a rejected firing (the
        listener has it); without, :meth:`run` raises it.
        """
        self._error_listeners.append(listener)
        return lambda: self._error_listeners.remove(listener)

    def _record(self, firing: Firing, phase: str) -> None:
        for cb in list(self._firing_listeners):
            cb(firing, phase)

    def _tell_error(self, error: FiringError, phase: str, bindings: Mapping[str, Any]) -> None:
        for cb in list(self._error_listeners):
            cb(error, phase, bindings)

    @property
    def running(self) -> list[Firing]:
        return list(self._running.values())

    # ------------------------------------------------------- convenience --

    def run(self, executor: Executor | None = None, max_firings: int | None = 10_000, *,
            handler: Callable[[Firing], Any] | None = None) -> list[Firing]:
        """The firing loop: fire every ready activation, in agenda order, until none is left.

        A running action goes to ``executor`` (default: :class:`Immediately`
        with ``handler``). A firing the DSR rejects (when it starts or ends)
        is told to the error listeners and the loop goes on; with no error
        listener it is raised.

        Returns:
            the firings started, in order (those rejected at the start are not among them).

        Raises:
            Runaway: more than ``max_firings`` firings (``None``: no limit).
        """
        ex = executor if executor is not None else Immediately(handler)
        done: list[Firing] = []
        while (act := self.next_activation()) is not None:
            if max_firings is not None and len(done) >= max_firings:
                raise Runaway(max_firings, sorted({f.rule.name for f in done[-50:]}))
            try:
                firing = self.fire(act)
                done.append(firing)
                if firing.status is Status.RUNNING:
                    ex.start(firing)
            except FiringError:
                if not self._error_listeners:
                    raise
        return done
