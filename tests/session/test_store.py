"""The CGAmed store (clarc.session.store) and `clarc sessions`."""

from __future__ import annotations

import copy
import json
import sqlite3
from pathlib import Path
from typing import Any

import pytest

from clarc.cli import main
from clarc.errors import ClarcError
from clarc.session import accounts
from clarc.session.store import (SCHEMA_VERSION, InvalidResultsError, Store, StoreError,
                                 UnknownSessionError)

# DESIGN's results.json example, completed to all ten Barthel items (9 answered, total 85).
_ITEMS = {"feeding": (3, 10), "bathing": (1, 0), "grooming": None, "dressing": (3, 10),
          "bowels": (3, 10), "bladder": (3, 10), "toilet_use": (3, 10), "transfers": (4, 15),
          "mobility": (4, 15), "stairs": (2, 5)}


def barthel(patient: str = "P001", **changes: Any) -> dict[str, Any]:
    """A results.json dict; ``changes`` override top-level fields."""
    items = {name: ({"status": "answered", "option": o[0], "score": o[1], "by": "voice", "tries": 1}
                    if o else {"status": "skipped", "option": None, "score": None, "by": None,
                               "tries": 2})
             for name, o in _ITEMS.items()}
    return {"protocol": "barthel", "patient": patient, "lang": "en", "items": items,
            "total": 85, "max_total": 100, "answered": 9, "skipped": 1,
            "clinician_called": False, "patient_lost": 1,
            "started": "2025-03-01T10:00:00", "ended": "2025-03-01T10:13:32",
            "duration_s": 812.5, **changes}


@pytest.fixture
def db(tmp_path: Path):
    with Store(tmp_path / "clarc.db") as store:
        yield store


def count(path: Path, table: str) -> int:
    with sqlite3.connect(path) as con:
        return int(con.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0])


# ------------------------------------------------------------------- saving ---


def test_saved_results_read_back(db: Store):
    results = barthel()
    sid = db.save_results(None, copy.deepcopy(results), out_dir="out/s1")
    s = db.session(sid)
    for key in ("protocol", "patient", "lang", "total", "max_total", "answered", "skipped",
                "clinician_called", "patient_lost", "started", "ended", "duration_s"):
        assert s[key] == results[key], key
    assert (s["id"], s["status"], s["out_dir"], s["final_total"]) == (sid, "done", "out/s1", 85)
    assert list(s["items"]) == list(_ITEMS)  # the protocol's order is kept
    feeding = s["items"]["feeding"]
    assert {k: feeding[k] for k in results["items"]["feeding"]} == results["items"]["feeding"]
    assert (feeding["reviewed_score"], feeding["final_score"], feeding["reviews"]) == (None, 10, [])
    assert s["items"]["grooming"]["final_score"] is None


def test_schedule_start_then_save_into_the_booked_session(db: Store):
    sid = db.schedule("P001", "barthel", clinician="C01", room="R2", at="2025-03-01T09:30")
    assert db.session(sid)["status"] == "scheduled" and db.session(sid)["final_total"] is None
    db.start(sid, "2025-03-01T10:00:00")
    assert db.session(sid)["status"] == "running"
    assert db.save_results(sid, barthel()) == sid
    s = db.session(sid)
    assert (s["status"], s["clinician"], s["room"], s["total"]) == ("done", "C01", "R2", 85)
    with pytest.raises(StoreError, match="already has results"):
        db.save_results(sid, barthel())
    with pytest.raises(StoreError, match="is done"):
        db.start(sid, "2025-03-02T10:00:00")
    with pytest.raises(StoreError, match="patient 'P001'"):
        db.save_results(db.schedule("P001", "barthel"), barthel(patient="P002"))


