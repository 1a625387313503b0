"""A parsed guard expression: its variables, its evaluation and its static type."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, cast

from clarc.grammar.expr.evaluator import Compiled, closure, guarded, too_deep
from clarc.grammar.expr.ops import SAMPLES, Env, op_type, tname
from clarc.grammar.expr.tree import Attr, ExprNode, Literal, Op, Var, walk


@dataclass(frozen=True, slots=True)
class Expr:
    """A parsed guard: its source ``text`` and syntax tree ``root``. Made by :func:`~clarc.grammar.expr.parse_expr`."""

    text: str
    root: ExprNode
    _compiled: Compiled | None = field(default=None, init=False, repr=False, compare=False)

    def __str__(self) -> str:
        return self.text

    def __repr__(self) -> str:
        return f"Expr({self.text!r})"

    @property
    def variables(self) -> frozenset[str]:
        """The names of the variables used (without ``$``), also those used as ``$v.attr``."""
        return frozenset(n.name if isinstance(n, Var) else n.var
                         for n in walk(self.root) if isinstance(n, (Var, Attr)))

    @property
    def attr_refs(self) -> frozenset[tuple[str, str]]:
        """The ``(variable, attribute)`` pairs used as ``$variable.attribute``."""
        return frozenset((n.var, n.attr) for n in walk(self.root) if isinstance(n, Attr))

    def evaluate(self, env: Env) -> Any:
        """The value of the guard with its variables bound by ``env``: the closures of
        :meth:`compile`, run once.

        Raises:
            ExprError: a variable is unbound, or an operation does not apply to its values.
        """
        try:
            run = self.compile()
        except RecursionError as e:  # only when called with the stack already nearly full
            raise too_deep(self.text) from e
        return run(env)

    def compile(self) -> Compiled:
        """A function ``env -> value`` with the semantics of :meth:`evaluate`, made of
        closures prebuilt from the tree (no Python source is made); built once, then cached."""
        if self._compiled is None:
            object.__setattr__(self, "_compiled", guarded(closure(self.root), self.text))
        return self._compiled  # type: ignore[return-value]

    def infer_type(self, var_types: Mapping[str, str]) -> tuple[str, list[str]]:
        """Type-check the guard statically, for the linter.

        Args:
            var_types: type names ("str", "int", "float", "number", "bool", "list",
                "null") of variables (key ``"text"``) and attributes (``"person.age"``);
                missing keys and other names are "any", which is never reported.

        Returns:
            The type of the guard, and the type errors found, each quoting the
            offending part of the guard.
        """
        problems: list[str] = []

        def infer(node: ExprNode) -> str:
            if isinstance(node, (Var, Attr)):
                found = var_types.get(node.name if isinstance(node, Var) else f"{node.var}.{node.attr}", "any")
                return found if found in SAMPLES else "any"  # e.g. "array", "node": nothing to check
            if not isinstance(node, Op):
                return tname(cast(Literal, node).value)
            result, problem = op_type(node.op, [infer(arg) for arg in node.args])
            if problem:
                problems.append(f"{self.text[node.start:node.end]!r}: {problem}")
            return result

        return infer(self.root), problems
