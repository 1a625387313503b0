"""Checks of a rule's logic: variables, guards, what it changes, what it calls."""

from __future__ import annotations

from collections import Counter
from typing import Iterator

from clarc.agents.catalog import catalog_for
from clarc.dsr import values
from clarc.dsr.errors import excerpt
from clarc.dsr.ontology import did_you_mean
from clarc.dsr.source import Mark, PosDict, load_yaml
from clarc.errors import SourceError
from clarc.grammar.model import Const, EdgePattern, NodeAttrs, Ref, Rule, Var
from clarc.lint.checks.base import Check
from clarc.lint.checks.walk import STATES, full_state, node_types
from clarc.lint.diagnostics import WARNING, Diagnostic
from clarc.lint.project import GrammarFile, LintContext
from clarc.rete.scripts import Scripts


def _term_uses(rule: Rule) -> Counter[str]:
    """How often each variable appears in attribute positions, guards and calls."""
    uses: Counter[str] = Counter()

    def term(t: object) -> None:
        if isinstance(t, Var):
            uses[t.name] += 1
        elif isinstance(t, Ref):
            uses[t.var] += 1

    for p in rule.match.nodes.values():
        for t in p.attrs.values():
            term(t)
    for e in rule.match.edges:
        for t in e.attrs.values():
            term(t)
    for np_ in rule.match.nots:
        for e in np_.edges:
            for t in e.attrs.values():
                term(t)
        if np_.where is not None:
            uses.update(np_.where.variables)
    for name in STATES:
        st = getattr(rule, name)
        for el in st.elements if st is not None else ():
            for t in el.attrs.values():
                term(t)
    if rule.match.where is not None:
        uses.update(rule.match.where.variables)
    if rule.action is not None:
        for e in rule.action.args.values():
            uses.update(e.variables)
    if rule.on is not None:
        for t in rule.on.args.values():
            term(t)
    return uses


class UnusedVariable(Check):
    """An attribute variable bound once and never used.

    A variable in an attribute position binds a value; if nothing else uses
    it (a guard, a state, an action argument, another pattern), it is
    probably a typo. Start its name with ``_`` to say it is on purpose.

    Passing::

        edges: ["test -is_in-> part {text: $text}"]
        action: say(text=$text)

    Failing::

        edges: ["test -is_in-> part {text: $text}"]
        action: say(text='hello')           # $text is never used
    """

    code, name, severity = "C102", "unused-variable", WARNING

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        if gf.grammar is None:
            return
        for rule in gf.grammar.rules:
            uses = _term_uses(rule)
            node_vars = set(node_types(rule))
            for var, n in uses.items():
                if n == 1 and var not in node_vars and not var.startswith("_") and \
                        (rule.action is None or var != rule.action.result):
                    yield self.diag(_mark_of_var(rule, var), str(gf.path),
                                    f"variable ${var} of rule {rule.name!r} is bound but never used",
                                    hint=f"use it, remove it, or call it $_{var}")
            yield from self._unused_nodes(rule, uses, str(gf.path))
            if rule.action is not None and rule.action.result and uses[rule.action.result] == 0:
                yield self.diag(rule.action.mark, str(gf.path),
                                f"the result ${rule.action.result} of {rule.action.name} is never used",
                                hint="use it in 'after', or drop '-> $...'")


    def _unused_nodes(self, rule: Rule, uses: Counter[str], file: str) -> Iterator[Diagnostic]:
        """Node variables no edge, state, guard or call mentions: a cross product."""
        mentioned = set(uses)
        for e in rule.match.edges:
            mentioned |= {e.src, e.dst}
        for np_ in rule.match.nots:
            mentioned |= {x for e in np_.edges for x in (e.src, e.dst)}
        for name in STATES:
            st = getattr(rule, name)
            for el in st.elements if st is not None else ():
                mentioned |= {el.src, el.dst} if isinstance(el, EdgePattern) else {el.var}
        for var, p in rule.match.nodes.items():
            # A pattern fixing a name or attributes is a condition; a bare type is a product.
            if var not in mentioned and not var.startswith("_") and not p.name and not p.attrs:
                yield self.diag(p.mark, file, f"node variable ${var} of rule {rule.name!r} is used "
                                "nowhere: each node of its type multiplies the matches",
                                hint="connect it with an edge, or remove it")


def _mark_of_var(rule: Rule, var: str):  # type: ignore[no-untyped-def]
    for e in rule.match.edges:
        if any(isinstance(t, Var) and t.name == var for t in e.attrs.values()):
            return e.mark
    for p in rule.match.nodes.values():
        if any(isinstance(t, Var) and t.name == var for t in p.attrs.values()):
            return p.mark
    for name in STATES:
        st = getattr(rule, name)
        for el in st.elements if st is not None else ():
            if any(isinstance(t, Var) and t.name == var for t in el.attrs.values()):
                return el.mark
    return rule.on.mark if rule.on is not None else rule.mark


