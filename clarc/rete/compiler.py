"""Compiling rule patterns into the RETE network.

A rule's left-hand side (``match`` + the positive elements of ``before``)
becomes a chain of joins: edges first, in file order but always preferring
one that shares a bound variable, each joined in one step with the nodes
of its newly bound endpoints (looked up by name in their alpha memories,
see :class:`FoldedJoinNode`), then the nodes no edge reaches. Guards are placed as soon as their variables are bound; negations
(``!a -l-> b`` in ``before``, ``match.not``) as soon as their outer
variables are. Alpha memories, joins and filters are shared between rules
whose chains start alike.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from clarc.dsr import values
from clarc.dsr.changes import Node
from clarc.errors import ExprError
from clarc.grammar.expr import Expr, tree
from clarc.grammar.expr.tree import walk
from clarc.grammar.model import Const, EdgePattern, NodeAttrs, NodePattern, NotPattern, Ref, Rule, Term, Var
from clarc.rete.network import (MISSING, AlphaMemory, BetaMemory, FilterNode, FoldedJoinNode, FoldRole, JoinNode,
                                NCCNode, NCCPartner, NegativeNode, Network, ProductionNode, Token, freeze)


@dataclass
class Layout:
    """Where each variable of a chain lives in a token."""

    pos: dict[str, int] = field(default_factory=dict)  # var -> index in token.values
    node_wme: dict[str, int] = field(default_factory=dict)  # node var -> index in token.wmes
    node_vars: set[str] = field(default_factory=set)
    n_values: int = 0
    n_wmes: int = 0

    def copy(self) -> "Layout":
        return Layout(dict(self.pos), dict(self.node_wme), set(self.node_vars), self.n_values,
                      self.n_wmes)

    def node_positions(self) -> tuple[int, ...]:
        return tuple(sorted(self.pos[v] for v in self.node_vars))

    def env_builder(self, names: set[str]) -> Callable[[Token], dict[str, Any]]:
        """token -> {var: Node or value} for the variables in ``names``."""
        from_wmes = [(v, self.node_wme[v]) for v in sorted(names) if v in self.node_wme]
        from_values = [(v, self.pos[v]) for v in sorted(names)
                       if v not in self.node_wme and v in self.pos]
        # The shapes guards have most (one or two variables) without a loop: this
        # runs for every partial match that reaches a guard.
        if not from_values and len(from_wmes) == 1:
            v0, i0 = from_wmes[0]
            return lambda t: {v0: t.wmes[i0]}
        if not from_values and len(from_wmes) == 2:
            (v0, i0), (v1, i1) = from_wmes
            return lambda t: {v0: t.wmes[i0], v1: t.wmes[i1]}
        if not from_wmes and len(from_values) == 1:
            v0, i0 = from_values[0]
            return lambda t: {v0: t.values[i0]}

        def env(t: Token) -> dict[str, Any]:
            wmes, vals = t.wmes, t.values
            d = {}
            for v, i in from_wmes:
                d[v] = wmes[i]
            for v, i in from_values:
                d[v] = vals[i]
            return d
        return env


@dataclass
class Reads:
    """What a node's tests look at: attributes of the WME it joins, positions of tokens.

    The network changes an element in place only where no test looks at what
    changed (:meth:`~clarc.rete.network.Network.update_wme`).
    """

    attrs: set[str] = field(default_factory=set)
    positions: set[int] = field(default_factory=set)

    def frozen(self) -> tuple[frozenset[str], frozenset[int]]:
        return frozenset(self.attrs), frozenset(self.positions)


def _const_tests(attrs: dict[str, Term]) -> tuple[tuple[str, Any], ...]:
    return tuple(sorted((k, t.value) for k, t in attrs.items() if isinstance(t, Const)))


def _const_key(tests: tuple[tuple[str, Any], ...]) -> tuple[Any, ...]:
    return tuple((k, freeze(v)) for k, v in tests)


def _attr_test(tests: tuple[tuple[str, Any], ...]) -> Callable[[Any], bool]:
    def ok(w: Any) -> bool:
        attrs = w.attrs
        for k, v in tests:
            got = attrs.get(k, MISSING)
            if got is MISSING or not values.equal(got, v):
                return False
        return True
    return ok


class ChainBuilder:
    """Builds one chain of the network, step by step, sharing what exists."""

    def __init__(self, network: Network, memory: BetaMemory | None = None,
                 layout: Layout | None = None) -> None:
        self.net = network
        self.memory = memory or network.root
        self.layout = layout or Layout()

    # ------------------------------------------------------------ alpha --

    def edge_alpha(self, label: str, attrs: dict[str, Term]) -> AlphaMemory:
        tests = _const_tests(attrs)
        check = _attr_test(tests)
        return self.net.alpha_memory("edge", label, tests, ("edge", label, _const_key(tests)),
                                     check if tests else None)

    def node_alpha(self, p: NodePattern) -> AlphaMemory:
        tests = _const_tests(p.attrs)
        check_attrs = _attr_test(tests)
        type_, name = p.type, p.name

        def check(w: Any) -> bool:
            return (name is None or w.name == name) and (not tests or check_attrs(w))
        return self.net.alpha_memory("node", type_, tests, ("node", type_, name, _const_key(tests)),
                                     check if name is not None or tests else None)

    # ------------------------------------------------------------- joins --

    def _output(self, shared_key: Any) -> tuple[BetaMemory, Any] | None:
        node = self.net.shared.get(shared_key)
        if node is not None:
            return node.output, node
        return None

    def _attr_binds(self, attrs: dict[str, Term], sig: list[Any], extract: list[Any],
                    tests: list[Any], new_vars: list[str],
                    keys: tuple[list[int], list[str]] | None = None,
                    on_values: bool = False, reads: Reads | None = None) -> None:
        """Variables in attribute positions: bind new ones, test bound ones.

        A bound attribute variable also joins by hash (``keys``: token
        positions and WME fields); the equality test stays, for the DSR's
        value semantics (``True`` is not ``1``). With ``on_values`` the tests
        take the token's values so far instead of the token (folded nodes).
        ``reads`` collects what the tests look at.
        """
        reads = reads if reads is not None else Reads()
        first_key: dict[str, str] = {}
        for k, t in attrs.items():
            if isinstance(t, Ref):
                raise ValueError(f"${t.var}.{t.attr} cannot be used in a pattern; "
                                 "bind a variable and compare in 'where'")
            if not isinstance(t, Var):
                continue
            if t.name in self.layout.pos:
                i = self.layout.pos[t.name]
                if keys is not None and t.name not in self.layout.node_vars:
                    keys[0].append(~i)
                    keys[1].append(f"@{k}")
                if on_values:
                    if t.name in self.layout.node_vars:
                        tests.append(lambda vals, w, i=i, k=k: w.attrs.get(k, MISSING) == vals[i])
                    else:
                        tests.append(lambda vals, w, i=i, k=k: values.equal(
                            w.attrs.get(k, MISSING), vals[i]))
                elif t.name in self.layout.node_vars:
                    tests.append(lambda tok, w, i=i, k=k: w.attrs.get(k, MISSING) == tok.values[i])
                else:
                    tests.append(lambda tok, w, i=i, k=k: values.equal(w.attrs.get(k, MISSING),
                                                                       tok.values[i]))
                sig.append(("test-attr", k, i))
                reads.attrs.add(k)
                reads.positions.add(i)
            elif t.name in first_key:
                k0 = first_key[t.name]
                reads.attrs.update((k, k0))
                tests.append(lambda tok, w, k=k, k0=k0: values.equal(w.attrs.get(k, MISSING),
                                                                     w.attrs.get(k0, MISSING)))
                sig.append(("same-attr", k, k0))
            else:
                first_key[t.name] = k
                extract.append(f"@{k}")
                sig.append(("bind-attr", k))
                new_vars.append(t.name)

    def _finish_join(self, alpha: AlphaMemory, left_key: tuple[int, ...], right_key: tuple[str, ...],
                     extract: list[Any], tests: list[Any], sig: list[Any], new_vars: list[str],
                     new_node_vars: set[str], wme_var: str | None, reads: Reads) -> None:
        key = ("join", id(self.memory), id(alpha), left_key, right_key, tuple(sig))
        found = self._output(key)
        if found is None:
            positions = self.layout.node_positions()
            n_new_nodes = tuple(i for i, v in enumerate(new_vars) if v in new_node_vars)
            out = BetaMemory(self.memory.depth + 1, ())
            node = JoinNode(self.memory, alpha, left_key, right_key, tuple(extract), tuple(tests),
                            out, (positions, n_new_nodes), reads.frozen())
            self.net.shared[key] = node
            self.net.attach(node, self.memory, alpha)
        else:
            out = found[0]
        for v in new_vars:
            self.layout.pos[v] = self.layout.n_values
            self.layout.n_values += 1
            if v in new_node_vars:
                self.layout.node_vars.add(v)
        if wme_var is not None:
            self.layout.node_wme[wme_var] = self.layout.n_wmes
        self.layout.n_wmes += 1
        self.memory = out

    def edge(self, e: EdgePattern) -> list[str]:
        """Join an edge; returns the endpoint variables it binds anew."""
        alpha = self.edge_alpha(e.label, e.attrs)
        left, right, extract, tests, sig, new_vars = [], [], [], [], [], []
        new_nodes: set[str] = set()
        for var, fld in ((e.src, "src"), (e.dst, "dst")):
            if var in self.layout.pos:
                left.append(self.layout.pos[var])
                right.append(fld)
            else:
                extract.append(fld)
                sig.append(("bind", fld))
                new_vars.append(var)
                new_nodes.add(var)
        reads = Reads()
        self._attr_binds(e.attrs, sig, extract, tests, new_vars, (left, right), reads=reads)
        self._finish_join(alpha, tuple(left), tuple(right), extract, tests, sig, new_vars,
                          new_nodes, None, reads)
        return [v for v in (e.src, e.dst) if v in new_nodes]

    def edge_folded(self, e: EdgePattern, node_pattern: Callable[[str], NodePattern]) -> None:
        """Join an edge and, in the same step, the nodes of its new endpoints.

        The same matches, token layout and tests as :meth:`edge` followed by
        :meth:`node` on each new endpoint, but one token instead of up to
        three (the endpoints' alpha memories are looked up by name).
        """
        lay = self.layout
        positions = lay.node_positions()
        alpha = self.edge_alpha(e.label, e.attrs)
        left, right, extract, tests, sig, new_vars = [], [], [], [], [], []
        new_nodes: set[str] = set()
        for var, fld in ((e.src, "src"), (e.dst, "dst")):
            if var in lay.pos:
                left.append(lay.pos[var])
                right.append(fld)
            else:
                extract.append(fld)
                sig.append(("bind", fld))
                new_vars.append(var)
                new_nodes.add(var)
        reads = Reads()
        self._attr_binds(e.attrs, sig, extract, tests, new_vars, (left, right), reads=reads)
        n_new_nodes = tuple(i for i, v in enumerate(new_vars) if v in new_nodes)
        for v in new_vars:
            lay.pos[v] = lay.n_values
            lay.n_values += 1
            if v in new_nodes:
                lay.node_vars.add(v)
        lay.n_wmes += 1
        folds: list[Any] = []
        fold_sig: list[Any] = []
        fold_reads: list[tuple[frozenset[str], frozenset[int]]] = []
        for var, fld in ((e.src, "src"), (e.dst, "dst")):
            if var not in new_nodes:
                continue
            p = node_pattern(var)
            n_alpha = self.node_alpha(p)
            n_extract: list[Any] = []
            n_tests: list[Any] = []
            n_sig: list[Any] = []
            n_vars: list[str] = []
            n_reads = Reads()
            self._attr_binds(p.attrs, n_sig, n_extract, n_tests, n_vars, None, on_values=True,
                             reads=n_reads)
            fold_reads.append(n_reads.frozen())
            for v in n_vars:
                lay.pos[v] = lay.n_values
                lay.n_values += 1
            lay.node_wme[var] = lay.n_wmes
            lay.n_wmes += 1
            folds.append((fld, n_alpha, tuple(n_extract), tuple(n_tests)))
            fold_sig.append((fld, id(n_alpha), tuple(n_sig)))
        key = ("fjoin", id(self.memory), id(alpha), tuple(left), tuple(right), tuple(sig),
               tuple(fold_sig))
        found = self._output(key)
        if found is not None:
            self.memory = found[0]
            return
        out = BetaMemory(self.memory.depth + 1, ())
        node = FoldedJoinNode(self.memory, alpha, tuple(left), tuple(right), tuple(extract),
                              tuple(tests), tuple(folds), out, (positions, n_new_nodes),
                              reads.frozen(), tuple(fold_reads))
        self.net.shared[key] = node
        by_alpha: dict[int, tuple[AlphaMemory, list[int]]] = {}
        for i, f in enumerate(folds):
            by_alpha.setdefault(id(f[1]), (f[1], []))[1].append(i)
        for n_alpha, roles in by_alpha.values():
            n_alpha.successors.append(FoldRole(node, tuple(roles)))
            n_alpha.sort_successors()
        self.net.attach(node, self.memory, alpha)
        self.memory = out

    def node(self, p: NodePattern) -> None:
        """Join a node: on its name if an edge bound it, else as a cross product."""
        alpha = self.node_alpha(p)
        left, right, extract, tests, sig, new_vars = [], [], [], [], [], []
        new_nodes: set[str] = set()
        if p.var in self.layout.pos:
            left.append(self.layout.pos[p.var])
            right.append("name")
        else:
            extract.append("name")
            sig.append(("bind", "name"))
            new_vars.append(p.var)
            new_nodes.add(p.var)
        reads = Reads()
        self._attr_binds(p.attrs, sig, extract, tests, new_vars, (left, right), reads=reads)
        self._finish_join(alpha, tuple(left), tuple(right), extract, tests, sig, new_vars,
                          new_nodes, p.var, reads)

    def guard(self, expr: Expr) -> None:
        env = self.layout.env_builder(set(expr.variables))
        fn = expr.compile()

        def test(t: Token) -> bool:
            try:
                return bool(fn(env(t)))
            except ExprError:
                return False  # a guard that cannot be evaluated does not hold
        key = ("filter", id(self.memory), expr.text, tuple(sorted(
            (v, self.layout.node_wme.get(v, -1), self.layout.pos.get(v, -1)) for v in expr.variables)))
        found = self._output(key)
        if found is None:
            out = BetaMemory(self.memory.depth + 1, ())
            node = FilterNode(self.memory, test, out, *self._guard_reads(expr))
            self.net.shared[key] = node
            self.net.attach(node, self.memory)
        else:
            out = found[0]
        self.memory = out

    def _guard_reads(self, expr: Expr) -> tuple[frozenset[int], dict[int, frozenset[str] | None]]:
        """What a guard looks at: token positions, and attributes of bound nodes (all of a
        node's, ``None``, when the guard uses the node itself, not only ``$node.attr``)."""
        lay = self.layout
        positions = frozenset(lay.pos[v] for v in expr.variables
                              if v not in lay.node_wme and v in lay.pos)
        whole = {n.name for n in walk(expr.root) if isinstance(n, tree.Var)}
        wmes: dict[int, frozenset[str] | None] = {}
        for v in expr.variables:
            if v in lay.node_wme:
                i = lay.node_wme[v]
                wmes[i] = None if v in whole else frozenset(
                    a for var, a in expr.attr_refs if var == v)
        return positions, wmes

    def node_attrs_absent(self, el: NodeAttrs) -> None:
        """``!var {k: v}``: the bound node does not have all these values."""
        idx = self.layout.node_wme[el.var]
        checks = []
        positions: set[int] = set()
        for k, t in el.attrs.items():
            if isinstance(t, Const):
                checks.append((k, lambda tok, v=t.value: v))
            elif isinstance(t, Var):
                i = self.layout.pos[t.name]
                positions.add(i)
                checks.append((k, lambda tok, i=i: tok.values[i]))

        def test(t: Token) -> bool:
            attrs = t.wmes[idx].attrs
            return not all(k in attrs and values.equal(attrs[k], get(t)) for k, get in checks)
        out = BetaMemory(self.memory.depth + 1, ())
        self.net.attach(FilterNode(self.memory, test, out, frozenset(positions),
                                   {idx: frozenset(el.attrs)}), self.memory)
        self.memory = out

    def negated_edge(self, e: EdgePattern) -> None:
        """``!a -l-> b {...}`` with both ends bound: a negative node."""
        alpha = self.edge_alpha(e.label, e.attrs)
        left = (self.layout.pos[e.src], self.layout.pos[e.dst])
        right = ("src", "dst")
        tests, sig = [], []
        reads = Reads()
        local: dict[str, str] = {}  # an unbound variable -> the attribute it first stands for
        for k, t in e.attrs.items():
            if isinstance(t, Var):
                reads.attrs.add(k)
                if t.name in self.layout.pos:
                    i = self.layout.pos[t.name]
                    reads.positions.add(i)
                    tests.append(lambda tok, w, i=i, k=k: values.equal(w.attrs.get(k, MISSING),
                                                                       tok.values[i]))
                    sig.append(("test-attr", k, i))
                elif t.name in local:  # the same unbound variable again: the same value (unified)
                    first = local[t.name]
                    tests.append(lambda tok, w, k=k, first=first: k in w.attrs and values.equal(
                        w.attrs[k], w.attrs[first]))
                    sig.append(("same-attr", k, first))
                else:  # an unbound variable under '!': any value, but the attribute exists
                    local[t.name] = k
                    tests.append(lambda tok, w, k=k: k in w.attrs)
                    sig.append(("has-attr", k))
        key = ("neg", id(self.memory), id(alpha), left, right, tuple(sig))
        found = self._output(key)
        if found is None:
            out = BetaMemory(self.memory.depth + 1, ())
            node = NegativeNode(self.memory, alpha, left, right, tuple(tests), out,
                                reads.frozen())
            self.net.shared[key] = node
            self.net.attach(node, self.memory, alpha)
        else:
            out = found[0]
        self.memory = out

    def ncc(self, np_: NotPattern) -> None:
        """A negated conjunction (``match.not`` with local variables or a guard)."""
        parent = self.memory
        sub = ChainBuilder(self.net, parent, self.layout.copy())
        build_positive(sub, np_.nodes, list(np_.edges), [np_.where] if np_.where else [])
        ncc = NCCNode(parent, BetaMemory(parent.depth + 1, ()))
        partner = NCCPartner(sub.memory, ncc, sub.memory.depth - parent.depth)
        self.net.attach(partner, sub.memory)
        self.net.attach(ncc, parent)
        self.memory = ncc.output


def build_positive(b: ChainBuilder, nodes: dict[str, NodePattern], edges: list[EdgePattern],
                   guards: list[Expr], on_bound: Callable[[], None] | None = None) -> None:
    """Join ``edges`` and ``nodes`` into ``b``'s chain, guards as early as possible."""
    pending_guards = list(guards)

    def place_guards() -> None:
        for g in list(pending_guards):
            if all(v in b.layout.node_wme or (v in b.layout.pos and v not in b.layout.node_vars)
                   for v in g.variables):
                b.guard(g)
                pending_guards.remove(g)
        if on_bound is not None:
            on_bound()

    def node_pattern(var: str) -> NodePattern:
        return nodes.get(var) or NodePattern(var, None)

    remaining = list(edges)
    while remaining:
        pick = next((e for e in remaining if e.src in b.layout.pos or e.dst in b.layout.pos),
                    remaining[0])
        remaining.remove(pick)
        if pick.src != pick.dst:
            b.edge_folded(pick, node_pattern)
        else:
            for var in b.edge(pick):
                b.node(node_pattern(var))
        place_guards()
    for var, p in nodes.items():
        if var not in b.layout.node_wme:
            b.node(p)
            place_guards()
    place_guards()
    if pending_guards:  # only variables not bound by this chain: a loader bug
        raise ValueError(f"guard {pending_guards[0].text!r} uses unbound variables")


@dataclass
class CompiledChain:
    production: ProductionNode
    layout: Layout
    attr_vars: tuple[str, ...]

    def match_key(self) -> Callable[[Token], tuple[Any, ...]]:
        """``token -> the identity of its match``: its values, the attribute variables'
        frozen (:func:`~clarc.rete.network.freeze`).

        The values name every node variable's node and hold every attribute
        variable's value, which fixes every element the match stands on (an
        edge is its two nodes and the pattern's label). Most values are their
        own frozen form: then the key is the token's values tuple itself.
        """
        attr_pos = tuple(self.layout.pos[v] for v in self.attr_vars)
        if not attr_pos:
            return _values_of
        attr_set = frozenset(attr_pos)

        def key(t: Token) -> tuple[Any, ...]:
            vals = t.values
            for p in attr_pos:
                x = vals[p]
                tx = type(x)
                if not (tx is str or tx is int or x is None or (tx is float and x == x)):
                    return tuple(freeze(y) if i in attr_set else y for i, y in enumerate(vals))
            return vals
        return key


def _values_of(t: Token) -> tuple[Any, ...]:
    return t.values


def compile_lhs(network: Network, rule: Rule, rule_id: int,
                on_add: Callable[[Network, Token], None],
                on_remove: Callable[[Network, Token], None], *,
                state: str = "before",
                on_update: Callable[[Network, Token], None] | None = None) -> CompiledChain:
    """Compile ``match`` + the positive elements of a state (``before`` by default).

    The chain's production node is made but not attached: the caller attaches
    it (``network.attach(chain.production, chain.production.parent)``) once it
    can take the matches already there.
    """
    st = getattr(rule, state) if state != "before" else rule.before
    if st is None:
        st = rule.before
    nodes = {v: p for v, p in rule.match.nodes.items()}
    edges = list(rule.match.edges)
    negated_edges: list[EdgePattern] = []
    absent_attrs: list[NodeAttrs] = []
    for el in st.elements:
        if isinstance(el, EdgePattern):
            if el.negated:
                negated_edges.append(el)
            elif all(el.key != e.key for e in edges):
                edges.append(el)
            else:  # the context edge, with the state's attribute values
                edges = [el if e.key == el.key else e for e in edges]
        else:
            if el.negated:
                absent_attrs.append(el)
            else:
                base = nodes.get(el.var) or NodePattern(el.var, None)
                nodes[el.var] = NodePattern(base.var, base.type, base.name,
                                            {**base.attrs, **el.attrs}, base.mark)
    b = ChainBuilder(network)
    pending_negs: list[Any] = list(negated_edges) + list(absent_attrs) + list(rule.match.nots)

    def outer_vars(n: Any) -> set[str]:
        if isinstance(n, EdgePattern):
            return {n.src, n.dst} | {t.name for t in n.attrs.values() if isinstance(t, Var)
                                     and t.name in bound_attr_vars(rule)}
        if isinstance(n, NodeAttrs):
            return {n.var} | {t.name for t in n.attrs.values() if isinstance(t, Var)}
        inner = set(n.nodes)
        used = {x for e in n.edges for x in (e.src, e.dst)} - inner
        used |= {t.name for e in n.edges for t in e.attrs.values()
                 if isinstance(t, Var) and t.name in bound_attr_vars(rule)}
        if n.where is not None:
            used |= set(n.where.variables) - inner
        return used

    def place_negs(final: bool = False) -> None:
        for n in list(pending_negs):
            if isinstance(n, NotPattern) and n.nodes and not final:
                # Local variables are injective with every variable of the match
                # (as in graph transformation), so they wait for all of them.
                continue
            need = outer_vars(n)
            if all(v in b.layout.node_wme or (v in b.layout.pos and v not in b.layout.node_vars)
                   for v in need):
                pending_negs.remove(n)
                if isinstance(n, EdgePattern):
                    b.negated_edge(n)
                elif isinstance(n, NodeAttrs):
                    b.node_attrs_absent(n)
                elif not n.nodes and len(n.edges) == 1 and n.where is None:
                    b.negated_edge(n.edges[0])
                else:
                    b.ncc(n)

    place_negs()
    build_positive(b, nodes, edges, [rule.match.where] if rule.match.where else [], place_negs)
    place_negs(final=True)
    if pending_negs:
        raise ValueError(f"rule {rule.name}: a negation uses variables no positive pattern binds")
    production = ProductionNode(b.memory, rule_id, on_add, on_remove, on_update)
    attr_vars = tuple(sorted(v for v in b.layout.pos if v not in b.layout.node_vars))
    return CompiledChain(production, b.layout, attr_vars)


def bound_attr_vars(rule: Rule) -> set[str]:
    """Attribute variables the positive pattern binds (as the negations see them)."""
    out: set[str] = set()
    for p in rule.match.nodes.values():
        out |= {t.name for t in p.attrs.values() if isinstance(t, Var)}
    for e in rule.match.edges:
        out |= {t.name for t in e.attrs.values() if isinstance(t, Var)}
    for el in rule.before.elements:
        if not el.negated:
            out |= {t.name for t in el.attrs.values() if isinstance(t, Var)}
    return out


def bindings_of(chain: CompiledChain, wmes: tuple[Any, ...], vals: tuple[Any, ...]
                ) -> dict[str, Any]:
    """{var: Node} for node variables and {var: value} for attribute variables,
    of a token's ``wmes`` and ``values``."""
    out: dict[str, Any] = {v: wmes[i] for v, i in chain.layout.node_wme.items()}
    pos = chain.layout.pos
    for v in chain.attr_vars:
        out[v] = vals[pos[v]]
    return out


def is_node(x: Any) -> bool:
    return isinstance(x, Node)
