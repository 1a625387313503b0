"""A pytest plugin: ``*.test.yaml`` rule-test files are collected as tests.

Each case becomes one test item named after it; a failing case shows the
same report as ``clarc test``. Registered through the ``pytest11`` entry
point, so installing clarc is enough.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterator

import pytest

from clarc.errors import ClarcError
from clarc.testing.cases import Case, RuleTestFile, load_rule_tests
from clarc.testing.runner import CaseResult, Runner, Suite

_RUNNER_KEY = pytest.StashKey[Runner]()
_SUITES_KEY = pytest.StashKey[dict[Path, Suite]]()  # each file prepared once, for all its cases


class RuleTestFailed(Exception):
    def __init__(self, result: CaseResult) -> None:
        super().__init__(result.id)
        self.result = result


class RuleTestFile_(pytest.File):
    def collect(self) -> Iterator["RuleTestItem"]:
        try:
            tf = load_rule_tests(self.path)
        except ClarcError as e:
            raise self.CollectError(str(e)) from e
        for case in tf.cases:
            yield RuleTestItem.from_parent(self, name=case.name, tf=tf, case=case)


class RuleTestItem(pytest.Item):
    def __init__(self, *, tf: RuleTestFile, case: Case, **kw: Any) -> None:
        super().__init__(**kw)
        self.tf = tf
        self.case = case

    def runtest(self) -> None:
        runner = self.config.stash.setdefault(_RUNNER_KEY, Runner())
        suites = self.config.stash.setdefault(_SUITES_KEY, {})
        if self.tf.path not in suites:
            try:
                suites[self.tf.path] = runner.prepare(self.tf)
            except ClarcError as e:
                raise RuleTestError(str(e)) from e
        suite = suites[self.tf.path]
        case = next(c for c in suite.tf.cases if c.name == self.case.name)
        try:
            result = runner.run_case(suite, case)
        except ClarcError as e:  # its snapshot does not load
            raise RuleTestError(str(e)) from e
        if not result.passed:
            raise RuleTestFailed(result)

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException], style: Any = None) -> Any:
        if isinstance(excinfo.value, RuleTestFailed):
            r = excinfo.value.result
            return "\n".join([f"rule test failed: {r.id}"] + [f"  {p}" for p in r.problems])
        if isinstance(excinfo.value, RuleTestError):
            return str(excinfo.value)
        return super().repr_failure(excinfo)

    def reportinfo(self) -> tuple[Path, int, str]:
        line = self.case.mark.line - 1 if self.case.mark else 0
        return self.path, line, f"rule test: {self.case.name}"


class RuleTestError(Exception):
    """The grammar or snapshot of a case cannot be loaded."""


def pytest_collect_file(parent: pytest.Collector, file_path: Path) -> pytest.Collector | None:
    if file_path.name.endswith((".test.yaml", ".test.yml")):
        return RuleTestFile_.from_parent(parent, path=file_path)
    return None
