"""Durations as rule authors write them: ``8s``, ``1m30s``, ``500ms``, ``1.5h``.

>>> parse_duration("1m30s")
90.0
>>> parse_duration(2)
2.0
"""

from __future__ import annotations

import math
import re
from typing import Any

_UNITS = {"ms": 0.001, "s": 1.0, "m": 60.0, "min": 60.0, "h": 3600.0}
_PART = re.compile(r"(\d+(?:\.\d+)?)(ms|min|s|m|h)")
_WHOLE = re.compile(r"^(?:\d+(?:\.\d+)?(?:ms|min|s|m|h))+$")


def parse_duration(value: Any) -> float:
    """Seconds in a duration; a bare number is seconds.

    Raises:
        ValueError: malformed (the message says how to write one).
    """
    if isinstance(value, bool):
        raise ValueError(f"{value!r} is not a duration")
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise ValueError(f"{value!r} is not a duration: write a finite one, e.g. 8s")
        if value < 0:
            raise ValueError(f"a duration cannot be negative ({value})")
        return float(value)
    if not isinstance(value, str):
        raise ValueError(f"{value!r} is not a duration")
    text = value.strip().replace(" ", "")
    if not _WHOLE.match(text):
        raise ValueError(f"{value!r} is not a duration: write e.g. 8s, 1m30s, 500ms or 2h")
    total = float(sum(float(n) * _UNITS[u] for n, u in _PART.findall(text)))
    if not math.isfinite(total):
        raise ValueError(f"{value!r} is too long a duration: write a finite one, e.g. 8s")
    return total


def format_duration(seconds: float) -> str:
    """The shortest text :func:`parse_duration` reads back as ``seconds``."""
    if seconds < 1 and seconds != 0:
        return f"{seconds * 1000:g}ms"
    minutes, secs = divmod(seconds, 60)
    if minutes and secs:
        return f"{minutes:g}m{secs:g}s"
    return f"{minutes:g}m" if minutes else f"{secs:g}s"
