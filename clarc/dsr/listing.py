"""The DSR as text for a person: aligned listings with every attribute, and DOT.

Numbers are shown to 3 significant digits (``[2.49, 1, 0]``, never
``2.4850000000000003``); the snapshot files keep them exact.

* :func:`to_listing` prints every node with its attributes and every edge
  with its own, aligned, after the RT tree (``clarc show``, ``clarc replay``);
  :func:`to_text` is the short form (the tree and the symbolic edges).
* :func:`select` keeps the types and edge labels named by ``--only``.
* :func:`to_dot` is Graphviz DOT text; :mod:`clarc.dsr.draw` draws pictures.
"""

from __future__ import annotations

import difflib
import math
import shutil
from collections.abc import Collection
from decimal import ROUND_HALF_UP, Decimal
from typing import Any

import numpy as np

from clarc.dsr.elements import format_scalar, quote_string
from clarc.dsr.geometry import RT
from clarc.dsr.graph import DSRGraph

# A fixed palette per common type, so figures of different graphs agree.
_COLOURS = {
    "world": "#9e9e9e", "room": "#bcaaa4", "robot": "#4e79a7", "person": "#f28e2b",
    "clinician": "#e15759", "status": "#76b7b2", "test": "#59a14f", "test_part": "#8cd17d",
    "item": "#edc948", "option": "#f1ce63", "device": "#b07aa1", "place": "#d4a6c8",
    "joint": "#ff9da7", "plan": "#9c755f", "plan_action": "#c9b18f",
}
_OTHER = ["#a0cbe8", "#ffbe7d", "#86bcb6", "#fabfd2", "#d7b5a6"]

DIGITS = 3
"""Significant digits of the numbers shown (text, DOT and pictures)."""
TEXT_CUT = 60
"""Characters of a value the listing shows before cutting it (``full=True`` shows all)."""


def colour_of(type_: str) -> str:
    if type_ in _COLOURS:
        return _COLOURS[type_]
    return _OTHER[sum(map(ord, type_)) % len(_OTHER)]


# ------------------------------------------------------------------ values ---


def number(x: float) -> str:
    """A number to :data:`DIGITS` significant digits, whole part kept, halves rounded up.

    >>> number(2.4850000000000003), number(1.485), number(0.0), number(1234.56), number(0.000123456)
    ('2.49', '1.49', '0', '1235', '0.000123')
    """
    if isinstance(x, (bool, np.bool_)):
        return "true" if x else "false"
    x = float(x)
    if not math.isfinite(x):
        return format_scalar(x)
    d = Decimal(repr(x))
    if d == d.to_integral_value():
        return str(int(d))
    exp = d.adjusted()  # the power of ten of the first digit
    if exp < -6:
        return f"{x:.{DIGITS - 1}e}"
    places = max(0, DIGITS - 1 - exp)
    text = format(d.quantize(Decimal(1).scaleb(-places), rounding=ROUND_HALF_UP), "f")
    text = text.rstrip("0").rstrip(".") if "." in text else text
    return "0" if text in ("-0", "") else text


def value_text(v: Any, cut: int | None = None) -> str:
    """An attribute's value as a person reads it: numbers rounded, long text cut to ``cut``."""
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, (bool, np.bool_)) or v is None:
        return format_scalar(bool(v) if v is not None else None)
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return number(float(v))
    if isinstance(v, str):
        if cut is not None and len(v) > cut:
            return quote_string(v[:max(1, cut - 1)])[:-1] + '…"'
        return quote_string(v)
    if isinstance(v, (list, tuple, dict)):
        parts = [value_text(x, cut) for x in v] if not isinstance(v, dict) else \
            [f"{k}: {value_text(x, cut)}" for k, x in v.items()]
        shown = len(parts)
        while cut is not None and shown > 1 and len(", ".join(parts[:shown])) + 10 > cut:
            shown -= 1  # whole elements only, then how many more
        more = [f"… {len(parts) - shown} more"] if shown < len(parts) else []
        ends = "{}" if isinstance(v, dict) else "[]"
        return ends[0] + ", ".join(parts[:shown] + more) + ends[1]
    text = str(v)
    return text if cut is None or len(text) <= cut else text[:cut - 1] + "…"


