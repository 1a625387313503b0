"""results.json and the store, checked whole on real sessions' outputs.

Scenario expectations compare a subset of results.json and the store's own
tests save a hand-written dict; here the files a clinician reads are
checked against each other and against the journal: the items in the
protocol's order, the replans counted as the journal records them (the
first plan is not a replan), items never asked with no try, and the store
holding what results.json says.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from clarc.session.engine import SessionConfig, SessionEngine
from clarc.session.scenario import SCENARIOS, load_scenario
from clarc.session.store import Store

# DESIGN.md's Barthel items, in the protocol's order.
BARTHEL = ["feeding", "bathing", "grooming", "dressing", "bowels", "bladder", "toilet_use",
           "transfers", "mobility", "stairs"]
ITEM_KEYS = ["status", "option", "score", "by", "who", "tries"]


class Run:
    """One real session's outputs: results.json as written, the journal, the store."""

    def __init__(self, scenario: str, tmp: Path) -> None:
        outcome = SessionEngine(SessionConfig(scenario=load_scenario(SCENARIOS / f"{scenario}.yaml"),
                                              out=tmp / "out", db=tmp / "cga.db")).run()
        self.text = (outcome.out / "results.json").read_text()
        self.results: dict[str, Any] = json.loads(self.text)
        self.journal = [json.loads(line) for line in (outcome.out / "journal.jsonl").read_text().splitlines()
                        if line.strip()]
        self.db = tmp / "cga.db"
        self.out = outcome.out
        self.session_id = outcome.session_id

    def plan_events(self) -> list[str]:
        return [r["event"] for r in self.journal if r.get("kind") == "plan"
                and r.get("event") in ("planned", "replanned")]


@pytest.fixture(scope="module")
def difficult(tmp_path_factory: pytest.TempPathFactory) -> Run:
    return Run("difficult", tmp_path_factory.mktemp("difficult"))


@pytest.fixture(scope="module")
def long_absence(tmp_path_factory: pytest.TempPathFactory) -> Run:
    return Run("long_absence", tmp_path_factory.mktemp("long_absence"))


@pytest.fixture(scope="module")
def cooperative(tmp_path_factory: pytest.TempPathFactory) -> Run:
    return Run("cooperative", tmp_path_factory.mktemp("cooperative"))


@pytest.mark.parametrize("name", ["difficult", "long_absence", "cooperative"])
def test_items_are_in_the_protocols_order(name: str, request: pytest.FixtureRequest) -> None:
    run: Run = request.getfixturevalue(name)
    assert list(run.results["items"]) == BARTHEL
    # In the file as written, too (a reader of the JSON text sees this order).
    positions = [run.text.index(f'"{item}": {{') for item in BARTHEL]
    assert positions == sorted(positions)
    for item in run.results["items"].values():  # who answered is there for an answered item
        assert list(item)[:len(ITEM_KEYS)] == [k for k in ITEM_KEYS if k != "who" or item["status"] == "answered"]


def test_replans_are_the_journals_replans(difficult: Run, cooperative: Run) -> None:
    events = difficult.plan_events()
    assert events[0] == "planned" and events.count("planned") == 1
    assert difficult.results["contingencies"]["replans"] == events.count("replanned") > 0
    assert cooperative.plan_events() == ["planned"]
    assert cooperative.results["contingencies"]["replans"] == 0


def test_items_never_asked_have_no_try(long_absence: Run) -> None:
    items = long_absence.results["items"]
    assert long_absence.results["status"] == "interrupted"
    never = [k for k, v in items.items() if v["status"] == "not_asked"]
    assert never == BARTHEL[3:]  # the patient left during grooming, for good
    for k in never:
        assert items[k] == {"status": "not_asked", "option": None, "score": None, "by": None, "tries": 0}, k
    # The item being asked when the session stopped had its try.
    assert items["grooming"] == {"status": "unfinished", "option": None, "score": None, "by": None,
                                 "tries": 1}


def test_the_totals_add_up(difficult: Run, long_absence: Run, cooperative: Run) -> None:
    for run in (difficult, long_absence, cooperative):
        items = run.results["items"].values()
        assert run.results["total"] == sum(i["score"] for i in items if i["status"] == "answered")
        assert run.results["answered"] == sum(i["status"] == "answered" for i in items)
        assert run.results["skipped"] == sum(i["status"] == "skipped" for i in items)
    assert cooperative.results["answered"] == 10 and cooperative.results["skipped"] == 0


