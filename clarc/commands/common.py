"""Helpers shared by subcommands: finding the ontology, reading snapshots."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from clarc.dsr import DSRGraph, Ontology, load_snapshot
from clarc.errors import UsageError
from clarc.resources import project_ontology


def add_ontology_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--ontology", metavar="FILE",
                   help="check against this ontology (default: [tool.clarc] ontology of the "
                        "nearest pyproject.toml above the file)")
    g.add_argument("--no-ontology", action="store_true", help="run generic: no ontology checks")


def resolve_ontology(args: argparse.Namespace, near: str | Path) -> Ontology | None:
    """The ontology for a file, as configured; tells once on stderr when there is none."""
    if getattr(args, "no_ontology", False):
        return None
    if getattr(args, "ontology", None):
        if not Path(args.ontology).is_file():
            raise UsageError(f"ontology file not found: {args.ontology}")
        return Ontology.load(args.ontology)
    found = project_ontology(near)
    if found is None:
        print(f"note: no [tool.clarc] ontology configured above {near}: ontology checks are off",
              file=sys.stderr)
        return None
    if not found.is_file():
        raise UsageError(f"the configured ontology {found} does not exist")
    return Ontology.load(found)


def read_snapshot(args: argparse.Namespace, path: str) -> DSRGraph:
    if not Path(path).exists():
        raise UsageError(f"no such file: {path}")
    return load_snapshot(path, ontology=resolve_ontology(args, path))
