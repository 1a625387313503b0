"""Property-based tests of the DSR (hypothesis).

What these check is what every layer above the DSR takes for granted:

1. whatever is edited, RT edges stay a forest and a rejected change leaves
   the graph exactly as it was;
2. the journal replays to the live graph, at the end and at any instant;
3. a snapshot (YAML or JSON) reads back as the graph that was written;
4. transforms along kinematic chains are consistent (inverse, chain rule,
   points) and never stale;
5. subscribers see each committed change set once, in commit order, and its
   ops and deltas both reproduce the producer's graph.

Edits are drawn against the current graph (mostly existing names, some
unknown ones), so that most edits do something and some are rejected.
A failing property here documents a bug in ``clarc.dsr``: the library is
not changed to make it pass.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, event, example, given, note, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from hypothesis.stateful import (RuleBasedStateMachine, initialize, invariant, rule,
                                 run_state_machine_as_test)

from clarc.dsr import (DSRError, DSRGraph, GeometryError, JournalWriter, NotFoundError,
                       dumps_yaml, loads_snapshot, replay)
from clarc.dsr.changes import InsertNode, SetEdge
from clarc.dsr.invariants import LABEL_RE, NAME_RE
from clarc.dsr.snapshot import dumps_json

RT = "RT"

# ------------------------------------------------------------ vocabulary ---

NAMES = ["world", "robot", "person", "cup", "table", "arm", "n_7", "a.b"]
TYPES = ["world", "robot", "person", "object", "status"]
SYMBOLIC = ["is_with", "is_not", "in", "looks_at"]
ATTR_KEYS = ["battery", "text", "k", "n", "pose", "ok"]
GHOST = "ghost"  # never inserted: edits naming it are always rejected
LOG = "log"  # touched only by the reactive subscriber of test 5b

assert all(NAME_RE.match(n) for n in NAMES + TYPES + [GHOST, LOG])
assert all(LABEL_RE.match(lab) for lab in SYMBOLIC + [RT])


class Deliberate(Exception):
    """Raised inside a transaction block to abandon it."""


# ------------------------------------------------------------- values ---

TRICKY_STRINGS = ['a: b', '{x: 1}', '[1, 2]', '"quoted"', "it's", "l'\"x\"", 'ünïcødé ✓',
                  '#not a comment', '- item', '', ' ', 'null', 'true', 'no', '1e5', '0x1F',
                  '1:30', '~', '\\', 'a\\nb', 'line\nbreak', 'tab\there', '!array', '&a *a',
                  '{{$var}}', '%', '@', '`', '|', '>', '😀', '->', 'a -RT-> b']

texts = st.one_of(st.text(max_size=10), st.sampled_from(TRICKY_STRINGS))
finite_floats = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.sampled_from([0.0, -0.0, 1e-5, -2e-7, 5e-324, 2.2250738585072014e-308, 1e16, -1.5e300,
                     1.7976931348623157e308, 123456789.125, 0.1]))
any_floats = st.one_of(finite_floats, st.sampled_from([math.inf, -math.inf, math.nan]))
big_ints = st.one_of(st.integers(), st.sampled_from([0, -1, 2**31, -(2**63), 10**30]))
plain_scalars = st.one_of(st.none(), st.booleans(), big_ints, finite_floats, texts)
plain_lists = st.recursive(st.lists(plain_scalars, max_size=4),
                           lambda inner: st.lists(inner, max_size=3), max_leaves=8)

shapes = hnp.array_shapes(min_dims=0, max_dims=2, min_side=0, max_side=4)
arrays_f64_any = hnp.arrays(np.float64, shapes, elements=any_floats)
arrays_i32 = hnp.arrays(np.int32, shapes)
arrays_other = hnp.arrays(st.sampled_from([np.float32, np.int64, np.uint8, np.bool_]),
                          hnp.array_shapes(min_dims=0, max_dims=2, max_side=3))

# JSON-safe values: what a journal must carry (finite floats, plain arrays).
edit_values = st.one_of(plain_scalars, st.lists(plain_scalars, max_size=3),
                        hnp.arrays(np.float64, hnp.array_shapes(max_dims=2, max_side=3),
                                   elements=st.floats(-1e6, 1e6)),
                        hnp.arrays(np.int32, hnp.array_shapes(max_dims=1, max_side=3)))
# The full range of values the DSR accepts (normalise() takes numpy scalars too).
all_values = st.one_of(plain_scalars, any_floats, plain_lists, arrays_f64_any, arrays_i32,
                       st.sampled_from([np.float64(0.5), np.int32(7), np.int64(-3),
                                        np.bool_(True), np.float32(0.25)]))


def attr_dicts(values: st.SearchStrategy[Any] = edit_values, max_size: int = 3):
    return st.dictionaries(st.sampled_from(ATTR_KEYS), values, max_size=max_size)


translations = st.lists(st.floats(-10, 10), min_size=3, max_size=3)
rotations = st.lists(st.floats(-7, 7), min_size=3, max_size=3)


# ------------------------------------------------------ graph content ---

def content(g: DSRGraph) -> tuple[list, list]:
    """The graph's content in iteration order. Nodes and edges are immutable
    values, so holding them is a faithful copy of the graph as it is now."""
    return list(g.nodes.items()), list(g.edges.items())


def content_equal(a: tuple[list, list], b: tuple[list, list]) -> bool:
    """Same nodes and edges with equal attributes; order ignored."""
    an, ae = dict(a[0]), dict(a[1])
    bn, be = dict(b[0]), dict(b[1])
    return (an.keys() == bn.keys() and ae.keys() == be.keys()
            and all(an[k] == bn[k] for k in an) and all(ae[k] == be[k] for k in ae))


def describe(c: tuple[list, list]) -> str:
    nodes, edges = c
    return "\n".join([f"  {n!r}" for _, n in nodes] + [f"  {e!r}" for _, e in edges])


def rt_digraph(g: DSRGraph) -> nx.DiGraph:
    """The RT edges only, rebuilt independently of the graph's own indices."""
    d = nx.DiGraph()
    d.add_nodes_from(g.nodes)
    d.add_edges_from((e.src, e.dst) for e in g.edges.values() if e.label == RT)
    return d


