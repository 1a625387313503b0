"""Showing the DSR to a person as a picture (the text forms are in
:mod:`clarc.dsr.listing`; numbers to 3 significant digits there and here).

* :func:`draw` writes a picture whose size fits a 1920x1080 screen however big
  the graph: the RT tree drawn as a tree (its root on top), symbolic edges as
  labelled arrows, each node one layer below the nodes it hangs from. Nodes of
  one type hanging from the same nodes by the same labels (an item's options,
  a plan's steps, the status tokens) are a *family*: framed together, and drawn
  as one box when the picture would be too dense. What still does not fit is
  left out, and the caption says what.

The layout is a small layered (Sugiyama-style) one written here: networkx's
layered layouts spread each layer evenly, which loses the tree, and Graphviz
is not a dependency.
"""

from __future__ import annotations

import math
import textwrap
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from clarc.dsr.files import write_whole
from clarc.dsr.geometry import RT
from clarc.dsr.graph import DSRGraph
from clarc.dsr.listing import DIGITS, attrs_text, colour_of, to_dot, value_text


def layers(g: DSRGraph) -> dict[str, int]:
    """A layer per node: RT depth for the geometric tree, else one below its neighbours."""
    layer: dict[str, int] = {}
    for name in g.nodes:
        if g.rt_parent(name) is None and g.rt_children(name):
            stack = [(name, 0)]
            while stack:
                n, d = stack.pop()
                layer[n] = d
                stack.extend((c, d + 1) for c in g.rt_children(n))
    # A part that no edge links to the RT tree starts on top from its sources (nodes no edge enters).
    detached = _detached_parts(g, set(layer))
    for part in detached:
        sources = [n for n in part if all(e.src == n for e in g.get_edges(dst=n))] or part[:1]
        layer.update((n, 0) for n in sources)
    pending = [n for n in g.nodes if n not in layer]
    for _ in range(len(pending) + 1):  # relax until stable (bounded)
        changed = False
        for n in pending:
            near = [layer[e.src] for e in g.get_edges(dst=n) if e.src in layer]
            near += [layer[e.dst] for e in g.get_edges(src=n) if e.dst in layer]
            if near:
                value = min(near) + 1
                if layer.get(n) != value:
                    layer[n] = value
                    changed = True
        if not changed:
            break
    bottom = max(layer.values(), default=-1) + 1
    for n in g.nodes:
        layer.setdefault(n, bottom)
    return layer


def _detached_parts(g: DSRGraph, anchored: set[str]) -> list[list[str]]:
    """The connected parts of ``g`` with edges and no node in ``anchored``, each in the graph's order."""
    seen = set(anchored)
    parts = []
    order = {n: i for i, n in enumerate(g.nodes)}
    for start in g.nodes:
        if start in seen or not (g.get_edges(src=start) or g.get_edges(dst=start)):
            continue
        part, stack, touches = [], [start], False
        seen.add(start)
        while stack:
            n = stack.pop()
            part.append(n)
            for e in g.get_edges(src=n) + g.get_edges(dst=n):
                other = e.dst if e.src == n else e.src
                touches |= other in anchored
                if other not in seen:
                    seen.add(other)
                    stack.append(other)
        if not touches:
            parts.append(sorted(part, key=order.__getitem__))
    return parts


def families(g: DSRGraph) -> list[list[str]]:
    """Nodes that look the same from outside: one type, no RT edge, and the same links
    (neighbour, label, direction) to nodes of other types; two or more of them.

    An item's options, a plan's steps (their ``next`` chain is among themselves),
    the status tokens no edge reaches: each is a family.
    """
    by_sig: dict[tuple[str, frozenset[tuple[str, str, str]]], list[str]] = defaultdict(list)
    for name, node in g.nodes.items():
        out, into = g.get_edges(src=name), g.get_edges(dst=name)
        if any(e.label == RT for e in out + into):
            continue
        links = frozenset([(e.dst, e.label, ">") for e in out if g.nodes[e.dst].type != node.type]
                          + [(e.src, e.label, "<") for e in into if g.nodes[e.src].type != node.type])
        by_sig[(node.type, links)].append(name)
    return [members for members in by_sig.values() if len(members) > 1]


