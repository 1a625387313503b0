"""Checks of what a rule's states change: nothing at all, or its own pattern again."""

from __future__ import annotations

from collections import Counter
from typing import Iterator

from clarc.dsr import values
from clarc.grammar.model import Const, EdgePattern, NodeAttrs, Rule, State, Var
from clarc.lint.checks.base import Check
from clarc.lint.checks.patterns import absent_for_sure, required_edges, required_node_attrs
from clarc.lint.checks.walk import full_state
from clarc.lint.diagnostics import WARNING, Diagnostic
from clarc.lint.project import GrammarFile, LintContext
from clarc.rete.scripts import Edit, Scripts


class NoChange(Check):
    """A rule without an action whose states change nothing, or a ``!`` element
    that deletes an edge the rule's pattern already requires to be absent.

    Passing::

        before: ["person -waiting-> answer"]
        after:  ["person -none-> answer"]

    Failing::

        before: ["person -waiting-> answer"]
        after:  ["person -waiting-> answer"]     # fires, and nothing happens

        match: {nodes: {robot: robot, person: person}, not: ["robot -is_with-> person"]}
        before: ["robot -lost-> person"]
        after: ["!robot -is_with-> person", "robot -lost-> person", "person {visible: false}"]
                                                 # is_with is absent whenever the rule fires
    """

    code, name, severity = "C301", "no-change", WARNING

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        if gf.grammar is None:
            return
        for rule in gf.grammar.rules:
            if rule.action is None and not Scripts.of(rule).start:
                yield self.diag(rule.mark, str(gf.path),
                                f"rule {rule.name!r} changes nothing (no action, and its after-state "
                                "equals its before-state)",
                                hint="write the after-state the rule should publish")
            # The first script runs as the rule fires, while its pattern holds.
            state = "during" if rule.action is not None else "after"
            st = getattr(rule, state)
            absent = absent_for_sure(rule)
            for el in st.elements if st is not None else ():
                if isinstance(el, EdgePattern) and el.negated and el.key in absent:
                    neg = absent[el.key]
                    where = "match.not" if neg.where == "match.not" else "'!' in before"
                    yield self.diag(el.mark or rule.mark, str(gf.path),
                                    f"'{el}' in {state} of rule {rule.name!r} changes nothing: the "
                                    f"rule fires only while that edge is absent ({where} requires it)",
                                    hint=f"remove '{el}' from {state}")


class SelfReenabling(Check):
    """A rule whose after-state enables it again.

    If the after-state still satisfies the rule's pattern, but as a *new*
    match (an element was removed during the action and comes back, or a
    value the pattern binds changes), the rule fires again, and again. A
    ``where`` guard stops it only if it reads something the rule changes.

    Passing::

        before: ["robot -is_not-> speaking"]
        during: ["robot -is-> speaking"]
        after:  ["robot -finish-> speaking"]

    Failing::

        before: ["robot -is_not-> speaking"]
        during: ["robot -is-> speaking"]
        after:  ["robot -is_not-> speaking"]      # back to the start: fires again

        match: {nodes: {item: {type: item, attrs: {tries: $n}}}}
        action: wait(seconds=$n)
        after: ["item {tries: 3}"]               # a new $n: a new match, fires again
    """

    code, name, severity = "C302", "self-reenabling", WARNING

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        if gf.grammar is None:
            return
        for rule in gf.grammar.rules:
            reason = _reenables(rule)
            if reason:
                yield self.diag(rule.mark, str(gf.path),
                                f"rule {rule.name!r} re-enables itself: its after-state matches its "
                                f"pattern again, as a new match ({reason})",
                                hint="change the after-state, or add a 'where' guard on what it changes")


