"""`clarc test` with several grammars: one engine per agent over one DSR and one clock,
rules named `agent.rule`, actions kept running and cut off by another agent."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from clarc.cli import main
from clarc.testing.cases import RuleTestError, load_rule_tests
from clarc.testing.runner import Runner

ROOT = Path(__file__).resolve().parents[2]
MULTI = ROOT / "tests" / "data" / "multi"  # speech (with on_cancel), safety (cuts it off), body


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """The three grammars and their snapshot, in a project with the ontology."""
    for f in MULTI.iterdir():
        (shutil.copytree if f.is_dir() else shutil.copy)(f, tmp_path / f.name)
    (tmp_path / "pyproject.toml").write_text(
        f'[tool.clarc]\nontology = "{(ROOT / "rules" / "ontology.yaml").as_posix()}"\n')
    return tmp_path


def write(project: Path, text: str) -> Path:
    p = project / "t.test.yaml"
    p.write_text(text)
    return p


HEAD = "grammars: [speech.yaml, safety.yaml, body.yaml]\ncases:\n"
FALL = """  - name: a fall cuts the sentence off
    given: snapshots/question.yaml
    running: [speech.start_speaking]
    events: ["phase(name=fallen)"]
    expect:
"""


def run_one(project: Path, text: str):
    return Runner().run_file(write(project, text))[0]


def test_the_example_passes():
    assert main(["test", str(MULTI / "preempt.test.yaml")]) == 0


def test_another_agent_cuts_a_running_action_off(project):
    r = run_one(project, HEAD + FALL + """      fires: [speech.start_speaking, body.posture, safety.patient_fell]
      cancelled: [{speech.start_speaking: {text: "Do you need help to eat?"}}]
      actions: [{speech.say: {text: "Do you need help to eat?"}},
                {safety.call_clinician: {reason: the patient has fallen}}]
      during: ["robot -is-> speaking"]
      after: ["robot -is_not-> speaking", "!robot -finish-> speaking", "test {paused: true}"]
""")
    assert r.passed, r.problems
    assert [(f.agent, f.rule) for f in r.cancelled] == [("speech", "start_speaking")]
    assert [f.agent for f in r.fired] == ["speech", "body", "safety"]
    assert r.running == []


def test_bare_names_resolve_when_one_agent_has_the_rule(project):
    r = run_one(project, HEAD + FALL + """      fires: [start_speaking, posture, patient_fell]
      cancelled: [start_speaking]
      actions: [say, call_clinician]
""")
    assert r.passed, r.problems


def test_without_running_the_action_ends_before_the_fall(project):
    r = run_one(project, HEAD + FALL.replace("    running: [speech.start_speaking]\n", "")
                + """      fires: [speech.start_speaking, body.posture, safety.patient_fell]
      after: ["robot -finish-> speaking"]
""")
    assert r.passed, r.problems
    assert r.cancelled == []


def test_a_wrong_expectation_names_agents_and_what_still_runs(project, capsys):
    p = write(project, HEAD + """  - name: nothing cuts it
    given: snapshots/question.yaml
    running: [speech.start_speaking]
    expect:
      fires: [speech.start_speaking, safety.patient_fell]
      cancelled: [speech.start_speaking]
      actions: [{safety.call_clinician: {reason: x}}]
""")
    assert main(["test", str(p)]) == 1
    out = capsys.readouterr().out
    assert "fires: expected ['speech.start_speaking', 'safety.patient_fell'], got ['speech.start_speaking']" in out
    assert "why not safety.patient_fell" in out and "saw $person.posture = 'sitting'" in out
    assert "cancelled: expected ['speech.start_speaking'], got []" in out
    assert "still running: speech.start_speaking" in out
    assert "actions: expected [{'safety.call_clinician': {'reason': 'x'}}], got [{'speech.say':" in out


def test_an_action_may_run_for_a_while(project):
    text = HEAD + """  - name: a long sentence
    given: snapshots/question.yaml
    running: {speech.start_speaking: 3s}
    advance: ADVANCE
    expect: {fires: [speech.start_speaking], after: [AFTER]}
