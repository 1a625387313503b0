"""Recognition accuracy of the spoken patient: every English answer phrase, said in noise.

Each phrase is said by espeak-ng in the simulated patient's voice
(``hal.asr.spoken``: a female variant, not the robot's), mixed with noise at
each SNR, and recognised by pocketsphinx with its question's grammar, as the
``hearing`` HAL profile does in a session:

* the Barthel index: every option's text and every option's number word
  ("one", "two"...), with the item's :class:`~hal.asr.grammar.QuestionGrammar`;
  right when the option heard is the one said;
* the MMSE's open items: each item's right and wrong sample answers
  (``best``, ``worst``) with an :class:`~hal.asr.open_grammar.OpenGrammar` of
  what it hears; right when the phrases recognised are those
  ``OpenGrammar.interpret`` finds in the clean text;
* the commands, with each Barthel item's grammar: each command's first
  phrase ("repeat", "help", "i don't know"), as a scenario's patient says it;
  right when that command is heard;
* out-of-grammar speech, with each Barthel item's grammar: the scenario
  library's misheard words ("banana", "potato", "what a lovely day"); right
  when it is rejected (unrecognised), not taken for an option or a command.

The commands and the out-of-grammar phrases come after the answers: the
first 90 phrases (and their noise) are the answers alone, as before.

For each SNR it prints the phrases, the accuracy, the share *decoded* right
(pocketsphinx's hypothesis means the right thing, whether or not its coverage
check then rejected it as unrecognised), how many came out unrecognised,
silent or wrong, and the most frequent confusions (said -> heard).

    .venv/bin/python tools/bench_asr.py                 # SNR 20, 10 and 5 dB
    .venv/bin/python tools/bench_asr.py --snr 30 0 --noise pink --limit 20
    .venv/bin/python tools/bench_asr.py --snr inf      # no noise at all
    .venv/bin/python tools/bench_asr.py --json > asr.json

The session date of the MMSE's time items is fixed (2026-12-17 10:00), so the
phrases are the same on every run; the noise is seeded (``--seed``) per phrase
and SNR, and each of the ``--jobs`` processes (default: one per core) hears a
fixed share in a fixed order, so a run repeats exactly. ``-o KEY=VALUE`` passes
an option to pocketsphinx (``-o silence_db=-30``: its loudness threshold above
the noise floor). A full run takes 2-3 minutes on 2 cores, most of it the
MMSE's year and serial sevens, whose large grammars pocketsphinx decodes
slowly (4-7 s a phrase at 20 dB, up to half a minute at 5 dB).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
import zlib
from collections import Counter
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from _bench_common import machine_info  # noqa: E402

from hal.asr.grammar import Kind, QuestionGrammar, Recognition  # noqa: E402
from hal.asr.open_grammar import OpenGrammar  # noqa: E402
from hal.asr.phrases import COMMAND_PHRASES, COMMANDS, NUMBERS  # noqa: E402

WHEN = datetime(2026, 12, 17, 10, 0)
PLACE = "Madrid"
#: What the scenarios' patients say that no question's grammar holds (scenarios/misheard.yaml...).
OUT_OF_GRAMMAR = {"en": ("banana", "potato", "what a lovely day")}
#: The table's columns of accuracy by kind of phrase.
KINDS = ("barthel", "mmse", "commands", "rejected")


@dataclass(frozen=True)
class Phrase:
    """One thing the patient says, the grammar it is heard with, and what it means."""

    protocol: str
    item: str
    said: str
    grammar: Any
    kind: Kind
    value: Any


def phrases(lang: str = "en", *, quiet: bool = False) -> list[Phrase]:
    """Every answer phrase of the Barthel's options and of the MMSE's open items, then the
    commands and the out-of-grammar words with each Barthel item's grammar."""
    from clarc.session.protocol import load_protocol  # tools may import clarc; hal never does

    out: list[Phrase] = []
    barthel = load_protocol("barthel").for_session(lang, "Carlos", WHEN, PLACE)
    grammars: list[tuple[str, QuestionGrammar]] = []  # the Barthel's, for the commands and the rest
    for item in barthel.items:
        if not item.options:
            continue
        grammar = QuestionGrammar([o.text for o in item.options], lang=lang)
        grammars.append((item.id, grammar))
        for o in item.options:
            out.append(Phrase("barthel", item.id, grammar.option_text(o.index), grammar,
                              Kind.ANSWER, o.index))
        for o in item.options:
            out.append(Phrase("barthel", item.id, NUMBERS[lang][o.index - 1][0], grammar,
                              Kind.ANSWER, o.index))
    mmse = load_protocol("mmse").for_session(lang, "Teresa", WHEN, PLACE)
    for item in mmse.items:
        if item.open is None:
            continue
        grammar = OpenGrammar([str(h) for h in item.open.hears], lang=lang)
        for said in dict.fromkeys((item.open.best, item.open.worst)):
            meant = grammar.interpret(said)
            if meant is None:  # a sample answer the grammar cannot hear: not a test of the ear
                if not quiet:
                        print(f"note: {item.id}: {said!r} is not in its grammar; left out",
                          file=sys.stderr)
                continue
            out.append(Phrase("mmse", item.id, said, grammar, meant.kind, meant.value))
    for item_id, grammar in grammars:
        for name in COMMANDS:
            out.append(Phrase("commands", item_id, COMMAND_PHRASES[lang][name][0], grammar,
                              Kind.COMMAND, name))
    for item_id, grammar in grammars:
        for said in OUT_OF_GRAMMAR.get(lang, ()):
            out.append(Phrase("rejected", item_id, said, grammar, Kind.UNRECOGNISED, None))
    return out


