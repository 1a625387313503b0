"""The store takes exactly the Barthel index's scores (DESIGN.md's table), no others.

A robot score or a clinician's review outside an item's possible scores is
a data error the store must refuse; one inside must never be refused. Each
item is tried with every score from 0 to 20, so a table entry off by one
either way is caught.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Iterator

import pytest

from clarc.session.store import InvalidResultsError, Store, known_scores
from tests.session.test_store import barthel

DESIGN = {"feeding": (0, 5, 10), "bathing": (0, 5), "grooming": (0, 5), "dressing": (0, 5, 10),
          "bowels": (0, 5, 10), "bladder": (0, 5, 10), "toilet_use": (0, 5, 10),
          "transfers": (0, 5, 10, 15), "mobility": (0, 5, 10, 15), "stairs": (0, 5, 10)}


@pytest.fixture
def db(tmp_path: Path) -> Iterator[Store]:
    with Store(tmp_path / "clarc.db") as store:
        yield store


def test_the_default_table_is_designs() -> None:
    assert {item: tuple(sorted(known_scores("barthel", item) or ())) for item in DESIGN} == DESIGN
    assert known_scores("barthel", "orientation") is None  # not a Barthel item: not checked
    assert known_scores("mmse", "feeding") is None  # another protocol: not checked


@pytest.mark.parametrize("item", DESIGN)
def test_a_review_takes_exactly_the_items_possible_scores(db: Store, item: str) -> None:
    sid = db.save_results(None, barthel(), out_dir="out")
    taken = []
    for score in range(21):
        try:
            db.review(sid, item, score, clinician="C01")
            taken.append(score)
        except InvalidResultsError:
            pass
    assert tuple(taken) == DESIGN[item]


@pytest.mark.parametrize("item", DESIGN)
def test_the_robots_score_is_checked_against_the_same_table(db: Store, item: str) -> None:
    for score in range(21):
        results = copy.deepcopy(barthel())
        old = results["items"][item]
        results["items"][item] = {"status": "answered", "option": 1, "score": score, "by": "voice",
                                  "tries": 1}
        results["total"] += score - (old["score"] or 0)
        results["answered"] += old["status"] != "answered"
        results["skipped"] -= old["status"] != "answered"
        if score in DESIGN[item]:
            assert db.save_results(None, results, out_dir="out") > 0
        else:
            with pytest.raises(InvalidResultsError, match="not a possible score"):
                db.save_results(None, results, out_dir="out")


def test_tries_start_at_zero(db: Store) -> None:
    results = barthel()
    results["items"]["feeding"]["tries"] = 0
    db.save_results(None, results, out_dir="out")
    results = barthel()
    results["items"]["feeding"]["tries"] = -1
    with pytest.raises(InvalidResultsError, match="tries must be an integer >= 0"):
        db.save_results(None, results, out_dir="out")
