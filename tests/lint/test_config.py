"""`[tool.clarc.lint]` and disable comments: what runs where, at what severity, and every mistake in them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from clarc.cli import main
from clarc.lint.config import glob_pattern
from clarc.lint.tomlpos import locate

ROOT = Path(__file__).resolve().parents[2]

# Five problems at known places: C102 (5:83, warning), C301 (12:11, warning),
# C402 (14:15, warning), C203 (18:15 and 19:14, errors).
GRAMMAR = """agent: speech
rules:
  - name: start_speaking
    match:
      nodes: {robot: robot, speaking: status, test: test, part: test_part, extra: person}
      edges: ["test -is_in-> part {text: $text}"]
      where: "$text != ''"
    before: ["robot -is_not-> speaking"]
    during: ["robot -is-> speaking"]
    action: say(text=$text)
    after:  ["robot -finish-> speaking"]
  - name: lonely
    match: {nodes: {r: robot, p: person}}
    before: ["r -lost-> p"]
    after: ["r -lost-> p"]
  - name: typo
    match: {nodes: {r: robot, p: person}}
    before: ["r -is_with-> p {nme: 1}"]
    after: ["r -is_with-> p {nme: 2}"]
"""
PLANTED = {"C102", "C301", "C402", "C203"}
HEAD = '[tool.clarc]\nontology = "rules/ontology.yaml"\n'


@pytest.fixture
def project(project: Path) -> Path:
    """The lint tests' project (tests/lint/conftest.py) with the grammar above."""
    (project / "grammars" / "speech.yaml").write_text(GRAMMAR)
    return project


def configure(project: Path, lint_table: str) -> None:
    (project / "pyproject.toml").write_text(HEAD + "\n" + lint_table)


def lint(capsys, *args: str) -> tuple[int, list[dict]]:
    code = main(["lint", "--format", "json", *args])
    out = capsys.readouterr().out
    return code, json.loads(out) if out else []


def planted(diags: list[dict]) -> dict[tuple[str, int], str]:
    """(code, line) -> severity of the planted problems reported."""
    return {(d["code"], d["line"]): d["severity"] for d in diags if d["code"] in PLANTED}


# ------------------------------------------------------------ precedence ---


def test_without_configuration_every_check_reports(project, capsys):
    status, diags = lint(capsys, str(project / "grammars"))
    assert planted(diags) == {("C102", 5): "warning", ("C301", 12): "warning", ("C402", 14): "warning",
                              ("C203", 18): "error", ("C203", 19): "error"}
    assert status == 1


def test_select_and_ignore_in_the_file(project, capsys):
    configure(project, '[tool.clarc.lint]\nselect = ["C1", "C3"]\nignore = ["C102"]\n')
    _, diags = lint(capsys, str(project / "grammars"))
    assert all(d["code"][:2] in ("C1", "C3") and d["code"] != "C102" for d in diags)
    assert set(planted(diags)) == {("C301", 12)}


def test_the_most_specific_selector_wins(project, capsys):
    configure(project, '[tool.clarc.lint]\nselect = ["C102"]\nignore = ["C1"]\n')
    _, diags = lint(capsys, str(project / "grammars"))
    assert {d["code"] for d in diags} == {"C102"}  # C102 is more specific than C1
    configure(project, '[tool.clarc.lint]\nselect = ["C"]\nignore = ["never-enabled", "C2"]\n')
    _, diags = lint(capsys, str(project / "grammars"))
    assert set(planted(diags)) == {("C102", 5), ("C301", 12)}


def test_command_line_select_replaces_the_files_choice_and_ignore_adds(project, capsys):
    configure(project, '[tool.clarc.lint]\nignore = ["C102", "C301"]\n')
    g = str(project / "grammars")
    _, diags = lint(capsys, g)
    assert set(planted(diags)) == {("C402", 14), ("C203", 18), ("C203", 19)}
    _, diags = lint(capsys, "--select", "C102", g)  # what the file ignored comes back
    assert {d["code"] for d in diags} == {"C102"}
    _, diags = lint(capsys, "--ignore", "C2", g)  # on top of the file's ignore
    assert set(planted(diags)) == {("C402", 14)}
    _, diags = lint(capsys, "--no-config", g)
    assert len(planted(diags)) == 5


