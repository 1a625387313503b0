"""`clarc test`: rule tests pass or fail exactly as they should, with readable reports."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from clarc.cli import main
from clarc.testing.cases import RuleTestError, load_rule_tests

ROOT = Path(__file__).resolve().parents[2]
DESIGN = ROOT / "tests" / "data" / "design"  # DESIGN.md's examples, verbatim
SPEECH_TESTS = DESIGN / "tests" / "speech.test.yaml"


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """A copy of the Speech grammar and its snapshots, to write tests beside."""
    shutil.copy(DESIGN / "speech.yaml", tmp_path / "speech.yaml")
    shutil.copytree(DESIGN / "tests" / "snapshots", tmp_path / "snapshots")
    # Found the way ruff finds its configuration: the ontology of the project.
    (tmp_path / "pyproject.toml").write_text(
        f'[tool.clarc]\nontology = "{(ROOT / "rules" / "ontology.yaml").as_posix()}"\n')
    return tmp_path


def write(project: Path, text: str) -> Path:
    p = project / "t.test.yaml"
    p.write_text(text)
    return p


def test_the_project_rule_tests_pass(capsys):
    assert main(["test", str(SPEECH_TESTS), "--coverage", "--fail-under", "100"]) == 0
    out = capsys.readouterr().out
    assert "PASS" in out and "FAIL" not in out and "coverage: 100%" in out


def test_failures_show_expected_actual_and_why_not(project, capsys):
    p = write(project, """grammar: speech.yaml
cases:
  - name: wrong
    given: snapshots/idle.yaml
    expect:
      fires: [start_speaking]
      after: ["robot -finish-> speaking"]
  - name: right
    given: snapshots/idle.yaml
    expect: {fires: []}
""")
    assert main(["test", str(p)]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out and "PASS" in out and "1 passed, 1 failed" in out
    assert "fires: expected ['start_speaking'], got []" in out
    assert "why not start_speaking" in out and "guard" in out and "1 partial match" in out
    assert "expected 'robot -finish-> speaking' to hold" in out and "robot -is_not-> speaking" in out


def test_why_not_names_the_first_element_that_fails(project, capsys):
    p = write(project, """grammar: speech.yaml
cases:
  - name: nobody waits
    given: snapshots/question.yaml
    events: ["answer(value=1)"]
    expect: {fires: [start_speaking, got_answer]}
""")
    assert main(["test", str(p)]) == 1
    out = capsys.readouterr().out
    assert "why not got_answer" in out and "person -waiting-> answer" in out


def test_bindings_actions_not_fires_and_error(project, capsys):
    (project / "bad.yaml").write_text("""agent: speech
rules:
  - name: double
    match: {nodes: {robot: robot, speaking: status}}
    before: ["robot -is_not-> speaking"]
    after: ["robot -is_not-> speaking", "robot -is-> speaking"]
""")
    p = write(project, """grammar: [speech.yaml, bad.yaml]
cases:
  - name: rejected
    given: snapshots/idle.yaml
    expect: {fires: [double], error: exclusive-group}
  - name: bindings
    given: snapshots/question.yaml
    expect:
      fires: [{start_speaking: {text: "Do you need help to eat?", robot: robot}}]
      not_fires: [no_answer]
""")
    assert main(["test", str(p), "-k", "rejected"]) == 0
    assert "1 passed, 0 failed" in capsys.readouterr().out
    for other in ("OntologyError", "ontology", "true"):  # the same rejection, by class, kind, or any
        p.write_text(p.read_text().replace("error: exclusive-group", f"error: {other}")
                     .replace("error: OntologyError", f"error: {other}").replace("error: ontology", f"error: {other}"))
        assert main(["test", str(p), "-k", "rejected"]) == 0, other
    p.write_text(p.read_text().replace("error: true", "error: rt-acyclic"))
    assert main(["test", str(p), "-k", "rejected"]) == 1
    p.write_text(p.read_text().replace("error: rt-acyclic", "error: exclusive-group"))
    capsys.readouterr()
    # Both grammars match the question, but start_speaking (first in file order)
    # fires first and takes is_not away: double's match is gone before it fires.
    assert main(["test", str(p), "-k", "bindings"]) == 0
    p.write_text(p.read_text().replace("robot: robot}", "robot: speaking}"))
    assert main(["test", str(p), "-k", "bindings"]) == 1
    assert "bound $robot = 'robot', expected 'speaking'" in capsys.readouterr().out


def test_failing_actions_apply_on_fail(project, capsys):
    p = write(project, """grammar: speech.yaml
cases:
  - name: say fails
    given: snapshots/question.yaml
    fail: [say]
    expect: {fires: [start_speaking], actions: [say], after: ["!robot -finish-> speaking"]}
""")
    assert main(["test", str(p)]) == 0


def test_json_output_and_coverage(project, capsys):
    p = write(project, """grammar: speech.yaml
cases:
  - name: quiet
    given: snapshots/idle.yaml
    expect: {fires: []}
