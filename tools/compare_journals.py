"""Run every scenario twice, with two checkouts, and compare the journals.

A refactoring that should not change behaviour must give, for the same
scenario and seed, the same journal: the same change sets, firings, plans
and patient records at the same virtual times. Wall-clock stamps (the
session's start, paths) are left out of the comparison.

    python tools/compare_journals.py /path/to/old/checkout [scenario ...]

Exit status 0 when every journal is the same; otherwise the first
differing record of each scenario is printed.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WALL = {"started", "started_wall", "wall", "out", "db", "session_id", "pid", "seconds"}


def run(checkout: Path, scenario: str, out: Path) -> list[dict]:
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    subprocess.run([sys.executable, "-m", "clarc.cli", "run", "--scenario", scenario, "--out", str(out),
                    "--db", str(out / "cga.db"), "--quiet"], cwd=checkout, env=env, check=False,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=600)
    journal = out / "journal.jsonl"
    if not journal.is_file():
        return [{"kind": "no journal"}]
    text = journal.read_text().replace(str(checkout), "<checkout>").replace(str(out), "<out>")
    return [_strip(json.loads(line)) for line in text.splitlines() if line.strip()]


def _strip(v: object) -> object:
    if isinstance(v, dict):
        return {k: _strip(x) for k, x in v.items() if k not in WALL}
    if isinstance(v, list):
        return [_strip(x) for x in v]
    return v


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("old", type=Path, help="the other checkout (e.g. a git worktree of main)")
    p.add_argument("scenarios", nargs="*", help="default: every scenario in scenarios/")
    args = p.parse_args(argv)
    names = args.scenarios or sorted(f.stem for f in (ROOT / "scenarios").glob("*.yaml"))
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            old = run(args.old.resolve(), name, Path(tmp) / "old" / name)
            new = run(ROOT, name, Path(tmp) / "new" / name)
            diff = next((i for i, (a, b) in enumerate(zip(old, new)) if a != b), None)
            if diff is None and len(old) == len(new):
                print(f"same       {name} ({len(new)} records)")
                continue
            bad += 1
            i = diff if diff is not None else min(len(old), len(new))
            print(f"DIFFERENT  {name}: record {i + 1} of {len(old)} / {len(new)}")
            print(f"  old: {json.dumps(old[i])[:400] if i < len(old) else '(none)'}")
            print(f"  new: {json.dumps(new[i])[:400] if i < len(new) else '(none)'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