def check_forest_and_indices(g: DSRGraph) -> None:
    """RT edges form a forest; every index agrees with the edge table."""
    d = rt_digraph(g)
    for n, deg in d.in_degree():
        assert deg <= 1, f"{n!r} has {deg} RT parents"
    assert nx.is_directed_acyclic_graph(d), f"RT cycle: {nx.find_cycle(d)}"
    assert len(d) == 0 or nx.is_branching(d)
    for key, e in g.edges.items():
        assert key == (e.src, e.dst, e.label)
        assert e.src in g.nodes and e.dst in g.nodes, f"dangling edge {e}"
        assert e.src != e.dst, f"self-loop {e}"
        assert (e.transform is not None) == (e.label == RT)
    for name, node in g.nodes.items():
        assert node.name == name
        parents = list(d.predecessors(name))
        assert g.rt_parent(name) == (parents[0] if parents else None)
        assert sorted(g.rt_children(name)) == sorted(d.successors(name))
        assert ({e.key for e in g.get_edges(src=name)}
                == {k for k in g.edges if k[0] == name})
        assert ({e.key for e in g.get_edges(dst=name)}
                == {k for k in g.edges if k[1] == name})
    for label in {k[2] for k in g.edges} | {RT}:
        assert {e.key for e in g.get_edges(label=label)} == {k for k in g.edges if k[2] == label}
    for t in {n.type for n in g.nodes.values()}:
        assert [n.name for n in g.get_nodes_by_type(t)] == [
            n for n, node in g.nodes.items() if node.type == t]


# ------------------------------------------------------------- edits ---

def edits(g: DSRGraph, values: st.SearchStrategy[Any] = edit_values) -> dict[str, st.SearchStrategy]:
    """One strategy per kind of edit, drawn against ``g`` as it is now."""
    existing = list(g.nodes)
    names = st.sampled_from(existing * 6 + NAMES) if existing else st.sampled_from(NAMES)
    new_names = st.sampled_from(NAMES + existing[:1])
    edge_keys = list(g.edges)
    some_edge = (st.sampled_from(edge_keys) if edge_keys
                 else st.tuples(names, names, st.sampled_from(SYMBOLIC + [RT])))
    attrs = attr_dicts(values)
    simple = {
        "insert_node": st.tuples(st.just("insert_node"), new_names, st.sampled_from(TYPES), attrs),
        "update_node": st.tuples(st.just("update_node"), names, attrs),
        "remove_node_attrs": st.tuples(st.just("remove_node_attrs"), names,
                                       st.lists(st.sampled_from(ATTR_KEYS), max_size=2)),
        "delete_node": st.tuples(st.just("delete_node"), names),
        "set_edge": st.tuples(st.just("set_edge"), names, names, st.sampled_from(SYMBOLIC),
                              attrs),
        "set_rt": st.tuples(st.just("set_rt"), names, names, translations, rotations),
        "update_edge": st.tuples(st.just("update_edge"), some_edge, attrs, translations),
        "delete_edge": st.tuples(st.just("delete_edge"), some_edge),
        "reparent": st.tuples(st.just("reparent"), names, names, translations, rotations,
                              st.booleans()),
        "invalid": st.tuples(st.just("invalid"), names, names, st.integers(0, 6)),
    }
    simple_any = st.one_of(*simple.values())
    compound = {
        "tx": st.tuples(st.just("tx"), st.lists(simple_any, max_size=5),
                        st.sampled_from([None, None, "raise", "invalid"]), names, names,
                        st.integers(0, 6)),
        "nested": st.tuples(st.just("nested"), st.lists(simple_any, max_size=3),
                            st.lists(simple_any, min_size=1, max_size=3)),
    }
    return {**simple, **compound}


