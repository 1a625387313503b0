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
ITEM_KEYS = ["status", "option", "score", "by", "tries"]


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
    for item in run.results["items"].values():
        assert list(item)[:len(ITEM_KEYS)] == ITEM_KEYS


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
        assert {key: item[key] for key in ITEM_KEYS} == {key: res["items"][k][key] for key in ITEM_KEYS}, k
        assert item["final_score"] == res["items"][k]["score"]
    for key in ("protocol", "patient", "lang", "total", "max_total", "answered", "skipped", "clinician_called",
                "patient_lost", "status", "contingencies"):
        assert stored[key] == res[key], key
    assert stored["final_total"] == res["total"]


def test_the_store_of_an_interrupted_session_keeps_what_was_answered(long_absence: Run) -> None:
    res = long_absence.results
    with Store(long_absence.db) as db:
        stored = db.session(long_absence.session_id or 0)
    assert stored["status"] == "interrupted" and stored["total"] == res["total"] == 15
    assert {k: {key: v[key] for key in ITEM_KEYS} for k, v in stored["items"].items()} == \
        {k: {key: v[key] for key in ITEM_KEYS} for k, v in res["items"].items() if v["status"] == "answered"}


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


def test_who_answered_is_noted_only_for_a_relatives_answers(difficult: Run, cooperative: Run) -> None:
    # The daughter answers stairs (relative_answers at 11m); the patient answered the rest.
    assert {k: v["who"] for k, v in difficult.results["items"].items() if "who" in v} == {"stairs": "relative"}
    assert [k for k, v in cooperative.results["items"].items() if "who" in v] == []
