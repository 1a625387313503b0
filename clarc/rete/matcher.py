"""The incremental matcher: rules compiled into one network, fed DSR change sets.

>>> from clarc.dsr import loads_snapshot
>>> from clarc.grammar.loader import loads_grammar
>>> g = loads_snapshot("dsr: 1\\nnodes: {r: {type: robot}, s: {type: status}}\\nedges: [r -is_not-> s]")
>>> m = Matcher(loads_grammar('''agent: a
... rules:
...   - name: idle
...     match: {nodes: {r: robot, s: status}}
...     before: ["r -is_not-> s"]
... ''').rules)
>>> m.attach(g)
>>> [x.bindings["r"].name for x in m.matches("idle")]
['r']

Match-set changes are reported per change set, once the network is
consistent: a match ``appeared``, ``disappeared``, or was ``updated`` (the
same elements and variable values, but an element's content changed).
"""

from __future__ import annotations

import operator
from typing import Any, Callable, Iterable, Mapping, Sequence

from clarc.dsr.changes import ChangeSet, Edge, Node, Record
from clarc.grammar.model import Rule
from clarc.rete.compiler import CompiledChain, bindings_of, compile_lhs
from clarc.rete.network import Network, Token

APPEARED, UPDATED, DISAPPEARED = "appeared", "updated", "disappeared"


class MatchInstance:
    """One match of a rule: its bindings and the elements it stands on (read-only).

    The bindings are made the first time they are asked for: most matches are
    only counted, keyed or withdrawn.
    """

    __slots__ = ("rule", "key", "elements", "rule_index", "_bindings", "_chain", "_values")

    def __init__(self, rule: Rule, key: tuple[Any, ...], bindings: Mapping[str, Any] | None,
                 elements: tuple[Node | Edge, ...], rule_index: int = 0,
                 chain: CompiledChain | None = None, values: tuple[Any, ...] = ()) -> None:
        self.rule = rule
        self.key = key
        self.elements = elements
        self.rule_index = rule_index  # position of the rule in its matcher
        self._bindings = bindings
        self._chain = chain
        self._values = values

    @property
    def bindings(self) -> Mapping[str, Any]:
        """Node variable -> Node, attribute variable -> value."""
        b = self._bindings
        if b is None:
            assert self._chain is not None
            b = self._bindings = bindings_of(self._chain, self.elements, self._values)
        return b

    def value(self, var: str) -> Any:
        """A variable's value: the node's name for node variables."""
        v = self.bindings[var]
        return v.name if isinstance(v, Node) else v

    def names(self) -> dict[str, Any]:
        """Bindings with nodes shown by name (for messages and tests)."""
        return {k: self.value(k) for k in self.bindings}

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, MatchInstance) and self.rule is other.rule
                and self.key == other.key and self.rule_index == other.rule_index
                and self.elements == other.elements and self.bindings == other.bindings)

    __hash__ = None  # type: ignore[assignment]  # equal by value, as the elements are

    def __repr__(self) -> str:
        return (f"MatchInstance(rule={self.rule.name!r}, key={self.key!r}, "
                f"bindings={dict(self.bindings)!r}, rule_index={self.rule_index})")


class MatchChange(Record):
    """A match ``appeared``, was ``updated`` or ``disappeared``."""

    __slots__ = ()
    _fields = ("kind", "match")

    def __new__(cls, kind: str, match: MatchInstance) -> "MatchChange":
        return tuple.__new__(cls, (kind, match))

    kind: str = property(operator.itemgetter(0))  # type: ignore[assignment]
    match: MatchInstance = property(operator.itemgetter(1))  # type: ignore[assignment]

    @property
    def rule(self) -> Rule:
        return self[1].rule  # type: ignore[no-any-return]


Listener = Callable[[Sequence[MatchChange], ChangeSet | None], None]

_new = tuple.__new__


