"""A second oracle for the matcher: CLIPS (through clipspy).

Grammar rules are translated into CLIPS defrules over two deftemplates,

    (deftemplate node (slot name) (slot type) (slot v))
    (deftemplate edge (slot src) (slot dst) (slot label) (slot w))

(plus one slot per further attribute a rule names, e.g. ``text``), every DSR
change set is mirrored into CLIPS facts, and after every change the number of
CLARC matches of a rule (``len(matcher.matches(i))``) must equal the number
of CLIPS activations of its translation — and the two must stand on the same
DSR elements. ``run()`` is never called, so CLIPS refraction never removes
an activation: the agenda is exactly the current match set.

Covered constructs (anything else raises :class:`Untranslatable`; the random
rules are filtered to the translatable ones):

- ``match.nodes``: by type, by ``name``, with constant attributes and
  attribute variables (``{v: $x}``, which bind or test);
- ``match.edges`` and the positive elements of ``before``: edges by label,
  with constant attributes and attribute variables; node attributes in
  ``before`` (``"n {v: 1}"``), merged into the node pattern;
- ``!a -l-> b {...}`` in ``before`` (a ``not`` CE) and ``!n {k: v}`` (the
  node lacks those values);
- ``match.not``: edge strings and conjunctions ``{nodes, edges, where}`` with
  local node variables and local attribute variables (``(not (and ...))``);
- injectivity: distinct node variables bind distinct nodes,
  ``(test (neq ?a ?b))`` for every pair — and every local variable of a
  ``not`` against every other local and every node variable of the match;
- ``where`` (of the match and of a ``not``) built from comparisons
  (``== != < <= > >=``), ``and``/``or``/``not``, unary minus, literals,
  attribute variables and ``$node.attr``, with CLARC's semantics: DSR value
  equality (numbers by value, booleans are not numbers), truthiness, a
  missing attribute reads as null, and a type error anywhere (``'a' < 1``)
  makes the whole guard false. Arithmetic, ``in``, functions, list literals,
  ``$node.type``/``$node.name`` and node variables as values are not
  translated.

A missing attribute is the CLIPS symbol ``ABSENT`` (so ``{w: $x}`` requires
``?x&~ABSENT``); numbers are stored as CLIPS floats (so ``1 == 1.0`` as in
the DSR), booleans as ``TRUE``/``FALSE``, null as ``NULL``, strings as CLIPS
strings, and lists/arrays as an opaque string (equality only).

The random rules come from :mod:`tests.rete.test_differential` and from a
richer generator here (several ``not`` conjunctions with one or two locals,
guards with type errors, negated node attributes, string and boolean
values, attribute removal, multi-edit change sets).
"""

from __future__ import annotations

import math
import re
from typing import Any, Iterable

import pytest

clips = pytest.importorskip("clips", reason="clipspy is not installed (pip install clipspy): "
                                             "no CLIPS oracle")

import hypothesis.strategies as st  # noqa: E402
from hypothesis import HealthCheck, assume, given, note, settings  # noqa: E402

from clarc.dsr import DSRGraph, loads_snapshot  # noqa: E402
from clarc.dsr.changes import ChangeSet, Edge, Node  # noqa: E402
from clarc.dsr.errors import DSRError  # noqa: E402
from clarc.grammar import expr as ex  # noqa: E402
from clarc.grammar.loader import loads_grammar  # noqa: E402
from clarc.grammar.model import (Const, EdgePattern, NodeAttrs, NodePattern, Rule, Term,  # noqa: E402
                                 Var)
from clarc.rete.compiler import freeze  # noqa: E402
from clarc.rete.matcher import Matcher  # noqa: E402
from tests.rete.test_differential import (LABELS, NAMES, TYPES, apply_change, change,  # noqa: E402
                                          rules, seeded_graph, seeds)

ABSENT = "ABSENT"  # CLIPS symbol: the attribute is missing
ERR = "CLARC-ERR"  # CLIPS symbol: evaluating the guard raised an ExprError in CLARC