"""
    assert run_one(project, text.replace("ADVANCE", "2s").replace("AFTER", '"robot -is-> speaking"')).passed
    r = run_one(project, text.replace("ADVANCE", "3s").replace("AFTER", '"robot -finish-> speaking"'))
    assert r.passed, r.problems


def test_fail_may_name_one_agents_action(project):
    r = run_one(project, HEAD + """  - name: only safety's note fails
    given: snapshots/question.yaml
    events: ["hello()"]
    fail: [safety.note]
    expect:
      fires: [speech.start_speaking, speech.greet, safety.greet]
      actions: [say, {speech.say: {text: Hello}}, {safety.note: {text: greeted}}]
""")
    assert r.passed, r.problems


def test_json_output_names_the_agents(project, capsys):
    p = write(project, HEAD + FALL + "      fires: [speech.start_speaking, body.posture, safety.patient_fell]\n")
    assert main(["test", str(p), "--format", "json"]) == 0
    case = json.loads(capsys.readouterr().out)["cases"][0]
    assert [f["agent"] for f in case["fired"]] == ["speech", "body", "safety"]
    assert case["cancelled"][0] == {"agent": "speech", "rule": "start_speaking",
                                    "bindings": {"robot": "robot", "speaking": "speaking",
                                                 "test": "test", "part": "part",
                                                 "text": "Do you need help to eat?"}}


def test_rules_that_re_enable_each_other_across_agents_stop(project, capsys):
    (project / "flip.yaml").write_text("""agent: flip
rules:
  - name: flip
    match: {nodes: {t: test}}
    before: ["t {state: a}"]
    after: ["t {state: b}"]
""")
    (project / "flop.yaml").write_text("""agent: flop
rules:
  - name: flop
    match: {nodes: {t: test}}
    before: ["t {state: b}"]
    after: ["t {state: a}"]
""")
    p = write(project, """grammars: [flip.yaml, flop.yaml]
cases:
  - name: forever
    given: {dsr: 1, nodes: {test: {type: test, attrs: {state: a}}}}
    expect: {fires: [flip, flop]}