def _reenables(rule: Rule) -> str:
    """Why the rule's final state is a new match of its own pattern ('' if it may not be)."""
    if rule.on is not None:
        return ""
    final_name = "after" if rule.after is not None else ("during" if rule.during else "before")
    final = {e.key for e in full_state(rule, final_name)}
    required = required_edges(rule)
    mid = {e.key for e in full_state(rule, "during")} if rule.during is not None else set(required)
    sites = Counter(var for var, _ in _all_sites(rule))
    rebound: set[str] = set()
    for key, e in required.items():
        if key not in final:
            return ""
        for a, t in e.attrs.items():
            ok = _same_or_new(t, _final_edge_term(rule, key, a, t, key in mid), sites)
            if ok is None:
                return ""
            rebound |= ok
    node_sets = _node_sets(rule)
    for var, attrs in required_node_attrs(rule).items():
        for a, t in attrs.items():
            ok = _same_or_new(t, node_sets.get((var, a), t), sites)
            if ok is None:
                return ""
            rebound |= ok
    written = {edit.label for script in _scripts(rule) for edit in script if edit.kind == "set_edge"}
    changed_nodes = {v for v, _ in node_sets}
    for el in rule.before.elements:
        if el.negated and (el.key in final if isinstance(el, EdgePattern) else el.var in changed_nodes):
            return ""
    for np_ in rule.match.nots:
        uses = set(np_.where.variables) if np_.where is not None else set()
        uses |= {t.name for e in np_.edges for t in e.attrs.values() if isinstance(t, Var)}
        if any(e.label in written for e in np_.edges) or uses & (rebound | changed_nodes):
            return ""
    guard = rule.match.where
    if guard is not None and set(guard.variables) & (rebound | changed_nodes):
        return ""
    gone = [f"'{required[k]}'" for k in required if k not in mid]
    if gone:
        return f"{', '.join(gone)} is removed during the action and comes back"
    if rebound:
        return ", ".join(f"${v}" for v in sorted(rebound)) + " gets a new value"
    return ""


_ABSENT = object()  # an attribute an edge added anew does not have


def _listed(state: State | None, key: tuple[str, str, str]) -> EdgePattern | None:
    for el in state.elements if state is not None else ():
        if isinstance(el, EdgePattern) and not el.negated and el.key == key:
            return el
    return None


def _final_edge_term(rule: Rule, key: tuple[str, str, str], attr: str, term: object,
                     kept: bool) -> object:
    """The term attribute ``attr`` of a required edge holds after the rule's scripts, as
    :mod:`clarc.rete.scripts` computes them (``term``: the pattern's, when untouched)."""
    if rule.action is None:
        el = _listed(rule.after, key)
        return el.attrs.get(attr, term) if el is not None else term
    now = term if kept else _ABSENT
    el = _listed(rule.during, key)
    if el is not None and attr in el.attrs:
        now = el.attrs[attr]
    if rule.after is None:  # no after-state: what during left
        return now
    el = _listed(rule.after, key)
    if el is not None:
        return el.attrs.get(attr, now)
    context = next((e for e in rule.match.edges if e.key == key), None)
    if context is not None and attr in context.attrs:  # after reverts the context's attributes
        return context.attrs[attr]
    return now


def _same_or_new(pattern: object, now: object, sites: Counter[str]) -> set[str] | None:
    """How a pattern term fares against the term the rule leaves there: set() the same value,
    {var} a new value of a variable the pattern binds there alone, None: maybe no match."""
    if now is _ABSENT:
        return None
    if isinstance(pattern, Const):
        return set() if isinstance(now, Const) and values.equal(now.value, pattern.value) else None
    if isinstance(pattern, Var):
        if now == pattern:
            return set()
        return {pattern.name} if sites[pattern.name] == 1 else None
    return None


def _all_sites(rule: Rule) -> Iterator[tuple[str, str]]:
    """(variable, attribute) for each attribute variable of the positive pattern."""
    for p in rule.match.nodes.values():
        yield from ((t.name, k) for k, t in p.attrs.items() if isinstance(t, Var))
    for el in [*rule.match.edges, *(el for el in rule.before.elements if not el.negated)]:
        yield from ((t.name, k) for k, t in el.attrs.items() if isinstance(t, Var))


def _node_sets(rule: Rule) -> dict[tuple[str, str], object]:
    """(node variable, attribute) -> the term the rule's states leave it with."""
    out: dict[tuple[str, str], object] = {}
    for name in ("during", "after"):
        st = getattr(rule, name)
        for el in st.elements if st is not None else ():
            if isinstance(el, NodeAttrs) and not el.negated:
                out.update({(el.var, k): t for k, t in el.attrs.items()})
    return out


def _scripts(rule: Rule) -> list[tuple[Edit, ...]]:
    s = Scripts.of(rule)
    return [s.start, s.end]
