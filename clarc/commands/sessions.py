"""List, show, compare and review the sessions stored in the CGAmed store.

  clarc sessions list [--patient P] [--protocol X]
  clarc sessions show ID
  clarc sessions compare ID1 ID2
  clarc sessions review ID ITEM SCORE --clinician C [--note TEXT]
  clarc sessions ack ID                     # the clinician has seen the robot's call

A running session paused for the clinician (the patient fell) goes on once
its calls are acknowledged.
A review keeps the robot's score and records the clinician's beside it; the
item's final score (and the session's final total) is the latest review's.
Every action takes --db PATH (default: clarc.db in the current directory)
and --json.
"""

from __future__ import annotations

import argparse
import json
import sys
from datetime import datetime
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from clarc.errors import ClarcError, UsageError
from clarc.resources import load_resources
from clarc.session.protocol import load_protocol
from clarc.session.store import SITE_KEYS, Store

Row = Sequence[object]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.formatter_class = argparse.RawDescriptionHelpFormatter  # keep the usage lines above
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--db", default="clarc.db", metavar="PATH",
                        help="the CGAmed store (default: clarc.db in the current directory)")
    common.add_argument("--json", action="store_true", help="print JSON instead of a table")
    sub = p.add_subparsers(dest="action", metavar="ACTION", required=True)

    ls = sub.add_parser("list", parents=[common], help="the stored sessions, oldest first")
    ls.add_argument("--patient", metavar="P", help="only this patient's sessions")
    ls.add_argument("--protocol", metavar="X", help="only sessions of this protocol")
    ls.set_defaults(_action=_list)

    show = sub.add_parser("show", parents=[common], help="one session, item by item")
    show.add_argument("id", type=int, metavar="ID")
    show.set_defaults(_action=_show)

    cmp_ = sub.add_parser("compare", parents=[common],
                          help="two sessions of one protocol side by side (final scores)")
    cmp_.add_argument("a", type=int, metavar="ID1")
    cmp_.add_argument("b", type=int, metavar="ID2")
    cmp_.set_defaults(_action=_compare)

    rev = sub.add_parser("review", parents=[common],
                         help="record a clinician's score for an item (the robot's is kept)")
    rev.add_argument("id", type=int, metavar="ID")
    rev.add_argument("item", metavar="ITEM")
    rev.add_argument("score", type=int, metavar="SCORE")
    rev.add_argument("--clinician", required=True, metavar="C", help="who reviews (an id)")
    rev.add_argument("--note", default="", metavar="TEXT", help="why the score changed")
    rev.set_defaults(_action=_review)

    ack = sub.add_parser("ack", parents=[common],
                         help="acknowledge the robot's calls of a session (a paused test goes on)")
    ack.add_argument("id", type=int, metavar="ID")
    ack.set_defaults(_action=_ack)

    room = sub.add_parser("room", parents=[common],
                          help="say where a room is (the cognitive screening's place questions are "
                               "judged against it); without options, show it")
    room.add_argument("room", metavar="ROOM", help="the room's id (sessions run in room1)")
    for key in SITE_KEYS:
        room.add_argument(f"--{key}", metavar="NAME", help=f"the {key}, as patients would say it")
    room.set_defaults(_action=_room)


def run(args: argparse.Namespace) -> int:
    if args._action is _room and any(getattr(args, k) for k in SITE_KEYS):
        Path(args.db).parent.mkdir(parents=True, exist_ok=True)  # a clinic sets its rooms up first
    elif not Path(args.db).is_file():
        raise UsageError(f"no CGAmed store at {args.db}: give its file with --db PATH")
    action: Callable[[Store, argparse.Namespace], int] = args._action
    with Store(args.db) as store:
        return action(store, args)


# ------------------------------------------------------------------ actions ---


def _list(store: Store, args: argparse.Namespace) -> int:
    rows = store.sessions(patient=args.patient, protocol=args.protocol)
    if args.json:
        return _print_json(rows)
    if not rows:
        print("no sessions" + (" match" if args.patient or args.protocol else " stored"))
        return 0
    _table(["id", "patient", "protocol", "lang", "status", "started", "total", "final", "reviewed"],
           [[r["id"], _who(r["patient"], r["patient_name"]), r["protocol"], r["lang"], r["status"],
             _when(r["started"] or r["scheduled_at"]),
             f"{r['walk_s']} s" if r.get("walk_s") is not None else _of(r["total"], r["max_total"]),
             "" if r.get("walk_s") is not None else _of(r["final_total"], r["max_total"]),
             r["reviewed"] or ""] for r in rows],
           numeric={0, 6, 7, 8})
    return 0


