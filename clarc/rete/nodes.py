"""The RETE network's nodes: joins (folded or not), guard filters, negations, NCCs, productions (see :mod:`clarc.rete.network`)."""

from __future__ import annotations

import operator
from typing import TYPE_CHECKING, Any, Callable, Iterable, Mapping

from clarc.rete.memories import AlphaMemory, BetaMemory, Test, Token
from clarc.rete.wmes import _NO_WME_READS, WME, FieldSpec, binder, distinct_test, left_getter, right_getter

if TYPE_CHECKING:
    from clarc.rete.network import Network


class JoinNode:
    """Joins tokens of ``parent`` with WMEs of ``alpha`` on equal keys.

    ``extract`` names what the WME binds ("src", "dst", "name" or "@attr",
    in the order of the new token positions), ``distinct`` the injectivity
    test (the token's node positions, and which new values are nodes),
    ``tests`` the other conditions.
    """

    tells_retract = False  # tree-based removal drops the tokens holding a retracted WME
    tells_removal = False  # the children of a removed token are removed with it
    wme_reads: Mapping[int, frozenset[str] | None] = _NO_WME_READS

    def __init__(self, parent: BetaMemory, alpha: AlphaMemory, left_key: tuple[int, ...],
                 right_key: FieldSpec, extract: FieldSpec, tests: tuple[Test, ...],
                 output: BetaMemory,
                 distinct: tuple[tuple[int, ...], tuple[int, ...]] | None = None,
                 reads: tuple[frozenset[str], frozenset[int]] = (frozenset(), frozenset())
                 ) -> None:
        output.source = self
        self.parent = parent
        self.alpha = alpha
        self.left_key = left_key
        self.right_key = right_key
        self.extract = extract
        self.tests = tests
        self.output = output
        self.depth = parent.depth + 1
        self._left = left_getter(left_key)
        self._right = right_getter(right_key)
        parent.add_index(left_key)
        alpha.add_index(right_key)
        self._extract = binder(extract)
        self._distinct = distinct_test(*distinct) if distinct and distinct[0] and distinct[1] else None
        self._alpha_index = alpha.indexes[right_key] if right_key else None
        self._parent_index = parent.indexes[left_key] if left_key else None
        # What the tests look at (for an element changing in place): the attributes of
        # the WME (tests, hash key), and the positions of the tokens (key, tests,
        # injectivity).
        self.test_attrs = reads[0] | {f[1:] for f in right_key if f.startswith("@")}
        self.reads = (reads[1] | {i if i >= 0 else ~i for i in left_key}
                      | set(distinct[0] if distinct else ()))
        # Where what the WME binds goes: (offset in the new values, attribute) per attribute.
        self.attr_binds = tuple((j, f[1:]) for j, f in enumerate(extract) if f.startswith("@"))
        self.bound_attrs = frozenset(attr for _, attr in self.attr_binds)

    def _bind(self, t: Token, w: WME) -> tuple[Any, ...] | None:
        """The token's values extended with what ``w`` binds, or None if the join fails."""
        new = self._extract(w)
        if new is None:
            return None
        vals = t.values
        if self._distinct is not None and not self._distinct(vals, new):
            return None
        for test in self.tests:
            if not test(t, w):
                return None
        return vals + new if new else vals

    def _emit(self, network: "Network", t: Token, w: WME) -> None:
        values = self._bind(t, w)
        if values is not None:
            self.output.insert_held(network, t, (w,), values, t.wmes + (w,))

    def _partners(self, key: Any) -> Iterable[WME]:
        index = self._alpha_index
        if index is None:
            return self.alpha.items.values()
        bucket = index.get(key)
        return bucket.values() if bucket else ()

    def _tokens(self, key: Any) -> Iterable[Token]:
        index = self._parent_index
        if index is None:
            return self.parent.tokens.keys()
        bucket = index.get(key)
        return bucket.keys() if bucket else ()

    def left_activate(self, network: "Network", t: Token) -> None:
        emit = self._emit
        for w in self._partners(self._left(t.values)):
            emit(network, t, w)

    def right_activate(self, network: "Network", w: WME) -> None:
        emit = self._emit
        for t in self._tokens(self._right(w)):
            emit(network, t, w)


