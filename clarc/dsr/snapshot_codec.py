"""The snapshot format: a whole DSR as a YAML (or JSON) document, and back.

::

    dsr: 1
    nodes:
      world:  {type: world}
      robot:  {type: robot, attrs: {battery: 0.8}}
    edges:
      - world -RT-> robot {translation: [0, 0, 0], rotation: [0, 0, 0]}
      - robot -is_not-> speaking

A codec with no graph in it: writing reads a graph's contents through the
:class:`~clarc.dsr.view.Contents` protocol; reading turns snapshot data into
the edit ops that build the graph (:func:`decode`), and whoever wants the
graph applies them (``DSRGraph.from_snapshot``, :mod:`clarc.dsr.snapshot`).

Output is deterministic (nodes and edges in the graph's insertion order,
attributes in their order) and loading what was saved gives an equal graph.
Malformed input raises :class:`SnapshotError` with file:line:col, and so does
an element the DSR rejects when the ops are applied (:meth:`Decoded.rejected`
places it at the element's line).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from clarc.dsr import values
from clarc.dsr.changes import InsertNode, Op, SetEdge
from clarc.dsr.elements import format_edge, format_flow, format_key, split_element, yaml_safe
from clarc.dsr.errors import DSRError, SnapshotError, YAMLSourceError, excerpt
from clarc.dsr.files import write_whole
from clarc.dsr.source import Mark, TaggedArray, key_mark_of, load_yaml, load_yaml_text, mark_of
from clarc.dsr.view import Contents

VERSION = 1


def to_snapshot(g: Contents) -> dict[str, Any]:
    """A graph's contents as snapshot data (values kept as they are, arrays included)."""
    nodes: dict[str, Any] = {}
    for n in g.nodes.values():
        entry: dict[str, Any] = {"type": n.type}
        if n.attrs:
            entry["attrs"] = dict(n.attrs)
        nodes[n.name] = entry
    edges = [format_edge(e.src, e.label, e.dst, dict(e.attrs)) for e in g.edges.values()]
    return {"dsr": VERSION, "nodes": nodes, "edges": edges}


def dumps_yaml(g: Contents) -> str:
    """The snapshot as YAML text in the format of DESIGN.md."""
    lines = [f"dsr: {VERSION}", "nodes:" if g.nodes else "nodes: {}"]
    for n in g.nodes.values():
        entry: dict[str, Any] = {"type": n.type}
        if n.attrs:
            entry["attrs"] = dict(n.attrs)
        lines.append(f"  {format_key(n.name)}: {_flow_entry(entry)}")
    lines.append("edges:" if g.edges else "edges: []")
    for e in g.edges.values():
        text = format_edge(e.src, e.label, e.dst, dict(e.attrs))
        lines.append(f"  - {_quote(text) if e.attrs else text}")
    return "\n".join(lines) + "\n"


def _quote(text: str) -> str:
    # Single quotes: the attributes' double quotes need no escaping inside.
    return "'" + text.replace("'", "''") + "'"


def _flow_entry(entry: dict[str, Any]) -> str:
    parts = [f"type: {format_key(entry['type'])}"]
    if "attrs" in entry:
        parts.append(f"attrs: {format_flow(entry['attrs'])}")
    return "{" + ", ".join(parts) + "}"


def dumps_json(g: Contents) -> str:
    data = to_snapshot(g)
    for entry in data["nodes"].values():
        if "attrs" in entry:
            entry["attrs"] = {k: values.to_plain(v) for k, v in entry["attrs"].items()}
    return yaml_safe(json.dumps(data, indent=2, ensure_ascii=False)) + "\n"


def save_snapshot(g: Contents, path: str | Path) -> None:
    """Write a snapshot, whole or not at all; ``.json`` files get JSON, anything else YAML."""
    p = Path(path)
    text = dumps_json(g) if p.suffix.lower() == ".json" else dumps_yaml(g)
    data = text.encode("utf-8")
    write_whole(p, lambda f: f.write(data))


def load_data(path: str | Path) -> Any:
    """The snapshot data of a file (YAML or JSON), positions kept for errors.

    Raises:
        SnapshotError: unreadable file, or malformed YAML/JSON.
    """
    try:
        return load_yaml(path)
    except YAMLSourceError as e:
        raise SnapshotError(e.message, file=e.file, line=e.line, column=e.column,
                            hint=e.hint) from e


