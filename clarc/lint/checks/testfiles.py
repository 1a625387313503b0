"""Rule-test files as the checks see them, and the check of what their expectations name.

The grammar checks that also look at ``*.test.yaml`` files (unknown types,
labels and attributes, endpoint types, exclusive groups, unknown actions and
events, wrong arguments) walk them with the helpers here: the expected
elements of each case (``during:``/``after:``), the nodes and edges of inline
``given:`` snapshots, and the catalogs of the agents a test runs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

from clarc.agents.catalog import AgentCatalog, Signature, catalog_for
from clarc.dsr.ontology import did_you_mean
from clarc.dsr.source import Mark, mark_of
from clarc.grammar.model import Rule, Var
from clarc.lint.checks.base import GrammarAndTestsCheck
from clarc.lint.diagnostics import Diagnostic
from clarc.lint.project import Given, GrammarFile, LintContext, RuleTests
from clarc.testing.cases import Case, EdgeExpect


def catalog_of(ctx: "LintContext", gf: "GrammarFile") -> AgentCatalog | None:
    """The catalog a grammar's calls are checked against (None: not checked)."""
    if gf.grammar is None:
        return None
    name = gf.grammar.agent
    decl = (ctx.agents_for(gf.path) or {}).get(name)
    return catalog_for(name, decl.module if decl else None, declared=decl is not None,
                       needs=decl.needs if decl else ())


def catalogs_of(ctx: "LintContext", rt: "RuleTests") -> list[AgentCatalog] | None:
    """The catalogs of the agents a test runs (None: one of them is not checked)."""
    out = []
    for gf in rt.grammars:
        cat = catalog_of(ctx, gf)
        if cat is None:
            return None
        out.append(cat)
    return out or None


@dataclass(frozen=True)
class Expected:
    """An element a case expects to hold (or not) in its during- or after-state."""

    case: Case
    given: Given | None
    state: str  # "during" | "after"
    element: EdgeExpect

    def type_of(self, name: str) -> str | None:
        node = self.given.nodes.get(name) if self.given is not None else None
        return node.type if node is not None else None


def expected(rt: "RuleTests") -> Iterator[Expected]:
    for case, given in rt.cases:
        for state in ("during", "after"):
            for el in getattr(case.expect, state, None) or []:
                yield Expected(case, given, state, el)


def inline_givens(rt: "RuleTests") -> Iterator[tuple[Case, Given]]:
    """The cases' inline snapshots that build a DSR (those in files are linted as files)."""
    for case, given in rt.cases:
        if given is not None and given.inline and given.error is None:
            yield case, given


def case_item_mark(rt: "RuleTests", case: Case, key: str, index: int) -> Mark | None:
    """Where item ``index`` of a case's list ``key`` (``fail``, ``events``) is written."""
    kept = getattr(case, f"{key}_marks", ())
    if index < len(kept):
        return kept[index]
    cases = rt.raw.get("cases") if isinstance(rt.raw, dict) else None
    i = rt.tests.cases.index(case)
    if isinstance(cases, list) and i < len(cases) and isinstance(cases[i], dict):
        items = cases[i].get(key)
        if isinstance(items, list) and index < len(items):
            return mark_of(items, index, case.mark or Mark(str(rt.path), 1, 1))
    return case.mark


def _rule_vars(rule: Rule) -> set[str]:
    names = set(rule.match.nodes)
    for p in rule.match.nodes.values():
        names |= {t.name for t in p.attrs.values() if isinstance(t, Var)}
    for el in [*rule.match.edges, *rule.before.elements]:
        names |= {t.name for t in el.attrs.values() if isinstance(t, Var)}
    if rule.on is not None:
        names |= {t.name for t in rule.on.args.values() if isinstance(t, Var)}
    return names


