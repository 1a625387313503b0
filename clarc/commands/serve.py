"""The clinician's console in a browser: today's patients and tests, start a test,
follow it live, review and sign off results, compare administrations, the DSR
through time, and the patient's tablet at /tablet/ROOM.

  clarc clinicians add C01 --name "Dr. Vega"      (an account first)
  clarc serve                                      then open http://127.0.0.1:8000/

It listens on 127.0.0.1 unless --host says otherwise; sessions started from
it write their outputs under --runs (default runs/console).
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from clarc.errors import UsageError


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--db", default="clarc.db", metavar="PATH", help="the CGAmed store (default clarc.db)")
    p.add_argument("--host", default="127.0.0.1", help="the address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8000, help="the port (default 8000; 0: any free one)")
    p.add_argument("--runs", default="runs/console", metavar="DIR",
                   help="where the sessions started from the console write their outputs")


def run(args: argparse.Namespace) -> int:
    import uvicorn

    from clarc.session.store import Store
    from clarc.web.app import create_app

    if not 0 <= args.port < 65536:
        raise UsageError(f"--port {args.port}: a port is 0 to 65535")
    db = Path(args.db)
    if not db.parent.is_dir():
        raise UsageError(f"--db {args.db}: no folder {db.parent} (a typo? give the store's file)")
    if not db.exists():
        print(f"a new, empty CGAmed store at {db} (add clinicians with: clarc clinicians add ID --name NAME "
              f"--db {db})", file=sys.stderr)
    with Store(db):  # a store that cannot be opened is refused now, with its reason
        pass
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(message)s")
    # Requests must name this server (a page of another site resolving to it is refused);
    # on every address, any name.
    hosts = ("*",) if args.host in ("0.0.0.0", "::") else (args.host, "127.0.0.1", "localhost")
    app = create_app(db, runs=Path(args.runs), hosts=hosts)
    config = uvicorn.Config(app, host=args.host, port=args.port, log_level="warning", access_log=False)
    server = uvicorn.Server(config)
    _announce(server, args.host)
    server.run()
    return 0


def _announce(server: object, host: str) -> None:
    """Print the address once the server listens (the port may have been 0: any free one)."""
    import uvicorn

    started = uvicorn.Server.startup

    async def startup(self: uvicorn.Server, sockets: object = None) -> None:
        await started(self, sockets)  # type: ignore[arg-type]
        for s in (self.servers or []):
            for sock in s.sockets:
                port = sock.getsockname()[1]
                print(f"clarc console on http://{host}:{port}/ (Ctrl-C stops it)", file=sys.stderr, flush=True)
    server.startup = startup.__get__(server)  # type: ignore[attr-defined]