class _Matches:
    """The match set of one compiled chain (a rule's, or a rule's running pattern),
    and what changed in it during the change set being processed."""

    __slots__ = ("matcher", "rule", "index", "public", "chain", "key_of", "store", "token_key")

    def __init__(self, matcher: "Matcher", rule: Rule, index: int, public: bool) -> None:
        self.matcher = matcher
        self.rule = rule
        self.index = index
        self.public = public  # a rule's own matches (not a running pattern's): reported
        self.chain: CompiledChain | None = None
        self.key_of: Callable[[Token], tuple[Any, ...]] = lambda t: ()
        self.store: dict[tuple[Any, ...], MatchInstance] = {}
        self.token_key: dict[Token, tuple[Any, ...]] = {}

    def compiled(self, chain: CompiledChain) -> None:
        self.chain = chain
        self.key_of = chain.match_key()

    def add(self, _net: Network, t: Token) -> None:
        # Only the key now: the match object is made at publication, for net changes.
        k = self.key_of(t)
        self.token_key[t] = k
        pending = self.matcher._pending
        pk = (self, k)
        was = pending.get(pk)
        pending[pk] = (self.store.get(k) if was is None else was[0], t, False)

    def remove(self, _net: Network, t: Token) -> None:
        k = self.token_key.pop(t)
        pending = self.matcher._pending
        pk = (self, k)
        was = pending.get(pk)
        pending[pk] = (self.store.get(k) if was is None else was[0], None, False)

    def update(self, _net: Network, t: Token) -> None:
        # The token changed in place (Network.update_wme): its key may have.
        k0 = self.token_key[t]
        k = self.key_of(t)
        pending = self.matcher._pending
        store = self.store
        if k is not k0 and k != k0:
            self.token_key[t] = k
            pk0 = (self, k0)
            was = pending.get(pk0)
            pending[pk0] = (store.get(k0) if was is None else was[0], None, False)
        pk = (self, k)
        was = pending.get(pk)
        # Changed in place: one of its elements is another value now (the DSR sends
        # a delta only for a change), so the match is updated without comparing.
        pending[pk] = (store.get(k) if was is None else was[0], t, True)

    def instance(self, key: tuple[Any, ...], t: Token) -> MatchInstance:
        return MatchInstance(self.rule, key, None, t.wmes, self.index, self.chain, t.values)


