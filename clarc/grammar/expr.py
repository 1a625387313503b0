"""Guard expressions: the small, safe language of a rule's ``where:``.

A guard is parsed once, when its grammar is loaded, by a hand-written
tokenizer and Pratt parser; its text never reaches Python's evaluator. Any
construct outside the language (a bare name, a call of another function,
attribute access on anything but a ``$variable``, a subscript) is a
:class:`~clarc.errors.GrammarError` at the offending token, with a hint.

Grammar (lowest precedence first; comparisons do not chain)::

    expr       = conjunct { "or" conjunct } ;
    conjunct   = negation { "and" negation } ;
    negation   = "not" negation | comparison ;
    comparison = sum [ ( "==" | "!=" | "<" | "<=" | ">" | ">=" | "in" | "not" "in" ) sum ] ;
    sum        = product { ( "+" | "-" ) product } ;
    product    = unary { ( "*" | "/" | "%" ) unary } ;
    unary      = "-" unary | primary ;
    primary    = literal | variable | call | list | "(" expr ")" ;
    variable   = "$" NAME [ "." NAME ] ;
    call       = FUNCTION "(" expr { "," expr } ")" ;
    list       = "[" [ expr { "," expr } ] "]" ;
    literal    = STRING | INT | FLOAT | "true" | "false" | "null" ;  (* or True, False, None *)
    FUNCTION   = "len" | "abs" | "min" | "max" | "lower" | "upper" | "str" | "int" | "float" ;

``$v`` is what the environment binds ``v`` to (a node or an edge, or a plain
value); ``$v.a`` is its attribute ``a`` (``None`` if missing; ``$n.type`` and
``$n.name`` of a node give its type and name unless it has such attributes).
``==`` is the DSR's value equality (booleans are not numbers, NaN equals NaN);
``and``, ``or``, ``not`` use truthiness (``None``, ``''``, ``0``, ``[]`` are
false) and give booleans. Type errors (``'a' < 1``, ``None + 1``, ``1 / 0``)
raise :class:`~clarc.errors.ExprError` when evaluated.

Evaluation is bounded in time and memory (:mod:`clarc.dsr.limits`): a guard
has at most ``MAX_GUARD_TOKENS`` tokens, so its tree is small and shallow;
there is no power operator and ``*`` applies to numbers only (no ``'a' *
10**9``); an integer, written or computed, has at most ``MAX_INT_DIGITS``
digits, and a string or list made by ``+`` at most ``MAX_STRING_CHARS``
characters or items. Going past a bound is an ExprError, like ``1 / 0``.

Example:

    >>> guard = parse_expr("$text != '' and len($text) < 80")
    >>> sorted(guard.variables)
    ['text']
    >>> guard.evaluate({"text": "Hello"})
    True
    >>> guard.compile()({"text": ""})
    False
    >>> parse_expr("$text > 3").infer_type({"text": "str"})
    ('bool', ["'$text > 3': '>' does not apply to str and int"])
"""

from __future__ import annotations

import difflib
import functools
import itertools
import operator
import re
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Iterator, Mapping, NamedTuple, cast

import numpy as np

from clarc.dsr import limits, values
from clarc.dsr.changes import Edge, Node
from clarc.dsr.errors import excerpt
from clarc.errors import ExprError, GrammarError

__all__ = ["Attr", "Expr", "ExprNode", "Literal", "MAX_TOKENS", "Op", "Var", "parse_expr"]

Env = Mapping[str, Any]
Compiled = Callable[[Env], Any]

MAX_TOKENS = limits.MAX_GUARD_TOKENS  # bounds the depth of the tree, so that no recursion can overflow the stack

# --------------------------------------------------------------------------- values ---


class _Fail(Exception):
    """An evaluation error; :class:`Expr` turns it into an ExprError naming the guard."""


_TYPE_NAMES = {bool: "bool", int: "int", float: "float", str: "str", list: "list", type(None): "null",
               np.ndarray: "array", Node: "node", Edge: "edge"}


