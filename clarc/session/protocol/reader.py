"""Reading protocol files: safe YAML, checked, with errors at ``file:line:col``.

:func:`load_protocol` finds a protocol by name in the protocol folders (or
takes a file), and checks its shape, texts, placeholders, items, phases and
bands, raising a :class:`~clarc.session.protocol.ProtocolError` at the first
problem with a hint saying what to write instead.
"""

from __future__ import annotations

import re
import string
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, TypeVar

from clarc.dsr.errors import YAMLSourceError
from clarc.dsr.source import Mark, PosDict, PosList, load_yaml_text, read_source
from clarc.resources import package_dir
from clarc.session.protocol.answers import ANSWER_LISTS, CHECKS, EXACT_LISTS, plain
from clarc.session.protocol.open import OPEN_CHECKS, OPEN_KINDS, OpenSpec
from clarc.session.protocol.model import (OBSERVED, BandSpec, Grades, ItemSpec, OptionSpec, Protocol, ProtocolError,
                                          Text, Threshold, UnknownProtocolError, suggest)
from hal.pictures import PICTURES

PROTOCOLS_DIR = package_dir("protocols")
KINDS = ("questionnaire", "timed")

#: What each phrase is for; the robot says all but ``notify`` (sent to the clinician).
PHRASE_USES: dict[str, str] = {
    "greeting": "greets the patient", "intro": "explains the test",
    "options": "reads an item's options", "describe": "explains an item when asked for help",
    "call_back": "calls the patient back in front of the robot", "goodbye": "ends the session",
    "notify": "tells the clinician the result", "instructions": "explains a timed test",
    "start": "starts the timer",
    "notify_incomplete": "tells the clinician the result of a test with items unanswered",
    "notify_review": "tells the clinician the result of a test with items left for their review",
    "again": "asks an open question again (after a silence, or when asked for help)"}
_COMMON = ("greeting", "intro", "call_back", "goodbye", "notify")
PHRASES: dict[str, tuple[str, ...]] = {"questionnaire": _COMMON + ("options", "describe"),
                                       "timed": _COMMON + ("instructions", "start")}
#: Phrases a protocol may leave out (the engine has an English default).
OPTIONAL_PHRASES: dict[str, tuple[str, ...]] = {"questionnaire": ("notify_incomplete", "notify_review", "again"),
                                                # a timed test's questions before it (a walking aid?)
                                                "timed": ("options", "describe")}
_SESSION = frozenset({"patient", "protocol"})
_FIELDS: dict[str, frozenset[str]] = {
    **{p: _SESSION for p in PHRASE_USES},
    "notify": _SESSION | {"total", "max_total"},
    "notify_incomplete": _SESSION | {"total", "max_total", "answered", "items"},
    "notify_review": _SESSION | {"total", "max_total", "review"},
    "options": frozenset({"options", "patient"}),
    "describe": frozenset({"question", "options", "patient"}),
    "again": frozenset({"question", "patient"})}
_ITEM_FIELDS = frozenset({"patient"})

_TOP_KEYS = ("protocol", "name", "kind", "languages", "reference", "threshold", "phrases", "numbers",
             "answers", "items", "phases", "bands", "grades")
_KIND_KEYS = {"questionnaire": (("items", "numbers"), ("phases",)),  # required, not allowed
              "timed": (("phases",), ("answers",))}  # its items: questions asked before the walk
GRADES = 5  # the observational Get Up & Go's scale, 1 to 5 (Mathias 1986)
_IDENT = re.compile(r"^[a-z][a-z0-9_]*$")
_LANG = re.compile(r"^[a-z]{2,3}(-[A-Z]{2})?$")
_FORMATTER = string.Formatter()

