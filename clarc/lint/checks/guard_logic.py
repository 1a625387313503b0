"""Whether a guard can hold at all: equality and interval reasoning over its terms.

The guard's tree (:mod:`clarc.grammar.expr`) is put in negation normal form,
then in disjunctive normal form: alternatives, each a conjunction of
*literals*. A literal says that an *atom* (anything but ``and``, ``or``,
``not``) evaluates, without error, to a true value (positive) or to a false
one (negative). The guard holds only if every literal of some alternative
holds, so a guard whose every alternative is contradictory never holds.

Literals are grouped by the *term* they are about: a variable, an attribute
(``$person.distance``) or any other sub-expression, by its structure. Terms
are taken as independent (``$x`` and ``len($x)`` are two terms), which can
only miss a contradiction, never invent one. For one term:

- ``==``, ``in [...]`` (and negated ``!=``, ``not in [...]``, ``not $x``)
  allow finitely many values: each is tried against every literal of the term,
  with the language's own operators (:data:`clarc.grammar.expr.ops.OPS`).
- ``<``, ``<=``, ``>``, ``>=`` against a number or a string bound an interval;
  an empty interval is a contradiction (for numbers, only when some positive
  comparison excludes NaN, which fails every comparison), an interval of one
  point is tried as above, and a number bound with a string bound cannot both
  be met.
- Any other atom written both ways (``X and not X``) is a contradiction, and
  an atom without variables is evaluated.

Example:

    >>> from clarc.grammar.expr import parse_expr
    >>> found = contradiction(parse_expr("$d > 2 and $d < 1"))
    >>> [lit.text for lit in found.cores[0]]
    ['$d > 2', '$d < 1']
    >>> print(describe(found.cores[0]))
    '$d < 1' contradicts '$d > 2'
    >>> contradiction(parse_expr("$d > 2 or $d < 1")) is None
    True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable

import numpy as np

from clarc.grammar.expr import Expr
from clarc.grammar.expr.ops import COMPARISONS, OPS, Failure, truth
from clarc.grammar.expr.tree import Attr, ExprNode, Literal, Op, Var, walk

MAX_ALTERNATIVES = 256  # a guard with more alternatives in normal form is not analysed
_ORDER = ("<", "<=", ">", ">=")
_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}
# One value of each kind of false value; every empty array behaves alike against constants.
_FALSY = (None, False, 0, 0.0, "", [], np.zeros(0))


@dataclass(frozen=True)
class Lit:
    """One literal: ``atom`` evaluates to a true value (``positive``) or a false one.

    ``kind`` is ``compare`` (the term compared with the constant ``value`` by
    ``op``), ``truth`` (the term itself), ``opaque`` (an atom reasoned about
    only as a whole, keyed by ``term``) or ``constant`` (no variables:
    ``value`` is its truth, ``None`` when it cannot be evaluated).
    """

    kind: str
    term: Any
    positive: bool
    text: str
    op: str = ""
    value: Any = None
    start: int | None = None  # offset of the atom in the guard's text (None: not in the guard)

    def holds_for(self, v: Any) -> bool:
        """Whether the literal holds when its term has the value ``v``."""
        try:
            got = OPS[self.op](v, self.value) if self.kind == "compare" else v
        except (Failure, ArithmeticError, TypeError, ValueError):
            return False  # cannot be evaluated: the guard does not hold
        return truth(got) == self.positive


class _TooBig(Exception):
    """The normal form has more than MAX_ALTERNATIVES alternatives."""


def canon(node: ExprNode) -> Any:
    """The structure of a sub-expression, without its position (equal structure, equal value)."""
    if isinstance(node, Literal):
        return ("lit", type(node.value).__name__, repr(node.value))
    if isinstance(node, Var):
        return ("var", node.name)
    if isinstance(node, Attr):
        return ("attr", node.var, node.attr)
    assert isinstance(node, Op)
    args = [canon(a) for a in node.args]
    if node.op in ("==", "!="):
        args.sort(key=repr)
    return ("op", node.op, tuple(args))


def _has_vars(node: ExprNode) -> bool:
    return any(isinstance(n, (Var, Attr)) for n in walk(node))


_UNEVALUABLE = object()


def _constant(text: str, node: ExprNode) -> Any:
    """The value of a sub-expression without variables (_UNEVALUABLE if it raises)."""
    try:
        return Expr(text, node).evaluate({})
    except Exception:  # an ExprError, or RecursionError turned into one
        return _UNEVALUABLE


def _atom(text: str, node: ExprNode, positive: bool) -> Lit:
    shown = text[node.start:node.end]
    if not positive:
        bare = isinstance(node, (Var, Attr, Literal)) or shown.startswith("(")
        shown = f"not {shown}" if bare else f"not ({shown})"
    if not _has_vars(node):
        value = _constant(text, node)
        return Lit("constant", None, positive, shown,
                   value=None if value is _UNEVALUABLE else truth(value), start=node.start)
    if isinstance(node, Op) and node.op in COMPARISONS and len(node.args) == 2:
        left, right = node.args
        op, term, other = node.op, left, right
        if not _has_vars(left) and node.op in _FLIP:
            op, term, other = _FLIP[node.op], right, left
        if not _has_vars(other):
            value = _constant(text, other)
            if value is _UNEVALUABLE:  # the comparison raises whatever the term is
                return Lit("constant", None, positive, shown, value=None, start=node.start)
            return Lit("compare", canon(term), positive, shown, op, value, node.start)
        key = canon(node)
        if node.op in ("<", "<="):  # $a < $b is $b > $a
            key = ("op", _FLIP[node.op], tuple(reversed(key[2])))
        return Lit("opaque", key, positive, shown, start=node.start)
    return Lit("truth", canon(node), positive, shown, start=node.start)


def _product(a: list[list[Lit]], b: list[list[Lit]]) -> list[list[Lit]]:
    if len(a) * len(b) > MAX_ALTERNATIVES:
        raise _TooBig
    return [x + y for x in a for y in b]


def _union(a: list[list[Lit]], b: list[list[Lit]]) -> list[list[Lit]]:
    if len(a) + len(b) > MAX_ALTERNATIVES:
        raise _TooBig
    return a + b


def alternatives(guard: Expr) -> list[list[Lit]] | None:
    """The guard in disjunctive normal form (None: too many alternatives to analyse)."""
    text = guard.text

    def dnf(node: ExprNode, positive: bool) -> list[list[Lit]]:
        if isinstance(node, Op) and node.op in ("and", "or") and len(node.args) == 2:
            a, b = (dnf(arg, positive) for arg in node.args)
            conj = (node.op == "and") == positive  # not (a or b) is (not a) and (not b)
            return _product(a, b) if conj else _union(a, b)
        if isinstance(node, Op) and node.op == "not":
            return dnf(node.args[0], not positive)
        return [[_atom(text, node, positive)]]

    try:
        return dnf(guard.root, True)
    except _TooBig:
        return None


# ----------------------------------------------------------- one term ---


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


@dataclass
class _Bounds:
    lo: Any = None
    lo_strict: bool = False
    hi: Any = None
    hi_strict: bool = False

    def lower(self, v: Any, strict: bool) -> None:
        if self.lo is None or v > self.lo or (v == self.lo and strict):
            self.lo, self.lo_strict = v, strict

    def upper(self, v: Any, strict: bool) -> None:
        if self.hi is None or v < self.hi or (v == self.hi and strict):
            self.hi, self.hi_strict = v, strict

    def empty(self) -> bool:
        if self.lo is None or self.hi is None:
            return False
        return self.lo > self.hi or (self.lo == self.hi and (self.lo_strict or self.hi_strict))

    def point(self) -> Any:
        """The one value the bounds allow, or None."""
        if self.lo is not None and self.lo == self.hi and not (self.lo_strict or self.hi_strict):
            return self.lo
        return None


def _candidates(lits: list[Lit]) -> list[Any] | None:
    """The values some literal restricts the term to (the fewest), or None: any value."""
    sets: list[list[Any]] = []
    for lit in lits:
        if lit.kind == "compare" and (lit.op, lit.positive) in (("==", True), ("!=", False)):
            sets.append([lit.value])
        elif lit.kind == "compare" and (lit.op, lit.positive) in (("in", True), ("not in", False)) \
                and isinstance(lit.value, list):
            sets.append(list(lit.value))
        elif lit.kind == "truth" and not lit.positive:
            sets.append(list(_FALSY))
    return min(sets, key=len) if sets else None


def _satisfiable(lits: list[Lit]) -> bool:
    """Whether some value of one term satisfies all its literals (True when unsure)."""
    found = _candidates(lits)
    if found is not None:
        return any(all(lit.holds_for(v) for lit in lits) for v in found)
    orders = [lit for lit in lits if lit.kind == "compare" and lit.op in _ORDER]
    if not orders:
        return True
    if any(not (_number(lit.value) or isinstance(lit.value, str)) for lit in orders):
        return False  # '<' against null, a bool or a list raises whatever the term is
    if len({isinstance(lit.value, str) for lit in orders}) > 1:
        return False  # a number and a str at once
    if any(isinstance(lit.value, float) and math.isnan(lit.value) for lit in orders):
        return True
    bounds = _Bounds()
    for lit in orders:
        # not (x < c) is x >= c for every value but NaN, which fails every comparison
        op = lit.op if lit.positive else {"<": ">=", "<=": ">", ">": "<=", ">=": "<"}[lit.op]
        if op in ("<", "<="):
            bounds.upper(lit.value, op == "<")
        else:
            bounds.lower(lit.value, op == ">")
    numbers = _number(orders[0].value)
    nan_possible = numbers and not any(lit.positive for lit in orders)
    tried: list[Any] = [math.nan] if nan_possible else []
    if bounds.empty():
        return any(all(lit.holds_for(v) for lit in lits) for v in tried)
    point = bounds.point()
    if point is not None:
        return any(all(lit.holds_for(v) for lit in lits) for v in [point, *tried])
    return True


def _conjunction_ok(lits: list[Lit]) -> bool:
    by_term: dict[Any, list[Lit]] = {}
    polarity: dict[Any, set[bool]] = {}
    for lit in lits:
        if lit.kind == "constant":
            if lit.value is None or lit.value != lit.positive:
                return False
        elif lit.kind == "opaque":
            polarity.setdefault(lit.term, set()).add(lit.positive)
        else:
            by_term.setdefault(lit.term, []).append(lit)
    if any(len(p) > 1 for p in polarity.values()):
        return False
    return all(_satisfiable(group) for group in by_term.values())


def _core(lits: list[Lit]) -> list[Lit]:
    """A smallest-by-deletion contradictory subset of a contradictory conjunction, in order."""
    prefix: list[Lit] = []
    for lit in lits:  # the first literal that makes the prefix contradictory is in the core
        prefix.append(lit)
        if not _conjunction_ok(prefix):
            break
    core = list(prefix)
    for lit in prefix[:-1]:
        trial = [x for x in core if x is not lit]
        if not _conjunction_ok(trial):
            core = trial
    return core


@dataclass
class Contradiction:
    """Why a guard never holds: the contradictory literals of each alternative."""

    cores: list[list[Lit]] = field(default_factory=list)  # one per alternative of the guard


def contradiction(guard: Expr, facts: Iterable[Lit] = ()) -> Contradiction | None:
    """Why ``guard`` can never hold (with ``facts``, literals the rule's patterns
    guarantee, added to every alternative), or None if it may hold."""
    alts = alternatives(guard)
    if alts is None:
        return None
    extra = list(facts)
    cores = []
    for lits in alts:
        full = extra + lits
        if _conjunction_ok(full):
            return None
        cores.append(_core(full))
    return Contradiction(cores)


def pattern_fact(var: str, attr: str, value: Any, text: str) -> Lit:
    """A literal a node pattern guarantees: ``$var.attr == value``."""
    return Lit("compare", ("attr", var, attr), True, text, "==", value)


def describe(core: list[Lit]) -> str:
    """``'A' contradicts 'B'`` (or ``'A' is always false``) for a contradiction's core."""
    def shown(lit: Lit) -> str:  # a part of the guard is quoted; a fact of the pattern is not
        return repr(lit.text) if lit.start is not None else lit.text

    last, others = core[-1], core[:-1]
    if not others:
        if last.kind == "constant":
            return f"{shown(last)} is " + ("always false" if last.value is not None
                                           else "an error whatever the values")
        return f"no value satisfies {shown(last)}"
    return f"{shown(last)} contradicts " + " and ".join(shown(x) for x in others)
