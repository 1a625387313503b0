"""`clarc lint`: each planted mistake is reported at its line with its severity."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from clarc.cli import main
from clarc.lint.checks import REGISTRY

ROOT = Path(__file__).resolve().parents[2]

GOOD = """agent: speech
rules:
  - name: start_speaking
    match:
      nodes: {robot: robot, speaking: status, test: test, part: test_part}
      edges: ["test -is_in-> part {text: $text}"]
      where: "$text != ''"
    before: ["robot -is_not-> speaking"]
    during: ["robot -is-> speaking"]
    action: say(text=$text)
    after:  ["robot -finish-> speaking"]
"""


def lint_json(capsys, *args: str) -> tuple[int, list[dict]]:
    code = main(["lint", "--format", "json", *args])
    return code, json.loads(capsys.readouterr().out)


# (what to replace in GOOD, replacement, code, line, severity)
PLANTED = [
    ("    before:", "    befor:", "C002", 8, "error"),
    ('during: ["robot -is-> speaking"]', 'during: ["robot -is-> speaking"', "C001", 10, "error"),
    ("say(text=$text)", "say(text=$txt)", "C101", 10, "error"),
    ('after:  ["robot -finish-> speaking"]', 'after:  ["robot -finish-> speaking {x: $q}"]', "C101", 11, "error"),
    ("{text: $text}", "{text: $text, item: $item}", "C102", 6, "warning"),
    ("part: test_part}", "part: test_part, extra: person}", "C102", 5, "warning"),
    ("    action:", "    for: 8 secs\n    action:", "C103", 10, "error"),
    ("where: \"$text != ''\"", "where: \"$text = ''\"", "C104", 7, "error"),
    ("where: \"$text != ''\"", "where: \"$text > 3\"", "C105", 7, "error"),
    ("speaking: status,", "speaking: statu,", "C201", 5, "error"),
    ('before: ["robot -is_not-> speaking"]', 'before: ["robot -isnot-> speaking"]', "C202", 8, "error"),
    ("{text: $text}", "{txet: $text}", "C203", 6, "error"),
    ("where: \"$text != ''\"", "where: \"$text != '' and $robot.batery > 0.1\"", "C203", 7, "error"),
    ('during: ["robot -is-> speaking"]', 'during: ["speaking -is-> robot"]', "C204", 9, "error"),
    ('during: ["robot -is-> speaking"]', 'during: ["robot -is-> speaking", "robot -finish-> speaking"]',
     "C205", 9, "error"),
    ('after:  ["robot -finish-> speaking"]', 'after:  ["robot -finish-> speaking", "robot -RT-> part", '
     '"test -RT-> part"]', "C206", 11, "error"),
    ("  - name: start_speaking", "  - name: start_speaking\n    description: twice", "C003", 3, "error"),
    ('      where: "$text != \'\'"\n    before:', '    before:', None, 0, ""),  # C302, below
    ("say(text=$text)", "speak(text=$text)", "C303", 10, "error"),
    ("say(text=$text)", "say(txt=$text)", "C305", 10, "error"),
    ('before: ["robot -is_not-> speaking"]', 'before: ["robot -is_not-> speaking", "robot -searching-> test"]',
     "C204", 8, "error"),
]


PLANTED = [p for p in PLANTED if p[2] is not None] + [
    # back to its before-state with no guard: fires again and again
    ("      where: \"$text != ''\"\n", "", "C302", 3, "warning"),
]


@pytest.mark.parametrize("old, new, code, line, severity", PLANTED)
def test_planted_mistake_is_reported_where_it_is(project, capsys, old, new, code, line, severity):
    assert old in GOOD
    text = GOOD.replace(old, new, 1)
    if code == "C302":
        text = text.replace('after:  ["robot -finish-> speaking"]', 'after:  ["robot -is_not-> speaking"]')
    if code == "C003":  # a second copy of the rule
        text = GOOD + GOOD.split("rules:\n")[1]
        line = 12
    f = project / "grammars" / "speech.yaml"
    f.write_text(text)
    status, diags = lint_json(capsys, str(f))
    assert diags, "nothing reported"
    assert all(set(d) == {"file", "line", "column", "severity", "code", "message", "hint"} for d in diags)
    hits = [d for d in diags if d["code"] == code]
    assert hits, diags
    assert hits[0]["line"] == line and hits[0]["severity"] == severity, hits
    assert hits[0]["file"] == str(f) and hits[0]["message"]
    assert status == (1 if any(d["severity"] == "error" for d in diags) else 0)


def test_unknown_event(project, capsys):
    f = project / "grammars" / "speech.yaml"
    f.write_text(GOOD + """  - name: heard
    on: anwser(value=$v)
    match: {nodes: {person: person, answer: {type: status, name: answer}}}
    before: ["person -waiting-> answer"]
    after: ["person -got-> answer {value: $v}"]
