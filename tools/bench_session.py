"""Whole-session speed: a simulated Barthel session end to end, in virtual time.

For each scenario (default: cooperative, leaves_then_returns, difficult,
quarter_hour — the last one 14 minutes of robot time, as long as a real session) it runs ``clarc
run`` in a fresh process (imports included, as a user runs it) and reports
the session's robot time, the wall time of the session itself and of the
whole process, scheduler events per wall second, DSR change sets, and the
process's peak memory. The TTS is espeak-ng when installed (each sentence
synthesised to a WAV), vision is OpenCV's Haar cascades on synthetic
frames, the video is encoded with OpenCV (a 320x240 frame every 2 s).

The voice's audio cache (``hal.tts.cache``) is measured too: each repeat
runs the scenario with an empty cache of its own (cold: every sentence is
rendered by espeak-ng's worker process), then again with the cache that
run filled (warm: every sentence is read back). The user's own cache is
never touched (``CLARC_TTS_CACHE`` points each child at a temporary one).

    .venv/bin/python tools/bench_session.py [--scenarios a,b] [--repeat 3] [--against DIR]

``--against DIR`` runs the same sessions, interleaved in the same run, with
the code of another checkout (e.g. ``git worktree add /tmp/base main~5``):
the side-by-side figures of a change that must not slow sessions down.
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
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
CACHE_ENV = "CLARC_TTS_CACHE"  # hal.tts.cache.CACHE_ENV (not imported: the parent stays light)


def child(scenario: str, out: str, root: str) -> None:
    sys.path.insert(0, root)
    from clarc.session.engine import SessionConfig, SessionEngine
    from clarc.session.scenario import load_scenario
    from hal.tts import TTS

    # The voice's own share of the wall time: every synthesize() and say()
    # timed (the session's wall time is too noisy to show a few hundred ms).
    voice = {"s": 0.0, "calls": 0}

    def timed(method: Any) -> Any:
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            start = time.perf_counter()
            try:
                return method(*args, **kwargs)
            finally:
                voice["s"] += time.perf_counter() - start
                voice["calls"] += 1
        return wrapper

    TTS.synthesize = timed(TTS.synthesize)  # type: ignore[method-assign]
    TTS.say = timed(TTS.say)  # type: ignore[method-assign]
    t0 = time.perf_counter()
    outcome = SessionEngine(SessionConfig(scenario=load_scenario(scenario), out=Path(out),
                                          db=Path(out) / "cga.db")).run()
    wall = time.perf_counter() - t0
    changesets = sum(1 for line in (Path(out) / "journal.jsonl").open() if '"kind": "changeset"' in line)
    print(json.dumps({"robot_s": outcome.results["duration_s"], "session_wall_s": outcome.wall_s,
                      "run_wall_s": wall, "events": outcome.events, "changesets": changesets,
                      "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                      "status": outcome.results["status"], "voice_s": voice["s"],
                      "voice_calls": voice["calls"]}))


def run_child(name: str, out: Path, cache: Path, root: Path = ROOT) -> dict:
    """One session in a fresh process on the code of ``root``, its audio cache at
    ``cache``; the child's figures."""
    env = {**os.environ, CACHE_ENV: str(cache), "PYTHONPATH": str(root)}
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, __file__, "--child", name, str(out), str(root)],
                          capture_output=True, text=True, check=True, env=env)
    r = json.loads(proc.stdout.strip().splitlines()[-1])
    r["process_s"] = time.perf_counter() - t0
    return r


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenarios", default="cooperative,leaves_then_returns,difficult,quarter_hour")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--against", type=Path, metavar="DIR",
                    help="also run every session with the code of this checkout, interleaved")
    ap.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        child(*args.child)
        return 0
    print(f"# {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, Python {platform.python_version()}")
    print("| scenario | robot time | session wall, cold cache (median) | warm cache (median) | saved "
          "| voice's time, cold / warm (median) | sentences said (distinct, cached) | process wall (cold) "
          "| events/s (cold) | change sets | peak memory |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    roots = [ROOT] + ([args.against.resolve()] if args.against else [])
    for name in args.scenarios.split(","):
        runs: dict[Path, tuple[list[dict], list[dict]]] = {root: ([], []) for root in roots}
        entries = 0
        for _ in range(args.repeat):
            for root in roots:  # interleaved: the machine's noise falls on both alike
                cold, warm = runs[root]
                with tempfile.TemporaryDirectory() as tmp:
                    cache = Path(tmp) / "tts-cache"  # empty: the cold run fills it
                    cold.append(run_child(name, Path(tmp) / "cold", cache, root))
                    entries = sum(1 for _ in cache.rglob("*.wav"))
                    warm.append(run_child(name, Path(tmp) / "warm", cache, root))
        for root in roots:
            row(name if root == ROOT else f"{name} ({root})", *runs[root], entries)
    return 0


def row(name: str, cold: list[dict], warm: list[dict], entries: int) -> None:
    med_cold = statistics.median(r["session_wall_s"] for r in cold)
    med_warm = statistics.median(r["session_wall_s"] for r in warm)
    r = cold[0]
    print(f"| {name} | {r['robot_s'] / 60:.1f} min | {med_cold:.2f} s | {med_warm:.2f} s | "
          f"{med_cold - med_warm:.2f} s ({1 - med_warm / med_cold:.0%}) | "
          f"{statistics.median(x['voice_s'] for x in cold):.3f} s / "
          f"{statistics.median(x['voice_s'] for x in warm):.3f} s | "
          f"{r['voice_calls']} ({entries}) | "
          f"{statistics.median(x['process_s'] for x in cold):.2f} s | {r['events'] / med_cold:,.0f} | "
          f"{r['changesets']:,} | {max(x['peak_mb'] for x in cold + warm):.0f} MB |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