class Matcher:
    """Maintains the match set of every rule as the DSR changes.

    Args:
        rules: the rules to match (from one or several grammars).
        running: also compile, for rules with an action, the pattern that
            holds while the action runs (``match`` + ``during``), used to
            detect pre-emption.
    """

    def __init__(self, rules: Iterable[Rule], running: bool = True) -> None:
        self.network = Network()
        self.rules: list[Rule] = list(rules)
        self.chains: list[CompiledChain] = []
        self.running_chains: dict[int, CompiledChain] = {}
        self._sets: list[_Matches] = []
        self._running_sets: dict[int, _Matches] = {}
        self._current: list[dict[tuple[Any, ...], MatchInstance]] = []
        self._running: dict[int, dict[tuple[Any, ...], MatchInstance]] = {}
        # (match set, match key) -> (instance before this change set, its token now,
        # whether that token changed in place)
        self._pending: dict[tuple[_Matches, tuple[Any, ...]],
                            tuple[MatchInstance | None, Token | None, bool]] = {}
        self._listeners: tuple[Listener, ...] = ()  # replaced, never changed
        self._by_name: dict[str, int] = {}
        for i, rule in enumerate(self.rules):
            self._by_name.setdefault(rule.name, i)
            ms = _Matches(self, rule, i, True)
            chain = compile_lhs(self.network, rule, i, ms.add, ms.remove, on_update=ms.update)
            self._compiled(ms, chain)
            self.chains.append(chain)
            self._sets.append(ms)
            self._current.append(ms.store)
            if running and rule.action is not None:
                rs = _Matches(self, rule, i, False)
                chain = compile_lhs(self.network, rule, -(i + 1), rs.add, rs.remove,
                                    state="during", on_update=rs.update)
                self._compiled(rs, chain)
                self.running_chains[i] = chain
                self._running_sets[i] = rs
                self._running[i] = rs.store
        self._graph_unsubscribe: Callable[[], None] | None = None
        # What compiling matched (only rules without a positive pattern can match an
        # empty graph) stays pending: it is published when a graph is attached.

    def _compiled(self, ms: _Matches, chain: CompiledChain) -> None:
        ms.compiled(chain)
        self.network.attach(chain.production, chain.production.parent)

    # ------------------------------------------------------------- input --

    def attach(self, graph: Any) -> None:
        """Match the graph's present content, then follow its change sets."""
        for n in graph.nodes.values():
            self.network.assert_wme(n)
        for e in graph.edges.values():
            self.network.assert_wme(e)
        self._publish(None)
        self._graph_unsubscribe = graph.subscribe(self.process)

    def detach(self) -> None:
        if self._graph_unsubscribe is not None:
            self._graph_unsubscribe()
            self._graph_unsubscribe = None

    def process(self, cs: ChangeSet) -> list[MatchChange]:
        """Apply a change set's deltas; returns (and publishes) the match changes."""
        deltas = cs.deltas
        net = self.network
        if len(deltas) == 1:
            old, new = deltas[0][2:]
            if old is None:
                net.assert_wme(new)
            elif new is None:
                net.retract_wme(old)
            elif not net.update_wme(old, new):
                net.retract_wme(old)
                net.assert_wme(new)
            return self._publish(cs)
        # Updates in place first, then retractions: fewer transient partial matches.
        redo = [d for d in deltas if d[2] is not None and (d[3] is None
                                                          or not net.update_wme(d[2], d[3]))]
        for d in redo:
            net.retract_wme(d[2])
        for d in redo:
            if d[3] is not None:
                net.assert_wme(d[3])
        for d in deltas:
            if d[2] is None:
                net.assert_wme(d[3])
        return self._publish(cs)

    def subscribe(self, listener: Listener) -> Callable[[], None]:
        """``listener(changes, change_set)`` after each change set (``changes`` may be empty)."""
        self._listeners = self._listeners + (listener,)

        def unsubscribe() -> None:
            listeners = list(self._listeners)
            if listener in listeners:
                listeners.remove(listener)
                self._listeners = tuple(listeners)
        return unsubscribe

    # ----------------------------------------------------------- queries --

    def rule_id(self, name: str) -> int:
        return self._by_name[name]

    def rule_id_of(self, m: MatchInstance) -> int:
        return m.rule_index

    def matches(self, rule: str | int) -> list[MatchInstance]:
        i = self._by_name[rule] if isinstance(rule, str) else rule
        return list(self._current[i].values())

    def running_matches(self, rule_id: int) -> dict[tuple[Any, ...], MatchInstance]:
        return self._running.get(rule_id, {})

    # ---------------------------------------------------------- internals --

    def _publish(self, cs: ChangeSet | None) -> list[MatchChange]:
        changes: list[MatchChange] = []
        if self._pending:
            pending, self._pending = self._pending, {}
            for (ms, key), (old, token, changed) in pending.items():
                store = ms.store
                if token is None:
                    if old is not None:
                        del store[key]
                        if ms.public:
                            changes.append(_new(MatchChange, (DISAPPEARED, old)))
                    continue
                new = ms.instance(key, token)
                store[key] = new
                if not ms.public:
                    continue
                if old is None:
                    changes.append(_new(MatchChange, (APPEARED, new)))
                elif changed or _differ(old.elements, new.elements):
                    changes.append(_new(MatchChange, (UPDATED, new)))
        # Listeners hear of every change set, even one that changed no public
        # match: the running patterns (pre-emption) may have changed.
        for listener in self._listeners:  # the tuple of the moment
            listener(changes, cs)
        return changes


def _differ(old: tuple[Node | Edge, ...], new: tuple[Node | Edge, ...]) -> bool:
    """Whether an element changed (by value: an equal new object is the same)."""
    for a, b in zip(old, new):
        if a is not b and a != b:
            return True
    return False
