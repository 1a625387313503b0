"""Why not, with values: what the element that stopped a match saw instead
(`clarc explain`, the why-not of `clarc test`), and `--watch` on the journal's time."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from clarc.cli import main
from clarc.dsr import JournalWriter, loads_snapshot
from clarc.grammar.loader import loads_grammar
from clarc.testing.explain import explain

SCENE = """dsr: 1
nodes:
  robot:     {type: robot}
  person:    {type: person, attrs: {posture: sitting, age: old}}
  speaking:  {type: status}
  answer:    {type: status}
  test:      {type: test}
  part:      {type: test_part, attrs: {kind: greet}}
edges:
  - robot -is-> speaking
  - robot -is_with-> person
  - person -waiting-> answer
  - test -is_in-> part {kind: greet, text: Hello}
"""


def saw(rule_yaml: str, scene: str = SCENE) -> tuple[str, ...]:
    """What the element that stopped ``rule_yaml``'s match saw, on ``scene``."""
    rule = loads_grammar("agent: a\nrules:\n" + rule_yaml).rules[0]
    ex = explain(loads_snapshot(scene), rule)
    assert ex.failed is not None, "the rule matches"
    return ex.failed.saw


def test_a_guard_shows_each_value_it_read_and_the_part_that_is_false():
    assert saw("""  - name: fell
    match:
      nodes: {person: person, test: test}
      where: "$person.posture == 'fallen' and $test.paused != true"
""") == ("saw $person.posture = 'sitting', $test.paused = null", "false: $person.posture == 'fallen'")


def test_a_guard_over_several_partial_matches_says_which_is_which():
    scene = SCENE.replace("  speaking:", "  nurse:     {type: person, attrs: {posture: standing}}\n  speaking:")
    lines = saw("""  - name: fell
    match: {nodes: {person: person}, where: "$person.posture == 'fallen'"}
""", scene)
    assert lines == ("with $person = 'person': saw $person.posture = 'sitting'",
                     "with $person = 'nurse': saw $person.posture = 'standing'")


def test_a_guard_that_cannot_be_evaluated_says_why():
    lines = saw("""  - name: old
    match: {nodes: {person: person}, where: "$person.age > 80"}
""")
    assert lines[0] == "saw $person.age = 'old'"
    assert lines[1].startswith("the guard cannot be evaluated:") and "str" in lines[1]


def test_a_missing_edge_shows_the_edges_that_exist_instead():
    lines = saw("""  - name: done
    match: {nodes: {robot: robot, speaking: {type: status, name: speaking}}}
    before: ["robot -finish-> speaking"]
""")
    assert lines == ("robot -is-> speaking exists instead",)


def test_an_edge_to_another_node_is_shown_too():
    lines = saw("""  - name: with
    match: {nodes: {robot: robot, answer: {type: status, name: answer}}}
    before: ["robot -is-> answer"]
""")
    assert lines == ("robot -is-> speaking exists instead (to speaking, not answer)",)


def test_an_edge_whose_attribute_differs_shows_its_value():
    lines = saw("""  - name: question
    match:
      nodes: {test: test, part: test_part}
      edges: ["test -is_in-> part {kind: 'question'}"]
""")
    assert lines == ("test -is_in-> part exists, but kind = 'greet', not 'question'",)


def test_a_node_attribute_test_shows_the_actual_value():
    lines = saw("""  - name: question
    match: {nodes: {part: {type: test_part, attrs: {kind: question, open: true}}}}
""")
    assert lines == ("node 'part': kind = 'greet', not 'question'; it has no attribute 'open'",)


def test_a_missing_node_type_or_name():
    assert saw("""  - name: call
    match: {nodes: {clinician: clinician}}
""") == ("no node of type 'clinician' in the graph",)
    assert saw("""  - name: help
    match: {nodes: {help: {type: status, name: help}}}
""") == ("no node of type 'status' is named 'help' (there are 'speaking', 'answer')",)


def test_a_negation_that_holds_shows_what_it_found():
    assert saw("""  - name: quiet
    match:
      nodes: {person: person, answer: {type: status, name: answer}}
      not: ["person -waiting-> answer"]
""") == ("person -waiting-> answer exists",)
    assert saw("""  - name: quiet
    match: {nodes: {robot: robot, speaking: {type: status, name: speaking}}}
    before: ["!robot -is-> speaking"]
""") == ("robot -is-> speaking exists",)


def test_explain_prints_what_the_failed_element_saw(tmp_path, capsys):
    (tmp_path / "g.yaml").write_text("""agent: safety
rules:
  - name: fell
    match:
      nodes: {person: person, test: test}
      where: "$person.posture == 'fallen' and $test.paused != true"
""")
    (tmp_path / "s.yaml").write_text(SCENE)
    assert main(["explain", str(tmp_path / "g.yaml"), str(tmp_path / "s.yaml")]) == 0
    out = capsys.readouterr().out.splitlines()
    at = next(i for i, line in enumerate(out) if "<- why not" in line)
    assert "guard where:" in out[at]
    assert out[at + 1].strip() == "saw $person.posture = 'sitting', $test.paused = null"
    assert out[at + 2].strip() == "false: $person.posture == 'fallen'"


TIMED = """agent: a
rules:
  - name: rewrite
    match: {nodes: {test: test, part: test_part}, edges: ["test -is_in-> part {text: 'first'}"]}
    for: 2s
    after: ["test -is_in-> part {text: 'second'}"]
  - name: quiet
    match: {nodes: {test: test, part: test_part}, edges: ["test -is_in-> part {text: $text}"]}
    for: 10s
    after: ["part {done: true}"]
  - name: fell
    match: {nodes: {person: person}, where: "$person.posture == 'fallen'"}
"""


