"""Monitoring: the fluents PELEA observes against those its plan expects.

Monitoring lifts the DSR after every relevant change set (:meth:`Monitoring.wakes`:
one that touches what ``lift.lp`` reads) and compares the fluents it observes
with the ones the plan expects (:meth:`Monitoring.compare`):

- the expected state after the action in flight: the action is done
  (:attr:`Verdict.DONE`);
- a state on the way from the one before the action to the one after
  (nothing expected lost, nothing unexpected gained): the action is still in
  progress, until its timeout (:attr:`Verdict.UNDER_WAY`);
- anything else (a silence, a request for help, the patient out of view, an
  agent's failure) is a deviation (:attr:`Verdict.DEVIATION`, described by
  :func:`deviation`): the executive plans again from the observed state.

A sentence the Speech agent could not say (:func:`sentence_failed`) is a
failure of the step in flight, whatever the fluents say.
"""

from __future__ import annotations

from enum import Enum
from typing import Any

from clarc.dsr.changes import ChangeSet, DeleteEdge, DeleteNode, InsertNode, SetEdge, UpdateEdge, UpdateNode
from clarc.dsr.graph import DSRGraph
from clarc.dsr.ontology import Ontology

# Also watched: the Speech agent's report that it could not say a sentence.
_WATCHED = frozenset({"failed"})


class Verdict(Enum):
    """What the observed state says of the step in flight."""

    DONE = "done"
    """The state the plan expects after the step: the next one can go out."""
    UNDER_WAY = "under way"
    """Between the state before the step and the one after: wait (until the timeout)."""
    DEVIATION = "deviation"
    """Anything else: plan again from the observed state."""


class Monitoring:
    """The comparison of observed and expected fluents for the step in flight.

    Args:
        vocabulary: what ``lift.lp`` reads (:func:`clarc.pelea.lift.vocabulary`);
            a change set touching none of it cannot change a fluent.
    """

    def __init__(self, vocabulary: frozenset[str]) -> None:
        self.vocabulary = vocabulary | _WATCHED
        self.gone: set[str] = set()  # fluents the step in flight has removed so far
        self.got: set[str] = set()  # ... and those it has achieved

    def watch_exclusive(self, onto: Ontology | None) -> None:
        """Setting a label replaces its exclusive siblings: watch them too."""
        if onto is not None:
            self.vocabulary |= {lb for group in onto.exclusive if group.labels & self.vocabulary
                                for lb in group.labels}

    def wakes(self, cs: ChangeSet) -> bool:
        """Could the change set change a fluent?"""
        return any(relevant(op, self.vocabulary) for op in cs.ops)

    def start_step(self) -> None:
        """A new step is in flight: nothing removed or achieved yet."""
        self.gone, self.got = set(), set()

    def compare(self, obs: frozenset[str], prev: frozenset[str], exp: frozenset[str]) -> Verdict:
        """The verdict on the step in flight, which goes from ``prev`` to ``exp``, when ``obs`` holds."""
        if obs == exp:
            return Verdict.DONE
        if (obs <= (prev | exp) and (prev & exp) <= obs
                and not (self.gone & obs) and not (self.got - obs)):
            # On its way; and what it has achieved so far must stay (a second
            # silence after the options were repeated is not progress).
            self.gone |= (prev - exp) - obs
            self.got |= (exp - prev) & obs
            return Verdict.UNDER_WAY
        return Verdict.DEVIATION


def relevant(op: Any, words: frozenset[str]) -> bool:
    """Could this op change a fluent? Only if it touches a type, label or
    attribute that ``lift.lp`` reads (RT edges, poses, the speaking status,
    the screens cannot): most change sets of a session do not wake Monitoring."""
    if isinstance(op, (SetEdge, UpdateEdge, DeleteEdge)):
        return op.label in words
    if isinstance(op, UpdateNode):
        return any(k in words for k in op.attrs) or any(k in words for k in op.removed)
    if isinstance(op, InsertNode):
        return op.type in words
    return isinstance(op, DeleteNode)


def deviation(obs: frozenset[str], prev: frozenset[str], exp: frozenset[str]) -> str:
    """What went other than planned: the fluents gained, and the expected ones lost."""
    gained = sorted(obs - exp)
    lost = sorted(exp - obs - (exp - prev))
    parts = [f"observed {', '.join(gained)}"] if gained else []
    parts += [f"no longer {', '.join(lost)}"] if lost else []
    return "; ".join(parts) or "unexpected state"


def sentence_failed(g: DSRGraph, test: str) -> str | None:
    """The Speech agent could not say the sentence of the step in flight."""
    for e in g.get_edges(test, label="is_in"):
        text = e.attrs.get("text")
        failed = g.nodes[e.dst].attrs.get("failed")
        if text and failed == text:
            return f"could not say {text!r}"
    return None
