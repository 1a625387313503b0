"""Lint that reasons about rules: rules that can never fire, scripts that fail
when they run, waits that start over, states that change nothing, rules that
re-enable themselves. Each mistake is reported at its line:col; the near miss
next to it is not."""

from __future__ import annotations

import doctest
import json
from pathlib import Path

import pytest

from clarc.cli import main
from clarc.grammar.expr import parse_expr
from clarc.lint.checks import find
from clarc.lint.checks import guard_logic
from clarc.lint.checks.guard_logic import contradiction, describe

ROOT = Path(__file__).resolve().parents[2]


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


# ------------------------------------------- positions in every scalar style --

# The same contradiction written in each YAML style a guard can take; the culprit
# '$person.distance < 1' is reported where it is written, not where the guard parser,
# laying the value out from its first character, would put it.
STYLES = {
    "folded": """      where: >-
        $person.name != 'a' and
        $person.distance > 2 and
        $person.distance < 1
""",
    "escapes": """      where: "$person.name != \\"\\u00e9\\u00e9\\u00e9\\" and $person.distance > 2 and $person.distance < 1"
""",
    "literal": """      where: |
        $person.distance > 2
          and $person.distance < 1
""",
    "single quotes": """      where: '$person.name != ''it'' and $person.distance > 2 and $person.distance < 1'
""",
    "double quotes over two lines": """      where: "$person.name != 'x' and
        $person.distance > 2 and $person.distance < 1"
""",
    "plain over two lines": """      where:
        $person.name != 'x' and
        $person.distance > 2 and $person.distance < 1
""",
}


def styled(where: str, action: str = "note(text='p')") -> str:
    return rule(f"""  - name: p
    match:
      nodes: {{person: person}}
{where}    action: {action}
""")


@pytest.mark.parametrize("style", STYLES)
def test_impossible_guard_is_placed_in_every_scalar_style(project, capsys, style):
    text = styled(STYLES[style])
    diags = lint(capsys, project, text, "C106")
    assert [(d["line"], d["column"]) for d in diags] == [at(text, "$person.distance < 1")]


def test_type_and_attribute_problems_of_a_guard_are_placed_where_they_are(project, capsys):
    text = styled("""      where: |
        $person.name != 'x'
          and $person.nme > 3
          and $person.name > 3
""")
    assert [(d["line"], d["column"]) for d in lint(capsys, project, text, "C203")] == \
        [at(text, "$person.nme")]
    assert [(d["line"], d["column"]) for d in lint(capsys, project, text, "C105")] == \
        [at(text, "$person.name > 3")]


@pytest.mark.parametrize("where, culprit, opened", [
    ("""      where: |
        $person.name != 'x'
          and ($person.distance = 3
""", "= 3", None),
    ("""      where: "$person.name != \\"\\u00e9\\" and $person.distance = 3"
""", "= 3", None),
    ("""      where: >
        $person.name != 'x' and
        ($person.distance > 3
""", None, "($person.distance > 3"),
])
def test_a_guard_syntax_error_is_placed_where_it_is(project, capsys, where, culprit, opened):
    text = styled(where)
    diags = lint(capsys, project, text, "C104")
    assert len(diags) == 1
    if culprit is not None:
        assert (diags[0]["line"], diags[0]["column"]) == at(text, culprit)
    else:  # the end of the guard, and the '(' the hint names
        line, column = at(text, opened)
        assert (diags[0]["line"], diags[0]["column"]) == (line, column + len(opened))
        assert f"opened at {line}:{column}" in diags[0]["hint"]


# ------------------------------------------------------ messages that say it all --

def test_a_forbidden_node_attribute_is_shown_with_its_bang(project, capsys):
    text = rule("""  - name: unseen
    match:
      nodes: {robot: robot, person: {type: person, attrs: {visible: false}}}
    before: ["robot -lost-> person", "!person {visible: false}"]
    action: call_clinician(reason='lost')
""")
    diags = lint(capsys, project, text, "C307")
    assert "'!person {visible: False}' in before forbids" in diags[0]["message"]


def test_an_exclusive_pair_says_where_each_edge_comes_from(project, capsys):
    text = rule("""  - name: both
    match:
      nodes: {robot: robot, speaking: status}
      edges: ["robot -is-> speaking"]
    before: ["robot -is_not-> speaking"]
    action: note(text='both')
""")
    diags = lint(capsys, project, text, "C205")
    assert [(d["line"], d["column"]) for d in diags] == [at(text, "robot -is_not->")]
    assert "'robot -is-> speaking' (match.edges, line 6) and 'robot -is_not-> speaking' " \
        "(before, line 7)" in diags[0]["message"]
    assert diags[0]["hint"] == "leave one of them out of match.edges or before"


# ---------------------------------------------- timers: additions are not changes --

GOT = """agent: safety
rules:
  - name: t1
    match:
      nodes: {person: person, answer: status}
      edges: ["person -got-> answer {value: $v}"]
    for: 5s
    action: note(text='got ' + str($v))
"""


@pytest.mark.parametrize("before, after, warned", [
    # waiting and got are one exclusive group: got cannot exist yet, so it is added
    ('["person -waiting-> answer"]', '["person -got-> answer {value: $stages}"]', False),
    # the writer forbids the edge: it is added
    ('["!person -got-> answer"]', '["person -got-> answer {value: $stages}"]', False),
    # the writer has the edge: its value changes
    ('["person -got-> answer {value: 1}"]', '["person -got-> answer {value: $stages}"]', True),
    # nothing says the edge is absent: the write may update it
    ('[]', '["person -got-> answer {value: $stages}"]', True),
])
def test_a_for_rule_is_warned_only_about_writes_that_change_what_it_binds(project, capsys, before,
                                                                          after, warned):
    (project / "grammars" / "hmc.yaml").write_text(f"""agent: hmc
rules:
  - name: command_watched
    on: command_seen(stages=$stages)
    match: {{nodes: {{person: person, answer: {{type: status, name: answer}}}}}}
    before: {before}
    after: {after}
""")
    diags = lint(capsys, project, GOT, "C309", "safety.yaml")
    assert [(d["line"], d["column"]) for d in diags] == ([at(GOT, "value: $v")] if warned else [])


TWICE = rule("""\
  - name: w
    match:
      nodes: {person: person, answer: status}
      edges: ["person -got-> answer {value: 1, by: BY}"]
      not: ["person -got-> answer {value: $w, by: $w}"]
    action: note(text='w')
""")


def test_a_local_variable_twice_in_a_negation_needs_equal_values_to_contradict(capsys, project):
    # The matcher unifies the two $w: the negation blocks only an edge whose value equals its by.
    assert lint(capsys, project, TWICE.replace("BY", "'x'"), "C307") == []
    assert [d["code"] for d in lint(capsys, project, TWICE.replace("BY", "1"), "C307")] == ["C307"]
