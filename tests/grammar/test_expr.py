"""Guard expressions: parsing, evaluation, compiled closures, errors and static types."""

from __future__ import annotations

import ast
import dataclasses
import doctest
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from clarc.dsr import DSRGraph
from clarc.dsr import values
from clarc.dsr.changes import Edge, Node
from clarc.errors import ExprError, GrammarError
from clarc.grammar import expr as expr_module
from clarc.grammar.expr import Attr, ExprNode, Literal, Op, Var, parse_expr, ops


def ev(text: str, /, **env: Any) -> Any:
    """Evaluate ``text`` with ``evaluate`` and with the compiled closures, which must agree."""
    guard = parse_expr(text)
    value = guard.evaluate(env)
    compiled = guard.compile()(env)
    assert type(compiled) is type(value) and values.equal(compiled, value), text
    return value


def parse_error(text: str, /, **where: Any) -> GrammarError:
    with pytest.raises(GrammarError) as info:
        parse_expr(text, **where)
    return info.value


def runtime_error(text: str, /, **env: Any) -> str:
    """The ExprError message of ``text``; ``evaluate`` and the closures must give the same."""
    guard = parse_expr(text)
    with pytest.raises(ExprError) as interpreted:
        guard.evaluate(env)
    with pytest.raises(ExprError) as compiled:
        guard.compile()(env)
    assert str(interpreted.value) == str(compiled.value)
    assert str(interpreted.value).startswith(f"guard {text!r}: ")
    return str(interpreted.value)


# ------------------------------------------------------------------ literals ---


@pytest.mark.parametrize("text, expected", [
    ("'abc'", "abc"), ('"abc"', "abc"), ("''", ""), ("'say \"hi\"'", 'say "hi"'),
    ("42", 42), ("0", 0), ("1.5", 1.5), ("1e3", 1000.0), (".5", 0.5), ("2.5E-1", 0.25),
    ("true", True), ("false", False), ("null", None), ("True", True), ("False", False), ("None", None),
    ("[]", []), ("[1, 'a', [true, null]]", [1, "a", [True, None]]), ("[$x, $x]", [7, 7]),
])
def test_literals(text: str, expected: Any) -> None:
    value = ev(text, x=7)
    assert value == expected and type(value) is type(expected)


@pytest.mark.parametrize("text, expected", [
    (r"'it\'s'", "it's"), (r'"say \"hi\""', 'say "hi"'), (r"'a\\b'", "a\\b"),
    (r"'a\nb'", "a\nb"), (r"'a\tb'", "a\tb"), (r"'\\n'", "\\n"), (r'"\'"', "'"),
])
def test_string_escapes(text: str, expected: str) -> None:
    assert ev(text) == expected


# ----------------------------------------------------------------- operators ---


@pytest.mark.parametrize("text, expected", [
    ("1 + 2 * 3", 7), ("(1 + 2) * 3", 9), ("10 - 4 - 3", 3), ("2 * 3 % 4", 2), ("12 / 2 / 3", 2.0),
    ("-2 * 3", -6), ("- -2", 2), ("2 * -3", -6), ("1 - -1", 2), ("-(1 + 2)", -3),
    ("7 / 2", 3.5), ("6 / 3", 2.0), ("7 % 3", 1), ("-7 % 3", 2), ("7.5 % 2", 1.5), ("1.5 + 1", 2.5),
    ("'a' + 'b'", "ab"), ("[1] + [2, 3]", [1, 2, 3]),
    ("1 + 2 == 3", True), ("2 * 3 > 5", True), ("not 1 == 2", True), ("not 1 + 1 == 2", False),
    ("not true and false", False), ("true or false and false", True), ("(true or false) and false", False),
    ("not false or true", True), ("not (false or true)", False), ("not not 1", True),
    ("1 < 2 and 2 < 3", True), ("1 < 2 or 1 / 0 == 1", True), ("1 + 1 in [2]", True),
    ("-1 in [-1]", True), ("not 1 in [2]", True), ("1 not in [2] and 'a' in 'abc'", True),
])
def test_arithmetic_logic_and_precedence(text: str, expected: Any) -> None:
    value = ev(text)
    assert value == expected and type(value) is type(expected)


