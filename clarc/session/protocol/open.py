"""Open items: the question alone, no options read or shown; the patient says the answer.

An item with ``open:`` is asked without cues. For one session it becomes an
:class:`OpenItem`: the phrases its recogniser listens for (``hears``) and
how the phrases said score (``rule`` and ``targets``, scored by
:func:`clarc.pelea.scoring.score_open`). What ``open:`` may say:

* a check against the session: ``weekday``, ``date``, ``month``, ``year``,
  ``season`` (time) and ``country``, ``region``, ``city``, ``building``,
  ``floor`` (place, from the session's :data:`Site`; :data:`SITES` by default). One point for the
  right answer. Tolerance: around midnight (23:30-00:30) the day before or
  after is right too (for the weekday, the date, and the month and year at
  their ends); the season is right if it is the meteorological or the
  astronomical one of any day within a week of the session's date (so both
  autumn and winter are right from 24 November to 28 December).
* ``{words: {en: [key, bread, river], ...}}``: one point per word said, in
  any order (registration, recall, naming).
* ``{sevens: 100}``: five subtractions of seven from 100, one point for each
  number seven less than the one before it.
* ``{sentence: {en: "...", ...}}``: one point for the sentence repeated word
  for word.

The vocabulary of a check is every candidate in the protocol's ``answers``
list for it plus the session's own answer; numbers are words
(``num2words``), as a recogniser hears them.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import date, datetime, timedelta
from typing import Mapping, Sequence

from num2words import num2words

from clarc.session.protocol.answers import plain

TIME_CHECKS = ("weekday", "date", "month", "year", "season")
PLACE_CHECKS = ("country", "region", "city", "building", "floor")
OPEN_CHECKS = TIME_CHECKS + PLACE_CHECKS
OPEN_KINDS = ("words", "sevens", "sentence")
#: The place checks read the session's site: check -> its name there, in the session's language.
Site = Mapping[str, str]
#: The clinic's site when the session names none (CLARC's hospital in Madrid), per language.
SITES: dict[str, dict[str, str]] = {
    "en": {"country": "Spain", "region": "Madrid", "building": "hospital", "floor": "ground floor"},
    "es": {"country": "España", "region": "Madrid", "building": "hospital", "floor": "planta baja"},
    "fr": {"country": "Espagne", "region": "Madrid", "building": "hôpital", "floor": "rez-de-chaussée"}}

MIDNIGHT = timedelta(minutes=30)  # either day is right this close to midnight
SEASON_WEEK = timedelta(days=7)  # either season is right this close to its change
# Astronomical seasons of the northern hemisphere: (month, day) each begins.
_ASTRONOMICAL = ((3, 20, 0), (6, 21, 1), (9, 22, 2), (12, 21, 3))
SEVENS_TIMES = 5
_SUFFIX = {1: "st", 2: "nd", 3: "rd"}  # 1st, 2nd, 3rd, 11th, 21st...


@dataclass(frozen=True)
class OpenSpec:
    """``open:`` as written: a check, or words / sevens / sentence with their text per language."""

    kind: str
    words: Mapping[str, tuple[str, ...]] | None = None  # words: language -> words
    sentence: Mapping[str, str] | None = None
    start: int = 100  # sevens

    @property
    def max_score(self) -> int:
        if self.kind == "words":
            return len(next(iter(self.words.values()))) if self.words else 0
        if self.kind == "sevens":
            return SEVENS_TIMES
        return 1


@dataclass(frozen=True)
class OpenItem:
    """An open item for one session: what is heard, how it scores, and two sample answers
    (what a patient who gets it right says, and a wrong answer: for simulated patients)."""

    hears: tuple[str, ...]
    rule: str
    targets: tuple[int, ...]
    max_score: int
    best: str
    worst: str


def build_open(spec: OpenSpec, answers: Mapping[str, Mapping[str, Sequence[str]]], lang: str,
               when: datetime, site: Site) -> OpenItem:
    """``spec`` for a session in ``lang`` at ``when`` (date and time) and ``site``.

    Raises:
        KeyError: a place check whose name the site does not give.
    """
    if spec.kind == "words":
        words = tuple((spec.words or {})[lang])
        return OpenItem(words, "count", tuple(range(1, len(words) + 1)), len(words), " ".join(words),
                        "I don't know")
    if spec.kind == "sentence":
        words = tuple((spec.sentence or {})[lang].replace(",", " ").replace(".", " ").split())
        vocab = tuple(dict.fromkeys(w.lower() for w in words))
        seq = tuple(vocab.index(w.lower()) + 1 for w in words)
        return OpenItem(vocab, "sequence", seq, 1, " ".join(words), " ".join(words[: max(1, len(words) // 2)]))
    if spec.kind == "sevens":
        # Phrase n + 1 is the number n in words, phrase start + 2 + n the same in digits.
        hears = tuple(_number(n, lang) for n in range(0, spec.start + 1)) + \
            tuple(str(n) for n in range(0, spec.start + 1))
        right = [spec.start - 7 * k for k in range(1, SEVENS_TIMES + 1)]
        return OpenItem(hears, "sevens", (spec.start, SEVENS_TIMES), SEVENS_TIMES,
                        " ".join(hears[n] for n in right), " ".join(hears[n] for n in (90, 80, 70, 60, 50)))
    candidates, right = _check(spec.kind, answers, lang, when, site)
    hears = tuple(dict.fromkeys(candidates))
    targets = tuple(sorted({hears.index(r) + 1 for r in right}))
    wrong = next(h for h in hears if h not in right)
    return OpenItem(hears, "match", targets, 1, right[0], wrong)


def _number(n: int, lang: str, to: str = "cardinal") -> str:
    return str(num2words(n, lang=lang, to=to)).replace("-", " ")


def _days(when: datetime) -> list[date]:
    """The session's day, and the day before or after it when it is this close to midnight."""
    days = [when.date()]
    if (when - datetime.combine(when.date(), datetime.min.time(), when.tzinfo)) < MIDNIGHT:
        days.append(when.date() - timedelta(days=1))
    if (datetime.combine(when.date() + timedelta(days=1), datetime.min.time(), when.tzinfo) - when) < MIDNIGHT:
        days.append(when.date() + timedelta(days=1))
    return days


