"""Whole-session speed: a simulated Barthel session end to end, in virtual time.

For each scenario (default: cooperative, leaves_then_returns, difficult,
quarter_hour — the last one 14 minutes of robot time, as long as a real session) it runs ``clarc
run`` in a fresh process (imports included, as a user runs it) and reports
the session's robot time, the wall time of the session itself and of the
whole process, scheduler events per wall second, DSR change sets, and the
process's peak memory. The TTS is espeak-ng when installed (each sentence
synthesised to a WAV), vision is OpenCV's Haar cascades on synthetic
frames, the video is encoded with OpenCV (a 320x240 frame every 2 s).

    .venv/bin/python tools/bench_session.py [--scenarios a,b] [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def child(scenario: str, out: str) -> None:
    sys.path.insert(0, str(ROOT))
    from clarc.session.engine import SessionConfig, SessionEngine
    from clarc.session.scenario import load_scenario

    t0 = time.perf_counter()
    outcome = SessionEngine(SessionConfig(scenario=load_scenario(scenario), out=Path(out),
                                          db=Path(out) / "cga.db")).run()
    wall = time.perf_counter() - t0
    changesets = sum(1 for line in (Path(out) / "journal.jsonl").open() if '"kind": "changeset"' in line)
    print(json.dumps({"robot_s": outcome.results["duration_s"], "session_wall_s": outcome.wall_s,
                      "run_wall_s": wall, "events": outcome.events, "changesets": changesets,
                      "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                      "status": outcome.results["status"]}))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenarios", default="cooperative,leaves_then_returns,difficult,quarter_hour")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        child(*args.child)
        return 0
    print(f"# {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, Python {platform.python_version()}")
    print("| scenario | robot time | session wall (median) | process wall | events/s | change sets | peak memory |")
    print("|---|---|---|---|---|---|---|")
    for name in args.scenarios.split(","):
        runs = []
        for _ in range(args.repeat):
            with tempfile.TemporaryDirectory() as tmp:
                t0 = time.perf_counter()
                out = subprocess.run([sys.executable, __file__, "--child", name, str(Path(tmp) / "out")],
                                     capture_output=True, text=True, check=True)
                r = json.loads(out.stdout.strip().splitlines()[-1])
                r["process_s"] = time.perf_counter() - t0
                runs.append(r)
        med = statistics.median(r["session_wall_s"] for r in runs)
        r = runs[0]
        print(f"| {name} | {r['robot_s'] / 60:.1f} min | {med:.2f} s | "
              f"{statistics.median(x['process_s'] for x in runs):.2f} s | {r['events'] / med:,.0f} | "
              f"{r['changesets']:,} | {max(x['peak_mb'] for x in runs):.0f} MB |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