@pytest.mark.parametrize("text, expected", [
    ("1 == 1", True), ("1 == 1.0", True), ("true == 1", False), ("false == 0", False), ("1 != true", True),
    ("null == null", True), ("null == 0", False), ("'a' == 'a'", True), ("'a' == \"a\"", True),
    ("[1, 2] == [1, 2]", True), ("[1, 2] != [2, 1]", True), ("[true] == [1]", False),
    ("1 < 2", True), ("2 <= 2", True), ("3 > 2.5", True), ("2 >= 3", False),
    ("'abc' < 'abd'", True), ("'b' > 'a'", True), ("'a' <= 'a'", True),
    ("1 in [1.0, 2]", True), ("true in [1]", False), ("'b' in 'abc'", True), ("'' in 'abc'", True),
    ("'x' not in ['a', 'b']", True), ("'ab' in ['a', 'b']", False), ("null in [null]", True),
])
def test_comparisons(text: str, expected: bool) -> None:
    assert ev(text) is expected


@pytest.mark.parametrize("value, truthy", [
    (None, False), ("", False), (0, False), (0.0, False), ([], False), (False, False),
    ("a", True), (1, True), (-0.5, True), ([0], True), (True, True),
    (np.zeros(0), False), (np.zeros(3), True),
])
def test_truthiness(value: Any, truthy: bool) -> None:
    assert ev("not $v", v=value) is (not truthy)
    assert ev("$v and true", v=value) is truthy
    assert ev("$v or false", v=value) is truthy


def test_and_or_give_booleans_and_short_circuit() -> None:
    assert ev("1 and 'x'") is True
    assert ev("0 or ''") is False
    assert ev("false and $unbound") is False
    assert ev("true or $unbound") is True
    assert ev("false and 1 / 0 == 0") is False
    assert "not bound" in runtime_error("true and $unbound")


@pytest.mark.parametrize("text, expected", [
    ("len('abc')", 3), ("len([1, 2])", 2), ("len('')", 0), ("len($arr)", 3),
    ("abs(-3)", 3), ("abs(-1.5)", 1.5), ("min(3, 1, 2)", 1), ("max(1, 2.5)", 2.5), ("min([4, 2])", 2),
    ("max('a', 'b')", "b"), ("min(7)", 7), ("lower('AbC')", "abc"), ("upper('AbC')", "ABC"),
    ("str(1)", "1"), ("str(1.5)", "1.5"), ("str(true)", "true"), ("str(null)", "null"), ("str('a')", "a"),
    ("int('42')", 42), ("int(' 7 ')", 7), ("int(3.9)", 3), ("int(-3.9)", -3), ("float('1.5')", 1.5),
    ("float(2)", 2.0), ("len(str(12)) + 1", 3), ("max(len('ab'), 1)", 2),
])
def test_functions(text: str, expected: Any) -> None:
    value = ev(text, arr=np.arange(3.0))
    assert value == expected and type(value) is type(expected)


# ----------------------------------------------------------------- variables ---


@pytest.fixture
def scene() -> dict[str, Any]:
    """Variables bound to real DSR nodes and edges, and plain values."""
    g = DSRGraph(agent="test")
    g.insert_node("robot", "robot", battery=0.8)
    g.insert_node("person", "person", attrs={"name": "Ana", "age": 81})
    g.insert_node("part", "test_part")
    g.insert_or_assign_edge("robot", "part", "is_in", text="How are you?")
    return {"robot": g.get_node("robot"), "person": g.get_node("person"), "part": g.get_node("part"),
            "said": g.get_edge("robot", "part", "is_in"), "text": "How are you?", "d": {"k": 1}}


@pytest.mark.parametrize("text, expected", [
    ("$robot.battery", 0.8), ("$robot.battery > 0.5", True), ("$robot.missing", None),
    ("$robot.missing == null", True), ("$robot.type", "robot"), ("$robot.name", "robot"),
    ("$person.name", "Ana"), ("$person.age >= 80", True), ("$person.type == 'person'", True),
    ("$said.text", "How are you?"), ("$said.text == $text", True), ("$said.type", None),
    ("$text != ''", True), ("len($text) < 80", True), ("$d.k", 1), ("$d.other", None),
    ("$robot == $robot", True), ("$robot == $person", False), ("$robot in [$person, $robot]", True),
    ("str($robot)", "robot"), ("str($said)", "robot -is_in-> part"), ("$robot.battery * 100", 80.0),
])
def test_variables_and_attributes(scene: dict[str, Any], text: str, expected: Any) -> None:
    value = ev(text, **scene)
    assert value == expected and type(value) is type(expected)


