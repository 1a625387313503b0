"""Limits on everything CLARC reads from a file, in one place.

Rule files, snapshots, rule tests, scenarios, protocols and journals come
from users, from other machines and from past sessions: any of them may be
hostile or broken. Each limit below bounds the time and memory one input can
cost; going over it is a :class:`~clarc.dsr.errors.SourceError` at
``file:line:col`` with a hint, never a crash, a hang or a traceback. The
values are far above what the shipped files need (noted beside each), so
hand-written files never meet them.

Data files (YAML or JSON: grammars, rule tests, snapshots, the ontology,
scenarios, protocols), read by :mod:`clarc.dsr.source`:

- :data:`MAX_FILE_BYTES` -- a file's size (PyYAML is pure Python here, about
  6 s per MiB, so this bounds the parse time too);
- :data:`MAX_DEPTH` -- nesting of lists and mappings, with aliases expanded;
- :data:`MAX_VALUES` -- values (scalars, lists, mappings) in one document,
  with aliases expanded: a "billion laughs" document is refused here;
- :data:`MAX_STRING_CHARS` -- one string;
- :data:`MAX_INT_DIGITS` -- one integer (Python refuses more than 4,300
  digits with a ValueError; CLARC's limit is lower and its message clearer).

Journals (JSON Lines), read by :mod:`clarc.dsr.journal`: :data:`MAX_RECORD_BYTES`
per line, and :data:`MAX_DEPTH` and :data:`MAX_INT_DIGITS` within a record.

Guards (a rule's ``where:``), :mod:`clarc.grammar.expr`: at most
:data:`MAX_GUARD_TOKENS` tokens (which bounds the depth of the syntax tree);
integer literals and the result of any arithmetic at most
:data:`MAX_INT_DIGITS` digits; a string or list made by ``+`` at most
:data:`MAX_STRING_CHARS` characters or items.
"""

from __future__ import annotations

import re

MAX_FILE_BYTES = 1024 * 1024
"""A data file's size in bytes (1 MiB; the largest shipped file is 14 KB)."""

MAX_DEPTH = 64
"""Nesting depth of lists and mappings (shipped files: at most 6)."""

MAX_VALUES = 100_000
"""Values in one YAML document, aliases expanded (shipped files: under 2,000)."""

MAX_STRING_CHARS = 100_000
"""Characters of one string (shipped files: under 300)."""

MAX_INT_DIGITS = 100
"""Decimal digits of one integer (an int64 has 19)."""

MAX_RECORD_BYTES = 16 * 1024 * 1024
"""Bytes of one journal record (one line; a session's largest is about 30 KB)."""

MAX_GUARD_TOKENS = 256
"""Tokens of one guard expression (shipped guards: under 20)."""

INT_BOUND = 10 ** MAX_INT_DIGITS
"""Integers ``x`` with ``abs(x) < INT_BOUND`` have at most MAX_INT_DIGITS digits."""


_NESTING = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')


def too_deep(line: str) -> int | None:
    """The 0-based offset of the first bracket of JSON text past ``MAX_DEPTH`` levels, if any
    (checked before parsing: Python's json would recurse that deep)."""
    if line.count("[") + line.count("{") <= MAX_DEPTH:  # the common case: cheap
        return None
    depth = 0
    for m in _NESTING.finditer(line):
        token = m.group()
        if token in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                return m.start()
        elif token in "]}":
            depth -= 1
    return None
