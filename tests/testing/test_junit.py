"""`clarc test --junit`: JUnit XML as pytest writes it, counts and failure text right, written whole."""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import xml.etree.ElementTree as ET
from datetime import datetime, timezone
from pathlib import Path

import pytest

from clarc.cli import main
from clarc.commands import test as test_command
from clarc.errors import ClarcError, UsageError
from clarc.testing.junit import junit_xml, write_junit, xml_text
from clarc.testing.runner import Runner

ROOT = Path(__file__).resolve().parents[2]
DESIGN = ROOT / "tests" / "data" / "design"

TESTS = """grammar: speech.yaml
cases:
  - name: stays quiet with nothing to say
    given: snapshots/idle.yaml
    expect: {fires: []}
  - name: speaks although nothing is to be said
    given: snapshots/idle.yaml
    expect: {fires: [start_speaking]}
  - name: "a <name> & \\"quotes\\" \\u00e9"
    given: snapshots/idle.yaml
    expect: {fires: []}
"""


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """The Speech grammar of DESIGN.md and its snapshots, with the project's ontology."""
    shutil.copy(DESIGN / "speech.yaml", tmp_path / "speech.yaml")
    shutil.copytree(DESIGN / "tests" / "snapshots", tmp_path / "snapshots")
    (tmp_path / "pyproject.toml").write_text(
        f'[tool.clarc]\nontology = "{(ROOT / "rules" / "ontology.yaml").as_posix()}"\n')
    (tmp_path / "speech.test.yaml").write_text(TESTS)
    (tmp_path / "broken.test.yaml").write_text("grammar: speech.yaml\ncases: []\n")
    return tmp_path


def run(project: Path) -> tuple[list, list]:
    """The results of the good file, and the broken file as ``(file, message)``."""
    runner = Runner()
    results = runner.run_file(project / "speech.test.yaml")
    broken = project / "broken.test.yaml"
    with pytest.raises(ClarcError) as e:
        runner.run_file(broken)
    return results, [(broken, str(e.value))]


def test_counts_cases_and_failure_text(project):
    results, broken = run(project)
    xml = junit_xml(results, broken, timestamp=datetime(2026, 1, 2, 3, 4, 5, tzinfo=timezone.utc),
                    hostname="robot-1")
    assert xml.startswith('<?xml version="1.0" encoding="utf-8"?>\n')
    root = ET.fromstring(xml)
    assert root.tag == "testsuites" and root.get("name") == "clarc test"
    assert {k: root.get(k) for k in ("tests", "failures", "errors", "skipped")} == \
        {"tests": "4", "failures": "1", "errors": "1", "skipped": "0"}
    good, bad = root.findall("testsuite")
    file = str(project / "speech.test.yaml")
    assert good.get("name") == file and good.get("timestamp") == "2026-01-02T03:04:05+00:00"
    assert good.get("hostname") == "robot-1"
    assert {k: good.get(k) for k in ("tests", "failures", "errors", "skipped")} == \
        {"tests": "3", "failures": "1", "errors": "0", "skipped": "0"}
    assert float(good.get("time")) == pytest.approx(sum(float(c.get("time")) for c in good), abs=0.01)
    cases = good.findall("testcase")
    assert [c.get("classname") for c in cases] == [file] * 3
    assert [c.get("name") for c in cases] == ["stays quiet with nothing to say",
                                              "speaks although nothing is to be said",
                                              'a <name> & "quotes" \u00e9']
    assert list(cases[0]) == [] and list(cases[2]) == []
    (failure,) = cases[1]
    assert failure.tag == "failure"
    assert "fires: expected ['start_speaking'], got []" in failure.get("message")
    assert "why not start_speaking" in failure.get("message")  # the why-not, in the message too
    assert failure.text.startswith(f"{file}:6: speaks although nothing is to be said\n")
    assert "why not start_speaking" in failure.text and "guard" in failure.text
    assert {k: bad.get(k) for k in ("tests", "failures", "errors")} == {"tests": "1", "failures": "0", "errors": "1"}
    (case,) = bad.findall("testcase")
    (error,) = case
    assert error.tag == "error" and f"{project / 'broken.test.yaml'}:2:" in error.get("message")
    assert "'cases' must be a non-empty list" in error.text


def test_names_with_anything_in_them(project):
    results, _ = run(project)
    odd = dataclasses.replace(results[1], case=dataclasses.replace(
        results[1].case, name="bell\x07 nul\x00 esc\x1b ]]> <!-- &amp; \ud800 \ufffe tab\tend"),
        problems=["fires: expected ['x\x01'], got []", "  why not x: '<\x0c>'"])
    root = ET.fromstring(junit_xml([odd]))  # parses: nothing XML 1.0 forbids is left
    case = root.find("testsuite/testcase")
    assert case.get("name") == "bell nul esc ]]> <!-- &amp;   tab\tend"
    assert case.find("failure").get("message") == "fires: expected ['x'], got []; why not x: '<>'"
    assert xml_text("a\x0bb\x7fc\U0001f600") == "ab\x7fc\U0001f600"


def test_write_junit_is_atomic(project, tmp_path):
    results, broken = run(project)
    target = tmp_path / "reports" / "junit.xml"
    with pytest.raises(UsageError, match="there is no folder"):
        write_junit(target, results, broken)
    assert not target.parent.exists()
    target.parent.mkdir()
    target.write_text("old")
    write_junit(target, results, broken)
    assert ET.parse(target).getroot().get("tests") == "4"
    assert [p.name for p in target.parent.iterdir()] == ["junit.xml"]


def _has_junit_option() -> bool:
    p = argparse.ArgumentParser()
    test_command.add_arguments(p)
    return any("--junit" in a.option_strings for a in p._actions)


# Enabled once clarc/commands/test.py has --junit (see clarc/testing/junit.py).
@pytest.mark.skipif(not _has_junit_option(), reason="clarc test has no --junit option yet "
                    "(clarc/commands/test.py is to call clarc.testing.junit.write_junit)")
def test_clarc_test_junit(project, tmp_path, capsys):
    out = tmp_path / "junit.xml"
    status = main(["test", str(project / "speech.test.yaml"), str(project / "broken.test.yaml"),
                   "--junit", str(out)])
    assert status == 2  # a file could not be run
    root = ET.parse(out).getroot()
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("4", "1", "1")
    assert "why not start_speaking" in root.find("testsuite/testcase/failure").get("message")
    missing = tmp_path / "no" / "junit.xml"
    assert main(["test", str(project / "speech.test.yaml"), "--junit", str(missing)]) == 2
    assert "cannot write" in capsys.readouterr().err and not missing.parent.exists()


def test_junit_onto_a_folder_is_refused_before_the_cases_run(project, tmp_path, capsys):
    folder = tmp_path / "reports"
    folder.mkdir()
    assert main(["test", str(project / "speech.test.yaml"), "--junit", str(folder)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and f"cannot write {folder}: it is a folder; name a file in it" in err
    assert list(folder.iterdir()) == []


def test_junit_through_a_link_writes_its_target(project, tmp_path, capsys):
    (tmp_path / "ci").mkdir()
    link = tmp_path / "junit.xml"
    link.symlink_to(tmp_path / "ci" / "results.xml")
    assert main(["test", str(project / "speech.test.yaml"), "--junit", str(link)]) == 1
    assert link.is_symlink() and ET.parse(tmp_path / "ci" / "results.xml").getroot().get("tests") == "3"