def attrs_text(attrs: dict[str, Any], cut: int | None = None) -> list[str]:
    """``key=value`` tokens, one per attribute, in the graph's order."""
    return [f"{k}={value_text(v, cut)}" for k, v in attrs.items()]


def _where(g: DSRGraph, name: str) -> str:
    edge = g.get_edge(g.rt_parent(name) or "", name, RT)
    return f"  at {value_text(edge.attrs.get('translation', [0, 0, 0]))}" if edge else ""


# -------------------------------------------------------------- selecting ---


def known_names(g: DSRGraph) -> tuple[list[str], list[str]]:
    """The node types and edge labels ``--only`` accepts: the graph's and its ontology's."""
    types = {n.type for n in g.nodes.values()} | set(getattr(g.ontology, "types", {}) or {})
    labels = {e.label for e in g.edges.values()} | set(getattr(g.ontology, "labels", {}) or {}) | {RT}
    return sorted(types), sorted(labels)


def parse_only(g: DSRGraph, text: str) -> frozenset[str]:
    """The names of ``--only TYPE,LABEL,...``, each a node type or an edge label.

    Raises:
        ValueError: an empty or unknown name (the message lists the known ones).
    """
    names = [s.strip() for s in text.split(",")]
    types, labels = known_names(g)
    for name in names:
        if not name:
            raise ValueError(f"--only {text!r}: a name is empty; give node types and edge labels "
                             "separated by commas, e.g. --only person,item,has")
        if name not in types and name not in labels:
            close = difflib.get_close_matches(name, types + labels, n=1)
            raise ValueError(f"--only: {name!r} is no node type or edge label of this graph"
                             + (f" (did you mean {close[0]!r}?)" if close else "")
                             + f"; types: {', '.join(types)}; edge labels: {', '.join(labels)}")
    return frozenset(names)


def select(g: DSRGraph, only: Collection[str]) -> DSRGraph:
    """The part of ``g`` that ``--only`` keeps (a new graph; ``g`` is not changed).

    Kept: the nodes of the named types, and the edges of the named labels with
    the nodes at their ends. When no label is named, every edge between kept
    nodes is kept too.
    """
    labels = {e.label for e in g.edges.values()} | {RT}
    keep_labels = {n for n in only if n in labels}
    keep_types = {n for n in only if n not in keep_labels or g.get_nodes_by_type(n)}
    edges = [e for e in g.edges.values() if e.label in keep_labels]
    nodes = {n for n, node in g.nodes.items() if node.type in keep_types}
    nodes |= {e.src for e in edges} | {e.dst for e in edges}
    if not keep_labels:
        edges = [e for e in g.edges.values() if e.src in nodes and e.dst in nodes]
    out = DSRGraph(agent=g.agent)
    with out.transaction():
        for name, node in g.nodes.items():
            if name in nodes:
                out.insert_node(name, node.type, dict(node.attrs))
        for e in edges:
            out.insert_or_assign_edge(e.src, e.dst, e.label, dict(e.attrs))
    return out


# ------------------------------------------------------------------- text ---


def _rt_tree(g: DSRGraph, out: list[str]) -> None:
    roots = [n for n in g.nodes if g.rt_parent(n) is None and g.rt_children(n)]

    def walk(name: str, depth: int) -> None:
        out.append(f"{'  ' * (depth + 1)}{name} ({g.nodes[name].type}){_where(g, name)}")
        for c in g.rt_children(name):
            walk(c, depth + 1)

    for r in roots:
        walk(r, 0)
    if not roots:
        out.append("  (no RT edges)")


def to_text(g: DSRGraph) -> str:
    """The short form: the RT tree indented, then the symbolic edges."""
    out = ["RT tree:"]
    _rt_tree(g, out)
    out.append("Symbolic edges:")
    symbolic = [e for e in g.edges.values() if e.label != RT]
    for e in symbolic:
        attrs = f" {dict(e.attrs)}" if e.attrs else ""
        out.append(f"  {e.src} -{e.label}-> {e.dst}{attrs}")
    if not symbolic:
        out.append("  (none)")
    loose = [n for n in g.nodes if not g.get_edges(src=n) and not g.get_edges(dst=n)]
    if loose:
        out.append("Unconnected nodes: " + ", ".join(loose))
    return "\n".join(out) + "\n"


