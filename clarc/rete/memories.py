"""Tokens (partial matches) and the alpha and beta memories that hold them (see :mod:`clarc.rete.network`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Iterable

from clarc.rete.wmes import WME, FieldSpec, Key, left_getter, right_getter

if TYPE_CHECKING:
    from clarc.rete.network import Network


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
        self.fold_roles = [s for s in self.successors if getattr(s, "fold_role", False)]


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
