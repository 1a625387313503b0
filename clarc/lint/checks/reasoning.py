"""Checks that reason about what a rule needs and does: rules that can never
fire, scripts that fail when they run, waits that keep starting over."""

from __future__ import annotations

from dataclasses import replace
from typing import Iterator

from clarc.dsr import Ontology, values
from clarc.grammar.durations import format_duration
from clarc.grammar.model import Const, EdgePattern, Rule
from clarc.lint.checks.base import Check, file_line
from clarc.lint.checks.guard_logic import contradiction, describe, pattern_fact
from clarc.lint.checks.patterns import (absent_for_sure, attr_pattern, binding_sites, edge_negations,
                                        find_mark, guard_mark, implied, required_edges, required_node_attrs)
from clarc.lint.checks.project import endpoint, overlap
from clarc.lint.checks.walk import full_state, node_types
from clarc.lint.diagnostics import WARNING, Diagnostic
from clarc.lint.project import GrammarFile, LintContext
from clarc.rete.compiler import bound_attr_vars
from clarc.rete.scripts import Edit, Scripts


class ImpossibleGuard(Check):
    """A ``where:`` guard that no values satisfy: the rule can never fire.

    Comparisons, ranges, equalities and ``in`` over one variable, attribute
    or expression are reasoned about through ``and``, ``or`` and ``not``, with
    the constant attributes the rule's ``match.nodes`` require. Only a
    certain contradiction is reported (a value of another type, NaN or a
    float between two integers counts as a way out).

    Passing::

        where: "$person.distance > 1 and $person.distance < 2"
        where: "$answer == 'yes' or $answer == 'no'"

    Failing::

        where: "$person.distance > 2 and $person.distance < 1"    # no number is both
        where: "$answer == 'yes' and $answer == 'no'"
        where: "$n >= 3 and $n <= 2"
        where: "$kind in ['a', 'b'] and $kind == 'c'"
        # part: {type: test_part, attrs: {kind: question}}
        where: "$part.kind == 'answer'"                           # the pattern says 'question'
    """

    code, name = "C106", "impossible-guard"

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        if gf.grammar is None:
            return
        for rule in gf.grammar.rules:
            guard = rule.match.where
            if guard is None:
                continue
            used = guard.attr_refs
            facts = [pattern_fact(v, k, t.value, f"the pattern's {v} {{{k}: {t.value!r}}}")
                     for v, attrs in required_node_attrs(rule).items()
                     for k, t in attrs.items() if isinstance(t, Const) and (v, k) in used]
            found = contradiction(guard, facts)
            if found is None:
                continue
            if len(found.cores) == 1:
                core = found.cores[0]
                culprit = next((x for x in reversed(core) if x.start is not None), None)
                mark = guard_mark(rule, culprit.start if culprit and culprit.start is not None else 0)
                reason = describe(core)
            else:
                mark = guard_mark(rule, 0)
                reason = "no alternative can hold (" + "; ".join(describe(c) for c in found.cores[:3]) \
                    + ("; ..." if len(found.cores) > 3 else "") + ")"
            yield self.diag(mark or rule.mark, str(gf.path),
                            f"guard of rule {rule.name!r} can never hold: {reason}",
                            hint="as written the rule never fires: check the bounds, the constants "
                                 "and 'and' against 'or'")


