"""Planning speed: PELEA's clingo planner against Fast Downward and pyperplan.

For protocols of ``--sizes`` items (default 10, 30, 100) it times, in one
run on the same states:

- ``scratch``: a plan from a fresh Barthel-like test (nothing said, nothing asked);
- ``replan``: a plan from mid-session, half of the items answered and the
  current one met with a first silence, which the plan must repair
  (``repeat_options`` first).

CLARC plans with clingo on ``asp/cga.lp`` (:func:`clarc.pelea.planner.plan`:
lifting, grounding and solving). The baselines plan the PDDL twin
(:mod:`clarc.pelea.twin`) of the same lifted state through unified-planning;
they are not CLARC's dependencies, install them beside the project to run
them::

    .venv/bin/pip install up-fast-downward up-pyperplan

Each baseline runs in a child process that is killed after ``--timeout``
seconds (pyperplan has no time limit of its own), so a size that is too big
shows as ``timeout (Ns)`` instead of hanging the run. A baseline's ``ms`` is
its ``solve`` call (writing PDDL, translating, grounding, searching); building
the twin (lifting the DSR and making the unified-planning problem) is shown
apart as ``twin ms``. Each figure is the median of ``--rounds`` runs, and
every plan, clingo's and the baselines', is checked by unified-planning's
plan validator on the twin. The table is printed and written as markdown
(``--md``, default ``tools/bench_plan.md``) with the date and the machine.

    .venv/bin/python tools/bench_plan.py [--sizes 10,30,100] [--rounds 3] [--timeout 60]
        [--engines fast-downward,pyperplan] [--md FILE] [--json FILE]

Exit code 0 when every plan found is valid, 1 when one is not, 2 on bad usage.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import multiprocessing as mp
import os
import platform
import re
import statistics
import subprocess
import sys
import time
import warnings
from dataclasses import asdict, dataclass
from datetime import datetime, timezone
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any, Callable, Sequence

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from _bench_common import dist_version, machine_info  # noqa: E402
from clarc.dsr import DSRGraph, Ontology  # noqa: E402
from clarc.pelea.planner import PlanningError, plan  # noqa: E402
from clarc.pelea.twin import LiftedState, Twin, lifted, validate  # noqa: E402

#: The baselines: unified-planning engine name -> (its module, the package that brings it).
#: The default is the satisficing two; ``fast-downward-opt`` (A* with LM-cut) reports the
#: twin unsupported: Fast Downward's translator turns the clearing of a finished item's
#: tries into conditional effects, which LM-cut does not take.
ENGINES = {
    "fast-downward": ("up_fast_downward", "up-fast-downward"),
    "fast-downward-opt": ("up_fast_downward", "up-fast-downward"),
    "pyperplan": ("up_pyperplan", "up-pyperplan"),
    "pyperplan-opt": ("up_pyperplan", "up-pyperplan"),
}

#: Seconds a baseline's child may take beyond ``--timeout`` to build the twin and check the plan.
GRACE = 10.0


def protocol(n: int, answered: int = 0, silence: bool = False) -> DSRGraph:
    """A Barthel-like test of ``n`` items, the first ``answered`` answered.

    With ``silence``, the next item is the current one, asked once, and the
    patient stayed silent.
    """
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


#: The states timed, by name: a DSR for ``n`` items.
STATES: dict[str, Callable[[int], DSRGraph]] = {
    "scratch": lambda n: protocol(n),
    "replan": lambda n: protocol(n, n // 2, silence=True),
}


@dataclass
class Cell:
    """One row of the table: a planner on one state."""

    items: int
    state: str
    planner: str
    ms: float | None = None
    twin_ms: float | None = None
    steps: int | None = None
    check: str = ""

    @property
    def invalid(self) -> bool:
        return self.check == "INVALID"


def run_clingo(n: int, state: str, g: DSRGraph, rounds: int, timeout: float) -> Cell:
    """clingo (CLARC's planner) on ``g``: lifting, grounding, solving, median of ``rounds``."""
    cell = Cell(n, state, "clarc (clingo)")
    times, p = [], None
    for _ in range(rounds):
        t0 = time.perf_counter()
        try:
            p = plan(g, max_horizon=3 * n + 10, timeout=timeout)
        except PlanningError as e:
            timed_out = re.search(r"within [0-9.]+ s ", str(e))
            cell.check = f"timeout ({timeout:g}s)" if timed_out else f"no plan: {str(e)[:60]}"
            return cell
        times.append(time.perf_counter() - t0)
    if p is None:
        return cell
    cell.ms, cell.steps = statistics.median(times) * 1e3, len(p)
    cell.check = "valid" if validate(g, p)[0] else "INVALID"
    return cell


def _worker(conn: Connection, state: LiftedState, engine: str, rounds: int, timeout: float) -> None:
    """In the child: build the twin, solve, check; one message per round."""
    warnings.simplefilter("ignore")  # the engines warn, e.g. pyperplan about its missing timeout
    from unified_planning.shortcuts import OneshotPlanner
    for _ in range(rounds):
        t0 = time.perf_counter()
        tw = Twin(state)
        t1 = time.perf_counter()
        try:
            with OneshotPlanner(name=engine) as planner:
                res = planner.solve(tw.problem, timeout=timeout)
        except Exception as e:  # an engine that fails is reported, not fatal
            why = " ".join(str(e).split())[:80]
            conn.send(("error", f"{type(e).__name__}: {why}" if why else type(e).__name__))
            return
        t2 = time.perf_counter()
        if res.plan is None:  # Fast Downward keeps to its time limit: TIMEOUT
            conn.send(("timeout",) if res.status.name == "TIMEOUT" else ("error", res.status.name))
            return
        ok, _ = tw.validate(res.plan)
        conn.send(("ok", t2 - t1, t1 - t0, len(res.plan.actions), ok))


def run_baseline(n: int, state: str, st: LiftedState, engine: str, rounds: int, timeout: float,
                 ctx: Any) -> Cell:
    """A unified-planning engine on the twin of ``st``, in a child killed after ``timeout``."""
    cell = Cell(n, state, engine)
    module, package = ENGINES.get(engine, (None, None))
    if module is not None and importlib.util.find_spec(module) is None:
        cell.check = f"not installed (pip install {package})"
        return cell
    here, there = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_worker, args=(there, st, engine, rounds, timeout), daemon=True)
    child.start()
    there.close()
    solve: list[float] = []
    build: list[float] = []
    steps: int | None = None
    valid = True
    try:
        for _ in range(rounds):
            if not here.poll(timeout + GRACE):
                cell.check = f"timeout ({timeout:g}s)"
                return cell
            msg = here.recv()
            if msg[0] == "timeout":
                cell.check = f"timeout ({timeout:g}s)"
                return cell
            if msg[0] == "error":
                cell.check = msg[1]
                return cell
            _, s, b, steps, ok = msg
            if s > timeout:
                cell.check = f"timeout ({timeout:g}s)"
                return cell
            solve.append(s)
            build.append(b)
            valid = valid and ok
    except EOFError:
        child.join()
        cell.check = f"the child died (exit code {child.exitcode})"
        return cell
    finally:
        if child.is_alive():
            child.kill()
        child.join()
        here.close()
    cell.ms, cell.twin_ms, cell.steps = statistics.median(solve) * 1e3, statistics.median(build) * 1e3, steps
    cell.check = "valid" if valid else "INVALID"
    return cell