# CLARC's guard semantics as CLIPS functions. Errors are values (ERR) that
# propagate; `and`/`or` look at their left operand first, as CLARC short-circuits.
PRELUDE = [
    f"(deffunction c-err (?x) (eq ?x {ERR}))",
    f"(deffunction c-attr (?x) (if (eq ?x {ABSENT}) then NULL else ?x))",
    "(deffunction c-truth (?x) (not (or (eq ?x FALSE) (eq ?x NULL) (eq ?x \"\") "
    "(and (numberp ?x) (= ?x 0)))))",
    f"(deffunction c-eq (?a ?b) (if (or (c-err ?a) (c-err ?b)) then {ERR} else "
    "(if (and (numberp ?a) (numberp ?b)) then (= ?a ?b) else (eq ?a ?b))))",
    f"(deffunction c-ne (?a ?b) (bind ?r (c-eq ?a ?b)) (if (c-err ?r) then {ERR} else (not ?r)))",
    f"(deffunction c-cmp (?a ?b) (if (or (c-err ?a) (c-err ?b)) then {ERR} else "
    "(if (and (numberp ?a) (numberp ?b)) then (if (< ?a ?b) then -1 else (if (> ?a ?b) then 1 else 0)) "
    "else (if (and (stringp ?a) (stringp ?b)) then (str-compare ?a ?b) else " + ERR + "))))",
    f"(deffunction c-lt (?a ?b) (bind ?c (c-cmp ?a ?b)) (if (c-err ?c) then {ERR} else (< ?c 0)))",
    f"(deffunction c-le (?a ?b) (bind ?c (c-cmp ?a ?b)) (if (c-err ?c) then {ERR} else (<= ?c 0)))",
    f"(deffunction c-gt (?a ?b) (bind ?c (c-cmp ?a ?b)) (if (c-err ?c) then {ERR} else (> ?c 0)))",
    f"(deffunction c-ge (?a ?b) (bind ?c (c-cmp ?a ?b)) (if (c-err ?c) then {ERR} else (>= ?c 0)))",
    f"(deffunction c-and (?a ?b) (if (c-err ?a) then {ERR} else (if (not (c-truth ?a)) then FALSE "
    f"else (if (c-err ?b) then {ERR} else (c-truth ?b)))))",
    f"(deffunction c-or (?a ?b) (if (c-err ?a) then {ERR} else (if (c-truth ?a) then TRUE "
    f"else (if (c-err ?b) then {ERR} else (c-truth ?b)))))",
    f"(deffunction c-not (?a) (if (c-err ?a) then {ERR} else (not (c-truth ?a))))",
    f"(deffunction c-neg (?a) (if (numberp ?a) then (- 0 ?a) else {ERR}))",
    "(deffunction c-holds (?a) (if (c-err ?a) then FALSE else (c-truth ?a)))",
]
_COMPARE = {"==": "c-eq", "!=": "c-ne", "<": "c-lt", "<=": "c-le", ">": "c-gt", ">=": "c-ge"}
NODE_FIXED, EDGE_FIXED = ("name", "type"), ("src", "dst", "label")


class Untranslatable(Exception):
    """A construct this oracle does not translate into CLIPS."""


# ------------------------------------------------------------------ values --


def clips_value(v: Any) -> Any:
    """A DSR attribute value as a CLIPS slot value (for ``assert_fact``)."""
    if v is None:
        return clips.Symbol("NULL")
    if isinstance(v, bool):
        return clips.Symbol("TRUE" if v else "FALSE")
    if isinstance(v, (int, float)):
        return float(v)
    if isinstance(v, str):
        return v
    return "\x01" + repr(freeze(_floats(v)))  # lists, arrays: equality only


def _floats(v: Any) -> Any:
    if isinstance(v, list):
        return [_floats(x) for x in v]
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v


def clips_literal(v: Any) -> str:
    """A constant of a rule as CLIPS source text."""
    if v is None:
        return "NULL"
    if isinstance(v, bool):
        return "TRUE" if v else "FALSE"
    if isinstance(v, (int, float)):
        f = float(v)
        if not math.isfinite(f):
            raise Untranslatable(f"non-finite constant {v!r}")
        return repr(f)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    raise Untranslatable(f"constant {v!r} of type {type(v).__name__}")


# ------------------------------------------------------------- translation --


def _lhs(rule: Rule) -> tuple[dict[str, NodePattern], list[EdgePattern], list[EdgePattern],
                              list[NodeAttrs]]:
    """match + before: node patterns, positive edges, negated edges, absent node attributes."""
    nodes = dict(rule.match.nodes)
    edges = {e.key: e for e in rule.match.edges}
    negated: list[EdgePattern] = []
    absent: list[NodeAttrs] = []
    for el in rule.before.elements:
        if isinstance(el, EdgePattern):
            if el.negated:
                negated.append(el)
            elif el.key in edges:
                raise Untranslatable(f"edge {el} both in match and before")
            else:
                edges[el.key] = el
        elif el.negated:
            absent.append(el)
        else:
            base = nodes.get(el.var) or NodePattern(el.var, None)
            if set(base.attrs) & set(el.attrs):
                raise Untranslatable(f"attributes of {el.var} given twice")
            nodes[el.var] = NodePattern(base.var, base.type, base.name, {**base.attrs, **el.attrs})
    return nodes, list(edges.values()), negated, absent


def attribute_names(rule: Rule) -> tuple[set[str], set[str]]:
    """The node and edge attributes a rule looks at (the templates need a slot for each)."""
    nodes, edges, negated, absent = _lhs(rule)
    node_attrs = {k for p in nodes.values() for k in p.attrs} | {k for a in absent for k in a.attrs}
    edge_attrs = {k for e in (*edges, *negated) for k in e.attrs}
    guards = [rule.match.where]
    for np_ in rule.match.nots:
        node_attrs |= {k for p in np_.nodes.values() for k in p.attrs}
        edge_attrs |= {k for e in np_.edges for k in e.attrs}
        guards.append(np_.where)
    for g in guards:
        if g is not None:
            node_attrs |= {attr for _var, attr in g.attr_refs}
    if node_attrs & set(NODE_FIXED) or edge_attrs & set(EDGE_FIXED):
        raise Untranslatable("an attribute named like a fixed slot (name, type, src, dst, label)")
    return node_attrs, edge_attrs


