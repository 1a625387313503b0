"""What a rule's patterns require, forbid and bind, and where each is written.

Helpers of the checks that reason about rules (:mod:`clarc.lint.checks.reasoning`,
:mod:`clarc.lint.checks.rules`): the positive pattern as the matcher compiles
it (``match`` with the positive elements of ``before`` over it), the
negations, the attribute variables it binds, and positions inside a line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

from clarc.dsr import values
from clarc.dsr.source import Mark
from clarc.grammar.expr import Attr, Expr, Op
from clarc.grammar.expr.tree import walk
from clarc.grammar.model import Const, EdgePattern, NodeAttrs, Rule, Term, Var
from clarc.lint.scalars import value_mark


def required_edges(rule: Rule) -> dict[tuple[str, str, str], EdgePattern]:
    """The edges the rule needs, by key: ``match.edges``, overridden by ``before``'s."""
    out = {e.key: e for e in rule.match.edges}
    for el in rule.before.elements:
        if isinstance(el, EdgePattern) and not el.negated:
            out[el.key] = el
    return out


def required_node_attrs(rule: Rule) -> dict[str, dict[str, Term]]:
    """Node variable -> the attribute terms its pattern needs (``before``'s over ``match``'s)."""
    out = {v: dict(p.attrs) for v, p in rule.match.nodes.items()}
    for el in rule.before.elements:
        if isinstance(el, NodeAttrs) and not el.negated:
            out.setdefault(el.var, {}).update(el.attrs)
    return out


@dataclass(frozen=True)
class Negation:
    """Edges that must not all be present: a ``match.not`` entry or a ``!`` edge of ``before``."""

    edges: tuple[EdgePattern, ...]
    where: str  # "match.not" or "before"
    mark: Mark | None
    simple: bool  # one edge, matched by a negative node (an unbound variable needs the attribute)


def edge_negations(rule: Rule) -> Iterator[Negation]:
    """The negations without local nodes or a guard (those that only name edges)."""
    for np_ in rule.match.nots:
        if not np_.nodes and np_.where is None and np_.edges:
            yield Negation(np_.edges, "match.not", np_.edges[0].mark or np_.mark, len(np_.edges) == 1)
    for el in rule.before.elements:
        if isinstance(el, EdgePattern) and el.negated:
            yield Negation((el,), "before", el.mark, True)


def implied(neg: Negation, required: dict[tuple[str, str, str], EdgePattern],
            bound: set[str]) -> list[EdgePattern] | None:
    """The required edges that certainly match every edge of ``neg`` (None: some may not)."""
    uses: dict[str, list[Term | None]] = {}
    found = []
    for n in neg.edges:
        p = required.get(n.key)
        if p is None:
            return None
        for k, t in n.attrs.items():
            have = p.attrs.get(k)
            if isinstance(t, Const):
                if not (isinstance(have, Const) and values.equal(have.value, t.value)):
                    return None
            elif isinstance(t, Var) and t.name in bound:
                if have != t:  # the same variable at the same attribute: the same value
                    return None
            elif isinstance(t, Var):
                uses.setdefault(t.name, []).append(have)
            else:
                return None
        found.append(p)
    for var, terms in uses.items():
        if neg.simple:
            # '!a -l-> b {k: $new}' needs the attribute: only a constant guarantees it exists.
            if not all(isinstance(t, Const) for t in terms):
                return None
            if any(not values.equal(t.value, terms[0].value) for t in terms[1:]):  # type: ignore[union-attr]
                return None  # a local variable used twice meets equal values (the matcher unifies them)
        elif len(terms) > 1 and (terms[0] is None or any(t != terms[0] for t in terms)):
            return None  # a local variable used twice must meet equal values
    return found


def absent_for_sure(rule: Rule) -> dict[tuple[str, str, str], Negation]:
    """Edges the rule's pattern forbids whatever their attributes (its firing needs them absent)."""
    out = {}
    for neg in edge_negations(rule):
        if len(neg.edges) == 1 and not neg.edges[0].attrs:
            out[neg.edges[0].key] = neg
    return out


def binding_sites(rule: Rule) -> Iterator[tuple[str, str, EdgePattern | str, Mark | None]]:
    """(variable, attribute, edge or node variable, mark) for each attribute variable that the
    positive pattern binds at one place only (a pure binding, not a join)."""
    sites: list[tuple[str, str, EdgePattern | str, Mark | None]] = []
    for v, p in rule.match.nodes.items():
        sites += [(t.name, k, v, p.mark) for k, t in p.attrs.items() if isinstance(t, Var)]
    elements = [*rule.match.edges, *(el for el in rule.before.elements if not el.negated)]
    for el in elements:
        where: EdgePattern | str = el if isinstance(el, EdgePattern) else el.var
        sites += [(t.name, k, where, el.mark) for k, t in el.attrs.items() if isinstance(t, Var)]
    count: dict[str, int] = {}
    for var, *_ in sites:
        count[var] = count.get(var, 0) + 1
    node_vars = set(rule.match.nodes)
    for site in sites:
        if count[site[0]] == 1 and site[0] not in node_vars:
            yield site


def find_mark(mark: Mark | None, pattern: str, lines_ahead: int = 12) -> Mark | None:
    """Where the regular expression ``pattern`` first matches at or after ``mark`` in its
    file (within a few lines); ``mark`` itself when it is not found."""
    if mark is None:
        return None
    try:
        text = Path(mark.file).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError):
        return mark
    rx = re.compile(pattern)
    for i in range(mark.line - 1, min(len(text), mark.line - 1 + lines_ahead)):
        start = mark.column - 1 if i == mark.line - 1 else 0
        m = rx.search(text[i], start)
        if m is not None:
            return Mark(mark.file, i + 1, m.start() + 1)
    return mark


def attr_pattern(key: str, var: str) -> str:
    """The regular expression of ``key: $var`` in a pattern."""
    return rf"\b{re.escape(key)}\s*:\s*['\"]?\${re.escape(var)}\b"


def guard_mark(rule: Rule, offset: int) -> Mark | None:
    """Where offset ``offset`` of the rule's ``where`` text (as the guard parser counts) is
    written in its file, whatever the scalar's style (see :mod:`clarc.lint.scalars`)."""
    wm, guard = rule.match.where_mark, rule.match.where
    if wm is None or guard is None:
        return rule.mark
    return value_mark(wm, guard.text, offset)


def attr_ref_offsets(guard: Expr) -> dict[tuple[str, str], int]:
    """The offset of the first ``$variable.attribute`` of each pair in the guard's text."""
    out: dict[tuple[str, str], int] = {}
    for node in sorted((n for n in walk(guard.root) if isinstance(n, Attr)), key=lambda n: n.start):
        out.setdefault((node.var, node.attr), node.start)
    return out


def problem_offset(guard: Expr, problem: str) -> int:
    """The offset of the part of the guard a type problem of :meth:`Expr.infer_type` quotes
    (``"'$text > 3': ..."``); 0 when it quotes none."""
    for node in sorted((n for n in walk(guard.root) if isinstance(n, Op)), key=lambda n: n.start):
        if problem.startswith(f"{guard.text[node.start:node.end]!r}: "):
            return node.start
    return 0
