"""Lint that reasons about rules: rules that can never fire, scripts that fail
when they run, waits that start over, states that change nothing, rules that
re-enable themselves. Each mistake is reported at its line:col; the near miss
next to it is not."""

from __future__ import annotations

import doctest
import json
import shutil
from pathlib import Path

import pytest

from clarc.cli import main
from clarc.grammar.expr import parse_expr
from clarc.lint.checks import find
from clarc.lint.checks import guard_logic
from clarc.lint.checks.guard_logic import contradiction, describe

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """A project with the real ontology and the example snapshots (labels they hold)."""
    (tmp_path / "rules").mkdir()
    shutil.copy(ROOT / "rules" / "ontology.yaml", tmp_path / "rules" / "ontology.yaml")
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    (tmp_path / "grammars").mkdir()
    (tmp_path / "pyproject.toml").write_text('[tool.clarc]\nontology = "rules/ontology.yaml"\n')
    return tmp_path


def at(text: str, needle: str) -> tuple[int, int]:
    """(line, column), 1-based, of the first ``needle`` in ``text``."""
    i = text.index(needle)
    return text.count("\n", 0, i) + 1, i - (text.rfind("\n", 0, i) + 1) + 1


def lint(capsys, project: Path, text: str, code: str, name: str = "g.yaml") -> list[dict]:
    f = project / "grammars" / name
    f.write_text(text)
    main(["lint", "--format", "json", "--select", code, str(f)])
    return json.loads(capsys.readouterr().out)


def rule(body: str) -> str:
    return "agent: person\nrules:\n" + body


# ---------------------------------------------------------------- guards --

NEVER = [
    "$d > 2 and $d < 1",
    "$v == 'a' and $v == 'b'",
    "$n >= 3 and $n <= 2",
    "$s in ['a', 'b'] and $s == 'c'",
    "$n >= 3 and $n <= 3 and $n != 3",
    "not ($x < 3) and $x < 1",
    "($x > 2 or $x > 5) and $x < 1",
    "$x and not $x",
    "$x == '' and $x",
    "not $x and $x > 0",
    "$a < $b and not ($b > $a)",
    "2 < $x and $x < 1",
    "len($t) > 3 and len($t) < 2",
    "$x > 'b' and $x < 'a'",
    "$x > 2 and $x < 'z'",
    "$x in [1, 2] and $x not in [1, 2]",
    "$x == true and $x == 1",
    "not ($x > 2 or $x < 1) and $x == 3",
    "1 > 2",
    "$x < null",
]

MAYBE = [
    "$d > 2 or $d < 1",
    "$n >= 3 and $n <= 3",
    "$d > 2 and $d < 3",                       # 2.5
    "not ($x < 3) and not ($x >= 3)",          # NaN fails both comparisons
    "($x > 2 or $y) and $x < 1",
    "not $x and $x >= 0",                      # 0
    "$a < $b and $b <= $a",                    # two terms: not reasoned about together
    "$x > 'a' and $x < 'b'",
    "$x != 2 and $x != 3",
    "$x in [1, 2] and $x not in [1]",
    "$x == 1 and $x == 1.0",
    "not ($x > 2 and $x < 1)",
    "$text != '' and len($text) < 200",
    "$item.observe and ($item.review != true or len($value) == 0)",
    "$x in 'abc' and $x == 'b'",
]


@pytest.mark.parametrize("guard", NEVER)
def test_a_guard_no_value_satisfies_is_found(guard):
    found = contradiction(parse_expr(guard))
    assert found is not None and all(found.cores)


@pytest.mark.parametrize("guard", MAYBE)
def test_a_guard_some_value_satisfies_is_not_reported(guard):
    assert contradiction(parse_expr(guard)) is None


def test_the_guard_logic_examples_run():
    result = doctest.testmod(guard_logic)
    assert result.attempted > 0 and result.failed == 0


def test_the_reason_names_the_contradicting_comparisons():
    found = contradiction(parse_expr("$d > 2 and $n == 1 and $d < 1"))
    assert found is not None and len(found.cores) == 1
    assert describe(found.cores[0]) == "'$d < 1' contradicts '$d > 2'"


GUARD_RULE = rule("""  - name: close_by
    match:
      nodes: {robot: robot, person: person}
      where: "WHERE"
    before: ["robot -is_with-> person"]
    action: note(text='close')
""")