def loads_data(text: str, source: str = "<snapshot>") -> Any:
    """The snapshot data of a text (YAML or JSON), as :func:`load_data`."""
    try:
        return load_yaml_text(text, source)
    except YAMLSourceError as e:
        raise SnapshotError(e.message, file=e.file, line=e.line, column=e.column,
                            hint=e.hint) from e


_ARRAY_KINDS = "biuf"  # bool, int, unsigned, float: the arrays the DSR accepts


def array_dtype_problem(spec: Any) -> str | None:
    """Why the dtype of an array spec (``{dtype: ..., data: [...]}``) is refused, if it is.

    Checked before numpy builds anything: ``dtype: S1000000000`` would make
    numpy allocate a gigabyte per item for a three-line file, and the DSR
    refuses such arrays anyway.
    """
    if not isinstance(spec, dict) or "dtype" not in spec:
        return None
    try:
        dtype = np.dtype(spec["dtype"])
    except (TypeError, ValueError, OverflowError):
        return f"unknown dtype {excerpt(spec['dtype'])}"
    if dtype.kind not in _ARRAY_KINDS or dtype.itemsize > 16:
        return f"dtype {excerpt(spec['dtype'])} is not allowed (bool, integer and float arrays are)"
    return None


def plain_array_problem(value: Any) -> str | None:
    """:func:`array_dtype_problem` of every ``{"__array__": spec}`` in plain data
    (a journal record, a JSON snapshot), nested ones included."""
    stack = [value]
    while stack:
        v = stack.pop()
        if isinstance(v, dict):
            if values.ARRAY_KEY in v:
                problem = array_dtype_problem(v[values.ARRAY_KEY])
                if problem:
                    return problem
            stack.extend(v.values())
        elif isinstance(v, list):
            stack.extend(v)
    return None