# ---------------------------------------------------------------- picture ---

DPI = 100
MAX_SIZE = (19.2, 10.8)
"""The largest picture, in inches at :data:`DPI`: 1920 x 1080 pixels, whatever the graph."""
_PITCH = (1.0, 1.3)  # a column's width, in inches: the least (names still legible), the most
_ATTR_PITCH = 1.45  # the least with attributes in the boxes
_BOX_H, _LINE, _GAP = 0.40, 0.115, 0.55  # a box's name and type, one attribute line, between rows
_MARGIN, _TOP, _CAPTION_LINE = 0.3, 0.45, 0.16
_ATTR_LINES = 6
_PLAIN_ATTRS = 4  # a family with at most this many attributes per node is drawn as one box first
_NAME_CHAR, _MONO_CHAR = 0.068, 0.049  # a character's width at 8 pt bold, at 5.8 pt monospace


@dataclass
class Unit:
    """One box of the picture: a node, or a family of nodes drawn as one."""

    members: list[str]
    type: str
    layer: int
    lines: list[str] = field(default_factory=list)  # attributes, or a family's members
    x: float = 0.0
    y: float = 0.0

    @property
    def height(self) -> float:
        return _BOX_H + _LINE * (len(self.lines) - (len(self.members) > 1))  # a family's line replaces the type


@dataclass
class Layout:
    """Where every box and arrow goes, in inches from the bottom left (see :func:`layout`)."""

    units: dict[str, Unit]
    edges: list[tuple[str, str, str, int, bool]]  # source unit, destination unit, label, how many, RT
    frames: list[list[str]]  # families drawn node by node, framed together
    box_width: float
    width: float
    height: float
    notes: list[str]  # what was drawn as one box, what was left out (sentences)
    caption: list[str]  # the notes and the legend, wrapped to the width


def _short(text: str, n: int) -> str:
    return text if len(text) <= n else text[:max(1, n - 1)] + "…"


def _members_text(names: list[str]) -> str:
    """``feeding_1…3`` for numbered names, else the first two and a count."""
    stems = {n.rstrip("0123456789") for n in names}
    stem = next(iter(stems))
    if len(stems) == 1 and all(n != stem for n in names):
        nums = sorted(int(n[len(stem):]) for n in names)
        return f"{stem}{nums[0]}…{nums[-1]}"
    return ", ".join(names[:2]) + (f" +{len(names) - 2}" if len(names) > 2 else "")


def _attr_lines(attrs: dict[str, Any], chars: int) -> list[str]:
    """The attributes that fit a box: short values first, in the graph's order; the rest counted."""
    tokens = [_short(t, chars) for t in attrs_text(attrs, chars)]
    empty = [v is None or isinstance(v, (str, list, tuple, dict)) and not v for v in attrs.values()]
    shown = sorted(sorted(range(len(tokens)), key=lambda i: (empty[i], len(tokens[i]) > 20, i))[:_ATTR_LINES])
    lines = [tokens[i] for i in shown]
    if len(tokens) > _ATTR_LINES:
        lines[-1] = _short(f"… {len(tokens) - _ATTR_LINES + 1} more: clarc show", chars)
    return lines


def _by_layer(units: dict[str, Unit]) -> dict[int, list[str]]:
    rows: dict[int, list[str]] = defaultdict(list)
    for key, u in units.items():
        rows[u.layer].append(key)
    return dict(sorted(rows.items()))


