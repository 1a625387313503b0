"""The lines of a live trace (``clarc run --watch``, ``clarc dsr watch --format text``).

One line per event, prefixed with the session's time; values shortened so
that a line stays readable: strings cut at 40 characters, floats to at most
3 decimals, lists and mappings to their first items.

>>> short("Do you need help to eat your lunch today, Carlos?")
"'Do you need help to eat your lunch toda…'"
>>> short(2.4850000000000003), short([1.2, 0.0, 0.00012]), short(True), short(None)
('2.485', '[1.2, 0, 0.00012]', 'true', 'null')
>>> bindings_text({"robot": Node("robot", "robot", {}), "text": "Hi."})   # a node by its name
"{robot: robot, text: 'Hi.'}"
"""

from __future__ import annotations

import math
import os
from typing import Any, Iterable, Mapping

import numpy as np

from clarc.dsr.changes import (ChangeSet, DeleteEdge, DeleteNode, Delta, Edge, InsertNode, Node, SetEdge,
                               UpdateEdge, UpdateNode, edge_name)
from clarc.dsr.values import ARRAY_KEY, equal

STRING_WIDTH = 40  # characters of a string value shown
ITEMS = 6  # items of a list or mapping shown
PARTS = 16  # edits of one change set shown


def stamp(t: float) -> str:
    """The session's time as a trace line starts: ``[  12.40s]``."""
    return f"[{t:8.2f}s]"


def short(v: Any, width: int = STRING_WIDTH) -> str:
    """A value as a trace shows it: a node by its name, strings quoted and cut,
    numbers rounded, lists and arrays to their first items."""
    if isinstance(v, Node):
        return v.name
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return repr(v) if len(v) <= width else repr(v[:width - 1])[:-1] + "…'"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return _number(float(v))
    if isinstance(v, np.ndarray):
        return _items([short(x) for x in v.tolist()[:ITEMS]], v.shape[0] if v.ndim else 0, "[]")
    if isinstance(v, (list, tuple)):
        return _items([short(x) for x in v[:ITEMS]], len(v), "[]")
    if isinstance(v, Mapping):
        if set(v) == {ARRAY_KEY} and isinstance(v[ARRAY_KEY], Mapping):  # an array, as a journal keeps it
            return short(list(v[ARRAY_KEY].get("data") or []))
        shown = [f"{k}: {short(x)}" for k, x in list(v.items())[:ITEMS]]
        return _items(shown, len(v), "{}")
    return short(str(v), width)


def _number(x: float) -> str:
    if not math.isfinite(x):
        return repr(x)
    if x == 0 or abs(x) >= 1e-3:
        text = f"{x:.3f}".rstrip("0").rstrip(".")
        return "0" if text in ("-0", "") else text
    return f"{x:.3g}"


def _items(shown: list[str], total: int, brackets: str) -> str:
    more = f", …+{total - len(shown)}" if total > len(shown) else ""
    return f"{brackets[0]}{', '.join(shown)}{more}{brackets[1]}"


def cut(text: str, width: int) -> str:
    """Plain text (a message) cut to ``width`` characters."""
    return text if len(text) <= width else text[:width - 1] + "…"


def bindings_text(bindings: Mapping[str, Any]) -> str:
    """A rule's bindings: ``{person: person, text: 'Do you…'}``."""
    return "{" + ", ".join(f"{k}: {short(v)}" for k, v in bindings.items()) + "}"


def where(file: str | None, line: int | None) -> str:
    """``file:line`` of a rule, the file relative to the working directory when it is below it."""
    if not file:
        return "<grammar>"
    try:
        rel = os.path.relpath(file)
    except ValueError:  # another drive
        rel = file
    return f"{file if rel.startswith('..') else rel}:{line or 0}"


# ---------------------------------------------------------------- change sets --

def change_line(cs: ChangeSet, who: str | None = None) -> str:
    """A change set as one line, e.g.
    ``CHANGE speech #231: + robot -is-> speaking; person.posture: 'sitting' -> 'lying'``.

    ``who``: the author as the trace names it (``agent.rule`` when the rule that
    made it is known; default the change set's agent). The edits are the net
    effect of each element (old and new values) when the change set carries
    its deltas (one delivered by a graph), else its ops.
    """
    parts = list(_delta_parts(cs.deltas)) if cs.deltas else list(_op_parts(cs.ops))
    if len(parts) > PARTS:
        parts = parts[:PARTS] + [f"… {len(parts) - PARTS} more"]
    return f"CHANGE {who or cs.agent} #{cs.seq}: " + ("; ".join(parts) or "(no net change)")


