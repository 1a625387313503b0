"""Drawing the DSR the way the CORTEX papers do.

Nodes are drawn as circles coloured by type and labelled ``name`` over
``type``; symbolic edges are solid arrows with their label; RT edges are
grey dashed arrows labelled ``RT`` with the translation. The layout is
layered: the RT tree top-down from its root, each symbolic-only node one
layer below the nodes it is linked to. Output: PNG/SVG/PDF (matplotlib) or
DOT (Graphviz text, written directly).
"""

from __future__ import annotations

from pathlib import Path

from clarc.dsr.elements import format_scalar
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


def colour_of(type_: str) -> str:
    if type_ in _COLOURS:
        return _COLOURS[type_]
    return _OTHER[sum(map(ord, type_)) % len(_OTHER)]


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


def to_dot(g: DSRGraph) -> str:
    """Graphviz DOT text of the graph."""
    def q(s: str) -> str:
        return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'

    lines = ["digraph DSR {", "  rankdir=TB;", '  node [shape=ellipse, style=filled, fontname="Helvetica"];',
             '  edge [fontname="Helvetica", fontsize=10];']
    for n in g.nodes.values():
        lines.append(f"  {q(n.name)} [label={q(n.name + chr(10) + '(' + n.type + ')')}, "
                     f"fillcolor={q(colour_of(n.type))}];")
    for e in g.edges.values():
        if e.label == RT:
            t = e.attrs.get("translation")
            label = "RT" + (f" {format_scalar(t)}" if t is not None else "")
            lines.append(f"  {q(e.src)} -> {q(e.dst)} [label={q(label)}, style=dashed, color=gray40];")
        else:
            lines.append(f"  {q(e.src)} -> {q(e.dst)} [label={q(e.label)}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def to_text(g: DSRGraph) -> str:
    """A terminal rendering: the RT tree indented, then the symbolic edges."""
    out = ["RT tree:"]
    roots = [n for n in g.nodes if g.rt_parent(n) is None and g.rt_children(n)]

    def walk(name: str, depth: int) -> None:
        node = g.nodes[name]
        edge = g.get_edge(g.rt_parent(name) or "", name, RT)
        where = f"  at {format_scalar(edge.attrs.get('translation', [0, 0, 0]))}" if edge else ""
        out.append(f"{'  ' * (depth + 1)}{name} ({node.type}){where}")
        for c in g.rt_children(name):
            walk(c, depth + 1)

    for r in roots:
        walk(r, 0)
    if not roots:
        out.append("  (no RT edges)")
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


def draw(g: DSRGraph, path: str | Path, title: str = "") -> None:
    """Write a picture of the graph; the format follows the file suffix.

    Raises:
        ValueError: an unsupported suffix.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in (".dot", ".gv"):
        p.write_text(to_dot(g), encoding="utf-8")
        return
    if suffix not in (".png", ".svg", ".pdf"):
        raise ValueError(f"cannot draw to {p.name!r}: use .png, .svg, .pdf or .dot")
    import matplotlib
    matplotlib.use("Agg")  # files only; never needs a display
    import matplotlib.pyplot as plt
    import networkx as nx

    nxg = nx.MultiDiGraph()
    layer = layers(g)
    for name, n in g.nodes.items():
        nxg.add_node(name, layer=layer[name])
    for e in g.edges.values():
        nxg.add_edge(e.src, e.dst, key=e.label)
    pos = nx.multipartite_layout(nxg, subset_key="layer", align="horizontal", scale=1.0)
    width = max(6.0, 1.9 * max((list(layer.values()).count(v) for v in set(layer.values())),
                               default=1))
    height = max(4.0, 1.7 * (max(layer.values(), default=0) + 1))
    fig, ax = plt.subplots(figsize=(width, height))
    # multipartite_layout puts layer 0 at the bottom: flip so the root is on top.
    pos = {k: (x, -y) for k, (x, y) in pos.items()}
    for e in g.edges.values():
        rt = e.label == RT
        siblings = [k for k in g.edges if {k[0], k[1]} == {e.src, e.dst}]
        rad = 0.0 if len(siblings) == 1 else 0.15 * (siblings.index(e.key) - (len(siblings) - 1) / 2)
        ax.annotate("", xy=pos[e.dst], xytext=pos[e.src],
                    arrowprops=dict(arrowstyle="-|>", color="#777777" if rt else "#333333",
                                    linestyle="--" if rt else "-", lw=1.2 if rt else 1.5,
                                    shrinkA=22, shrinkB=22, connectionstyle=f"arc3,rad={rad}"))
        (x1, y1), (x2, y2) = pos[e.src], pos[e.dst]
        # Labels sit a little before the middle, so two crossing edges keep apart.
        t = 0.42
        mx = x1 + t * (x2 - x1) - rad * (y2 - y1)
        my = y1 + t * (y2 - y1) + rad * (x2 - x1)
        label = e.label
        if rt and "translation" in e.attrs:
            label = "RT " + format_scalar(e.attrs["translation"])
        ax.text(mx, my, label, fontsize=8, ha="center", va="center",
                color="#666666" if rt else "#111111", style="italic" if rt else "normal",
                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))
    for name, n in g.nodes.items():
        x, y = pos[name]
        ax.scatter([x], [y], s=1900, c=colour_of(n.type), edgecolors="#333333", zorder=3)
        ax.text(x, y + 0.012, name, ha="center", va="bottom", fontsize=9, weight="bold", zorder=4)
        ax.text(x, y - 0.012, n.type, ha="center", va="top", fontsize=7, color="#222222", zorder=4)
    ax.set_axis_off()
    ax.margins(0.12)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(p, dpi=110)
    plt.close(fig)
