"""Agents a user adds without Python, in real sessions: ``clarc run --agent`` and a
project's ``[tool.clarc.agents]`` (README's "Adding an agent", examples/absence_watch)."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest

from clarc.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "absence_watch"

pytestmark = pytest.mark.slow

# Written here, on the fly: nothing of it exists in the package.
DOOR_WATCH = """\
agent: door_watch
rules:
  - name: patient_gone
    description: the robot lost the patient
    match: {nodes: {robot: robot, person: person}}
    before: ["robot -lost-> person"]
    action: call_clinician(reason='Carlos walked out of view')
    after: ["robot -lost-> person"]
  - name: first_answer
    match:
      nodes: {item: item}
      where: "$item.status == 'answered' and $item.order == 1"
    action: note(text='first answer ' + $item.id)
"""


def records(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "journal.jsonl").read_text().splitlines()]


def test_run_agent_makes_its_rules_fire_in_a_real_session(tmp_path, capsys):
    grammar = tmp_path / "door_watch.yaml"
    grammar.write_text(DOOR_WATCH)
    out, db = tmp_path / "run", tmp_path / "cga.db"
    code = main(["run", "--scenario", "leaves_then_returns", "--agent", str(grammar),
                 "--out", str(out), "--db", str(db), "--quiet"])
    assert code == 0, capsys.readouterr().err
    recs = records(out)
    assert recs[0]["agents"] == [str(grammar)]  # in the header: a resume runs it too
    mine = [(r["rule"], r["phase"]) for r in recs if r.get("kind") == "firing" and r["agent"] == "door_watch"]
    assert mine == [("first_answer", "start"), ("first_answer", "done"),
                    ("patient_gone", "start"), ("patient_gone", "done")]
    assert [r["text"] for r in recs if r.get("kind") == "note"] == ["first answer feeding"]
    results = json.loads((out / "results.json").read_text())
    (call,) = results["clinician_calls"]
    assert (call["agent"], call["rule"], call["reason"]) == ("door_watch", "patient_gone",
                                                             "Carlos walked out of view")
    assert results["clinician_called"] is True
    assert "Carlos walked out of view (by door_watch)" in (out / "report.html").read_text()
    with sqlite3.connect(db) as c:
        messages = [m for (m,) in c.execute("select message from notifications")]
    assert any("Carlos walked out of view" in m for m in messages)
    assert "clinician called at" in capsys.readouterr().out


def test_a_broken_added_agent_stops_the_run_before_it_starts(tmp_path, capsys):
    grammar = tmp_path / "bad.yaml"
    grammar.write_text(DOOR_WATCH.replace("call_clinician(reason='Carlos walked out of view')", "dance()"))
    out = tmp_path / "run"
    code = main(["run", "--agent", str(grammar), "--out", str(out), "--db", str(tmp_path / "cga.db"),
                 "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert f"{grammar}:1:1: agent 'door_watch'" in err and "uses action 'dance'" in err
    assert "Traceback" not in err
    assert not (out / "journal.jsonl").exists()  # no session was started
    assert not (tmp_path / "cga.db").exists() or not sqlite3.connect(tmp_path / "cga.db").execute(
        "select count(*) from sessions").fetchone()[0]


def test_the_example_project_adds_its_agent_to_every_session(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(EXAMPLE)
    assert main(["lint", "grammars/"]) == 0
    assert main(["test", "grammars/tests/"]) == 0
    out = tmp_path / "run"
    assert main(["run", "--scenario", "leaves_then_returns", "--out", str(out),
                 "--db", str(tmp_path / "cga.db"), "--quiet"]) == 0
    recs = records(out)
    fired = {r["rule"] for r in recs if r.get("kind") == "firing" and r["agent"] == "absence_watch"}
    assert fired == {"patient_out_of_view", "item_skipped"}
    assert [r["text"] for r in recs if r.get("kind") == "note" and r["agent"] == "absence_watch"] \
        == ["skipped grooming"]
    results = json.loads((out / "results.json").read_text())
    assert [c["reason"] for c in results["clinician_calls"]] == ["the patient is out of view"]


def test_lint_says_an_unknown_agent_name_with_a_did_you_mean(tmp_path, capsys):
    g = tmp_path / "speach.yaml"
    g.write_text(DOOR_WATCH.replace("agent: door_watch", "agent: speach"))
    assert main(["lint", str(g)]) == 1
    out = capsys.readouterr().out
    assert f"{g}:1:8: C306 error: no agent 'speach' is declared (did you mean 'speech'?)" in out
    # Declared for the run, the same file is clean of C306 and its actions are checked.
    assert main(["lint", "--agent", str(g)]) == 0


LOOPER = """\
agent: looper
rules:
  - name: begin
    match: {nodes: {robot: robot}}
    after: ["robot {battery: 0.5}"]
  - name: flip
    match: {nodes: {robot: robot}}
    before: ["robot {battery: 0.5}"]
    after: ["robot {battery: 0.6}"]
  - name: flop
    match: {nodes: {robot: robot}}
    before: ["robot {battery: 0.6}"]
    after: ["robot {battery: 0.5}"]
"""


def test_an_added_agent_whose_rules_loop_is_stopped_and_the_session_goes_on(tmp_path):
    grammar = tmp_path / "looper.yaml"
    grammar.write_text(LOOPER)  # flip and flop re-enable each other, forever
    out = tmp_path / "run"
    assert main(["run", "--agent", str(grammar), "--out", str(out), "--db", "none", "--quiet"]) == 0
    recs = records(out)
    fired = [r for r in recs if r.get("kind") == "firing" and r["agent"] == "looper"]
    assert 1000 <= len(fired) <= 3 * 1000  # stopped at its 1000th firing in one second
    (stop,) = [r for r in recs if r.get("phase") == "runaway"]
    assert stop["agent"] == "looper" and stop["rule"] == "flip, flop"
    results = json.loads((out / "results.json").read_text())
    assert results["status"] == "done" and results["answered"] == 10  # the session went on
    assert results["agents_stopped"] == [{"agent": "looper", "time": 0.0, "rules": "flip, flop"}]
    assert "Agents stopped, their rules re-enabling themselves: looper (flip, flop)" in \
        (out / "report.html").read_text()


def test_a_declared_agent_hears_the_devices_it_needs(tmp_path, monkeypatch):
    (tmp_path / "grammars").mkdir()
    (tmp_path / "grammars" / "touch_log.yaml").write_text("""\
agent: touch_log
rules:
  - name: touched
    on: touched(option=$option)
    match: {nodes: {robot: robot}}
    action: note(text='the patient touched the panel')
""")
    (tmp_path / "pyproject.toml").write_text(
        '[tool.clarc.agents.touch_log]\ngrammar = "grammars/touch_log.yaml"\nneeds = ["panel"]\n')
    monkeypatch.chdir(tmp_path)
    assert main(["lint", "grammars/"]) == 0  # touched is an event of the panel it needs
    out = tmp_path / "run"
    assert main(["run", "--scenario", "touch_and_tablet", "--out", str(out), "--db", "none", "--quiet"]) == 0
    panel_touches = [r for r in records(out) if r.get("kind") == "patient" and "on the panel" in str(r)]
    notes = [r for r in records(out) if r.get("kind") == "note" and r["agent"] == "touch_log"]
    assert panel_touches and len(notes) == len(panel_touches)
