"""Show each rule's matches on a snapshot, and for rules that do not match, why not.

For a rule that does not match, every element of its pattern is listed with
how many partial matches reached it and got through; the first that none
got through is why not, with what it saw instead (the guard's values, the
edges that exist instead, the attribute that differs, the element a negation
found). With --watch JOURNAL, the journal of a session is
replayed and every change of the rules' matches is printed as JSON Lines,
stamped with the journal's time; a ``for:`` rule's lines say when its match
is due (``due``) and, when it vanished, how long it held (``held``,
``remaining``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from clarc.commands.common import add_ontology_arguments, read_snapshot, resolve_ontology
from clarc.dsr import DSRGraph, Ontology, values
from clarc.dsr.changes import ChangeSet
from clarc.dsr.errors import DSRError, JournalError, excerpt
from clarc.dsr.journal import read_journal_lines
from clarc.errors import UsageError
from clarc.grammar.loader import load_grammar
from clarc.grammar.model import Rule
from clarc.resources import project_ontology
from clarc.rete.matcher import APPEARED, DISAPPEARED, Matcher
from clarc.testing.explain import explain


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("grammar", help="grammar file")
    p.add_argument("snapshot", nargs="?", help="snapshot file (not with --watch)")
    p.add_argument("--rule", action="append", metavar="NAME", help="only this rule (repeatable)")
    p.add_argument("--watch", metavar="JOURNAL", help="replay a session journal; print match changes")
    add_ontology_arguments(p)


def _rules(args: argparse.Namespace) -> list[Rule]:
    if not Path(args.grammar).is_file():
        raise UsageError(f"no such file: {args.grammar}")
    g = load_grammar(args.grammar)
    rules = list(g.rules)
    if args.rule:
        names = {r.name for r in rules}
        for n in args.rule:
            if n not in names:
                raise UsageError(f"no rule {n!r} in {args.grammar} (rules: {', '.join(sorted(names))})")
        rules = [r for r in rules if r.name in args.rule]
    return rules


def _plain(bindings: dict[str, Any]) -> dict[str, Any]:
    return {k: values.to_plain(v) for k, v in bindings.items()}


def run(args: argparse.Namespace) -> int:
    rules = _rules(args)
    if args.watch:
        return _watch(args, rules)
    if not args.snapshot:
        raise UsageError("give a snapshot to explain the rules on (or --watch JOURNAL)")
    g = read_snapshot(args, args.snapshot)
    m = Matcher(rules, running=False)
    m.attach(g)
    for i, rule in enumerate(rules):
        found = m.matches(i)
        where = f"{rule.mark.file}:{rule.mark.line}" if rule.mark else ""
        if found:
            print(f"{rule.name} ({where}): {len(found)} match{'es' if len(found) != 1 else ''}")
            for inst in found:
                names = inst.names()
                print("    " + (", ".join(f"${k} = {excerpt(v)}" for k, v in names.items())
                                or "(no variables: the rule has no positive pattern)"))
            if rule.on is not None:
                print(f"    fires when event {rule.on} arrives")
            elif rule.for_ is not None:
                print(f"    fires once it has held for {rule.for_:g}s")
            continue
        ex = explain(g, rule)
        print(f"{rule.name} ({where}): no match")
        for s in ex.steps:
            mark = f"{s.mark.line}:{s.mark.column}" if s.mark else "-"
            flag = "  <- why not" if s is ex.failed else ""
            print(f"    {mark:>7}  {s.what}: {s.reached} -> {s.passed}{flag}")
            for line in s.saw:
                print(f"    {'':>7}    {line}")
    return 0


def _watch(args: argparse.Namespace, rules: list[Rule]) -> int:
    path = Path(args.watch)
    if not path.is_file():
        raise UsageError(f"no such journal: {args.watch}")
    g = DSRGraph(agent="explain", ontology=_watch_ontology(args, path))
    m = Matcher(rules, running=False)
    m.attach(g)
    out = sys.stdout
    # What is printed is the journal's: its change sets' seq, time and author, not the replay's.
    current: list[ChangeSet | None] = [None]
    since: dict[tuple[int, Any], float] = {}  # (rule, match) of a for: rule -> when it appeared
    closed = [False]  # the reader went away (| head): the graph's subscriber must not raise

    def show(changes: Any, _replayed: Any) -> None:
        cs = current[0]
        t = round(cs.time, 6) if cs else None
        for ch in changes:
            if closed[0]:
                return
            rec: dict[str, Any] = {"seq": cs.seq if cs else 0, "time": t,
                                   "agent": cs.agent if cs else None, "change": ch.kind,
                                   "rule": ch.rule.name, "bindings": _plain(ch.match.names())}
            if ch.rule.for_ is not None and t is not None:
                _timer(rec, ch, t, since)
            try:
                out.write(json.dumps(rec) + "\n")
            except BrokenPipeError:
                closed[0] = True

    m.subscribe(show)
    for lineno, cs in read_journal_lines(path):
        current[0] = cs
        try:
            g.apply(cs)
        except DSRError as e:
            raise JournalError(f"change set #{cs.seq} cannot be replayed: {e}", file=str(path),
                               line=lineno, column=1) from e
        if closed[0]:
            raise BrokenPipeError  # the CLI ends quietly
    return 0


def _watch_ontology(args: argparse.Namespace, journal: Path) -> Ontology | None:
    """The ontology a replay is checked against: the one configured above the
    grammar (the rules are written against it), else above the journal; said on stderr."""
    if args.no_ontology or args.ontology:
        return resolve_ontology(args, journal)
    grammar = Path(args.grammar)
    for near, what in ((grammar, "the grammar"), (journal, "the journal")):
        found = project_ontology(near)
        if found is None:
            continue
        if not found.is_file():
            raise UsageError(f"the ontology {found}, configured above {what} {near}, does not exist")
        print(f"note: checking the journal against the ontology {found} (configured above {what} {near})",
              file=sys.stderr)
        return Ontology.load(found)
    print(f"note: no [tool.clarc] ontology configured above the grammar {grammar} or the journal {journal}: "
          "ontology checks are off", file=sys.stderr)
    return None


def _timer(rec: dict[str, Any], ch: Any, t: float, since: dict[tuple[int, Any], float]) -> None:
    """A ``for:`` rule's timer: when an appeared match is due; how long a vanished one held."""
    key = (ch.match.rule_index, ch.match.key)
    hold = float(ch.rule.for_)
    if ch.kind == APPEARED:
        since[key] = t
        rec["due"] = round(t + hold, 6)
    elif ch.kind == DISAPPEARED and key in since:
        held = t - since.pop(key)
        rec["held"] = round(held, 6)
        rec["remaining"] = round(max(0.0, hold - held), 6)