class _Reader:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, mark: Mark | None, message: str, hint: str = "") -> SnapshotError:
        return SnapshotError(message, file=self.source, line=mark.line if mark else 0,
                             column=mark.column if mark else 0, hint=hint)

    def value(self, v: Any, mark: Mark | None, what: str) -> Any:
        if isinstance(v, TaggedArray):
            problem = array_dtype_problem(v.content)
            if problem:
                raise self.fail(v.mark, f"{what}: {problem}", hint="write e.g. !array {dtype: float64, "
                                "data: [1, 2]}")
            try:
                return values.array_from_spec(v.content)
            except (TypeError, ValueError, OverflowError) as e:  # numpy's own, e.g. 10**30 as int64
                raise self.fail(v.mark, f"{what}: {e}") from e
        if isinstance(v, dict):
            if set(v) == {values.ARRAY_KEY} or set(v) == {"__float__"}:
                problem = plain_array_problem(v)
                if problem:
                    raise self.fail(mark, f"{what}: {problem}")
                try:
                    return values.from_plain(v)
                except (TypeError, ValueError, OverflowError) as e:
                    raise self.fail(mark, f"{what}: {e}") from e
            raise self.fail(mark, f"{what}: mappings are not attribute values",
                            hint="attribute values are strings, numbers, booleans, null, "
                                 "lists or !array")
        if isinstance(v, list):
            return [self.value(x, mark_of(v, i, mark), what) for i, x in enumerate(v)]  # type: ignore[arg-type]
        return v

    def attrs(self, raw: Any, mark: Mark | None, what: str) -> dict[str, Any]:
        if raw is None:
            return {}
        if not isinstance(raw, dict):
            raise self.fail(mark, f"attributes of {what} must be a mapping {{key: value}}")
        out = {}
        for k, v in raw.items():
            if not isinstance(k, str):
                raise self.fail(mark_of(raw, k, mark), f"attribute names of {what} must be "  # type: ignore[arg-type]
                                f"strings, got {k!r}")
            out[k] = self.value(v, mark_of(raw, k, mark), f"attribute {k!r} of {what}")  # type: ignore[arg-type]
        return out

    def read(self, data: Any) -> tuple[list[Op], dict[str, Mark | None]]:
        root = getattr(data, "mark", None) or Mark(self.source, 1, 1)
        if not isinstance(data, dict):
            raise self.fail(root, "a snapshot is a mapping with 'dsr: 1', 'nodes' and 'edges'")
        for key in data:
            if key not in ("dsr", "nodes", "edges"):
                raise self.fail(key_mark_of(data, key, root), f"unknown key {key!r} in a snapshot",
                                hint="a snapshot has only 'dsr', 'nodes' and 'edges'")
        if data.get("dsr") != VERSION:
            raise self.fail(mark_of(data, "dsr", root) if "dsr" in data else root,
                            f"missing or unsupported snapshot version {excerpt(data.get('dsr'))}",
                            hint="write 'dsr: 1' at the top")
        ops: list[Op] = []
        marks: dict[str, Mark | None] = {}
        nodes = data.get("nodes") or {}
        if not isinstance(nodes, dict):
            raise self.fail(mark_of(data, "nodes", root), "'nodes' must be a mapping name: {type: ...}")
        for name, entry in nodes.items():
            m = mark_of(nodes, name, root)
            if not isinstance(entry, dict):
                raise self.fail(m, f"node {name!r} must be a mapping like {{type: robot}}")
            for key in entry:
                if key not in ("type", "attrs"):
                    raise self.fail(key_mark_of(entry, key, m), f"unknown key {key!r} in node {name!r}",
                                    hint="a node has 'type' and optional 'attrs'")
            if "type" not in entry:
                raise self.fail(m, f"node {name!r} has no type", hint="write {type: TYPE}")
            name = str(name)
            marks[f"node {name!r}"] = m
            ops.append(InsertNode(name, str(entry["type"]),
                                  self.attrs(entry.get("attrs"), mark_of(entry, "attrs", m),
                                             f"node {name!r}")))
        edges = data.get("edges") or []
        if not isinstance(edges, list):
            raise self.fail(mark_of(data, "edges", root), "'edges' must be a list of "
                            "'SRC -LABEL-> DST {attrs}' strings")
        for i, text in enumerate(edges):
            m = mark_of(edges, i, root)
            if not isinstance(text, str):
                raise self.fail(m, "each edge is a string 'SRC -LABEL-> DST {attrs}'")
            parts = split_element(text)
            if parts is None or parts.kind != "edge" or parts.negated:
                raise self.fail(m, f"cannot read edge {excerpt(text)}",
                                hint="write 'SRC -LABEL-> DST' optionally followed by {key: value}")
            attrs: dict[str, Any] = {}
            if parts.attrs:
                amark = Mark(self.source, m.line, m.column + parts.attrs_offset) if m else None
                try:
                    raw = load_yaml_text(parts.attrs, self.source)
                except YAMLSourceError as e:
                    raise self.fail(amark, f"attributes of edge {excerpt(text)}: {e.message}",
                                    hint=e.hint) from e
                attrs = self.attrs(raw, amark, f"edge {parts.src} -{parts.label}-> {parts.dst}")
            marks[f"edge {parts.src} -{parts.label}-> {parts.dst}"] = m
            ops.append(SetEdge(parts.src, parts.dst, parts.label, attrs))
        return ops, marks


@dataclass(frozen=True)
class Decoded:
    """Snapshot data read as edit ops, with where each element was written."""

    ops: list[Op]
    """An ``InsertNode`` per node, then a ``SetEdge`` per edge, in the snapshot's order."""
    marks: dict[str, Mark | None]
    """``"node 'x'"`` / ``"edge a -l-> b"`` (a :class:`DSRError`'s element) -> its position."""
    source: str

    def rejected(self, e: DSRError) -> SnapshotError:
        """The DSR's refusal of one of the ops, at the line of the element it names."""
        mark = self.marks.get(e.element)
        return _Reader(self.source).fail(mark, e.detail + (f" [{e.rule}]" if e.rule else ""),
                                         hint=f"in {e.element}")


def decode(data: Any, source: str = "<snapshot>") -> Decoded:
    """Snapshot data (as :func:`to_snapshot` or :func:`load_data` gives) as edit ops.

    Only the structure and the values are checked here; the DSR's invariants
    and the ontology are checked when the ops are applied to a graph.

    >>> decode({"dsr": 1, "nodes": {"a": {"type": "thing"}}, "edges": []}).ops
    [InsertNode(name='a', type='thing', attrs={})]

    Raises:
        SnapshotError: bad structure or values, at file:line:col.
    """
    ops, marks = _Reader(source).read(data)
    return Decoded(ops, marks, source)
