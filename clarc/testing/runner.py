"""Running rule tests: each case on its own graph, agents and virtual clock.

A case runs its agents as a session does (:class:`~clarc.agents.runtime.Runtime`):
each agent of the test (the grammars' ``agent:``; several files of one agent
are one agent) has its own engine over the case's one DSR, and all share one
scheduler on one virtual clock. The case loads its snapshot, lets the agents
fire until no activation is left, delivers its events one by one to every
agent (letting them fire after each), then advances virtual time (``for:``
rules fire at their due time), and compares what happened with ``expect``.

Actions are recorded, not run: each ends successfully as soon as its
agent's round of firings is over, fails when the case lists it under
``fail``, and stays running when the case lists its rule under ``running``
(until the case ends, or for the duration given) — so a change by another
agent (or an event) can pre-empt it: it is cancelled and its rule's
``on_cancel`` applied, as in a session.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Mapping, NamedTuple

from clarc.agents.runtime import RUNAWAY_FIRINGS, ActionFailed as _RuntimeActionFailed
from clarc.agents.runtime import After, Agent, Done, Outcome, Runtime, Waiting
from clarc.agents.scheduler import Scheduler
from clarc.clock import VirtualClock
from clarc.dsr import DSRGraph, Ontology, load_snapshot, values
from clarc.dsr.changes import Node
from clarc.dsr.journal import content_ops
from clarc.dsr.snapshot import from_snapshot
from clarc.errors import ClarcError
from clarc.grammar.loader import load_grammar
from clarc.grammar.model import Grammar, Rule
from clarc.resources import project_ontology
from clarc.rete.engine import Engine, Firing, FiringError
from clarc.testing.cases import (Case, EdgeExpect, Fire, RuleRef, RuleTestError, RuleTestFile,
                                 bind_agents, load_rule_tests)
from clarc.testing.explain import explain, value_text

MAX_FIRINGS = RUNAWAY_FIRINGS
"""Firings of one agent within one second of virtual time: more, and its rules loop."""


class ActionFailed(_RuntimeActionFailed):
    """Raised by the recording handler for actions listed under ``fail``."""


class Fired(NamedTuple):
    """A firing (or a cancellation) seen in a case: the agent, the rule, its bindings."""

    agent: str
    rule: str
    bindings: dict[str, Any]


class Acted(NamedTuple):
    """An action started in a case."""

    agent: str
    name: str
    args: dict[str, Any]


@dataclass
class CaseResult:
    """One case's outcome: ``passed``, and ``problems`` (why not) when it did not."""

    file: Path
    case: Case
    passed: bool
    problems: list[str] = field(default_factory=list)
    fired: list[Fired] = field(default_factory=list)
    actions: list[Acted] = field(default_factory=list)
    errors: list[FiringError] = field(default_factory=list)
    seconds: float = 0.0  # wall-clock time the case took
    cancelled: list[Fired] = field(default_factory=list)
    running: list[Fired] = field(default_factory=list)  # actions still running at the end

    @property
    def id(self) -> str:
        return f"{self.file}::{self.case.name}"

    @property
    def name(self) -> str:
        return self.case.name

    @property
    def message(self) -> str:
        """The problems, one a line ('' for a case that passed)."""
        return "\n".join(self.problems)

    def to_json(self) -> dict[str, Any]:
        return {"file": str(self.file), "case": self.case.name, "passed": self.passed,
                "problems": self.problems,
                "fired": [{"agent": f.agent, "rule": f.rule, "bindings": _plain(f.bindings)}
                          for f in self.fired],
                "actions": [{"agent": a.agent, "name": a.name, "args": _plain(a.args)}
                            for a in self.actions],
                "cancelled": [{"agent": f.agent, "rule": f.rule, "bindings": _plain(f.bindings)}
                              for f in self.cancelled],
                "errors": [{"rule": e.rule, "code": e.code, "message": str(e)} for e in self.errors],
                "seconds": round(self.seconds, 6)}


@dataclass
class BrokenFile:
    """A test file that could not be run (malformed, or its grammar or snapshot is)."""

    file: Path
    error: ClarcError

    @property
    def message(self) -> str:
        return str(self.error)


