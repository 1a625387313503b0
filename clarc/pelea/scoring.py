"""Scoring an open answer: the phrases the patient said, against what the item expects.

An open item (the robot reads no options) carries in the DSR the phrases its
recogniser hears (``hears``), a scoring ``rule`` and its ``targets`` (numbers
of phrases in ``hears``, 1-based); PELEA's ``record_answer`` gives the
phrases heard, in the order said, to :func:`score_open`. The rules, as the
MMSE scores them (Folstein 1975):

* ``match``: 1 if the last phrase said is one of ``targets`` (the right
  answers: more than one at a change of season or around midnight), else 0.
  The last, so "Monday... no, Tuesday" is taken as Tuesday.
* ``count``: how many of ``targets`` were said, each once, in any order
  (registration and recall: the words; naming: the objects).
* ``sequence``: 1 if what was said is ``targets`` exactly, word for word
  (repeating a sentence), else 0.
* ``sevens``: ``targets`` is ``[start, times]``; ``hears`` phrase *n* is the
  number (*n* - 1) mod (``start`` + 1) (the numbers 0 to ``start`` in words, then
  in digits). Each number said (up to ``times``) scores 1 when it is
  seven less than the number before it (the first: than ``start``), so one
  mistake costs one point, not the rest: 93, 85, 78, 71, 64 scores 4.

>>> score_open("count", [1, 2, 3], [3, 1, 3])
2
>>> score_open("sevens", [100, 5], [n + 1 for n in (93, 85, 78, 71, 64)])
4
>>> score_open("sevens", [100, 5], [102 + n for n in (93, 86, 79)])  # said in digits
3
>>> score_open("match", [2], [1, 2])
1
"""

from __future__ import annotations

from collections.abc import Sequence

RULES = ("match", "count", "sequence", "sevens")


def score_open(rule: str, targets: Sequence[int], heard: Sequence[int]) -> int:
    """The score of ``heard`` (phrase numbers, in the order said) under ``rule``.

    Raises:
        ValueError: an unknown rule, or ``sevens`` without ``[start, times]``.
    """
    heard = [int(h) for h in heard]
    if rule == "match":
        return int(bool(heard) and heard[-1] in set(targets))
    if rule == "count":
        return len(set(targets) & set(heard))
    if rule == "sequence":
        return int(list(heard) == list(targets))
    if rule == "sevens":
        if len(targets) != 2:
            raise ValueError(f"sevens scores with targets [start, times], not {list(targets)!r}")
        start, times = int(targets[0]), int(targets[1])
        before, points = start, 0
        for said in [(h - 1) % (start + 1) for h in heard[:times]]:  # phrase n: the number n - 1
            points += said == before - 7
            before = said
        return points
    raise ValueError(f"unknown scoring rule {rule!r} (known: {', '.join(RULES)})")
