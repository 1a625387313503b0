"""Contingencies at awkward moments: the patient leaving mid-wait, again and again; Ctrl-C."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from clarc.errors import UsageError
from clarc.session.engine import SessionConfig, SessionEngine, _lock
from clarc.session.scenario import loads_scenario

LEAVES = """
scenario: leaves
protocol: barthel
default: {{answer: best, by: voice, after: 2s}}
items:
  bathing: {{answer: 1, by: touch, after: 3s}}
  grooming: {{silent: true, then: {{answer: 2, by: voice}}}}
  dressing: {{command: help, then: {{answer: 2, by: tablet}}}}
events:
  - {{at: {at}s, leaves_view: {away}s}}
"""


def run(text, tmp_path, **config):
    return SessionEngine(SessionConfig(scenario=loads_scenario(text), out=tmp_path / "out", db=None,
                                       **config)).run().results


# Moments a review found where a wait was cut short by the patient leaving
# (an answer already said was lost, and the item skipped).
@pytest.mark.parametrize("at, away", [(68.0, 3), (82.0, 20), (148.5, 3), (148.5, 20), (40.0, 20)])
def test_leaving_at_any_moment_costs_no_answer_and_no_try(at, away, tmp_path):
    res = run(LEAVES.format(at=at, away=away), tmp_path)
    assert res["status"] == "done" and res["answered"] == 10 and res["patient_lost"] == 1
    tries = {k: v["tries"] for k, v in res["items"].items()}
    assert tries == {**{k: 1 for k in tries}, "grooming": 2}
    assert (res["items"]["bathing"]["option"], res["items"]["grooming"]["option"],
            res["items"]["dressing"]["option"]) == (1, 2, 2)


def test_every_absence_gets_its_own_call_backs(tmp_path):
    res = run("""
scenario: three-absences
protocol: barthel
default: {answer: best, by: voice, after: 2s}
events:
  - {at: 40s, leaves_view: 100s}
  - {at: 3m30s, leaves_view: 100s}
  - {at: 6m, leaves_view: 60s}
""", tmp_path)
    assert res["status"] == "done" and res["answered"] == 10 and res["patient_lost"] == 3
    assert res["total"] == 100 and res["band"] == "independent"


def test_an_incomplete_test_is_not_given_a_band(tmp_path):
    res = run("scenario: one-skip\ndefault: {answer: best}\nitems:\n  stairs: {silent: true}\n", tmp_path)
    assert res["total"] == 90 and res["band"] is None
    assert res["band_note"].startswith("not interpreted: 1 of 10 items have no answer")


def test_one_session_directory_one_robot(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "journal.jsonl").write_text("")
    held = _lock(out)
    try:
        with pytest.raises(UsageError, match="a session is running"):
            SessionEngine(SessionConfig(out=out, db=None)).resume()
    finally:
        held.close()


def test_ctrl_c_leaves_a_session_that_resumes(tmp_path):
    out, db = tmp_path / "run", tmp_path / "cga.db"
    proc = subprocess.Popen([sys.executable, "-m", "clarc.cli", "run", "--scenario", "cooperative",
                             "--out", str(out), "--db", str(db), "--quiet", "--speed", "40"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            # Ctrl-C as at a terminal, even when the tests run in the background
                            # (where a shell starts them with SIGINT ignored, and so Python would)
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    journal = out / "journal.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if journal.exists() and journal.read_text().count('"rule": "record_answer", "phase": "done"') >= 3:
            break
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGINT)
    assert proc.wait(timeout=60) == 130
    partial = json.loads((out / "results.json").read_text())
    assert partial["status"] == "interrupted" and "Ctrl-C" in partial["reason"]
    # Resumed from another directory: the journal knows its store and scenario.
    resumed = subprocess.run([sys.executable, "-m", "clarc.cli", "run", "--resume", str(out.resolve()),
                              "--quiet", "--json"], capture_output=True, text=True, timeout=300,
                             cwd=str(Path("/")))
    assert resumed.returncode == 0, resumed.stderr
    results = json.loads(resumed.stdout)
    assert results["status"] == "done" and results["answered"] == 10 and results["total"] == 95
    from clarc.session.store import Store
    with Store(db) as store:
        (row,) = store.sessions()
        assert row["status"] == "done" and row["total"] == 95