def test_variable_is_the_bound_object(scene: dict[str, Any]) -> None:
    assert ev("$robot", **scene) is scene["robot"]
    assert isinstance(scene["said"], Edge) and isinstance(scene["robot"], Node)


def test_variables_and_attr_refs() -> None:
    guard = parse_expr("$a.x > $b and $c in [$a.y, len($d)] or $a == $e.z")
    assert guard.variables == frozenset({"a", "b", "c", "d", "e"})
    assert guard.attr_refs == frozenset({("a", "x"), ("a", "y"), ("e", "z")})
    assert parse_expr("1 + 2").variables == frozenset()


def test_syntax_tree() -> None:
    guard = parse_expr("$text != '' and $p.age > -1")
    root = guard.root
    assert isinstance(root, Op) and root.op == "and"
    left, right = root.args
    assert left == Op(0, 11, "!=", (Var(0, 5, "text"), Literal(9, 11, "")))
    assert isinstance(right, Op) and right.args[0] == Attr(16, 22, "p", "age")
    assert right.args[1] == Op(25, 27, "neg", (Literal(26, 27, 1),))
    assert guard.text[right.start:right.end] == "$p.age > -1"
    product = parse_expr("(1 + 2) * 3").root
    assert isinstance(product, Op) and product.args[0].start == 0  # the parentheses belong to the node


def test_expr_object() -> None:
    guard = parse_expr("$x  >  1")
    assert str(guard) == "$x  >  1" and repr(guard) == "Expr('$x  >  1')"
    assert guard == parse_expr("$x  >  1") and hash(guard) == hash(parse_expr("$x  >  1"))
    assert guard.compile() is guard.compile()  # cached
    with pytest.raises(dataclasses.FrozenInstanceError):
        guard.text = "1"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        guard.root.start = 3  # type: ignore[misc]


# ------------------------------------------------------------ runtime errors ---


@pytest.mark.parametrize("text, env, fragment", [
    ("'a' < 1", {}, "cannot compare str 'a' with int 1 using '<'"),
    ("[1] < [2]", {}, "cannot compare list"),
    ("true < 2", {}, "cannot compare bool True"),
    ("len(3)", {}, "len() needs a str or a list, not int 3"),
    ("$x + 1", {"x": None}, "cannot apply '+' to null None and int 1"),
    ("true + 1", {}, "cannot apply '+' to bool True"),
    ("'ab' * 2", {}, "cannot apply '*' to str 'ab' and int 2"),
    ("'a' + 1", {}, "cannot apply '+'"),
    ("1 / 0", {}, "division by zero"), ("1 % 0.0", {}, "division by zero"),
    ("-'a'", {}, "cannot negate str 'a'"),
    ("$nope == 1", {}, "variable $nope is not bound"),
    ("$x.a", {"x": "text"}, "$x is a str, not a node or an edge: it has no attribute 'a'"),
    ("1 in 2", {}, "the right side must be a list or a str"),
    ("1 in 'abc'", {}, "cannot test int 1 'in' str 'abc'"),
    ("int('abc')", {}, "int() cannot convert str 'abc'"),
    ("int(null)", {}, "int() needs a number or a str, not null None"),
    ("int(true)", {}, "int() needs a number or a str"),
    ("float('x')", {}, "float() cannot convert"),
    ("int(1e400)", {}, "infinity"),
    ("min([])", {}, "min() of an empty list"),
    ("max(1, 'a')", {}, "max() needs numbers or strs"),
    ("lower(1)", {}, "lower() needs a str, not int 1"),
    ("abs('a')", {}, "abs() needs a number"),
])
def test_runtime_errors(text: str, env: dict[str, Any], fragment: str) -> None:
    assert fragment in runtime_error(text, **env)


def test_runtime_error_is_a_clarc_value_error() -> None:
    with pytest.raises(ValueError):
        parse_expr("1 / 0").evaluate({})


# -------------------------------------------------------------- parse errors ---


