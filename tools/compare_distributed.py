"""Run every scenario in one process and distributed, and compare the results.

``clarc run --scenario S`` against ``clarc run --distributed --scenario S``
(every agent a ``clarc agent`` process, virtual time in lockstep): the
results (answers, scores, tries, channels, contingencies, duration, ...)
must be the same; only the wall-clock stamps (``started``, ``ended``) are
left out. Prints one line per scenario with both wall times.

    python tools/compare_distributed.py [scenario ...]

Exit status 0 when every scenario gives the same results; otherwise each
differing field is printed, both ways.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WALL = {"started", "ended"}


def run(scenario: str, out: Path, distributed: bool) -> tuple[dict, float]:
    argv = [sys.executable, "-m", "clarc", "run", "--scenario", scenario, "--out", str(out), "--db", "none",
            "--json", *(["--distributed"] if distributed else [])]
    t0 = time.perf_counter()
    proc = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=900)
    wall = time.perf_counter() - t0
    try:
        return {k: v for k, v in json.loads(proc.stdout).items() if k not in WALL}, wall
    except json.JSONDecodeError:
        return {"error": proc.stderr.strip().splitlines()[-1:] or ["no output"]}, wall


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenarios", nargs="*", help="default: every scenario in scenarios/")
    args = p.parse_args(argv)
    names = args.scenarios or sorted(f.stem for f in (ROOT / "scenarios").glob("*.yaml"))
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            one, t1 = run(name, Path(tmp) / "one" / name, False)
            many, tn = run(name, Path(tmp) / "many" / name, True)
            same = one == many
            bad += not same
            print(f"{'same     ' if same else 'DIFFERENT'}  {name:30} one process {t1:5.1f} s, "
                  f"distributed {tn:5.1f} s", flush=True)
            for k in sorted(set(one) | set(many)):
                if one.get(k) != many.get(k):
                    print(f"  {k}: one process {json.dumps(one.get(k))[:300]}")
                    print(f"  {k}: distributed {json.dumps(many.get(k))[:300]}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