@dataclass
class Report:
    """What :meth:`Runner.run_files` found: the cases' results and the files that could not run."""

    results: list[CaseResult] = field(default_factory=list)
    broken: list[BrokenFile] = field(default_factory=list)

    @property
    def failed(self) -> list[CaseResult]:
        return [r for r in self.results if not r.passed]


@dataclass(frozen=True)
class Suite:
    """A test file ready to run: its cases with every rule name checked, and its agents."""

    tf: RuleTestFile
    agents: tuple[tuple[str, Grammar], ...]
    ontology: Ontology | None

    @property
    def several(self) -> bool:
        return len(self.agents) > 1


def _plain(d: dict[str, Any]) -> dict[str, Any]:
    return {k: values.to_plain(v) for k, v in d.items()}


def _show(v: Any) -> str:
    return repr(v.tolist()) if hasattr(v, "tolist") else repr(v)


class Runner:
    """Runs the cases of rule-test files.

    Args:
        ontology: force this ontology (default: found from each test file,
            see DESIGN.md; ``False``: none).
    """

    def __init__(self, ontology: Ontology | None | bool = None) -> None:
        self.ontology_override = ontology
        self.fired: set[tuple[str, str]] = set()  # (grammar file, rule) fired by some case
        self.grammar_cache: dict[Path, Grammar] = {}

    def ontology_for(self, path: Path) -> Ontology | None:
        if self.ontology_override is False:
            return None
        if isinstance(self.ontology_override, Ontology):
            return self.ontology_override
        found = project_ontology(path)
        return Ontology.load(found) if found is not None and found.is_file() else None

    def grammars(self, tf: RuleTestFile) -> list[Grammar]:
        out = []
        for p in tf.grammars:
            key = p.resolve()
            if key not in self.grammar_cache:
                self.grammar_cache[key] = load_grammar(p)
            out.append(self.grammar_cache[key])
        return out

    def prepare(self, tf: RuleTestFile | str | Path) -> Suite:
        """Load a file's grammars, make one agent of each ``agent:``, and check the names it uses.

        Raises:
            ClarcError: a malformed test file or grammar; a :class:`RuleTestError`
                for an unknown or ambiguous rule, agent or action.
        """
        if not isinstance(tf, RuleTestFile):
            tf = load_rule_tests(tf)
        by_agent: dict[str, list[Grammar]] = {}
        for i, g in enumerate(self.grammars(tf)):
            if tf.agents is not None and g.agent != tf.agents[i]:
                mark = tf.grammar_marks[i] if i < len(tf.grammar_marks) else tf.mark
                raise RuleTestError(f"agent {tf.agents[i]!r} is declared with the grammar {g.file}, "
                                    f"which is for agent {g.agent!r}", file=str(tf.path),
                                    line=mark.line if mark else 0, column=mark.column if mark else 0,
                                    hint="fix the declaration, or the grammar's 'agent:'")
            by_agent.setdefault(g.agent, []).append(g)
        agents = tuple((a, gs[0] if len(gs) == 1 else
                        Grammar(a, tuple(r for g in gs for r in g.rules), gs[0].file))
                       for a, gs in by_agent.items())
        return Suite(bind_agents(tf, {a: g.rules for a, g in agents}), agents,
                     self.ontology_for(tf.path))

    def run_file(self, path: str | Path, select: str | None = None) -> list[CaseResult]:
        """Run a file's cases (those whose name matches ``select``, a regex)."""
        suite = self.prepare(path)
        pattern = re.compile(select) if select else None
        return [self.run_case(suite, case) for case in suite.tf.cases
                if pattern is None or pattern.search(case.name)]

    def run_files(self, files: list[Path], select: str | None = None) -> Report:
        """Run every file; a file that cannot run is a :class:`BrokenFile`, the others go on."""
        report = Report()
        for f in files:
            try:
                report.results += self.run_file(f, select)
            except ClarcError as e:  # a malformed test file, grammar or snapshot
                report.broken.append(BrokenFile(f, e))
        return report

    def run_case(self, suite: Suite, case: Case) -> CaseResult:
        t0 = time.perf_counter()
        with _quiet("clarc.agents"):  # failures and rejections are the result's, not log lines
            result = _CaseRun(self, suite, case).run()
        result.passed = not result.problems
        result.seconds = time.perf_counter() - t0
        return result


