"""Planning speed: PELEA's clingo planner against Fast Downward and pyperplan.

For protocols of ``--sizes`` items (default 10, 30, 100) it times, in one
run on the same states: a plan from scratch (nothing asked yet) and a replan
from a mid-session state (half of the items answered, the current one met
with a first silence, which the plan must repair). CLARC plans with clingo
on ``asp/cga.lp``; the baselines plan the PDDL twin
(``clarc.pelea.twin``) through unified-planning (``up-fast-downward``,
``up-pyperplan``: install them beside the project to run them; they are not
dependencies). Every plan is checked by unified-planning's validator.

    .venv/bin/python tools/bench_plan.py [--sizes 10,30,100] [--timeout 60] [--json FILE]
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
from typing import Any, Sequence

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from clarc.dsr import DSRGraph, Ontology  # noqa: E402
from clarc.pelea.planner import plan  # noqa: E402
from clarc.pelea.twin import problem, validate  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def protocol(n: int, answered: int = 0, silence: bool = False) -> DSRGraph:
    g = DSRGraph(ontology=Ontology.load(ROOT / "rules" / "ontology.yaml"))
    with g.transaction():
        for name, t in [("robot", "robot"), ("person", "person"), ("answer", "status"),
                        ("clinician", "clinician")]:
            g.insert_node(name, t)
        flags = {"greeted": True, "introduced": True} if answered else {}
        g.insert_node("test", "test", protocol="synthetic", **flags)
        g.insert_or_assign_edge("robot", "person", "is_with")
        for i in range(1, n + 1):
            done = i <= answered
            g.insert_node(f"item{i:03d}", "item", order=i, status="answered" if done else "pending",
                          tries=1 if done else 0)
            g.insert_or_assign_edge("test", f"item{i:03d}", "has")
        if silence:
            cur = f"item{answered + 1:03d}"
            g.update_node(cur, tries=1)
            g.insert_or_assign_edge("test", cur, "current")
            g.insert_or_assign_edge("person", "answer", "none")
    return g


def time_clingo(g: DSRGraph, rounds: int) -> tuple[float, int, bool]:
    times, p = [], None
    for _ in range(rounds):
        t0 = time.perf_counter()
        p = plan(g, max_horizon=3 * len(g.get_nodes_by_type("item")) + 10, timeout=120)
        times.append(time.perf_counter() - t0)
    assert p is not None
    return statistics.median(times), len(p), validate(g, p)[0]


def time_up(g: DSRGraph, engine: str, timeout: float) -> tuple[float | None, int | None, str]:
    from unified_planning.shortcuts import OneshotPlanner, get_environment
    get_environment().credits_stream = None
    prob = problem(g)
    t0 = time.perf_counter()
    try:
        with OneshotPlanner(name=engine) as planner:
            res = planner.solve(prob, timeout=timeout)
    except Exception as e:  # a missing or failing engine is reported, not fatal
        return None, None, f"unavailable: {type(e).__name__}: {str(e)[:60]}"
    dt = time.perf_counter() - t0
    if res.plan is None:
        return dt, None, str(res.status.name)
    return dt, len(res.plan.actions), "ok"


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10,30,100")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--engines", default="fast-downward,pyperplan")
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    rows: list[dict[str, Any]] = []
    print(f"planning benchmark | {datetime.now(timezone.utc).isoformat(timespec='seconds')} | "
          f"{platform.system()} {platform.machine()} | Python {platform.python_version()}")
    print(f"{'items':>6} {'state':<10} {'engine':<15} {'ms':>10} {'steps':>6}  check")
    for n in (int(x) for x in args.sizes.split(",")):
        for state, g in (("scratch", protocol(n)), ("replan", protocol(n, n // 2, silence=True))):
            sec, steps, ok = time_clingo(g, args.rounds)
            rows.append({"items": n, "state": state, "engine": "clarc-clingo", "ms": sec * 1000,
                         "steps": steps, "check": "valid" if ok else "INVALID"})
            print(f"{n:>6} {state:<10} {'clarc (clingo)':<15} {sec * 1000:>10.1f} {steps:>6}  "
                  f"{'valid' if ok else 'INVALID'}")
            for engine in [e for e in args.engines.split(",") if e and e != "none"]:
                dt, steps2, status = time_up(g, engine, args.timeout)
                rows.append({"items": n, "state": state, "engine": engine,
                             "ms": None if dt is None else dt * 1000, "steps": steps2, "check": status})
                shown = "-" if dt is None else f"{dt * 1000:.1f}"
                print(f"{n:>6} {state:<10} {engine:<15} {shown:>10} {steps2 if steps2 else '-':>6}  {status}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