def seasons(day: date) -> set[int]:
    """The seasons (0 spring .. 3 winter) right on ``day``: meteorological or astronomical,
    of any day within :data:`SEASON_WEEK`."""
    out: set[int] = set()
    for k in range(-SEASON_WEEK.days, SEASON_WEEK.days + 1):
        d = day + timedelta(days=k)
        out.add((d.month - 3) % 12 // 3)
        astro = 3  # before 20 March: winter
        for month, start, season in _ASTRONOMICAL:
            if (d.month, d.day) >= (month, start):
                astro = season
        out.add(astro)
    return out


def _check(kind: str, answers: Mapping[str, Mapping[str, Sequence[str]]], lang: str, when: datetime,
           site: Site) -> tuple[list[str], list[str]]:
    """A check's vocabulary and its right phrases (the first is the plainest)."""
    days = _days(when)
    if kind == "weekday":
        names = list(answers["weekday"][lang])
        return names, [names[d.weekday()] for d in days]
    if kind == "month":
        names = list(answers["month"][lang])
        return names, list(dict.fromkeys(names[d.month - 1] for d in days))
    if kind == "season":
        names = list(answers["season"][lang])
        right = sorted(seasons(when.date()), key=lambda s: s != (when.month - 3) % 12 // 3)
        return names, [names[s] for s in right]
    if kind == "year":  # any year of the last century and a half (a wrong year is an answer, and 0)
        def forms(y: int) -> list[str]:
            return [_number(y, lang), str(y)] + ([_number(y, lang, "year")] if lang == "en" else [])
        vocab = [w for y in range(when.year - 130, when.year + 11) for w in forms(y)]
        return vocab, list(dict.fromkeys(w for d in days for w in forms(d.year)))
    if kind == "date":
        vocab, right = [], []
        for n in range(1, 32):
            forms = [_number(n, lang), str(n)] + ([_number(n, lang, "ordinal")] if lang == "en" or n == 1 else []) \
                + ([f"{n}{_SUFFIX.get(n % 10 if n // 10 != 1 else 0, 'th')}"] if lang == "en" else [])
            vocab += forms
            if any(d.day == n for d in days):
                right += forms
        return vocab, right
    # a place: the site's name and the protocol's candidates
    place = site[kind]
    others = [c for c in answers.get(kind, {}).get(lang, ()) if plain(c) != plain(place)]
    return [place, *others], [place]
