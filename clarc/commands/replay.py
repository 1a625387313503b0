"""Rebuild the DSR of a past session from its journal, at any instant.

Without -o the graph is printed, every node and edge with its attributes;
-o writes a snapshot (.yaml, .json) or a picture (.png, .svg, .pdf, .dot)
that fits a screen. --at is the session's time (seconds, or a duration such
as 4m30s): virtual-time journals count from 0, wall-clock ones from their
first change set; without --at, the end of the session. --only TYPE,LABEL,
--attrs and --full are as for ``clarc show``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from clarc.commands.common import add_ontology_arguments, resolve_ontology
from clarc.commands.show import add_view_arguments, check_view_arguments, selected, write_picture
from clarc.dsr import DSRGraph, dumps_yaml, listing, read_journal, replay
from clarc.dsr.errors import JournalError
from clarc.dsr.snapshot_codec import dumps_json
from clarc.errors import UsageError
from clarc.files import check_writable, write_atomic
from clarc.grammar.durations import parse_duration


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("journal", help="a session's journal.jsonl")
    p.add_argument("--at", metavar="TIME", help="the instant (seconds or 4m30s; default: the end)")
    p.add_argument("-o", "--output", metavar="FILE", help=".yaml/.json snapshot or .png/.svg/.pdf/.dot")
    add_view_arguments(p)
    add_ontology_arguments(p)


SNAPSHOTS = (".yaml", ".yml", ".json")
PICTURES = (".png", ".svg", ".pdf", ".dot", ".gv")


def run(args: argparse.Namespace) -> int:
    path = Path(args.journal)
    if not path.is_file():
        raise UsageError(f"no such journal: {args.journal}")
    suffix = Path(args.output).suffix.lower() if args.output else ""
    if args.output and suffix not in SNAPSHOTS + PICTURES:
        raise UsageError(f"-o {args.output}: write a snapshot (.yaml, .json) or a picture (.png, .svg, .pdf, .dot)")
    check_view_arguments(args, suffix in PICTURES)
    if args.output:  # a folder, a socket, a missing folder: said before the replay
        check_writable(args.output)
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
    g = selected(replay(path, until, ontology=resolve_ontology(args, path)), args)
    if not args.output:
        sys.stdout.write(listing.to_listing(g, full=args.full))
        return 0
    title = f"{path.name} at {args.at or 'the end'}" + (f", only {args.only}" if args.only else "")
    if suffix in PICTURES:
        write_picture(g, args.output, title, args.attrs)
        return 0
    _write_snapshot(g, Path(args.output))
    print(f"wrote {args.output} ({len(g.nodes)} nodes, {len(g.edges)} edges"
          + (f"; only {args.only}" if args.only else "") + ")")
    return 0


def _write_snapshot(g: DSRGraph, out: Path) -> None:
    """The snapshot, whole or not at all (a link's target; a device or a FIFO written into)."""
    write_atomic(out, dumps_json(g) if out.suffix.lower() == ".json" else dumps_yaml(g))