def ref_of(item: object, mark: Mark | None) -> tuple[str | None, str, Mark | None]:
    """(agent or None, rule, mark) of a rule a test names (a name, ``agent.rule``, or a reference)."""
    if isinstance(item, str):
        agent, _, name = item.rpartition(".")
        return agent or None, name, mark
    rule = getattr(item, "rule", None)
    if rule is not None and not isinstance(rule, str):  # a Running entry holds a reference
        return ref_of(rule, mark)
    return getattr(item, "agent", None), str(rule), getattr(item, "mark", None) or mark


def action_of(item: str) -> tuple[str | None, str]:
    """``agent.action`` or ``action`` -> (agent or None, action)."""
    agent, _, name = item.rpartition(".")
    return agent or None, name


class BadExpectation(GrammarAndTestsCheck):
    """A rule-test expectation that names what is not there, so it can never be met.

    A rule in ``fires``, ``not_fires``, ``cancelled`` or ``running`` that none
    of the test's grammars has (or that several agents have, named without its
    agent), a variable that rule does not bind, a node that the case's
    snapshot does not have (rules never add nodes), an action in
    ``actions``/``fail`` that no rule of the grammars calls, or one called with
    other arguments. (Unknown labels, attributes, actions and events are
    reported as in grammars: C202, C203, C303, C304 ...)

    Passing::

        grammar: ../speech.yaml
        cases: [{name: a, given: snapshots/item.yaml, expect: {fires: [start_speaking]}}]

    Failing::

        cases: [{name: a, given: snapshots/item.yaml, expect: {fires: [start_speeking]}}]
        expect: {after: ["robot -finish-> speeking"]}          # no node 'speeking'
        expect: {actions: [{say: {txt: Hello}}]}              # say is called with text
    """

    code, name = "C504", "test-expectation"

    def check_tests(self, ctx: "LintContext", rt: "RuleTests") -> Iterator[Diagnostic]:
        if not rt.grammars or any(gf.grammar is None for gf in rt.grammars):
            return  # the grammars' own problems are reported with them
        file = str(rt.path)
        by_agent: dict[str, dict[str, Rule]] = {}
        for g in [gf.grammar for gf in rt.grammars if gf.grammar is not None]:
            by_agent.setdefault(g.agent, {}).update({r.name: r for r in g.rules})
        for case, _ in rt.cases:
            x = case.expect
            named = [("fires", f) for f in x.fires or []]
            named += [("cancelled", f) for f in getattr(x, "cancelled", None) or []]
            named += [("not_fires", n) for n in x.not_fires]
            named += [("running", r) for r in getattr(case, "running", None) or []]
            for what, item in named:
                agent, name, mark = ref_of(item, x.mark or case.mark)
                rule, problem = _resolve(by_agent, agent, name)
                if problem:
                    yield self.diag(mark or case.mark, file, f"{what}: {problem}",
                                    hint=_rules_hint(by_agent, agent))
                    continue
                bindings = getattr(item, "bindings", None) or {}
                known = _rule_vars(rule) if rule is not None else set()
                for var in bindings:
                    if var not in known:
                        yield self.diag(mark or case.mark, file,
                                        f"{what}: rule {name!r} binds no variable ${var}"
                                        f"{did_you_mean(str(var), known)}",
                                        hint="its variables: " + ", ".join(sorted(known)))
            yield from self._actions(ctx, rt, case, by_agent)
        for e in expected(rt):
            if e.given is None or e.given.error is not None:
                continue
            names = [e.element.src] + ([e.element.dst] if e.element.kind == "edge" else [])
            for n in names:
                if n not in e.given.nodes:
                    yield self.diag(e.element.mark or e.case.mark, file,
                                    f"{e.state}: the snapshot of case {e.case.name!r} has no node "
                                    f"{n!r}{did_you_mean(n, e.given.nodes)}",
                                    hint="rules never add nodes; its nodes: "
                                         + ", ".join(sorted(e.given.nodes)))

    def _actions(self, ctx: "LintContext", rt: "RuleTests", case: Case,
                 by_agent: dict[str, dict[str, Rule]]) -> Iterator[Diagnostic]:
        cats = catalogs_of(ctx, rt)

        def signature(agent: str | None, name: str) -> Signature | None:
            """The catalog's signature (None: not in the catalog, which C303 reports)."""
            return next((c.actions[name] for c in cats or () if agent in (None, c.agent)
                         and name in c.actions), None)

        called: dict[tuple[str, str], list[set[str]]] = {}  # (agent, action) -> argument names
        for agent, rules in by_agent.items():
            for r in rules.values():
                if r.action is not None:
                    called.setdefault((agent, r.action.name), []).append(set(r.action.args))
        file = str(rt.path)
        wanted = [(a.name, getattr(a, "agent", None), a.args, a.mark or case.mark, "actions")
                  for a in case.expect.actions or []]
        wanted += [(*reversed(action_of(name)), None, case_item_mark(rt, case, "fail", i), "fail")
                   for i, name in enumerate(case.fail)]
        for name, agent, args, mark, what in wanted:
            sig = signature(agent, name)
            if cats is not None and sig is None and (agent is None or agent in by_agent):
                continue  # C303
            if agent is not None and agent not in by_agent:
                yield self.diag(mark, file, f"{what}: no agent {agent!r} in this test"
                                f"{did_you_mean(agent, by_agent)}", hint="its agents: "
                                + ", ".join(by_agent))
                continue
            sigs = [s for (a, n), ss in called.items() if n == name and agent in (None, a) for s in ss]
            if not sigs:
                every = sorted({n for a, n in called if agent in (None, a)})
                yield self.diag(mark, file, f"{what}: no rule of the test's grammars calls {name!r}"
                                f"{did_you_mean(name, every)}",
                                hint="called: " + (", ".join(every) or "no action"))
            elif args is not None and set(args) not in sigs and \
                    (sig is None or set(args) <= set(sig.accepted())):  # else C305
                unique = sorted({tuple(sorted(s)) for s in sigs})
                shown = " or ".join("(" + ", ".join(s) + ")" if s else "no arguments" for s in unique)
                never = f"({', '.join(sorted(map(str, args)))})" if args else "without arguments"
                yield self.diag(mark, file, f"{what}: {name} is called with "
                                f"{'the arguments ' if any(unique) else ''}{shown}, never {never}",
                                hint="an expected action lists all the arguments the rule passes")


