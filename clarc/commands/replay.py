"""Rebuild the DSR of a past session from its journal, at any instant.

Without -o the graph is printed; -o writes a snapshot (.yaml, .json) or a
picture (.png, .svg, .pdf, .dot). --at is the session's time (seconds, or a
duration such as 4m30s): virtual-time journals count from 0, wall-clock ones
from their first change set; without --at, the end of the session.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from clarc.commands.common import add_ontology_arguments, resolve_ontology
from clarc.dsr import draw, read_journal, replay, save_snapshot
from clarc.dsr.errors import JournalError
from clarc.errors import UsageError
from clarc.grammar.durations import parse_duration


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("journal", help="a session's journal.jsonl")
    p.add_argument("--at", metavar="TIME", help="the instant (seconds or 4m30s; default: the end)")
    p.add_argument("-o", "--output", metavar="FILE", help=".yaml/.json snapshot or .png/.svg/.pdf/.dot")
    add_ontology_arguments(p)


def run(args: argparse.Namespace) -> int:
    path = Path(args.journal)
    if not path.is_file():
        raise UsageError(f"no such journal: {args.journal}")
    first = next(iter(read_journal(path)), None)
    if first is None:
        raise JournalError("the journal holds no change set (it is empty, or has other records only)",
                           file=str(path), line=1, column=1,
                           hint="a session's journal.jsonl starts with the DSR's content: was the "
                                "session stopped before it began?")
    until = None
    if args.at is not None:
        try:
            until = parse_duration(float(args.at) if args.at.replace(".", "", 1).isdigit() else args.at)
        except ValueError as e:
            raise UsageError(f"--at: {e}") from e
        wall = first.time > 1e6  # wall-clock stamps: --at counts from the first change set
        length = max((cs.time for cs in read_journal(path)), default=first.time) - (first.time if wall else 0.0)
        if until > length + 1e-9:  # not quietly the final state: say how long the session is
            raise UsageError(f"--at {args.at}: past the end of the session, whose DSR last changed at "
                             f"{length:.1f} s ({int(length // 60)}m{length % 60:04.1f}s)")
        if wall:
            until += first.time
    g = replay(path, until, ontology=resolve_ontology(args, path))
    if not args.output:
        sys.stdout.write(draw.to_text(g))
        return 0
    out = Path(args.output)
    if out.suffix.lower() in (".yaml", ".yml", ".json"):
        save_snapshot(g, out)
    else:
        try:
            draw.draw(g, out, title=f"{path.name} at {args.at or 'the end'}")
        except ValueError as e:
            raise UsageError(str(e)) from e
    print(f"wrote {out} ({len(g.nodes)} nodes, {len(g.edges)} edges)")
    return 0
