"""Checks of a rule's logic: variables, guards, what it changes, what it calls."""

from __future__ import annotations

from collections import Counter
from typing import Iterator

from clarc.dsr import values
from clarc.dsr.errors import excerpt
from clarc.dsr.ontology import did_you_mean
from clarc.dsr.source import Mark, PosDict, load_yaml
from clarc.errors import SourceError
from clarc.grammar.model import Const, EdgePattern, NodeAttrs, Ref, Rule, Var
from clarc.lint.checks.base import Check, GrammarAndTestsCheck
from clarc.lint.checks.patterns import guard_mark, problem_offset
from clarc.lint.checks.testfiles import action_of, case_item_mark, catalog_of, catalogs_of
from clarc.lint.checks.walk import STATES, node_types
from clarc.lint.diagnostics import WARNING, Diagnostic
from clarc.lint.project import GrammarFile, LintContext, RuleTests
from clarc.testing.cases import Case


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
                yield self.diag(guard_mark(rule, problem_offset(rule.match.where, p)) or rule.match.mark,
                                str(gf.path),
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


class _CatalogCheck(GrammarAndTestsCheck):
    def catalog(self, ctx: "LintContext", gf: "GrammarFile"):  # type: ignore[no-untyped-def]
        return catalog_of(ctx, gf)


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

    def check_rules(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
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
                                hint=f"its {self.table}: " + ", ".join(sorted(known)) if known
                                else f"agent {cat.agent!r} has no {self.table} at all")

    def check_tests(self, ctx: "LintContext", rt: "RuleTests") -> Iterator[Diagnostic]:
        cats = catalogs_of(ctx, rt)
        if cats is None:
            return
        for case, _ in rt.cases:
            for what, agent, name, mark in self.test_calls(rt, case):
                mine = [c for c in cats if agent in (None, c.agent)]
                known = sorted(set().union(*(set(getattr(c, self.table)) for c in mine)))
                if mine and name not in known:
                    agents = " and ".join(repr(c.agent) for c in mine)
                    yield self.diag(mark, str(rt.path),
                                    f"{what}: agent {agents} {self.verb} {name!r}"
                                    f"{did_you_mean(name, known)}",
                                    hint=f"{self.table}: " + ", ".join(known) if known
                                    else f"{'they have' if len(mine) > 1 else 'it has'} no "
                                         f"{self.table} at all")

    def test_calls(self, rt: "RuleTests",
                   case: Case) -> Iterator[tuple[str, str | None, str, Mark | None]]:
        """(key, agent or None, name, mark) of each call of this kind a case names."""
        for a in case.expect.actions or []:
            yield "actions", getattr(a, "agent", None), a.name, a.mark or case.mark
        for i, text in enumerate(case.fail):
            agent, name = action_of(text)
            yield "fail", agent, name, case_item_mark(rt, case, "fail", i)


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

    def test_calls(self, rt: "RuleTests",
                   case: Case) -> Iterator[tuple[str, str | None, str, Mark | None]]:
        for i, ev in enumerate(case.events):
            yield "events", None, ev.name, ev.mark or case_item_mark(rt, case, "events", i)


class WrongArguments(_CatalogCheck):
    """Missing, unknown or mistyped arguments of a declared action or event.

    Passing::

        action: say(text=$text)

    Failing::

        action: say(txt=$text)          # say takes text (str) and lang (str, optional)
        action: say(text=3)
    """

    code, name = "C305", "wrong-arguments"

    def check_rules(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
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


    def check_tests(self, ctx: "LintContext", rt: "RuleTests") -> Iterator[Diagnostic]:
        cats = catalogs_of(ctx, rt)
        if cats is None:
            return
        file = str(rt.path)
        for case, _ in rt.cases:
            calls = [(a.name, getattr(a, "agent", None), a.args, a.mark or case.mark, "actions", False)
                     for a in case.expect.actions or [] if a.args is not None]
            calls += [(ev.name, None, ev.args, ev.mark or case.mark, "events", True)
                      for ev in case.events]
            for name, agent, args, mark, table, complete in calls:
                sig = next((getattr(c, table)[name] for c in cats
                            if agent in (None, c.agent) and name in getattr(c, table)), None)
                if sig is None:
                    continue  # C303 / C304
                accepted = sig.accepted()
                shown = ", ".join(f"{a.rstrip('?')}: {t}{' (optional)' if a.endswith('?') else ''}"
                                  for a, t in sig.args.items()) or "no arguments"
                for a, v in args.items():
                    if a not in accepted:
                        yield self.diag(mark, file, f"{table}: {name} has no argument {a!r}"
                                        f"{did_you_mean(str(a), accepted)}", hint=f"{name} takes {shown}")
                    elif not values.conforms(v, accepted[a]):
                        yield self.diag(mark, file, f"{table}: argument {a} of {name} is "
                                        f"{accepted[a]}, not {excerpt(v)}", hint=f"{name} takes {shown}")
                if complete:  # a device sends every argument an event has
                    for a in sorted(sig.required() - set(args)):
                        yield self.diag(mark, file, f"{table}: {name} needs argument {a!r}",
                                        hint=f"{name} takes {shown}")


def _compatible(got: str, want: str) -> bool:
    if "any" in (got, want) or got == want:
        return True
    numbers = {"int", "float", "number"}
    return got in numbers and want in numbers and not (want == "int" and got == "float")
