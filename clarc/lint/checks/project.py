"""Checks across agents: who writes what, and what can ever be enabled."""

from __future__ import annotations

from typing import Iterator

from clarc.grammar.model import Const, Rule
from clarc.lint.checks.base import Check, file_line
from clarc.lint.diagnostics import WARNING, Diagnostic
from clarc.rete.scripts import Scripts

from clarc.lint.project import LintContext


def endpoint(rule: Rule, var: str) -> str:
    """A node variable as ``type``, with ``:name`` and ``{k=v}`` when the pattern fixes them."""
    p = rule.match.nodes.get(var)
    if p is None:
        return "*"
    text = p.type or "*"
    if p.name:
        text += f":{p.name}"
    consts = sorted((k, t.value) for k, t in p.attrs.items() if isinstance(t, Const))
    if consts:
        text += "{" + ",".join(f"{k}={v}" for k, v in consts) + "}"
    return text


def _parts(e: str) -> tuple[str, str, dict[str, str]]:
    head, _, attrs = e.partition("{")
    t, _, name = head.partition(":")
    pairs = dict(kv.split("=", 1) for kv in attrs.rstrip("}").split(",") if "=" in kv)
    return t, name, pairs


def overlap(a: str, b: str) -> bool:
    """Whether two endpoints can be the same node."""
    ta, na, aa = _parts(a)
    tb, nb, ab = _parts(b)
    return ((ta == tb or "*" in (ta, tb)) and (not na or not nb or na == nb)
            and all(ab[k] == v for k, v in aa.items() if k in ab))


def writes(rule: Rule, kinds: tuple[str, ...] = ("set_edge", "delete_edge")
           ) -> list[tuple[str, str, str, object]]:
    """(label, src, dst, element) for every edge the rule sets (or deletes).

    ``src`` and ``dst`` are the endpoints' types, with the node's name when
    the pattern fixes it (``status:speaking``).
    """
    s = Scripts.of(rule)
    out = []
    for script in (s.start, s.end, s.fail or (), s.cancel or ()):
        for edit in script:
            if edit.kind in kinds:
                out.append((edit.label, endpoint(rule, edit.src), endpoint(rule, edit.dst),
                            edit.element))
    return out


class WriteConflict(Check):
    """Two agents whose rules write the same label between the same types.

    CORTEX agents must not disturb each other's course of action: a label
    between two kinds of node should have one writer. (Writing is adding an
    edge in a rule's states; removing a token another agent wrote is
    consuming it, the producer/consumer pattern, and is not a conflict.)

    Passing::

        # speech.yaml writes robot -is-> status; panel.yaml writes device -shows-> test_part

    Failing::

        # speech.yaml and panel.yaml both write robot -is-> status
    """

    code, name, severity, scope = "C401", "write-conflict", WARNING, "project"

    def check_project(self, ctx: "LintContext") -> Iterator[Diagnostic]:
        writers: list[tuple[str, str, str, str, Rule]] = []  # label, src, dst, agent, rule
        for gf in ctx.project_grammars:
            if gf.grammar is None:
                continue
            for rule in gf.grammar.rules:
                for label, st, dt, _ in writes(rule, ("set_edge",)):
                    writers.append((label, st, dt, gf.grammar.agent, rule))
        for gf in ctx.grammars:  # report at the linted files only
            if gf.grammar is None:
                continue
            for rule in gf.grammar.rules:
                done: set[tuple[str, str, str]] = set()
                for label, st, dt, el in writes(rule, ("set_edge",)):
                    key = (label, st, dt)
                    others = [(a, r) for lb, s2, d2, a, r in writers
                              if lb == label and a != gf.grammar.agent and overlap(st, s2)
                              and overlap(dt, d2)]
                    if not others or key in done:
                        continue
                    done.add(key)
                    agent, other = others[0]
                    at = file_line(other.mark)
                    yield self.diag(getattr(el, "mark", None) or rule.mark, str(gf.path),
                                    f"agents {gf.grammar.agent!r} (rule {rule.name!r}) and {agent!r} "
                                    f"(rule {other.name!r}, {at}) both write '{label}' from "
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
