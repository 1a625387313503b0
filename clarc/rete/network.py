"""The RETE network: alpha memories, hash-indexed beta memories, joins,
negative and NCC (negated conjunction) nodes, guard filters, productions.

Working memory elements (WMEs) are the DSR's immutable :class:`Node` and
:class:`Edge` values, identified by their key (a node's name, an edge's
``(src, dst, label)``). An update of an element is a retraction of the old
value and an assertion of the new one.

Tokens are partial matches: a tuple of bound values (positions fixed at
compile time) and the tuple of WMEs joined so far. Removal is tree-based: a
token knows its children, and a WME knows the tokens that hold it, so a
retraction removes exactly the matches it invalidates without re-joining.

Every filtering node (join, negative, NCC, filter) writes into exactly one
:class:`BetaMemory`; beta memories keep a hash index per join key their
children ask for, and alpha memories per WME field, so a join looks up only
the partners with equal join values (node identity first).
"""

from __future__ import annotations

import functools
import operator
from typing import Any, Callable, Iterable

from clarc.dsr.changes import Node

WME = Any  # Node | Edge
Key = Any  # node name | edge key
MISSING = object()

FieldSpec = tuple[str, ...]  # WME fields making an index key: "name", "src", "dst"


def wme_key(w: WME) -> tuple[str, Key]:
    return w.wkey  # type: ignore[no-any-return]  # precomputed by Node / Edge


def freeze(v: Any) -> Any:
    """A hashable, comparable stand-in for an attribute value (join keys, match keys)."""
    if isinstance(v, list):
        return tuple(freeze(x) for x in v)
    if hasattr(v, "tobytes") and hasattr(v, "dtype"):
        return ("ndarray", str(v.dtype), v.shape, v.tobytes())
    if isinstance(v, bool):
        return ("bool", v)  # True == 1 in Python, not in the DSR
    if isinstance(v, float) and v != v:
        return ("nan",)  # NaN equals NaN in the DSR (values.equal), never as a dict key
    return v


# Join keys. A WME field spec holds "src", "dst", "name" or "@attr" (an
# attribute's value, frozen); a token spec holds positions in token.values,
# ~i for a position whose value must be frozen (an attribute variable).
@functools.lru_cache(maxsize=None)
def right_getter(spec: FieldSpec) -> Callable[[WME], tuple[Any, ...]]:
    parts: list[Callable[[WME], Any]] = []
    for f in spec:
        if f.startswith("@"):
            parts.append(lambda w, k=f[1:]: freeze(w.attrs.get(k, MISSING)))
        else:
            parts.append(operator.attrgetter(f))
    if len(parts) == 1:
        only = parts[0]
        return lambda w: (only(w),)
    if len(parts) == 2:
        a, b = parts
        return lambda w: (a(w), b(w))
    return lambda w: tuple(p(w) for p in parts)


@functools.lru_cache(maxsize=None)
def left_getter(spec: tuple[int, ...]) -> Callable[[tuple[Any, ...]], tuple[Any, ...]]:
    if all(i >= 0 for i in spec):
        if len(spec) == 1:
            i0 = spec[0]
            return lambda values: (values[i0],)
        return operator.itemgetter(*spec) if len(spec) > 1 else (lambda values: ())  # type: ignore[return-value]
    return lambda values: tuple(values[i] if i >= 0 else freeze(values[~i]) for i in spec)


class Token:
    """A partial match; ``values`` by compile-time position, ``wmes`` in join order."""

    __slots__ = ("parent", "held", "values", "wmes", "memory", "children", "dead")

    def __init__(self, parent: "Token | None", held: tuple[WME, ...], values: tuple[Any, ...],
                 wmes: tuple[WME, ...], memory: "BetaMemory") -> None:
        self.parent = parent
        self.held = held  # the WMEs this token adds to its parent's (it is removed with any)
        self.values = values
        self.wmes = wmes
        self.memory = memory
        self.children: dict[Token, None] = {}
        self.dead = False

    def ancestor(self, depth_from_self: int) -> "Token":
        t = self
        for _ in range(depth_from_self):
            assert t.parent is not None
            t = t.parent
        return t

    def __repr__(self) -> str:
        return f"Token({self.values!r})"


