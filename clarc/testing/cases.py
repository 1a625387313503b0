"""The rule-test file format (DESIGN.md, "Tools for rule authors").

::

    grammar: ../speech.yaml                 # one grammar; or several:
    # grammars: [../speech.yaml, ../safety.yaml]
    # agents: [speech, safety]              # the project's declared agents
    cases:
      - name: speaks a new sentence
        given: snapshots/question.yaml      # a snapshot file, or one inline
        running: [speech.start_speaking]    # these rules' actions do not end by themselves
                                            # (or {speech.start_speaking: 3s}: they take 3 s)
        events: ["answer(value=2)"]         # HAL events, in the syntax of `on:`
        advance: 8s                         # virtual time
        fail: [say]                         # these actions fail instead of succeeding
        expect:
          fires: [start_speaking]           # or [{start_speaking: {text: "..."}}]
          not_fires: [no_answer]
          cancelled: [speech.start_speaking]  # running actions cancelled (pre-emption)
          actions: [{say: {text: "Do you need help to eat?"}}]
          during: ["robot -is-> speaking", "!robot -is_not-> speaking"]
          after:  ["robot -finish-> speaking"]
          error: exclusive-group            # a firing is rejected: its code (or
                                            # OntologyError / ontology / true for any)

A rule is named ``agent.rule`` (``safety.patient_fell``) or, when only one
agent of the test has a rule of that name, by its name alone; an action is
``agent.action`` or its name alone (any agent's). Paths are relative to the
test file. Every problem is a :class:`RuleTestError` with file:line:col and a
hint; :func:`bind_agents` checks the rules and actions a file names against
its grammars.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from clarc.agents.declared import AgentDeclarationError, known_agents
from clarc.dsr.elements import split_element
from clarc.dsr.errors import YAMLSourceError, excerpt
from clarc.dsr.ontology import did_you_mean
from clarc.dsr.source import Mark, key_mark_of, load_yaml, load_yaml_text, mark_of
from clarc.errors import SourceError
from clarc.grammar.durations import parse_duration
from clarc.grammar.model import Rule
from clarc.resources import ResourceError, load_resources

TOP_KEYS = {"grammar", "grammars", "agents", "cases", "description", "ontology"}
GRAMMAR_KEYS = ("grammar", "grammars", "agents")  # exactly one of them
CASE_KEYS = {"name", "given", "running", "events", "advance", "fail", "expect", "description"}
EXPECT_KEYS = {"fires", "not_fires", "cancelled", "actions", "during", "after", "error"}
_CALL = re.compile(r"^\s*([A-Za-z_]\w*)\s*\((.*)\)\s*$", re.S)
_NAME = re.compile(r"^(?:([A-Za-z_]\w*)\.)?([A-Za-z_]\w*)$")


class RuleTestError(SourceError):
    """A rule-test file is malformed."""


@dataclass(frozen=True)
class RuleRef:
    """A rule named by a test: ``rule`` of ``agent`` (None: the one agent that has it)."""

    rule: str
    agent: str | None = None
    mark: Mark | None = None

    def __str__(self) -> str:
        return f"{self.agent}.{self.rule}" if self.agent else self.rule


@dataclass(frozen=True)
class Fire:
    rule: str
    bindings: dict[str, Any] | None = None  # names of nodes, or values
    mark: Mark | None = None
    agent: str | None = None

    @property
    def ref(self) -> RuleRef:
        return RuleRef(self.rule, self.agent, self.mark)


@dataclass(frozen=True)
class ActionExpect:
    name: str
    args: dict[str, Any] | None
    mark: Mark | None = None
    agent: str | None = None  # None: any agent's action of that name


@dataclass(frozen=True)
class Running:
    """A rule whose action stays running: until the case ends (``seconds`` None) or for ``seconds``."""

    rule: RuleRef
    seconds: float | None = None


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
    not_fires: list[RuleRef] = field(default_factory=list)
    actions: list[ActionExpect] | None = None
    during: list[EdgeExpect] = field(default_factory=list)
    after: list[EdgeExpect] = field(default_factory=list)
    error: str | None = None
    mark: Mark | None = None
    cancelled: list[Fire] | None = None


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
    fail: list[str]  # action names, "agent.action" for one agent's
    expect: Expect
    mark: Mark | None = None
    running: list[Running] = field(default_factory=list)
    fail_marks: tuple[Mark, ...] = ()


@dataclass(frozen=True)
class RuleTestFile:
    path: Path
    grammars: list[Path]
    cases: list[Case]
    mark: Mark | None = None
    grammar_marks: tuple[Mark, ...] = ()  # where each grammar (or agent) is named
    agents: tuple[str, ...] | None = None  # with ``agents:``: the declared agents, in that order


_ONCE = "name each rule once; {rule: 3s} says how long its action takes, [rule] or {rule: null}: until the case ends"


def _twice(again: RuleRef, first: RuleRef, rule: str) -> str:
    """A rule named twice in ``running:``, where it was named first; ``rule``: which rule both name."""
    same = str(again) == str(first)
    return (f"rule {str(again)!r} " + ("is" if same or str(again) == rule else f"is {rule!r},") + " named twice "
            f"in 'running' (first{'' if same else f' as {str(first)!r}'}"
            + (f" at line {first.mark.line})" if first.mark else ")"))


def duration(value: Any) -> float:
    """A rule test's duration (``advance:``, ``running:``), in seconds: finite, not negative.

    Raises:
        ValueError: malformed, negative, or endless (``.inf``, ``.nan``).
    """
    return parse_duration(value)  # refuses .inf and .nan, as every duration of a grammar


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
        given = [k for k in GRAMMAR_KEYS if k in data]
        if not given:
            raise self.fail(root, "missing 'grammar'",
                            hint="grammar: ../speech.yaml (or grammars: [a.yaml, b.yaml], "
                                 "or agents: [speech, safety])")
        if len(given) > 1:
            raise self.fail(key_mark_of(data, given[1], root),
                            f"'{given[0]}' and '{given[1]}' exclude each other",
                            hint="name the grammars once: grammar: FILE, grammars: [FILE, ...] "
                                 "or agents: [NAME, ...]")
        agents = None
        if given[0] == "agents":
            grammars, marks, agents = self.agents(data["agents"], mark_of(data, "agents", root))
        else:
            grammars, marks = self.grammar_files(data, given[0], root)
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
        return RuleTestFile(self.path, grammars, cases, root, tuple(marks), agents)

    def grammar_files(self, data: dict[str, Any], key: str, root: Mark) -> tuple[list[Path], list[Mark]]:
        raw = data[key]
        names = raw if isinstance(raw, list) else [raw]
        if not names:
            raise self.fail(mark_of(data, key, root), f"'{key}' names no grammar",
                            hint=f"{key}: [../speech.yaml, ../safety.yaml]")
        grammars: list[Path] = []
        marks: list[Mark] = []
        for i, g in enumerate(names):
            m = mark_of(raw, i, root) if isinstance(raw, list) else mark_of(data, key, root)
            if not isinstance(g, str) or not g:
                raise self.fail(m, f"'{key}' is a path (or a list of paths)")
            p = (self.path.parent / g)
            if p.is_dir():
                inside = [f.name if g.rstrip("/") == "." else f"{g.rstrip('/')}/{f.name}" for f in _grammars_in(p)]
                named = (f"grammar: {inside[0]}" if key == "grammar" and len(inside) == 1
                         else f"grammars: [{_some(inside)}]")
                raise self.fail(m, f"grammar {g} is a folder, not a grammar file",
                                hint=(f"name the grammar files in it: {named}" if inside
                                      else "it holds no grammar (a YAML file with 'agent:' and 'rules:'); "
                                           "name a grammar file") + "; paths are relative to the test file")
            if not p.is_file():
                raise self.fail(m, f"grammar file not found: {g}",
                                hint=f"looked for {p}; paths are relative to the test file")
            if p.resolve() in {q.resolve() for q in grammars}:
                raise self.fail(m, f"grammar {g} is named twice")
            grammars.append(p)
            marks.append(m)
        return grammars, marks

    def agents(self, raw: Any, mark: Mark) -> tuple[list[Path], list[Mark], tuple[str, ...]]:
        """``agents: [speech, safety]``: the grammars of the project's declared agents."""
        if not isinstance(raw, list) or not raw or not all(isinstance(a, str) for a in raw):
            raise self.fail(mark, "'agents' is a list of declared agents, e.g. [speech, safety]")
        try:
            known = known_agents(self.path)
            folders = load_resources(self.path.parent).folders("grammars")
        except (AgentDeclarationError, ResourceError) as e:
            raise self.fail(mark, f"the project's agents cannot be read: {e}",
                            hint="fix the declaration (clarc lint reports it too)") from e
        order = list(known)
        picked: dict[str, tuple[Path, Mark]] = {}
        for i, name in enumerate(raw):
            m = mark_of(raw, i, mark)
            if name not in known:
                raise self.fail(m, f"no agent {name!r} is declared{did_you_mean(name, known)}",
                                hint="declared: " + ", ".join(order) + "; declare one in "
                                     "pyproject.toml under [tool.clarc.agents], or name its "
                                     "file with grammars: [...]")
            if name in picked:
                raise self.fail(m, f"agent {name!r} is named twice")
            decl = known[name]
            path = Path(decl.grammar)
            if not path.is_absolute():
                path = next((f / decl.grammar for f in folders if (f / decl.grammar).is_file()), path)
            if not path.is_file():
                raise self.fail(m, f"the grammar of agent {name!r}, {decl.grammar!r}, is not found",
                                hint=f"declared at {decl.where}; looked in "
                                     + ", ".join(str(f) for f in folders))
            picked[name] = (path, m)
        # The agents take turns in the order a session starts them: the declarations'.
        names = sorted(picked, key=order.index)
        return ([picked[n][0] for n in names], [picked[n][1] for n in names], tuple(names))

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
                advance = duration(c["advance"])
            except ValueError as e:
                raise self.fail(mark_of(c, "advance", mark), f"'advance': {e}",
                                hint="how much virtual time passes after the events, e.g. 8s or 1m30s") from e
        fail = c.get("fail") or []
        fm = mark_of(c, "fail", mark)
        if not isinstance(fail, list) or not all(isinstance(x, str) for x in fail):
            raise self.fail(fm, "'fail' is a list of action names")
        for i, x in enumerate(fail):
            self.name(x, mark_of(fail, i, fm), "an action", "'fail'")
        running = self.running(c.get("running"), mark_of(c, "running", mark)) if "running" in c else []
        if "expect" not in c or not isinstance(c["expect"], dict):
            raise self.fail(mark_of(c, "expect", mark), f"case {name!r} needs an 'expect' mapping")
        return Case(name, given, events, advance, list(fail),
                    self.expect(c["expect"], mark_of(c, "expect", mark)), mark, running,
                    tuple(mark_of(fail, i, fm) for i in range(len(fail))))

    def name(self, text: Any, mark: Mark | None, what: str, where: str) -> tuple[str | None, str]:
        """``agent.name`` or ``name`` -> (agent or None, name)."""
        m = _NAME.match(text) if isinstance(text, str) else None
        if m is None:
            raise self.fail(mark, f"{excerpt(text)} in {where} is not {what} name",
                            hint="write NAME, or AGENT.NAME for one agent's (e.g. speech.start_speaking)")
        return m.group(1), m.group(2)

    def ref(self, text: Any, mark: Mark, where: str) -> RuleRef:
        agent, rule = self.name(text, mark, "a rule", where)
        return RuleRef(rule, agent, mark)

    def running(self, raw: Any, mark: Mark) -> list[Running]:
        """``[rule, ...]`` (until the case ends) or ``{rule: duration or null}``."""
        out: list[Running] = []
        if raw is None:
            return out
        if isinstance(raw, list):
            for i, r in enumerate(raw):
                out.append(Running(self.ref(r, mark_of(raw, i, mark), "'running'")))
        elif isinstance(raw, dict):
            for r, d in raw.items():
                m = key_mark_of(raw, r, mark) or mark
                seconds = None
                if d is not None:
                    try:
                        seconds = duration(d)
                    except ValueError as e:
                        raise self.fail(mark_of(raw, r, mark), f"'running' {r}: {e}",
                                        hint="how long the action takes, e.g. 3s; null: until the case ends") from e
                out.append(Running(self.ref(r, m, "'running'"), seconds))
        else:
            raise self.fail(mark, "'running' is a list of rules whose actions stay running, "
                                  "e.g. [speech.start_speaking], or {rule: duration}")
        for i, r in enumerate(out):  # as written; bind_agents also finds ``rule`` and ``agent.rule``
            first = next((k.rule for k in out[:i] if str(k.rule) == str(r.rule)), None)
            if first is not None:
                raise self.fail(r.rule.mark, _twice(r.rule, first, str(r.rule)), hint=_ONCE)
        return out

    def event(self, e: Any, mark: Mark) -> Event:
        m = _CALL.match(e) if isinstance(e, str) else None
        if m is None:
            raise self.fail(mark, f"cannot read event {excerpt(e)}", hint="write NAME(arg=value), e.g. answer(value=2)")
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

    def firings(self, raw: Any, mark: Mark, key: str) -> list[Fire]:
        """``fires:`` or ``cancelled:``: rule names, or ``{rule: {var: value}}``."""
        raw = raw or []
        if not isinstance(raw, list):
            raise self.fail(mark, f"'{key}' is a list of rule names")
        out = []
        for i, f in enumerate(raw):
            fm = mark_of(raw, i, mark)
            if isinstance(f, str):
                ref = self.ref(f, fm, f"'{key}'")
                out.append(Fire(ref.rule, None, fm, ref.agent))
            elif isinstance(f, dict) and len(f) == 1:
                (rule, b), = f.items()
                if not isinstance(b, dict):
                    raise self.fail(fm, f"bindings of {rule!r} must be a mapping {{var: value}}")
                ref = self.ref(rule, fm, f"'{key}'")
                out.append(Fire(ref.rule, dict(b), fm, ref.agent))
            else:
                raise self.fail(fm, f"each '{key}' entry is a rule name or {{rule: {{var: value}}}}")
        return out

    def expect(self, x: dict[str, Any], mark: Mark) -> Expect:
        self.keys(x, EXPECT_KEYS, "'expect'")
        fires = self.firings(x["fires"], mark_of(x, "fires", mark), "fires") if "fires" in x else None
        cancelled = (self.firings(x["cancelled"], mark_of(x, "cancelled", mark), "cancelled")
                     if "cancelled" in x else None)
        not_fires = x.get("not_fires") or []
        nm = mark_of(x, "not_fires", mark)
        if not isinstance(not_fires, list):
            raise self.fail(nm, "'not_fires' is a list of rule names")
        nots = [self.ref(n, mark_of(not_fires, i, nm), "'not_fires'") for i, n in enumerate(not_fires)]
        actions = None
        if "actions" in x:
            raw = x["actions"] or []
            if not isinstance(raw, list):
                raise self.fail(mark_of(x, "actions", mark), "'actions' is a list like [{say: {text: hi}}]")
            actions = []
            for i, a in enumerate(raw):
                am = mark_of(raw, i, mark)
                if isinstance(a, str):
                    agent, n = self.name(a, am, "an action", "'actions'")
                    actions.append(ActionExpect(n, None, am, agent))
                elif isinstance(a, dict) and len(a) == 1:
                    (text, args), = a.items()
                    if args is not None and not isinstance(args, dict):
                        raise self.fail(am, f"arguments of {text!r} must be a mapping")
                    agent, n = self.name(text, am, "an action", "'actions'")
                    actions.append(ActionExpect(n, dict(args) if args is not None else None, am, agent))
                else:
                    raise self.fail(am, "each action is NAME or {NAME: {arg: value}}")
        error = x.get("error")
        if isinstance(error, dict):
            error = error.get("code")
        if error is True:  # any rejection
            error = "any"
        if error is not None and not isinstance(error, str):
            raise self.fail(mark_of(x, "error", mark), "'error' is an error code, e.g. exclusive-group")
        return Expect(fires, nots, actions,
                      self.elements(x.get("during"), mark_of(x, "during", mark), "during"),
                      self.elements(x.get("after"), mark_of(x, "after", mark), "after"), error, mark,
                      cancelled)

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


