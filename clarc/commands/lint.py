"""Lint grammars, the ontology, snapshots and rule tests.

Each problem is reported as file:line:col: CODE severity: message, with a
hint. Exit 0 when clean, 1 on errors (or on warnings with --strict), 2 on a
usage or I/O error. `clarc lint --list` shows the checks, `--explain CODE`
one check's documentation.

Configuration: [tool.clarc.lint] in the nearest pyproject.toml with
[tool.clarc] (select, ignore, severity, per-file-ignores); --select and
--ignore apply on top of it. In a file, `# clarc: disable=CODE` turns checks
off on its line, `# clarc: disable-next-line=CODE` on the next one,
`# clarc: disable-file=CODE` in the whole file (`# noqa: CODE` is the same
as disable). --format sarif writes SARIF 2.1.0 for code-scanning services;
--output FILE writes the report to FILE, whole or not at all.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from clarc.errors import UsageError
from clarc.lint.checks import REGISTRY
from clarc.lint.diagnostics import ERROR
from clarc.lint.linter import Linter
from clarc.lint.output import FORMATS, write_atomic
from clarc.lint.project import build_context, collect
from clarc.lint.sarif import format_sarif, source_root
from clarc.lint.selection import find, is_known, unknown_message


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("paths", nargs="*", metavar="PATH", help="files or folders to lint")
    p.add_argument("--format", choices=sorted(FORMATS), default="text",
                   help="text (default), json, github (workflow annotations) or sarif (SARIF 2.1.0)")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="write the report to FILE (whole or not at all) instead of standard output "
                        "(- : standard output)")
    p.add_argument("--select", action="append", metavar="CODE",
                   help="only these checks (codes, names or code prefixes, comma-separated); "
                        "replaces the configuration's select and ignore")
    p.add_argument("--ignore", action="append", metavar="CODE",
                   help="skip these checks, on top of the configuration's")
    p.add_argument("--no-config", action="store_true",
                   help="ignore [tool.clarc.lint] of pyproject.toml (disable comments still apply)")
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


def _check_output(output: str | None) -> str | None:
    """The file ``--output`` names (None: standard output, which must be open)."""
    if output is not None and not output.strip():
        raise UsageError("--output names no file: give a file name, or - for standard output")
    if output is not None and output != "-":
        return output
    if sys.stdout is None:  # started with it closed (>&-)
        raise UsageError("standard output is closed: nothing to write the report to; "
                         "give --output FILE")
    return None


def _quiet_stdout() -> None:
    """The reader of standard output went away (``| head``): the rest is not wanted. Its
    descriptor is pointed at the null device, so the interpreter's last flush does not complain."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)


def _print(text: str) -> None:
    """Text on standard output (``--list``, ``--explain``); quiet when its reader went away."""
    try:
        print(text)
    except BrokenPipeError:
        _quiet_stdout()
    except OSError as e:
        raise UsageError(f"cannot write to standard output: {e.strerror or e}") from e


def _write_report(report: str, output: str | None) -> None:
    if output is not None:
        write_atomic(output, report)
        return
    try:
        sys.stdout.write(report)
        sys.stdout.flush()
    except BrokenPipeError:  # | head: the reader has what it wanted
        _quiet_stdout()
    except OSError as e:  # EBADF: standard output is not open for writing
        raise UsageError(f"cannot write the report to standard output: {e.strerror or e}; "
                         "give --output FILE") from e


def _note(text: str) -> None:
    if sys.stderr is not None:  # never print(file=None): that would write to stdout
        try:
            print(text, file=sys.stderr)
        except OSError:
            pass


def run(args: argparse.Namespace) -> int:
    output = _check_output(args.output)
    if args.list:
        _print("\n".join(f"{c.code}  {c.name:<18} {c.severity:<8} {c.summary()}" for c in REGISTRY))
        return 0
    if args.explain:
        c = find(args.explain)
        if c is None:
            raise UsageError(f"no check {args.explain!r}: see clarc lint --list")
        _print(f"{c.code} {c.name} ({c.severity})\n\n{c.doc()}")
        return 0
    if not args.paths and not args.agent:
        raise UsageError("give the files or folders to lint, e.g. clarc lint grammars/ rules/")
    for p in [*args.paths, *args.agent]:
        if not Path(p).exists():
            raise UsageError(f"no such file or folder: {p}")
    for option, values in (("--select", args.select), ("--ignore", args.ignore)):
        if values and not _split(values):
            raise UsageError(f"{option} names no check: give codes, names or prefixes, e.g. {option} C102,C4")
        for name in _split(values) or []:
            if not is_known(name):
                raise UsageError(f"{option}: {unknown_message(name)}: see clarc lint --list")
    if args.ontology and not Path(args.ontology).is_file():
        raise UsageError(f"ontology file not found: {args.ontology}")
    linter = Linter(_split(args.select), _split(args.ignore), use_config=not args.no_config)
    files = collect([*args.paths, *args.agent])
    for f in files:  # a broken [tool.clarc.lint] is reported before anything is linted
        linter.config_for(f)
    ctx = build_context(args.paths, args.ontology, args.no_ontology, agent_files=args.agent)
    if ctx.ontology is None and not args.no_ontology and ctx.ontology_error is None:
        _note("note: no [tool.clarc] ontology configured: ontology checks are off")
    diags = linter.run(ctx)
    if args.format == "sarif":
        project = linter.config_for(files[0]).root if files else None
        report = format_sarif(diags, source_root(project or Path.cwd()))
    else:
        report = FORMATS[args.format](diags)
    _write_report(report, output)
    errors = sum(d.severity == ERROR for d in diags)
    warnings = len(diags) - errors
    if args.format == "text":
        n = len(ctx.files)
        _note(f"{n} file{'s' if n != 1 else ''} checked: {errors} error(s), {warnings} warning(s)")
    if errors or (args.strict and warnings):
        return 1
    return 0