def heard_as(rec: Recognition) -> str:
    if rec.kind is Kind.SILENCE:
        return "(silence)"
    if rec.kind is Kind.UNRECOGNISED:
        return f"(unrecognised: {rec.text!r})" if rec.text else "(unrecognised)"
    return rec.text


def judge(p: Phrase, rec: Recognition) -> tuple[bool, bool]:
    """(recognised right, decoded right: the hypothesis means it, even if rejected)."""
    right = rec.kind is p.kind and rec.value == p.value
    if right:
        return True, True
    meant = p.grammar.interpret(rec.text, exact=True) if rec.text else None
    if p.kind is Kind.UNRECOGNISED:  # rejected or not, the words meant nothing of the grammar's
        return False, meant is None
    return False, meant is not None and meant.kind is p.kind and meant.value == p.value


_WORKER: dict[str, Any] = {}


def _start_worker(options: dict[str, Any], limit: int | None) -> None:
    """A pool process's own recogniser (espeak-ng worker and pocketsphinx decoder)."""
    import multiprocessing.util

    from hal.asr.spoken import SpokenPatientASR
    from hal.clock import VirtualClock

    asr = SpokenPatientASR(clock=VirtualClock(), **options)
    multiprocessing.util.Finalize(asr, asr.close, exitpriority=10)  # atexit does not run here
    _WORKER.update(asr=asr, phrases=phrases(quiet=True)[:limit] if limit else phrases(quiet=True))


def _hear_all(tasks: list[tuple[float, int, str, int]]) -> list[dict[str, Any]]:
    return [_hear(task) for task in tasks]


def _hear(task: tuple[float, int, str, int]) -> dict[str, Any]:
    snr, index, noise, seed = task
    p: Phrase = _WORKER["phrases"][index]
    start = time.perf_counter()
    # The phrase's noise depends on the seed, the phrase and the SNR alone: the same
    # however the phrases are split between processes, and with --limit.
    rec = _WORKER["asr"].hear(p.said, p.grammar, snr_db=snr, noise=noise,
                              seed=[seed, index, zlib.crc32(repr(snr).encode())])
    right, decoded = judge(p, rec)
    return {"index": index, "snr_db": snr, "protocol": p.protocol, "item": p.item, "said": p.said,
            "heard": rec.text, "kind": str(rec.kind), "value": rec.value,
            "confidence": rec.confidence, "right": right, "decoded": decoded,
            "outcome": "right" if right else {Kind.SILENCE: "silence", Kind.UNRECOGNISED:
                                              "unrecognised"}.get(rec.kind, "wrong"),
            "heard_as": heard_as(rec), "seconds": round(time.perf_counter() - start, 3)}


def run(snrs: list[float], items: list[Phrase], options: dict[str, Any], noise: str, seed: int,
        top: int, jobs: int, limit: int | None) -> tuple[list[dict[str, Any]], str]:
    """Every phrase at every SNR, over ``jobs`` processes; the rows of the table and the voice."""
    from concurrent.futures import ProcessPoolExecutor

    # Each process hears a fixed share of the phrases, in a fixed order: pocketsphinx's
    # decoder is not quite independent of what it decoded before (one phrase in a
    # hundred at 5 dB), so the same --jobs gives the same figures. Dealt out from the
    # slowest (the open items with the largest grammars), so the shares take about as long.
    order = sorted(range(len(items)), key=lambda i: -len(items[i].grammar.options))
    tasks = [(snr, i, noise, seed) for snr in snrs for i in order]
    jobs = max(1, min(jobs, len(tasks)))
    shares = [tasks[j::jobs] for j in range(jobs)]
    with ProcessPoolExecutor(max_workers=jobs, initializer=_start_worker,
                             initargs=(options, limit), max_tasks_per_child=1) as pool:
        futures = [pool.submit(_hear_all, share) for share in shares]
        results = [r for f in futures for r in f.result()]
    voice = _voice_of(options)
    rows = []
    for snr in snrs:
        mine = sorted((r for r in results if r["snr_db"] == snr), key=lambda r: r["index"])
        counts = Counter(r["outcome"] for r in mine)
        confusions = Counter((r["said"], r["heard_as"]) for r in mine if not r["right"])
        per_protocol: dict[str, list[int]] = {}
        for r in mine:
            tally = per_protocol.setdefault(r["protocol"], [0, 0])
            tally[0] += r["right"]
            tally[1] += 1
        n = len(mine)
        rows.append({
            "snr_db": snr, "phrases": n, "right": counts["right"],
            "accuracy": round(100.0 * counts["right"] / n, 1) if n else 0.0,
            "decoded": round(100.0 * sum(r["decoded"] for r in mine) / n, 1) if n else 0.0,
            "unrecognised": counts["unrecognised"], "silence": counts["silence"],
            "wrong": counts["wrong"],
            "by_protocol": {name: {"right": r, "phrases": t, "accuracy": round(100.0 * r / t, 1)}
                            for name, (r, t) in per_protocol.items()},
            "confusions": [{"said": s, "heard": h, "count": c}
                           for (s, h), c in confusions.most_common(top)],
            "seconds": round(sum(r["seconds"] for r in mine), 1),  # CPU-side, summed over processes
            "results": mine,
        })
    return rows, voice


