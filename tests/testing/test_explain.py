"""`clarc explain`: matches with bindings, why-not per element, --watch on a journal."""

from __future__ import annotations

import json
from pathlib import Path

from clarc.cli import main
from clarc.dsr import JournalWriter, load_snapshot
from clarc.grammar.loader import load_grammar
from clarc.testing.explain import explain

ROOT = Path(__file__).resolve().parents[2]
DESIGN = ROOT / "tests" / "data" / "design"  # DESIGN.md's examples, verbatim
SPEECH = DESIGN / "speech.yaml"
SNAPS = DESIGN / "tests" / "snapshots"


def test_matches_and_why_not(capsys):
    assert main(["explain", str(SPEECH), str(SNAPS / "waiting.yaml")]) == 0
    out = capsys.readouterr().out
    assert "start_speaking (" in out and "no match" in out
    assert "edge 'robot -is_not-> speaking': 2 -> 0  <- why not" in out
    assert "got_answer (" in out and "$person = 'person'" in out and "fires when event answer" in out


def test_explanation_counts_partial_matches(ontology):
    g = load_snapshot(SNAPS / "idle.yaml", ontology=ontology)
    rule = load_grammar(SPEECH).rule("start_speaking")
    ex = explain(g, rule)
    assert ex.failed is not None and ex.failed.what.startswith("guard")
    assert ex.failed.reached == 1 and ex.matches == 0
    g.update_edge("test", "part", "is_in", text="Hello")
    assert explain(g, rule).failed is None and explain(g, rule).matches == 1


def test_watch_replays_a_journal_as_json_lines(tmp_path, ontology, capsys):
    g = load_snapshot(SNAPS / "idle.yaml", ontology=ontology)
    path = tmp_path / "journal.jsonl"
    with JournalWriter(path).attach(g):
        g.update_edge("test", "part", "is_in", text="Do you need help to eat?")
        with g.transaction(agent="speech"):
            g.delete_edge("robot", "speaking", "is_not")
            g.insert_or_assign_edge("robot", "speaking", "is")
    assert main(["explain", str(SPEECH), "--watch", str(path), "--rule", "start_speaking"]) == 0
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert [(x["change"], x["rule"]) for x in lines] == [("appeared", "start_speaking"),
                                                         ("disappeared", "start_speaking")]
    assert lines[0]["bindings"]["text"] == "Do you need help to eat?" and lines[1]["agent"] == "speech"


def test_explain_usage_errors(capsys):
    assert main(["explain", str(SPEECH), str(SNAPS / "idle.yaml"), "--rule", "nope"]) == 2
    assert main(["explain", str(SPEECH)]) == 2
    assert main(["explain", str(SPEECH), "--watch", "/nonexistent.jsonl"]) == 2
    assert "Traceback" not in capsys.readouterr().err
