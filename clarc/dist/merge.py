"""The conflict rule: the graph a replicated state shows.

Every replica holds the same kind of state (:mod:`clarc.dist.state`): per
element, the write with the highest version ``(lamport, agent)``, deletions
as tombstones. The graph a replica shows is a function of that state alone,
:class:`View`, so replicas that have seen the same change sets show the same
graph whatever order the change sets came in; and that graph satisfies every
DSR invariant. The rule, element by element:

1. **Last writer wins.** Of two writes of one element -- a node, an edge
   ``(src, dst, label)``, one attribute -- the one with the higher version
   wins: the higher Lamport clock, and on equal clocks the higher agent id
   (``"speech"`` beats ``"hmc"``). Inserting a node or setting an edge
   replaces all its attributes, deleting removes them: an attribute written
   before the latest insert, set or delete of its element is gone.
2. **Invalid elements are not shown.** A node the DSR would refuse (a bad
   name, a type the ontology does not know) is not shown, nor are its edges;
   an attribute the ontology refuses (unknown, or of the wrong type, say
   after a concurrent change of a node's type) is dropped alone (the value
   it replaced is not shown either: a register keeps the latest write
   only); an edge the ontology refuses (label, endpoint types) or the DSR
   would (a self-loop, a label that is not an identifier) is not shown. An
   RT edge whose merged attributes are not one rigid transform keeps only
   the attributes of its latest write (and is not shown if those are not
   one either).
3. **Deleted endpoints hide edges.** An edge is shown only while both its
   endpoints are shown and were inserted no later than the edge was set: an
   edge set concurrently with the deletion of one of its nodes is hidden,
   and does not come back when a node of that name is inserted again.
4. **One RT parent: the latest.** Of all the RT edges ever set into a node
   (deleted ones included, those refused by rule 2 not), only the one set
   last (highest version; then the higher source name) can be the node's RT
   parent; if it is deleted or hidden by rule 3, the node has no RT parent.
   So of two concurrent re-parentings the later wins, and the loser does
   not come back when the winner goes.
5. **Exclusive groups: the latest.** Between two nodes, of the labels of one
   exclusive group (``is | is_not | finish``), only the edge set last can be
   shown, by the same comparison (then the higher label; deleted edges
   count, those refused by rule 2 do not).
6. **RT cycles: the oldest edge goes.** RT parent edges left by rule 4 may
   close a cycle (two concurrent edits: ``a -RT-> b`` and ``b -RT-> a``). In
   each cycle the edge with the lowest version (then the lowest key) is not
   shown; the node it pointed to has no RT parent. A node has one candidate
   parent, so cycles are disjoint and this leaves a forest.

An element hidden by rules 2-6 stays in the state: it is shown again if the
reason goes (rule 6 only: another edge of the cycle is deleted; rules 4 and
5 never bring a loser back, since the winner's version stays in the state).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from clarc.dist.state import BOTTOM, State, Version
from clarc.dsr import geometry, values
from clarc.dsr.changes import EdgeKey, edge_name
from clarc.dsr.errors import OntologyError
from clarc.dsr.geometry import RT, RT_ATTRS
from clarc.dsr.invariants import LABEL_RE, NAME_RE
from clarc.dsr.ontology import Ontology

LWW = "last-writer-wins"
INVALID = "invalid"
ONTOLOGY = "ontology"
DELETED_ENDPOINT = "deleted-endpoint"
RT_SINGLE_PARENT = "rt-single-parent"
EXCLUSIVE_GROUP = "exclusive-group"
RT_ACYCLIC = "rt-acyclic"


@dataclass(frozen=True)
class Conflict:
    """One conflict the rule settled: what the session journals.

    Attributes:
        rule: which part of the rule settled it (:data:`LWW`, :data:`RT_SINGLE_PARENT`, ...).
        element: the element (``"edge world -RT-> person"``, ``"node 'robot' attribute 'battery'"``).
        won: the side that is shown (a write ``"speech (lamport 7)"``, or an element).
        lost: the side that is not.
        agent: the agent whose change set was being applied when it was settled.
    """

    rule: str
    element: str
    won: str
    lost: str
    agent: str = ""

    def __str__(self) -> str:
        return f"{self.rule}: {self.element}: {self.won} won over {self.lost}"

    def to_record(self) -> dict[str, Any]:
        return {"kind": "conflict", "rule": self.rule, "element": self.element,
                "won": self.won, "lost": self.lost, "agent": self.agent}


def describe(version: Version) -> str:
    return f"{version[1]} (lamport {version[0]})"


@dataclass(frozen=True)
class Hidden:
    """Why an element of the state is not shown: the rule and what won."""

    rule: str
    won: str


@dataclass(frozen=True)
class ShownNode:
    type: str
    attrs: dict[str, Any]
    dropped: tuple[str, ...]  # attributes refused by the ontology


class View:
    """The rule evaluated on demand over one state, memoised (use one per change)."""

    def __init__(self, state: State, ontology: Ontology | None) -> None:
        self.state = state
        self.ontology = ontology
        self._nodes: dict[str, ShownNode | Hidden | None] = {}
        self._types: dict[str, str | Hidden | None] = {}
        self._cands: dict[EdgeKey, tuple[dict[str, Any] | None, Hidden | None]] = {}
        self._parent: dict[str, str | None] = {}

    # ------------------------------------------------------------ nodes --

    def node(self, name: str) -> ShownNode | None:
        """The node as shown (rules 1-2), or ``None``."""
        if name in self._nodes:
            n = self._nodes[name]
            return n if isinstance(n, ShownNode) else None
        base = self._base(name)
        out: ShownNode | Hidden | None = base
        if isinstance(base, str):
            out = self._checked_attrs(name, base, self.state.nodes[name].present_attrs())
        self._nodes[name] = out
        return out if isinstance(out, ShownNode) else None

    def node_hidden(self, name: str) -> Hidden | None:
        base = self._base(name)
        return base if isinstance(base, Hidden) else None

    def node_type(self, name: str) -> str | None:
        """The type of the node if it is shown (cheaper than :meth:`node`)."""
        base = self._base(name)
        return base if isinstance(base, str) else None

    def _base(self, name: str) -> str | Hidden | None:
        """The node's type if it is shown, else why not (``None``: deleted or never there)."""
        if name in self._types:
            return self._types[name]
        reg = self.state.nodes.get(name)
        out: str | Hidden | None
        if reg is None or reg.type is None:
            out = None
        elif not NAME_RE.match(name) or not NAME_RE.match(reg.type):
            out = Hidden(INVALID, f"the DSR refuses node name {name!r} or type {reg.type!r}")
        else:
            out = reg.type
            if self.ontology is not None:
                try:
                    self.ontology.check_node(name, reg.type, {})
                except OntologyError as e:
                    out = Hidden(ONTOLOGY, e.detail)
        self._types[name] = out
        return out

    def _checked_attrs(self, name: str, type_: str, raw: dict[str, Any]) -> ShownNode:
        ont = self.ontology
        attrs: dict[str, Any] = {}
        dropped = []
        for k, v in raw.items():
            try:
                v = values.normalise(v)
                if ont is not None:
                    ont.check_node(name, type_, {k: v})
            except (TypeError, OntologyError):
                dropped.append(k)
                continue
            attrs[k] = v
        return ShownNode(type_, attrs, tuple(dropped))

    # ------------------------------------------------------------ edges --

    def set_version(self, key: EdgeKey) -> Version:
        reg = self.state.edges.get(key)
        return reg.set_version if reg is not None else BOTTOM

    def candidate(self, key: EdgeKey) -> tuple[dict[str, Any] | None, Hidden | None]:
        """The edge's attributes under rules 1-3 (``None``: not shown, and why)."""
        if key in self._cands:
            return self._cands[key]
        out = self._candidate(key)
        self._cands[key] = out
        return out

    def _candidate(self, key: EdgeKey) -> tuple[dict[str, Any] | None, Hidden | None]:
        reg = self.state.edges.get(key)
        if reg is None or not reg.alive:
            return None, None
        src, dst, label = key
        if src == dst or not LABEL_RE.match(label):
            return None, Hidden(INVALID, "the DSR refuses self-loops and labels that are not identifiers")
        ends = []
        for name in (src, dst):
            n = self.node_type(name)
            nreg = self.state.nodes.get(name)
            if n is None or nreg is None:
                why = "its deletion" if nreg is not None and nreg.version != BOTTOM else "its absence"
                return None, Hidden(DELETED_ENDPOINT, f"node {name!r}: {why}")
            if nreg.version > reg.version:
                return None, Hidden(DELETED_ENDPOINT, f"node {name!r} deleted and inserted again "
                                    f"by {describe(nreg.version)}")
            ends.append(n)
        ont = self.ontology
        if ont is not None:
            try:
                ont.check_edge(src, ends[0], dst, ends[1], label, {})
            except OntologyError as e:
                return None, Hidden(ONTOLOGY, e.detail)
        if label == RT:
            # The transform's check is the dear part of walking up a chain: kept on the
            # register until its attributes change.
            stamp = (reg.version, tuple((k, a[0], a[1]) for k, a in reg.attrs.items()))
            if reg.cache is not None and reg.cache[0] == stamp:
                return reg.cache[1]
            attrs = {k: v for k, v in reg.present_attrs().items() if k in RT_ATTRS}
            result: tuple[dict[str, Any] | None, Hidden | None] = (attrs, None)
            if not _is_transform(attrs):
                latest = max((a[0] for a in reg.attrs.values()), default=BOTTOM)
                attrs = {k: v for k, v in attrs.items() if reg.attrs[k][0] == latest}
                result = (attrs, None) if _is_transform(attrs) else (
                    None, Hidden(INVALID, "its attributes are not a rigid transform"))
            reg.cache = (stamp, result)
            return result
        out: dict[str, Any] = {}
        for k, v in reg.present_attrs().items():
            try:
                v = values.normalise(v)
                if ont is not None:
                    ont.check_edge(src, ends[0], dst, ends[1], label, {k: v})
            except (TypeError, OntologyError):
                continue
            out[k] = v
        return out, None

    def dropped_edge_attrs(self, key: EdgeKey) -> list[str]:
        attrs, _ = self.candidate(key)
        reg = self.state.edges.get(key)
        if attrs is None or reg is None:
            return []
        return [k for k in reg.present_attrs() if k not in attrs]

    # --------------------------------------------------------------- RT --

    def contends(self, key: EdgeKey) -> bool:
        """Whether an edge counts in rules 4 and 5: deleted or hidden by rule 3 it does,
        refused by rule 2 (what the DSR would refuse of it alone) it does not."""
        why = self.candidate(key)[1]
        return why is None or why.rule not in (INVALID, ONTOLOGY)

    def rt_top(self, child: str) -> EdgeKey | None:
        """Rule 4: the RT edge into ``child`` set last (deleted or not)."""
        keys = [(s, child, RT) for s in self.state.rt_in.get(child, ())]
        keys = [k for k in keys if self.contends(k)]
        if not keys:
            return None
        return max(keys, key=lambda k: (self.set_version(k), k[0]))

    def candidate_parent(self, child: str) -> str | None:
        """The parent rules 1-4 leave ``child`` (before cycles are broken)."""
        if child in self._parent:
            return self._parent[child]
        top = self.rt_top(child)
        parent = top[0] if top is not None and self.candidate(top)[0] is not None else None
        self._parent[child] = parent
        return parent

    def cycle(self, child: str) -> list[str] | None:
        """The nodes of the candidate-parent cycle through ``child``, if it is on one."""
        path = [child]
        seen = {child}
        node = self.candidate_parent(child)
        while node is not None:
            if node == child:
                return path
            if node in seen:
                return None  # the chain enters a cycle that does not pass through child
            seen.add(node)
            path.append(node)
            node = self.candidate_parent(node)
        return None

    def cycle_loser(self, nodes: list[str]) -> EdgeKey:
        """Rule 6: the edge of a cycle that is not shown."""
        edges = [(self.candidate_parent(n) or "", n, RT) for n in nodes]
        return min(edges, key=lambda k: (self.set_version(k), k))

    # ------------------------------------------------------------ shown --

    def edge(self, key: EdgeKey) -> tuple[dict[str, Any] | None, Hidden | None]:
        """The edge's attributes as shown, or ``None`` and why it is hidden."""
        attrs, why = self.candidate(key)
        if attrs is None:
            return None, why
        src, dst, label = key
        if label == RT:
            top = self.rt_top(dst)
            if top != key and top is not None:
                return None, Hidden(RT_SINGLE_PARENT, f"edge {edge_name(top)}")
            cyc = self.cycle(dst)
            if cyc is not None and self.cycle_loser(cyc) == key:
                return None, Hidden(RT_ACYCLIC, "the newer edges of the cycle "
                                    + " <- ".join(cyc + [dst]))
            return attrs, None
        if self.ontology is not None:
            s, d = self.node_type(src), self.node_type(dst)
            if s is None or d is None:  # not reached: candidate() checked them
                return None, None
            labels = self.state.pairs.get((src, dst), {})
            for group in self.ontology.groups_of(label):
                if not group.applies(s, d):
                    continue
                rivals = [lab for lab in group.labels
                          if lab in labels and self.contends((src, dst, lab))]
                top = max(rivals, key=lambda lab: (self.set_version((src, dst, lab)), lab))
                if top != label:
                    return None, Hidden(EXCLUSIVE_GROUP, f"edge {edge_name((src, dst, top))}")
        return attrs, None


def _is_transform(attrs: dict[str, Any]) -> bool:
    try:
        geometry.matrix_from_attrs(attrs)
    except (ValueError, TypeError):
        return False
    return True