def layout(g: DSRGraph, attrs: bool = False, max_size: tuple[float, float] = MAX_SIZE) -> Layout:
    """Lay ``g`` out in rows within ``max_size`` inches.

    Families are drawn as one box, the biggest kind first (every item's
    options, one box per item), until each layer fits one row; then wide
    layers are staggered over several rows; what still does not fit is left
    out, the deepest layers first. The caption says which.
    """
    avail = max_size[0] - 2 * _MARGIN
    cols = max(1, int(avail / (_ATTR_PITCH if attrs else _PITCH[0])))
    room = max_size[1] - _TOP - 2 * _MARGIN - 3 * _CAPTION_LINE
    layer_of = layers(g)
    fams = families(g)
    kinds: dict[tuple[str, frozenset[tuple[str, str]]], list[list[str]]] = defaultdict(list)
    for members in fams:
        first = members[0]
        sig = frozenset((e.label, ">") for e in g.get_edges(src=first)) | \
            frozenset((e.label, "<") for e in g.get_edges(dst=first))
        kinds[(g.nodes[first].type, sig)].append(members)
    pending = sorted(kinds.values(), key=lambda fs: -sum(map(len, fs)))
    collapsed: list[list[str]] = []
    chars = int((avail / cols - 0.22) / _MONO_CHAR)
    family_chars = int((avail / cols - 0.26) / 0.045)  # the members' names, at 6.5 pt italic

    def build() -> dict[str, Unit]:
        units: dict[str, Unit] = {}
        grouped = {n: members for members in collapsed for n in members}
        for name, node in g.nodes.items():
            members = grouped.get(name, [name])
            if len(members) == 1:
                units[name] = Unit(members, node.type, layer_of[name], _attr_lines(node.attrs, chars) if attrs else [])
            elif name == members[0]:
                units[name] = Unit(members, node.type, min(layer_of[m] for m in members),
                                   [_short(_members_text(members), family_chars)])  # shown under the type
        return units

    def wide(units: dict[str, Unit]) -> set[int]:
        return {layer for layer, keys in _by_layer(units).items() if len(keys) > cols}

    def tall(units: dict[str, Unit]) -> bool:
        return sum(math.ceil(len(r) / cols) * (max(units[u].height for u in r) + _GAP)
                   for r in _by_layer(units).values()) > room

    def plain(kind: list[list[str]]) -> bool:  # tokens, options, steps: few attributes each
        return sum(len(g.nodes[m].attrs) for f in kind for m in f) <= _PLAIN_ATTRS * sum(map(len, kind))

    # Plain families in rows too wide first; then, if staggering the rows makes the picture too
    # tall, any family in a wide row (an MMSE's 19 open items stay visible while they fit).
    units = build()
    for allowed in (plain, lambda kind: tall(units)):
        while rows_over := wide(units):
            kind = next((k for k in pending if allowed(k) and any(layer_of[m] in rows_over for f in k for m in f)),
                        None)
            if kind is None:
                break
            pending.remove(kind)
            collapsed.extend(kind)
            units = build()
    left_out = _elide(units, cols, room)
    rows = _by_layer(units).values()
    widest = max((min(len(r), cols) for r in rows), default=1)
    pitch = min(_PITCH[1], avail / widest) if not attrs else max(_ATTR_PITCH, min(1.7, avail / widest))
    used = sum(math.ceil(len(r) / cols) * (max(units[u].height for u in r) + _GAP) for r in rows)
    return _place(g, units, collapsed, left_out, fams, cols, pitch, max(0.0, room - used), max_size, attrs)