def test_interrupted_sessions(db: Store):
    sid = db.schedule("P001", "barthel")
    db.start(sid, "2025-03-01T10:00:00")
    db.mark_interrupted(sid)
    assert db.session(sid)["status"] == "interrupted"
    partial = barthel(status="interrupted")
    partial["items"] = {"feeding": partial["items"]["feeding"]}
    del partial["total"], partial["answered"], partial["skipped"]  # derived when absent
    db.save_results(sid, partial)
    s = db.session(sid)
    assert (s["status"], s["total"], s["answered"], s["final_total"]) == ("interrupted", 10, 1, 10)


@pytest.mark.parametrize("item, bad, message", [
    ("stairs", {"score": 7}, "7 is not a possible score of barthel stairs"),
    ("stairs", {"status": "banana"}, "status must be one of"),
    ("bladder", {"score": -5}, "score must be an integer >= 0"),
    ("grooming", {"score": 5}, "a skipped item has no score"),
])
def test_a_bad_item_saves_nothing(db: Store, item: str, bad: dict[str, Any], message: str):
    db.save_results(None, barthel())
    results = barthel()
    results["items"][item].update(bad)
    with pytest.raises(InvalidResultsError, match=message):
        db.save_results(None, results)
    # The session row and the items before the bad one were written, then rolled back.
    assert len(db.sessions()) == 1
    assert count(Path(db.path), "item_results") == len(_ITEMS)
    booked = db.schedule("P001", "barthel")
    with pytest.raises(InvalidResultsError):
        db.save_results(booked, results)
    assert db.session(booked)["status"] == "scheduled" and db.session(booked)["items"] == {}


def test_inconsistent_totals_are_refused(db: Store):
    with pytest.raises(InvalidResultsError, match="'total' is 90 but the items make 85"):
        db.save_results(None, barthel(total=90))
    with pytest.raises(InvalidResultsError, match="'patient'"):
        db.save_results(None, {"protocol": "barthel", "items": {}})
    assert db.sessions() == []


def test_reopening_the_file_keeps_everything(tmp_path: Path):
    path = tmp_path / "clarc.db"
    with Store(path) as db:
        sid = db.save_results(None, barthel())
        db.review(sid, "feeding", 5, clinician="C01", note="needs help cutting", at="2025-03-02")
        db.ensure_patient("P001", "Carlos")
        before = db.session(sid)
    with Store(path) as db:
        assert db.session(sid) == before
        assert before["patient_name"] == "Carlos" and before["final_total"] == 80
    with sqlite3.connect(path) as con:
        assert con.execute("PRAGMA user_version").fetchone()[0] == SCHEMA_VERSION


def _back_to_3(con: sqlite3.Connection) -> None:
    """Undo version 4 (the console's accounts, audit log, logins and sign-offs)."""
    for table in ("audit", "logins", "signoffs"):
        con.execute(f"DROP TABLE {table}")
    con.execute("DROP INDEX sessions_status")
    con.execute("ALTER TABLE clinicians DROP COLUMN password")
    con.execute("ALTER TABLE clinicians DROP COLUMN disabled")
    con.execute("PRAGMA user_version = 3")


def test_a_store_of_schema_3_gains_accounts_and_keeps_its_clinicians(tmp_path: Path):
    path = tmp_path / "clarc.db"
    with Store(path) as db:
        sid = db.save_results(None, barthel())
        db.ensure_clinician("C01", "Dr. Old")
    with sqlite3.connect(path) as con:
        _back_to_3(con)
    with Store(path) as db:
        assert db.session(sid)["final_total"] == 85
        assert accounts.clinicians(db) == [{"id": "C01", "name": "Dr. Old", "account": False, "disabled": False}]
        accounts.add_clinician(db, "C01", "Dr. Old", "long enough")
        assert accounts.authenticate(db, "C01", "long enough") == {"id": "C01", "name": "Dr. Old"}
        accounts.sign_off(db, sid, "C01")
        assert [x["clinician"] for x in accounts.signoffs(db, sid)] == ["C01"]
    with sqlite3.connect(path) as con:
        assert con.execute("PRAGMA user_version").fetchone()[0] == SCHEMA_VERSION == 4