@pytest.mark.parametrize("guard, culprit, near_miss", [
    ("$person.distance > 2 and $person.distance < 1", "$person.distance < 1",
     "$person.distance > 1 and $person.distance < 2"),
    ("$person.posture == 'up' and $person.posture == 'fallen'", "$person.posture == 'fallen'",
     "$person.posture == 'up' or $person.posture == 'fallen'"),
    ("$person.distance >= 3 and $person.distance <= 2", "$person.distance <= 2",
     "$person.distance >= 2 and $person.distance <= 2"),
    ("$person.posture in ['up', 'sitting'] and $person.posture == 'fallen'",
     "$person.posture == 'fallen'", "$person.posture in ['up', 'fallen'] and $person.posture == 'fallen'"),
    ("not ($person.distance <= 2) and $person.distance < 1", "$person.distance < 1",
     "not ($person.distance <= 2) and not ($person.distance > 2)"),
])
def test_impossible_guard_at_the_comparison_that_contradicts(project, capsys, guard, culprit, near_miss):
    text = GUARD_RULE.replace("WHERE", guard)
    diags = lint(capsys, project, text, "C106")
    assert [(d["code"], d["line"], d["column"], d["severity"]) for d in diags] == \
        [("C106", *at(text, culprit), "error")]
    assert "can never hold" in diags[0]["message"] and repr(culprit) in diags[0]["message"]
    assert diags[0]["hint"]
    assert lint(capsys, project, GUARD_RULE.replace("WHERE", near_miss), "C106") == []


def test_impossible_guard_against_the_nodes_pattern(project, capsys):
    text = rule("""  - name: answered
    match:
      nodes: {part: {type: test_part, attrs: {kind: question}}}
      where: "$part.kind == 'answer'"
    action: note(text='answered')
""")
    diags = lint(capsys, project, text, "C106")
    assert [(d["line"], d["column"]) for d in diags] == [at(text, "$part.kind")]
    assert "kind: 'question'" in diags[0]["message"]
    assert lint(capsys, project, text.replace("'answer'", "'question'"), "C106") == []


def test_impossible_guard_with_every_alternative_contradictory(project, capsys):
    guard = "($person.distance > 2 or $person.distance > 3) and $person.distance < 1"
    text = GUARD_RULE.replace("WHERE", guard)
    diags = lint(capsys, project, text, "C106")
    assert [(d["line"], d["column"]) for d in diags] == [at(text, guard)]
    assert "no alternative can hold" in diags[0]["message"]


# -------------------------------------------------------------- patterns --

NOT_AND_BEFORE = rule("""  - name: lost_patient
    match:
      nodes: {robot: robot, person: person}
      not: ["robot -NOT-> person"]
    before: ["robot -lost-> person"]
    action: call_clinician(reason='lost')
""")


def test_a_not_that_before_contradicts(project, capsys):
    text = NOT_AND_BEFORE.replace("NOT", "lost")
    diags = lint(capsys, project, text, "C307")
    assert [(d["code"], d["line"], d["column"], d["severity"]) for d in diags] == \
        [("C307", *at(text, 'robot -lost-> person"]\n    before'), "error")]
    assert "can never fire" in diags[0]["message"] and "(before, line 7)" in diags[0]["message"]
    assert lint(capsys, project, NOT_AND_BEFORE.replace("NOT", "is_with"), "C307") == []


@pytest.mark.parametrize("old, new, needle, near_miss", [
    # '!' in before against the same edge
    ('before: ["robot -lost-> person"]', 'before: ["robot -lost-> person", "!robot -lost-> person"]',
     '!robot', 'before: ["robot -lost-> person", "!robot -is_with-> person"]'),
    # a not with attributes the required edge has
    ('not: ["robot -is_with-> person"]', 'edges: ["robot -is_with-> person {since: 1}"]\n'
     '      not: ["robot -is_with-> person {since: 1}"]', 'robot -is_with-> person {since: 1}"]\n    before',
     'edges: ["robot -is_with-> person {since: 1}"]\n      not: ["robot -is_with-> person {since: 2}"]'),
])
def test_negations_the_pattern_contradicts(project, capsys, old, new, needle, near_miss):
    base = NOT_AND_BEFORE.replace("NOT", "is_with")
    assert old in base
    text = base.replace(old, new)
    diags = lint(capsys, project, text, "C307")
    assert [(d["line"], d["column"]) for d in diags] == [at(text, needle)]
    assert lint(capsys, project, base.replace(old, near_miss), "C307") == []


def test_a_not_needing_an_attribute_the_pattern_may_lack_is_not_reported(project, capsys):
    # '{since: $s}' binds even when the edge has no 'since'; the not needs one to exist.
    text = NOT_AND_BEFORE.replace('not: ["robot -NOT-> person"]',
                                  'edges: ["robot -is_with-> person {since: $s}"]\n'
                                  '      not: ["robot -is_with-> person {since: $t}"]')
    assert lint(capsys, project, text, "C307") == []
    const = text.replace("{since: $s}", "{since: 3}")
    assert [d["code"] for d in lint(capsys, project, const, "C307")] == ["C307"]


