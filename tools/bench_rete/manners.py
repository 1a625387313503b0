"""Workload (b): Miss Manners, recast as graph rules."""

from __future__ import annotations

import random
import time
from dataclasses import dataclass
from typing import Any, Callable

from clarc.dsr import DSRGraph
from clarc.grammar.loader import loads_grammar
from clarc.rete.engine import Engine
from tools._bench_common import fence
from tools.bench_rete.common import Backends, Config, Log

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
