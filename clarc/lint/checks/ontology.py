"""Checks against the ontology (``rules/ontology.yaml``); off without one."""

from __future__ import annotations

from typing import Iterator

from clarc.dsr import values
from clarc.dsr.errors import excerpt
from clarc.dsr.geometry import RT, RT_ATTRS
from clarc.dsr.ontology import did_you_mean
from clarc.grammar.model import Const, EdgePattern, Rule
from clarc.lint.checks.base import GrammarAndTestsCheck
from clarc.lint.checks.patterns import attr_ref_offsets, guard_mark
from clarc.lint.checks.testfiles import expected, inline_givens
from clarc.lint.checks.walk import STATES, edges, full_state, node_attrs, node_patterns, node_types
from clarc.lint.diagnostics import Diagnostic

from clarc.lint.project import GrammarFile, LintContext, RuleTests


class UnknownType(GrammarAndTestsCheck):
    """A node pattern's type is not in the ontology.

    Passing::

        nodes: {robot: robot, speaking: status}

    Failing::

        nodes: {robot: robto}        # did you mean 'robot'?
    """

    code, name = "C201", "unknown-type"

    def check_tests(self, ctx: "LintContext", rt: "RuleTests") -> Iterator[Diagnostic]:
        if ctx.ontology is None:
            return
        for _, given in inline_givens(rt):
            for n in given.nodes.values():
                if n.type not in ctx.ontology.types:
                    yield self.diag(n.mark, str(rt.path), f"unknown node type {n.type!r} for node "
                                    f"{n.name!r}{did_you_mean(n.type, ctx.ontology.types)}",
                                    hint=f"declare it under 'types:' in {ctx.ontology.source}")

    def check_rules(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        if ctx.ontology is None or gf.grammar is None:
            return
        for rule in gf.grammar.rules:
            for p in node_patterns(rule):
                if p.type is not None and p.type not in ctx.ontology.types:
                    yield self.diag(p.mark, str(gf.path), f"unknown node type {p.type!r} for "
                                    f"${p.var}{did_you_mean(p.type, ctx.ontology.types)}",
                                    hint=f"declare it under 'types:' in {ctx.ontology.source}")


class UnknownLabel(GrammarAndTestsCheck):
    """An edge label is not in the ontology.

    Passing::

        before: ["robot -is_not-> speaking"]

    Failing::

        before: ["robot -isnot-> speaking"]     # did you mean 'is_not'?
    """

    code, name = "C202", "unknown-label"

    def check_tests(self, ctx: "LintContext", rt: "RuleTests") -> Iterator[Diagnostic]:
        onto = ctx.ontology
        if onto is None:
            return
        found = [(e.label, e.mark) for _, g in inline_givens(rt) for e in g.edges]
        found += [(x.element.label, x.element.mark or x.case.mark) for x in expected(rt)
                  if x.element.kind == "edge"]
        for label, mark in found:
            if label != RT and label not in onto.labels:
                yield self.diag(mark, str(rt.path), f"unknown edge label {label!r}"
                                f"{did_you_mean(label, onto.labels)}",
                                hint=f"declare it under 'labels:' in {onto.source}")

    def check_rules(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        if ctx.ontology is None or gf.grammar is None:
            return
        for rule in gf.grammar.rules:
            for _, e in edges(rule):
                if e.label != RT and e.label not in ctx.ontology.labels:
                    yield self.diag(e.mark, str(gf.path), f"unknown edge label {e.label!r}"
                                    f"{did_you_mean(e.label, ctx.ontology.labels)}",
                                    hint=f"declare it under 'labels:' in {ctx.ontology.source}")


class UnknownAttribute(GrammarAndTestsCheck):
    """An attribute the ontology does not declare for that type or label, or a
    constant of the wrong type.

    Passing::

        edges: ["test -is_in-> part {text: $text}"]
        after: ["person -got-> answer {value: 2}"]

    Failing::

        edges: ["test -is_in-> part {txet: $text}"]    # did you mean 'text'?
        nodes: {r: {type: robot, attrs: {battery: full}}}   # battery is a float
    """

    code, name = "C203", "unknown-attribute"

    def check_rules(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        onto = ctx.ontology
        if onto is None or gf.grammar is None:
            return
        file = str(gf.path)
        for rule in gf.grammar.rules:
            types = node_types(rule)
            for _, e in edges(rule):
                if e.label == RT:
                    for k in e.attrs:
                        if k not in RT_ATTRS:
                            yield self.diag(e.mark, file, f"RT edges hold only {', '.join(RT_ATTRS)}, "
                                            f"not {k!r}")
                    continue
                spec = onto.labels.get(e.label)
                if spec is not None:
                    yield from self._attrs(file, e.mark, f"label {e.label!r}", spec.attrs, spec.open,
                                           e.attrs)
            for p in node_patterns(rule):
                spec = onto.types.get(p.type) if p.type else None
                if spec is not None:
                    yield from self._attrs(file, p.mark, f"type {p.type!r}", spec.attrs, spec.open,
                                           p.attrs)
            for _, na in node_attrs(rule):
                t = types.get(na.var)
                spec = onto.types.get(t) if t else None
                if spec is not None:
                    yield from self._attrs(file, na.mark, f"type {t!r}", spec.attrs, spec.open,
                                           na.attrs)
            exprs = [(rule.match.where, None)] if rule.match.where else []
            if rule.action is not None:
                exprs += [(e, rule.action.mark) for e in rule.action.args.values()]
            for expr, mark in exprs:
                offsets = attr_ref_offsets(expr) if mark is None else {}
                for var, attr in sorted(expr.attr_refs):
                    t = types.get(var)
                    spec = onto.types.get(t) if t else None
                    if spec is None or spec.open or attr in spec.attrs or attr in ("name", "type"):
                        continue
                    at = guard_mark(rule, offsets.get((var, attr), 0)) if mark is None else mark
                    yield self.diag(at or rule.mark, file,
                                    f"${var}.{attr}: type {t!r} has no attribute {attr!r}"
                                    f"{did_you_mean(attr, list(spec.attrs) + ['name', 'type'])}",
                                    hint="declared: " + (", ".join(sorted(spec.attrs)) or "none"))

    def check_tests(self, ctx: "LintContext", rt: "RuleTests") -> Iterator[Diagnostic]:
        onto = ctx.ontology
        if onto is None:
            return
        file = str(rt.path)
        for _, given in inline_givens(rt):
            for n in given.nodes.values():
                spec = onto.types.get(n.type)
                if spec is not None:
                    yield from self._attrs(file, n.mark, f"type {n.type!r}", spec.attrs, spec.open,
                                           _consts(n.attrs))
            for e in given.edges:
                spec_l = onto.labels.get(e.label) if e.label != RT else None
                if spec_l is not None:
                    yield from self._attrs(file, e.mark, f"label {e.label!r}", spec_l.attrs,
                                           spec_l.open, _consts(e.attrs))
        for x in expected(rt):
            el, mark = x.element, x.element.mark or x.case.mark
            if el.kind == "node":
                t = x.type_of(el.src)
                spec = onto.types.get(t) if t else None
                if spec is not None:
                    yield from self._attrs(file, mark, f"type {t!r}", spec.attrs, spec.open,
                                           _consts(el.attrs))
            elif el.label == RT:
                for k in el.attrs:
                    if k not in RT_ATTRS:
                        yield self.diag(mark, file, f"RT edges hold only {', '.join(RT_ATTRS)}, "
                                        f"not {k!r}")
            elif (spec_l := onto.labels.get(el.label)) is not None:
                yield from self._attrs(file, mark, f"label {el.label!r}", spec_l.attrs, spec_l.open,
                                       _consts(el.attrs))

    def _attrs(self, file, mark, what, declared, open_, attrs) -> Iterator[Diagnostic]:  # type: ignore[no-untyped-def]
        for k, term in attrs.items():
            if k not in declared:
                if not open_:
                    known = ", ".join(sorted(declared)) or "none"
                    yield self.diag(mark, file, f"{what} has no attribute {k!r}"
                                    f"{did_you_mean(k, declared)} (declared: {known})",
                                    hint="fix the name, or declare the attribute in the ontology")
            elif isinstance(term, Const) and not values.conforms(term.value, declared[k]):
                yield self.diag(mark, file, f"attribute {k!r} of {what} is {declared[k]}, "
                                f"not {values.describe(term.value)} {excerpt(term.value)}")


class EndpointTypes(GrammarAndTestsCheck):
    """An edge between node types its label does not allow.

    Passing::

        nodes: {robot: robot, person: person}
        before: ["robot -is_with-> person"]

    Failing::

        before: ["person -is_with-> robot"]     # is_with goes from a robot to a person
    """

    code, name = "C204", "endpoint-types"

    def check_tests(self, ctx: "LintContext", rt: "RuleTests") -> Iterator[Diagnostic]:
        onto = ctx.ontology
        if onto is None:
            return
        found = []  # (src, label, dst, src type, dst type, mark)
        for _, given in inline_givens(rt):
            for e in given.edges:
                st, dt = given.nodes.get(e.src), given.nodes.get(e.dst)
                if st is not None and dt is not None:
                    found.append((e.src, e.label, e.dst, st.type, dt.type, e.mark))
        for x in expected(rt):
            el = x.element
            st, dt = x.type_of(el.src), x.type_of(el.dst)
            if el.kind == "edge" and st is not None and dt is not None:
                found.append((el.src, el.label, el.dst, st, dt, el.mark or x.case.mark))
        for src, label, dst, st, dt, mark in found:
            spec = onto.labels.get(label)
            known = st in onto.types and dt in onto.types  # else C201
            if spec is not None and known and not spec.allows(st, dt):
                allowed = ", ".join(f"{s} -> {d}" for s, d in spec.between)
                yield self.diag(mark, str(rt.path), f"'{label}' cannot go from a {st!r} ({src}) to a "
                                f"{dt!r} ({dst})", hint=f"allowed: {allowed}")

    def check_rules(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        onto = ctx.ontology
        if onto is None or gf.grammar is None:
            return
        for rule in gf.grammar.rules:
            types = node_types(rule)
            seen: set[tuple[str, str, str]] = set()
            for _, e in edges(rule):
                spec = onto.labels.get(e.label)
                st, dt = types.get(e.src), types.get(e.dst)
                if spec is None or st is None or dt is None or spec.allows(st, dt) or e.key in seen:
                    continue
                seen.add(e.key)
                allowed = ", ".join(f"{s} -> {d}" for s, d in spec.between)
                yield self.diag(e.mark, str(gf.path),
                                f"'{e.label}' cannot go from a {st!r} (${e.src}) to a {dt!r} "
                                f"(${e.dst})", hint=f"allowed: {allowed}")


class ExclusiveGroup(GrammarAndTestsCheck):
    """Two labels of an exclusive group between the same nodes in one state.

    The ontology's exclusive groups (e.g. ``is | is_not | finish`` between a
    robot and a status) allow one of them at a time; a state that lists two
    (counting the ``match`` context) can never be published.

    Passing::

        before: ["robot -is_not-> speaking"]
        during: ["robot -is-> speaking"]          # is_not is removed

    Failing::

        during: ["robot -is_not-> speaking", "robot -is-> speaking"]
    """

    code, name = "C205", "exclusive-group"

    def check_tests(self, ctx: "LintContext", rt: "RuleTests") -> Iterator[Diagnostic]:
        onto = ctx.ontology
        if onto is None:
            return
        sets = []  # (what, [(src, dst, label, mark)], {node: type})
        for case, given in inline_givens(rt):
            sets.append((f"the snapshot of case {case.name!r}",
                         [(e.src, e.dst, e.label, e.mark) for e in given.edges],
                         {n: g.type for n, g in given.nodes.items()}))
        for case, given in rt.cases:
            types = {n: g.type for n, g in given.nodes.items()} if given is not None else {}
            for state in ("during", "after"):
                els = [x.element for x in expected(rt) if x.case is case and x.state == state]
                sets.append((f"the expected {state} of case {case.name!r}",
                             [(e.src, e.dst, e.label, e.mark or case.mark) for e in els
                              if e.kind == "edge" and not e.negated], types))
        for what, held, types in sets:
            by_pair: dict[tuple[str, str], list] = {}
            for s, d, label, mark in held:
                by_pair.setdefault((s, d), []).append((label, mark))
            for (s, d), labels in by_pair.items():
                for group in onto.exclusive:
                    st, dt = types.get(s), types.get(d)
                    if st is not None and dt is not None and not group.applies(st, dt):
                        continue
                    inside = [(lb, m) for lb, m in labels if lb in group.labels]
                    if len(inside) > 1:
                        yield self.diag(inside[-1][1], str(rt.path),
                                        f"{what} holds '{s} -{inside[0][0]}-> {d}' and "
                                        f"'{s} -{inside[-1][0]}-> {d}' together: exclusive group "
                                        f"{group.name} ({group}), so it can never hold",
                                        hint="leave one of them out")

    def check_rules(self, ctx: "LintContext", gf: "GrammarFile") -> Iterator[Diagnostic]:
        onto = ctx.ontology
        if onto is None or gf.grammar is None:
            return
        for rule in gf.grammar.rules:
            types = node_types(rule)
            for state in STATES:
                if getattr(rule, state) is None:
                    continue
                held = full_state(rule, state)
                by_pair: dict[tuple[str, str], list] = {}
                for e in held:
                    by_pair.setdefault((e.src, e.dst), []).append(e)
                for (s, d), es in by_pair.items():
                    for group in onto.exclusive:
                        st, dt = types.get(s), types.get(d)
                        if st is not None and dt is not None and not group.applies(st, dt):
                            continue
                        inside = [e for e in es if e.label in group.labels]
                        if len(inside) > 1:
                            never = "; the rule can never fire" if state == "before" else ""
                            pair = (inside[0], inside[-1])
                            places = [_from_where(rule, state, e) for e in pair]
                            shown = " and ".join(f"'{e}' ({w}{_line(e)})" for e, w in zip(pair, places))
                            yield self.diag(inside[-1].mark, str(gf.path),
                                            f"{state} holds {shown} together: exclusive group "
                                            f"{group.name} ({group}){never}",
                                            hint="leave one of them out of "
                                                 + " or ".join(dict.fromkeys(places)))


def _from_where(rule: Rule, state: str, e: EdgePattern) -> str:
    """Where an edge holding in a state comes from: the match context or the state itself."""
    return "match.edges" if any(e is m for m in rule.match.edges) else state


def _line(e: EdgePattern) -> str:
    return f", line {e.mark.line}" if e.mark is not None else ""


def _consts(attrs: dict) -> dict[str, Const]:  # type: ignore[type-arg]
    return {k: Const(v) for k, v in attrs.items()}