def test_severity_overrides(project, capsys):
    g = str(project / "grammars")
    configure(project, '[tool.clarc.lint]\nignore = ["C2"]\n')
    assert lint(capsys, g)[0] == 0  # warnings only
    configure(project, '[tool.clarc.lint]\nignore = ["C2"]\nseverity = {C4 = "error", C402 = "warning", C3 = "error"}\n')
    status, diags = lint(capsys, g)
    assert planted(diags) == {("C102", 5): "warning", ("C301", 12): "error", ("C402", 14): "warning"}
    assert status == 1  # C301 is an error now
    configure(project, '[tool.clarc.lint]\nseverity = {unknown-attribute = "warning"}\n')
    status, diags = lint(capsys, g)
    assert planted(diags)[("C203", 18)] == "warning" and status == 0


def test_per_file_ignores(project, capsys):
    (project / "grammars" / "experimental").mkdir()
    (project / "grammars" / "experimental" / "speech.yaml").write_text(GRAMMAR)
    configure(project, '[tool.clarc.lint.per-file-ignores]\n"grammars/experimental/*.yaml" = ["C402", "C2"]\n'
                       '"speech.yaml" = ["unused-variable"]\n')
    _, diags = lint(capsys, str(project / "grammars"))
    stable = {(d["code"], d["line"]) for d in diags if d["code"] in PLANTED and "experimental" not in d["file"]}
    trial = {(d["code"], d["line"]) for d in diags if d["code"] in PLANTED and "experimental" in d["file"]}
    assert stable == {("C301", 12), ("C402", 14), ("C203", 18), ("C203", 19)}
    assert trial == {("C301", 12)}


def test_the_nearest_project_configures_its_files(project, capsys):
    configure(project, '[tool.clarc.lint]\nignore = ["C3"]\n')
    sub = project / "sub"
    (sub / "grammars").mkdir(parents=True)
    (sub / "grammars" / "speech.yaml").write_text(GRAMMAR)
    (sub / "pyproject.toml").write_text('[tool.clarc]\n[tool.clarc.lint]\nignore = ["C1"]\n')
    _, diags = lint(capsys, str(project / "grammars"), str(sub / "grammars"))
    outer = {d["code"] for d in diags if "/sub/" not in d["file"]} & PLANTED
    inner = {d["code"] for d in diags if "/sub/" in d["file"]} & PLANTED
    assert "C301" not in outer and "C102" in outer
    assert "C102" not in inner and "C301" in inner


def test_globs():
    assert glob_pattern("grammars/experimental").fullmatch("grammars/experimental/a/b.yaml")
    assert not glob_pattern("grammars/experimental").fullmatch("grammars/experimental2/b.yaml")
    assert glob_pattern("**/tests/*.yaml").fullmatch("tests/a.yaml")
    assert glob_pattern("g/[!x]*.yaml").fullmatch("g/a.yaml")
    assert not glob_pattern("g/[!x]*.yaml").fullmatch("g/x.yaml")
    assert not glob_pattern("g/?.yaml").fullmatch("g/ab.yaml")


# -------------------------------------------------------- bad settings ---

# (the [tool.clarc.lint] part of pyproject.toml, line, column, words of the message)
BAD = [
    ('[tool.clarc.lint]\nselct = ["C1"]\n', 5, 1, "unknown key 'selct' (did you mean 'select'?)"),
    ('[tool.clarc.lint]\nselect = "C1"\n', 5, 1, "select must be a list of checks, not a string"),
    ('[tool.clarc.lint]\nignore = ["C102", "C999"]\n', 5, 19, "ignore: no check 'C999'"),
    ('[tool.clarc.lint]\nignore = [\n  "C102",\n  "C10Z",\n]\n', 7, 3, "no check 'C10Z'"),
    ('[tool.clarc.lint]\nselect = [102]\n', 5, 1, "102 is not a check"),
    ('[tool.clarc.lint]\nseverity = {C402 = "fatal"}\n', 5, 20, "severity of C402: 'fatal' is not a severity"),
    ('[tool.clarc.lint]\nseverity = {C402 = 2}\n', 5, 13, "a number is not a severity"),
    ('[tool.clarc.lint]\nseverity = {C4022 = "error"}\n', 5, 13, "no check 'C4022' (did you mean 'C402'?)"),
    ('[tool.clarc.lint]\nseverity = "error"\n', 5, 1, "severity must be a table"),
    ('[tool.clarc.lint.severity]\nC402 = "Error"\n', 5, 8, "'Error' is not a severity"),
    ('[tool.clarc.lint]\nper-file-ignores = ["C1"]\n', 5, 1, "per-file-ignores must be a table"),
    ('[tool.clarc.lint.per-file-ignores]\n"grammars/*.yaml" = "C402"\n', 5, 1,
     "per-file-ignores 'grammars/*.yaml' must be a list"),
    ('[tool.clarc.lint.per-file-ignores]\n"grammars/*.yaml" = ["C402", "nonsense"]\n', 5, 30,
     "no check 'nonsense'"),
    ('[tool.clarc.lint.per-file-ignores]\n"" = ["C402"]\n', 5, 1, "an empty glob"),
    ("[tool.clarc.lint]\nlint.select = ['C1']\n", 5, 1, "unknown key 'lint'"),
    ('[tool.clarc.lint]\nselect = ["C1"\n', 5, 15, "not valid TOML"),  # the end of the unclosed array
]