@pytest.mark.parametrize("text, column, message, hint", [
    ("text != ''", 1, "unknown name 'text'", "did you mean '$text'?"),
    ("$a && $b", 4, "found '&&'", "use 'and'/'or'/'not', not '&&'/'||'/'!'"),
    ("$a || $b", 4, "found '||'", "use 'and'/'or'/'not'"),
    ("!$a", 1, "found '!'", "use 'and'/'or'/'not'"),
    ("$a & $b", 4, "found '&'", "use 'and'/'or'/'not'"),
    ("$a = 1", 4, "found '='", "'=' is not a comparison: use '=='"),
    ("$a AND $b", 4, "found 'AND'", "did you mean 'and'?"),
    ("$a is null", 4, "found 'is'", "use '==' or '!='"),
    ("1 < $x < 3", 8, "comparisons cannot be chained", "use 'and': 1 < $x and $x < ..."),
    ("$a == $b != $c", 10, "comparisons cannot be chained", "use 'and'"),
    ("1 in [1] in [[1]]", 10, "comparisons cannot be chained", "use 'and'"),
    ("foo(1)", 1, "unknown function 'foo'", "the functions are len, abs, min, max"),
    ("lenght($x)", 1, "unknown function 'lenght'", "did you mean 'len'?"),
    ("$x + __import__('os')", 6, "unknown function '__import__'", "the functions are"),
    ("__import__", 1, "'__import__' is not part of the guard language", "$variables"),
    ('"x".upper()', 4, "attribute access is only allowed on a $variable", "use the function: upper(...)"),
    ("(1).real", 4, "attribute access is only allowed on a $variable", "$node.attr"),
    ("$a.b.c", 5, "attribute access goes one level deep only", "$a.b"),
    ("$a . b", 4, "attribute access is only allowed on a $variable", ""),
    ("len($a).x", 8, "attribute access is only allowed on a $variable", ""),
    ("$a[0]", 3, "subscripts are not allowed", "'in'"),
    ("[1, 2][0]", 7, "subscripts are not allowed", ""),
    ("'abc'[1:]", 6, "subscripts are not allowed", ""),
    ("$f(1)", 3, "only the functions can be called", "the functions are"),
    ("len(1)(2)", 7, "only the functions can be called", ""),
    ("lambda x: x", 1, "'lambda' is not part of the guard language", "the functions len"),
    ("1 if $a else 2", 3, "found 'if'", ""),
    ("len", 1, "'len' is a function", "call it: len(...)"),
    ("len(1, 2)", 1, "len() takes exactly one argument, not 2", "len(x)"),
    ("len()", 1, "len() takes exactly one argument, not 0", ""),
    ("min()", 1, "min() takes at least one argument", "min(a, b, ...)"),
    ("$a == not $b", 7, "'not' cannot be an operand here", "(not ...)"),
    ("1 + not 2", 5, "'not' cannot be an operand here", ""),
    ("1 +", 4, "expected an operand, found the end of the guard", "a $variable"),
    ("$a or or $b", 7, "expected an operand, found 'or'", ""),
    ("1 2", 3, "expected an operator or the end of the guard, found '2'", "the operators are"),
    ("(1 + 2", 7, "expected ')', found the end of the guard", "close the '(' opened at 1:1"),
    ("[1, 2", 6, "expected ']'", "close the '[' opened at 1:1"),
    ("len(1 2)", 7, "expected ')', found '2'", ""),
    ("[1,]", 4, "expected an operand, found ']'", ""),
    ("(1, 2)", 1, "expected one expression in parentheses", "[a, b]"),
    ("()", 1, "expected one expression in parentheses", ""),
    ("1 ** 2", 3, "found '**'", "there is no power operator"),
    ("7 // 2", 3, "found '//'", "int($a / $b)"),
    ("'abc", 1, "unterminated string", "close it with '"),
    ('$a == "abc', 7, "unterminated string", 'close it with "'),
    (r"'a\qb'", 3, "unknown escape '\\q' in a string", "\\n"),
    ("$ x", 1, "'$' must be followed by a variable name", "$name"),
    ("$1", 1, "'$' must be followed by a variable name", ""),
    ("$a ; $b", 4, "unexpected character ';'", "a guard uses $variables"),
    ("{1: 2}", 1, "unexpected character '{'", ""),
    ("$a == 'é' and ü", 15, "unexpected character 'ü'", ""),
    ("", 1, "empty guard", "leave out 'where:'"),
    ("   ", 1, "empty guard", ""),
])
def test_parse_errors_point_at_the_token(text: str, column: int, message: str, hint: str) -> None:
    error = parse_error(text)
    assert (error.line, error.column) == (1, column), str(error)
    assert message in error.message and hint in error.hint, str(error)
    assert hint == "" or error.hint  # every error has a hint


