"""Walking a rule's elements, with the state each belongs to."""

from __future__ import annotations

from typing import Iterator

from clarc.grammar.model import EdgePattern, NodeAttrs, NodePattern, Rule, State

STATES = ("before", "during", "after", "on_fail", "on_cancel")


def node_types(rule: Rule) -> dict[str, str | None]:
    """Node variable -> its declared type (``None``: any), locals of ``not`` included."""
    out: dict[str, str | None] = {v: p.type for v, p in rule.match.nodes.items()}
    for np_ in rule.match.nots:
        out.update({v: p.type for v, p in np_.nodes.items()})
    return out


def node_patterns(rule: Rule) -> Iterator[NodePattern]:
    yield from rule.match.nodes.values()
    for np_ in rule.match.nots:
        yield from np_.nodes.values()


def edges(rule: Rule) -> Iterator[tuple[str, EdgePattern]]:
    """Every edge pattern with where it is: match, not, or a state's name."""
    for e in rule.match.edges:
        yield "match", e
    for np_ in rule.match.nots:
        for e in np_.edges:
            yield "not", e
    for name in STATES:
        st: State | None = getattr(rule, name)
        for el in st.elements if st is not None else ():
            if isinstance(el, EdgePattern):
                yield name, el


def node_attrs(rule: Rule) -> Iterator[tuple[str, NodeAttrs]]:
    for name in STATES:
        st: State | None = getattr(rule, name)
        for el in st.elements if st is not None else ():
            if isinstance(el, NodeAttrs):
                yield name, el


def full_state(rule: Rule, name: str) -> list[EdgePattern]:
    """The positive edges holding in a state: the context, overridden by the state's own."""
    st = getattr(rule, name)
    out = {e.key: e for e in rule.match.edges}
    for el in st.elements if st is not None else ():
        if isinstance(el, EdgePattern) and not el.negated:
            out[el.key] = el
        elif isinstance(el, EdgePattern):
            out.pop(el.key, None)
    return list(out.values())