@pytest.mark.parametrize("table, line, column, words", BAD)
def test_a_bad_setting_is_an_error_at_its_place(project, capsys, table, line, column, words):
    configure(project, table)
    status = main(["lint", str(project / "grammars")])
    out, err = capsys.readouterr()
    assert status == 2 and out == ""
    assert f"{project / 'pyproject.toml'}:{line}:{column}: " in err, err
    assert words in err and "hint:" in err and "Traceback" not in err


def test_lint_as_a_value_of_tool_clarc_must_be_a_table(project, capsys):
    (project / "pyproject.toml").write_text(HEAD + 'lint = ["C1"]\n')
    assert main(["lint", str(project / "grammars")]) == 2
    assert f"{project / 'pyproject.toml'}:3:1: [tool.clarc] lint must be a table" in capsys.readouterr().err


def test_bad_command_line_selectors(project, capsys):
    g = str(project / "grammars")
    assert main(["lint", "--select", "C1O2", g]) == 2
    assert "--select: no check 'C1O2' (did you mean 'C102'?)" in capsys.readouterr().err
    assert main(["lint", "--ignore", "C042", g]) == 2  # two characters swapped
    assert "--ignore: no check 'C042' (did you mean 'C402'?)" in capsys.readouterr().err
    assert main(["lint", "--select", "c401", g]) == 2
    assert "(did you mean 'C401'?)" in capsys.readouterr().err
    assert main(["lint", "--ignore", ",", g]) == 2
    assert "--ignore names no check" in capsys.readouterr().err


def test_positions_in_toml_text():
    text = ('[tool.clarc]\nlint.ignore = ["C102"]\n[tool.clarc.lint]\n'
            "severity = { C401 = 'error', 'C402' = {x = 1}, C9 = \"fatal\" }\n")
    assert locate(text, ("tool", "clarc", "lint", "ignore"), "C102") == (2, 16)
    assert locate(text, ("tool", "clarc", "lint", "severity", "C402", "x")) == (4, 40)
    assert locate(text, ("tool", "clarc", "lint", "severity", "C9"), "fatal") == (4, 53)
    assert locate(text, ("tool", "clarc", "lint", "nothing")) == (2, 1)  # the nearest: the table
    assert locate("", ("tool",)) == (1, 1)


# ----------------------------------------------------- disable comments ---


def with_comments(project: Path, **lines: str) -> Path:
    """The grammar with a comment appended to (or a line inserted before) some lines:
    ``l5="# clarc: ..."`` appends to line 5, ``b5="..."`` inserts a line before it."""
    out = []
    for i, line in enumerate(GRAMMAR.splitlines(), 1):
        if f"b{i}" in lines:
            out.append(lines[f"b{i}"])
        out.append(line + (f"  {lines[f'l{i}']}" if f"l{i}" in lines else ""))
    f = project / "grammars" / "speech.yaml"
    f.write_text("\n".join(out) + "\n")
    return f


