#!/usr/bin/env python3
"""Benchmark of the CLARC matcher (``clarc.rete``) against CLIPS, experta and re-matching.

Run from the project root::

    .venv/bin/python tools/bench_rete.py                 # the default run (< ~10 min, 2 cores)
    .venv/bin/python tools/bench_rete.py --quick         # smoke run, ~30 s
    .venv/bin/python tools/bench_rete.py --sizes 1000,5000 --json out/bench_rete.json

This is a benchmark, not a test: it prints figures, and a check column
that says whether the engines agreed. Every engine runs in this process, on
the same data, made from one fixed seed (``--seed``). Garbage collection
stays on (it is part of the real cost); a full collection runs before each
timed section. "CLARC" always means the whole path a robot agent pays: a
DSR edit (``clarc.dsr.DSRGraph``: checks, commit, change set) with a
``clarc.rete.Matcher`` attached as the graph's subscriber; the "DSR alone"
column is the same edits with no matcher, so CLARC minus DSR is the
matcher's own cost. CLIPS runs through clipspy (Python -> C calls per fact
included); experta is a pure-Python RETE.

(a) Two-edge join, N edges (``--sizes``, default 1k, 5k, 20k, 100k)
    N/2 nodes of type ``item``; N distinct random edges, half labelled
    ``p`` and half ``q``, each with an int attribute ``w``. One rule::

        match: {nodes: {x: item, y: item, z: item},
                edges: ["x -p-> y {w: $w}", "y -q-> z"]}

    x, y, z are distinct nodes (CLARC matches are injective; CLIPS and
    experta test it explicitly), so there are ~N/2 matches. CLIPS gets
    ``(node (name) (type))`` and ``(edge (src) (dst) (label) (w))``
    templates and one defrule with the patterns in CLARC's compiled order
    (edge p, node x, node y, edge q, node z); experta the same patterns.
    Phase 1 asserts the N edges one change at a time (one DSR change set,
    one ``assert_fact``, one ``declare`` each); phase 2 retracts a random
    10%; phase 3 modifies ``w`` on a random 10% of the rest (an attribute
    of an edge the pattern binds: CLIPS ``modify``, experta ``modify``,
    DSR ``update_edge``). The nodes are loaded first and not timed. After
    each phase every engine's match count is taken (CLIPS and experta:
    activations on the agenda, nothing is fired) and the check column says
    whether they agree; at the end CLARC's match *set* is also compared with
    a from-scratch hash join. experta runs only up to ``--experta-max``
    edges (its joins are not indexed: its cost per change grows with N).

    Two re-matching baselines rerun a whole match after a change, against a
    mirror of the graph: "naive VF2" is networkx's ``MultiDiGraphMatcher``
    (subgraph monomorphisms of the 3-node pattern with label and type
    checks), "recompute join" a from-scratch Python hash join of the two
    edge sets (the cheapest possible re-match, shown for scale). Re-running
    after every change would take hours, so the per-change figure is
    extrapolated from a few re-matches (mirror edit + mean re-match time;
    cells marked ``~``): the recompute join re-matches after 10 evenly
    spaced changes per phase; VF2 after ``--naive-samples`` (default 1: the
    last change of the phase). For VF2 that is a lower bound: networkx scans
    every node whenever a partial match has no extension, so a sparser
    graph (earlier in phase 1) costs it more, not less. Re-matches stop when
    a size's ``--naive-budget`` is spent; a phase left without one reuses
    the previous phase's cost (``~*``). VF2 runs up to ``--naive-max`` edges.
    ``clarc.rete.naive.naive_matches`` is not used here: it assigns every
    node variable before testing an edge, i.e. (N/2)^3 candidates.

    Memory: the CLARC part is replayed under tracemalloc, and the memory
    allocated by ``clarc/rete`` code that is still live at the end of
    phase 3 is shown against the number of matches and of tokens (partial
    matches in all beta memories); constant bytes/match across sizes means
    the matcher grows linearly with its match set. "fresh" is a new matcher
    attached to the same final graph: much less than the incremental one
    would mean memory left behind by retractions.

(b) Miss Manners, recast as graph rules (``--guests``, default 16, 32, 64)
    Guests are ``guest`` nodes with a ``sex`` attribute (alternating m/f)
    and ``has`` edges to 2-3 of 3 ``hobby`` nodes (so any two guests share
    a hobby, and the greedy search never needs to backtrack: Manners'
    ``chosen`` facts and backtracking are left out). Seats are ``seat``
    nodes numbered 1..n in a ``next`` chain; a ``party`` node counts the
    seats filled (Manners' context/count). Two rules, the same in each
    engine::

        assign_first_seat: party {count: 0}, any guest g, seat 1
            -> g -sits-> seat 1, party {count: 1}
        find_seating: s -next-> t, a -sits-> s, a -has-> h, b -has-> h,
            a.sex != b.sex, s {number: $n}, t {number: $m}, party {count: $n},
            no seat y (other than s, t) with b -sits-> y
            -> b -sits-> t, party {count: $m}

    Changing the party count invalidates every other candidate, as Manners'
    context does. CLARC: ``Engine(graph, [grammar]).run()`` (each firing is
    one DSR transaction); CLIPS: ``env.run()`` with RHS ``assert`` and
    ``modify``; experta: ``engine.run()`` with ``declare``/``modify``. The
    CLIPS and experta patterns follow CLARC's compiled join order. experta
    cannot put a TEST inside ``NOT(AND(...))``, so its negation lacks
    "y other than s, t" (it never matters here: b is unseated and t empty
    whenever the rule is considered). Each engine must fire n times and
    leave a valid seating (all seated once, sexes alternate, neighbours
    share a hobby): the check column. Load = putting the facts in with the
    rules defined (CLARC: one transaction); run = the firing loop. Figures
    are the median of up to 3 runs (1 when a run takes over 2 s).

(c) The project's grammars on a stream of DSR changes (``--changes``, default 100k)
    All ``grammars/*.yaml`` compiled into one ``Matcher`` (a file that does
    not load or compile is left out, and named below the table). The graph
    (``--graph-nodes``, default 5k) has 3 nodes of every type the grammars
    name (plus any node a pattern names), their pattern edges with random
    attribute values, and filler: ``filler`` nodes in an RT tree under
    ``world`` with one ``bench_near`` edge each. The graph is generic (no
    ontology). Each change is its own change set: half are grammar edits
    (insert/delete a pattern edge, change one of its attributes, or a node
    attribute a pattern or guard reads, with values from the constants in
    the grammars and ``'', 'hello', 'again', 0, 1, 2.5``), half filler edits
    (node attribute, RT pose, ``bench_near`` insert/delete). Latency per
    change, with ``time.perf_counter_ns``: "edit -> publication" from just
    before the graph call to the moment the matcher's subscriber hears the
    match changes; "commit -> publication" from a probe subscriber called
    first by the graph (right after commit) to that moment, i.e. the
    matcher alone; "whole edit" until the graph call returns. The check
    compares every rule's match set with ``naive_matches`` at 5 points (a
    rule with over 2e6 candidate node assignments is skipped, and said so).

How to read the tables: µs per change is the phase's wall time divided by
its changes; "X/CLARC" is X's time over CLARC's, so above 1 means CLARC is
faster. The targets block at the end evaluates the project's goals from the
figures. On a quiet 2-core machine figures vary by 10-20% between runs; when
other processes compete for the CPUs (the load average at start is printed)
single cells can double, and latency maxima are mostly the scheduler's:
read p50/p99 and ratios, and compare runs on one machine only.
``--profile a|b|c`` runs only CLARC on that workload (a: the first of
``--sizes``, b: the last of ``--guests``, c: at most 20k changes) under
cProfile and prints where the time goes in ``clarc/``.
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import io
import json
import pstats
import random
import re
import statistics
import sys
import time
import tracemalloc
from array import array
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
try:
    import clarc  # noqa: F401
except ImportError:  # run from a checkout without the editable install
    sys.path.insert(0, str(ROOT))

from _bench_common import (dist_description, dist_version, fence, fmt_bytes, fmt_ratio, fmt_s,
                           fmt_us, machine_info, now_ns, stats_us, timer_overhead_ns)

from clarc.dsr import DSRGraph
from clarc.dsr.errors import DSRError
from clarc.grammar.loader import load_grammar, loads_grammar
from clarc.grammar.model import Const, EdgePattern, Grammar, NodeAttrs, Rule
from clarc.rete.engine import Engine
from clarc.rete.matcher import Matcher
from clarc.rete.naive import canonical, naive_matches
from clarc.rete.network import BetaMemory, Network

PHASES = ("assert", "retract", "modify")
DEFAULT_SIZES = "1000,5000,20000,100000"
DEFAULT_GUESTS = "16,32,64"


# ======================================================================= setup


@dataclass
class Config:
    sizes: list[int]
    guests: list[int]
    changes: int
    graph_nodes: int
    experta_max: int
    experta_guests_max: int
    naive_max: int
    naive_budget: float
    naive_samples: int
    memory: bool
    workloads: str
    seed: int
    quick: bool


@dataclass
class Backends:
    """Which comparison engines can run, and why not."""

    clips: Any = None
    clips_reason: str = ""
    experta: Any = None
    experta_reason: str = ""
    networkx: Any = None


def probe_backends() -> Backends:
    b = Backends()
    try:
        import clips
        env = clips.Environment()
        env.build("(deftemplate t (slot a))")
        env.find_template("t").assert_fact(a=1)
        b.clips = clips
    except Exception as e:  # any failure means the column is unavailable, with its reason
        b.clips_reason = f"{type(e).__name__}: {e}"
    try:
        import experta as ex

        class F(ex.Fact):
            pass

        class Smoke(ex.KnowledgeEngine):
            @ex.Rule(F(a=ex.MATCH.a), F(b=ex.MATCH.a))
            def r(self, a: Any) -> None:
                pass
        k = Smoke()
        k.reset()
        k.declare(F(a=1))
        k.declare(F(b=1))
        if len(k.agenda.activations) != 1:
            raise RuntimeError("smoke rule did not activate")
        b.experta = ex
    except Exception as e:
        b.experta_reason = f"{type(e).__name__}: {e}"
    try:
        import networkx
        b.networkx = networkx
    except ImportError:
        pass
    return b


def versions(b: Backends) -> dict[str, Any]:
    clips_c = re.search(r"CLIPS[_ ]+(\d+\.\d+)", dist_description("clipspy"))
    return {"clarc": dist_version("clarc"), "clipspy": dist_version("clipspy"),
            "clips": clips_c.group(1) if clips_c else None,
            "experta": dist_version("experta") if b.experta else None,
            "experta_reason": b.experta_reason, "clips_reason": b.clips_reason,
            "networkx": dist_version("networkx"), "frozendict": dist_version("frozendict")}


Log = Callable[[str], None]


# ============================================================ (a) two-edge join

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
           "token_key_entries": len(side.m._token_key), "bytes": live}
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


# ============================================================ (b) Miss Manners

MANNERS_GRAMMAR = """\
agent: manners
rules:
  - name: assign_first_seat
    match:
      nodes: {p: party, g: guest, s: {type: seat, attrs: {number: 1}}}
    before: ["p {count: 0}"]
    after: ["g -sits-> s", "p {count: 1}"]
  - name: find_seating
    match:
      nodes: {p: party, a: guest, b: guest, s: seat, t: seat, h: hobby}
      edges: ["s -next-> t", "a -sits-> s", "a -has-> h", "b -has-> h"]
      where: "$a.sex != $b.sex"
      not:
        - {nodes: {y: seat}, edges: ["b -sits-> y"]}
    before: ["s {number: $n}", "t {number: $m}", "p {count: $n}"]
    after: ["b -sits-> t", "p {count: $m}"]
