"""Loading grammars: YAML -> :mod:`clarc.grammar.model`, checked, with positions.

Loading never runs anything from the file: YAML is read as plain data and
guards are parsed by :mod:`clarc.grammar.expr`. Every problem is reported as
a :class:`~clarc.errors.GrammarError` with ``file:line:col`` and a hint.
:func:`load_grammar` raises the first; :class:`GrammarLoader` also keeps the
full list for the linter.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Callable, Iterable

from clarc.dsr import invariants, values
from clarc.dsr.elements import split_element
from clarc.dsr.errors import YAMLSourceError, excerpt
from clarc.dsr.ontology import did_you_mean
from clarc.dsr.source import Mark, PosDict, PosList, key_mark_of, load_yaml, load_yaml_text, mark_of
from clarc.errors import ExprError, GrammarError
from clarc.grammar import expr as expr_mod
from clarc.grammar.durations import parse_duration
from clarc.grammar.model import (Call, Const, EdgePattern, Element, Grammar, Match, NodeAttrs,
                                 NodePattern, NotPattern, Ref, Rule, State, Term, Var, term_vars)

TOP_KEYS = {"agent", "rules", "description"}
RULE_KEYS = {"name", "description", "match", "before", "during", "after", "action", "on", "for",
             "priority", "on_fail", "on_cancel"}
MATCH_KEYS = {"nodes", "edges", "where", "not"}
NODE_KEYS = {"type", "name", "attrs"}
NOT_KEYS = {"nodes", "edges", "where"}
STATE_KEYS = ("before", "during", "after", "on_fail", "on_cancel")

_VAR = re.compile(r"^\$([A-Za-z_]\w*)(?:\.([A-Za-z_]\w*))?\Z")
_CALL = re.compile(r"^\s*([A-Za-z_]\w*)\s*\((.*)\)\s*(?:->\s*\$([A-Za-z_]\w*)\s*)?$", re.S)
_IDENT = re.compile(r"^[A-Za-z_]\w*\Z")


class _Abort(Exception):
    """Stop reading the current element after an error was recorded."""


class GrammarLoader:
    """Reads one grammar file, recording every problem it finds."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.errors: list[GrammarError] = []

    # ------------------------------------------------------------ errors --

    def error(self, mark: Mark | None, message: str, hint: str = "",
              code: str = "schema") -> GrammarError:
        err = GrammarError(message, file=self.source, line=mark.line if mark else 0,
                           column=mark.column if mark else 0, hint=hint)
        err.code = code
        self.errors.append(err)
        return err

    def abort(self, mark: Mark | None, message: str, hint: str = "") -> _Abort:
        self.error(mark, message, hint)
        return _Abort()

    def _expr_error(self, e: GrammarError) -> None:
        e.code = "bad-expression"
        self.errors.append(e)

    def check_keys(self, data: Any, allowed: set[str], what: str) -> None:
        for key in data:
            if key not in allowed:
                self.error(key_mark_of(data, key, getattr(data, "mark", None)),
                           f"unknown key {key!r} in {what}{did_you_mean(str(key), allowed)}",
                           hint="allowed keys: " + ", ".join(sorted(allowed)))

    # ------------------------------------------------------------ reading --

    def load_file(self, path: str | Path) -> Grammar | None:
        return self._load(lambda: load_yaml(path))

    def load_text(self, text: str) -> Grammar | None:
        return self._load(lambda: load_yaml_text(text, self.source))

    def _load(self, read: Callable[[], Any]) -> Grammar | None:
        try:
            data = read()
        except YAMLSourceError as e:
            err = GrammarError(e.message, file=e.file, line=e.line, column=e.column, hint=e.hint)
            err.code = "yaml-syntax"
            self.errors.append(err)
            return None
        return self.load_data(data)

    def load_data(self, data: Any) -> Grammar | None:
        root = getattr(data, "mark", None) or Mark(self.source, 1, 1)
        if not isinstance(data, dict):
            self.error(root, "a grammar is a mapping with 'agent' and 'rules'",
                       hint="start the file with 'agent: NAME' and 'rules:'")
            return None
        self.check_keys(data, TOP_KEYS, "a grammar")
        agent = data.get("agent")
        if not isinstance(agent, str) or not _IDENT.match(agent):
            self.error(mark_of(data, "agent", root) if "agent" in data else root,
                       "a grammar needs 'agent: NAME' (an identifier)", hint="e.g. agent: speech")
            agent = "?"
        raw_rules = data.get("rules")
        if not isinstance(raw_rules, list):
            self.error(mark_of(data, "rules", root) if "rules" in data else root,
                       "'rules' must be a list of rules", hint="rules:\n  - name: ...")
            raw_rules = []
        rules: list[Rule] = []
        seen: dict[str, Mark] = {}
        for i, raw in enumerate(raw_rules):
            m = mark_of(raw_rules, i, root)
            try:
                rule = self.rule(raw, m, i, agent)
            except _Abort:
                continue
            if rule.name in seen:
                self.error(rule.mark, f"duplicate rule name {rule.name!r} (first at line "
                           f"{seen[rule.name].line})", hint="rule names are unique in a grammar",
                           code="duplicate")
                continue
            seen[rule.name] = rule.mark or m
            rules.append(rule)
        if self.errors:
            return None
        return Grammar(agent, tuple(rules), self.source, str(data.get("description", "")))

    def rule(self, raw: Any, mark: Mark, index: int, agent: str) -> Rule:
        if not isinstance(raw, dict):
            raise self.abort(mark, "a rule is a mapping with at least 'name'")
        self.check_keys(raw, RULE_KEYS, "a rule")
        name = raw.get("name")
        if not isinstance(name, str) or not _IDENT.match(name):
            raise self.abort(mark_of(raw, "name", mark) if "name" in raw else mark,
                             "a rule needs 'name: IDENTIFIER'", hint="e.g. name: start_speaking")
        n_errors = len(self.errors)
        match = self.match(raw.get("match"), mark_of(raw, "match", mark), name)
        node_vars = set(match.nodes)
        bound = set()  # attribute variables bound by the patterns
        for p in match.nodes.values():
            for t in p.attrs.values():
                bound |= term_vars(t) - node_vars if isinstance(t, Var) else set()
        for e in match.edges:
            bound |= {t.name for t in e.attrs.values() if isinstance(t, Var)}
        states: dict[str, State | None] = {}
        for key in STATE_KEYS:
            states[key] = self.state(raw.get(key), mark_of(raw, key, mark), key, name,
                                     node_vars) if key in raw else None
        before = states["before"] or State((), mark)
        for el in before.elements:
            if not el.negated:
                bound |= {t.name for t in el.attrs.values() if isinstance(t, Var)}
        bound -= node_vars
        on = self.event(raw["on"], mark_of(raw, "on", mark)) if "on" in raw else None
        action = self.action(raw["action"], mark_of(raw, "action", mark)) if "action" in raw else None
        for_ = None
        if "for" in raw:
            try:
                for_ = parse_duration(raw["for"])
            except ValueError as e:
                self.error(mark_of(raw, "for", mark), f"'for': {e}",
                           hint="write e.g. for: 8s, for: 1m30s, for: 500ms", code="bad-duration")
        if for_ is not None and on is not None:
            self.error(mark_of(raw, "for", mark), "a rule cannot have both 'on' and 'for'",
                       hint="an event rule fires when the event arrives; use two rules")
        priority = raw.get("priority", 0)
        if not isinstance(priority, int) or isinstance(priority, bool):
            self.error(mark_of(raw, "priority", mark), f"'priority' must be an integer, got {excerpt(priority)}")
            priority = 0
        if action is None and states["during"] is not None:
            self.error(mark_of(raw, "during", mark), "'during' without an 'action'",
                       hint="a rule without an action goes straight from 'before' to 'after'")
        for key in ("on_fail", "on_cancel"):
            if action is None and states[key] is not None:
                self.error(mark_of(raw, key, mark), f"'{key}' without an 'action'",
                           hint="only a running action can fail or be cancelled")
        event_vars = {t.name for t in on.args.values() if isinstance(t, Var)} if on else set()
        self.check_bound(match, states, action, bound, node_vars, event_vars, raw, mark)
        self.check_states(match, states, raw, mark)
        if len(self.errors) > n_errors:
            raise _Abort()
        return Rule(name=name, match=match, before=before, during=states["during"],
                    after=states["after"], action=action, on=on, for_=for_, priority=priority,
                    on_fail=states["on_fail"], on_cancel=states["on_cancel"],
                    description=str(raw.get("description", "")), index=index,
                    mark=mark_of(raw, "name", mark), agent=agent)

    # ------------------------------------------------------------ match ---

    def match(self, raw: Any, mark: Mark, rule: str) -> Match:
        if raw is None:
            return Match({}, mark=mark)
        if not isinstance(raw, dict):
            raise self.abort(mark, "'match' must be a mapping with 'nodes', 'edges', 'where', 'not'")
        self.check_keys(raw, MATCH_KEYS, "'match'")
        nodes = self.nodes(raw.get("nodes"), mark_of(raw, "nodes", mark))
        edges = tuple(self.edge_list(raw.get("edges"), mark_of(raw, "edges", mark), "match.edges",
                                     set(nodes), allow_negated=False))
        where = self.where(raw, mark)
        nots = []
        raw_not = raw.get("not") or []
        if not isinstance(raw_not, list):
            self.error(mark_of(raw, "not", mark), "'not' must be a list of patterns")
            raw_not = []
        for i, item in enumerate(raw_not):
            im = mark_of(raw_not, i, mark)
            nots.append(self.not_pattern(item, im, nodes))
        return Match(nodes, edges, where, tuple(nots), mark,
                     mark_of(raw, "where", mark) if "where" in raw else None)

    def where(self, raw: dict[str, Any], mark: Mark) -> expr_mod.Expr | None:
        if "where" not in raw:
            return None
        text = raw["where"]
        wm = mark_of(raw, "where", mark)
        if not isinstance(text, str):
            self.error(wm, "'where' must be a string expression", hint="quote it: where: \"$n > 1\"")
            return None
        try:
            return expr_mod.parse_expr(text, file=self.source, line=wm.line,
                                       column=wm.column)
        except GrammarError as e:
            self._expr_error(e)
            return None

    def nodes(self, raw: Any, mark: Mark) -> dict[str, NodePattern]:
        if raw is None:
            return {}
        if not isinstance(raw, dict):
            self.error(mark, "'nodes' must be a mapping VAR: TYPE")
            return {}
        out = {}
        for var, spec in raw.items():
            vm = mark_of(raw, var, mark)
            if not isinstance(var, str) or not _IDENT.match(var):
                self.error(key_mark_of(raw, var, mark), f"node variable {var!r} is not an identifier")
                continue
            if isinstance(spec, str):
                out[var] = NodePattern(var, spec, mark=vm)
                continue
            if not isinstance(spec, dict):
                self.error(vm, f"node {var!r}: write 'VAR: TYPE' or 'VAR: {{type: T, name: N, attrs: {{...}}}}'")
                continue
            self.check_keys(spec, NODE_KEYS, f"node {var!r}")
            type_ = spec.get("type")
            name = spec.get("name")
            if type_ is not None and not isinstance(type_, str):
                self.error(mark_of(spec, "type", vm), f"node {var!r}: 'type' must be a string")
            if name is not None and not isinstance(name, str):
                self.error(mark_of(spec, "name", vm), f"node {var!r}: 'name' must be a string")
            attrs = self.term_map(spec.get("attrs"), mark_of(spec, "attrs", vm), f"node {var!r}")
            out[var] = NodePattern(var, type_, name, attrs, vm)
        return out

    def not_pattern(self, item: Any, mark: Mark, outer: dict[str, NodePattern]) -> NotPattern:
        if isinstance(item, str):
            edges = self.edge_list([item], mark, "match.not", set(outer), allow_negated=False,
                                   marks=[mark])
            return NotPattern({}, tuple(edges), None, mark)
        if not isinstance(item, dict):
            self.error(mark, "each 'not' entry is an edge string or {nodes, edges, where}")
            return NotPattern({}, (), None, mark)
        self.check_keys(item, NOT_KEYS, "a 'not' pattern")
        local = self.nodes(item.get("nodes"), mark_of(item, "nodes", mark))
        for var in local:
            if var in outer:
                self.error(mark_of(item["nodes"], var, mark), f"'not' redeclares node variable {var!r}",
                           hint="variables of match.nodes are already bound; use another name")
        edges = self.edge_list(item.get("edges"), mark_of(item, "edges", mark), "match.not",
                               set(outer) | set(local), allow_negated=False)
        return NotPattern(local, tuple(edges), self.where(item, mark), mark)

    # ----------------------------------------------------------- elements --

    def edge_list(self, raw: Any, mark: Mark, what: str, node_vars: set[str], *,
                  allow_negated: bool, marks: list[Mark] | None = None) -> list[EdgePattern]:
        out = []
        for el in self.elements(raw, mark, what, node_vars, allow_negated, marks):
            if isinstance(el, NodeAttrs):
                self.error(el.mark, f"{what} holds edges only; '{el}' is a node",
                           hint="put node attribute tests under match.nodes: {VAR: {type: T, attrs: {...}}}")
                continue
            out.append(el)
        return out

    def elements(self, raw: Any, mark: Mark, what: str, node_vars: set[str],
                 allow_negated: bool, marks: list[Mark] | None = None) -> list[Element]:
        if raw is None:
            return []
        if isinstance(raw, str):
            raw, marks = [raw], [mark]
        if not isinstance(raw, list):
            self.error(mark, f"{what} must be a list of 'SRC -LABEL-> DST' strings")
            return []
        out: list[Element] = []
        for i, text in enumerate(raw):
            em = marks[i] if marks else mark_of(raw, i, mark)
            if not isinstance(text, str):
                self.error(em, f"{what}: each element is a string like 'robot -is-> speaking'")
                continue
            el = self.element(text, em, what, node_vars)
            if el is None:
                continue
            if el.negated and not allow_negated:
                self.error(em, f"{what} cannot hold negated elements ('!')",
                           hint="list patterns that must be absent under match.not")
                continue
            out.append(el)
        return out

    def element(self, text: str, mark: Mark, what: str, node_vars: set[str]) -> Element | None:
        parts = split_element(text)
        if parts is None:
            self.error(mark, f"cannot read {excerpt(text)} in {what}",
                       hint="write 'SRC -LABEL-> DST', optionally with {key: value}, or 'VAR {key: value}'")
            return None
        attrs: dict[str, Term] = {}
        if parts.attrs:
            offset = parts.attrs_offset
            am = Mark(mark.file, mark.line, mark.column + offset)
            try:
                raw = load_yaml_text(parts.attrs, self.source)
            except YAMLSourceError as e:
                self.error(am, f"attributes of {excerpt(text)}: {e.message}")
                return None
            attrs = self.term_map(raw, am, repr(text))
        ends = [parts.src] if parts.kind == "node" else [parts.src, parts.dst]
        for var in ends:
            if var not in node_vars:
                self.error(mark, f"unknown node variable {var!r} in {what}{did_you_mean(var, node_vars)}",
                           hint=f"declare it under match.nodes (e.g. {var}: status)",
                           code="unbound-variable")
                return None
        if parts.kind == "node":
            return NodeAttrs(parts.src, attrs, parts.negated, mark)
        return EdgePattern(parts.src, parts.label, parts.dst, attrs, parts.negated, mark)

    def term_map(self, raw: Any, mark: Mark, what: str) -> dict[str, Term]:
        if raw is None:
            return {}
        if not isinstance(raw, dict):
            self.error(mark, f"attributes of {what} must be a mapping {{key: value}}")
            return {}
        out = {}
        for k, v in raw.items():
            km = mark_of(raw, k, mark) if isinstance(raw, PosDict) else mark
            if not isinstance(k, str) or not _IDENT.match(k):
                self.error(km, f"attribute name {k!r} of {what} is not an identifier")
                continue
            term = self.term(v, km, f"attribute {k!r} of {what}")
            if term is not None:
                out[k] = term
        return out

    def term(self, v: Any, mark: Mark, what: str) -> Term | None:
        if isinstance(v, str) and v.startswith("$"):
            m = _VAR.match(v)
            if not m:
                self.error(mark, f"{what}: {excerpt(v)} is not a variable", hint="write $name or $node.attr")
                return None
            return Ref(m.group(1), m.group(2)) if m.group(2) else Var(m.group(1))
        if isinstance(v, list) and any(isinstance(x, str) and x.startswith("$") for x in v):
            self.error(mark, f"{what}: variables inside lists are not supported",
                       hint="bind the whole list to one variable: {key: $list}")
            return None
        if isinstance(v, (dict, PosDict)):
            self.error(mark, f"{what}: a mapping is not an attribute value")
            return None
        try:
            return Const(values.normalise(list(v) if isinstance(v, PosList) else v))
        except TypeError as e:
            self.error(mark, f"{what}: {e}")
            return None

    def state(self, raw: Any, mark: Mark, key: str, rule: str, node_vars: set[str]) -> State:
        return State(tuple(self.elements(raw, mark, key, node_vars, allow_negated=True)), mark)

    # -------------------------------------------------------------- calls --

    def call(self, raw: Any, mark: Mark, what: str) -> tuple[str, list[tuple[str, str, int]], str | None] | None:
        if not isinstance(raw, str):
            self.error(mark, f"'{what}' must be written NAME(arg=value, ...)",
                       hint="e.g. say(text=$text)")
            return None
        m = _CALL.match(raw)
        if not m:
            self.error(mark, f"cannot read {what} {excerpt(raw)}", hint="write NAME(arg=value, ...), e.g. say(text=$text)")
            return None
        name, body, result = m.group(1), m.group(2), m.group(3)
        base = m.start(2)
        args = []
        for piece, offset in _split_args(body):
            if not piece.strip():
                if body.strip():
                    self.error(_shift(mark, base + offset), f"empty argument in {excerpt(raw)}")
                continue
            if "=" not in piece or piece.split("=", 1)[0].strip() == "" or \
                    not _IDENT.match(piece.split("=", 1)[0].strip()) or piece.split("=", 1)[1].startswith("="):
                self.error(_shift(mark, base + offset), f"argument {piece.strip()!r} of {name} has no name",
                           hint=f"name every argument: {name}(key=value)")
                continue
            key, value = piece.split("=", 1)
            vstart = offset + len(key) + 1 + (len(value) - len(value.lstrip()))
            args.append((key.strip(), value.strip(), base + vstart))
        if result and what == "on":
            self.error(mark, "an event has no result ('-> $var')")
        return name, args, result

    def action(self, raw: Any, mark: Mark) -> Call | None:
        parsed = self.call(raw, mark, "action")
        if parsed is None:
            return None
        name, args, result = parsed
        out: dict[str, Any] = {}
        for key, text, offset in args:
            if key in out:
                self.error(_shift(mark, offset), f"argument {key!r} given twice")
                continue
            try:
                out[key] = expr_mod.parse_expr(text, file=self.source, line=mark.line,
                                               column=mark.column + offset)
            except GrammarError as e:
                self._expr_error(e)
        return Call(name, out, result, mark)

    def event(self, raw: Any, mark: Mark) -> Call | None:
        parsed = self.call(raw, mark, "on")
        if parsed is None:
            return None
        name, args, _ = parsed
        out: dict[str, Any] = {}
        for key, text, offset in args:
            am = _shift(mark, offset)
            m = _VAR.match(text)
            if m and not m.group(2):
                out[key] = Var(m.group(1))
                continue
            try:
                e = expr_mod.parse_expr(text, file=self.source, line=am.line, column=am.column)
                if e.variables:
                    raise ValueError
                out[key] = Const(values.normalise(e.evaluate({})))
            except (GrammarError, ExprError, ValueError, TypeError):
                self.error(am, f"event argument {key}={text} must be a $variable or a constant",
                           hint=f"e.g. {name}({key}=$value) or {name}({key}=2)")
        return Call(name, out, None, mark)

    # ------------------------------------------------------------ checks --

    def check_bound(self, match: Match, states: dict[str, State | None], action: Call | None,
                    bound: set[str], node_vars: set[str], event_vars: set[str],
                    raw: dict[str, Any], mark: Mark) -> None:
        known = bound | node_vars
        if match.where is not None:
            self._need(match.where.variables, known, mark_of(raw["match"], "where", mark), "where",
                       "bind it in match or before, e.g. \"test -is_in-> part {text: $text}\"")
            for var, _attr in match.where.attr_refs:
                if var in bound:
                    self.error(mark_of(raw["match"], "where", mark),
                               f"${var} is a value, not a node: ${var}.{_attr} has no meaning")
        for np_ in match.nots:
            if np_.where is not None:
                self._need(np_.where.variables, known | set(np_.nodes), np_.mark, "not.where", "")
        for key in ("during", "after", "on_fail", "on_cancel"):
            st = states[key]
            if st is None:
                continue
            avail = known | event_vars
            if key == "after" and action is not None and action.result:
                avail = avail | {action.result}
            for el in st.elements:
                used = set().union(*(term_vars(t) for t in el.attrs.values())) if el.attrs else set()
                missing = sorted(used - avail)
                for var in missing:
                    hint = "bind it in match or before (e.g. {key: $%s})" % var
                    if key == "after" and action is not None:
                        hint += f", or as the action's result: {action.name}(...) -> ${var}"
                    self.error(el.mark, f"unbound variable ${var} in {key}", hint=hint,
                               code="unbound-variable")
        if action is not None:
            for k, e in action.args.items():
                self._need(e.variables, known | event_vars, mark_of(raw, "action", mark),
                           f"the argument {k} of {action.name}",
                           "bind it in match or before (e.g. \"test -is_in-> part {text: $text}\")")
        before = states["before"]
        if before is not None:
            for el in before.elements:
                if el.negated:
                    used = set().union(*(term_vars(t) for t in el.attrs.values())) if el.attrs else set()
                    for var in sorted(used - known):
                        self.error(el.mark, f"variable ${var} is only used under '!': it can never be bound",
                                   code="unbound-variable")

    def _need(self, used: Iterable[str], known: set[str], mark: Mark | None, where: str,
              hint: str) -> None:
        for var in sorted(set(used) - known):
            self.error(mark, f"unbound variable ${var} in {where}{did_you_mean(var, known)}",
                       hint=hint, code="unbound-variable")

    def check_states(self, match: Match, states: dict[str, State | None], raw: dict[str, Any],
                     mark: Mark) -> None:
        """Static DSR invariants of each state: no self-loops, RT a tree; no element twice."""

        lhs: dict[tuple[str, str, str, bool], EdgePattern] = {}
        before_edges = states["before"].edges() if states["before"] is not None else []
        for e in (*match.edges, *before_edges):
            edge_key = (e.src, e.dst, e.label, e.negated)
            first = lhs.get(edge_key)
            if first is not None:
                self.error(e.mark, f"'{e.src} -{e.label}-> {e.dst}' is already in the pattern "
                           f"(line {first.mark.line if first.mark else '?'})",
                           hint="an edge is unique between two nodes: list it once, with all its attributes",
                           code="duplicate")
            lhs[edge_key] = e
        for key in ("during", "after", "on_fail", "on_cancel"):
            st = states[key]
            seen: dict[tuple[Any, ...], Any] = {}
            for el in st.elements if st is not None else ():
                k = (el.src, el.dst, el.label) if isinstance(el, EdgePattern) else (el.var,)
                if k in seen:
                    self.error(el.mark, f"'{el}' is listed twice in {key}",
                               hint="list each element once, with all its attributes", code="duplicate")
                seen[k] = el
        before = states["before"]
        chain = [("before", before)]
        for key in ("during", "after", "on_fail", "on_cancel"):
            if states[key] is not None:
                chain.append((key, states[key]))
        for key, st in chain:
            if st is None:
                continue
            # The DSR's own definition of its invariants (clarc.dsr.invariants), asked of
            # two lists: the state's edges, negated ones too, may not be self-loops;
            # the positive edges it implies, the match's included, must keep RT a tree.
            own = st.edges()
            for p in invariants.edge_problems([(e.src, e.dst, e.label) for e in own]):
                if p.rule == invariants.NO_SELF_LOOP:
                    e = own[p.index]
                    self.error(e.mark, f"'{e}' in {key} is a self-loop", hint="an edge joins two different nodes",
                               code="state-invariant")
            positive = [e for e in (*match.edges, *own) if not e.negated]
            for p in invariants.edge_problems([(e.src, e.dst, e.label) for e in positive]):
                if p.rule == invariants.RT_SINGLE_PARENT:
                    first, last = positive[p.first], positive[p.index]
                    self.error(last.mark, f"{key} gives {p.node!r} a second RT parent "
                               f"({first.src} and {last.src})",
                               hint=f"remove '{first}' in the same state (leave it out of {key})",
                               code="state-invariant")
                elif p.rule == invariants.RT_ACYCLIC:
                    self.error(positive[p.index].mark, f"{key} makes RT edges form a cycle "
                               f"through {p.node!r}", hint="RT edges form a tree: each node has "
                               "one RT parent and no node is its own ancestor", code="state-invariant")