def test_disable_on_the_line(project, capsys):
    f = with_comments(project, l5="# clarc: disable=C102", l14="# clarc: disable=never-enabled",
                      l18="# clarc: disable=C2 -- the attribute is coming in the next ontology")
    _, diags = lint(capsys, str(f))
    assert set(planted(diags)) == {("C301", 12), ("C203", 19)}  # C301 is reported on line 12
    assert not [d for d in diags if d["code"] == "C901"]


def test_disable_next_line_and_disable_file(project, capsys):
    f = with_comments(project, b14="    # clarc: disable-next-line=C402", b12="# clarc: disable-file=C203,C1")
    _, diags = lint(capsys, str(f))
    assert set(planted(diags)) == {("C301", 13)}  # lines shifted by the inserted comments
    assert not [d for d in diags if d["code"] == "C901"]


def test_bare_directives_turn_every_check_off(project, capsys):
    f = with_comments(project, l18="# clarc: disable", l5="# noqa")
    _, diags = lint(capsys, str(f))
    assert set(planted(diags)) == {("C301", 12), ("C402", 14), ("C203", 19)}
    with_comments(project, b1="# clarc: disable-file")
    assert lint(capsys, str(f)) == (0, [])


def test_noqa_is_an_alias(project, capsys):
    f = with_comments(project, l18="# noqa: C203 (coming in the next ontology)", l19="# noqa:C102,C203")
    _, diags = lint(capsys, str(f))
    assert not {("C203", 18), ("C203", 19)} & set(planted(diags))


def test_a_directive_inside_a_string_is_not_one(project, capsys):
    f = with_comments(project)
    f.write_text(f.read_text().replace('where: "$text != \'\'"', 'where: "$text != \' # clarc: disable-file\'"'))
    _, diags = lint(capsys, str(f))
    assert len(planted(diags)) == 5


def test_unknown_and_malformed_directives_are_reported_where_they_are(project, capsys):
    f = with_comments(project, l5="# clarc: disable=C102,C1O2", l12="# clarc: disabel=C301",
                      l14="# clarc: disable=C402 C301", l18="# noqa: C999", l19="# clarc: disable=")
    _, diags = lint(capsys, str(f))
    meta = {(d["line"], d["column"]): d["message"] for d in diags if d["code"] == "C901"}
    line5 = GRAMMAR.splitlines()[4]
    assert meta[(5, len(line5) + 2 + len("# clarc: disable=C102,") + 1)] == \
        "'# clarc: disable' names no check 'C1O2' (did you mean 'C102'?)"
    assert "unknown directive 'disabel'" in meta[(12, len(GRAMMAR.splitlines()[11]) + 2 + 10)]
    assert any("unexpected 'C301'" in m for (line, _), m in meta.items() if line == 14)
    assert any("no check 'C999'" in m for (line, _), m in meta.items() if line == 18)
    assert any("names no check" in m for (line, _), m in meta.items() if line == 19)
    assert all(d["severity"] == "warning" for d in diags if d["code"] == "C901")
    assert ("C102", 5) not in planted(diags)  # the known code still works
    assert ("C402", 14) not in planted(diags)  # and so does the first of a space-separated list


def test_a_stale_disable_comment_is_reported(project, capsys):
    f = with_comments(project, l8="# clarc: disable=C203", b9="    # clarc: disable=C102")
    _, diags = lint(capsys, str(f))
    stale = [d for d in diags if d["code"] == "C901"]
    assert [(d["line"], "reports nothing on this line" in d["message"]) for d in stale] == [(8, True), (9, True)]
    assert "disable-next-line" in stale[1]["hint"]  # a comment alone on its line covers only itself
    _, diags = lint(capsys, "--ignore", "C901", str(f))
    assert not [d for d in diags if d["code"] == "C901"]


@pytest.mark.parametrize("description", [
    "|\n      block scalar\n      # clarc: disable-file",
    ">\n      folded # clarc: disable-file",
    '"multi\n      # clarc: disable-file"',
    "'multi\n      # clarc: disable-file'",
])
def test_a_directive_inside_a_scalar_over_several_lines_is_text(project, capsys, description):
    f = project / "grammars" / "speech.yaml"
    f.write_text(GRAMMAR.replace("  - name: lonely\n",
                                 f"  - name: lonely\n    description: {description}\n"))
    _, diags = lint(capsys, str(f))
    assert {code for code, _ in planted(diags)} == PLANTED
    assert not [d for d in diags if d["code"] == "C901"]