# A folded node's test: (token values so far, node) -> bool.
FoldTest = Callable[[tuple[Any, ...], WME], bool]
# A folded endpoint: (edge field, node alpha memory, what it binds ("@attr"s), tests).
Fold = tuple[str, AlphaMemory, FieldSpec, tuple[FoldTest, ...]]


class FoldedJoinNode(JoinNode):
    """An edge join that also joins the edge's newly bound endpoint nodes.

    Each folded endpoint (``src`` and/or ``dst``) is checked against its
    node alpha memory by name, in the same step, so a token holds the edge
    and 0-2 nodes (``wmes`` in that order). It is registered under the edge
    only: a node's tokens here are found through its edges when it goes
    (:meth:`node_retract`), which is rarer than a token being made. The node
    alpha memories feed the join through :class:`FoldRole` (a node that
    arrives after its edges, or goes before them).
    """

    def __init__(self, parent: BetaMemory, alpha: AlphaMemory, left_key: tuple[int, ...],
                 right_key: FieldSpec, extract: FieldSpec, tests: tuple[Test, ...],
                 folds: tuple[Fold, ...], output: BetaMemory,
                 distinct: tuple[tuple[int, ...], tuple[int, ...]] | None = None,
                 reads: tuple[frozenset[str], frozenset[int]] = (frozenset(), frozenset()),
                 fold_reads: tuple[tuple[frozenset[str], frozenset[int]], ...] = ()) -> None:
        super().__init__(parent, alpha, left_key, right_key, extract, tests, output, distinct,
                         reads)
        self.folds = folds
        fold_reads = fold_reads or tuple((frozenset(), frozenset()) for _ in folds)
        self.fold_test_attrs = tuple(attrs for attrs, _ in fold_reads)
        self.reads = self.reads.union(*(positions for _, positions in fold_reads))
        # Per fold: (offset of its values after the parent's, (offset, attribute) per
        # attribute it binds), and its node's offset in the token's wmes after the parent's.
        offset = len(extract)
        binds = []
        for _, _, bind, _ in folds:
            binds.append(tuple((offset + j, f[1:]) for j, f in enumerate(bind)))
            offset += len(bind)
        self.fold_binds = tuple(binds)
        # The edge alpha memory's index on a folded endpoint is made when a
        # node first arrives while the memory holds edges (node_activate).
        self._folds = tuple((operator.attrgetter(fld), am.items, binder(bind) if bind else None,
                             tests_) for fld, am, bind, tests_ in folds)
        if all(b is None and not ts for _, _, b, ts in self._folds):
            if len(folds) == 1:
                self._emit = self._emit_one  # type: ignore[method-assign]
            elif len(folds) == 2:
                self._emit = self._emit_two  # type: ignore[method-assign]

    def _emit(self, network: "Network", t: Token, w: WME) -> None:
        values = self._bind(t, w)
        if values is None:
            return
        held: tuple[WME, ...] = (w,)
        for get, items, bind, tests in self._folds:
            n = items.get(get(w))
            if n is None:
                return
            for test in tests:
                if not test(values, n):
                    return
            if bind is not None:
                more = bind(n)
                if more is None:
                    return
                values = values + more
            held = held + (n,)
        self.output.insert_held(network, t, (w,), values, t.wmes + held)

    # The two common shapes, with _bind inlined (the inner loop of every join).

    def _emit_one(self, network: "Network", t: Token, w: WME) -> None:
        get, items = self._folds[0][:2]
        n = items.get(get(w))
        if n is None:
            return
        new = self._extract(w)
        if new is None:
            return
        vals = t.values
        if self._distinct is not None and not self._distinct(vals, new):
            return
        for test in self.tests:
            if not test(t, w):
                return
        self.output.insert_held(network, t, (w,), vals + new, t.wmes + (w, n))

    def _emit_two(self, network: "Network", t: Token, w: WME) -> None:
        (get0, items0, _, _), (get1, items1, _, _) = self._folds
        n0 = items0.get(get0(w))
        if n0 is None:
            return
        n1 = items1.get(get1(w))
        if n1 is None:
            return
        new = self._extract(w)
        if new is None:
            return
        vals = t.values
        if self._distinct is not None and not self._distinct(vals, new):
            return
        for test in self.tests:
            if not test(t, w):
                return
        self.output.insert_held(network, t, (w,), vals + new, t.wmes + (w, n0, n1))

    def _edges_at(self, roles: tuple[int, ...], name: str) -> Iterable[WME]:
        """The edges of this join's alpha memory with ``name`` at one of the roles'
        endpoints, each once (the same alpha memory in two roles: a loop edge)."""
        alpha = self.alpha
        done: list[str] = []
        for i in roles:
            fld = self.folds[i][0]
            spec = (fld,)
            if spec not in alpha.indexes:
                alpha.add_index(spec)  # made once, when first needed
            for w in alpha.lookup(spec, name):
                if not any(getattr(w, f) == name for f in done):
                    yield w
            done.append(fld)

    def node_activate(self, network: "Network", roles: tuple[int, ...], n: WME) -> None:
        if not self.alpha.items or not self.parent.tokens:
            return
        for w in list(self._edges_at(roles, n.name)):
            for t in self._tokens(self._right(w)):
                self._emit(network, t, w)

    def node_retract(self, network: "Network", roles: tuple[int, ...], n: WME) -> None:
        """Remove this join's tokens holding ``n`` (found through their edges)."""
        out = self.output
        if not out.tokens:
            return
        holders = network.wme_tokens
        doomed = [t for w in list(self._edges_at(roles, n.name))
                  for t in holders.get(w.wkey, ()) if t.memory is out]
        for t in doomed:
            if not t.dead:
                network.remove_token(t)


