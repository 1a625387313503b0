"""Run rule tests (*.test.yaml) against snapshot graphs.

Each case loads its snapshot, lets its agents (one grammar, several, or the
project's declared agents: one engine each over one DSR and one virtual
clock, as in a session) fire until no activation is left (actions are
recorded and end at once, fail, or stay running to be cut off), delivers its
events, advances virtual time, and checks what fired, what was cancelled, the
actions and the DSR during and after. A failing case shows expected against
actual and, for a rule that did not fire, why not, with the values the
element that stopped it saw.
"""

from __future__ import annotations

import argparse
import json
import re
import sys

from clarc.dsr import Ontology
from clarc.errors import UsageError
from clarc.files import check_writable
from clarc.testing.junit import write_junit
from clarc.testing.runner import CaseResult, Runner, coverage, find_test_files
from clarc.testing.terminal import printable


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("paths", nargs="+", metavar="PATH", help="rule-test files or folders")
    p.add_argument("-k", metavar="REGEX", dest="select", help="run only cases whose name matches")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("--coverage", action="store_true", help="report rules no case fires")
    p.add_argument("--fail-under", type=float, metavar="N",
                   help="fail when fewer than N%% of the rules fire (implies --coverage)")
    p.add_argument("--ontology", metavar="FILE", help="check snapshots against this ontology")
    p.add_argument("--no-ontology", action="store_true", help="no ontology checks")
    p.add_argument("--junit", metavar="FILE",
                   help="also write the results as JUnit XML to FILE (for CI; whole or not at all)")


def run(args: argparse.Namespace) -> int:
    if args.select:
        try:
            re.compile(args.select)
        except re.error as e:
            raise UsageError(f"-k {args.select!r} is not a regular expression: {e}") from e
    if args.junit:  # a folder, a socket, a missing folder: said before the cases run
        check_writable(args.junit)
    files = find_test_files(args.paths)
    missing = [str(f) for f in files if not f.is_file()]
    if missing:
        raise UsageError(f"no such file: {', '.join(missing)}")
    if not files:
        raise UsageError(f"no *.test.yaml files under {' '.join(args.paths)}")
    ontology: Ontology | None | bool = None
    if args.no_ontology:
        ontology = False
    elif args.ontology:
        ontology = Ontology.load(args.ontology)
    runner = Runner(ontology)
    report = runner.run_files(files, args.select)
    results: list[CaseResult] = report.results
    broken = [b.message for b in report.broken]
    cov = None
    if args.coverage or args.fail_under is not None:
        cov = coverage(runner, [f for f in files])
    failed = [r for r in results if not r.passed]
    if args.format == "json":
        doc = {"cases": [r.to_json() for r in results], "errors": broken,
               "passed": len(results) - len(failed), "failed": len(failed)}
        if cov is not None:
            doc["coverage"] = {"percent": round(cov[0], 1),
                               "never_fired": [{"grammar": g, "rule": r} for g, r in cov[1]]}
        json.dump(doc, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:  # user text (case names, values, file names) with its control characters escaped
        for r in results:
            print(f"{'PASS' if r.passed else 'FAIL'}  {printable(r.id)}")
            for line in r.problems:
                print("      " + printable(line, keep_newlines=True).replace("\n", "\n      "))
        for b in broken:
            print(f"ERROR {printable(b, keep_newlines=True)}", file=sys.stderr)
        if cov is not None:
            print(f"coverage: {cov[0]:.0f}% of rules fired")
            for g, rule in cov[1]:
                print(f"  never fired: {printable(rule)} ({printable(g)})")
        print(f"{len(results) - len(failed)} passed, {len(failed)} failed"
              + (f", {len(broken)} file(s) could not be run" if broken else ""))
    if args.junit:
        write_junit(args.junit, results, report.broken)
    if broken:
        return 2
    if failed:
        return 1
    if cov is not None and args.fail_under is not None and cov[0] < args.fail_under:
        print(f"coverage {cov[0]:.0f}% is under {args.fail_under:g}%", file=sys.stderr)
        return 1
    return 0
