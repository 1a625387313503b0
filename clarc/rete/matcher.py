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

from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Sequence

from clarc.dsr.changes import ChangeSet, Edge, Node
from clarc.grammar.model import Rule
from clarc.rete.compiler import CompiledChain, bindings_of, compile_lhs
from clarc.rete.network import freeze
from clarc.rete.network import Network, Token, wme_key

APPEARED, UPDATED, DISAPPEARED = "appeared", "updated", "disappeared"


@dataclass(frozen=True)
class MatchInstance:
    """One match of a rule: its bindings and the elements it stands on."""

    rule: Rule
    key: tuple[Any, ...]
    bindings: Mapping[str, Any]  # node variable -> Node, attribute variable -> value
    elements: tuple[Node | Edge, ...]
    rule_index: int = 0  # position of the rule in its matcher

    def value(self, var: str) -> Any:
        """A variable's value: the node's name for node variables."""
        v = self.bindings[var]
        return v.name if isinstance(v, Node) else v

    def names(self) -> dict[str, Any]:
        """Bindings with nodes shown by name (for messages and tests)."""
        return {k: self.value(k) for k in self.bindings}


@dataclass(frozen=True)
class MatchChange:
    kind: str  # appeared | updated | disappeared
    match: MatchInstance

    @property
    def rule(self) -> Rule:
        return self.match.rule


Listener = Callable[[Sequence[MatchChange], ChangeSet | None], None]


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
        self._current: list[dict[tuple[Any, ...], MatchInstance]] = []
        self._running: dict[int, dict[tuple[Any, ...], MatchInstance]] = {}
        # (rule id, match key) -> (instance before this change set, its token now)
        self._pending: dict[tuple[int, tuple[Any, ...]], tuple[MatchInstance | None,
                                                                Token | None]] = {}
        self._token_key: dict[tuple[int, Token], tuple[int, tuple[Any, ...]]] = {}
        self._listeners: list[Listener] = []
        self._by_name: dict[str, int] = {}
        # A rule with no positive pattern (no 'match:', or only negations) matches the
        # network's root token as soon as it is compiled, before compile_lhs has returned
        # its chain: those reports wait here until the chain is known.
        self._early: list[tuple[bool, int, Token]] = []
        for i, rule in enumerate(self.rules):
            self._by_name.setdefault(rule.name, i)
            self._current.append({})
            self.chains.append(compile_lhs(self.network, rule, i, self._early_add, self._early_remove))
            if running and rule.action is not None:
                rid = -(i + 1)  # running chains report under negative ids
                self._running[i] = {}
                self.running_chains[i] = compile_lhs(self.network, rule, rid, self._early_add,
                                                     self._early_remove, state="during")
            self._replay_early()
        self._graph_unsubscribe: Callable[[], None] | None = None
        # What compiling matched (only rules without a positive pattern can match an
        # empty graph) stays pending: it is published when a graph is attached.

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
        for d in deltas:  # retractions first: fewer transient partial matches
            if d.old is not None:
                self.network.retract_wme(d.old)
        for d in deltas:
            if d.new is not None:
                self.network.assert_wme(d.new)
        return self._publish(cs)

    def subscribe(self, listener: Listener) -> Callable[[], None]:
        """``listener(changes, change_set)`` after each change set (``changes`` may be empty)."""
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener) if listener in self._listeners else None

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

    def _instance(self, rule_id: int, t: Token) -> MatchInstance:
        rid = rule_id if rule_id >= 0 else -rule_id - 1
        chain = self.chains[rid] if rule_id >= 0 else self.running_chains[rid]
        elements = tuple(w for w in t.wmes)
        key = (tuple(wme_key(w) for w in elements),
               tuple(freeze(t.values[chain.layout.pos[v]]) for v in chain.attr_vars))
        return MatchInstance(self.rules[rid], key, bindings_of(chain, t), elements, rid)

    def _key(self, rule_id: int, t: Token) -> tuple[Any, ...]:
        rid = rule_id if rule_id >= 0 else -rule_id - 1
        chain = self.chains[rid] if rule_id >= 0 else self.running_chains[rid]
        pos = chain.layout.pos
        return (tuple(wme_key(w) for w in t.wmes),
                tuple(freeze(t.values[pos[v]]) for v in chain.attr_vars))

    def _early_add(self, rule_id: int, t: Token) -> None:
        if self._compiled(rule_id):
            self._on_add(rule_id, t)
        else:
            self._early.append((True, rule_id, t))

    def _early_remove(self, rule_id: int, t: Token) -> None:
        if self._compiled(rule_id):
            self._on_remove(rule_id, t)
        else:
            self._early.append((False, rule_id, t))

    def _compiled(self, rule_id: int) -> bool:
        return rule_id < len(self.chains) if rule_id >= 0 else -rule_id - 1 in self.running_chains

    def _replay_early(self) -> None:
        early, self._early = self._early, []
        for added, rule_id, t in early:
            (self._on_add if added else self._on_remove)(rule_id, t)

    def _on_add(self, rule_id: int, t: Token) -> None:
        # Only the key now: the match object is built at publication, for net changes.
        k = (rule_id, self._key(rule_id, t))
        self._token_key[(rule_id, t)] = k
        old = self._pending[k][0] if k in self._pending else self._store(rule_id).get(k[1])
        self._pending[k] = (old, t)

    def _on_remove(self, rule_id: int, t: Token) -> None:
        k = self._token_key.pop((rule_id, t))
        old = self._pending[k][0] if k in self._pending else self._store(rule_id).get(k[1])
        self._pending[k] = (old, None)

    def _store(self, rule_id: int) -> dict[tuple[Any, ...], MatchInstance]:
        if rule_id >= 0:
            return self._current[rule_id]
        return self._running[-rule_id - 1]

    def _flush(self) -> dict[tuple[int, tuple[Any, ...]], tuple[MatchInstance | None, Token | None]]:
        pending, self._pending = self._pending, {}
        return pending

    def _publish(self, cs: ChangeSet | None) -> list[MatchChange]:
        changes: list[MatchChange] = []
        for (rule_id, key), (old, token) in self._flush().items():
            store = self._store(rule_id)
            new = self._instance(rule_id, token) if token is not None else None
            if new is None:
                if old is not None:
                    del store[key]
                    if rule_id >= 0:
                        changes.append(MatchChange(DISAPPEARED, old))
                continue
            store[key] = new
            if rule_id < 0:
                continue
            if old is None:
                changes.append(MatchChange(APPEARED, new))
            elif any(a != b for a, b in zip(old.elements, new.elements)):
                changes.append(MatchChange(UPDATED, new))
        # Listeners hear of every change set, even one that changed no public
        # match: the running patterns (pre-emption) may have changed.
        for listener in list(self._listeners):
            listener(changes, cs)
        return changes
