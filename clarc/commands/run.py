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
  clarc run --watch rules,changes            # trace each firing and change set as it happens
  clarc run --watch all --watch-rule 'speech.*' | less   # ... of the speech agent's rules only
"""

from __future__ import annotations

import argparse
import math
import os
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
    p.add_argument("--watch", action="append", metavar="KINDS", default=[],
                   help="trace the session as it runs, one line per event, on stdout (stderr with "
                   "--json); KINDS: rules, activations, changes, plan or all, a comma list or "
                   "repeated; implies no live view")
    p.add_argument("--watch-rule", action="append", metavar="NAME", default=[],
                   help="trace only this rule's firings, activations and change sets (agent.rule or "
                   "rule, wildcards allowed: 'speech.*'); repeatable; alone, it watches rules")
    p.add_argument("--watch-file", metavar="FILE", help="write the trace to FILE instead")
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
    if args.listen and not (args.share or args.distributed):
        raise UsageError("--listen goes with --share KEY or --distributed (where observers and agents connect)")
    out = Path(args.resume or args.out or _default_out(scenario.name if scenario else "default-patient"))
    tracer = _tracer(args, res, out)  # the last check: it opens --watch-file
    try:
        return _session(args, res, scenario, out, tracer)
    finally:
        if tracer is not None and tracer.out not in (sys.stdout, sys.stderr):
            tracer.out.close()


def _session(args: argparse.Namespace, res: Any, scenario: Any, out: Path, tracer: Any) -> int:
    from clarc.session.engine import SessionConfig, SessionEngine
    from clarc.session.trace import TraceClosed

    db = None if args.db == "none" else Path(args.db or "clarc.db")
    live = None if (args.quiet or args.json or tracer) else _LiveView()  # a trace is the live view
    config = SessionConfig(protocol=args.protocol, scenario=scenario, lang=args.lang, out=out, db=db,
                           hal=args.hal, realtime=args.realtime, seed=args.seed,
                           max_duration=args.max_minutes * 60.0, speed=args.speed,
                           progress=live.update if live else None,
                           resources=None if args.resume else res,
                           agents=tuple(Path(f).resolve() for f in args.agent),
                           share=args.share, listen=tuple(args.listen),
                           distributed=args.distributed or bool(args.remote), remote=tuple(args.remote),
                           announce=lambda text: print(text, file=sys.stderr, flush=True), trace=tracer)
    if args.resume:
        config.db = db if args.db else None  # by default the journal says which store
    engine = SessionEngine(config)
    if args.resume:
        engine.scenario = _resumed_scenario(out)
    try:
        if live:
            live.start()
        outcome = engine.resume() if args.resume else engine.run()
    except TraceClosed:
        return _reader_left(tracer, out)
    finally:
        if live:
            live.stop()
    if args.json:
        import json
        print(json.dumps(outcome.results, indent=2, ensure_ascii=False))
    else:
        _summary(outcome)
    return 0 if outcome.results.get("status") == "done" else 1


def _tracer(args: argparse.Namespace, res: Any, out: Path) -> Any:
    """The ``--watch`` tracer (None without one), every option checked before the session starts."""
    import clarc.session.trace as trace
    kinds = trace.parse_kinds(args.watch)
    if args.watch_rule and not kinds:
        kinds = frozenset({"rules"})
    if not kinds:
        if args.watch_file:
            raise UsageError("--watch-file FILE is where --watch writes: give --watch KINDS too")
        return None
    if args.watch_rule:
        rules = trace.RuleFilter(tuple(args.watch_rule))
        rules.check(a.grammar for a in _session_agents(args, res, out))
    if args.distributed or args.remote:
        if "activations" in kinds:
            print("clarc run: note: --watch activations: each agent's agenda is in its own process in a "
                  "distributed run: activations are not traced (rules, changes and plan are)", file=sys.stderr)
        if args.watch_rule and "changes" in kinds:
            print("clarc run: note: --watch-rule: in a distributed run a change set cannot be tied to "
                  "the rule that made it: every change set is traced", file=sys.stderr)
    stream: Any = sys.stderr if args.json else sys.stdout  # with --json, stdout is the results
    if stream is None and not args.watch_file:  # started with it closed (>&-)
        raise UsageError(f"--watch: {'stderr' if args.json else 'stdout'} is closed: nothing to write the "
                         "trace to; give --watch-file FILE")
    if args.watch_file:
        try:  # the trace holds what the patient said: the owner's only, like the session's files
            fd = os.open(args.watch_file, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
            stream = os.fdopen(fd, "w", encoding="utf-8")
        except OSError as e:
            raise UsageError(f"--watch-file {args.watch_file}: cannot write it: {e.strerror or e}") from e
    return trace.Tracer(kinds, stream, args.watch_rule)


def _session_agents(args: argparse.Namespace, res: Any, out: Path) -> list[Any]:
    """The agents the session will run (their grammars), as the session engine resolves them."""
    from clarc.agents.declared import declared, resolve
    from clarc.resources import load_resources
    extra = list(args.agent)
    if args.resume:
        from clarc.session.resume import header
        head = header(out)
        extra = list(head.get("agents") or [])
        if head.get("project"):
            res = load_resources(Path(head["project"]).parent)
    start = res.project.parent if res.project else Path.cwd()
    return resolve(declared(start, extra=extra), res.folders("grammars"))


def _reader_left(tracer: Any, out: Path) -> int:
    """The reader of the trace went away (``| head``): the session was stopped and is
    resumable; stdout is gone, so one line on stderr, and no error."""
    if tracer.out is sys.stdout:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so the interpreter's final flush does not complain
    try:
        print(f"clarc run: {tracer.closed}; the session is stopped after {tracer.lines} lines of trace, "
              f"interrupted: continue it with clarc run --resume {out}", file=sys.stderr)
    except OSError:
        pass
    return 0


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
