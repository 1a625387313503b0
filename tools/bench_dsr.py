#!/usr/bin/env python3
"""Benchmark of the DSR world model (:class:`clarc.dsr.DSRGraph`).

Run from the project root::

    .venv/bin/python tools/bench_dsr.py                      # sizes 10000,100000
    .venv/bin/python tools/bench_dsr.py --sizes 10000 --json out/bench_dsr.json

This is a benchmark, not a test: it asserts nothing, it prints figures.

The graph
    For each size N a graph of N nodes is built: a root ``world`` with a
    4-ary RT tree below it (its first children are ``room``/``robot``
    subtrees; every other node is an ``object`` or a ``link`` of one of
    them), so every node but the root has one RT parent and the tree is
    ~log4(N) deep (7 levels for 10k nodes, 9 for 100k). Every non-root node
    also has one symbolic edge (``near``/``on``/``sees``/``in``) to a random
    node, so there are ~2 edges per node, and 2-3 attributes (a float, a
    string, and an int on every other node). RT edges carry
    ``translation`` and ``rotation`` lists. The random seed is fixed
    (``--seed``), so every run builds the same graph and the same workload.

1. Edits (µs per edit and edits per second)
    On the N-node graph, each edit kind is run ``--edits`` times (default
    5000) and the whole sequence is repeated ``--rounds`` times (default 3);
    each figure is the median round, i.e. the mean over 5000 edits of the
    median of 3 rounds. Kinds, in the order run:

    - ``node insert``      insert_node with 3 attributes (new node names);
    - ``node update``      update_node of one attribute of a random node;
    - ``sym edge insert``  insert_or_assign_edge(a, b, "bench") between
      random existing nodes (new edges, no attributes);
    - ``RT edge insert``   insert_or_assign_edge(parent, new, "RT", ...) that
      hangs the nodes just inserted below random inner tree nodes (the tree
      stays within its depth);
    - ``RT edge update``   insert_or_assign_edge on those RT edges again with
      a new pose (what odometry or a tracker does at frame rate);
    - ``sym edge delete`` / ``RT edge delete``  delete_edge of the above.

    The nodes inserted are then deleted (not timed), so the graph is back
    at N nodes for the next round. ``single`` means each edit is its own
    change set (an implicit transaction, commit, notification); ``tx100``
    means the edits are grouped in ``transaction()`` blocks of 100, and the
    figure is the total time divided by the number of edits. The three
    column groups show the cost of publishing: ``plain`` (no subscriber),
    ``+1 subscriber`` (one no-op callback), ``+journal`` (a JournalWriter
    attached, writing JSON Lines to a temporary file and flushing every
    record; the time to attach it to the full graph, which dumps the whole
    content as a first record, is printed below the table).

2. Transform latency (µs per call, mean / p50 / p99 / max)
    ``transform(a, b)`` between ``--pairs`` (default 500) fixed random pairs
    of nodes of the tree (the "path" figure is the number of RT edges
    multiplied along a->common ancestor->b):

    - ``cached, cold``   the first query of each pair on a default graph
      (computes and fills the cache);
    - ``cached, warm``   the same pairs queried again and again (cache hits;
      each call still copies the 4x4 result);
    - ``after RT update``  each query right after an RT edge somewhere in
      the tree was re-posed (not timed), which empties the whole cache;
    - ``no cache``       ``DSRGraph(cache_transforms=False)``, same pairs.

    Each call is timed on its own with ``time.perf_counter_ns``; the timer
    overhead (printed) is not subtracted. Below the table: the cost of one
    RT edge update while the cache holds ``--cache-fill`` (default 5000)
    transforms, i.e. the price of invalidating a big cache (median of 10,
    against the same update with an empty cache).

3. Memory
    The graph is built a second time under ``tracemalloc``: the net bytes
    the graph holds per node (all of it: nodes, attributes, edges, indexes,
    divided by N), the peak during the build (built in transactions of
    1000 edits), and the split per element kind (bytes per node with its
    attributes, per RT edge, per symbolic edge). RSS figures come from the
    build of the first (untraced) graph: the growth of the current RSS
    (``/proc/self/statm``, Linux) per node, and ``ru_maxrss`` (high-water
    mark of the process so far) for reference.

Garbage collection stays enabled (it is part of the real cost) but a full
collection runs before every round of edits and every timed transform
section. Figures on a 2-core VM vary by ~10% from run to run, far more when
other processes compete for the CPUs (the load average at start is printed;
look at p50 rather than mean/max then); compare runs on the same machine
only.
"""

