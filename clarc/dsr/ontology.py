"""The ontology: which node types, edge labels and attributes the DSR accepts.

Read from ``rules/ontology.yaml``::

    ontology: 1
    types:
      robot:  {attrs: {battery: float}}
      status: {}
      plan_action: {open: true}          # any attribute allowed
    labels:
      is:     {between: [[robot, status]]}
      is_in:  {between: [[test, test_part]], attrs: {text: str}}
    exclusive:
      - {name: speaking, labels: [is, is_not, finish], between: [robot, status]}

Attribute types are those of :data:`clarc.dsr.values.TYPE_NAMES`. A type or
label without ``open: true`` accepts only the attributes it declares. ``RT``
is built in (its attributes are the transform's); declaring it only adds a
``between`` constraint. An exclusive group allows at most one of its labels
between the same two nodes at any time.
"""

from __future__ import annotations

import difflib
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from clarc.dsr import values
from clarc.dsr.errors import OntologyError, OntologyFileError, excerpt
from clarc.dsr.geometry import RT, RT_ATTRS
from clarc.dsr.source import Mark, PosDict, PosList, key_mark_of, load_yaml, mark_of

WILDCARD = "*"


@dataclass(frozen=True)
class TypeSpec:
    """A node type: its declared attributes (name -> type name)."""

    name: str
    attrs: dict[str, str] = field(default_factory=dict)
    open: bool = False
    description: str = ""
    mark: Mark | None = None


@dataclass(frozen=True)
class LabelSpec:
    """An edge label: allowed (src type, dst type) pairs and attributes."""

    name: str
    between: tuple[tuple[str, str], ...] = ()  # empty: any endpoints
    attrs: dict[str, str] = field(default_factory=dict)
    open: bool = False
    description: str = ""
    mark: Mark | None = None

    def allows(self, src_type: str, dst_type: str) -> bool:
        if not self.between:
            return True
        return any(s in (WILDCARD, src_type) and d in (WILDCARD, dst_type)
                   for s, d in self.between)


@dataclass(frozen=True)
class ExclusiveGroup:
    """Labels of which at most one may hold between the same two nodes."""

    name: str
    labels: frozenset[str]
    between: tuple[str, str] | None = None
    mark: Mark | None = None

    def applies(self, src_type: str, dst_type: str) -> bool:
        if self.between is None:
            return True
        s, d = self.between
        return s in (WILDCARD, src_type) and d in (WILDCARD, dst_type)

    def __str__(self) -> str:
        return "|".join(sorted(self.labels))


def did_you_mean(word: str, choices: Any) -> str:
    """``" (did you mean 'x'?)"`` for the closest choice, or ``""``."""
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