def _tname(v: Any) -> str:
    exact = _TYPE_NAMES.get(type(v))  # the common case, fast; then subclasses
    return exact or next((name for t, name in _TYPE_NAMES.items() if isinstance(v, t)), type(v).__name__)


def _show(v: Any) -> str:
    return f"{_tname(v)} {excerpt(v)}"


def _num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _truth(v: Any) -> bool:
    return v.size > 0 if isinstance(v, np.ndarray) else bool(v)


def _lookup(env: Env, name: str) -> Any:
    try:
        return env[name]
    except KeyError:
        raise _Fail(f"variable ${name} is not bound") from None


def _attr(value: Any, var: str, attr: str) -> Any:
    attrs = getattr(value, "attrs", None)
    if isinstance(attrs, Mapping):
        if attr in attrs:
            return attrs[attr]
        return getattr(value, attr, None) if attr in ("type", "name") else None
    if isinstance(value, Mapping):
        return value.get(attr)
    raise _Fail(f"${var} is a {_tname(value)}, not a node or an edge: it has no attribute {attr!r}")


def _bounded(v: Any) -> Any:
    """``v``, unless it is an integer of more than MAX_INT_DIGITS digits."""
    if type(v) is int and not -limits.INT_BOUND < v < limits.INT_BOUND:
        raise _Fail(f"an integer of more than {limits.MAX_INT_DIGITS} digits")
    return v


def _arith(symbol: str, fn: Callable[[Any, Any], Any]) -> Callable[[Any, Any], Any]:
    def apply(a: Any, b: Any) -> Any:
        if _num(a) and _num(b):
            if symbol in "/%" and b == 0:
                raise _Fail(f"division by zero in {_show(a)} {symbol} {_show(b)}")
            return _bounded(fn(a, b))
        if symbol == "+" and any(isinstance(a, t) and isinstance(b, t) for t in (str, list)):
            # Checked before concatenating: the operands are bounded, so is the check's cost.
            if len(a) + len(b) > limits.MAX_STRING_CHARS:
                raise _Fail(f"a {_tname(a)} longer than {limits.MAX_STRING_CHARS:,} "
                            f"{'characters' if isinstance(a, str) else 'items'}")
            return a + b
        raise _Fail(f"cannot apply '{symbol}' to {_show(a)} and {_show(b)}")
    return apply


def _ordering(symbol: str, fn: Callable[[Any, Any], bool]) -> Callable[[Any, Any], bool]:
    def apply(a: Any, b: Any) -> bool:
        if (_num(a) and _num(b)) or (isinstance(a, str) and isinstance(b, str)):
            return fn(a, b)
        raise _Fail(f"cannot compare {_show(a)} with {_show(b)} using '{symbol}'")
    return apply


def _contains(a: Any, b: Any) -> bool:
    if isinstance(b, list):
        return any(values.equal(a, item) for item in b)
    if isinstance(b, str) and isinstance(a, str):
        return a in b
    raise _Fail(f"cannot test {_show(a)} 'in' {_show(b)}: the right side must be a list or a str")


def _negate(v: Any) -> Any:
    if _num(v):
        return -v
    raise _Fail(f"cannot negate {_show(v)}")


def _to_str(x: Any) -> str:
    if x is None or isinstance(x, bool):
        return {None: "null", True: "true", False: "false"}[x]
    return x.name if isinstance(x, Node) else str(x)


_NUMERIC = frozenset({"int", "float", "number"})


def _family(t: str) -> str:
    return "number" if t in _NUMERIC else t