def test_a_store_of_schema_1_gains_who_answered_and_keeps_its_sessions(tmp_path: Path):
    path = tmp_path / "clarc.db"
    with Store(path) as db:
        sid = db.save_results(None, barthel())
    with sqlite3.connect(path) as con:  # the store as version 1 wrote it
        _back_to_3(con)
        con.execute("ALTER TABLE item_results DROP COLUMN who")
        con.execute("ALTER TABLE rooms DROP COLUMN site")
        con.execute("PRAGMA user_version = 1")
    with Store(path) as db:
        assert db.session(sid)["items"]["feeding"]["who"] is None  # not recorded then
        results = barthel()
        results["items"]["feeding"]["who"] = "relative"
        new = db.save_results(None, results)
        assert db.session(new)["items"]["feeding"]["who"] == "relative"
        results["items"]["feeding"]["who"] = "the neighbour"
        with pytest.raises(InvalidResultsError, match="who must be patient or relative"):
            db.save_results(None, results)
    with sqlite3.connect(path) as con:
        assert con.execute("PRAGMA user_version").fetchone()[0] == SCHEMA_VERSION == 4


def test_a_store_of_schema_2_gains_where_its_rooms_are(tmp_path: Path):
    path = tmp_path / "clarc.db"
    with Store(path) as db:
        sid = db.save_results(None, barthel())
        db.ensure_room("room1", "Room 1")
    with sqlite3.connect(path) as con:  # the store as version 2 wrote it
        _back_to_3(con)
        con.execute("ALTER TABLE rooms DROP COLUMN site")
        con.execute("PRAGMA user_version = 2")
    with Store(path) as db:
        assert db.session(sid)["final_total"] == 85 and db.site("room1") is None
        assert db.set_site("room1", {"city": "Lyon", "floor": "first floor"}) == \
            {"city": "Lyon", "floor": "first floor"}
        assert db.set_site("room1", {"country": "France"})["city"] == "Lyon"  # the rest is kept
        with pytest.raises(InvalidResultsError, match="a site has no 'planet'"):
            db.set_site("room1", {"planet": "Mars"})
        with pytest.raises(InvalidResultsError, match="1 to 100 characters"):
            db.set_site("room1", {"city": "x" * 101})
        assert db.site("room1") == {"city": "Lyon", "floor": "first floor", "country": "France"}
    with sqlite3.connect(path) as con:
        assert con.execute("PRAGMA user_version").fetchone()[0] == 4


def test_files_that_are_not_this_store_are_refused(tmp_path: Path):
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"not sqlite at all, " * 10)
    with pytest.raises(StoreError, match="not a CGAmed store"):
        Store(junk)
    newer = tmp_path / "newer.db"
    with sqlite3.connect(newer) as con:
        con.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
    with pytest.raises(StoreError, match="upgrade clarc"):
        Store(newer)
    with pytest.raises(StoreError, match="cannot open the CGAmed store"):
        Store(tmp_path / "no" / "such" / "dir.db")


# ------------------------------------------------------------------ reviews ---


def test_a_review_is_kept_beside_the_robots_score(db: Store):
    sid = db.save_results(None, barthel())
    db.review(sid, "feeding", 5, clinician="C01", note="needs help cutting", at="2025-03-02T09:00")
    feeding = db.session(sid)["items"]["feeding"]
    assert (feeding["score"], feeding["reviewed_score"], feeding["final_score"]) == (10, 5, 5)
    db.review(sid, "feeding", 0, clinician="C02", at="2025-03-03T09:00")  # the latest wins
    db.review(sid, "grooming", 5, clinician="C01")  # a skipped item can be scored by hand
    s = db.session(sid)
    assert [r["score"] for r in s["items"]["feeding"]["reviews"]] == [5, 0]
    assert s["items"]["feeding"]["reviews"][0] == {"clinician": "C01", "score": 5,
                                                   "note": "needs help cutting",
                                                   "at": "2025-03-02T09:00"}
    assert (s["items"]["feeding"]["score"], s["items"]["feeding"]["final_score"]) == (10, 0)
    assert s["items"]["grooming"]["final_score"] == 5 and s["items"]["grooming"]["score"] is None
    assert (s["total"], s["final_total"]) == (85, 80)  # 85 - 10 + 5
    [row] = db.sessions()
    assert (row["total"], row["final_total"], row["reviewed"]) == (85, 80, 2)