def _context() -> Any:
    """Children started from a clean server (not forked from this threaded process)."""
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(["clarc.pelea.twin"])
        return ctx
    return mp.get_context("spawn")


def _ms(v: float | None) -> str:
    return "-" if v is None else f"{v:.1f}"


HEADER = ("items", "state", "planner", "ms", "twin ms", "steps", "check")


def _row(c: Cell) -> tuple[str, ...]:
    return (str(c.items), c.state, c.planner, _ms(c.ms), _ms(c.twin_ms),
            "-" if c.steps is None else str(c.steps), c.check)


#: Widths of the printed columns, so that rows printed one by one line up.
WIDTHS = (5, 7, 17, 9, 8, 5, 0)


def text_table(cells: Sequence[Cell], header: bool = True) -> str:
    rows = [*([HEADER] if header else []), *(_row(c) for c in cells)]
    widths = [max(WIDTHS[k], *(len(r[k]) for r in rows)) for k in range(len(HEADER))]
    right = {0, 3, 4, 5}
    return "\n".join("  ".join(v.rjust(w) if k in right else v.ljust(w)
                               for k, (v, w) in enumerate(zip(r, widths))).rstrip() for r in rows)


def _revision() -> str:
    """The commit measured, and whether the work tree had changes."""
    try:
        rev = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "not a git checkout"
    return f"commit {rev}" + (" with uncommitted changes" if dirty else "")