class _Scope:
    """CLIPS names of the variables visible in the rule or in one ``not``."""

    def __init__(self, prefix: str, node_vars: Iterable[str], parent: "_Scope | None" = None):
        self.prefix = prefix
        self.parent = parent
        self.nodes = {v: f"?{prefix}N_{v}" for v in node_vars}
        self.values: dict[str, str] = {}
        self.slots: dict[tuple[str, str], str] = {}  # (node var, attr) -> CLIPS expression

    def all_nodes(self) -> dict[str, str]:
        return {**(self.parent.all_nodes() if self.parent else {}), **self.nodes}

    def node(self, var: str) -> str:
        names = self.all_nodes()
        if var not in names:
            raise Untranslatable(f"unknown node variable {var}")
        return names[var]

    def value(self, var: str, bind: bool) -> tuple[str, bool]:
        """(CLIPS variable, is it bound here for the first time) of an attribute variable."""
        if var in self.all_nodes():
            raise Untranslatable(f"node variable ${var} in an attribute position")
        scope: _Scope | None = self
        while scope is not None:
            if var in scope.values:
                return scope.values[var], False
            scope = scope.parent
        if not bind:
            raise Untranslatable(f"${var} is never bound")
        self.values[var] = f"?{self.prefix}V_{var}"
        return self.values[var], True

    def slot(self, var: str, attr: str) -> str:
        scope: _Scope | None = self
        while scope is not None:
            if (var, attr) in scope.slots:
                return scope.slots[(var, attr)]
            scope = scope.parent
        raise Untranslatable(f"${var}.{attr}")


def _attr_slots(attrs: dict[str, Term], scope: _Scope, bind: bool) -> list[str]:
    out = []
    for k, t in attrs.items():
        if isinstance(t, Const):
            out.append(f"({k} {clips_literal(t.value)})")
        elif isinstance(t, Var):
            name, _new = scope.value(t.name, bind)
            out.append(f"({k} {name}&~{ABSENT})" if bind else f"({k} {name})")
        else:
            raise Untranslatable(f"{t} in a pattern")
    return out


def _node_ce(p: NodePattern, scope: _Scope, refs: set[str]) -> str:
    """A node pattern; ``refs``: attributes a guard reads as ``$var.attr``."""
    var = scope.nodes[p.var]
    name = f"{var}&{clips_literal(p.name)}" if p.name is not None else var
    parts = [f"(name {name})"]
    if p.type is not None:
        parts.append(f"(type {clips_literal(p.type)})")
    parts += _attr_slots(p.attrs, scope, bind=True)
    for attr in sorted(refs):
        t = p.attrs.get(attr)
        if isinstance(t, Const):
            scope.slots[(p.var, attr)] = clips_literal(t.value)
        elif isinstance(t, Var):
            scope.slots[(p.var, attr)] = scope.value(t.name, bind=False)[0]
        else:
            scope.slots[(p.var, attr)] = f"?{scope.prefix}A_{p.var}_{attr}"
            parts.append(f"({attr} ?{scope.prefix}A_{p.var}_{attr})")
    return "(node " + " ".join(parts) + ")"


def _edge_ce(e: EdgePattern, scope: _Scope, bind: bool) -> str:
    parts = [f"(src {scope.node(e.src)})", f"(dst {scope.node(e.dst)})",
             f"(label {clips_literal(e.label)})"] + _attr_slots(e.attrs, scope, bind)
    return "(edge " + " ".join(parts) + ")"


def _expr(node: ex.ExprNode, scope: _Scope) -> str:
    if isinstance(node, ex.Literal):
        return clips_literal(node.value)
    if isinstance(node, ex.Var):
        return scope.value(node.name, bind=False)[0]
    if isinstance(node, ex.Attr):
        if node.attr in NODE_FIXED:
            raise Untranslatable(f"${node.var}.{node.attr}")
        return f"(c-attr {scope.slot(node.var, node.attr)})"
    assert isinstance(node, ex.Op)
    args = [_expr(a, scope) for a in node.args]
    if node.op in ("and", "or"):
        out = args[0]
        for a in args[1:]:
            out = f"(c-{node.op} {out} {a})"
        return out
    if node.op in ("not", "neg") and len(args) == 1:
        return f"(c-{node.op} {args[0]})"
    if node.op in _COMPARE and len(args) == 2:
        return f"({_COMPARE[node.op]} {args[0]} {args[1]})"
    raise Untranslatable(f"operator {node.op!r} in a guard")


def _refs(guards: Iterable[ex.Expr | None], node_vars: Iterable[str]) -> dict[str, set[str]]:
    """{node var: attributes the guards read} for the given node variables."""
    out: dict[str, set[str]] = {v: set() for v in node_vars}
    for g in guards:
        if g is not None:
            for var, attr in g.attr_refs:
                if var in out:
                    out[var].add(attr)
    return out


