"""The RETE network: alpha memories, hash-indexed beta memories, joins,
negative and NCC (negated conjunction) nodes, guard filters, productions.

Working memory elements (WMEs) are the DSR's immutable :class:`Node` and
:class:`Edge` values, identified by their ``wkey`` (a node's name, an
edge's ``(src, dst, label)``). An update of an element is a retraction of
the old value and an assertion of the new one, unless the network can
change it in place (:meth:`Network.update_wme`).

Tokens are partial matches: a tuple of bound values (positions fixed at
compile time) and the tuple of WMEs joined so far. Removal is tree-based: a
token knows its children, and a WME knows the tokens that hold it, so a
retraction removes exactly the matches it invalidates without re-joining.

Every filtering node (join, negative, NCC, filter) writes into exactly one
:class:`BetaMemory`; beta memories keep a hash index per join key their
children ask for, and alpha memories per WME field, so a join looks up only
the partners with equal join values (node identity first). An index key is
the value itself for a one-field key, a tuple for more.

The hot paths do the least work per activation: a join's binding code is
chosen once, when the node is built, for its shape (which fields and
attributes it binds, how many endpoints it folds); nodes that have nothing
to do when a token or a WME goes are not told.
"""

from __future__ import annotations

import functools
import operator
from types import MappingProxyType
from typing import Any, Callable, Iterable, Mapping

WME = Any  # Node | Edge
Key = Any  # node name | edge key
MISSING = object()
_NONE: list[Any] = []  # no alpha memory (never changed)
_NO_WME_READS: Mapping[int, frozenset[str] | None] = MappingProxyType({})  # reads no element

FieldSpec = tuple[str, ...]  # WME fields making an index key: "name", "src", "dst", "@attr"


def wme_key(w: WME) -> Key:
    return w.wkey  # precomputed by Node / Edge


def freeze(v: Any) -> Any:
    """A hashable, comparable stand-in for an attribute value (join keys, match keys)."""
    t = type(v)
    if t is str or t is int or v is None:
        return v
    if t is float:
        return ("nan",) if v != v else v  # NaN equals NaN in the DSR (values.equal)
    if t is bool:
        return ("bool", v)  # True == 1 in Python, not in the DSR
    if isinstance(v, list):
        return tuple(freeze(x) for x in v)
    if hasattr(v, "tobytes") and hasattr(v, "dtype"):
        return ("ndarray", str(v.dtype), v.shape, v.tobytes())
    if isinstance(v, bool):
        return ("bool", v)
    if isinstance(v, float) and v != v:
        return ("nan",)
    return v


def _attr_key(k: str) -> Callable[[WME], Any]:
    return lambda w: freeze(w.attrs.get(k, MISSING))


# Join keys. A WME field spec holds "src", "dst", "name" or "@attr" (an
# attribute's value, frozen); a token spec holds positions in token.values,
# ~i for a position whose value must be frozen (an attribute variable). Both
# sides of one join make the same kind of key: the value for one field, a
# tuple for several.
@functools.lru_cache(maxsize=None)
def right_getter(spec: FieldSpec) -> Callable[[WME], Any]:
    if not spec:
        return lambda w: ()
    if not any(f.startswith("@") for f in spec):
        return operator.attrgetter(*spec)
    parts = [_attr_key(f[1:]) if f.startswith("@") else operator.attrgetter(f) for f in spec]
    if len(parts) == 1:
        return parts[0]
    if len(parts) == 2:
        a, b = parts
        return lambda w: (a(w), b(w))
    return lambda w: tuple(p(w) for p in parts)


@functools.lru_cache(maxsize=None)
def left_getter(spec: tuple[int, ...]) -> Callable[[tuple[Any, ...]], Any]:
    if not spec:
        return lambda values: ()
    if all(i >= 0 for i in spec):
        return operator.itemgetter(*spec)
    if len(spec) == 1:
        j = ~spec[0]
        return lambda values: freeze(values[j])
    return lambda values: tuple(values[i] if i >= 0 else freeze(values[~i]) for i in spec)


