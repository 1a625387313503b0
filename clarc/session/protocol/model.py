"""The protocol model: a checked protocol file, and its instance for one session.

:class:`Protocol` is a protocol file in all its languages, as
:func:`~clarc.session.protocol.load_protocol` reads it (the ``*Spec``
classes are its parts as written); :meth:`Protocol.for_session` picks a
language and fills the wording for one patient, giving the
:class:`Instance` a session runs, made of :class:`Item`, :class:`Option`
and :class:`Band`.
"""

from __future__ import annotations

import string
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from datetime import datetime

from clarc.dsr.errors import SourceError
from clarc.dsr.ontology import did_you_mean
from clarc.dsr.source import Mark
from clarc.session.protocol.answers import CHECKS, candidates
from clarc.session.protocol.open import PLACE_CHECKS, SITES, OpenItem, OpenSpec, Site, build_open

# Left in these phrases for the engine to fill.
_KEPT = {"notify": frozenset({"total", "max_total"}),
         "notify_incomplete": frozenset({"total", "max_total", "answered", "items"}),
         "notify_review": frozenset({"total", "max_total", "review"})}
_PER_ITEM = frozenset({"options", "describe", "again"})  # filled into each Item, not Instance.phrases

#: The items the robot observes instead of hearing (``observe:``), and their most points
#: (Folstein 1975): reading and obeying "close your eyes" (the camera), the three-stage
#: command (the body tracker: 1 a stage), copying the pentagons (the tablet's strokes,
#: scored from them), writing a sentence (the tablet: kept for the clinician's review).
OBSERVED: dict[str, int] = {"eyes": 1, "command": 3, "copying": 1, "writing": 1}
REVIEWED = frozenset({"writing"})
"""Observed items the robot keeps for the clinician to score: nothing is scored by the robot."""
_FORMATTER = string.Formatter()

Text = dict[str, str]
"""One text in every language of a protocol: language code -> text."""


class ProtocolError(SourceError):
    """A protocol file is malformed, or a protocol cannot be used as asked."""


class UnknownProtocolError(ProtocolError):
    """No protocol of that name in the folders searched."""


def suggest(word: str, choices: Iterable[str], label: str) -> str:
    """The hint for an unknown ``word``: ``did you mean 'x'?`` for the closest
    of ``choices``, else ``label`` and all the choices."""
    choices = list(choices)
    close = did_you_mean(word, choices)  # " (did you mean 'x'?)" or ""
    return close.strip()[1:-1] if close else f"{label}: {', '.join(choices)}"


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
    open: OpenItem | None = None  # an open question: no options, the words said are scored
    review: int | None = None  # scored by the clinician in review, up to this many points
    observe: str | None = None  # watched, not heard: a key of OBSERVED
    shows: str = ""  # what the panel shows instead of the question ("CLOSE YOUR EYES")
    pictures: tuple[str, ...] = ()  # pictures the panel shows (hal.pictures)

    @property
    def max_score(self) -> int:
        if self.review is not None:
            return self.review
        if self.observe is not None:
            return OBSERVED[self.observe]
        return self.open.max_score if self.open is not None else max(o.score for o in self.options)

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
    source: str = ""  # the publication the band (its cut-offs) comes from

    def contains(self, total: float) -> bool:
        if total < self.low:
            return False
        return self.high is None or (total <= self.high if self.closed else total < self.high)


@dataclass(frozen=True)
class Threshold:
    """A screening threshold: a total above ``above`` passes (the CLARC paper's MMSE > 20)."""

    above: int
    source: str

    def verdict(self, total: float) -> bool:
        return total > self.above


@dataclass(frozen=True)
class Grades:
    """The observational grades of a timed test (Get Up & Go: 1 normal .. 5 severely abnormal)."""

    labels: tuple[Text, ...]  # grade 1 first, in every language
    source: str

    def label(self, grade: int, lang: str) -> str:
        return self.labels[grade - 1][lang] if 1 <= grade <= len(self.labels) else f"grade {grade}"