def test_every_parse_error_has_a_hint() -> None:
    for text in ["text", "$a && $b", "1 <", "(1", "$a[0]", "'x", "$", "foo()", "1 2", "", "[1,]"]:
        assert parse_error(text).hint, text


def test_error_position_is_relative_to_where_the_guard_starts() -> None:
    error = parse_error("$a && $b", file="grammars/speech.yaml", line=7, column=15)
    assert (error.file, error.line, error.column) == ("grammars/speech.yaml", 7, 18)
    assert str(error).startswith("grammars/speech.yaml:7:18: expected an operator")
    assert "\n  hint: use 'and'" in str(error)


def test_error_position_in_a_multi_line_guard() -> None:
    text = "$a == 1\n  and $b &&\n  $c"
    error = parse_error(text, line=5, column=20)
    assert (error.line, error.column) == (6, 10)  # the column restarts on a new line
    error = parse_error("$a == 1 and\n\n  foo", line=5, column=20)
    assert (error.line, error.column) == (7, 3)
    assert parse_expr("$a == 1\n  and $b").evaluate({"a": 1, "b": True}) is True


def test_grammar_error_is_a_source_error() -> None:
    from clarc.errors import SourceError
    assert isinstance(parse_error("text"), (SourceError, ValueError))


def test_long_and_deep_guards() -> None:
    assert ev("(" * 120 + "1" + ")" * 120) == 1
    assert ev("- " * 250 + "1") == 1
    assert ev(" + ".join(["1"] * 128)) == 128  # 255 tokens
    error = parse_error(" + ".join(["1"] * 200))
    assert "too long (399 tokens, at most 256)" in error.message
    assert error.column == 1 + 4 * 128  # at the first token beyond the limit, the 129th 1


