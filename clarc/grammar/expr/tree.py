"""The syntax tree of a guard expression: literals, variables, attributes, operations."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterator


@dataclass(frozen=True, slots=True)
class ExprNode:
    """A node of the syntax tree; ``start:end`` is its slice of the source text."""

    start: int
    end: int


@dataclass(frozen=True, slots=True)
class Literal(ExprNode):
    value: Any  # str, int, float, bool or None


@dataclass(frozen=True, slots=True)
class Var(ExprNode):
    name: str  # without the "$"


@dataclass(frozen=True, slots=True)
class Attr(ExprNode):
    var: str
    attr: str


@dataclass(frozen=True, slots=True)
class Op(ExprNode):
    """``op`` applied to ``args``: "and", "or", "not", "neg" (unary minus), a binary
    operator ("+", "==", "in", "not in", ...), a function, or "list" (a list literal)."""

    op: str
    args: tuple[ExprNode, ...]


def walk(root: ExprNode) -> Iterator[ExprNode]:
    """Every node of the tree below ``root``, ``root`` included (no recursion)."""
    stack = [root]
    while stack:
        node = stack.pop()
        yield node
        if isinstance(node, Op):
            stack.extend(node.args)