def translate(rule: Rule, clips_name: str) -> str:
    """The rule's left-hand side (match + before) as a CLIPS defrule with an empty RHS."""
    nodes, edges, negated, absent = _lhs(rule)
    attribute_names(rule)  # slot names
    top = _Scope("", nodes)
    refs = _refs([rule.match.where, *(np_.where for np_ in rule.match.nots)], nodes)
    ces: list[str] = []
    for i, (var, p) in enumerate(nodes.items()):
        ces.append(_node_ce(p, top, refs[var]))
        ces += [f"(test (neq {top.nodes[var]} {top.nodes[w]}))" for w in list(nodes)[:i]]
    ces += [_edge_ce(e, top, bind=True) for e in edges]
    if rule.match.where is not None:
        ces.append(f"(test (c-holds {_expr(rule.match.where.root, top)}))")
    ces += [f"(not {_edge_ce(e, top, bind=False)})" for e in negated]
    for a in absent:
        ces.append(f"(not (node (name {top.node(a.var)}) "
                   + " ".join(_attr_slots(a.attrs, top, bind=False)) + "))")
    for j, np_ in enumerate(rule.match.nots):
        local = _Scope(f"L{j}", np_.nodes, top)
        local_refs = _refs([np_.where], np_.nodes)
        inner: list[str] = []
        for i, (var, p) in enumerate(np_.nodes.items()):
            inner.append(_node_ce(p, local, local_refs[var]))
            others = [top.nodes[w] for w in nodes] + [local.nodes[w] for w in list(np_.nodes)[:i]]
            inner += [f"(test (neq {local.nodes[var]} {o}))" for o in others]
        inner += [_edge_ce(e, local, bind=True) for e in np_.edges]
        if np_.where is not None:
            inner.append(f"(test (c-holds {_expr(np_.where.root, local)}))")
        if not inner:
            raise Untranslatable("an empty 'not'")
        ces.append(f"(not {inner[0]})" if len(inner) == 1 else "(not (and " + " ".join(inner) + "))")
    return f"(defrule {clips_name}\n  " + "\n  ".join(ces) + "\n  =>)"


def translatable(rule: Rule) -> bool:
    try:
        translate(rule, "probe")
    except Untranslatable:
        return False
    return True


# ------------------------------------------------------------------ oracle --


def element_key(el: Node | Edge) -> tuple[str, ...]:
    return ("node", el.name) if isinstance(el, Node) else ("edge", *el.key)


class ClipsOracle:
    """CLIPS facts mirroring a DSR, and the translated rules' activations."""

    def __init__(self, rules_: list[Rule]) -> None:
        self.rules = rules_
        self.env = clips.Environment()
        node_slots, edge_slots = {"v"}, {"w"}
        for r in rules_:
            n, e = attribute_names(r)
            node_slots |= n
            edge_slots |= e
        self.node_slots, self.edge_slots = sorted(node_slots), sorted(edge_slots)
        self.env.build("(deftemplate node (slot name) (slot type) "
                       + " ".join(f"(slot {s} (default {ABSENT}))" for s in self.node_slots) + ")")
        self.env.build("(deftemplate edge (slot src) (slot dst) (slot label) "
                       + " ".join(f"(slot {s} (default {ABSENT}))" for s in self.edge_slots) + ")")
        for f in PRELUDE:
            self.env.build(f)
        self.texts = [translate(r, f"r{i}") for i, r in enumerate(rules_)]
        for text in self.texts:
            self.env.build(text)
        self.node_tpl = self.env.find_template("node")
        self.edge_tpl = self.env.find_template("edge")
        self.facts: dict[tuple[str, ...], Any] = {}  # element key -> CLIPS fact
        self.slots: dict[tuple[str, ...], dict[str, Any]] = {}
        self.by_index: dict[int, tuple[str, ...]] = {}

    # -------------------------------------------------------------- mirror --

    def fact_slots(self, el: Node | Edge) -> dict[str, Any]:
        if isinstance(el, Node):
            fixed: dict[str, Any] = {"name": el.name, "type": el.type}
            names = self.node_slots
        else:
            fixed = {"src": el.src, "dst": el.dst, "label": el.label}
            names = self.edge_slots
        return {**fixed, **{s: clips_value(el.attrs[s]) if s in el.attrs else clips.Symbol(ABSENT)
                            for s in names}}

    def _put(self, el: Node | Edge) -> None:
        key = element_key(el)
        assert key not in self.facts, f"{key} asserted twice"
        slots = self.fact_slots(el)
        fact = (self.node_tpl if isinstance(el, Node) else self.edge_tpl).assert_fact(**slots)
        self.facts[key], self.slots[key] = fact, slots
        self.by_index[fact.index] = key

    def _drop(self, key: tuple[str, ...], deleted: bool = False) -> None:
        fact = self.facts.pop(key, None)
        if fact is None:
            return
        del self.slots[key]
        del self.by_index[fact.index]
        fact.retract()
        if deleted and key[0] == "node":  # deleting a node deletes its edges
            for k in [k for k in self.facts if k[0] == "edge" and key[1] in k[1:3]]:
                self._drop(k)

    def attach(self, g: DSRGraph) -> None:
        for n in g.nodes.values():
            self._put(n)
        for e in g.edges.values():
            self._put(e)
        g.subscribe(self.process)

    def process(self, cs: ChangeSet) -> None:
        """Mirror a change set: retract what changed or went, then assert what is new."""
        for d in cs.deltas:  # an attribute update is a retract + an assert
            if d.old is not None:
                self._drop(element_key(d.old), deleted=d.new is None)
        for d in cs.deltas:
            if d.new is not None:
                self._put(d.new)

    def check_mirror(self, g: DSRGraph) -> None:
        """The CLIPS facts are exactly the DSR's content (the change sets were complete)."""
        want = {element_key(el): self.fact_slots(el) for el in (*g.nodes.values(), *g.edges.values())}
        assert self.slots == want, "CLIPS facts differ from the DSR: a change set missed a delta"
        assert sum(1 for _ in self.env.facts()) == len(want)

    # --------------------------------------------------------- activations --

    def activations(self, i: int) -> list[tuple[tuple[str, ...], ...]]:
        """The activations of rule ``i``, each as the sorted keys of the elements it stands on."""
        out = []
        for act in self.env.activations():
            if act.name != f"r{i}":
                continue
            facts = re.findall(r"f-(\d+)", str(act).split(":", 1)[1])
            out.append(tuple(sorted(self.by_index[int(f)] for f in facts)))
        return sorted(out)