class AlphaMemory:
    """The WMEs of one kind (node type / edge label) passing constant tests."""

    def __init__(self, kind: str, selector: str | None, tests: tuple[tuple[str, Any], ...],
                 test: Callable[[WME], bool]) -> None:
        self.kind = kind
        self.selector = selector  # node type or edge label; None = any node
        self.tests = tests
        self.test = test
        self.items: dict[Key, WME] = {}
        self.indexes: dict[FieldSpec, dict[tuple[Any, ...], dict[Key, WME]]] = {}
        self._indexed: list[tuple[Callable[[WME], tuple[Any, ...]], dict[Any, dict[Key, WME]]]] = []
        self.successors: list[Any] = []  # join-like nodes, deepest first

    def add_index(self, spec: FieldSpec) -> None:
        if spec and spec not in self.indexes:
            index: dict[tuple[Any, ...], dict[Key, WME]] = {}
            get = right_getter(spec)
            for k, w in self.items.items():
                index.setdefault(get(w), {})[k] = w
            self.indexes[spec] = index
            self._indexed.append((get, index))

    def lookup(self, spec: FieldSpec, key: tuple[Any, ...]) -> Iterable[WME]:
        # A view, not a copy: alpha memories change only between activations.
        if not spec:
            return self.items.values()
        bucket = self.indexes[spec].get(key)
        return bucket.values() if bucket else ()

    def add(self, k: Key, w: WME) -> None:
        self.items[k] = w
        for get, index in self._indexed:
            ik = get(w)
            bucket = index.get(ik)
            if bucket is None:
                index[ik] = {k: w}
            else:
                bucket[k] = w

    def remove(self, k: Key) -> WME:
        w = self.items.pop(k)
        for get, index in self._indexed:
            ik = get(w)
            bucket = index[ik]
            del bucket[k]
            if not bucket:
                del index[ik]
        return w

    def sort_successors(self) -> None:
        # Descendants before ancestors: a WME that matches two conditions of
        # one chain is joined once (Doorenbos 1995, section 2.4).
        self.successors.sort(key=lambda n: -n.depth)


class BetaMemory:
    """Tokens at one point of the network, hash-indexed by the keys children ask for."""

    def __init__(self, depth: int, node_positions: tuple[int, ...]) -> None:
        self.depth = depth  # number of tokens from the root token
        self.node_positions = node_positions  # positions holding node names (injectivity)
        self.tokens: dict[Token, None] = {}
        self.indexes: dict[tuple[int, ...], dict[tuple[Any, ...], dict[Token, None]]] = {}
        self._indexed: list[tuple[Callable[[tuple[Any, ...]], tuple[Any, ...]],
                                  dict[Any, dict[Token, None]]]] = []
        self.children: list[Any] = []

    def add_index(self, spec: tuple[int, ...]) -> None:
        if spec and spec not in self.indexes:
            index: dict[tuple[Any, ...], dict[Token, None]] = {}
            get = left_getter(spec)
            for t in self.tokens:
                index.setdefault(get(t.values), {})[t] = None
            self.indexes[spec] = index
            self._indexed.append((get, index))

    def lookup(self, spec: tuple[int, ...], key: tuple[Any, ...]) -> Iterable[Token]:
        # A view: activations only ever change memories below this one.
        if not spec:
            return self.tokens.keys()
        bucket = self.indexes[spec].get(key)
        return bucket.keys() if bucket else ()

    def insert(self, network: "Network", parent: Token | None, wme: WME | None,
               values: tuple[Any, ...], wmes: tuple[WME, ...]) -> Token:
        if wme is None:
            return self.insert_held(network, parent, (), values, wmes)
        return self.insert_held(network, parent, (wme,), values, wmes)

    def insert_held(self, network: "Network", parent: Token | None, held: tuple[WME, ...],
                    values: tuple[Any, ...], wmes: tuple[WME, ...]) -> Token:
        t = Token(parent, held, values, wmes, self)
        if parent is not None:
            parent.children[t] = None
        wme_tokens = network.wme_tokens
        for w in held:
            k = w.wkey
            holders = wme_tokens.get(k)
            if holders is None:
                wme_tokens[k] = {t: None}
            else:
                holders[t] = None
        self.tokens[t] = None
        for get, index in self._indexed:
            ik = get(values)
            bucket = index.get(ik)
            if bucket is None:
                index[ik] = {t: None}
            else:
                bucket[t] = None
        for child in self.children:
            child.left_activate(network, t)
        return t

    def forget(self, network: "Network", t: Token) -> None:
        del self.tokens[t]
        for get, index in self._indexed:
            ik = get(t.values)
            bucket = index[ik]
            del bucket[t]
            if not bucket:
                del index[ik]
        for child in self.children:
            child.token_removed(network, t)


