"""Falls: the body tracker sees the patient on the floor, the Safety agent calls the
clinician and pauses the test, and it goes on only once the clinician has
acknowledged the call (here with ``clarc sessions ack`` on the store, while a
paced session waits)."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

from hal.body import SimBodyTracker
from hal.clock import VirtualClock

CLARC = [sys.executable, "-m", "clarc"]


def test_a_fallen_person_lies_on_the_floor_where_they_were() -> None:
    body = SimBodyTracker(clock=VirtualClock(0.0), camera_height=1.0)
    body.play([("sitting", 1.0), ("fallen", 10.0)])
    seated, fallen = body.joints(0.5), body.joints(5.0)
    assert seated is not None and fallen is not None
    assert seated["head"][1] > 0.0  # above the camera's height, sitting
    assert all(-1.0 < y < -0.8 for _, y, _ in fallen.values())  # every joint near the floor
    assert body.phase_at(5.0) == "fallen"


def test_the_test_waits_for_the_clinicians_acknowledgement_in_the_store(tmp_path: Path) -> None:
    scenario = tmp_path / "falls.yaml"
    scenario.write_text("scenario: fall-and-wait\nprotocol: barthel\npatient: {id: P1, name: Rosa}\n"
                        "default: {answer: best, by: voice, after: 2s}\nevents:\n  - {at: 40s, falls: true}\n")
    out, db = tmp_path / "run", tmp_path / "cga.db"
    session = subprocess.Popen(CLARC + ["run", "--scenario", str(scenario), "--out", str(out), "--db", str(db),
                                        "--speed", "20", "--json"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    try:
        journal = out / "journal.jsonl"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not (journal.is_file() and '"event": "paused"' in journal.read_text()):
            time.sleep(0.1)
        assert '"event": "paused"' in journal.read_text()
        time.sleep(1.0)  # 20 s of session time: still paused, nothing more asked
        asked = journal.read_text().count('"rule": "ask", "phase": "done"')
        time.sleep(1.0)
        assert journal.read_text().count('"rule": "ask", "phase": "done"') == asked
        ack = subprocess.run(CLARC + ["sessions", "ack", "1", "--db", str(db)], capture_output=True, text=True,
                             timeout=60)
        assert ack.returncode == 0 and "1 message(s) acknowledged" in ack.stdout, ack.stderr
        stdout, stderr = session.communicate(timeout=240)
    finally:
        session.kill()
    assert session.returncode == 0, stderr[-2000:]
    res = json.loads(stdout)
    assert res["status"] == "done" and res["answered"] == 10
    (fall,) = res["falls"]
    assert fall["time"] == 40.0 and fall["acknowledged"] and fall["acknowledged_at"] > 42.0
    assert [c["reason"] for c in res["clinician_calls"]] == ["the patient has fallen"]
    report = (out / "report.html").read_text()
    assert "Fall at 00:40.0: the clinician was called at once and the test paused" in report
    show = subprocess.run(CLARC + ["sessions", "show", "1", "--db", str(db)], capture_output=True, text=True,
                          timeout=60)
    assert "fall at 40.0 s; clinician acknowledged at" in show.stdout


def test_a_fall_event_is_written_with_true_and_refused_otherwise_at_its_line() -> None:
    import pytest

    from clarc.session.scenario import ScenarioError, loads_scenario
    ok = loads_scenario("scenario: f\nevents:\n  - {at: 40s, falls: true}\n  - {at: 2m, clinician_ack: true}\n")
    assert [(e.kind, e.at) for e in ok.events] == [("falls", 40.0), ("clinician_ack", 120.0)]
    with pytest.raises(ScenarioError, match="falls takes true") as e:
        loads_scenario("scenario: f\nevents:\n  - {at: 40s, falls: 3s}\n")
    assert e.value.line == 3
