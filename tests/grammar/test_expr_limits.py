"""The guard's length limit, exactly at its boundary.

A rule author whose guard has MAX_TOKENS tokens must get a working rule, and
one token more must be refused at that token: an off-by-one either way turns
a valid grammar into an error (or lets a longer guard through the bound that
protects the parser's stack).
"""

from __future__ import annotations

import pytest

from clarc.errors import GrammarError
from clarc.grammar.expr import MAX_TOKENS, parse_expr


def _sum_of_ones(tokens: int) -> str:
    """``not 1 + 1 + ...`` (even counts) or ``1 + 1 + ...`` (odd) of exactly ``tokens`` tokens."""
    if tokens % 2:
        return " + ".join(["1"] * ((tokens + 1) // 2))
    return "not " + " + ".join(["1"] * (tokens // 2))


def test_the_limit_is_256_tokens() -> None:
    # The figure is documented to rule authors in the error message; pin it.
    assert MAX_TOKENS == 256


@pytest.mark.parametrize("tokens", [MAX_TOKENS - 1, MAX_TOKENS])
def test_a_guard_of_at_most_max_tokens_parses_and_evaluates(tokens: int) -> None:
    text = _sum_of_ones(tokens)
    guard = parse_expr(text)
    expected = (tokens + 1) // 2 if tokens % 2 else False  # not <positive sum> is False
    assert guard.evaluate({}) == expected


def test_one_token_more_is_refused_at_that_token() -> None:
    text = _sum_of_ones(MAX_TOKENS + 1)  # 129 ones: the 257th token is the last "1"
    with pytest.raises(GrammarError) as info:
        parse_expr(text, file="g.yaml", line=3, column=11)
    error = info.value
    assert f"too long ({MAX_TOKENS + 1} tokens, at most {MAX_TOKENS})" in error.message
    # The 257th token starts at offset 4 * 128 of the text, which starts at column 11.
    assert (error.file, error.line, error.column) == ("g.yaml", 3, 11 + 4 * 128)
