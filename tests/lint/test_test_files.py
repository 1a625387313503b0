"""Lint of rule-test files: the checks of grammars apply to their expectations and
inline snapshots too, and what an expectation names must exist."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from clarc.cli import main

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """A project with the real ontology, the speech and PELEA grammars and a snapshot."""
    (tmp_path / "rules").mkdir()
    shutil.copy(ROOT / "rules" / "ontology.yaml", tmp_path / "rules" / "ontology.yaml")
    (tmp_path / "grammars" / "tests" / "snapshots").mkdir(parents=True)
    for name in ("speech.yaml", "pelea.yaml"):
        shutil.copy(ROOT / "grammars" / name, tmp_path / "grammars" / name)
    shutil.copy(ROOT / "grammars" / "tests" / "snapshots" / "item.yaml",
                tmp_path / "grammars" / "tests" / "snapshots" / "item.yaml")
    (tmp_path / "pyproject.toml").write_text('[tool.clarc]\nontology = "rules/ontology.yaml"\n')
    return tmp_path


def lint_test(capsys, project: Path, text: str) -> list[dict]:
    f = project / "grammars" / "tests" / "speech.test.yaml"
    f.write_text(text)
    main(["lint", "--format", "json", str(f)])
    return json.loads(capsys.readouterr().out)


def at(text: str, needle: str) -> tuple[int, int]:
    i = text.index(needle)
    return text.count("\n", 0, i) + 1, i - (text.rfind("\n", 0, i) + 1) + 1


GOOD = """grammar: ../speech.yaml
cases:
  - name: says the question
    given: snapshots/item.yaml
    fail: [listen]
    events: ["answer(value=2)"]
    expect:
      fires: [start_speaking, {await_answer: {text: "Do you need help to eat?"}}]
      not_fires: [no_answer]
      actions: [{say: {text: "Do you need help to eat?"}}, listen]
      during: ["robot -is-> speaking", "!robot -is_not-> speaking"]
      after: ["robot -finish-> speaking", "part {spoken: 'Do you need help to eat?'}"]
  - name: an inline snapshot
    given:
      dsr: 1
      nodes:
        robot: {type: robot}
        person: {type: person, attrs: {name: Carlos}}
        speaking: {type: status}
      edges: ["robot -is_with-> person", "robot -is_not-> speaking"]
    expect: {fires: []}
"""

# (what to replace in GOOD, with what, the code, the text its mark is at)
PLANTED = [
    ("fail: [listen]", "fail: [lisen]", "C303", "lisen]"),
    ('"answer(value=2)"', '"anwser(value=2)"', "C304", "anwser"),
    ('"answer(value=2)"', '"answer(valeu=2)"', "C305", "answer(valeu"),
    ("{say: {text:", "{say: {txt:", "C305", "{say: {txt"),
    ("fires: [start_speaking,", "fires: [start_speeking,", "C504", "start_speeking"),
    ("{await_answer: {text:", "{await_answer: {txt:", "C504", "{await_answer: {txt"),
    ("not_fires: [no_answer]", "not_fires: [no_anwser]", "C504", "no_anwser"),
    ('"robot -is-> speaking", "!robot', '"robot -iss-> speaking", "!robot', "C202", "robot -iss->"),
    ('"robot -finish-> speaking"', '"robot -finish-> speeking"', "C504", "robot -finish-> speeking"),
    ('"robot -finish-> speaking"', '"robot -finish-> speaking {x: 1}"', "C203", "robot -finish-> speaking {x"),
    ("part {spoken:", "part {spokn:", "C203", "part {spokn"),
    ('"robot -finish-> speaking"', '"speaking -finish-> robot"', "C204", "speaking -finish-> robot"),
    ('"!robot -is_not-> speaking"', '"robot -is_not-> speaking"', "C205", "robot -is_not-> speaking\"]"),
    ("robot: {type: robot}", "robot: {type: robott}", "C201", "{type: robott}"),
    ("attrs: {name: Carlos}", "attrs: {nme: Carlos}", "C203", "{type: person, attrs: {nme"),
    ('"robot -is_with-> person", "robot -is_not', '"robot -is_with-> person", "robot -isnot',
     "C202", "robot -isnot"),
    ('"robot -is_with-> person"', '"person -is_with-> robot"', "C204", "person -is_with-> robot"),
    ('"robot -is_with-> person"', '"robot -is_with-> nobody"', "C503", "robot -is_with-> nobody"),
]


def test_the_good_test_file_is_clean(project, capsys):
    assert lint_test(capsys, project, GOOD) == []


@pytest.mark.parametrize("old, new, code, needle", PLANTED)
def test_a_planted_mistake_in_a_test_file_is_reported_where_it_is(project, capsys, old, new, code, needle):
    assert old in GOOD
    text = GOOD.replace(old, new, 1)
    diags = lint_test(capsys, project, text)
    # (a misspelt event argument is also a missing one: two diagnostics, one place)
    assert {(d["code"], d["line"], d["column"]) for d in diags} == {(code, *at(text, needle))}, diags
    assert diags[0]["severity"] == "error" and diags[0]["message"] and diags[0]["file"].endswith(
        "speech.test.yaml")


def test_a_test_of_several_agents_names_rules_by_agent(project, capsys):
    text = """grammars: [../speech.yaml, ../pelea.yaml]