"""

MANNERS_CLIPS = [
    "(deftemplate node (slot name) (slot type) (slot sex) (slot number) (slot count))",
    "(deftemplate edge (slot src) (slot dst) (slot label))",
    """(defrule assign_first_seat
        ?pf <- (node (type "party") (count 0))
        (node (name ?g) (type "guest"))
        (node (name ?s) (type "seat") (number 1))
        =>
        (assert (edge (src ?g) (dst ?s) (label "sits")))
        (modify ?pf (count 1)))""",
    """(defrule find_seating
        (edge (src ?s) (dst ?t&~?s) (label "next"))
        (node (name ?s) (type "seat") (number ?n))
        (node (name ?t) (type "seat") (number ?m))
        (edge (src ?a) (dst ?s) (label "sits"))
        (node (name ?a) (type "guest") (sex ?sa))
        (edge (src ?a) (dst ?h) (label "has"))
        (node (name ?h) (type "hobby"))
        (edge (src ?b&~?a) (dst ?h) (label "has"))
        (node (name ?b) (type "guest") (sex ?sb&~?sa))
        ?pf <- (node (type "party") (count ?n))
        (not (and (node (name ?y&~?s&~?t) (type "seat"))
                  (edge (src ?b) (dst ?y) (label "sits"))))
        =>
        (assert (edge (src ?b) (dst ?t) (label "sits")))
        (modify ?pf (count ?m)))""",
]

N_HOBBIES = 3


@dataclass
class Guests:
    n: int
    guests: list[tuple[str, str, tuple[int, ...]]]  # name, sex, hobbies

    def seats(self) -> list[str]:
        return [f"s{i}" for i in range(1, self.n + 1)]


def make_guests(n: int, seed: int) -> Guests:
    rng = random.Random(seed * 104729 + n)
    return Guests(n, [(f"g{i}", "mf"[i % 2], tuple(sorted(rng.sample(range(N_HOBBIES),
                                                                      rng.randint(2, 3)))))
                      for i in range(n)])


def valid_seating(data: Guests, by_seat: dict[str, list[str]]) -> str:
    """'ok' or what is wrong with a seating (seat name -> guests on it)."""
    info = {name: (sex, set(h)) for name, sex, h in data.guests}
    order = []
    for seat in data.seats():
        on = by_seat.get(seat, [])
        if len(on) != 1:
            return f"{seat} holds {len(on)} guests"
        order.append(on[0])
    if sorted(order) != sorted(info):
        return "not every guest seated once"
    for a, b in zip(order, order[1:]):
        if info[a][0] == info[b][0] or not info[a][1] & info[b][1]:
            return f"{a}, {b} are bad neighbours"
    return "ok"


def manners_clarc(data: Guests, _be: Backends) -> dict[str, Any]:
    g = DSRGraph(agent="bench")
    eng = Engine(g, [loads_grammar(MANNERS_GRAMMAR)])
    fence()
    t0 = time.perf_counter()
    with g.transaction():
        g.insert_node("party", "party", count=0)
        for h in range(N_HOBBIES):
            g.insert_node(f"h{h}", "hobby")
        for name, sex, hobbies in data.guests:
            g.insert_node(name, "guest", sex=sex)
            for h in hobbies:
                g.insert_or_assign_edge(name, f"h{h}", "has")
        for i, seat in enumerate(data.seats()):
            g.insert_node(seat, "seat", number=i + 1)
            if i:
                g.insert_or_assign_edge(f"s{i}", seat, "next")
    t1 = time.perf_counter()
    firings = len(eng.run(max_firings=10 * data.n + 10))
    t2 = time.perf_counter()
    by_seat: dict[str, list[str]] = {}
    for e in g.edges.values():
        if e.label == "sits":
            by_seat.setdefault(e.dst, []).append(e.src)
    return {"load_s": t1 - t0, "run_s": t2 - t1, "firings": firings,
            "valid": valid_seating(data, by_seat)}


def manners_clips(data: Guests, be: Backends) -> dict[str, Any]:
    env = be.clips.Environment()
    for construct in MANNERS_CLIPS:
        env.build(construct)
    node_t, edge_t = env.find_template("node"), env.find_template("edge")
    fence()
    t0 = time.perf_counter()
    node_t.assert_fact(name="party", type="party", count=0)
    for h in range(N_HOBBIES):
        node_t.assert_fact(name=f"h{h}", type="hobby")
    for name, sex, hobbies in data.guests:
        node_t.assert_fact(name=name, type="guest", sex=sex)
        for h in hobbies:
            edge_t.assert_fact(src=name, dst=f"h{h}", label="has")
    for i, seat in enumerate(data.seats()):
        node_t.assert_fact(name=seat, type="seat", number=i + 1)
        if i:
            edge_t.assert_fact(src=f"s{i}", dst=seat, label="next")
    t1 = time.perf_counter()
    firings = env.run()
    t2 = time.perf_counter()
    by_seat: dict[str, list[str]] = {}
    for f in env.facts():
        if f.template.name == "edge" and f["label"] == "sits":
            by_seat.setdefault(f["dst"], []).append(f["src"])
    return {"load_s": t1 - t0, "run_s": t2 - t1, "firings": firings,
            "valid": valid_seating(data, by_seat)}


def experta_manners_engine(ex: Any) -> Any:
    class Nd(ex.Fact):
        pass

    class Ed(ex.Fact):
        pass

    M = ex.MATCH

    class Manners(ex.KnowledgeEngine):
        firings = 0

        @ex.Rule(ex.AS.pf << Nd(type="party", count=0), Nd(name=M.g, type="guest"),
                 Nd(name=M.s, type="seat", number=1))
        def assign_first_seat(self, pf: Any, g: Any, s: Any) -> None:
            self.firings += 1
            self.declare(Ed(src=g, dst=s, label="sits"))
            self.modify(pf, count=1)

        @ex.Rule(Ed(src=M.s, dst=M.t, label="next"), Nd(name=M.s, type="seat", number=M.n),
                 Nd(name=M.t, type="seat", number=M.m), Ed(src=M.a, dst=M.s, label="sits"),
                 Nd(name=M.a, type="guest", sex=M.sa), Ed(src=M.a, dst=M.h, label="has"),
                 Nd(name=M.h, type="hobby"), Ed(src=M.b, dst=M.h, label="has"),
                 Nd(name=M.b, type="guest", sex=M.sb),
                 ex.TEST(lambda a, b, s, t, sa, sb: a != b and s != t and sa != sb),
                 ex.AS.pf << Nd(type="party", count=M.n),
                 ex.NOT(ex.AND(Nd(name=M.y, type="seat"), Ed(src=M.b, dst=M.y, label="sits"))))
        def find_seating(self, pf: Any, b: Any, t: Any, m: Any) -> None:
            self.firings += 1
            self.declare(Ed(src=b, dst=t, label="sits"))
            self.modify(pf, count=m)

    k = Manners()
    k.reset()
    k.Nd, k.Ed = Nd, Ed  # type: ignore[attr-defined]
    return k


def manners_experta(data: Guests, be: Backends) -> dict[str, Any]:
    k = experta_manners_engine(be.experta)
    Nd, Ed = k.Nd, k.Ed
    fence()
    t0 = time.perf_counter()
    k.declare(Nd(name="party", type="party", count=0))
    for h in range(N_HOBBIES):
        k.declare(Nd(name=f"h{h}", type="hobby"))
    for name, sex, hobbies in data.guests:
        k.declare(Nd(name=name, type="guest", sex=sex))
        for h in hobbies:
            k.declare(Ed(src=name, dst=f"h{h}", label="has"))
    for i, seat in enumerate(data.seats()):
        k.declare(Nd(name=seat, type="seat", number=i + 1))
        if i:
            k.declare(Ed(src=f"s{i}", dst=seat, label="next"))
    t1 = time.perf_counter()
    k.run()
    t2 = time.perf_counter()
    by_seat: dict[str, list[str]] = {}
    for f in k.facts.values():
        if isinstance(f, Ed) and f["label"] == "sits":
            by_seat.setdefault(f["dst"], []).append(f["src"])
    return {"load_s": t1 - t0, "run_s": t2 - t1, "firings": k.firings,
            "valid": valid_seating(data, by_seat)}


MANNERS_ENGINES: dict[str, Callable[[Guests, Backends], dict[str, Any]]] = {
    "clarc": manners_clarc, "clips": manners_clips, "experta": manners_experta}


def repeat_median(fn: Callable[[], dict[str, Any]], repeats: int = 3,
                  slow_s: float = 2.0) -> dict[str, Any]:
    """Median (by total time) of up to ``repeats`` runs; one run if it is slow."""
    runs = []
    for _ in range(repeats):
        runs.append(fn())
        if runs[-1]["load_s"] + runs[-1]["run_s"] > slow_s:
            break
    runs.sort(key=lambda r: r["load_s"] + r["run_s"])
    best = dict(runs[len(runs) // 2])
    best["runs"] = len(runs)
    best["all_valid"] = all(r["valid"] == "ok" for r in runs)
    return best


def bench_manners(cfg: Config, be: Backends, log: Log) -> list[dict[str, Any]]:
    out = []
    for n in cfg.guests:
        data = make_guests(n, cfg.seed)
        row: dict[str, Any] = {"guests": n, "engines": {}}
        for name, fn in MANNERS_ENGINES.items():
            if name == "clips" and be.clips is None:
                continue
            if name == "experta" and (be.experta is None or n > cfg.experta_guests_max):
                continue
            log(f"(b) {n} guests: {name}")
            row["engines"][name] = repeat_median(lambda: fn(data, be))
        out.append(row)
    return out


# ================================================= (c) grammars on a change stream

VALUE_POOL: tuple[Any, ...] = ("", "hello", "again", 0, 1, 2.5)
PER_TYPE = 3
FILLER_TYPE, FILLER_LABEL = "filler", "bench_near"


@dataclass
class EdgeSpec:
    label: str
    src_type: str | None
    dst_type: str | None
    attrs: dict[str, list[Any]] = field(default_factory=dict)


@dataclass
class Vocab:
    """The node types, names, edges and attributes the grammars talk about."""

    types: set[str] = field(default_factory=set)
    names: dict[str, str] = field(default_factory=dict)  # a node a pattern names -> its type
    edges: dict[tuple[str, str | None, str | None], EdgeSpec] = field(default_factory=dict)
    node_attrs: dict[tuple[str | None, str], list[Any]] = field(default_factory=dict)


def pool_of(term: Any) -> list[Any]:
    if isinstance(term, Const):
        v = term.value
        if isinstance(v, bool):
            return [True, False]
        if isinstance(v, (int, float)):
            return [v, v + 1]
        if isinstance(v, str):
            return [v, v + "_x"]
        return [v]
    return list(VALUE_POOL)


def _add_pool(target: dict[Any, list[Any]], key: Any, pool: list[Any]) -> None:
    have = target.setdefault(key, [])
    for v in pool:
        if not any(type(v) is type(h) and v == h for h in have):
            have.append(v)


def rule_elements(rule: Rule) -> Iterable[tuple[dict[str, str | None], Any]]:
    """(variable types in scope, element) for every pattern and state element of a rule."""
    outer = {v: p.type for v, p in rule.match.nodes.items()}
    for e in rule.match.edges:
        yield outer, e
    for st in (rule.before, rule.during, rule.after, rule.on_fail, rule.on_cancel):
        for el in (st.elements if st is not None else ()):
            yield outer, el
    for np_ in rule.match.nots:
        scope = {**outer, **{v: p.type for v, p in np_.nodes.items()}}
        for e in np_.edges:
            yield scope, e


def grammar_vocab(grammars: Sequence[Grammar]) -> Vocab:
    voc = Vocab()
    for rule in (r for gr in grammars for r in gr.rules):
        patterns = list(rule.match.nodes.values()) + [p for np_ in rule.match.nots
                                                      for p in np_.nodes.values()]
        for p in patterns:
            if p.type is not None:
                voc.types.add(p.type)
            if p.name is not None:
                voc.names[p.name] = p.type or FILLER_TYPE
            for k, t in p.attrs.items():
                _add_pool(voc.node_attrs, (p.type, k), pool_of(t))
        for scope, el in rule_elements(rule):
            if isinstance(el, EdgePattern):
                key = (el.label, scope.get(el.src), scope.get(el.dst))
                spec = voc.edges.setdefault(key, EdgeSpec(*key))
                for k, t in el.attrs.items():
                    _add_pool(spec.attrs, k, pool_of(t))
            elif isinstance(el, NodeAttrs):
                for k, t in el.attrs.items():
                    _add_pool(voc.node_attrs, (scope.get(el.var), k), pool_of(t))
        if rule.match.where is not None:
            types = {v: p.type for v, p in rule.match.nodes.items()}
            for var, attr in rule.match.where.attr_refs:
                if var in types:
                    _add_pool(voc.node_attrs, (types[var], attr), list(VALUE_POOL))
    return voc


@dataclass
class Stream:
    """The graph of workload (c) and what its random edits pick from."""

    g: DSRGraph
    voc: Vocab
    by_type: dict[str, list[str]]
    grammar_nodes: list[str]
    fillers: list[str]
    rt_edges: list[tuple[str, str]]
    rng: random.Random

    def nodes_of(self, type_: str | None) -> list[str]:
        return self.by_type.get(type_, self.grammar_nodes) if type_ is not None else self.grammar_nodes


def build_stream_graph(grammars: Sequence[Grammar], n_nodes: int, seed: int) -> Stream:
    rng = random.Random(seed * 31 + n_nodes)
    voc = grammar_vocab(grammars)
    g = DSRGraph(agent="bench")
    by_type: dict[str, list[str]] = {}
    with g.transaction():
        g.insert_node("world", "world")
        for t in sorted(voc.types):
            for j in range(PER_TYPE):
                name = f"{t}_{j}"
                if name not in g:
                    g.insert_node(name, t)
                    by_type.setdefault(t, []).append(name)
        for name, t in sorted(voc.names.items()):
            if name not in g:
                g.insert_node(name, t)
                by_type.setdefault(t, []).append(name)
        grammar_nodes = [n for lst in by_type.values() for n in lst]
        fillers: list[str] = []
        rt_edges: list[tuple[str, str]] = []
        for i in range(max(0, n_nodes - len(g))):
            name = f"f{i}"
            g.insert_node(name, FILLER_TYPE, x=rng.random(), tag=rng.choice("abc"))
            parent = "world" if i < 4 else fillers[rng.randrange(max(1, i // 4))]
            g.insert_or_assign_edge(parent, name, "RT", translation=[rng.random(), 0.0, 0.0],
                                    rotation=[0.0, 0.0, 0.0])
            fillers.append(name)
            rt_edges.append((parent, name))
        for i, name in enumerate(fillers[1:], 1):
            g.insert_or_assign_edge(name, fillers[rng.randrange(i)], FILLER_LABEL)
    s = Stream(g, voc, by_type, grammar_nodes, fillers, rt_edges, rng)
    with g.transaction():
        for (type_, attr), pool in voc.node_attrs.items():
            for name in s.nodes_of(type_):
                g.update_node(name, {attr: rng.choice(pool)})
        for spec in voc.edges.values():
            for src in s.nodes_of(spec.src_type):
                for dst in s.nodes_of(spec.dst_type):
                    if src != dst and rng.random() < 0.5 and g.get_edge(src, dst, spec.label) is None:
                        try:
                            with g.transaction():
                                g.insert_or_assign_edge(src, dst, spec.label, random_attrs(spec, rng))
                        except DSRError:
                            pass  # e.g. a second RT parent: leave it out
    return s


def random_attrs(spec: EdgeSpec, rng: random.Random) -> dict[str, Any]:
    return {k: rng.choice(pool) for k, pool in spec.attrs.items()}


Edit = tuple[Callable[..., Any], tuple[Any, ...]]


def grammar_edit(s: Stream) -> Edit:
    rng, g = s.rng, s.g
    if s.voc.node_attrs and (not s.voc.edges or rng.random() < 0.25):
        (type_, attr), pool = rng.choice(list(s.voc.node_attrs.items()))
        return g.update_node, (rng.choice(s.nodes_of(type_)), {attr: rng.choice(pool)})
    spec = rng.choice(list(s.voc.edges.values()))
    src, dst = rng.choice(s.nodes_of(spec.src_type)), rng.choice(s.nodes_of(spec.dst_type))
    if src == dst:
        return filler_edit(s)
    if g.get_edge(src, dst, spec.label) is None:
        return g.insert_or_assign_edge, (src, dst, spec.label, random_attrs(spec, rng))
    if spec.attrs and rng.random() < 0.5:
        k = rng.choice(list(spec.attrs))
        return g.update_edge, (src, dst, spec.label, {k: rng.choice(spec.attrs[k])})
    return g.delete_edge, (src, dst, spec.label)


def filler_edit(s: Stream) -> Edit:
    rng, g = s.rng, s.g
    r = rng.random()
    if r < 0.4:
        return g.update_node, (rng.choice(s.fillers), {"x": rng.random()})
    if r < 0.7:
        parent, child = rng.choice(s.rt_edges)
        return g.insert_or_assign_edge, (parent, child, "RT",
                                         {"translation": [rng.random(), rng.random(), 0.0],
                                          "rotation": [0.0, 0.0, rng.random()]})
    a, b = rng.sample(s.fillers, 2)
    if g.get_edge(a, b, FILLER_LABEL) is not None:
        return g.delete_edge, (a, b, FILLER_LABEL)
    return g.insert_or_assign_edge, (a, b, FILLER_LABEL, {})


def check_against_naive(m: Matcher, g: DSRGraph, limit: float = 2e6) -> dict[str, Any]:
    """Every rule's match set vs ``naive_matches``; rules too big to enumerate are skipped."""
    out: dict[str, Any] = {}
    for i, rule in enumerate(m.rules):
        cand = 1.0
        for p in rule.match.nodes.values():
            cand *= len(g.get_nodes_by_type(p.type)) if p.type is not None else len(g)
        if cand > limit:
            out[rule.name] = {"skipped": f"{cand:.0e} candidate assignments"}
            continue
        ours = {canonical(dict(x.bindings)) for x in m.matches(i)}
        ref = {canonical(b) for b in naive_matches(g, rule)}
        out[rule.name] = {"clarc": len(ours), "naive": len(ref), "equal": ours == ref}
    return out