def test_node_attributes_forbidden_and_required(project, capsys):
    text = rule("""  - name: unseen
    match:
      nodes: {robot: robot, person: {type: person, attrs: {visible: false}}}
    before: ["robot -lost-> person", "!person {visible: false}"]
    action: call_clinician(reason='lost')
""")
    diags = lint(capsys, project, text, "C307")
    assert [(d["line"], d["column"]) for d in diags] == [at(text, '!person')]
    assert lint(capsys, project, text.replace("!person {visible: false}", "!person {visible: true}"),
                "C307") == []


def test_an_exclusive_pair_in_before_can_never_fire(project, capsys):
    text = rule("""  - name: both
    match: {nodes: {robot: robot, speaking: status}}
    before: ["robot -is-> speaking", "robot -is_not-> speaking"]
    after: ["robot -finish-> speaking"]
""")
    diags = lint(capsys, project, text, "C205")
    assert [(d["line"], d["column"]) for d in diags] == [at(text, 'robot -is_not->')]
    assert "can never fire" in diags[0]["message"]


# --------------------------------------------------------------- scripts --

FOUND = rule("""  - name: found_again
    match: {nodes: {robot: robot, person: person}}
    before: ["robot -lost-> person"]
    after: AFTER
""")


def test_a_state_deleting_an_edge_it_already_removes(project, capsys):
    text = FOUND.replace("AFTER", '["!robot -lost-> person", "robot -is_with-> person"]')
    diags = lint(capsys, project, text, "C308")
    assert [(d["code"], d["line"], d["column"], d["severity"]) for d in diags] == \
        [("C308", *at(text, '!robot'), "error")]
    assert "a second time" in diags[0]["message"] and "'!robot -lost-> person'" in diags[0]["hint"]
    assert lint(capsys, project, FOUND.replace("AFTER", '["robot -is_with-> person"]'), "C308") == []


def test_double_delete_is_the_runtime_error_it_says(project, capsys):
    """The failing example fails in `clarc test`; the passing one passes."""
    for after, passes in (('["!robot -lost-> person", "robot -is_with-> person"]', False),
                          ('["robot -is_with-> person"]', True)):
        (project / "grammars" / "g.yaml").write_text(FOUND.replace("AFTER", after))
        (project / "grammars" / "g.test.yaml").write_text("""grammar: g.yaml
cases:
  - name: found
    given:
      dsr: 1
      nodes: {robot: {type: robot}, person: {type: person}}
      edges: ["robot -lost-> person"]
    expect: {fires: [found_again], after: ["robot -is_with-> person"]}
""")
        status = main(["test", str(project / "grammars" / "g.test.yaml")])
        assert status == (0 if passes else 1), capsys.readouterr()


def test_a_removal_after_the_action_is_not_a_double_delete(project, capsys):
    text = rule("""  - name: speak
    match: {nodes: {robot: robot, speaking: status}}
    before: ["robot -is_not-> speaking"]
    during: ["robot -is-> speaking"]
    action: wait(seconds=1)
    after: ["!robot -is_not-> speaking", "robot -finish-> speaking"]
""")
    assert lint(capsys, project, text, "C308") == []


def test_a_delete_of_what_the_pattern_forbids_changes_nothing(project, capsys):
    text = rule("""  - name: meet
    match:
      nodes: {robot: robot, person: person}
      not: ["robot -is_with-> person"]
    before: ["robot -lost-> person"]
    after: ["!robot -is_with-> person", "robot -lost-> person", "person {visible: true}"]
""")
    diags = lint(capsys, project, text, "C301")
    assert [(d["line"], d["column"], d["severity"]) for d in diags] == \
        [(*at(text, '!robot'), "warning")]
    assert "changes nothing" in diags[0]["message"]
    # a not with attributes leaves other edges of that label: the delete may change something
    near = text.replace('not: ["robot -is_with-> person"]', 'not: ["robot -is_with-> person {since: 1}"]')
    assert lint(capsys, project, near, "C301") == []


# ---------------------------------------------------------- re-enabling --

def test_a_rule_that_rebinds_a_node_attribute_reenables_itself(project, capsys):
    text = rule("""  - name: retry
    match: {nodes: {item: {type: item, attrs: {tries: $n}}}}
    action: wait(seconds=$n)
    after: ["item {tries: 3}"]
""")
    diags = lint(capsys, project, text, "C302")
    assert [(d["line"], d["column"]) for d in diags] == [at(text, "retry")]
    assert "$n gets a new value" in diags[0]["message"]
    guarded = text.replace("{tries: $n}}}}", "{tries: $n}}}\n      where: \"$n < 3\"}")
    assert lint(capsys, project, guarded, "C302") == []


