"""The command line: ``python -m tools.bench_rete [options]`` (``--help`` lists them)."""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import pstats
import sys
import time
from pathlib import Path
from typing import Any, Sequence

import tools.bench_rete as bench_rete
from tools._bench_common import machine_info, progress_log, timer_overhead_ns
from tools.bench_rete.common import (DEFAULT_GUESTS, DEFAULT_SIZES, PHASES, ROOT, Backends, Config,
                                     probe_backends, versions)
from tools.bench_rete.join import ClarcJoin, bench_join_size, make_join_plan
from tools.bench_rete.manners import bench_manners, make_guests, manners_clarc
from tools.bench_rete.report import evaluate_targets, render
from tools.bench_rete.stream import bench_stream


def parse_int_list(text: str) -> list[int]:
    return [int(s.replace("_", "")) for s in text.split(",") if s.strip()]


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m tools.bench_rete",
                                description=(bench_rete.__doc__ or "").split("\n\n")[0],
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
    log = progress_log(t0, args.quiet)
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
