"""List, show, compare and review the sessions stored in the CGAmed store.

  clarc sessions list [--patient P] [--protocol X]
  clarc sessions show ID                    # an interrupted one: why, the items not asked, how to resume
  clarc sessions compare ID1 ID2 [ID ...]   # one patient's sessions of one test, item by item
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
from clarc.session.compare import Gaps, compare, gaps, written_results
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
                          help="one patient's sessions of one test side by side, item by item (final scores); "
                               "warns about each incomplete one")
    cmp_.add_argument("ids", type=int, nargs="+", metavar="ID", help="two or more sessions")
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
    gap = gaps(s)
    if args.json:
        return _print_json({**s, "gaps": gap.as_dict()})
    print(f"session {s['id']}: {s['protocol']} ({s['lang']}), patient "
          f"{_who(s['patient'], s['patient_name'])}, {s['status']}")
    stopped = s["status"] in ("interrupted", "running")
    facts = [("why it stopped", (gap.reason or "not recorded") if s["status"] == "interrupted" else None),
             ("clinician", s["clinician"]), ("room", s["room"]), ("scheduled", s["scheduled_at"]),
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
        if stopped:
            _show_unstored(s, gap)
        else:
            print("no results yet")
        return 0
    items = s["items"]
    timed = s.get("walk_s") is not None  # a timed test (Get Up & Go): its result is a time
    if timed:
        print(f"walk: {s['walk_s']} s" + (f" ({s['band']})" if s.get("band") else ""))
        if not items:
            return 0
    written = written_results(s).get("items", {})
    rows: list[Row] = []
    for i, name in enumerate(gap.items, start=1):  # the items never stored too, where the session stopped
        it = items.get(name) or {**written.get(name, {}), "status": _not_stored(name, gap)}
        rows.append([i, name, it["status"], it.get("option"), it.get("by"), it.get("who"), it.get("tries"),
                     it.get("score") if name in items else None, it.get("reviewed_score"), it.get("final_score")])
    _table(["#", "item", "status", "option", "by", "who", "tries", "robot", "reviewed", "final"], rows,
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
    unasked = len(gap.unfinished) + len(gap.not_asked)
    print(f"total {_of(s['total'], s['max_total'])} (robot), {_of(s['final_total'], s['max_total'])}"
          f" final; {s['answered']} answered, {s['skipped']} skipped"
          + (f", {unasked} not asked" if unasked else "") + f", {reviewed} reviewed")
    print(_final_reading(s, gap))
    _what_next(s, gap)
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


def _not_stored(name: str, gap: Gaps) -> str:
    return "cut short" if name in gap.unfinished else "not asked" if name in gap.not_asked else \
        "answered, not stored" if name in gap.unstored else "missing"


def _show_unstored(s: dict[str, Any], gap: Gaps) -> None:
    """A session that stopped before storing its results: what its folder says, and how it goes on."""
    written = written_results(s).get("items", {})
    if gap.unstored:
        print(f"no results stored: the session stopped before storing them; {len(gap.unstored)} item(s) "
              f"answered before it stopped are in {s['out_dir']}/results.json and are stored when it ends")
        _table(["#", "item", "status", "option", "by", "who", "tries", "robot"],
               [[i, n, _MARKS.get(written.get(n, {}).get("status", ""), written.get(n, {}).get("status"))
                 or _not_stored(n, gap), written.get(n, {}).get("option"),
                 written.get(n, {}).get("by"), written.get(n, {}).get("who"), written.get(n, {}).get("tries"),
                 written.get(n, {}).get("score")] for i, n in enumerate(gap.items, start=1)],
               numeric={0, 3, 6, 7})
    elif s["status"] == "running":
        print("no results stored yet" + (f"; what it has done so far is in {s['out_dir']}/journal.jsonl "
                                         "(clarc replay)" if gap.resume else ""))
    else:
        print("no results stored: the session stopped before any was written")
    _what_next(s, gap)


def _what_next(s: dict[str, Any], gap: Gaps) -> None:
    """The items a stopped session did not ask, and whether (and how) it goes on."""
    if gap.unfinished:
        print(f"cut short: {', '.join(gap.unfinished)} (being asked when it stopped"
              + ("; asked again when it resumes)" if gap.resume else ")"))
    if gap.not_asked and s["status"] != "done":
        print(f"not asked: {', '.join(gap.not_asked)}")
    if gap.resume and s["status"] == "running":
        print(f"if no clarc run is running it any more (it was killed), continue it: {gap.resume}")
    elif gap.resume:
        print(f"resume it on the robot's computer: {gap.resume}")
    elif s["status"] == "interrupted" and (gap.not_asked or gap.unfinished):
        print("its results are stored as they were: it cannot be resumed; schedule a new session to "
              "ask the items not asked")


def _final_reading(s: dict[str, Any], gap: Gaps) -> str:
    """What the final total means, once every item has a score (the robot's or the clinician's)."""
    waiting = [n for n, it in s["items"].items() if it["final_score"] is None]
    unasked = gap.unfinished + gap.not_asked
    if waiting or unasked:
        parts = [f"no score yet for {', '.join(waiting)}"] if waiting else []
        if unasked:
            parts.append(f"{len(unasked)} of {len(gap.items)} items not asked ({', '.join(unasked)})")
        why = f"; the session was {s['status']}" + (f": {gap.reason}" if gap.reason else "") \
            if s["status"] != "done" else ""
        return "not interpreted: " + "; ".join(parts) + why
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


_MARKS = {"skipped": "skipped", "not_asked": "not asked", "unfinished": "cut short", "missing": "—",
          "pending_review": "to review", "not_stored": "not stored", "no_results": "no results"}


def _compare(store: Store, args: argparse.Namespace) -> int:
    c = compare(store, args.ids)
    sessions = c["sessions"]
    deltas = [_delta(r["cells"][0]["final"], r["cells"][-1]["final"]) for r in c["items"]]
    total_delta = _delta(c["totals"][0], c["totals"][-1])
    if args.json:
        return _print_json({
            "patient": c["patient"], "patient_name": c["patient_name"], "protocol": c["protocol"],
            "sessions": [{"id": s["id"], "started": s.get("started"), "status": s["status"],
                          "final_total": t, "max_total": s.get("max_total"), **g.as_dict()}
                         for s, t, g in zip(sessions, c["totals"], c["gaps"])],
            "items": [{**r, "delta": d} for r, d in zip(c["items"], deltas)],
            "total": {"final": c["totals"], "delta": total_delta, "max": c["max"]},
            "notes": c["notes"]})
    print(f"{c['protocol']} of {_who(c['patient'], c['patient_name'])}: {len(sessions)} sessions, oldest first "
          "(final scores; the robot's in brackets where a review changed it; delta: last - first)")
    for s, g in zip(sessions, c["gaps"]):
        print(f"  {s['id']}: {_when(s.get('started')) or 'not started'}, {s['status']}"
              + ("" if g.complete else "; incomplete"))
    rows: list[Row] = [[r["item"], *map(_mark, r["cells"]), _signed(d)] for r, d in zip(c["items"], deltas)]
    rows.append(["total", *("—" if t is None else t for t in c["totals"]), _signed(total_delta)])
    rows.append(["complete", *("yes" if g.complete else "no" for g in c["gaps"]), ""])
    _table(["item", *(str(s["id"]) for s in sessions), "delta"], rows,
           numeric=set(range(1, len(sessions) + 2)))
    for note in c["notes"]:
        print(f"warning: {note}")
    return 0


def _mark(cell: dict[str, Any]) -> str:
    """A score, the robot's beside a reviewed one, or why there is none."""
    if cell["final"] is None:
        return _MARKS.get(cell["status"], cell["status"])
    robot = cell["robot"] if cell["robot"] is not None else _MARKS.get(cell["status"], cell["status"])
    return f"{cell['final']} (robot {robot})" if cell["reviewed"] and robot != cell["final"] else str(cell["final"])