def clarc_matches(m: Matcher, i: int) -> list[tuple[tuple[str, ...], ...]]:
    return sorted(tuple(sorted(element_key(el) for el in x.elements)) for x in m.matches(i))


def compare(m: Matcher, oracle: ClipsOracle, g: DSRGraph, history: list[Any]) -> None:
    oracle.check_mirror(g)
    for i, rule in enumerate(oracle.rules):
        ours, theirs = clarc_matches(m, i), oracle.activations(i)
        context = (f"rule {rule.name}; after changes {history}\n"
                   f"CLIPS:\n{oracle.texts[i]}\nDSR: {sorted(g.nodes.values(), key=repr)} "
                   f"{sorted(g.edges.values(), key=repr)}")
        assert len(ours) == len(theirs), (f"CLARC has {len(ours)} matches, CLIPS {len(theirs)} "
                                          f"activations; {context}")
        assert ours == theirs, f"same count, other elements; {context}"


def attach_both(rules_: list[Rule], g: DSRGraph) -> tuple[Matcher, ClipsOracle]:
    m = Matcher(rules_)
    m.attach(g)
    oracle = ClipsOracle(rules_)
    oracle.attach(g)
    return m, oracle


def one_rule(grammar: str) -> Rule:
    rule = loads_grammar(grammar).rules[0]
    assume(translatable(rule))
    return rule


# ----------------------------------------------------- richer random input --

RULE_VALUES = st.sampled_from([0, 1, 2, 1, 0, "a"])
YAML_VALUE = {0: "0", 1: "1", 2: "2", "a": "'a'"}
GUARD_LITERALS = ["0", "1", "2", "1.5", "'a'", "'b'", "null", "true"]
OPS = ["==", "!=", "<", "<=", ">", ">="]


@st.composite
def guards(draw: st.DrawFn, operands: list[str]) -> str:
    def operand() -> str:
        return draw(st.sampled_from(operands + GUARD_LITERALS))

    def comparison() -> str:
        if draw(st.integers(0, 9)) == 0:
            return operand()  # truthiness of a value
        return f"{operand()} {draw(st.sampled_from(OPS))} {operand()}"

    shape = draw(st.sampled_from(["cmp", "cmp", "not", "and", "or", "nested"]))
    if shape == "cmp":
        return comparison()
    if shape == "not":
        return f"not ({comparison()})"
    if shape == "nested":
        return f"not ({comparison()} or {comparison()}) and {comparison()}"
    return f"({comparison()}) {shape} ({comparison()})"


