"""The rule-test file format (DESIGN.md, "Tools for rule authors").

::

    grammar: ../speech.yaml                 # or a list of grammars
    cases:
      - name: speaks a new sentence
        given: snapshots/question.yaml      # a snapshot file, or one inline
        events: ["answer(value=2)"]         # HAL events, in the syntax of `on:`
        advance: 8s                         # virtual time
        fail: [say]                         # these actions fail instead of succeeding
        expect:
          fires: [start_speaking]           # or [{start_speaking: {text: "..."}}]
          not_fires: [no_answer]
          actions: [{say: {text: "Do you need help to eat?"}}]
          during: ["robot -is-> speaking", "!robot -is_not-> speaking"]
          after:  ["robot -finish-> speaking"]
          error: exclusive-group            # a firing is rejected: its code (or
                                            # OntologyError / ontology / true for any)

Paths are relative to the test file. Every problem is a
:class:`~clarc.errors.GrammarError`-like :class:`RuleTestError` with file:line:col.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from clarc.dsr.elements import split_element
from clarc.dsr.errors import YAMLSourceError, excerpt
from clarc.dsr.ontology import did_you_mean
from clarc.dsr.source import Mark, key_mark_of, load_yaml, load_yaml_text, mark_of
from clarc.errors import SourceError
from clarc.grammar.durations import parse_duration

TOP_KEYS = {"grammar", "grammars", "cases", "description", "ontology"}
CASE_KEYS = {"name", "given", "events", "advance", "fail", "expect", "description"}
EXPECT_KEYS = {"fires", "not_fires", "actions", "during", "after", "error"}
_CALL = re.compile(r"^\s*([A-Za-z_]\w*)\s*\((.*)\)\s*$", re.S)


class RuleTestError(SourceError):
    """A rule-test file is malformed."""


@dataclass(frozen=True)
class Fire:
    rule: str
    bindings: dict[str, Any] | None = None  # names of nodes, or values
    mark: Mark | None = None


@dataclass(frozen=True)
class ActionExpect:
    name: str
    args: dict[str, Any] | None
    mark: Mark | None = None


@dataclass(frozen=True)
class EdgeExpect:
    """``src -label-> dst {attrs}`` (or a node ``name {attrs}``) that must (not) hold."""

    text: str
    negated: bool
    kind: str  # edge | node
    src: str
    label: str
    dst: str
    attrs: dict[str, Any]
    mark: Mark | None = None


@dataclass(frozen=True)
class Expect:
    fires: list[Fire] | None = None
    not_fires: list[str] = field(default_factory=list)
    actions: list[ActionExpect] | None = None
    during: list[EdgeExpect] = field(default_factory=list)
    after: list[EdgeExpect] = field(default_factory=list)
    error: str | None = None
    mark: Mark | None = None


@dataclass(frozen=True)
class Event:
    name: str
    args: dict[str, Any]
    mark: Mark | None = None


@dataclass(frozen=True)
class Case:
    name: str
    given: Any  # a Path to a snapshot, or inline snapshot data
    events: list[Event]
    advance: float
    fail: list[str]
    expect: Expect
    mark: Mark | None = None


@dataclass(frozen=True)
class RuleTestFile:
    path: Path
    grammars: list[Path]
    cases: list[Case]
    mark: Mark | None = None


class _Reader:
    def __init__(self, path: Path) -> None:
        self.path = path
        self.source = str(path)

    def fail(self, mark: Mark | None, message: str, hint: str = "") -> RuleTestError:
        return RuleTestError(message, file=self.source, line=mark.line if mark else 0,
                             column=mark.column if mark else 0, hint=hint)

    def keys(self, data: dict[str, Any], allowed: set[str], what: str) -> None:
        for k in data:
            if k not in allowed:
                raise self.fail(key_mark_of(data, k, getattr(data, "mark", None)),
                                f"unknown key {k!r} in {what}{did_you_mean(str(k), allowed)}",
                                hint="allowed: " + ", ".join(sorted(allowed)))

    def read(self, data: Any) -> RuleTestFile:
        root = getattr(data, "mark", None) or Mark(self.source, 1, 1)
        if not isinstance(data, dict):
            raise self.fail(root, "a rule-test file is a mapping with 'grammar' and 'cases'")
        self.keys(data, TOP_KEYS, "a rule-test file")
        raw = data.get("grammar", data.get("grammars"))
        if raw is None:
            raise self.fail(root, "missing 'grammar'", hint="grammar: ../speech.yaml")
        names = raw if isinstance(raw, list) else [raw]
        grammars = []
        for i, g in enumerate(names):
            m = mark_of(raw, i, root) if isinstance(raw, list) else mark_of(data, "grammar", root)
            if not isinstance(g, str):
                raise self.fail(m, "'grammar' is a path (or a list of paths)")
            p = (self.path.parent / g)
            if not p.is_file():
                raise self.fail(m, f"grammar file not found: {g}", hint=f"looked for {p}")
            grammars.append(p)
        cases_raw = data.get("cases")
        if not isinstance(cases_raw, list) or not cases_raw:
            raise self.fail(mark_of(data, "cases", root) if "cases" in data else root,
                            "'cases' must be a non-empty list")
        cases = []
        seen: set[str] = set()
        for i, c in enumerate(cases_raw):
            case = self.case(c, mark_of(cases_raw, i, root))
            if case.name in seen:
                raise self.fail(case.mark, f"duplicate case name {case.name!r}")
            seen.add(case.name)
            cases.append(case)
        return RuleTestFile(self.path, grammars, cases, root)

    def case(self, c: Any, mark: Mark) -> Case:
        if not isinstance(c, dict):
            raise self.fail(mark, "a case is a mapping with 'name', 'given' and 'expect'")
        self.keys(c, CASE_KEYS, "a case")
        name = c.get("name")
        if not isinstance(name, str) or not name.strip():
            raise self.fail(mark, "a case needs a 'name'")
        if "given" not in c:
            raise self.fail(mark, f"case {name!r} needs 'given' (a snapshot file or an inline snapshot)")
        given = c["given"]
        gm = mark_of(c, "given", mark)
        if isinstance(given, str):
            p = self.path.parent / given
            if not p.is_file():
                raise self.fail(gm, f"snapshot file not found: {given}", hint=f"looked for {p}")
            given = p
        elif not isinstance(given, dict):
            raise self.fail(gm, "'given' is a snapshot file path or an inline snapshot mapping")
        events = []
        raw_events = c.get("events") or []
        if not isinstance(raw_events, list):
            raise self.fail(mark_of(c, "events", mark), "'events' is a list like [\"answer(value=2)\"]")
        for i, e in enumerate(raw_events):
            events.append(self.event(e, mark_of(raw_events, i, mark)))
        advance = 0.0
        if "advance" in c:
            try:
                advance = parse_duration(c["advance"])
            except ValueError as e:
                raise self.fail(mark_of(c, "advance", mark), f"'advance': {e}") from e
        fail = c.get("fail") or []
        if not isinstance(fail, list) or not all(isinstance(x, str) for x in fail):
            raise self.fail(mark_of(c, "fail", mark), "'fail' is a list of action names")
        if "expect" not in c or not isinstance(c["expect"], dict):
            raise self.fail(mark_of(c, "expect", mark), f"case {name!r} needs an 'expect' mapping")
        return Case(name, given, events, advance, list(fail), self.expect(c["expect"],
                                                                        mark_of(c, "expect", mark)),
                    mark)

    def event(self, e: Any, mark: Mark) -> Event:
        if not isinstance(e, str) or not _CALL.match(e):
            raise self.fail(mark, f"cannot read event {excerpt(e)}", hint="write NAME(arg=value), e.g. answer(value=2)")
        m = _CALL.match(e)
        assert m is not None
        args: dict[str, Any] = {}
        body = m.group(2).strip()
        if body:
            try:
                parsed = load_yaml_text("{" + re.sub(r"(\w+)\s*=", r"\1: ", body) + "}", self.source)
            except YAMLSourceError as err:
                raise self.fail(mark, f"cannot read the arguments of {excerpt(e)}: {err.message}") from err
            if not isinstance(parsed, dict):
                raise self.fail(mark, f"cannot read the arguments of {excerpt(e)}")
            args = dict(parsed)
        return Event(m.group(1), args, mark)

    def expect(self, x: dict[str, Any], mark: Mark) -> Expect:
        self.keys(x, EXPECT_KEYS, "'expect'")
        fires = None
        if "fires" in x:
            raw = x["fires"] or []
            if not isinstance(raw, list):
                raise self.fail(mark_of(x, "fires", mark), "'fires' is a list of rule names")
            fires = []
            for i, f in enumerate(raw):
                fm = mark_of(raw, i, mark)
                if isinstance(f, str):
                    fires.append(Fire(f, None, fm))
                elif isinstance(f, dict) and len(f) == 1:
                    (rule, b), = f.items()
                    if not isinstance(b, dict):
                        raise self.fail(fm, f"bindings of {rule!r} must be a mapping {{var: value}}")
                    fires.append(Fire(str(rule), dict(b), fm))
                else:
                    raise self.fail(fm, "each 'fires' entry is a rule name or {rule: {var: value}}")
        not_fires = x.get("not_fires") or []
        if not isinstance(not_fires, list):
            raise self.fail(mark_of(x, "not_fires", mark), "'not_fires' is a list of rule names")
        actions = None
        if "actions" in x:
            raw = x["actions"] or []
            if not isinstance(raw, list):
                raise self.fail(mark_of(x, "actions", mark), "'actions' is a list like [{say: {text: hi}}]")
            actions = []
            for i, a in enumerate(raw):
                am = mark_of(raw, i, mark)
                if isinstance(a, str):
                    actions.append(ActionExpect(a, None, am))
                elif isinstance(a, dict) and len(a) == 1:
                    (n, args), = a.items()
                    if args is not None and not isinstance(args, dict):
                        raise self.fail(am, f"arguments of {n!r} must be a mapping")
                    actions.append(ActionExpect(str(n), dict(args) if args is not None else None, am))
                else:
                    raise self.fail(am, "each action is NAME or {NAME: {arg: value}}")
        error = x.get("error")
        if isinstance(error, dict):
            error = error.get("code")
        if error is True:  # any rejection
            error = "any"
        if error is not None and not isinstance(error, str):
            raise self.fail(mark_of(x, "error", mark), "'error' is an error code, e.g. exclusive-group")
        return Expect(fires, [str(n) for n in not_fires], actions,
                      self.elements(x.get("during"), mark_of(x, "during", mark), "during"),
                      self.elements(x.get("after"), mark_of(x, "after", mark), "after"), error, mark)

    def elements(self, raw: Any, mark: Mark, what: str) -> list[EdgeExpect]:
        if raw is None:
            return []
        if not isinstance(raw, list):
            raise self.fail(mark, f"'{what}' is a list of edges like \"robot -is-> speaking\"")
        out = []
        for i, text in enumerate(raw):
            m = mark_of(raw, i, mark)
            parts = split_element(text) if isinstance(text, str) else None
            if parts is None:
                raise self.fail(m, f"cannot read {excerpt(text)} in {what}",
                                hint="write 'SRC -LABEL-> DST' (or '!SRC -LABEL-> DST'), with {attrs} if needed")
            attrs: dict[str, Any] = {}
            if parts.attrs:
                try:
                    parsed = load_yaml_text(parts.attrs, self.source)
                except YAMLSourceError as e:
                    raise self.fail(m, f"attributes of {excerpt(text)}: {e.message}") from e
                attrs = dict(parsed)
            out.append(EdgeExpect(text, parts.negated, parts.kind, parts.src, parts.label,
                                  parts.dst, attrs, m))
        return out


def load_rule_tests(path: str | Path) -> RuleTestFile:
    """Read a ``*.test.yaml`` file.

    Raises:
        RuleTestError: malformed file (file:line:col and a hint).
    """
    p = Path(path)
    try:
        data = load_yaml(p)
    except YAMLSourceError as e:
        raise RuleTestError(e.message, file=e.file, line=e.line, column=e.column, hint=e.hint) from e
    return _Reader(p).read(data)