def any_edit(g: DSRGraph, values: st.SearchStrategy[Any] = edit_values) -> st.SearchStrategy:
    return st.one_of(*edits(g, values).values())


def invalid_edit(g: DSRGraph, a: str, b: str, which: int) -> None:
    """An edit that is always rejected with a DSRError, whatever the graph."""
    if which == 0:
        g.insert_node("bad name", "object")  # space in a name
    elif which == 1:
        g.insert_or_assign_edge(a, a, "is_with")  # self-loop (or unknown node)
    elif which == 2:
        g.insert_or_assign_edge(a, GHOST, "in")  # unknown node
    elif which == 3:
        g.insert_or_assign_edge(a, b, RT, translation=[math.nan, 0, 0])  # not a transform
    elif which == 4:
        g.insert_or_assign_edge(a, b, RT, colour="red")  # RT edges hold only a transform
    elif which == 5:
        g.insert_or_assign_edge(a, b, "bad label")
    else:
        g.update_node(a, bad={"a": 1})  # mappings are not attribute values
    raise AssertionError(f"invalid edit #{which} on {a!r}, {b!r} was accepted")


def perform(g: DSRGraph, e: tuple) -> None:
    """Run one edit; raises DSRError (or Deliberate) if it is rejected."""
    kind = e[0]
    if kind == "insert_node":
        _, name, type_, attrs = e
        g.insert_node(name, type_, **attrs)
    elif kind == "update_node":
        _, name, attrs = e
        g.update_node(name, **attrs)
    elif kind == "remove_node_attrs":
        _, name, keys = e
        g.remove_node_attrs(name, *keys)
    elif kind == "delete_node":
        g.delete_node(e[1])
    elif kind == "set_edge":
        _, src, dst, label, attrs = e
        g.insert_or_assign_edge(src, dst, label, **attrs)
    elif kind == "set_rt":
        _, src, dst, t, r = e
        g.insert_or_assign_edge(src, dst, RT, translation=t, rotation=r)
    elif kind == "update_edge":
        _, key, attrs, t = e
        if key[2] == RT:
            g.update_edge(*key, translation=t)
        else:
            g.update_edge(*key, **attrs)
    elif kind == "delete_edge":
        g.delete_edge(*e[1])
    elif kind == "reparent":
        _, child, parent, t, r, add_first = e
        with g.transaction():
            old = g.rt_parent(child)
            if old is None or old == parent:
                g.insert_or_assign_edge(parent, child, RT, translation=t, rotation=r)
            elif add_first:  # a transient second parent is allowed inside a transaction
                g.insert_or_assign_edge(parent, child, RT, translation=t, rotation=r)
                g.delete_edge(old, child, RT)
            else:
                g.delete_edge(old, child, RT)
                g.insert_or_assign_edge(parent, child, RT, translation=t, rotation=r)
    elif kind == "invalid":
        invalid_edit(g, *e[1:])
    elif kind == "tx":
        _, subs, fail, a, b, which = e
        with g.transaction():
            for sub in subs:
                try:  # a rejected edit inside a transaction undoes only itself
                    perform(g, sub)
                except (DSRError, Deliberate):
                    pass
            if fail == "raise":
                raise Deliberate("abandon the transaction")
            if fail == "invalid":
                invalid_edit(g, a, b, which)
    elif kind == "nested":
        _, outer, inner = e
        with g.transaction():
            for sub in outer:
                try:
                    perform(g, sub)
                except (DSRError, Deliberate):
                    pass
            mid = content(g)
            try:
                with g.transaction():
                    for sub in inner:
                        try:
                            perform(g, sub)
                        except (DSRError, Deliberate):
                            pass
                    raise Deliberate("abandon the inner block")
            except Deliberate:
                pass
            assert content_equal(content(g), mid), "a failed nested block left edits behind"
    else:  # pragma: no cover
        raise ValueError(kind)


def attempt(g: DSRGraph, e: tuple) -> bool:
    """Run an edit; if it is rejected, check that nothing of it remains."""
    before, seq, lamport = content(g), g.seq, g.lamport
    try:
        perform(g, e)
    except (DSRError, Deliberate) as err:
        after = content(g)
        assert content_equal(after, before), (
            f"rejected edit {e!r} ({err}) changed the graph\nbefore:\n{describe(before)}"
            f"\nafter:\n{describe(after)}")
        assert (g.seq, g.lamport) == (seq, lamport), "a rejected edit counted as a change set"
        return False
    return True


