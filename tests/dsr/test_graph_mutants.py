"""DSR graph behaviours the mutation run (tools/mutate.py) found untested."""

from __future__ import annotations

import pytest

from clarc.dsr import DSRGraph, loads_snapshot
from clarc.errors import ClarcError


def test_an_unsubscribed_callback_hears_nothing_more() -> None:
    g = DSRGraph()
    heard: list[int] = []
    other: list[int] = []
    unsubscribe = g.subscribe(lambda cs: heard.append(cs.lamport))
    g.subscribe(lambda cs: other.append(cs.lamport))
    g.insert_node("a", "thing")
    unsubscribe()
    g.insert_node("b", "thing")
    unsubscribe()  # twice is harmless
    g.insert_node("c", "thing")
    assert heard == [1] and other == [1, 2, 3]


def test_a_snapshot_with_an_unknown_top_level_key_is_refused() -> None:
    # "edge:" for "edges:" would otherwise load a graph silently without its edges.
    with pytest.raises(ClarcError, match="unknown key 'edge' in a snapshot"):
        loads_snapshot("dsr: 1\nnodes: {a: {type: thing}}\nedge: []\n")


@pytest.mark.parametrize("text", ["[1, 2]\n", "just text\n"])
def test_a_snapshot_that_is_not_a_mapping_is_refused_at_1_1(text: str) -> None:
    with pytest.raises(ClarcError, match=r"<snapshot>:1:1: a snapshot is a mapping with 'dsr: 1'"):
        loads_snapshot(text)