def _grammars_in(folder: Path) -> list[Path]:
    """The grammar files directly in ``folder``: YAML mappings with ``agent:`` and ``rules:``."""
    found = []
    for f in sorted(folder.glob("*.y*ml")):
        if f.suffix not in (".yaml", ".yml") or f.name.endswith((".test.yaml", ".test.yml")):
            continue
        try:
            data = load_yaml(f)
        except (YAMLSourceError, OSError):
            continue
        if isinstance(data, dict) and "agent" in data and "rules" in data:
            found.append(f)
    return found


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


class _Names:
    """What the rules of a test's agents are called, to check the names a file gives."""

    def __init__(self, tf: RuleTestFile, rules: Mapping[str, Sequence[Rule]]) -> None:
        self.reader = _Reader(tf.path)
        self.rules = {a: {r.name: r for r in rs} for a, rs in rules.items()}
        self.actions = {a: sorted({r.action.name for r in rs if r.action is not None})
                        for a, rs in rules.items()}

    def agent(self, name: str, mark: Mark | None) -> None:
        if name not in self.rules:
            raise self.reader.fail(mark, f"no agent {name!r} in this test{did_you_mean(name, self.rules)}",
                                   hint="its agents: " + ", ".join(self.rules) + "; add the agent's "
                                        "grammar to 'grammars:' (or the agent to 'agents:')")

    def rule(self, ref: RuleRef, where: str) -> RuleRef:
        if ref.agent is not None:
            self.agent(ref.agent, ref.mark)
            own = self.rules[ref.agent]
            if ref.rule not in own:
                raise self.reader.fail(ref.mark, f"agent {ref.agent!r} has no rule {ref.rule!r} "
                                       f"(in {where}){did_you_mean(ref.rule, own)}",
                                       hint=f"rules of {ref.agent}: {_some(own)}")
            return ref
        owners = [a for a, own in self.rules.items() if ref.rule in own]
        if not owners:
            every = {n for own in self.rules.values() for n in own}
            raise self.reader.fail(ref.mark, f"no rule {ref.rule!r} (in {where}) in the grammars of "
                                   f"this test{did_you_mean(ref.rule, every)}",
                                   hint="; ".join(f"rules of {a}: {_some(own)}" for a, own in self.rules.items()))
        if len(owners) > 1:
            raise self.reader.fail(ref.mark, f"rule {ref.rule!r} (in {where}) is a rule of several "
                                   f"agents: {', '.join(owners)}",
                                   hint="say which: " + " or ".join(f"{a}.{ref.rule}" for a in owners))
        return RuleRef(ref.rule, owners[0], ref.mark)

    def action(self, agent: str | None, name: str, mark: Mark | None, where: str) -> None:
        if agent is not None:
            self.agent(agent, mark)
            own = self.actions[agent]
            if name not in own:
                raise self.reader.fail(mark, f"no rule of agent {agent!r} has action {name!r} (in {where})"
                                       f"{did_you_mean(name, own)}",
                                       hint=f"actions of {agent}: " + (", ".join(own) or "none"))
            return
        every = sorted({a for own in self.actions.values() for a in own})
        if name not in every:
            raise self.reader.fail(mark, f"no rule of this test's grammars has action {name!r} (in {where})"
                                   f"{did_you_mean(name, every)}",
                                   hint="actions: " + (", ".join(every) or "none"))

    def fire(self, f: Fire, where: str) -> Fire:
        ref = self.rule(f.ref, where)
        return dataclasses.replace(f, agent=ref.agent)

    def case(self, c: Case) -> Case:
        x = c.expect
        for i, text in enumerate(c.fail):
            agent, name = self.reader.name(text, c.fail_marks[i] if i < len(c.fail_marks) else c.mark,
                                           "an action", "'fail'")
            self.action(agent, name, c.fail_marks[i] if i < len(c.fail_marks) else c.mark, "'fail'")
        running: list[Running] = []
        for r in c.running:
            ref = self.rule(r.rule, "'running'")
            first = next((w.rule for w, k in zip(c.running, running)
                          if (k.rule.agent, k.rule.rule) == (ref.agent, ref.rule)), None)
            if first is not None:  # ``start_speaking`` and ``speech.start_speaking`` are one rule
                raise self.reader.fail(ref.mark, _twice(r.rule, first, str(ref)), hint=_ONCE)
            rule = self.rules[ref.agent or ""][ref.rule]
            if rule.action is None:
                raise self.reader.fail(ref.mark, f"rule {str(ref)!r} has no action: nothing of it can "
                                       "keep running", hint="name a rule with 'action:' under 'running'")
            running.append(Running(ref, r.seconds))
        for a in x.actions or []:
            self.action(a.agent, a.name, a.mark, "'actions'")
        expect = dataclasses.replace(
            x, fires=None if x.fires is None else [self.fire(f, "'fires'") for f in x.fires],
            cancelled=None if x.cancelled is None else [self.fire(f, "'cancelled'") for f in x.cancelled],
            not_fires=[self.rule(n, "'not_fires'") for n in x.not_fires])
        if expect.cancelled:
            kept = {(r.rule.agent, r.rule.rule) for r in running}
            for f in expect.cancelled:
                if (f.agent, f.rule) not in kept:
                    raise self.reader.fail(f.mark, f"'cancelled' names {f.agent}.{f.rule}, whose action "
                                           "ends at once in a rule test: it cannot be cancelled",
                                           hint=f"keep it running: running: [{f.agent}.{f.rule}]")
        return dataclasses.replace(c, running=running, expect=expect)


def _some(names: Any, most: int = 12) -> str:
    names = list(names)
    return ", ".join(names[:most]) + (f", ... ({len(names)} in all)" if len(names) > most else "")


def bind_agents(tf: RuleTestFile, rules: Mapping[str, Sequence[Rule]]) -> RuleTestFile:
    """Check every rule and action ``tf``'s cases name against the rules of its agents
    (``agent -> rules``), and give each bare rule name its agent.

    Raises:
        RuleTestError: an unknown agent, rule or action, or a rule name two agents
            have, at its file:line:col.
    """
    names = _Names(tf, rules)
    return dataclasses.replace(tf, cases=[names.case(c) for c in tf.cases])
