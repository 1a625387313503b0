"""Property: replicas editing concurrently over a faulty network converge to one valid graph."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clarc.dsr.errors import DSRError
from tests.dist.common import GROUP, THINGS, Cluster

NODES = ("world", *THINGS)


def edit(g, kind: str, a: int, b: int, v: int) -> None:
    t, u = THINGS[a], NODES[b] if kind != "reparent" else NODES[1 + b % 4]
    with g.transaction(agent=f"{g.agent}{'x' if v % 2 else ''}"):
        if kind == "reparent":
            old = g.rt_parent(t)
            if old is not None:
                g.delete_edge(old, t, "RT")
            g.insert_or_assign_edge(u, t, "RT", translation=[v, 0, 0])
        elif kind == "status":
            for label in GROUP:
                if g.get_edge(t, "st", label):
                    g.delete_edge(t, "st", label)
            g.insert_or_assign_edge(t, "st", GROUP[v % 3])
        elif kind == "delete":
            g.delete_node(t)
        elif kind == "insert":
            g.insert_node(t, "thing", x=v)
            g.insert_or_assign_edge("world", t, "RT")
        elif kind == "attr":
            g.update_node(t, x=v)
        elif kind == "near":
            if g.get_edge(t, u, "near"):
                g.delete_edge(t, u, "near")
            else:
                g.insert_or_assign_edge(t, u, "near", d=float(v))
        elif kind == "unparent":
            old = g.rt_parent(t)
            if old is not None:
                g.delete_edge(old, t, "RT")


KINDS = ("reparent", "reparent", "reparent", "status", "status", "delete", "insert", "attr",
         "near", "unparent")
edits = st.tuples(st.just("edit"), st.integers(0, 2), st.sampled_from(KINDS), st.integers(0, 3),
                  st.integers(0, 4), st.integers(0, 5))
actions = st.lists(st.one_of(
    edits, edits, edits, edits,  # mostly edits, so that many are concurrent
    st.tuples(st.just("step"), st.integers(1, 3)),
    st.tuples(st.just("partition"), st.integers(0, 3)),
    st.tuples(st.just("heal"),),
), min_size=10, max_size=40)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(actions, st.integers(0, 2**16), st.sampled_from([2, 10_000]),
       st.fixed_dictionaries({"drop": st.sampled_from([0.0, 0.2]),
                              "duplicate": st.sampled_from([0.0, 0.2]),
                              "reorder": st.sampled_from([0.0, 0.3]),
                              "delay": st.sampled_from([0, 2])}))
def test_replicas_converge_to_one_valid_graph(steps, seed, history_limit, faults):
    """3 replicas, random edits by 6 agents (two per replica) -- re-parentings that
    make two RT parents and RT cycles, exclusive labels, deleted nodes and edges to
    them -- over a network that drops, duplicates, reorders, delays and partitions:
    after healing, every replica shows the same graph, the one the rule derives
    from the state, and every graph passed every invariant after every change set."""
    c = Cluster(3, seed, history_limit, **faults)
    for action in steps:
        if action[0] == "edit":
            _, i, kind, a, b, v = action
            try:
                edit(c.graphs[i], kind, a, b, v)
            except DSRError:
                pass  # refused locally: nothing published
        elif action[0] == "step":
            for _ in range(action[1]):
                c.net.step()
        elif action[0] == "partition":
            if action[1] == 3:
                c.net.partition({"r0"}, {"r1"}, {"r2"})
            else:
                alone = f"r{action[1]}"
                c.net.partition({alone}, {f"r{i}" for i in range(3)} - {alone})
        else:
            c.net.heal()
    c.settle()
    c.assert_converged()
