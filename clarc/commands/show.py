"""Draw a DSR snapshot (PNG, SVG, PDF or Graphviz DOT), or print it as text.

Symbolic edges are drawn as labelled arrows, RT edges as grey dashed arrows
with their translation, nodes coloured by type. Without -o the graph is
printed to the terminal.
"""

from __future__ import annotations

import argparse
import sys

from clarc.commands.common import add_ontology_arguments, read_snapshot
from clarc.dsr import draw
from clarc.errors import UsageError


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("snapshot", help="snapshot file (.yaml or .json)")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="write a picture: .png, .svg, .pdf or .dot")
    p.add_argument("--title", default=None, help="title of the figure (default: the file name)")
    add_ontology_arguments(p)


def run(args: argparse.Namespace) -> int:
    g = read_snapshot(args, args.snapshot)
    if not args.output:
        sys.stdout.write(draw.to_text(g))
        return 0
    try:
        draw.draw(g, args.output, title=args.title if args.title is not None else args.snapshot)
    except ValueError as e:
        raise UsageError(str(e)) from e
    except OSError as e:
        raise UsageError(f"cannot write {args.output}: {e.strerror or e}") from e
    print(f"wrote {args.output} ({len(g.nodes)} nodes, {len(g.edges)} edges)")
    return 0
