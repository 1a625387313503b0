"""CGA protocols: the items, options, scores and wording of a test.

A protocol file (``protocols/<id>.yaml``) holds one test -- the Barthel index,
a cognitive screening, the Timed Get Up & Go -- in every language it declares.
:func:`load_protocol` reads and checks it (safe YAML, errors at
``file:line:col``); :meth:`Protocol.for_session` picks a language and fills
the wording for one patient, giving the :class:`Instance` a session runs.
Every item of an instance is a list of numbered options with scores, so an
answer "two" (spoken, touched or typed) works the same way for every item.

Open items:
    An item may declare ``check:`` instead of ``options:``: an answer the robot
    can verify (``weekday``, ``date``, ``month``, ``year``, ``season``,
    ``city``). Its options are built for each session from the session's date
    and place; the right one scores 1, the others 0. Their order is fixed, so
    a session is reproducible:

    * weekday, month, season: the order of the file's ``answers`` lists
      (Monday..Sunday, January..December, spring, summer, autumn, winter).
      The season is the meteorological one of the northern hemisphere
      (March-May spring, June-August summer, ...).
    * year: the four years from ``Y - Y % 4`` to ``Y - Y % 4 + 3``.
    * date: four consecutive days of the month, in blocks 1-4, 5-8, ...;
      a block is moved back to end on the month's last day.
    * city: the session's place and the first three other cities of
      ``answers.city`` for the language, in alphabetical order (ignoring case
      and accents).

    Unlike the options written in a file, these are not in ascending score.

Bands:
    ``bands`` interpret the total. In a questionnaire ``min`` and ``max`` are
    integers, both inclusive, and the bands cover 0..max total without gaps
    (0-20, 21-60, ...). In a timed protocol (the total is in seconds) a band
    holds ``min <= t < max`` (0-10, 10-20, ...); the last may leave ``max`` out.

Example:
    >>> from datetime import datetime
    >>> s = load_protocol("barthel").for_session("en", "Carlos", datetime(2025, 3, 14))
    >>> s.max_total, s.items[0].id, [o.score for o in s.items[0].options]
    (100, 'feeding', [0, 5, 10])
    >>> s.interpret(85), s.interpret(95)
    ('moderate dependency', 'slight dependency')
"""

from __future__ import annotations

import calendar
import difflib
import re
import string
import unicodedata
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any, TypeVar

from clarc.dsr.errors import SourceError, YAMLSourceError
from clarc.dsr.source import Mark, PosDict, PosList, load_yaml_text, read_source
from clarc.resources import package_dir

PROTOCOLS_DIR = package_dir("protocols")
KINDS = ("questionnaire", "timed")

#: The open-item checks, and how many options each gives.
CHECKS: dict[str, int] = {"weekday": 7, "date": 4, "month": 12, "year": 4, "season": 4, "city": 4}
#: The ``answers`` lists a check reads, and their length (exact; at least for city).
ANSWER_LISTS: dict[str, int] = {"weekday": 7, "month": 12, "season": 4, "city": 4}

#: What each phrase is for; the robot says all but ``notify`` (sent to the clinician).
PHRASE_USES: dict[str, str] = {
    "greeting": "greets the patient", "intro": "explains the test",
    "options": "reads an item's options", "describe": "explains an item when asked for help",
    "call_back": "calls the patient back in front of the robot", "goodbye": "ends the session",
    "notify": "tells the clinician the result", "instructions": "explains a timed test",
    "start": "starts the timer"}
_COMMON = ("greeting", "intro", "call_back", "goodbye", "notify")
PHRASES: dict[str, tuple[str, ...]] = {"questionnaire": _COMMON + ("options", "describe"),
                                       "timed": _COMMON + ("instructions", "start")}
_SESSION = frozenset({"patient", "protocol"})
_FIELDS: dict[str, frozenset[str]] = {
    **{p: _SESSION for p in PHRASE_USES},
    "notify": _SESSION | {"total", "max_total"},
    "options": frozenset({"options", "patient"}),
    "describe": frozenset({"question", "options", "patient"})}
_KEPT = frozenset({"total", "max_total"})  # left in `notify` for the engine to fill
_PER_ITEM = frozenset({"options", "describe"})  # filled into each Item, not Instance.phrases
_ITEM_FIELDS = frozenset({"patient"})