class Ontology:
    """Node types, labels, attribute types and exclusive groups."""

    def __init__(self, types: dict[str, TypeSpec], labels: dict[str, LabelSpec],
                 exclusive: list[ExclusiveGroup], source: str = "<ontology>") -> None:
        self.types = types
        self.labels = labels
        self.exclusive = exclusive
        self.source = source
        self._groups_by_label: dict[str, list[ExclusiveGroup]] = {}
        for g in exclusive:
            for label in g.labels:
                self._groups_by_label.setdefault(label, []).append(g)

    # ------------------------------------------------------------ checks --

    def check_node(self, name: str, type_: str, attrs: dict[str, Any], agent: str = "") -> None:
        """Raise :class:`OntologyError` unless the node is allowed."""
        spec = self.types.get(type_)
        if spec is None:
            raise OntologyError(
                f"unknown node type {type_!r}{did_you_mean(type_, self.types)}; "
                f"declare it under 'types:' in {self.source}",
                element=f"node {name!r}", rule="ontology-type", agent=agent)
        self._check_attrs(f"node {name!r}", spec.attrs, spec.open, attrs, agent)

    def check_edge(self, src: str, src_type: str, dst: str, dst_type: str, label: str,
                   attrs: dict[str, Any], agent: str = "") -> None:
        """Raise :class:`OntologyError` unless the edge is allowed."""
        element = f"edge {src} -{label}-> {dst}"
        spec = self.labels.get(label)
        if spec is None:
            if label == RT:
                return
            raise OntologyError(
                f"unknown edge label {label!r}{did_you_mean(label, self.labels)}; "
                f"declare it under 'labels:' in {self.source}",
                element=element, rule="ontology-label", agent=agent)
        if not spec.allows(src_type, dst_type):
            allowed = ", ".join(f"{s} -> {d}" for s, d in spec.between)
            raise OntologyError(
                f"label {label!r} cannot go from a {src_type!r} to a {dst_type!r} "
                f"(allowed: {allowed})", element=element, rule="ontology-endpoints", agent=agent)
        if label != RT:
            self._check_attrs(element, spec.attrs, spec.open, attrs, agent)

    def _check_attrs(self, element: str, declared: dict[str, str], open_: bool,
                     attrs: dict[str, Any], agent: str) -> None:
        for key, value in attrs.items():
            type_name = declared.get(key)
            if type_name is None:
                if open_:
                    continue
                known = ", ".join(sorted(declared)) or "none"
                raise OntologyError(
                    f"unknown attribute {key!r}{did_you_mean(key, declared)} (declared: {known}); "
                    f"add it to the ontology ({self.source}) or fix the name",
                    element=element, rule="ontology-attribute", agent=agent)
            if not values.conforms(value, type_name):
                raise OntologyError(
                    f"attribute {key!r} must be {type_name}, got {values.describe(value)} "
                    f"{excerpt(value)}", element=element, rule="ontology-attribute-type", agent=agent)

    def groups_of(self, label: str) -> list[ExclusiveGroup]:
        """The exclusive groups ``label`` belongs to."""
        return self._groups_by_label.get(label, [])

    # ------------------------------------------------------------ loading --

    @classmethod
    def load(cls, path: str | Path) -> "Ontology":
        """Read an ontology file.

        Raises:
            OntologyFileError: the file is malformed (with file:line:col).
        """
        data = load_yaml(path)
        return cls.from_data(data, str(path))

    @classmethod
    def from_data(cls, data: Any, source: str = "<ontology>") -> "Ontology":
        return _Reader(source).read(data)


