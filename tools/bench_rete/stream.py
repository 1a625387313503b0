"""Workload (c): the project's grammars on a stream of DSR changes."""

from __future__ import annotations

import random
import time
from array import array
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

from clarc.dsr import DSRGraph
from clarc.dsr.errors import DSRError
from clarc.grammar.loader import load_grammar
from clarc.grammar.model import Const, EdgePattern, Grammar, NodeAttrs, Rule
from clarc.rete.matcher import Matcher
from clarc.rete.naive import canonical, naive_matches
from tools._bench_common import fence, now_ns, stats_us
from tools.bench_rete.common import Config, Log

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