@st.composite
def rich_rules(draw: st.DrawFn) -> str:
    """One random rule (YAML), exercising more of the LHS than test_differential's rules."""
    k = draw(st.integers(1, 4))
    nv = [f"n{i}" for i in range(k)]
    attr_vars: list[str] = []

    def new_var() -> str:
        attr_vars.append(f"w{len(attr_vars)}")
        return attr_vars[-1]

    def value_term() -> str:
        kind = draw(st.sampled_from(["const", "const", "var", "reuse"]))
        if kind == "reuse" and attr_vars:
            return "$" + draw(st.sampled_from(attr_vars))
        if kind == "const":
            return YAML_VALUE[draw(RULE_VALUES)]
        return "$" + new_var()

    nodes, plain = {}, []
    for v in nv:
        t = draw(st.sampled_from(TYPES + [None]))
        if draw(st.integers(0, 9)) == 0:  # by name
            nodes[v] = "{type: %s, name: %s}" % (t or "null", draw(st.sampled_from(NAMES)))
            plain.append(v)
        elif draw(st.integers(0, 3)) == 0:
            nodes[v] = "{type: %s, attrs: {v: %s}}" % (t or "null", value_term())
        else:
            nodes[v] = t or "{}"
            plain.append(v)
    pairs = [(a, b) for a in nv for b in nv if a != b]
    edges, used = [], set()
    for _ in range(draw(st.integers(0, min(4, len(pairs))))):
        a, b = draw(st.sampled_from(pairs))
        label = draw(st.sampled_from(LABELS))
        if (a, b, label) in used:
            continue
        used.add((a, b, label))
        attr = " {w: %s}" % value_term() if draw(st.booleans()) else ""
        edges.append(f"{a} -{label}-> {b}{attr}")
    split = draw(st.integers(0, len(edges)))
    before = edges[split:]
    for v in plain:
        if draw(st.integers(0, 5)) == 0:
            before.append(f"{v} {{v: {value_term()}}}")
    negated_used = set()
    for _ in range(draw(st.integers(0, 2)) if pairs else 0):
        a, b = draw(st.sampled_from(pairs))
        label = draw(st.sampled_from(LABELS))
        if (a, b, label) in negated_used:
            continue
        negated_used.add((a, b, label))
        attr = ""
        if draw(st.integers(0, 2)) == 0:
            attr = " {w: %s}" % (("$" + draw(st.sampled_from(attr_vars))) if attr_vars and
                                 draw(st.booleans()) else YAML_VALUE[draw(RULE_VALUES)])
        before.append(f"!{a} -{label}-> {b}{attr}")
    if draw(st.integers(0, 5)) == 0:
        before.append(f"!{draw(st.sampled_from(nv))} {{v: {YAML_VALUE[draw(RULE_VALUES)]}}}")
    outer_operands = [f"${v}.v" for v in nv] + [f"${w}" for w in attr_vars]
    lines = ["agent: t", "rules:", "  - name: r", "    match:",
             "      nodes: {" + ", ".join(f"{v}: {t}" for v, t in nodes.items()) + "}"]
    if edges[:split]:
        lines.append("      edges: [" + ", ".join(f'"{e}"' for e in edges[:split]) + "]")
    if draw(st.integers(0, 2)) == 0:
        lines.append(f'      where: "{draw(guards(outer_operands))}"')
    nots = []
    for _ in range(draw(st.sampled_from([0, 1, 1, 1, 2]))):
        if pairs and draw(st.integers(0, 3)) == 0:
            a, b = draw(st.sampled_from(pairs))
            attr = " {w: %s}" % YAML_VALUE[draw(RULE_VALUES)] if draw(st.booleans()) else ""
            nots.append(f'"{a} -{draw(st.sampled_from(LABELS))}-> {b}{attr}"')
            continue
        zs = [f"z{i}" for i in range(draw(st.integers(1, 2)))]
        znodes = []
        for z in zs:
            t = draw(st.sampled_from(TYPES + [None]))
            if draw(st.integers(0, 3)) == 0:
                value = YAML_VALUE[draw(RULE_VALUES)]
                znodes.append(f"{z}: {{type: {t or 'null'}, attrs: {{v: {value}}}}}")
            else:
                znodes.append(f"{z}: {t or '{}'}")
        zedges, zused = [], set()
        ends = nv + zs
        for z in zs:
            for _ in range(draw(st.integers(0, 2))):
                other = draw(st.sampled_from([e for e in ends if e != z]))
                a, b = (z, other) if draw(st.booleans()) else (other, z)
                label = draw(st.sampled_from(LABELS))
                if (a, b, label) in zused:
                    continue
                zused.add((a, b, label))
                attr = ""
                kind = draw(st.integers(0, 5))
                if kind == 0:
                    attr = " {w: %s}" % YAML_VALUE[draw(RULE_VALUES)]
                elif kind == 1 and attr_vars:
                    attr = " {w: $%s}" % draw(st.sampled_from(attr_vars))
                elif kind == 2:
                    attr = " {w: $u0}"  # a local attribute variable
                zedges.append(f'"{a} -{label}-> {b}{attr}"')
        item = "{nodes: {" + ", ".join(znodes) + "}"
        if zedges:
            item += ", edges: [" + ", ".join(zedges) + "]"
        if draw(st.integers(0, 2)) == 0:
            item += f', where: "{draw(guards(outer_operands + [f"${z}.v" for z in zs]))}"'
        nots.append(item + "}")
    if nots:
        lines.append("      not: [" + ", ".join(nots) + "]")
    if before:
        lines.append("    before: [" + ", ".join(f'"{e}"' for e in before) + "]")
    return "\n".join(lines) + "\n"


NODE_VALUES = st.sampled_from([0, 1, 2, 0, 1, 2, 0, 1, 2, "a", True, 1.0])
single_change = st.one_of(
    st.tuples(st.just("node"), st.sampled_from(NAMES), st.sampled_from(TYPES), NODE_VALUES),
    st.tuples(st.just("del_node"), st.sampled_from(NAMES)),
    st.tuples(st.just("edge"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS), st.one_of(st.none(), NODE_VALUES)),
    st.tuples(st.just("del_edge"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS)),
    st.tuples(st.just("attr"), st.sampled_from(NAMES), NODE_VALUES),
    st.tuples(st.just("unset"), st.sampled_from(NAMES)),
    st.tuples(st.just("edge_attr"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS), NODE_VALUES),
    st.tuples(st.just("edge_unset"), st.sampled_from(NAMES), st.sampled_from(NAMES),
              st.sampled_from(LABELS)),
)
rich_seeds = st.tuples(  # for seeded_graph: six nodes, denser edges than test_differential's seeds
    st.lists(st.sampled_from(TYPES), min_size=6, max_size=6),
    st.lists(NODE_VALUES, min_size=6, max_size=6),
    st.lists(st.tuples(st.just("edge"), st.sampled_from(NAMES), st.sampled_from(NAMES),
                       st.sampled_from(LABELS), st.sampled_from([None, 0, 1, 2])),
             min_size=3, max_size=20))
