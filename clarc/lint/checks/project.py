"""Checks across agents: who writes what, and what can ever be enabled."""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterator

from clarc.grammar.model import Rule
from clarc.lint.checks.base import Check
from clarc.lint.checks.walk import node_types
from clarc.lint.diagnostics import WARNING, Diagnostic
from clarc.rete.scripts import Scripts

if TYPE_CHECKING:
    from clarc.lint.project import LintContext


def writes(rule: Rule, kinds: tuple[str, ...] = ("set_edge", "delete_edge")
           ) -> list[tuple[str, str, str, object]]:
    """(label, src type, dst type, element) for every edge the rule sets (or deletes)."""
    types = node_types(rule)
    s = Scripts.of(rule)
    out = []
    for script in (s.start, s.end, s.fail or (), s.cancel or ()):
        for edit in script:
            if edit.kind in kinds:
                out.append((edit.label, types.get(edit.src) or "*", types.get(edit.dst) or "*",
                            edit.element))
    return out


class WriteConflict(Check):
    """Two agents whose rules write the same label between the same types.

    CORTEX agents must not disturb each other's course of action: a label
    between two kinds of node should have one writer. (Writing is adding or
    removing an edge in a rule's states.)

    Passing::

        # speech.yaml writes robot -is-> status; panel.yaml writes device -shows-> test_part

    Failing::

        # speech.yaml and panel.yaml both write robot -is-> status
    """

    code, name, severity, scope = "C401", "write-conflict", WARNING, "project"

    def check_project(self, ctx: "LintContext") -> Iterator[Diagnostic]:
        writers: dict[tuple[str, str, str], list[tuple[str, Rule]]] = {}
        for gf in ctx.project_grammars:
            if gf.grammar is None:
                continue
            for rule in gf.grammar.rules:
                for label, st, dt, _ in writes(rule):
                    lst = writers.setdefault((label, st, dt), [])
                    if all(r is not rule for _, r in lst):
                        lst.append((gf.grammar.agent, rule))
        for gf in ctx.grammars:  # report at the linted files only
            if gf.grammar is None:
                continue
            for rule in gf.grammar.rules:
                done: set[tuple[str, str, str]] = set()
                for label, st, dt, el in writes(rule):
                    key = (label, st, dt)
                    others = [(a, r) for a, r in writers.get(key, []) if a != gf.grammar.agent]
                    if not others or key in done:
                        continue
                    done.add(key)
                    agent, other = others[0]
                    where = f"{other.mark.file}:{other.mark.line}" if other.mark else "?"
                    yield self.diag(getattr(el, "mark", None) or rule.mark, str(gf.path),
                                    f"agents {gf.grammar.agent!r} (rule {rule.name!r}) and {agent!r} "
                                    f"(rule {other.name!r}, {where}) both write '{label}' from "
                                    f"{st} to {dt}",
                                    hint="give the label one writer, or use another label")


class NeverEnabled(Check):
    """A rule that can never be enabled: its pattern needs a label that no rule
    of any agent writes and no snapshot of the project holds.

    Passing::

        # speech.yaml needs person -waiting-> answer; another rule writes it

    Failing::

        before: ["person -wating-> answer"]     # nothing ever writes 'wating'
    """

    code, name, severity, scope = "C402", "never-enabled", WARNING, "project"

    def check_project(self, ctx: "LintContext") -> Iterator[Diagnostic]:
        produced = set(ctx.snapshot_labels)
        for gf in ctx.project_grammars:
            if gf.grammar is None:
                continue
            for rule in gf.grammar.rules:
                produced |= {label for label, _, _, _ in writes(rule, ("set_edge",))}
        for gf in ctx.grammars:
            if gf.grammar is None:
                continue
            for rule in gf.grammar.rules:
                needed = list(rule.match.edges) + [e for e in rule.before.edges() if not e.negated]
                reported: set[str] = set()
                for e in needed:
                    if e.label not in produced and e.label not in reported:
                        reported.add(e.label)
                        yield self.diag(e.mark, str(gf.path),
                                        f"rule {rule.name!r} can never be enabled: nothing writes "
                                        f"'{e.label}' (no rule of any agent, no snapshot)",
                                        hint="check the label's spelling, or add the rule that "
                                             "writes it")