def _delta_parts(deltas: Iterable[Delta]) -> Iterable[str]:
    for d in deltas:
        old, new = d.old, d.new
        if old is None and new is not None:
            yield "+ " + _element(new, with_attrs=True)
        elif new is None and old is not None:
            yield "- " + _element(old, with_attrs=False)
        elif old is not None and new is not None:
            if isinstance(old, Node) and isinstance(new, Node) and old.type != new.type:
                yield f"- {_element(old, False)}; + {_element(new, True)}"
                continue
            yield from _attr_changes(_owner(new), old.attrs, new.attrs)


def _element(e: Node | Edge, with_attrs: bool) -> str:
    if isinstance(e, Node):
        text = f"{e.name}:{e.type}"
    else:
        text = str(e)
    return f"{text} {short(dict(e.attrs))}" if with_attrs and e.attrs else text


def _owner(e: Node | Edge) -> str:
    return e.name if isinstance(e, Node) else f"({e})"


def _attr_changes(owner: str, old: Mapping[str, Any], new: Mapping[str, Any]) -> Iterable[str]:
    for k, v in new.items():
        if k not in old:
            yield f"{owner}.{k} = {short(v)}"
        elif not equal(old[k], v):
            yield f"{owner}.{k}: {short(old[k])} -> {short(v)}"
    for k in old:
        if k not in new:
            yield f"{owner}.{k} removed (was {short(old[k])})"


def _op_parts(ops: Iterable[Any]) -> Iterable[str]:
    for op in ops:
        if isinstance(op, InsertNode):
            yield f"+ {op.name}:{op.type}" + (f" {short(dict(op.attrs))}" if op.attrs else "")
        elif isinstance(op, DeleteNode):
            yield f"- {op.name}"
        elif isinstance(op, UpdateNode):
            yield from (f"{op.name}.{k} = {short(v)}" for k, v in op.attrs.items())
            yield from (f"{op.name}.{k} removed" for k in op.removed)
        elif isinstance(op, SetEdge):
            key = edge_name((op.src, op.dst, op.label))
            yield f"+ {key}" + (f" {short(dict(op.attrs))}" if op.attrs else "")
        elif isinstance(op, UpdateEdge):
            owner = f"({edge_name((op.src, op.dst, op.label))})"
            yield from (f"{owner}.{k} = {short(v)}" for k, v in op.attrs.items())
            yield from (f"{owner}.{k} removed" for k in op.removed)
        elif isinstance(op, DeleteEdge):
            yield f"- {edge_name((op.src, op.dst, op.label))}"


# -------------------------------------------------------------------- firings --

def fire_line(n: int, who: str, file: str | None, line: int | None, bindings: Mapping[str, Any],
              action: str | None = None, args: Mapping[str, Any] | None = None) -> str:
    """``FIRE 3 speech.start_speaking (grammars/speech.yaml:7) {robot: robot} -> say(text: 'Hi.')``."""
    call = f" -> {action}({', '.join(f'{k}: {short(v)}' for k, v in (args or {}).items())})" if action else ""
    return f"FIRE {n} {who} ({where(file, line)}) {bindings_text(bindings)}{call}"


def end_line(n: int | None, who: str, phase: str, *, result: Any = None, error: str | None = None,
             preempted: bool = False) -> str:
    """How a firing's action ended: ``DONE 3 speech.say -> 'ok'``, ``FAIL 3 ...: why``, ``CANCEL 3 ...``."""
    num = "?" if n is None else str(n)
    if phase == "done":
        return f"DONE {num} {who}" + (f" -> {short(result)}" if result is not None else "")
    if phase == "failed":
        return f"FAIL {num} {who}" + (f": {cut(error, 120)}" if error else "")
    return f"CANCEL {num} {who}" + (" (pre-empted: its pattern stopped holding)" if preempted else "")


def reject_line(who: str, file: str | None, line: int | None, message: str) -> str:
    """A firing whose edits the DSR refused (nothing of them was applied)."""
    return f"REJECT {who} ({where(file, line)}): {cut(message, 160)}"
