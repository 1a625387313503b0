"""Lift a snapshot, plan the rest of the CGA test with clingo, print the plan.

The snapshot's items (``test -has-> item`` with ``order``, ``status`` and
``tries``), the patient's presence, the silences and the test's phases are
lifted into the planning model (asp/lift.lp, asp/cga.lp); the plan is the
shortest sequence of actions that ends with the clinician notified.
"""

from __future__ import annotations

import argparse
import json

from clarc.commands.common import add_ontology_arguments, read_snapshot
from clarc.pelea.planner import plan


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("snapshot", help="snapshot file (.yaml or .json)")
    p.add_argument("--json", action="store_true", help="print the plan as JSON")
    p.add_argument("--max-horizon", type=int, default=200, metavar="N")
    p.add_argument("--timeout", type=float, default=10.0, metavar="SECONDS")
    add_ontology_arguments(p)


def run(args: argparse.Namespace) -> int:
    g = read_snapshot(args, args.snapshot)
    p = plan(g, max_horizon=args.max_horizon, timeout=args.timeout)
    if args.json:
        print(json.dumps({"horizon": p.horizon, "seconds": round(p.seconds, 4),
                          "steps": [s.to_json() for s in p.steps]}, indent=2))
        return 0
    print(f"plan of {len(p)} steps ({p.seconds * 1000:.1f} ms):")
    for s in p.steps:
        print(f"  {s.t:3d}  {s}")
    return 0
