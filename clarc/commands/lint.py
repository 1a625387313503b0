"""Lint grammars, the ontology, snapshots and rule tests.

Each problem is reported as file:line:col: CODE severity: message, with a
hint. Exit 0 when clean, 1 on errors (or on warnings with --strict), 2 on a
usage or I/O error. `clarc lint --list` shows the checks, `--explain CODE`
one check's documentation.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from clarc.errors import UsageError
from clarc.lint.checks import REGISTRY, find
from clarc.lint.diagnostics import ERROR, FORMATS
from clarc.lint.linter import lint, selected
from clarc.lint.project import build_context


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("paths", nargs="*", metavar="PATH", help="files or folders to lint")
    p.add_argument("--format", choices=sorted(FORMATS), default="text")
    p.add_argument("--select", action="append", metavar="CODE", help="only these checks (code or name)")
    p.add_argument("--ignore", action="append", metavar="CODE", help="skip these checks")
    p.add_argument("--strict", action="store_true", help="warnings fail too")
    p.add_argument("--list", action="store_true", help="list the checks and exit")
    p.add_argument("--explain", metavar="CODE", help="show a check's documentation and exit")
    p.add_argument("--ontology", metavar="FILE", help="check against this ontology")
    p.add_argument("--no-ontology", action="store_true", help="no ontology checks")
    p.add_argument("--agent", action="append", metavar="FILE", default=[],
                   help="lint FILE as the grammar-only agent 'clarc run --agent FILE' adds (repeatable)")


def _split(values: list[str] | None) -> list[str] | None:
    if not values:
        return None
    return [v.strip() for item in values for v in item.split(",") if v.strip()]


def run(args: argparse.Namespace) -> int:
    if args.list:
        for c in REGISTRY:
            print(f"{c.code}  {c.name:<18} {c.severity:<8} {c.summary()}")
        return 0
    if args.explain:
        c = find(args.explain)
        if c is None:
            raise UsageError(f"no check {args.explain!r}: see clarc lint --list")
        print(f"{c.code} {c.name} ({c.severity})\n")
        print(c.doc())
        return 0
    if not args.paths and not args.agent:
        raise UsageError("give the files or folders to lint, e.g. clarc lint grammars/ rules/")
    for p in [*args.paths, *args.agent]:
        if not Path(p).exists():
            raise UsageError(f"no such file or folder: {p}")
    for name in (_split(args.select) or []) + (_split(args.ignore) or []):
        if find(name) is None and not any(c.code.startswith(name) for c in REGISTRY):
            raise UsageError(f"no check {name!r}: see clarc lint --list")
    if args.ontology and not Path(args.ontology).is_file():
        raise UsageError(f"ontology file not found: {args.ontology}")
    ctx = build_context(args.paths, args.ontology, args.no_ontology, agent_files=args.agent)
    if ctx.ontology is None and not args.no_ontology and ctx.ontology_error is None:
        print("note: no [tool.clarc] ontology configured: ontology checks are off", file=sys.stderr)
    diags = lint(ctx, selected(_split(args.select), _split(args.ignore)))
    sys.stdout.write(FORMATS[args.format](diags))
    errors = sum(d.severity == ERROR for d in diags)
    warnings = len(diags) - errors
    if args.format == "text":
        files = len(ctx.files)
        print(f"{files} file{'s' if files != 1 else ''} checked: {errors} error(s), "
              f"{warnings} warning(s)", file=sys.stderr)
    if errors or (args.strict and warnings):
        return 1
    return 0
