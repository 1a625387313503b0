"""Run a CGA session end to end: the robot, PELEA and a simulated patient.

With no arguments: the Barthel index with the default simulated patient,
in virtual time (a 15-minute session in seconds), with espeak-ng's voice
when it is installed. Writes results.json, journal.jsonl, transcript.txt,
report.html (and the audio) in --out, and stores the results in --db.

  clarc run                                  # Barthel, the default patient
  clarc run --scenario scenarios/leaves_then_returns.yaml --lang es
  clarc run mmse --scenario mmse_cooperative
  clarc run get_up_and_go --scenario get_up_and_go   # the timed walking test
  clarc run --resume runs/session            # continue an interrupted session
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from datetime import datetime
from pathlib import Path
from typing import Any

from clarc.dist.transport import check_chunk
from clarc.errors import UsageError


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("protocol", nargs="?", help="protocol name (barthel, mmse, get_up_and_go) or file; "
                   "default: the scenario's, or barthel")
    p.add_argument("--scenario", help="scenario file (or a name in scenarios/); "
                   "default: a patient who answers every question by voice (--seed picks the options)")
    p.add_argument("--lang", choices=("en", "es", "fr"), help="language (default: the scenario's, or en)")
    p.add_argument("--out", help="output directory (default: runs/<time>-<scenario>)")
    p.add_argument("--db", help="the CGAmed store, SQLite (default: ./clarc.db; on --resume, the "
                   "session's own); "
                   "'none' stores nothing")
    p.add_argument("--hal", default="sim", help="HAL profile: sim (default), desktop, or a file")
    p.add_argument("--realtime", action="store_true", help="run on the wall clock instead of virtual time")
    p.add_argument("--seed", type=int, default=1, help="seed of the simulated patient's choices (default 1)")
    p.add_argument("--resume", metavar="DIR", help="continue the interrupted session in DIR")
    p.add_argument("--speed", type=_positive, help="virtual time at most N times real time (to watch a session)")
    p.add_argument("--max-minutes", type=_positive, default=60.0,
                   help="cut the session after this long (default 60)")
    p.add_argument("--agent", action="append", metavar="FILE.yaml", default=[],
                   help="add a grammar-only agent for this run (its grammar's agent: is its name; "
                   "repeatable)")
    p.add_argument("--share", metavar="KEY", help="publish the DSR as session KEY, for clarc dsr watch/snapshot")
    p.add_argument("--listen", action="append", metavar="ENDPOINT", default=[],
                   help="with --share: where observers connect (default tcp/127.0.0.1:<free port>, "
                   "printed); e.g. tcp/0.0.0.0:7447 to be reachable from other machines")
    p.add_argument("--distributed", action="store_true",
                   help="every agent in its own process (clarc agent NAME ...), the DSR replicated "
                   "over Zenoh; with --share KEY, under that session key")
    p.add_argument("--remote", action="append", metavar="AGENT", default=[],
                   help="with --distributed: do not start AGENT's process, wait for it to join "
                   "(clarc agent AGENT ... on this or another machine); repeatable")
    p.add_argument("--quiet", action="store_true", help="no live view, only the summary")
    p.add_argument("--json", action="store_true", help="print results.json instead of the summary")


def _positive(text: str) -> float:
    """A finite number > 0 (argparse's ``float`` takes ``nan``, ``inf`` and ``-1``)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text[:30]!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a number > 0, not {text[:30]!r}")
    return value


def run(args: argparse.Namespace) -> int:
    from clarc.resources import load_resources
    from clarc.session.engine import SessionConfig, SessionEngine
    from clarc.session.scenario import load_scenario

    res = load_resources()
    scenario = load_scenario(args.scenario, res.folders("scenarios")) if args.scenario else None
    if args.resume and (args.scenario or args.protocol or args.agent):
        raise UsageError("--resume continues a session as it was started: give only --resume DIR")
    if args.share is not None:
        try:
            check_chunk(args.share, "--share: the session key")
        except ValueError as e:
            raise UsageError(str(e)) from None
    for f in args.agent:
        if not Path(f).is_file():
            raise UsageError(f"--agent {f}: no such file (give the grammar of the agent to add)")
    out = Path(args.resume or args.out or _default_out(scenario.name if scenario else "default-patient"))
    db = None if args.db == "none" else Path(args.db or "clarc.db")
    live = None if (args.quiet or args.json) else _LiveView()
    config = SessionConfig(protocol=args.protocol, scenario=scenario, lang=args.lang, out=out, db=db,
                           hal=args.hal, realtime=args.realtime, seed=args.seed,
                           max_duration=args.max_minutes * 60.0, speed=args.speed,
                           progress=live.update if live else None,
                           resources=None if args.resume else res,
                           agents=tuple(Path(f).resolve() for f in args.agent),
                           share=args.share, listen=tuple(args.listen),
                           distributed=args.distributed or bool(args.remote), remote=tuple(args.remote),
                           announce=lambda text: print(text, file=sys.stderr, flush=True))
    if args.listen and not (args.share or args.distributed):
        raise UsageError("--listen goes with --share KEY or --distributed (where observers and agents connect)")
    if args.resume:
        config.db = db if args.db else None  # by default the journal says which store
    engine = SessionEngine(config)
    if args.resume:
        engine.scenario = _resumed_scenario(out)
    try:
        if live:
            live.start()
        outcome = engine.resume() if args.resume else engine.run()
    finally:
        if live:
            live.stop()
    if args.json:
        import json
        print(json.dumps(outcome.results, indent=2, ensure_ascii=False))
    else:
        _summary(outcome)
    return 0 if outcome.results.get("status") == "done" else 1


def _default_out(name: str) -> str:
    """``runs/<time>-<name>``: the name (a scenario's, written by anyone) made a
    safe file name, so that it can never climb out of ``runs/``."""
    return f"runs/{datetime.now().strftime('%Y%m%d-%H%M%S')}-{safe_name(name)}"


def safe_name(name: str, limit: int = 60) -> str:
    """``name`` as one path component: letters, digits, ``.``, ``_`` and ``-``
    (anything else becomes ``-``), no leading dot, at most ``limit`` characters.

    >>> safe_name("../../../../elsewhere/ESCAPED")
    'elsewhere-ESCAPED'
    """
    out = re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-.")
    out = re.sub(r"\.{2,}", ".", out)[:limit].strip("-.")
    return out or "session"


def _resumed_scenario(out: Path) -> Any:
    from clarc.session.resume import header
    from clarc.session.scenario import default_scenario, load_scenario
    rec = header(out)  # checked: a hand-edited journal is refused with its line
    src = rec.get("scenario_file")
    if src and src != "<default>":
        return load_scenario(src)
    return default_scenario(rec["protocol"], rec["lang"])


def _summary(outcome: Any) -> None:
    r = outcome.results
    print(f"{r['protocol']} for patient {r['patient']} ({r['lang']}): {r['status']}"
          + (f" ({r['reason']})" if r.get("reason") else ""))
    for item, v in r["items"].items():
        score = "-" if v["score"] is None else v["score"]
        said = f"  heard {v['heard']!r}" if "heard" in v else ""  # an open question: the words
        print(f"  {item:<12} {v['status']:<9} option {v['option'] if v['option'] is not None else '-':<2} "
              f"score {score:<3} by {v['by'] or '-':<6} tries {v['tries']}{said}")
    if r.get("walk_s") is not None:
        print(f"walk: {r['walk_s']} s" + (f" ({r['band']})" if r.get("band") else ""))
    else:
        print(f"total {r['total']}/{r['max_total']}" + (f" ({r['band']})" if r.get("band") else "")
              + f"; answered {r['answered']}, skipped {r['skipped']}, patient lost {r['patient_lost']}x, "
              f"clinician called: {'yes' if r['clinician_called'] else 'no'}")
        if r.get("band_note"):
            print(r["band_note"])
    for call in r.get("clinician_calls") or []:
        print(f"clinician called at {call['time']:.0f} s by {call['agent']}: {call['reason']}")
    print(f"session {r['duration_s'] / 60:.1f} min of robot time in {outcome.wall_s:.1f} s"
          + (f"; stored as session {outcome.session_id}" if outcome.session_id else ""))
    print(f"outputs in {outcome.out}/: results.json journal.jsonl transcript.txt report.html")
    for note in outcome.notes:
        print(f"note: {note}", file=sys.stderr)


class _LiveView:
    """The live progress view (rich): item, what the robot says, the patient, session time."""

    def __init__(self) -> None:
        from rich.console import Console
        self.console = Console(stderr=True)
        self.live: Any = None
        self.last: dict[str, Any] = {}

    def start(self) -> None:
        if not self.console.is_terminal:
            return
        from rich.live import Live
        self.live = Live(self._render(), console=self.console, refresh_per_second=8, transient=False)
        self.live.start()

    def update(self, state: dict[str, Any]) -> None:
        self.last = state
        if self.live is not None:
            self.live.update(self._render())

    def stop(self) -> None:
        if self.live is not None:
            self.live.update(self._render())
            self.live.stop()

    def _render(self) -> Any:
        from rich.table import Table
        s = self.last
        t = Table.grid(padding=(0, 2))
        t.add_column(style="bold")
        t.add_column()
        minutes, seconds = divmod(float(s.get("time", 0.0)), 60)
        t.add_row("session", f"{int(minutes):02d}:{seconds:04.1f}  ({s.get('done', 0)}/{s.get('items', 0)} items)")
        t.add_row("item", str(s.get("item") or "-"))
        t.add_row("robot", ("says: " if s.get("speaking") else "said: ") + str(s.get("saying") or ""))
        t.add_row("patient", str(s.get("patient", "")) + ("  (answering)" if s.get("waiting") else ""))
        t.add_row("plan", f"{s.get('plan', '')}  replans: {s.get('replans', 0)}  [{s.get('status', '')}]")
        return t