cases:
  - name: both
    given: snapshots/item.yaml
    expect:
      fires: [speech.start_speaking, pelea.start_speaking]
      actions: [speech.say]
"""
    diags = lint_test(capsys, project, text)
    assert [(d["code"], d["line"], d["column"]) for d in diags] == \
        [("C504", *at(text, "pelea.start_speaking"))]
    assert "agent 'pelea' has no rule 'start_speaking'" in diags[0]["message"]
    fixed = text.replace("pelea.start_speaking", "speech.await_answer")
    assert lint_test(capsys, project, fixed) == []


def test_only_the_rule_tests_given_are_checked(project, capsys):
    """A broken test file that is not linted reports nothing."""
    (project / "grammars" / "tests" / "other.test.yaml").write_text(GOOD.replace("[listen]", "[lisen]"))
    f = project / "grammars" / "speech.yaml"
    assert main(["lint", "--format", "json", "--select", "C303", str(f)]) == 0
    assert json.loads(capsys.readouterr().out) == []


def test_the_hint_of_an_unknown_rule_of_an_agent_lists_that_agents_rules(project, capsys):
    text = """grammars: [../speech.yaml, ../pelea.yaml]
cases:
  - name: both
    given: snapshots/item.yaml
    expect: {fires: [speech.start_speakin]}
"""
    diags = lint_test(capsys, project, text)
    assert [d["code"] for d in diags] == ["C504"]
    assert "agent 'speech' has no rule 'start_speakin' (did you mean 'start_speaking'?)" in diags[0]["message"]
    assert diags[0]["hint"].startswith("rules of speech: ") and "pelea" not in diags[0]["hint"]
    assert "start_speaking" in diags[0]["hint"]


def test_an_action_called_with_other_arguments_names_each_signature_once(project, capsys):
    text = """grammar: ../pelea.yaml
cases:
  - name: scores
    given: snapshots/item.yaml
    expect: {actions: [{score: {item: feeding}}, {score: {}}]}
"""  # two rules of PELEA call score(item=..., heard=...)
    diags = [d for d in lint_test(capsys, project, text) if d["code"] == "C504"]
    assert [d["message"] for d in diags] == \
        ["actions: score is called with the arguments (heard, item), never (item)",
         "actions: score is called with the arguments (heard, item), never without arguments"]


def test_an_event_of_an_agent_that_hears_none(project, capsys):
    (project / "grammars" / "safety.yaml").write_text("""agent: safety
rules:
  - name: heard
    on: answer(value=$v)
    match: {nodes: {test: test}}
    after: ["test {current: $v}"]
""")
    main(["lint", "--format", "json", "--select", "C304", str(project / "grammars" / "safety.yaml")])
    diags = json.loads(capsys.readouterr().out)
    assert [(d["message"], d["hint"]) for d in diags] == \
        [("agent 'safety' hears no event 'answer'", "agent 'safety' has no events at all")]
