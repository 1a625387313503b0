"""The typed model of a grammar: rules, patterns and states.

A :class:`Rule` is a triplet of DSR states over one set of variables: the
``before`` state (with the ``match`` context) enables it, ``during`` is
published when its action starts and ``after`` when it ends (``on_fail`` /
``on_cancel`` instead, when it fails or is pre-empted). Every element keeps
the :class:`~clarc.dsr.source.Mark` of where it was written.

Terms in attribute positions are :class:`Const` values, :class:`Var`
references (``$text``: binds the variable, or tests it when already bound)
or :class:`Ref` (``$node.attr``: an attribute of a bound node or result).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Union

from clarc.dsr.source import Mark
from clarc.grammar.expr import Expr


@dataclass(frozen=True, slots=True)
class Const:
    value: Any

    def __str__(self) -> str:
        return repr(self.value)


@dataclass(frozen=True, slots=True)
class Var:
    name: str

    def __str__(self) -> str:
        return f"${self.name}"


@dataclass(frozen=True, slots=True)
class Ref:
    var: str
    attr: str

    def __str__(self) -> str:
        return f"${self.var}.{self.attr}"


Term = Union[Const, Var, Ref]


def term_vars(term: Term) -> set[str]:
    if isinstance(term, Var):
        return {term.name}
    if isinstance(term, Ref):
        return {term.var}
    return set()


@dataclass(frozen=True)
class NodePattern:
    """``var: type`` or ``var: {type: ..., name: ..., attrs: {...}}``."""

    var: str
    type: str | None
    name: str | None = None
    attrs: dict[str, Term] = field(default_factory=dict)
    mark: Mark | None = None


@dataclass(frozen=True)
class EdgePattern:
    """``src -label-> dst {k: v}``; ``negated`` for ``!src -label-> dst``."""

    src: str
    label: str
    dst: str
    attrs: dict[str, Term] = field(default_factory=dict)
    negated: bool = False
    mark: Mark | None = None

    @property
    def key(self) -> tuple[str, str, str]:
        return (self.src, self.dst, self.label)

    def __str__(self) -> str:
        attrs = ""
        if self.attrs:
            attrs = " {" + ", ".join(f"{k}: {v}" for k, v in self.attrs.items()) + "}"
        return f"{'!' if self.negated else ''}{self.src} -{self.label}-> {self.dst}{attrs}"


@dataclass(frozen=True)
class NodeAttrs:
    """``var {k: v}`` in a state: attributes of a bound node."""

    var: str
    attrs: dict[str, Term]
    negated: bool = False
    mark: Mark | None = None

    def __str__(self) -> str:
        return f"{self.var} {{" + ", ".join(f"{k}: {v}" for k, v in self.attrs.items()) + "}"


Element = Union[EdgePattern, NodeAttrs]


@dataclass(frozen=True)
class State:
    """A list of elements that hold in one of a rule's states."""

    elements: tuple[Element, ...]
    mark: Mark | None = None

    def edges(self) -> list[EdgePattern]:
        return [e for e in self.elements if isinstance(e, EdgePattern)]


@dataclass(frozen=True)
class NotPattern:
    """A conjunction that must be absent; variables not bound outside are local."""

    nodes: dict[str, NodePattern]
    edges: tuple[EdgePattern, ...]
    where: Expr | None = None
    mark: Mark | None = None


@dataclass(frozen=True)
class Match:
    nodes: dict[str, NodePattern]
    edges: tuple[EdgePattern, ...] = ()
    where: Expr | None = None
    nots: tuple[NotPattern, ...] = ()
    mark: Mark | None = None
    where_mark: Mark | None = None


@dataclass(frozen=True)
class Call:
    """``name(k=expr, ...)``: an action to run, or (for ``on:``) an event to wait for.

    For an action, ``result`` names the variable its return value is bound
    to in ``after`` (``say(text=$t) -> $spoken``). For an event, each
    argument is a :class:`Var` (bound, or tested if already bound) or a
    :class:`Const` (tested).
    """

    name: str
    args: dict[str, Any]  # Expr for actions, Term for events
    result: str | None = None
    mark: Mark | None = None

    def __str__(self) -> str:
        args = ", ".join(f"{k}={v}" for k, v in self.args.items())
        tail = f" -> ${self.result}" if self.result else ""
        return f"{self.name}({args}){tail}"


@dataclass(frozen=True)
class Rule:
    name: str
    match: Match
    before: State
    during: State | None = None
    after: State | None = None
    action: Call | None = None
    on: Call | None = None
    for_: float | None = None  # seconds the match must hold
    priority: int = 0
    on_fail: State | None = None
    on_cancel: State | None = None
    description: str = ""
    index: int = 0  # position in its file
    mark: Mark | None = None
    agent: str = ""

    @property
    def where(self) -> str:
        """``file:line`` of the rule, for messages."""
        return f"{self.mark.file}:{self.mark.line}" if self.mark else "<rule>"


@dataclass(frozen=True)
class Grammar:
    agent: str
    rules: tuple[Rule, ...]
    file: str = "<grammar>"
    description: str = ""

    def rule(self, name: str) -> Rule:
        for r in self.rules:
            if r.name == name:
                return r
        raise KeyError(name)
