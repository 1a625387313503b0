"""Run one declared agent in this process, against a running session's DSR.

  clarc agent speech --session KEY --connect tcp/127.0.0.1:7447
  clarc agent fall_watch --session KEY --connect tcp/robot.local:7447 --listen tcp/0.0.0.0:0

The session is started with ``clarc run --distributed`` (which starts every
agent this way itself, on this machine); an agent run by hand, on this
machine or another, joins it. The agent is any of the session's declared
agents: CLARC's eight, an installed package's, the project's, a run's
``--agent`` file. It gets the session's settings from the session, opens
the devices it needs from the session's HAL profile, joins the DSR from its
snapshot, and serves until the session ends (exit 0) or its process is gone
(exit 1).
"""

from __future__ import annotations

import argparse
import logging
import sys

from clarc.dist.node import run_agent
from clarc.dist.transport import check_chunk
from clarc.errors import UsageError


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("name", help="the agent (a declared agent's name: speech, pelea, ...)")
    p.add_argument("--session", required=True, metavar="KEY", help="the session key")
    p.add_argument("--connect", action="append", metavar="ENDPOINT", default=[],
                   help="where the session listens (e.g. tcp/127.0.0.1:7447); repeatable")
    p.add_argument("--listen", action="append", metavar="ENDPOINT", default=None,
                   help="where the other agents reach this one (default tcp/127.0.0.1:<free port>)")
    p.add_argument("--timeout", type=float, default=10.0, help="seconds to wait for the session (default 10)")


def run(args: argparse.Namespace) -> int:
    if not args.connect:
        raise UsageError("give --connect ENDPOINT: where the session listens (clarc run --distributed "
                         "prints it)")
    for what, value in (("the agent", args.name), ("--session", args.session)):
        try:
            check_chunk(value, what)
        except ValueError as e:
            raise UsageError(str(e)) from None
    logging.basicConfig(stream=sys.stderr, level=logging.WARNING,
                        format=f"clarc agent {args.name}: %(message)s")
    return run_agent(args.name, args.session, args.connect, args.listen, wait=args.timeout)