class GuardType(Check):
    """A guard whose types are wrong, as far as the ontology tells.

    Attribute variables take the type of the attribute they are bound to,
    ``$node.attr`` the type the ontology declares for it.

    Passing::

        edges: ["test -is_in-> part {text: $text}"]
        where: "$text != '' and len($text) < 200"

    Failing::

        where: "$text > 3"          # text is a str: it cannot be compared with a number
    """

    code, name = "C105", "guard-type"

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        if gf.grammar is None:
            return
        for rule in gf.grammar.rules:
            if rule.match.where is None:
                continue
            types = _var_types(ctx, rule)
            _, problems = rule.match.where.infer_type(types)
            for p in problems:
                yield self.diag(rule.match.where_mark or rule.match.mark, str(gf.path),
                                f"guard of rule {rule.name!r}: {p}",
                                hint=f"where: {rule.match.where.text!r}")


def _var_types(ctx: "LintContext", rule: Rule) -> dict[str, str]:
    onto = ctx.ontology
    out: dict[str, str] = {}
    if onto is None:
        return out
    ntypes = node_types(rule)
    for var, t in ntypes.items():
        spec = onto.types.get(t) if t else None
        if spec is not None:
            for attr, at in spec.attrs.items():
                out[f"{var}.{attr}"] = at
    elements: list[EdgePattern | NodeAttrs] = list(rule.match.edges)
    elements += [el for el in rule.before.elements if not el.negated]
    for el in elements:
        if isinstance(el, EdgePattern):
            spec_l = onto.labels.get(el.label)
            declared = spec_l.attrs if spec_l is not None else {}
        else:
            spec_t = onto.types.get(ntypes.get(el.var) or "")
            declared = spec_t.attrs if spec_t is not None else {}
        for k, t in el.attrs.items():
            if isinstance(t, Var) and k in declared:
                out.setdefault(t.name, declared[k])
    for var, p in rule.match.nodes.items():
        spec = onto.types.get(p.type) if p.type else None
        for k, t in p.attrs.items():
            if isinstance(t, Var) and spec is not None and k in spec.attrs:
                out.setdefault(t.name, spec.attrs[k])
    return out


class NoChange(Check):
    """A rule without an action whose states change nothing.

    Passing::

        before: ["person -waiting-> answer"]
        after:  ["person -none-> answer"]

    Failing::

        before: ["person -waiting-> answer"]
        after:  ["person -waiting-> answer"]     # fires, and nothing happens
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


class SelfReenabling(Check):
    """A rule whose after-state enables it again, with no guard to stop it.

    If the after-state still satisfies the rule's pattern, but as a *new*
    match (an element was removed during the action and comes back, or a
    value the pattern binds changes), the rule fires again, forever.

    Passing::

        before: ["robot -is_not-> speaking"]
        during: ["robot -is-> speaking"]
        after:  ["robot -finish-> speaking"]

    Failing::

        before: ["robot -is_not-> speaking"]
        during: ["robot -is-> speaking"]
        after:  ["robot -is_not-> speaking"]      # back to the start: fires again
    """

    code, name, severity = "C302", "self-reenabling", WARNING

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        if gf.grammar is None:
            return
        for rule in gf.grammar.rules:
            if rule.match.where is not None or rule.on is not None:
                continue
            final_name = "after" if rule.after is not None else ("during" if rule.during else "before")
            final = {e.key: e for e in full_state(rule, final_name)}
            pattern = list(rule.match.edges) + [e for e in rule.before.edges() if not e.negated]
            negated = [e for e in rule.before.edges() if e.negated]
            if not all(e.key in final for e in pattern) or any(e.key in final for e in negated):
                continue
            from_before = {e.key: e for e in pattern}
            mid = {e.key for e in full_state(rule, "during")} if rule.during is not None else None
            gone_and_back = mid is not None and any(k not in mid for k in from_before)
            rebound = any(final[k].attrs.get(a) != t for k, e in from_before.items()
                          for a, t in e.attrs.items() if isinstance(t, (Var, Const)))
            if gone_and_back or rebound:
                yield self.diag(rule.mark, str(gf.path),
                                f"rule {rule.name!r} re-enables itself: its after-state matches its "
                                "before-state again, as a new match",
                                hint="change the after-state, or add a 'where' guard that stops it")


class _CatalogCheck(Check):
    def catalog(self, ctx: "LintContext", gf: "GrammarFile"):  # type: ignore[no-untyped-def]
        if gf.grammar is None:
            return None
        name = gf.grammar.agent
        decl = (ctx.agents_for(gf.path) or {}).get(name)
        return catalog_for(name, decl.module if decl else None, declared=decl is not None,
                           needs=decl.needs if decl else ())


class UnknownAgent(Check):
    """A grammar whose ``agent:`` names no declared agent.

    The declared agents are CLARC's own (the package's robot profile), those
    of installed packages (entry points ``clarc.agents``), the project's
    (``[tool.clarc.agents]`` in its ``pyproject.toml``) and the grammars given
    with ``clarc lint --agent FILE`` (as ``clarc run --agent FILE`` runs them).
    An undeclared agent never runs, and its actions and events go unchecked.

    Passing::

        agent: speech

    Failing::

        agent: speach                   # did you mean 'speech'?
    """

    code, name = "C306", "unknown-agent"

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        agents = ctx.agents_for(gf.path) if gf.grammar is not None else None
        if gf.grammar is None or agents is None or gf.grammar.agent in agents:
            return
        name = gf.grammar.agent
        yield self.diag(_agent_mark(gf), str(gf.path),
                        f"no agent {name!r} is declared{did_you_mean(name, agents)}",
                        hint="declare it in pyproject.toml ([tool.clarc.agents] " + name
                        + ' = "path/to/grammar.yaml"), or lint and run it with --agent FILE; declared: '
                        + ", ".join(sorted(agents)))


def _agent_mark(gf: "GrammarFile") -> Mark | None:
    """Where the grammar's ``agent:`` value is written."""
    try:
        data = load_yaml(gf.path)
    except SourceError:
        return None
    return data.mark_of("agent") if isinstance(data, PosDict) else None