def _delta(x: object, y: object) -> int | None:
    return y - x if isinstance(x, int) and isinstance(y, int) else None


def _review(store: Store, args: argparse.Namespace) -> int:
    before = store.session(args.id)
    gap = gaps(before)
    if args.item not in before["items"] and args.item in gap.unfinished + gap.not_asked + gap.unstored:
        raise UsageError(f"session {args.id}: {args.item} has no stored result to review ("
                         + ("it was " + _not_stored(args.item, gap) if args.item not in gap.unstored else
                            "the session stopped before storing its results")
                         + (f"; resume it first: {gap.resume}" if gap.resume else
                            "; schedule a new session to ask it") + ")")
    store.review(args.id, args.item, args.score, clinician=args.clinician, note=args.note)
    s = store.session(args.id)
    it = s["items"][args.item]
    earlier = before["items"][args.item]["reviews"]
    if args.json:
        return _print_json({"session": s["id"], "item": args.item, **it, "final_total": s["final_total"],
                            "previous_final_score": before["items"][args.item]["final_score"],
                            "previous_final_total": before["final_total"]})
    robot = it["score"] if it["score"] is not None else f"did not score it ({it['status'].replace('_', ' ')})"
    replaced = f" (replacing {earlier[-1]['clinician']}'s {earlier[-1]['score']})" if earlier else ""
    was = f" (was {_of(before['final_total'], s['max_total'])})" if before["final_total"] != s["final_total"] else ""
    print(f"session {s['id']}, {args.item}: robot {robot}, reviewed {it['final_score']} "
          f"by {args.clinician}{replaced}; final total {_of(s['final_total'], s['max_total'])}{was}")
    if not gap.complete:
        print(f"note: the total is incomplete: {gap.summary()}")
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