def _shift(mark: Mark, offset: int) -> Mark:
    return Mark(mark.file, mark.line, mark.column + offset)


def _split_args(body: str) -> list[tuple[str, int]]:
    """Split at top-level commas, respecting quotes and brackets; (piece, offset)."""
    out, depth, quote, start = [], 0, "", 0
    i = 0
    while i < len(body):
        c = body[i]
        if quote:
            if c == "\\":
                i += 1
            elif c == quote:
                quote = ""
        elif c in "'\"":
            quote = c
        elif c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
        elif c == "," and depth == 0:
            out.append((body[start:i], start))
            start = i + 1
        i += 1
    out.append((body[start:], start))
    return out


def load_grammar(path: str | Path) -> Grammar:
    """Load and check a grammar file.

    Raises:
        GrammarError: the first problem found (``file:line:col: message``).
    """
    loader = GrammarLoader(str(path))
    grammar = loader.load_file(path)
    if grammar is None:
        raise loader.errors[0]
    return grammar


def loads_grammar(text: str, source: str = "<grammar>") -> Grammar:
    """Load a grammar from YAML text (see :func:`load_grammar`)."""
    loader = GrammarLoader(source)
    grammar = loader.load_text(text)
    if grammar is None:
        raise loader.errors[0]
    return grammar