class FoldRole:
    """A node alpha memory's entry into a folded join (the roles it fills there)."""

    tells_retract = False  # told after the tokens registered under the node are gone
    fold_role = True  # what AlphaMemory.sort_successors looks for (memories.py cannot import this module)

    def __init__(self, join: FoldedJoinNode, roles: tuple[int, ...]) -> None:
        self.join = join
        self.roles = roles
        self.depth = join.depth
        self.test_attrs = frozenset().union(*(join.fold_test_attrs[i] for i in roles))
        self.bound_attrs = frozenset(attr for i in roles for _, attr in join.fold_binds[i])

    def right_activate(self, network: "Network", w: WME) -> None:
        self.join.node_activate(network, self.roles, w)

    def node_retract(self, network: "Network", w: WME) -> None:
        self.join.node_retract(network, self.roles, w)


class FilterNode:
    """Passes tokens for which a test (a compiled guard) holds."""

    tells_removal = False

    def __init__(self, parent: BetaMemory, test: Callable[[Token], bool], output: BetaMemory,
                 reads: frozenset[int] = frozenset(),
                 wme_reads: dict[int, frozenset[str] | None] | None = None) -> None:
        output.source = self
        self.parent = parent
        self.test = test
        self.output = output
        self.depth = parent.depth + 1
        self.reads = reads  # the token positions the test looks at
        self.wme_reads = {} if wme_reads is None else wme_reads  # wmes index -> attributes

    def left_activate(self, network: "Network", t: Token) -> None:
        if self.test(t):
            self.output.insert_held(network, t, (), t.values, t.wmes)


class NegativeNode:
    """Passes a token while no WME of ``alpha`` matches it (``!a -l-> b``)."""

    tells_retract = True
    tells_removal = True
    wme_reads: Mapping[int, frozenset[str] | None] = _NO_WME_READS

    def __init__(self, parent: BetaMemory, alpha: AlphaMemory, left_key: tuple[int, ...],
                 right_key: FieldSpec, tests: tuple[Test, ...], output: BetaMemory,
                 reads: tuple[frozenset[str], frozenset[int]] = (frozenset(), frozenset())
                 ) -> None:
        output.source = self
        self.test_attrs = reads[0]
        self.bound_attrs: frozenset[str] = frozenset()
        self.reads = reads[1] | set(left_key)
        self.parent = parent
        self.alpha = alpha
        self.left_key = left_key
        self.right_key = right_key
        self.tests = tests
        self.output = output
        self.depth = parent.depth + 1
        self.blockers: dict[Token, int] = {}
        self.passed: dict[Token, Token] = {}  # parent token -> its token in output
        self._left = left_getter(left_key)
        self._right = right_getter(right_key)
        parent.add_index(left_key)
        alpha.add_index(right_key)

    def _matches(self, t: Token, w: WME) -> bool:
        for test in self.tests:
            if not test(t, w):
                return False
        return True

    def left_activate(self, network: "Network", t: Token) -> None:
        key = self._left(t.values)
        n = sum(1 for w in self.alpha.lookup(self.right_key, key) if self._matches(t, w))
        self.blockers[t] = n
        if n == 0:
            self.passed[t] = self.output.insert_held(network, t, (), t.values, t.wmes)

    def right_activate(self, network: "Network", w: WME) -> None:
        key = self._right(w)
        for t in self.parent.lookup(self.left_key, key):
            if t in self.blockers and self._matches(t, w):
                self.blockers[t] += 1
                if self.blockers[t] == 1:
                    child = self.passed.pop(t, None)
                    if child is not None:
                        network.remove_token(child)

    def right_retract(self, network: "Network", w: WME) -> None:
        key = self._right(w)
        for t in self.parent.lookup(self.left_key, key):
            if t in self.blockers and not t.dead and self._matches(t, w):
                self.blockers[t] -= 1
                if self.blockers[t] == 0:
                    self.passed[t] = self.output.insert_held(network, t, (), t.values, t.wmes)

    def token_removed(self, network: "Network", t: Token) -> None:
        self.blockers.pop(t, None)
        self.passed.pop(t, None)


