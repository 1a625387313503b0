"""Running rule tests: each case on its own graph, engine and virtual clock.

A case loads its snapshot, matches the grammars, fires until no activation
is left (actions are recorded, not run, and complete at once, or fail when
the case lists them under ``fail``), then delivers its events one by one
(firing after each), then advances virtual time (firing ``for:`` rules at
their due time), and compares what happened with ``expect``.
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from clarc.clock import VirtualClock
from clarc.dsr import DSRGraph, Ontology, load_snapshot, values
from clarc.dsr.changes import Node
from clarc.dsr.journal import content_ops
from clarc.dsr.snapshot import from_snapshot
from clarc.grammar.loader import load_grammar
from clarc.grammar.model import Grammar, Rule
from clarc.resources import project_ontology
from clarc.rete.engine import Engine, Firing, FiringError, Runaway, Status
from clarc.testing.cases import Case, EdgeExpect, RuleTestFile, load_rule_tests
from clarc.testing.explain import explain


MAX_FIRINGS = 1000  # per case: a rule test that fires more has a rule that loops


class ActionFailed(Exception):
    """Raised by the recording handler for actions listed under ``fail``."""


@dataclass
class CaseResult:
    file: Path
    case: Case
    passed: bool
    problems: list[str] = field(default_factory=list)
    fired: list[tuple[str, dict[str, Any]]] = field(default_factory=list)
    actions: list[tuple[str, dict[str, Any]]] = field(default_factory=list)
    errors: list[FiringError] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def id(self) -> str:
        return f"{self.file}::{self.case.name}"

    def to_json(self) -> dict[str, Any]:
        return {"file": str(self.file), "case": self.case.name, "passed": self.passed,
                "problems": self.problems,
                "fired": [{"rule": r, "bindings": _plain(b)} for r, b in self.fired],
                "actions": [{"name": n, "args": _plain(a)} for n, a in self.actions],
                "errors": [{"rule": e.rule, "code": e.code, "message": str(e)} for e in self.errors],
                "seconds": round(self.seconds, 6)}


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

    def run_file(self, path: str | Path, select: str | None = None) -> list[CaseResult]:
        """Run a file's cases (those whose name matches ``select``, a regex)."""
        tf = load_rule_tests(path)
        grammars = self.grammars(tf)
        ontology = self.ontology_for(tf.path)
        pattern = re.compile(select) if select else None
        results = []
        for case in tf.cases:
            if pattern is not None and not pattern.search(case.name):
                continue
            results.append(self.run_case(tf, case, grammars, ontology))
        return results

    def run_case(self, tf: RuleTestFile, case: Case, grammars: list[Grammar],
                 ontology: Ontology | None) -> CaseResult:
        t0 = time.perf_counter()
        clock = VirtualClock()
        if isinstance(case.given, Path):
            g = load_snapshot(case.given, ontology=ontology, agent="test")
        else:
            g = from_snapshot(case.given, ontology=ontology, agent="test", source=str(tf.path))
        g.clock = clock
        engine = Engine(g, grammars, clock=clock)
        result = CaseResult(tf.path, case, True)
        self.runaway = False
        recording = _Recording(self, result, case, g)
        engine.on_firing(recording.heard)
        engine.on_error(recording.rejected)

        def settle() -> None:
            try:
                engine.run(recording, max_firings=MAX_FIRINGS - len(result.fired))
            except Runaway:
                names = sorted({n for n, _ in result.fired[-50:]})
                result.problems.append(
                    f"stopped after {MAX_FIRINGS} firings: rules that re-enable themselves "
                    f"({', '.join(names)}); clarc lint reports such rules (C302)")
                self.runaway = True

        settle()
        for ev in case.events:
            if self.runaway:
                break
            engine.deliver(ev.name, ev.args)
            settle()
        if case.advance and not self.runaway:
            target = clock.now() + case.advance
            while (due := engine.next_due()) is not None and due <= target:
                clock.set(max(due, clock.now()))
                settle()
            clock.set(target)
            settle()
        if not self.runaway:
            self._compare(result, case, g, recording.during, engine)
        result.passed = not result.problems
        result.seconds = time.perf_counter() - t0
        return result

    # ------------------------------------------------------------ checks --

    def _compare(self, r: CaseResult, case: Case, g: DSRGraph, during: DSRGraph | None,
                 engine: Engine) -> None:
        x = case.expect
        fired = [name for name, _ in r.fired]
        if x.fires is not None:
            want = [f.rule for f in x.fires]
            if fired != want:
                r.problems.append(f"fires: expected {want}, got {fired}")
                for name in want:
                    if name not in fired:
                        r.problems.append("  " + self._why_not(name, g, engine, case))
            else:
                for f, (_, got) in zip(x.fires, r.fired):
                    for k, v in (f.bindings or {}).items():
                        if k not in got:
                            r.problems.append(f"fires: {f.rule} has no variable ${k} "
                                              f"(bindings: {got})")
                        elif not values.equal(got[k], v) and got[k] != v:
                            r.problems.append(f"fires: {f.rule} bound ${k} = {_show(got[k])}, "
                                              f"expected {_show(v)}")
        for name in x.not_fires:
            if name in fired:
                r.problems.append(f"not_fires: {name} fired (bindings: {r.fired[fired.index(name)][1]})")
        if x.actions is not None:
            got_a = [(n, a) for n, a in r.actions]
            ok = len(got_a) == len(x.actions) and all(
                n == e.name and (e.args is None or _args_equal(a, e.args))
                for (n, a), e in zip(got_a, x.actions))
            if not ok:
                want_s = [{e.name: e.args} if e.args is not None else e.name for e in x.actions]
                r.problems.append(f"actions: expected {want_s}, got {[{n: a} for n, a in got_a]}")
        if x.during:
            if during is None:
                r.problems.append("during: no action ran, so there is no during-state to check")
            else:
                r.problems += self._holds(during, x.during, "during")
        r.problems += self._holds(g, x.after, "after")
        codes = [e.code for e in r.errors]
        if x.error is not None:
            wanted = str(x.error)
            if not any(wanted == "any" or wanted in e.codes for e in r.errors):
                r.problems.append(f"error: expected a firing rejected with {x.error!r}, "
                                  f"got {codes or 'none'}")
        elif r.errors:
            for e in r.errors:
                r.problems.append(f"unexpected error: {e}")

    @staticmethod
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

    @staticmethod
    def _why_not(name: str, g: DSRGraph, engine: Engine, case: Case) -> str:
        rule = next((r for r in engine.rules if r.name == name), None)
        if rule is None:
            return f"{name}: no such rule in the grammar(s)"
        ex = explain(g, rule)
        if ex.failed is not None:
            return f"why not {name} (in the final state): {ex.text()}"
        if rule.on is not None:
            return (f"why not {name}: its pattern matches, but it fires on event "
                    f"{rule.on.name}(...) and no delivered event agreed with it")
        if rule.for_ is not None:
            return (f"why not {name}: its pattern matches, but it must hold for {rule.for_:g}s "
                    f"(advance: {case.advance:g}s)")
        return f"why not {name}: its pattern matches now; it fired earlier or was matched after the run"