# A join test: (token, wme) -> bool; an extractor: wme -> value (or MISSING).
Test = Callable[[Token, WME], bool]
Extract = Callable[[WME], Any]


class JoinNode:
    """Joins tokens of ``parent`` with WMEs of ``alpha`` on equal keys."""

    def __init__(self, parent: BetaMemory, alpha: AlphaMemory, left_key: tuple[int, ...],
                 right_key: FieldSpec, extract: tuple[Extract, ...], tests: tuple[Test, ...],
                 output: BetaMemory) -> None:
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

    def _bind(self, t: Token, w: WME) -> tuple[Any, ...] | None:
        """The token's values extended with what ``w`` binds, or None if the join fails."""
        new = []
        for ex in self.extract:
            v = ex(w)
            if v is MISSING:
                return None
            new.append(v)
        for test in self.tests:
            if not test(t, w):
                return None
        return t.values + tuple(new) if new else t.values

    def _emit(self, network: "Network", t: Token, w: WME) -> None:
        values = self._bind(t, w)
        if values is not None:
            self.output.insert(network, t, w, values, t.wmes + (w,))

    def left_activate(self, network: "Network", t: Token) -> None:
        key = self._left(t.values)
        for w in self.alpha.lookup(self.right_key, key):
            self._emit(network, t, w)

    def right_activate(self, network: "Network", w: WME) -> None:
        key = self._right(w)
        for t in self.parent.lookup(self.left_key, key):
            self._emit(network, t, w)

    def right_retract(self, network: "Network", w: WME) -> None:
        """Nothing to do: tree-based removal drops the tokens holding ``w``."""

    def token_removed(self, network: "Network", t: Token) -> None:
        """Nothing to do: the children of ``t`` are removed with it."""


# A folded node's test: (token values so far, node) -> bool.
FoldTest = Callable[[tuple[Any, ...], WME], bool]
# A folded endpoint: (edge field, node alpha memory, extractors, tests).
Fold = tuple[str, AlphaMemory, tuple[Extract, ...], tuple[FoldTest, ...]]


class FoldedJoinNode(JoinNode):
    """An edge join that also joins the edge's newly bound endpoint nodes.

    Each folded endpoint (``src`` and/or ``dst``) is checked against its
    node alpha memory by name, in the same step, so a token holds the edge
    and 0-2 nodes (``wmes`` in that order) and is registered under each of
    them. The node alpha memories feed the join through :class:`FoldRole`
    (a node that arrives after its edges).
    """

    def __init__(self, parent: BetaMemory, alpha: AlphaMemory, left_key: tuple[int, ...],
                 right_key: FieldSpec, extract: tuple[Extract, ...], tests: tuple[Test, ...],
                 folds: tuple[Fold, ...], output: BetaMemory) -> None:
        super().__init__(parent, alpha, left_key, right_key, extract, tests, output)
        self.folds = folds
        # The edge alpha memory's index on a folded endpoint is made when a
        # node first arrives while the memory holds edges (node_activate).

    def _emit(self, network: "Network", t: Token, w: WME) -> None:
        values = self._bind(t, w)
        if values is None:
            return
        held: tuple[WME, ...] = (w,)
        for fld, am, extract, tests in self.folds:
            n = am.items.get(getattr(w, fld))
            if n is None:
                return
            for test in tests:
                if not test(values, n):
                    return
            if extract:
                more = []
                for ex in extract:
                    v = ex(n)
                    if v is MISSING:
                        return
                    more.append(v)
                values = values + tuple(more)
            held = held + (n,)
        self.output.insert_held(network, t, held, values, t.wmes + held)

    def node_activate(self, network: "Network", roles: tuple[int, ...], n: WME) -> None:
        alpha = self.alpha
        if not alpha.items or not self.parent.tokens:
            return
        name = n.name
        done: list[str] = []
        for i in roles:
            fld = self.folds[i][0]
            spec = (fld,)
            if spec not in alpha.indexes:
                alpha.add_index(spec)
            for w in alpha.lookup(spec, (name,)):
                # The same alpha memory in two roles (a loop edge): joined once.
                if any(getattr(w, f) == name for f in done):
                    continue
                for t in self.parent.lookup(self.left_key, self._right(w)):
                    self._emit(network, t, w)
            done.append(fld)