def markdown(cells: Sequence[Cell], date: str, args: argparse.Namespace) -> str:
    info = machine_info()
    versions = ", ".join(f"{name} {dist_version(name) or 'not installed'}"
                         for name in ("clingo", "unified-planning", "up-fast-downward", "up-pyperplan"))
    lines = [
        "# Planning benchmark",
        "",
        "Written by `tools/bench_plan.py` (its docstring says what is measured).",
        "",
        f"- date: {date}",
        f"- code: {_revision()}",
        f"- machine: {info['platform']}, {info['cpu_count']} CPUs ({info['cpu_model']}), "
        f"load average at start {', '.join(f'{x:.2f}' for x in info['loadavg_at_start'] or [])}",
        f"- Python {info['python']}; {versions}",
        f"- command: `.venv/bin/python tools/bench_plan.py --sizes {args.sizes} --rounds {args.rounds} "
        f"--timeout {args.timeout:g} --engines {args.engines}`",
        "",
        "`scratch`: a fresh test, nothing said yet. `replan`: half of the items answered, the current",
        "one met with a first silence. `ms`: median of the runs (clingo: lifting, grounding, solving;",
        "a baseline: its `solve` call on the PDDL twin); `twin ms`: building the twin, not in `ms`.",
        "`check`: unified-planning's validator on the twin. Baselines need",
        "`.venv/bin/pip install up-fast-downward up-pyperplan`.",
        "",
        "| " + " | ".join(HEADER) + " |",
        "|" + "|".join("---:" if k in (0, 3, 4, 5) else "---" for k in range(len(HEADER))) + "|",
        *("| " + " | ".join(_row(c)) + " |" for c in cells),
        "",
    ]
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--sizes", default="10,30,100", help="numbers of items, comma-separated")
    ap.add_argument("--rounds", type=int, default=3, help="runs per cell; the median is shown")
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds per run of a planner")
    ap.add_argument("--engines", default="fast-downward,pyperplan",
                    help=f"unified-planning engines ({', '.join(ENGINES)}), or 'none'")
    ap.add_argument("--md", default=str(ROOT / "tools" / "bench_plan.md"), metavar="FILE",
                    help="the markdown table (default tools/bench_plan.md; '' for none)")
    ap.add_argument("--json", metavar="FILE")
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        sizes = [int(x) for x in args.sizes.split(",") if x]
    except ValueError:
        ap.error(f"--sizes: numbers separated by commas, not {args.sizes!r}")
    if args.rounds < 1 or args.timeout <= 0 or not sizes or min(sizes) < 1:
        ap.error("--rounds and --sizes need at least 1, --timeout more than 0")
    engines = [e for e in args.engines.split(",") if e and e != "none"]
    date = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    print(f"planning benchmark | {date} | {platform.platform()} | {os.cpu_count()} CPUs | "
          f"Python {platform.python_version()}", flush=True)
    ctx = _context()
    cells: list[Cell] = []
    print(text_table([]), flush=True)
    for n in sizes:
        for state, make in STATES.items():
            g = make(n)
            st = lifted(g)  # the one lifted state every baseline plans from
            cells.append(run_clingo(n, state, g, args.rounds, args.timeout))
            print(text_table(cells[-1:], header=False), flush=True)
            for engine in engines:
                cells.append(run_baseline(n, state, st, engine, args.rounds, args.timeout, ctx))
                print(text_table(cells[-1:], header=False), flush=True)
    print()
    print(text_table(cells))
    if args.md:
        Path(args.md).write_text(markdown(cells, date, args), encoding="utf-8")
        print(f"\nwritten to {args.md}")
    if args.json:
        Path(args.json).write_text(json.dumps([asdict(c) for c in cells], indent=2), encoding="utf-8")
    return 1 if any(c.invalid for c in cells) else 0


if __name__ == "__main__":
    sys.exit(main())