@pytest.mark.parametrize("module", sorted(p.name for p in Path(expr_module.__file__).parent.glob("*.py")))
def test_no_python_evaluation_in_the_package(module: str) -> None:
    """The package never hands text to Python: no eval/exec/compile()/literal_eval/__import__."""
    tree = ast.parse((Path(expr_module.__file__).parent / module).read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            assert node.func.id not in ("eval", "exec", "compile", "__import__", "getattr") or (
                node.func.id == "getattr" and ast.unparse(node) in (
                    "getattr(value, 'attrs', None)", "getattr(value, attr, None)")), ast.unparse(node)
        if isinstance(node, ast.Attribute):
            assert node.attr not in ("literal_eval", "system", "import_module"), ast.unparse(node)


def test_getattr_only_reads_type_and_name() -> None:
    node = Node("robot", "robot", {})
    for attr in ("__class__", "__dict__", "attrs", "__init__", "src"):
        assert parse_expr(f"$n.{attr}").evaluate({"n": node}) is None


def test_module_doctest() -> None:
    result = doctest.testmod(expr_module)
    assert result.attempted >= 4 and result.failed == 0


# --------------------------------------------------------------- static types ---


@pytest.mark.parametrize("text, var_types, expected, problems", [
    ("$text > 3", {"text": "str"}, "bool", ["'$text > 3': '>' does not apply to str and int"]),
    ("len(5)", {}, "any", ["'len(5)': len() does not apply to int"]),
    ("'a' - 1", {}, "any", ["\"'a' - 1\": '-' does not apply to str and int"]),
    ("-$s", {"s": "str"}, "any", ["'-$s': '-' does not apply to str"]),
    ("true + 1", {}, "any", ["'true + 1': '+' does not apply to bool and int"]),
    ("$x in 3", {"x": "int"}, "bool", ["'$x in 3': 'in' does not apply to int and int"]),
    ("1 in 'abc'", {}, "bool", ["'in' does not apply to int and str"]),
    ("min($a, 'b')", {"a": "int"}, "any", ["min() does not apply to int, str"]),
    ("int(null)", {}, "any", ["'int(null)': int() does not apply to null"]),
    ("$t == 3", {"t": "str"}, "bool", ["'$t == 3': compares str with int: always false"]),
    ("$t != 3", {"t": "str"}, "bool", ["always true"]),
    ("true == 1", {}, "bool", ["compares bool with int: always false"]),
    ("len(1) + ('a' - 1)", {}, "any", ["len() does not apply to int", "'-' does not apply to str and int"]),
    ("not $x", {"x": "str"}, "bool", []), ("not 5", {}, "bool", []), ("$a and $b", {}, "bool", []),
    ("$t == null", {"t": "str"}, "bool", []), ("1 == 1.5", {}, "bool", []),
    ("$x > 3", {}, "bool", []), ("$x - 'a'", {}, "any", []), ("len($x)", {}, "int", []),
    ("$x + 1", {}, "number", []), ("-$x", {}, "number", []), ("$x / 2", {}, "float", []),
    ("$p.age + 1", {"p.age": "int"}, "int", []),
    ("$p.age + 1", {"p.age": "str"}, "any", ["'+' does not apply to str and int"]),
    ("$p.age + 1", {"p": "str"}, "number", []),  # attributes are "any" unless "var.attr" is given
    ("1 + 2.5", {}, "float", []), ("1 / 2", {}, "float", []), ("7 % 2", {}, "int", []),
    ("$n * 2", {"n": "number"}, "number", []), ("$i + $f", {"i": "int", "f": "float"}, "float", []),
    ("min($i, $f)", {"i": "int", "f": "float"}, "number", []), ("min($l)", {"l": "list"}, "any", []),
    ("lower($s) + upper($s)", {"s": "str"}, "str", []), ("str(1) + 1", {}, "any", ["'+' does not apply"]),
    ("[1, 'a']", {}, "list", []), ("$l + [1]", {"l": "list"}, "list", []), ("'a' in $l", {"l": "list"}, "bool", []),
    ("$e > 1", {"e": "array"}, "bool", []), ("$r.battery > 1", {"r": "node"}, "bool", []),
    ("int('12') + float(1)", {}, "float", []), ("abs(-2)", {}, "int", []), ("str($x)", {}, "str", []),
])
def test_infer_type(text: str, var_types: dict[str, str], expected: str, problems: list[str]) -> None:
    kind, found = parse_expr(text).infer_type(var_types)
    assert kind == expected
    assert len(found) == len(problems), found
    for problem, message in zip(problems, found):
        assert problem in message


def test_infer_type_is_quick_on_wide_guards() -> None:
    names = [f"$v{i}" for i in range(40)]
    guard = parse_expr(f"[{', '.join(names)}] == [] and max({', '.join(names)}) > 1")
    assert guard.infer_type({}) == ("bool", [])


# ------------------------------------------------------------ property tests ---

ENV: dict[str, Any] = {
    "i": 3, "f": 2.5, "s": "ab", "e": "", "n": None, "t": True, "l": [1, "ab"], "arr": np.arange(2.0),
    "node": Node("robot", "robot", {"battery": 0.5, "label": "x"}),
    "edge": Edge("robot", "part", "is_in", {"text": "ab"}),
}
ATOMS = st.one_of(
    st.integers(-5, 5).map(str),
    st.sampled_from(["0.5", "1e1", ".25", "''", "'ab'", '"b"', "true", "false", "null", "[]", "[1, 'ab']"]),
    st.sampled_from(["$i", "$f", "$s", "$e", "$n", "$t", "$l", "$arr", "$node", "$edge", "$node.battery",
                     "$node.type", "$node.name", "$node.missing", "$edge.text", "$missing"]),
)
BINARY = ["+", "-", "*", "/", "%", "==", "!=", "<", "<=", ">", ">=", "in", "not in", "and", "or"]
UNARY = ["not ", "-", "len", "abs", "lower", "upper", "str", "int", "float"]


def _compound(children: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    return st.one_of(
        st.tuples(children, st.sampled_from(BINARY), children).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
        st.tuples(st.sampled_from(UNARY), children).map(lambda t: f"({t[0]}({t[1]}))"),
        st.tuples(st.sampled_from(["min", "max"]), st.lists(children, min_size=1, max_size=3))
        .map(lambda t: f"{t[0]}({', '.join(t[1])})"),
        st.lists(children, max_size=3).map(lambda xs: f"[{', '.join(xs)}]"),
    )


EXPRESSIONS = st.recursive(ATOMS, _compound, max_leaves=10)


def _outcome(fn: Any) -> tuple[str, Any]:
    try:
        return "value", fn(ENV)
    except ExprError as e:
        return "error", str(e)


def _walked(node: ExprNode, env: Any) -> Any:
    """A plain tree-walking interpreter over the same operations: the oracle of the closures
    (their shortcuts: one lookup per node, no call for a literal operand, ``and``/``or``)."""
    if isinstance(node, Op):
        if node.op in ("and", "or"):
            left = ops.truth(_walked(node.args[0], env))
            return left if left == (node.op == "or") else ops.truth(_walked(node.args[1], env))
        return ops.OPS[node.op](*[_walked(arg, env) for arg in node.args])
    if isinstance(node, Var):
        return ops.lookup(env, node.name)
    if isinstance(node, Attr):
        return ops.attribute(ops.lookup(env, node.var), node.var, node.attr)
    assert isinstance(node, Literal)
    return node.value


def _interpreted(text: str) -> Any:
    def run(env: Any) -> Any:
        try:
            return _walked(parse_expr(text).root, env)
        except (ops.Failure, ArithmeticError) as e:
            raise ExprError(f"guard {text!r}: {e}") from e
    return run


@settings(max_examples=400, deadline=None)
@given(EXPRESSIONS)
def test_compiled_closures_agree_with_a_tree_walking_interpreter(text: str) -> None:
    guard = parse_expr(text)
    assert parse_expr(str(guard)) == guard
    (kind, interpreted), (kind2, compiled) = _outcome(_interpreted(text)), _outcome(guard.compile())
    assert kind == kind2
    if kind == "value":
        assert type(interpreted) is type(compiled) and values.equal(interpreted, compiled)
    else:
        assert interpreted == compiled
    evaluated = _outcome(guard.evaluate)  # the same closures, run once
    assert evaluated[0] == kind and (evaluated[1] == compiled if kind == "error"
                                     else values.equal(evaluated[1], compiled))


LITERAL_ONLY = st.recursive(ATOMS.filter(lambda a: not a.startswith("$")), _compound, max_leaves=8)


@settings(max_examples=300, deadline=None)
@given(LITERAL_ONLY)
def test_infer_type_has_no_false_alarms(text: str) -> None:
    """A guard of literals that evaluates has no type problem, and its value has the inferred type.

    (Only without 'and'/'or': a branch they skip is checked statically but never evaluated.)"""
    guard = parse_expr(text)
    kind, value = _outcome(guard.evaluate)
    inferred, problems = guard.infer_type({})
    if kind == "value" and " and " not in text and " or " not in text:
        assert [p for p in problems if "always" not in p] == []
        actual = ops.tname(value)
        assert inferred in (actual, "any") or (inferred == "number" and actual in ("int", "float")), text


INT_TERMS = st.recursive(
    st.integers(-3, 9).map(str),
    lambda c: st.one_of(st.tuples(c, st.sampled_from([" + ", " - ", " * ", " % "]), c).map("".join),
                        c.map(lambda x: "-" + x), c.map(lambda x: f"({x})")),
    max_leaves=6)
COMPARISONS = st.tuples(INT_TERMS, st.sampled_from([" == ", " != ", " < ", " <= ", " > ", " >= "]),
                        INT_TERMS).map("".join)
CONDITIONS = st.recursive(
    COMPARISONS,
    lambda c: st.one_of(st.tuples(c, st.sampled_from([" and ", " or "]), c).map("".join),
                        c.map(lambda x: "not " + x), c.map(lambda x: f"({x})")),
    max_leaves=5)


@settings(max_examples=300, deadline=None)
@given(CONDITIONS)
def test_precedence_agrees_with_python(text: str) -> None:
    """On integers with + - * %, one comparison per operand of and/or/not, the guard language
    and Python have the same precedence and results. Python evaluates only generated text here."""
    try:
        expected: Any = eval(text, {"__builtins__": {}}, {})  # noqa: S307 - the test oracle
    except ZeroDivisionError:
        expected = ZeroDivisionError
    if expected is ZeroDivisionError:
        assert "division by zero" in runtime_error(text)
    else:
        assert ev(text) is expected


@settings(max_examples=500, deadline=None)
@given(st.one_of(st.text(max_size=40),
                 st.text(alphabet="$abnotiflr ()[]'\"\\.,=!<>+-*/%&|01e\n", max_size=40)))
def test_any_text_parses_or_is_a_grammar_error(text: str) -> None:
    try:
        guard = parse_expr(text)
    except GrammarError as e:
        assert e.message and e.line >= 1 and e.column >= 1
        return
    assert str(guard) == text
    _outcome(guard.evaluate)  # evaluates, or raises ExprError: nothing else escapes


def test_nan_equals_nan_as_in_the_dsr() -> None:
    assert ev("$x == $x", x=math.nan) is True
    assert ev("$x < 1", x=math.nan) is False