def binder(spec: FieldSpec) -> Callable[[WME], tuple[Any, ...] | None]:
    """``wme -> the values it binds`` for fields and ``@attr``s (``None``: an attribute is missing)."""
    fields = tuple(f for f in spec if not f.startswith("@"))
    attrs = tuple(f[1:] for f in spec if f.startswith("@"))
    if spec == fields:
        if not fields:
            return lambda w: ()
        if len(fields) == 1:
            one = operator.attrgetter(fields[0])
            return lambda w: (one(w),)
        return operator.attrgetter(*fields)  # already a tuple
    if spec == fields + tuple("@" + a for a in attrs) and len(attrs) == 1 and len(fields) <= 2:
        k = attrs[0]
        if not fields:
            def bind_attr(w: WME) -> tuple[Any, ...] | None:
                v = w.attrs.get(k, MISSING)
                return None if v is MISSING else (v,)
            return bind_attr
        if len(fields) == 1:
            f0 = operator.attrgetter(fields[0])

            def bind_field_attr(w: WME) -> tuple[Any, ...] | None:
                v = w.attrs.get(k, MISSING)
                return None if v is MISSING else (f0(w), v)
            return bind_field_attr
        f01 = operator.attrgetter(*fields)

        def bind_fields_attr(w: WME) -> tuple[Any, ...] | None:
            v = w.attrs.get(k, MISSING)
            return None if v is MISSING else f01(w) + (v,)
        return bind_fields_attr

    def bind(w: WME) -> tuple[Any, ...] | None:
        a = w.attrs
        out = []
        for f in spec:
            if f.startswith("@"):
                v = a.get(f[1:], MISSING)
                if v is MISSING:
                    return None
            else:
                v = getattr(w, f)
            out.append(v)
        return tuple(out)
    return bind


def distinct_test(positions: tuple[int, ...], fresh: tuple[int, ...]
                  ) -> Callable[[tuple[Any, ...], tuple[Any, ...]], bool]:
    """Injectivity: ``(token values, new values) -> True`` unless a newly bound node
    (``new[j]`` for ``j`` in ``fresh``) is one the token binds already (at ``positions``)."""
    if len(positions) == 1:
        p = positions[0]
        if len(fresh) == 1:
            j = fresh[0]
            return lambda vals, new: new[j] != vals[p]
        return lambda vals, new: all(new[j] != vals[p] for j in fresh)
    bound = operator.itemgetter(*positions)
    if len(fresh) == 1:
        j = fresh[0]
        return lambda vals, new: new[j] not in bound(vals)

    def ok(vals: tuple[Any, ...], new: tuple[Any, ...]) -> bool:
        b = bound(vals)
        for j in fresh:
            if new[j] in b:
                return False
        return True
    return ok


def changed_attrs(old: Mapping[str, Any], new: Mapping[str, Any]) -> set[str]:
    """The attributes whose value is not the same object in ``old`` and ``new``
    (an equal value in a new object counts as changed: the caller errs on the safe side)."""
    out = set()
    kept = 0
    for k, v in old.items():
        if new.get(k, MISSING) is v:
            kept += 1
        else:
            out.add(k)
    if kept + len(out) != len(new) or out:  # new may have attributes old has not
        for k in new:
            if k not in old:
                out.add(k)
    return out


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
                 test: Callable[[WME], bool] | None) -> None:
        self.kind = kind
        self.selector = selector  # node type or edge label; None = any node
        self.tests = tests
        self.test = test  # None: every WME of the kind passes
        self.items: dict[Key, WME] = {}
        self.indexes: dict[FieldSpec, dict[Any, dict[Key, WME]]] = {}
        self._indexed: list[tuple[Callable[[WME], Any], dict[Any, dict[Key, WME]]]] = []
        self._attr_keys: list[Callable[[WME], Any]] = []  # the index keys made of attributes
        self.successors: list[Any] = []  # join-like nodes, deepest first
        self.retractors: list[Any] = []  # the successors told of a retraction (negations)
        self.fold_roles: list[Any] = []  # the folded joins taking this memory's nodes

    def add_index(self, spec: FieldSpec) -> None:
        if spec and spec not in self.indexes:
            index: dict[Any, dict[Key, WME]] = {}
            get = right_getter(spec)
            for k, w in self.items.items():
                index.setdefault(get(w), {})[k] = w
            self.indexes[spec] = index
            self._indexed.append((get, index))
            if any(f.startswith("@") for f in spec):
                self._attr_keys.append(get)

    def lookup(self, spec: FieldSpec, key: Any) -> Iterable[WME]:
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
        self.retractors = [s for s in self.successors if s.tells_retract]
        self.fold_roles = [s for s in self.successors if isinstance(s, FoldRole)]


