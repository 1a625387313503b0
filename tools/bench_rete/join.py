"""Workload (a): a two-edge join over N edges, and its re-matching baselines and memory."""

from __future__ import annotations

import gc
import random
import statistics
import time
import tracemalloc
from dataclasses import dataclass
from typing import Any

from clarc.dsr import DSRGraph
from clarc.grammar.loader import loads_grammar
from clarc.rete.matcher import Matcher
from clarc.rete.network import BetaMemory, Network
from tools._bench_common import fence
from tools.bench_rete.common import PHASES, Backends, Config, Log

JOIN_GRAMMAR = """\
agent: bench
rules:
  - name: two_hop
    match:
      nodes: {x: item, y: item, z: item}
      edges: ["x -p-> y {w: $w}", "y -q-> z"]
"""

JOIN_CLIPS = [
    "(deftemplate node (slot name) (slot type))",
    "(deftemplate edge (slot src) (slot dst) (slot label) (slot w))",
    """(defrule two_hop
        (edge (src ?x) (dst ?y&~?x) (label "p") (w ?w))
        (node (name ?x) (type "item"))
        (node (name ?y) (type "item"))
        (edge (src ?y) (dst ?z&~?x&~?y) (label "q"))
        (node (name ?z) (type "item"))
        =>)""",
]

Change = tuple[str, str, str, str, int]  # (op, src, dst, label, w): op in set | del | upd


@dataclass
class JoinPlan:
    """The data and the three phases of workload (a), as index lists into ``edges``."""

    n: int
    nodes: list[str]
    edges: list[tuple[str, str, str]]
    w0: list[int]
    retract: list[int]
    modify: list[tuple[int, int]]  # (edge index, new w)

    def changes(self, phase: str) -> list[Change]:
        e = self.edges
        if phase == "assert":
            return [("set", *e[i], self.w0[i]) for i in range(self.n)]
        if phase == "retract":
            return [("del", *e[i], 0) for i in self.retract]
        return [("upd", *e[i], w) for i, w in self.modify]

    def n_changes(self, phase: str) -> int:
        return {"assert": self.n, "retract": len(self.retract), "modify": len(self.modify)}[phase]


