"""The parser of guard expressions: a hand-written tokenizer and Pratt parser.

The text of a guard never reaches Python's evaluator. Anything outside the
language (see :mod:`clarc.grammar.expr`) is a :class:`~clarc.errors.GrammarError`
at the offending token, with a hint saying what to write instead.
"""

from __future__ import annotations

import re
from dataclasses import replace
from typing import Any, NamedTuple

from clarc.dsr import limits
from clarc.dsr.ontology import did_you_mean
from clarc.errors import GrammarError
from clarc.grammar.expr.guard import Expr
from clarc.grammar.expr.ops import COMPARISONS, FUNCTIONS, VARIADIC
from clarc.grammar.expr.tree import Attr, ExprNode, Literal, Op, Var

MAX_TOKENS = limits.MAX_GUARD_TOKENS  # bounds the depth of the tree, so that no recursion can overflow the stack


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
_INFIX = {"or": 1, "and": 2, "+": 5, "-": 5, "*": 6, "/": 6, "%": 6} | dict.fromkeys(COMPARISONS, 4)
_NOT_BP = 2  # `not` takes a comparison, and cannot be an operand of one: `a == not b` is an error
_KEYWORDS = ("and", "or", "not", "in", "true", "false", "null")
_BOOLEAN_HINT = "use 'and'/'or'/'not', not '&&'/'||'/'!'"
_LANGUAGE = ("a guard uses $variables, literals, the operators or and not == != < <= > >= in + - * / %, "
             f"and the functions {', '.join(FUNCTIONS)}")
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
            if op in COMPARISONS and (chained := self.infix()) in COMPARISONS:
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
        if func not in FUNCTIONS:
            close = did_you_mean(func, FUNCTIONS)  # " (did you mean 'len'?)" or ""
            raise self.error(f"unknown function '{func}'", name.pos, (close.strip()[1:-1] + " " if close else "")
                             + f"the functions are {', '.join(FUNCTIONS)}")
        args, close_tok = self.items(self.advance(), ")")
        if func in VARIADIC and not args:
            raise self.error(f"{func}() takes at least one argument", name.pos, f"write {func}(a, b, ...)")
        if func not in VARIADIC and len(args) != 1:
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
                             f"use the function: {after}(...)" if after in FUNCTIONS
                             else "only a $variable has attributes: $node.attr")
        if self.at("["):
            raise self.error("subscripts are not allowed", tok.pos, "test membership with 'in', or use len()")
        if self.at("("):
            raise self.error("only the functions can be called", tok.pos, f"the functions are {', '.join(FUNCTIONS)}")

    def unexpected(self, tok: _Tok, expected: str, hint: str) -> GrammarError:
        name, low = tok.text, tok.text.lower()
        message = f"expected {expected}, found {_describe(tok)}"
        if name in _HINTS or (low in _KEYWORDS and low != name):
            return self.error(message, tok.pos, _HINTS.get(name) or f"did you mean '{low}'?")
        if tok.kind != "name" or name in _KEYWORDS or expected != "an operand":
            return self.error(message, tok.pos, hint)
        if name in FUNCTIONS:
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