""")
    assert main(["test", str(p), "--format", "json", "--coverage"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["passed"] == 1 and doc["coverage"]["percent"] == 0.0
    assert {x["rule"] for x in doc["coverage"]["never_fired"]} == {"start_speaking", "got_answer",
                                                                 "no_answer"}
    assert main(["test", str(p), "--fail-under", "50"]) == 1


@pytest.mark.parametrize("text, line, message", [
    ("grammar: speech.yaml\ncases: []\n", 2, "'cases' must be a non-empty list"),
    ("grammar: nope.yaml\ncases: [{name: a, given: snapshots/idle.yaml, expect: {}}]\n", 1,
     "grammar file not found"),
    ("grammar: speech.yaml\ncases:\n  - name: a\n    given: snapshots/idle.yaml\n    expect: {fire: []}\n",
     5, "did you mean 'fires'"),
    ("grammar: speech.yaml\ncases:\n  - name: a\n    given: snapshots/missing.yaml\n    expect: {}\n",
     4, "snapshot file not found"),
    ("grammar: speech.yaml\ncases:\n  - name: a\n    given: snapshots/idle.yaml\n    advance: soon\n"
     "    expect: {}\n", 5, "not a duration"),
    ("grammar: speech.yaml\ncases:\n  - name: a\n    given: snapshots/idle.yaml\n"
     "    events: [answer]\n    expect: {}\n", 5, "cannot read event"),
])
def test_malformed_test_files(project, capsys, text, line, message):
    p = write(project, text)
    with pytest.raises(RuleTestError) as e:
        load_rule_tests(p)
    assert message in str(e.value) and e.value.line == line
    assert main(["test", str(p)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_usage_errors(tmp_path, capsys):
    assert main(["test", str(tmp_path / "none.test.yaml")]) == 2
    assert main(["test", str(tmp_path)]) == 2
    assert "no *.test.yaml" in capsys.readouterr().err
    assert main(["test", str(SPEECH_TESTS), "-k", "("]) == 2


def test_pytest_collects_rule_tests(pytester, project):
    for f in project.iterdir():
        target = pytester.path / f.name
        if f.is_dir():
            shutil.copytree(f, target)
        else:
            shutil.copy(f, target)
    (pytester.path / "speech.test.yaml").write_text("""grammar: speech.yaml
cases:
  - name: quiet
    given: snapshots/idle.yaml
    expect: {fires: []}
  - name: loud
    given: snapshots/idle.yaml
    expect: {fires: [start_speaking]}
""")
    result = pytester.runpytest("-q")  # the plugin comes through its entry point
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines(["*why not start_speaking*"])


NO_MATCH = """\
agent: speech
rules:
  - name: on_help
    on: command(name='help')  # an event rule needs no DSR pattern
    action: say(text='A clinician is coming')
  - name: at_start
    action: say(text='Hello')  # no pattern at all: fires once, when the agent starts
"""


def test_rules_without_match_fire_in_rule_tests(project: Path, capsys):
    """They raised IndexError in rete/matcher.py while lint passed them."""
    (project / "nomatch.yaml").write_text(NO_MATCH)
    assert main(["lint", str(project / "nomatch.yaml")]) == 0
    path = write(project, """\
grammar: nomatch.yaml
cases:
  - name: greets once and answers each call for help
    given: snapshots/idle.yaml
    events: ["command(name='help')", "command(name='help')"]
    expect:
      fires: [at_start, on_help, on_help]
      actions: [{say: {text: Hello}}, {say: {text: A clinician is coming}},
                {say: {text: A clinician is coming}}]
""")
    capsys.readouterr()
    assert main(["test", str(path)]) == 0, capsys.readouterr()
    assert "1 passed, 0 failed" in capsys.readouterr().out


def test_explain_shows_rules_without_match(project: Path, capsys):
    (project / "nomatch.yaml").write_text(NO_MATCH)
    assert main(["explain", str(project / "nomatch.yaml"), str(project / "snapshots" / "idle.yaml")]) == 0
    out = capsys.readouterr().out
    assert "on_help" in out and "fires when event command" in out
    assert "at_start (" in out and "no variables" in out


def test_text_output_escapes_control_characters_json_keeps_them(project, capsys):
    p = write(project, r"""grammar: speech.yaml
cases:
  - name: "red \x1b[31m alert\u202e"
    given: snapshots/question.yaml
    expect:
      fires: [start_speaking]
      actions: [{say: {text: "clear \x1b[2J screen"}}]
""")
    assert main(["test", str(p)]) == 1
    out = capsys.readouterr().out
    assert "\x1b" not in out and "\u202e" not in out
    assert "::red \\x1b[31m alert\\u202e" in out and "clear \\x1b[2J screen" in out
    assert main(["test", str(p), "--format", "json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["cases"][0]["case"] == "red \x1b[31m alert\u202e"  # JSON keeps the real text
    broken = project / "bad\x1b[31m.test.yaml"
    broken.write_text("grammar: speech.yaml\ncases: []\n")
    assert main(["test", str(broken)]) == 2
    err = capsys.readouterr().err
    assert "\x1b" not in err and "bad\\x1b[31m.test.yaml:2:8: 'cases' must be a non-empty list" in err
