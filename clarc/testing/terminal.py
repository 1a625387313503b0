"""User text as a terminal shows it: never as control codes it obeys.

A case name, a value or a file name holding ``\\x1b[31m`` would turn the
rest of a report red (or move the cursor, or clear the screen) if printed
raw. :func:`printable` writes each character a terminal would act on the
way Python writes it in a string literal (``\\x1b``, ``\\u202e``); JSON and
JUnit reports keep the real text (their formats escape it).

>>> printable("red \\x1b[31m alert")
'red \\\\x1b[31m alert'
>>> printable("two\\nlines", keep_newlines=True)
'two\\nlines'
"""

from __future__ import annotations


def printable(text: str, keep_newlines: bool = False) -> str:
    """``text`` with every non-printable character escaped (``\\n`` kept when ``keep_newlines``)."""
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() or (keep_newlines and ch == "\n") else repr(ch)[1:-1]
                   for ch in text)