class _Recording:
    """The rule-test runner's executor and listener: actions are recorded, not
    run, and end at once (failing when the case lists them under ``fail``)."""

    def __init__(self, runner: Runner, result: CaseResult, case: Case, g: DSRGraph) -> None:
        self.runner = runner
        self.result = result
        self.case = case
        self.g = g
        self.during: DSRGraph | None = None  # the DSR while the first action ran

    def heard(self, f: Firing, phase: str) -> None:
        if phase == "start":
            self.runner.fired.add(_rule_key(f.rule))
            self.result.fired.append((f.rule.name, _names(f.bindings)))

    def rejected(self, e: FiringError, phase: str, bindings: dict[str, Any]) -> None:
        self.result.errors.append(e)
        if phase == "firing":  # rejected when it started: it fired all the same
            self.runner.fired.add(_rule_key(e.source_rule))
            self.result.fired.append((e.rule, _names(bindings)))

    def start(self, f: Firing) -> None:
        self.result.actions.append((f.action or "", dict(f.action_args)))
        if self.during is None:
            self.during = _copy(self.g)
        try:
            if f.action in self.case.fail:
                f.fail(ActionFailed(f.action))
            elif f.status is Status.RUNNING:
                f.complete(None)
        except FiringError:
            pass  # told to rejected()


def _copy(g: DSRGraph) -> DSRGraph:
    c = DSRGraph(agent=g.agent)
    c.apply(content_ops(g))
    return c


def _names(bindings: dict[str, Any]) -> dict[str, Any]:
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
        for p in load_rule_tests(f).grammars:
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