def _voice_of(options: dict[str, Any]) -> str:
    from hal.asr.spoken import patient_voices

    return patient_voices(options.get("voice"))["en"]


def print_table(rows: list[dict[str, Any]], header: str) -> None:
    def snr(v: float) -> str:
        return "clean" if v == float("inf") else f"{v:g} dB"

    def confusions(row: dict[str, Any]) -> str:
        return "; ".join(f"{c['said']} -> {c['heard']}"
                         + (f" x{c['count']}" if c["count"] > 1 else "")
                         for c in row["confusions"]) or "-"

    columns = ["SNR", "phrases", "accuracy %", "decoded %", "unrec.", "silence", "wrong",
               *(f"{k} %" for k in KINDS), "CPU s", "most frequent confusions (said -> heard)"]
    cells = [[snr(r["snr_db"]), str(r["phrases"]), f"{r['accuracy']:.1f}", f"{r['decoded']:.1f}",
              str(r["unrecognised"]), str(r["silence"]), str(r["wrong"]),
              *(f"{r['by_protocol'][k]['accuracy']:.1f}" if k in r["by_protocol"] else "-"
                for k in KINDS),
              f"{r['seconds']:.1f}", confusions(r)] for r in rows]
    try:
        from rich.console import Console
        from rich.table import Table
    except ImportError:
        print(header)
        print(" | ".join(columns))
        for row in cells:
            print(" | ".join(row))
        return
    table = Table(title=header, title_justify="left")
    for i, c in enumerate(columns):
        table.add_column(c, justify="left" if i in (0, len(columns) - 1) else "right",
                         overflow="fold")
    for row in cells:
        table.add_row(*row)
    Console(width=200).print(table)


def _option(text: str) -> tuple[str, Any]:
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"KEY=VALUE, not {text!r}")
    import yaml

    return key.strip(), yaml.safe_load(value)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--snr", type=float, nargs="+", default=[20.0, 10.0, 5.0],
                    help="SNRs in dB (default 20 10 5; inf: no noise)")
    ap.add_argument("--limit", type=int, default=None, help="only the first N phrases")
    ap.add_argument("--noise", choices=("white", "pink"), default="white")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--voice", default=None, help="the patient's voice or variant (default: f5)")
    ap.add_argument("--level-db", type=float, default=-26.0,
                    help="the speech's active level, dBFS (default -26)")
    ap.add_argument("-o", "--recognizer-option", type=_option, action="append", default=[],
                    metavar="KEY=VALUE",
                    help="a pocketsphinx option (silence_db=-30, min_coverage=0.5)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="processes (default: one per core)")
    ap.add_argument("--top", type=int, default=5, help="confusions shown per SNR")
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    args = ap.parse_args(argv)

    options: dict[str, Any] = {"seed": args.seed, "noise": args.noise, "voice": args.voice,
                               "level_db": args.level_db,
                               "recognizer_options": dict(args.recognizer_option)}
    wall = time.perf_counter()
    items = phrases()[: args.limit] if args.limit else phrases()
    rows, voice = run(list(dict.fromkeys(args.snr)), items, options, args.noise, args.seed,
                      args.top, args.jobs, args.limit)
    info = {**machine_info(), "command": " ".join(["tools/bench_asr.py", *(argv or sys.argv[1:])]),
            "voice": voice, "noise": args.noise, "seed": args.seed,
            "seconds": round(time.perf_counter() - wall, 1)}
    if args.json:
        for row in rows:  # JSON has no infinity
            for r in (row, *row["results"]):
                r["snr_db"] = r["snr_db"] if r["snr_db"] != float("inf") else "inf"
        json.dump({"machine": info, "rows": rows}, sys.stdout, indent=2, default=str)
        print()
        return 0
    print_table(rows, f"spoken patient ({voice}, {args.noise} noise, seed {args.seed}) heard by "
                      f"pocketsphinx; {info['cpu_count']} cores; {info['seconds']} s in all")
    return 0


if __name__ == "__main__":
    sys.exit(main())
