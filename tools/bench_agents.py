"""Agent reaction latency: a DSR change published -> the agent's during-state published.

The Speech agent runs in the agent runtime over a DSR of ``--nodes`` nodes
(the CLARC scene plus filler). Each round PELEA's part is played by hand:
a new sentence is written into ``test -is_in-> part``; the Speech agent's
matcher sees it, the agent takes the activation and publishes its
during-state (``robot -is-> speaking``) before the action starts. We time,
with the wall clock, from the sentence's edit (its commit and the matchers'
update included) to the commit of the during-state (seen by a subscriber), over ``--rounds`` rounds, in
virtual time (the action lasts 1 s of virtual time, which costs nothing)
and in real time (the scheduler's own thread, the action 10 ms).

    .venv/bin/python tools/bench_agents.py [--rounds 2000] [--nodes 5000] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Sequence

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from clarc.agents.runtime import After, Agent, Runtime  # noqa: E402
from clarc.agents.scheduler import Scheduler  # noqa: E402
from clarc.clock import RealClock, VirtualClock  # noqa: E402
from clarc.dsr import Ontology, load_snapshot  # noqa: E402
from clarc.grammar.loader import load_grammar  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def run(rounds: int, nodes: int, virtual: bool) -> list[float]:
    clock = VirtualClock() if virtual else RealClock()
    sched = Scheduler(clock)
    g = load_snapshot(ROOT / "grammars" / "tests" / "snapshots" / "item.yaml",
                      ontology=Ontology.load(ROOT / "rules" / "ontology.yaml"))
    g.clock = clock.now
    with g.transaction():
        for i in range(nodes - len(g)):
            g.insert_node(f"filler{i}", "item", order=i)
            if i:
                g.insert_or_assign_edge("test", f"filler{i}", "has")
    rt = Runtime(g, sched)
    seconds = 1.0 if virtual else 0.01
    rt.add(Agent("speech", load_grammar(ROOT / "grammars" / "speech.yaml"),
                 {"say": lambda ctx, text, lang=None: After(seconds=seconds),
                  "listen": lambda ctx, options=None: After(seconds=0.0)}))
    rt.run(until=clock.now() + 2.0 if virtual else None)
    marks: dict[str, float] = {}

    def watch(cs) -> None:  # type: ignore[no-untyped-def]
        for d in cs.deltas:
            if d.kind == "edge" and d.key == ("robot", "speaking", "is") and d.new is not None:
                marks["during"] = time.perf_counter()

    g.subscribe(watch)
    out = []
    for i in range(rounds):
        marks.clear()
        # Back to "finished and waiting" is the agents' business; start each round clean.
        with g.transaction(agent="bench"):
            for label in ("waiting", "got", "none"):
                if g.get_edge("person", "answer", label):
                    g.delete_edge("person", "answer", label)
        t0 = time.perf_counter()
        g.update_edge("test", "part", "is_in", text=f"Sentence number {i}?")
        if virtual:
            sched.run(until=sched.now() + 2 * seconds)
        else:
            _drain(sched, marks)
        if "during" in marks:
            out.append((marks["during"] - t0) * 1e6)
        if not virtual:
            _settle(sched, seconds)
    rt.close()
    return out


def _drain(sched: Scheduler, marks: dict[str, float]) -> None:
    deadline = time.perf_counter() + 1.0
    while "during" not in marks and time.perf_counter() < deadline:
        sched.step()


def _settle(sched: Scheduler, seconds: float) -> None:
    end = time.perf_counter() + seconds * 3
    while time.perf_counter() < end:
        if not sched.step():
            break


def summary(xs: list[float]) -> dict[str, float]:
    xs = sorted(xs)
    return {"n": len(xs), "p50_us": round(statistics.median(xs), 1),
            "p99_us": round(xs[int(0.99 * (len(xs) - 1))], 1), "mean_us": round(statistics.fmean(xs), 1)}


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=2000)
    p.add_argument("--nodes", type=int, default=5000)
    p.add_argument("--json", metavar="FILE")
    args = p.parse_args(argv)
    res = {"date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
           "machine": f"{platform.system()} {platform.machine()} {platform.processor()}",
           "python": platform.python_version(), "nodes": args.nodes}
    for name, virtual in (("virtual", True), ("real", False)):
        xs = run(args.rounds if virtual else max(50, args.rounds // 10), args.nodes, virtual)
        res[name] = summary(xs)
    print(f"agent reaction latency (sentence edited -> during-state committed), {args.nodes} nodes")
    print(f"date {res['date']} | {res['machine']} | Python {res['python']}")
    for name in ("virtual", "real"):
        s = res[name]
        print(f"  {name:>7} time: p50 {s['p50_us']:8.1f} µs   p99 {s['p99_us']:8.1f} µs   "
              f"mean {s['mean_us']:8.1f} µs   ({s['n']} rounds)")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