def test_the_store_holds_what_results_json_says(difficult: Run) -> None:
    res = difficult.results
    assert difficult.session_id is not None
    with Store(difficult.db) as db:
        stored = db.session(difficult.session_id)
    # Every item with a result, in the protocol's order, with the same values.
    assert list(stored["items"]) == [k for k in BARTHEL if res["items"][k]["status"] in ("answered", "skipped")]
    for k, item in stored["items"].items():
        assert {key: item[key] for key in ITEM_KEYS} == {key: res["items"][k].get(key) for key in ITEM_KEYS}, k
        assert item["final_score"] == res["items"][k]["score"]
    for key in ("protocol", "patient", "lang", "total", "max_total", "answered", "skipped", "clinician_called",
                "patient_lost", "status", "contingencies"):
        assert stored[key] == res[key], key
    assert stored["final_total"] == res["total"]


def test_a_patient_who_does_not_come_back_has_the_clinician_called_and_the_session_resumable(
        long_absence: Run, tmp_path: Path) -> None:
    res = long_absence.results
    why = "Luis did not come back in front of the robot"
    assert res["status"] == "interrupted" and res["reason"] == why
    assert [c["reason"] for c in res["clinician_calls"]] == [why] and res["clinician_called"]
    with Store(long_absence.db) as db:
        stored = db.session(long_absence.session_id or 0)
        messages = [n["message"] for n in db.notifications()]
    # Interrupted and not closed: no results yet, so it can go on once the patient is back.
    assert stored["status"] == "interrupted" and not stored["has_results"]
    assert messages == [f"CLARC asks for you in Room 1: {why}; the test is interrupted and can be resumed.",
                        f"The Barthel index session of Luis was interrupted ({why}); 2 of 10 items "
                        "answered, 15 points from the answered items; not interpreted."]
    report = (long_absence.out / "report.html").read_text()
    assert report.index("Incomplete session") < report.index("<h2>Items</h2>")
    assert "2 of 10 items answered; 15 points from the answered items; not interpreted" in report
    assert why in report.split("<h2>Contingencies</h2>")[1]
    assert '"event": "abort"' in (long_absence.out / "journal.jsonl").read_text()  # resumable


def test_a_finished_session_with_items_unanswered_says_so_first(difficult: Run) -> None:
    res = difficult.results
    n = sum(i["status"] == "answered" for i in res["items"].values())
    assert res["status"] == "done" and n < 10 and res["band"] is None
    with Store(difficult.db) as db:
        finished = [m["message"] for m in db.notifications() if "finished" in m["message"]]
    assert finished == [f"Francisco has finished the Barthel index, incomplete: {n} of 10 items answered; "
                        f"{res['total']} points from the answered items; not interpreted."]
    report = (difficult.out / "report.html").read_text()
    assert report.index(f"Incomplete: {n} of 10 items answered") < report.index("<h2>Items</h2>")


def test_contingencies_are_what_the_patient_did(difficult: Run, cooperative: Run) -> None:
    # A cooperative patient causes none; the difficult one leaves twice (two
    # leaves_view events), is misheard once (bowels: "banana") and has the
    # clinician called.
    assert cooperative.results["contingencies"] == {"silences": 0, "misheard": 0, "help_requests": 0,
                                                    "replans": 0, "agent_failures": 0}
    assert (cooperative.results["patient_lost"], cooperative.results["clinician_called"]) == (0, False)
    res = difficult.results
    assert (res["patient_lost"], res["clinician_called"]) == (2, True)
    assert res["contingencies"]["misheard"] == 1
    assert res["contingencies"]["silences"] > 0 and res["contingencies"]["help_requests"] > 0


def test_who_answered_each_item_is_in_the_results_the_store_and_the_report(difficult: Run,
                                                                          cooperative: Run) -> None:
    # The daughter answers stairs (relative_answers at 11m); the patient answered the rest.
    answered = {k: v for k, v in difficult.results["items"].items() if v["status"] == "answered"}
    assert {k: v["who"] for k, v in answered.items() if v["who"] != "patient"} == {"stairs": "relative"}
    assert {v["who"] for v in cooperative.results["items"].values()} == {"patient"}
    with Store(difficult.db) as db:
        stored = db.session(difficult.session_id or 0)["items"]
        column = dict(db._db.execute("SELECT item, who FROM item_results WHERE session = ?",
                                     (difficult.session_id,)).fetchall())
    assert {k: stored[k]["who"] for k in answered} == {k: v["who"] for k, v in answered.items()} == \
        {k: column[k] for k in answered}
    row = next(line for line in (difficult.out / "report.html").read_text().splitlines() if ">stairs<" in line)
    assert "<td>a relative</td>" in row