# name: (function, the type names it accepts (of each item, for min/max; None: all), in words)
_FUNCTIONS: dict[str, tuple[Callable[..., Any], frozenset[str] | None, str]] = {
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
_VARIADIC = ("min", "max")  # min(a, b, ...) or min(list); the others take one argument


def _call(name: str, *args: Any) -> Any:
    fn, accepts, needs = _FUNCTIONS[name]
    variadic = name in _VARIADIC
    if variadic:
        args = tuple(args[0]) if len(args) == 1 and isinstance(args[0], list) else args
        if not args:
            raise _Fail(f"{name}() of an empty list")
        types = {_tname(x) for x in args}
        ok = accepts is not None and types <= accepts and len({_family(t) for t in types}) == 1
    else:
        ok = accepts is None or _tname(args[0]) in accepts
    if not ok:
        raise _Fail(f"{name}() needs {needs}, not {', '.join(_show(x) for x in args)}")
    try:
        return _bounded(fn(args) if variadic else fn(args[0]))  # int('9' * 4000), int(1e300)
    except (ValueError, TypeError):  # int('abc'), float('x'), len() of a 0-d array
        raise _Fail(f"{name}() cannot convert {_show(args[0])}") from None


_OPS: dict[str, Callable[..., Any]] = {
    "+": _arith("+", operator.add), "-": _arith("-", operator.sub),
    "*": _arith("*", operator.mul), "/": _arith("/", operator.truediv),
    "%": _arith("%", operator.mod),
    "==": values.equal, "!=": lambda a, b: not values.equal(a, b),
    "<": _ordering("<", operator.lt), "<=": _ordering("<=", operator.le),
    ">": _ordering(">", operator.gt), ">=": _ordering(">=", operator.ge),
    "in": _contains, "not in": lambda a, b: not _contains(a, b),
    "neg": _negate, "not": lambda v: not _truth(v), "list": lambda *items: list(items),
    **{name: functools.partial(_call, name) for name in _FUNCTIONS},
}
_COMPARISONS = frozenset({"==", "!=", "<", "<=", ">", ">=", "in", "not in"})

# Static types are found by trying each operation on sample values of its operands' types,
# so the checker and the evaluator cannot disagree ("number" is int or float).
_SAMPLES: dict[str, tuple[Any, ...]] = {"str": ("1",), "int": (1,), "float": (0.5, 1.5), "number": (1, 1.5),
                                        "bool": (True,), "list": ([],), "null": (None,)}
_SAMPLES["any"] = ("1", 1, 1.5, True, [], None)


def _op_type(op: str, types: list[str]) -> tuple[str, str]:
    """(static type, problem or '') of ``op`` applied to operands of ``types``."""
    if op in ("and", "or", "list"):
        return ("list" if op == "list" else "bool"), ""
    if op in _VARIADIC and "list" in types:  # min(list): the type of its items is unknown
        return "any", ""
    found = set()
    for sample in itertools.product(*(_SAMPLES[t] for t in (sorted(set(types)) if op in _VARIADIC else types))):
        try:
            found.add(_tname(_OPS[op](*sample)))
        except (_Fail, ArithmeticError):
            pass
    if op in ("==", "!=") and len({_family(t) for t in types}) == 2 and not {"any", "null"} & set(types):
        return "bool", f"compares {types[0]} with {types[1]}: always {'false' if op == '==' else 'true'}"
    if found or "any" in types:  # a problem involving "any" is never reported
        return (found.pop() if len(found) == 1 else "number" if found and found <= _NUMERIC else "any"), ""
    if op in _FUNCTIONS:
        return "any", f"{op}() does not apply to {', '.join(types)}"
    symbol = "-" if op == "neg" else op
    return ("bool" if op in _COMPARISONS else "any"), f"'{symbol}' does not apply to {' and '.join(types)}"

# ----------------------------------------------------------------------------- tree ---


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


def _evaluate(node: ExprNode, env: Env) -> Any:
    """The tree-walking interpreter."""
    if isinstance(node, Op):
        if node.op in ("and", "or"):
            left = _truth(_evaluate(node.args[0], env))
            return left if left == (node.op == "or") else _truth(_evaluate(node.args[1], env))
        return _OPS[node.op](*[_evaluate(arg, env) for arg in node.args])
    if isinstance(node, Var):
        return _lookup(env, node.name)
    if isinstance(node, Attr):
        return _attr(_lookup(env, node.var), node.var, node.attr)
    return cast(Literal, node).value


def _closure(node: ExprNode) -> Compiled:
    """A closure computing ``_evaluate(node, env)``, with the tree walked once, now."""
    if isinstance(node, Literal):
        value = node.value
        return lambda env: value
    if isinstance(node, Var):
        name = node.name
        return lambda env: _lookup(env, name)
    if isinstance(node, Attr):
        var, attr = node.var, node.attr
        return lambda env: _attr(_lookup(env, var), var, attr)
    op, args = cast(Op, node).op, [_closure(arg) for arg in cast(Op, node).args]
    if len(args) == 1:
        fn, only = _OPS[op], args[0]
        return lambda env: fn(only(env))
    if len(args) != 2:
        fn = _OPS[op]
        return lambda env: fn(*[arg(env) for arg in args])
    left, right = args
    if op == "and":
        return lambda env: _truth(left(env)) and _truth(right(env))
    if op == "or":
        return lambda env: _truth(left(env)) or _truth(right(env))
    fn, last = _OPS[op], cast(Op, node).args[1]
    if isinstance(last, Literal):  # the common `$x != ''`: no call for the constant
        const = last.value
        return lambda env: fn(left(env), const)
    return lambda env: fn(left(env), right(env))


def _walk(root: ExprNode) -> Iterator[ExprNode]:
    stack = [root]
    while stack:
        node = stack.pop()
        yield node
        if isinstance(node, Op):
            stack.extend(node.args)


@dataclass(frozen=True, slots=True)
class Expr:
    """A parsed guard: its source ``text`` and syntax tree ``root``. Made by :func:`parse_expr`."""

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
                         for n in _walk(self.root) if isinstance(n, (Var, Attr)))

    @property
    def attr_refs(self) -> frozenset[tuple[str, str]]:
        """The ``(variable, attribute)`` pairs used as ``$variable.attribute``."""
        return frozenset((n.var, n.attr) for n in _walk(self.root) if isinstance(n, Attr))

    def evaluate(self, env: Env) -> Any:
        """The value of the guard with its variables bound by ``env``.

        Raises:
            ExprError: a variable is unbound, or an operation does not apply to its values.
        """
        try:
            return _evaluate(self.root, env)
        except (_Fail, ArithmeticError) as e:
            raise ExprError(f"guard {self.text!r}: {e}") from e
        except RecursionError as e:  # only when called with the stack already nearly full
            raise ExprError(f"guard {self.text!r}: nested too deeply to evaluate here") from e

    def compile(self) -> Compiled:
        """A function ``env -> value`` with the semantics of :meth:`evaluate`, made of
        closures prebuilt from the tree (no Python source is made); built once, then cached."""
        if self._compiled is None:
            fn, text = _closure(self.root), self.text

            def run(env: Env) -> Any:
                try:
                    return fn(env)
                except (_Fail, ArithmeticError) as e:
                    raise ExprError(f"guard {text!r}: {e}") from e
                except RecursionError as e:  # only when called with the stack already nearly full
                    raise ExprError(f"guard {text!r}: nested too deeply to evaluate here") from e
            object.__setattr__(self, "_compiled", run)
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
                return found if found in _SAMPLES else "any"  # e.g. "array", "node": nothing to check
            if not isinstance(node, Op):
                return _tname(cast(Literal, node).value)
            result, problem = _op_type(node.op, [infer(arg) for arg in node.args])
            if problem:
                problems.append(f"{self.text[node.start:node.end]!r}: {problem}")
            return result

        return infer(self.root), problems