def _rows(heads: list[str], tails: list[list[str]], width: int) -> list[str]:
    """Each head padded to one column, its tokens packed after it, wrapped under that column."""
    col = min(max((len(h) for h in heads), default=0), 40) + 2
    out = []
    for head, tokens in zip(heads, tails):
        if not tokens:
            out.append(head.rstrip())
            continue
        lines = _pack(tokens, max(20, width - col))
        pad = head.ljust(col - 2) if len(head) < col - 2 else head
        out.append(f"{pad}  {lines[0]}")
        out.extend(" " * col + line for line in lines[1:])
    return out


def _pack(tokens: list[str], width: int) -> list[str]:
    lines: list[str] = []
    for t in tokens:
        if lines and len(lines[-1]) + 1 + len(t) <= width:
            lines[-1] += " " + t
        else:
            lines.append(t)
    return lines


def to_listing(g: DSRGraph, full: bool = False, width: int | None = None) -> str:
    """Every node with its attributes and every edge with its own, aligned, after the RT tree.

    Numbers are rounded to :data:`DIGITS` significant digits; values longer
    than :data:`TEXT_CUT` characters are cut unless ``full``. Lines wrap at
    ``width`` (default: the terminal's, else 100).
    """
    width = width or shutil.get_terminal_size((100, 24)).columns
    cut = None if full else TEXT_CUT
    out = ["RT tree (translations in metres):"]
    _rt_tree(g, out)
    names = list(g.nodes)
    name_w = min(max(map(len, names), default=0), 30)
    type_w = max((len(n.type) for n in g.nodes.values()), default=0)
    out.append(f"Nodes ({len(names)}):")
    out += _rows([f"  {n.ljust(name_w)}  {g.nodes[n].type.ljust(type_w)}" for n in names],
                 [attrs_text(g.nodes[n].attrs, cut) for n in names], width)
    if not names:
        out.append("  (none)")
    edges = list(g.edges.values())
    rt = sum(e.label == RT for e in edges)
    out.append(f"Edges ({len(edges)}: {rt} RT, {len(edges) - rt} symbolic):")
    out += _rows([f"  {e.src} -{e.label}-> {e.dst}" for e in edges],
                 [attrs_text(e.attrs, cut) for e in edges], width)
    if not edges:
        out.append("  (none)")
    text = "\n".join(out) + "\n"
    if not full and "…" in text:
        text += f"(values longer than {TEXT_CUT} characters are cut: --full prints them whole)\n"
    return text


def to_dot(g: DSRGraph, attrs: bool = False) -> str:
    """Graphviz DOT text of the graph (with ``attrs``, the attributes in the labels)."""
    def q(s: str) -> str:
        return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'

    def extra(a: dict[str, Any]) -> str:
        return "".join("\n" + t for t in attrs_text(a, 40)) if attrs else ""

    lines = ["digraph DSR {", "  rankdir=TB;", '  node [shape=ellipse, style=filled, fontname="Helvetica"];',
             '  edge [fontname="Helvetica", fontsize=10];']
    for n in g.nodes.values():
        lines.append(f"  {q(n.name)} [label={q(n.name + chr(10) + '(' + n.type + ')' + extra(n.attrs))}, "
                     f"fillcolor={q(colour_of(n.type))}];")
    for e in g.edges.values():
        if e.label == RT:
            t = e.attrs.get("translation")
            label = "RT" + (f" {value_text(t)}" if t is not None else "")
            lines.append(f"  {q(e.src)} -> {q(e.dst)} [label={q(label)}, style=dashed, color=gray40];")
        else:
            lines.append(f"  {q(e.src)} -> {q(e.dst)} [label={q(e.label + extra(e.attrs))}];")
    lines.append("}")
    return "\n".join(lines) + "\n"