rich_change = st.one_of(single_change, single_change, single_change,
                        st.tuples(st.just("tx"), st.lists(single_change, min_size=2, max_size=4)))


def apply_rich(g: DSRGraph, c: tuple) -> None:
    try:
        if c[0] == "tx":
            with g.transaction():  # one change set of several edits
                for x in c[1]:
                    apply_rich(g, x)
        elif c[0] == "unset":
            g.remove_node_attrs(c[1], "v")
        elif c[0] == "edge_attr":
            g.update_edge(c[1], c[2], c[3], w=c[4])
        elif c[0] == "edge_unset":
            g.remove_edge_attrs(c[1], c[2], c[3], "w")
        else:
            apply_change(g, c)
    except DSRError:
        pass  # rejected edits change nothing


# ------------------------------------------------------------- random tests --


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rules(), st.lists(change, min_size=1, max_size=25), seeds)
def test_differential_rules_agree_with_clips(grammar: str, changes: list, seed: tuple):
    """test_differential's random rules and changes: CLARC matches == CLIPS activations."""
    note(grammar)
    rule = one_rule(grammar)
    g = seeded_graph(seed)
    m, oracle = attach_both([rule], g)
    compare(m, oracle, g, [])
    for n, c in enumerate(changes):
        apply_change(g, c)
        compare(m, oracle, g, changes[:n + 1])


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rich_rules(), st.lists(rich_change, min_size=1, max_size=25), rich_seeds)
def test_rich_rules_agree_with_clips(grammar: str, changes: list, seed: tuple):
    """Several negations, two-local conjunctions, guards with type errors, attribute removal."""
    note(grammar)
    rule = one_rule(grammar)
    g = seeded_graph(seed)
    m, oracle = attach_both([rule], g)
    compare(m, oracle, g, [])
    for n, c in enumerate(changes):
        apply_rich(g, c)
        compare(m, oracle, g, changes[:n + 1])


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.one_of(rules(), rich_rules()), min_size=2, max_size=4),
       st.lists(rich_change, min_size=1, max_size=20), rich_seeds)
def test_shared_network_agrees_with_clips(grammars: list, changes: list, seed: tuple):
    """Rules compiled into one network (sharing nodes) each keep CLIPS's activations."""
    rules_ = [loads_grammar(text.replace("name: r", f"name: r{i}")).rules[0]
              for i, text in enumerate(grammars)]
    assume(all(map(translatable, rules_)))
    g = seeded_graph(seed)
    m, oracle = attach_both(rules_, g)
    compare(m, oracle, g, [])
    for n, c in enumerate(changes):
        apply_rich(g, c)
        compare(m, oracle, g, changes[:n + 1])


# ------------------------------------------------------ hand-written cases --

SPEECH = """\
agent: speech
rules:
  - name: start_speaking
    match:                                   # context: holds in all three states
      nodes: {robot: robot, speaking: status, test: test, part: test_part}
      edges: ["test -is_in-> part {text: $text}"]
      where: "$text != ''"
    before: ["robot -is_not-> speaking"]
    during: ["robot -is-> speaking"]         # published before the action starts
    action: say(text=$text)
    after:  ["robot -finish-> speaking"]     # published when the action ends
"""

SNAPSHOT = """\
dsr: 1
nodes:
  world:    {type: world}
  robot:    {type: robot, attrs: {battery: 0.8}}
  person:   {type: person}
  speaking: {type: status}
  test:     {type: test, attrs: {protocol: barthel}}
  part:     {type: test_part}
edges:
  - world -RT-> robot   {translation: [0, 0, 0], rotation: [0, 0, 0]}
  - world -RT-> person  {translation: [1.2, 0, 0], rotation: [0, 0, 3.1416]}
  - robot -is_with-> person
  - robot -is_not-> speaking
  - test -is_in-> part  {text: "Do you need help to eat?"}
"""


def counts(m: Matcher, oracle: ClipsOracle, g: DSRGraph) -> tuple[int, int]:
    compare(m, oracle, g, ["(hand-written)"])
    return len(m.matches(0)), len(oracle.activations(0))


def test_translation_of_start_speaking():
    text = translate(loads_grammar(SPEECH).rules[0], "r0")
    assert '(edge (src ?N_test) (dst ?N_part) (label "is_in") (text ?V_text&~ABSENT))' in text
    assert '(test (c-holds (c-ne ?V_text "")))' in text
    assert "(test (neq ?N_part ?N_robot))" in text