from __future__ import annotations

import argparse
import datetime
import gc
import json
import os
import platform
import random
import resource
import statistics
import sys
import tempfile
import time
import tracemalloc
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

try:
    import clarc  # noqa: F401
except ImportError:  # run from a checkout without the editable install
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np

from clarc.dsr import DSRGraph, JournalWriter

BRANCH = 4
SYM_LABELS = ("near", "on", "sees", "in")
BENCH_LABEL = "bench"
BUILD_CHUNK = 1000
BATCH = 100
EDIT_KINDS = ("node insert", "node update", "sym edge insert", "RT edge insert",
              "RT edge update", "sym edge delete", "RT edge delete")
MODES = ("plain", "subscriber", "journal")
MODE_TITLES = {"plain": "plain", "subscriber": "+1 subscriber", "journal": "+journal"}
BATCHES = {"single": 1, "tx100": BATCH}

now_ns = time.perf_counter_ns


# ------------------------------------------------------------ the graph ---


@dataclass
class Plan:
    """The shape of a benchmark graph of ``n`` nodes (indices 0..n-1, 0 is the root)."""

    n: int
    seed: int
    names: list[str]
    types: list[str]
    parent: list[int]
    depth: list[int]
    sym: list[tuple[int, int, str]]
    inner: list[int] = field(default_factory=list)  # nodes that may get more children

    @property
    def max_depth(self) -> int:
        return max(self.depth)


