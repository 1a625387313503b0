"""LowToHigh: the DSR as clingo facts ``node/2``, ``edge/3``, ``attr/3``.

Names, types, labels and string values become clingo strings; ints stay
numbers; booleans become the constants ``true``/``false``; floats and other
values are not lifted (the planning model does not reason on them), nor are
RT edges.

>>> from clarc.dsr import DSRGraph
>>> g = DSRGraph()
>>> _ = g.insert_node("feeding", "item", order=1, status="pending")
>>> facts(g)
['node("feeding","item").', 'attr("feeding","order",1).', 'attr("feeding","status","pending").']
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path
from typing import Any

from clarc.dsr.geometry import RT


def term(value: Any) -> str | None:
    """A clingo term for a DSR value, or ``None`` when it is not lifted."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    return None


def facts(g: Any, only: frozenset[str] | None = None) -> list[str]:
    """The graph as facts, in the graph's order (deterministic).

    Args:
        only: lift only the nodes of these types, and the attributes and edge
            labels among these words (see :func:`vocabulary`): what the
            planning model reads, not the sentences and poses of the DSR.
    """
    out = []
    for n in g.nodes.values():
        if only is not None and n.type not in only:
            continue
        name = term(n.name)
        out.append(f"node({name},{term(n.type)}).")
        for k, v in n.attrs.items():
            if only is not None and k not in only:
                continue
            t = term(v)
            if t is not None:
                out.append(f"attr({name},{term(k)},{t}).")
    for e in g.edges.values():
        if e.label != RT and (only is None or e.label in only):
            out.append(f"edge({term(e.src)},{term(e.dst)},{term(e.label)}).")
    return out


@lru_cache(maxsize=8)
def vocabulary(lift_lp: Path) -> frozenset[str]:
    """The types, labels, attribute names and values ``lift.lp`` reads (its quoted
    strings): a change that touches none of them cannot change a fluent."""
    return frozenset(re.findall(r'"((?:[^"\\]|\\.)*)"', lift_lp.read_text(encoding="utf-8")))
