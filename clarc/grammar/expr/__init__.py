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

The package, one module a concept: :mod:`~clarc.grammar.expr.parser` (text to
tree), :mod:`~clarc.grammar.expr.tree` (the syntax tree),
:mod:`~clarc.grammar.expr.ops` (the values, operators and functions, and their
static types), :mod:`~clarc.grammar.expr.evaluator` (the tree made into
closures: the one evaluator) and :mod:`~clarc.grammar.expr.guard` (:class:`Expr`,
a parsed guard).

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


from clarc.grammar.expr.evaluator import Compiled
from clarc.grammar.expr.guard import Expr
from clarc.grammar.expr.ops import Env
from clarc.grammar.expr.parser import MAX_TOKENS, parse_expr
from clarc.grammar.expr.tree import Attr, ExprNode, Literal, Op, Var

__all__ = ["Attr", "Compiled", "Env", "Expr", "ExprNode", "Literal", "MAX_TOKENS", "Op", "Var", "parse_expr"]