# ============================================================ 1. forest ===

class RTForestMachine(RuleBasedStateMachine):
    """Random edits, one rule per kind; the graph is checked after each."""

    def __init__(self) -> None:
        super().__init__()
        self.g = DSRGraph(agent="fuzz")

    @initialize(data=st.data())
    def seed(self, data: st.DataObject) -> None:
        for name in data.draw(st.lists(st.sampled_from(NAMES), unique=True, min_size=2),
                              label="seed nodes"):
            self.g.insert_node(name, "object")

    def _run(self, data: st.DataObject, kind: str) -> None:
        e = data.draw(edits(self.g)[kind], label=kind)
        event(f"{kind}: {'applied' if attempt(self.g, e) else 'rejected'}")

    @rule(data=st.data())
    def insert_node(self, data: st.DataObject) -> None:
        self._run(data, "insert_node")

    @rule(data=st.data())
    def update_node(self, data: st.DataObject) -> None:
        self._run(data, "update_node")

    @rule(data=st.data())
    def remove_node_attrs(self, data: st.DataObject) -> None:
        self._run(data, "remove_node_attrs")

    @rule(data=st.data())
    def delete_node(self, data: st.DataObject) -> None:
        self._run(data, "delete_node")

    @rule(data=st.data())
    def set_symbolic_edge(self, data: st.DataObject) -> None:
        self._run(data, "set_edge")

    @rule(data=st.data())
    def set_rt_edge(self, data: st.DataObject) -> None:
        self._run(data, "set_rt")

    @rule(data=st.data())
    def set_rt_edge_again(self, data: st.DataObject) -> None:  # RT edges are the point here
        self._run(data, "set_rt")

    @rule(data=st.data())
    def update_edge(self, data: st.DataObject) -> None:
        self._run(data, "update_edge")

    @rule(data=st.data())
    def delete_edge(self, data: st.DataObject) -> None:
        self._run(data, "delete_edge")

    @rule(data=st.data())
    def reparent(self, data: st.DataObject) -> None:
        self._run(data, "reparent")

    @rule(data=st.data())
    def invalid_edit(self, data: st.DataObject) -> None:
        e = data.draw(edits(self.g)["invalid"], label="invalid")
        assert not attempt(self.g, e), f"{e!r} was accepted"

    @rule(data=st.data())
    def transaction(self, data: st.DataObject) -> None:
        self._run(data, "tx")

    @rule(data=st.data())
    def nested_transaction(self, data: st.DataObject) -> None:
        self._run(data, "nested")

    @invariant()
    def rt_edges_form_a_forest(self) -> None:
        check_forest_and_indices(self.g)
        event(f"RT edges: {sum(1 for k in self.g.edges if k[2] == RT)}")


def test_random_edits_keep_rt_forest_and_rejections_change_nothing():
    """Whatever agents do, a user can rely on: every node has at most one RT
    parent (one frame of reference), RT edges never form a cycle, the query
    indices agree with the edges, and a change the DSR rejects (DSRError, or
    an exception leaving a transaction block) leaves no trace: same content,
    no change set counted."""
    run_state_machine_as_test(RTForestMachine, settings=settings(
        max_examples=60, stateful_step_count=25, deadline=None))


@st.composite
def abandoned_cases(draw):
    """A graph (as ops) and edits against it, to be made then abandoned."""
    ops = draw(graph_specs(st.integers(0, 9), names=st.sampled_from(NAMES)))
    options = edits(build(ops))
    abandoned = draw(st.lists(st.one_of(*(options[k] for k in (
        "update_node", "delete_node", "set_edge", "set_rt", "update_edge", "delete_edge"))),
        min_size=1, max_size=3))
    return ops, abandoned


@settings(max_examples=40, deadline=None)
@given(case=abandoned_cases())
# Bug: rolling back a deleted node (or a changed edge) re-inserts it at the end.
@example(case=([InsertNode("world", "world", {}), InsertNode("robot", "world", {})],
               [("delete_node", "world")]))
def test_rejected_change_keeps_iteration_order(case):
    """A rejected change leaves the graph *exactly* as before, including the
    insertion order a user sees in ``g.nodes``/``g.edges`` and hence the text
    of ``dumps_yaml`` (documented as deterministic, in insertion order)."""
    ops, abandoned = case
    g = build(ops)
    before = (list(g.nodes), list(g.edges), dumps_yaml(g))
    with pytest.raises(Deliberate):
        perform(g, ("tx", abandoned, "raise", "", "", 0))
    assert (list(g.nodes), list(g.edges), dumps_yaml(g)) == before


# =========================================================== 2. journal ===

_journal_ids = itertools.count()