# --------------------------------------------------------------------------- parser ---


class _Tok(NamedTuple):
    kind: str  # num, str, var, name, op, end
    text: str
    pos: int
    value: Any = None


_TOKEN = re.compile(r"""
    (?P<space>\s+)
  | (?P<num>(?:[0-9]+(?:\.[0-9]+)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)
  | (?P<str>'(?:[^'\\]|\\.)*'|"(?:[^"\\]|\\.)*")
  | (?P<var>\$[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)?)
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>==|!=|<=|>=|&&|\|\||\*\*|//|[-+*/%<>()\[\],.=!&|])
""", re.VERBOSE | re.DOTALL)
_ESCAPES = {"\\": "\\", "'": "'", '"': '"', "n": "\n", "t": "\t"}
_CONSTANTS = {"true": True, "false": False, "null": None, "True": True, "False": False, "None": None}
_INFIX = {"or": 1, "and": 2, "+": 5, "-": 5, "*": 6, "/": 6, "%": 6} | dict.fromkeys(_COMPARISONS, 4)
_NOT_BP = 2  # `not` takes a comparison, and cannot be an operand of one: `a == not b` is an error
_KEYWORDS = ("and", "or", "not", "in", "true", "false", "null")
_BOOLEAN_HINT = "use 'and'/'or'/'not', not '&&'/'||'/'!'"
_LANGUAGE = ("a guard uses $variables, literals, the operators or and not == != < <= > >= in + - * / %, "
             f"and the functions {', '.join(_FUNCTIONS)}")
