"""Loading grammars: DESIGN.md's example, and every bad input at file:line:col."""

from __future__ import annotations

from pathlib import Path

import pytest

from clarc.errors import GrammarError
from clarc.grammar.durations import format_duration, parse_duration
from clarc.grammar.loader import GrammarLoader, load_grammar, loads_grammar
from clarc.grammar.model import Const, Var

ROOT = Path(__file__).resolve().parents[2]
DESIGN = ROOT / "tests" / "data" / "design"  # DESIGN.md's examples, verbatim


def test_design_grammar_loads_with_positions():
    g = load_grammar(DESIGN / "speech.yaml")
    assert g.agent == "speech"
    start, got, silence = g.rules
    assert start.name == "start_speaking" and start.action.name == "say"
    assert start.match.edges[0].attrs == {"text": Var("text")}
    assert str(start.match.where) == "$text != ''"
    assert got.on.name == "answer" and got.on.args == {"value": Var("value")}
    assert silence.for_ == 8.0
    assert start.mark.file.endswith("speech.yaml") and start.mark.line == 4
    assert start.before.elements[0].mark.line == 9


def test_node_patterns_by_type_name_and_attrs():
    g = loads_grammar("""
agent: t
rules:
  - name: r
    description: a rule with every kind of node pattern
    priority: 3
    match:
      nodes:
        robot: {type: robot, name: robot, attrs: {battery: $b}}
        part: {type: test_part, attrs: {kind: question}}
        any: {}
      where: "$b < 0.2"
    before: ["!robot -is-> any", "part {spoken: $s}"]
    after: ["part {spoken: ''}"]
""")
    r = g.rules[0]
    assert r.priority == 3 and r.description.startswith("a rule")
    assert r.match.nodes["robot"].name == "robot"
    assert r.match.nodes["part"].attrs == {"kind": Const("question")}
    assert r.match.nodes["any"].type is None
    assert r.before.elements[0].negated


def err(text: str) -> GrammarError:
    loader = GrammarLoader("g.yaml")
    assert loader.load_text(text) is None, "expected an error"
    return loader.errors[0]


RULE = """agent: speech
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


@pytest.mark.parametrize("old, new, line, col, message, hint", [
    ("agent: speech", "agent: speech\n  bad: [", 2, 6, "YAML syntax error", "indentation"),
    ("    before:", "    befor:", 8, 5, "unknown key 'befor' in a rule (did you mean 'before'?)", "allowed keys"),
    ("during: [\"robot -is-> speaking\"]", "during: [\"robot -is-> speaking {t: $q}\"]", 9, 15,
     "unbound variable $q in during", "bind it in match or before"),
    ("after:  [\"robot -finish-> speaking\"]", "after:  [\"robot -finish-> speaking {t: $q}\"]", 11, 15,
     "unbound variable $q in after", "-> $q"),
    ("say(text=$text)", "say(text=$txt)", 10, 13, "unbound variable $txt in the argument text of say",
     "bind it"),
    ("where: \"$text != ''\"", "where: \"$texte != ''\"", 7, 15, "unbound variable $texte in where", ""),
    ("where: \"$text != ''\"", "where: \"$text = ''\"", 7, 21, "", "'=='"),
    ("    action:", "    for: 8 seconds\n    action:", 10, 10, "not a duration", "1m30s"),
    ("edges: [\"test -is_in-> part {text: $text}\"]", "edges: [\"test -is_in-> prat {text: $text}\"]",
     6, 16, "unknown node variable 'prat'", "declare it under match.nodes"),
    ("after:  [\"robot -finish-> speaking\"]",
     "after:  [\"robot -finish-> speaking\", \"robot -RT-> part\", \"test -RT-> part\"]", 11, 63,
     "second RT parent", "remove"),
    ("say(text=$text)", "say($text)", 10, 17, "has no name", "say(key=value)"),
    ("    match:", "    match: !!python/object/apply:os.system ['echo hi']\n    matc:", 4, 12, "tag", ""),
])
def test_bad_grammar_says_where_and_what_to_write(old, new, line, col, message, hint):
    assert old in RULE
    e = err(RULE.replace(old, new, 1))
    assert (e.line, e.column) == (line, col), str(e)
    assert message in e.message, str(e)
    assert hint in e.hint, str(e)
    assert str(e).startswith(f"g.yaml:{line}:{col}: ")


def test_every_problem_is_collected_for_the_linter():
    loader = GrammarLoader("g.yaml")
    loader.load_text(RULE.replace("    before:", "    befor:").replace("say(text=$text)", "say(text=$x)"))
    messages = [e.message for e in loader.errors]
    assert any("befor" in m for m in messages) and any("$x" in m for m in messages)


def test_duplicate_rule_and_duplicate_element():
    text = RULE + RULE.split("rules:\n")[1]
    e = err(text)
    assert "duplicate rule name 'start_speaking'" in e.message and e.line == 12
    e = err(RULE.replace('before: ["robot -is_not-> speaking"]',
                         'before: ["robot -is_not-> speaking", "robot -is_not-> speaking"]'))
    assert "already in the pattern" in e.message


def test_load_grammar_raises_the_first_error(tmp_path):
    p = tmp_path / "g.yaml"
    p.write_text("agent: x\nrules: 3\n")
    with pytest.raises(GrammarError, match=r"g.yaml:2:8: 'rules' must be a list"):
        load_grammar(p)
    with pytest.raises(GrammarError, match="cannot read file"):
        load_grammar(tmp_path / "missing.yaml")


def test_rule_files_never_execute_code(tmp_path):
    marker = tmp_path / "pwned"
    for text in [
        f"agent: x\nrules: !!python/object/apply:os.system ['touch {marker}']\n",
        "agent: x\nrules:\n  - name: r\n    match:\n      nodes: {r: robot}\n"
        f"      where: \"__import__('os').system('touch {marker}')\"\n",
        "agent: x\nrules:\n  - name: r\n    match:\n      nodes: {r: robot}\n"
        f"    action: run(x=open('{marker}', 'w'))\n",
    ]:
        with pytest.raises(GrammarError):
            loads_grammar(text)
    assert not marker.exists()


@pytest.mark.parametrize("text, seconds", [("8s", 8), ("1m30s", 90), ("500ms", 0.5),
                                            ("2h", 7200), (3, 3), ("1.5s", 1.5)])
def test_durations(text, seconds):
    assert parse_duration(text) == seconds
    assert parse_duration(format_duration(parse_duration(text))) == seconds


@pytest.mark.parametrize("bad", ["8", "8 seconds", "-1s", "1m-3s", "", True, [1]])
def test_bad_durations(bad):
    with pytest.raises(ValueError, match="duration"):
        parse_duration(bad)


def test_a_not_pattern_as_a_block_list_of_mappings():
    # "- nodes: {...}" is a YAML mapping item, not an unquoted element like
    # "- part {spoken: x}": both forms can share a file.
    g = loads_grammar("""
agent: pelea
rules:
  - name: r
    match:
      nodes: {item: item, person: person, answer: status}
      edges: ["person -got-> answer {value: $value}"]
      not:
        - nodes: {opt: option}
          edges: ["item -has-> opt"]
          where: "$opt.index == $value"
    after:
      - item {status: 'unclear'}
""")
    (rule,) = g.rules
    (nac,) = rule.match.nots
    assert set(nac.nodes) == {"opt"} and nac.where is not None
    assert rule.after.elements[0].mark.line == 13