class FoldRole:
    """A node alpha memory's entry into a folded join (the roles it fills there)."""

    def __init__(self, join: FoldedJoinNode, roles: tuple[int, ...]) -> None:
        self.join = join
        self.roles = roles
        self.depth = join.depth

    def right_activate(self, network: "Network", w: WME) -> None:
        self.join.node_activate(network, self.roles, w)

    def right_retract(self, network: "Network", w: WME) -> None:
        """Nothing to do: the tokens holding ``w`` are registered under it."""


class FilterNode:
    """Passes tokens for which a test (a compiled guard) holds."""

    def __init__(self, parent: BetaMemory, test: Callable[[Token], bool], output: BetaMemory) -> None:
        self.parent = parent
        self.test = test
        self.output = output
        self.depth = parent.depth + 1

    def left_activate(self, network: "Network", t: Token) -> None:
        if self.test(t):
            self.output.insert(network, t, None, t.values, t.wmes)

    def token_removed(self, network: "Network", t: Token) -> None:
        pass


class NegativeNode:
    """Passes a token while no WME of ``alpha`` matches it (``!a -l-> b``)."""

    def __init__(self, parent: BetaMemory, alpha: AlphaMemory, left_key: tuple[int, ...],
                 right_key: FieldSpec, tests: tuple[Test, ...], output: BetaMemory) -> None:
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
        return all(test(t, w) for test in self.tests)

    def left_activate(self, network: "Network", t: Token) -> None:
        key = self._left(t.values)
        n = sum(1 for w in self.alpha.lookup(self.right_key, key) if self._matches(t, w))
        self.blockers[t] = n
        if n == 0:
            self.passed[t] = self.output.insert(network, t, None, t.values, t.wmes)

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
                    self.passed[t] = self.output.insert(network, t, None, t.values, t.wmes)

    def token_removed(self, network: "Network", t: Token) -> None:
        self.blockers.pop(t, None)
        self.passed.pop(t, None)


class NCCNode:
    """Passes a token while its negated sub-network has no result for it."""

    def __init__(self, parent: BetaMemory, output: BetaMemory) -> None:
        self.parent = parent
        self.output = output
        self.depth = parent.depth + 1
        self.results: dict[Token, int] = {}
        self.passed: dict[Token, Token] = {}

    def left_activate(self, network: "Network", t: Token) -> None:
        # The sub-network hangs from the same parent and was activated first.
        if self.results.get(t, 0) == 0:
            self.passed[t] = self.output.insert(network, t, None, t.values, t.wmes)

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
                self.passed[owner] = self.output.insert(network, owner, None, owner.values,
                                                        owner.wmes)
        else:
            self.results[owner] = n


class NCCPartner:
    """The end of a negated sub-network: tells its NCC node of results per owner."""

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
    """The end of a rule's chain: its tokens are the rule's matches."""

    def __init__(self, parent: BetaMemory, rule_id: int,
                 on_add: Callable[[int, Token], None], on_remove: Callable[[int, Token], None]) -> None:
        self.parent = parent
        self.rule_id = rule_id
        self.on_add = on_add
        self.on_remove = on_remove
        self.depth = parent.depth + 1

    def left_activate(self, network: "Network", t: Token) -> None:
        self.on_add(self.rule_id, t)

    def token_removed(self, network: "Network", t: Token) -> None:
        self.on_remove(self.rule_id, t)