def _journal_session(tmp_path, data, values):
    """A live session journalled to a file: the path and the graph's content
    after each step, stamped with the (fake, strictly increasing) clock."""
    path = tmp_path / f"session-{next(_journal_ids)}.jsonl"
    now = [0.0]
    g = DSRGraph(agent="live", clock=lambda: now[0])
    # Some content before the journal is attached: written as one first change set.
    for _ in range(data.draw(st.integers(0, 3), label="edits before attach")):
        attempt(g, data.draw(any_edit(g, values)))
    history = [(now[0], content(g))]
    with JournalWriter(path) as writer:
        writer.attach(g)
        for _ in range(data.draw(st.integers(1, 20), label="n edits")):
            now[0] += 1.0
            attempt(g, data.draw(any_edit(g, values)))
            history.append((now[0], content(g)))
    return path, g, history


@settings(max_examples=50, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_journal_replay_rebuilds_graph_at_any_instant(tmp_path, data):
    """The journal is the complete record of a session: replaying it gives
    the live graph, and ``replay(path, until=t)`` gives the graph exactly as
    it was at time ``t`` (what a user inspecting a past session relies on)."""
    path, g, history = _journal_session(tmp_path, data, edit_values)
    assert g.same_as(replay(path)), "replay differs from the live graph"
    for t, past in history:
        for until in (t, t + 0.5):
            replayed = content(replay(path, until=until))
            assert content_equal(replayed, past), (
                f"replay(until={until}) differs\nreplayed:\n{describe(replayed)}"
                f"\nexpected:\n{describe(past)}")


_value_names = st.sampled_from(NAMES[:3])
value_edits = st.lists(st.one_of(
    st.tuples(st.just("insert_node"), _value_names, st.sampled_from(TYPES), attr_dicts(all_values)),
    st.tuples(st.just("update_node"), _value_names, attr_dicts(all_values)),
    st.tuples(st.just("set_edge"), _value_names, _value_names, st.sampled_from(SYMBOLIC),
              attr_dicts(all_values))), min_size=1, max_size=6)


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(edits_=value_edits, attach_after=st.integers(0, 2))
# Bug: a numpy scalar is kept as is in the op: json cannot write it (SubscriberError).
@example(edits_=[("insert_node", "world", "world", {"battery": np.int32(7)})], attach_after=0)
# Bug: an array holding inf/NaN cannot be journalled (json allow_nan=False), live or at attach.
@example(edits_=[("insert_node", "world", "world", {"pose": np.array([math.inf])})],
         attach_after=0)
@example(edits_=[("insert_node", "world", "world", {"pose": np.array([math.nan])})],
         attach_after=1)
# Bug: an empty array of shape (0, 3) is replayed with shape (0,).
@example(edits_=[("insert_node", "world", "world", {"pose": np.zeros((0, 3))})], attach_after=0)
def test_journal_records_every_value_the_dsr_accepts(tmp_path, edits_, attach_after):
    """Any attribute value the DSR accepts (NaN/inf, arrays with NaN, numpy
    scalars, nested lists, empty arrays) can be journalled and replayed: a
    user never loses a change from the record because of the value it carried."""
    path = tmp_path / f"values-{next(_journal_ids)}.jsonl"
    g = DSRGraph(agent="live")
    for e in edits_[:attach_after]:
        attempt(g, e)
    with JournalWriter(path) as writer:
        writer.attach(g)
        for e in edits_[attach_after:]:
            attempt(g, e)
    replayed = replay(path)
    assert g.same_as(replayed), f"replay differs:\n{describe(content(replayed))}"


# ========================================================== 3. snapshots ===

simple_names = st.sampled_from(NAMES + ["x1", "x2", "x3", "x4", "x5"])
any_names = st.from_regex(NAME_RE)  # what invariants.NAME_RE accepts (match, as the DSR does)
any_labels = st.from_regex(LABEL_RE, fullmatch=True).filter(lambda s: s != RT)

snapshot_values = st.one_of(texts, big_ints, any_floats, st.booleans(), st.none(), plain_lists,
                            arrays_f64_any, arrays_i32, arrays_other)


@st.composite
def graph_specs(draw, values=None, names=simple_names, types=st.sampled_from(TYPES),
                labels=st.sampled_from(SYMBOLIC), keys=st.sampled_from(ATTR_KEYS)):
    """Ops building a random valid graph (nodes, an RT forest, symbolic edges)."""
    node_names = draw(st.lists(names, min_size=1, max_size=6, unique=True))
    attrs = (st.dictionaries(keys, values, max_size=3) if values is not None
             else st.just({}))
    ops: list = [InsertNode(n, draw(types), draw(attrs)) for n in node_names]
    for i, n in enumerate(node_names[1:], 1):
        if draw(st.booleans()):
            parent = node_names[draw(st.integers(0, i - 1))]
            ops.append(SetEdge(parent, n, RT, {"translation": draw(translations),
                                               "rotation": draw(rotations)}))
    if len(node_names) > 1:
        pairs = st.lists(st.sampled_from(node_names), min_size=2, max_size=2, unique=True)
        for _ in range(draw(st.integers(0, 5))):
            src, dst = draw(pairs)
            ops.append(SetEdge(src, dst, draw(labels), draw(attrs)))
    return ops


def build(ops) -> DSRGraph:
    g = DSRGraph()
    g.apply(ops)
    return g


def _one_node(**attrs) -> list:
    return [InsertNode("world", "world", attrs)]


def _edge_between(src: str, dst: str) -> list:
    return [InsertNode(src, "object", {}), InsertNode(dst, "object", {}), SetEdge(src, dst, "in", {})]


@pytest.mark.parametrize("fmt", ["yaml", "json"])
@settings(max_examples=60, deadline=None)
@given(ops=graph_specs(snapshot_values))
# Bug: characters PyYAML refuses (DEL, C1 controls, U+FFFE/U+FFFF) are written raw: unreadable.
@example(ops=_one_node(text="\x7f"))
# Bug: NEL / LINE SEPARATOR / PARAGRAPH SEPARATOR are written raw and read back as a space.
@example(ops=_one_node(text="a\u2028b"))
@example(ops=_one_node(text=["\x85"]))
# Bug: an empty array of shape (0, 3) is read back with shape (0,).
@example(ops=_one_node(pose=np.zeros((0, 3))))
def test_snapshot_round_trip_is_identity(fmt, ops):
    """Saving a graph and loading it back gives the same graph (any attribute
    value: strings with quotes, unicode, colons, braces; ints; floats tiny,
    huge, negative, inf, NaN; bools; None; nested lists; numpy arrays), and
    saving is a fixed point: dumping twice, or dumping the reloaded graph,
    gives the same text."""
    g = build(ops)
    dumps = dumps_yaml if fmt == "yaml" else dumps_json
    text = dumps(g)
    note(text)
    assert dumps(g) == text
    loaded = loads_snapshot(text)
    assert loaded.same_as(g), f"reloaded graph differs:\n{describe(content(loaded))}"
    assert dumps(loaded) == text


@pytest.mark.parametrize("fmt", ["yaml", "json"])
@settings(max_examples=60, deadline=None)
@given(ops=graph_specs(st.integers(0, 9), names=any_names, types=any_names, labels=any_labels,
                       keys=st.text(min_size=1, max_size=6)))
# Bug (fixed): a non-printable character in an attribute key was written raw.
@example(ops=[InsertNode("world", "world", {"\x7f": 0})])
def test_snapshot_round_trip_any_names(fmt, ops):  # noqa: D103 (docstring below)
    """Every node name the DSR accepts (``NAME_RE``), every type and label,
    and any attribute key survive a snapshot round trip: a graph the DSR
    holds can always be saved and restored."""
    g = build(ops)
    dumps = dumps_yaml if fmt == "yaml" else dumps_json
    text = dumps(g)
    note(text)
    loaded = loads_snapshot(text)
    assert loaded.same_as(g), f"reloaded graph differs:\n{describe(content(loaded))}"
    assert dumps(loaded) == text


# ========================================================= 4. geometry ===

def _rot(rx: float, ry: float, rz: float) -> np.ndarray:
    """Rx @ Ry @ Rz, written out independently of clarc.dsr.geometry."""
    cx, sx, cy, sy, cz, sz = (math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry),
                              math.cos(rz), math.sin(rz))
    rot_x = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    rot_y = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rot_z = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rot_x @ rot_y @ rot_z