def test_clarc_tests_why_not_shows_values_and_timers(tmp_path, capsys):
    (tmp_path / "a.yaml").write_text(TIMED)
    (tmp_path / "t.test.yaml").write_text("""grammar: a.yaml
cases:
  - name: the timer started again
    given:
      dsr: 1
      nodes: {test: {type: test}, part: {type: test_part}, person: {type: person, attrs: {posture: sitting}}}
      edges: ["test -is_in-> part {text: first}"]
    advance: 5s
    expect: {fires: [rewrite, quiet, fell]}
""")
    assert main(["test", str(tmp_path / "t.test.yaml")]) == 1
    out = capsys.readouterr().out
    # quiet binds $text: the rewrite at 2 s made it a new match, whose 10 s started then.
    assert ("why not quiet: its pattern matches, but it must hold for 10s (advance: 5s); it has held "
            "3s, 7s remaining (it matched anew at t=2s") in out
    assert "why not fell (in the final state)" in out and "saw $person.posture = 'sitting'" in out


class FakeClock:
    """A graph's clock that says what the test wants: the journal's times."""

    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture
def journal(tmp_path: Path) -> Path:
    clock = FakeClock()
    g = loads_snapshot("""dsr: 1
nodes: {test: {type: test}, part: {type: test_part}}
edges: ["test -is_in-> part {text: ''}"]
""")
    g.clock = clock
    path = tmp_path / "journal.jsonl"
    with JournalWriter(path).attach(g):
        clock.t = 100.0
        g.update_edge("test", "part", "is_in", text="first")
        clock.t = 103.5
        with g.transaction(agent="pelea"):
            g.update_edge("test", "part", "is_in", text="second")
    return path


def test_watch_prints_the_journals_time_and_for_timers(tmp_path, journal, capsys):
    (tmp_path / "a.yaml").write_text(TIMED)
    assert main(["explain", str(tmp_path / "a.yaml"), "--watch", str(journal), "--rule", "quiet"]) == 0
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert [(x["change"], x["time"], x["bindings"]["text"]) for x in lines] == [
        ("appeared", 0.0, ""), ("disappeared", 100.0, ""), ("appeared", 100.0, "first"),
        ("disappeared", 103.5, "first"), ("appeared", 103.5, "second")]
    # ... not the wall clock of the replay:
    assert all(abs(x["time"] - time.time()) > 3600 for x in lines)
    assert lines[1]["held"] == 100.0 and lines[2]["due"] == 110.0 and lines[4]["due"] == 113.5
    assert lines[3]["held"] == 3.5 and lines[3]["remaining"] == 6.5 and lines[3]["agent"] == "pelea"


def test_watch_into_a_closed_pipe_ends_quietly(tmp_path):
    (tmp_path / "a.yaml").write_text(TIMED)
    g = loads_snapshot("dsr: 1\nnodes: {test: {type: test}, part: {type: test_part}}\n"
                       "edges: [\"test -is_in-> part {text: ''}\"]\n")
    path = tmp_path / "journal.jsonl"
    with JournalWriter(path).attach(g):
        for i in range(3000):  # far more lines than a pipe holds: the writer must block
            g.update_edge("test", "part", "is_in", text=f"sentence {i}")
    p = subprocess.Popen([sys.executable, "-m", "clarc", "explain", str(tmp_path / "a.yaml"),
                          "--watch", str(path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert p.stdout is not None and p.stderr is not None
    assert json.loads(p.stdout.readline())["rule"] == "quiet"
    p.stdout.close()  # `| head -1`
    err = p.stderr.read().decode()
    assert p.wait(timeout=60) == 0, err
    assert "Broken pipe" not in err and "Traceback" not in err and "failed" not in err


def test_watch_checks_against_the_ontology_above_the_grammar(tmp_path, capsys):
    onto = (Path(__file__).resolve().parents[2] / "rules" / "ontology.yaml").as_posix()
    project = tmp_path / "project"
    project.mkdir()
    (project / "pyproject.toml").write_text(f'[tool.clarc]\nontology = "{onto}"\n')
    (project / "a.yaml").write_text(TIMED)
    runs = tmp_path / "runs" / "a"  # a session's folder, outside the project
    runs.mkdir(parents=True)
    path = runs / "journal.jsonl"
    g = loads_snapshot("dsr: 1\nnodes: {test: {type: test}, part: {type: test_part}}\n")
    with JournalWriter(path).attach(g):
        g.insert_node("r", "robto")  # the ontology has no such type
    assert main(["explain", str(project / "a.yaml"), "--watch", str(path)]) == 2
    err = capsys.readouterr().err
    assert (f"note: checking the journal against the ontology {onto} (configured above the grammar "
            f"{project / 'a.yaml'})") in err
    assert "did you mean 'robot'" in err and f"{path}:" in err and "Traceback" not in err
    # No ontology above the grammar: the journal's project's, and said so.
    (project / "pyproject.toml").rename(tmp_path / "runs" / "pyproject.toml")
    assert main(["explain", str(project / "a.yaml"), "--watch", str(path)]) == 2
    assert f"(configured above the journal {path})" in capsys.readouterr().err
    (tmp_path / "runs" / "pyproject.toml").unlink()
    assert main(["explain", str(project / "a.yaml"), "--watch", str(path)]) == 0
    assert (f"no [tool.clarc] ontology configured above the grammar {project / 'a.yaml'} or the journal "
            f"{path}: ontology checks are off") in capsys.readouterr().err
