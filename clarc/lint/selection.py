"""Naming checks: by code, name or code prefix, and which of them run.

A *selector* is a check's code (``C401``), its name (``write-conflict``) or
a prefix of codes (``C4``, ``C``). Selection works as ruff's does: layers
(the configuration file, then the command line) are applied in turn; a
layer with ``select`` starts over from its selectors, and within a layer
the most specific selector wins (``select = ["C4"]`` with ``ignore =
["C401"]`` runs C402 only; ``select = ["C401"]`` with ``ignore = ["C4"]``
runs C401); a layer with only ``ignore`` takes checks away.

>>> on = enabled([(["C4"], ["C401"])])
>>> "C402" in on, "C401" in on, "C102" in on
(True, False, False)
>>> sorted(enabled([(["C401"], ["C4"])]))
['C401']
"""

from __future__ import annotations

from typing import Iterable, Sequence

from clarc.dsr.ontology import did_you_mean
from clarc.lint.checks import REGISTRY
from clarc.lint.checks.base import Check

KNOWN: tuple[Check, ...] = REGISTRY
"""Every check (C901, the disable comments', is found by the linter itself)."""

Layer = tuple[Sequence[str] | None, Sequence[str]]
"""``(select, ignore)``: ``select`` None keeps what earlier layers chose."""


def specificity(selector: str, check: Check) -> int:
    """How closely ``selector`` names ``check``: 0 not at all, the prefix's
    length for a prefix, 100 for its code or name."""
    if selector in (check.code, check.name):
        return 100
    if selector and check.code.startswith(selector):
        return len(selector)
    return 0


def is_known(selector: str, checks: Iterable[Check] = KNOWN) -> bool:
    return any(specificity(selector, c) for c in checks)


def unknown_message(selector: str, checks: Iterable[Check] = KNOWN) -> str:
    """``no check 'C042' (did you mean 'C402'?)`` for a selector that names nothing.

    A wrong case or two swapped characters are the likely slips; otherwise the
    closest code or name.
    """
    names = [n for c in checks for n in (c.code, c.name)]
    for n in names:
        if n.lower() == selector.lower() or (len(n) == len(selector) and _swapped(n, selector)):
            return f"no check {selector!r} (did you mean {n!r}?)"
    return f"no check {selector!r}{did_you_mean(selector, names)}"


def _swapped(a: str, b: str) -> bool:
    """Whether ``b`` is ``a`` with two neighbouring characters swapped."""
    diff = [i for i, (x, y) in enumerate(zip(a, b)) if x != y]
    return len(diff) == 2 and diff[1] == diff[0] + 1 and a[diff[0]] == b[diff[1]] and a[diff[1]] == b[diff[0]]


def find(selector: str, checks: Iterable[Check] = KNOWN) -> Check | None:
    """The check with this code or name."""
    return next((c for c in checks if selector in (c.code, c.name)), None)


def enabled(layers: Iterable[Layer], checks: Sequence[Check] = KNOWN) -> frozenset[str]:
    """The codes of the checks that run after the ``layers``, applied in turn."""
    on = {c.code for c in checks}
    for select, ignore in layers:
        if select is not None:
            on = set()
            for c in checks:
                s = max((specificity(x, c) for x in select), default=0)
                i = max((specificity(x, c) for x in ignore), default=0)
                if s > i:
                    on.add(c.code)
        else:
            on -= {c.code for c in checks if any(specificity(x, c) for x in ignore)}
    return frozenset(on)


def matching(selectors: Iterable[str], checks: Iterable[Check] = KNOWN) -> frozenset[str]:
    """The codes any of the selectors names."""
    sel = list(selectors)
    return frozenset(c.code for c in checks if any(specificity(x, c) for x in sel))


def severity_of(code: str, overrides: Sequence[tuple[str, str]],
                checks: Iterable[Check] = KNOWN) -> str | None:
    """The severity the most specific of ``overrides`` (``(selector, severity)``,
    later ones winning ties) gives the check ``code``; None: its own."""
    check = find(code, checks)
    if check is None:
        return None
    best, level = 0, None
    for selector, severity in overrides:
        s = specificity(selector, check)
        if s and s >= best:
            best, level = s, severity
    return level
