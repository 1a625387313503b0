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

from typing import Any, Callable, Mapping

from clarc.rete.memories import AlphaMemory, BetaMemory, Test, Token  # noqa: F401  (re-exported)
from clarc.rete.nodes import (  # noqa: F401  (re-exported)
    FilterNode,
    Fold,
    FoldedJoinNode,
    FoldRole,
    FoldTest,
    JoinNode,
    NCCNode,
    NCCPartner,
    NegativeNode,
    ProductionNode,
)
from clarc.rete.wmes import (  # noqa: F401  (re-exported)
    _NO_WME_READS,
    _NONE,
    MISSING,
    WME,
    FieldSpec,
    Key,
    _attr_key,
    binder,
    changed_attrs,
    distinct_test,
    freeze,
    left_getter,
    right_getter,
    wme_key,
)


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
