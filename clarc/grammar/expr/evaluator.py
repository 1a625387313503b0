"""The evaluator of guard expressions: the syntax tree made into closures.

This is the one way a guard is evaluated: :meth:`Expr.compile
<clarc.grammar.expr.Expr.compile>` builds the closures once and caches them;
:meth:`Expr.evaluate <clarc.grammar.expr.Expr.evaluate>` runs the same
closures. The matcher calls them on every candidate match, so they do the
least work per call: each node's operation is looked up once, when the tree
is walked, and a binary operation with a literal on the right does not call
anything for the constant. No Python source is made.
"""

from __future__ import annotations

from typing import Any, Callable, cast

from clarc.errors import ExprError
from clarc.grammar.expr.ops import OPS, Env, Failure, attribute, lookup, truth
from clarc.grammar.expr.tree import Attr, ExprNode, Literal, Op, Var

Compiled = Callable[[Env], Any]


def closure(node: ExprNode) -> Compiled:
    """A function ``env -> value`` of the subtree ``node``, with the tree walked once, now.

    Raises (when called): :class:`~clarc.grammar.expr.ops.Failure` or
    ArithmeticError, as the operations do.
    """
    if isinstance(node, Literal):
        value = node.value
        return lambda env: value
    if isinstance(node, Var):
        name = node.name
        return lambda env: lookup(env, name)
    if isinstance(node, Attr):
        var, attr = node.var, node.attr
        return lambda env: attribute(lookup(env, var), var, attr)
    op, args = cast(Op, node).op, [closure(arg) for arg in cast(Op, node).args]
    if len(args) == 1:
        fn, only = OPS[op], args[0]
        return lambda env: fn(only(env))
    if len(args) != 2:
        fn = OPS[op]
        return lambda env: fn(*[arg(env) for arg in args])
    left, right = args
    if op == "and":
        return lambda env: truth(left(env)) and truth(right(env))
    if op == "or":
        return lambda env: truth(left(env)) or truth(right(env))
    fn, last = OPS[op], cast(Op, node).args[1]
    if isinstance(last, Literal):  # the common `$x != ''`: no call for the constant
        const = last.value
        return lambda env: fn(left(env), const)
    return lambda env: fn(left(env), right(env))


def guarded(fn: Compiled, text: str) -> Compiled:
    """``fn``, its evaluation errors raised as ExprErrors naming the guard ``text``."""
    def run(env: Env) -> Any:
        try:
            return fn(env)
        except (Failure, ArithmeticError) as e:
            raise ExprError(f"guard {text!r}: {e}") from e
        except RecursionError as e:  # only when called with the stack already nearly full
            raise too_deep(text) from e
    return run


def too_deep(text: str) -> ExprError:
    return ExprError(f"guard {text!r}: nested too deeply to evaluate here")
