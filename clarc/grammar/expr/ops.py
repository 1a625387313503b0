"""The values and operations of guard expressions, and their static types.

Every operator and function of the language is an entry of :data:`OPS`,
applied to the values of its operands; an operation that does not apply to
its values raises :class:`Failure`, which the evaluator turns into an
:class:`~clarc.errors.ExprError` naming the guard. :func:`op_type` finds an
operation's static type by applying it to sample values of its operands'
types, so the type checker and the evaluator cannot disagree.
"""

from __future__ import annotations

import functools
import itertools
import operator
from typing import Any, Callable, Mapping

import numpy as np

from clarc.dsr import limits, values
from clarc.dsr.changes import Edge, Node
from clarc.dsr.errors import excerpt

Env = Mapping[str, Any]


class Failure(Exception):
    """An evaluation error; :class:`~clarc.grammar.expr.Expr` turns it into an ExprError naming the guard."""


_TYPE_NAMES = {bool: "bool", int: "int", float: "float", str: "str", list: "list", type(None): "null",
               np.ndarray: "array", Node: "node", Edge: "edge"}


def tname(v: Any) -> str:
    exact = _TYPE_NAMES.get(type(v))  # the common case, fast; then subclasses
    return exact or next((name for t, name in _TYPE_NAMES.items() if isinstance(v, t)), type(v).__name__)


def _show(v: Any) -> str:
    return f"{tname(v)} {excerpt(v)}"


def _num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def truth(v: Any) -> bool:
    return v.size > 0 if isinstance(v, np.ndarray) else bool(v)


def lookup(env: Env, name: str) -> Any:
    try:
        return env[name]
    except KeyError:
        raise Failure(f"variable ${name} is not bound") from None


def attribute(value: Any, var: str, attr: str) -> Any:
    attrs = getattr(value, "attrs", None)
    if isinstance(attrs, Mapping):
        if attr in attrs:
            return attrs[attr]
        return getattr(value, attr, None) if attr in ("type", "name") else None
    if isinstance(value, Mapping):
        return value.get(attr)
    raise Failure(f"${var} is a {tname(value)}, not a node or an edge: it has no attribute {attr!r}")


def _bounded(v: Any) -> Any:
    """``v``, unless it is an integer of more than MAX_INT_DIGITS digits."""
    if type(v) is int and not -limits.INT_BOUND < v < limits.INT_BOUND:
        raise Failure(f"an integer of more than {limits.MAX_INT_DIGITS} digits")
    return v


def _arith(symbol: str, fn: Callable[[Any, Any], Any]) -> Callable[[Any, Any], Any]:
    def apply(a: Any, b: Any) -> Any:
        if _num(a) and _num(b):
            if symbol in "/%" and b == 0:
                raise Failure(f"division by zero in {_show(a)} {symbol} {_show(b)}")
            return _bounded(fn(a, b))
        if symbol == "+" and any(isinstance(a, t) and isinstance(b, t) for t in (str, list)):
            # Checked before concatenating: the operands are bounded, so is the check's cost.
            if len(a) + len(b) > limits.MAX_STRING_CHARS:
                raise Failure(f"a {tname(a)} longer than {limits.MAX_STRING_CHARS:,} "
                            f"{'characters' if isinstance(a, str) else 'items'}")
            return a + b
        raise Failure(f"cannot apply '{symbol}' to {_show(a)} and {_show(b)}")
    return apply


def _ordering(symbol: str, fn: Callable[[Any, Any], bool]) -> Callable[[Any, Any], bool]:
    def apply(a: Any, b: Any) -> bool:
        if (_num(a) and _num(b)) or (isinstance(a, str) and isinstance(b, str)):
            return fn(a, b)
        raise Failure(f"cannot compare {_show(a)} with {_show(b)} using '{symbol}'")
    return apply


def _contains(a: Any, b: Any) -> bool:
    if isinstance(b, list):
        return any(values.equal(a, item) for item in b)
    if isinstance(b, str) and isinstance(a, str):
        return a in b
    raise Failure(f"cannot test {_show(a)} 'in' {_show(b)}: the right side must be a list or a str")


def _negate(v: Any) -> Any:
    if _num(v):
        return -v
    raise Failure(f"cannot negate {_show(v)}")


def _to_str(x: Any) -> str:
    if x is None or isinstance(x, bool):
        return {None: "null", True: "true", False: "false"}[x]
    return x.name if isinstance(x, Node) else str(x)


_NUMERIC = frozenset({"int", "float", "number"})


