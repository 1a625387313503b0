"""The store at its edges: a perfect score, session ids at SQLite's limit, text
that is not UTF-8, an in-memory store, and a new file's permissions."""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Iterator

import pytest

from clarc.session.store import InvalidResultsError, Store, UnknownSessionError
from tests.session.test_store import barthel

MAX = {"feeding": (3, 10), "bathing": (2, 5), "grooming": (2, 5), "dressing": (3, 10), "bowels": (3, 10),
       "bladder": (3, 10), "toilet_use": (3, 10), "transfers": (4, 15), "mobility": (4, 15), "stairs": (3, 10)}


@pytest.fixture
def db(tmp_path: Path) -> Iterator[Store]:
    with Store(tmp_path / "clarc.db") as store:
        yield store


def test_a_perfect_score_is_stored(db: Store) -> None:
    # A fully independent patient: total == max_total, which is not "above" it.
    items = {k: {"status": "answered", "option": o, "score": s, "by": "voice", "tries": 1}
             for k, (o, s) in MAX.items()}
    sid = db.save_results(None, barthel(items=items, total=100, answered=10, skipped=0), out_dir="out")
    assert db.session(sid)["final_total"] == 100
    with pytest.raises(InvalidResultsError, match="below the total"):
        db.save_results(None, barthel(items=items, total=100, answered=10, skipped=0, max_total=99))


def test_session_ids_up_to_sqlites_limit_are_looked_up(db: Store) -> None:
    big = 2**62 + 1  # a valid SQLite integer: looked up, and not there
    with pytest.raises(UnknownSessionError) as info:
        db.session(big)
    assert str(info.value).startswith(f"no session {big} in ") and "whole numbers" not in str(info.value)
    for bad in (2**63, 0, -1, True):  # not an SQLite id at all: said so, never an OverflowError
        with pytest.raises(UnknownSessionError, match="session ids are whole numbers from 1"):
            db.session(bad)  # type: ignore[arg-type]


def test_text_that_is_not_utf8_is_a_clear_error(db: Store) -> None:
    bad = b"C\xff01".decode("utf-8", "surrogateescape")  # argv from a terminal that is not UTF-8
    with pytest.raises(InvalidResultsError, match="not valid UTF-8"):
        db.ensure_clinician(bad)


def test_an_in_memory_store_writes_no_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    with Store(":memory:") as store:
        store.ensure_patient("P001")
    assert list(tmp_path.iterdir()) == []


def test_a_new_store_file_is_private(tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        with Store(tmp_path / "new.db"):
            pass
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "new.db").stat().st_mode) == 0o600
