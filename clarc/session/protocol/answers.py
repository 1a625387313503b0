"""The answers of open items: what the robot can check against the session.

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

Example:
    >>> from datetime import datetime
    >>> candidates("year", {}, "en", datetime(2025, 3, 14), "")
    (['2024', '2025', '2026', '2027'], 1)
    >>> candidates("date", {}, "en", datetime(2025, 2, 27), "")
    (['25', '26', '27', '28'], 2)
"""

from __future__ import annotations

import calendar
import unicodedata
from collections.abc import Mapping, Sequence
from datetime import datetime

#: The open-item checks, and how many options each gives.
CHECKS: dict[str, int] = {"weekday": 7, "date": 4, "month": 12, "year": 4, "season": 4, "city": 4}
#: The ``answers`` lists a check reads, and their length (exact; at least for city).
ANSWER_LISTS: dict[str, int] = {"weekday": 7, "month": 12, "season": 4, "city": 4,
                                 # the candidates an open place question hears besides the site's own
                                 "country": 2, "region": 2, "building": 2, "floor": 2}
#: The lists that must have exactly their size (the others: at least).
EXACT_LISTS = frozenset({"weekday", "month", "season"})

AnswerLists = Mapping[str, Mapping[str, Sequence[str]]]
"""A protocol's ``answers``: list name (``weekday``, ``city``...) -> language -> names."""


def candidates(check: str, answers: AnswerLists, lang: str, when: datetime,
               place: str) -> tuple[list[str], int]:
    """The options of an open item that checks ``check``, and the index of the right one.

    Args:
        answers: the protocol's ``answers`` lists (those ``check`` reads must be there).
        when: the session's date.
        place: the session's city; the ``city`` check needs it non-blank.
    """
    if check == "weekday":
        return list(answers["weekday"][lang]), when.weekday()
    if check == "month":
        return list(answers["month"][lang]), when.month - 1
    if check == "season":
        return list(answers["season"][lang]), (when.month - 3) % 12 // 3
    if check == "year":
        start = when.year - when.year % 4
        return [str(start + i) for i in range(4)], when.year - start
    if check == "date":
        days = calendar.monthrange(when.year, when.month)[1]
        start = min((when.day - 1) // 4 * 4 + 1, days - 3)
        return [str(start + i) for i in range(4)], when.day - start
    others = [c for c in answers["city"][lang] if plain(c) != plain(place)][:3]
    cities = sorted([place, *others], key=plain)
    return cities, cities.index(place)


def plain(text: str) -> str:
    """``text`` without accents or case, for comparing and sorting city names."""
    decomposed = unicodedata.normalize("NFKD", text.strip())
    return "".join(c for c in decomposed if not unicodedata.combining(c)).casefold()