class NCCNode:
    """Passes a token while its negated sub-network has no result for it."""

    tells_removal = True
    reads: frozenset[int] = frozenset()  # its sub-network's nodes hang from the same parent
    wme_reads: Mapping[int, frozenset[str] | None] = _NO_WME_READS

    def __init__(self, parent: BetaMemory, output: BetaMemory) -> None:
        output.source = self
        self.parent = parent
        self.output = output
        self.depth = parent.depth + 1
        self.results: dict[Token, int] = {}
        self.passed: dict[Token, Token] = {}

    def left_activate(self, network: "Network", t: Token) -> None:
        # The sub-network hangs from the same parent and was activated first.
        if self.results.get(t, 0) == 0:
            self.passed[t] = self.output.insert_held(network, t, (), t.values, t.wmes)

    def token_removed(self, network: "Network", t: Token) -> None:
        self.results.pop(t, None)
        self.passed.pop(t, None)

    def result_added(self, network: "Network", owner: Token) -> None:
        n = self.results.get(owner, 0) + 1
        self.results[owner] = n
        if n == 1:
            child = self.passed.pop(owner, None)
            if child is not None:
                network.remove_token(child)

    def result_removed(self, network: "Network", owner: Token) -> None:
        n = self.results.get(owner, 0) - 1
        if n <= 0:
            self.results.pop(owner, None)
            if not owner.dead and owner in self.parent.tokens:
                self.passed[owner] = self.output.insert_held(network, owner, (), owner.values,
                                                             owner.wmes)
        else:
            self.results[owner] = n


class NCCPartner:
    """The end of a negated sub-network: tells its NCC node of results per owner."""

    tells_removal = True
    reads: frozenset[int] = frozenset()
    wme_reads: Mapping[int, frozenset[str] | None] = _NO_WME_READS

    def __init__(self, parent: BetaMemory, ncc: NCCNode, owner_distance: int) -> None:
        self.parent = parent
        self.ncc = ncc
        self.owner_distance = owner_distance  # tokens between a result and its owner
        self.depth = parent.depth + 1
        self.owner_of: dict[Token, Token] = {}

    def left_activate(self, network: "Network", t: Token) -> None:
        owner = t.ancestor(self.owner_distance)
        self.owner_of[t] = owner
        self.ncc.result_added(network, owner)

    def token_removed(self, network: "Network", t: Token) -> None:
        owner = self.owner_of.pop(t, None)
        if owner is not None:
            self.ncc.result_removed(network, owner)


class ProductionNode:
    """The end of a rule's chain: its tokens are the rule's matches.

    ``on_add(network, token)`` and ``on_remove(network, token)`` are called
    as the node's own ``left_activate`` and ``token_removed``.
    """

    tells_removal = True
    reads: frozenset[int] = frozenset()  # publication reads everything, but tests nothing
    wme_reads: Mapping[int, frozenset[str] | None] = _NO_WME_READS

    def __init__(self, parent: BetaMemory, rule_id: int,
                 on_add: Callable[["Network", Token], None],
                 on_remove: Callable[["Network", Token], None],
                 on_update: Callable[["Network", Token], None] | None = None) -> None:
        self.parent = parent
        self.rule_id = rule_id
        self.left_activate = on_add
        self.token_removed = on_remove
        self.token_updated = on_update
        self.depth = parent.depth + 1