def test_a_comment_after_a_block_scalar_header_is_a_comment(project, capsys):
    f = project / "grammars" / "speech.yaml"
    f.write_text(GRAMMAR.replace("  - name: lonely\n",
                                 "  - name: lonely\n    description: |  # clarc: disable-file=C301\n"
                                 "      # not a comment: the text\n"))
    _, diags = lint(capsys, str(f))
    assert {code for code, _ in planted(diags)} == PLANTED - {"C301"}


@pytest.mark.parametrize("broken", ['    after: ["r -lost-> p"\n', "    aftre: []\n"])
def test_disable_comments_of_a_file_that_did_not_load_are_not_stale(project, capsys, broken):
    f = with_comments(project, l5="# clarc: disable=C102", l14="# clarc: disable=C402")
    f.write_text(f.read_text().replace('    after: ["r -lost-> p"]\n', broken))
    _, diags = lint(capsys, str(f))
    assert {d["code"] for d in diags} & {"C001", "C002"}
    assert not [d for d in diags if d["code"] == "C901"]
    f = with_comments(project, l5="# clarc: disable=C1O2")  # an unknown code is still one
    f.write_text(f.read_text().replace('    after: ["r -lost-> p"]\n', broken))
    _, diags = lint(capsys, str(f))
    assert [d["message"] for d in diags if d["code"] == "C901"] == \
        ["'# clarc: disable' names no check 'C1O2' (did you mean 'C102'?)"]


@pytest.mark.parametrize("glob, words", [
    ("[", "glob '[': the '[' at character 1 opens a class that is never closed"),
    ("grammars/[ab.yaml", "never closed"),
    ("grammars/[z-a].yaml", "a class that matches nothing"),
])
def test_an_invalid_glob_is_an_error_at_its_place(project, capsys, glob, words):
    configure(project, f'[tool.clarc.lint.per-file-ignores]\n"grammars/*.yaml" = ["C1"]\n"{glob}" = ["C4"]\n')
    assert main(["lint", str(project / "grammars")]) == 2
    err = capsys.readouterr().err
    assert "pyproject.toml:6:1: [tool.clarc.lint] per-file-ignores: " in err and words in err
    assert "hint:" in err


def test_a_glob_class_holding_brackets_matches_them():
    assert glob_pattern("[[]x.yaml").fullmatch("[x.yaml")
    assert glob_pattern("[]]x.yaml").fullmatch("]x.yaml")
    assert glob_pattern("[!]]x.yaml").fullmatch("ax.yaml")


def test_a_pyproject_that_is_not_utf8_is_an_error_like_invalid_toml(project, capsys):
    (project / "pyproject.toml").write_bytes(b'[project]\nname = "caf\xe9"\n' + HEAD.encode())
    assert main(["lint", str(project / "grammars")]) == 2
    err = capsys.readouterr().err
    assert "pyproject.toml:2:12: not valid TOML: invalid UTF-8 (byte 0xe9)" in err
    assert "no [tool.clarc] ontology configured" not in err
    (project / "pyproject.toml").write_bytes(b'[project]\nname = "caf\xe9"\n')  # not clarc's: passed over
    assert main(["lint", str(project / "grammars")]) == 0
    assert "no [tool.clarc] ontology configured" in capsys.readouterr().err


def test_directives_on_lines_read_on_their_own(project, capsys):
    """An unquoted element item (which the loader quotes) and the lines after a syntax
    error are read line by line, as before: their comments still count."""
    f = project / "grammars" / "speech.yaml"
    f.write_text(GRAMMAR.replace('    before: ["r -is_with-> p {nme: 1}"]\n',
                                 "    before:\n      - r -is_with-> p {nme: 1}  # clarc: disable=C203\n"))
    _, diags = lint(capsys, str(f))
    assert [d["line"] for d in diags if d["code"] == "C203"] == [20]  # not 19, the item's line
    f.write_text(GRAMMAR.replace('    after: ["r -lost-> p"]\n', '    after: ["r -lost-> p"\n')
                 + "# clarc: disable=C1O2\n")
    _, diags = lint(capsys, str(f))
    assert [(d["line"], "no check 'C1O2'" in d["message"]) for d in diags if d["code"] == "C901"] == \
        [(len(GRAMMAR.splitlines()) + 1, True)]