class BetaMemory:
    """Tokens at one point of the network, hash-indexed by the keys children ask for."""

    def __init__(self, depth: int, node_positions: tuple[int, ...]) -> None:
        self.depth = depth  # number of tokens from the root token
        self.node_positions = node_positions  # positions holding node names (injectivity)
        self.tokens: dict[Token, None] = {}
        self.indexes: dict[tuple[int, ...], dict[Any, dict[Token, None]]] = {}
        self._indexed: list[tuple[Callable[[tuple[Any, ...]], Any], dict[Any, dict[Token, None]]]] = []
        self.children: list[Any] = []
        self.removers: list[Any] = []  # the children told when a token goes
        self.updaters: list[Any] = []  # the children told when a token changes in place
        self.source: Any = None  # the node that makes this memory's tokens
        self.index_positions: frozenset[int] = frozenset()  # the positions the indexes key on

    def add_child(self, node: Any) -> None:
        self.children.append(node)
        if node.tells_removal:
            self.removers.append(node)
        if getattr(node, "token_updated", None) is not None:
            self.updaters.append(node)

    def add_index(self, spec: tuple[int, ...]) -> None:
        if spec and spec not in self.indexes:
            index: dict[Any, dict[Token, None]] = {}
            get = left_getter(spec)
            for t in self.tokens:
                index.setdefault(get(t.values), {})[t] = None
            self.indexes[spec] = index
            self._indexed.append((get, index))
            self.index_positions = self.index_positions | {i if i >= 0 else ~i for i in spec}

    def reindex(self, t: Token, old_values: tuple[Any, ...]) -> None:
        """``t``'s values changed from ``old_values`` (in place): move it in the indexes."""
        for get, index in self._indexed:
            ok, nk = get(old_values), get(t.values)
            if ok != nk:
                bucket = index[ok]
                del bucket[t]
                if not bucket:
                    del index[ok]
                got = index.get(nk)
                if got is None:
                    index[nk] = {t: None}
                else:
                    got[t] = None

    def lookup(self, spec: tuple[int, ...], key: Any) -> Iterable[Token]:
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
        if parent is not None and parent.parent is not None:
            parent.children[t] = None  # the root token is never removed: it keeps no list
        if held:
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
        for child in self.removers:
            child.token_removed(network, t)


# A join test: (token, wme) -> bool.
Test = Callable[["Token", WME], bool]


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