_TOP_KEYS = ("protocol", "name", "kind", "languages", "reference", "phrases", "numbers",
             "answers", "items", "phases", "bands")
_KIND_KEYS = {"questionnaire": (("items", "numbers"), ("phases",)),  # required, not allowed
              "timed": (("phases",), ("items", "answers"))}
_IDENT = re.compile(r"^[a-z][a-z0-9_]*$")
_LANG = re.compile(r"^[a-z]{2,3}(-[A-Z]{2})?$")
_FORMATTER = string.Formatter()

Text = dict[str, str]
"""One text in every language of a protocol: language code -> text."""
T = TypeVar("T")


class ProtocolError(SourceError):
    """A protocol file is malformed, or a protocol cannot be used as asked."""


class UnknownProtocolError(ProtocolError):
    """No protocol of that name in the folders searched."""


# ----------------------------------------------------------- instances ---


@dataclass(frozen=True)
class Option:
    """One answer of an item; ``index`` is its number (from 1) as read out."""

    index: int
    score: int
    text: str


@dataclass(frozen=True)
class Item:
    """An item in one language, its templates filled for one session.

    ``repeat`` is the ``options`` phrase with the options read out
    ("The answers are: one: ..., two: ..."); ``describe`` the ``describe``
    phrase (the help). ``check`` is the open-item check, if any.
    """

    id: str
    order: int
    text: str
    options: tuple[Option, ...]
    repeat: str
    describe: str
    check: str | None = None

    @property
    def max_score(self) -> int:
        return max(o.score for o in self.options)

    def option(self, number: int) -> Option:
        """The option answered by saying ``number`` (1-based)."""
        if not 1 <= number <= len(self.options):
            raise ValueError(f"item {self.id!r} has options 1 to {len(self.options)}, not {number}")
        return self.options[number - 1]


@dataclass(frozen=True)
class Band:
    """An interpretation band: ``low <= total <= high`` when ``closed``, else ``< high``."""

    low: float
    high: float | None
    label: str
    closed: bool

    def contains(self, total: float) -> bool:
        if total < self.low:
            return False
        return self.high is None or (total <= self.high if self.closed else total < self.high)


@dataclass(frozen=True)
class Instance:
    """A protocol in one language for one session.

    ``phrases`` are filled with the patient's name and the protocol's name;
    ``notify`` keeps ``{total}`` and ``{max_total}`` for ``str.format``. The
    ``options`` and ``describe`` phrases are not there: each item holds them
    filled (``Item.repeat``, ``Item.describe``).
    A timed protocol has no items (``max_total`` 0) and lists its ``phases``.
    """

    id: str
    name: str
    kind: str
    lang: str
    patient: str
    items: tuple[Item, ...]
    phrases: dict[str, str]
    bands: tuple[Band, ...]
    phases: tuple[str, ...] = ()

    @property
    def max_total(self) -> int:
        return sum(i.max_score for i in self.items)

    def item(self, item_id: str) -> Item:
        for item in self.items:
            if item.id == item_id:
                return item
        raise KeyError(f"protocol {self.id!r} has no item {item_id!r}")

    def interpret(self, total: float) -> str:
        """The label of the band ``total`` falls in.

        Raises:
            ValueError: no band holds ``total``.
        """
        for band in self.bands:
            if band.contains(total):
                return band.label
        raise ValueError(f"{total} is outside the bands of protocol {self.id!r}")


# ----------------------------------------------------------- protocols ---


@dataclass(frozen=True)
class OptionSpec:
    score: int
    text: Text


@dataclass(frozen=True)
class ItemSpec:
    """An item as written in the file: ``options`` empty for an open item (``check``)."""

    id: str
    text: Text
    options: tuple[OptionSpec, ...]
    check: str | None
    mark: Mark

    @property
    def max_score(self) -> int:
        return 1 if self.check else self.options[-1].score

    @property
    def size(self) -> int:
        return CHECKS[self.check] if self.check else len(self.options)


@dataclass(frozen=True)
class BandSpec:
    low: float
    high: float | None
    label: Text