def _show(store: Store, args: argparse.Namespace) -> int:
    s = store.session(args.id)
    if args.json:
        return _print_json(s)
    print(f"session {s['id']}: {s['protocol']} ({s['lang']}), patient "
          f"{_who(s['patient'], s['patient_name'])}, {s['status']}")
    facts = [("clinician", s["clinician"]), ("room", s["room"]), ("scheduled", s["scheduled_at"]),
             ("started", s["started"]), ("ended", s["ended"]),
             ("duration", f"{s['duration_s']:.1f} s" if s["duration_s"] is not None else None),
             ("clinician called", "yes" if s["clinician_called"] else None),
             ("patient lost", s["patient_lost"] or None), ("output", s["out_dir"])]
    for name, value in facts:
        if value is not None:
            print(f"  {name}: {value}")
    for fall in s.get("falls") or []:
        ack = fall.get("acknowledged_at")
        print(f"  fall at {fall.get('time')} s; clinician "
              + (f"acknowledged at {ack} s" if ack is not None else "never acknowledged"))
    if not s["has_results"]:
        print("no results yet")
        return 0
    items = s["items"]
    timed = s.get("walk_s") is not None  # a timed test (Get Up & Go): its result is a time
    if timed:
        print(f"walk: {s['walk_s']} s" + (f" ({s['band']})" if s.get("band") else ""))
        if not items:
            return 0
    _table(["#", "item", "status", "option", "by", "who", "tries", "robot", "reviewed", "final"],
           [[i, name, it["status"], it["option"], it["by"], it.get("who"), it["tries"], it["score"],
             it["reviewed_score"], it["final_score"]]
            for i, (name, it) in enumerate(items.items(), start=1)],
           numeric={0, 3, 6, 7, 8, 9})
    for name, it in items.items():  # what the robot saw on the items it watched
        if it.get("seen"):
            print(f"  {name}: {it['seen']}" + (f" [{it['drawing']}]" if it.get("drawing") else ""))
    if timed:
        gait = s.get("gait") if isinstance(s.get("gait"), dict) else {}
        grade = items.get("grade", {})
        if grade:
            final = grade.get("final_score")
            print(f"gait grade: {final} of 5 (final"
                  + (", the clinician's)" if grade.get("reviews") else ", the robot's estimate: confirm it in review)")
                  + (f"; scale: {gait['source']}" if gait.get("source") else ""))
        for name, it in items.items():
            for r in it["reviews"]:
                print(f"  review {name} -> {r['score']} by {r['clinician']} at {r['at']}"
                      + (f": {r['note']}" if r["note"] else ""))
        return 0
    reviewed = sum(1 for it in items.values() if it["reviews"])
    print(f"total {_of(s['total'], s['max_total'])} (robot), {_of(s['final_total'], s['max_total'])}"
          f" final; {s['answered']} answered, {s['skipped']} skipped, {reviewed} reviewed")
    print(_final_reading(s))
    for name, it in items.items():
        for r in it["reviews"]:
            note = f": {r['note']}" if r["note"] else ""
            print(f"  review {name} -> {r['score']} by {r['clinician']} at {r['at']}{note}")
    return 0


def _ack(store: Store, args: argparse.Namespace) -> int:
    store.session(args.id)  # an unknown session is an error, not "nothing to acknowledge"
    unread = [n for n in store.notifications() if n["session"] == args.id and not n["read"]]
    for n in unread:
        store.mark_read(n["id"])
    print(f"session {args.id}: {len(unread)} message(s) acknowledged"
          + ("; a test paused for the clinician goes on" if unread else ""))
    return 0


def _room(store: Store, args: argparse.Namespace) -> int:
    given = {k: getattr(args, k) for k in SITE_KEYS if getattr(args, k) is not None}
    site = store.set_site(args.room, given) if given else store.site(args.room)
    if args.json:
        return _print_json({"room": args.room, "site": site})
    if not site:
        print(f"room {args.room}: no site yet (the protocols' defaults are used); set it with "
              f"--city, --country, --region, --building, --floor")
        return 0
    print(f"room {args.room}: " + ", ".join(f"{k} {site[k]!r}" for k in SITE_KEYS if k in site))
    return 0


