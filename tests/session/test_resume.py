"""A session killed mid-way (a real process, SIGKILL) resumes from its journal.

The run is paced (``--speed``) so that it can be killed in the middle; the
resumed session asks none of the items answered before the kill again and
keeps their answers.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from clarc.dsr.journal import read_records


def answered_in(journal: Path) -> list[str]:
    out = []
    for line in journal.read_text(encoding="utf-8").splitlines():
        if '"record_answer"' in line and '"phase": "done"' in line:
            out.append(json.loads(line)["bindings"]["item"])
    return out


def test_a_killed_session_resumes_without_asking_answered_items_again(tmp_path):
    out = tmp_path / "run"
    db = tmp_path / "cga.db"
    cmd = [sys.executable, "-m", "clarc.cli", "run", "--scenario", "cooperative", "--out", str(out),
           "--db", str(db), "--quiet", "--speed", "40"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    journal = out / "journal.jsonl"
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if journal.exists() and len(answered_in(journal)) >= 3:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the session ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    before = answered_in(journal)
    assert 3 <= len(before) < 10
    assert not (out / "results.json").exists()

    resumed = subprocess.run([sys.executable, "-m", "clarc.cli", "run", "--resume", str(out), "--quiet",
                              "--json"], capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    results = json.loads(resumed.stdout)
    assert results["status"] == "done" and results["answered"] == 10
    records = [r for _, r in read_records(journal)]
    resume_at = next(i for i, r in enumerate(records) if r.get("kind") == "session" and r.get("event") == "resume")
    asked_after = [r["bindings"]["item"] for r in records[resume_at:]
                   if r.get("kind") == "firing" and r.get("rule") == "ask" and r.get("phase") == "done"]
    assert not set(asked_after) & set(before), "an item answered before the kill was asked again"
    # The answers given before the kill are the ones in the results (the scenario's).
    assert results["items"]["feeding"] == {"status": "answered", "option": 3, "score": 10, "by": "voice",
                                           "who": "patient", "tries": 1}
    assert results["total"] == 95
    # The store has the one session, done.
    from clarc.session.store import Store
    with Store(db) as store:
        (row,) = store.sessions()
        assert row["status"] == "done" and row["total"] == 95


def test_a_journal_cut_by_the_crash_is_cut_back_to_its_last_whole_record(tmp_path):
    from clarc.session.resume import _records

    whole = '{"kind": "x", "time": 1.0, "a": {"b": 1}}\n'
    cut = tmp_path / "cut.jsonl"
    cut.write_text(whole + '{"kind": "x", "time": 2.0, "a": {"b": 1}')  # cut just after an inner }
    assert [r["time"] for _, r in _records(cut)] == [1.0]
    assert cut.read_text() == whole
    unterminated = tmp_path / "nonl.jsonl"
    unterminated.write_text(whole + '{"kind": "x", "time": 2.0}')  # whole, only the newline is missing
    assert [r["time"] for _, r in _records(unterminated)] == [1.0, 2.0]
    with unterminated.open("a") as f:  # what the resumed session appends starts a line of its own
        f.write('{"kind": "x", "time": 3.0}\n')
    assert [r["time"] for _, r in _records(unterminated)] == [1.0, 2.0, 3.0]