""")
    assert main(["test", str(p)]) == 1
    out = capsys.readouterr().out
    assert "agent flip stopped after 1000 firings" in out and "(flip.flip, flop.flop)" in out and "C302" in out


@pytest.mark.parametrize("text, line, column, message", [
    (HEAD + FALL + "      fires: [greet]\n", 8, 15,
     "rule 'greet' (in 'fires') is a rule of several agents: speech, safety"),
    (HEAD + FALL + "      fires: [speach.start_speaking]\n", 8, 15,
     "no agent 'speach' in this test (did you mean 'speech'?)"),
    (HEAD + FALL + "      not_fires: [safety.patient_felt]\n", 8, 19,
     "agent 'safety' has no rule 'patient_felt' (in 'not_fires') (did you mean 'patient_fell'?)"),
    (HEAD + FALL + "      fires: [start_speakin]\n", 8, 15, "did you mean 'start_speaking'?"),
    (HEAD + FALL + "      actions: [speech.call_clinician]\n", 8, 17,
     "no rule of agent 'speech' has action 'call_clinician'"),
    (HEAD + FALL + "      actions: [sya]\n", 8, 17, "has action 'sya' (in 'actions') (did you mean 'say'?)"),
    (HEAD + FALL + "      cancelled: [safety.patient_fell]\n", 8, 19,
     "cannot be cancelled"),
    (HEAD + FALL.replace("running: [speech.start_speaking]", "running: [body.posture]")
     + "      fires: []\n", 5, 15, "rule 'body.posture' has no action"),
    (HEAD + FALL.replace("running: [speech.start_speaking]", "running: {speech.start_speaking: soon}")
     + "      fires: []\n", 5, 38, "'soon' is not a duration"),
    (HEAD + FALL.replace("running:", "runing:") + "      fires: []\n", 5, 5,
     "unknown key 'runing' in a case (did you mean 'running'?)"),
    (HEAD + FALL + "      cancelled: [speech]\n", 8, 19, "no rule 'speech'"),
    (HEAD + FALL + "      cancelled: [a.b.c]\n", 8, 19, "'a.b.c' in 'cancelled' is not a rule name"),
    (HEAD + FALL + "      fail: [say]\n", 8, 7, "unknown key 'fail' in 'expect'"),
    (HEAD.replace("body.yaml]", "bdy.yaml]") + FALL + "      fires: []\n", 1, 38, "grammar file not found: bdy.yaml"),
    ("grammar: speech.yaml\n" + HEAD + FALL + "      fires: []\n", 2, 1,
     "'grammar' and 'grammars' exclude each other"),
    (HEAD.replace("grammars: [speech.yaml, safety.yaml, body.yaml]", "grammars: []") + FALL
     + "      fires: []\n", 1, 11, "'grammars' names no grammar"),
    # one rule named twice, as the list and the map forms write it
    (HEAD + FALL.replace("running: [speech.start_speaking]", "running: {start_speaking: 3s, speech.start_speaking: 2s}")
     + "      fires: []\n", 5, 35,
     "rule 'speech.start_speaking' is named twice in 'running' (first as 'start_speaking' at line 5)"),
    (HEAD + FALL.replace("running: [speech.start_speaking]", "running: [start_speaking, speech.start_speaking]")
     + "      fires: []\n", 5, 31,
     "rule 'speech.start_speaking' is named twice in 'running' (first as 'start_speaking' at line 5)"),
    (HEAD + FALL.replace("running: [speech.start_speaking]", "running: [speech.start_speaking, start_speaking]")
     + "      fires: []\n", 5, 38, "rule 'start_speaking' is 'speech.start_speaking', named twice in 'running'"),
    (HEAD + FALL.replace("running: [speech.start_speaking]", "running: [start_speaking, start_speaking]")
     + "      fires: []\n", 5, 31, "rule 'start_speaking' is named twice in 'running' (first at line 5)"),
    # durations a test could never wait
    (HEAD + FALL.replace("running: [speech.start_speaking]", "running: {speech.start_speaking: .inf}")
     + "      fires: []\n", 5, 38, "'running' speech.start_speaking: inf is not a duration: write a finite one"),
    (HEAD + FALL.replace('events: ["phase(name=fallen)"]', "advance: .inf") + "      fires: []\n", 6, 14,
     "'advance': inf is not a duration: write a finite one"),
    (HEAD + FALL.replace('events: ["phase(name=fallen)"]', "advance: .nan") + "      fires: []\n", 6, 14,
     "'advance': nan is not a duration: write a finite one"),
    (HEAD + FALL.replace('events: ["phase(name=fallen)"]', "advance: -.inf") + "      fires: []\n", 6, 14,
     "'advance': -inf is not a duration: write a finite one"),
    (HEAD + FALL.replace('events: ["phase(name=fallen)"]', "advance: 1" + "0" * 400 + "s") + "      fires: []\n",
     6, 14, "is too long a duration: write a finite one"),
    # a folder is not a grammar file
    (HEAD.replace("body.yaml]", "snapshots]") + FALL + "      fires: []\n", 1, 38,
     "grammar snapshots is a folder, not a grammar file"),
])
def test_mistakes_are_reported_at_their_place(project, capsys, text, line, column, message):
    p = write(project, text)
    with pytest.raises(RuleTestError) as e:
        Runner().prepare(p)
    assert message in str(e.value), str(e.value)
    assert (e.value.line, e.value.column) == (line, column), str(e.value)
    assert e.value.hint  # what to do
    assert main(["test", str(p)]) == 2
    err = capsys.readouterr().err
    assert f"t.test.yaml:{line}:{column}: " in err and message in err and "Traceback" not in err


def test_a_folder_of_grammars_names_its_grammar_files(project, tmp_path):
    (project / "more").mkdir()
    for name in ("safety.yaml", "body.yaml"):
        shutil.move(project / name, project / "more" / name)
    (project / "more" / "notes.yaml").write_text("just: notes\n")
    p = write(project, "grammars: [speech.yaml, more/]\ncases:\n" + FALL + "      fires: []\n")
    with pytest.raises(RuleTestError) as e:
        load_rule_tests(p)
    assert str(e.value).startswith(f"{p}:1:25: grammar more/ is a folder, not a grammar file")
    assert e.value.hint.startswith("name the grammar files in it: grammars: [more/body.yaml, more/safety.yaml]")


# ------------------------------------------------------------ agents: --

def declared_project(project: Path) -> Path:
    """A project that declares the three agents (grammar-only)."""
    (project / "pyproject.toml").write_text(
        f'[tool.clarc]\nontology = "{(ROOT / "rules" / "ontology.yaml").as_posix()}"\n\n'
        '[tool.clarc.agents]\nbody = "body.yaml"\n\n'
        '[tool.clarc.agents.cutter]\ngrammar = "safety.yaml"\n')
    return project


def test_agents_names_the_projects_declared_agents(project):
    (project / "pyproject.toml").write_text(
        f'[tool.clarc]\nontology = "{(ROOT / "rules" / "ontology.yaml").as_posix()}"\n'
        f'grammars = "."\n\n[tool.clarc.agents]\nbody = "body.yaml"\n')
    # speech and safety are CLARC's own: the project's grammar folder has files of those names.
    p = write(project, "agents: [body, safety, speech]\ncases:\n" + FALL
              + "      fires: [speech.start_speaking, body.posture, safety.patient_fell]\n"
              + "      cancelled: [speech.start_speaking]\n")
    tf = load_rule_tests(p)
    assert tf.agents == ("speech", "safety", "body")  # in the order a session starts them
    assert [g.name for g in tf.grammars] == ["speech.yaml", "safety.yaml", "body.yaml"]
    r = Runner().run_file(p)[0]
    assert r.passed, r.problems


def test_agents_uses_clarcs_own_grammars():
    tf = load_rule_tests(ROOT / "grammars" / "tests" / "agents.test.yaml")
    assert tf.agents == ("speech", "hmc", "safety", "pelea")
    assert all(p.resolve().parent == (ROOT / "grammars").resolve() for p in tf.grammars)


@pytest.mark.parametrize("agents, column, message", [
    ("[body, speach]", 16, "no agent 'speach' is declared (did you mean 'speech'?)"),
    ("[body, body]", 16, "agent 'body' is named twice"),
    ("[cutter]", 10, "agent 'cutter' is declared with the grammar"),
    ("body", 9, "'agents' is a list of declared agents"),
])
def test_agents_that_are_not_declared(project, capsys, agents, column, message):
    declared_project(project)
    p = write(project, f"agents: {agents}\ncases:\n" + FALL + "      fires: []\n")
    with pytest.raises(RuleTestError) as e:
        Runner().prepare(p)
    assert message in str(e.value) and (e.value.line, e.value.column) == (1, column), str(e.value)
    assert main(["test", str(p)]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_a_declared_grammar_that_is_missing(project):
    (project / "pyproject.toml").write_text('[tool.clarc]\n\n[tool.clarc.agents]\nbody = "nobody.yaml"\n')
    p = write(project, "agents: [body]\ncases:\n" + FALL + "      fires: []\n")
    with pytest.raises(RuleTestError) as e:
        load_rule_tests(p)
    assert "the grammar of agent 'body'" in str(e.value) and e.value.line == 1