class ImpossiblePattern(Check):
    """A negation that the rule's own pattern contradicts: the rule can never fire.

    A ``match.not`` entry, or a ``!`` edge of ``before``, that forbids what
    ``match`` or ``before`` requires (the same edge, with attributes the
    required one certainly has), or a ``!node {attrs}`` of ``before`` that
    its node pattern requires. (Two labels of one exclusive group required at
    once are C205.)

    Passing::

        match:
          nodes: {robot: robot, person: person}
          not: ["robot -is_with-> person"]
        before: ["robot -lost-> person"]

    Failing::

        match:
          nodes: {robot: robot, person: person}
          not: ["robot -lost-> person"]          # and before requires it
        before: ["robot -lost-> person"]
    """

    code, name = "C307", "impossible-pattern"

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        if gf.grammar is None:
            return
        for rule in gf.grammar.rules:
            required = required_edges(rule)
            bound = bound_attr_vars(rule)
            for neg in edge_negations(rule):
                found = implied(neg, required, bound)
                if found is None:
                    continue
                what = "match.not" if neg.where == "match.not" else "'!' in before"
                shown = " and ".join(f"'{replace(e, negated=False)}'" for e in neg.edges)
                needs = " and ".join(f"'{p}' ({_where(rule, p)}, line {p.mark.line if p.mark else '?'})"
                                     for p in found)
                yield self.diag(neg.mark or rule.mark, str(gf.path),
                                f"rule {rule.name!r} can never fire: {what} forbids {shown}, and "
                                f"its pattern requires {needs}",
                                hint="a rule cannot require an edge and its absence: drop one of them")
            yield from self._node_attrs(rule, str(gf.path))

    def _node_attrs(self, rule: Rule, file: str) -> Iterator[Diagnostic]:
        attrs = required_node_attrs(rule)
        for el in rule.before.elements:
            if isinstance(el, EdgePattern) or not el.negated or not el.attrs:
                continue
            have = attrs.get(el.var, {})
            if all(isinstance(t, Const) and isinstance(have.get(k), Const)
                   and values.equal(have[k].value, t.value) for k, t in el.attrs.items()):
                yield self.diag(el.mark or rule.mark, file,
                                f"rule {rule.name!r} can never fire: '!{el}' in before forbids "
                                f"attributes that the pattern of ${el.var} requires",
                                hint="a rule cannot require a value and its absence: drop one of them")


def _where(rule: Rule, e: EdgePattern) -> str:
    return "before" if any(el is e for el in rule.before.elements) else "match.edges"


# Each script of a rule: (the state it starts from, the state it makes); the first script
# makes 'during' when the rule has an action.
_STATES: dict[str, tuple[str, str]] = {"start": ("before", "after"), "end": ("during", "after"),
                                       "fail": ("during", "on_fail"), "cancel": ("during", "on_cancel")}


class DoubleDelete(Check):
    """A ``!`` element deleting an edge that the same state already removes.

    An edge of the previous state that a state leaves out is removed; a
    ``!`` of that edge in the same state deletes it a second time, and the
    rule fails each time it fires ("no edge ...").

    Passing::

        before: ["robot -lost-> person"]
        after:  ["robot -is_with-> person"]        # lost is removed: it is left out

    Failing::

        before: ["robot -lost-> person"]
        after:  ["!robot -lost-> person", "robot -is_with-> person"]
    """

    code, name = "C308", "double-delete"

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        if gf.grammar is None:
            return
        for rule in gf.grammar.rules:
            scripts = Scripts.of(rule)
            for which, edits in (("start", scripts.start), ("end", scripts.end),
                                 ("fail", scripts.fail or ()), ("cancel", scripts.cancel or ())):
                prev, state = _STATES[which]
                if which == "start" and rule.action is not None:
                    state = "during"
                if prev == "during" and rule.during is None:
                    prev = "before"
                deletes = [e for e in edits if e.kind == "delete_edge"]
                keys = [(e.src, e.dst, e.label) for e in deletes]
                for e in deletes:
                    el = e.element
                    if keys.count((e.src, e.dst, e.label)) > 1 and getattr(el, "negated", False):
                        yield self.diag(el.mark or rule.mark, str(gf.path),
                                        f"'{el}' in {state} of rule {rule.name!r} deletes "
                                        f"'{e.src} -{e.label}-> {e.dst}' a second time: {prev} "
                                        f"lists it and {state} leaves it out, which removes it; "
                                        "the rule fails when it fires",
                                        hint=f"remove '{el}': what {prev} lists and {state} "
                                             "leaves out is removed")


