"""`clarc sessions` never misleads: incomplete totals are said, stopped sessions say why and what was not asked.

The store holds what each kind of session leaves there (as the engine stores
it: an interrupted session keeps only its answered and skipped items, its
output folder's results.json has the rest).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from clarc.cli import main
from clarc.session.compare import gaps
from clarc.session.store import Store

ORDER = ["feeding", "bathing", "grooming", "dressing", "bowels", "bladder", "toilet_use", "transfers",
         "mobility", "stairs"]
SCORES = {"feeding": 10, "bathing": 5, "grooming": 5, "dressing": 10, "bowels": 10, "bladder": 10,
          "toilet_use": 10, "transfers": 15, "mobility": 15, "stairs": 10}


def answered(name: str, score: int | None = None) -> dict[str, Any]:
    return {"status": "answered", "option": 2, "score": SCORES[name] if score is None else score, "by": "voice",
            "who": "patient", "tries": 1}


def results(items: dict[str, dict[str, Any]], **top: Any) -> dict[str, Any]:
    scored = [r["score"] for r in items.values() if r["status"] == "answered"]
    return {"protocol": "barthel", "patient": "P001", "lang": "en", "items": items, "total": sum(scored),
            "max_total": 100, "answered": len(scored),
            "skipped": sum(r["status"] == "skipped" for r in items.values()), **top}


def written(stopped_at: int, reason: str) -> dict[str, Any]:
    """The results.json an interrupted run writes: every item, the ones it never reached too."""
    items = {n: answered(n) if i < stopped_at else
             {"status": "unfinished" if i == stopped_at else "not_asked", "option": None, "score": None,
              "by": None, "tries": 1 if i == stopped_at else 0} for i, n in enumerate(ORDER)}
    return {**results({n: r for n, r in items.items() if r["status"] == "answered"}), "items": items,
            "status": "interrupted", "reason": reason}


@pytest.fixture
def db(tmp_path: Path) -> str:
    """1 complete, 2 with a skipped item, 3 interrupted and stored, 4 interrupted and resumable, 5 killed while
    running; all of P001 but 6 (P002)."""
    path = tmp_path / "cga.db"
    with Store(path) as store:
        store.ensure_patient("P001", "Carlos")
        store.save_results(None, results({n: answered(n) for n in ORDER}, started="2025-01-10T10:00:00"))
        skipped = {n: answered(n) for n in ORDER}
        skipped["grooming"] = {"status": "skipped", "option": None, "score": None, "by": None, "tries": 2}
        store.save_results(None, results(skipped, started="2025-02-10T10:00:00"))
        out3 = tmp_path / "run3"
        out3.mkdir()
        whole = written(3, "session time limit reached")
        (out3 / "results.json").write_text(json.dumps(whole))
        stored = {**whole, "items": {n: r for n, r in whole["items"].items() if r["status"] == "answered"}}
        store.save_results(None, {**stored, "started": "2025-03-10T10:00:00"}, out_dir=str(out3))
        out4 = tmp_path / "run4"
        out4.mkdir()
        (out4 / "results.json").write_text(json.dumps(written(2, "Carlos did not come back in front of the robot")))
        (out4 / "journal.jsonl").write_text("")
        sid = store.schedule("P001", "barthel")
        store.start(sid, "2025-04-10T10:00:00", out_dir=str(out4))
        store.mark_interrupted(sid)
        out5 = tmp_path / "run5"
        out5.mkdir()
        (out5 / "journal.jsonl").write_text("")
        store.start(store.schedule("P001", "barthel"), "2025-05-10T10:00:00", out_dir=str(out5))
        store.save_results(None, results({n: answered(n) for n in ORDER}, patient="P002"))
    return str(path)


def run(capsys: pytest.CaptureFixture[str], *argv: str, code: int = 0) -> str:
    assert main(["sessions", *argv]) == code, argv
    out = capsys.readouterr()
    assert "Traceback" not in out.err
    return out.out if code == 0 else out.err


def rows(text: str) -> dict[str, list[str]]:
    """Each line's cells by its first one (a table's item or row number)."""
    return {ln.split()[0]: ln.split()[1:] for ln in text.splitlines() if ln.strip()}


# ------------------------------------------------------------------ compare ---


def test_compare_is_per_item_and_warns_about_each_incomplete_session(db: str, capsys):
    out = run(capsys, "compare", "3", "1", "2", "--db", db)  # any order: oldest first
    table = rows(out)
    assert table["item"] == ["1", "2", "3", "delta"]
    assert table["feeding"] == ["10", "10", "10", "0"]
    assert table["grooming"] == ["5", "skipped", "5", "0"]
    assert table["dressing"] == ["10", "10", "cut", "short"]  # no delta for an item not asked
    assert table["stairs"] == ["10", "10", "not", "asked"]
    assert table["total"] == ["100", "95", "20", "-80"] and table["complete"] == ["yes", "no", "no"]
    warnings = [ln for ln in out.splitlines() if ln.startswith("warning: ")]
    assert len(warnings) == 2
    assert warnings[0].startswith("warning: session 2: 1 item(s) skipped (grooming)")
    assert warnings[1].startswith("warning: session 3: interrupted (session time limit reached); "
                                  "1 item(s) cut short when it stopped (dressing); 6 item(s) not asked (bowels,")
    assert all("not comparable with a complete one" in w for w in warnings)


def test_compare_marks_reviews_and_sessions_without_results(db: str, capsys):
    run(capsys, "review", "2", "grooming", "5", "--clinician", "C001", "--db", db)
    out = run(capsys, "compare", "1", "2", "4", "5", "--db", db)
    assert rows(out)["grooming"] == ["5", "5", "(robot", "skipped)", "cut", "short", "no", "results"]
    assert "warning: session 2" not in out  # reviewed: every item has a final score now
    assert "warning: session 4: interrupted (Carlos did not come back in front of the robot); no results stored" in out
    assert "warning: session 5: running; no results stored" in out


def test_compare_json_has_the_notes_and_each_sessions_gaps(db: str, capsys):
    c = json.loads(run(capsys, "compare", "1", "3", "--json", "--db", db))
    assert [s["complete"] for s in c["sessions"]] == [True, False]
    assert c["sessions"][1]["not_asked"] == ORDER[4:] and c["sessions"][1]["unfinished"] == ["dressing"]
    assert c["total"] == {"final": [100, 20], "delta": -80, "max": 100}
    assert [cell["status"] for cell in c["items"][9]["cells"]] == ["answered", "not_asked"]
    assert len(c["notes"]) == 1 and c["notes"][0].startswith("session 3: interrupted")


def test_compare_refuses_what_does_not_compare(db: str, capsys):
    assert "compare one patient's administrations of one test" in run(capsys, "compare", "1", "6", "--db", db,
                                                                      code=2)
    assert "pick two or more different sessions" in run(capsys, "compare", "1", "1", "--db", db, code=2)
    assert "no session 42" in run(capsys, "compare", "1", "42", "--db", db, code=2)


# --------------------------------------------------------------------- show ---


def test_show_of_an_interrupted_session_says_why_and_what_was_not_asked(db: str, capsys):
    out = run(capsys, "show", "3", "--db", db)
    assert "  why it stopped: session time limit reached" in out
    table = rows(out)
    assert table["4"] == ["dressing", "cut", "short", "1"] and table["10"] == ["stairs", "not", "asked", "0"]
    assert "not asked: bowels, bladder, toilet_use, transfers, mobility, stairs" in out
    assert "not interpreted: 7 of 10 items not asked" in out and "final reading" not in out
    assert "it cannot be resumed" in out and "clarc run --resume" not in out


def test_show_of_a_resumable_session_says_how_to_go_on(db: str, tmp_path: Path, capsys):
    out = run(capsys, "show", "4", "--db", db)
    assert "  why it stopped: Carlos did not come back in front of the robot" in out
    assert "2 item(s) answered before it stopped" in out
    assert rows(out)["1"][:3] == ["feeding", "answered", "2"] and rows(out)["3"][:3] == ["grooming", "cut", "short"]
    assert "cut short: grooming (being asked when it stopped; asked again when it resumes)" in out
    assert "not asked: dressing, bowels," in out
    assert f"resume it on the robot's computer: clarc run --resume {tmp_path / 'run4'}" in out
    shown = json.loads(run(capsys, "show", "4", "--json", "--db", db))
    assert shown["gaps"]["resume"] == f"clarc run --resume {tmp_path / 'run4'}"
    assert shown["gaps"]["unstored"] == ["feeding", "bathing"] and shown["gaps"]["complete"] is False


def test_show_of_a_session_killed_while_running(db: str, tmp_path: Path, capsys):
    out = run(capsys, "show", "5", "--db", db)
    assert "no results stored yet" in out and "not asked" not in out  # what it asked is not known
    assert f"(it was killed), continue it: clarc run --resume {tmp_path / 'run5'}" in out


def test_show_of_complete_and_skipped_sessions_is_as_before(db: str, capsys):
    out = run(capsys, "show", "1", "--db", db)
    assert "final reading: " in out and "not asked" not in out and "why it stopped" not in out
    assert "not interpreted: no score yet for grooming" in run(capsys, "show", "2", "--db", db)


def test_gaps_without_an_output_folder_fall_back_on_the_protocol(db: str, tmp_path: Path):
    (tmp_path / "run3" / "results.json").unlink()  # moved away: the protocol says which items there are
    with Store(db) as store:
        g = gaps(store.session(3))
    assert g.not_asked == ORDER[3:] and g.unfinished == [] and g.reason == "session time limit reached"


# ------------------------------------------------------------------- review ---


def test_review_prints_the_robots_score_and_the_new_one(db: str, capsys):
    out = run(capsys, "review", "1", "feeding", "5", "--clinician", "C001", "--db", db)
    assert out == "session 1, feeding: robot 10, reviewed 5 by C001; final total 95/100 (was 100/100)\n"
    out = run(capsys, "review", "1", "feeding", "0", "--clinician", "C002", "--db", db)
    assert "robot 10, reviewed 0 by C002 (replacing C001's 5); final total 90/100 (was 95/100)" in out
    out = run(capsys, "review", "3", "feeding", "5", "--clinician", "C001", "--db", db)
    assert "note: the total is incomplete: interrupted (session time limit reached);" in out
    shown = json.loads(run(capsys, "review", "2", "grooming", "0", "--clinician", "C001", "--json", "--db", db))
    assert (shown["score"], shown["final_score"], shown["previous_final_score"]) == (None, 0, None)


def test_review_of_an_item_that_has_no_result_says_why(db: str, capsys):
    err = run(capsys, "review", "3", "stairs", "5", "--clinician", "C001", "--db", db, code=2)
    assert "session 3: stairs has no stored result to review (it was not asked; schedule a new session" in err
    err = run(capsys, "review", "4", "feeding", "5", "--clinician", "C001", "--db", db, code=2)
    assert "the session stopped before storing its results; resume it first: clarc run --resume" in err
    assert "no item 'eating'" in run(capsys, "review", "1", "eating", "5", "--clinician", "C001", "--db", db, code=2)
