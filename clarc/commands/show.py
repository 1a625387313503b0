"""Print a DSR snapshot with every attribute, or draw it (PNG, SVG, PDF or Graphviz DOT).

Without -o: the RT tree, then each node with its attributes and each edge
with its own, aligned (numbers to 3 significant digits, long text cut unless
--full). With -o: a picture that fits a screen (families of like nodes drawn
as one box when it would be too dense; the caption says what); --attrs puts
the attributes in the boxes. --only TYPE,LABEL keeps those node types and
edge labels.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from clarc.commands.common import add_ontology_arguments, read_snapshot
from clarc.dsr import DSRGraph, draw, listing
from clarc.errors import UsageError


def add_view_arguments(p: argparse.ArgumentParser) -> None:
    """--only, --attrs and --full: shared with ``clarc replay``."""
    p.add_argument("--only", metavar="TYPE,LABEL",
                   help="keep the nodes of these types and the edges of these labels with the nodes at "
                        "their ends (comma-separated); with no label named, every edge between kept nodes. "
                        "E.g. --only person,test,item or --only RT")
    p.add_argument("--attrs", action="store_true",
                   help="with -o: draw each node's attributes in its box (and single edges' on their label)")
    p.add_argument("--full", action="store_true",
                   help="without -o: print long attribute values whole (default: cut at 60 characters)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("snapshot", help="snapshot file (.yaml or .json)")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="write a picture: .png, .svg, .pdf or .dot")
    p.add_argument("--title", default=None, help="title of the figure (default: the file name)")
    add_view_arguments(p)
    add_ontology_arguments(p)


def check_view_arguments(args: argparse.Namespace, picture: bool) -> None:
    """--attrs is for pictures, --full for the listing: said, not silently ignored."""
    if args.attrs and not picture:
        raise UsageError("--attrs draws attributes on a picture (-o FILE.png, .svg, .pdf or .dot); "
                         "the text listing and a snapshot always have them")
    if args.full and args.output:
        raise UsageError("--full is for the text listing (without -o); a picture shows attributes with --attrs")


def selected(g: DSRGraph, args: argparse.Namespace) -> DSRGraph:
    """The part of ``g`` that --only keeps (all of it without --only)."""
    if args.only is None:
        return g
    try:
        return listing.select(g, listing.parse_only(g, args.only))
    except ValueError as e:
        raise UsageError(str(e)) from e


def write_picture(g: DSRGraph, out: str, title: str, attrs: bool) -> None:
    """Draw ``g`` to ``out`` and say what was written (its size, what was grouped or left out)."""
    try:
        lay = draw.draw(g, out, title=title, attrs=attrs)
    except ValueError as e:
        raise UsageError(str(e)) from e
    except OSError as e:
        raise UsageError(f"cannot write {out}: {e.strerror or e}") from e
    size = f"; {round(lay.width * draw.DPI)}x{round(lay.height * draw.DPI)} px" if lay else ""
    print(f"wrote {out} ({len(g.nodes)} nodes, {len(g.edges)} edges{size})")
    for note in (lay.notes[1:] if lay else []):
        print(f"  {note}")


def run(args: argparse.Namespace) -> int:
    picture = bool(args.output)
    if picture and Path(args.output).suffix.lower() not in (".png", ".svg", ".pdf", ".dot", ".gv"):
        raise UsageError(f"cannot draw to {Path(args.output).name!r}: use .png, .svg, .pdf or .dot")
    check_view_arguments(args, picture)
    g = selected(read_snapshot(args, args.snapshot), args)
    if not picture:
        sys.stdout.write(listing.to_listing(g, full=args.full))
        return 0
    write_picture(g, args.output, args.title if args.title is not None else args.snapshot, args.attrs)
    return 0