def make_join_plan(n: int, seed: int) -> JoinPlan:
    rng = random.Random(seed * 7919 + n)
    m = max(3, n // 2)
    nodes = [f"n{i}" for i in range(m)]
    seen: set[tuple[str, str, str]] = set()
    edges: list[tuple[str, str, str]] = []
    while len(edges) < n:
        a, b = rng.randrange(m), rng.randrange(m)
        key = (nodes[a], nodes[b], "p" if rng.random() < 0.5 else "q")
        if a != b and key not in seen:
            seen.add(key)
            edges.append(key)
    w0 = [rng.randrange(10) for _ in range(n)]
    retract = rng.sample(range(n), n // 10)
    gone = set(retract)
    survivors = [i for i in range(n) if i not in gone]
    modify = [(i, w0[i] + 10 + rng.randrange(10)) for i in rng.sample(survivors, n // 10)]
    return JoinPlan(n, nodes, edges, w0, retract, modify)


class ClarcJoin:
    """CLARC: DSR edits with a Matcher attached (or, ``matcher=False``, the DSR alone)."""

    def __init__(self, plan: JoinPlan, matcher: bool = True) -> None:
        self.plan = plan
        self.g = DSRGraph(agent="bench")
        with self.g.transaction():
            for name in plan.nodes:
                self.g.insert_node(name, "item")
        self.m: Matcher | None = None
        if matcher:
            self.m = Matcher(loads_grammar(JOIN_GRAMMAR).rules)
            self.m.attach(self.g)

    def run(self, phase: str) -> None:
        p, e = self.plan, self.plan.edges
        if phase == "assert":
            ins = self.g.insert_or_assign_edge
            for (s, d, lab), w in zip(e, p.w0):
                ins(s, d, lab, {"w": w})
        elif phase == "retract":
            dele = self.g.delete_edge
            for i in p.retract:
                dele(*e[i])
        else:
            upd = self.g.update_edge
            for i, w in p.modify:
                s, d, lab = e[i]
                upd(s, d, lab, {"w": w})

    def count(self) -> int | None:
        return len(self.m.matches("two_hop")) if self.m is not None else None

    def match_set(self) -> set[tuple[Any, ...]]:
        assert self.m is not None
        return {(b["x"].name, b["y"].name, b["z"].name, b["w"])
                for b in (x.bindings for x in self.m.matches("two_hop"))}


class ClipsJoin:
    """CLIPS through clipspy: one fact per edge, activations counted, never fired."""

    def __init__(self, plan: JoinPlan, clips: Any) -> None:
        self.plan = plan
        self.env = clips.Environment()
        for construct in JOIN_CLIPS:
            self.env.build(construct)
        node_t = self.env.find_template("node")
        self.edge_t = self.env.find_template("edge")
        for name in plan.nodes:
            node_t.assert_fact(name=name, type="item")
        self.facts: list[Any] = []

    def run(self, phase: str) -> None:
        p = self.plan
        if phase == "assert":
            af = self.edge_t.assert_fact
            self.facts = [af(src=s, dst=d, label=lab, w=w) for (s, d, lab), w in zip(p.edges, p.w0)]
        elif phase == "retract":
            for i in p.retract:
                self.facts[i].retract()
        else:
            for i, w in p.modify:
                self.facts[i].modify_slots(w=w)

    def count(self) -> int:
        return sum(1 for _ in self.env.activations())


def experta_join_engine(ex: Any) -> Any:
    """A fresh experta engine holding the two-edge rule (classes made once experta imports)."""

    class Edge(ex.Fact):
        pass

    class Nd(ex.Fact):
        pass

    class JoinEngine(ex.KnowledgeEngine):
        @ex.Rule(Edge(label="p", src=ex.MATCH.x, dst=ex.MATCH.y, w=ex.MATCH.w),
                 Nd(name=ex.MATCH.x, type="item"), Nd(name=ex.MATCH.y, type="item"),
                 Edge(label="q", src=ex.MATCH.y, dst=ex.MATCH.z), Nd(name=ex.MATCH.z, type="item"),
                 ex.TEST(lambda x, y, z: x != y and y != z and x != z))
        def two_hop(self, x: Any, y: Any, z: Any, w: Any) -> None:
            pass

    k = JoinEngine()
    k.reset()
    k.Edge, k.Nd = Edge, Nd  # type: ignore[attr-defined]
    return k


class ExpertaJoin:
    def __init__(self, plan: JoinPlan, ex: Any) -> None:
        self.plan = plan
        self.k = experta_join_engine(ex)
        for name in plan.nodes:
            self.k.declare(self.k.Nd(name=name, type="item"))
        self.facts: list[Any] = []

    def run(self, phase: str) -> None:
        p, k = self.plan, self.k
        if phase == "assert":
            edge = k.Edge
            self.facts = [k.declare(edge(src=s, dst=d, label=lab, w=w))
                          for (s, d, lab), w in zip(p.edges, p.w0)]
        elif phase == "retract":
            for i in p.retract:
                k.retract(self.facts[i])
        else:
            for i, w in p.modify:
                self.facts[i] = k.modify(self.facts[i], w=w)

    def count(self) -> int:
        return len(self.k.agenda.activations)


def timed_phases(side: Any, plan: JoinPlan) -> dict[str, Any]:
    """Run the three phases on an engine adapter: seconds, µs per change, matches after."""
    out: dict[str, Any] = {}
    for phase in PHASES:
        fence()
        t0 = time.perf_counter()
        side.run(phase)
        dt = time.perf_counter() - t0
        n = plan.n_changes(phase)
        out[phase] = {"seconds": dt, "changes": n, "us_per_change": dt / max(1, n) * 1e6,
                      "matches": side.count()}
    return out


# --------------------------------------------------------- re-matching ---


def recompute_join(edges: dict[tuple[str, str, str], int], types: dict[str, str]) -> set[tuple[Any, ...]]:
    """The two-edge rule matched from scratch with a hash join (the cheapest re-match)."""
    q_by_src: dict[str, list[str]] = {}
    for (s, d, lab) in edges:
        if lab == "q":
            q_by_src.setdefault(s, []).append(d)
    out = set()
    for (x, y, lab), w in edges.items():
        if lab != "p" or types.get(x) != "item" or types.get(y) != "item":
            continue
        for z in q_by_src.get(y, ()):
            if z != x and z != y and types.get(z) == "item":
                out.add((x, y, z, w))
    return out


class NaiveJoin:
    """A mirror of the graph, re-matched from scratch: ``vf2`` (networkx) or ``join``."""

    def __init__(self, plan: JoinPlan, kind: str, nx: Any = None) -> None:
        self.kind = kind
        self.types = {n: "item" for n in plan.nodes}
        self.edges: dict[tuple[str, str, str], int] = {}
        if kind == "vf2":
            self.nx = nx
            self.G = nx.MultiDiGraph()
            for n in plan.nodes:
                self.G.add_node(n, type="item")
            self.P = nx.MultiDiGraph()
            for v in "xyz":
                self.P.add_node(v, type="item")
            self.P.add_edge("x", "y", key="p", label="p")
            self.P.add_edge("y", "z", key="q", label="q")

    def apply(self, ch: Change) -> None:
        op, s, d, lab, w = ch
        if op == "del":
            del self.edges[(s, d, lab)]
        else:
            self.edges[(s, d, lab)] = w
        if self.kind != "vf2":
            return
        if op == "set":
            self.G.add_edge(s, d, key=lab, label=lab, w=w)
        elif op == "del":
            self.G.remove_edge(s, d, key=lab)
        else:
            self.G[s][d][lab]["w"] = w

    def rematch(self) -> int:
        if self.kind == "join":
            return len(recompute_join(self.edges, self.types))
        iso = self.nx.algorithms.isomorphism

        def edge_ok(g_edges: dict[Any, Any], p_edges: dict[Any, Any]) -> bool:
            have = {a["label"] for a in g_edges.values()}
            return all(a["label"] in have for a in p_edges.values())
        gm = iso.MultiDiGraphMatcher(self.G, self.P, edge_match=edge_ok,
                                     node_match=lambda a, b: a.get("type") == b.get("type"))
        return sum(1 for _ in gm.subgraph_monomorphisms_iter())


def sampled_phases(plan: JoinPlan, side: NaiveJoin, budget_s: float, samples: int) -> dict[str, Any]:
    """Apply every change to the mirror; re-match after a few evenly spaced ones."""
    out: dict[str, Any] = {}
    spent, last_cost = 0.0, None
    for phase in PHASES:
        changes = plan.changes(phase)
        n = len(changes)
        picks = {max(0, round((j + 1) * n / samples) - 1) for j in range(samples)}
        costs: list[float] = []
        count = None
        t_start = time.perf_counter()
        for i, ch in enumerate(changes):
            side.apply(ch)
            if i not in picks or (last_cost is not None and spent + last_cost > budget_s):
                continue
            t0 = time.perf_counter()
            c = side.rematch()
            dt = time.perf_counter() - t0
            costs.append(dt)
            spent += dt
            last_cost = dt
            if i == n - 1:
                count = c
        edit = (time.perf_counter() - t_start - sum(costs)) / max(1, n)
        cost = statistics.fmean(costs) if costs else last_cost
        out[phase] = {"changes": n, "samples": len(costs), "estimated_from_previous": not costs,
                      "rematch_s": cost, "us_per_change": None if cost is None else (edit + cost) * 1e6,
                      "matches": count}
    out["budget_spent_s"] = spent
    return out


# --------------------------------------------------------------- memory ---


def count_tokens(net: Network) -> int:
    """Tokens (partial matches) in every beta memory of the network."""
    seen: set[int] = set()
    stack = [net.root]
    total = 0
    while stack:
        bm = stack.pop()
        if id(bm) in seen:
            continue
        seen.add(id(bm))
        total += len(bm.tokens)
        for child in bm.children:
            out = getattr(child, "output", None)
            if isinstance(out, BetaMemory):
                stack.append(out)
    return total


def rete_bytes(snapshot: tracemalloc.Snapshot) -> int:
    """Live bytes allocated by code in ``clarc/rete`` (the matcher's own memory)."""
    # statistics() then a name test: 4x faster than Snapshot.filter_traces on big heaps.
    return sum(s.size for s in snapshot.statistics("filename")
               if "clarc/rete/" in s.traceback[0].filename.replace("\\", "/"))


def join_memory(plan: JoinPlan) -> dict[str, Any]:
    """Replay (a) for CLARC under tracemalloc; the matcher's memory at the end, and fresh."""
    side = ClarcJoin(plan, matcher=False)
    fence()
    tracemalloc.start()
    side.m = Matcher(loads_grammar(JOIN_GRAMMAR).rules)
    side.m.attach(side.g)
    for phase in PHASES:
        side.run(phase)
    live = rete_bytes(tracemalloc.take_snapshot())
    tracemalloc.stop()
    net = side.m.network
    res: dict[str, Any] = {"matches": side.count() or 0, "tokens": count_tokens(net),
           "alpha_wmes": sum(len(a.items) for a in net.alpha.values()),
           "token_key_entries": sum(len(ms.token_key) for ms in side.m._sets),
           "bytes": live}
    side.m.detach()
    side.m = None
    del net
    fence()
    tracemalloc.start()
    fresh = Matcher(loads_grammar(JOIN_GRAMMAR).rules)
    fresh.attach(side.g)
    res["fresh_bytes"] = rete_bytes(tracemalloc.take_snapshot())
    tracemalloc.stop()
    res["fresh_tokens"] = count_tokens(fresh.network)
    res["bytes_per_match"] = live / max(1, res["matches"])
    res["bytes_per_token"] = live / max(1, res["tokens"])
    return res


# --------------------------------------------------------------- driver ---


def bench_join_size(n: int, cfg: Config, be: Backends, log: Log) -> dict[str, Any]:
    plan = make_join_plan(n, cfg.seed)
    res: dict[str, Any] = {"n": n, "nodes": len(plan.nodes), "engines": {}, "notes": []}
    eng = res["engines"]
    log(f"(a) N={n:,}: CLARC")
    t0 = time.perf_counter()
    clarc_side = ClarcJoin(plan)
    res["clarc_setup_s"] = time.perf_counter() - t0
    eng["clarc"] = timed_phases(clarc_side, plan)
    clarc_set = clarc_side.match_set()
    del clarc_side
    log(f"(a) N={n:,}: DSR alone")
    eng["dsr"] = timed_phases(ClarcJoin(plan, matcher=False), plan)
    if be.clips is not None:
        log(f"(a) N={n:,}: CLIPS")
        eng["clips"] = timed_phases(ClipsJoin(plan, be.clips), plan)
    if be.experta is not None and n <= cfg.experta_max:
        log(f"(a) N={n:,}: experta")
        eng["experta"] = timed_phases(ExpertaJoin(plan, be.experta), plan)
    log(f"(a) N={n:,}: recompute join (sampled)")
    join = NaiveJoin(plan, "join")
    eng["recompute"] = sampled_phases(plan, join, cfg.naive_budget, 10)
    reference = recompute_join(join.edges, join.types)
    res["set_check"] = {"equal": reference == clarc_set, "clarc": len(clarc_set),
                        "reference": len(reference),
                        "missing": sorted(reference - clarc_set)[:3],
                        "extra": sorted(clarc_set - reference)[:3]}
    if be.networkx is not None and n <= cfg.naive_max:
        log(f"(a) N={n:,}: naive VF2 (sampled, budget {cfg.naive_budget:.0f} s)")
        eng["vf2"] = sampled_phases(plan, NaiveJoin(plan, "vf2", be.networkx), cfg.naive_budget,
                                    cfg.naive_samples)
    if cfg.memory:
        log(f"(a) N={n:,}: memory (tracemalloc replay)")
        res["memory"] = join_memory(plan)
    gc.collect()
    return res


def join_check(res: dict[str, Any], phase: str) -> tuple[bool, str]:
    counts = {k: e[phase]["matches"] for k, e in res["engines"].items()
              if k != "dsr" and e[phase].get("matches") is not None}
    ok = len(set(counts.values())) == 1
    if phase == PHASES[-1]:
        ok = ok and res["set_check"]["equal"]
    if ok:
        return True, f"ok ({len(counts)})"
    return False, "MISMATCH " + " ".join(f"{k}={v}" for k, v in counts.items())