def make_plan(n: int, seed: int) -> Plan:
    """A 4-ary RT tree of ``n`` nodes plus one random symbolic edge per non-root node."""
    rng = random.Random(seed)
    parent = [-1] + [(i - 1) // BRANCH for i in range(1, n)]
    depth = [0] * n
    top = [0] * n  # index of the level-1 ancestor
    for i in range(1, n):
        depth[i] = depth[parent[i]] + 1
        top[i] = i if depth[i] == 1 else top[parent[i]]
    types = ["world"] + ["room" if top[i] % 2 else "robot" for i in range(1, n)]
    for i in range(1, n):
        if depth[i] > 1:
            types[i] = "object" if types[top[i]] == "room" else "link"
    names = ["world"] + [f"{types[i]}_{i}" for i in range(1, n)]
    sym: list[tuple[int, int, str]] = []
    seen: set[tuple[int, int, str]] = set()
    for i in range(1, n):
        while True:
            j = rng.randrange(n)
            key = (i, j, rng.choice(SYM_LABELS))
            if j != i and key not in seen:
                break
        seen.add(key)
        sym.append(key)
    deepest = max(depth)
    inner = [i for i in range(n) if depth[i] < deepest]
    return Plan(n, seed, names, types, parent, depth, sym, inner)


def node_attrs(i: int, rng: random.Random) -> dict[str, Any]:
    attrs: dict[str, Any] = {"x": rng.random(), "label": f"thing {i}"}
    if i % 2 == 0:
        attrs["count"] = i
    return attrs


def rt_attrs(rng: random.Random) -> dict[str, Any]:
    return {"translation": [rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(0, 2)],
            "rotation": [0.0, 0.0, rng.uniform(-3.14, 3.14)]}


def chunks(n: int, size: int) -> Iterator[range]:
    for start in range(0, n, size):
        yield range(start, min(start + size, n))


def build_graph(plan: Plan, *, cache_transforms: bool = True,
                mark: Callable[[str], None] | None = None) -> DSRGraph:
    """Build the plan's graph in transactions of BUILD_CHUNK edits.

    ``mark(phase)`` is called after the nodes, the RT edges and the symbolic
    edges are in.
    """
    rng = random.Random(plan.seed + 1)
    g = DSRGraph(agent="bench", cache_transforms=cache_transforms)
    names = plan.names
    for part in chunks(plan.n, BUILD_CHUNK):
        with g.transaction():
            for i in part:
                g.insert_node(names[i], plan.types[i], **node_attrs(i, rng))
    if mark:
        mark("nodes")
    for part in chunks(plan.n - 1, BUILD_CHUNK):
        with g.transaction():
            for k in part:
                i = k + 1
                g.insert_or_assign_edge(names[plan.parent[i]], names[i], "RT", **rt_attrs(rng))
    if mark:
        mark("rt")
    for part in chunks(len(plan.sym), BUILD_CHUNK):
        with g.transaction():
            for k in part:
                a, b, label = plan.sym[k]
                g.insert_or_assign_edge(names[a], names[b], label)
    if mark:
        mark("sym")
    return g


def n_build_edits(plan: Plan) -> int:
    return plan.n + (plan.n - 1) + len(plan.sym)


# ---------------------------------------------------------------- edits ---


def run_timed(g: DSRGraph, k: int, batch: int, do: Callable[[int], Any]) -> int:
    """Nanoseconds to call ``do(i)`` for i < k, in transactions of ``batch`` (1: none)."""
    t0 = now_ns()
    if batch == 1:
        for i in range(k):
            do(i)
    else:
        for part in chunks(k, batch):
            with g.transaction():
                for i in part:
                    do(i)
    return now_ns() - t0


def distinct_pairs(plan: Plan, k: int, rng: random.Random) -> list[tuple[str, str]]:
    pairs: set[tuple[int, int]] = set()
    limit = min(k, plan.n * (plan.n - 1))
    while len(pairs) < limit:
        a, b = rng.randrange(plan.n), rng.randrange(plan.n)
        if a != b:
            pairs.add((a, b))
    return [(plan.names[a], plan.names[b]) for a, b in sorted(pairs)]


def edit_round(g: DSRGraph, plan: Plan, k: int, batch: int, tag: str, rng: random.Random,
               probe: Callable[[], int] | None = None) -> dict[str, dict[str, int]]:
    """One round of every edit kind; kind -> {"ns": total, "ops": k, "bytes": probe delta}."""
    new = [f"bench_{tag}_{i}" for i in range(k)]
    xs = [rng.random() for _ in range(k)]
    labels = [f"new thing {i}" for i in range(k)]
    targets = [plan.names[rng.randrange(plan.n)] for _ in range(k)]
    pairs = distinct_pairs(plan, k, rng)
    parents = [plan.names[rng.choice(plan.inner)] for _ in range(k)]
    poses = [rt_attrs(rng) for _ in range(k)]
    poses2 = [rt_attrs(rng) for _ in range(k)]
    ins_node, upd_node = g.insert_node, g.update_node
    set_edge, del_edge = g.insert_or_assign_edge, g.delete_edge
    actions: dict[str, tuple[int, Callable[[int], Any]]] = {
        "node insert": (k, lambda i: ins_node(new[i], "object", x=xs[i], label=labels[i], count=i)),
        "node update": (k, lambda i: upd_node(targets[i], x=xs[i])),
        "sym edge insert": (len(pairs), lambda i: set_edge(pairs[i][0], pairs[i][1], BENCH_LABEL)),
        "RT edge insert": (k, lambda i: set_edge(parents[i], new[i], "RT", **poses[i])),
        "RT edge update": (k, lambda i: set_edge(parents[i], new[i], "RT", **poses2[i])),
        "sym edge delete": (len(pairs), lambda i: del_edge(pairs[i][0], pairs[i][1], BENCH_LABEL)),
        "RT edge delete": (k, lambda i: del_edge(parents[i], new[i], "RT")),
    }
    out: dict[str, dict[str, int]] = {}
    gc.collect()  # once per round: a full collection of a 100k-node heap takes ~0.4 s
    for kind in EDIT_KINDS:
        count, do = actions[kind]
        before = probe() if probe else 0
        ns = run_timed(g, count, batch, do)
        out[kind] = {"ns": ns, "ops": count, "bytes": (probe() - before) if probe else 0}
    for part in chunks(k, BUILD_CHUNK):  # back to N nodes, not timed
        with g.transaction():
            for i in part:
                g.delete_node(new[i])
    return out


def summarise_rounds(rounds: list[dict[str, dict[str, int]]]) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for kind in EDIT_KINDS:
        per_op = [r[kind]["ns"] / r[kind]["ops"] for r in rounds]
        med = statistics.median(per_op)
        ops = rounds[0][kind]["ops"]
        out[kind] = {"us_per_op": med / 1e3, "ops_per_s": 1e9 / med, "ops_per_round": ops,
                     "rounds": len(rounds), "us_per_op_rounds": [x / 1e3 for x in per_op],
                     "journal_bytes": sum(r[kind]["bytes"] for r in rounds),
                     "journal_ops": ops * len(rounds)}
    return out


def bench_edits(g: DSRGraph, plan: Plan, k: int, rounds: int, seed: int,
                tmp: Path) -> dict[str, Any]:
    """All edit kinds x batching x publishing modes on the N-node graph ``g``."""
    rng = random.Random(seed + 2)
    result: dict[str, Any] = {}
    for mode in MODES:
        cleanup: Callable[[], None] = lambda: None
        probe: Callable[[], int] | None = None
        extra: dict[str, Any] = {}
        if mode == "subscriber":
            cleanup = g.subscribe(lambda cs: None)
        elif mode == "journal":
            path = tmp / f"journal_{plan.n}.jsonl"
            gc.collect()
            t0 = now_ns()
            writer = JournalWriter(path).attach(g)
            extra["attach_s"] = (now_ns() - t0) / 1e9
            extra["attach_bytes"] = path.stat().st_size
            extra["path"] = str(path)
            probe = lambda: path.stat().st_size  # noqa: E731  (each record is flushed)
            cleanup = writer.close
        result[mode] = {}
        for bname, batch in BATCHES.items():
            rs = [edit_round(g, plan, k, batch, f"{mode}_{bname}_{r}", rng, probe)
                  for r in range(rounds)]
            result[mode][bname] = summarise_rounds(rs)
        cleanup()
        if extra:
            result[mode]["_journal"] = extra
            if probe:
                Path(extra["path"]).unlink(missing_ok=True)
    return result


# ------------------------------------------------------------ transform ---


def stats_us(samples_ns: Sequence[int]) -> dict[str, float]:
    s = sorted(samples_ns)
    n = len(s)

    def pct(p: float) -> float:
        return s[min(n - 1, int(round(p * (n - 1))))] / 1e3
    return {"n": n, "mean_us": statistics.fmean(s) / 1e3, "p50_us": pct(0.50),
            "p99_us": pct(0.99), "max_us": s[-1] / 1e3}


def timer_overhead_ns() -> float:
    samples = []
    for _ in range(20000):
        t0 = now_ns()
        samples.append(now_ns() - t0)
    return float(statistics.median(samples))


def path_length(plan: Plan, a: int, b: int) -> int:
    up: dict[int, int] = {}
    node, d = a, 0
    while node != -1:
        up[node] = d
        node, d = plan.parent[node], d + 1
    node, d = b, 0
    while node not in up:
        node, d = plan.parent[node], d + 1
    return d + up[node]


def random_pairs(plan: Plan, count: int, rng: random.Random) -> list[tuple[int, int]]:
    out = []
    while len(out) < count:
        a, b = rng.randrange(plan.n), rng.randrange(plan.n)
        if a != b:
            out.append((a, b))
    return out


def time_queries(g: DSRGraph, pairs: Sequence[tuple[str, str]], count: int,
                 before: Callable[[int], Any] | None = None) -> list[int]:
    """Per-call ns of ``count`` transform queries cycling over ``pairs``."""
    tf = g.transform
    samples = [0] * count
    m = len(pairs)
    gc.collect()
    for i in range(count):
        if before is not None:
            before(i)
        dst, src = pairs[i % m]
        t0 = now_ns()
        tf(dst, src)
        samples[i] = now_ns() - t0
    return samples


def bench_transform_cached(g: DSRGraph, plan: Plan, n_pairs: int, queries: int,
                           updates: int, fill: int, fill_reps: int, seed: int) -> dict[str, Any]:
    rng = random.Random(seed + 3)
    idx = random_pairs(plan, n_pairs, rng)
    pairs = [(plan.names[a], plan.names[b]) for a, b in idx]
    lengths = [path_length(plan, a, b) for a, b in idx]
    children = list(range(1, plan.n))
    poses = [rt_attrs(rng) for _ in range(max(updates, fill_reps))]
    moved = [rng.choice(children) for _ in range(max(updates, fill_reps))]
    names, parent = plan.names, plan.parent

    def repose(i: int) -> None:
        c = moved[i]
        g.insert_or_assign_edge(names[parent[c]], names[c], "RT", **poses[i])

    repose(0)  # start from an empty cache
    out: dict[str, Any] = {
        "pairs": n_pairs,
        "path_mean": statistics.fmean(lengths), "path_max": max(lengths),
        "cold": stats_us(time_queries(g, pairs, len(pairs))),
        "warm": stats_us(time_queries(g, pairs, queries)),
        "after_rt_update": stats_us(time_queries(g, pairs, updates, before=repose)),
    }
    fill_pairs = [(names[a], names[b]) for a, b in random_pairs(plan, fill, rng)]
    samples = []
    for r in range(fill_reps):
        for dst, src in fill_pairs:
            g.transform(dst, src)
        t0 = now_ns()  # no gc.collect() here: the first allocations after one are slow
        repose(r)
        samples.append(now_ns() - t0)
    out["rt_update_with_full_cache"] = {"cached_transforms": fill, **stats_us(samples)}
    samples = []
    for r in range(fill_reps):  # the same update with an empty cache, for comparison
        t0 = now_ns()
        repose(r)
        samples.append(now_ns() - t0)
    out["rt_update_with_empty_cache"] = stats_us(samples)
    out["_pairs"] = pairs
    return out


def bench_transform_uncached(g: DSRGraph, pairs: Sequence[tuple[str, str]],
                             queries: int) -> dict[str, float]:
    time_queries(g, pairs, min(len(pairs), queries))  # warm the interpreter, not a cache
    return stats_us(time_queries(g, pairs, queries))


# --------------------------------------------------------------- memory ---


def rss_bytes() -> int | None:
    """Current resident set size (Linux /proc), or None elsewhere."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return None


def maxrss_bytes() -> int:
    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return r if sys.platform == "darwin" else r * 1024  # Linux reports KiB


def measure_build(plan: Plan) -> tuple[DSRGraph, dict[str, Any]]:
    """Build the default (cached) graph, timing it and watching RSS."""
    gc.collect()
    rss0 = rss_bytes()
    t0 = now_ns()
    g = build_graph(plan)
    ns = now_ns() - t0
    gc.collect()
    rss1 = rss_bytes()
    edits = n_build_edits(plan)
    info: dict[str, Any] = {"edits": edits, "seconds": ns / 1e9, "us_per_edit": ns / edits / 1e3,
                            "edits_per_s": edits / (ns / 1e9), "edges": len(g.edges),
                            "max_depth": plan.max_depth, "maxrss_bytes": maxrss_bytes()}
    if rss0 is not None and rss1 is not None:
        info["rss_growth_bytes"] = rss1 - rss0
        info["rss_growth_per_node"] = (rss1 - rss0) / plan.n
    return g, info


def measure_memory(plan: Plan) -> tuple[DSRGraph, dict[str, Any]]:
    """Build a cache-less graph under tracemalloc; also returned for the no-cache timings."""
    gc.collect()
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    marks: dict[str, int] = {}

    def mark(phase: str) -> None:
        marks[phase] = tracemalloc.get_traced_memory()[0]

    g = build_graph(plan, cache_transforms=False, mark=mark)
    gc.collect()
    current, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    n, n_rt, n_sym = plan.n, plan.n - 1, len(plan.sym)
    info = {
        "nodes": n, "edges": len(g.edges),
        "net_bytes": current - base, "peak_bytes": peak - base,
        "bytes_per_node_total": (current - base) / n,
        "bytes_per_node_only": (marks["nodes"] - base) / n,
        "bytes_per_rt_edge": (marks["rt"] - marks["nodes"]) / max(1, n_rt),
        "bytes_per_sym_edge": (marks["sym"] - marks["rt"]) / max(1, n_sym),
    }
    return g, info


# ---------------------------------------------------------------- report ---


@dataclass
class Config:
    sizes: list[int]
    edits: int
    rounds: int
    pairs: int
    queries: int
    updates: int
    cache_fill: int
    fill_reps: int
    seed: int


def bench_size(n: int, cfg: Config, tmp: Path, log: Callable[[str], None]) -> dict[str, Any]:
    t_start = time.perf_counter()
    plan = make_plan(n, cfg.seed)
    log(f"N={n:,}: building ...")
    g, build = measure_build(plan)
    log(f"N={n:,}: built in {build['seconds']:.1f} s; edits ...")
    edits = bench_edits(g, plan, cfg.edits, cfg.rounds, cfg.seed, tmp)
    log(f"N={n:,}: transforms (cached) ...")
    tf = bench_transform_cached(g, plan, cfg.pairs, cfg.queries, cfg.updates, cfg.cache_fill,
                                cfg.fill_reps, cfg.seed)
    pairs = tf.pop("_pairs")
    del g
    log(f"N={n:,}: memory (tracemalloc build) ...")
    g2, memory = measure_memory(plan)
    memory.update({k: build[k] for k in ("rss_growth_bytes", "rss_growth_per_node",
                                         "maxrss_bytes") if k in build})
    log(f"N={n:,}: transforms (no cache) ...")
    tf["no_cache"] = bench_transform_uncached(g2, pairs, cfg.queries)
    del g2
    gc.collect()
    return {"nodes": n, "build": build, "edits": edits, "transform": tf, "memory": memory,
            "seconds": time.perf_counter() - t_start}


def machine_info() -> dict[str, Any]:
    u = platform.uname()
    cpu_model = ""
    try:
        with open("/proc/cpuinfo") as f:
            cpu_model = next((line.split(":", 1)[1].strip() for line in f
                              if line.startswith("model name")), "")
    except OSError:
        pass
    return {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "python": sys.version.split()[0], "implementation": platform.python_implementation(),
        "numpy": np.__version__, "system": f"{u.system} {u.release}", "machine": u.machine,
        "processor": platform.processor() or u.machine, "cpu_model": cpu_model,
        "cpu_count": os.cpu_count(), "node": u.node,
        "loadavg_at_start": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }


def fmt_rate(r: float) -> str:
    return f"{r / 1e6:.2f}M/s" if r >= 1e6 else f"{r / 1e3:.0f}k/s" if r >= 1e4 else f"{r / 1e3:.1f}k/s"


def fmt_bytes(b: float) -> str:
    return f"{b / 2**20:.1f} MiB"


def render(meta: dict[str, Any], cfg: Config, results: list[dict[str, Any]],
           overhead_ns: float, total_s: float) -> None:
    from rich import box
    from rich.console import Console
    from rich.table import Table

    width = None if sys.stdout.isatty() else 150
    con = Console(width=width, highlight=False)
    con.print("[bold]CLARC DSR benchmark[/bold] (tools/bench_dsr.py)")
    con.print(f"date {meta['date']} | Python {meta['python']} ({meta['implementation']}) | "
              f"numpy {meta['numpy']}")
    con.print(f"machine {meta['system']} {meta['machine']} | processor "
              f"{meta['cpu_model'] or meta['processor']} | {meta['cpu_count']} CPUs")
    if meta.get("loadavg_at_start"):
        con.print("load average at start " + " ".join(f"{x:.2f}" for x in meta["loadavg_at_start"])
                  + " (other busy processes inflate and scatter the figures)")
    con.print(f"seed {cfg.seed} | sizes {', '.join(f'{n:,}' for n in cfg.sizes)} | "
              f"perf_counter_ns overhead ~{overhead_ns:.0f} ns/call (not subtracted)")

    con.print()
    con.print(f"[bold]1. Edits[/bold]: µs per edit (edits/s). Each figure is the median of "
              f"{cfg.rounds} rounds, each round the mean of {cfg.edits:,} edits; single = one "
              f"change set per edit, tx{BATCH} = transaction() blocks of {BATCH} edits.")
    t = Table(box=box.SIMPLE_HEAVY)
    t.add_column("N", justify="right")
    t.add_column("edit")
    for mode in MODES:
        for bname in BATCHES:
            t.add_column(f"{MODE_TITLES[mode]}\n{bname}", justify="right")
    for res in results:
        for j, kind in enumerate(EDIT_KINDS):
            cells = []
            for mode in MODES:
                for bname in BATCHES:
                    c = res["edits"][mode][bname][kind]
                    cells.append(f"{c['us_per_op']:.1f} ({fmt_rate(c['ops_per_s'])})")
            t.add_row(f"{res['nodes']:,}" if j == 0 else "", kind, *cells,
                      end_section=j == len(EDIT_KINDS) - 1)
    con.print(t)
    for res in results:
        b, j = res["build"], res["edits"]["journal"]["_journal"]
        single = [c for c in res["edits"]["journal"]["single"].values()]
        per_rec = sum(c["journal_bytes"] for c in single) / max(1, sum(c["journal_ops"] for c in single))
        con.print(f"  N={res['nodes']:,}: bulk build ({b['edits']:,} edits in transactions of "
                  f"{BUILD_CHUNK}) {b['seconds']:.2f} s = {b['us_per_edit']:.1f} µs/edit; "
                  f"journal attach (dumps the graph) {j['attach_s']:.2f} s, "
                  f"{fmt_bytes(j['attach_bytes'])}; single-edit records ~{per_rec:.0f} B")

    con.print()
    con.print(f"[bold]2. transform(a, b)[/bold] latency, µs per call, over {cfg.pairs} fixed "
              "random pairs of tree nodes (path = RT edges multiplied).")
    t = Table(box=box.SIMPLE_HEAVY)
    for col in ("N", "path edges\nmean/max", "case", "calls", "mean", "p50", "p99", "max"):
        t.add_column(col, justify="left" if col == "case" else "right")
    cases = (("cold", "cached, cold (1st query/pair)"), ("warm", "cached, warm (hits)"),
             ("after_rt_update", "right after an RT update"), ("no_cache", "no cache"))
    for res in results:
        tf = res["transform"]
        for j, (key, title) in enumerate(cases):
            s = tf[key]
            t.add_row(f"{res['nodes']:,}" if j == 0 else "",
                      f"{tf['path_mean']:.1f}/{tf['path_max']}" if j == 0 else "", title,
                      f"{s['n']:,}", f"{s['mean_us']:.2f}", f"{s['p50_us']:.2f}",
                      f"{s['p99_us']:.2f}", f"{s['max_us']:.1f}", end_section=j == len(cases) - 1)
    con.print(t)
    for res in results:
        full, empty = (res["transform"]["rt_update_with_full_cache"],
                       res["transform"]["rt_update_with_empty_cache"])
        con.print(f"  N={res['nodes']:,}: one RT edge update costs {full['p50_us']:.0f} µs "
                  f"with {full['cached_transforms']:,} cached transforms vs "
                  f"{empty['p50_us']:.0f} µs with an empty cache (median of {full['n']})")

    con.print()
    con.print("[bold]3. Memory[/bold] of a graph with ~2 edges and 2-3 attributes per node "
              f"(tracemalloc, built in transactions of {BUILD_CHUNK} edits).")
    t = Table(box=box.SIMPLE_HEAVY)
    for col in ("N", "edges", "net total", "net B/node", "B/node (+attrs)", "B/RT edge",
                "B/sym edge", "tracemalloc peak", "RSS growth", "RSS B/node", "ru_maxrss"):
        t.add_column(col, justify="right")
    for res in results:
        m = res["memory"]
        t.add_row(f"{res['nodes']:,}", f"{m['edges']:,}", fmt_bytes(m["net_bytes"]),
                  f"{m['bytes_per_node_total']:,.0f}", f"{m['bytes_per_node_only']:,.0f}",
                  f"{m['bytes_per_rt_edge']:,.0f}", f"{m['bytes_per_sym_edge']:,.0f}",
                  fmt_bytes(m["peak_bytes"]),
                  fmt_bytes(m["rss_growth_bytes"]) if "rss_growth_bytes" in m else "n/a",
                  f"{m['rss_growth_per_node']:,.0f}" if "rss_growth_per_node" in m else "n/a",
                  fmt_bytes(m["maxrss_bytes"]))
    con.print(t)
    con.print("  net B/node = everything the graph holds / N; B/node (+attrs) = a node with its "
              "attributes and index entries; RSS figures are for the first (untraced) build; "
              "ru_maxrss is the process high-water mark so far.")
    per_size = ", ".join(f"N={r['nodes']:,}: {r['seconds']:.0f} s" for r in results)
    con.print(f"total run time {total_s:.0f} s ({per_size})")


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default="10000,100000", help="graph sizes in nodes (comma-separated)")
    p.add_argument("--edits", type=int, default=5000, help="edits per kind per round (default 5000)")
    p.add_argument("--rounds", type=int, default=3, help="rounds per figure, median kept (default 3)")
    p.add_argument("--pairs", type=int, default=500, help="fixed node pairs for transform (500)")
    p.add_argument("--queries", type=int, default=20000,
                   help="warm-cache and no-cache transform calls (20000)")
    p.add_argument("--updates", type=int, default=2000,
                   help="transform calls right after an RT update (2000)")
    p.add_argument("--cache-fill", type=int, default=5000,
                   help="cached transforms when timing an RT update on a full cache (5000)")
    p.add_argument("--seed", type=int, default=20240611)
    p.add_argument("--json", metavar="FILE", help="also write all figures as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    return p.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        sizes = [int(s.replace("_", "")) for s in args.sizes.split(",") if s.strip()]
    except ValueError:
        print(f"bench_dsr: --sizes must be integers, got {args.sizes!r}", file=sys.stderr)
        return 2
    if not sizes or min(sizes) < 10 or args.edits < 1 or args.rounds < 1:
        print("bench_dsr: sizes must be >= 10, --edits and --rounds >= 1", file=sys.stderr)
        return 2
    cfg = Config(sizes, args.edits, args.rounds, args.pairs, args.queries, args.updates,
                 args.cache_fill, 10, args.seed)
    t0 = time.perf_counter()

    def log(msg: str) -> None:
        if not args.quiet:
            print(f"[{time.perf_counter() - t0:6.1f} s] {msg}", file=sys.stderr, flush=True)

    meta = machine_info()
    overhead = timer_overhead_ns()
    with tempfile.TemporaryDirectory(prefix="bench_dsr_") as tmp:
        results = [bench_size(n, cfg, Path(tmp), log) for n in sizes]
    total = time.perf_counter() - t0
    render(meta, cfg, results, overhead, total)
    if args.json:
        data = {"meta": meta, "config": cfg.__dict__, "timer_overhead_ns": overhead,
                "total_seconds": total, "results": results}
        Path(args.json).write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
        print(f"figures written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