class _Reader:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, mark: Mark | None, message: str, hint: str = "") -> OntologyFileError:
        return OntologyFileError(message, file=self.source, line=mark.line if mark else 0,
                                 column=mark.column if mark else 0, hint=hint)

    def mapping(self, value: Any, mark: Mark | None, what: str) -> dict[str, Any]:
        if value is None:
            return {}
        if not isinstance(value, dict):
            raise self.fail(mark, f"{what} must be a mapping")
        return value

    def keys(self, data: dict[str, Any], allowed: set[str], what: str) -> None:
        for key in data:
            if key not in allowed:
                raise self.fail(key_mark_of(data, key, None),
                                f"unknown key {key!r} in {what}{did_you_mean(str(key), allowed)}",
                                hint="allowed: " + ", ".join(sorted(allowed)))

    def attrs(self, spec: dict[str, Any], what: str) -> dict[str, str]:
        raw = self.mapping(spec.get("attrs"), _m(spec, "attrs"), f"attrs of {what}")
        out = {}
        for key, type_name in raw.items():
            if not isinstance(type_name, str) or type_name not in values.TYPE_NAMES:
                raise self.fail(_m(raw, key), f"attribute {excerpt(key)} of {what} has unknown type "
                                f"{excerpt(type_name)}", hint="use one of " + ", ".join(values.TYPE_NAMES))
            out[str(key)] = type_name
        return out

    def read(self, data: Any) -> Ontology:
        root_mark = getattr(data, "mark", None)
        if not isinstance(data, dict):
            raise self.fail(root_mark, "an ontology file is a mapping with 'ontology: 1', "
                            "'types', 'labels' and 'exclusive'")
        self.keys(data, {"ontology", "types", "labels", "exclusive", "description"}, "the ontology")
        if data.get("ontology") != 1:
            raise self.fail(_m(data, "ontology") or root_mark,
                            "missing or unsupported version: write 'ontology: 1' at the top")
        types: dict[str, TypeSpec] = {}
        for name, spec in self.mapping(data.get("types"), _m(data, "types"), "types").items():
            spec = self.mapping(spec, _m(data["types"], name), f"type {name!r}")
            self.keys(spec, {"attrs", "open", "description"}, f"type {name!r}")
            types[str(name)] = TypeSpec(str(name), self.attrs(spec, f"type {name!r}"),
                                        bool(spec.get("open", False)),
                                        str(spec.get("description", "")), _m(data["types"], name))
        labels: dict[str, LabelSpec] = {}
        for name, spec in self.mapping(data.get("labels"), _m(data, "labels"), "labels").items():
            spec = self.mapping(spec, _m(data["labels"], name), f"label {name!r}")
            self.keys(spec, {"between", "attrs", "open", "description"}, f"label {name!r}")
            between = self.pairs(spec.get("between"), _m(spec, "between"), name, types)
            attrs = self.attrs(spec, f"label {name!r}")
            if name == RT and attrs:
                raise self.fail(_m(spec, "attrs"), "RT's attributes are built in "
                                f"({', '.join(RT_ATTRS)}); remove 'attrs'")
            labels[str(name)] = LabelSpec(str(name), between, attrs, bool(spec.get("open", False)),
                                          str(spec.get("description", "")), _m(data["labels"], name))
        groups = []
        raw_groups = data.get("exclusive") or []
        if not isinstance(raw_groups, list):
            raise self.fail(_m(data, "exclusive"), "'exclusive' must be a list of groups")
        for i, g in enumerate(raw_groups):
            gm = raw_groups.mark_of(i) if isinstance(raw_groups, PosList) else None
            g = self.mapping(g, gm, "an exclusive group")
            self.keys(g, {"name", "labels", "between"}, "an exclusive group")
            glabels = g.get("labels")
            if not isinstance(glabels, list) or len(glabels) < 2:
                raise self.fail(gm, "an exclusive group needs 'labels' with at least two labels")
            for j, label in enumerate(glabels):
                if not isinstance(label, str) or label not in labels:
                    raise self.fail(mark_of(glabels, j, gm),  # type: ignore[arg-type]
                                    f"exclusive group uses undeclared label {excerpt(label)}"
                                    f"{did_you_mean(str(label), labels)}")
            raw_between = g.get("between")
            pair = None
            if raw_between is not None:
                pairs = self.pairs([raw_between], _m(g, "between"), "exclusive group", types)
                pair = pairs[0]
            groups.append(ExclusiveGroup(str(g.get("name", "|".join(glabels))),
                                         frozenset(glabels), pair, gm))
        return Ontology(types, labels, groups, self.source)

    def pairs(self, raw: Any, mark: Mark | None, what: str,
              types: dict[str, TypeSpec]) -> tuple[tuple[str, str], ...]:
        if raw is None:
            return ()
        if not isinstance(raw, list):
            raise self.fail(mark, f"'between' of {what} must be a list of [src_type, dst_type]")
        out = []
        for i, pair in enumerate(raw):
            pm = mark_of(raw, i, mark) if mark else None  # type: ignore[arg-type]
            if not (isinstance(pair, list) and len(pair) == 2):
                raise self.fail(pm, f"'between' of {what}: each entry is [src_type, dst_type]")
            for k, t in enumerate(pair):
                if not isinstance(t, str):  # [[robot], status]: a list is no type name
                    raise self.fail(mark_of(pair, k, pm) if pm else None,  # type: ignore[arg-type]
                                    f"'between' of {what}: a type name is a string, not "
                                    f"{excerpt(t)}", hint="write each entry as [src_type, dst_type]")
                if t != WILDCARD and t not in types:
                    raise self.fail(pm, f"'between' of {what} names unknown type {excerpt(t)}"
                                    f"{did_you_mean(str(t), types)}")
            out.append((str(pair[0]), str(pair[1])))
        return tuple(out)


def _m(container: Any, key: Any) -> Mark | None:
    if isinstance(container, (PosDict, PosList)):
        return container.mark_of(key)
    return None


def project_table(start: str | Path) -> tuple[Path, dict[str, Any]] | None:
    """The nearest ``pyproject.toml`` with a ``[tool.clarc]`` table, walking up
    from ``start`` (as ruff finds its configuration): its path and the table."""
    here = Path(start).resolve()
    if here.is_file():
        here = here.parent
    for folder in (here, *here.parents):
        candidate = folder / "pyproject.toml"
        if not candidate.is_file():
            continue
        try:
            config = tomllib.loads(candidate.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
            continue
        table = config.get("tool", {}).get("clarc")
        if isinstance(table, dict):
            return candidate, table
    return None


def find_ontology(start: str | Path) -> Path | None:
    """The ontology configured for a file: the ``ontology`` path of the
    :func:`project_table` above it (resolved against its folder), or ``None``."""
    found = project_table(start)
    if found is None:
        return None
    onto = found[1].get("ontology")
    return (found[0].parent / onto) if isinstance(onto, str) and onto else None