def _pose(t, r) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = _rot(*r)
    m[:3, 3] = t
    return m


@st.composite
def rt_forests(draw):
    """Up to 15 nodes; each either a root or the RT child of an earlier node,
    with a random pose given as translation/rotation or as a 4x4 matrix."""
    n = draw(st.integers(1, 15))
    spec = []
    for i in range(n):
        parent = None if i == 0 or draw(st.integers(0, 9)) == 0 else draw(st.integers(0, i - 1))
        spec.append((parent, draw(translations), draw(rotations), draw(st.booleans())))
    return spec


def _build_forest(spec, cache: bool = True):
    g = DSRGraph(cache_transforms=cache)
    world: dict[str, np.ndarray] = {}  # pose in the frame of the node's root (oracle)
    root: dict[str, str] = {}
    with g.transaction():
        for i, (parent, t, r, as_matrix) in enumerate(spec):
            name = f"f{i}"
            g.insert_node(name, "object")
            if parent is None:
                world[name], root[name] = np.eye(4), name
                continue
            p = f"f{parent}"
            pose = _pose(t, r)
            if as_matrix:
                g.insert_or_assign_edge(p, name, RT, matrix=pose)
            else:
                g.insert_or_assign_edge(p, name, RT, translation=t, rotation=r)
            world[name], root[name] = world[p] @ pose, root[p]
    return g, world, root