def test_a_guard_on_what_the_rule_does_not_change_does_not_stop_it(project, capsys):
    text = rule("""  - name: speak
    match:
      nodes: {robot: robot, speaking: status, test: test, part: test_part}
      edges: ["test -is_in-> part {text: $text}"]
      where: "$text != ''"
    before: ["robot -is_not-> speaking"]
    during: ["robot -is-> speaking"]
    action: wait(seconds=1)
    after: ["robot -is_not-> speaking"]
""")
    diags = lint(capsys, project, text, "C302")
    assert [d["line"] for d in diags] == [3] and "comes back" in diags[0]["message"]
    blocked = text.replace('after: ["robot -is_not-> speaking"]', 'after: ["robot -finish-> speaking"]')
    assert lint(capsys, project, blocked, "C302") == []


def test_an_after_state_the_pattern_no_longer_matches_does_not_reenable(project, capsys):
    text = rule("""  - name: answered
    match: {nodes: {person: person, answer: status}}
    before: ["person -got-> answer {value: 1}"]
    after: ["person -got-> answer {value: 2}"]
""")
    assert lint(capsys, project, text, "C302") == []


# --------------------------------------------------------------- timers --

WRITER = """agent: pelea
rules:
  - name: next_question
    match:
      nodes: {test: test, part: test_part, item: item}
      edges: ["test -is_in-> part {text: $t}", "test -current-> item"]
      where: "$t == ''"
    after: ["test -is_in-> part {text: $item.text}", "test -current-> item"]
  - name: stands_up
    match: {nodes: {person: person}}
    after: ["person {posture: 'up'}"]
"""

FALL = """agent: safety
rules:
  - name: fallen_too_long
    match:
      nodes: {person: person, test: test, part: test_part}
      edges: ["test -is_in-> part {text: $text}"]
      where: "$person.posture == 'fallen'"
    for: 10s
    action: call_clinician(reason='the patient has been down for 10 s')
"""


def test_a_for_rule_binding_a_value_another_agent_changes(project, capsys):
    (project / "grammars" / "pelea.yaml").write_text(WRITER)
    diags = lint(capsys, project, FALL, "C309", "safety.yaml")
    assert [(d["code"], d["line"], d["column"], d["severity"]) for d in diags] == \
        [("C309", *at(FALL, "text: $text"), "warning")]
    assert "'next_question'" in diags[0]["message"] and "'pelea'" in diags[0]["message"]
    assert diags[0]["hint"].startswith("do not bind it")
    unbound = FALL.replace("part {text: $text}", "part")
    assert lint(capsys, project, unbound, "C309", "safety.yaml") == []


def test_a_for_rule_binding_a_node_attribute_is_told_to_read_it_in_where(project, capsys):
    (project / "grammars" / "pelea.yaml").write_text(WRITER)
    text = FALL.replace("person: person,", "person: {type: person, attrs: {posture: $p}},") \
               .replace('"test -is_in-> part {text: $text}"', '"test -is_in-> part"') \
               .replace("$person.posture == 'fallen'", "$p == 'fallen'")
    diags = lint(capsys, project, text, "C309", "safety.yaml")
    assert [(d["line"], d["column"]) for d in diags] == [at(text, "posture: $p")]
    assert "$person.posture in 'where'" in diags[0]["hint"]
    nobody_writes = WRITER.replace("posture: 'up'", "visible: true")
    (project / "grammars" / "pelea.yaml").write_text(nobody_writes)
    assert lint(capsys, project, text, "C309", "safety.yaml") == []


# -------------------------------------------------------------- explain --

@pytest.mark.parametrize("code", ["C106", "C301", "C302", "C307", "C308", "C309", "C504"])
def test_explain_shows_a_failing_and_a_passing_example(capsys, code):
    assert main(["lint", "--explain", code]) == 0
    out = capsys.readouterr().out
    check = find(code)
    assert check is not None and out.startswith(f"{code} {check.name} ({check.severity})")
    assert "Passing::" in out and "Failing::" in out


def test_the_project_lints_clean_with_the_new_checks(capsys):
    codes = "C106,C205,C301,C302,C307,C308,C309,C504"
    assert main(["lint", "--select", codes, str(ROOT / "grammars"), str(ROOT / "rules"),
                 str(ROOT / "examples")]) == 0
    assert capsys.readouterr().out == ""