""")
    status, diags = lint_json(capsys, "--select", "C304", str(f))
    assert status == 1 and [(d["code"], d["line"]) for d in diags] == [("C304", 13)]
    assert "did you mean 'answer'" in diags[0]["message"]


def test_the_good_grammar_is_clean(project, capsys):
    f = project / "grammars" / "speech.yaml"
    f.write_text(GOOD)
    assert lint_json(capsys, str(f)) == (0, [])


def test_the_project_lints_clean(capsys):
    assert main(["lint", str(ROOT / "grammars"), str(ROOT / "rules"), str(ROOT / "examples")]) == 0
    assert capsys.readouterr().out == ""


def test_never_enabled_and_no_change(project, capsys):
    f = project / "grammars" / "g.yaml"
    f.write_text("""agent: person
rules:
  - name: lonely
    match: {nodes: {r: robot, p: person}}
    before: ["r -lost-> p"]
    after: ["r -lost-> p"]
""")
    status, diags = lint_json(capsys, str(f))
    codes = {(d["code"], d["line"]) for d in diags}
    assert ("C402", 5) in codes  # nothing writes 'lost', no snapshot has it
    assert ("C301", 3) in codes
    assert status == 0  # warnings only


def test_write_conflict_between_agents(project, capsys):
    (project / "grammars" / "speech.yaml").write_text(GOOD)
    other = project / "grammars" / "panel.yaml"
    other.write_text(GOOD.replace("agent: speech", "agent: panel").replace("say(text=$text)",
                                                                          "show(text=$text)"))
    status, diags = lint_json(capsys, str(other))
    conflicts = [d for d in diags if d["code"] == "C401"]
    assert conflicts and "'speech'" in conflicts[0]["message"] and "'panel'" in conflicts[0]["message"]
    assert main(["lint", "--strict", str(other)]) == 1
    capsys.readouterr()


def test_formats_select_ignore_and_explain(project, capsys):
    f = project / "grammars" / "speech.yaml"
    f.write_text(GOOD.replace("say(text=$text)", "say(text=$txt)").replace("    before:", "    befor:"))
    assert main(["lint", str(f)]) == 1
    out = capsys.readouterr().out
    assert f"{f}:10:" in out and "C101 error: unbound variable $txt" in out and "hint:" in out
    assert main(["lint", "--format", "github", str(f)]) == 1
    gh = capsys.readouterr().out
    assert gh.startswith("::error file=") and ",line=" in gh and "title=C" in gh
    _, only = lint_json(capsys, "--select", "C101", str(f))
    assert {d["code"] for d in only} == {"C101"}
    _, rest = lint_json(capsys, "--ignore", "unbound-variable,C002", str(f))
    assert not {d["code"] for d in rest} & {"C101", "C002"}
    assert main(["lint", "--explain", "C205"]) == 0
    doc = capsys.readouterr().out
    assert "Passing" in doc and "Failing" in doc and "exclusive" in doc
    assert main(["lint", "--list"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == len(REGISTRY)


def test_every_check_documents_a_passing_and_a_failing_example():
    codes = [c.code for c in REGISTRY]
    assert len(codes) == len(set(codes))
    for c in REGISTRY:
        assert "Passing" in c.doc() and "Failing" in c.doc(), c.code


def test_usage_and_io_errors(tmp_path, capsys):
    assert main(["lint", str(tmp_path / "missing")]) == 2
    assert main(["lint", "--explain", "C999"]) == 2
    assert main(["lint", "--select", "nonsense", str(tmp_path)]) == 2
    assert main(["lint"]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_broken_ontology_rule_test_and_snapshot(project, capsys):
    (project / "rules" / "bad_ontology.yaml").write_text("ontology: 1\ntypes:\n  a: {attrs: {x: real}}\n")
    (project / "grammars" / "bad.test.yaml").write_text(
        "grammar: speech.yaml\ncases: [{name: a, given: x.yaml, expect: {}}]\n")
    (project / "grammars" / "speech.yaml").write_text(GOOD)
    (project / "examples" / "broken.yaml").write_text(
        "dsr: 1\nnodes:\n  a: {type: world}\n  b: {type: robot}\n  c: {type: robot}\n"
        "edges:\n  - a -RT-> c\n  - b -RT-> c\n")
    status, diags = lint_json(capsys, str(project / "rules"), str(project / "grammars"),
                              str(project / "examples"))
    got = {(d["code"], Path(d["file"]).name, d["line"]) for d in diags}
    assert ("C501", "bad_ontology.yaml", 3) in got
    assert ("C502", "bad.test.yaml", 2) in got
    assert ("C503", "broken.yaml", 8) in got
    assert status == 1