class _UnknownCall(_CatalogCheck):
    """A call (``action`` or ``on``) whose name the agent's catalog does not have."""

    field = "action"  # the rule's attribute holding the call
    table = "actions"  # the catalog's table of known names
    verb = "has no action"

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        cat = self.catalog(ctx, gf)
        if cat is None:
            return
        known = getattr(cat, self.table)
        for rule in gf.grammar.rules:  # type: ignore[union-attr]
            call = getattr(rule, self.field)
            if call is not None and call.name not in known:
                yield self.diag(call.mark, str(gf.path),
                                f"agent {cat.agent!r} {self.verb} {call.name!r}"
                                f"{did_you_mean(call.name, known)}",
                                hint=f"its {self.table}: " + ", ".join(sorted(known)))


class UnknownAction(_UnknownCall):
    """An action the agent does not declare (see ``clarc.agents.catalog``).

    Passing::

        agent: speech
        action: say(text=$text)

    Failing::

        agent: speech
        action: speak(text=$text)       # did you mean 'say'?
    """

    code, name = "C303", "unknown-action"


class UnknownEvent(_UnknownCall):
    """An ``on:`` event the agent's devices never emit.

    Passing::

        agent: speech
        on: answer(value=$value)

    Failing::

        agent: speech
        on: anwser(value=$value)        # did you mean 'answer'?
    """

    code, name = "C304", "unknown-event"
    field, table, verb = "on", "events", "hears no event"


class WrongArguments(_CatalogCheck):
    """Missing, unknown or mistyped arguments of a declared action or event.

    Passing::

        action: say(text=$text)

    Failing::

        action: say(txt=$text)          # say takes text (str) and lang (str, optional)
        action: say(text=3)
    """

    code, name = "C305", "wrong-arguments"

    def check_grammar(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        cat = self.catalog(ctx, gf)
        if cat is None:
            return
        for rule in gf.grammar.rules:  # type: ignore[union-attr]
            for call, table in ((rule.action, cat.actions), (rule.on, cat.events)):
                if call is None or call.name not in table:
                    continue
                sig = table[call.name]
                accepted = sig.accepted()
                shown = ", ".join(f"{a.rstrip('?')}: {t}{' (optional)' if a.endswith('?') else ''}"
                                  for a, t in sig.args.items()) or "no arguments"
                for a in call.args:
                    if a not in accepted:
                        yield self.diag(call.mark, str(gf.path),
                                        f"{call.name} has no argument {a!r}", hint=f"{call.name} takes {shown}")
                for a in sorted(sig.required() - set(call.args)):
                    yield self.diag(call.mark, str(gf.path), f"{call.name} needs argument {a!r}",
                                    hint=f"{call.name} takes {shown}")
                for a, arg in call.args.items():
                    want = accepted.get(a)
                    if want is None:
                        continue
                    if isinstance(arg, Const) and not values.conforms(arg.value, want):
                        yield self.diag(call.mark, str(gf.path),
                                        f"argument {a} of {call.name} is {want}, not {excerpt(arg.value)}")
                    elif hasattr(arg, "infer_type"):
                        t, _ = arg.infer_type(_var_types(ctx, rule))
                        if not _compatible(t, want):
                            yield self.diag(call.mark, str(gf.path),
                                            f"argument {a} of {call.name} is {want}, but "
                                            f"{arg.text!r} is {t}")


def _compatible(got: str, want: str) -> bool:
    if "any" in (got, want) or got == want:
        return True
    numbers = {"int", "float", "number"}
    return got in numbers and want in numbers and not (want == "int" and got == "float")