@settings(max_examples=60, deadline=None)
@given(spec=rt_forests(), cache=st.booleans(),
       point=st.lists(st.floats(-5, 5), min_size=3, max_size=3))
def test_transforms_inverse_chain_rule_and_points(spec, cache, point):
    """For every pair of nodes in a kinematic tree: ``transform(a, b)`` is the
    pose of ``b`` in ``a``'s frame (as composed along the chain by hand),
    ``transform(a, b) @ transform(b, a)`` is the identity, transforms compose
    (``T(a, c) == T(a, b) @ T(b, c)``), ``transform_point`` agrees with
    ``transform``, and nodes in different trees have no transform."""
    g, world, root = _build_forest(spec, cache)
    names = list(g.nodes)
    eye = np.eye(4)
    tf = {}
    for a in names:
        for b in names:
            if root[a] != root[b]:
                with pytest.raises(GeometryError):
                    g.transform(a, b)
                continue
            tf[a, b] = g.transform(a, b)
            expected = np.linalg.inv(world[a]) @ world[b]
            assert np.allclose(tf[a, b], expected, atol=1e-9), (a, b)
    for (a, b), m in tf.items():
        assert np.allclose(m @ tf[b, a], eye, atol=1e-9), (a, b)
        p = g.transform_point(a, b, point)
        assert np.allclose(p, (m @ [*point, 1.0])[:3], atol=1e-9), (a, b)
    for (a, b), m in tf.items():
        for c in names:
            if (b, c) in tf:
                assert np.allclose(tf[a, c], m @ tf[b, c], atol=1e-9), (a, b, c)


_idx = st.integers(0, 30)
tree_steps = st.lists(st.one_of(
    st.tuples(st.just("add"), st.none() | _idx, translations, rotations),
    st.tuples(st.just("move"), _idx, translations, rotations),
    st.tuples(st.just("delete"), _idx),
    st.tuples(st.just("query"), _idx, _idx)), max_size=25)


@settings(max_examples=60, deadline=None)
@given(steps=tree_steps)
# Bug: transform(x, x) is cached; deleting an x with no RT edge keeps the cache entry.
@example(steps=[("add", None, [0.0] * 3, [0.0] * 3), ("delete", 0)])
def test_transforms_are_never_stale(steps):
    """A user querying transforms while the tree changes (moves, new and
    deleted nodes) always gets the transform of the current graph (compared
    with poses composed by hand), and a deleted node has no transform at all
    (NotFoundError), whatever was asked before."""
    g = DSRGraph()
    g.insert_node("root", "world")
    parent: dict[str, tuple[str, np.ndarray]] = {}  # child -> (parent, pose in parent)
    made: list[str] = []

    def pose_in_root(name: str):
        m = np.eye(4)
        while name in parent:
            p, pose = parent[name]
            m = pose @ m
            name = p
        return m if name == "root" else None

    for i, step in enumerate(steps):
        names = list(g.nodes)
        if step[0] == "add":
            _, at, t, r = step
            name = f"n{i}"
            made.append(name)
            g.insert_node(name, "object")
            if at is not None:
                p = names[at % len(names)]
                g.insert_or_assign_edge(p, name, RT, translation=t, rotation=r)
                parent[name] = (p, _pose(t, r))
        elif step[0] == "move":
            rts = [k for k in g.edges if k[2] == RT]
            if rts:
                p, c, _ = rts[step[1] % len(rts)]
                g.update_edge(p, c, RT, translation=step[2], rotation=step[3])
                parent[c] = (p, _pose(step[2], step[3]))
        elif step[0] == "delete":
            victims = names[1:]
            if victims:
                v = victims[step[1] % len(victims)]
                g.delete_node(v)
                parent.pop(v, None)
                for c in [c for c, (p, _) in parent.items() if p == v]:
                    del parent[c]
        else:
            a, b = names[step[1] % len(names)], names[step[2] % len(names)]
            pa, pb = pose_in_root(a), pose_in_root(b)
            if a == b or (pa is not None and pb is not None):
                expected = np.eye(4) if a == b else np.linalg.inv(pa) @ pb
                assert np.allclose(g.transform(a, b), expected, atol=1e-9), (a, b)
        for name in g.nodes:
            assert np.allclose(g.transform(name, name), np.eye(4))
            pose = pose_in_root(name)
            if pose is not None:
                assert np.allclose(g.transform("root", name), pose, atol=1e-9), name
                assert np.allclose(g.transform(name, "root"), np.linalg.inv(pose), atol=1e-9), name
        for name in made:
            if name not in g.nodes:
                with pytest.raises(NotFoundError):
                    g.transform(name, name)
                with pytest.raises(NotFoundError):
                    g.transform("root", name)


