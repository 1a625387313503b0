"""Scenarios: the simulated patient, in DESIGN.md's format.

>>> s = loads_scenario('''
... scenario: quiet
... protocol: barthel
... patient: {id: P9, name: Ana}
... items:
...   grooming: {silent: true}
...   dressing: {says: help, then: {answer: 2, by: touch}}
... ''')
>>> [str(r) for r in s.responses("dressing")]
["says 'help' by voice after 2s", 'answer 2 by touch after 2s']
>>> s.responses("feeding")[0].answer   # the default patient answers the top option
'any'

Every item's answer is a chain of responses, one per time the robot waits
for an answer on that item: ``then`` gives the next one. ``answer`` is the
option number in the protocol's order (1 = lowest score), ``best`` or
``worst`` (the option that scores most or least: the right or a wrong
answer of an open question), or ``any`` (drawn with the session's seed). A file that does not follow the format is
refused before the session starts, with file:line:col and what to write.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import date, datetime, time
from pathlib import Path
from typing import Any, Sequence

from clarc.dsr.errors import SourceError
from clarc.dsr.ontology import did_you_mean
from clarc.dsr.source import Mark, key_mark_of, load_yaml, load_yaml_text, mark_of
from clarc.grammar.durations import parse_duration
from clarc.resources import package_dir

SCENARIOS = package_dir("scenarios")
"""The package's scenarios (found by name; a project's ``[tool.clarc] scenarios`` first)."""
CHANNELS = ("voice", "touch", "tablet")
COMMANDS = ("help", "repeat", "dont_know")
TOP = {"scenario", "protocol", "lang", "patient", "default", "items", "events", "description",
       "expect", "clinician", "walk", "gait", "on"}
# A timed Get Up & Go: `walk: 14s` splits the time over the phases in these
# shares; or give each phase its time (`walk: {standing_up: 2s, ...}`).
WALK = (("sitting", 0.04), ("standing_up", 0.10), ("walking_away", 0.30), ("turning", 0.10),
        ("walking_back", 0.28), ("sitting_down", 0.18))
RESPONSE = {"answer", "by", "after", "delay", "silent", "says", "command", "then", "who", "confidence",
            "closes_eyes", "does", "draws", "writes"}
# What the patient does on an item the robot watches (observe: in the protocol).
OBSERVED_RESPONSES = {"closes_eyes": "eyes", "does": "command", "draws": "copying", "writes": "writing"}
STAGES = ("take_right", "take_left", "fold", "floor")
"""The three-stage command as a patient may do it (`does:`), in the order given."""
DRAWINGS = ("pentagons", "tremor", "one_pentagon", "apart", "squares", "scribble", "nothing")
"""What a patient may draw when copying the figure (`draws:`; hal.drawing makes the strokes)."""
GAIT = {"sway", "stops"}
STOP_S = 1.5  # one stop of `gait: {stops: N}`, taken out of the walking time
EVENT_KINDS = ("leaves_view", "relative_answers", "relative",  # relative: short for relative_answers
               "falls", "clinician_ack")  # these two take true: a fall, the clinician acknowledging a call
_MOMENTS = ("falls", "clinician_ack")
# answer: a number, or the option that scores best/worst, or any (drawn with the seed)
CHOICES = ("any", "best", "worst")


class ScenarioError(SourceError):
    """A scenario file that does not follow the format."""


@dataclass(frozen=True)
class Response:
    """What the patient does once the robot waits for an answer."""

    answer: int | str | None = None  # option number, or "any"
    by: str = "voice"
    after: float = 2.0
    silent: bool = False
    says: str | None = None  # free speech through the recogniser ("help", "banana")
    command: str | None = None
    who: str = "patient"  # or "relative"
    confidence: float = 1.0
    closes_eyes: bool | None = None  # an observed item: what the patient does (see OBSERVED_RESPONSES)
    does: tuple[str, ...] | None = None
    draws: str | None = None
    writes: str | None = None

    @property
    def observed(self) -> str | None:
        """The observed item kind this response is for (None: an answer, a silence, a command)."""
        return next((kind for key, kind in OBSERVED_RESPONSES.items() if getattr(self, key) is not None), None)

    def __str__(self) -> str:
        if self.silent:
            return "silent"
        if self.observed is not None:
            what = ("closes the eyes" if self.closes_eyes else "keeps the eyes open") if self.closes_eyes is not None \
                else f"does {', '.join(self.does) or 'nothing'}" if self.does is not None \
                else f"draws {self.draws}" if self.draws is not None else f"writes {self.writes!r}"
            return f"{what} after {self.after:g}s"
        what = (f"answer {self.answer}" if self.answer is not None else
                f"says {self.says!r}" if self.says is not None else f"command {self.command}")
        return f"{what} by {self.by} after {self.after:g}s" + (" (a relative)" if self.who != "patient" else "")


@dataclass(frozen=True)
class TimedEvent:
    at: float
    kind: str  # leaves_view | relative_answers | falls | clinician_ack
    duration: float  # 0 for falls and clinician_ack


@dataclass
class Scenario:
    name: str
    protocol: str = "barthel"
    lang: str = "en"
    patient: dict[str, str] = field(default_factory=lambda: {"id": "P001", "name": "Carlos"})
    clinician: dict[str, str] = field(default_factory=lambda: {"id": "C001", "name": "Dr. Lopez"})
    default: tuple[Response, ...] = (Response(answer="any"),)
    items: dict[str, tuple[Response, ...]] = field(default_factory=dict)
    events: tuple[TimedEvent, ...] = ()
    expect: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    walk: tuple[tuple[str, float], ...] = tuple((p, 12.0 * f) for p, f in WALK)  # 12 s
    sway: float = 0.0  # the walk's side-to-side sway [m] (gait: {sway: ...})
    on: datetime | None = None  # `on:` the day and hour the session takes place (else: now)
    source: str = "<default>"
    marks: dict[str, Mark] = field(default_factory=dict)  # item id -> where it is written
    protocol_mark: Mark | None = None  # where 'protocol:' is written

    def responses(self, item: str) -> tuple[Response, ...]:
        return self.items.get(item, self.default)

    def check_items(self, options: dict[str, int], observed: dict[str, str] | None = None) -> None:
        """Refuse items the protocol does not have (with a did-you-mean),
        option numbers an item does not have (``options``: item -> how many), and
        responses that do not fit an item the robot watches (``observed``: item -> kind)."""
        observed = observed or {}
        for item in self.items:
            kind = observed.get(item)
            for r in self.items[item]:
                if r.observed is not None and r.observed != kind:
                    key = next(k for k, v in OBSERVED_RESPONSES.items() if v == r.observed)
                    fit = next((k for k, v in OBSERVED_RESPONSES.items() if v == kind), None)
                    raise self._error(item, f"item {item!r} " + (f"is watched as {kind!r}" if kind else
                                      "is answered, not watched") + f": {key!r} does not apply",
                                      f"give it {{{fit}: ...}}, or answer: best / worst / any, or silent: true"
                                      if fit else "give it answer: ..., says: ..., or silent: true")
                if kind is not None and r.observed is None and (isinstance(r.answer, int) or r.says is not None
                                                                or r.command is not None or r.by != "voice"):
                    fit = next(k for k, v in OBSERVED_RESPONSES.items() if v == kind)
                    raise self._error(item, f"item {item!r} is done, not answered: the robot watches it ({kind})",
                                      f"give it {{{fit}: ...}}, answer: best / worst / any, or silent: true")
        known = list(options)
        for item in self.items:
            if item not in options:
                raise self._error(item, f"protocol {self.protocol!r} has no item {item!r}"
                                  + did_you_mean(item, known),
                                  f"items: {', '.join(known)}" if known else
                                  "this protocol has no items (a timed test): remove 'items:'")
        for item, n in options.items():
            for r in self.responses(item):
                where = item if item in self.items else "default"
                if n == 0 and (isinstance(r.answer, int) or r.by != "voice") and where != "default":
                    raise self._error(where, f"item {item!r} is an open question: no options to pick "
                                      "or touch", "say the answer by voice: {says: 'Monday'}, "
                                      "or answer: best / worst / any")
                if isinstance(r.answer, int) and 0 < n < r.answer:
                    raise self._error(where, f"item {item!r} has {n} options; answer {r.answer} "
                                      f"{'(the default) ' if where == 'default' else ''}is not one of them",
                                      f"answer 1 to {n}, or best / worst / any"
                                      + (f"; or give {item!r} its own answer" if where == "default" else ""))

    def protocol_error(self, message: str, hint: str) -> ScenarioError:
        """An error about the protocol the scenario names, at its ``protocol:``."""
        m = self.protocol_mark
        return ScenarioError(message, file=self.source, line=m.line if m else 0,
                             column=m.column if m else 0, hint=hint)

    def _error(self, key: str, message: str, hint: str) -> ScenarioError:
        m = self.marks.get(key)
        return ScenarioError(message, file=self.source, line=m.line if m else 0,
                             column=m.column if m else 0, hint=hint)


def default_scenario(protocol: str = "barthel", lang: str = "en") -> Scenario:
    """The default patient: answers every item by voice after 2 s, an option drawn with the seed."""
    return Scenario(name="default-patient", protocol=protocol, lang=lang)


def load_scenario(path: str | Path, folders: Sequence[Path] = (SCENARIOS,)) -> Scenario:
    """A scenario file, or a bare name of one in ``folders`` (default: the package's)."""
    p = Path(path)
    if not p.exists() and not p.suffix and len(p.parts) == 1:
        p = next((f / f"{p}.yaml" for f in folders if (f / f"{p}.yaml").is_file()), p)
    if not p.exists():
        known = sorted({x.stem for f in folders for x in f.glob("*.yaml")})
        raise ScenarioError(f"no scenario {str(path)!r}" + did_you_mean(str(path), known), file=str(path),
                            hint=f"give a file, or one of: {', '.join(known)}")
    return _Parser(str(p)).scenario(load_yaml(p))


def loads_scenario(text: str, source: str = "<string>") -> Scenario:
    return _Parser(source).scenario(load_yaml_text(text, source))


class _Parser:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, mark: Mark | None, message: str, hint: str = "") -> ScenarioError:
        return ScenarioError(message, file=self.source, line=mark.line if mark else 0,
                             column=mark.column if mark else 0, hint=hint)

    def keys(self, raw: dict[str, Any], allowed: set[str], what: str, mark: Mark) -> None:
        for k in raw:
            if k not in allowed:
                raise self.fail(key_mark_of(raw, k, mark), f"unknown key {k!r} in {what}"
                                + did_you_mean(str(k), sorted(allowed)), hint=f"keys: {', '.join(sorted(allowed))}")

    def mapping(self, raw: Any, mark: Mark, what: str) -> dict[str, Any]:
        if not isinstance(raw, dict):
            raise self.fail(mark, f"{what} must be a mapping, not {type(raw).__name__}")
        return raw

    def scenario(self, raw: Any) -> Scenario:
        top = Mark(self.source, 1, 1)
        raw = self.mapping(raw, top, "a scenario")
        self.keys(raw, TOP, "the scenario", top)
        name = raw.get("scenario", Path(self.source).stem if not self.source.startswith("<") else None)
        if name is None:
            raise self.fail(top, "a scenario needs a name: 'scenario: NAME'")
        s = Scenario(name=str(name), source=self.source)
        s.protocol = str(raw.get("protocol", "barthel"))
        s.protocol_mark = mark_of(raw, "protocol", top) if "protocol" in raw else None
        s.lang = str(raw.get("lang", "en"))
        if s.lang not in ("en", "es", "fr"):
            raise self.fail(mark_of(raw, "lang", top), f"unknown language {s.lang!r}", hint="en, es or fr")
        for who in ("patient", "clinician"):
            if who in raw:
                m = mark_of(raw, who, top)
                d = self.mapping(raw[who], m, who)
                self.keys(d, {"id", "name"}, who, m)
                setattr(s, who, {**getattr(s, who), **{k: str(v) for k, v in d.items()}})
        if "default" in raw:
            s.marks["default"] = key_mark_of(raw, "default", top) or top
            s.default = self.chain(raw["default"], mark_of(raw, "default", top), "default")
        if "items" in raw:
            m = mark_of(raw, "items", top)
            items = self.mapping(raw["items"] or {}, m, "items")
            for item, spec in items.items():
                im = key_mark_of(items, item, m) or m
                s.marks[str(item)] = im
                s.items[str(item)] = self.chain(spec, mark_of(items, item, m), f"item {item!r}",
                                                base=s.default[0])
        if "events" in raw:
            s.events = tuple(self.events(raw["events"], mark_of(raw, "events", top)))
        if "expect" in raw:
            s.expect = dict(self.mapping(raw["expect"], mark_of(raw, "expect", top), "expect"))
        if "walk" in raw:
            s.walk = self.walk(raw["walk"], mark_of(raw, "walk", top))
        if "gait" in raw:
            s.walk, s.sway = self.gait(raw["gait"], mark_of(raw, "gait", top), s.walk)
        if "on" in raw:
            s.on = self.when(raw["on"], mark_of(raw, "on", top))
        s.description = str(raw.get("description", ""))
        return s

    def when(self, raw: Any, mark: Mark) -> datetime:
        """``on: 2026-12-17 10:00``: the robot's clock when the session starts, for a scenario whose
        answers name the day ("it is a Thursday"). Local time unless an offset is given."""
        if isinstance(raw, datetime):
            value = raw
        elif isinstance(raw, date):
            value = datetime.combine(raw, time(10, 0))
        else:
            try:
                value = datetime.fromisoformat(str(raw))
                if len(str(raw).strip()) == 10:  # a day alone: the morning, away from midnight's tolerance
                    value = datetime.combine(value.date(), time(10, 0))
            except ValueError:
                raise self.fail(mark, f"on: {raw!r} is not a date and time",
                                hint="e.g. on: 2026-12-17 10:00 (or 2026-12-17T10:00+01:00)") from None
        if not 1900 <= value.year <= 2200:
            raise self.fail(mark, f"on: the year {value.year} is out of range", hint="a year from 1900 to 2200")
        return value if value.tzinfo else value.astimezone()

    def walk(self, raw: Any, mark: Mark) -> tuple[tuple[str, float], ...]:
        phases = [p for p, _ in WALK]
        try:
            if not isinstance(raw, dict):
                total = parse_duration(raw)
                return tuple((p, total * f) for p, f in WALK)
            self.keys(raw, set(phases), "walk", mark)
            return tuple((p, parse_duration(raw[p])) for p in phases if p in raw)
        except ValueError as e:
            raise self.fail(mark, f"walk: {e}", hint="walk: 14s, or walk: {standing_up: 2s, "
                            "walking_away: 4s, turning: 1s, walking_back: 4s, sitting_down: 2s}") from None

    def gait(self, raw: Any, mark: Mark, walk: tuple[tuple[str, float], ...]
             ) -> tuple[tuple[tuple[str, float], ...], float]:
        """``gait: {sway: 0.08, stops: 2}``: the walk with its stops (each STOP_S long, taken out
        of the walking time, alternately going and coming back) and its sway in metres."""
        d = self.mapping(raw, mark, "gait")
        self.keys(d, GAIT, "gait", mark)
        sway, stops = d.get("sway", 0.0), d.get("stops", 0)
        if isinstance(sway, bool) or not isinstance(sway, (int, float)) or not 0 <= sway <= 0.5:
            raise self.fail(mark_of(d, "sway", mark), f"gait: sway is the side-to-side sway in metres, 0 to 0.5; "
                            f"not {sway!r}", hint="e.g. gait: {sway: 0.08}")
        if isinstance(stops, bool) or not isinstance(stops, int) or not 0 <= stops <= 6:
            raise self.fail(mark_of(d, "stops", mark), f"gait: stops is how many times the patient stops "
                            f"walking, 0 to 6; not {stops!r}", hint="e.g. gait: {stops: 2}")
        split = {"walking_away": (stops + 1) // 2, "walking_back": stops // 2}
        out: list[tuple[str, float]] = []
        for phase, seconds in walk:
            n = split.get(phase, 0)
            if n == 0:
                out.append((phase, seconds))
                continue
            moving = seconds - n * STOP_S
            if moving < 1.0 * (n + 1):
                raise self.fail(mark_of(d, "stops", mark), f"gait: {stops} stops of {STOP_S:g} s do not fit in "
                                f"{phase.replace('_', ' ')} of {seconds:.1f} s", hint="a longer walk, or fewer stops")
            for k in range(n + 1):
                out.append((phase, moving / (n + 1)))
                if k < n:
                    out.append(("pausing", STOP_S))
        return tuple(out), float(sway)

    def chain(self, raw: Any, mark: Mark, what: str, base: Response | None = None) -> tuple[Response, ...]:
        out: list[Response] = []
        while raw is not None:
            d = self.mapping(raw, mark, f"the response of {what}")
            self.keys(d, RESPONSE, f"the response of {what}", mark)
            out.append(self.response(d, mark, what, base))
            nxt = d.get("then")
            mark = mark_of(d, "then", mark)
            raw = nxt
            if len(out) > 10:
                raise self.fail(mark, f"{what}: more than 10 chained responses")
        return tuple(out)

    def response(self, d: dict[str, Any], mark: Mark, what: str, base: Response | None) -> Response:
        kinds = [k for k in ("answer", "silent", "says", "command", *OBSERVED_RESPONSES) if k in d]
        if len(kinds) != 1:
            raise self.fail(mark, f"{what}: give exactly one of answer, silent, says, command "
                            f"(or, on an item the robot watches, {', '.join(OBSERVED_RESPONSES)})"
                            + (f" (got {', '.join(kinds)})" if kinds else ""),
                            hint="e.g. {answer: 2, by: voice, after: 3s} or {silent: true}")
        observed = self.observed(d, mark, what) if kinds[0] in OBSERVED_RESPONSES else {}
        by = str(d.get("by", "voice"))
        if by not in CHANNELS:
            raise self.fail(mark_of(d, "by", mark), f"{what}: unknown channel {by!r}"
                            + did_you_mean(by, list(CHANNELS)), hint="by: voice, touch or tablet")
        try:
            after = parse_duration(d.get("after", d.get("delay", base.after if base else 2.0)))
        except ValueError as e:
            raise self.fail(mark_of(d, "after", mark), f"{what}: 'after': {e}", hint="e.g. after: 3s") from None
        answer = d.get("answer")
        if "answer" in d and answer not in CHOICES and (isinstance(answer, bool)
                                                        or not isinstance(answer, int) or answer < 1):
            raise self.fail(mark_of(d, "answer", mark), f"{what}: answer must be an option number "
                            f"(1 = the lowest score), or one of {', '.join(CHOICES)}; not {answer!r}")
        if "silent" in d and d["silent"] is not True:
            raise self.fail(mark_of(d, "silent", mark), f"{what}: silent takes true")
        if "says" in d and by != "voice":
            raise self.fail(mark_of(d, "by", mark), f"{what}: 'says' is spoken: by must be voice")
        command = d.get("command")
        if command is not None and command not in COMMANDS:
            raise self.fail(mark_of(d, "command", mark), f"{what}: unknown command {command!r}"
                            + did_you_mean(str(command), list(COMMANDS)))
        who = str(d.get("who", "patient"))
        if who not in ("patient", "relative"):
            raise self.fail(mark_of(d, "who", mark), f"{what}: who is 'patient' or 'relative'")
        confidence = d.get("confidence", 1.0)
        if isinstance(confidence, bool) or not isinstance(confidence, (int, float)) or not 0 <= confidence <= 1:
            raise self.fail(mark_of(d, "confidence", mark), f"{what}: confidence is a number in 0-1")
        return Response(answer=answer, by=by, after=after, silent=bool(d.get("silent", False)),
                        says=str(d["says"]) if "says" in d else None, command=command, who=who,
                        confidence=float(confidence), **observed)

    def observed(self, d: dict[str, Any], mark: Mark, what: str) -> dict[str, Any]:
        """What the patient does on an item the robot watches: one of OBSERVED_RESPONSES."""
        if "by" in d:
            raise self.fail(mark_of(d, "by", mark), f"{what}: the robot watches this item; 'by' does not apply",
                            hint="remove 'by:'")
        if "closes_eyes" in d:
            if not isinstance(d["closes_eyes"], bool):
                raise self.fail(mark_of(d, "closes_eyes", mark), f"{what}: closes_eyes takes true or false")
            return {"closes_eyes": d["closes_eyes"]}
        if "does" in d:
            stages = d["does"]
            if not isinstance(stages, list) or any(not isinstance(x, str) or x not in STAGES for x in stages):
                raise self.fail(mark_of(d, "does", mark), f"{what}: does lists the stages done, of "
                                f"{', '.join(STAGES)}", hint="e.g. does: [take_right, fold, floor], or does: []")
            return {"does": tuple(stages)}
        if "draws" in d:
            if d["draws"] not in DRAWINGS:
                raise self.fail(mark_of(d, "draws", mark), f"{what}: unknown drawing {d['draws']!r}"
                                + did_you_mean(str(d["draws"]), list(DRAWINGS)), hint=f"draws: {', '.join(DRAWINGS)}")
            return {"draws": str(d["draws"])}
        text = d["writes"]
        if not isinstance(text, str) or not text.strip() or len(text) > 200:
            raise self.fail(mark_of(d, "writes", mark), f"{what}: writes takes the sentence written (1-200 characters)",
                            hint="e.g. writes: 'I like the garden in spring.'")
        return {"writes": text}

    def events(self, raw: Any, mark: Mark) -> list[TimedEvent]:
        if not isinstance(raw, list):
            raise self.fail(mark, "events must be a list, e.g. - {at: 4m, leaves_view: 30s}")
        out = []
        for i, ev in enumerate(raw):
            em = mark_of(raw, i, mark)
            d = self.mapping(ev, em, "an event")
            self.keys(d, {"at", *EVENT_KINDS}, "an event", em)
            kinds = [k for k in EVENT_KINDS if k in d]
            if "at" not in d or len(kinds) != 1:
                raise self.fail(em, "an event needs 'at' and one of " + ", ".join(EVENT_KINDS),
                                hint="e.g. {at: 4m, leaves_view: 30s}")
            if kinds[0] in _MOMENTS and d[kinds[0]] is not True:
                raise self.fail(mark_of(d, kinds[0], em), f"an event: {kinds[0]} takes true",
                                hint=f"e.g. {{at: 40s, {kinds[0]}: true}}")
            try:
                at = parse_duration(d["at"])
                duration = 0.0 if kinds[0] in _MOMENTS else parse_duration(d[kinds[0]])
            except ValueError as e:
                raise self.fail(em, f"an event: {e}", hint="durations like 30s, 4m, 1m30s") from None
            out.append(TimedEvent(at, "relative_answers" if kinds[0] == "relative" else kinds[0], duration))
        return sorted(out, key=lambda e: e.at)
