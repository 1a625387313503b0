"""A cluster of replicas on a simulated network, and the checks every test makes."""

from __future__ import annotations

from clarc.dist.netsim import Network
from clarc.dist.replica import Replica, graph_of
from clarc.dsr import DSRGraph, Ontology

ONTOLOGY = Ontology.from_data({
    "ontology": 1,
    "types": {"world": {}, "thing": {"attrs": {"x": "int", "s": "str"}}, "status": {}},
    "labels": {"RT": {}, "is": {"between": [["thing", "status"]]},
               "is_not": {"between": [["thing", "status"]]},
               "finish": {"between": [["thing", "status"]]},
               "near": {"between": [["thing", "thing"]], "attrs": {"d": "float"}}},
    "exclusive": [{"name": "activity", "labels": ["is", "is_not", "finish"],
                   "between": ["thing", "status"]}],
}, "<test ontology>")

THINGS = ("t0", "t1", "t2", "t3")
GROUP = ("is", "is_not", "finish")


def scene(g: DSRGraph) -> None:
    with g.transaction():
        g.insert_node("world", "world")
        g.insert_node("st", "status")
        for t in THINGS:
            g.insert_node(t, "thing", x=0)
            g.insert_or_assign_edge("world", t, "RT", translation=[0, 0, 0])
        g.insert_or_assign_edge("t0", "st", "is_not")


def check_invariants(g: DSRGraph) -> None:
    """Every DSR invariant holds: a fresh graph built from ``g``'s snapshot accepts it."""
    DSRGraph.from_snapshot(g.to_snapshot(), ontology=g.ontology)


class Cluster:
    """N replicas ``r0``... of session ``s`` on one network, each graph validated after
    every change set it commits."""

    def __init__(self, n: int = 3, seed: int = 0, history_limit: int = 10_000,
                 **faults: float) -> None:
        self.net = Network(seed, **faults)
        self.graphs = [DSRGraph(agent=f"r{i}", ontology=ONTOLOGY) for i in range(n)]
        self.checked = 0
        for g in self.graphs:
            g.subscribe(lambda cs, g=g: self._check(g))
        scene(self.graphs[0])
        self.replicas = [Replica("s", f"r{i}", g, self.net.peer(f"r{i}"),
                                 history_limit=history_limit)
                         for i, g in enumerate(self.graphs)]
        for r in self.replicas:
            r.join()
            self.net.run()

    def _check(self, g: DSRGraph) -> None:
        self.checked += 1
        check_invariants(g)

    def settle(self) -> None:
        """Heal, deliver everything, and let every replica ask for what it lost."""
        self.net.heal()
        for _ in range(20):
            self.net.run()
            before = [r.streams for r in self.replicas]
            for r in self.replicas:
                r.sync()
            self.net.run()
            if [r.streams for r in self.replicas] == before and not self.net.in_flight:
                break

    def assert_converged(self) -> None:
        first = self.replicas[0]
        for r in self.replicas:
            assert not r.problems, list(r.problems)
            assert r.streams == first.streams
            assert r.state.same_as(first.state)
            assert r.graph.same_as(first.graph), (r.graph.to_snapshot(), first.graph.to_snapshot())
            assert r.graph.same_as(graph_of(r.state, ONTOLOGY))  # incremental == from scratch
            check_invariants(r.graph)