@dataclass(frozen=True)
class Instance:
    """A protocol in one language for one session.

    ``phrases`` are filled with the patient's name and the protocol's name;
    ``notify`` keeps ``{total}`` and ``{max_total}`` for ``str.format``
    (``notify_incomplete``, when the protocol has it, ``{answered}`` and ``{items}`` too). The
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
    threshold: Threshold | None = None
    grades: Grades | None = None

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
        return self.band(total).label

    def band(self, total: float) -> Band:
        """The band ``total`` falls in (its label and its source).

        Raises:
            ValueError: no band holds ``total``.
        """
        for band in self.bands:
            if band.contains(total):
                return band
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
    open: OpenSpec | None = None
    review: int | None = None  # the clinician scores it (up to this), not the robot
    observe: str | None = None  # a key of OBSERVED: the robot watches the patient do it
    shows: Text | None = None  # the panel's text while it is done ("CLOSE YOUR EYES")
    pictures: tuple[str, ...] = ()

    @property
    def max_score(self) -> int:
        if self.review is not None:
            return self.review
        if self.observe is not None:
            return OBSERVED[self.observe]
        if self.open is not None:
            return self.open.max_score
        return 1 if self.check else self.options[-1].score

    @property
    def size(self) -> int:
        """How many options are read out (none for an open item)."""
        return CHECKS[self.check] if self.check else len(self.options)


@dataclass(frozen=True)
class BandSpec:
    low: float
    high: float | None
    label: Text
    source: str = ""


@dataclass(frozen=True)
class Protocol:
    """A checked protocol file, in all its languages (see :func:`~clarc.session.protocol.load_protocol`)."""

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
    threshold: Threshold | None = None
    grades: Grades | None = None

    @property
    def max_total(self) -> int:
        return sum(i.max_score for i in self.items)

    def for_session(self, lang: str, patient_name: str, when: datetime, place: str = "",
                    site: Site | None = None) -> Instance:
        """The protocol in ``lang`` for one patient, on ``when``, at ``place`` (the city).

        ``when``'s time matters for the open items around midnight; ``site``
        names the country, region, building and floor for open place items
        (the city is ``place``; by default :data:`~clarc.session.protocol.open.SITES`).

        Raises:
            ProtocolError: the protocol has no ``lang``, or an item asks for
                the city and ``place`` is empty.
        """
        if lang not in self.languages:
            raise ProtocolError(f"protocol {self.id!r} has no wording in {lang!r}", file=self.file,
                                hint=suggest(lang, self.languages, "its languages"))
        values = {"patient": patient_name, "protocol": self.name[lang]}
        site = {**(SITES.get(lang, {}) if site is None else site), "city": place}
        items = tuple(self._item(spec, order, lang, values, when, place, site)
                      for order, spec in enumerate(self.items, 1))
        phrases = {key: _fill(text[lang], values, _KEPT.get(key, frozenset()))
                   for key, text in self.phrases.items() if key not in _PER_ITEM}
        bands = tuple(Band(b.low, b.high, b.label[lang], self.kind == "questionnaire", b.source)
                      for b in self.bands)
        return Instance(self.id, self.name[lang], self.kind, lang, patient_name, items, phrases,
                        bands, self.phases, self.threshold, self.grades)

    def _item(self, spec: ItemSpec, order: int, lang: str, values: Mapping[str, str],
              when: datetime, place: str, site: Site) -> Item:
        if spec.review is not None:
            question = _fill(spec.text[lang], values)
            return Item(spec.id, order, question, (), question, question, None, None, spec.review)
        if spec.observe is not None:  # asked once more alone after a patient missed it
            question = _fill(spec.text[lang], values)
            shows = _fill(spec.shows[lang], values) if spec.shows is not None else ""
            return Item(spec.id, order, question, (), question, question, None, None, None,
                        spec.observe, shows, spec.pictures)
        if spec.open is not None:
            question = _fill(spec.text[lang], values)
            if spec.open.kind in PLACE_CHECKS and not str(site.get(spec.open.kind, "")).strip():
                raise ProtocolError(f"item {spec.id!r} asks for the {spec.open.kind}, but the session's site "
                                    "does not name it", file=spec.mark.file, line=spec.mark.line,
                                    column=spec.mark.column,
                                    hint=f"give the site's {spec.open.kind} (SessionConfig.site)")
            again = _fill(self.phrases["again"][lang], {**values, "question": question})
            return Item(spec.id, order, question, (), again, again, None,
                        build_open(spec.open, self.answers, lang, when, site), pictures=spec.pictures)
        if spec.check:
            if spec.check == "city" and not place.strip():
                raise ProtocolError(f"item {spec.id!r} asks for the city, but the session has no place",
                                    file=spec.mark.file, line=spec.mark.line, column=spec.mark.column,
                                    hint="pass place=... (the city, in the session's language)")
            texts, right = candidates(spec.check, self.answers, lang, when, place)
            pairs = [(t, int(i == right)) for i, t in enumerate(texts)]
        else:
            pairs = [(_fill(o.text[lang], values), o.score) for o in spec.options]
        options = tuple(Option(i, score, text) for i, (text, score) in enumerate(pairs, 1))
        reading = ", ".join(f"{self.numbers[lang][o.index - 1]}: {o.text}" for o in options)
        question = _fill(spec.text[lang], values)
        more = {**values, "options": reading, "question": question}
        return Item(spec.id, order, question, options, _fill(self.phrases["options"][lang], more),
                    _fill(self.phrases["describe"][lang], more), spec.check)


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
