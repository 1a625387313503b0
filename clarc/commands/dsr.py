"""Look at the DSR of a running session from another process.

  clarc dsr watch --session KEY --connect tcp/127.0.0.1:7447     # every change set, as JSON Lines
  clarc dsr watch --session KEY --connect ... --format text      # ... as clarc run --watch changes prints them
  clarc dsr snapshot --session KEY --connect ... -o dsr.yaml     # the live graph, as a snapshot

The session shares its DSR with ``clarc run --share KEY --listen ENDPOINT``.
A watcher joins whenever it likes: it gets the graph as it is (the first
line is its whole content, as inserts), then every change set as the
session commits it; it ends when the session's process does and its last
change sets are in (or after ``--seconds``, or on Ctrl-C).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import threading
import time

from clarc.commands.common import add_ontology_arguments
from clarc.dsr.ontology import Ontology
from clarc.resources import load_resources
from clarc.dist.replica import Replica
from clarc.dist.share import follow
from clarc.dsr.changes import ChangeSet
from clarc.dsr.journal import content_ops
from clarc.dsr.snapshot import save_snapshot
from clarc.errors import UsageError
from clarc.session.trace_format import change_line, stamp

END_DRAIN_QUIET = 0.5  # seconds without a change set after the session ended: all is in
END_DRAIN_MAX = 5.0


def add_arguments(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--session", required=True, metavar="KEY", help="the session key (clarc run --share KEY)")
    common.add_argument("--connect", action="append", metavar="ENDPOINT", default=[],
                        help="where the session listens (e.g. tcp/127.0.0.1:7447); repeatable")
    common.add_argument("--timeout", type=float, default=5.0, help="seconds to wait for the session (default 5)")
    add_ontology_arguments(common)
    watch = sub.add_parser("watch", parents=[common],
                           help="print every change set (JSON Lines, or --format text)")
    watch.add_argument("--seconds", type=float, default=None, help="stop after this long")
    watch.add_argument("--format", choices=("json", "text"), default="json",
                       help="json: one change set per line, as the journal keeps it (default); text: "
                       "one line each, with old and new values, as clarc run --watch changes prints")
    snap = sub.add_parser("snapshot", parents=[common], help="save the live graph as a snapshot")
    snap.add_argument("-o", "--output", required=True, metavar="FILE", help=".yaml or .json")


def run(args: argparse.Namespace) -> int:
    if not args.connect:
        raise UsageError("give --connect ENDPOINT: where the session listens (clarc run --share KEY --listen ...)")
    # The session's own ontology unless told otherwise: the replica checks what it is sent.
    ontology = None if args.no_ontology else Ontology.load(args.ontology or load_resources().ontology)
    replica, transport, ended = follow(args.session, args.connect, ontology, timeout=args.timeout,
                                       on_problem=lambda m: print(f"clarc dsr: {m}", file=sys.stderr))
    try:
        if args.action == "snapshot":
            g = replica.graph
            try:
                with replica.lock:  # the transport's thread applies change sets
                    save_snapshot(g, args.output)
            except OSError as e:
                raise UsageError(f"cannot write {args.output}: {e.strerror or e}") from e
            print(f"wrote {args.output} ({len(g.nodes)} nodes, {len(g.edges)} edges)", file=sys.stderr)
            return 0
        return _watch(replica, ended, args.seconds, args.format)
    finally:
        replica.close()
        transport.close()


def _watch(replica: Replica, ended: threading.Event, seconds: float | None, fmt: str = "json") -> int:
    g = replica.graph

    shown = [0]
    gone = threading.Event()  # stdout was closed (clarc dsr watch ... | head): end quietly

    def show(cs: ChangeSet, first: bool = False) -> None:
        if gone.is_set():
            return
        if fmt == "json":
            line = json.dumps(cs.to_dict(), ensure_ascii=False)
        elif first:
            line = f"{stamp(cs.time)} GRAPH {len(g.nodes)} nodes, {len(g.edges)} edges (as it is now)"
        else:
            line = f"{stamp(cs.time)} {change_line(cs)}"
        try:
            sys.stdout.write(line + "\n")
            sys.stdout.flush()
        except (OSError, ValueError):  # on the transport's thread: never into the replica
            gone.set()
            return
        shown[0] += 1
    # What the graph holds now, then every change set from here on (the
    # replica applies them on the transport's thread, one transaction each).
    with replica.lock:  # no change set lands between the two
        show(ChangeSet(agent=g.agent, lamport=g.lamport, time=float(g.clock()), seq=g.seq,
                       ops=tuple(content_ops(g))), first=True)
        g.subscribe(show)
    deadline = None if seconds is None else time.monotonic() + seconds
    while not ended.is_set() and not gone.is_set():
        if deadline is not None and time.monotonic() >= deadline:
            return 0
        ended.wait(0.1)
    if gone.is_set():
        return _reader_left()
    # The session's process is gone, but its last change sets (its agents',
    # when it ran them as processes) may still be on the way or queued here:
    # the news of its end travels on another path. Print on until they stop.
    stop = time.monotonic() + END_DRAIN_MAX
    while time.monotonic() < stop and (deadline is None or time.monotonic() < deadline):
        before = shown[0]
        time.sleep(END_DRAIN_QUIET)
        if shown[0] == before:
            break
    return _reader_left() if gone.is_set() else 0


def _reader_left() -> int:
    """The reader went away: nothing more to say, and no complaint at exit."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())  # so the interpreter's final flush does not complain
    return 0