def test_bad_reviews_say_why(db: Store):
    sid = db.save_results(None, barthel())
    with pytest.raises(UnknownSessionError, match="session 99"):
        db.review(99, "feeding", 5, clinician="C01")
    with pytest.raises(UnknownSessionError, match="no item 'eating'.*feeding, bathing"):
        db.review(sid, "eating", 5, clinician="C01")
    with pytest.raises(InvalidResultsError, match=r"7 is not a possible score .*\(0, 5, 10\)"):
        db.review(sid, "feeding", 7, clinician="C01")
    with pytest.raises(InvalidResultsError, match=">= 0"):
        db.review(sid, "feeding", -1, clinician="C01")
    with pytest.raises(UnknownSessionError, match="no results yet"):
        db.review(db.schedule("P001", "barthel"), "feeding", 5, clinician="C01")
    assert db.session(sid)["final_total"] == 85 and count(Path(db.path), "reviews") == 0


# ------------------------------------------------- listing, comparing, notes ---


def test_sessions_filter_and_compare(db: Store):
    first = db.save_results(None, barthel())
    later = barthel(total=90)
    later["items"]["stairs"].update(option=3, score=10)
    second = db.save_results(None, later)
    db.review(second, "feeding", 5, clinician="C01")
    other = db.save_results(None, barthel(patient="P002"))
    assert [r["id"] for r in db.sessions(patient="P001")] == [first, second]
    assert [r["id"] for r in db.sessions(protocol="barthel")] == [first, second, other]
    assert db.sessions(protocol="mmse") == []

    c = db.compare(first, second)
    assert c["items"]["stairs"] == {"a": 5, "b": 10, "delta": 5}
    assert c["items"]["feeding"] == {"a": 10, "b": 5, "delta": -5}
    assert c["items"]["grooming"] == {"a": None, "b": None, "delta": None}
    assert c["total"] == {"a": 85, "b": 85, "delta": 0, "max": 100}
    mmse = db.save_results(None, {"protocol": "mmse", "patient": "P001", "items": {}})
    with pytest.raises(StoreError, match="only sessions of one protocol compare"):
        db.compare(first, mmse)


def test_notifications(db: Store):
    sid = db.save_results(None, barthel())
    n = db.notify(sid, "C01", "Barthel done: 85/100", "2025-03-01T10:14")
    db.notify(sid, "C02", "patient left the room", "2025-03-01T10:05")
    assert [m["message"] for m in db.notifications()] == ["patient left the room",
                                                          "Barthel done: 85/100"]
    db.mark_read(n)
    assert db.notifications(clinician="C01")[0]["read"] is True
    assert db.notifications(clinician="C01", unread_only=True) == []
    with pytest.raises(UnknownSessionError):
        db.notify(42, "C01", "?", "2025-03-01")


# ---------------------------------------------------------------------- CLI ---


@pytest.fixture
def cli_db(tmp_path: Path) -> str:
    path = tmp_path / "clarc.db"
    with Store(path) as db:
        db.ensure_patient("P001", "Carlos")
        db.save_results(None, barthel())
        db.save_results(None, barthel(total=80, **{"items": {
            **barthel()["items"], "stairs": {"status": "answered", "option": 1, "score": 0,
                                             "by": "touch", "who": "relative", "tries": 1}}}))
    return str(path)