def _family(t: str) -> str:
    return "number" if t in _NUMERIC else t


# name: (function, the type names it accepts (of each item, for min/max; None: all), in words)
FUNCTIONS: dict[str, tuple[Callable[..., Any], frozenset[str] | None, str]] = {
    "len": (len, frozenset({"str", "list", "array"}), "a str or a list"),
    "abs": (abs, _NUMERIC, "a number"),
    "min": (min, _NUMERIC | {"str"}, "numbers or strs"),
    "max": (max, _NUMERIC | {"str"}, "numbers or strs"),
    "lower": (str.lower, frozenset({"str"}), "a str"),
    "upper": (str.upper, frozenset({"str"}), "a str"),
    "str": (_to_str, None, "anything"),
    "int": (int, _NUMERIC | {"str"}, "a number or a str"),
    "float": (float, _NUMERIC | {"str"}, "a number or a str"),
}
VARIADIC = ("min", "max")  # min(a, b, ...) or min(list); the others take one argument


def _call(name: str, *args: Any) -> Any:
    fn, accepts, needs = FUNCTIONS[name]
    variadic = name in VARIADIC
    if variadic:
        args = tuple(args[0]) if len(args) == 1 and isinstance(args[0], list) else args
        if not args:
            raise Failure(f"{name}() of an empty list")
        types = {tname(x) for x in args}
        ok = accepts is not None and types <= accepts and len({_family(t) for t in types}) == 1
    else:
        ok = accepts is None or tname(args[0]) in accepts
    if not ok:
        raise Failure(f"{name}() needs {needs}, not {', '.join(_show(x) for x in args)}")
    try:
        return _bounded(fn(args) if variadic else fn(args[0]))  # int('9' * 4000), int(1e300)
    except (ValueError, TypeError):  # int('abc'), float('x'), len() of a 0-d array
        raise Failure(f"{name}() cannot convert {_show(args[0])}") from None


OPS: dict[str, Callable[..., Any]] = {
    "+": _arith("+", operator.add), "-": _arith("-", operator.sub),
    "*": _arith("*", operator.mul), "/": _arith("/", operator.truediv),
    "%": _arith("%", operator.mod),
    "==": values.equal, "!=": lambda a, b: not values.equal(a, b),
    "<": _ordering("<", operator.lt), "<=": _ordering("<=", operator.le),
    ">": _ordering(">", operator.gt), ">=": _ordering(">=", operator.ge),
    "in": _contains, "not in": lambda a, b: not _contains(a, b),
    "neg": _negate, "not": lambda v: not truth(v), "list": lambda *items: list(items),
    **{name: functools.partial(_call, name) for name in FUNCTIONS},
}
COMPARISONS = frozenset({"==", "!=", "<", "<=", ">", ">=", "in", "not in"})

# Static types are found by trying each operation on sample values of its operands' types,
# so the checker and the evaluator cannot disagree ("number" is int or float).
SAMPLES: dict[str, tuple[Any, ...]] = {"str": ("1",), "int": (1,), "float": (0.5, 1.5), "number": (1, 1.5),
                                        "bool": (True,), "list": ([],), "null": (None,)}
SAMPLES["any"] = ("1", 1, 1.5, True, [], None)


def op_type(op: str, types: list[str]) -> tuple[str, str]:
    """(static type, problem or '') of ``op`` applied to operands of ``types``."""
    if op in ("and", "or", "list"):
        return ("list" if op == "list" else "bool"), ""
    if op in VARIADIC and "list" in types:  # min(list): the type of its items is unknown
        return "any", ""
    found = set()
    for sample in itertools.product(*(SAMPLES[t] for t in (sorted(set(types)) if op in VARIADIC else types))):
        try:
            found.add(tname(OPS[op](*sample)))
        except (Failure, ArithmeticError):
            pass
    if op in ("==", "!=") and len({_family(t) for t in types}) == 2 and not {"any", "null"} & set(types):
        return "bool", f"compares {types[0]} with {types[1]}: always {'false' if op == '==' else 'true'}"
    if found or "any" in types:  # a problem involving "any" is never reported
        return (found.pop() if len(found) == 1 else "number" if found and found <= _NUMERIC else "any"), ""
    if op in FUNCTIONS:
        return "any", f"{op}() does not apply to {', '.join(types)}"
    symbol = "-" if op == "neg" else op
    return ("bool" if op in COMPARISONS else "any"), f"'{symbol}' does not apply to {' and '.join(types)}"