class _DropAll(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return False


@contextlib.contextmanager
def _quiet(logger: str) -> Iterator[None]:
    log = logging.getLogger(logger)
    drop = _DropAll()
    log.addFilter(drop)
    try:
        yield
    finally:
        log.removeFilter(drop)


class _CaseRun:
    """One case at work: a runtime with the suite's agents over the case's snapshot.

    Its handlers are the agents' executors of record: every action is
    recorded, then ends at once, fails (``fail``) or stays running (``running``).
    """

    def __init__(self, runner: Runner, suite: Suite, case: Case) -> None:
        self.runner = runner
        self.suite = suite
        self.case = case
        self.result = CaseResult(suite.tf.path, case, True)
        self.clock = VirtualClock()
        if isinstance(case.given, Path):
            g = load_snapshot(case.given, ontology=suite.ontology, agent="test")
        else:
            g = from_snapshot(case.given, ontology=suite.ontology, agent="test",
                              source=str(suite.tf.path))
        g.clock = self.clock
        self.g = g
        self.during: DSRGraph | None = None  # the DSR while the first action ran
        self.keep = {(r.rule.agent, r.rule.rule): r.seconds for r in case.running}
        self.runtime = Runtime(g, Scheduler(self.clock))
        self.runtime.recorder.on_error = None  # a rejection is the case's to report
        self.engines: dict[str, Engine] = {}
        for name, grammar in suite.agents:
            runner_ = self.runtime.add(Agent(name, grammar, self._handlers(name, grammar)))
            engine = runner_.engine
            engine.on_firing(functools.partial(self._heard, name))
            engine.on_error(functools.partial(self._rejected, name))
            self.engines[name] = engine

    def show(self, agent: str | None, rule: str) -> str:
        """How a rule is named in messages: ``agent.rule`` when the test has several agents."""
        return f"{agent}.{rule}" if self.suite.several and agent else rule

    # ---------------------------------------------------------- running --

    def run(self) -> CaseResult:
        try:
            ok = self._settle(self.clock.now())
            for ev in self.case.events:
                if not ok:
                    break
                for name in self.engines:
                    self.runtime.deliver(name, ev.name, ev.args)
                ok = self._settle(self.clock.now())
            if ok and self.case.advance:
                ok = self._settle(self.clock.now() + self.case.advance)
            if ok:
                self.result.running = [Fired(a, f.rule.name, f.names())
                                       for a, e in self.engines.items() for f in e.running]
                self._compare()
        finally:
            self.runtime.close()
        return self.result

    def _settle(self, until: float) -> bool:
        """Run the agents until nothing is due by ``until``; False after a runaway."""
        self.runtime.run(until=until)
        stopped = [name for name, r in self.runtime.runners.items() if r.stopped]
        if not stopped:
            return True
        rules = sorted({self.show(f.agent, f.rule) for f in self.result.fired[-50:]})
        who = f"agent {', '.join(stopped)} " if self.suite.several else ""
        self.result.problems.append(
            f"{who}stopped after {MAX_FIRINGS} firings: rules that re-enable themselves "
            f"({', '.join(rules)}); clarc lint reports such rules (C302)")
        return False

    def _handlers(self, agent: str, grammar: Grammar) -> dict[str, Any]:
        def act(ctx: Any, **_args: Any) -> Outcome:
            f: Firing = ctx.firing
            self.result.actions.append(Acted(agent, f.action or "", dict(f.action_args)))
            if self.during is None:
                self.during = _copy(self.g)
            if f.action in self.case.fail or f"{agent}.{f.action}" in self.case.fail:
                raise ActionFailed(f.action)
            key = (agent, f.rule.name)
            if key not in self.keep:
                return Done()
            seconds = self.keep[key]
            return Waiting() if seconds is None else After(seconds)
        return {r.action.name: act for r in grammar.rules if r.action is not None}

    def _heard(self, agent: str, f: Firing, phase: str) -> None:
        if phase == "start":
            self.runner.fired.add(_rule_key(f.rule))
            self.result.fired.append(Fired(agent, f.rule.name, f.names()))
        elif phase == "cancelled":
            self.result.cancelled.append(Fired(agent, f.rule.name, f.names()))

    def _rejected(self, agent: str, e: FiringError, phase: str, bindings: Mapping[str, Any]) -> None:
        self.result.errors.append(e)
        if phase == "firing":  # rejected when it started: it fired all the same
            self.runner.fired.add(_rule_key(e.source_rule))
            self.result.fired.append(Fired(agent, e.rule, _names(bindings)))

    # ------------------------------------------------------------ checks --

    def _compare(self) -> None:
        r, x = self.result, self.case.expect
        if x.fires is not None:
            if self._sequence("fires", x.fires, r.fired):
                got = {(f.agent, f.rule) for f in r.fired}
                for f in x.fires:
                    if (f.agent, f.rule) not in got:
                        r.problems += ["  " + line for line in self._why_not(f.ref)]
        if x.cancelled is not None and self._sequence("cancelled", x.cancelled, r.cancelled) \
                and r.running:
            r.problems.append("  still running: " + ", ".join(self.show(f.agent, f.rule)
                                                               for f in r.running))
        for n in x.not_fires:
            hit = next((f for f in r.fired if (f.agent, f.rule) == (n.agent, n.rule)), None)
            if hit is not None:
                r.problems.append(f"not_fires: {self.show(n.agent, n.rule)} fired (bindings: {hit.bindings})")
        if x.actions is not None:
            ok = len(r.actions) == len(x.actions) and all(
                a.name == e.name and (e.agent is None or e.agent == a.agent)
                and (e.args is None or _args_equal(a.args, e.args))
                for a, e in zip(r.actions, x.actions))
            if not ok:
                want_s = [{self.show(e.agent, e.name): e.args} if e.args is not None
                          else self.show(e.agent, e.name) for e in x.actions]
                got_s = [{self.show(a.agent, a.name): a.args} for a in r.actions]
                r.problems.append(f"actions: expected {want_s}, got {got_s}")
        if x.during:
            if self.during is None:
                r.problems.append("during: no action ran, so there is no during-state to check")
            else:
                r.problems += _holds(self.during, x.during, "during")
        r.problems += _holds(self.g, x.after, "after")
        codes = [e.code for e in r.errors]
        if x.error is not None:
            wanted = str(x.error)
            if not any(wanted == "any" or wanted in e.codes for e in r.errors):
                r.problems.append(f"error: expected a firing rejected with {x.error!r}, "
                                  f"got {codes or 'none'}")
        elif r.errors:
            for e in r.errors:
                r.problems.append(f"unexpected error: {e}")

    def _sequence(self, what: str, want: list[Fire], got: list[Fired]) -> bool:
        """Compare firings in order; True when the sequence itself differs."""
        want_s = [self.show(f.agent, f.rule) for f in want]
        got_s = [self.show(f.agent, f.rule) for f in got]
        if [(f.agent, f.rule) for f in want] != [(f.agent, f.rule) for f in got]:
            self.result.problems.append(f"{what}: expected {want_s}, got {got_s}")
            return True
        for f, seen in zip(want, got):
            for k, v in (f.bindings or {}).items():
                name = self.show(f.agent, f.rule)
                if k not in seen.bindings:
                    self.result.problems.append(f"{what}: {name} has no variable ${k} "
                                                f"(bindings: {seen.bindings})")
                elif not values.equal(seen.bindings[k], v) and seen.bindings[k] != v:
                    self.result.problems.append(f"{what}: {name} bound ${k} = "
                                                f"{_show(seen.bindings[k])}, expected {_show(v)}")
        return False

    def _why_not(self, ref: RuleRef) -> list[str]:
        name = self.show(ref.agent, ref.rule)
        engine = self.engines[ref.agent or ""]
        rule = next(r for r in engine.rules if r.name == ref.rule)
        ex = explain(self.g, rule)
        if ex.failed is not None:
            return [f"why not {name} (in the final state): {ex.text()}"] + \
                ["  " + line for line in ex.failed.saw]
        if rule.on is not None:
            sent = ", ".join(f"{e.name}(" + ", ".join(f"{k}={value_text(v)}" for k, v in e.args.items())
                             + ")" for e in self.case.events) or "none"
            return [f"why not {name}: its pattern matches, but it fires on event "
                    f"{rule.on} and no delivered event agreed with it (delivered: {sent})"]
        if rule.for_ is not None:
            return [f"why not {name}: its pattern matches, but it must hold for {rule.for_:g}s "
                    f"(advance: {self.case.advance:g}s)" + self._timer(engine, rule)]
        return [f"why not {name}: its pattern matches now; it fired earlier or was matched after the run"]

    def _timer(self, engine: Engine, rule: Rule) -> str:
        """How long a ``for:`` rule's match has held, and how long it still must."""
        rid = next(i for i, r in enumerate(engine.rules) if r is rule)
        now = self.clock.now()
        waiting = [a for m in engine.matcher.matches(rid)
                   if (a := engine.agenda.get(rid, m.key)) is not None and a.due is not None]
        if not waiting or rule.for_ is None:
            return ""
        due = min(a.due for a in waiting if a.due is not None)
        since = due - rule.for_
        text = f"; it has held {_secs(now - since)}, {_secs(due - now)} remaining"
        if since > 0:
            text += (f" (it matched anew at t={_secs(since)}: a change of what the rule binds "
                     "starts its timer again)")
        return text


def _secs(s: float) -> str:
    return f"{round(s, 3):g}s"


def _holds(g: DSRGraph, items: list[EdgeExpect], state: str) -> list[str]:
    out = []
    for e in items:
        if e.kind == "node":
            node = g.get_node(e.src)
            ok = node is not None and all(k in node.attrs and values.equal(node.attrs[k], v)
                                          for k, v in e.attrs.items())
            actual = f"node {e.src}: {dict(node.attrs) if node else 'absent'}"
        else:
            edge = g.get_edge(e.src, e.dst, e.label)
            ok = edge is not None and all(k in edge.attrs and (values.equal(edge.attrs[k], v)
                                                               or edge.attrs[k] == v)
                                          for k, v in e.attrs.items())
            between = [str(x) + (f" {dict(x.attrs)}" if x.attrs else "")
                       for x in g.get_edges(src=e.src, dst=e.dst)]
            actual = f"edges {e.src} -> {e.dst}: {between or 'none'}"
        if ok == e.negated:
            verb = "not to hold" if e.negated else "to hold"
            where = f" (line {e.mark.line})" if e.mark else ""
            out.append(f"{state}: expected '{e.text.lstrip('!').strip()}' {verb}{where}; {actual}")
    return out


def _copy(g: DSRGraph) -> DSRGraph:
    c = DSRGraph(agent=g.agent)
    c.apply(content_ops(g))
    return c


def _names(bindings: Mapping[str, Any]) -> dict[str, Any]:
    return {k: (v.name if isinstance(v, Node) else v) for k, v in bindings.items()}


def _args_equal(got: dict[str, Any], want: dict[str, Any]) -> bool:
    return got.keys() == want.keys() and all(values.equal(got[k], v) or got[k] == v
                                             for k, v in want.items())


def find_test_files(paths: list[str]) -> list[Path]:
    """``*.test.yaml`` files among the paths (folders are searched recursively)."""
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            out += sorted(p.rglob("*.test.yaml")) + sorted(p.rglob("*.test.yml"))
        else:
            out.append(p)
    return out


def _rule_key(rule: Rule) -> tuple[str, str]:
    return (str(Path(rule.mark.file).resolve()) if rule.mark else "", rule.name)


def coverage(runner: Runner, files: list[Path]) -> tuple[float, list[tuple[str, str]]]:
    """(percent of the tested grammars' rules fired by some case, [(grammar, rule) never fired])."""
    grammars: dict[Path, Path] = {}
    for f in files:
        try:
            paths = load_rule_tests(f).grammars
        except ClarcError:  # reported as a file that could not run
            continue
        for p in paths:
            grammars.setdefault(p.resolve(), p)
    never: list[tuple[str, str]] = []
    total = 0
    for key, p in grammars.items():
        g = runner.grammar_cache.get(key) or load_grammar(p)
        for rule in g.rules:
            total += 1
            if _rule_key(rule) not in runner.fired:
                never.append((str(p), rule.name))
    pct = 100.0 * (total - len(never)) / total if total else 100.0
    return pct, never