class TimerRestarts(Check):
    """A ``for:`` rule whose pattern binds a value that other rules change.

    A match is its nodes, edges *and the values it binds*: when a bound value
    changes, the old match ends and a new one begins, and the ``for:`` wait
    starts over. A rule that binds the current question's text waits longer
    than its duration, and never fires if the text changes faster. A rule
    that only adds the edge changes no value: one whose state before the write
    holds another label of the edge's exclusive group (``person -waiting->
    answer`` before ``person -got-> answer {value: ...}``), or forbids the edge.

    Passing::

        match:
          nodes: {person: person, test: test, part: test_part}
          edges: ["test -is_in-> part"]
        before: ["person -waiting-> answer"]
        for: 10s

    Failing::

        match:
          nodes: {person: person, test: test, part: test_part}
          edges: ["test -is_in-> part {text: $text}"]     # PELEA writes a new text
        before: ["person -waiting-> answer"]
        for: 10s
    """

    code, name, severity = "C309", "timer-restarts", WARNING

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        if gf.grammar is None or not any(r.for_ is not None for r in gf.grammar.rules):
            return
        writers = [(g.grammar.agent, r, edit) for g in ctx.project_grammars if g.grammar is not None
                   for r in g.grammar.rules for which, s in _scripts(r) for edit in s
                   if edit.kind == "set_node"
                   or (edit.kind == "set_edge" and not _adds(ctx.ontology, r, which, edit))]
        for rule in gf.grammar.rules:
            if rule.for_ is None:
                continue
            for var, key, where, mark in binding_sites(rule):
                hit = next(((agent, other) for agent, other, edit in writers
                            if other is not rule and _writes(rule, where, key, other, edit)), None)
                if hit is None:
                    continue
                agent, other = hit
                at = file_line(other.mark)
                whose = f"'{where}'" if isinstance(where, EdgePattern) else f"node ${where}"
                fix = f"do not bind it: leave '{key}: ${var}' out of {whose}"
                if not isinstance(where, EdgePattern):
                    fix += f" (test ${where}.{key} in 'where' instead: that does not restart the wait)"
                yield self.diag(find_mark(mark, attr_pattern(key, var)), str(gf.path),
                                f"rule {rule.name!r} waits {format_duration(rule.for_)} but binds "
                                f"${var} to the '{key}' of {whose}, which rule {other.name!r} of agent "
                                f"{agent!r} ({at}) changes: each change starts the wait over",
                                hint=fix)


def _scripts(rule: Rule) -> list[tuple[str, tuple[Edit, ...]]]:
    s = Scripts.of(rule)
    return [("start", s.start), ("end", s.end), ("fail", s.fail or ()), ("cancel", s.cancel or ())]


def _adds(onto: Ontology | None, rule: Rule, which: str, edit: Edit) -> bool:
    """Whether the edge a ``set_edge`` edit writes certainly does not exist when the script
    runs, so that the edit adds it (a new match begins) and changes no value a match bound.

    Certain only when the state the script starts from (before for the first script, else
    during; the match context in both) requires, between the same two nodes, another label
    of an exclusive group of the written label, or (for the first script, which runs while
    the pattern holds) forbids the edge whatever its attributes. An edge the state merely
    does not mention may be there, and the edit would update it.
    """
    prev = "before" if which == "start" or rule.during is None else "during"
    held = full_state(rule, prev)
    key = (edit.src, edit.dst, edit.label)
    if any(e.key == key for e in held):
        return False
    if which == "start" and key in absent_for_sure(rule):
        return True
    if onto is None:
        return False
    types = node_types(rule)
    src_t, dst_t = types.get(edit.src), types.get(edit.dst)
    for group in onto.exclusive:
        if edit.label not in group.labels:
            continue
        if group.between is not None and (src_t is None or dst_t is None
                                          or not group.applies(src_t, dst_t)):
            continue
        if any(e.src == edit.src and e.dst == edit.dst and e.label in group.labels for e in held):
            return True
    return False


def _writes(rule: Rule, where: EdgePattern | str, key: str, other: Rule, edit: Edit) -> bool:
    """Whether ``edit`` of rule ``other`` may change attribute ``key`` of the rule's element."""
    if key not in dict(edit.attrs):
        return False
    if isinstance(where, EdgePattern):
        return (edit.kind == "set_edge" and edit.label == where.label
                and overlap(endpoint(rule, where.src), endpoint(other, edit.src))
                and overlap(endpoint(rule, where.dst), endpoint(other, edit.dst)))
    return edit.kind == "set_node" and overlap(endpoint(rule, where), endpoint(other, edit.src))