@dataclass(frozen=True)
class Protocol:
    """A checked protocol file, in all its languages (see :func:`load_protocol`)."""

    id: str
    name: Text
    kind: str
    languages: tuple[str, ...]
    file: str
    phrases: dict[str, Text]
    numbers: dict[str, tuple[str, ...]]
    answers: dict[str, dict[str, tuple[str, ...]]]
    items: tuple[ItemSpec, ...]
    phases: tuple[str, ...]
    bands: tuple[BandSpec, ...]
    reference: str = ""

    @property
    def max_total(self) -> int:
        return sum(i.max_score for i in self.items)

    def for_session(self, lang: str, patient_name: str, when: datetime, place: str = "") -> Instance:
        """The protocol in ``lang`` for one patient, on ``when`` (a date is enough), at ``place``.

        Raises:
            ProtocolError: the protocol has no ``lang``, or an item asks for
                the city and ``place`` is empty.
        """
        if lang not in self.languages:
            raise ProtocolError(f"protocol {self.id!r} has no wording in {lang!r}", file=self.file,
                                hint=_did_you_mean(lang, self.languages, "its languages"))
        values = {"patient": patient_name, "protocol": self.name[lang]}
        items = tuple(self._item(spec, order, lang, values, when, place)
                      for order, spec in enumerate(self.items, 1))
        phrases = {key: _fill(text[lang], values, _KEPT if key == "notify" else frozenset())
                   for key, text in self.phrases.items() if key not in _PER_ITEM}
        bands = tuple(Band(b.low, b.high, b.label[lang], self.kind == "questionnaire") for b in self.bands)
        return Instance(self.id, self.name[lang], self.kind, lang, patient_name, items, phrases,
                        bands, self.phases)

    def _item(self, spec: ItemSpec, order: int, lang: str, values: Mapping[str, str],
              when: datetime, place: str) -> Item:
        if spec.check:
            texts, right = self._open_answers(spec, lang, when, place)
            pairs = [(t, int(i == right)) for i, t in enumerate(texts)]
        else:
            pairs = [(_fill(o.text[lang], values), o.score) for o in spec.options]
        options = tuple(Option(i, score, text) for i, (text, score) in enumerate(pairs, 1))
        reading = ", ".join(f"{self.numbers[lang][o.index - 1]}: {o.text}" for o in options)
        question = _fill(spec.text[lang], values)
        more = {**values, "options": reading, "question": question}
        return Item(spec.id, order, question, options, _fill(self.phrases["options"][lang], more),
                    _fill(self.phrases["describe"][lang], more), spec.check)

    def _open_answers(self, spec: ItemSpec, lang: str, when: datetime,
                      place: str) -> tuple[list[str], int]:
        """The candidate answers of an open item and the index of the right one."""
        check = spec.check
        if check == "weekday":
            return list(self.answers["weekday"][lang]), when.weekday()
        if check == "month":
            return list(self.answers["month"][lang]), when.month - 1
        if check == "season":
            return list(self.answers["season"][lang]), (when.month - 3) % 12 // 3
        if check == "year":
            start = when.year - when.year % 4
            return [str(start + i) for i in range(4)], when.year - start
        if check == "date":
            days = calendar.monthrange(when.year, when.month)[1]
            start = min((when.day - 1) // 4 * 4 + 1, days - 3)
            return [str(start + i) for i in range(4)], when.day - start
        if not place.strip():
            raise ProtocolError(f"item {spec.id!r} asks for the city, but the session has no place",
                                file=spec.mark.file, line=spec.mark.line, column=spec.mark.column,
                                hint="pass place=... (the city, in the session's language)")
        others = [c for c in self.answers["city"][lang] if _plain(c) != _plain(place)][:3]
        cities = sorted([place, *others], key=_plain)
        return cities, cities.index(place)


def _plain(text: str) -> str:
    """``text`` without accents or case, for comparing and sorting city names."""
    decomposed = unicodedata.normalize("NFKD", text.strip())
    return "".join(c for c in decomposed if not unicodedata.combining(c)).casefold()


def _escape(text: str) -> str:
    return text.replace("{", "{{").replace("}", "}}")


def _fill(template: str, values: Mapping[str, str], keep: frozenset[str] = frozenset()) -> str:
    """Fill ``template``'s placeholders; those in ``keep`` stay (and the result is a template)."""
    out = []
    for literal, field, _, _ in _FORMATTER.parse(template):
        out.append(_escape(literal) if keep else literal)
        if field is None:
            continue
        if field in keep:
            out.append("{" + field + "}")
        else:
            out.append(_escape(values[field]) if keep else values[field])
    return "".join(out)


def _did_you_mean(word: str, choices: Iterable[str], label: str) -> str:
    choices = list(choices)
    close = difflib.get_close_matches(word, choices, n=1)
    return f"did you mean {close[0]!r}?" if close else f"{label}: {', '.join(choices)}"


# ------------------------------------------------------------- loading ---


def list_protocols(folders: Sequence[Path] = (PROTOCOLS_DIR,)) -> list[str]:
    """The names of the protocols in ``folders`` (default: the package's)."""
    return sorted({p.stem for folder in folders for p in folder.glob("*.yaml")})


def load_protocol(name_or_path: str | Path, folders: Sequence[Path] = (PROTOCOLS_DIR,)) -> Protocol:
    """Read and check a protocol: a bare name (``"barthel"``) looked up in
    ``folders`` (the first that has it), or a file.

    Raises:
        ProtocolError: the file is missing, not YAML, or not a valid protocol
            (at ``file:line:col``, with a hint saying what to do).
    """
    path = _locate(name_or_path, folders)
    try:
        source = read_source(path)
        data = load_yaml_text(source, str(path))
    except YAMLSourceError as e:
        raise ProtocolError(e.message, file=e.file, line=e.line, column=e.column, hint=e.hint) from e
    return _Reader(str(path), source).protocol(data)


def _locate(name_or_path: str | Path, folders: Sequence[Path]) -> Path:
    if isinstance(name_or_path, Path) or not _IDENT.match(name_or_path):
        return Path(name_or_path)
    for folder in folders:
        path = folder / f"{name_or_path}.yaml"
        if path.is_file():
            return path
    raise UnknownProtocolError(f"no protocol named {name_or_path!r}", file=str(folders[0]),
                        hint=_did_you_mean(name_or_path, list_protocols(folders), "known protocols")
                        + " (or give the path of a .yaml file)")


class _Reader:
    """Checks the data of one protocol file, raising at the first problem."""

    def __init__(self, file: str, source: str) -> None:
        self.file = file
        self.lines = source.splitlines()
        self.languages: tuple[str, ...] = ()
        self.answers: dict[str, dict[str, tuple[str, ...]]] = {}

    def fail(self, message: str, mark: Mark, hint: str = "") -> ProtocolError:
        return ProtocolError(message, file=mark.file, line=mark.line, column=mark.column, hint=hint)

    def protocol(self, data: Any) -> Protocol:
        top = self.mapping(data, Mark(self.file, 1, 1), "a protocol file")
        self.keys(top, "the protocol", _TOP_KEYS, ("protocol", "name", "kind", "languages", "phrases", "bands"))
        pid = self.ident(top, "protocol", "the protocol id")
        kind = self.choice(top, "kind", KINDS, "kind")
        required, forbidden = _KIND_KEYS[kind]
        for key in forbidden:
            if key in top:
                raise self.fail(f"a {kind} protocol has no {key!r}", top.key_mark(key), f"remove '{key}:'")
        self.keys(top, "the protocol", _TOP_KEYS, required)
        self.languages = self.language_list(top)
        name = self.text(top, "name", "the protocol's name")
        reference = self.string(top, "reference", "reference") if "reference" in top else ""
        phrases = self.phrases(top, kind)
        numbers = self.per_language(top, "numbers", "numbers", self.words) if "numbers" in top else {}
        self.answers = self.answer_lists(top) if "answers" in top else {}
        items = self.items(top) if "items" in top else ()
        for item in items:
            for lang, words in numbers.items():
                if len(words) < item.size:
                    raise self.fail(f"numbers ({lang}) has {len(words)} words, but item {item.id!r} "
                                    f"has {item.size} options", top["numbers"].mark_of(lang),
                                    f"add the number words up to {item.size}")
        phases = self.phases(top) if "phases" in top else ()
        bands = self.bands(top, kind, sum(i.max_score for i in items))
        return Protocol(pid, name, kind, self.languages, self.file, phrases, numbers, self.answers,
                        items, phases, bands, reference)

    # -- shapes

    def mapping(self, value: Any, mark: Mark, what: str) -> PosDict:
        if not isinstance(value, PosDict):
            raise self.fail(f"{what} must be a mapping (key: value), not {_shape(value)}", mark)
        return value

    def sequence(self, value: Any, mark: Mark, what: str) -> PosList:
        if not isinstance(value, PosList) or not value:
            raise self.fail(f"{what} must be a non-empty list, not {_shape(value)}", mark)
        return value

    def keys(self, d: PosDict, what: str, allowed: Iterable[str], required: Iterable[str] = ()) -> None:
        allowed = tuple(allowed)
        for key in d:
            if key not in allowed:
                raise self.fail(f"unknown key {key!r} in {what}", d.key_mark(key),
                                _did_you_mean(str(key), allowed, "allowed keys"))
        for key in required:
            if key not in d:
                raise self.fail(f"{what} has no {key!r}", d.mark, f"add '{key}:'")

    def string(self, c: PosDict | PosList, key: Any, what: str) -> str:
        value = c[key]
        if not isinstance(value, str):
            raise self.fail(f"{what} must be text, not {_shape(value)}", c.mark_of(key), "quote it")
        if not value.strip():
            raise self.fail(f"{what} is empty", c.mark_of(key), "write the text")
        return value

    def ident(self, c: PosDict | PosList, key: Any, what: str) -> str:
        value = c[key]
        if not isinstance(value, str) or not _IDENT.match(value):
            raise self.fail(f"{what} must be a lowercase name like 'toilet_use', not {value!r}", c.mark_of(key))
        return value

    def choice(self, d: PosDict, key: str, choices: Iterable[str], what: str) -> str:
        value, choices = d[key], tuple(choices)
        if value not in choices:
            raise self.fail(f"unknown {what} {value!r}", d.mark_of(key),
                            _did_you_mean(str(value), choices, f"the {what}s are"))
        return str(value)

    def number(self, d: PosDict, key: str, what: str, integer: bool) -> float:
        value = d[key]
        ok = int if integer else (int, float)
        if isinstance(value, bool) or not isinstance(value, ok) or value < 0:
            kind = "a whole number" if integer else "a number"
            raise self.fail(f"{what} '{key}' must be {kind} >= 0, not {value!r}", d.mark_of(key))
        return value

    # -- texts

    def language_list(self, top: PosDict) -> tuple[str, ...]:
        seq = self.sequence(top["languages"], top.mark_of("languages"), "'languages'")
        langs: list[str] = []
        for i, lang in enumerate(seq):
            if not isinstance(lang, str) or not _LANG.match(lang) or lang in langs:
                raise self.fail(f"bad or repeated language {lang!r}", seq.mark_of(i),
                                "list each language once, as a code like 'en', 'es', 'fr'")
            langs.append(lang)
        return tuple(langs)

    def per_language(self, d: PosDict, key: str, what: str,
                     one: Callable[[PosDict, str, str], T]) -> dict[str, T]:
        value = self.mapping(d[key], d.mark_of(key), f"{what} (one entry per language)")
        for lang in value:
            if lang not in self.languages:
                raise self.fail(f"{what}: unknown language {lang!r}", value.key_mark(lang),
                                _did_you_mean(str(lang), self.languages, "the protocol's 'languages'"))
        for lang in self.languages:
            if lang not in value:
                raise self.fail(f"{what} has no {lang!r} text", value.mark,
                                f"every text needs {', '.join(self.languages)}")
        return {lang: one(value, lang, f"{what} ({lang})") for lang in self.languages}

    def text(self, d: PosDict, key: str, what: str, fields: frozenset[str] = frozenset()) -> Text:
        def one(m: PosDict, lang: str, w: str) -> str:
            s = self.string(m, lang, w)
            self.placeholders(s, m.mark_of(lang), fields, w)
            return s
        return self.per_language(d, key, what, one)

    def words(self, m: PosDict, key: str, what: str) -> tuple[str, ...]:
        seq = self.sequence(m[key], m.mark_of(key), what)
        return tuple(self.string(seq, i, f"{what} entry {i + 1}") for i in range(len(seq)))

    def placeholders(self, s: str, mark: Mark, fields: frozenset[str], what: str) -> None:
        try:
            parsed = list(_FORMATTER.parse(s))
        except ValueError as e:
            raise self.fail(f"{what}: {e}", mark, "write {{ and }} for a literal brace") from e
        for _, field, spec, conversion in parsed:
            if field is None:
                continue
            at = self.inside(mark, s, s.find("{" + field))
            if field not in fields:
                hint = (_did_you_mean(field, sorted(fields), "the placeholders here are")
                        if fields else "no placeholders are allowed here")
                raise self.fail(f"{what}: unknown placeholder {{{field}}}", at, hint)
            if spec or conversion:
                raise self.fail(f"{what}: write {{{field}}} without a format", at)

    def inside(self, mark: Mark, s: str, offset: int) -> Mark:
        """The position of ``s[offset]`` if ``s`` is written verbatim at ``mark``, else ``mark``."""
        line = self.lines[mark.line - 1] if 0 < mark.line <= len(self.lines) else ""
        start = mark.column - 1
        if offset > 0 and line[start:start + offset] == s[:offset]:
            return Mark(mark.file, mark.line, mark.column + offset)
        return mark

    def phrases(self, top: PosDict, kind: str) -> dict[str, Text]:
        d = self.mapping(top["phrases"], top.mark_of("phrases"), "'phrases'")
        names = PHRASES[kind]
        for key in d:
            if key not in names:
                raise self.fail(f"unknown phrase {key!r} for a {kind} protocol", d.key_mark(key),
                                _did_you_mean(str(key), names, "its phrases are"))
        for key in names:
            if key not in d:
                raise self.fail(f"phrase {key!r} is missing", d.mark,
                                f"add '{key}:' (what the robot says when it {PHRASE_USES[key]}) "
                                f"in {', '.join(self.languages)}")
        return {key: self.text(d, key, f"phrase {key!r}", _FIELDS[key]) for key in names}

    def answer_lists(self, top: PosDict) -> dict[str, dict[str, tuple[str, ...]]]:
        d = self.mapping(top["answers"], top.mark_of("answers"), "'answers'")
        self.keys(d, "'answers'", ANSWER_LISTS)
        out = {}
        for key in d:
            lists = self.per_language(d, key, f"answers.{key}", self.words)
            size = ANSWER_LISTS[key]
            for lang, names in lists.items():
                plain = {_plain(n) for n in names}
                if len(names) < size or (key != "city" and len(names) != size) or len(plain) < len(names):
                    exact = "at least" if key == "city" else "exactly"
                    raise self.fail(f"answers.{key} ({lang}) has {len(names)} names", d[key].mark_of(lang),
                                    f"give {exact} {size} different names")
            out[key] = lists
        return out

    # -- items, phases, bands

    def items(self, top: PosDict) -> tuple[ItemSpec, ...]:
        seq = self.sequence(top["items"], top.mark_of("items"), "'items'")
        seen: dict[str, Mark] = {}
        out = []
        for i, raw in enumerate(seq):
            item = self.item(raw, seq.mark_of(i), i + 1)
            if item.id in seen:
                raise self.fail(f"duplicate item id {item.id!r} (first at line {seen[item.id].line})",
                                item.mark, "give each item its own id")
            seen[item.id] = item.mark
            out.append(item)
        return tuple(out)

    def item(self, raw: Any, mark: Mark, order: int) -> ItemSpec:
        d = self.mapping(raw, mark, f"item {order}")
        self.keys(d, f"item {order}", ("id", "text", "options", "check"), ("id", "text"))
        iid = self.ident(d, "id", f"item {order}'s id")
        what = f"item {iid!r}"
        text = self.text(d, "text", f"{what} text", _ITEM_FIELDS)
        if "check" in d:
            if "options" in d:
                raise self.fail(f"{what} has both 'options' and 'check'", d.key_mark("options"),
                                "an item with 'check:' gets its options from the session; remove one")
            check = self.choice(d, "check", CHECKS, "check")
            if check in ANSWER_LISTS and check not in self.answers:
                raise self.fail(f"{what} checks {check!r}, but the file has no answers.{check}",
                                d.mark_of("check"), f"add 'answers: {{{check}: ...}}' in each language")
            return ItemSpec(iid, text, (), check, d.mark_of("id"))
        if "options" not in d:
            raise self.fail(f"{what} has neither 'options' nor 'check'", d.mark,
                            "add 'options:' (a list of {score, text}) or 'check:'")
        seq = self.sequence(d["options"], d.mark_of("options"), f"{what} options")
        if len(seq) < 2:
            raise self.fail(f"{what} has only one option", seq.mark, "give at least two options")
        options: list[OptionSpec] = []
        for i, raw_option in enumerate(seq):
            w = f"{what} option {i + 1}"
            o = self.mapping(raw_option, seq.mark_of(i), w)
            self.keys(o, w, ("score", "text"), ("score", "text"))
            score = int(self.number(o, "score", w, integer=True))
            if options and score <= options[-1].score:
                raise self.fail(f"{what}: options are not in ascending score (option {i + 1} scores "
                                f"{score} after {options[-1].score})", o.mark_of("score"),
                                "list the options from the lowest score to the highest: option 1 is the lowest")
            options.append(OptionSpec(score, self.text(o, "text", w, _ITEM_FIELDS)))
        return ItemSpec(iid, text, tuple(options), None, d.mark_of("id"))

    def phases(self, top: PosDict) -> tuple[str, ...]:
        seq = self.sequence(top["phases"], top.mark_of("phases"), "'phases'")
        out: list[str] = []
        for i in range(len(seq)):
            phase = self.ident(seq, i, f"phase {i + 1}")
            if phase in out:
                raise self.fail(f"phase {phase!r} is listed twice", seq.mark_of(i))
            out.append(phase)
        return tuple(out)

    def bands(self, top: PosDict, kind: str, max_total: int) -> tuple[BandSpec, ...]:
        seq = self.sequence(top["bands"], top.mark_of("bands"), "'bands'")
        closed = kind == "questionnaire"
        rule = ("'min' and 'max' are inclusive: after 0-20 comes 21" if closed
                else "a band holds min <= t < max: after 0-10 comes 10")
        out: list[BandSpec] = []
        for i, raw in enumerate(seq):
            what, last = f"band {i + 1}", i == len(seq) - 1
            b = self.mapping(raw, seq.mark_of(i), what)
            self.keys(b, what, ("min", "max", "label"), ("min", "label"))
            low = self.number(b, "min", what, integer=closed)
            high = self.number(b, "max", what, integer=closed) if b.get("max") is not None else None
            if high is None and (closed or not last):
                raise self.fail(f"{what} has no 'max'", b.mark,
                                "only the last band of a timed protocol may be open-ended")
            if high is not None and (high < low if closed else high <= low):
                raise self.fail(f"{what} goes from {low} down to {high}", b.mark_of("max"),
                                "'max' must be above 'min'")
            prev = out[-1].high if out else None
            expected = 0 if prev is None else prev + 1 if closed else prev
            if low != expected:
                problem = ("the first band must start at 0" if prev is None else
                           f"band {i} ends at {prev}: the bands " + ("overlap" if low < expected else "leave a gap"))
                raise self.fail(f"{what} starts at {low}, but {problem}", b.mark_of("min"), rule)
            out.append(BandSpec(low, high, self.text(b, "label", f"{what} label")))
        if closed and out[-1].high != max_total:
            raise self.fail(f"the last band ends at {out[-1].high}, but the maximum total is {max_total}",
                            seq[-1].mark_of("max"), "the bands must cover every total from 0 to the maximum")
        return tuple(out)


def _shape(value: Any) -> str:
    if isinstance(value, PosDict):
        return "a mapping"
    if isinstance(value, PosList):
        return "a list" if value else "an empty list"
    if value is None:
        return "nothing"
    text = repr(value)
    # The offending token only, never the file: a file that is one long
    # scalar (a path pointed at some other file) must not be echoed back.
    if len(text) > 40 or "\\n" in text:
        return f"a value of {len(str(value))} characters"
    return text