def _elide(units: dict[str, Unit], cols: int, room: float) -> list[str]:
    """Drop the boxes that do not fit ``room`` inches of rows (wide layers staggered); their nodes."""
    left: list[str] = []
    for keys in _by_layer(units).values():
        pitch = max(units[u].height for u in keys) + _GAP
        keep = min(len(keys), max(0, int(room // pitch)) * cols)
        for key in keys[keep:]:
            left.extend(units.pop(key).members)
        room -= math.ceil(keep / cols) * pitch if keep else room
    return left


def _place(g: DSRGraph, units: dict[str, Unit], collapsed: list[list[str]], left_out: list[str],
           fams: list[list[str]], cols: int, pitch: float, spare: float, max_size: tuple[float, float],
           attrs: bool) -> Layout:
    """Rows top-down; in each, boxes under the mean of their neighbours above, kept apart.

    The height to ``spare`` goes above the rows whose arrows come from far aside (steeper, easier
    to follow), at most 2.5 inches each.
    """
    unit_of = {m: key for key, u in units.items() for m in u.members}
    links: dict[str, set[str]] = defaultdict(set)
    counts: Counter[tuple[str, str, str, bool]] = Counter()
    edge_attrs: dict[tuple[str, str, str, bool], str] = {}  # with attrs: a single edge's attributes
    for e in g.edges.values():
        a, b = unit_of.get(e.src), unit_of.get(e.dst)
        if a is None or b is None or a == b:
            continue
        links[a].add(b)
        links[b].add(a)
        key = (a, b, _rt_label(e.attrs) if e.label == RT else e.label, e.label == RT)
        counts[key] += 1
        if attrs and e.label != RT and e.attrs:
            edge_attrs[key] = "\n".join(_attr_lines(e.attrs, 24)[:2])
    lo_x, hi_x = pitch / 2, pitch / 2 + (cols - 1) * pitch
    placed: set[str] = set()
    rows: list[tuple[int, float, float]] = []  # per layer: sub-rows, box height, widest reach from above
    row_of: dict[str, tuple[int, int]] = {}
    rank = {m: i for i, m in enumerate(g.nodes)}
    for keys in _by_layer(units).values():
        k = math.ceil(len(keys) / cols)
        step = min(pitch / k, (hi_x - lo_x) / max(1, len(keys) - 1))  # staggered rows: interleaved
        h = max(units[u].height for u in keys)
        want = {}
        for key in keys:
            up = [units[o].x for o in links[key] if o in placed]
            want[key] = sum(up) / len(up) if up else None
        keys.sort(key=lambda u: (want[u] is None, want[u] or 0.0, rank[units[u].members[0]]))  # ties: the graph's order
        xs: list[float] = []
        for key in keys:
            w = want[key]
            xs.append(max(w if w is not None else -math.inf, xs[-1] + step) if xs else (w if w is not None else lo_x))
        excess = xs[-1] - xs[0] - (hi_x - lo_x)
        if excess > 1e-9:  # wider than the page: close the gaps beyond the least, in proportion
            gaps = [b - a - step for a, b in zip(xs, xs[1:])]
            keep = max(0.0, 1 - excess / sum(gaps)) if sum(gaps) > 0 else 0.0
            xs = [xs[0] + i * step + sum(gaps[:i]) * keep for i in range(len(xs))]
        anchored = [w - x for u, x in zip(keys, xs) if (w := want[u]) is not None]
        shift = sum(anchored) / len(anchored) if anchored else (lo_x + hi_x - xs[0] - xs[-1]) / 2
        shift = min(max(shift, lo_x - xs[0]), hi_x - xs[-1]) if xs[-1] - xs[0] <= hi_x - lo_x else lo_x - xs[0]
        for i, (key, x) in enumerate(zip(keys, xs)):
            units[key].x = x + shift
            row_of[key] = (len(rows), i % k)
        reach = max((abs(units[key].x - units[o].x) for key in keys for o in links[key] if o in placed),
                    default=0.0)
        placed.update(keys)
        rows.append((k, h, reach))
    box = pitch - 0.16
    xs = [u.x for u in units.values()] or [lo_x]
    lo, hi = min(xs) - box / 2 - _MARGIN, max(xs) + box / 2 + _MARGIN
    width = min(max_size[0], max(6.0, hi - lo))
    notes = _notes(g, units, collapsed, left_out)
    chars = max(40, int((width - 2 * _MARGIN) / 0.056))  # at 7.5 pt
    caption = [line for t in notes + [_LEGEND] for line in textwrap.wrap(t, chars)]
    free = max_size[1] - _TOP - 2 * _MARGIN - _CAPTION_LINE * len(caption) - sum(k * (h + _GAP) for k, h, _ in rows)
    spare = max(0.0, min(spare, free + _GAP))  # a caption longer than planned takes its lines from the gaps
    total = sum(r[2] for r in rows[1:])
    tops, depth = [], _TOP
    for i, (k, h, reach) in enumerate(rows):
        if i:
            depth += min(2.5, spare * reach / total) if total else min(0.6, spare / len(rows))
        tops.append(depth)
        depth += k * (h + _GAP)
    for key, (i, j) in row_of.items():
        units[key].y = tops[i] + j * (rows[i][1] + _GAP) + rows[i][1] / 2
    height = min(max_size[1], depth - _GAP + 2 * _MARGIN + _CAPTION_LINE * len(caption))
    for u in units.values():  # to figure inches, from the bottom left
        u.x, u.y = u.x - lo + (width - (hi - lo)) / 2, height - _MARGIN / 2 - u.y
    frames = [[unit_of[m] for m in f] for f in fams
              if all(m in unit_of and len(units[unit_of[m]].members) == 1 for m in f)]
    edges = [(a, b, label if n > 1 or key not in edge_attrs else f"{label}\n{edge_attrs[key]}", n, rt)
             for key, n in counts.items() for a, b, label, rt in [key]]
    return Layout(units, edges, frames, box, width, height, notes, caption)


def _rt_label(attrs: dict[str, Any]) -> str:
    label = f"RT {value_text(attrs.get('translation', [0, 0, 0]))}"
    rotation = np.ravel(np.asarray(attrs.get("rotation", [0.0]), dtype=float))
    if np.isfinite(rotation).all() and np.any(np.abs(rotation) > 5e-4):
        label += f"\nrot {value_text(rotation)}"
    return label


_LEGEND = (f"Dashed grey: RT edges (translation in m); solid: symbolic edges; numbers to {DIGITS} significant "
           "digits; clarc show lists every attribute.")


def _notes(g: DSRGraph, units: dict[str, Unit], collapsed: list[list[str]], left_out: list[str]) -> list[str]:
    drawn = sum(len(u.members) for u in units.values())
    text = [f"{drawn} of {len(g.nodes)} nodes drawn ({len(g.edges)} edges in the graph)."]
    kinds: dict[str, list[int]] = defaultdict(list)
    for members in collapsed:
        if members[0] in units:
            kinds[g.nodes[members[0]].type].append(len(members))
    if kinds:
        text.append("Drawn as one box per family (nodes of one type hanging from the same nodes): " + ", ".join(
            f"{t} ×{sum(n)}" + (f" in {len(n)} boxes" if len(n) > 1 else "") for t, n in kinds.items()) + ".")
    if left_out:
        by_type = Counter(g.nodes[n].type for n in left_out)
        text.append(f"Left out, too many to read at this size: {len(left_out)} nodes ("
                    + ", ".join(f"{t} ×{n}" for t, n in by_type.most_common()) + ") and their edges; "
                    "narrow the picture with --only TYPE,LABEL.")
    return text


def draw(g: DSRGraph, path: str | Path, title: str = "", attrs: bool = False) -> Layout | None:
    """Write a picture of the graph; the format follows the file suffix.

    The file is written whole or not at all (a temporary file, then a
    rename; a link's target, or straight into a device or a FIFO: see
    :func:`clarc.dsr.files.write_whole`). Returns the picture's layout (its
    size, what it grouped or left out); None for DOT, which Graphviz lays out.

    Raises:
        ValueError: an unsupported suffix.
        OSError: the file cannot be written (its ``strerror`` says why).
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in (".dot", ".gv"):
        dot = to_dot(g, attrs).encode("utf-8")
        write_whole(p, lambda f: f.write(dot))
        return None
    if suffix not in (".png", ".svg", ".pdf"):
        raise ValueError(f"cannot draw to {p.name!r}: use .png, .svg, .pdf or .dot")
    import matplotlib
    matplotlib.use("Agg")  # files only; never needs a display
    import matplotlib.pyplot as plt

    lay = layout(g, attrs)
    fig = plt.figure(figsize=(lay.width, lay.height), dpi=DPI)
    try:
        ax = fig.add_axes((0, 0, 1, 1))
        ax.set_xlim(0, lay.width)
        ax.set_ylim(0, lay.height)
        ax.set_axis_off()
        _paint(ax, lay)
        if title:
            ax.text(lay.width / 2, lay.height - _MARGIN / 2, title, ha="center", va="top", fontsize=10)
        if not lay.units:
            ax.text(lay.width / 2, lay.height / 2, "(nothing to draw)", ha="center", va="center")
        ax.text(_MARGIN, _MARGIN / 2, "\n".join(lay.caption), ha="left", va="bottom", fontsize=7.5,
                color="#444444", linespacing=1.3)
        write_whole(p, lambda f: fig.savefig(f, format=suffix[1:], dpi=DPI))
    finally:
        plt.close(fig)
    return lay


def _clear(u: Unit, box: float, dx: float, dy: float) -> float:
    """How far along (dx, dy) from the box's centre the line leaves the box (a fraction of it)."""
    return min(box / 2 / abs(dx) if dx else math.inf, u.height / 2 / abs(dy) if dy else math.inf, 1.0)


def _paint(ax: Any, lay: Layout) -> None:
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    w = lay.box_width
    round_ = "round,pad=0,rounding_size=0.06"
    for members in lay.frames:  # a family drawn node by node: framed, when it sits in one row
        us = [lay.units[k] for k in members]
        x0, x1, h = min(u.x for u in us) - w / 2 - 0.06, max(u.x for u in us) + w / 2 + 0.06, us[0].height
        others = [k for k, u in lay.units.items() if k not in members and abs(u.y - us[0].y) < 1e-6
                  and x0 < u.x < x1]
        if len({round(u.y, 3) for u in us}) == 1 and not others:
            ax.add_patch(FancyBboxPatch((x0, us[0].y - h / 2 - 0.06), x1 - x0, h + 0.12, zorder=1, fc="#f2f2f2",
                                        boxstyle="round,pad=0,rounding_size=0.08", ec="#999999", lw=0.6, ls="--"))
            ax.text(x0 + 0.05, us[0].y + h / 2 + 0.1, f"{us[0].type} ×{len(us)}", fontsize=6, color="#666666",
                    ha="left", va="center", zorder=1)
    boxes = {}
    for key, u in lay.units.items():
        h, many = u.height, len(u.members) > 1
        for off in ((0.07, 0.035) if many else ()):  # a stack of cards: several nodes
            ax.add_patch(FancyBboxPatch((u.x - w / 2 + off, u.y - h / 2 - off), w, h, boxstyle=round_,
                                        fc=colour_of(u.type), ec="#555555", lw=0.6, zorder=2))
        boxes[key] = FancyBboxPatch((u.x - w / 2, u.y - h / 2), w, h, boxstyle=round_, fc=colour_of(u.type),
                                    ec="#333333", lw=0.8, zorder=3)
        ax.add_patch(boxes[key])
        top = u.y + h / 2
        name = f"{u.type} ×{len(u.members)}" if many else u.members[0]
        size = max(6.0, min(8.0, 8.0 * (w - 0.1) / (_NAME_CHAR * len(name))))  # long names: smaller, then cut
        name = _short(name, int((w - 0.1) / (_NAME_CHAR * size / 8)))
        ax.text(u.x, top - 0.12, name, ha="center", va="center", fontsize=size, weight="bold", zorder=4)
        ax.text(u.x, top - 0.27, u.lines[0] if many else u.type, ha="center", va="center", fontsize=6.5,
                color="#222222", style="italic", zorder=4)
        for i, line in enumerate(u.lines[1:] if many else u.lines):
            ax.text(u.x, top - _BOX_H - 0.02 - i * _LINE, line, ha="center", va="center", fontsize=5.8,
                    family="monospace", zorder=4)
    pairs = Counter(frozenset(e[:2]) for e in lay.edges)
    seen: Counter[frozenset[str]] = Counter()
    fan_out = Counter((a, lab) for a, _, lab, _, rt in lay.edges if not rt)
    fan_in = Counter((b, lab) for _, b, lab, _, rt in lay.edges if not rt)
    said: set[tuple[str, str, str]] = set()
    for a, b, label, n, rt in sorted(lay.edges, key=lambda e: not e[4]):
        ua, ub = lay.units[a], lay.units[b]
        pair = frozenset((a, b))
        rad = 0.0 if pairs[pair] == 1 else 0.25 * (seen[pair] - (pairs[pair] - 1) / 2) * (1 if a < b else -1)
        seen[pair] += 1
        if abs(ua.y - ub.y) < 1e-6 and rad == 0.0:  # in one row: arched over the boxes between
            rad = (-0.6 if abs(ub.x - ua.x) < 1.5 * w else -0.3) * (1 if ub.x > ua.x else -1)
        ax.add_patch(FancyArrowPatch((ua.x, ua.y), (ub.x, ub.y), patchA=boxes[a], patchB=boxes[b],
                                     arrowstyle="-|>", mutation_scale=9, connectionstyle=f"arc3,rad={rad}",
                                     color="#888888" if rt else "#333333", lw=0.8 if rt else 1.0,
                                     linestyle="--" if rt else "-", zorder=2))
        style: dict[str, Any] = dict(fontsize=6.5, ha="center", va="center", zorder=5, linespacing=1.1,
                                     color="#555555" if rt else "#111111", style="italic" if rt else "normal",
                                     bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.85))
        if not rt and fan_out[(a, label)] >= 3:  # a fan of arrows: one label, by their source
            if ("out", a, label) not in said:
                said.add(("out", a, label))
                below = ub.y < ua.y
                ax.text(ua.x, ua.y + (-1 if below else 1) * (ua.height / 2 + 0.12),
                        f"{label} ×{sum(m for s, _, lab, m, _ in lay.edges if s == a and lab == label)}", **style)
            continue
        if not rt and fan_in[(b, label)] >= 3:  # ... or by their destination
            if ("in", b, label) not in said:
                said.add(("in", b, label))
                below = ua.y < ub.y
                ax.text(ub.x, ub.y + (-1 if below else 1) * (ub.height / 2 + 0.12),
                        f"{label} ×{sum(m for _, d, lab, m, _ in lay.edges if d == b and lab == label)}", **style)
            continue
        dx, dy = ub.x - ua.x, ub.y - ua.y
        t0, t1 = _clear(ua, w, dx, dy), 1 - _clear(ub, w, dx, dy)
        t = t0 + (t1 - t0) * (0.7 if rt else 0.45) if t1 > t0 else 0.5  # along what shows; RT's by the child
        cx, cy = (ua.x + ub.x) / 2 + rad * dy, (ua.y + ub.y) / 2 - rad * dx
        px = (1 - t) ** 2 * ua.x + 2 * (1 - t) * t * cx + t ** 2 * ub.x
        py = (1 - t) ** 2 * ua.y + 2 * (1 - t) * t * cy + t ** 2 * ub.y
        text = label.replace("RT ", "RT\n", 1) if rt else label + (f" ×{n}" if n > 1 else "")  # RT: narrow
        ax.text(px, py, text, **style)
