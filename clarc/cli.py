"""The ``clarc`` command line: one subcommand per mode.

Each subcommand lives in ``clarc.commands.<name>`` with
``add_arguments(parser)`` and ``run(args) -> int``. Exit codes: 0 success,
1 the command ran and found problems, 2 usage or input error. Errors are
one line (``clarc CMD: file:line:col: message`` and a hint), never a
traceback; an unexpected exception (a bug) is reported the same way, and
``CLARC_DEBUG=1`` lets it through with its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from typing import Sequence

from clarc import __version__
from clarc.dsr.errors import excerpt
from clarc.errors import ClarcError
from hal.base import HALError

# name -> (module, one-line help). Modules are imported when the parser is built.
COMMANDS: dict[str, tuple[str, str]] = {
    "run": ("clarc.commands.run", "run a CGA session end to end (default: Barthel, simulated patient)"),
    "plan": ("clarc.commands.plan", "lift a snapshot and plan the rest of the test with clingo"),
    "replay": ("clarc.commands.replay", "rebuild the DSR of a session from its journal, at any instant"),
    "show": ("clarc.commands.show", "draw or print a DSR snapshot"),
    "explain": ("clarc.commands.explain", "show rules' matches on a snapshot, and why not"),
    "lint": ("clarc.commands.lint", "check grammars, the ontology, snapshots and rule tests"),
    "test": ("clarc.commands.test", "run rule tests (*.test.yaml) against snapshots"),
    "agent": ("clarc.commands.agent", "run one declared agent against a running session (clarc run --distributed)"),
    "dsr": ("clarc.commands.dsr", "watch or save the DSR of a running session (clarc run --share)"),
    "sessions": ("clarc.commands.sessions", "list, show, compare and review stored sessions (the CGAmed store)"),
    "clinicians": ("clarc.commands.clinicians", "add, list and disable the clinicians who use the console"),
    "serve": ("clarc.commands.serve", "the clinician's console in a browser (and the patient's web tablet)"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="clarc", description="CLARC: a production system for cognitive robots (CORTEX).")
    parser.add_argument("--version", action="version", version=f"clarc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_) in COMMANDS.items():
        mod = importlib.import_module(module)
        p = sub.add_parser(name, help=help_, description=(mod.__doc__ or help_).strip(),
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse exits on --help (0) and on usage errors (2)
        return int(e.code or 0)
    if not getattr(args, "_run", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args._run(args))
    except ClarcError as e:
        print(f"clarc {args.command}: {e}", file=sys.stderr)
        return 2
    except HALError as e:  # a profile or device the HAL refused (hal does not know clarc's errors)
        print(f"clarc {args.command}: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (clarc sessions show | head): nothing more to say
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so the interpreter's final flush does not complain
        return 0
    except Exception as e:  # a bug: still one line for the user, the traceback on request
        if os.environ.get("CLARC_DEBUG"):
            raise
        print(f"clarc {args.command}: internal error: {type(e).__name__}: {excerpt(str(e))[1:-1]}\n"
              "  hint: this is a bug in clarc; please report it with the command line "
              "(CLARC_DEBUG=1 shows the traceback)", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