# ====================================================== 5. subscribers ===

def _changed(before: tuple[list, list], after: tuple[list, list]) -> dict:
    """The net difference: (kind, key) -> (old or None, new or None)."""
    out = {}
    for kind, b, a in (("node", dict(before[0]), dict(after[0])),
                       ("edge", dict(before[1]), dict(after[1]))):
        for key in b.keys() | a.keys():
            old, new = b.get(key), a.get(key)
            if old is None or new is None or old != new:
                out[kind, key] = (old, new)
    return out


@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_subscribers_get_each_change_set_once_in_order_with_net_deltas(data):
    """A subscriber (a replica, a matcher) can rely on: each committed change
    set arrives once, in commit order, never for a rejected change; its ops
    applied to a replica reproduce the producer; its deltas are exactly the
    net effect (old and new value of every element that changed)."""
    now = [0.0]
    g = DSRGraph(agent="producer", clock=lambda: now[0])
    received = []
    g.subscribe(received.append)
    replica = DSRGraph(agent="replica")
    from_deltas: dict = {"node": {}, "edge": {}}
    for _ in range(data.draw(st.integers(1, 25), label="n edits")):
        now[0] += 1.0
        before, seq = content(g), g.seq
        ok = attempt(g, data.draw(any_edit(g)))
        after = content(g)
        new = received[seq:]  # received[i] is change set #i+1
        assert len(new) <= 1, f"one edit gave {len(new)} change sets"
        if not ok:
            assert new == [], "a rejected change was published"
        changed = _changed(before, after)
        if changed:
            assert len(new) == 1, "a change was not published"
        for cs in new:
            assert cs.seq == seq + 1 == g.seq and cs.time == now[0]
            deltas = {(d.kind, d.key): (d.old, d.new) for d in cs.deltas}
            assert len(deltas) == len(cs.deltas), "an element has two deltas"
            assert deltas.keys() == changed.keys()
            for k, (old, new_value) in deltas.items():
                exp_old, exp_new = changed[k]
                assert (old is None) == (exp_old is None) and (old is None or old == exp_old), k
                assert ((new_value is None) == (exp_new is None)
                        and (new_value is None or new_value == exp_new)), k
                if new_value is None:
                    from_deltas[k[0]].pop(k[1], None)
                else:
                    from_deltas[k[0]][k[1]] = new_value
            replica.apply(cs)
        assert replica.same_as(g), "applying the published ops did not reproduce the graph"
        assert content_equal((list(from_deltas["node"].items()), list(from_deltas["edge"].items())),
                             after), "the deltas do not add up to the graph"
    assert [cs.seq for cs in received] == list(range(1, len(received) + 1))
    assert len({id(cs) for cs in received}) == len(received)


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_subscribers_see_commit_order_when_a_subscriber_edits(data):
    """When a subscriber reacts to a change by editing the DSR (as a rule
    agent does), every subscriber still sees all change sets once and in
    commit order, so a replica fed by any of them converges."""
    g = DSRGraph(agent="producer")
    g.insert_node(LOG, "status")
    first, second = [], []
    replica = DSRGraph(agent="replica")
    replica.insert_node(LOG, "status")

    def feed_replica(cs):
        first.append(cs)
        replica.apply(cs)

    def react(cs):  # record, in the log node, the last change set seen
        if LOG in g.nodes and any(d.key != LOG for d in cs.deltas):
            g.update_node(LOG, last=cs.seq)

    g.subscribe(feed_replica)
    g.subscribe(react)
    g.subscribe(second.append)
    for _ in range(data.draw(st.integers(1, 15), label="n edits")):
        e = data.draw(any_edit(g))
        try:
            perform(g, e)
        except (DSRError, Deliberate):
            pass
        assert replica.same_as(g)
    assert [cs.seq for cs in first] == [cs.seq for cs in second] == list(range(2, g.seq + 1))


@pytest.mark.parametrize("ops", [
    _one_node(z=np.array([1 + 2j])),  # complex arrays cannot be written: refused on the way in
    _edge_between("a\n", "b"),  # a trailing newline is not part of a name
    [InsertNode("a", "object", {}), InsertNode("b", "object", {}), SetEdge("a", "b", "in\n", {})],
    _edge_between("a", "b:"),  # YAML would read these edge strings as mappings
    _edge_between("?", "b"),
    _edge_between("a", "\x7f"),  # a control character could not be written in an edge string
])
def test_values_and_names_a_snapshot_could_not_hold_are_rejected(ops):
    """What the DSR accepts it can always save: the rest is refused at once."""
    with pytest.raises(DSRError):
        build(ops)