def _final_reading(s: dict[str, Any]) -> str:
    """What the final total means, once every item has a score (the robot's or the clinician's)."""
    waiting = [n for n, it in s["items"].items() if it["final_score"] is None]
    if waiting:
        return f"not interpreted: no score yet for {', '.join(waiting)}"
    try:
        protocol = load_protocol(s["protocol"], load_resources().folders("protocols"))  # the project's too
        inst = protocol.for_session(s["lang"] or "en", "", datetime.now(), "-")
        band = inst.band(s["final_total"])
    except (ClarcError, ValueError) as e:  # a protocol this clarc does not have, or out of its bands
        return f"not interpreted here ({e})"
    line = f"final reading: {band.label}" + (f" (cut-offs: {band.source})" if band.source else "")
    if inst.threshold is not None:
        above = inst.threshold.verdict(s["final_total"])
        line += f"; threshold > {inst.threshold.above}: {'above it' if above else 'not above it'}"
    return line


def _compare(store: Store, args: argparse.Namespace) -> int:
    c = store.compare(args.a, args.b)
    if args.json:
        return _print_json(c)
    print(f"{c['protocol']}: session {c['a']} vs session {c['b']} (final scores)")
    t = c["total"]
    rows: list[list[object]] = [[n, d["a"], d["b"], _signed(d["delta"])]
                                for n, d in c["items"].items()]
    rows.append(["total", t["a"], t["b"], _signed(t["delta"])])
    _table(["item", str(c["a"]), str(c["b"]), "delta"], rows, numeric={1, 2, 3})
    return 0


def _review(store: Store, args: argparse.Namespace) -> int:
    store.review(args.id, args.item, args.score, clinician=args.clinician, note=args.note)
    s = store.session(args.id)
    it = s["items"][args.item]
    if args.json:
        return _print_json({"session": s["id"], "item": args.item, **it,
                            "final_total": s["final_total"]})
    robot = it["score"] if it["score"] is not None else f"did not score it ({it['status'].replace('_', ' ')})"
    print(f"session {s['id']}, {args.item}: robot {robot}, reviewed {it['final_score']} "
          f"by {args.clinician}; final total {_of(s['final_total'], s['max_total'])}")
    return 0


# ------------------------------------------------------------------- output ---


def _print_json(value: Any) -> int:
    print(json.dumps(value, indent=2, ensure_ascii=False))
    return 0


def _who(id_: str, name: str | None) -> str:
    return f"{id_} ({name})" if name else id_


def _of(value: int | None, top: int | None) -> str:
    if value is None:
        return ""
    return f"{value}/{top}" if top is not None else str(value)


def _signed(delta: int | None) -> str:
    return "" if delta is None else f"{delta:+d}" if delta else "0"


def _when(iso: str | None) -> str | None:
    """An ISO time to the minute, for tables (--json keeps it whole)."""
    return iso[:16].replace("T", " ") if iso and len(iso) >= 16 and iso[10] == "T" else iso


def _cell(v: object) -> str:
    return "" if v is None else str(v)


def _table(headers: Sequence[str], rows: Sequence[Row], *, numeric: set[int]) -> None:
    """Aligned columns: a rich table on a terminal, plain space-padded text otherwise."""
    cells = [[_cell(v) for v in row] for row in rows]
    if sys.stdout.isatty():
        from rich.console import Console
        from rich.table import Table
        from rich.text import Text

        table = Table(*headers, box=None, header_style="bold", pad_edge=False)
        for i, col in enumerate(table.columns):
            col.justify = "right" if i in numeric else "left"
            # Narrow terminals wrap names, never numbers, times or item ids.
            col.no_wrap = i in numeric or headers[i] in ("started", "item")
        for row in cells:
            table.add_row(*(Text(c) for c in row))  # Text: a note's [brackets] are not markup
        Console().print(table)
        return
    widths = [max([len(h), *(len(r[i]) for r in cells)]) for i, h in enumerate(headers)]
    for row in [list(headers), *cells]:
        line = "  ".join(c.rjust(w) if i in numeric else c.ljust(w)
                         for i, (c, w) in enumerate(zip(row, widths)))
        print(line.rstrip())
