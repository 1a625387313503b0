"""Hostile data files: every limit of clarc.dsr.limits is one clear error at file:line:col.

Each of these inputs gave a traceback (RecursionError, ValueError) or ran
for minutes before the limits existed.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from clarc.dsr import SnapshotError, load_snapshot, loads_snapshot
from clarc.dsr import limits
from clarc.dsr.errors import YAMLSourceError, excerpt
from clarc.dsr.source import load_yaml, load_yaml_text


def _error(text: str) -> YAMLSourceError:
    with pytest.raises(YAMLSourceError) as info:
        load_yaml_text(text, "f.yaml")
    return info.value


def _laughs(levels: int = 9, width: int = 10) -> str:
    """A "billion laughs" document: ``width ** levels`` values once expanded."""
    lines = ["dsr: 1", "nodes:", "  a:", "    type: robot", "    attrs:",
             f"      l0: &l0 [{', '.join(['lol'] * width)}]"]
    for i in range(1, levels):
        lines.append(f"      l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * width)}]")
    return "\n".join(lines) + "\n"


def test_billion_laughs_in_a_snapshot_is_refused_at_once():
    start = time.perf_counter()
    with pytest.raises(SnapshotError) as info:
        loads_snapshot(_laughs(), source="bomb.yaml")
    assert time.perf_counter() - start < 2
    e = info.value
    assert (e.file, e.line) == ("bomb.yaml", 10)  # the alias that passes the limit
    assert "more than 100,000 values" in e.message and "aliases" in e.hint


def test_billion_laughs_inside_an_edges_attributes_is_refused():
    names = [f"l{i}" for i in range(9)]
    laughs = "{l0: &l0 [1,1,1,1,1,1,1,1,1,1], " + ", ".join(
        f"{name}: &{name} [{', '.join([f'*{prev}'] * 10)}]"
        for prev, name in zip(names, names[1:])) + "}"
    text = f"dsr: 1\nnodes: {{r: {{type: robot}}, s: {{type: status}}}}\nedges:\n  - 'r -is-> s {laughs}'\n"
    start = time.perf_counter()
    with pytest.raises(SnapshotError) as info:
        loads_snapshot(text, source="bomb.yaml")
    assert time.perf_counter() - start < 2
    assert info.value.line == 4 and "100,000 values" in info.value.message


def test_aliases_within_the_limits_still_work():
    data = load_yaml_text("base: &b {answer: 3, by: voice}\nitems: {feeding: *b, bathing: *b}\n")
    assert data["items"]["bathing"] == {"answer": 3, "by": "voice"}


def test_a_recursive_alias_is_an_error_not_a_recursion_error():
    e = _error("dsr: 1\nnodes: &a {x: *a}\n")
    assert (e.line, e.column) == (2, 15)
    assert "recursive alias" in e.message


def test_an_alias_that_nests_too_deep_is_refused():
    deep = "[" * 40 + "1" + "]" * 40
    e = _error(f"a: &a {deep}\nb: {'[' * 30}*a{']' * 30}\n")
    assert e.line == 2 and f"deeper than {limits.MAX_DEPTH}" in e.message


@pytest.mark.parametrize("opener,closer", [("[", "]"), ("{a: ", "}")])
def test_deep_nesting_is_an_error_at_the_first_level_too_many(opener: str, closer: str):
    e = _error("x: " + opener * 300 + "1" + closer * 300 + "\n")
    assert e.line == 1
    if opener == "[":
        assert e.column == 4 + limits.MAX_DEPTH - 1  # the first '[' one level too deep
    assert f"deeper than {limits.MAX_DEPTH} levels" in e.message
    assert load_yaml_text("x: " + "[" * (limits.MAX_DEPTH - 1) + "]" * (limits.MAX_DEPTH - 1))


def test_deep_block_nesting_is_an_error_too():
    text = "".join("  " * i + f"k{i}:\n" for i in range(200)) + "  " * 200 + "v\n"
    assert "deeper than" in _error(text).message


@pytest.mark.parametrize("literal", ["9" * 4301, "-" + "9" * 101, "0x" + "f" * 120,
                                     ":".join(["59"] * 80)])
def test_huge_integers_are_refused(literal: str):
    e = _error(f"a: 1\nb: {literal}\n")
    assert (e.line, e.column) == (2, 4)
    assert f"more than {limits.MAX_INT_DIGITS} digits" in e.message and "float" in e.hint


def test_integers_up_to_the_limit_are_read():
    assert load_yaml_text("a: " + "9" * limits.MAX_INT_DIGITS)["a"] == limits.INT_BOUND - 1


def test_a_huge_string_is_refused():
    e = _error("a: 1\nb: '" + "x" * (limits.MAX_STRING_CHARS + 1) + "'\n")
    assert (e.line, e.column) == (2, 4) and "characters" in e.message
    assert "xxxx" not in str(e)  # the value itself is not quoted


def test_a_file_too_large_is_refused_without_reading_it_whole(tmp_path: Path):
    f = tmp_path / "big.yaml"
    f.write_text("a: 1\n" + "# " + "x" * limits.MAX_FILE_BYTES + "\n")
    with pytest.raises(YAMLSourceError) as info:
        load_yaml(f)
    assert info.value.file == str(f) and "larger than 1,048,576 bytes" in info.value.message


def test_an_endless_device_is_read_up_to_the_limit_only():
    dev = Path("/dev/zero")
    if not dev.exists():
        pytest.skip("no /dev/zero here")
    with pytest.raises(YAMLSourceError, match="larger than"):
        load_yaml(dev)


def test_a_nul_byte_is_reported_at_line_and_column(tmp_path: Path):
    f = tmp_path / "nul.yaml"
    f.write_bytes(b"dsr: 1\nnodes:\n  a: {type: robot}\x00\n")
    with pytest.raises(SnapshotError) as info:
        load_snapshot(f)
    assert (info.value.line, info.value.column) == (3, 19)
    assert "U+0000" in info.value.message and "position" not in str(info.value)


def test_invalid_utf8_is_reported_at_the_bad_byte(tmp_path: Path):
    f = tmp_path / "bad.yaml"
    f.write_bytes("dsr: 1\nnodes:\n  é: {type: r".encode() + b"\xffobot}\n")
    with pytest.raises(SnapshotError) as info:
        load_snapshot(f)
    assert (info.value.line, info.value.column) == (3, 14)  # columns count characters, é is one
    assert "invalid UTF-8 (byte 0xff)" in info.value.message


@pytest.mark.parametrize("content", ["", "\n\n", "# only a comment\n"])
def test_an_empty_file_is_a_clear_error(tmp_path: Path, content: str):
    f = tmp_path / "empty.yaml"
    f.write_text(content)
    with pytest.raises(SnapshotError) as info:
        load_snapshot(f)
    assert str(info.value).startswith(f"{f}:1:1: the file is empty")


def test_syntax_errors_do_not_quote_the_file():
    secret = "root:x:0:0:root:/root:/bin/bash"
    e = _error(f"a: [1, 2\n{secret}\nb: 'unclosed\n")
    assert secret not in str(e) and "root" not in str(e)


def test_excerpt_quotes_a_token_not_a_file():
    assert len(excerpt("x" * 10_000)) < 80
    assert excerpt(10 ** 5000).startswith("<an integer")


def test_messages_quote_a_long_value_elided(tmp_path: Path):
    from clarc.errors import GrammarError
    from clarc.grammar.loader import load_grammar

    secret = "s3cr3t" * 2000
    g = tmp_path / "g.yaml"
    g.write_text(f"agent: a\nrules:\n  - name: r\n    priority: '{secret}'\n    action: '{secret}('\n")
    with pytest.raises(GrammarError) as info:
        load_grammar(g)
    assert str(info.value).startswith(f"{g}:5:14: cannot read action 's3cr3ts3cr3t")
    assert len(str(info.value)) < 300
    snap = f"dsr: 1\nnodes: {{a: {{type: x}}}}\nedges:\n  - 'a -{secret}'\n"
    with pytest.raises(SnapshotError) as info2:
        loads_snapshot(snap, source="s.yaml")
    assert info2.value.line == 4 and len(str(info2.value)) < 300


@pytest.mark.parametrize("spec", ["!array {dtype: 'S1000000000', data: [a, b, c]}",
                                  "!array {dtype: 'V1000000000', data: [a]}",
                                  "{__array__: {dtype: float64, data: [{__array__: {dtype: 'S1000000000', "
                                  "data: [a]}}]}}"])
def test_an_array_dtype_cannot_make_numpy_allocate_gigabytes(spec: str):
    """A three-line snapshot made numpy allocate 3 GB (dtype S1000000000) before."""
    start = time.perf_counter()
    with pytest.raises(SnapshotError) as info:
        loads_snapshot(f"dsr: 1\nnodes:\n  a: {{type: x, attrs: {{v: {spec}}}}}\n", source="s.yaml")
    assert time.perf_counter() - start < 1
    assert info.value.line == 3 and "is not allowed" in info.value.message