T = TypeVar("T")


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
                        hint=suggest(name_or_path, list_protocols(folders), "known protocols")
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
        opened = next((i for i in items if i.open is not None), None)
        if opened is not None and "again" not in phrases:
            raise self.fail(f"item {opened.id!r} is open, but the file has no phrase 'again'", opened.mark,
                            "add 'again:' to phrases (what the robot says to ask an open question once "
                            "more, with {question}) in " + ", ".join(self.languages))
        if kind == "timed":
            self.timed_items(top, items, phrases)
        asked = next((i for i in items if i.options), None)
        if asked is not None and "numbers" not in top:
            raise self.fail(f"item {asked.id!r} has options, but the file has no 'numbers'", asked.mark,
                            "add 'numbers:' (one: ..., the words the options are read out with)")
        for item in items:
            for lang, words in numbers.items():
                if len(words) < item.size:
                    raise self.fail(f"numbers ({lang}) has {len(words)} words, but item {item.id!r} "
                                    f"has {item.size} options", top["numbers"].mark_of(lang),
                                    f"add the number words up to {item.size}")
        phases = self.phases(top) if "phases" in top else ()
        bands = self.bands(top, kind, sum(i.max_score for i in items))
        threshold = self.threshold(top, sum(i.max_score for i in items)) if "threshold" in top else None
        grades = self.grades(top, kind) if "grades" in top else None
        return Protocol(pid, name, kind, self.languages, self.file, phrases, numbers, self.answers,
                        items, phases, bands, reference, threshold, grades)

    def grades(self, top: PosDict, kind: str) -> Grades:
        """A timed test's observational grades: ``{source: ..., labels: [5 texts]}`` (grade 1 first)."""
        if kind != "timed":
            raise self.fail("'grades' are a timed test's (the walk's observational grade)", top.key_mark("grades"),
                            "remove 'grades:'")
        d = self.mapping(top["grades"], top.mark_of("grades"), "'grades'")
        self.keys(d, "'grades'", ("source", "labels"), ("source", "labels"))
        source = self.string(d, "source", "grades source")
        seq = self.sequence(d["labels"], d.mark_of("labels"), "grades labels")
        if len(seq) != GRADES:
            raise self.fail(f"'grades' has {len(seq)} labels", seq.mark,
                            f"give {GRADES}, grade 1 (normal) first (Mathias 1986's scale)")
        labels = []
        for i in range(len(seq)):
            m = self.mapping(seq[i], seq.mark_of(i), f"grade {i + 1}")
            self.keys(m, f"grade {i + 1}", self.languages, self.languages)
            labels.append({lang: self.string(m, lang, f"grade {i + 1} ({lang})") for lang in self.languages})
        return Grades(tuple(labels), source)

    def timed_items(self, top: PosDict, items: tuple[ItemSpec, ...], phrases: dict[str, Text]) -> None:
        """A timed test's items are questions with options, asked before it starts."""
        for item in items:
            if not item.options:
                raise self.fail(f"item {item.id!r} of a timed protocol has no options", item.mark,
                                "a timed test asks only questions with options before it starts "
                                "(do you use a walking aid?)")
        for key in ("options", "describe"):
            if items and key not in phrases:
                raise self.fail(f"a timed protocol with items needs the phrase {key!r}", top.key_mark("phrases"),
                                f"add '{key}:' to phrases: {PHRASE_USES[key]}")

    def threshold(self, top: PosDict, max_total: int) -> Threshold:
        what = "'threshold'"
        d = self.mapping(top["threshold"], top.mark_of("threshold"), what)
        self.keys(d, what, ("above", "source"), ("above", "source"))
        above = self.number(d, "above", what, integer=True)
        if not 0 <= above < max_total:
            raise self.fail(f"{what}: above {above} is outside the totals 0-{max_total}", d.mark_of("above"))
        return Threshold(int(above), self.string(d, "source", f"{what} source"))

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
                                suggest(str(key), allowed, "allowed keys"))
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
                            suggest(str(value), choices, f"the {what}s are"))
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
                                suggest(str(lang), self.languages, "the protocol's 'languages'"))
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
                hint = (suggest(field, sorted(fields), "the placeholders here are")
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
        allowed = names + OPTIONAL_PHRASES[kind]
        for key in d:
            if key not in allowed:
                raise self.fail(f"unknown phrase {key!r} for a {kind} protocol", d.key_mark(key),
                                suggest(str(key), allowed, "its phrases are"))
        for key in names:
            if key not in d:
                raise self.fail(f"phrase {key!r} is missing", d.mark,
                                f"add '{key}:' (what the robot says when it {PHRASE_USES[key]}) "
                                f"in {', '.join(self.languages)}")
        return {key: self.text(d, key, f"phrase {key!r}", _FIELDS[key]) for key in allowed if key in d}

    def answer_lists(self, top: PosDict) -> dict[str, dict[str, tuple[str, ...]]]:
        d = self.mapping(top["answers"], top.mark_of("answers"), "'answers'")
        self.keys(d, "'answers'", ANSWER_LISTS)
        out = {}
        for key in d:
            lists = self.per_language(d, key, f"answers.{key}", self.words)
            size = ANSWER_LISTS[key]
            for lang, names in lists.items():
                folded = {plain(n) for n in names}
                if len(names) < size or (key in EXACT_LISTS and len(names) != size) or len(folded) < len(names):
                    exact = "exactly" if key in EXACT_LISTS else "at least"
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
        self.keys(d, f"item {order}", ("id", "text", "options", "check", "open", "review", "observe", "shows",
                                       "pictures"), ("id", "text"))
        iid = self.ident(d, "id", f"item {order}'s id")
        what = f"item {iid!r}"
        text = self.text(d, "text", f"{what} text", _ITEM_FIELDS)
        pictures = self.pictures(d, what) if "pictures" in d else ()
        if "observe" in d:
            for other in ("options", "check", "open", "review"):
                if other in d:
                    raise self.fail(f"{what} has both 'observe' and {other!r}", d.key_mark(other),
                                    "the robot watches an observed item: it has no options, nothing is heard; "
                                    "remove one")
            observe = self.choice(d, "observe", OBSERVED, "observe")
            shows = self.text(d, "shows", f"{what} shows", _ITEM_FIELDS) if "shows" in d else None
            return ItemSpec(iid, text, (), None, d.mark_of("id"), observe=observe, shows=shows, pictures=pictures)
        if "shows" in d:
            raise self.fail(f"{what}: 'shows' is for an observed item", d.key_mark("shows"),
                            "add 'observe:' (eyes, command, copying, writing), or remove 'shows'")
        if "review" in d:
            for other in ("options", "check", "open"):
                if other in d:
                    raise self.fail(f"{what} has both 'review' and {other!r}", d.key_mark(other),
                                    "an item the clinician scores has no options: remove one")
            points = int(self.number(d, "review", f"{what} review", integer=True))
            if points < 1:
                raise self.fail(f"{what}: review gives the item's most points, at least 1", d.mark_of("review"))
            return ItemSpec(iid, text, (), None, d.mark_of("id"), review=points)
        if "open" in d:
            for other in ("options", "check"):
                if other in d:
                    raise self.fail(f"{what} has both 'open' and {other!r}", d.key_mark(other),
                                    "an open item is asked without options: remove one")
            return ItemSpec(iid, text, (), None, d.mark_of("id"), self.open_spec(d, what), pictures=pictures)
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

    def pictures(self, d: PosDict, what: str) -> tuple[str, ...]:
        seq = self.sequence(d["pictures"], d.mark_of("pictures"), f"{what} pictures")
        out = []
        for i in range(len(seq)):
            name = self.ident(seq, i, f"{what} picture {i + 1}")
            if name not in PICTURES:
                raise self.fail(f"{what}: no picture {name!r}", seq.mark_of(i), suggest(name, PICTURES, "the pictures"))
            if name in out:  # the panel shows each picture once (a list cannot grow past PICTURES)
                raise self.fail(f"{what}: picture {name!r} is listed twice", seq.mark_of(i), "name each once")
            out.append(name)
        if not out:
            raise self.fail(f"{what}: 'pictures' is empty", seq.mark, f"name one or more of {', '.join(PICTURES)}")
        return tuple(out)

    def open_spec(self, d: PosDict, what: str) -> OpenSpec:
        raw, mark = d["open"], d.mark_of("open")
        hint = (f"open: one of {', '.join(OPEN_CHECKS)}; or {{words: {{en: [key, bread, river], ...}}}}, "
                "{sevens: 100} or {sentence: {en: '...', ...}}")
        if isinstance(raw, str):
            if raw not in OPEN_CHECKS:
                raise self.fail(f"{what}: unknown open check {raw!r}", mark,
                                suggest(raw, OPEN_CHECKS, "the checks are"))
            if raw in ANSWER_LISTS and raw not in self.answers:
                raise self.fail(f"{what} checks {raw!r}, but the file has no answers.{raw}", mark,
                                f"add 'answers: {{{raw}: ...}}' in each language (the answers it hears)")
            return OpenSpec(raw)
        m = self.mapping(raw, mark, f"{what} 'open'")
        if len(m) != 1 or next(iter(m)) not in OPEN_KINDS:
            raise self.fail(f"{what}: 'open' takes one of {', '.join(OPEN_KINDS)}", m.mark, hint)
        kind = next(iter(m))
        if kind == "sevens":
            start = int(self.number(m, "sevens", f"{what} sevens", integer=True))
            if not 35 <= start <= 1000:
                raise self.fail(f"{what}: sevens counts down from {start}; give 35 to 1000", m.mark_of("sevens"))
            return OpenSpec(kind, start=start)
        if kind == "words":
            words = self.per_language(m, "words", f"{what} words", self.words)
            sizes = {len(w) for w in words.values()}
            if len(sizes) != 1:
                raise self.fail(f"{what}: the words differ in number between languages", m.mark_of("words"),
                                "give as many words in every language")
            return OpenSpec(kind, words=words)
        return OpenSpec(kind, sentence=self.text(m, "sentence", f"{what} sentence"))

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
            self.keys(b, what, ("min", "max", "label", "source"), ("min", "label"))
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
            source = b.get("source", "")
            if not isinstance(source, str):
                raise self.fail(f"{what}: 'source' must be text, the publication of its cut-offs",
                                b.mark_of("source"), 'source: "Shumway-Cook A et al. Phys Ther. 2000;80:896-903."')
            out.append(BandSpec(low, high, self.text(b, "label", f"{what} label"), source))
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