def test_cli_list_show_compare(cli_db: str, capsys):
    assert main(["sessions", "list", "--db", cli_db]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == ["id", "patient", "protocol", "lang", "status", "started", "total",
                              "final", "reviewed"]
    assert out[1].split()[:5] == ["1", "P001", "(Carlos)", "barthel", "en"] and "85/100" in out[1]
    assert len(out) == 3 and "\x1b[" not in "".join(out)  # plain text when not a terminal

    assert main(["sessions", "show", "2", "--db", cli_db]) == 0
    out = capsys.readouterr().out
    assert "session 2: barthel (en), patient P001 (Carlos), done" in out
    assert "total 80/100 (robot), 80/100 final; 9 answered, 1 skipped, 0 reviewed" in out
    [stairs] = [ln for ln in out.splitlines() if " stairs " in ln]
    assert stairs.split() == ["10", "stairs", "answered", "1", "touch", "relative", "1", "0", "0"]

    assert main(["sessions", "compare", "1", "2", "--db", cli_db]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [ln.split() for ln in out if ln.startswith(("stairs", "total"))] == [
        ["stairs", "5", "0", "-5"], ["total", "85", "80", "-5"]]


def test_cli_review_then_show(cli_db: str, capsys):
    assert main(["sessions", "review", "1", "feeding", "5", "--clinician", "C01",
                 "--note", "needs [help] cutting", "--db", cli_db]) == 0
    assert "feeding: robot 10, reviewed 5 by C01; final total 80/100" in capsys.readouterr().out
    assert main(["sessions", "show", "1", "--db", cli_db]) == 0
    out = capsys.readouterr().out
    assert "85/100 (robot), 80/100 final" in out and "needs [help] cutting" in out
    with Store(cli_db) as db:
        assert db.session(1)["items"]["feeding"]["score"] == 10


def test_cli_json(cli_db: str, capsys):
    assert main(["sessions", "list", "--json", "--patient", "P001", "--db", cli_db]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(r["id"], r["total"]) for r in rows] == [(1, 85), (2, 80)]
    assert main(["sessions", "show", "1", "--json", "--db", cli_db]) == 0
    assert json.loads(capsys.readouterr().out)["items"]["transfers"]["final_score"] == 15
    assert main(["sessions", "compare", "1", "2", "--json", "--db", cli_db]) == 0
    assert json.loads(capsys.readouterr().out)["total"]["delta"] == -5
    assert main(["sessions", "review", "2", "stairs", "5", "--clinician", "C01", "--json",
                 "--db", cli_db]) == 0
    review = json.loads(capsys.readouterr().out)
    assert (review["score"], review["final_score"], review["final_total"]) == (0, 5, 85)


def test_cli_errors_are_messages_with_exit_2(cli_db: str, tmp_path: Path, capsys):
    cases = [
        (["sessions", "show", "42", "--db", cli_db], "no session 42"),
        (["sessions", "compare", "1", "42", "--db", cli_db], "no session 42"),
        (["sessions", "review", "1", "eating", "5", "--clinician", "C", "--db", cli_db],
         "no item 'eating'"),
        (["sessions", "review", "1", "feeding", "7", "--clinician", "C", "--db", cli_db],
         "not a possible score"),
        (["sessions", "list", "--db", str(tmp_path / "none.db")], "no CGAmed store at"),
        (["sessions", "show", "x", "--db", cli_db], "invalid int value"),
        (["sessions", "review", "1", "feeding", "5", "--db", cli_db], "--clinician"),
    ]
    for argv, message in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert message in err and "Traceback" not in err, (argv, err)
    assert not (tmp_path / "none.db").exists()  # a missing store is not created by reading it


def test_errors_are_clarc_errors():
    assert issubclass(UnknownSessionError, StoreError) and issubclass(StoreError, ClarcError)
    assert issubclass(UnknownSessionError, LookupError)
    assert issubclass(InvalidResultsError, ValueError)