class Network:
    """Alpha memories, the beta network, and the WME bookkeeping."""

    def __init__(self) -> None:
        self.root = BetaMemory(0, ())
        self.root_token = Token(None, (), (), (), self.root)
        self.root.tokens[self.root_token] = None
        self.alpha: dict[Any, AlphaMemory] = {}
        self.alpha_by_type: dict[str | None, list[AlphaMemory]] = {}
        self.alpha_by_label: dict[str, list[AlphaMemory]] = {}
        self.wme_tokens: dict[tuple[str, Key], dict[Token, None]] = {}
        self.wme_alphas: dict[tuple[str, Key], list[AlphaMemory]] = {}
        self.shared: dict[Any, Any] = {}  # structural key -> node, for sharing between rules
        self._node_candidates: dict[str | None, list[AlphaMemory]] = {}

    # ---------------------------------------------------------- building --

    def alpha_memory(self, kind: str, selector: str | None, tests: tuple[tuple[str, Any], ...],
                     key: Any, test: Callable[[WME], bool]) -> AlphaMemory:
        am = self.alpha.get(key)
        if am is None:
            am = AlphaMemory(kind, selector, tests, test)
            self.alpha[key] = am
            target = self.alpha_by_type if kind == "node" else self.alpha_by_label
            target.setdefault(selector, []).append(am)  # type: ignore[arg-type]
            self._node_candidates.clear()
        return am

    def attach(self, node: Any, parent: BetaMemory, alpha: AlphaMemory | None = None) -> None:
        """Hang a new node under ``parent`` (and ``alpha``) and feed it what is there."""
        parent.children.append(node)
        if alpha is not None:
            alpha.successors.append(node)
            alpha.sort_successors()
        for t in list(parent.tokens):
            node.left_activate(self, t)

    # ---------------------------------------------------------- changing --

    def assert_wme(self, w: WME) -> None:
        k = wme_key(w)
        if isinstance(w, Node):
            candidates = self._node_candidates.get(w.type)
            if candidates is None:
                candidates = self.alpha_by_type.get(w.type, []) + self.alpha_by_type.get(None, [])
                self._node_candidates[w.type] = candidates
        else:
            candidates = self.alpha_by_label.get(w.label, [])
        for am in candidates:
            if am.test(w):
                am.add(k[1], w)
                self.wme_alphas.setdefault(k, []).append(am)
                for succ in list(am.successors):
                    succ.right_activate(self, w)

    def retract_wme(self, w: WME) -> None:
        # Out of the alpha memories first, then the tokens that hold it (as in
        # Doorenbos 1995, remove-wme). Removing a token can unblock an NCC
        # node, whose new token joins again at once: while ``w`` still sat in
        # an alpha memory, such a join could take it into a token that was
        # registered too late to be removed, a stale negation result.
        # Per alpha memory, its negative nodes are told right after it lost
        # ``w``: a token they count is one that was counted with ``w`` there.
        k = wme_key(w)
        for am in self.wme_alphas.pop(k, ()):
            am.remove(k[1])
            for succ in am.successors:
                succ.right_retract(self, w)
        # Every token holding w exists by now: no alpha memory can join it any more.
        for t in list(self.wme_tokens.pop(k, ())):
            if not t.dead:
                self.remove_token(t)

    def remove_token(self, t: Token) -> None:
        """Remove ``t`` and everything below it."""
        stack = [t]
        order = []
        while stack:  # iterative: deep networks must not hit the recursion limit
            x = stack.pop()
            if x.dead:
                continue
            x.dead = True
            order.append(x)
            stack.extend(x.children)
        for x in reversed(order):  # leaves first
            x.memory.forget(self, x)
            if x.parent is not None and not x.parent.dead:
                x.parent.children.pop(x, None)
            for w in x.held:
                k = w.wkey
                holders = self.wme_tokens.get(k)
                if holders is not None:
                    holders.pop(x, None)
                    if not holders:
                        del self.wme_tokens[k]


