"""DSR graph behaviours the mutation run (tools/mutate.py) found untested."""

from __future__ import annotations

from clarc.dsr import DSRGraph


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