_HINTS = {
    "&&": _BOOLEAN_HINT, "||": _BOOLEAN_HINT, "!": _BOOLEAN_HINT, "&": _BOOLEAN_HINT, "|": _BOOLEAN_HINT,
    "=": "'=' is not a comparison: use '=='", "is": "use '==' or '!='",
    "**": "there is no power operator: multiply, as in $x * $x",
    "//": "there is no floor division: use int($a / $b)",
    ",": "a comma separates the arguments of a call or the items of a [list]",
}


def _describe(tok: _Tok) -> str:
    return "the end of the guard" if tok.kind == "end" else f"'{tok.text}'"


class _Parser:
    def __init__(self, text: str, file: str, line: int, column: int) -> None:
        self.text, self.file, self.line, self.column = text, file, line, column
        self.tokens = self.tokenize()
        self.i = 0

    def position(self, pos: int) -> tuple[int, int]:
        """(line, column) in the file of offset ``pos`` of the text."""
        before = self.text[:pos]
        lines = before.count("\n")
        return self.line + lines, self.column + pos if not lines else pos - before.rfind("\n")

    def error(self, message: str, pos: int, hint: str) -> GrammarError:
        line, column = self.position(pos)
        return GrammarError(message, file=self.file, line=line, column=column, hint=hint)

    def tokenize(self) -> list[_Tok]:
        tokens, pos, text = [], 0, self.text
        while pos < len(text):
            m = _TOKEN.match(text, pos)
            if m is None:  # reported when the parser reaches it, so errors come in reading order
                tokens.append(_Tok("bad", text[pos], pos))
                break
            kind, raw = m.lastgroup or "", m.group()
            if kind == "num" and len(raw.partition("e")[0].partition("E")[0]) > limits.MAX_INT_DIGITS:
                raise self.error(f"a number of more than {limits.MAX_INT_DIGITS} digits", pos,
                                 "write a float with an exponent, such as 1e120")
            if kind == "num":
                tokens.append(_Tok(kind, raw, pos, float(raw) if any(c in raw for c in ".eE") else int(raw)))
            elif kind == "str":
                body = re.sub(r"\\(.)", lambda e: self.escape(e, pos), raw[1:-1], flags=re.DOTALL)
                tokens.append(_Tok(kind, raw, pos, body))
            elif kind != "space":
                tokens.append(_Tok(kind, raw, pos))
            pos = m.end()
        if len(tokens) > MAX_TOKENS:
            raise self.error(f"the guard is too long ({len(tokens)} tokens, at most {MAX_TOKENS})",
                             tokens[MAX_TOKENS].pos, "split it: bind values in the patterns, or use two rules")
        return tokens + [_Tok("end", "", len(text))]

    def escape(self, m: re.Match[str], string_pos: int) -> str:
        if m.group(1) not in _ESCAPES:
            raise self.error(f"unknown escape '\\{m.group(1)}' in a string", string_pos + 1 + m.start(),
                             "the escapes are \\\\ \\' \\\" \\n \\t; write \\\\ for a backslash")
        return _ESCAPES[m.group(1)]

    def peek(self, ahead: int = 0) -> _Tok:
        tok = self.tokens[min(self.i + ahead, len(self.tokens) - 1)]
        if tok.kind == "bad":
            if tok.text in "'\"":
                raise self.error("unterminated string", tok.pos, f"close it with {tok.text}")
            if tok.text == "$":
                raise self.error("'$' must be followed by a variable name", tok.pos, "write $name or $name.attr")
            raise self.error(f"unexpected character {tok.text!r}", tok.pos, _LANGUAGE)
        return tok

    def advance(self) -> _Tok:
        tok = self.peek()
        self.i += 1
        return tok

    def at(self, text: str, ahead: int = 0) -> bool:
        tok = self.peek(ahead)
        return tok.text == text and tok.kind in ("op", "name")

    def infix(self) -> str | None:
        if self.at("not") and self.at("in", 1):
            return "not in"
        return self.peek().text if self.peek().kind in ("op", "name") and self.peek().text in _INFIX else None

    def parse(self) -> ExprNode:
        if not self.text.strip():
            raise self.error("empty guard", 0, "write a condition such as \"$text != ''\", or leave out 'where:'")
        node = self.expression(0)
        if self.peek().kind != "end":
            raise self.unexpected(self.peek(), "an operator or the end of the guard",
                                  "the operators are or and not == != < <= > >= in, not in + - * / %")
        return node

    def expression(self, min_bp: int) -> ExprNode:
        """Pratt's loop: an operand, then the operators binding tighter than ``min_bp``."""
        left = self.prefix(min_bp)
        while (op := self.infix()) is not None and _INFIX[op] > min_bp:
            self.i += 2 if op == "not in" else 1
            right = self.expression(_INFIX[op])
            if op in _COMPARISONS and (chained := self.infix()) in _COMPARISONS:
                mid = self.text[right.start:right.end]
                raise self.error(f"comparisons cannot be chained ('{op}' then '{chained}')", self.peek().pos,
                                 f"use 'and': {self.text[left.start:left.end]} {op} {mid} and {mid} {chained} ...")
            left = Op(left.start, right.end, op, (left, right))
        return left

    def prefix(self, min_bp: int) -> ExprNode:
        tok = self.advance()
        end = tok.pos + len(tok.text)
        node: ExprNode
        if tok.kind in ("num", "str"):
            node = Literal(tok.pos, end, tok.value)
        elif tok.kind == "name" and tok.text in _CONSTANTS:
            node = Literal(tok.pos, end, _CONSTANTS[tok.text])
        elif tok.kind == "var":
            var, _, attr = tok.text[1:].partition(".")
            node = Attr(tok.pos, end, var, attr) if attr else Var(tok.pos, end, var)
        elif tok.kind == "name" and tok.text == "not":
            if min_bp > _NOT_BP:
                raise self.error("'not' cannot be an operand here", tok.pos, "put it in parentheses: (not ...)")
            operand = self.expression(_NOT_BP)
            return Op(tok.pos, operand.end, "not", (operand,))
        elif tok.kind == "op" and tok.text == "-":
            operand = self.expression(_INFIX["*"])  # -a * b is (-a) * b
            return Op(tok.pos, operand.end, "neg", (operand,))
        elif tok.kind == "op" and tok.text in ("(", "["):
            items, close = self.items(tok, ")" if tok.text == "(" else "]")
            if tok.text == "[":
                node = Op(tok.pos, close.pos + 1, "list", items)
            elif len(items) == 1:  # the node spans the parentheses, for the messages quoting it
                node = replace(items[0], start=tok.pos, end=close.pos + 1)
            else:
                raise self.error("expected one expression in parentheses", tok.pos,
                                 "there are no tuples: write [a, b] for a list")
        elif tok.kind == "name" and self.at("("):
            node = self.call(tok)
        else:
            raise self.unexpected(tok, "an operand", "an operand is a literal, a $variable, a function call, "
                                                     "a [list] or a (parenthesised expression)")
        self.check_postfix(node)
        return node

    def items(self, opener: _Tok, closer: str) -> tuple[tuple[ExprNode, ...], _Tok]:
        items = []
        if not self.at(closer):
            items.append(self.expression(0))
            while self.at(","):
                self.advance()
                items.append(self.expression(0))
        if not self.at(closer):
            line, column = self.position(opener.pos)
            raise self.error(f"expected '{closer}', found {_describe(self.peek())}", self.peek().pos,
                             _HINTS.get(self.peek().text) or f"close the '{opener.text}' opened at {line}:{column}")
        return tuple(items), self.advance()

    def call(self, name: _Tok) -> Op:
        func = name.text
        if func not in _FUNCTIONS:
            close = difflib.get_close_matches(func, _FUNCTIONS, n=1)
            raise self.error(f"unknown function '{func}'", name.pos, (f"did you mean '{close[0]}'? " if close else "")
                             + f"the functions are {', '.join(_FUNCTIONS)}")
        args, close_tok = self.items(self.advance(), ")")
        if func in _VARIADIC and not args:
            raise self.error(f"{func}() takes at least one argument", name.pos, f"write {func}(a, b, ...)")
        if func not in _VARIADIC and len(args) != 1:
            raise self.error(f"{func}() takes exactly one argument, not {len(args)}", name.pos, f"write {func}(x)")
        return Op(name.pos, close_tok.pos + 1, func, args)

    def check_postfix(self, node: ExprNode) -> None:
        """Reject what Python would allow after an operand: ``.attr``, ``[i]``, ``(args)``."""
        tok = self.peek()
        if self.at("."):
            if isinstance(node, Attr):
                raise self.error("attribute access goes one level deep only", tok.pos,
                                 f"write ${node.var}.{node.attr}: an attribute of a node or edge variable")
            after = self.peek(1).text
            raise self.error("attribute access is only allowed on a $variable", tok.pos,
                             f"use the function: {after}(...)" if after in _FUNCTIONS
                             else "only a $variable has attributes: $node.attr")
        if self.at("["):
            raise self.error("subscripts are not allowed", tok.pos, "test membership with 'in', or use len()")
        if self.at("("):
            raise self.error("only the functions can be called", tok.pos, f"the functions are {', '.join(_FUNCTIONS)}")

    def unexpected(self, tok: _Tok, expected: str, hint: str) -> GrammarError:
        name, low = tok.text, tok.text.lower()
        message = f"expected {expected}, found {_describe(tok)}"
        if name in _HINTS or (low in _KEYWORDS and low != name):
            return self.error(message, tok.pos, _HINTS.get(name) or f"did you mean '{low}'?")
        if tok.kind != "name" or name in _KEYWORDS or expected != "an operand":
            return self.error(message, tok.pos, hint)
        if name in _FUNCTIONS:
            return self.error(f"'{name}' is a function", tok.pos, f"call it: {name}(...)")
        if name.startswith("_") or name in ("lambda", "if", "else", "for", "import", "def", "while"):
            return self.error(f"'{name}' is not part of the guard language", tok.pos, _LANGUAGE)
        return self.error(f"unknown name '{name}'", tok.pos, f"did you mean '${name}'? variables start with '$'")


def parse_expr(text: str, *, file: str = "<string>", line: int = 1, column: int = 1) -> Expr:
    """Parse a guard expression.

    Args:
        text: the guard, e.g. ``"$text != ''"``.
        file: the file the guard is in, for error messages.
        line: the line of the file where ``text`` starts.
        column: the column of the file where ``text`` starts.

    Returns:
        The parsed, immutable :class:`Expr`.

    Raises:
        GrammarError: the text is not a guard; ``line`` and ``column`` point at the
            offending token and ``hint`` says what to write instead.
    """
    parser = _Parser(text, file, line, column)
    try:
        return Expr(text, parser.parse())
    except RecursionError as e:  # MAX_TOKENS keeps the tree shallow; this is the last guard
        raise parser.error("the guard is nested too deeply", 0, "split it into simpler parts") from e