class Network:
    """Alpha memories, the beta network, and the WME bookkeeping."""

    def __init__(self) -> None:
        self.root = BetaMemory(0, ())
        self.root_token = Token(None, (), (), (), self.root)
        self.root.tokens[self.root_token] = None
        self.alpha: dict[Any, AlphaMemory] = {}
        self.alpha_by_type: dict[str | None, list[AlphaMemory]] = {}
        self.alpha_by_label: dict[str, list[AlphaMemory]] = {}
        self.wme_tokens: dict[Key, dict[Token, None]] = {}
        self.shared: dict[Any, Any] = {}  # structural key -> node, for sharing between rules
        self._node_candidates: dict[str | None, list[AlphaMemory]] = {}
        # False: every update is a retraction and an assertion (the reference behaviour
        # update_wme is tested against).
        self.update_in_place = True

    # ---------------------------------------------------------- building --

    def alpha_memory(self, kind: str, selector: str | None, tests: tuple[tuple[str, Any], ...],
                     key: Any, test: Callable[[WME], bool] | None) -> AlphaMemory:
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
        parent.add_child(node)
        if alpha is not None:
            alpha.successors.append(node)
            alpha.sort_successors()
        for t in list(parent.tokens):
            node.left_activate(self, t)

    def _candidates(self, w: WME) -> list[AlphaMemory]:
        if type(w.wkey) is str:  # a node
            candidates = self._node_candidates.get(w.type)
            if candidates is None:
                candidates = self.alpha_by_type.get(w.type, []) + self.alpha_by_type.get(None, [])
                self._node_candidates[w.type] = candidates
            return candidates
        return self.alpha_by_label.get(w.label, _NONE)

    # ---------------------------------------------------------- changing --

    def assert_wme(self, w: WME) -> None:
        k = w.wkey
        for am in self._candidates(w):
            test = am.test
            if test is None or test(w):
                am.add(k, w)
                for succ in am.successors:
                    succ.right_activate(self, w)

    def retract_wme(self, w: WME) -> None:
        # Out of the alpha memories first, then the tokens that hold it (as in
        # Doorenbos 1995, remove-wme). Removing a token can unblock an NCC
        # node, whose new token joins again at once: while ``w`` still sat in
        # an alpha memory, such a join could take it into a token that was
        # registered too late to be removed, a stale negation result.
        # Per alpha memory, its negative nodes are told right after it lost
        # ``w``: a token they count is one that was counted with ``w`` there.
        k = w.wkey
        folded = None
        for am in self._candidates(w):
            if k in am.items:
                am.remove(k)
                for succ in am.retractors:
                    succ.right_retract(self, w)
                if am.fold_roles:
                    folded = am.fold_roles if folded is None else folded + am.fold_roles
        # Every token holding w exists by now: no alpha memory can join it any more.
        holders = self.wme_tokens.pop(k, None)
        if holders:
            for t in list(holders):
                if not t.dead:
                    self.remove_token(t)
        if folded is not None:
            for role in folded:
                role.node_retract(self, w)

    def remove_token(self, t: Token) -> None:
        """Remove ``t`` and everything below it."""
        children = t.children
        if not children:  # a leaf: most removals
            t.dead = True
            self._drop(t)
            return
        for c in children:
            if c.children:
                break
        else:  # one level of leaves below it (the next most): leaves first, no stack
            t.dead = True
            for c in list(children):
                c.dead = True
                self._drop(c)
            self._drop(t)
            return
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
            self._drop(x)

    def _drop(self, x: Token) -> None:
        x.memory.forget(self, x)
        p = x.parent
        if p is not None and not p.dead:
            p.children.pop(x, None)
        if x.held:
            wme_tokens = self.wme_tokens
            for w in x.held:
                k = w.wkey
                holders = wme_tokens.get(k)
                if holders is not None:
                    holders.pop(x, None)
                    if not holders:
                        del wme_tokens[k]

    # ----------------------------------------------------------- updating --

    def update_wme(self, old: WME, new: WME) -> bool:
        """Change ``old`` into ``new`` (the same element, other attributes) where it
        stands, when none of its consumers' own tests look at what changed.

        Its tokens keep their place, with the element and the values it binds
        changed in them, and the productions below are told
        (:meth:`ProductionNode.token_updated`); below a node that looks at a
        changed value (a join's key or test, a guard, a negation), only that
        node's tokens are made again, from the changed token. The matches are
        those that retracting ``old`` and asserting ``new`` would give.

        Returns False, having changed nothing, when a consumer's own test looks
        at a change (an alpha memory's constant test, a join's test or hash key,
        a folded node's test, a negation's test), a bound attribute appears or
        goes, or a node's type changed (deleted and inserted anew in one change
        set); also with ``update_in_place`` off. The caller then retracts
        ``old`` and asserts ``new``.
        """
        if not self.update_in_place:
            return False
        k = old.wkey
        if type(k) is str and old.type != new.type:
            return False
        changed = changed_attrs(old.attrs, new.attrs)
        a0, a1 = old.attrs, new.attrs
        ams = []
        for am in self._candidates(old):
            test = am.test
            inside = k in am.items
            if inside != (test is None or test(new)):
                return False  # it leaves or enters the memory
            if inside:
                ams.append(am)
        plan: list[tuple[Token, tuple[tuple[int, Any], ...], int]] = []
        for am in ams:
            if changed:
                for get in am._attr_keys:
                    if get(old) != get(new):
                        return False
            for succ in am.successors:
                if changed:
                    if not changed.isdisjoint(succ.test_attrs):
                        return False
                    for attr in succ.bound_attrs:
                        if attr in changed and (attr not in a0 or attr not in a1):
                            return False  # it binds (or not) anew: joins come or go
                if type(succ) is FoldRole:  # its tokens hold the node: found through edges
                    for t, (binds, at) in self._folded(succ, old):
                        patches = self._patches(binds, len(t.parent.values), changed, a1)
                        if patches is None:
                            return False
                        plan.append((t, patches, at))
        # The tokens registered under it: made by the joins it is the right input of.
        holders = self.wme_tokens.get(k)
        if holders:
            for t in holders:
                parent = t.parent
                patches = self._patches(t.memory.source.attr_binds, len(parent.values), changed,
                                        a1) if changed else ()
                if patches is None:
                    return False
                plan.append((t, patches, len(parent.wmes)))
        # Checked: now change it, the alpha memories first.
        for am in ams:
            am.items[k] = new
            for get, index in am._indexed:
                index[get(new)][k] = new  # the same bucket: no key reads a changed attribute
        for t, patches, at in plan:
            if not t.dead:
                self._patch(t, patches, at, new, changed)
        return True

    def _folded(self, role: "FoldRole", old: WME
                ) -> list[tuple[Token, tuple[tuple[tuple[int, str], ...], int]]]:
        """The tokens a folded join made with the node ``old`` in them, at the roles of
        ``role``: (token, (what the node binds there: (offset, attribute)s, its index
        in the token's ``wmes``))."""
        join = role.join
        out = join.output
        if not out.tokens:
            return []
        name = old.wkey
        found = []
        for e in list(join._edges_at(role.roles, name)):
            for t in self.wme_tokens.get(e.wkey, ()):
                if t.memory is out:
                    at0 = len(t.parent.wmes) + 1
                    for i in role.roles:
                        if getattr(e, join.folds[i][0]) == name:
                            found.append((t, (join.fold_binds[i], at0 + i)))
        return found

    @staticmethod
    def _patches(binds: tuple[tuple[int, str], ...], base: int, changed: set[str],
                 attrs: Mapping[str, Any]) -> tuple[tuple[int, Any], ...] | None:
        out = []
        for j, attr in binds:
            if attr in changed:
                v = attrs.get(attr, MISSING)
                if v is MISSING:
                    return None
                out.append((base + j, v))
        return tuple(out)

    def _patch(self, t: Token, patches: tuple[tuple[int, Any], ...], at: int, new: WME,
               changed: set[str]) -> None:
        """Put ``new`` at ``wmes[at]`` and the new values at their positions, in ``t``
        and every token below it, and tell the productions; below a node that looks
        at a changed value (a join's key or test, a guard, a negation), the tokens
        are made again from the patched one."""
        held = t.held
        if held:  # by key: the network may hold an equal older object (a no-op change set)
            k = new.wkey
            t.held = (new,) if len(held) == 1 and held[0].wkey == k else tuple(
                [new if h.wkey == k else h for h in held])
        positions = set()
        for p, _ in patches:
            positions.add(p)
        memo: dict[BetaMemory, list[Any]] = {}  # memory -> its children that look at a change
        stack = [t]
        while stack:
            x = stack.pop()
            if x.dead:  # gone meanwhile (a negated conjunction made again above it)
                continue
            memory = x.memory
            if patches:
                before = x.values
                vals = list(before)
                for p, v in patches:
                    vals[p] = v
                x.values = tuple(vals)
                if not positions.isdisjoint(memory.index_positions):
                    memory.reindex(x, before)
            wmes = list(x.wmes)
            wmes[at] = new
            x.wmes = tuple(wmes)
            for u in memory.updaters:
                u.token_updated(self, x)
            redo = memo.get(memory)
            if redo is None:
                redo = memo[memory] = []
                for node in memory.children:
                    if _reads(node, positions, at, changed):
                        redo.append(node)
            if not redo:
                if x.children:
                    stack.extend(x.children)
                continue
            again = {id(node.output) for node in redo if hasattr(node, "output")}
            for y in list(x.children):
                if id(y.memory) in again:
                    if not y.dead:
                        self.remove_token(y)
                else:
                    stack.append(y)
            for node in redo:
                if isinstance(node, NegativeNode):
                    node.blockers.pop(x, None)
                    node.passed.pop(x, None)
                node.left_activate(self, x)


def _reads(node: Any, positions: set[int], at: int, changed: set[str]) -> bool:
    """Whether a node looks at a changed token position, or at a changed attribute
    of the element at ``wmes[at]``."""
    if positions and not positions.isdisjoint(node.reads):
        return True
    attrs = node.wme_reads.get(at, False) if node.wme_reads else False
    if attrs is False:
        return False
    return attrs is None or not changed.isdisjoint(attrs)