def test_start_speaking_on_design_snapshot():
    g = loads_snapshot(SNAPSHOT)
    m, oracle = attach_both([loads_grammar(SPEECH).rules[0]], g)
    assert counts(m, oracle, g) == (1, 1)
    g.update_edge("test", "part", "is_in", text="")  # nothing to say
    assert counts(m, oracle, g) == (0, 0)
    g.update_edge("test", "part", "is_in", text="Can you walk?")
    assert counts(m, oracle, g) == (1, 1)
    g.insert_node("answer", "status")  # a second status the robot is not in: no match yet
    assert counts(m, oracle, g) == (1, 1)
    g.insert_or_assign_edge("robot", "answer", "is_not")  # speaking may bind answer too
    assert counts(m, oracle, g) == (2, 2)
    with g.transaction():  # the robot starts speaking
        g.delete_edge("robot", "speaking", "is_not")
        g.insert_or_assign_edge("robot", "speaking", "is")
    assert counts(m, oracle, g) == (1, 1)
    g.remove_edge_attrs("test", "part", "is_in", "text")  # no text at all
    assert counts(m, oracle, g) == (0, 0)
    g.update_edge("test", "part", "is_in", text="Again")
    g.delete_node("answer")  # and its edge
    assert counts(m, oracle, g) == (0, 0)


NEGATED_EDGE = """\
agent: t
rules:
  - name: lonely
    match: {nodes: {a: a, b: b}}
    before: ["a -p-> b {w: $x}", "!b -q-> a", "!a -q-> b {w: $x}"]
"""


def test_negated_edges():
    g = DSRGraph()
    for name, t in (("a1", "a"), ("a2", "a"), ("b1", "b")):
        g.insert_node(name, t, v=0)
    g.insert_or_assign_edge("a1", "b1", "p", w=1)
    g.insert_or_assign_edge("a2", "b1", "p", w=2)
    m, oracle = attach_both([loads_grammar(NEGATED_EDGE).rules[0]], g)
    assert counts(m, oracle, g) == (2, 2)
    g.insert_or_assign_edge("b1", "a1", "q")  # blocks (a1, b1)
    assert counts(m, oracle, g) == (1, 1)
    g.insert_or_assign_edge("a2", "b1", "q", w=1)  # another value than $x = 2: no block
    assert counts(m, oracle, g) == (1, 1)
    g.update_edge("a2", "b1", "q", w=2)  # now it blocks (a2, b1)
    assert counts(m, oracle, g) == (0, 0)
    g.delete_edge("b1", "a1", "q")
    assert counts(m, oracle, g) == (1, 1)
    g.update_edge("a1", "b1", "p", w=2)  # $x changes; the match stays
    assert counts(m, oracle, g) == (1, 1)


NOT_CONJUNCTION = """\
agent: t
rules:
  - name: no_other_target
    match:
      nodes: {a: a, b: a}
      not: [{nodes: {z: a}, edges: ["a -p-> z"]}]
"""


def test_not_conjunction_locals_are_injective():
    g = DSRGraph()
    g.insert_node("x0", "a", v=0)
    g.insert_node("x1", "a", v=0)
    g.insert_or_assign_edge("x0", "x1", "p")
    m, oracle = attach_both([loads_grammar(NOT_CONJUNCTION).rules[0]], g)
    # (x0, x1): z must differ from a = x0 *and* b = x1, so x0 -p-> x1 does not block it.
    assert counts(m, oracle, g) == (2, 2)
    g.insert_node("x2", "a", v=0)
    g.insert_or_assign_edge("x0", "x2", "p")  # now z = x2 blocks (x0, x1), z = x1 blocks (x0, x2)
    assert counts(m, oracle, g) == (4, 4)
    g.delete_edge("x0", "x1", "p")  # (x0, x2) is free again
    assert counts(m, oracle, g) == (5, 5)
    g.delete_node("x2")
    assert counts(m, oracle, g) == (2, 2)


NOT_WITH_GUARD = """\
agent: t
rules:
  - name: no_higher
    match:
      nodes: {a: a}
      not: [{nodes: {z: {}}, edges: ["a -p-> z {w: $u}", "z -q-> a {w: $u}"],
             where: "$z.v == null or $z.v > $a.v"}]
"""


def test_not_conjunction_with_guard_and_local_value():
    g = DSRGraph()
    g.insert_node("x0", "a", v=1)
    g.insert_node("x1", "b", v=2)
    m, oracle = attach_both([loads_grammar(NOT_WITH_GUARD).rules[0]], g)
    assert counts(m, oracle, g) == (1, 1)
    with g.transaction():
        g.insert_or_assign_edge("x0", "x1", "p", w=5)
        g.insert_or_assign_edge("x1", "x0", "q", w=6)  # $u differs: no block
    assert counts(m, oracle, g) == (1, 1)
    g.update_edge("x1", "x0", "q", w=5)  # same $u, and 2 > 1: blocked
    assert counts(m, oracle, g) == (0, 0)
    g.update_node("x1", v=0)  # 0 > 1 is false
    assert counts(m, oracle, g) == (1, 1)
    g.remove_node_attrs("x1", "v")  # null (the left operand of 'or'): blocked again
    assert counts(m, oracle, g) == (0, 0)
    g.update_node("x1", v="high")  # 'high' > 1 is a type error: the guard is false
    assert counts(m, oracle, g) == (1, 1)


def test_untranslatable_constructs_are_refused():
    arith = loads_grammar('agent: t\nrules:\n  - name: r\n    match:\n      nodes: {a: a}\n'
                          '      where: "$a.v + 1 > 2"\n').rules[0]
    assert not translatable(arith)
    assert translatable(loads_grammar(NOT_WITH_GUARD).rules[0])