def load_grammars(paths: Sequence[Path]) -> tuple[list[Grammar], dict[str, str]]:
    """The grammars that load and compile; the others by file name, with the reason."""
    ok, skipped = [], {}
    for p in paths:
        try:
            gr = load_grammar(p)
            Matcher(gr.rules)  # compiles: a grammar the matcher rejects is reported, not fatal
        except Exception as e:  # work in progress in grammars/ must not stop the benchmark
            skipped[p.name] = f"{type(e).__name__}: {str(e).splitlines()[0][:120]}"
            continue
        ok.append(gr)
    return ok, skipped


def bench_stream(cfg: Config, log: Log, paths: Sequence[Path]) -> dict[str, Any]:
    grammars, skipped = load_grammars(paths)
    names = [Path(gr.file).name for gr in grammars]
    log(f"(c) building a {cfg.graph_nodes:,}-node graph for {', '.join(names)}")
    s = build_stream_graph(grammars, cfg.graph_nodes, cfg.seed)
    g = s.g
    stamp = {"commit": 0, "pub": 0, "changes": 0}

    def probe(_cs: Any) -> None:  # subscribed first: called right after the commit
        stamp["commit"] = now_ns()

    def on_publish(changes: Sequence[Any], _cs: Any) -> None:
        stamp["pub"] = now_ns()
        stamp["changes"] += len(changes)
    g.subscribe(probe)
    rules = [r for gr in grammars for r in gr.rules]
    t0 = time.perf_counter()
    m = Matcher(rules)
    m.attach(g)
    attach_s = time.perf_counter() - t0
    m.subscribe(on_publish)
    lat = {k: {"edit_pub": array("q"), "commit_pub": array("q"), "edit": array("q")}
           for k in ("grammar", "filler")}
    checks, rejected = [], 0
    check_at = {cfg.changes * j // 5 for j in range(1, 6)}
    log(f"(c) {cfg.changes:,} changes")
    fence()
    for i in range(1, cfg.changes + 1):
        kind = "grammar" if s.rng.random() < 0.5 else "filler"
        fn, args = grammar_edit(s) if kind == "grammar" else filler_edit(s)
        stamp["pub"] = 0
        t_start = now_ns()
        try:
            fn(*args)
        except DSRError:
            rejected += 1
        else:
            t_end = now_ns()
            rec = lat[kind]
            rec["edit"].append(t_end - t_start)
            if stamp["pub"]:
                rec["edit_pub"].append(stamp["pub"] - t_start)
                rec["commit_pub"].append(stamp["pub"] - stamp["commit"])
        if i in check_at:
            checks.append(check_against_naive(m, g))
    stats = {k: {name: stats_us(v) for name, v in d.items()} for k, d in lat.items()}
    stats["all"] = {name: stats_us(list(lat["grammar"][name]) + list(lat["filler"][name]))
                    for name in ("edit_pub", "commit_pub", "edit")}
    return {"grammars": names, "skipped": skipped, "rules": [r.name for r in rules],
            "nodes": len(g), "edges": len(g.edges), "attach_s": attach_s, "rejected": rejected,
            "match_changes": stamp["changes"], "latency": stats, "checks": checks,
            "final_matches": {r.name: len(m.matches(i)) for i, r in enumerate(rules)}}


# ==================================================================== report


def ratio(num: float | None, den: float | None) -> float | None:
    if num is None or den is None or den <= 0:
        return None
    return num / den


def cell_us(e: dict[str, Any] | None, phase: str) -> str:
    if e is None:
        return "-"
    c = e[phase]
    if c.get("us_per_change") is None:
        return "-"
    mark = ""
    if "samples" in c:
        mark = "~*" if c["estimated_from_previous"] else "~"
    return mark + fmt_us(c["us_per_change"])


def us_of(res: dict[str, Any], engine: str, phase: str) -> float | None:
    e = res["engines"].get(engine)
    return None if e is None else e[phase].get("us_per_change")


def render_join(con: Any, table_cls: Any, box: Any, results: list[dict[str, Any]],
                cfg: Config, be: Backends) -> None:
    con.print()
    con.print("[bold](a) Two-edge join[/bold] x -p-> y {w: $w}, y -q-> z over N edges: µs per "
              "change (phase time / changes); X/CLARC > 1 means CLARC is faster. "
              "~ = extrapolated from sampled re-matches, ~* = cost of the previous phase.")
    t = table_cls(box=box.SIMPLE_HEAVY)
    for col in ("N", "phase", "changes", "CLARC", "DSR alone", "CLARC-DSR", "CLIPS", "experta",
                "naive VF2", "recompute\njoin", "CLIPS/\nCLARC", "experta/\nCLARC",
                "VF2/\nCLARC", "join/\nCLARC", "matches", "check"):
        t.add_column(col, justify="left" if col in ("phase", "check") else "right")
    for res in results:
        for j, phase in enumerate(PHASES):
            c = us_of(res, "clarc", phase)
            d = us_of(res, "dsr", phase)
            ok, text = join_check(res, phase)
            t.add_row(f"{res['n']:,}" if j == 0 else "", phase,
                      f"{res['engines']['clarc'][phase]['changes']:,}",
                      fmt_us(c), fmt_us(d), fmt_us(None if c is None or d is None else c - d),
                      cell_us(res["engines"].get("clips"), phase),
                      cell_us(res["engines"].get("experta"), phase),
                      cell_us(res["engines"].get("vf2"), phase),
                      cell_us(res["engines"].get("recompute"), phase),
                      fmt_ratio(ratio(us_of(res, "clips", phase), c)),
                      fmt_ratio(ratio(us_of(res, "experta", phase), c)),
                      fmt_ratio(ratio(us_of(res, "vf2", phase), c)),
                      fmt_ratio(ratio(us_of(res, "recompute", phase), c)),
                      f"{res['engines']['clarc'][phase]['matches']:,}",
                      text if ok else f"[red]{text}[/red]", end_section=j == len(PHASES) - 1)
    con.print(t)
    notes = []
    if be.clips is None:
        notes.append(f"CLIPS unavailable: {be.clips_reason}")
    if be.experta is None:
        notes.append(f"experta unavailable: {be.experta_reason}")
    else:
        notes.append(f"experta run only for N <= {cfg.experta_max:,} (--experta-max; its cost "
                     "per change grows with N)")
    notes.append(f"naive VF2 run only for N <= {cfg.naive_max:,} (--naive-max); re-matches "
                 f"after {cfg.naive_samples} change(s) per phase, the last at its end (a lower "
                 f"bound for VF2); recompute join after 10; budget {cfg.naive_budget:.0f} s "
                 "per size and baseline")
    for res in results:
        v = res["engines"].get("vf2")
        spent = f", VF2 spent {v['budget_spent_s']:.0f} s" if v else ""
        sc = res["set_check"]
        sets = "equal" if sc["equal"] else f"DIFFER (missing {sc['missing']}, extra {sc['extra']})"
        notes.append(f"N={res['n']:,}: {res['nodes']:,} nodes; CLARC setup (nodes + attach) "
                     f"{fmt_s(res['clarc_setup_s'])}; final CLARC match set vs recompute join: "
                     f"{sets}{spent}")
    for n in notes:
        con.print("  " + n)


def render_memory(con: Any, table_cls: Any, box: Any, results: list[dict[str, Any]]) -> None:
    rows = [r for r in results if "memory" in r]
    if not rows:
        return
    con.print()
    con.print("[bold]Matcher memory at the end of (a)[/bold] (tracemalloc, live bytes allocated "
              "in clarc/rete; fresh = a new matcher attached to the same final graph)")
    t = table_cls(box=box.SIMPLE_HEAVY)
    for col in ("N", "alpha WMEs", "matches", "tokens", "matcher bytes", "B/match", "B/token",
                "B/(WME+token)", "fresh bytes", "fresh tokens", "token-key map"):
        t.add_column(col, justify="right")
    for r in rows:
        m = r["memory"]
        t.add_row(f"{r['n']:,}", f"{m['alpha_wmes']:,}", f"{m['matches']:,}", f"{m['tokens']:,}",
                  fmt_bytes(m["bytes"]), f"{m['bytes_per_match']:,.0f}",
                  f"{m['bytes_per_token']:,.0f}",
                  f"{m['bytes'] / max(1, m['alpha_wmes'] + m['tokens']):,.0f}",
                  fmt_bytes(m["fresh_bytes"]), f"{m['fresh_tokens']:,}",
                  f"{m['token_key_entries']:,}")
    con.print(t)


def render_manners(con: Any, table_cls: Any, box: Any, rows: list[dict[str, Any]],
                   cfg: Config, be: Backends) -> None:
    con.print()
    con.print("[bold](b) Miss Manners as graph rules[/bold]: load = facts in with the rules "
              "defined, run = the firing loop; X/CLARC compares run times.")
    t = table_cls(box=box.SIMPLE_HEAVY)
    for col in ("guests", "engine", "load", "run", "firings", "µs/firing", "run X/CLARC",
                "runs", "check"):
        t.add_column(col, justify="left" if col in ("engine", "check") else "right")
    for row in rows:
        base = row["engines"]["clarc"]["run_s"]
        names = list(row["engines"])
        for j, name in enumerate(names):
            r = row["engines"][name]
            ok = r["firings"] == row["guests"] and r["all_valid"]
            check = "ok" if ok else f"[red]firings {r['firings']}, {r['valid']}[/red]"
            t.add_row(str(row["guests"]) if j == 0 else "", name, fmt_s(r["load_s"]),
                      fmt_s(r["run_s"]), str(r["firings"]),
                      fmt_us(r["run_s"] / max(1, r["firings"]) * 1e6),
                      fmt_ratio(ratio(r["run_s"], base)), str(r["runs"]), check,
                      end_section=j == len(names) - 1)
    con.print(t)
    if be.experta is not None:
        con.print(f"  experta run only up to {cfg.experta_guests_max} guests "
                  "(--experta-guests-max)")
    else:
        con.print(f"  experta unavailable: {be.experta_reason}")
    if be.clips is None:
        con.print(f"  CLIPS unavailable: {be.clips_reason}")


def render_stream(con: Any, table_cls: Any, box: Any, res: dict[str, Any], overhead: float) -> None:
    con.print()
    con.print(f"[bold](c) Grammars {', '.join(res['grammars'])} on a stream of DSR changes[/bold]: "
              f"{res['nodes']:,} nodes, {res['edges']:,} edges; matcher attach "
              f"{fmt_s(res['attach_s'])}; {res['match_changes']:,} match changes published; "
              f"{res['rejected']} edits rejected by the DSR; timer ~{overhead:.0f} ns (not subtracted)")
    t = table_cls(box=box.SIMPLE_HEAVY)
    for col in ("changes", "count", "edit->pub p50", "edit->pub p99", "commit->pub p50",
                "commit->pub p99", "whole edit p50", "whole edit p99", "max"):
        t.add_column(col, justify="left" if col == "changes" else "right")
    for kind in ("all", "grammar", "filler"):
        lat = res["latency"][kind]
        t.add_row(kind, f"{lat['edit']['n']:,}", fmt_us(lat["edit_pub"]["p50_us"]),
                  fmt_us(lat["edit_pub"]["p99_us"]), fmt_us(lat["commit_pub"]["p50_us"]),
                  fmt_us(lat["commit_pub"]["p99_us"]), fmt_us(lat["edit"]["p50_us"]),
                  fmt_us(lat["edit"]["p99_us"]), fmt_us(lat["edit"]["max_us"]))
    con.print(t)
    bad, unchecked = [], {}
    for k, chk in enumerate(res["checks"]):
        for rule, c in chk.items():
            if "skipped" in c:
                unchecked[rule] = c["skipped"]
            elif not c["equal"]:
                bad.append(f"check {k + 1}: {rule} clarc={c['clarc']} naive={c['naive']}")
    final = ", ".join(f"{r}={n}" for r, n in res["final_matches"].items())
    verdict = "[red]" + "; ".join(bad) + "[/red]" if bad else \
        f"match sets equal to naive_matches at {len(res['checks'])} points"
    con.print(f"  final matches: {final}; check: {verdict}")
    for rule, why in unchecked.items():
        con.print(f"  rule {rule} not checked against naive_matches: {why}")
    for name, why in res["skipped"].items():
        con.print(f"  [red]grammar {name} left out: {why}[/red]")


def evaluate_targets(join: list[dict[str, Any]], manners: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []

    def verdict(name: str, pairs: list[tuple[str, float | None]], need: float) -> None:
        vals = [(w, r) for w, r in pairs if r is not None]
        if not vals:
            out.append({"target": name, "met": None, "detail": "not measured"})
            return
        worst = min(vals, key=lambda x: x[1])
        met = sum(1 for _, r in vals if r >= need)
        out.append({"target": name, "met": met == len(vals),
                    "detail": f"{met}/{len(vals)} cells; worst {fmt_ratio(worst[1])} ({worst[0]}), "
                              f"best {fmt_ratio(max(r for _, r in vals))}"})

    def join_pairs(engine: str, sizes: set[int] | None = None) -> list[tuple[str, float | None]]:
        return [(f"N={r['n']:,} {p}", ratio(us_of(r, engine, p), us_of(r, "clarc", p)))
                for r in join for p in PHASES if sizes is None or r["n"] in sizes]

    def manners_pairs(engine: str) -> list[tuple[str, float | None]]:
        return [(f"{row['guests']} guests", ratio(row["engines"][engine]["run_s"],
                                                  row["engines"]["clarc"]["run_s"]))
                for row in manners if engine in row["engines"]]
    verdict("(a) CLARC per change <= CLIPS (CLIPS/CLARC >= 1)", join_pairs("clips"), 1.0)
    verdict("(b) CLARC per firing <= CLIPS (CLIPS/CLARC >= 1)", manners_pairs("clips"), 1.0)
    verdict("(a) >= 10x faster than experta", join_pairs("experta"), 10.0)
    verdict("(b) >= 10x faster than experta", manners_pairs("experta"), 10.0)
    verdict("(a) >= 100x faster than naive VF2 re-matching at N=20k",
            join_pairs("vf2", {20000}), 100.0)
    verdict("(info) vs recompute hash join at N=20k (not a target)",
            join_pairs("recompute", {20000}), 100.0)
    return out


def render(meta: dict[str, Any], vers: dict[str, Any], cfg: Config, be: Backends,
           results: dict[str, Any], overhead: float, total_s: float) -> None:
    from rich import box
    from rich.console import Console
    from rich.table import Table

    con = Console(width=None if sys.stdout.isatty() else 190, highlight=False)
    con.print("[bold]CLARC matcher benchmark[/bold] (tools/bench_rete.py"
              + (", --quick" if cfg.quick else "") + ")")
    con.print(f"date {meta['date']} | {meta['platform']} | {meta['cpu_model']} | "
              f"{meta['cpu_count']} CPUs | Python {meta['python']} ({meta['implementation']})")
    if meta.get("loadavg_at_start"):
        con.print("load average at start " + " ".join(f"{x:.2f}" for x in meta["loadavg_at_start"]))
    ex = vers["experta"] or f"unavailable ({vers['experta_reason']})"
    cl = (f"clipspy {vers['clipspy']} (CLIPS {vers['clips']})" if be.clips is not None
          else f"clipspy unavailable ({vers['clips_reason']})")
    con.print(f"clarc {vers['clarc']} | {cl} | experta {ex} | networkx {vers['networkx']} | "
              f"seed {cfg.seed}")
    if results.get("join"):
        render_join(con, Table, box, results["join"], cfg, be)
        render_memory(con, Table, box, results["join"])
    if results.get("manners"):
        render_manners(con, Table, box, results["manners"], cfg, be)
    if results.get("stream"):
        render_stream(con, Table, box, results["stream"], overhead)
    targets = results.get("targets") or []
    if targets:
        con.print()
        t = Table(box=box.SIMPLE_HEAVY, title="targets", title_justify="left")
        for col in ("target", "met", "detail"):
            t.add_column(col)
        for tg in targets:
            met = {True: "[green]yes[/green]", False: "[red]no[/red]", None: "-"}[tg["met"]]
            t.add_row(tg["target"], met, tg["detail"])
        con.print(t)
    con.print(f"total run time {total_s:.0f} s")


# ====================================================================== main


def parse_int_list(text: str) -> list[int]:
    return [int(s.replace("_", "")) for s in text.split(",") if s.strip()]


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default=DEFAULT_SIZES, help=f"(a) edge counts ({DEFAULT_SIZES})")
    p.add_argument("--guests", default=DEFAULT_GUESTS, help=f"(b) guest counts ({DEFAULT_GUESTS})")
    p.add_argument("--changes", type=int, default=100_000, help="(c) DSR changes (100000)")
    p.add_argument("--graph-nodes", type=int, default=5000, help="(c) graph nodes (5000)")
    p.add_argument("--experta-max", type=int, default=5000, help="(a) largest N for experta (5000)")
    p.add_argument("--experta-guests-max", type=int, default=64,
                   help="(b) most guests for experta (64)")
    p.add_argument("--naive-max", type=int, default=20000, help="(a) largest N for VF2 (20000)")
    p.add_argument("--naive-budget", type=float, default=60.0,
                   help="(a) seconds of re-matching per size and baseline (60)")
    p.add_argument("--naive-samples", type=int, default=1,
                   help="(a) VF2 re-matches per phase, evenly spaced, the last at the "
                        "phase's end (1; the recompute join always takes 10)")
    p.add_argument("--no-memory", action="store_true", help="skip the tracemalloc replay of (a)")
    p.add_argument("--workloads", default="abc", help="which workloads to run (abc)")
    p.add_argument("--grammars", default=str(ROOT / "grammars"),
                   help="(c) folder of grammar YAML files (grammars/)")
    p.add_argument("--seed", type=int, default=20240611)
    p.add_argument("--quick", action="store_true",
                   help="smoke run (~30 s): sizes 1000,5000, guests 16,32, 10000 changes")
    p.add_argument("--profile", choices=("a", "b", "c"),
                   help="run only CLARC on one workload under cProfile and print hot spots")
    p.add_argument("--json", metavar="FILE", help="also write all figures as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    return p


def config_from(args: argparse.Namespace) -> Config:
    cfg = Config(parse_int_list(args.sizes), parse_int_list(args.guests), args.changes,
                 args.graph_nodes, args.experta_max, args.experta_guests_max, args.naive_max,
                 args.naive_budget, args.naive_samples, not args.no_memory, args.workloads,
                 args.seed, args.quick)
    if args.quick:
        if args.sizes == DEFAULT_SIZES:
            cfg.sizes = [1000, 5000]
        if args.guests == DEFAULT_GUESTS:
            cfg.guests = [16, 32]
        cfg.changes = min(cfg.changes, 10_000)
        cfg.experta_max = min(cfg.experta_max, 1000)
        cfg.experta_guests_max = min(cfg.experta_guests_max, 32)
        cfg.naive_budget = min(cfg.naive_budget, 5.0)
    return cfg


def profile_clarc(cfg: Config, which: str, paths: Sequence[Path]) -> int:
    """cProfile of CLARC alone on one workload; prints the top functions by own time."""
    prof = cProfile.Profile()
    if which == "a":
        plan = make_join_plan(cfg.sizes[0], cfg.seed)
        side = ClarcJoin(plan)
        prof.enable()
        for phase in PHASES:
            side.run(phase)
        prof.disable()
    elif which == "b":
        data = make_guests(cfg.guests[-1], cfg.seed)
        prof.enable()
        manners_clarc(data, Backends())
        prof.disable()
    else:
        cfg.changes = min(cfg.changes, 20000)
        prof.enable()
        bench_stream(cfg, lambda _m: None, paths)
        prof.disable()
    buf = io.StringIO()
    st = pstats.Stats(prof, stream=buf).sort_stats("tottime")
    st.print_stats(r"clarc/", 25)
    print(buf.getvalue())
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        cfg = config_from(args)
    except ValueError:
        print("bench_rete: --sizes and --guests take comma-separated integers", file=sys.stderr)
        return 2
    if (not cfg.sizes or min(cfg.sizes) < 10 or not cfg.guests or min(cfg.guests) < 2
            or cfg.changes < 1 or cfg.graph_nodes < 10 or cfg.naive_samples < 1):
        print("bench_rete: sizes >= 10, guests >= 2, --changes, --graph-nodes and "
              "--naive-samples >= 1", file=sys.stderr)
        return 2
    paths = sorted(Path(args.grammars).glob("*.yaml"))
    if "c" in cfg.workloads and not paths:
        print(f"bench_rete: no grammar in {args.grammars}", file=sys.stderr)
        return 2
    if args.profile:
        return profile_clarc(cfg, args.profile, paths)
    t0 = time.perf_counter()

    def log(msg: str) -> None:
        if not args.quiet:
            print(f"[{time.perf_counter() - t0:6.1f} s] {msg}", file=sys.stderr, flush=True)

    meta = machine_info()
    be = probe_backends()
    vers = versions(be)
    overhead = timer_overhead_ns()
    results: dict[str, Any] = {}
    if "a" in cfg.workloads:
        results["join"] = [bench_join_size(n, cfg, be, log) for n in cfg.sizes]
    if "b" in cfg.workloads:
        results["manners"] = bench_manners(cfg, be, log)
    if "c" in cfg.workloads:
        results["stream"] = bench_stream(cfg, log, paths)
    results["targets"] = evaluate_targets(results.get("join", []), results.get("manners", []))
    total = time.perf_counter() - t0
    render(meta, vers, cfg, be, results, overhead, total)
    if args.json:
        data = {"meta": meta, "versions": vers, "config": cfg.__dict__,
                "timer_overhead_ns": overhead, "total_seconds": total, "results": results}
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(data, indent=2, default=str) + "\n", encoding="utf-8")
        print(f"figures written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
