"""The guard language evaluates within bounded time and memory, whatever the guard.

A property test over generated guards (huge literals, long multiplication
chains, deep nesting, long strings bound to variables), and the cases that
broke before: a 4,301-digit literal was a ValueError traceback, and
``$x * $x * ...`` grew integers without bound.
"""

from __future__ import annotations

import time
import tracemalloc

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clarc.dsr import limits
from clarc.errors import ExprError, GrammarError
from clarc.grammar.expr import MAX_TOKENS, parse_expr

# Values a hostile DSR could hold, each within the file limits.
ENV = {"big": limits.INT_BOUND - 1, "s": "x" * limits.MAX_STRING_CHARS, "l": list(range(1000)),
       "f": 1e308, "digits": "9" * 4000, "n": 7, "t": "", "none": None}

_atoms = st.one_of(
    st.sampled_from([f"${v}" for v in ENV] + ["1e308", "0", "-1", "0.5", "''", "'ab'", "true", "null",
                                              "9" * limits.MAX_INT_DIGITS, "9" * (limits.MAX_INT_DIGITS + 1),
                                              "[]", "[1, 2]"]),
    st.integers(min_value=0, max_value=10 ** 30).map(str),
    st.text(alphabet="ab'\\ ", max_size=8).map(lambda t: "'" + t.replace("\\", "").replace("'", "") + "'"),
)


def _combine(children: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    binary = st.tuples(children, st.sampled_from(["+", "-", "*", "/", "%", "==", "<", "in", "and", "or"]),
                       children).map(lambda t: f"{t[0]} {t[1]} {t[2]}")
    unary = st.tuples(st.sampled_from(["-", "not ", "len(", "int(", "str(", "abs(", "upper(", "float("]),
                      children).map(lambda t: f"{t[0]}{t[1]})" if t[0].endswith("(") else f"{t[0]}{t[1]}")
    wrapped = children.map(lambda c: f"({c})") | children.map(lambda c: f"[{c}, {c}]")
    return binary | unary | wrapped


# Long chains repeat one atom ($big * $big * ...: the blow-up a guard can attempt); the
# rest nests freely. Texts past the token limit are parse errors, also tested.
_chains = st.tuples(_atoms, st.sampled_from(["*", "+", "-"]), st.integers(1, 130)).map(
    lambda t: f" {t[1]} ".join([t[0]] * t[2]))
guards = st.recursive(_atoms | _chains, _combine, max_leaves=40).filter(lambda t: len(t) < 20_000)


def _run(text: str) -> object:
    try:
        expr = parse_expr(text)
    except GrammarError:
        return None
    out = []
    for evaluate in (expr.evaluate, expr.compile()):
        try:
            out.append(evaluate(ENV))
        except ExprError:
            out.append(None)
    return out[0]


def _check_bounded(value: object) -> None:
    if isinstance(value, int) and not isinstance(value, bool):
        assert abs(value) < limits.INT_BOUND
    if isinstance(value, (str, list)):
        assert len(value) <= max(limits.MAX_STRING_CHARS, len(ENV["l"]))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(guards)
def test_any_guard_evaluates_quickly_in_little_memory(text: str):
    tracemalloc.start()
    start = time.perf_counter()
    try:
        value = _run(text)
        elapsed = time.perf_counter() - start
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert elapsed < 1.0, text
    assert peak < 20 * 1024 * 1024, text  # the env's own values are not counted: made before
    _check_bounded(value)


@pytest.mark.parametrize("text", [
    "(" * ((MAX_TOKENS - 1) // 2) + "1" + ")" * ((MAX_TOKENS - 1) // 2),
    "- " * (MAX_TOKENS - 1) + "1", "not " * (MAX_TOKENS - 1) + "true",
    "[" * (MAX_TOKENS // 2) + "]" * (MAX_TOKENS // 2),
    "abs(" * (MAX_TOKENS // 3 - 1) + "1" + ")" * (MAX_TOKENS // 3 - 1),
])
def test_nesting_up_to_the_token_limit_evaluates(text: str):
    expr = parse_expr(text)
    assert expr.evaluate({}) == expr.compile()({})


def test_a_huge_integer_literal_is_a_grammar_error_at_the_token():
    with pytest.raises(GrammarError) as info:
        parse_expr("$n > " + "9" * 4301, file="g.yaml", line=3, column=12)
    e = info.value
    assert (e.line, e.column) == (3, 17) and "more than 100 digits" in e.message


@pytest.mark.parametrize("text", [
    " * ".join(["$big"] * 3), "$big * $big", "int($digits)", "int($f)", "-$big - $big",
    "$s + 'x'", "$l + $l" + " + $l" * 100,
])
def test_results_past_the_bounds_are_expr_errors(text: str):
    expr = parse_expr(text)
    for evaluate in (expr.evaluate, expr.compile()):
        with pytest.raises(ExprError, match="more than|longer than"):
            evaluate(ENV)


def test_there_is_no_power_or_string_repetition():
    with pytest.raises(GrammarError, match="no power operator"):
        parse_expr("9 ** 9 ** 9")
    with pytest.raises(ExprError, match="cannot apply"):
        parse_expr("'a' * 1000000000").evaluate({})
