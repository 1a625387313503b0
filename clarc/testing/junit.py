"""Rule-test results as JUnit XML, the way pytest writes it (``clarc test --junit FILE``).

CI services (GitLab, Jenkins, GitHub test-report actions) read it: one
``<testsuite>`` per rule-test file inside ``<testsuites>``, each with its
``tests``, ``failures``, ``errors``, ``skipped`` and ``time``; one
``<testcase classname="FILE" name="CASE" time="...">`` per case, holding a
``<failure message="...">`` whose message and text give what was expected,
what happened and why a rule did not fire. A file that could not be run (a
malformed test file, grammar or snapshot) is a test case with an
``<error>``. Names and messages may hold anything: they are escaped, and the
characters XML 1.0 does not allow (most control characters) are dropped.
"""

from __future__ import annotations

import re
import socket
import xml.etree.ElementTree as ET
from datetime import datetime, timezone
from pathlib import Path
from typing import Protocol, Sequence, Union

from clarc.files import write_atomic
from clarc.testing.runner import CaseResult

class _Broken(Protocol):
    """A file that could not be run (the runner's ``BrokenFile``)."""

    @property
    def file(self) -> Path: ...

    @property
    def message(self) -> str: ...


Broken = Union[_Broken, tuple[Union[str, Path], str]]
"""A broken file, or ``(file, message)``."""

_NOT_XML = re.compile("[^\x09\x0a\x0d\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def xml_text(text: str) -> str:
    """``text`` without the characters XML 1.0 cannot hold (escaping is ElementTree's).

    >>> xml_text("bell\\x07 tab\\t ok")
    'bell tab\\t ok'
    """
    return _NOT_XML.sub("", text)


def _add(suite: ET.Element, key: str) -> None:
    suite.set(key, str(int(suite.get(key, "0")) + 1))


def junit_xml(results: Sequence[CaseResult], errors: Sequence[Broken] = (), *,
              name: str = "clarc test", timestamp: datetime | None = None,
              hostname: str | None = None) -> str:
    """The JUnit XML document of a ``clarc test`` run.

    Args:
        results: the cases run (:class:`~clarc.testing.runner.CaseResult`).
        errors: the files that could not be run (the runner's ``BrokenFile``'s,
            or ``(file, message)`` pairs).
        name: the name of the whole run (``<testsuites name=...>``).
        timestamp: when the run started (default: now).
        hostname: the machine (default: this one's name).
    """
    stamp = (timestamp or datetime.now(timezone.utc)).isoformat(timespec="seconds")
    host = hostname if hostname is not None else socket.gethostname()
    root = ET.Element("testsuites", {"name": xml_text(name)})
    suites: dict[str, ET.Element] = {}
    seconds: dict[str, float] = {}

    def suite_of(file: str) -> ET.Element:
        if file not in suites:
            suites[file] = ET.SubElement(root, "testsuite", {
                "name": xml_text(file), "errors": "0", "failures": "0", "skipped": "0", "tests": "0",
                "time": "0.000", "timestamp": stamp, "hostname": xml_text(host)})
            seconds[file] = 0.0
        return suites[file]

    for r in results:
        file = str(r.file)
        suite = suite_of(file)
        _add(suite, "tests")
        seconds[file] += r.seconds
        case = ET.SubElement(suite, "testcase", {"classname": xml_text(file), "name": xml_text(r.case.name),
                                                 "time": f"{r.seconds:.3f}"})
        if not r.passed:
            _add(suite, "failures")
            lines = [p.rstrip() for p in r.problems] or ["the case failed"]
            where = f"{file}:{r.case.mark.line}" if r.case.mark else file
            failure = ET.SubElement(case, "failure", {
                "message": xml_text("; ".join(p.strip() for p in lines)),
                "type": "RuleTestFailure"})
            failure.text = xml_text(f"{where}: {r.case.name}\n" + "\n".join(lines) + "\n")
    for broken in errors:
        where, message = broken if isinstance(broken, tuple) else (broken.file, broken.message)
        file = str(where)
        suite = suite_of(file)
        _add(suite, "tests")
        _add(suite, "errors")
        case = ET.SubElement(suite, "testcase", {"classname": xml_text(file),
                                                 "name": xml_text(Path(file).name), "time": "0.000"})
        first = message.strip().splitlines()[0] if message.strip() else "the file could not be run"
        error = ET.SubElement(case, "error", {"message": xml_text(first), "type": "RuleTestError"})
        error.text = xml_text(message.rstrip() + "\n")
    totals = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
    for file, suite in suites.items():
        suite.set("time", f"{seconds[file]:.3f}")
        for key in totals:
            totals[key] += int(suite.get(key, "0"))
    for key, n in totals.items():
        root.set(key, str(n))
    root.set("time", f"{sum(seconds.values()):.3f}")
    ET.indent(root)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_junit(path: str | Path, results: Sequence[CaseResult],
                errors: Sequence[Broken] = (), *, name: str = "clarc test",
                timestamp: datetime | None = None) -> None:
    """Write :func:`junit_xml` to ``path`` atomically (whole or not at all).

    Raises:
        UsageError: the file cannot be written (a missing or read-only folder).
    """
    write_atomic(path, junit_xml(results, errors, name=name, timestamp=timestamp))
