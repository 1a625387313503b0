"""The plan's states are enums whose strings are those of the DSR and the journal."""

from __future__ import annotations

import pytest

from clarc.pelea.executive import PlanStatus, Progress, StepState
from tests.pelea.test_executive import Session


@pytest.fixture
def session(ontology, tmp_path):
    s = Session(ontology, tmp_path)
    yield s
    s.rt.close()


def test_the_states_compare_and_print_as_their_strings() -> None:
    assert Progress().status is PlanStatus.IDLE == "idle"
    assert [str(s) for s in PlanStatus] == ["idle", "running", "finished", "failed"]
    assert [f"{s}" for s in StepState] == ["pending", "running", "done"]
    assert PlanStatus("finished") is PlanStatus.FINISHED


def test_the_dsr_and_the_journal_hold_plain_strings(session: Session) -> None:
    session.devices["asr"].script([{"answer": 3, "after": 1.0}, {"answer": 2, "after": 1.0},
                                   {"answer": 1, "after": 1.0}])
    session.run()
    assert session.pelea.progress.status is PlanStatus.FINISHED and session.ended == ["finished"]
    status = session.g.get_node("plan").attrs["status"]
    assert type(status) is str and status == "finished"
    states = [e.attrs["state"] for e in session.g.get_edges("plan", label="step")]
    assert states and all(type(s) is str and s == "done" for s in states)
    plans = [r for r in session.rt.records() if r["kind"] == "plan"]
    assert [r["event"] for r in plans if r["event"] not in ("step",)] == ["planned", "finished"]
    assert all(type(r["event"]) is str for r in plans)
    assert {r["state"] for r in plans if r["event"] == "step"} == {"done"}