def _rules_hint(by_agent: dict[str, dict[str, Rule]], agent: str | None) -> str:
    """The rules a test could name: the named agent's, or every agent's."""
    if agent is not None and agent in by_agent:
        return f"rules of {agent}: " + (", ".join(sorted(by_agent[agent])) or "none")
    if agent is not None:
        return "the agents of this test: " + ", ".join(sorted(by_agent))
    return "; ".join(f"rules of {a}: " + ", ".join(sorted(rs)) for a, rs in by_agent.items())


def _resolve(by_agent: dict[str, dict[str, Rule]], agent: str | None,
             name: str) -> tuple[Rule | None, str]:
    """The rule a test names, or what is wrong with the name (as the test runner sees it)."""
    if agent is not None:
        if agent not in by_agent:
            return None, f"no agent {agent!r} in this test{did_you_mean(agent, by_agent)}"
        own = by_agent[agent]
        if name not in own:
            return None, f"agent {agent!r} has no rule {name!r}{did_you_mean(name, own)}"
        return own[name], ""
    owners = [a for a, own in by_agent.items() if name in own]
    if not owners:
        every = {n for own in by_agent.values() for n in own}
        return None, f"no rule {name!r} in the test's grammars{did_you_mean(name, every)}"
    if len(owners) > 1:
        return None, (f"rule {name!r} is a rule of several agents ({', '.join(owners)}): "
                      "name it " + " or ".join(f"{a}.{name}" for a in owners))
    return by_agent[owners[0]][name], ""
